//! `motion.json`: a planned motion that a viewer plays without the planner (the embeddable
//! `<poise-player>`, `web/src/player/motionFile.ts`). Format "poise-motion", version 1; compact
//! JSON, planner world frame (z-up), SI units.
//!
//! Top level: `format`, `version`, `poise` (core version), `scenario`, `character` (the
//! `CharacterInfo` of `web/src/planner/motion.ts`: capsules, contact points, joint names, mass),
//! `scene` (`positions` V × 3 m, `indices` T × 3, `groundZ` m or null: the triangles the app
//! shows) and `motion`: the `Motion` of `motion.ts` (`frames`, `t`, `q`, `com`,
//! `contactPositions`, `contactForces`, `contactActive`, `friction`, `contactNormals`,
//! `metrics.{penetration, contactLimbPenetration, selfPenetration, forceResidualPct,
//! momentResidual, torqueCost, torqueRatio, torqueWorstJoint}`: the last the index in
//! `jointNames` of the joint of `torqueRatio`, −1 where none has a limit)
//! except that `bodyPoses` holds only the bodies listed in `motion.bodies` (those that carry a
//! capsule, increasing): frames × bodies × 7 (position m, quaternion x, y, z, w).
//!
//! Numbers are rounded to what a viewer can show (`DECIMALS`): 0.1 mm and 1e-4 for positions
//! and quaternions, 0.01 N for forces, 1 µm for penetrations; integers are written without a
//! fraction. Walk (64 frames, 66 DOF) is about 150 kB.

use serde_json::{json, Map, Value};

use crate::model::Model;
use crate::planner::display::{character_value, scene_display, MotionArrays};
use crate::scene::Scene;

/// Format tag and version of motion.json.
pub const MOTION_FORMAT: &str = "poise-motion";
pub const MOTION_VERSION: u32 = 1;

/// Decimal places kept per kind of value.
pub mod decimals {
    /// Times (s).
    pub const TIME: i32 = 6;
    /// Joint values (rad, m).
    pub const Q: i32 = 5;
    /// Positions (m), quaternion components and unit normals.
    pub const POSE: i32 = 4;
    /// Forces (N) and Σ τ² (N²·m²).
    pub const FORCE: i32 = 2;
    /// Friction coefficients.
    pub const MU: i32 = 3;
    /// Penetration depths (m).
    pub const DEPTH: i32 = 6;
    /// Residuals (% body weight, N·m) and torque ratios.
    pub const RESIDUAL: i32 = 4;
    /// Indices (a frame's most loaded joint).
    pub const INDEX: i32 = 0;
}

/// `x` rounded to `d` decimals, as a JSON number (an integer when it is one; no "-0").
fn num(x: f64, d: i32) -> Value {
    let s = 10f64.powi(d);
    let r = (x * s).round() / s + 0.0;
    if r == r.trunc() && r.abs() < 9e15 {
        Value::from(r as i64)
    } else {
        Value::from(r)
    }
}

fn nums(v: &[f64], d: i32) -> Value {
    Value::Array(v.iter().map(|&x| num(x, d)).collect())
}

/// The motion.json value of motion `m` of `model` in `scene`, planned for scenario `scenario`.
pub fn motion_json(scenario: &str, model: &Model, scene: &Scene, m: &MotionArrays) -> Value {
    use decimals::*;
    let nv = model.nv();
    let frames = m.times.len();
    let mut bodies: Vec<usize> = model.capsules.iter().map(|c| c.joint).collect();
    bodies.sort_unstable();
    bodies.dedup();
    let poses = &m.display.body_poses;
    let body_poses: Vec<f64> = (0..frames)
        .flat_map(|f| {
            bodies.iter().flat_map(move |&b| {
                poses[(f * nv + b) * 7..(f * nv + b + 1) * 7]
                    .iter()
                    .copied()
            })
        })
        .collect();
    let s = scene_display(scene);
    let mut metrics = Map::new();
    for (key, v) in m.metrics.named() {
        let d = match key {
            "penetration" | "contactLimbPenetration" | "selfPenetration" => DEPTH,
            "torqueCost" => FORCE,
            "torqueWorstJoint" => INDEX,
            _ => RESIDUAL,
        };
        metrics.insert(key.into(), nums(v, d));
    }
    json!({
        "format": MOTION_FORMAT,
        "version": MOTION_VERSION,
        "poise": crate::version(),
        "scenario": scenario,
        "character": character_value(model),
        "scene": {
            "positions": nums(&s.positions, POSE),
            "indices": s.indices,
            "groundZ": s.ground_z,
        },
        "motion": {
            "frames": frames,
            "t": nums(&m.times, TIME),
            "q": nums(&m.q, Q),
            "bodies": bodies,
            "bodyPoses": nums(&body_poses, POSE),
            "com": nums(&m.display.com, POSE),
            "contactPositions": nums(&m.contact_positions, POSE),
            "contactForces": nums(&m.contact_forces, FORCE),
            "contactActive": m.contact_active,
            "friction": nums(&m.friction, MU),
            "contactNormals": nums(&m.contact_normals, POSE),
            "metrics": metrics,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_rounded_and_integers_have_no_fraction() {
        assert_eq!(num(0.123_456_789, 4).to_string(), "0.1235");
        assert_eq!(num(-0.000_01, 4).to_string(), "0");
        assert_eq!(num(2.0, 4).to_string(), "2");
        assert_eq!(num(-734.126, 2).to_string(), "-734.13");
        assert_eq!(num(1e-7, 6).to_string(), "0");
    }
}
