//! The benchmark inputs, embedded from `public/` so the binary needs no files (provenance and
//! licences: the `ATTRIBUTION.md` next to each file).

/// ITOMP `rocketbox_male.urdf` (BSD-3-Clause, Chonhyon Park).
pub const ROCKETBOX_URDF: &str = include_str!("../../../public/characters/rocketbox_male.urdf");
/// CMU motion capture, subject 131 trial 2 (CMU terms).
pub const CMU_BVH: &str = include_str!("../../../public/mocap/131_02.bvh");
/// ITOMP scenes (BSD-3-Clause, Chonhyon Park): `(file name, COLLADA text)`.
pub const SCENES: [(&str, &str); 2] = [
    (
        "truck_simple",
        include_str!("../../../public/scenes/truck_simple.dae"),
    ),
    ("dodge", include_str!("../../../public/scenes/dodge.dae")),
];

/// Milliseconds since the first call, monotonic (the clock the benchmarks take).
pub fn clock() -> impl Fn() -> f64 {
    let t0 = std::time::Instant::now();
    move || t0.elapsed().as_secs_f64() * 1e3
}
