//! Scenarios made from files a user brings: a glTF character standing in its rest pose with the
//! ground under its feet, a glTF scene, a BVH clip with chosen key frames.

mod common;

use std::path::Path;

use poise_core::io::gltf_export::scene_to_glb;
use poise_core::io::gltf_scene::read_gltf_scene;
use poise_core::io::mesh::ReadLimits;
use poise_core::planner::pipeline::plan_scenario;
use poise_core::scenario::{load_scenario, parse_scenario, LoadedScenario};
use poise_core::Error;

fn fixtures() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

fn load(json: &str) -> poise_core::Result<LoadedScenario> {
    let spec = parse_scenario(json, "import.json")?;
    load_scenario(&spec, &|p: &str| {
        std::fs::read(fixtures().join(p)).map_err(|e| Error::new(p, "", e.to_string()))
    })
}

fn scenario(character: &str, poses: &str, scene: &str, frames: usize) -> String {
    format!(
        r#"{{"format": "poise-scenario", "version": 1, "name": "import", "title": "Imported",
            "character": {character}, "poses": {poses}, "scene": {scene},
            "frames": {frames}, "duration_s": 1.0}}"#
    )
}

#[test]
fn a_gltf_character_stands_on_a_ground_put_under_its_feet_and_plans_still() {
    let json = scenario(
        r#"{"kind": "gltf", "file": "characters/RiggedFigure.glb"}"#,
        r#"{"kind": "standing", "count": 2}"#,
        r#"{"ground_under_feet": true}"#,
        16,
    );
    let sc = load(&json).unwrap();
    assert_eq!(sc.poses.len(), 2);
    assert!(sc
        .poses
        .iter()
        .all(|p| p.contacts.iter().filter(|c| c.active == Some(true)).count() == 2));
    let out = poise_core::planner::control::unbounded(|c| plan_scenario(&sc, &sc.spec.params, c))
        .unwrap()
        .output;
    let m = &out.final_.summary;
    // Standing still: the feet carry the weight, nothing penetrates.
    assert!(m.max_force_residual_pct_weight < 1.0, "{m:?}");
    assert!(m.max_penetration_m <= 1e-3, "{m:?}");
    assert_eq!((m.friction_cone_violations, m.pull_violations), (0, 0));
}

#[test]
fn a_gltf_scene_reads_back_the_triangles_it_was_written_with() {
    let sc = load(&scenario(
        r#"{"kind": "rocketbox-urdf", "file": "itomp/rocketbox_male.urdf"}"#,
        r#"{"kind": "rbprm", "file": "itomp/truck.prm"}"#,
        r#"{"meshes": [{"file": "itomp/truck_simple.dae", "transform": "itomp:truck_simple.dae"}]}"#,
        20,
    ))
    .unwrap();
    let glb = scene_to_glb(&sc.scene);
    let parts = read_gltf_scene(&glb, "truck.glb", &ReadLimits::default()).unwrap();
    let tris: usize = parts.iter().map(|p| p.indices.len()).sum();
    assert_eq!(tris, sc.scene.triangle_count());
    let (lo, hi) = sc.scene.bounds().unwrap();
    let mut blo = glam::DVec3::splat(f64::INFINITY);
    let mut bhi = -blo;
    for p in parts.iter().flat_map(|p| &p.positions) {
        blo = blo.min(*p);
        bhi = bhi.max(*p);
    }
    assert!(
        (blo - lo).abs().max_element() < 1e-4 && (bhi - hi).abs().max_element() < 1e-4,
        "{blo} {bhi} vs {lo} {hi}"
    );

    // Bad files are errors that name the file.
    let e = read_gltf_scene(b"not a gltf", "bad.glb", &ReadLimits::default()).unwrap_err();
    assert!(e.to_string().contains("bad.glb"), "{e}");
    let small = ReadLimits {
        max_triangles: 10,
        ..ReadLimits::default()
    };
    assert!(read_gltf_scene(&glb, "truck.glb", &small).is_err());
}

/// The first 200 frames of CMU 01_01 with `frames` (a JSON list) as key frames, on a ground
/// under its feet.
fn clip(frames: &str) -> poise_core::Result<LoadedScenario> {
    load(&scenario(
        r#"{"kind": "bvh", "file": "mocap/01_01_first200.bvh"}"#,
        &format!(r#"{{"kind": "bvh-frames", "frames": {frames}}}"#),
        r#"{"ground_under_feet": true}"#,
        30,
    ))
}

#[test]
fn a_bvh_clip_gives_the_chosen_key_frames_with_the_ground_under_its_feet() {
    let sc = clip("[0, 60, 120]").unwrap();
    assert_eq!(sc.poses.len(), 3);
    assert!(sc.scene.pieces().len() == 1, "one ground half-space");
    let bad = clip("[0, 5000]").unwrap_err();
    assert!(bad.to_string().contains("frame 5000"), "{bad}");
}

#[test]
fn a_bvh_clips_key_frames_keep_its_timing_and_must_increase() {
    // 40 and 80 frames of the clip: a third and two thirds of the scenario's duration.
    let sc = clip("[0, 40, 120]").unwrap();
    let d = &sc.durations;
    assert_eq!(d.len(), 2);
    assert!((d[1] / d[0] - 2.0).abs() < 1e-12, "{d:?}");
    assert!((d[0] + d[1] - sc.spec.duration_s).abs() < 1e-12, "{d:?}");
    let text = clip("[0, 120, 60]").unwrap_err().to_string();
    assert!(
        text.contains("poses.frames[2]") && text.contains("must increase"),
        "{text}"
    );
}
