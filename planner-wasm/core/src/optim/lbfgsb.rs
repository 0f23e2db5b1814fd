//! L-BFGS with box constraints (projected quasi-Newton), the optimiser of the paper's Sec. 4.4.
//!
//! Each iteration fixes the variables that sit on a bound with the gradient pushing outwards,
//! takes the two-loop L-BFGS direction on the free ones, and searches along the projected path
//! x(α) = P(x + α d) with an Armijo condition. This is the practical "projected L-BFGS" variant of
//! L-BFGS-B (Byrd, Lu, Nocedal & Zhu 1995) without the generalised Cauchy point; it keeps every
//! iterate feasible and needs only values and gradients.

use crate::parallel::join;
use std::ops::ControlFlow;

/// Settings of a run.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LbfgsbSettings {
    /// Correction pairs kept (the "m" of L-BFGS).
    pub memory: usize,
    /// Most iterations.
    pub max_iterations: usize,
    /// Stop when the infinity norm of the projected gradient is below this.
    pub gradient_tolerance: f64,
    /// Stop when an iteration lowers the cost by less than this fraction of |cost|.
    pub relative_decrease: f64,
}

impl Default for LbfgsbSettings {
    fn default() -> Self {
        LbfgsbSettings {
            memory: 8,
            max_iterations: 200,
            gradient_tolerance: 1e-8,
            relative_decrease: 1e-10,
        }
    }
}

/// Why a run stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stop {
    /// The projected gradient is small: a (local) minimum within the bounds.
    Converged,
    /// The cost stopped decreasing.
    Stalled,
    /// `max_iterations` reached.
    MaxIterations,
    /// The observer asked to stop (time budget, cancel).
    Interrupted,
    /// The cost or gradient became NaN or infinite.
    NotFinite,
}

/// Result of a run; the solution is left in the `x` passed in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LbfgsbReport {
    /// Final cost.
    pub cost: f64,
    /// Iterations done.
    pub iterations: usize,
    /// Cost evaluations done (each with its gradient).
    pub evaluations: usize,
    /// Why it stopped.
    pub stop: Stop,
}

