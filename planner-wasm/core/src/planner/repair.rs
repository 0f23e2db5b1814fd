//! Input repair of the key poses, before phase 1.
//!
//! Real key poses are imperfect (see `shared/notes/itomp-data.md`): stated contacts a few cm off
//! their surfaces or far from the limb, body parts inside the scene, angles that wrap by 2π
//! between poses, files without contact information. [`repair`] turns each input pose into a
//! [`RepairedPose`] and reports every change in a [`PoseRepair`]:
//!
//! 1. **Unwrap.** Every revolute joint (the root rotations included) is shifted by the multiple
//!    of 2π that brings it nearest the previous pose's (unwrapped) value; in the first pose, the
//!    multiple that brings it into (or nearest) its joint range, when that lowers the violation.
//! 2. **Contacts.** Per limb with an end-effector: active when stated active, or, when the input
//!    does not say (`LimbContact::active == None` or the limb is not listed), when a contact point
//!    of its patch (forward kinematics) is within `detect_distance` of a surface and the patch
//!    faces it (`detect_min_cos`). The target surface point is the nearest surface point to the
//!    stated position, or to the patch centre for a detected contact; among faces within
//!    `face_tolerance` of the nearest, the one whose normal best opposes the patch normal wins;
//!    faces buried inside another solid are skipped, and so, for a foot, are faces of a solid
//!    whose plane the hip is behind (a sole pushes from a face's outside: climb's RB-PRM file
//!    states a foot millimetres from the back of a hold, where the wall would be), unless that
//!    leaves no face within `max_contact_move`. A contact whose patch centre is farther
//!    than `max_contact_move` from its target is dropped (with a note), unless that leaves the
//!    pose without any contact, in which case the nearest such contact is kept (with a note).
//! 3. **Patch targets.** The patch is rotated by the smallest rotation that makes its normal
//!    oppose the surface normal (this keeps its yaw about the normal) and translated so its centre
//!    is on the target: contact point k goes to `s + R (p_k − c)`, with `p_k`, `c` its forward-
//!    kinematics points and centre.
//! 4. **IK.** [`crate::planner::ik`] moves the whole configuration so every contact point meets its
//!    target (weight `contact_weight`) and pushes every capsule out of the scene (weight
//!    `penetration_weight`, clearance `penetration_margin`) except those on the end bodies of the
//!    active limbs, while staying close to the unwrapped input (weight `regularization`). Joint
//!    bounds are the model limits widened to include the input value (see `IkProblem::new`).
//!    A patch of three or more points that holds the wrist end of its forearm inside the scene
//!    then slides along its surface until that end clears it (`contact_clearance`), and the IK
//!    runs again from there. A pose left deeper in the scene than it was given is solved again
//!    with only the contact limbs' own chains moving, and with contacts and push-out in one
//!    solve; the least penetrating of those that meets the contacts is kept when it takes at
//!    least half of the excess depth away.
//! 5. **Report.** Per pose: the unwrap shifts, per limb what was stated, detected, dropped, how far
//!    the patch was from its target before and after, how far it slid for clearance, the worst
//!    non-contact penetration before and after, the largest joint change, and warnings (a contact
//!    the IK could not meet within `contact_tolerance` is a warning, not an error).
//!
//! Units: metres, radians; world frame z-up. Errors (naming the pose): no poses, a `q` of the wrong
//! length or with a non-finite entry, a non-finite stated position, a limb listed twice, bad
//! settings.

use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

use crate::algorithm::{forward_kinematics, frame_placement};
use crate::collision::point_query::{nearest_surface_point, surface_candidates, SurfacePoint};
use crate::collision::{CapsuleSceneQuery, WorldCapsule};
use crate::data::Data;
use crate::error::{Error, Result};
use crate::model::{JointKind, Limb, Model};
use crate::planner::ik::{solve_ik, IkProblem, IkResult, IkSettings, PenetrationGoal, PointGoal};
use crate::planner::problem::{ContactRepair, ContactTarget, KeyPose, PoseRepair, RepairedPose};
use crate::scene::{PieceShape, Scene};

/// Settings of [`repair`]. Distances in metres. Serialised with defaults for missing fields.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RepairSettings {
    /// Unwrap revolute joints by multiples of 2π (step 1). Default true.
    pub unwrap: bool,
    /// A limb whose contact is not stated is in contact when a contact point of its patch is
    /// within this distance of a surface (or inside it). Default 0.06 m.
    pub detect_distance: f64,
    /// ... and when the cosine between its patch normal and the reversed surface normal is at least
    /// this (0.5 = within 60°). Default 0.5.
    pub detect_min_cos: f64,
    /// Radius searched for a surface around a stated position or a patch centre. Default 0.5 m.
    pub search_radius: f64,
    /// Faces whose distance is within this of the nearest are compared by orientation.
    /// Default 0.02 m.
    pub face_tolerance: f64,
    /// A contact whose patch centre (forward kinematics) is farther than this from its target is
    /// dropped (inactive, with a note). Default 0.15 m.
    pub max_contact_move: f64,
    /// A contact point farther than this from its target after the IK is a warning. Default 1 mm.
    pub contact_tolerance: f64,
    /// Push non-contact capsules out of the scene. Default true.
    pub push_out: bool,
    /// Clearance the push-out aims for (m, >= 0). Default 2 mm.
    pub penetration_margin: f64,
    /// Where a contact patch of three or more points (a palm) holds the end of its limb's parent
    /// body inside the scene (the forearm at the wrist: the patch fixes the hand's whole pose and
    /// that end with it, so that push-out cannot move it), the patch slides along its surface
    /// until that end is this far out (at most `MAX_CLEARANCE_SHIFT`, the patch centre staying on
    /// the surface; stage 3 of the IK). Default 5 mm, phase 3's collision margin: climb's RB-PRM
    /// poses 9 and 10 put the right palm on a hold's front face 7 mm from its side edge with the
    /// arm reaching round that side, the wrist 2–4 mm inside the side face, and phase 3 could only
    /// trade that penetration for slip (3.0 mm and 2.9 mm at frames 219–237; now 0 and 1.1 mm).
    pub contact_clearance: f64,
    /// IK weight of the contact-point rows (per m). Default 100.
    pub contact_weight: f64,
    /// IK weight of the penetration rows (per m). Default 1.
    pub penetration_weight: f64,
    /// IK weight of the `q − q_input` rows (per rad or m). Default 1e-3.
    pub regularization: f64,
    /// Solver settings (its `point_tolerance` is capped at a tenth of `contact_tolerance`).
    pub ik: IkSettings,
}

