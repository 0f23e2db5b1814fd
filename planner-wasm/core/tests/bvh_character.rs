//! CMU BVH characters: DOF, masses, and exact FK reproduction of the BVH frames.

use glam::DVec3;
use poise_core::character::assemble::forward_kinematics;
use poise_core::character::from_bvh::{build_from_bvh, bvh_frame_to_q, BvhOptions};
use poise_core::character::humanoid::Segment;
use poise_core::io::bvh::parse_bvh;
use poise_core::model::Limb;

fn check(file: &str, text: &str) {
    let bvh = parse_bvh(text, file).unwrap();
    let ch = build_from_bvh(&bvh, file, &BvhOptions::default()).unwrap();
    let m = &ch.model;
    println!(
        "{file}: {} DOF, {} capsules, notes {:?}",
        m.nv(),
        m.capsules.len(),
        m.provenance.notes
    );
    assert_eq!(m.nv(), 66);
    assert!(m.nv() >= 50);
    assert!((m.total_mass() - 75.0).abs() < 1e-9);
    assert_eq!(m.end_effectors.len(), 4);
    for (i, j) in m.joints.iter().enumerate() {
        assert!(j.parent.is_none_or(|p| p < i));
    }
    // Stature of the CMU subject from the skeleton is plausible (1.5 .. 2.0 m).
    let w0 = forward_kinematics(&m.joints, &[]);
    let z: Vec<f64> = ch
        .frame_of_bvh
        .iter()
        .map(|&f| {
            (w0[m.frames[f].joint] * m.frames[f].placement)
                .translation
                .z
        })
        .collect();
    let span =
        z.iter().cloned().fold(f64::MIN, f64::max) - z.iter().cloned().fold(f64::MAX, f64::min);
    assert!(span > 1.2 && span < 2.0, "{span}");
    // FK of the model == FK of the BVH (converted to z-up metres) for every joint, several frames.
    let frames = [0, 1, bvh.frames.len() / 2, bvh.frames.len() - 1];
    for &f in &frames {
        let q = bvh_frame_to_q(&ch, &bvh, f).unwrap();
        let wm = forward_kinematics(&m.joints, &q);
        let wb = bvh.world_transforms(f);
        for (b, bj) in bvh.joints.iter().enumerate() {
            let fr = &m.frames[ch.frame_of_bvh[b]];
            let got = (wm[fr.joint] * fr.placement).translation;
            let want = ch.axes * wb[b].translation * ch.scale;
            // Joints below the hands became frames: exact only for joints that are DOFs or
            // static; finger joints move in the data, so they are checked only up to the hand.
            let below_hand = {
                let mut p = bj.parent;
                let mut hit = false;
                while let Some(x) = p {
                    if Some(x) == ch.map.bone(Segment::LeftHand)
                        || Some(x) == ch.map.bone(Segment::RightHand)
                    {
                        hit = true;
                    }
                    p = bvh.joints[x].parent;
                }
                hit
            };
            if !below_hand
                || (bj.parent.is_some_and(|p| {
                    Some(p) == ch.map.bone(Segment::LeftHand)
                        || Some(p) == ch.map.bone(Segment::RightHand)
                }))
            {
                assert!(
                    (got - want).length() < 1e-9,
                    "{file} frame {f} joint {}: {got} vs {want}",
                    bj.name
                );
            }
            // Orientation too, for joints that are DOFs.
            if let Some(j) = ch.joint_of_bvh[b] {
                let last = if b == 0 {
                    m.root.root_link
                } else {
                    j + bj.channels.len() - 1
                };
                let r_model = glam::DQuat::from_mat3(&wm[last].matrix3);
                let r_bvh = ch.axes * glam::DQuat::from_mat3(&wb[b].matrix3) * ch.axes.inverse();
                assert!(
                    r_model.dot(r_bvh).abs() > 1.0 - 1e-9,
                    "{file} frame {f} joint {} orientation",
                    bj.name
                );
            }
        }
    }
    // Feet patches: 4 points, normal down, chain from the hip.
    let lf = m.end_effector(Limb::LeftFoot).unwrap();
    assert_eq!(lf.contact_points.len(), 4);
    let p = &m.frames[lf.frame];
    let n_world = (w0[p.joint] * p.placement).transform_vector3(lf.normal);
    assert!(
        (n_world - DVec3::new(0.0, 0.0, -1.0)).length() < 1e-9,
        "{n_world}"
    );
    assert!(
        m.joints[lf.chain[0]].name.contains("Hip") || m.joints[lf.chain[0]].name.contains("UpLeg"),
        "{}",
        m.joints[lf.chain[0]].name
    );
}

#[test]
fn cmu_3dsmax_style() {
    check("131_01.bvh", include_str!("fixtures/mocap/131_01.bvh"));
}

#[test]
fn cmu_motionbuilder_style() {
    check(
        "01_01_first200.bvh",
        include_str!("fixtures/mocap/01_01_first200.bvh"),
    );
}
