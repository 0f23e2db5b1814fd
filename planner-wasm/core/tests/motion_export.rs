//! motion.bvh and motion.glb: the exported files reproduce the model's body poses.

use glam::{DAffine3, DMat3, DQuat, DVec3};
use poise_core::algorithm::forward_kinematics;
use poise_core::character::from_bvh::{build_from_bvh, BvhOptions};
use poise_core::character::rocketbox::{build_rocketbox, RocketboxOptions};
use poise_core::data::Data;
use poise_core::io::bvh::parse_bvh;
use poise_core::io::gltf_export::world_to_gltf;
use poise_core::io::motion_bvh::{motion_bodies, motion_bvh};
use poise_core::io::motion_glb::motion_glb;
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

/// Per node: (translation, rotation) at key `f` from the animation, else the node's rest TRS.
fn keyed_trs(doc: &gltf::Gltf, f: usize) -> Vec<(DVec3, DQuat)> {
    use gltf::animation::util::ReadOutputs;
    use gltf::animation::Property;
    let blob = doc.blob.as_deref().expect("GLB has a BIN chunk");
    let mut trs: Vec<(DVec3, DQuat)> = doc
        .nodes()
        .map(|n| {
            let (t, r, s) = n.transform().decomposed();
            assert_eq!(s, [1.0; 3]);
            (
                DVec3::from(t.map(f64::from)),
                DQuat::from_array(r.map(f64::from)),
            )
        })
        .collect();
    let anim = doc.animations().next().expect("an animation");
    for ch in anim.channels() {
        let node = ch.target().node().index();
        let reader = ch.reader(|_| Some(blob));
        match (ch.target().property(), reader.read_outputs().unwrap()) {
            (Property::Rotation, ReadOutputs::Rotations(r)) => {
                let q = r.into_f32().nth(f).unwrap();
                trs[node].1 = DQuat::from_array(q.map(f64::from));
            }
            (Property::Translation, ReadOutputs::Translations(t)) => {
                trs[node].0 = DVec3::from(t.into_iter().nth(f).unwrap().map(f64::from));
            }
            (p, _) => panic!("unexpected channel {p:?}"),
        }
    }
    trs
}

#[test]
fn glb_plays_the_body_poses() {
    for (name, m, _) in models() {
        let ss = samples(&m, 11, 7);
        let glb = motion_glb(&m, &ss, "walk").unwrap();
        let doc = gltf::Gltf::from_slice(&glb).unwrap();
        let blob = doc.blob.as_deref().unwrap();
        let bodies = motion_bodies(&m).unwrap();
        assert_eq!(doc.nodes().count(), bodies.len() + 1, "{name}");
        let scene = doc.default_scene().unwrap();
        let roots: Vec<usize> = scene.nodes().map(|n| n.index()).collect();
        assert_eq!(roots.len(), 1);
        let node_of = |b: &str| doc.nodes().find(|n| n.name() == Some(b)).unwrap();
        // Hierarchy = body tree; capsule bodies carry a mesh.
        for b in &bodies {
            let n = node_of(&b.name);
            let kids: Vec<&str> = n.children().map(|c| c.name().unwrap()).collect();
            let want: Vec<&str> = b
                .children
                .iter()
                .map(|&c| bodies[c].name.as_str())
                .collect();
            assert_eq!(kids, want, "{name}: children of {}", b.name);
            let has_caps = m.capsules.iter().any(|c| c.joint == b.joint());
            assert_eq!(n.mesh().is_some(), has_caps, "{name}: mesh of {}", b.name);
        }
        // One rotation channel per body node, a translation channel for the root body.
        let anim = doc.animations().next().unwrap();
        assert_eq!(anim.name(), Some("walk"));
        let mut rotated = vec![false; doc.nodes().count()];
        let mut translated = Vec::new();
        for ch in anim.channels() {
            let s = ch.sampler();
            assert_eq!(s.interpolation(), gltf::animation::Interpolation::Linear);
            assert_eq!(s.input().count(), ss.len());
            assert_eq!(s.output().count(), ss.len());
            let input = s.input();
            let min = input.min().unwrap()[0].as_f64().unwrap();
            let max = input.max().unwrap()[0].as_f64().unwrap();
            assert_eq!(min, 0.0);
            assert!(
                (max - (ss.last().unwrap().t - ss[0].t)).abs() < 1e-6,
                "{max}"
            );
            let times: Vec<f32> = ch.reader(|_| Some(blob)).read_inputs().unwrap().collect();
            for (t, smp) in times.iter().zip(&ss) {
                assert!((*t as f64 - (smp.t - ss[0].t)).abs() < 1e-6);
            }
            let node = ch.target().node().index();
            match ch.target().property() {
                gltf::animation::Property::Rotation => rotated[node] = true,
                gltf::animation::Property::Translation => translated.push(node),
                p => panic!("{p:?}"),
            }
        }
        for b in &bodies {
            assert!(rotated[node_of(&b.name).index()], "{name}: {}", b.name);
        }
        assert_eq!(translated, vec![node_of(&bodies[0].name).index()]);
        // Composing the keyed TRS from the scene root reproduces the body poses, y-up.
        let up = DQuat::from_rotation_x(-std::f64::consts::FRAC_PI_2);
        let mut data = Data::new(&m);
        for f in [0, 3, ss.len() - 1] {
            forward_kinematics(&m, &mut data, &ss[f].q);
            let trs = keyed_trs(&doc, f);
            let mut world = vec![None; trs.len()];
            let mut stack: Vec<(usize, DAffine3)> = vec![(roots[0], DAffine3::IDENTITY)];
            while let Some((n, parent)) = stack.pop() {
                let (t, r) = trs[n];
                let w = parent * DAffine3::from_rotation_translation(r, t);
                world[n] = Some(w);
                for c in doc.nodes().nth(n).unwrap().children() {
                    stack.push((c.index(), w));
                }
            }
            for b in &bodies {
                let w = world[node_of(&b.name).index()].unwrap();
                let want = data.omi[b.joint()];
                let dp = (w.translation - world_to_gltf(want.translation)).length();
                assert!(dp < 1e-5, "{name} frame {f} {}: {dp} m", b.name);
                let dr = rot_err(w.matrix3, DMat3::from_quat(up) * want.matrix3);
                assert!(dr < 1e-5, "{name} frame {f} {}: {dr} rad", b.name);
            }
        }
    }
}

#[test]
fn glb_rejects_bad_input() {
    let m = cmu();
    let mut ss = samples(&m, 2, 3);
    assert!(motion_glb(&m, &[], "x").is_err());
    let mut back = ss.clone();
    back[2].t = back[1].t;
    assert!(motion_glb(&m, &back, "x").is_err());
    ss[2].q[0] = f64::INFINITY;
    let e = motion_glb(&m, &ss, "x").unwrap_err();
    assert_eq!(e.location, "sample 2", "{e}");
    ss[2].q[0] = 0.0;
    ss[0].t = f64::NAN;
    assert!(motion_glb(&m, &ss, "x").is_err());
    // A single sample is a valid, still file.
    ss[0].t = 0.0;
    let one = motion_glb(&m, &ss[..1], "").unwrap();
    assert!(gltf::Gltf::from_slice(&one).is_ok());
}