impl Default for RepairSettings {
    fn default() -> Self {
        RepairSettings {
            unwrap: true,
            detect_distance: 0.06,
            detect_min_cos: 0.5,
            search_radius: 0.5,
            face_tolerance: 0.02,
            max_contact_move: 0.15,
            contact_tolerance: 1e-3,
            push_out: true,
            penetration_margin: 2e-3,
            contact_clearance: 5e-3,
            contact_weight: 100.0,
            penetration_weight: 1.0,
            regularization: 1e-3,
            ik: IkSettings {
                max_iterations: 300,
                ..IkSettings::default()
            },
        }
    }
}

impl RepairSettings {
    fn check(&self) -> Result<()> {
        let pos = |v: f64| v.is_finite() && v >= 0.0;
        let ok = pos(self.detect_distance)
            && self.detect_min_cos.is_finite()
            && pos(self.search_radius)
            && pos(self.face_tolerance)
            && pos(self.max_contact_move)
            && pos(self.contact_tolerance)
            && pos(self.penetration_margin)
            && pos(self.contact_clearance)
            && pos(self.contact_weight)
            && pos(self.penetration_weight)
            && pos(self.regularization);
        if ok {
            Ok(())
        } else {
            Err(Error::new(
                "repair settings",
                "",
                "distances and weights must be finite and >= 0",
            ))
        }
    }
}

/// Human-readable limb name for notes ("LF", "RF", "LH", "RH").
pub fn limb_tag(limb: Limb) -> &'static str {
    match limb {
        Limb::LeftFoot => "LF",
        Limb::RightFoot => "RF",
        Limb::LeftHand => "LH",
        Limb::RightHand => "RH",
    }
}

/// Shifts every revolute joint of `q` (nv) by a multiple of 2π: towards `prev` when given,
/// otherwise into (or nearest) the joint's range when that lowers the violation. Returns the
/// shifts made as (joint index, shift in rad).
pub fn unwrap_angles(model: &Model, q: &mut [f64], prev: Option<&[f64]>) -> Vec<(usize, f64)> {
    let tau = std::f64::consts::TAU;
    let mut out = Vec::new();
    for (k, j) in model.joints.iter().enumerate().take(q.len()) {
        if j.kind != JointKind::Revolute || !q[k].is_finite() {
            continue;
        }
        let shift = match prev.and_then(|p| p.get(k)).filter(|v| v.is_finite()) {
            Some(&p) => -((q[k] - p) / tau).round() * tau,
            None => {
                let (lo, hi) = (j.limits.lower, j.limits.upper);
                if !(lo.is_finite() && hi.is_finite()) {
                    continue;
                }
                let viol = |v: f64| (lo - v).max(v - hi).max(0.0);
                let mid = 0.5 * (lo + hi);
                let s = -((q[k] - mid) / tau).round() * tau;
                if viol(q[k] + s) < viol(q[k]) {
                    s
                } else {
                    0.0
                }
            }
        };
        if shift != 0.0 {
            q[k] += shift;
            out.push((k, shift));
        }
    }
    out
}

/// Where an effector's patch is by forward kinematics (world, m).
#[derive(Clone, Debug)]
pub(crate) struct PatchFk {
    /// The contact points (world, m).
    pub points: Vec<DVec3>,
    /// Their mean (world, m).
    pub centre: DVec3,
    /// The patch's outward normal (towards the surface it touches; unit, world).
    pub normal: DVec3,
    /// For a foot, its hip: the origin of the first joint of the leg's chain (world, m). A
    /// sole pushes on a face from the face's outside, so a face the hip is behind is one the
    /// foot cannot stand on. None for a hand, which may hang over a hold's edge.
    pub hip: Option<DVec3>,
}

pub(crate) fn patch_fk(model: &Model, data: &Data, effector: usize) -> PatchFk {
    let e = &model.end_effectors[effector];
    let t = frame_placement(model, data, e.frame);
    let points: Vec<DVec3> = e
        .contact_points
        .iter()
        .map(|p| t.transform_point3(*p))
        .collect();
    let centre = points.iter().sum::<DVec3>() / points.len().max(1) as f64;
    let normal = (t.matrix3 * e.normal)
        .try_normalize()
        .unwrap_or(DVec3::NEG_Z);
    let hip = matches!(e.limb, Limb::LeftFoot | Limb::RightFoot)
        .then(|| e.chain.first())
        .flatten()
        .map(|&j| data.omi[j].translation);
    PatchFk {
        points,
        centre,
        normal,
        hip,
    }
}

