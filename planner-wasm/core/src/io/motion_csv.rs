//! `motion.csv`: a planned motion as one row per output frame, for spreadsheets, numpy, MATLAB
//! and robotics tools. SI units, world frame z-up, gravity (0, 0, −9.81).
//!
//! Columns, in order: `t`; `base_x base_y base_z` (world position of the root link origin, m);
//! `base_qx base_qy base_qz base_qw` (its world orientation); one column per actuated (revolute)
//! joint named as in model.urdf (rad); `base_vx base_vy base_vz` (world linear velocity of the
//! root origin, m/s) and `base_wx base_wy base_wz` (world angular velocity, rad/s); `v_<joint>`;
//! `base_ax base_ay base_az` and `base_alphax base_alphay base_alphaz` (time derivatives of the
//! four world vectors before); `a_<joint>`; then for every contact point link of model.urdf
//! (`<effector>_cp_<k>`) `<link>_fx <link>_fy <link>_fz`: the force the environment exerts on the
//! character there (world, N), zero when not in contact.

use std::fmt::Write;

use glam::{DQuat, DVec3};

use crate::algorithm::forward_kinematics_va;
use crate::data::Data;
use crate::model::Model;
use crate::trajectory::Sample;

/// Names of the contact-point links, in the planner's point order (effector-major).
pub fn contact_point_links(model: &Model) -> Vec<String> {
    model
        .end_effectors
        .iter()
        .flat_map(|ee| {
            (0..ee.contact_points.len()).map(move |k| format!("{}_cp_{}", ee.name, k + 1))
        })
        .collect()
}

/// The joints that get a column: every joint that is not part of the floating base.
fn joint_columns(model: &Model) -> Vec<usize> {
    let base: Vec<usize> = model
        .root
        .translation
        .iter()
        .chain(model.root.rotation.iter())
        .copied()
        .collect();
    (0..model.nv()).filter(|j| !base.contains(j)).collect()
}

