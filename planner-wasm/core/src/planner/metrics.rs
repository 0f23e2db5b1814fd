//! Per-frame quality of a sampled motion, measured independently of the optimiser's own cost:
//! penetration (scene and self), balance residual, friction-cone and pull violations, contact
//! slip, joint and torque limit violations, and torque cost.
//!
//! Forces come either from the plan (phase 3) or, for snapshots that have none (phases 1 and
//! 2), from the best friction-pyramid forces for each frame (`contact_forces`): the most
//! favourable reading of that motion's balance.

use glam::DVec3;
use serde::Serialize;

use crate::algorithm::{balance_residual, center_of_mass_placed, forward_kinematics, ContactForce};
use crate::collision::SelfCollisionPairs;
use crate::data::Data;
use crate::model::Model;
use crate::parallel::par_map_init;
use crate::planner::collision_cost::{CollisionCost, CollisionWorkspace};
use crate::planner::contact_forces::{
    solve_contact_forces_near, ContactPoint, ForcePrior, ForceSettings, ForceWorkspace,
};
use crate::planner::display::{body_poses, DisplayFrames};
use crate::planner::full_dof::{BodyPoint, ForceTrajectory, HeldContact};
use crate::scene::Scene;
use crate::trajectory::Trajectory;

/// Tolerance of the cone checks, relative to body weight (N/N).
pub const CONE_TOLERANCE: f64 = 1e-6;

/// Per-frame metrics, each a vector with one entry per output frame.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct FrameMetrics {
    /// Deepest penetration of a body capsule into the scene (m).
    pub penetration_m: Vec<f64>,
    /// Deepest penetration between two body capsules (m).
    pub self_penetration_m: Vec<f64>,
    /// |Σ f + m g − m c̈| as % of body weight.
    pub force_residual_pct_weight: Vec<f64>,
    /// |Σ (p − c) × f − L̇_G| (N·m).
    pub moment_residual_nm: Vec<f64>,
    /// Contact forces outside their friction cone.
    pub friction_cone_violations: Vec<usize>,
    /// Contact forces that pull (negative normal component).
    pub pull_violations: Vec<usize>,
    /// Largest distance of a held contact point from its target (m).
    pub contact_slip_m: Vec<f64>,
    /// Joints outside their position limits.
    pub joint_limit_violations: Vec<usize>,
    /// How far the farthest joint is outside its position limits (rad or m; 0 when none is).
    pub joint_limit_excess: Vec<f64>,
    /// Actuated joints over their torque limit.
    pub torque_limit_violations: Vec<usize>,
    /// Σ τ² over actuated joints (N²·m²).
    pub torque_cost: Vec<f64>,
}

/// Maxima, RMS and counts over all frames (the `metrics` object of result.json).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SummaryMetrics {
    pub max_penetration_m: f64,
    pub max_self_penetration_m: f64,
    pub max_force_residual_pct_weight: f64,
    pub rms_force_residual_pct_weight: f64,
    /// Serialized with the unit's capital N ("max_moment_residual_Nm"), the key of result.json.
    #[serde(rename = "max_moment_residual_Nm")]
    pub max_moment_residual_nm: f64,
    #[serde(rename = "rms_moment_residual_Nm")]
    pub rms_moment_residual_nm: f64,
    pub max_contact_slip_m: f64,
    pub friction_cone_violations: usize,
    pub pull_violations: usize,
    pub joint_limit_violations: usize,
    /// The largest joint-limit excess of any frame (rad or m): how much the violations count.
    pub max_joint_limit_excess: f64,
    pub torque_limit_violations: usize,
    /// RMS over frames of sqrt(mean τ² over actuated joints) (N·m).
    pub rms_torque_nm: f64,
}

/// One frame's contact points and forces.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameContacts {
    /// World position of every contact point (all points of the model, P).
    pub positions: Vec<DVec3>,
    /// Force on each point (world, N), zero when not held.
    pub forces: Vec<DVec3>,
    /// Held in this frame.
    pub active: Vec<bool>,
    /// Surface normal of held points (zero otherwise).
    pub normals: Vec<DVec3>,
    /// Held by a grip (`HeldContact::grip`; false when not held).
    pub grips: Vec<bool>,
}