/// The surface point to put the patch `fk` on, near `p`: nearest face, preferring (within
/// `face_tolerance`) the face whose normal best opposes the patch normal. Buried faces are
/// skipped, and for a foot so are the faces of solids whose plane its hip is behind (the back of
/// a climbing hold, against the wall the scene leaves out), unless that leaves no face within
/// `max_contact_move` of `p`.
pub(crate) fn choose_surface(
    scene: &Scene,
    p: DVec3,
    fk: &PatchFk,
    s: &RepairSettings,
    buf: &mut Vec<SurfacePoint>,
) -> Option<SurfacePoint> {
    let hint = -fk.normal;
    surface_candidates(scene, p, s.search_radius, Some(hint), buf);
    buf.retain(|c| {
        // A face whose outside is inside another solid is not a surface.
        nearest_surface_point(scene, c.point + c.normal * 1e-4, 1e-3, Some(c.normal))
            .is_none_or(|o| o.signed_distance > -5e-5)
    });
    if let Some(hip) = fk.hip {
        // Only a solid's face has an outside; an open surface's side is the hint's choice.
        let in_front = |c: &SurfacePoint| {
            matches!(scene.pieces()[c.piece].shape, PieceShape::Mesh(_))
                || (hip - c.point).dot(c.normal) > 0.0
        };
        if buf
            .iter()
            .any(|c| in_front(c) && (p - c.point).length() <= s.max_contact_move)
        {
            buf.retain(in_front);
        }
    }
    let dist = |c: &SurfacePoint| (p - c.point).length();
    let d0 = buf.iter().map(dist).fold(f64::INFINITY, f64::min);
    buf.iter()
        .filter(|c| dist(c) <= d0 + s.face_tolerance)
        .max_by(|a, b| a.normal.dot(hint).total_cmp(&b.normal.dot(hint)))
        .copied()
}

/// Point goals putting the patch points of `effector` on `targets` (world, m; one per contact
/// point, in order).
pub(crate) fn patch_goals<'a>(
    model: &'a Model,
    effector: usize,
    targets: &'a [DVec3],
    weight: f64,
) -> impl Iterator<Item = PointGoal> + 'a {
    let e = &model.end_effectors[effector];
    let frame = &model.frames[e.frame];
    e.contact_points
        .iter()
        .zip(targets)
        .map(move |(cp, target)| PointGoal {
            joint: frame.joint,
            local: frame.placement.transform_point3(*cp),
            target: *target,
            weight,
        })
}

/// Marks in `skip` (one per capsule) the capsules left out of push-out while `effector` is in
/// contact: its end body, and the body carrying its far end (forearm at the wrist, shank at the
/// ankle), which touch the surface by design when the patch lies flat.
pub(crate) fn skip_contact_capsules(model: &Model, effector: usize, skip: &mut [bool]) {
    let joint = model.frames[model.end_effectors[effector].frame].joint;
    let parent_body = model.joints[joint].parent.map(|p| body_of(model, p));
    for (i, c) in model.capsules.iter().enumerate() {
        if c.joint == joint || Some(c.joint) == parent_body {
            skip[i] = true;
        }
    }
}

/// The farthest a patch slides along its surface to clear its limb's parent body (m).
pub const MAX_CLEARANCE_SHIFT: f64 = 0.03;

/// The shift along its surface (world, m) of the contact `target`, met by the configuration
/// whose forward kinematics is in `data`, that brings the end of the limb's parent body at the
/// limb's joint (the wrist end of the forearm: a sphere of the capsule's radius) `clearance` out
/// of the scene. A patch of three or more points fixes its body's whole pose, that end with it,
/// so that no push-out can move it. Zero for a patch of fewer points (a sole may still roll
/// about its line), when that end is clear, when its way out is not along the surface (a wrist
/// deep behind the face the palm lies on), when the shift exceeds `MAX_CLEARANCE_SHIFT` or would
/// take the patch centre off its surface.
fn clearance_shift(
    model: &Model,
    data: &Data,
    scene: &Scene,
    target: &ContactTarget,
    clearance: f64,
    query: &mut CapsuleSceneQuery,
) -> DVec3 {
    if target.points.len() < 3 {
        return DVec3::ZERO;
    }
    let normal = target.normal;
    let mut shift = DVec3::ZERO;
    for (end, radius) in parent_ends(model, data, target.effector) {
        // A few steps: the shifted sphere may meet another face.
        for _ in 0..4 {
            let sphere = WorldCapsule::new(end + shift, end + shift, radius);
            let Some(hit) = query.deepest(scene, &sphere, clearance) else {
                break;
            };
            let need = clearance - hit.signed_distance;
            let along = hit.normal - normal * hit.normal.dot(normal);
            if need <= 1e-4 || along.length() < 0.5 {
                break;
            }
            shift += along.normalize() * (need / along.length());
        }
    }
    let centre = target.points.iter().sum::<DVec3>() / target.points.len() as f64 + shift;
    let on_surface = nearest_surface_point(scene, centre, 0.01, Some(normal))
        .is_some_and(|s| s.signed_distance.abs() < 1e-4 && s.normal.dot(normal) > 0.99);
    if shift.length() > MAX_CLEARANCE_SHIFT || !on_surface {
        return DVec3::ZERO;
    }
    shift
}

/// The ends at the joint of `effector` of its parent body's capsules (where the forward
/// kinematics in `data` puts them): the wrist end of a forearm, with the capsule's radius (m).
fn parent_ends<'a>(
    model: &'a Model,
    data: &'a Data,
    effector: usize,
) -> impl Iterator<Item = (DVec3, f64)> + 'a {
    let joint = model.frames[model.end_effectors[effector].frame].joint;
    let parent = model.joints[joint].parent.map(|p| body_of(model, p));
    let at = data.omi[joint].translation;
    model
        .capsules
        .iter()
        .filter(move |c| Some(c.joint) == parent)
        .map(move |c| {
            let w = WorldCapsule::of_body(c, data);
            let end = if w.a.distance(at) < w.b.distance(at) {
                w.a
            } else {
                w.b
            };
            (end, w.radius)
        })
}

/// The nearest joint at or above `joint` that carries a capsule or mass (intermediate Euler-chain
/// joints are massless and carry none): the "body" of a joint chain link.
fn body_of(model: &Model, joint: usize) -> usize {
    let mut j = joint;
    loop {
        if model.joints[j].body.mass > 0.0 || model.capsules.iter().any(|c| c.joint == j) {
            return j;
        }
        match model.joints[j].parent {
            Some(p) => j = p,
            None => return joint,
        }
    }
}

/// One limb's decision before the IK.
struct Decision {
    limb: Limb,
    effector: usize,
    detected: bool,
    active: bool,
    stated_to_surface: Option<f64>,
    before: f64,
    target: Option<SurfacePoint>,
    note: Option<String>,
    /// Patch centre to target (for the "no contact left" rule).
    move_needed: f64,
    dropped_for_distance: bool,
}

