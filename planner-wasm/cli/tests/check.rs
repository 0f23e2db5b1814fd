//! `poise check` through the built binary.

use std::path::Path;
use std::process::Command;

fn public(p: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../public")
        .join(p)
        .display()
        .to_string()
}

#[test]
fn valid_files_pass_and_a_truncated_one_is_named() {
    let ok = Command::new(env!("CARGO_BIN_EXE_poise"))
        .args([
            "check",
            &public("characters/rocketbox_male.urdf"),
            &public("poses/climb.path"),
            &public("scenes/truck_simple.dae"),
            &public("scenarios/climb.json"),
        ])
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&ok.stdout);
    assert!(ok.status.success(), "{out}");
    assert_eq!(
        out.lines().filter(|l| l.starts_with("ok ")).count(),
        4,
        "{out}"
    );

    let dir = std::env::temp_dir().join(format!("poise-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cut = dir.join("cut.bvh");
    let text = std::fs::read_to_string(public("mocap/131_02.bvh")).unwrap();
    std::fs::write(&cut, &text[..text.len() / 3]).unwrap();
    let bad = Command::new(env!("CARGO_BIN_EXE_poise"))
        .args(["check", &cut.display().to_string()])
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&bad.stdout);
    assert!(!bad.status.success());
    assert!(out.contains("cut.bvh") && out.starts_with("error"), "{out}");
    std::fs::remove_dir_all(&dir).ok();
}
