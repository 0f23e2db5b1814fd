//! The built-in scenarios under `public/scenarios/` load from the repository's own files.

mod common;

use common::{load, scenario_dir};
use poise_core::model::Limb;
use poise_core::scenario::{load_scenario, parse_scenario};
use poise_core::Error;

#[test]
fn rbprm_scenarios_load_with_the_papers_character_and_scenes() {
    for (name, poses, tris) in [("climb", 22, 290), ("truck", 8, 484), ("crawl", 28, 26)] {
        let s = load(name);
        assert_eq!(s.model.nv(), 42, "{name}");
        assert_eq!(s.poses.len(), poses, "{name}");
        assert_eq!(s.scene.triangle_count(), tris, "{name}");
        assert_eq!(s.durations.len(), poses - 1);
        assert!((s.durations.iter().sum::<f64>() - s.spec.duration_s).abs() < 1e-9);
    }
    // Climb's feet stand on the holds with a line across the sole under the ankle, in place of
    // the sole's four corners, and the character report says so.
    let climb = load("climb");
    for ee in &climb.model.end_effectors {
        let foot = matches!(ee.limb, Limb::LeftFoot | Limb::RightFoot);
        assert_eq!(
            ee.contact_points.len(),
            if foot { 2 } else { 4 },
            "{}",
            ee.name
        );
        if foot {
            assert!(ee
                .contact_points
                .iter()
                .all(|p| p.y == 0.0 && p.x.abs() == 0.08));
        }
    }
    assert!(
        climb
            .character_report
            .iter()
            .any(|l| l.starts_with("left foot: 2 contact points from the scenario")),
        "{:?}",
        climb.character_report
    );
    // climb.path and dodge_short.prm state contacts; truck.prm has none (they are detected).
    assert!(climb.poses.iter().all(|p| p.contacts.len() == 4));
    assert!(load("truck").poses.iter().all(|p| p.contacts.is_empty()));
}

#[test]
fn mocap_scenarios_carry_their_payloads() {
    let walk = load("walk");
    let suitcase = load("suitcase");
    let beam = load("iron-beam");
    assert_eq!(walk.poses.len(), 2);
    assert!(
        walk.model.nv() >= 50,
        "a full-body mocap character, got {} dof",
        walk.model.nv()
    );
    assert!((walk.model.total_mass() - 75.0).abs() < 1e-9);
    assert!((suitcase.model.total_mass() - 90.0).abs() < 1e-9);
    assert!((beam.model.total_mass() - 100.0).abs() < 1e-9);
    assert_eq!(suitcase.model.capsules.len(), walk.model.capsules.len() + 1);
    // The load never counts as colliding with the hand and forearm that hold it, though the
    // BVH wrist is three single-axis joints and only the last carries the hand's capsule.
    for sc in [&suitcase, &beam] {
        let m = &sc.model;
        let load = m.capsules.len() - 1;
        let hand = m.capsules[load].joint;
        let mut forearm = m.joints[hand].parent;
        while let Some(j) = forearm.filter(|&j| !m.capsules.iter().any(|c| c.joint == j)) {
            forearm = m.joints[j].parent;
        }
        let forearm = forearm.expect("the hand has an arm");
        assert_ne!(
            m.joints[hand].parent,
            Some(forearm),
            "a capsule-less joint in between"
        );
        for (i, c) in m.capsules[..load].iter().enumerate() {
            if c.joint == hand || c.joint == forearm {
                assert!(
                    m.self_collision_exclusions.contains(&(i, load)),
                    "{}: capsule {i} on {} may collide with the load",
                    sc.spec.name,
                    m.joints[c.joint].name
                );
            }
        }
    }
    // The captured frames between the two key poses are the naturalness reference.
    assert_eq!(walk.reference_motion.len(), 56);
    assert!((walk.reference_motion.last().unwrap().0 - walk.spec.duration_s).abs() < 1e-9);
}