/// Minimises `f` over the box [lower, upper] starting from `x` (projected into the box first).
/// `f(x, grad)` returns the cost and writes its gradient. `observe(iteration, cost)` is called
/// after every iteration; returning `Break` stops the run. `interrupted()` is asked before and
/// after every evaluation: true stops the run at once (`Stop::Interrupted`) with `x` the last
/// accepted iterate, so a cancel waits for one evaluation at most, not for a whole iteration (the
/// first one's line search can take a dozen), and `f` may abandon an evaluation it sees
/// interrupted (its value is not used).
pub fn minimize(
    x: &mut [f64],
    lower: &[f64],
    upper: &[f64],
    settings: &LbfgsbSettings,
    mut f: impl FnMut(&[f64], &mut [f64]) -> f64,
    mut observe: impl FnMut(usize, f64) -> ControlFlow<()>,
    interrupted: impl Fn() -> bool,
) -> LbfgsbReport {
    let n = x.len();
    debug_assert!(lower.len() == n && upper.len() == n);
    project(x, lower, upper);
    let mut g = vec![0.0; n];
    let mut cost = f(x, &mut g);
    let mut evaluations = 1;
    if interrupted() {
        return LbfgsbReport {
            cost,
            iterations: 0,
            evaluations,
            stop: Stop::Interrupted,
        };
    }
    let (mut s_hist, mut y_hist, mut rho): (Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<f64>) =
        (vec![], vec![], vec![]);
    let (mut d, mut x_new, mut g_new, mut alpha_buf) = (
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; settings.memory],
    );
    let (mut s_new, mut y_new) = (vec![0.0; n], vec![0.0; n]);
    let mut free = vec![true; n];
    let mut mask = vec![1.0; n];
    let report = |cost, iterations, evaluations, stop| LbfgsbReport {
        cost,
        iterations,
        evaluations,
        stop,
    };
    if !cost.is_finite() || g.iter().any(|v| !v.is_finite()) {
        return report(cost, 0, evaluations, Stop::NotFinite);
    }
    for iter in 0..settings.max_iterations {
        // Projected gradient and the free set.
        let mut pg_norm: f64 = 0.0;
        for i in 0..n {
            let at_lower = x[i] <= lower[i] && g[i] > 0.0;
            let at_upper = x[i] >= upper[i] && g[i] < 0.0;
            free[i] = !(at_lower || at_upper);
            mask[i] = if free[i] { 1.0 } else { 0.0 };
            if free[i] {
                pg_norm = pg_norm.max(g[i].abs());
            }
        }
        if pg_norm <= settings.gradient_tolerance {
            return report(cost, iter, evaluations, Stop::Converged);
        }
        // Two-loop recursion on the free variables.
        for i in 0..n {
            d[i] = if free[i] { -g[i] } else { 0.0 };
        }
        two_loop(&s_hist, &y_hist, &rho, &mask, &mut alpha_buf, &mut d);
        let slope: f64 = d.iter().zip(&g).map(|(a, b)| a * b).sum();
        if slope >= 0.0 || !slope.is_finite() {
            // Not a descent direction: restart from steepest descent.
            s_hist.clear();
            y_hist.clear();
            rho.clear();
            for i in 0..n {
                d[i] = if free[i] { -g[i] } else { 0.0 };
            }
        }
        // Projected backtracking line search.
        let mut step = if s_hist.is_empty() {
            (1.0 / pg_norm).min(1.0)
        } else {
            1.0
        };
        let mut accepted = false;
        let mut cost_new = cost;
        for _ in 0..30 {
            if interrupted() {
                return report(cost, iter, evaluations, Stop::Interrupted);
            }
            for i in 0..n {
                x_new[i] = (x[i] + step * d[i]).clamp(lower[i], upper[i]);
            }
            cost_new = f(&x_new, &mut g_new);
            evaluations += 1;
            if interrupted() {
                return report(cost, iter, evaluations, Stop::Interrupted);
            }
            let decrease: f64 = g
                .iter()
                .zip(x_new.iter().zip(x.iter()))
                .map(|(gi, (a, b))| gi * (a - b))
                .sum();
            if cost_new.is_finite() && cost_new <= cost + 1e-4 * decrease {
                accepted = true;
                break;
            }
            step *= 0.5;
        }
        if !accepted {
            return report(cost, iter, evaluations, Stop::Stalled);
        }
        if g_new.iter().any(|v| !v.is_finite()) {
            return report(cost, iter, evaluations, Stop::NotFinite);
        }
        // Memory update; an accepted pair takes the buffers of the one it pushes out.
        for i in 0..n {
            s_new[i] = x_new[i] - x[i];
            y_new[i] = g_new[i] - g[i];
        }
        let sy: f64 = s_new.iter().zip(&y_new).map(|(a, b)| a * b).sum();
        let yy: f64 = y_new.iter().map(|v| v * v).sum();
        if settings.memory > 0 && sy > 1e-12 * yy.max(f64::MIN_POSITIVE) && sy > 0.0 {
            let (old_s, old_y) = if s_hist.len() == settings.memory {
                rho.remove(0);
                (s_hist.remove(0), y_hist.remove(0))
            } else {
                (vec![0.0; n], vec![0.0; n])
            };
            s_hist.push(std::mem::replace(&mut s_new, old_s));
            y_hist.push(std::mem::replace(&mut y_new, old_y));
            rho.push(1.0 / sy);
        }
        let previous = cost;
        x.copy_from_slice(&x_new);
        g.copy_from_slice(&g_new);
        cost = cost_new;
        if observe(iter + 1, cost).is_break() {
            return report(cost, iter + 1, evaluations, Stop::Interrupted);
        }
        if previous - cost <= settings.relative_decrease * previous.abs().max(f64::MIN_POSITIVE) {
            return report(cost, iter + 1, evaluations, Stop::Stalled);
        }
    }
    report(
        cost,
        settings.max_iterations,
        evaluations,
        Stop::MaxIterations,
    )
}