/// Where forces come from.
pub enum ForceSource<'a> {
    /// Phase 3's forces, as planned: linear between keyframes.
    Planned(&'a ForceTrajectory),
    /// Phase 3's forces resolved at each frame: of the pyramid forces that best balance the
    /// frame, those nearest the planned ones (`RESOLVE_PRIOR_WEIGHT`).
    Resolved(&'a ForceTrajectory),
    /// The best pyramid forces per frame.
    BestPerFrame,
}

/// Weight of ‖f − f_planned‖² against the squared wrench residual when phase 3's forces are
/// resolved per frame (`ForcePrior::weight`): small, so that the frame balances as well as its
/// contacts allow, and among the forces that do, the planned distribution is kept.
pub const RESOLVE_PRIOR_WEIGHT: f64 = 1e-3;

/// Everything needed to measure a motion.
pub struct MetricsProblem<'a> {
    pub model: &'a Model,
    pub scene: &'a Scene,
    pub pairs: &'a SelfCollisionPairs,
    pub points: &'a [BodyPoint],
    /// Per keyframe interval of the trajectory.
    pub held: &'a [Vec<HeldContact>],
    pub skip_scene: &'a [Vec<bool>],
    pub friction: f64,
}

/// One frame's entries of [`FrameMetrics`].
struct FrameRow {
    penetration: f64,
    self_penetration: f64,
    force_residual_pct: f64,
    moment_residual: f64,
    cone: usize,
    pull: usize,
    slip: f64,
    limit_violations: usize,
    limit_excess: f64,
    torque_violations: usize,
    torque_cost: f64,
}

/// Scratch of one thread's frames.
struct Workspace {
    data: Data,
    col: CollisionWorkspace,
    forces: ForceWorkspace,
    contacts: Vec<ContactForce>,
}

/// What `measure` finds in a motion, one entry per frame where it is per frame.
pub struct Measurement {
    /// Every metric at every frame (SI units, as `FrameMetrics` documents).
    pub per_frame: FrameMetrics,
    /// Their maxima and RMS.
    pub summary: SummaryMetrics,
    /// Each frame's contact points, forces (N, world) and normals.
    pub contacts: Vec<FrameContacts>,
    /// Every body's pose and the centre of mass (for a viewer; the kinematics the metrics used).
    pub display: DisplayFrames,
}

/// Measures `traj` at `times`. Frames are measured in parallel, each on its own (a frame's
/// numbers do not depend on the others or on the thread count).
pub fn measure(
    p: &MetricsProblem,
    traj: &Trajectory,
    times: &[f64],
    forces: ForceSource,
) -> Measurement {
    let rows = par_map_init(
        times,
        || Workspace {
            data: Data::new(p.model),
            col: CollisionWorkspace::default(),
            forces: ForceWorkspace::default(),
            contacts: vec![],
        },
        |w, &t| measure_frame(p, traj, t, &forces, w),
    );
    let mut m = FrameMetrics::default();
    let mut frames = Vec::with_capacity(times.len());
    let mut placed = Vec::with_capacity(times.len());
    for (r, fc, poses) in rows {
        placed.push(poses);
        m.penetration_m.push(r.penetration);
        m.self_penetration_m.push(r.self_penetration);
        m.force_residual_pct_weight.push(r.force_residual_pct);
        m.moment_residual_nm.push(r.moment_residual);
        m.friction_cone_violations.push(r.cone);
        m.pull_violations.push(r.pull);
        m.contact_slip_m.push(r.slip);
        m.joint_limit_violations.push(r.limit_violations);
        m.joint_limit_excess.push(r.limit_excess);
        m.torque_limit_violations.push(r.torque_violations);
        m.torque_cost.push(r.torque_cost);
        frames.push(fc);
    }
    let summary = summarize(p.model, &m);
    Measurement {
        per_frame: m,
        summary,
        contacts: frames,
        display: DisplayFrames::from_rows(placed),
    }
}

