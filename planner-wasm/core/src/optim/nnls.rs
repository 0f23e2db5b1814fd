//! Non-negative least squares on the normal equations (Lawson & Hanson's active-set method in
//! Bro & de Jong's "fast NNLS" form): minimise ½ xᵀ G x − hᵀ x subject to x ≥ 0, with G symmetric
//! positive definite (n × n). The contact-force solve uses it with x = friction-pyramid
//! coefficients, so that every force pushes and stays inside its cone by construction.

/// Reusable buffers for problems of up to `capacity` variables (no allocation per solve).
#[derive(Clone, Debug)]
pub struct NnlsWorkspace {
    passive: Vec<bool>,
    idx: Vec<usize>,
    chol: Vec<f64>,
    s: Vec<f64>,
    rhs: Vec<f64>,
    w: Vec<f64>,
}

impl NnlsWorkspace {
    /// Buffers for up to `capacity` variables.
    pub fn new(capacity: usize) -> Self {
        NnlsWorkspace {
            passive: vec![false; capacity],
            idx: Vec::with_capacity(capacity),
            chol: vec![0.0; capacity * capacity],
            s: vec![0.0; capacity],
            rhs: vec![0.0; capacity],
            w: vec![0.0; capacity],
        }
    }

    fn ensure(&mut self, n: usize) {
        if self.passive.len() < n {
            *self = NnlsWorkspace::new(n);
        }
    }
}

/// Solves min ½ xᵀ G x − hᵀ x, x ≥ 0. `g` is row-major n × n (symmetric positive definite),
/// `h` and `x` have length n; `x` receives the solution. Returns the number of active-set changes,
/// or `None` when G is not positive definite on the passive set or the iteration limit (3n) was
/// reached (x then holds the best feasible point found).
pub fn nnls_gram(g: &[f64], h: &[f64], x: &mut [f64], ws: &mut NnlsWorkspace) -> Option<usize> {
    let n = h.len();
    debug_assert!(g.len() == n * n && x.len() == n);
    ws.ensure(n);
    let scale = h.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    let tol = 1e-12 * scale * (n as f64);
    x.iter_mut().for_each(|v| *v = 0.0);
    ws.passive[..n].iter_mut().for_each(|p| *p = false);
    let mut changes = 0;
    let max_outer = 3 * n + 1;
    for _ in 0..max_outer {
        // Dual w = h − G x; pick the most positive among the active (zero) set.
        let mut best = None;
        for i in 0..n {
            let gi = &g[i * n..(i + 1) * n];
            ws.w[i] = h[i] - gi.iter().zip(x.iter()).map(|(a, b)| a * b).sum::<f64>();
            if !ws.passive[i] && ws.w[i] > tol && best.is_none_or(|(_, v)| ws.w[i] > v) {
                best = Some((i, ws.w[i]));
            }
        }
        let Some((j, _)) = best else {
            return Some(changes);
        };
        ws.passive[j] = true;
        changes += 1;
        // Inner loop: solve on the passive set, step back to feasibility when needed.
        for _ in 0..=n {
            if !solve_passive(g, h, n, ws) {
                return None;
            }
            // Largest step towards s that keeps x >= 0, and the variable that blocks it.
            let mut alpha = 1.0f64;
            let mut blocking = None;
            for (k, &i) in ws.idx.iter().enumerate() {
                if ws.s[k] <= 0.0 {
                    let denom = x[i] - ws.s[k];
                    let a = if denom > 0.0 { x[i] / denom } else { 0.0 };
                    if blocking.is_none() || a < alpha {
                        alpha = a.min(1.0);
                        blocking = Some(i);
                    }
                }
            }
            let Some(blocked) = blocking else {
                for (k, &i) in ws.idx.iter().enumerate() {
                    x[i] = ws.s[k];
                }
                break;
            };
            for (k, &i) in ws.idx.iter().enumerate() {
                x[i] += alpha * (ws.s[k] - x[i]);
            }
            x[blocked] = 0.0;
            for i in 0..n {
                if ws.passive[i] && x[i] <= tol {
                    x[i] = 0.0;
                    ws.passive[i] = false;
                    changes += 1;
                }
            }
        }
    }
    None
}