/// The two-loop recursion (Nocedal & Wright, Algorithm 7.4) restricted to the free variables:
/// turns `d` = −(free part of the gradient) into the L-BFGS direction −H g over the pairs
/// (`s_hist`, `y_hist`, `rho`, oldest first), with the initial matrix γ I of the newest pair.
///
/// Each pass over the vectors both applies one update and forms the next inner product, so a
/// history of k pairs costs 2k + 3 passes instead of 4k + 3. With phase 3's 50 pairs of 12 000
/// (climb) to 17 000 (crawl) variables, the optimiser's own work, almost all of it this
/// recursion, was a fifth of phase 3 (climb: 1.5 of 7.5 s); fused, it is 26–29 % less.
/// The arithmetic is the plain recursion's, operation for operation: `d` is zero on the fixed
/// variables, so its inner products need no mask, and the masked updates keep it so.
fn two_loop(
    s_hist: &[Vec<f64>],
    y_hist: &[Vec<f64>],
    rho: &[f64],
    mask: &[f64],
    alpha: &mut [f64],
    d: &mut [f64],
) {
    let k = s_hist.len();
    if k == 0 {
        return;
    }
    let (s_new, y_new) = (&s_hist[k - 1], &y_hist[k - 1]);
    let gamma = dot_free(s_new, y_new, mask) / dot_free(y_new, y_new, mask).max(f64::MIN_POSITIVE);
    let gamma = if gamma.is_finite() && gamma > 0.0 {
        gamma
    } else {
        1.0
    };
    let mut sd = dot(s_new, d);
    for j in (0..k).rev() {
        alpha[j] = rho[j] * sd;
        // After the last update of the first loop d is scaled by γ, and y_0 · d starts the second.
        let (next, scale) = if j > 0 {
            (&s_hist[j - 1], 1.0)
        } else {
            (&y_hist[0], gamma)
        };
        sd = axpy_scale_dot_halves(-alpha[j], &y_hist[j], d, mask, scale, next);
    }
    let mut yd = sd;
    for j in 0..k {
        let b = rho[j] * yd;
        // The last pass's product is not used; it reads y once more rather than need a kernel
        // without one.
        let next = y_hist.get(j + 1).unwrap_or(&y_hist[j]);
        yd = axpy_scale_dot_halves(alpha[j] - b, &s_hist[j], d, mask, 1.0, next);
    }
}

/// Σ a_i b_i in four interleaved partial sums (so that the loop vectorises), in a fixed order.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// Vectors at least this long are split in halves for `axpy_scale_dot_halves`.
const SPLIT_LEN: usize = 4096;

/// `axpy_scale_dot` over the two halves of the vectors at once (the other thread takes one),
/// the two halves' products added: the pass is bound by memory bandwidth (phase 3's 100 passes
/// per iteration read 2 × 50 history vectors of 12 000–17 000 variables, 10–14 MB, from beyond
/// the caches), and each core brings its own. Where the halves meet depends only on the length,
/// so the result does not depend on the thread count.
fn axpy_scale_dot_halves(
    alpha: f64,
    u: &[f64],
    d: &mut [f64],
    mask: &[f64],
    scale: f64,
    next: &[f64],
) -> f64 {
    let n = d.len();
    if n < SPLIT_LEN {
        return axpy_scale_dot(alpha, u, d, mask, scale, next);
    }
    let mid = n / 8 * 4;
    let (d0, d1) = d.split_at_mut(mid);
    let (a, b) = join(
        || axpy_scale_dot(alpha, &u[..mid], d0, &mask[..mid], scale, &next[..mid]),
        || axpy_scale_dot(alpha, &u[mid..], d1, &mask[mid..], scale, &next[mid..]),
    );
    a + b
}

/// d ← (d + α u on the free variables) · scale, then returns `next` · d, in one pass; the sum
/// is formed as `dot` forms it.
fn axpy_scale_dot(
    alpha: f64,
    u: &[f64],
    d: &mut [f64],
    mask: &[f64],
    scale: f64,
    next: &[f64],
) -> f64 {
    if scale == 1.0 {
        axpy_dot_with(alpha, u, d, mask, next, |v| v)
    } else {
        axpy_dot_with(alpha, u, d, mask, next, |v| v * scale)
    }
}

