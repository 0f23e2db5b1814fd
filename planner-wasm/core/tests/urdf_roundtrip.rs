//! URDF export → own reader round trip, and malformed URDF inputs.

use poise_core::character::from_gltf::{build_from_gltf, GltfOptions};
use poise_core::character::rocketbox::{build_rocketbox, RocketboxOptions};
use poise_core::io::urdf::{parse_urdf, UrdfJointType};
use poise_core::io::urdf_export::export_urdf;
use poise_core::model::{Model, Payload};

fn roundtrip(m: &Model) {
    let text = export_urdf(m);
    let u = parse_urdf(&text, "export.urdf").unwrap();
    u.validate_inertials().unwrap();
    assert_eq!(u.links[u.root].name, "world");
    let movable: Vec<_> = u
        .joints
        .iter()
        .filter(|j| j.kind != UrdfJointType::Fixed)
        .collect();
    assert_eq!(movable.len(), m.nv());
    for (j, joint) in m.joints.iter().enumerate() {
        let uj = movable[j];
        assert_eq!(uj.name, joint.name);
        assert!((uj.axis - joint.axis).length() < 1e-12);
        let (a, b) = (uj.origin, joint.placement);
        assert!(
            (a.translation - b.translation).length() < 1e-9,
            "{}",
            joint.name
        );
        assert!(
            (a.matrix3 - b.matrix3)
                .to_cols_array()
                .iter()
                .all(|x| x.abs() < 1e-9),
            "{}",
            joint.name
        );
        let parent_link = &u.links[uj.parent].name;
        match joint.parent {
            Some(p) => assert_eq!(parent_link, &format!("{}_link", m.joints[p].name)),
            None => assert_eq!(parent_link, "world"),
        }
        let link = &u.links[uj.child];
        match link.inertial {
            Some(i) => {
                assert!((i.mass - joint.body.mass).abs() < 1e-12 * joint.body.mass.max(1.0));
                assert!((i.origin.translation - joint.body.com).length() < 1e-12);
                assert!((i.inertia - joint.body.inertia)
                    .to_cols_array()
                    .iter()
                    .all(|x| x.abs() < 1e-12));
            }
            None => assert_eq!(joint.body.mass, 0.0),
        }
    }
    for ee in &m.end_effectors {
        for k in 1..=ee.contact_points.len() {
            assert!(u.link_index(&format!("{}_cp_{k}", ee.name)).is_some());
        }
    }
    // Three collision elements per capsule.
    assert_eq!(text.matches("<collision").count(), 3 * m.capsules.len());
}

#[test]
fn rocketbox_roundtrip_with_payload() {
    let m = build_rocketbox(
        include_str!("fixtures/itomp/rocketbox_male.urdf"),
        "rocketbox_male.urdf",
        &RocketboxOptions::default(),
    )
    .unwrap();
    let hand = m.joint_index("left_hand_x_joint").unwrap();
    let suitcase = poise_core::model::Inertia {
        mass: 10.0,
        com: glam::DVec3::new(0.0, 0.0, -0.3),
        inertia: glam::DMat3::from_diagonal(glam::DVec3::splat(0.1)),
    };
    let m2 = m.with_payload(Payload {
        name: "suitcase".into(),
        joint: hand,
        inertia: suitcase,
        capsule: None,
    });
    roundtrip(&m);
    roundtrip(&m2);
    let u = parse_urdf(&export_urdf(&m2), "e.urdf").unwrap();
    let total: f64 = u
        .links
        .iter()
        .filter_map(|l| l.inertial.map(|i| i.mass))
        .sum();
    assert!((total - 85.0).abs() < 1e-9);
}

#[test]
fn gltf_roundtrip() {
    let c = build_from_gltf(
        include_bytes!("fixtures/characters/RiggedFigure.glb"),
        "RiggedFigure.glb",
        &GltfOptions::default(),
    )
    .unwrap();
    roundtrip(&c.model);
}

#[test]
fn malformed_urdf_errors_name_file_and_element() {
    let text = include_str!("fixtures/itomp/rocketbox_male.urdf");
    let e = parse_urdf(&text[..text.len() / 2], "rocketbox_male.urdf").unwrap_err();
    assert_eq!(e.source, "rocketbox_male.urdf");
    assert!(e.location.starts_with("line "), "{e}");
    let e = build_rocketbox(
        &text.replacen(
            "<parent link=\"pelvis_link\"/>",
            "<parent link=\"no_such_link\"/>",
            1,
        ),
        "r.urdf",
        &RocketboxOptions::default(),
    )
    .unwrap_err();
    assert!(
        e.location.contains("torso_z_joint") && e.message.contains("no_such_link"),
        "{e}"
    );
    let bad = text.replacen("<mass value=\"11.5\"/>", "<mass value=\"nan\"/>", 1);
    let e = parse_urdf(&bad, "r.urdf").unwrap_err();
    assert!(e.location.contains("pelvis_link"), "{e}");
    // A cycle: make the pelvis a child of the torso as well.
    let cyc = text.replacen(
        "<joint name=\"torso_z_joint\"",
        "<joint name=\"loop_joint\" type=\"fixed\"><parent link=\"torso_x_link\"/><child link=\"root_link\"/></joint>\n  <joint name=\"torso_z_joint\"",
        1,
    );
    let e = parse_urdf(&cyc, "cyc.urdf").unwrap_err();
    assert!(
        e.message.contains("cycle") || e.message.contains("loop"),
        "{e}"
    );
    assert!(e.location.contains("joint '"), "{e}");
}