fn validate(model: &Model, poses: &[KeyPose]) -> Result<()> {
    if poses.is_empty() {
        return Err(Error::new("repair", "", "no key poses"));
    }
    let nv = model.nv();
    for (i, p) in poses.iter().enumerate() {
        let loc = format!("pose {i}");
        if p.q.len() != nv {
            return Err(Error::new(
                "repair",
                loc,
                format!("q has {} entries, the model has {nv} joints", p.q.len()),
            ));
        }
        if let Some(k) = p.q.iter().position(|v| !v.is_finite()) {
            return Err(Error::new(
                "repair",
                loc,
                format!("q[{k}] ({}) is not finite", model.joints[k].name),
            ));
        }
        for (c_i, c) in p.contacts.iter().enumerate() {
            if c.stated.is_some_and(|s| !s.is_finite()) {
                return Err(Error::new(
                    "repair",
                    loc,
                    format!("stated position of {} is not finite", limb_tag(c.limb)),
                ));
            }
            if p.contacts[..c_i].iter().any(|o| o.limb == c.limb) {
                return Err(Error::new(
                    "repair",
                    loc,
                    format!("{} is listed twice", limb_tag(c.limb)),
                ));
            }
        }
    }
    Ok(())
}

/// Deepest penetration (m, >= 0) of the capsules not skipped.
fn penetration(
    model: &Model,
    data: &Data,
    scene: &Scene,
    skip: &[bool],
    query: &mut CapsuleSceneQuery,
) -> f64 {
    model
        .capsules
        .iter()
        .enumerate()
        .filter(|(i, _)| !skip[*i])
        .map(|(_, c)| query.depth(scene, &WorldCapsule::of_body(c, data)))
        .fold(0.0, f64::max)
}

/// Stage 2 of the IK: when `settings.push_out` is on and a capsule not marked in `skip` is
/// deeper in the scene than `penetration_margin` at `q`, solves `problem` again from `q` with
/// the push-out goal added (weight `penetration_weight`). `None` when nothing needs pushing;
/// otherwise the solution, which the caller keeps only if it still meets the contacts.
pub(crate) fn push_out<'a>(
    problem: &mut IkProblem<'a>,
    scene: &'a Scene,
    q: &[f64],
    skip: &[bool],
    settings: &RepairSettings,
    ik: &IkSettings,
) -> Result<Option<IkResult>> {
    if !settings.push_out {
        return Ok(None);
    }
    let model = problem.model;
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, q);
    let mut query = CapsuleSceneQuery::new();
    if penetration(model, &data, scene, skip, &mut query) <= settings.penetration_margin {
        return Ok(None);
    }
    problem.penetration = Some(PenetrationGoal {
        scene,
        skip: skip.to_vec(),
        margin: settings.penetration_margin,
        weight: settings.penetration_weight,
    });
    solve_ik(problem, q, ik).map(Some)
}

/// Stages 1 and 2 of a pose's IK from `from`: the contacts of `problem`, then the push-out,
/// kept only when it does not break a contact that stage 1 met (contacts come first; a warning
/// in `warnings` otherwise). Returns the configuration, the IK iterations and its largest
/// contact-point error (m).
#[allow(clippy::too_many_arguments)]
fn contact_stages<'a>(
    pose: usize,
    problem: &mut IkProblem<'a>,
    scene: &'a Scene,
    from: &[f64],
    skip: &[bool],
    settings: &RepairSettings,
    ik: &IkSettings,
    warnings: &mut Vec<String>,
) -> Result<(Vec<f64>, usize, f64)> {
    let (mut q, mut iterations, mut contact_err) = (from.to_vec(), 0, 0.0);
    problem.penetration = None;
    if !problem.points.is_empty() {
        let res = solve_ik(problem, from, ik)?;
        iterations += res.iterations;
        contact_err = res.max_point_error;
        q = res.q;
    }
    if let Some(res) = push_out(problem, scene, &q, skip, settings, ik)? {
        iterations += res.iterations;
        if res.max_point_error <= settings.contact_tolerance.max(contact_err) {
            q = res.q;
            contact_err = res.max_point_error;
        } else {
            warnings.push(format!(
                "pose {pose}: pushing the body out of the scene would move a contact {:.1} mm off; kept the contacts",
                res.max_point_error * 1e3
            ));
        }
    }
    Ok((q, iterations, contact_err))
}

/// A configuration stage 4 of a pose's IK found (`deeper_than_given`): its deepest
/// non-contact penetration (m), its largest contact-point error (m) and the warnings of the
/// stages that made it.
struct Candidate {
    q: Vec<f64>,
    penetration: f64,
    contact_error: f64,
    warnings: Vec<String>,
}

/// The least penetrating of `candidates` whose contact points are within `contact_error` (m) of
/// their targets, if it takes at least half of the depth `depth` has beyond `base` (the
/// input's, or the push-out's margin) away: a joint change is not worth a few millimetres.
fn shallowest(
    candidates: Vec<Candidate>,
    base: f64,
    depth: f64,
    contact_error: f64,
) -> Option<Candidate> {
    candidates
        .into_iter()
        .filter(|c| c.contact_error <= contact_error)
        .min_by(|a, b| a.penetration.total_cmp(&b.penetration))
        .filter(|c| c.penetration - base <= 0.5 * (depth - base))
}

