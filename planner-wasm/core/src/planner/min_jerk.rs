//! Phase 1: minimum-jerk interpolation of the key poses (the paper's Sec. 4.1).
//!
//! Between key poses p_j and p_{j+1} (a segment of duration T_j) every coordinate follows the
//! quintic with given end positions and velocities and zero end accelerations. With zero key
//! velocities this is Flash & Hogan's minimum-jerk curve, as in the paper. `KeyVelocities::FreeLimbs`
//! goes beyond the paper (its Sec. 6.3 notes that free limbs stopping at every key pose look stiff):
//! coordinates that are marked free at a key pose pass through it with the central-difference
//! velocity (p_{j+1} − p_{j−1}) / (T_{j−1} + T_j) instead of stopping.
//!
//! The result is `m_j` keyframes inserted in segment j (with one `m` for all, as the paper,
//! l = n m + n − m keyframes in all; `inserted_keyframes` gives each segment as many as its
//! duration asks for), each with the quintic's position and velocity, joined by cubic Hermite
//! curves (`Trajectory`).

use crate::trajectory::Trajectory;
use crate::{Error, Result};

/// How fast the trajectory passes through the key poses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum KeyVelocities {
    /// Every coordinate stops at every key pose (the paper).
    #[default]
    Zero,
    /// Coordinates marked free at a key pose keep moving through it; the first and last pose
    /// are still at rest.
    FreeLimbs,
}

/// The quintic's position and s-derivative weights for (p0, T·v0, p1, T·v1) at s in [0, 1].
fn quintic(s: f64) -> ([f64; 4], [f64; 4]) {
    let (s2, s3, s4, s5) = (s * s, s * s * s, s * s * s * s, s * s * s * s * s);
    let pos = [
        1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5,
        s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5,
        10.0 * s3 - 15.0 * s4 + 6.0 * s5,
        -4.0 * s3 + 7.0 * s4 - 3.0 * s5,
    ];
    let der = [
        -30.0 * s2 + 60.0 * s3 - 30.0 * s4,
        1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4,
        30.0 * s2 - 60.0 * s3 + 30.0 * s4,
        -12.0 * s2 + 28.0 * s3 - 15.0 * s4,
    ];
    (pos, der)
}

/// Key poses and their timing, the input of phase 1.
#[derive(Clone, Debug)]
pub struct KeyPoses<'a> {
    /// Degrees of freedom.
    pub nv: usize,
    /// Key poses, row-major (n × nv), angles already unwrapped.
    pub poses: &'a [f64],
    /// Durations of the n − 1 segments (s), each > 0.
    pub durations: &'a [f64],
    /// Per key pose and coordinate (n × nv, row-major): true where the coordinate belongs to a
    /// limb without active contact at that pose. Only read with `KeyVelocities::FreeLimbs`.
    pub free: Option<&'a [bool]>,
}

/// Keyframes to insert in each segment of `durations` (s) so that keyframes are about
/// `spacing` (s) apart: round(T_j / spacing) − 1, at least 1 and at most 64. A long segment
/// beside short ones gets more (its motion as finely resolved as theirs), not the mean's count.
pub fn inserted_keyframes(durations: &[f64], spacing: f64) -> Vec<usize> {
    durations
        .iter()
        .map(|&d| {
            ((d / spacing.max(1e-3)).round() as usize)
                .saturating_sub(1)
                .clamp(1, 64)
        })
        .collect()
}

/// The keyframe index of each key pose when `inserted[j]` keyframes are inserted in segment j.
pub fn key_keyframes(inserted: &[usize]) -> Vec<usize> {
    std::iter::once(0)
        .chain(inserted.iter().scan(0, |k, &m| {
            *k += m + 1;
            Some(*k)
        }))
        .collect()
}

/// The minimum-jerk trajectory through `keys` with `m` keyframes inserted in every segment.
pub fn min_jerk(keys: &KeyPoses, m: usize, velocities: KeyVelocities) -> Result<Trajectory> {
    min_jerk_segments(keys, &vec![m; keys.durations.len()], velocities)
}

