//! Naturalness of a planned motion against captured motion: how far a trajectory strays from a
//! reference (the motion-capture frames between the key poses of a mocap scenario).
//!
//! Two numbers, each an RMS over all reference frames (the trajectory evaluated at the reference
//! times, clamped to its span):
//! - joint-angle error (degrees) over the revolute joints outside the floating base, each
//!   difference wrapped to (−180°, 180°];
//! - centre-of-mass path error (cm): distance between the two centres of mass (world).

use serde::Serialize;

use crate::algorithm::center_of_mass;
use crate::data::Data;
use crate::model::{JointKind, Model};
use crate::trajectory::Trajectory;

/// How far a trajectory is from a reference motion.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Naturalness {
    /// RMS joint-angle error (degrees) over the compared joints and the reference frames.
    pub rms_joint_error_deg: f64,
    /// RMS distance between the centres of mass (cm) over the reference frames.
    pub rms_com_error_cm: f64,
    /// Reference frames compared.
    pub frames: usize,
    /// Joints compared (revolute, not part of the floating base).
    pub joints: usize,
}

/// The joints that naturalness compares: revolute and not part of the floating base.
pub fn compared_joints(model: &Model) -> Vec<usize> {
    let base: Vec<usize> = model
        .root
        .translation
        .iter()
        .chain(model.root.rotation.iter())
        .copied()
        .collect();
    (0..model.nv())
        .filter(|j| !base.contains(j) && model.joints[*j].kind == JointKind::Revolute)
        .collect()
}

/// Compares `traj` with `reference` (time in s, configuration of `model.nv()` values). `None`
/// when the reference is empty, a reference configuration has the wrong length, or the model
/// has no compared joint.
pub fn naturalness(
    model: &Model,
    traj: &Trajectory,
    reference: &[(f64, Vec<f64>)],
) -> Option<Naturalness> {
    let nv = model.nv();
    let joints = compared_joints(model);
    if reference.is_empty() || joints.is_empty() || reference.iter().any(|(_, q)| q.len() != nv) {
        return None;
    }
    let mut data = Data::new(model);
    let (mut sum_joint, mut sum_com) = (0.0, 0.0);
    for (t, q_ref) in reference {
        let s = traj.eval(*t);
        for &j in &joints {
            let d = s.q[j] - q_ref[j];
            let wrapped = d.sin().atan2(d.cos());
            sum_joint += wrapped.to_degrees().powi(2);
        }
        let c = center_of_mass(model, &mut data, &s.q);
        let c_ref = center_of_mass(model, &mut data, q_ref);
        sum_com += (100.0 * c.distance(c_ref)).powi(2);
    }
    let n = reference.len() as f64;
    Some(Naturalness {
        rms_joint_error_deg: (sum_joint / (n * joints.len() as f64)).sqrt(),
        rms_com_error_cm: (sum_com / n).sqrt(),
        frames: reference.len(),
        joints: joints.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::min_jerk::{min_jerk, KeyPoses, KeyVelocities};
    use crate::rng::SplitMix64;
    use crate::test_models::random_humanoid;

    fn setup() -> (Model, Trajectory, Vec<(f64, Vec<f64>)>) {
        let model = random_humanoid(3);
        let nv = model.nv();
        let mut rng = SplitMix64::new(7);
        let mut poses = vec![0.0; 2 * nv];
        rng.fill(&mut poses, 0.4);
        let traj = min_jerk(
            &KeyPoses {
                nv,
                poses: &poses,
                durations: &[0.8],
                free: None,
            },
            4,
            KeyVelocities::Zero,
        )
        .unwrap();
        let reference = (0..25)
            .map(|i| {
                let t = 0.8 * i as f64 / 24.0;
                (t, traj.eval(t).q)
            })
            .collect();
        (model, traj, reference)
    }

    #[test]
    fn the_reference_itself_has_no_error() {
        let (model, traj, reference) = setup();
        let n = naturalness(&model, &traj, &reference).unwrap();
        assert!(
            n.rms_joint_error_deg < 1e-9 && n.rms_com_error_cm < 1e-9,
            "{n:?}"
        );
        assert_eq!(n.frames, 25);
    }

    #[test]
    fn constant_joint_offsets_give_the_known_rms() {
        let (model, traj, mut reference) = setup();
        let joints = compared_joints(&model);
        // 6° on two of N compared joints: RMS sqrt(2 · 36 / N). The second is offset by
        // 360° + 6°, which counts as 6°.
        let (j, k) = (joints[2], joints[5]);
        for (_, q) in &mut reference {
            q[j] += 6f64.to_radians();
            q[k] += 366f64.to_radians();
        }
        let n = naturalness(&model, &traj, &reference).unwrap();
        let expected = (2.0 * 36.0 / joints.len() as f64).sqrt();
        assert!(
            (n.rms_joint_error_deg - expected).abs() < 1e-9,
            "{} vs {expected}",
            n.rms_joint_error_deg
        );
        assert_eq!(n.joints, joints.len());
        assert!(n.rms_com_error_cm > 0.0);
    }

    #[test]
    fn a_base_translation_moves_the_centre_of_mass_by_as_much() {
        let (model, traj, mut reference) = setup();
        // 3 cm along the base's x translation moves the whole body, so its centre of mass, by
        // exactly 3 cm; no compared joint changes.
        let x = model.root.translation[0];
        for (_, q) in &mut reference {
            q[x] += 0.03;
        }
        let n = naturalness(&model, &traj, &reference).unwrap();
        assert!((n.rms_com_error_cm - 3.0).abs() < 1e-9, "{n:?}");
        assert!(n.rms_joint_error_deg < 1e-9, "{n:?}");
    }

    #[test]
    fn no_reference_no_measure() {
        let (model, traj, _) = setup();
        assert!(naturalness(&model, &traj, &[]).is_none());
    }
}
