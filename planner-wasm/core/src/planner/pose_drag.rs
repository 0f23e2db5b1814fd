//! Dragging a key pose: inverse kinematics that moves one limb's contact patch, or the body (its
//! root, the pelvis), to a target while the active contacts stay where they are.
//!
//! Dragging the body moves the root's origin to the target with every active contact held: the
//! hips go over the standing foot, the limbs bend to keep their holds.
//!
//! The dragged patch keeps its orientation and its centre goes to the target. When the dragged
//! limb is in contact and a surface lies within `RepairSettings::search_radius` of the target,
//! the patch **snaps** onto it: its centre goes to the nearest surface point and it turns flat
//! against the surface (the repair's rule, `repair::choose_surface`). Every other active contact
//! holds its four points in place. The whole body may move (floating base included), pulled
//! towards the starting pose by a small regularisation; other body parts are pushed out of the
//! scene while the contacts come first (as the repair does).
//!
//! The held contacts come before the handle: a target out of reach with them held (a hand pulled
//! three metres away) takes the handle as far towards it as the held patches allow, and the held
//! patches stay where they are; a least-squares compromise would drag them off their surfaces,
//! the feet off the floor. Units: m, rad; world frame, z up.

use glam::{DQuat, DVec3};
use serde::Serialize;

use crate::algorithm::forward_kinematics;
use crate::data::Data;
use crate::error::{Error, Result};
use crate::model::{Limb, Model};
use crate::planner::ik::{solve_ik, IkProblem, IkResult, PenetrationGoal, PointGoal};
use crate::planner::repair::{
    choose_surface, patch_fk, patch_goals, skip_contact_capsules, RepairSettings,
};
use crate::scene::Scene;

/// What is dragged.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DragHandle {
    /// A limb's contact patch (its centre).
    Limb(Limb),
    /// The body: the origin of the floating base's last joint (the pelvis).
    Body,
}

/// Where the drag ended up.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DragResult {
    /// The new configuration (nv).
    pub q: Vec<f64>,
    /// Whether every goal (the dragged handle and the held contacts) is met within 1 mm. When
    /// not, the held contacts came first: the handle stopped short of its target.
    pub reached: bool,
    /// Largest distance (m) of a goal point from its target.
    pub max_point_error_m: f64,
    /// The surface point the dragged patch snapped to (m, world), when it did.
    pub snapped_to: Option<DVec3>,
    /// The handle after the drag (m, world): the patch centre, or the body's root.
    pub patch_centre: DVec3,
}

/// Joint of the floating base that carries the pelvis: the last of the six base joints.
const ROOT_JOINT: usize = 5;

/// Weight of the handle's goals, relative to the held patches', when the handle cannot reach its
/// target with them held: small enough that the held patches give way by micrometres at most,
/// large enough (against the regularisation's 1e-3) that the handle still goes as far as it can.
const REACH_WEIGHT_RATIO: f64 = 1e-3;

/// How far (m) a solution leaves its goals: the held patches' worst point and the handle's.
#[derive(Clone, Copy, Debug)]
struct Errors {
    held: f64,
    handle: f64,
}

impl Errors {
    /// Of `q`: `goals[..held]` are the held patches', the rest the handle's.
    fn of(model: &Model, data: &mut Data, q: &[f64], goals: &[PointGoal], held: usize) -> Self {
        forward_kinematics(model, data, q);
        let worst = |gs: &[PointGoal]| {
            gs.iter()
                .map(|g| (data.omi[g.joint].transform_point3(g.local) - g.target).length())
                .fold(0.0, f64::max)
        };
        Errors {
            held: worst(&goals[..held]),
            handle: worst(&goals[held..]),
        }
    }

    /// Whether `self` beats `other`: the held patches within `tolerance` first, then the handle
    /// nearer its target; when neither holds them, the one that leaves them less.
    fn beats(&self, other: &Errors, tolerance: f64) -> bool {
        match (self.held <= tolerance, other.held <= tolerance) {
            (true, false) => true,
            (false, true) => false,
            (true, true) => self.handle < other.handle,
            (false, false) => self.held < other.held,
        }
    }
}

/// Where `handle` is in configuration `q` (nv; m, world): the centre of the limb's contact
/// patch, or the root's origin for the body; `None` for a limb without a patch, a character
/// without a floating base or a `q` of the wrong length.
pub fn handle_position(model: &Model, q: &[f64], handle: DragHandle) -> Option<DVec3> {
    if q.len() != model.nv() || model.nv() <= ROOT_JOINT {
        return None;
    }
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, q);
    match handle {
        DragHandle::Limb(limb) => model
            .end_effectors
            .iter()
            .position(|e| e.limb == limb && !e.contact_points.is_empty())
            .map(|e| patch_fk(model, &data, e).centre),
        DragHandle::Body => Some(data.omi[ROOT_JOINT].translation),
    }
}

/// Moves `limb`'s patch centre to `target` (m, world) from configuration `q` (nv). `active` lists
/// the limbs in contact: their patches are held (the dragged one snaps when it is among them).
pub fn drag_end_effector(
    model: &Model,
    scene: &Scene,
    q: &[f64],
    limb: Limb,
    target: DVec3,
    active: &[Limb],
    settings: &RepairSettings,
) -> Result<DragResult> {
    drag(
        model,
        scene,
        q,
        DragHandle::Limb(limb),
        target,
        active,
        settings,
    )
}

/// Moves the handle to `target` (m, world) from `q` (nv), the patches of the `active` limbs held.
pub fn drag(
    model: &Model,
    scene: &Scene,
    q: &[f64],
    handle: DragHandle,
    target: DVec3,
    active: &[Limb],
    settings: &RepairSettings,
) -> Result<DragResult> {
    drag_holding(model, scene, q, q, handle, target, active, settings)
}

