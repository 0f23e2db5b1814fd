//! A trajectory of keyframes joined by cubic Hermite curves (the paper's Sec. 3.1 representation).
//!
//! Keyframe `i` holds a time `t_i` (s), a configuration `q_i` (nv) and a velocity `qd_i` (nv, per
//! second). Between two keyframes every coordinate is the cubic Hermite polynomial through the two
//! positions and velocities, so positions and velocities are continuous (C¹) and a keyframe only
//! influences the two intervals next to it — the local support the optimisers exploit.

use crate::{Error, Result};

/// Keyframes of a trajectory. Invariants (checked by `new`): at least two keyframes, strictly
/// increasing finite times, every row of length `nv`, all values finite.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Trajectory {
    /// Degrees of freedom per keyframe.
    pub nv: usize,
    /// Keyframe times (s), strictly increasing; length l.
    pub times: Vec<f64>,
    /// Keyframe configurations, row-major (l × nv).
    pub q: Vec<f64>,
    /// Keyframe velocities, row-major (l × nv), units of q per second.
    pub qd: Vec<f64>,
}

/// One sampled state: q, q-dot and q-double-dot (each nv) at time `t`.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// Configuration (nv).
    pub q: Vec<f64>,
    /// Velocity (nv), per second.
    pub qd: Vec<f64>,
    /// Acceleration (nv), per second squared.
    pub qdd: Vec<f64>,
}

/// Cubic Hermite basis at s in [0, 1] for an interval of length `h`: weights of
/// (p0, v0, p1, v1) for the position, velocity and acceleration.
#[derive(Clone, Copy, Debug)]
pub struct HermiteWeights {
    pub pos: [f64; 4],
    pub vel: [f64; 4],
    pub acc: [f64; 4],
}

impl HermiteWeights {
    /// Weights at normalised time `s` in an interval of duration `h` (s).
    pub fn at(s: f64, h: f64) -> HermiteWeights {
        let (s2, s3) = (s * s, s * s * s);
        HermiteWeights {
            pos: [
                2.0 * s3 - 3.0 * s2 + 1.0,
                (s3 - 2.0 * s2 + s) * h,
                -2.0 * s3 + 3.0 * s2,
                (s3 - s2) * h,
            ],
            vel: [
                (6.0 * s2 - 6.0 * s) / h,
                3.0 * s2 - 4.0 * s + 1.0,
                (-6.0 * s2 + 6.0 * s) / h,
                3.0 * s2 - 2.0 * s,
            ],
            acc: [
                (12.0 * s - 6.0) / (h * h),
                (6.0 * s - 4.0) / h,
                (-12.0 * s + 6.0) / (h * h),
                (6.0 * s - 2.0) / h,
            ],
        }
    }
}

impl Trajectory {
    /// A trajectory from keyframe times and row-major q and qd (l × nv each).
    pub fn new(nv: usize, times: Vec<f64>, q: Vec<f64>, qd: Vec<f64>) -> Result<Trajectory> {
        let err = |m: String| Error::new("trajectory", "", m);
        let l = times.len();
        if l < 2 {
            return Err(err(format!("needs at least 2 keyframes, got {l}")));
        }
        if q.len() != l * nv || qd.len() != l * nv {
            return Err(err(format!(
                "expected {l} × {nv} values for q and q-dot, got {} and {}",
                q.len(),
                qd.len()
            )));
        }
        for (i, w) in times.windows(2).enumerate() {
            if w[1] <= w[0]
                || w[0].is_nan()
                || w[1].is_nan()
                || w[0].is_infinite()
                || w[1].is_infinite()
            {
                return Err(Error::new(
                    "trajectory",
                    format!("keyframe {}", i + 1),
                    format!("times must increase strictly, got {} then {}", w[0], w[1]),
                ));
            }
        }
        if let Some(k) = q.iter().chain(qd.iter()).position(|x| !x.is_finite()) {
            let row = (k % (l * nv)) / nv.max(1);
            return Err(Error::new(
                "trajectory",
                format!("keyframe {row}"),
                "a value is NaN or infinite",
            ));
        }
        Ok(Trajectory { nv, times, q, qd })
    }

    /// Number of keyframes.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Always false: a trajectory has at least two keyframes.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Start and end time (s).
    pub fn span(&self) -> (f64, f64) {
        (self.times[0], self.times[self.times.len() - 1])
    }

    /// Configuration of keyframe `i` (nv).
    pub fn q_at(&self, i: usize) -> &[f64] {
        &self.q[i * self.nv..(i + 1) * self.nv]
    }

    /// Velocity of keyframe `i` (nv).
    pub fn qd_at(&self, i: usize) -> &[f64] {
        &self.qd[i * self.nv..(i + 1) * self.nv]
    }

    /// The interval index k (keyframes k and k+1) holding time `t` (clamped to the span) and the
    /// normalised time s in [0, 1] within it.
    pub fn locate(&self, t: f64) -> (usize, f64) {
        let (t0, t1) = self.span();
        let t = t.clamp(t0, t1);
        let k = match self.times.binary_search_by(|x| x.total_cmp(&t)) {
            Ok(i) => i.min(self.len() - 2),
            Err(i) => i.saturating_sub(1).min(self.len() - 2),
        };
        let h = self.times[k + 1] - self.times[k];
        (k, ((t - self.times[k]) / h).clamp(0.0, 1.0))
    }