/// The metrics, contacts, body poses and centre of mass of the frame at time `t`.
fn measure_frame(
    p: &MetricsProblem,
    traj: &Trajectory,
    t: f64,
    forces: &ForceSource,
    w: &mut Workspace,
) -> (FrameRow, FrameContacts, (Vec<f64>, DVec3)) {
    let model = p.model;
    let weight = model.total_mass() * model.gravity.length();
    let col = CollisionCost {
        model,
        scene: p.scene,
        pairs: p.pairs,
        margin: 0.0,
        self_weight: 1.0,
    };
    let data = &mut w.data;
    let s = traj.eval(t);
    let (k, u) = traj.locate(t);
    forward_kinematics(model, data, &s.q);
    let placed = (body_poses(data), center_of_mass_placed(model, data));
    let held = &p.held[k];
    let mut fc = FrameContacts {
        positions: p
            .points
            .iter()
            .map(|bp| data.omi[bp.joint].transform_point3(bp.local))
            .collect(),
        forces: vec![DVec3::ZERO; p.points.len()],
        active: vec![false; p.points.len()],
        normals: vec![DVec3::ZERO; p.points.len()],
        grips: vec![false; p.points.len()],
    };
    let fs: Vec<DVec3> = match forces {
        ForceSource::Planned(ft) => ft.at(k, u).collect(),
        ForceSource::Resolved(_) | ForceSource::BestPerFrame => {
            let planned: Option<Vec<DVec3>> = match forces {
                ForceSource::Resolved(ft) => Some(ft.at(k, u).collect()),
                _ => None,
            };
            let r0 = balance_residual(model, data, &s.q, &s.qd, &s.qdd, &[]);
            let pts: Vec<ContactPoint> = held
                .iter()
                .map(|h| ContactPoint {
                    position: fc.positions[h.point],
                    normal: h.normal,
                    friction: p.friction,
                    grip: h.grip,
                })
                .collect();
            solve_contact_forces_near(
                &pts,
                data.com,
                (-r0.linear, -r0.angular),
                weight,
                &ForceSettings::default(),
                planned.as_deref().map(|f| ForcePrior {
                    forces: f,
                    weight: RESOLVE_PRIOR_WEIGHT,
                }),
                &mut w.forces,
            )
            .forces
        }
    };
    let contacts = &mut w.contacts;
    contacts.clear();
    let (mut cone, mut pull, mut slip) = (0, 0, 0.0f64);
    for (h, f) in held.iter().zip(&fs) {
        let bp = p.points[h.point];
        contacts.push(ContactForce {
            joint: bp.joint,
            point: bp.local,
            force: *f,
        });
        fc.forces[h.point] = *f;
        fc.active[h.point] = true;
        fc.normals[h.point] = h.normal;
        fc.grips[h.point] = h.grip;
        let fnormal = f.dot(h.normal);
        let ft = (*f - h.normal * fnormal).length();
        if h.grip {
            // A grip may pull and shear: no cone to leave.
        } else if fnormal < -CONE_TOLERANCE * weight {
            pull += 1;
        } else if ft > p.friction * fnormal.max(0.0) + CONE_TOLERANCE * weight {
            cone += 1;
        }
        slip = slip.max(fc.positions[h.point].distance(h.target));
    }
    let r = balance_residual(model, data, &s.q, &s.qd, &s.qdd, contacts);
    let (mut tcost, mut tviol) = (0.0, 0);
    for (j, joint) in model.joints.iter().enumerate() {
        if joint.actuated {
            let tau = data.tau[j];
            tcost += tau * tau;
            if tau.abs() > joint.limits.effort * (1.0 + 1e-9) {
                tviol += 1;
            }
        }
    }
    let (mut limit_violations, mut limit_excess) = (0, 0.0f64);
    for (j, joint) in model.joints.iter().enumerate() {
        let l = &joint.limits;
        let e = (l.lower - s.q[j]).max(s.q[j] - l.upper).max(0.0);
        if e > 1e-9 {
            limit_violations += 1;
        }
        limit_excess = limit_excess.max(e);
    }
    let rc = col.evaluate(data, &p.skip_scene[k], &mut w.col, None);
    let row = FrameRow {
        penetration: rc.scene_penetration,
        self_penetration: rc.self_penetration,
        force_residual_pct: 100.0 * r.linear.length() / weight,
        moment_residual: r.angular.length(),
        cone,
        pull,
        slip,
        limit_violations,
        limit_excess,
        torque_violations: tviol,
        torque_cost: tcost,
    };
    (row, fc, placed)
}

fn summarize(model: &Model, m: &FrameMetrics) -> SummaryMetrics {
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt();
    let nact = model.joints.iter().filter(|j| j.actuated).count().max(1) as f64;
    let per_joint: Vec<f64> = m.torque_cost.iter().map(|c| (c / nact).sqrt()).collect();
    SummaryMetrics {
        max_penetration_m: max(&m.penetration_m),
        max_self_penetration_m: max(&m.self_penetration_m),
        max_force_residual_pct_weight: max(&m.force_residual_pct_weight),
        rms_force_residual_pct_weight: rms(&m.force_residual_pct_weight),
        max_moment_residual_nm: max(&m.moment_residual_nm),
        rms_moment_residual_nm: rms(&m.moment_residual_nm),
        max_contact_slip_m: max(&m.contact_slip_m),
        friction_cone_violations: m.friction_cone_violations.iter().sum(),
        pull_violations: m.pull_violations.iter().sum(),
        joint_limit_violations: m.joint_limit_violations.iter().sum(),
        max_joint_limit_excess: max(&m.joint_limit_excess),
        torque_limit_violations: m.torque_limit_violations.iter().sum(),
        rms_torque_nm: rms(&per_joint),
    }
}
