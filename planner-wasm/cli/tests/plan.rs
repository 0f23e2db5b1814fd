//! `poise plan`, `poise scenarios` and the interchange files, through the built binary.
//!
//! One plan of the built-in `walk` (the smallest scenario, about a second) is shared by most
//! tests; one more plans a copy of walk, given by path, with an extra box and `--fps`.

use poise_core::io::bvh::parse_bvh;
use poise_core::io::urdf::{parse_urdf, UrdfJointType};
use poise_core::scenario::{load_scenario, parse_scenario, LoadedScenario};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

fn poise(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_poise"))
        .args(args)
        .output()
        .expect("the poise binary runs")
}

fn scenario_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../public/scenarios")
}

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("poise-cli-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The output folder of `poise plan walk`, planned once.
fn walk_out() -> &'static Path {
    static OUT: OnceLock<PathBuf> = OnceLock::new();
    OUT.get_or_init(|| {
        let out = tmp("walk");
        let o = poise(&["plan", "walk", "--out", out.to_str().unwrap(), "--quiet"]);
        assert!(
            o.status.success(),
            "poise plan walk failed: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(
            stdout.contains("max_force_residual_pct_weight") && stdout.contains("phase 3"),
            "no summary table on stdout:\n{stdout}"
        );
        out
    })
}

fn load(path: &Path) -> LoadedScenario {
    let text = std::fs::read_to_string(path).unwrap();
    let spec = parse_scenario(&text, "test").unwrap();
    let dir = path.parent().unwrap().to_path_buf();
    load_scenario(&spec, &|p: &str| {
        std::fs::read(dir.join(p)).map_err(|e| poise_core::Error::new(p, "", e.to_string()))
    })
    .unwrap()
}

fn result(out: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("result.json")).unwrap()).unwrap()
}

/// Header and rows of motion.csv.
fn csv(out: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(out.join("motion.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn plan_writes_every_file() {
    let out = walk_out();
    for f in [
        "result.json",
        "repair.json",
        "model.urdf",
        "motion.csv",
        "scene.obj",
        "motion.bvh",
        "motion.glb",
        "motion.json",
    ] {
        let len = std::fs::metadata(out.join(f))
            .unwrap_or_else(|_| panic!("{f} missing"))
            .len();
        assert!(len > 0, "{f} is empty");
    }
}

#[test]
fn result_json_has_the_required_keys() {
    let r = result(walk_out());
    let m = &r["metrics"];
    for k in [
        "max_penetration_m",
        "max_self_penetration_m",
        "max_force_residual_pct_weight",
        "rms_force_residual_pct_weight",
        "max_moment_residual_Nm",
        "max_contact_slip_m",
    ] {
        let v = m[k]
            .as_f64()
            .unwrap_or_else(|| panic!("metrics.{k}: {}", m[k]));
        assert!(v.is_finite() && v >= 0.0, "metrics.{k} = {v}");
    }
    for k in [
        "friction_cone_violations",
        "pull_violations",
        "joint_limit_violations",
        "torque_limit_violations",
    ] {
        assert!(m[k].is_u64(), "metrics.{k}: {}", m[k]);
    }
    assert_eq!(r["solver"], "fast");
    assert_eq!(r["threads"], 2);
    assert_eq!(r["seed"], 1);
    assert_eq!(r["scenario"], "walk");
    assert_eq!(r["format"], "poise-result");
    assert!(r["poise"].as_str().unwrap().starts_with("poise-core "));
    assert_eq!(r["frames"], 64);
    assert_eq!(r["per_frame"]["t"].as_array().unwrap().len(), 64);
    for phase in ["phase1", "phase2", "phase3", "total"] {
        assert!(r["timings_ms"][phase].as_f64().unwrap() >= 0.0);
    }
    // The maxima are the maxima of the per-frame values.
    let pf = &r["per_frame"]["final"];
    let max = |k: &str| {
        pf[k]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .fold(0.0, f64::max)
    };
    assert_eq!(
        max("force_residual_pct_weight"),
        m["max_force_residual_pct_weight"].as_f64().unwrap()
    );
    assert_eq!(
        max("moment_residual_nm"),
        m["max_moment_residual_Nm"].as_f64().unwrap()
    );
    // Naturalness of a mocap scenario: phase 1 and final, over the captured frames.
    let n = &r["naturalness"];
    let sc = load(&scenario_dir().join("walk.json"));
    assert_eq!(
        n["reference_frames"].as_u64().unwrap() as usize,
        sc.reference_motion.len()
    );
    for s in ["initial", "final"] {
        for k in ["rms_joint_error_deg", "rms_com_error_cm"] {
            let v = n[s][k].as_f64().unwrap();
            assert!(v.is_finite() && v > 0.0, "naturalness.{s}.{k} = {v}");
        }
    }
}

/// The values of a JSON array, each converted by `f`.
fn values<T>(v: &Value, f: impl Fn(&Value) -> Option<T>) -> Vec<T> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| f(x).unwrap())
        .collect()
}