#[test]
fn a_malformed_scenario_names_the_file_and_the_problem() {
    let e = parse_scenario(
        "{\"format\": \"poise-scenario\", \"version\": 1",
        "broken.json",
    )
    .unwrap_err();
    assert_eq!(e.source, "broken.json");
    assert!(e.location.starts_with("line 1"), "{e}");
    let text = std::fs::read_to_string(scenario_dir().join("walk.json"))
        .unwrap()
        .replace("\"frames\": 64", "\"frames\": 1");
    let e = parse_scenario(&text, "walk.json").unwrap_err();
    assert_eq!(e.location, "frames");
    // A camera direction must be a direction.
    let text = std::fs::read_to_string(scenario_dir().join("push.json")).unwrap();
    assert!(parse_scenario(&text, "push.json")
        .unwrap()
        .view_from
        .is_some());
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["view_from"] = serde_json::json!([0.0, 0.0, 0.0]);
    let e = parse_scenario(&v.to_string(), "push.json").unwrap_err();
    assert_eq!(
        (e.source.as_str(), e.location.as_str()),
        ("push.json", "view_from")
    );
    // Contact points lie in the patch plane, one entry per limb.
    let climb = std::fs::read_to_string(scenario_dir().join("climb.json")).unwrap();
    let broken = |edit: &dyn Fn(&mut serde_json::Value)| {
        let mut v: serde_json::Value = serde_json::from_str(&climb).unwrap();
        edit(&mut v);
        parse_scenario(&v.to_string(), "climb.json").unwrap_err()
    };
    let e = broken(&|v| v["contact_points"][0]["points"][1] = serde_json::json!([0.0, 0.0, 0.01]));
    assert_eq!(e.location, "contact_points[0].points[1]", "{e}");
    assert!(e.message.contains("z = 0"), "{e}");
    let e = broken(&|v| v["contact_points"][1]["limb"] = serde_json::json!("left_foot"));
    assert_eq!(e.location, "contact_points[1].limb", "{e}");
    let e = broken(&|v| v["contact_points"][0]["points"] = serde_json::json!([]));
    assert_eq!(e.location, "contact_points[0].points", "{e}");
    let spec = parse_scenario(&climb, "climb.json").unwrap();
    let e = load_scenario(&spec, &|p: &str| Err(Error::new(p, "", "not found")))
        .err()
        .unwrap();
    assert_eq!(e.source, "../characters/rocketbox_male.urdf");
}

#[test]
fn the_apps_index_lists_every_scenario_file() {
    let dir = scenario_dir();
    let index: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("index.json")).unwrap()).unwrap();
    let mut listed: Vec<String> = index
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["name"].as_str().unwrap().to_string())
        .collect();
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".json") && n != "index.json")
        .map(|n| n.trim_end_matches(".json").to_string())
        .collect();
    listed.sort();
    files.sort();
    assert_eq!(listed, files);
    for name in &files {
        assert_eq!(
            load(name).spec.name,
            *name,
            "a scenario's name is its file name"
        );
    }
}

#[test]
fn every_key_pose_is_inside_its_characters_joint_ranges_and_the_widening_is_reported() {
    use poise_core::planner::repair::unwrap_angles;
    for name in ["walk", "truck", "crawl"] {
        let s = load(name);
        let mut prev: Option<Vec<f64>> = None;
        for (i, p) in s.poses.iter().enumerate() {
            let mut q = p.q.clone();
            unwrap_angles(&s.model, &mut q, prev.as_deref());
            for (j, joint) in s.model.joints.iter().enumerate() {
                let l = &joint.limits;
                assert!(
                    l.lower <= q[j] && q[j] <= l.upper,
                    "{name} pose {i} {}: {} outside {} .. {}",
                    joint.name,
                    q[j],
                    l.lower,
                    l.upper
                );
            }
            prev = Some(q);
        }
        // The captured walk bends its elbows about the axis the bind pose suggests is the
        // carrying angle; the RB-PRM poses leave the human ranges too (itomp-data.md).
        let head = s
            .character_report
            .iter()
            .position(|l| l.starts_with("joint ranges widened"))
            .unwrap_or_else(|| panic!("{name}: {:?}", s.character_report));
        assert!(s.character_report[head + 1].contains("widened to"));
    }
    let walk = load("walk");
    assert!(walk
        .character_report
        .iter()
        .any(|l| l.contains("Elbow:Zrotation")));
}

