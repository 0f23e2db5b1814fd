//! The benchmark harness shared by the CLI and the wasm module: records for every kernel and
//! character, and the per-call arithmetic (checked with a fake clock).

use poise_core::bench_suite::{bench_collision, bench_kernels, build_character, CHARACTERS};
use std::cell::Cell;

const URDF: &str = include_str!("fixtures/itomp/rocketbox_male.urdf");
const BVH: &str = include_str!("fixtures/mocap/131_01.bvh");

/// A clock that advances 1 ms each time it is read: one timed loop of n calls then reads as
/// 1000 / n µs per call.
fn ticking() -> impl Fn() -> f64 {
    let t = Cell::new(0.0);
    move || {
        t.set(t.get() + 1.0);
        t.get()
    }
}

#[test]
fn kernel_records_cover_every_kernel_and_character() {
    let now = ticking();
    let recs = bench_kernels(&CHARACTERS, URDF, BVH, 4, "native", &now).unwrap();
    let kernels: Vec<&str> = recs
        .iter()
        .filter(|r| r.character == "rocketbox")
        .map(|r| r.kernel.as_str())
        .collect();
    assert!(kernels.contains(&"rnea") && kernels.contains(&"forward_kinematics"));
    assert_eq!(recs.len(), kernels.len() * CHARACTERS.len());
    for (name, dof) in [("rocketbox", 42), ("cmu", 66), ("test-humanoid", 36)] {
        let of: Vec<_> = recs.iter().filter(|r| r.character == name).collect();
        assert_eq!(of.len(), kernels.len(), "{name}");
        for r in of {
            assert_eq!(r.dof, dof, "{name}");
            assert_eq!(
                (r.iterations, r.threads, r.target.as_str()),
                (4, 1, "native")
            );
            assert_eq!(r.microseconds, 250.0, "{name} {}", r.kernel);
        }
    }
}

#[test]
fn real_clock_gives_finite_timings() {
    let t0 = std::time::Instant::now();
    let now = move || t0.elapsed().as_secs_f64() * 1e3;
    let recs = bench_kernels(&["test-humanoid"], "", "", 3, "native", &now).unwrap();
    assert!(recs
        .iter()
        .all(|r| r.microseconds.is_finite() && r.microseconds >= 0.0));
    let scenes = [(
        "truck_simple",
        include_str!("fixtures/itomp/truck_simple.dae"),
    )];
    let col = bench_collision(&scenes, 3, "native", &now).unwrap();
    let queries: Vec<&str> = col.iter().map(|r| r.query.as_str()).collect();
    assert!(queries.contains(&"box penetrating") && queries.contains(&"scene separated"));
    assert!(col
        .iter()
        .all(|r| r.triangles > 0 && r.microseconds.is_finite() && r.scene == "truck_simple"));
}

#[test]
fn unknown_inputs_are_errors() {
    let e = build_character("robot", URDF, BVH).unwrap_err();
    assert!(e.to_string().contains("unknown character"), "{e}");
    assert!(build_character("cmu", URDF, "not a bvh").is_err());
    let now = ticking();
    assert!(bench_collision(&[("kitchen", "")], 1, "native", &now).is_err());
}
