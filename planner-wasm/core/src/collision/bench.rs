//! A small timing routine for capsule queries (not a test). The clock is injected because
//! `std::time::Instant` panics on wasm32-unknown-unknown.

use super::{capsule_capsule, CapsuleSceneQuery, WorldCapsule};
use crate::scene::{Scene, SceneBuilder};
use glam::{DAffine3, DVec3};

/// Times capsule queries and returns `(label, microseconds per query)`.
///
/// `now` returns a monotonic time in milliseconds (e.g. `performance.now()`); `iterations`
/// queries are timed per case (at least 1). The cases: a 5 cm radius, 40 cm capsule
/// - `"scene separated"`: 5 cm above the top of the scene's bounding box, `max_distance` 10 cm
///   (broad phase plus narrow phase on the pieces near the top, no penetration);
/// - `"scene penetrating"`: lying 2 cm deep into the top of the scene's highest piece;
/// - `"box separated"` / `"box penetrating"`: against a scene of one 1 m box (the capsule 5 cm
///   above it / 2 cm into it), comparable with a plain capsule–box query;
/// - `"capsule-capsule"`: the closed-form pair test.
///
/// Returns an empty list for a scene without finite geometry. Prints nothing.
pub fn run_collision_bench(
    scene: &Scene,
    iterations: usize,
    now: &dyn Fn() -> f64,
) -> Vec<(String, f64)> {
    let n = iterations.max(1);
    let mut q = CapsuleSceneQuery::new();
    let mut out = Vec::new();
    let mut time =
        |label: &str, s: &Scene, cap: WorldCapsule, max_d: f64, q: &mut CapsuleSceneQuery| {
            let mut acc = 0.0;
            let t0 = now();
            for k in 0..n {
                // A tiny varying offset so the work cannot be hoisted.
                let c = cap.translated(DVec3::new((k % 7) as f64 * 1e-6, 0.0, 0.0));
                acc += q.deepest(s, &c, max_d).map_or(0.0, |c| c.signed_distance);
            }
            let t1 = now();
            std::hint::black_box(acc);
            out.push((label.to_string(), (t1 - t0) * 1000.0 / n as f64));
        };
    let Some((lo, hi)) = scene.bounds() else {
        return out;
    };
    let mid = 0.5 * (lo + hi);
    let r = 0.05;
    let above = WorldCapsule::new(
        DVec3::new(mid.x - 0.2, mid.y, hi.z + r + 0.05),
        DVec3::new(mid.x + 0.2, mid.y, hi.z + r + 0.05),
        r,
    );
    time("scene separated", scene, above, 0.1, &mut q);
    // Highest piece: the one whose box top is highest; lie 2 cm into its top at its centre.
    let top = scene
        .pieces()
        .iter()
        .filter(|p| p.aabb.maxs.z.is_finite())
        .max_by(|a, b| a.aabb.maxs.z.total_cmp(&b.aabb.maxs.z));
    if let Some(p) = top {
        let c = p.aabb.center();
        let z = p.aabb.maxs.z + r - 0.02;
        let cap = WorldCapsule::new(
            DVec3::new(c.x - 0.2, c.y, z),
            DVec3::new(c.x + 0.2, c.y, z),
            r,
        );
        time("scene penetrating", scene, cap, 0.0, &mut q);
    }
    let mut b = SceneBuilder::new();
    if b.add_box("box", DAffine3::IDENTITY, DVec3::splat(0.5))
        .is_ok()
    {
        if let Ok(one) = b.build() {
            let sep = WorldCapsule::new(DVec3::new(-0.2, 0.1, 0.6), DVec3::new(0.2, 0.1, 0.6), r);
            time("box separated", &one, sep, 0.1, &mut q);
            let pen = WorldCapsule::new(DVec3::new(-0.2, 0.1, 0.53), DVec3::new(0.2, 0.1, 0.53), r);
            time("box penetrating", &one, pen, 0.0, &mut q);
        }
    }
    let c1 = WorldCapsule::new(DVec3::new(0.0, 0.0, 0.0), DVec3::new(0.4, 0.0, 0.0), r);
    let c2 = WorldCapsule::new(DVec3::new(0.2, -0.2, 0.08), DVec3::new(0.2, 0.2, 0.08), r);
    let mut acc = 0.0;
    let t0 = now();
    for k in 0..n {
        acc += capsule_capsule(
            &c1,
            &c2.translated(DVec3::new(0.0, 0.0, (k % 7) as f64 * 1e-6)),
        )
        .signed_distance;
    }
    let t1 = now();
    std::hint::black_box(acc);
    out.push(("capsule-capsule".to_string(), (t1 - t0) * 1000.0 / n as f64));
    out
}
