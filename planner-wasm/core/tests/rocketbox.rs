//! Rocketbox character from the real URDF, and the ITOMP poses against its human limits.

use glam::DVec3;
use poise_core::character::anthropometry::{mass_fraction, SegmentKind, Sex};
use poise_core::character::assemble::forward_kinematics;
use poise_core::character::rocketbox::{
    build_rocketbox, pose_to_q, rocketbox_column_map, RocketboxOptions, ROCKETBOX_POSE_COLUMNS,
};
use poise_core::io::rbprm::parse_pose_file;
use poise_core::model::Limb;

const URDF: &str = include_str!("fixtures/itomp/rocketbox_male.urdf");

#[test]
fn builds_42_and_40_dof() {
    let m = build_rocketbox(URDF, "rocketbox_male.urdf", &RocketboxOptions::default()).unwrap();
    assert_eq!(m.nv(), 42);
    let m40 = build_rocketbox(
        URDF,
        "rocketbox_male.urdf",
        &RocketboxOptions {
            keep_specula: false,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(m40.nv(), 40);
    assert!(m40.joint_index("upper_left_specula_joint").is_none());
    for (i, j) in m.joints.iter().enumerate() {
        if let Some(p) = j.parent {
            assert!(p < i);
        }
    }
    assert_eq!(
        m.joints[0].placement.translation,
        DVec3::new(0.0, 0.0, 1.21)
    );
    assert!((m.total_mass() - 75.0).abs() < 1e-9);
    // Thigh mass is de Leva's fraction; the femur body is upper_left_leg_x_joint.
    let th = m.joint_index("upper_left_leg_x_joint").unwrap();
    assert!(
        (m.joints[th].body.mass - 75.0 * mass_fraction(SegmentKind::Thigh, Sex::Male)).abs()
            < 1e-12
    );
    // Intermediate Euler-chain joints are massless.
    assert_eq!(
        m.joints[m.joint_index("upper_left_leg_z_joint").unwrap()]
            .body
            .mass,
        0.0
    );
    // Contact points: the sole corners at z = 0 in the world at q = 0, as the notes measured.
    let w = forward_kinematics(&m.joints, &[]);
    let lf = m.end_effector(Limb::LeftFoot).unwrap();
    let f = &m.frames[lf.frame];
    let cps: Vec<DVec3> = lf
        .contact_points
        .iter()
        .map(|p| (w[f.joint] * f.placement).transform_point3(*p))
        .collect();
    for p in &cps {
        assert!(p.z.abs() < 1e-12, "{p}");
    }
    assert_eq!(lf.contact_points[0], DVec3::new(0.08, 0.27, 0.0));
    // Chain: upper leg z/y/x, knee, foot z/y/x.
    assert_eq!(lf.chain.len(), 7);
    assert_eq!(m.joints[lf.chain[0]].name, "upper_left_leg_z_joint");
    let lh = m.end_effector(Limb::LeftHand).unwrap();
    assert_eq!(m.joints[lh.chain[0]].name, "torso_z_joint");
    assert_eq!(lh.chain.len(), 3 + 1 + 3 + 1 + 3);
    assert_eq!(lh.contact_points[2], DVec3::new(-0.06, -0.05, 0.0));
    // Limits are human: knee flexion is negative about +x, 135 degrees.
    let knee = &m.joints[m.joint_index("lower_left_leg_joint").unwrap()];
    assert!((knee.limits.lower + 135f64.to_radians()).abs() < 1e-12);
    assert!(!m.joints[3].actuated && m.joints[6].actuated);
    // Capsules and exclusions.
    assert!(m.capsules.len() >= 14);
    assert!(m
        .self_collision_exclusions
        .iter()
        .all(|(a, b)| a < b && *b < m.capsules.len()));
}

#[test]
fn centre_of_mass_by_hand() {
    // CoM at q = 0 against a hand computation from the de Leva table and the URDF landmarks.
    let m = build_rocketbox(URDF, "rocketbox_male.urdf", &RocketboxOptions::default()).unwrap();
    let w = forward_kinematics(&m.joints, &[]);
    let com: DVec3 = m
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| w[i].transform_point3(j.body.com) * j.body.mass)
        .sum::<DVec3>()
        / m.total_mass();
    // Hand computation of the vertical CoM: each segment's CoM at origin + c (other - origin).
    let f = |k| mass_fraction(k, Sex::Male);
    let z = |a: f64, b: f64, k: SegmentKind| {
        (a + poise_core::character::anthropometry::de_leva(k, Sex::Male).com * (b - a)) * f(k)
    };
    let (hip, knee, ankle) = (1.07, 0.59, 0.12);
    let (cerv, vertex) = (2.04, 2.29);
    let midh = hip;
    let (xyph, omph) = poise_core::character::anthropometry::trunk_split(
        DVec3::Z * cerv,
        DVec3::Z * midh,
        Sex::Male,
    );
    let (sh, el, wr) = (1.89, 1.55, 1.23);
    let hand_end = wr - 0.5 * (0.08 + 0.14);
    let mut zc = z(vertex, cerv, SegmentKind::HeadNeck)
        + z(cerv, xyph.z, SegmentKind::UpperTrunk)
        + z(xyph.z, omph.z, SegmentKind::MiddleTrunk)
        + z(omph.z, midh, SegmentKind::LowerTrunk);
    zc += 2.0
        * (z(hip, knee, SegmentKind::Thigh)
            + z(knee, ankle, SegmentKind::Shank)
            + z(0.0, 0.0, SegmentKind::Foot));
    zc += 2.0
        * (z(sh, el, SegmentKind::UpperArm)
            + z(el, wr, SegmentKind::Forearm)
            + z(wr, hand_end, SegmentKind::Hand));
    assert!((com.z - zc).abs() < 1e-9, "{} vs {}", com.z, zc);
    assert!(com.x.abs() < 1e-9, "symmetric: {}", com.x);
}

#[test]
fn real_poses_against_rom() {
    let m = build_rocketbox(URDF, "rocketbox_male.urdf", &RocketboxOptions::default()).unwrap();
    let map = rocketbox_column_map(&m);
    let mut report = String::new();
    let mut outside_total = 0;
    for (file, text) in [
        ("truck.prm", include_str!("fixtures/itomp/truck.prm")),
        ("climb.path", include_str!("fixtures/itomp/climb.path")),
        (
            "dodge_short.prm",
            include_str!("fixtures/itomp/dodge_short.prm"),
        ),
    ] {
        let p = parse_pose_file(text, file).unwrap();
        assert_eq!(p.columns, ROCKETBOX_POSE_COLUMNS);
        let mut counts = vec![0usize; m.nv()];
        for (k, values) in p.poses.iter().enumerate() {
            // Every column that became a frame is 0 (pose_to_q checks), and q is finite.
            let q = pose_to_q(&m, values, file, k).unwrap();
            assert!(q.iter().all(|v| v.is_finite()));
            for (c, j) in map.iter().enumerate() {
                let Some(j) = *j else { continue };
                if j < 6 {
                    continue;
                }
                let l = m.joints[j].limits;
                if values[c] < l.lower - 1e-9 || values[c] > l.upper + 1e-9 {
                    counts[j] += 1;
                }
            }
        }
        let n: usize = counts.iter().sum();
        outside_total += n;
        report += &format!(
            "{file}: {} poses, {n} joint values outside ROM\n",
            p.poses.len()
        );
        for (j, c) in counts.iter().enumerate() {
            if *c > 0 {
                let l = m.joints[j].limits;
                report += &format!(
                    "  {:28} {:2} (limits [{:.2}, {:.2}])\n",
                    m.joints[j].name, c, l.lower, l.upper
                );
            }
        }
        if file == "truck.prm" {
            assert_eq!(p.poses.len(), 8);
            assert_eq!(p.declared_frames, 20);
            assert!(p.contacts.is_empty());
        } else {
            assert_eq!(p.contacts.len(), p.poses.len());
            assert_eq!(p.contacts[0].len(), 4);
        }
    }
    println!("{report}");
    // The poses are not all within human ROM (the notes found 402 violations of the URDF
    // limits); this pins that the comparison runs over real data.
    assert!(outside_total > 0);
}

#[test]
fn root_rotation_convention() {
    let m = build_rocketbox(URDF, "rocketbox_male.urdf", &RocketboxOptions::default()).unwrap();
    let mut v = vec![0.0; 60];
    v[2] = 1.5;
    v[3] = 0.3; // base_revolute_joint_z column
    v[4] = -0.2; // y
    v[5] = 0.1; // x
    let q = pose_to_q(&m, &v, "t", 0).unwrap();
    let w = forward_kinematics(&m.joints, &q);
    let r = glam::DQuat::from_rotation_z(0.3)
        * glam::DQuat::from_rotation_y(0.1)
        * glam::DQuat::from_rotation_x(0.2);
    let got = glam::DQuat::from_mat3(&w[5].matrix3);
    assert!(got.dot(r).abs() > 1.0 - 1e-12);
    assert!((w[5].translation - DVec3::new(0.0, 0.0, 1.5)).length() < 1e-12);
    v[20] = 0.5; // left_hand_endeffector_joint: a frame now
    assert!(pose_to_q(&m, &v, "t", 3)
        .unwrap_err()
        .message
        .contains("left_hand_endeffector_joint"));
}