/// The CSV text of `samples` (one per frame) with `forces[f][p]` (N, world) per frame and
/// contact point (effector-major, as `contact_point_links`).
pub fn motion_csv(model: &Model, samples: &[Sample], forces: &[Vec<DVec3>]) -> String {
    let joints = joint_columns(model);
    let links = contact_point_links(model);
    let mut out = String::new();
    let mut header: Vec<String> = vec!["t".into()];
    header.extend(
        [
            "base_x", "base_y", "base_z", "base_qx", "base_qy", "base_qz", "base_qw",
        ]
        .map(String::from),
    );
    header.extend(joints.iter().map(|&j| model.joints[j].name.clone()));
    header.extend(
        [
            "base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz",
        ]
        .map(String::from),
    );
    header.extend(
        joints
            .iter()
            .map(|&j| format!("v_{}", model.joints[j].name)),
    );
    header.extend(
        [
            "base_ax",
            "base_ay",
            "base_az",
            "base_alphax",
            "base_alphay",
            "base_alphaz",
        ]
        .map(String::from),
    );
    header.extend(
        joints
            .iter()
            .map(|&j| format!("a_{}", model.joints[j].name)),
    );
    for l in &links {
        header.extend([format!("{l}_fx"), format!("{l}_fy"), format!("{l}_fz")]);
    }
    out.push_str(&header.join(","));
    out.push('\n');
    let mut data = Data::new(model);
    let root = model.root.root_link;
    for (f, s) in samples.iter().enumerate() {
        forward_kinematics_va(model, &mut data, &s.q, &s.qd, &s.qdd);
        let pose = data.omi[root];
        let p = pose.translation;
        let quat = DQuat::from_mat3(&pose.matrix3).normalize();
        let v = data.v[root];
        let a = data.a[root];
        let vel = v.point_velocity(p);
        let acc = a.point_velocity(p) + v.angular.cross(vel);
        let mut row: Vec<f64> = vec![s.t, p.x, p.y, p.z, quat.x, quat.y, quat.z, quat.w];
        row.extend(joints.iter().map(|&j| s.q[j]));
        row.extend([vel.x, vel.y, vel.z, v.angular.x, v.angular.y, v.angular.z]);
        row.extend(joints.iter().map(|&j| s.qd[j]));
        row.extend([acc.x, acc.y, acc.z, a.angular.x, a.angular.y, a.angular.z]);
        row.extend(joints.iter().map(|&j| s.qdd[j]));
        for k in 0..links.len() {
            let fv = forces
                .get(f)
                .and_then(|v| v.get(k))
                .copied()
                .unwrap_or(DVec3::ZERO);
            row.extend([fv.x, fv.y, fv.z]);
        }
        for (i, x) in row.iter().enumerate() {
            if i > 0 {
                out.push(',');
            }
            let _ = write!(out, "{x:.9}");
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::min_jerk::{min_jerk, KeyPoses, KeyVelocities};
    use crate::rng::SplitMix64;
    use crate::test_models::random_humanoid;

    /// Parses the CSV into a header and rows of numbers.
    fn parse(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
        let mut lines = text.lines();
        let header = lines.next().unwrap().split(',').map(String::from).collect();
        let rows = lines
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect();
        (header, rows)
    }

    #[test]
    fn velocities_and_accelerations_are_derivatives_of_positions() {
        let model = random_humanoid(5);
        let nv = model.nv();
        let mut rng = SplitMix64::new(2);
        let mut poses = vec![0.0; 3 * nv];
        rng.fill(&mut poses, 0.5);
        let traj = min_jerk(
            &KeyPoses {
                nv,
                poses: &poses,
                durations: &[0.5, 0.7],
                free: None,
            },
            8,
            KeyVelocities::Zero,
        )
        .unwrap();
        // Frames 1 ms apart so that central differences resolve the derivatives.
        let times: Vec<f64> = (0..400).map(|i| 0.2 + i as f64 * 1e-3).collect();
        let samples: Vec<Sample> = times.iter().map(|&t| traj.eval(t)).collect();
        let (header, rows) = parse(&motion_csv(&model, &samples, &[]));
        let col = |name: &str| {
            header
                .iter()
                .position(|h| h == name)
                .unwrap_or_else(|| panic!("no column {name}"))
        };
        let h = 1e-3;
        // Hermite accelerations jump at keyframes: skip rows whose stencil straddles one.
        let near_key = |t: f64| traj.times.iter().any(|k| (k - t).abs() <= 1.5 * h);
        let check = |pos: usize, vel: usize, tol: f64| {
            for r in 1..rows.len() - 1 {
                if near_key(rows[r][0]) {
                    continue;
                }
                let fd = (rows[r + 1][pos] - rows[r - 1][pos]) / (2.0 * h);
                assert!(
                    (fd - rows[r][vel]).abs() < tol * (1.0 + fd.abs()),
                    "{} vs {} at row {r}: {fd} vs {}",
                    header[pos],
                    header[vel],
                    rows[r][vel]
                );
            }
        };
        for axis in ["x", "y", "z"] {
            check(
                col(&format!("base_{axis}")),
                col(&format!("base_v{axis}")),
                1e-3,
            );
            check(
                col(&format!("base_v{axis}")),
                col(&format!("base_a{axis}")),
                1e-2,
            );
            check(
                col(&format!("base_w{axis}")),
                col(&format!("base_alpha{axis}")),
                1e-2,
            );
        }
        let j = &model.joints[nv - 1].name;
        check(col(j), col(&format!("v_{j}")), 1e-3);
        check(col(&format!("v_{j}")), col(&format!("a_{j}")), 1e-2);
        // Angular velocity from the quaternion: ω = 2 q̇ q*.
        let q = |r: usize| {
            DQuat::from_xyzw(
                rows[r][col("base_qx")],
                rows[r][col("base_qy")],
                rows[r][col("base_qz")],
                rows[r][col("base_qw")],
            )
        };
        for r in (1..rows.len() - 1).step_by(37) {
            let (a, b) = (q(r - 1), q(r + 1));
            let b = if a.dot(b) < 0.0 { -b } else { b };
            let dq = (b - a) * (1.0 / (2.0 * h));
            let w = dq * q(r).conjugate() * 2.0;
            let expected = DVec3::new(
                rows[r][col("base_wx")],
                rows[r][col("base_wy")],
                rows[r][col("base_wz")],
            );
            assert!(
                (DVec3::new(w.x, w.y, w.z) - expected).length() < 1e-3 * (1.0 + expected.length()),
                "row {r}"
            );
        }
        assert_eq!(
            header.len(),
            1 + 7 + 6 + 6 + 3 * (nv - 6) + 3 * contact_point_links(&model).len()
        );
    }
}