/// `drag` from `q`, with the `active` limbs' patches held where they are in `hold` (nv): a drag
/// in many steps starts each from the last step's result but holds the patches where the drag
/// began, so that what one step's solve leaves off (up to `contact_tolerance`) does not add up
/// over the steps of a long drag.
#[allow(clippy::too_many_arguments)]
pub fn drag_holding(
    model: &Model,
    scene: &Scene,
    q: &[f64],
    hold: &[f64],
    handle: DragHandle,
    target: DVec3,
    active: &[Limb],
    settings: &RepairSettings,
) -> Result<DragResult> {
    let fail = |m: String| Error::new("drag", format!("{handle:?}"), m);
    for (what, c) in [("", q), ("held ", hold)] {
        if c.len() != model.nv() || c.iter().any(|v| !v.is_finite()) {
            return Err(fail(format!(
                "the {what}pose needs {} finite joint values, got {}",
                model.nv(),
                c.len()
            )));
        }
    }
    if !target.is_finite() {
        return Err(fail("the target is not finite".into()));
    }
    if model.nv() <= ROOT_JOINT {
        return Err(fail("the character has no floating base".into()));
    }
    let dragged = match handle {
        DragHandle::Limb(limb) => Some(
            model
                .end_effectors
                .iter()
                .position(|e| e.limb == limb && !e.contact_points.is_empty())
                .ok_or_else(|| fail("the character has no contact patch on this limb".into()))?,
        ),
        DragHandle::Body => None,
    };
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, hold);

    let mut goals = Vec::new();
    let mut skip = vec![false; model.capsules.len()];
    for (e, ee) in model.end_effectors.iter().enumerate() {
        if Some(e) == dragged || !active.contains(&ee.limb) || ee.contact_points.is_empty() {
            continue;
        }
        let fk = patch_fk(model, &data, e);
        goals.extend(patch_goals(model, e, &fk.points, settings.contact_weight));
        skip_contact_capsules(model, e, &mut skip);
    }
    let held = goals.len();
    forward_kinematics(model, &mut data, q);
    let mut surface = None;
    // The joints tried first: the dragged limb's own chain; for the body, everything.
    let mut first = vec![dragged.is_none(); model.nv()];
    match (handle, dragged) {
        (DragHandle::Limb(limb), Some(d)) => {
            let fk = patch_fk(model, &data, d);
            if active.contains(&limb) {
                surface = choose_surface(scene, target, &fk, settings, &mut Vec::new());
            }
            let (centre, rot) = match surface {
                Some(s) => (s.point, DQuat::from_rotation_arc(fk.normal, -s.normal)),
                None => (target, DQuat::IDENTITY),
            };
            let points: Vec<DVec3> = fk
                .points
                .iter()
                .map(|p| centre + rot * (*p - fk.centre))
                .collect();
            goals.extend(patch_goals(model, d, &points, settings.contact_weight));
            if surface.is_some() {
                skip_contact_capsules(model, d, &mut skip);
            }
            for j in model.own_chain(d) {
                first[j] = true;
            }
        }
        _ => goals.push(PointGoal {
            joint: ROOT_JOINT,
            local: DVec3::ZERO,
            target,
            weight: settings.contact_weight,
        }),
    }

    let tol = settings.contact_tolerance;
    let mut problem = IkProblem::new(model, q);
    problem.regularization = settings.regularization;
    problem.points = goals;
    problem.free = first;
    let mut solve = |problem: &IkProblem, from: &[f64]| -> Result<(IkResult, Errors)> {
        let r = solve_ik(problem, from, &settings.ik)?;
        let e = Errors::of(model, &mut data, &r.q, &problem.points, held);
        Ok((r, e))
    };
    let reached = |e: &Errors| e.held <= tol && e.handle <= tol;
    let (mut res, mut err) = solve(&problem, q)?;
    // Then every joint but the floating base (the body bends, it does not slide), then all.
    for base_free in [false, true] {
        if reached(&err) || dragged.is_none() {
            break;
        }
        problem.free = (0..model.nv())
            .map(|j| base_free || j > ROOT_JOINT)
            .collect();
        let (wider, e) = solve(&problem, q)?;
        if e.beats(&err, tol) {
            (res, err) = (wider, e);
        }
    }
    // Out of reach with the held patches where they are: the handle goes as far as they allow.
    // Its goals keep the lower weight for the push-out below, so that it too yields first.
    if !reached(&err) {
        for g in &mut problem.points[held..] {
            g.weight *= REACH_WEIGHT_RATIO;
        }
        problem.free = vec![true; model.nv()];
        let (reach, e) = solve(&problem, &res.q)?;
        if e.beats(&err, tol) {
            (res, err) = (reach, e);
        }
    }
    if settings.push_out {
        problem.penetration = Some(PenetrationGoal {
            scene,
            skip,
            margin: settings.penetration_margin,
            weight: settings.penetration_weight,
        });
        let (pushed, e) = solve(&problem, &res.q)?;
        if e.held <= err.held.max(tol) && e.handle <= err.handle.max(tol) {
            (res, err) = (pushed, e);
        }
    }
    forward_kinematics(model, &mut data, &res.q);
    let at = match dragged {
        Some(d) => patch_fk(model, &data, d).centre,
        None => data.omi[ROOT_JOINT].translation,
    };
    Ok(DragResult {
        reached: reached(&err),
        max_point_error_m: err.held.max(err.handle),
        snapped_to: surface.map(|s| s.point),
        patch_centre: at,
        q: res.q,
    })
}