/// Cholesky solve of G_PP s = h_P on the passive set; s in `ws.s[..|P|]`, indices in `ws.idx`.
fn solve_passive(g: &[f64], h: &[f64], n: usize, ws: &mut NnlsWorkspace) -> bool {
    ws.idx.clear();
    ws.idx.extend((0..n).filter(|&i| ws.passive[i]));
    let p = ws.idx.len();
    let l = &mut ws.chol;
    for a in 0..p {
        for b in 0..=a {
            let mut sum = g[ws.idx[a] * n + ws.idx[b]];
            for k in 0..b {
                sum -= l[a * p + k] * l[b * p + k];
            }
            if a == b {
                if sum <= 0.0 || !sum.is_finite() {
                    return false;
                }
                l[a * p + a] = sum.sqrt();
            } else {
                l[a * p + b] = sum / l[b * p + b];
            }
        }
    }
    for a in 0..p {
        let mut sum = h[ws.idx[a]];
        for k in 0..a {
            sum -= l[a * p + k] * ws.rhs[k];
        }
        ws.rhs[a] = sum / l[a * p + a];
    }
    for a in (0..p).rev() {
        let mut sum = ws.rhs[a];
        for k in a + 1..p {
            sum -= l[k * p + a] * ws.s[k];
        }
        ws.s[a] = sum / l[a * p + a];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64 as Rng;

    /// Brute force: the best of all 2ⁿ passive sets whose unconstrained solution is feasible.
    fn brute(g: &[f64], h: &[f64]) -> Vec<f64> {
        let n = h.len();
        let cost = |x: &[f64]| {
            let mut c = 0.0;
            for i in 0..n {
                c -= h[i] * x[i];
                for j in 0..n {
                    c += 0.5 * x[i] * g[i * n + j] * x[j];
                }
            }
            c
        };
        let mut best = (0.0, vec![0.0; n]);
        let mut ws = NnlsWorkspace::new(n);
        for mask in 1u32..(1 << n) {
            for i in 0..n {
                ws.passive[i] = mask & (1 << i) != 0;
            }
            assert!(solve_passive(g, h, n, &mut ws));
            if ws.s[..ws.idx.len()].iter().all(|v| *v >= 0.0) {
                let mut x = vec![0.0; n];
                for (k, &i) in ws.idx.iter().enumerate() {
                    x[i] = ws.s[k];
                }
                let c = cost(&x);
                if c < best.0 {
                    best = (c, x);
                }
            }
        }
        best.1
    }

    #[test]
    fn matches_brute_force_and_kkt() {
        let mut rng = Rng::new(7);
        for trial in 0..200 {
            let n = 1 + trial % 7;
            let rows = n + 2;
            let a: Vec<f64> = (0..rows * n).map(|_| rng.normal()).collect();
            let b: Vec<f64> = (0..rows).map(|_| rng.normal()).collect();
            let mut g = vec![0.0; n * n];
            let mut h = vec![0.0; n];
            for i in 0..n {
                for j in 0..n {
                    g[i * n + j] = (0..rows).map(|r| a[r * n + i] * a[r * n + j]).sum::<f64>();
                }
                g[i * n + i] += 1e-6;
                h[i] = (0..rows).map(|r| a[r * n + i] * b[r]).sum();
            }
            let mut x = vec![0.0; n];
            let mut ws = NnlsWorkspace::new(2);
            nnls_gram(&g, &h, &mut x, &mut ws).expect("solves");
            let expected = brute(&g, &h);
            for i in 0..n {
                assert!(
                    (x[i] - expected[i]).abs() < 1e-8,
                    "trial {trial}: {x:?} vs {expected:?}"
                );
                let w = h[i] - (0..n).map(|j| g[i * n + j] * x[j]).sum::<f64>();
                assert!(
                    x[i] >= 0.0 && w <= 1e-8 && (x[i] * w).abs() < 1e-8,
                    "KKT at {i}"
                );
            }
        }
    }

    #[test]
    fn reports_an_indefinite_matrix() {
        let g = [-1.0, 0.0, 0.0, 1.0];
        let mut x = [0.0; 2];
        assert_eq!(
            nnls_gram(&g, &[1.0, 1.0], &mut x, &mut NnlsWorkspace::new(2)),
            None
        );
    }
}
