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
use crate::model::{Limb, Model};
use crate::parallel::par_map_init;
use crate::planner::collision_cost::{CollisionCost, CollisionWorkspace};
use crate::planner::contact_forces::{
    solve_contact_forces_near, ContactPoint, ForceGoals, ForcePrior, ForceRows, ForceSettings,
    ForceWorkspace,
};
use crate::planner::display::{body_poses, DisplayFrames};
use crate::planner::full_dof::{BodyPoint, ForceTrajectory, HeldContact};
use crate::planner::schedule::end_capsules;
use crate::scene::Scene;
use crate::trajectory::Trajectory;

/// Tolerance of the cone checks, relative to body weight (N/N).
pub const CONE_TOLERANCE: f64 = 1e-6;

/// Per-frame metrics, each a vector with one entry per output frame.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct FrameMetrics {
    /// Deepest penetration of a body capsule into the scene (m), the capsules of the hands and
    /// feet that hold, take or leave a contact in the frame's keyframe interval left out (a
    /// gripping hand wraps its hold; `contact_limb_penetration_m` has them).
    pub penetration_m: Vec<f64>,
    /// Deepest penetration into the scene of those hand and foot capsules (m).
    pub contact_limb_penetration_m: Vec<f64>,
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
    /// The largest |τ_j| / effort_j over the actuated joints with a finite effort limit (1: a
    /// joint at its limit; 0 when no joint has one).
    pub torque_ratio: Vec<f64>,
    /// The joint (index into `Model::joints`) whose ratio that is (None when no joint has a
    /// finite effort limit).
    pub torque_worst_joint: Vec<Option<usize>>,
    /// Σ τ² over actuated joints (N²·m²).
    pub torque_cost: Vec<f64>,
    /// (joint, |τ| / effort) of each actuated joint over its torque limit (what
    /// `torque_limit_violations` counts and the summary's `torque_limit_by_joint` adds up).
    #[serde(skip)]
    pub torque_over: Vec<Vec<(usize, f64)>>,
}

/// Maxima, RMS and counts over all frames (the `metrics` object of result.json).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SummaryMetrics {
    pub max_penetration_m: f64,
    /// The worst of `FrameMetrics::contact_limb_penetration_m` (m).
    pub max_contact_limb_penetration_m: f64,
    pub max_self_penetration_m: f64,
    pub max_force_residual_pct_weight: f64,
    pub rms_force_residual_pct_weight: f64,
    /// Serialized with the unit's capital N ("max_moment_residual_Nm"), the key of result.json.
    #[serde(rename = "max_moment_residual_Nm")]
    pub max_moment_residual_nm: f64,
    #[serde(rename = "rms_moment_residual_Nm")]
    pub rms_moment_residual_nm: f64,
    pub max_contact_slip_m: f64,
    /// The farthest a point of a contact that a limb only touches at its key pose (held through
    /// neither segment beside it: a foot landing at the last key pose, lifting off at the first;
    /// `schedule::ContactSchedule::touches`) is from its spot in the frame at that key pose (m;
    /// 0 when no frame falls on such a key pose). `max_contact_slip_m` sees held points only.
    /// The plan sets it (`key_contact_misses`; `measure` leaves it 0): the touches are the
    /// schedule's, not the frames'.
    pub max_key_contact_miss_m: f64,
    pub friction_cone_violations: usize,
    pub pull_violations: usize,
    pub joint_limit_violations: usize,
    /// The largest joint-limit excess of any frame (rad or m): how much the violations count.
    pub max_joint_limit_excess: f64,
    pub torque_limit_violations: usize,
    /// The worst of `FrameMetrics::torque_ratio`.
    pub max_torque_ratio: f64,
    /// The joints over their torque limit in some frame, the most frames first (ties by name):
    /// where the `torque_limit_violations` are.
    pub torque_limit_by_joint: Vec<JointTorqueExcess>,
    /// RMS over frames of sqrt(mean τ² over actuated joints) (N·m).
    pub rms_torque_nm: f64,
}

/// One joint's frames over its torque limit.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct JointTorqueExcess {
    /// The joint's name (as in model.urdf).
    pub joint: String,
    /// Frames in which |τ| exceeds its effort limit.
    pub frames: usize,
    /// The largest |τ| / effort over all frames (above 1).
    pub max_ratio: f64,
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
    /// frame, those nearest the planned ones (`RESOLVE_PRIOR_WEIGHT`), the joints they put over
    /// their effort limits asked back to them (`RESOLVE_LIMIT_*`).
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
    /// Resolved forces ask the joints they overload back to this fraction below their effort
    /// limits (phase 3's `FullDofSettings::torque_margin`).
    pub torque_margin: f64,
}