/// motion.json (what `<poise-player>` plays): the final plan's frames, its character and every
/// array at its documented size; the stored body poses are those of the capsules' bodies and
/// their quaternions are unit.
#[test]
fn motion_json_holds_the_final_motion_at_the_documented_sizes() {
    let out = walk_out();
    let r = result(out);
    let j: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("motion.json")).unwrap()).unwrap();
    assert_eq!(j["format"], "poise-motion");
    assert_eq!(j["version"], 1);
    assert_eq!(j["scenario"], "walk");
    let c = &j["character"];
    let nv = c["nv"].as_u64().unwrap() as usize;
    assert_eq!(nv, r["dof"].as_u64().unwrap() as usize);
    let p = c["contactPoints"].as_array().unwrap().len();
    let m = &j["motion"];
    let frames = m["frames"].as_u64().unwrap() as usize;
    assert_eq!(frames, 64);
    let len = |k: &str| {
        m[k].as_array()
            .unwrap_or_else(|| panic!("motion.{k}"))
            .len()
    };
    let mut bodies = values(&c["capsules"], |k| k["body"].as_u64());
    bodies.sort_unstable();
    bodies.dedup();
    let stored = values(&m["bodies"], Value::as_u64);
    assert_eq!(stored, bodies);
    for (k, n) in [
        ("t", frames),
        ("q", frames * nv),
        ("bodyPoses", frames * bodies.len() * 7),
        ("com", frames * 3),
        ("contactPositions", frames * p * 3),
        ("contactForces", frames * p * 3),
        ("contactActive", frames * p),
        ("friction", frames * p),
        ("contactNormals", frames * p * 3),
    ] {
        assert_eq!(len(k), n, "motion.{k}");
    }
    for k in [
        "penetration",
        "selfPenetration",
        "forceResidualPct",
        "momentResidual",
        "torqueCost",
    ] {
        assert_eq!(m["metrics"][k].as_array().unwrap().len(), frames, "{k}");
    }
    let t0 = r["per_frame"]["t"][frames - 1].as_f64().unwrap();
    assert!((m["t"][frames - 1].as_f64().unwrap() - t0).abs() < 1e-6);
    let poses = values(&m["bodyPoses"], Value::as_f64);
    for pose in poses.chunks(7) {
        let n = pose[3..].iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!((n - 1.0).abs() < 5e-4, "quaternion norm {n}");
    }
    // The residual column is the final plan's, rounded.
    let res = &r["per_frame"]["final"]["force_residual_pct_weight"];
    for f in 0..frames {
        let a = m["metrics"]["forceResidualPct"][f].as_f64().unwrap();
        assert!((a - res[f].as_f64().unwrap()).abs() < 1e-4, "frame {f}");
    }
}

