//! motion.bvh and motion.glb: the exported files reproduce the model's body poses.

use glam::{DAffine3, DMat3, DVec3};
use poise_core::algorithm::forward_kinematics;
use poise_core::character::from_bvh::{build_from_bvh, BvhOptions};
use poise_core::character::rocketbox::{build_rocketbox, RocketboxOptions};
use poise_core::data::Data;
use poise_core::io::bvh::parse_bvh;
use poise_core::io::motion_bvh::{motion_bodies, motion_bvh};
use poise_core::model::Model;
use poise_core::rng::SplitMix64;
use poise_core::trajectory::Sample;

fn rocketbox() -> Model {
    build_rocketbox(
        include_str!("fixtures/itomp/rocketbox_male.urdf"),
        "rocketbox_male.urdf",
        &RocketboxOptions::default(),
    )
    .unwrap()
}

fn cmu() -> Model {
    let b = parse_bvh(include_str!("fixtures/mocap/131_01.bvh"), "131_01.bvh").unwrap();
    build_from_bvh(&b, "131_01.bvh", &BvhOptions::default())
        .unwrap()
        .model
}

/// Rocketbox with a random rest rotation in every placement (translations kept), as URDF `rpy`
/// would give: the exporter must bake them into the channels.
fn rotated_rocketbox() -> Model {
    let mut m = rocketbox();
    let mut rng = SplitMix64::new(99);
    for j in m.joints.iter_mut().skip(6) {
        j.placement.matrix3 = DMat3::from_quat(rng.rotation());
    }
    m
}

/// Random configurations within the joint limits (base: ±1 m in x, y, 0.5..1.5 m in z, any
/// orientation with the middle angle within ±80°), uniformly spaced in time.
fn samples(m: &Model, seed: u64, n: usize) -> Vec<Sample> {
    let mut rng = SplitMix64::new(seed);
    (0..n)
        .map(|k| {
            let q: Vec<f64> = m
                .joints
                .iter()
                .enumerate()
                .map(|(i, j)| {
                    let l = j.limits;
                    if l.lower.is_finite() && l.upper.is_finite() {
                        rng.range(l.lower, l.upper)
                    } else if m.root.translation.contains(&i) {
                        if i == m.root.translation[2] {
                            rng.range(-0.7, 0.3)
                        } else {
                            rng.range(-1.0, 1.0)
                        }
                    } else if i == m.root.rotation[1] {
                        rng.range(-1.4, 1.4)
                    } else {
                        rng.range(-3.1, 3.1)
                    }
                })
                .collect();
            Sample {
                t: 0.25 + k as f64 / 30.0,
                qd: vec![0.0; q.len()],
                qdd: vec![0.0; q.len()],
                q,
            }
        })
        .collect()
}

fn models() -> Vec<(&'static str, Model, usize)> {
    // (name, model, expected number of bodies counted by hand from the skeletons)
    vec![
        ("rocketbox", rocketbox(), 17),
        ("rotated rocketbox", rotated_rocketbox(), 17),
        ("cmu", cmu(), 21),
    ]
}

fn rot_err(a: DMat3, b: DMat3) -> f64 {
    // Rotation angle of aᵀb from its antisymmetric part and trace (accurate near 0).
    let r = a.transpose() * b;
    let s = DVec3::new(
        r.y_axis.z - r.z_axis.y,
        r.z_axis.x - r.x_axis.z,
        r.x_axis.y - r.y_axis.x,
    )
    .length();
    s.atan2(r.x_axis.x + r.y_axis.y + r.z_axis.z - 1.0)
}

#[test]
fn bodies_cover_the_model() {
    for (name, m, expected) in models() {
        let bodies = motion_bodies(&m).unwrap();
        assert_eq!(bodies.len(), expected, "{name}");
        assert_eq!(
            bodies[0].joint(),
            m.root.root_link,
            "{name}: root is the pelvis"
        );
        let mut seen = vec![0; m.nv()];
        for (k, b) in bodies.iter().enumerate() {
            assert!(!b.name.is_empty() && !b.name.contains(char::is_whitespace));
            for w in b.joints.windows(2) {
                assert_eq!(m.joints[w[1]].parent, Some(w[0]), "{name}: chain");
            }
            for &j in &b.joints {
                seen[j] += 1;
            }
            if let Some(p) = b.parent {
                assert!(p < k, "{name}: depth-first, parents first");
                assert_eq!(m.joints[b.joints[0]].parent, Some(bodies[p].joint()));
            }
        }
        assert!(
            seen.iter().all(|&s| s == 1),
            "{name}: every joint in one body"
        );
        for c in &m.capsules {
            assert!(
                bodies.iter().any(|b| b.joint() == c.joint),
                "{name}: capsule {} is on a body frame",
                c.name
            );
        }
    }
}

