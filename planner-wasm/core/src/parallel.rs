//! Order-preserving parallel map: rayon when the `parallel` feature is on, a plain loop
//! otherwise. Each item is computed independently and results come back in input order, so the
//! output never depends on the thread count.

/// `items.map(f)` in parallel, results in input order.
#[cfg(feature = "parallel")]
pub fn par_map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync + Send) -> Vec<R> {
    use rayon::prelude::*;
    items.par_iter().map(f).collect()
}

/// `items.map(f)`, results in input order.
#[cfg(not(feature = "parallel"))]
pub fn par_map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync + Send) -> Vec<R> {
    items.iter().map(f).collect()
}

/// `(a(), b())`, the two run in parallel when a thread is free to take `b`.
#[cfg(feature = "parallel")]
pub fn join<A: Send, B: Send>(
    a: impl FnOnce() -> A + Send,
    b: impl FnOnce() -> B + Send,
) -> (A, B) {
    rayon::join(a, b)
}

/// `(a(), b())`.
#[cfg(not(feature = "parallel"))]
pub fn join<A: Send, B: Send>(
    a: impl FnOnce() -> A + Send,
    b: impl FnOnce() -> B + Send,
) -> (A, B) {
    (a(), b())
}

/// `(0..n).map(f)` in parallel, results in order.
pub fn par_range<R: Send>(n: usize, f: impl Fn(usize) -> R + Sync + Send) -> Vec<R> {
    let idx: Vec<usize> = (0..n).collect();
    par_map(&idx, |&i| f(i))
}

/// `items.map(f)` in parallel with a per-thread workspace made by `init` (how many are made
/// depends on the scheduler; `f` must not let the workspace's history change its result).
#[cfg(feature = "parallel")]
pub fn par_map_init<T: Sync, W, R: Send>(
    items: &[T],
    init: impl Fn() -> W + Sync + Send,
    f: impl Fn(&mut W, &T) -> R + Sync + Send,
) -> Vec<R> {
    use rayon::prelude::*;
    items.par_iter().map_init(init, f).collect()
}

/// `items.map(f)` with one workspace made by `init`.
#[cfg(not(feature = "parallel"))]
pub fn par_map_init<T: Sync, W, R: Send>(
    items: &[T],
    init: impl Fn() -> W + Sync + Send,
    f: impl Fn(&mut W, &T) -> R + Sync + Send,
) -> Vec<R> {
    let mut w = init();
    items.iter().map(|t| f(&mut w, t)).collect()
}