    /// Evaluates q, q-dot and q-double-dot at time `t` into the given buffers (each nv).
    pub fn eval_into(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        let (k, s) = self.locate(t);
        self.eval_in(k, s, q, qd, qdd);
    }

    /// Evaluates q, q-dot and q-double-dot at normalised time `s` in [0, 1] of interval `k`
    /// (keyframes k and k+1) into the given buffers (each nv). At s = 1 this is interval k's
    /// end, whose acceleration differs from interval k+1's start (a cubic Hermite spline's
    /// second derivative jumps at the keyframes).
    pub fn eval_in(&self, k: usize, s: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        let h = self.times[k + 1] - self.times[k];
        let w = HermiteWeights::at(s, h);
        let (p0, v0, p1, v1) = (
            self.q_at(k),
            self.qd_at(k),
            self.q_at(k + 1),
            self.qd_at(k + 1),
        );
        for j in 0..self.nv {
            let c = [p0[j], v0[j], p1[j], v1[j]];
            let dot = |w: &[f64; 4]| w[0] * c[0] + w[1] * c[1] + w[2] * c[2] + w[3] * c[3];
            q[j] = dot(&w.pos);
            qd[j] = dot(&w.vel);
            qdd[j] = dot(&w.acc);
        }
    }

    /// The state at time `t` (allocates; use `eval_into` in loops).
    pub fn eval(&self, t: f64) -> Sample {
        let mut s = Sample {
            t,
            q: vec![0.0; self.nv],
            qd: vec![0.0; self.nv],
            qdd: vec![0.0; self.nv],
        };
        self.eval_into(t, &mut s.q, &mut s.qd, &mut s.qdd);
        s
    }

    /// Sample times of `frames` output frames spread uniformly over the span (first and last
    /// included). `frames` >= 2.
    pub fn frame_times(&self, frames: usize) -> Vec<f64> {
        let (t0, t1) = self.span();
        let n = frames.max(2);
        (0..n)
            .map(|i| t0 + (t1 - t0) * i as f64 / (n - 1) as f64)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn traj() -> Trajectory {
        // Two coordinates, three keyframes with uneven spacing.
        Trajectory::new(
            2,
            vec![0.0, 0.4, 1.0],
            vec![0.0, 1.0, 0.5, -1.0, 2.0, 0.0],
            vec![0.0, 0.3, 1.5, 0.0, -2.0, 1.0],
        )
        .unwrap()
    }

    #[test]
    fn interpolates_keyframes_exactly() {
        let tr = traj();
        for i in 0..3 {
            let s = tr.eval(tr.times[i]);
            for j in 0..2 {
                assert!((s.q[j] - tr.q_at(i)[j]).abs() < 1e-12);
                assert!((s.qd[j] - tr.qd_at(i)[j]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn velocity_and_acceleration_are_derivatives() {
        let tr = traj();
        let h = 1e-6;
        for &t in &[0.1, 0.3, 0.55, 0.9] {
            let (a, b, c) = (tr.eval(t - h), tr.eval(t), tr.eval(t + h));
            for j in 0..2 {
                let vd = (c.q[j] - a.q[j]) / (2.0 * h);
                let ad = (c.qd[j] - a.qd[j]) / (2.0 * h);
                assert!(
                    (vd - b.qd[j]).abs() < 1e-6,
                    "velocity at {t}: {vd} vs {}",
                    b.qd[j]
                );
                assert!(
                    (ad - b.qdd[j]).abs() < 1e-5,
                    "acceleration at {t}: {ad} vs {}",
                    b.qdd[j]
                );
            }
        }
    }

    #[test]
    fn the_end_of_an_interval_has_its_own_acceleration() {
        // At keyframe 1, interval 0's end and interval 1's start share q and q̇ but not q̈;
        // eval_in(0, 1.0) is the left limit, eval at the keyframe's time the right one.
        let tr = traj();
        let (mut q, mut qd, mut qdd) = (vec![0.0; 2], vec![0.0; 2], vec![0.0; 2]);
        tr.eval_in(0, 1.0, &mut q, &mut qd, &mut qdd);
        let (left, right) = (tr.eval(0.4 - 1e-9), tr.eval(0.4));
        for j in 0..2 {
            assert!((q[j] - right.q[j]).abs() < 1e-12 && (qd[j] - right.qd[j]).abs() < 1e-12);
            assert!(
                (qdd[j] - left.qdd[j]).abs() < 1e-6,
                "{} vs {}",
                qdd[j],
                left.qdd[j]
            );
        }
        assert!((0..2).any(|j| (qdd[j] - right.qdd[j]).abs() > 0.1));
    }

    #[test]
    fn rejects_bad_input() {
        assert!(Trajectory::new(1, vec![0.0], vec![0.0], vec![0.0]).is_err());
        assert!(Trajectory::new(1, vec![0.0, 0.0], vec![0.0; 2], vec![0.0; 2]).is_err());
        assert!(Trajectory::new(1, vec![0.0, 1.0], vec![0.0, f64::NAN], vec![0.0; 2]).is_err());
        let e = Trajectory::new(2, vec![0.0, 1.0], vec![0.0; 3], vec![0.0; 4]).unwrap_err();
        assert!(e.message.contains("2 × 2"), "{e}");
    }
}