#[test]
fn key_poses_written_to_json_and_read_back_are_the_same_to_the_bit() {
    // The page gets the key poses as JSON and sends them back to plan; a project file holds
    // them too. A value read back one ulp off plans a (slightly) different motion.
    for name in ["climb", "walk"] {
        let sc = load(name);
        let text = serde_json::to_string(&sc.poses).unwrap();
        let back: Vec<poise_core::planner::problem::KeyPose> = serde_json::from_str(&text).unwrap();
        let differ = sc
            .poses
            .iter()
            .zip(&back)
            .flat_map(|(a, b)| a.q.iter().zip(&b.q))
            .filter(|(a, b)| a.to_bits() != b.to_bits())
            .count();
        assert_eq!(differ, 0, "{name}: {differ} joint values changed");
        assert_eq!(back, sc.poses, "{name}");
    }
}

/// Crawl names dodge's floor as its ground: the solid below it, not a two-sided surface. A name
/// no mesh part has is an error that lists the parts there are.
#[test]
fn crawl_stands_on_a_solid_ground_and_an_unknown_ground_part_is_named() {
    use poise_core::scene::PartKind;
    let crawl = load("crawl");
    let kinds: Vec<PartKind> = crawl.scene.parts().iter().map(|p| p.kind).collect();
    assert_eq!(
        kinds.iter().filter(|k| **k == PartKind::Ground).count(),
        1,
        "{kinds:?}"
    );
    // Drawn as the floor it is: all 26 triangles of the file.
    let shown = poise_core::planner::display::scene_display(&crawl.scene);
    assert_eq!(shown.indices.len(), 3 * 26);
    let dir = scenario_dir();
    let text = std::fs::read_to_string(dir.join("crawl.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["scene"]["ground_parts"] = serde_json::json!(["Floor"]);
    let spec = parse_scenario(&v.to_string(), "crawl.json").unwrap();
    let read = |p: &str| std::fs::read(dir.join(p)).map_err(|e| Error::new(p, "", e.to_string()));
    let e = load_scenario(&spec, &read).err().unwrap();
    assert_eq!(e.location, "ground_parts", "{e}");
    assert!(
        e.message.contains("\"Floor\"") && e.message.contains("Plane_001/Plane.001"),
        "{e}"
    );
}

/// Climb's key pose 17 puts the left foot on the hold the right foot leaves there: the schedule
/// lets the right foot go one keyframe interval early (a handover). No other built-in scenario
/// has one limb take another's spot.
#[test]
fn climb_hands_the_right_foots_hold_to_the_left_foot_at_key_pose_17() {
    use poise_core::planner::plan::contact_schedule;
    use poise_core::planner::repair::repair;
    for name in ["climb", "crawl", "truck", "walk", "push"] {
        let s = load(name);
        let (poses, _) = repair(&s.model, &s.scene, &s.poses, &s.spec.params.repair).unwrap();
        let schedule = contact_schedule(&s.model, &s.scene, &poses, &s.spec.params);
        let effector = |limb| {
            s.model
                .end_effectors
                .iter()
                .position(|e| e.limb == limb)
                .unwrap()
        };
        let expected = if name == "climb" {
            vec![(16, effector(Limb::RightFoot), effector(Limb::LeftFoot))]
        } else {
            vec![]
        };
        assert_eq!(schedule.handovers, expected, "{name}");
    }
}