/// `axpy_scale_dot` with the scaling `f` (inlined, so each variant vectorises).
#[inline(always)]
fn axpy_dot_with(
    alpha: f64,
    u: &[f64],
    d: &mut [f64],
    mask: &[f64],
    next: &[f64],
    f: impl Fn(f64) -> f64,
) -> f64 {
    let n = d.len();
    let (u, mask, next) = (&u[..n], &mask[..n], &next[..n]);
    let mut acc = [0.0; 4];
    let mut dc = d.chunks_exact_mut(4);
    let (mut uc, mut mc, mut nc) = (
        u.chunks_exact(4),
        mask.chunks_exact(4),
        next.chunks_exact(4),
    );
    for (((dd, uu), mm), nn) in (&mut dc).zip(&mut uc).zip(&mut mc).zip(&mut nc) {
        for k in 0..4 {
            let dv = f(dd[k] + alpha * uu[k] * mm[k]);
            dd[k] = dv;
            acc[k] += nn[k] * dv;
        }
    }
    let mut tail = 0.0;
    for (((dv, uu), mm), nn) in dc
        .into_remainder()
        .iter_mut()
        .zip(uc.remainder())
        .zip(mc.remainder())
        .zip(nc.remainder())
    {
        *dv = f(*dv + alpha * uu * mm);
        tail += nn * *dv;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// Clamps `x` into the box [lower, upper].
pub(crate) fn project(x: &mut [f64], lower: &[f64], upper: &[f64]) {
    for i in 0..x.len() {
        x[i] = x[i].clamp(lower[i], upper[i]);
    }
}

/// Σ a_i b_i over the free variables (`mask` 1 for free, 0 for fixed), in four interleaved
/// partial sums so that the loop vectorises; the order is fixed, so the result does not depend
/// on anything but the inputs.
fn dot_free(a: &[f64], b: &[f64], mask: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (ca, cb, cm) = (a.chunks_exact(4), b.chunks_exact(4), mask.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .zip(cm.remainder())
        .map(|((x, y), m)| x * y * m)
        .sum();
    for ((x, y), m) in ca.zip(cb).zip(cm) {
        for k in 0..4 {
            acc[k] += x[k] * y[k] * m[k];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    /// Rosenbrock from `x`, nothing observed, never interrupted.
    fn minimize_rosenbrock(
        x: &mut [f64],
        lo: &[f64],
        hi: &[f64],
        s: &LbfgsbSettings,
    ) -> LbfgsbReport {
        minimize(
            x,
            lo,
            hi,
            s,
            rosenbrock,
            |_, _| ControlFlow::Continue(()),
            || false,
        )
    }

    fn rosenbrock(x: &[f64], g: &mut [f64]) -> f64 {
        let mut f = 0.0;
        g.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..x.len() - 1 {
            let (a, b) = (1.0 - x[i], x[i + 1] - x[i] * x[i]);
            f += a * a + 100.0 * b * b;
            g[i] += -2.0 * a - 400.0 * x[i] * b;
            g[i + 1] += 200.0 * b;
        }
        f
    }

    /// y += α x on the free variables (a fixed one gains α x_i · 0 = 0).
    fn axpy_free(alpha: f64, x: &[f64], y: &mut [f64], mask: &[f64]) {
        for ((y, x), m) in y.iter_mut().zip(x).zip(mask) {
            *y += alpha * x * m;
        }
    }

    /// The two-loop recursion written out pass by pass, as the textbook has it.
    fn two_loop_plain(s: &[Vec<f64>], y: &[Vec<f64>], rho: &[f64], mask: &[f64], d: &mut [f64]) {
        let k = s.len();
        let mut alpha = vec![0.0; k];
        for j in (0..k).rev() {
            alpha[j] = rho[j] * dot_free(&s[j], d, mask);
            axpy_free(-alpha[j], &y[j], d, mask);
        }
        if k > 0 {
            let gamma = dot_free(&s[k - 1], &y[k - 1], mask)
                / dot_free(&y[k - 1], &y[k - 1], mask).max(f64::MIN_POSITIVE);
            if gamma.is_finite() && gamma > 0.0 {
                d.iter_mut().for_each(|v| *v *= gamma);
            }
        }
        for j in 0..k {
            let b = rho[j] * dot_free(&y[j], d, mask);
            axpy_free(alpha[j] - b, &s[j], d, mask);
        }
    }

    #[test]
    fn masked_products_count_only_the_free_variables() {
        // Lengths around the four-wide chunks, fixed entries holding large values.
        for n in [0, 1, 3, 4, 5, 9, 17] {
            let a: Vec<f64> = (0..n).map(|i| 0.5 + i as f64).collect();
            let b: Vec<f64> = (0..n).map(|i| 2.0 - 0.25 * i as f64).collect();
            let mask: Vec<f64> = (0..n).map(|i| if i % 3 == 1 { 0.0 } else { 1.0 }).collect();
            let mut big = a.clone();
            for i in (0..n).filter(|i| i % 3 == 1) {
                big[i] = 1e12;
            }
            let want: f64 = (0..n).filter(|i| i % 3 != 1).map(|i| a[i] * b[i]).sum();
            assert!((dot_free(&big, &b, &mask) - want).abs() < 1e-9 * (1.0 + want.abs()));
        }
    }

    #[test]
    fn the_fused_two_loop_is_the_plain_one_to_the_last_bit() {
        let mut rng = crate::rng::SplitMix64::new(7);
        // Lengths around the four-wide chunks; 0 to 5 pairs; some variables fixed.
        for n in [1, 3, 4, 5, 9, 17, 64] {
            for k in 0..6 {
                let mut vecs = || -> Vec<Vec<f64>> {
                    (0..k)
                        .map(|_| (0..n).map(|_| rng.normal()).collect())
                        .collect()
                };
                let (s, y) = (vecs(), vecs());
                let rho: Vec<f64> = (0..k).map(|j| 1.0 / (1.0 + j as f64)).collect();
                let mask: Vec<f64> = (0..n).map(|i| if i % 3 == 1 { 0.0 } else { 1.0 }).collect();
                let d0: Vec<f64> = (0..n).map(|i| -(i as f64 - 2.5) * mask[i]).collect();
                let (mut want, mut got) = (d0.clone(), d0.clone());
                two_loop_plain(&s, &y, &rho, &mask, &mut want);
                two_loop(&s, &y, &rho, &mask, &mut vec![0.0; k], &mut got);
                for i in 0..n {
                    assert_eq!(got[i].to_bits(), want[i].to_bits(), "n {n} k {k} entry {i}");
                }
                for i in (0..n).filter(|i| i % 3 == 1) {
                    assert_eq!(got[i], 0.0, "a fixed variable moved");
                }
            }
        }
    }

    #[test]
    fn the_two_loop_over_halves_is_the_plain_one_and_the_same_on_any_thread_count() {
        let mut rng = crate::rng::SplitMix64::new(11);
        // Long enough to be split, of a length that is not a multiple of the four-wide chunks.
        let (n, k) = (SPLIT_LEN + 7, 5);
        let mut vecs = || -> Vec<Vec<f64>> {
            (0..k)
                .map(|_| (0..n).map(|_| rng.normal()).collect())
                .collect()
        };
        let (s, y) = (vecs(), vecs());
        let rho: Vec<f64> = (0..k).map(|j| 1.0 / (n as f64 + j as f64)).collect();
        let mask: Vec<f64> = (0..n).map(|i| if i % 5 == 2 { 0.0 } else { 1.0 }).collect();
        let d0: Vec<f64> = (0..n).map(|i| (i as f64).sin() * mask[i]).collect();
        let mut want = d0.clone();
        two_loop_plain(&s, &y, &rho, &mask, &mut want);
        let run = || {
            let mut d = d0.clone();
            two_loop(&s, &y, &rho, &mask, &mut vec![0.0; k], &mut d);
            d
        };
        let got = run();
        let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..n {
            assert!(
                (got[i] - want[i]).abs() <= 1e-12 * scale,
                "entry {i}: {} against {}",
                got[i],
                want[i]
            );
        }
        assert!(got.iter().zip(&mask).all(|(v, m)| *m == 1.0 || *v == 0.0));
        #[cfg(feature = "parallel")]
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let d = pool.install(run);
            assert!(
                d.iter().zip(&got).all(|(a, b)| a.to_bits() == b.to_bits()),
                "{threads} threads"
            );
        }
    }

    #[test]
    fn finds_the_unconstrained_rosenbrock_minimum() {
        let mut x = vec![-1.2, 1.0, -0.5, 0.8];
        let (lo, hi) = (vec![-5.0; 4], vec![5.0; 4]);
        let s = LbfgsbSettings {
            max_iterations: 500,
            ..Default::default()
        };
        let r = minimize_rosenbrock(&mut x, &lo, &hi, &s);
        assert_eq!(r.stop, Stop::Converged, "{r:?}");
        assert!(x.iter().all(|v| (v - 1.0).abs() < 1e-5), "{x:?}");
    }

    #[test]
    fn stops_on_an_active_bound_with_kkt_conditions() {
        // Minimum of Rosenbrock with x0 <= 0.5: x0 = 0.5 on the bound, x1 = 0.25.
        let mut x = vec![-1.0, 2.0];
        let (lo, hi) = (vec![-2.0, -2.0], vec![0.5, 2.0]);
        let s = LbfgsbSettings {
            max_iterations: 500,
            ..Default::default()
        };
        let r = minimize_rosenbrock(&mut x, &lo, &hi, &s);
        assert!(matches!(r.stop, Stop::Converged | Stop::Stalled), "{r:?}");
        assert!(
            (x[0] - 0.5).abs() < 1e-9 && (x[1] - 0.25).abs() < 1e-5,
            "{x:?}"
        );
        let mut g = [0.0; 2];
        rosenbrock(&x, &mut g);
        assert!(g[0] < 0.0, "the gradient pushes against the active bound");
    }

    #[test]
    fn observer_can_interrupt_and_nan_is_reported() {
        let mut x = vec![-1.2, 1.0];
        let (lo, hi) = (vec![-5.0; 2], vec![5.0; 2]);
        let r = minimize(
            &mut x,
            &lo,
            &hi,
            &LbfgsbSettings::default(),
            rosenbrock,
            |it, _| {
                if it >= 3 {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            },
            || false,
        );
        assert_eq!((r.stop, r.iterations), (Stop::Interrupted, 3));
        let mut x = vec![0.0];
        let r = minimize(
            &mut x,
            &[-1.0],
            &[1.0],
            &LbfgsbSettings::default(),
            |_, g| {
                g[0] = f64::NAN;
                1.0
            },
            |_, _| ControlFlow::Continue(()),
            || false,
        );
        assert_eq!(r.stop, Stop::NotFinite);
    }

    #[test]
    fn an_interrupt_stops_at_the_last_accepted_iterate_whatever_the_evaluation_did() {
        // The interrupt comes during evaluation `at`: the run stops right after it, in whatever
        // iteration's line search it is, leaving x at the last accepted iterate, whose cost the
        // report gives. An evaluation that gives up on seeing it (NaN, gradient unwritten) is not
        // used either: the run ends Interrupted, not NotFinite or Stalled. Interrupted in the
        // very first evaluation, it ends at the start with its cost unknown.
        let start = [-1.2, 1.0, -0.5, 0.8];
        let mut g = [0.0; 4];
        for (at, gives_up) in [(5, false), (7, true), (1, true)] {
            let (evaluations, stop) = (Cell::new(0usize), Cell::new(false));
            let mut x = start.to_vec();
            let (lo, hi) = (vec![-5.0; 4], vec![5.0; 4]);
            let r = minimize(
                &mut x,
                &lo,
                &hi,
                &LbfgsbSettings::default(),
                |x, g| {
                    evaluations.set(evaluations.get() + 1);
                    if evaluations.get() == at {
                        stop.set(true);
                        if gives_up {
                            return f64::NAN;
                        }
                    }
                    rosenbrock(x, g)
                },
                |_, _| ControlFlow::Continue(()),
                || stop.get(),
            );
            assert_eq!((r.stop, r.evaluations), (Stop::Interrupted, at), "{r:?}");
            if at == 1 {
                assert!(
                    x == start && r.cost.is_nan(),
                    "nothing was evaluated: {x:?} {r:?}"
                );
            } else {
                assert_eq!(
                    rosenbrock(&x, &mut g),
                    r.cost,
                    "x is the iterate the report's cost is of"
                );
                assert!(r.cost < rosenbrock(&start, &mut g), "it had made progress");
            }
        }
    }
}
