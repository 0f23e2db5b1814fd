//! Which keyframe values an optimiser may change, and the map between its flat variable vector
//! and the trajectory.
//!
//! Every keyframe i holds q_i and q̇_i (nv each). A `KeyframeVars` selects a subset of those
//! 2·l·nv numbers as variables (phase 2: the free-limb joints of interior keyframes; phase 3:
//! all). Sample costs are written in terms of q(t), q̇(t), q̈(t); since those are the Hermite
//! combinations of the two neighbouring keyframes, a sample's gradient reaches only the
//! variables of keyframes k and k+1 — the local support the paper exploits in its Sec. 4.4.

use crate::trajectory::{HermiteWeights, Trajectory};

/// Slot of a keyframe value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Slot {
    /// Position q_i.
    Position,
    /// Velocity q̇_i.
    Velocity,
}

/// The variables of an optimisation over a trajectory's keyframes.
#[derive(Clone, Debug)]
pub struct KeyframeVars {
    /// Degrees of freedom per keyframe.
    pub nv: usize,
    /// Keyframes.
    pub l: usize,
    /// Variable index of (keyframe i, slot, coordinate c) at `[(2 i + slot) nv + c]`, or
    /// `usize::MAX` when that value is fixed.
    index: Vec<usize>,
    /// (keyframe, slot, coordinate) of each variable.
    pub owners: Vec<(usize, Slot, usize)>,
    /// Index of the first variable of each keyframe (l + 1 entries; variables are
    /// keyframe-major, so keyframe i owns `first[i]..first[i + 1]`).
    first: Vec<usize>,
}

const FIXED: usize = usize::MAX;

impl KeyframeVars {
    /// Variables where `is_var(keyframe, slot, coordinate)` is true, in keyframe-major order.
    pub fn new(nv: usize, l: usize, mut is_var: impl FnMut(usize, Slot, usize) -> bool) -> Self {
        let mut index = vec![FIXED; 2 * l * nv];
        let mut owners = vec![];
        let mut first = Vec::with_capacity(l + 1);
        for i in 0..l {
            first.push(owners.len());
            for (s, slot) in [Slot::Position, Slot::Velocity].into_iter().enumerate() {
                for c in 0..nv {
                    if is_var(i, slot, c) {
                        index[(2 * i + s) * nv + c] = owners.len();
                        owners.push((i, slot, c));
                    }
                }
            }
        }
        first.push(owners.len());
        KeyframeVars {
            nv,
            l,
            index,
            owners,
            first,
        }
    }

    /// Number of variables.
    pub fn len(&self) -> usize {
        self.owners.len()
    }

    /// True when nothing is variable.
    pub fn is_empty(&self) -> bool {
        self.owners.is_empty()
    }

    /// Variable index of a keyframe value, if it is a variable.
    pub fn var(&self, keyframe: usize, slot: Slot, c: usize) -> Option<usize> {
        let s = matches!(slot, Slot::Velocity) as usize;
        let v = self.index[(2 * keyframe + s) * self.nv + c];
        (v != FIXED).then_some(v)
    }

    /// The variable vector read from a trajectory.
    pub fn gather(&self, traj: &Trajectory) -> Vec<f64> {
        self.owners
            .iter()
            .map(|&(i, slot, c)| match slot {
                Slot::Position => traj.q[i * self.nv + c],
                Slot::Velocity => traj.qd[i * self.nv + c],
            })
            .collect()
    }

    /// Writes the variable vector `x` into `traj` (fixed values are left as they are).
    pub fn scatter(&self, x: &[f64], traj: &mut Trajectory) {
        for (v, &(i, slot, c)) in self.owners.iter().enumerate() {
            match slot {
                Slot::Position => traj.q[i * self.nv + c] = x[v],
                Slot::Velocity => traj.qd[i * self.nv + c] = x[v],
            }
        }
    }