/// One frame's entries of [`FrameMetrics`].
struct FrameRow {
    penetration: f64,
    contact_limb_penetration: f64,
    self_penetration: f64,
    force_residual_pct: f64,
    moment_residual: f64,
    cone: usize,
    pull: usize,
    slip: f64,
    limit_violations: usize,
    limit_excess: f64,
    /// (joint, |τ| / effort) of each joint over its limit.
    torque_over: Vec<(usize, f64)>,
    torque_ratio: f64,
    torque_worst_joint: Option<usize>,
    torque_cost: f64,
}

/// Scratch of one thread's frames.
struct Workspace {
    data: Data,
    col: CollisionWorkspace,
    forces: ForceWorkspace,
    contacts: Vec<ContactForce>,
    rows: TorqueRows,
}

/// Weight of a joint's squared excess over its limit in the per-frame resolve, per squared
/// effort limit, against the wrench residual's N²: a joint 10 % over its limit weighs as much as
/// a residual of about 0.14 % of a 75 kg body's weight.
pub const RESOLVE_LIMIT_WEIGHT: f64 = 100.0;

/// At most this many re-solves with the joints found over their limits added.
pub const RESOLVE_LIMIT_PASSES: usize = 3;

/// The torque-limit rows of a frame's resolve (`ForceRows`), reused from frame to frame.
#[derive(Default)]
struct TorqueRows {
    coefficients: Vec<DVec3>,
    targets: Vec<f64>,
    joints: Vec<usize>,
    /// The fraction of its effort limit a row asks its joint back to.
    fraction: f64,
}

impl TorqueRows {
    /// No rows, for a frame whose joints are asked back to `fraction` of their limits.
    fn reset(&mut self, fraction: f64) {
        self.coefficients.clear();
        self.targets.clear();
        self.joints.clear();
        self.fraction = fraction;
    }

    fn as_rows(&self) -> ForceRows<'_> {
        ForceRows {
            coefficients: &self.coefficients,
            targets: &self.targets,
            weight: RESOLVE_LIMIT_WEIGHT,
        }
    }

    /// Adds a row for each actuated joint (finite effort limit e_j) that the forces `fs` (one per
    /// held point) put over `self.fraction` of its limit and that has none yet:
    /// τ_j = τ0_j − Σ_i S_j(p_i) · f_i asked to be ±fraction · e_j, so the row is
    /// Σ_i (S_j(p_i) / e_j) · f_i = (τ0_j ∓ fraction · e_j) / e_j. `data` holds the RNEA without
    /// contacts at the frame (τ0 in `data.tau`, the joints' world motion subspaces in `data.s`).
    /// True when it added one.
    fn add_over_limits(
        &mut self,
        model: &Model,
        data: &Data,
        points: &[BodyPoint],
        held: &[HeldContact],
        positions: &[DVec3],
        fs: &[DVec3],
    ) -> bool {
        let mut added = false;
        for (j, joint) in model.joints.iter().enumerate() {
            let e = joint.limits.effort;
            if !(joint.actuated && e.is_finite() && e > 0.0) || self.joints.contains(&j) {
                continue;
            }
            // The row's coefficients, kept only if the joint is over.
            let start = self.coefficients.len();
            self.coefficients.extend(held.iter().map(|h| {
                if model.is_ancestor(j, points[h.point].joint) {
                    data.s[j].point_velocity(positions[h.point]) / e
                } else {
                    DVec3::ZERO
                }
            }));
            let row = &self.coefficients[start..];
            let tau = data.tau[j] - e * row.iter().zip(fs).map(|(a, f)| a.dot(*f)).sum::<f64>();
            let bound = self.fraction * e;
            if tau.abs() <= bound {
                self.coefficients.truncate(start);
                continue;
            }
            self.targets.push((data.tau[j] - bound * tau.signum()) / e);
            self.joints.push(j);
            added = true;
        }
        added
    }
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

/// The frames of an earlier measurement (at the same times, of the same problem) that are
/// taken as they are instead of being measured again: frame i when `copy[i]`.
pub struct Reuse<'a> {
    pub per_frame: &'a FrameMetrics,
    pub contacts: &'a [FrameContacts],
    pub display: &'a DisplayFrames,
    pub copy: &'a [bool],
}

