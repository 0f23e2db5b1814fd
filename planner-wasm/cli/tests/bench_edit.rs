//! `poise bench-edit` through the built binary: its record says what the warm re-plan did.

use serde_json::Value;
use std::path::Path;
use std::process::Command;

fn poise(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_poise"))
        .args(args)
        .output()
        .expect("the poise binary runs")
}

/// `poise bench-edit --scenario truck` with `extra`: the record it writes (its table on stdout).
fn truck_record(tag: &str, extra: &[&str]) -> Value {
    let json =
        Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("poise-cli-bench-edit-{tag}.json"));
    let _ = std::fs::remove_file(&json);
    let mut args = vec![
        "bench-edit",
        "--scenario",
        "truck",
        "--json",
        json.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = poise(&args);
    assert!(
        o.status.success(),
        "poise bench-edit failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("warm ms") && stdout.contains("truck"),
        "{stdout}"
    );
    let records: Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    records.as_array().expect("a list")[0].clone()
}

#[test]
fn the_re_plan_after_turning_a_head_changes_only_the_two_segments_beside_it() {
    let r = &truck_record("head", &[]);
    assert_eq!(r["scenario"], "truck");
    // Truck's 8 key poses: the middle one (4) is edited, so segments 3 and 4 are planned again.
    assert_eq!(r["edited_pose"], 4);
    assert_eq!(r["edit"]["kind"], "head");
    assert_eq!(r["edit"]["joint"], "head_z_joint");
    assert_eq!(r["reoptimised_segments"], serde_json::json!([3, 4]));
    assert!(r["frames_changed"].as_u64().unwrap() > 0, "{r}");
    assert_eq!(r["frames_changed_outside_reoptimised_segments"], 0, "{r}");
    assert_eq!(r["warm"]["phase3_start"], "previous_plan", "{r}");
    assert_eq!(r["cold"]["phase3_start"], "phase2", "{r}");
    for side in ["warm", "cold"] {
        for key in ["plan_ms", "wall_ms"] {
            assert!(r[side][key].as_f64().unwrap() > 0.0, "{side} {key}: {r}");
        }
        assert!(r[side]["metrics"]["max_force_residual_pct_weight"].is_f64());
    }
}

#[test]
fn a_hand_dragged_at_the_middle_pose_of_truck_is_re_planned_there_only() {
    let r = &truck_record("hand", &["--edit", "hand"]);
    // Truck's pose 4 stands on its feet: the left hand is free, and dragging it moves no hold.
    assert_eq!(r["edit"]["kind"], "hand");
    assert_eq!(r["edit"]["limb"], "left_hand");
    assert_eq!(r["edit"]["in_contact"], false);
    assert_eq!(r["reoptimised_segments"], serde_json::json!([3, 4]));
    assert!(r["frames_changed"].as_u64().unwrap() > 0, "{r}");
    assert_eq!(r["frames_changed_outside_reoptimised_segments"], 0, "{r}");
}

#[test]
fn a_zero_angle_is_refused_by_name() {
    let o = poise(&["bench-edit", "--scenario", "truck", "--angle", "0"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--angle"));
}
