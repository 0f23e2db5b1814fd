//! What a viewer needs to draw a motion: every body's world pose and the centre of mass per
//! frame, the contacts, the per-frame metrics, the character's capsules and the scene's
//! triangles, as flat row-major arrays (the layout of `web/src/planner/motion.ts`). The wasm
//! session hands these to the page; `io::motion_json` writes them to a file.

use glam::{DQuat, DVec3};
use serde_json::{json, Value};

use crate::algorithm::{center_of_mass_placed, forward_kinematics};
use crate::data::Data;
use crate::model::Model;
use crate::parallel::par_map_init;
use crate::planner::metrics::{FrameContacts, FrameMetrics};
use crate::planner::plan::{PlanOutput, Snapshot};
use crate::scene::{PartKind, PieceShape, Scene};

/// Flat per-frame arrays of a sequence of configurations.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DisplayFrames {
    /// frames × nv × 7: body origin (m) then orientation quaternion (x, y, z, w), world frame.
    pub body_poses: Vec<f64>,
    /// frames × 3: centre of mass (m, world).
    pub com: Vec<f64>,
}

/// Body poses and centres of mass of `qs` (each of length nv), frames in parallel.
pub fn display_frames(model: &Model, qs: &[Vec<f64>]) -> DisplayFrames {
    let rows = par_map_init(
        qs,
        || Data::new(model),
        |data, q| {
            forward_kinematics(model, data, q);
            (body_poses(data), center_of_mass_placed(model, data))
        },
    );
    DisplayFrames::from_rows(rows)
}

/// Every body's pose (origin, then quaternion x, y, z, w; world frame) from the placements
/// forward kinematics left in `data.omi`: one frame of `DisplayFrames::body_poses`.
pub fn body_poses(data: &Data) -> Vec<f64> {
    let mut poses = Vec::with_capacity(data.omi.len() * 7);
    for pose in &data.omi {
        let r = DQuat::from_mat3(&pose.matrix3).normalize();
        poses.extend([
            pose.translation.x,
            pose.translation.y,
            pose.translation.z,
            r.x,
            r.y,
            r.z,
            r.w,
        ]);
    }
    poses
}

impl DisplayFrames {
    /// The frames of per-frame rows (`body_poses`, centre of mass), in order.
    pub fn from_rows(rows: impl IntoIterator<Item = (Vec<f64>, DVec3)>) -> DisplayFrames {
        let mut out = DisplayFrames::default();
        for (poses, c) in rows {
            out.body_poses.extend(poses);
            out.com.extend([c.x, c.y, c.z]);
        }
        out
    }
}

/// The per-frame metrics a viewer shows, each `frames` long (the `FrameMetrics` of
/// `web/src/planner/motion.ts`, whose names `MotionMetrics::named` gives).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MotionMetrics {
    /// Deepest penetration into the scene (m), the hands and feet in contact left out.
    pub penetration: Vec<f64>,
    /// Deepest penetration into the scene of the hands and feet in contact (m).
    pub contact_limb_penetration: Vec<f64>,
    /// Deepest penetration between two body parts (m).
    pub self_penetration: Vec<f64>,
    /// Force residual (% of body weight).
    pub force_residual_pct: Vec<f64>,
    /// Moment residual about the centre of mass (N·m).
    pub moment_residual: Vec<f64>,
    /// Σ τ² over actuated joints (N²·m²).
    pub torque_cost: Vec<f64>,
    /// The largest |τ| / effort limit of a joint (1: at its limit).
    pub torque_ratio: Vec<f64>,
    /// The joint of `torque_ratio`: its index in the model (the character's `jointNames`), −1
    /// where no joint has an effort limit.
    pub torque_worst_joint: Vec<f64>,
}

impl MotionMetrics {
    /// All zero, `frames` long.
    pub fn zeros(frames: usize) -> MotionMetrics {
        let z = vec![0.0; frames];
        MotionMetrics {
            penetration: z.clone(),
            contact_limb_penetration: z.clone(),
            self_penetration: z.clone(),
            force_residual_pct: z.clone(),
            moment_residual: z.clone(),
            torque_cost: z.clone(),
            torque_ratio: z,
            torque_worst_joint: vec![-1.0; frames],
        }
    }

    /// The metrics as measured.
    pub fn of(pf: &FrameMetrics) -> MotionMetrics {
        MotionMetrics {
            penetration: pf.penetration_m.clone(),
            contact_limb_penetration: pf.contact_limb_penetration_m.clone(),
            self_penetration: pf.self_penetration_m.clone(),
            force_residual_pct: pf.force_residual_pct_weight.clone(),
            moment_residual: pf.moment_residual_nm.clone(),
            torque_cost: pf.torque_cost.clone(),
            torque_ratio: pf.torque_ratio.clone(),
            torque_worst_joint: pf
                .torque_worst_joint
                .iter()
                .map(|j| j.map_or(-1.0, |j| j as f64))
                .collect(),
        }
    }