impl Reuse<'_> {
    /// Frame i as `measure_frame` gave it.
    fn frame(&self, i: usize) -> (FrameRow, FrameContacts, (Vec<f64>, DVec3)) {
        let m = self.per_frame;
        let row = FrameRow {
            penetration: m.penetration_m[i],
            contact_limb_penetration: m.contact_limb_penetration_m[i],
            self_penetration: m.self_penetration_m[i],
            force_residual_pct: m.force_residual_pct_weight[i],
            moment_residual: m.moment_residual_nm[i],
            cone: m.friction_cone_violations[i],
            pull: m.pull_violations[i],
            slip: m.contact_slip_m[i],
            limit_violations: m.joint_limit_violations[i],
            limit_excess: m.joint_limit_excess[i],
            torque_over: m.torque_over[i].clone(),
            torque_ratio: m.torque_ratio[i],
            torque_worst_joint: m.torque_worst_joint[i],
            torque_cost: m.torque_cost[i],
        };
        let per = self.display.body_poses.len() / m.penetration_m.len().max(1);
        let c = &self.display.com[3 * i..3 * i + 3];
        (
            row,
            self.contacts[i].clone(),
            (
                self.display.body_poses[per * i..per * (i + 1)].to_vec(),
                DVec3::new(c[0], c[1], c[2]),
            ),
        )
    }
}

/// Per frame at `times`: whether `now` moves through it exactly as `was` did (the same two
/// keyframes, times, q and q̇, on either side of it) in a keyframe interval whose contacts and
/// forces `same_interval` vouches for, so that its measurement can be copied (`Reuse`; the
/// earlier measurement must have been taken at the same `times`). All false when the two have
/// different keyframe counts.
pub fn unchanged_frames(
    now: &Trajectory,
    was: &Trajectory,
    times: &[f64],
    same_interval: impl Fn(usize) -> bool,
) -> Vec<bool> {
    let nv = now.nv;
    let comparable = now.len() == was.len() && nv == was.nv && now.len() >= 2;
    let same_key = |k: usize| {
        now.times[k] == was.times[k]
            && now.q[k * nv..(k + 1) * nv] == was.q[k * nv..(k + 1) * nv]
            && now.qd[k * nv..(k + 1) * nv] == was.qd[k * nv..(k + 1) * nv]
    };
    times
        .iter()
        .map(|&t| {
            comparable && {
                let (k, _) = now.locate(t);
                same_interval(k) && same_key(k) && same_key(k + 1)
            }
        })
        .collect()
}

/// Measures `traj` at `times`. Frames are measured in parallel, each on its own (a frame's
/// numbers do not depend on the others or on the thread count).
pub fn measure(
    p: &MetricsProblem,
    traj: &Trajectory,
    times: &[f64],
    forces: ForceSource,
) -> Measurement {
    measure_reusing(p, traj, times, forces, None)
}