/// Stage 4 of a pose's IK (see `repair_with`), from the unwrapped input `from`: (a) stages 1 and
/// 2 with only the own chains of the limbs in `targets` free, the rest of the body where it was
/// given; (b) the whole body, contacts and push-out in one solve, from `from` and from (a)'s
/// solution (out of the scene, its contacts perhaps short). Returns the candidates and the IK
/// iterations they took.
#[allow(clippy::too_many_arguments)]
fn deeper_than_given<'a>(
    pose: usize,
    problem: &mut IkProblem<'a>,
    scene: &'a Scene,
    from: &[f64],
    targets: &[ContactTarget],
    skip: &[bool],
    settings: &RepairSettings,
    ik: &IkSettings,
) -> Result<(Vec<Candidate>, usize)> {
    let model = problem.model;
    let mut data = Data::new(model);
    let mut query = CapsuleSceneQuery::new();
    let mut depth = |q: &[f64]| {
        forward_kinematics(model, &mut data, q);
        penetration(model, &data, scene, skip, &mut query)
    };
    problem.points = targets
        .iter()
        .flat_map(|t| patch_goals(model, t.effector, &t.points, settings.contact_weight))
        .collect();
    let all_free = std::mem::replace(&mut problem.free, vec![false; model.nv()]);
    for t in targets {
        for k in model.own_chain(t.effector) {
            problem.free[k] = true;
        }
    }
    let mut warnings = vec![];
    let limbs = contact_stages(
        pose,
        problem,
        scene,
        from,
        skip,
        settings,
        ik,
        &mut warnings,
    );
    problem.free = all_free;
    let (q, mut iterations, contact_error) = limbs?;
    let mut candidates = vec![Candidate {
        penetration: depth(&q),
        q,
        contact_error,
        warnings,
    }];
    problem.penetration = Some(PenetrationGoal {
        scene,
        skip: skip.to_vec(),
        margin: settings.penetration_margin,
        weight: settings.penetration_weight,
    });
    let starts = [from.to_vec(), candidates[0].q.clone()];
    for start in &starts {
        let res = solve_ik(problem, start, ik)?;
        iterations += res.iterations;
        candidates.push(Candidate {
            penetration: depth(&res.q),
            q: res.q,
            contact_error: res.max_point_error,
            warnings: vec![],
        });
    }
    problem.penetration = None;
    Ok((candidates, iterations))
}

/// Repairs the key poses (see the module documentation). Returns one `RepairedPose` and one
/// `PoseRepair` per input pose, in order.
pub fn repair(
    model: &Model,
    scene: &Scene,
    poses: &[KeyPose],
    settings: &RepairSettings,
) -> Result<(Vec<RepairedPose>, Vec<PoseRepair>)> {
    repair_with(model, scene, poses, settings, None).map(|r| (r.poses, r.reports))
}

/// A repair's poses and reports, with what a later repair of edited poses reuses: the poses it
/// was given and each one's configuration after unwrapping (pose i is repaired from pose i as
/// given and pose i − 1 unwrapped, nothing else).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RepairMemo {
    pub inputs: Vec<KeyPose>,
    pub unwrapped: Vec<Vec<f64>>,
    pub poses: Vec<RepairedPose>,
    pub reports: Vec<PoseRepair>,
}

