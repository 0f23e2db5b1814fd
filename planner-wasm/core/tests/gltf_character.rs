//! glTF skins: RiggedFigure (A-pose, 1.45 units) and RobotExpressive (T-pose, ~4.5 units).

use poise_core::character::assemble::forward_kinematics;
use poise_core::character::from_gltf::{build_from_gltf, GltfOptions};
use poise_core::character::humanoid::Segment;
use poise_core::model::Limb;

fn stature(m: &poise_core::Model) -> f64 {
    let w = forward_kinematics(&m.joints, &[]);
    let zs: Vec<f64> = m
        .frames
        .iter()
        .map(|f| (w[f.joint] * f.placement).translation.z)
        .collect();
    zs.iter().cloned().fold(f64::MIN, f64::max) - zs.iter().cloned().fold(f64::MAX, f64::min)
}

#[test]
fn rigged_figure() {
    let c = build_from_gltf(
        include_bytes!("fixtures/characters/RiggedFigure.glb"),
        "RiggedFigure.glb",
        &GltfOptions::default(),
    )
    .unwrap();
    println!(
        "{} DOF, {} | {:?}",
        c.model.nv(),
        c.scale_rule,
        c.model.provenance.notes
    );
    assert_eq!(c.joints.len(), 19);
    assert_eq!(c.scale, 1.0, "{}", c.scale_rule);
    assert!((c.model.total_mass() - 75.0).abs() < 1e-9);
    assert_eq!(c.model.end_effectors.len(), 4);
    // 6 base + 3 x (spine, chest, neck, head, 2 x (upper arm, forearm, hand, thigh, shank, foot, toe))
    assert_eq!(c.model.nv(), 6 + 3 * (4 + 2 * 7));
    assert!(c
        .joints
        .iter()
        .any(|j| j.name == "leg_joint_L_1" && j.segment == Some(Segment::LeftThigh) && j.primary));
    let s = stature(&c.model);
    assert!(s > 1.0 && s < 1.6, "{s}");
}

#[test]
fn robot_expressive_scaled() {
    let c = build_from_gltf(
        include_bytes!("fixtures/characters/RobotExpressive.glb"),
        "RobotExpressive.glb",
        &GltfOptions::default(),
    )
    .unwrap();
    println!(
        "{} DOF, {} | {:?}",
        c.model.nv(),
        c.scale_rule,
        c.model.provenance.notes
    );
    // Its inverse-bind space is not metric (the skeleton is 0.037 units tall there; the scene's
    // node scales make it ~4.5 units): the sanity rule scales it to 1.75 m.
    assert!(c.scale_rule.contains("to 1.75 m"), "{}", c.scale_rule);
    // Bones span less than the stature (the head top is above the head bone).
    let s = stature(&c.model);
    assert!(s > 1.2 && s < 1.75, "{s}");
    assert_eq!(c.joints.len(), 43);
    assert!(c.model.nv() >= 50);
    assert!((c.model.total_mass() - 75.0).abs() < 1e-9);
    let w = forward_kinematics(&c.model.joints, &[]);
    // Feet hang below the shanks in the model although the file parents them to the root bone.
    let foot = c.joints.iter().find(|j| j.name == "Foot.L").unwrap();
    let shank = c.joints.iter().find(|j| j.name == "LowerLeg.L").unwrap();
    assert!(c.model.is_ancestor(shank.joint, foot.joint));
    assert!(w[foot.joint].translation.z < w[shank.joint].translation.z);
    // Offsets reproduce the bind pose: the head bone is above the hips.
    let head = c.joints.iter().find(|j| j.name == "Head").unwrap();
    let hips = c.joints.iter().find(|j| j.name == "Hips").unwrap();
    assert!(
        (w[head.joint] * head.offset).translation.z
            > (w[hips.joint] * hips.offset).translation.z + 0.3
    );
    assert!(c.model.end_effector(Limb::RightHand).is_some());
    // Given height wins over the rule.
    let c2 = build_from_gltf(
        include_bytes!("fixtures/characters/RobotExpressive.glb"),
        "RobotExpressive.glb",
        &GltfOptions {
            height: Some(1.5),
            ..Default::default()
        },
    )
    .unwrap();
    assert!((c2.scale / c.scale - 1.5 / 1.75).abs() < 1e-9);
}

#[test]
fn glb_without_skin_is_an_error() {
    // A minimal valid GLB: JSON chunk only, one node, no skin.
    let json = br#"{"asset":{"version":"2.0"},"nodes":[{"name":"a"}],"scenes":[{"nodes":[0]}]}  "#;
    let mut glb = Vec::new();
    let total = 12 + 8 + json.len();
    glb.extend_from_slice(b"glTF");
    glb.extend_from_slice(&2u32.to_le_bytes());
    glb.extend_from_slice(&(total as u32).to_le_bytes());
    glb.extend_from_slice(&(json.len() as u32).to_le_bytes());
    glb.extend_from_slice(b"JSON");
    glb.extend_from_slice(json);
    let e = build_from_gltf(&glb, "noskin.glb", &GltfOptions::default()).unwrap_err();
    assert_eq!(e.source, "noskin.glb");
    assert!(e.message.contains("no skin"), "{e}");
    let e = build_from_gltf(b"garbage", "bad.glb", &GltfOptions::default()).unwrap_err();
    assert_eq!(e.source, "bad.glb");
}