    /// Each series with its name in the viewer's `FrameMetrics` (and motion.json).
    pub fn named(&self) -> [(&'static str, &[f64]); 8] {
        [
            ("penetration", &self.penetration),
            ("contactLimbPenetration", &self.contact_limb_penetration),
            ("selfPenetration", &self.self_penetration),
            ("forceResidualPct", &self.force_residual_pct),
            ("momentResidual", &self.moment_residual),
            ("torqueCost", &self.torque_cost),
            ("torqueRatio", &self.torque_ratio),
            ("torqueWorstJoint", &self.torque_worst_joint),
        ]
    }
}

/// A sampled motion as the viewer plays it: the `Motion` of `web/src/planner/motion.ts`, every
/// array flat and row-major, planner world frame (z-up), SI units. P is the number of contact
/// points of the model (every end-effector's, in model order).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MotionArrays {
    /// Frame times (s), frames.
    pub times: Vec<f64>,
    /// Configurations, frames × nv.
    pub q: Vec<f64>,
    /// Body poses and centres of mass (see `DisplayFrames`).
    pub display: DisplayFrames,
    /// Contact point positions (m), frames × P × 3.
    pub contact_positions: Vec<f64>,
    /// Force on each contact point (N, world), frames × P × 3; zero when not held.
    pub contact_forces: Vec<f64>,
    /// 1 where the point is held, frames × P.
    pub contact_active: Vec<u8>,
    /// Friction coefficient of held points (0 when free, −1 where the limb grips: its force may
    /// point any way, there is no cone), frames × P.
    pub friction: Vec<f64>,
    /// Surface normal of held points (zero when free), frames × P × 3.
    pub contact_normals: Vec<f64>,
    /// The shown metrics, each frames long.
    pub metrics: MotionMetrics,
}

/// The viewer's arrays for configurations `qs` at `times` with their body poses (`display`,
/// as `display_frames` gives them), contacts (one `FrameContacts` per frame), friction
/// coefficient `mu` and per-frame metrics.
pub fn motion_arrays(
    times: &[f64],
    qs: &[Vec<f64>],
    display: DisplayFrames,
    contacts: &[FrameContacts],
    mu: f64,
    metrics: MotionMetrics,
) -> MotionArrays {
    let flat3 = |f: &dyn Fn(&FrameContacts) -> &Vec<glam::DVec3>| -> Vec<f64> {
        contacts
            .iter()
            .flat_map(|c| f(c).iter().flat_map(|v| [v.x, v.y, v.z]))
            .collect()
    };
    MotionArrays {
        times: times.to_vec(),
        q: qs.iter().flat_map(|q| q.iter().copied()).collect(),
        display,
        contact_positions: flat3(&|c| &c.positions),
        contact_forces: flat3(&|c| &c.forces),
        contact_active: contacts
            .iter()
            .flat_map(|c| c.active.iter().map(|a| *a as u8))
            .collect(),
        friction: contacts
            .iter()
            .flat_map(|c| {
                c.active
                    .iter()
                    .zip(&c.grips)
                    .map(move |(a, g)| match (a, g) {
                        (false, _) => 0.0,
                        (true, true) => -1.0,
                        (true, false) => mu,
                    })
            })
            .collect(),
        contact_normals: flat3(&|c| &c.normals),
        metrics,
    }
}

/// The viewer's arrays of a plan's snapshot (initial, collision-free or final), sampled at the
/// plan's output times; its body poses are those its metrics were measured with.
pub fn snapshot_arrays(out: &PlanOutput, snap: &Snapshot, mu: f64) -> MotionArrays {
    let qs: Vec<Vec<f64>> = out
        .times
        .iter()
        .map(|&t| snap.trajectory.eval(t).q)
        .collect();
    motion_arrays(
        &out.times,
        &qs,
        snap.display.clone(),
        &snap.contacts,
        mu,
        MotionMetrics::of(&snap.per_frame),
    )
}

/// The character as the viewer draws it (`CharacterInfo` of `web/src/planner/motion.ts`): name,
/// nv, joint names, parents (−1 for the world), total mass (kg, payloads included), capsules
/// (body, end points in the body frame in m, radius in m) and contact points (effector, limb,
/// index within the patch), in model order.
pub fn character_value(m: &Model) -> Value {
    let capsules: Vec<_> = m
        .capsules
        .iter()
        .map(|c| json!({"name": c.name, "body": c.joint, "a": [c.a.x, c.a.y, c.a.z], "b": [c.b.x, c.b.y, c.b.z], "radius": c.radius}))
        .collect();
    let points: Vec<_> = m
        .end_effectors
        .iter()
        .flat_map(|ee| {
            (0..ee.contact_points.len())
                .map(move |k| json!({"effector": ee.name, "limb": ee.limb, "index": k}))
        })
        .collect();
    json!({
        "name": m.name,
        "nv": m.nv(),
        "jointNames": m.joints.iter().map(|j| j.name.clone()).collect::<Vec<_>>(),
        "parents": m.joints.iter().map(|j| j.parent.map_or(-1, |p| p as i64)).collect::<Vec<_>>(),
        "mass": m.total_mass(),
        "capsules": capsules,
        "contactPoints": points,
    })
}

/// The scene's triangles for display (world frame, z-up, m).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SceneDisplay {
    /// V × 3 vertex positions.
    pub positions: Vec<f64>,
    /// T × 3 vertex indices.
    pub indices: Vec<u32>,
    /// Height (m) of a horizontal ground half-space, if the scene has one.
    pub ground_z: Option<f64>,
}

/// The scene's part triangles, half-spaces left out (their display square is 100 m wide); a
/// horizontal one (a floor) is reported as `ground_z`, the height of its surface.
pub fn scene_display(scene: &Scene) -> SceneDisplay {
    let (mut positions, mut indices) = (vec![], vec![]);
    for part in scene.parts() {
        if part.kind == PartKind::HalfSpace {
            continue;
        }
        let base = (positions.len() / 3) as u32;
        positions.extend(part.mesh.positions.iter().flat_map(|p| [p.x, p.y, p.z]));
        indices.extend(part.mesh.indices.iter().flat_map(|t| t.map(|i| i + base)));
    }
    let ground_z = scene.pieces().iter().find_map(|p| match p.shape {
        PieceShape::HalfSpace { normal, offset } if normal.z > 1.0 - 1e-9 => Some(offset),
        _ => None,
    });
    SceneDisplay {
        positions,
        indices,
        ground_z,
    }
}