    /// Writes only the variables of keyframes `from..=to` into `traj`.
    pub fn scatter_keyframes(&self, x: &[f64], traj: &mut Trajectory, from: usize, to: usize) {
        for v in self.first[from]..self.first[(to + 1).min(self.l)] {
            let (i, slot, c) = self.owners[v];
            match slot {
                Slot::Position => traj.q[i * self.nv + c] = x[v],
                Slot::Velocity => traj.qd[i * self.nv + c] = x[v],
            }
        }
    }

    /// Adds a sample's gradient to the variable gradient `grad`: the sample lies in interval k
    /// with Hermite weights `w`, and `g_q`, `g_qd`, `g_qdd` (nv each) are the cost's gradients
    /// with respect to q(t), q̇(t), q̈(t).
    pub fn add_sample_gradient(
        &self,
        k: usize,
        w: &HermiteWeights,
        g_q: &[f64],
        g_qd: &[f64],
        g_qdd: &[f64],
        grad: &mut [f64],
    ) {
        let slots = [
            (k, Slot::Position, 0),
            (k, Slot::Velocity, 1),
            (k + 1, Slot::Position, 2),
            (k + 1, Slot::Velocity, 3),
        ];
        for (key, slot, wi) in slots {
            let (a, b, c) = (w.pos[wi], w.vel[wi], w.acc[wi]);
            for j in 0..self.nv {
                if let Some(v) = self.var(key, slot, j) {
                    grad[v] += a * g_q[j] + b * g_qd[j] + c * g_qdd[j];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_gradient_matches_finite_differences() {
        // Cost of one sample: Σ_j (α q_j + β q̇_j + γ q̈_j)² at t = 0.37 s.
        let tr = Trajectory::new(
            2,
            vec![0.0, 0.3, 0.8],
            vec![0.1, 0.2, 0.5, -0.4, 0.9, 0.3],
            vec![0.0, 1.0, -0.5, 0.2, 0.0, 0.0],
        )
        .unwrap();
        let vars = KeyframeVars::new(2, 3, |i, _, _| i > 0);
        let t = 0.37;
        let cost = |tr: &Trajectory| {
            let s = tr.eval(t);
            (0..2)
                .map(|j| (0.7 * s.q[j] - 0.2 * s.qd[j] + 0.05 * s.qdd[j]).powi(2))
                .sum::<f64>()
        };
        let s = tr.eval(t);
        let e: Vec<f64> = (0..2)
            .map(|j| 2.0 * (0.7 * s.q[j] - 0.2 * s.qd[j] + 0.05 * s.qdd[j]))
            .collect();
        let (gq, gqd, gqdd): (Vec<f64>, Vec<f64>, Vec<f64>) = (
            e.iter().map(|x| 0.7 * x).collect(),
            e.iter().map(|x| -0.2 * x).collect(),
            e.iter().map(|x| 0.05 * x).collect(),
        );
        let (k, sn) = tr.locate(t);
        let w = HermiteWeights::at(sn, tr.times[k + 1] - tr.times[k]);
        let mut grad = vec![0.0; vars.len()];
        vars.add_sample_gradient(k, &w, &gq, &gqd, &gqdd, &mut grad);
        let x0 = vars.gather(&tr);
        for v in 0..vars.len() {
            let mut x = x0.clone();
            let mut trp = tr.clone();
            x[v] += 1e-6;
            vars.scatter(&x, &mut trp);
            let cp = cost(&trp);
            x[v] -= 2e-6;
            vars.scatter(&x, &mut trp);
            let cm = cost(&trp);
            let fd = (cp - cm) / 2e-6;
            assert!(
                (fd - grad[v]).abs() < 1e-6 * (1.0 + fd.abs()),
                "variable {v}: {fd} vs {}",
                grad[v]
            );
        }
        assert_eq!(vars.len(), 8);
        assert_eq!(vars.var(0, Slot::Position, 0), None);
    }
}