/// The documented columns of motion.csv, built from model.urdf as read back by Poise's reader:
/// its non-fixed joints after the six of the floating base.
#[test]
fn csv_header_is_the_documented_columns_and_matches_the_urdf() {
    let out = walk_out();
    let urdf = parse_urdf(
        &std::fs::read_to_string(out.join("model.urdf")).unwrap(),
        "model.urdf",
    )
    .unwrap();
    let moving: Vec<_> = urdf
        .joints
        .iter()
        .filter(|j| j.kind != UrdfJointType::Fixed)
        .collect();
    assert!(moving[..3]
        .iter()
        .all(|j| j.kind == UrdfJointType::Prismatic));
    let joints: Vec<String> = moving[6..].iter().map(|j| j.name.clone()).collect();
    let links: Vec<String> = urdf
        .links
        .iter()
        .filter(|l| l.name.contains("_cp_"))
        .map(|l| l.name.clone())
        .collect();
    assert_eq!(links.len(), 16, "4 contact points on each of 4 limbs");
    let mut expected: Vec<String> = ["t", "base_x", "base_y", "base_z"]
        .iter()
        .chain(&["base_qx", "base_qy", "base_qz", "base_qw"])
        .map(|s| s.to_string())
        .collect();
    expected.extend(joints.iter().cloned());
    expected.extend(
        [
            "base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz",
        ]
        .map(String::from),
    );
    expected.extend(joints.iter().map(|j| format!("v_{j}")));
    expected.extend(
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
    expected.extend(joints.iter().map(|j| format!("a_{j}")));
    for l in &links {
        expected.extend([format!("{l}_fx"), format!("{l}_fy"), format!("{l}_fz")]);
    }
    let (header, rows) = csv(out);
    assert_eq!(header, expected);
    assert_eq!(rows.len(), 64);
    assert!(rows.iter().all(|r| r.len() == header.len()));
    // Some contact force is non-zero (the character stands on the ground).
    let f0 = header.iter().position(|h| h.ends_with("_fz")).unwrap();
    assert!(rows.iter().any(|r| r[f0..].iter().any(|x| x.abs() > 1.0)));
}

/// Velocity and acceleration columns against 5-point central differences of the columns they
/// derive from, at frames whose stencil stays inside one keyframe interval (the trajectory is a
/// cubic there, so the stencil is exact up to the CSV's 9 decimals).
#[test]
fn csv_velocities_and_accelerations_are_derivatives_of_positions() {
    let out = walk_out();
    let (header, rows) = csv(out);
    let r = result(out);
    let keys: Vec<f64> = r["keyframe_times"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(keys.len() >= 3);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let h = rows[1][0] - rows[0][0];
    let d5 = |c: usize, i: usize| {
        (-rows[i + 2][c] + 8.0 * rows[i + 1][c] - 8.0 * rows[i - 1][c] + rows[i - 2][c])
            / (12.0 * h)
    };
    let inside: Vec<usize> = (2..rows.len() - 2)
        .filter(|&i| {
            let (a, b) = (rows[i - 2][0], rows[i + 2][0]);
            !keys.iter().any(|&k| k > a - 1e-9 && k < b + 1e-9)
        })
        .collect();
    assert!(
        inside.len() > rows.len() / 2,
        "{} rows checked",
        inside.len()
    );
    let mut pairs: Vec<(String, String, f64)> = vec![];
    let joint_cols: Vec<String> = header
        .iter()
        .filter(|h| header.contains(&format!("v_{h}")))
        .cloned()
        .collect();
    assert!(joint_cols.len() > 50);
    for j in &joint_cols {
        pairs.push((j.clone(), format!("v_{j}"), 1e-6));
        pairs.push((format!("v_{j}"), format!("a_{j}"), 1e-6));
    }
    // The base columns are not cubics (the orientation enters), so the stencil leaves an
    // O(h^4) error: looser (measured: below 1e-6 of the column's largest value).
    for a in ["x", "y", "z"] {
        pairs.push((format!("base_{a}"), format!("base_v{a}"), 1e-5));
        pairs.push((format!("base_v{a}"), format!("base_a{a}"), 1e-5));
        pairs.push((format!("base_w{a}"), format!("base_alpha{a}"), 1e-5));
    }
    let mut checked = 0;
    for (p, d, tol) in &pairs {
        let (cp, cd) = (col(p), col(d));
        let scale = rows.iter().map(|r| r[cd].abs()).fold(1.0, f64::max);
        for &i in &inside {
            let fd = d5(cp, i);
            assert!(
                (fd - rows[i][cd]).abs() <= tol * scale,
                "{d} at t = {}: column {} vs finite difference of {p} {fd}",
                rows[i][0],
                rows[i][cd]
            );
            checked += 1;
        }
    }
    // Angular velocity from the quaternion columns: omega = 2 q' q*.
    let q = |i: usize| {
        let c = ["base_qw", "base_qx", "base_qy", "base_qz"].map(|n| rows[i][col(n)]);
        glam::DQuat::from_xyzw(c[1], c[2], c[3], c[0])
    };
    for &i in &inside {
        let dq = (q(i + 1) - q(i - 1)) * (1.0 / (2.0 * h));
        let w = dq * q(i).conjugate() * 2.0;
        let expected = glam::DVec3::new(
            rows[i][col("base_wx")],
            rows[i][col("base_wy")],
            rows[i][col("base_wz")],
        );
        let got = glam::DVec3::new(w.x, w.y, w.z);
        assert!(
            (got - expected).length() <= 1e-2 * (1.0 + expected.length()),
            "omega at row {i}: {got} vs {expected}"
        );
    }
    assert!(checked > 1000);
}

fn obj_counts(text: &str) -> (usize, usize) {
    let count = |p: &str| text.lines().filter(|l| l.starts_with(p)).count();
    (count("v "), count("f "))
}

#[test]
fn scene_obj_bvh_and_glb_read_back() {
    let out = walk_out();
    let sc = load(&scenario_dir().join("walk.json"));
    let (_, faces) = obj_counts(&std::fs::read_to_string(out.join("scene.obj")).unwrap());
    assert_eq!(faces, sc.scene.triangle_count());
    let bvh = parse_bvh(
        &std::fs::read_to_string(out.join("motion.bvh")).unwrap(),
        "motion.bvh",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(bvh.frames.len(), 64);
    let r = result(out);
    let t = r["per_frame"]["t"].as_array().unwrap();
    let dt = t[1].as_f64().unwrap() - t[0].as_f64().unwrap();
    assert!((bvh.frame_time - dt).abs() < 1e-6);
    let glb = std::fs::read(out.join("motion.glb")).unwrap();
    let g = gltf::Gltf::from_slice(&glb).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(g.animations().count(), 1);
    let anim = g.animations().next().unwrap();
    assert!(anim.channels().count() > 10);
    // The animation's time input spans the motion.
    let input = anim.samplers().next().unwrap().input();
    assert_eq!(input.count(), 64);
    let max = input.max().unwrap();
    let end = t.last().unwrap().as_f64().unwrap() - t[0].as_f64().unwrap();
    assert!(
        (max[0].as_f64().unwrap() - end).abs() < 1e-5,
        "{max:?} vs {end}"
    );
}

/// A copy of walk given by path, its files named by absolute path, with a box far from the
/// character and `--fps 20`.
#[test]
fn plan_by_path_with_fps_and_a_box() {
    let dir = tmp("by-path");
    let mut spec: Value =
        serde_json::from_str(&std::fs::read_to_string(scenario_dir().join("walk.json")).unwrap())
            .unwrap();
    let bvh = scenario_dir().join("../mocap/131_02.bvh");
    spec["character"]["file"] = bvh.to_str().unwrap().into();
    spec["scene"]["boxes"] = serde_json::json!([
        {"name": "crate", "center": [10.0, 0.0, 0.5], "half_extents": [0.5, 0.5, 0.5]}
    ]);
    let file = dir.join("walk-box.json");
    std::fs::write(&file, serde_json::to_string_pretty(&spec).unwrap()).unwrap();
    let out = dir.join("out");
    let o = poise(&[
        "plan",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--fps",
        "20",
        "--threads",
        "1",
        "--seed",
        "7",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let duration = spec["duration_s"].as_f64().unwrap();
    let frames = (duration * 20.0).round() as usize + 1;
    let (_, rows) = csv(&out);
    assert_eq!(rows.len(), frames);
    let r = result(&out);
    assert_eq!(r["frames"].as_u64().unwrap() as usize, frames);
    assert_eq!(r["threads"], 1);
    assert_eq!(r["seed"], 7);
    let sc = load(&file);
    let (verts, faces) = obj_counts(&std::fs::read_to_string(out.join("scene.obj")).unwrap());
    assert_eq!(faces, sc.scene.triangle_count());
    assert!(faces >= 2 + 12, "ground and box: {faces}");
    assert!(verts >= 4 + 8);
}

fn fails_naming(args: &[&str], needle: &str) {
    let o = poise(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{args:?} succeeded");
    assert!(
        err.contains(needle),
        "{args:?}: stderr does not name {needle}:\n{err}"
    );
}

#[test]
fn bad_inputs_fail_naming_the_file_and_field() {
    let dir = tmp("bad");
    let out = dir.join("out");
    let out = out.to_str().unwrap();
    fails_naming(
        &["plan", "/nonexistent/nowhere.json", "--out", out],
        "/nonexistent/nowhere.json",
    );
    fails_naming(
        &["plan", "no-such-scenario", "--out", out],
        "no-such-scenario",
    );
    let walk = std::fs::read_to_string(scenario_dir().join("walk.json")).unwrap();
    // A file the scenario names does not exist.
    let missing = dir.join("missing-character.json");
    let mut spec: Value = serde_json::from_str(&walk).unwrap();
    spec["character"]["file"] = "gone/131_99.bvh".into();
    std::fs::write(&missing, spec.to_string()).unwrap();
    fails_naming(
        &["plan", missing.to_str().unwrap(), "--out", out],
        "gone/131_99.bvh",
    );
    // Invalid JSON: the file and the line.
    let broken = dir.join("broken.json");
    std::fs::write(&broken, walk.replacen("\"frames\"", "\"frames\" 3,", 1)).unwrap();
    fails_naming(
        &["plan", broken.to_str().unwrap(), "--out", out],
        "broken.json",
    );
    fails_naming(&["plan", broken.to_str().unwrap(), "--out", out], "line ");
    // A wrong field.
    let field = dir.join("field.json");
    let mut spec: Value = serde_json::from_str(&walk).unwrap();
    spec["frames"] = 1.into();
    std::fs::write(&field, spec.to_string()).unwrap();
    fails_naming(&["plan", field.to_str().unwrap(), "--out", out], "frames");
    let mut spec: Value = serde_json::from_str(&walk).unwrap();
    spec["framez"] = 3.into();
    std::fs::write(&field, spec.to_string()).unwrap();
    fails_naming(&["plan", field.to_str().unwrap(), "--out", out], "framez");
    // A thread count of none, or of thousands, is refused by name (not run on one thread).
    for n in ["0", "999", "two"] {
        fails_naming(&["plan", "walk", "--out", out, "--threads", n], "--threads");
    }
    assert!(!Path::new(out).join("result.json").exists());
}

#[test]
fn plan_refuses_to_overwrite_an_earlier_run_unless_forced() {
    let out = walk_out();
    let before = std::fs::read(out.join("result.json")).unwrap();
    let o = poise(&["plan", "walk", "--out", out.to_str().unwrap(), "--quiet"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "overwrote without --force");
    assert!(
        err.contains("already holds result.json") && err.contains("--force"),
        "{err}"
    );
    assert_eq!(std::fs::read(out.join("result.json")).unwrap(), before);
    // --force overwrites (into a copy, so that the other tests keep reading walk_out()).
    let copy = tmp("force");
    std::fs::write(copy.join("motion.csv"), "old").unwrap();
    let args = ["plan", "walk", "--out", copy.to_str().unwrap(), "--quiet"];
    assert!(!poise(&args).status.success());
    let o = poise(&[&args[..], &["--force", "--time-budget", "1"]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_ne!(std::fs::read(copy.join("motion.csv")).unwrap(), b"old");
}

#[test]
fn scenarios_lists_the_built_in_ones() {
    let o = poise(&["scenarios"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    for (name, dof) in [
        ("climb", 42),
        ("truck", 42),
        ("crawl", 42),
        ("walk", 66),
        ("suitcase", 66),
        ("iron-beam", 66),
        ("push", 66),
    ] {
        let line = text
            .lines()
            .find(|l| l.starts_with(&format!("{name} ")))
            .unwrap_or_else(|| panic!("{name} not listed:\n{text}"));
        assert!(line.trim_end().ends_with(&format!(" {dof}")), "{line}");
    }
    let empty = tmp("empty-dir");
    let o = poise(&["scenarios", "--dir", empty.to_str().unwrap()]);
    assert!(!o.status.success());
}

fn has_pinocchio() -> bool {
    Command::new("python3")
        .args(["-c", "import pinocchio"])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// The balance residual of every frame recomputed by Pinocchio from model.urdf + motion.csv
/// agrees with result.json; and a contact force changed by 5 N in one frame makes it disagree.
#[test]
fn pinocchio_agrees_with_the_balance_residual() {
    if !has_pinocchio() {
        println!(
            "skipped: pinocchio not installed (scripts/setup.sh installs it: pip install pin)"
        );
        return;
    }
    let script =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scripts/check_residual_pinocchio.py");
    let out = walk_out();
    let o = Command::new("python3")
        .arg(&script)
        .arg(out)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(text.contains("64 of 64 frames agree"), "{text}");

    // Tamper with one force of frame 30 in a copy.
    let bad = tmp("tampered");
    for f in ["model.urdf", "result.json"] {
        std::fs::copy(out.join(f), bad.join(f)).unwrap();
    }
    let (header, mut rows) = csv(out);
    let c = header
        .iter()
        .position(|h| h == "left_foot_cp_1_fx")
        .unwrap();
    rows[30][c] += 5.0;
    let mut text = header.join(",") + "\n";
    for r in &rows {
        let cells: Vec<String> = r.iter().map(|x| format!("{x:.9}")).collect();
        text += &(cells.join(",") + "\n");
    }
    std::fs::write(bad.join("motion.csv"), text).unwrap();
    let o = Command::new("python3")
        .arg(&script)
        .arg(&bad)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{text}");
    assert!(
        text.contains("frame 30") && text.contains("63 of 64"),
        "{text}"
    );
}