#[test]
fn bvh_round_trips_body_poses() {
    for (name, m, _) in models() {
        let ss = samples(&m, 5, 6);
        let ft = 1.0 / 30.0;
        let text = motion_bvh(&m, &ss, ft).unwrap();
        let bvh = parse_bvh(&text, "motion.bvh").unwrap();
        let bodies = motion_bodies(&m).unwrap();
        assert_eq!(bvh.frames.len(), ss.len(), "{name}");
        assert_eq!(bvh.frame_time, ft, "{name}");
        assert_eq!(bvh.joints.len(), bodies.len(), "{name}");
        assert_eq!(bvh.channel_count, 6 + 3 * (bodies.len() - 1));
        for (bj, b) in bvh.joints.iter().zip(&bodies) {
            assert_eq!(bj.name, b.name);
            assert_eq!(bj.parent, b.parent);
            assert_eq!(bj.end_sites.len(), usize::from(b.children.is_empty()));
        }
        let mut data = Data::new(&m);
        let mut worst = (0.0f64, 0.0f64);
        for (f, s) in ss.iter().enumerate() {
            forward_kinematics(&m, &mut data, &s.q);
            let w = bvh.world_transforms(f);
            for (k, b) in bodies.iter().enumerate() {
                let want: DAffine3 = data.omi[b.joint()];
                let dp = (w[k].translation - want.translation).length();
                let dr = rot_err(w[k].matrix3, want.matrix3);
                worst = (worst.0.max(dp), worst.1.max(dr));
                assert!(dp < 1e-6, "{name} frame {f} body {}: {dp} m", b.name);
                assert!(dr < 1e-6, "{name} frame {f} body {}: {dr} rad", b.name);
            }
            // Leaf End Sites are where the body's capsule ends (or further out), not at the joint.
            for bj in &bvh.joints {
                for e in &bj.end_sites {
                    assert!(e.length() > 0.01, "{name}: End Site of {}", bj.name);
                }
            }
        }
        println!("{name}: worst {:.2e} m, {:.2e} rad", worst.0, worst.1);
    }
}

#[test]
fn bvh_angles_are_continuous() {
    // The root turns twice about z and the pelvis rolls: no channel may jump by ~360° between
    // frames although the decomposition itself is in (−180°, 180°].
    let m = rocketbox();
    let n = 80;
    let ss: Vec<Sample> = (0..n)
        .map(|k| {
            let s = k as f64 / (n - 1) as f64;
            let mut q = vec![0.0; m.nv()];
            q[m.root.rotation[2]] = 4.0 * std::f64::consts::PI * s;
            q[m.root.rotation[0]] = 0.3 * (6.0 * s).sin();
            q[m.joint_index("torso_z_joint").unwrap()] = 0.5 * (5.0 * s).sin();
            Sample {
                t: s,
                qd: vec![0.0; q.len()],
                qdd: vec![0.0; q.len()],
                q,
            }
        })
        .collect();
    let bvh = parse_bvh(&motion_bvh(&m, &ss, 0.04).unwrap(), "m.bvh").unwrap();
    for w in bvh.frames.windows(2) {
        for (a, b) in w[0].iter().zip(&w[1]).skip(3) {
            assert!((b - a).abs() < 20.0, "{a} -> {b}");
        }
    }
    let last = bvh.frames.last().unwrap();
    assert!(last[3] > 700.0, "two full turns unwrapped: {}", last[3]);
}

#[test]
fn bvh_rejects_bad_input() {
    let m = rocketbox();
    let mut ss = samples(&m, 1, 3);
    assert!(motion_bvh(&m, &[], 0.1).is_err());
    assert!(motion_bvh(&m, &ss, 0.0).is_err());
    assert!(motion_bvh(&m, &ss, f64::NAN).is_err());
    ss[1].q[9] = f64::NAN;
    let e = motion_bvh(&m, &ss, 0.1).unwrap_err();
    assert!(
        e.location == "sample 1" && e.message.contains("head_z_joint"),
        "{e}"
    );
    ss[1].q.pop();
    assert!(motion_bvh(&m, &ss, 0.1).is_err());
    // A sliding joint below the base cannot be written with rotation channels.
    let h = poise_core::test_models::random_humanoid(3);
    let e = motion_bodies(&h).unwrap_err();
    assert!(e.message.contains("prismatic"), "{e}");
}