/// The minimum-jerk trajectory through `keys` with `inserted[j]` keyframes inserted in
/// segment j.
pub fn min_jerk_segments(
    keys: &KeyPoses,
    inserted: &[usize],
    velocities: KeyVelocities,
) -> Result<Trajectory> {
    let nv = keys.nv;
    let n = keys.poses.len().checked_div(nv).unwrap_or(0);
    let err = |loc: String, msg: String| Error::new("key poses", loc, msg);
    if n < 2 || keys.poses.len() != n * nv {
        return Err(err(
            String::new(),
            format!(
                "need at least 2 key poses of {nv} values, got {} values",
                keys.poses.len()
            ),
        ));
    }
    if keys.durations.len() != n - 1 {
        return Err(err(
            String::new(),
            format!(
                "{n} key poses need {} segment durations, got {}",
                n - 1,
                keys.durations.len()
            ),
        ));
    }
    if inserted.len() != n - 1 {
        return Err(err(
            String::new(),
            format!(
                "{} segments need as many inserted keyframe counts, got {}",
                n - 1,
                inserted.len()
            ),
        ));
    }
    for (j, &d) in keys.durations.iter().enumerate() {
        if d.is_nan() || d <= 0.0 || d.is_infinite() {
            return Err(err(
                format!("segment {j} (poses {j}–{})", j + 1),
                format!("duration must be positive, got {d}"),
            ));
        }
    }
    if let Some(i) = keys.poses.iter().position(|x| !x.is_finite()) {
        return Err(err(
            format!("pose {}", i / nv),
            format!("coordinate {} is NaN or infinite", i % nv),
        ));
    }
    let pose = |j: usize| &keys.poses[j * nv..(j + 1) * nv];

    // Velocity at each key pose.
    let mut key_v = vec![0.0; n * nv];
    if velocities == KeyVelocities::FreeLimbs {
        let free = keys.free.ok_or_else(|| {
            err(
                String::new(),
                "FreeLimbs needs the free-coordinate mask".into(),
            )
        })?;
        if free.len() != n * nv {
            return Err(err(
                String::new(),
                format!("free mask has {} entries, expected {}", free.len(), n * nv),
            ));
        }
        for j in 1..n - 1 {
            let dt = keys.durations[j - 1] + keys.durations[j];
            for c in 0..nv {
                if free[j * nv + c] {
                    key_v[j * nv + c] = (pose(j + 1)[c] - pose(j - 1)[c]) / dt;
                }
            }
        }
    }

    let l = inserted.iter().map(|m| m + 1).sum::<usize>() + 1;
    let (mut times, mut q, mut qd) = (
        Vec::with_capacity(l),
        Vec::with_capacity(l * nv),
        Vec::with_capacity(l * nv),
    );
    let mut t0 = 0.0;
    for j in 0..n - 1 {
        let big_t = keys.durations[j];
        let (p0, p1) = (pose(j), pose(j + 1));
        let (v0, v1) = (
            &key_v[j * nv..(j + 1) * nv],
            &key_v[(j + 1) * nv..(j + 2) * nv],
        );
        let m = inserted[j];
        let last = if j == n - 2 { m + 1 } else { m };
        for k in 0..=last {
            let s = k as f64 / (m + 1) as f64;
            let (w, dw) = quintic(s);
            times.push(t0 + s * big_t);
            for c in 0..nv {
                let coef = [p0[c], big_t * v0[c], p1[c], big_t * v1[c]];
                q.push(w.iter().zip(&coef).map(|(a, b)| a * b).sum());
                qd.push(dw.iter().zip(&coef).map(|(a, b)| a * b).sum::<f64>() / big_t);
            }
        }
        t0 += big_t;
    }
    debug_assert_eq!(times.len(), l);
    Trajectory::new(nv, times, q, qd)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_segment_gets_keyframes_as_its_duration_asks() {
        // 0.75 s at 0.15 s: 4 inserted (5 intervals); 3 s: 19; 0.1 s: still 1; 60 s: at most 64.
        let m = inserted_keyframes(&[0.75, 3.0, 0.1, 60.0], 0.15);
        assert_eq!(m, vec![4, 19, 1, 64]);
        assert_eq!(key_keyframes(&m), vec![0, 5, 25, 27, 92]);
        // Equal durations give the paper's l = n m + n − m keyframes (n = 4 poses, m = 3).
        assert_eq!(
            key_keyframes(&[3, 3, 3]).last().map(|k| k + 1),
            Some(4 * 3 + 4 - 3)
        );
    }

    #[test]
    fn keyframes_per_segment_pass_through_the_key_poses_at_their_times() {
        let poses = [0.0, 1.0, 3.0];
        let keys = KeyPoses {
            nv: 1,
            poses: &poses,
            durations: &[0.5, 2.0],
            free: None,
        };
        let inserted = inserted_keyframes(keys.durations, 0.25);
        assert_eq!(inserted, vec![1, 7]);
        let tr = min_jerk_segments(&keys, &inserted, KeyVelocities::Zero).unwrap();
        let kk = key_keyframes(&inserted);
        assert_eq!(tr.len(), kk[2] + 1);
        for (j, &k) in kk.iter().enumerate() {
            assert_eq!(tr.q_at(k), &[poses[j]]);
            assert_eq!(tr.qd_at(k), &[0.0]);
        }
        assert!((tr.times[kk[1]] - 0.5).abs() < 1e-12 && (tr.times[kk[2]] - 2.5).abs() < 1e-12);
        // Keyframes 0.25 s apart in both segments.
        for w in tr.times.windows(2) {
            assert!((w[1] - w[0] - 0.25).abs() < 1e-12, "{:?}", tr.times);
        }
        // The same curve as one uniform count where the counts agree.
        let uniform = min_jerk(&keys, 3, KeyVelocities::Zero).unwrap();
        let same = min_jerk_segments(&keys, &[3, 3], KeyVelocities::Zero).unwrap();
        assert_eq!((uniform.q, uniform.times), (same.q, same.times));
        let e = min_jerk_segments(&keys, &[3], KeyVelocities::Zero).unwrap_err();
        assert!(e.to_string().contains("inserted keyframe counts"), "{e}");
    }

    #[test]
    fn keyframe_count_and_boundary_conditions() {
        let poses = [0.0, 0.0, 1.0, 2.0, 3.0, -1.0];
        let keys = KeyPoses {
            nv: 2,
            poses: &poses,
            durations: &[1.0, 2.0],
            free: None,
        };
        let m = 4;
        let tr = min_jerk(&keys, m, KeyVelocities::Zero).unwrap();
        assert_eq!(tr.len(), 3 * m + 3 - m); // l = nm + n − m
        assert_eq!(tr.q_at(0), &[0.0, 0.0]);
        assert_eq!(tr.q_at(m + 1), &[1.0, 2.0]);
        assert_eq!(tr.q_at(tr.len() - 1), &[3.0, -1.0]);
        for i in [0, m + 1, tr.len() - 1] {
            assert!(
                tr.qd_at(i).iter().all(|v| v.abs() < 1e-12),
                "key pose {i} is at rest"
            );
        }
        assert!((tr.times[tr.len() - 1] - 3.0).abs() < 1e-12);
    }

    #[test]
    fn follows_the_minimum_jerk_profile() {
        // Flash & Hogan: x(s) = x0 + (x1 − x0)(10 s³ − 15 s⁴ + 6 s⁵); peak speed 1.875 (x1 − x0)/T.
        let poses = [0.0, 2.0];
        let keys = KeyPoses {
            nv: 1,
            poses: &poses,
            durations: &[0.5],
            free: None,
        };
        let tr = min_jerk(&keys, 9, KeyVelocities::Zero).unwrap();
        for i in 0..tr.len() {
            let s: f64 = i as f64 / 10.0;
            let x = 2.0 * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5));
            assert!((tr.q_at(i)[0] - x).abs() < 1e-12);
        }
        assert!((tr.qd_at(5)[0] - 1.875 * 2.0 / 0.5).abs() < 1e-12);
        // The Hermite samples between keyframes stay close to the quintic.
        let s = tr.eval(0.5 * 0.55);
        let x = 2.0 * (10.0 * 0.55f64.powi(3) - 15.0 * 0.55f64.powi(4) + 6.0 * 0.55f64.powi(5));
        assert!((s.q[0] - x).abs() < 1e-3, "{} vs {x}", s.q[0]);
    }

    #[test]
    fn free_coordinates_pass_through_key_poses() {
        let poses = [0.0, 0.0, 1.0, 1.0, 3.0, 3.0];
        let free = [false, false, false, true, false, false];
        let keys = KeyPoses {
            nv: 2,
            poses: &poses,
            durations: &[1.0, 1.0],
            free: Some(&free),
        };
        let tr = min_jerk(&keys, 3, KeyVelocities::FreeLimbs).unwrap();
        let mid = tr.qd_at(4);
        assert_eq!(mid[0], 0.0, "a coordinate in contact still stops");
        assert!(
            (mid[1] - 1.5).abs() < 1e-12,
            "central difference (3 − 0) / 2"
        );
        assert!(
            tr.qd_at(tr.len() - 1).iter().all(|v| *v == 0.0),
            "ends at rest"
        );
    }

    #[test]
    fn rejects_bad_input_naming_the_pose() {
        let poses = [0.0, f64::NAN];
        let keys = KeyPoses {
            nv: 1,
            poses: &poses,
            durations: &[1.0],
            free: None,
        };
        let e = min_jerk(&keys, 2, KeyVelocities::Zero).unwrap_err();
        assert_eq!(e.location, "pose 1");
        let poses = [0.0, 1.0];
        let keys = KeyPoses {
            nv: 1,
            poses: &poses,
            durations: &[0.0],
            free: None,
        };
        let e = min_jerk(&keys, 2, KeyVelocities::Zero).unwrap_err();
        assert!(e.location.contains("segment 0"), "{e}");
    }
}
