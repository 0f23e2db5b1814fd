//! Non-negative least squares on the normal equations (Lawson & Hanson's active-set method in
//! Bro & de Jong's "fast NNLS" form): minimise ½ xᵀ G x − hᵀ x subject to x ≥ 0, with G symmetric
//! positive definite (n × n). The contact-force solve uses it with x = friction-pyramid
//! coefficients, so that every force pushes and stays inside its cone by construction.

/// Reusable buffers for problems of up to `capacity` variables (no allocation per solve).
#[derive(Clone, Debug)]
pub struct NnlsWorkspace {
    passive: Vec<bool>,
    /// The passive set in the order its variables entered it (the factor's row order).
    idx: Vec<usize>,
    /// Lower Cholesky factor of G restricted to `idx`, row-major with row stride `capacity`.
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

    /// Row `a` of the factor from rows 0..a (the variable `idx[a]` joining the passive set:
    /// O(a²), where factoring anew costs O(a³)); false when G is not positive definite there.
    fn factor_row(&mut self, g: &[f64], n: usize, a: usize) -> bool {
        let stride = self.passive.len();
        let (done, row) = self.chol.split_at_mut(a * stride);
        let row = &mut row[..=a];
        let ia = self.idx[a];
        for b in 0..a {
            let lb = &done[b * stride..b * stride + b];
            let sum =
                g[ia * n + self.idx[b]] - row[..b].iter().zip(lb).map(|(x, y)| x * y).sum::<f64>();
            row[b] = sum / done[b * stride + b];
        }
        let sum = g[ia * n + ia] - row[..a].iter().map(|x| x * x).sum::<f64>();
        if sum <= 0.0 || !sum.is_finite() {
            return false;
        }
        row[a] = sum.sqrt();
        true
    }

    /// Solves G_PP s = h_P with the factor: s in `s[..|P|]`, in the order of `idx`.
    fn solve(&mut self, h: &[f64]) {
        let (stride, p) = (self.passive.len(), self.idx.len());
        let l = &self.chol;
        for a in 0..p {
            let row = &l[a * stride..a * stride + a];
            let sum = h[self.idx[a]] - row.iter().zip(&self.rhs).map(|(x, y)| x * y).sum::<f64>();
            self.rhs[a] = sum / l[a * stride + a];
        }
        for a in (0..p).rev() {
            let mut sum = self.rhs[a];
            for k in a + 1..p {
                sum -= l[k * stride + a] * self.s[k];
            }
            self.s[a] = sum / l[a * stride + a];
        }
    }
}

/// Solves min ½ xᵀ G x − hᵀ x, x ≥ 0. `g` is row-major n × n (symmetric positive definite),
/// `h` and `x` have length n; `x` receives the solution. Returns the number of active-set changes,
/// or `None` when G is not positive definite on the passive set or the iteration limit (3n) was
/// reached (x then holds the best feasible point found).
///
/// The Cholesky factor of G on the passive set is kept between steps: a variable entering it
/// adds one row (O(p²)); only a step back that frees variables factors again. The contact-force
/// solve of a crawl frame (four limbs in contact, 64 pyramid coefficients) took 1 ms factoring
/// anew at every step.
pub fn nnls_gram(g: &[f64], h: &[f64], x: &mut [f64], ws: &mut NnlsWorkspace) -> Option<usize> {
    let n = h.len();
    debug_assert!(g.len() == n * n && x.len() == n);
    ws.ensure(n);
    let scale = h.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    let tol = 1e-12 * scale * (n as f64);
    x.iter_mut().for_each(|v| *v = 0.0);
    ws.passive[..n].iter_mut().for_each(|p| *p = false);
    ws.idx.clear();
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
        ws.idx.push(j);
        changes += 1;
        if !ws.factor_row(g, n, ws.idx.len() - 1) {
            return None;
        }
        // Inner loop: solve on the passive set, step back to feasibility when needed.
        for _ in 0..=n {
            ws.solve(h);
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
            // Factor again from the first row that moved: the rows before it are those of the
            // same leading variables.
            let passive = &ws.passive;
            if let Some(first) = ws.idx.iter().position(|&i| !passive[i]) {
                ws.idx.retain(|&i| passive[i]);
                for a in first..ws.idx.len() {
                    if !ws.factor_row(g, n, a) {
                        return None;
                    }
                }
            }
        }
    }
    None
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
            ws.idx.clear();
            ws.idx.extend((0..n).filter(|&i| ws.passive[i]));
            assert!((0..ws.idx.len()).all(|a| ws.factor_row(g, n, a)));
            ws.solve(h);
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

    /// G = AᵀA + ridge·I and h = Aᵀb for a random `rows` × n matrix A and b of scale `b_scale`.
    fn normal_equations(
        rng: &mut Rng,
        n: usize,
        rows: usize,
        b_scale: f64,
        ridge: f64,
    ) -> (Vec<f64>, Vec<f64>) {
        let a: Vec<f64> = (0..rows * n).map(|_| rng.normal()).collect();
        let b: Vec<f64> = (0..rows).map(|_| b_scale * rng.normal()).collect();
        let mut g = vec![0.0; n * n];
        let mut h = vec![0.0; n];
        for i in 0..n {
            for j in 0..n {
                g[i * n + j] = (0..rows).map(|r| a[r * n + i] * a[r * n + j]).sum::<f64>();
            }
            g[i * n + i] += ridge;
            h[i] = (0..rows).map(|r| a[r * n + i] * b[r]).sum();
        }
        (g, h)
    }

    #[test]
    fn matches_brute_force_and_kkt() {
        let mut rng = Rng::new(7);
        for trial in 0..200 {
            let n = 1 + trial % 7;
            let (g, h) = normal_equations(&mut rng, n, n + 2, 1.0, 1e-6);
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
    fn large_problems_meet_the_optimality_conditions() {
        // Sizes of the contact-force solves (up to 16 points × 4 pyramid edges), where the
        // passive set grows and shrinks many times: the kept factor must stay the one of the
        // current set (KKT conditions are sufficient for this convex problem).
        let mut rng = Rng::new(11);
        let mut ws = NnlsWorkspace::new(4);
        for trial in 0..40 {
            let n = 16 + trial;
            let (g, h) = normal_equations(&mut rng, n, 6 + trial % 12, 5.0, 1e-3);
            let mut x = vec![0.0; n];
            let changes = nnls_gram(&g, &h, &mut x, &mut ws).expect("solves");
            assert!(changes >= 2, "trial {trial}");
            for i in 0..n {
                let w = h[i] - (0..n).map(|j| g[i * n + j] * x[j]).sum::<f64>();
                assert!(x[i] >= 0.0, "trial {trial}: x[{i}] = {}", x[i]);
                assert!(w <= 1e-7, "trial {trial}: dual {w} at {i}");
                assert!(
                    (x[i] * w).abs() < 1e-7,
                    "trial {trial}: complementarity at {i}"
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