/// `repair`, taking from `memo` (a repair of the same model, scene and settings) every pose
/// given as it was there after a pose unwrapped as it was there.
pub fn repair_with(
    model: &Model,
    scene: &Scene,
    poses: &[KeyPose],
    settings: &RepairSettings,
    memo: Option<&RepairMemo>,
) -> Result<RepairMemo> {
    settings.check()?;
    validate(model, poses)?;
    let mut unwrapped_all = Vec::with_capacity(poses.len());
    let mut data = Data::new(model);
    let mut query = CapsuleSceneQuery::new();
    let mut buf = Vec::new();
    let mut out_poses = Vec::with_capacity(poses.len());
    let mut reports = Vec::with_capacity(poses.len());
    let memo = memo.filter(|m| m.inputs.len() == poses.len());
    for (pi, pose) in poses.iter().enumerate() {
        // Pose pi comes from pose pi as given and pose pi − 1 unwrapped (the last one pushed).
        if let Some(m) = memo.filter(|m| {
            m.inputs[pi] == *pose && (pi == 0 || unwrapped_all.last() == Some(&m.unwrapped[pi - 1]))
        }) {
            unwrapped_all.push(m.unwrapped[pi].clone());
            out_poses.push(m.poses[pi].clone());
            reports.push(m.reports[pi].clone());
            continue;
        }
        // 1. Unwrap.
        let mut q = pose.q.clone();
        let shifts = if settings.unwrap {
            unwrap_angles(model, &mut q, unwrapped_all.last().map(Vec::as_slice))
        } else {
            Vec::new()
        };
        unwrapped_all.push(q.clone());
        forward_kinematics(model, &mut data, &q);

        // 2. Contacts.
        let mut decisions: Vec<Decision> = Vec::new();
        for limb in Limb::ALL {
            let Some(effector) = model.end_effectors.iter().position(|e| e.limb == limb) else {
                continue;
            };
            if model.end_effectors[effector].contact_points.is_empty() {
                continue;
            }
            let fk = patch_fk(model, &data, effector);
            let stated = pose.contacts.iter().find(|c| c.limb == limb);
            let active_in = stated.and_then(|c| c.active);
            let position = stated.and_then(|c| c.stated);
            let mut d = Decision {
                limb,
                effector,
                detected: false,
                active: false,
                stated_to_surface: None,
                before: 0.0,
                target: None,
                note: None,
                move_needed: 0.0,
                dropped_for_distance: false,
            };
            let tag = format!("pose {pi} {}", limb_tag(limb));
            match active_in {
                Some(false) => {
                    // Stated free: report the patch's distance to the nearest surface.
                    let near = nearest_surface_point(
                        scene,
                        fk.centre,
                        settings.search_radius,
                        Some(-fk.normal),
                    );
                    d.before = near.map_or(settings.search_radius, |n| n.signed_distance.max(0.0));
                    decisions.push(d);
                    continue;
                }
                Some(true) => d.active = true,
                None => {
                    let near = fk
                        .points
                        .iter()
                        .chain(std::iter::once(&fk.centre))
                        .filter_map(|p| {
                            nearest_surface_point(
                                scene,
                                *p,
                                settings.detect_distance,
                                Some(-fk.normal),
                            )
                        })
                        .min_by(|a, b| a.signed_distance.total_cmp(&b.signed_distance));
                    if let Some(n) = near {
                        if n.normal.dot(-fk.normal) >= settings.detect_min_cos {
                            d.active = true;
                            d.detected = true;
                        }
                    }
                }
            }
            if !d.active {
                let near = nearest_surface_point(
                    scene,
                    fk.centre,
                    settings.search_radius,
                    Some(-fk.normal),
                );
                d.before = near.map_or(settings.search_radius, |n| n.signed_distance.max(0.0));
                decisions.push(d);
                continue;
            }
            // Target surface point.
            let from = position.unwrap_or(fk.centre);
            let mut target = choose_surface(scene, from, &fk, settings, &mut buf);
            if let (Some(pos), Some(t)) = (position, target.as_ref()) {
                d.stated_to_surface = Some((pos - t.point).length());
            }
            if target.is_none() && position.is_some() {
                target = choose_surface(scene, fk.centre, &fk, settings, &mut buf);
                if target.is_some() {
                    d.note = Some(format!(
                        "{tag}: no surface within {} m of the stated position; using the surface nearest the limb",
                        settings.search_radius
                    ));
                }
            }
            d.before = (fk.centre - position.unwrap_or(fk.centre)).length();
            match target {
                None => {
                    d.active = false;
                    d.note = Some(format!(
                        "{tag}: dropped, no surface within {} m",
                        settings.search_radius
                    ));
                }
                Some(t) => {
                    if position.is_none() {
                        d.before = (fk.centre - t.point).length();
                    }
                    d.move_needed = (fk.centre - t.point).length();
                    d.target = Some(t);
                    if d.move_needed > settings.max_contact_move {
                        d.active = false;
                        d.dropped_for_distance = true;
                        d.note = Some(format!(
                            "{tag}: dropped, the limb (forward kinematics) is {:.3} m from its target, more than {} m",
                            d.move_needed, settings.max_contact_move
                        ));
                    }
                }
            }
            decisions.push(d);
        }
        if !decisions.iter().any(|d| d.active) {
            if let Some(d) = decisions
                .iter_mut()
                .filter(|d| d.dropped_for_distance)
                .min_by(|a, b| a.move_needed.total_cmp(&b.move_needed))
            {
                d.active = true;
                d.note = Some(format!(
                    "pose {pi} {}: kept although {:.3} m from its target: dropping it would leave no contact",
                    limb_tag(d.limb),
                    d.move_needed
                ));
            }
        }

        // 3. Patch targets.
        let mut targets = Vec::new();
        let mut goals = Vec::new();
        let mut skip = vec![false; model.capsules.len()];
        for d in decisions.iter().filter(|d| d.active) {
            let Some(t) = d.target else { continue };
            let fk = patch_fk(model, &data, d.effector);
            let rot = DQuat::from_rotation_arc(fk.normal, -t.normal);
            let points: Vec<DVec3> = fk
                .points
                .iter()
                .map(|p| t.point + rot * (*p - fk.centre))
                .collect();
            goals.extend(patch_goals(
                model,
                d.effector,
                &points,
                settings.contact_weight,
            ));
            skip_contact_capsules(model, d.effector, &mut skip);
            targets.push(ContactTarget {
                limb: d.limb,
                effector: d.effector,
                points,
                normal: t.normal,
            });
        }

        // 4. IK.
        let mut warnings = Vec::new();
        let pen_before = penetration(model, &data, scene, &skip, &mut query);
        let mut problem = IkProblem::new(model, &q);
        problem.regularization = settings.regularization;
        problem.points = goals;
        let ik_settings = IkSettings {
            point_tolerance: settings
                .ik
                .point_tolerance
                .min(0.1 * settings.contact_tolerance),
            ..settings.ik
        };
        // Stages 1 and 2: contacts, then push-out (`contact_stages`).
        let ik_err = |e: Error| Error::new("repair", format!("pose {pi}"), e.to_string());
        let (mut q_rep, mut iterations, contact_err) = contact_stages(
            pi,
            &mut problem,
            scene,
            &q,
            &skip,
            settings,
            &ik_settings,
            &mut warnings,
        )
        .map_err(ik_err)?;
        // Stage 3: a patch that holds the end of its parent body inside the scene slides along
        // its surface (`contact_clearance`), and stages 1 and 2 run again from there; kept when
        // the contacts are met as well as before.
        forward_kinematics(model, &mut data, &q_rep);
        let slides: Vec<DVec3> = targets
            .iter()
            .map(|t| {
                clearance_shift(
                    model,
                    &data,
                    scene,
                    t,
                    settings.contact_clearance,
                    &mut query,
                )
            })
            .collect();
        let mut cleared: Vec<(Limb, f64)> = targets
            .iter()
            .zip(&slides)
            .filter(|(_, s)| **s != DVec3::ZERO)
            .map(|(t, s)| (t.limb, s.length()))
            .collect();
        if !cleared.is_empty() {
            let mut slid = targets.clone();
            for (t, s) in slid.iter_mut().zip(&slides) {
                t.points.iter_mut().for_each(|p| *p += *s);
            }
            problem.points = slid
                .iter()
                .flat_map(|t| patch_goals(model, t.effector, &t.points, settings.contact_weight))
                .collect();
            let mut more = Vec::new();
            let (q_slid, n, err) = contact_stages(
                pi,
                &mut problem,
                scene,
                &q_rep,
                &skip,
                settings,
                &ik_settings,
                &mut more,
            )
            .map_err(ik_err)?;
            iterations += n;
            if err <= settings.contact_tolerance.max(contact_err) {
                q_rep = q_slid;
                targets = slid;
                warnings = more;
            } else {
                cleared.clear();
            }
        }
        forward_kinematics(model, &mut data, &q_rep);
        let mut pen_after = penetration(model, &data, scene, &skip, &mut query);
        // Stage 4 (with push-out on): a repair that left the pose deeper in the scene than it
        // came (a whole-body move onto the contacts that swung another part into the scene,
        // where push-out found no way back: the climb scenario's pose 11, free of the scene as
        // given, ended with a body part 94.5 mm inside it; truck's pose 4 75.8 mm, 70.5 as
        // given) solves again (`deeper_than_given`); the least penetrating solution that meets
        // the contacts as well as before is kept if it takes at least half of the excess depth
        // away (both of those: 0 mm).
        let base = pen_before.max(settings.penetration_margin);
        if settings.push_out && pen_after > base {
            let (candidates, n) = deeper_than_given(
                pi,
                &mut problem,
                scene,
                &q,
                &targets,
                &skip,
                settings,
                &ik_settings,
            )
            .map_err(ik_err)?;
            iterations += n;
            let met = settings.contact_tolerance.max(contact_err);
            if let Some(c) = shallowest(candidates, base, pen_after, met) {
                q_rep = c.q;
                pen_after = c.penetration;
                warnings = c.warnings;
                forward_kinematics(model, &mut data, &q_rep);
            }
        }

        // 5. Report.
        let mut contacts = Vec::new();
        for d in &decisions {
            let fk = patch_fk(model, &data, d.effector);
            let after = match targets.iter().find(|t| t.limb == d.limb) {
                Some(t) => fk
                    .points
                    .iter()
                    .zip(&t.points)
                    .map(|(a, b)| (*a - *b).length())
                    .fold(0.0, f64::max),
                None => nearest_surface_point(
                    scene,
                    fk.centre,
                    settings.search_radius,
                    Some(-fk.normal),
                )
                .map_or(settings.search_radius, |n| n.signed_distance.max(0.0)),
            };
            let active = targets.iter().any(|t| t.limb == d.limb);
            if active && after > settings.contact_tolerance {
                warnings.push(format!(
                    "pose {pi} {}: the IK left a contact point {:.1} mm from its target",
                    limb_tag(d.limb),
                    after * 1e3
                ));
            }
            contacts.push(ContactRepair {
                limb: d.limb,
                detected: d.detected,
                active,
                stated_to_surface_m: d.stated_to_surface,
                patch_to_target_before_m: d.before,
                patch_to_target_after_m: after,
                slid_for_clearance_m: cleared
                    .iter()
                    .find(|(limb, _)| *limb == d.limb)
                    .map_or(0.0, |(_, s)| *s),
                note: d.note.clone(),
            });
        }
        if pen_after > settings.penetration_margin.max(0.01) {
            warnings.push(format!(
                "pose {pi}: a non-contact body part stays {:.1} cm inside the scene",
                pen_after * 100.0
            ));
        }
        let max_joint_change = q_rep
            .iter()
            .zip(&q)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        reports.push(PoseRepair {
            pose: pi,
            unwrapped: shifts
                .iter()
                .map(|(k, s)| (model.joints[*k].name.clone(), *s))
                .collect(),
            contacts,
            penetration_before_m: pen_before,
            penetration_after_m: pen_after,
            max_joint_change,
            ik_iterations: iterations,
            warnings,
        });
        out_poses.push(RepairedPose {
            q: q_rep,
            contacts: targets,
        });
    }
    Ok(RepairMemo {
        inputs: poses.to_vec(),
        unwrapped: unwrapped_all,
        poses: out_poses,
        reports,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::problem::LimbContact;
    use crate::scene::SceneBuilder;
    use crate::test_models::{random_humanoid, with_body_capsules};
    use glam::DAffine3;

    /// A 1 m box whose top face is z = `top` and whose side face x = `side` faces −x, centred
    /// on `y`.
    fn box_beside(side: f64, top: f64, y: f64) -> Scene {
        let mut b = SceneBuilder::new();
        let half = DVec3::new(0.5, 0.5, 0.5);
        let centre = DVec3::new(side + 0.5, y, top - 0.5);
        b.add_box("block", DAffine3::from_translation(centre), half)
            .unwrap();
        b.build().unwrap()
    }

    #[test]
    fn a_patch_slides_along_its_face_until_the_end_of_its_parent_body_clears_the_scene() {
        let model = with_body_capsules(random_humanoid(1));
        let mut data = Data::new(&model);
        forward_kinematics(&model, &mut data, &vec![0.0; model.nv()]);
        let effector = model
            .end_effectors
            .iter()
            .position(|e| e.limb == Limb::LeftFoot)
            .unwrap();
        let mut ends = parent_ends(&model, &data, effector);
        let (c, r) = ends.next().unwrap();
        assert!(ends.next().is_none(), "one shank capsule");
        let clearance = 0.005;
        // A foot of four points flat on the top face, 5 cm in from the side face, which the end
        // of its shank's capsule (a sphere at `c`) enters by 3 mm.
        let (side, top) = (c.x + r - 0.003, c.z + 0.05);
        let target = |offset: f64, n: usize| ContactTarget {
            limb: Limb::LeftFoot,
            effector,
            points: (0..n)
                .map(|i| DVec3::new(side + offset, c.y + 0.02 * i as f64 - 0.03, top))
                .collect(),
            normal: DVec3::Z,
        };
        let mut query = CapsuleSceneQuery::new();
        let scene = box_beside(side, top, c.y);
        let shift = clearance_shift(
            &model,
            &data,
            &scene,
            &target(0.05, 4),
            clearance,
            &mut query,
        );
        assert!(
            (shift - DVec3::new(-(0.003 + clearance), 0.0, 0.0)).length() < 1e-6,
            "{shift}"
        );
        let moved = WorldCapsule::new(c + shift, c + shift, r);
        let gap = query.deepest(&scene, &moved, 0.1).unwrap().signed_distance;
        assert!((gap - clearance).abs() < 1e-6, "{gap}");
        // Not when the patch centre would leave the face (4 mm from its edge), nor for a patch
        // of two points (its body may still roll about their line), nor when the end is clear.
        let near_edge = target(0.004, 4);
        assert_eq!(
            clearance_shift(&model, &data, &scene, &near_edge, clearance, &mut query),
            DVec3::ZERO
        );
        assert_eq!(
            clearance_shift(
                &model,
                &data,
                &scene,
                &target(0.05, 2),
                clearance,
                &mut query
            ),
            DVec3::ZERO
        );
        let clear = box_beside(side + 0.01, top, c.y);
        assert_eq!(
            clearance_shift(
                &model,
                &data,
                &clear,
                &target(0.06, 4),
                clearance,
                &mut query
            ),
            DVec3::ZERO
        );
    }

    #[test]
    fn unwrap_shifts_towards_the_previous_pose_and_into_range() {
        let model = random_humanoid(1);
        let nv = model.nv();
        let tau = std::f64::consts::TAU;
        let prev = vec![0.0; nv];
        let mut q = vec![0.0; nv];
        q[5] = tau - 0.1; // root yaw wrapped
        q[0] = 7.0; // prismatic: never shifted
        q[8] = -tau + 0.05;
        let s = unwrap_angles(&model, &mut q, Some(&prev));
        assert_eq!(s.len(), 2, "{s:?}");
        assert!((q[5] + 0.1).abs() < 1e-12 && (q[8] - 0.05).abs() < 1e-12);
        assert_eq!(q[0], 7.0);
        // First pose: into the range when that helps, root (unbounded) untouched.
        let j = (6..nv)
            .find(|&k| model.joints[k].limits.upper - model.joints[k].limits.lower < tau)
            .unwrap();
        let mid = 0.5 * (model.joints[j].limits.lower + model.joints[j].limits.upper);
        let mut q = vec![0.0; nv];
        q[j] = mid + tau;
        q[5] = 4.0;
        let s = unwrap_angles(&model, &mut q, None);
        assert_eq!(s, vec![(j, -tau)]);
        assert_eq!(q[5], 4.0);
        // The 2π-equivalent wrap of the dodge root (−3.07 → +3.05) becomes a small step.
        let mut a = vec![0.0; nv];
        a[5] = -3.07;
        let mut b = vec![0.0; nv];
        b[5] = 3.05;
        let s = unwrap_angles(&model, &mut b, Some(&a));
        assert_eq!(s.len(), 1);
        assert!((b[5] - (3.05 - tau)).abs() < 1e-12);
    }

    #[test]
    fn a_memo_gives_the_poses_given_as_before_after_a_pose_unwrapped_as_before() {
        // Three poses, the second's root yaw wrapped by 2π (unwrapped towards the first's).
        let model = random_humanoid(1);
        let scene = Scene::ground_plane(-5.0).unwrap();
        let settings = RepairSettings::default();
        let pose = |yaw: f64| KeyPose {
            q: (0..model.nv())
                .map(|k| if k == 5 { yaw } else { 0.0 })
                .collect(),
            contacts: vec![],
        };
        let tau = std::f64::consts::TAU;
        let poses = [pose(0.1), pose(0.2 + tau), pose(0.3)];
        let first = repair_with(&model, &scene, &poses, &settings, None).unwrap();
        assert!((first.unwrapped[1][5] - 0.2).abs() < 1e-12);
        // A doctored memo shows through where it applies: every pose, given the same poses.
        let mut doctored = first.clone();
        for r in &mut doctored.reports {
            r.max_joint_change = 42.0;
        }
        let again = repair_with(&model, &scene, &poses, &settings, Some(&doctored)).unwrap();
        assert!(again.reports.iter().all(|r| r.max_joint_change == 42.0));
        assert_eq!(again.poses, first.poses);
        // The last pose edited: the first two are the memo's, the last is repaired again.
        let mut edited = poses.clone();
        edited[2].q[7] = 0.05;
        let fresh = repair_with(&model, &scene, &edited, &settings, None).unwrap();
        let reused = repair_with(&model, &scene, &edited, &settings, Some(&doctored)).unwrap();
        assert_eq!(reused.poses, fresh.poses);
        let changes: Vec<f64> = reused.reports.iter().map(|r| r.max_joint_change).collect();
        assert_eq!(changes[..2], [42.0, 42.0]);
        assert_eq!(reused.reports[2], fresh.reports[2]);
        // The first pose edited: its unwrapped configuration differs, so the second pose (given
        // as before) is repaired again too.
        let mut edited = poses.clone();
        edited[0].q[5] = 0.15;
        let reused = repair_with(&model, &scene, &edited, &settings, Some(&doctored)).unwrap();
        let fresh = repair_with(&model, &scene, &edited, &settings, None).unwrap();
        assert_eq!(reused.reports[..2], fresh.reports[..2]);
        assert_eq!(reused.reports[2].max_joint_change, 42.0);
    }

    #[test]
    fn bad_input_is_an_error_naming_the_pose() {
        let model = random_humanoid(1);
        let scene = Scene::ground_plane(0.0).unwrap();
        let s = RepairSettings::default();
        assert!(repair(&model, &scene, &[], &s).is_err());
        let good = KeyPose {
            q: vec![0.0; model.nv()],
            contacts: vec![],
        };
        let short = KeyPose {
            q: vec![0.0; 3],
            contacts: vec![],
        };
        let e = repair(&model, &scene, &[good.clone(), short], &s).unwrap_err();
        assert_eq!(e.location, "pose 1");
        let mut nan = good.clone();
        nan.q[4] = f64::NAN;
        assert_eq!(
            repair(&model, &scene, &[nan], &s).unwrap_err().location,
            "pose 0"
        );
        let mut bad_pos = good.clone();
        bad_pos.contacts.push(LimbContact {
            limb: Limb::LeftFoot,
            active: Some(true),
            stated: Some(DVec3::new(f64::INFINITY, 0.0, 0.0)),
        });
        assert!(repair(&model, &scene, &[bad_pos], &s).is_err());
        let bad_settings = RepairSettings {
            detect_distance: f64::NAN,
            ..s
        };
        assert!(repair(&model, &scene, &[good], &bad_settings).is_err());
    }
}