/// `measure`, taking the frames `reuse` holds from it.
pub fn measure_reusing(
    p: &MetricsProblem,
    traj: &Trajectory,
    times: &[f64],
    forces: ForceSource,
    reuse: Option<Reuse>,
) -> Measurement {
    let frames: Vec<usize> = (0..times.len()).collect();
    let rows = par_map_init(
        &frames,
        || Workspace {
            data: Data::new(p.model),
            col: CollisionWorkspace::default(),
            forces: ForceWorkspace::default(),
            contacts: vec![],
            rows: TorqueRows::default(),
        },
        |w, &i| match &reuse {
            Some(r) if r.copy[i] => r.frame(i),
            _ => measure_frame(p, traj, times[i], &forces, w),
        },
    );
    let mut m = FrameMetrics::default();
    // Per joint: frames over the limit, the largest ratio.
    let mut by_joint = vec![(0usize, 0.0f64); p.model.nv()];
    let mut frames = Vec::with_capacity(times.len());
    let mut placed = Vec::with_capacity(times.len());
    for (r, fc, poses) in rows {
        placed.push(poses);
        m.penetration_m.push(r.penetration);
        m.contact_limb_penetration_m
            .push(r.contact_limb_penetration);
        m.self_penetration_m.push(r.self_penetration);
        m.force_residual_pct_weight.push(r.force_residual_pct);
        m.moment_residual_nm.push(r.moment_residual);
        m.friction_cone_violations.push(r.cone);
        m.pull_violations.push(r.pull);
        m.contact_slip_m.push(r.slip);
        m.joint_limit_violations.push(r.limit_violations);
        m.joint_limit_excess.push(r.limit_excess);
        m.torque_limit_violations.push(r.torque_over.len());
        m.torque_ratio.push(r.torque_ratio);
        m.torque_worst_joint.push(r.torque_worst_joint);
        m.torque_cost.push(r.torque_cost);
        for &(j, ratio) in &r.torque_over {
            by_joint[j].0 += 1;
            by_joint[j].1 = by_joint[j].1.max(ratio);
        }
        m.torque_over.push(r.torque_over);
        frames.push(fc);
    }
    let summary = summarize(p.model, &m, &by_joint);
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
        skipped_allowance: f64::INFINITY,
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
            let wrench = (-r0.linear, -r0.angular);
            let settings = ForceSettings::default();
            let prior = planned.as_deref().map(|f| ForcePrior {
                forces: f,
                weight: RESOLVE_PRIOR_WEIGHT,
            });
            let solve = |rows: Option<ForceRows>, ws: &mut ForceWorkspace| {
                let goals = ForceGoals { prior, rows };
                solve_contact_forces_near(&pts, data.com, wrench, weight, &settings, goals, ws)
                    .forces
            };
            let mut fs = solve(None, &mut w.forces);
            // Resolved forces: joints they put over their limits are asked back to them, until
            // none is (or `RESOLVE_LIMIT_PASSES`): a hinge by active sets. data.tau still
            // holds τ0.
            if prior.is_some() {
                w.rows.reset(1.0 - p.torque_margin);
                for _ in 0..RESOLVE_LIMIT_PASSES {
                    if !w
                        .rows
                        .add_over_limits(model, data, p.points, held, &fc.positions, &fs)
                    {
                        break;
                    }
                    fs = solve(Some(w.rows.as_rows()), &mut w.forces);
                }
            }
            fs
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
    let (mut tcost, mut torque_ratio, mut torque_worst_joint) = (0.0, 0.0f64, None);
    let mut torque_over = vec![];
    for (j, joint) in model.joints.iter().enumerate() {
        if joint.actuated {
            let (tau, effort) = (data.tau[j], joint.limits.effort);
            tcost += tau * tau;
            if tau.abs() > effort * (1.0 + 1e-9) {
                torque_over.push((j, tau.abs() / effort));
            }
            if effort.is_finite()
                && effort > 0.0
                && (torque_worst_joint.is_none() || tau.abs() / effort > torque_ratio)
            {
                torque_ratio = tau.abs() / effort;
                torque_worst_joint = Some(j);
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
        contact_limb_penetration: col.skipped_scene_penetration(data, &p.skip_scene[k], &mut w.col),
        self_penetration: rc.self_penetration,
        force_residual_pct: 100.0 * r.linear.length() / weight,
        moment_residual: r.angular.length(),
        cone,
        pull,
        slip,
        limit_violations,
        limit_excess,
        torque_over,
        torque_ratio,
        torque_worst_joint,
        torque_cost: tcost,
    };
    (row, fc, placed)
}

/// Penetrations (m) of one configuration `q` whose limbs `active` are in contact, measured as a
/// plan's frame is (`measure_frame`, the end bodies of those limbs left out of the scene's as in
/// a held interval: `schedule::end_capsules`): the scene's, that of the active limbs' end bodies, and between body parts.
/// For showing a key pose before it is planned.
pub fn pose_penetrations(model: &Model, scene: &Scene, q: &[f64], active: &[Limb]) -> [f64; 3] {
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, q);
    let pairs = SelfCollisionPairs::new(model);
    let col = CollisionCost {
        model,
        scene,
        pairs: &pairs,
        margin: 0.0,
        self_weight: 1.0,
        skipped_allowance: f64::INFINITY,
    };
    let mut skip = vec![false; model.capsules.len()];
    for (ei, _) in
        (model.end_effectors.iter().enumerate()).filter(|(_, e)| active.contains(&e.limb))
    {
        for c in end_capsules(model, ei) {
            skip[c] = true;
        }
    }
    let mut ws = CollisionWorkspace::default();
    let rc = col.evaluate(&data, &skip, &mut ws, None);
    [
        rc.scene_penetration,
        col.skipped_scene_penetration(&data, &skip, &mut ws),
        rc.self_penetration,
    ]
}

/// A key pose's touch (`schedule::ContactSchedule::touches`) in the frame at that key pose.
#[derive(Clone, Debug, PartialEq)]
pub struct KeyContactMiss {
    /// Key pose index (from 0).
    pub pose: usize,
    /// Index into `Model::end_effectors`.
    pub effector: usize,
    /// The farthest of its points from their spots (m).
    pub distance_m: f64,
}

/// Per key pose and touching effector, how far the frame at that key pose's time (`key_times`,
/// s; frames within 1 µs of it) leaves its points from their spots. `touches` is per key pose,
/// `contacts` per frame at `frame_times`.
pub fn key_contact_misses(
    points: &[BodyPoint],
    touches: &[Vec<HeldContact>],
    key_times: &[f64],
    frame_times: &[f64],
    contacts: &[FrameContacts],
) -> Vec<KeyContactMiss> {
    let mut out: Vec<KeyContactMiss> = vec![];
    for (pose, (tc, &t)) in touches.iter().zip(key_times).enumerate() {
        let Some(f) = frame_times.iter().position(|&ft| (ft - t).abs() < 1e-6) else {
            continue;
        };
        for h in tc {
            let effector = points[h.point].effector;
            let d = contacts[f].positions[h.point].distance(h.target);
            match out
                .iter_mut()
                .find(|m| m.pose == pose && m.effector == effector)
            {
                Some(m) => m.distance_m = m.distance_m.max(d),
                None => out.push(KeyContactMiss {
                    pose,
                    effector,
                    distance_m: d,
                }),
            }
        }
    }
    out
}

/// `by_joint`: per joint, the frames over its torque limit and the largest |τ| / effort there.
fn summarize(model: &Model, m: &FrameMetrics, by_joint: &[(usize, f64)]) -> SummaryMetrics {
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt();
    let nact = model.joints.iter().filter(|j| j.actuated).count().max(1) as f64;
    let per_joint: Vec<f64> = m.torque_cost.iter().map(|c| (c / nact).sqrt()).collect();
    let mut torque_limit_by_joint: Vec<JointTorqueExcess> = by_joint
        .iter()
        .enumerate()
        .filter(|(_, &(frames, _))| frames > 0)
        .map(|(j, &(frames, max_ratio))| JointTorqueExcess {
            joint: model.joints[j].name.clone(),
            frames,
            max_ratio,
        })
        .collect();
    torque_limit_by_joint
        .sort_by(|a, b| b.frames.cmp(&a.frames).then_with(|| a.joint.cmp(&b.joint)));
    SummaryMetrics {
        max_penetration_m: max(&m.penetration_m),
        max_contact_limb_penetration_m: max(&m.contact_limb_penetration_m),
        max_self_penetration_m: max(&m.self_penetration_m),
        max_force_residual_pct_weight: max(&m.force_residual_pct_weight),
        rms_force_residual_pct_weight: rms(&m.force_residual_pct_weight),
        max_moment_residual_nm: max(&m.moment_residual_nm),
        rms_moment_residual_nm: rms(&m.moment_residual_nm),
        max_contact_slip_m: max(&m.contact_slip_m),
        max_key_contact_miss_m: 0.0,
        friction_cone_violations: m.friction_cone_violations.iter().sum(),
        pull_violations: m.pull_violations.iter().sum(),
        joint_limit_violations: m.joint_limit_violations.iter().sum(),
        max_joint_limit_excess: max(&m.joint_limit_excess),
        torque_limit_violations: m.torque_limit_violations.iter().sum(),
        max_torque_ratio: max(&m.torque_ratio),
        torque_limit_by_joint,
        rms_torque_nm: rms(&per_joint),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithm::rnea;
    use crate::character::rocketbox::{build_rocketbox, RocketboxOptions};
    use crate::model::Limb;

    const URDF: &str = include_str!("../../tests/fixtures/itomp/rocketbox_male.urdf");

    /// Rocketbox standing still at q = 0 on both soles, and the sole points: (point, joint,
    /// local, toe?) with the toes the points of positive local y.
    fn standing() -> (Model, Vec<BodyPoint>, Vec<bool>, Vec<bool>, Trajectory) {
        let model =
            build_rocketbox(URDF, "rocketbox_male.urdf", &RocketboxOptions::default()).unwrap();
        let (mut points, mut toe, mut left) = (vec![], vec![], vec![]);
        for (ei, ee) in model.end_effectors.iter().enumerate() {
            if !matches!(ee.limb, Limb::LeftFoot | Limb::RightFoot) {
                continue;
            }
            for cp in &ee.contact_points {
                points.push(BodyPoint::on_effector(&model, ei, *cp));
                toe.push(cp.y > 0.1);
                left.push(ee.limb == Limb::LeftFoot);
            }
        }
        let nv = model.nv();
        let traj =
            Trajectory::new(nv, vec![0.0, 1.0], vec![0.0; 2 * nv], vec![0.0; 2 * nv]).unwrap();
        (model, points, toe, left, traj)
    }

    /// Every point held where `data` places it, on a floor (normal +z), by friction.
    fn held_where_they_are(points: &[BodyPoint], data: &Data) -> Vec<HeldContact> {
        points
            .iter()
            .enumerate()
            .map(|(i, bp)| HeldContact {
                point: i,
                target: data.omi[bp.joint].transform_point3(bp.local),
                normal: DVec3::Z,
                grip: false,
            })
            .collect()
    }

    /// Each touching effector's farthest point from its spot, in the frame at its key pose;
    /// a key pose no frame falls on is left out.
    #[test]
    fn key_contact_misses_are_each_touching_effectors_farthest_point_at_its_key_pose() {
        let (model, points, _, left, traj) = standing();
        let mut data = Data::new(&model);
        forward_kinematics(&model, &mut data, traj.q_at(0));
        let on = held_where_they_are(&points, &data);
        let frame = |shift: DVec3| FrameContacts {
            positions: on.iter().map(|h| h.target + shift).collect(),
            forces: vec![DVec3::ZERO; on.len()],
            active: vec![false; on.len()],
            normals: vec![DVec3::ZERO; on.len()],
            grips: vec![false; on.len()],
        };
        let lefts: Vec<HeldContact> = on
            .iter()
            .zip(&left)
            .filter(|(_, &l)| l)
            .map(|(h, _)| *h)
            .collect();
        let rights: Vec<HeldContact> = on
            .iter()
            .zip(&left)
            .filter(|(_, &l)| !l)
            .map(|(h, _)| *h)
            .collect();
        let mut moved = frame(DVec3::new(0.0, 0.0, 0.05));
        moved.positions[rights[0].point] += DVec3::new(0.3, 0.0, 0.0);
        let misses = key_contact_misses(
            &points,
            &[lefts.clone(), [lefts, rights.clone()].concat(), rights],
            &[0.0, 1.0, 0.7],
            &[0.0, 0.5, 1.0],
            &[frame(DVec3::new(0.01, 0.0, 0.0)), frame(DVec3::ZERO), moved],
        );
        let effector =
            |l: bool| points[on.iter().zip(&left).find(|(_, &x)| x == l).unwrap().0.point].effector;
        let got: Vec<(usize, usize, f64)> = misses
            .iter()
            .map(|m| (m.pose, m.effector, m.distance_m))
            .collect();
        assert_eq!(got.len(), 3, "{got:?}");
        assert_eq!((got[0].0, got[0].1), (0, effector(true)));
        assert!((got[0].2 - 0.01).abs() < 1e-12, "{got:?}");
        assert_eq!((got[1].0, got[1].1), (1, effector(true)));
        assert!((got[1].2 - 0.05).abs() < 1e-12, "{got:?}");
        assert_eq!((got[2].0, got[2].1), (1, effector(false)));
        assert!(
            (got[2].2 - (0.3f64.powi(2) + 0.05f64.powi(2)).sqrt()).abs() < 1e-12,
            "{got:?}"
        );
    }

    /// Standing with the ground 2 cm above the lowest foot capsule: the feet sink 2 cm. Skipped
    /// (feet in contact), that shows in `contact_limb_penetration_m` and not in `penetration_m`;
    /// not skipped, the other way round.
    #[test]
    fn feet_in_contact_report_their_penetration_apart() {
        let (model, points, _, _, traj) = standing();
        let mut data = Data::new(&model);
        forward_kinematics(&model, &mut data, &traj.eval(0.5).q);
        let feet: Vec<bool> = model
            .capsules
            .iter()
            .map(|c| {
                model.end_effectors.iter().any(|e| {
                    matches!(e.limb, Limb::LeftFoot | Limb::RightFoot)
                        && model.frames[e.frame].joint == c.joint
                })
            })
            .collect();
        assert_eq!(feet.iter().filter(|&&f| f).count(), 2);
        let lowest = model
            .capsules
            .iter()
            .zip(&feet)
            .filter(|(_, &f)| f)
            .map(|(c, _)| {
                let w = crate::collision::WorldCapsule::of_body(c, &data);
                w.a.z.min(w.b.z) - w.radius
            })
            .fold(f64::INFINITY, f64::min);
        let scene = Scene::ground_plane(lowest + 0.02).unwrap();
        let pairs = SelfCollisionPairs::new(&model);
        let at = |skip: Vec<bool>| {
            let problem = MetricsProblem {
                model: &model,
                scene: &scene,
                pairs: &pairs,
                points: &points,
                held: &[vec![]],
                skip_scene: &[skip],
                friction: 0.8,
                torque_margin: 0.04,
            };
            measure(&problem, &traj, &[0.5], ForceSource::BestPerFrame).per_frame
        };
        let skipped = at(feet.clone());
        assert!(skipped.penetration_m[0] < 1e-9, "{skipped:?}");
        assert!(
            (skipped.contact_limb_penetration_m[0] - 0.02).abs() < 1e-6,
            "{skipped:?}"
        );
        let counted = at(vec![false; feet.len()]);
        assert!(
            (counted.penetration_m[0] - 0.02).abs() < 1e-6,
            "{counted:?}"
        );
        assert_eq!(counted.contact_limb_penetration_m[0], 0.0);
        // A key pose shown on its own measures as the frame does, by which limbs touch.
        let q = traj.eval(0.5).q;
        let on_feet = pose_penetrations(&model, &scene, &q, &[Limb::LeftFoot, Limb::RightFoot]);
        let frame = |m: &FrameMetrics| {
            [
                m.penetration_m[0],
                m.contact_limb_penetration_m[0],
                m.self_penetration_m[0],
            ]
        };
        assert_eq!(on_feet, frame(&skipped));
        assert_eq!(pose_penetrations(&model, &scene, &q, &[]), frame(&counted));
    }

    #[test]
    fn frames_an_edit_did_not_move_are_copied_as_they_would_be_measured() {
        // Standing on both soles, four keyframes swaying the hips; then the last keyframe is
        // moved. The frames of the first two intervals are copied from the first measurement,
        // those of the last are measured again, and the whole is what a fresh measurement of
        // the moved motion gives, to the bit.
        let (model, points, _, _, _) = standing();
        let nv = model.nv();
        let x = model.root.translation[0];
        let (times, mut q) = (vec![0.0, 0.4, 0.8, 1.2], vec![0.0; 4 * nv]);
        for (k, dx) in [0.0, 0.02, -0.01, 0.015].into_iter().enumerate() {
            q[k * nv + x] = dx;
        }
        let was = Trajectory::new(nv, times, q, vec![0.0; 4 * nv]).unwrap();
        let mut data = Data::new(&model);
        forward_kinematics(&model, &mut data, &was.q[..nv]);
        let held = held_where_they_are(&points, &data);
        let scene = Scene::ground_plane(-0.01).unwrap();
        let pairs = SelfCollisionPairs::new(&model);
        let (held, skip) = (vec![held; 3], vec![vec![false; model.capsules.len()]; 3]);
        let problem = MetricsProblem {
            model: &model,
            scene: &scene,
            pairs: &pairs,
            points: &points,
            held: &held,
            skip_scene: &skip,
            friction: 0.8,
            torque_margin: 0.04,
        };
        let frames: Vec<f64> = (0..25).map(|i| 1.2 * i as f64 / 24.0).collect();
        let first = measure(&problem, &was, &frames, ForceSource::BestPerFrame);
        let mut now = was.clone();
        now.q[3 * nv + x] += 0.03;
        let copy = unchanged_frames(&now, &was, &frames, |_| true);
        // The frames in the first two intervals (t up to 0.8 s; which interval a frame at 0.8
        // falls in is the trajectory's `locate`).
        let first_two: Vec<bool> = frames.iter().map(|&t| was.locate(t).0 < 2).collect();
        assert_eq!(copy, first_two);
        assert_eq!(copy.iter().filter(|&&c| c).count(), 17);
        let reuse = Reuse {
            per_frame: &first.per_frame,
            contacts: &first.contacts,
            display: &first.display,
            copy: &copy,
        };
        let reused = measure_reusing(
            &problem,
            &now,
            &frames,
            ForceSource::BestPerFrame,
            Some(reuse),
        );
        let fresh = measure(&problem, &now, &frames, ForceSource::BestPerFrame);
        assert_eq!(reused.per_frame, fresh.per_frame);
        assert_eq!(reused.summary, fresh.summary);
        assert_eq!(reused.contacts, fresh.contacts);
        assert_eq!(reused.display, fresh.display);
        assert_ne!(fresh.per_frame, first.per_frame, "the edit shows");
        // An interval the caller does not vouch for (other contacts or forces) is measured.
        let but_first = unchanged_frames(&now, &was, &frames, |k| k != 0);
        for (i, &t) in frames.iter().enumerate() {
            assert_eq!(but_first[i], copy[i] && was.locate(t).0 != 0, "frame {i}");
        }
    }

    #[test]
    fn resolved_forces_bring_a_joint_the_planned_ones_overload_back_within_its_limit() {
        // Standing still. The planned forces balance, but lean the left sole's load onto its
        // toes (the right sole making up for it), which loads a left ankle joint. With that
        // joint's limit set between what the planned forces and the best balanced ones ask of
        // it, the resolve keeps the frame balanced and brings the joint back inside its limit;
        // the planned forces stay over it.
        let (mut model, points, toe, left, traj) = standing();
        let mut data = Data::new(&model);
        let s = traj.eval(0.5);
        forward_kinematics(&model, &mut data, &s.q);
        let held = held_where_they_are(&points, &data);
        let weight = model.total_mass() * model.gravity.length();
        let r0 = balance_residual(&model, &mut data, &s.q, &s.qd, &s.qdd, &[]);
        let pts: Vec<ContactPoint> = held
            .iter()
            .map(|h| ContactPoint {
                position: h.target,
                normal: h.normal,
                friction: 0.8,
                grip: false,
            })
            .collect();
        let solve = |rows: Option<ForceRows>| {
            solve_contact_forces_near(
                &pts,
                data.com,
                (-r0.linear, -r0.angular),
                weight,
                &ForceSettings::default(),
                ForceGoals { prior: None, rows },
                &mut ForceWorkspace::default(),
            )
            .forces
        };
        let best = solve(None);
        // The planned forces: balanced too, their left toes' load minus left heels' load 240 N
        // above the best ones' (the right sole makes up for it).
        let lean: Vec<DVec3> = (0..pts.len())
            .map(|i| match (left[i], toe[i]) {
                (true, true) => DVec3::Z,
                (true, false) => -DVec3::Z,
                _ => DVec3::ZERO,
            })
            .collect();
        let leaning = |f: &[DVec3]| lean.iter().zip(f).map(|(a, f)| a.dot(*f)).sum::<f64>();
        let planned = solve(Some(ForceRows {
            coefficients: &lean,
            targets: &[leaning(&best) + 240.0],
            weight: 1.0,
        }));
        assert!((leaning(&planned) - leaning(&best) - 240.0).abs() < 1.0);
        let torques = |forces: &[DVec3], data: &mut Data| {
            let contacts: Vec<ContactForce> = points
                .iter()
                .zip(forces)
                .map(|(bp, f)| ContactForce {
                    joint: bp.joint,
                    point: bp.local,
                    force: *f,
                })
                .collect();
            rnea(&model, data, &s.q, &s.qd, &s.qdd, &contacts).to_vec()
        };
        let (tp, tb) = (torques(&planned, &mut data), torques(&best, &mut data));
        let ankle = points[left.iter().position(|&l| l).unwrap()].joint;
        let j = (0..model.nv())
            .filter(|&j| model.is_ancestor(j, ankle) && model.joints[j].actuated)
            .filter(|&j| model.joints[j].name.contains("left_foot"))
            .max_by(|&a, &b| (tp[a] - tb[a]).abs().total_cmp(&(tp[b] - tb[b]).abs()))
            .unwrap();
        assert!(
            tp[j].abs() > 2.0 * tb[j].abs() + 5.0,
            "{}: {} against {} N·m",
            model.joints[j].name,
            tp[j],
            tb[j]
        );
        let margin = crate::planner::full_dof::FullDofSettings::default().torque_margin;
        model.joints[j].limits.effort = 0.5 * (tp[j].abs() + tb[j].abs() / (1.0 - margin));

        let pairs = SelfCollisionPairs::new(&model);
        let scene = Scene::ground_plane(-1.0).unwrap();
        let problem = MetricsProblem {
            model: &model,
            scene: &scene,
            pairs: &pairs,
            points: &points,
            held: &[held],
            skip_scene: &[vec![false; model.capsules.len()]],
            friction: 0.8,
            torque_margin: margin,
        };
        let ft = ForceTrajectory {
            start: vec![planned.clone()],
            end: vec![planned],
        };
        let at = |src| measure(&problem, &traj, &[0.5], src);
        let (planned_run, resolved_run) = (
            at(ForceSource::Planned(&ft)),
            at(ForceSource::Resolved(&ft)),
        );
        let (as_planned, resolved) = (&planned_run.per_frame, &resolved_run.per_frame);
        // The one joint over is named, with its ratio, which is the frame's worst.
        let ratio = tp[j].abs() / model.joints[j].limits.effort;
        assert!(ratio > 1.0);
        assert_eq!(
            planned_run.summary.torque_limit_by_joint,
            vec![JointTorqueExcess {
                joint: model.joints[j].name.clone(),
                frames: 1,
                max_ratio: planned_run.summary.max_torque_ratio,
            }]
        );
        assert!((as_planned.torque_ratio[0] - ratio).abs() < 1e-9 * ratio);
        assert_eq!(as_planned.torque_worst_joint[0], Some(j));
        assert!(resolved_run.summary.torque_limit_by_joint.is_empty());
        assert!(resolved.torque_ratio[0] <= 1.0 && resolved.torque_ratio[0] > 0.5);
        assert!(
            as_planned.force_residual_pct_weight[0] < 0.05,
            "{as_planned:?}"
        );
        assert_eq!(as_planned.torque_limit_violations[0], 1);
        assert_eq!(resolved.torque_limit_violations[0], 0, "{resolved:?}");
        assert!(resolved.force_residual_pct_weight[0] < 0.05, "{resolved:?}");
        assert_eq!(
            resolved.friction_cone_violations[0] + resolved.pull_violations[0],
            0
        );
    }
}
