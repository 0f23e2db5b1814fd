//! Shared steps of the character builders: forward kinematics of a joint list, de Leva masses,
//! human limits, capsules, self-collision exclusions and end-effectors from anatomical landmarks.

use glam::{DAffine3, DMat3, DQuat, DVec3};

use super::anthropometry::{capsule_radius, segment_inertia, trunk_split, SegmentKind, Sex};
use super::humanoid::{Segment, Side};
use super::joint_limits::{
    classify_axis, effort_per_kg, position_limits, shoulder_bind_abduction, velocity_limit, Motion,
};
use crate::model::{
    Capsule, EndEffector, Frame, Inertia, Joint, JointKind, JointLimits, Limb, Model,
};

/// World poses of all joint frames at configuration `q` (length = number of joints; missing
/// entries are taken as 0). A joint's frame is `parent · placement · motion(q)`.
pub fn forward_kinematics(joints: &[Joint], q: &[f64]) -> Vec<DAffine3> {
    let mut out: Vec<DAffine3> = Vec::with_capacity(joints.len());
    for (i, j) in joints.iter().enumerate() {
        let qi = q.get(i).copied().unwrap_or(0.0);
        let motion = match j.kind {
            JointKind::Revolute => DAffine3::from_quat(DQuat::from_axis_angle(j.axis, qi)),
            JointKind::Prismatic => DAffine3::from_translation(j.axis * qi),
        };
        let parent = j
            .parent
            .and_then(|p| out.get(p).copied())
            .unwrap_or(DAffine3::IDENTITY);
        out.push(parent * j.placement * motion);
    }
    out
}

/// Anatomical landmarks of a character at q = 0 (world frame, z-up, metres). Index 0 = left,
/// 1 = right.
#[derive(Clone, Debug)]
pub struct Landmarks {
    pub hip: [DVec3; 2],
    pub knee: [DVec3; 2],
    pub ankle: [DVec3; 2],
    /// Back of the heel on the sole.
    pub heel: [DVec3; 2],
    /// Tip of the longest toe on the sole.
    pub toe_tip: [DVec3; 2],
    /// Shoulder, elbow, wrist and hand end (third metacarpale / fingertip side), when the rig
    /// has arms.
    pub arm: Option<[[DVec3; 4]; 2]>,
    /// Base of the neck (C7).
    pub cerv: DVec3,
    /// Top of the head.
    pub vertex: DVec3,
    /// Character right, forward and up (unit).
    pub right: DVec3,
    pub forward: DVec3,
    pub up: DVec3,
}

impl Landmarks {
    /// Mid point of the hip joint centres.
    pub fn midh(&self) -> DVec3 {
        (self.hip[0] + self.hip[1]) * 0.5
    }
    /// Standing height: vertex above the lower sole (m).
    pub fn stature(&self) -> f64 {
        let sole = self.heel[0].dot(self.up).min(self.heel[1].dot(self.up));
        self.vertex.dot(self.up) - sole
    }
    /// Character frame from the hip joints: right = left hip → right hip (horizontal), up = z.
    pub fn axes_from_hips(hip_left: DVec3, hip_right: DVec3) -> (DVec3, DVec3, DVec3) {
        let up = DVec3::Z;
        let mut right = hip_right - hip_left;
        right -= up * right.dot(up);
        let right = right.normalize_or(DVec3::X);
        (right, up.cross(right), up)
    }
    fn finite(&self) -> bool {
        let mut pts = vec![self.cerv, self.vertex];
        for s in 0..2 {
            pts.extend([
                self.hip[s],
                self.knee[s],
                self.ankle[s],
                self.heel[s],
                self.toe_tip[s],
            ]);
            if let Some(a) = &self.arm {
                pts.extend(a[s]);
            }
        }
        pts.iter().all(|p| p.is_finite())
    }
}

/// Options shared by the humanoid builders.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyOptions {
    /// Body mass (kg) distributed with de Leva's fractions; default 75.
    pub body_mass: f64,
    /// Which de Leva columns; default male.
    pub sex: Sex,
}

impl Default for BodyOptions {
    fn default() -> Self {
        BodyOptions {
            body_mass: 75.0,
            sex: Sex::Male,
        }
    }
}

/// The joint that carries `segment`'s body: the last joint labelled with it.
pub fn body_of(labels: &[Option<Segment>], segment: Segment) -> Option<usize> {
    labels.iter().rposition(|l| *l == Some(segment))
}

fn first_body(labels: &[Option<Segment>], prefs: &[Segment]) -> Option<usize> {
    prefs.iter().find_map(|s| body_of(labels, *s))
}

fn side_segments(side: usize) -> [Segment; 6] {
    if side == 0 {
        [
            Segment::LeftUpperArm,
            Segment::LeftForearm,
            Segment::LeftHand,
            Segment::LeftThigh,
            Segment::LeftShank,
            Segment::LeftFoot,
        ]
    } else {
        [
            Segment::RightUpperArm,
            Segment::RightForearm,
            Segment::RightHand,
            Segment::RightThigh,
            Segment::RightShank,
            Segment::RightFoot,
        ]
    }
}

/// One mass-and-capsule piece of the body.
struct Piece {
    kind: SegmentKind,
    /// Segment used for adjacency (trunk pieces: Pelvis, Spine, Chest).
    seg: Segment,
    joint: usize,
    origin: DVec3,
    other: DVec3,
    forward: DVec3,
    name: String,
}

fn pieces(labels: &[Option<Segment>], lm: &Landmarks, sex: Sex) -> Vec<Piece> {
    let mut v = Vec::new();
    let (xyph, omph) = trunk_split(lm.cerv, lm.midh(), sex);
    let pelvis = body_of(labels, Segment::Pelvis).unwrap_or(0);
    let spine = first_body(labels, &[Segment::Spine, Segment::Chest]).unwrap_or(pelvis);
    let chest = first_body(labels, &[Segment::Chest, Segment::Spine]).unwrap_or(pelvis);
    let head = first_body(labels, &[Segment::Head, Segment::Neck]).unwrap_or(chest);
    let f = lm.forward;
    v.push(Piece {
        kind: SegmentKind::HeadNeck,
        seg: Segment::Head,
        joint: head,
        origin: lm.vertex,
        other: lm.cerv,
        forward: f,
        name: "head".into(),
    });
    v.push(Piece {
        kind: SegmentKind::UpperTrunk,
        seg: Segment::Chest,
        joint: chest,
        origin: lm.cerv,
        other: xyph,
        forward: f,
        name: "upper_trunk".into(),
    });
    v.push(Piece {
        kind: SegmentKind::MiddleTrunk,
        seg: Segment::Spine,
        joint: spine,
        origin: xyph,
        other: omph,
        forward: f,
        name: "middle_trunk".into(),
    });
    v.push(Piece {
        kind: SegmentKind::LowerTrunk,
        seg: Segment::Pelvis,
        joint: pelvis,
        origin: omph,
        other: lm.midh(),
        forward: f,
        name: "lower_trunk".into(),
    });
    for s in 0..2 {
        let [ua, fa, ha, th, sh, ft] = side_segments(s);
        let chest_or = |segs: &[Segment]| first_body(labels, segs).unwrap_or(chest);
        let leg_pts = [
            (th, lm.hip[s], lm.knee[s]),
            (sh, lm.knee[s], lm.ankle[s]),
            (ft, lm.heel[s], lm.toe_tip[s]),
        ];
        for (seg, a, b) in leg_pts {
            let joint = first_body(labels, &[seg, Segment::Pelvis]).unwrap_or(pelvis);
            let fw = if seg == ft { lm.up } else { f };
            v.push(Piece {
                kind: seg.limb_kind().unwrap_or(SegmentKind::Foot),
                seg,
                joint,
                origin: a,
                other: b,
                forward: fw,
                name: seg.name().into(),
            });
        }
        // Arms: a rig without arms still gets their mass (on the chest), so the total is exact.
        let arm = lm.arm.map(|a| a[s]).unwrap_or_else(|| {
            let sh = lm.cerv + lm.right * if s == 0 { -0.1 } else { 0.1 } * lm.stature();
            [
                sh,
                sh - lm.up * 0.17 * lm.stature(),
                sh - lm.up * 0.32 * lm.stature(),
                sh - lm.up * 0.37 * lm.stature(),
            ]
        });
        let arm_pts = [
            (ua, arm[0], arm[1], vec![ua]),
            (fa, arm[1], arm[2], vec![fa, ua]),
            (ha, arm[2], arm[3], vec![ha, fa, ua]),
        ];
        for (seg, a, b, prefs) in arm_pts {
            let joint = chest_or(&prefs);
            v.push(Piece {
                kind: seg.limb_kind().unwrap_or(SegmentKind::Hand),
                seg,
                joint,
                origin: a,
                other: b,
                forward: f,
                name: seg.name().into(),
            });
        }
    }
    v
}

/// Replaces every body with de Leva masses for `opts.body_mass` and sets human limits, capsules
/// and self-collision exclusions. `labels[j]` is the segment of joint `j` (`Pelvis` for the six
/// floating-base joints). Appends notes to the provenance. Returns an error message when the
/// landmarks are not finite.
pub fn dress(
    model: &mut Model,
    labels: &[Option<Segment>],
    lm: &Landmarks,
    opts: &BodyOptions,
) -> Result<(), String> {
    if !lm.finite() {
        return Err("skeleton geometry is not finite".into());
    }
    if !(opts.body_mass.is_finite() && opts.body_mass > 0.0) {
        return Err(format!(
            "body mass must be a finite number > 0, found {}",
            opts.body_mass
        ));
    }
    let world = forward_kinematics(&model.joints, &[]);
    let inv: Vec<DAffine3> = world.iter().map(|w| w.inverse()).collect();
    for j in &mut model.joints {
        j.body = Inertia::ZERO;
    }
    let stature = lm.stature();
    let ps = pieces(labels, lm, opts.sex);
    let mut capsules = Vec::new();
    let mut caps_seg = Vec::new();
    for p in &ps {
        let w = segment_inertia(
            p.kind,
            opts.sex,
            opts.body_mass,
            p.origin,
            p.other,
            p.forward,
        );
        let local = w.transformed(&inv[p.joint]);
        let b = &mut model.joints[p.joint].body;
        *b = b.add(&local);
        // Capsule only where the segment really is in the rig (arm pieces of an armless rig lie
        // on the chest and get none).
        let present = labels.contains(&Some(p.seg))
            || matches!(
                p.kind,
                SegmentKind::UpperTrunk
                    | SegmentKind::MiddleTrunk
                    | SegmentKind::LowerTrunk
                    | SegmentKind::HeadNeck
            );
        if !present {
            continue;
        }
        let r = capsule_radius(p.kind, stature);
        let (mut a, mut b) = (p.origin, p.other);
        match p.kind {
            SegmentKind::HeadNeck => {
                // Head sphere-capsule from the neck base up to the vertex, kept inside the head.
                a = p.other.lerp(p.origin, 0.45);
                b = p.origin - lm.up * r;
            }
            SegmentKind::Foot => {
                a += lm.up * r + lm.forward * r * 0.5;
                b += lm.up * r - lm.forward * r * 0.5;
            }
            SegmentKind::Hand => {
                b = a.lerp(b, 0.8);
            }
            SegmentKind::Shank | SegmentKind::Forearm => {
                // End the rounded tip at the ankle (wrist) instead of a radius beyond it, so
                // that a sole (palm) flat on a surface does not put the shin (forearm) into it.
                let d = a - b;
                if d.length() > 2.0 * r {
                    b += d.normalize() * r;
                }
            }
            _ => {}
        }
        capsules.push(Capsule {
            name: p.name.clone(),
            joint: p.joint,
            a: inv[p.joint].transform_point3(a),
            b: inv[p.joint].transform_point3(b),
            radius: r,
        });
        caps_seg.push(p.seg);
    }
    // Exclusions: same body, adjacent segments, and pairs already touching at q = 0.
    let present_caps = |s: Segment| caps_seg.iter().position(|c| *c == s);
    let mut excl = Vec::new();
    let mut touching = Vec::new();
    for i in 0..capsules.len() {
        for k in i + 1..capsules.len() {
            let mut adjacent = capsules[i].joint == capsules[k].joint;
            for (x, y) in [(i, k), (k, i)] {
                let mut p = caps_seg[x].parent();
                while let Some(s) = p {
                    if present_caps(s).is_some() {
                        if s == caps_seg[y] {
                            adjacent = true;
                        }
                        break;
                    }
                    p = s.parent();
                }
            }
            let (a1, b1) = (
                world[capsules[i].joint].transform_point3(capsules[i].a),
                world[capsules[i].joint].transform_point3(capsules[i].b),
            );
            let (a2, b2) = (
                world[capsules[k].joint].transform_point3(capsules[k].a),
                world[capsules[k].joint].transform_point3(capsules[k].b),
            );
            let overlap =
                segment_distance(a1, b1, a2, b2) < capsules[i].radius + capsules[k].radius;
            if adjacent || overlap {
                excl.push((i, k));
                if overlap && !adjacent {
                    touching.push(format!("{}-{}", capsules[i].name, capsules[k].name));
                }
            }
        }
    }
    // Limits.
    let long_of = |s: Segment| -> DVec3 {
        let side = if s.side() == Side::Right { 1 } else { 0 };
        let arm = lm.arm.map(|a| a[side]);
        let d = match s {
            Segment::LeftThigh | Segment::RightThigh => lm.knee[side] - lm.hip[side],
            Segment::LeftShank | Segment::RightShank => lm.ankle[side] - lm.knee[side],
            Segment::LeftFoot | Segment::RightFoot | Segment::LeftToe | Segment::RightToe => {
                lm.toe_tip[side] - lm.heel[side]
            }
            Segment::LeftClavicle | Segment::RightClavicle => {
                lm.right * if side == 0 { -1.0 } else { 1.0 }
            }
            Segment::LeftUpperArm | Segment::RightUpperArm => {
                arm.map(|a| a[1] - a[0]).unwrap_or(-lm.up)
            }
            Segment::LeftForearm | Segment::RightForearm => {
                arm.map(|a| a[2] - a[1]).unwrap_or(-lm.up)
            }
            Segment::LeftHand
            | Segment::RightHand
            | Segment::LeftFingers
            | Segment::RightFingers => arm.map(|a| a[3] - a[2]).unwrap_or(-lm.up),
            _ => lm.up,
        };
        d.normalize_or(lm.up)
    };
    let classes: Vec<Option<(Segment, super::joint_limits::AxisClass)>> = model
        .joints
        .iter()
        .enumerate()
        .map(|(j, joint)| {
            let s = labels.get(j).copied().flatten()?;
            if s == Segment::Pelvis || joint.kind != JointKind::Revolute {
                return None;
            }
            let axis = world[j].matrix3 * joint.axis;
            Some((
                s,
                classify_axis(s, axis, long_of(s), lm.right, lm.forward, lm.up),
            ))
        })
        .collect();
    let group = |s: Segment| match s {
        Segment::Spine | Segment::Chest => 1,
        Segment::Neck | Segment::Head => 2,
        _ => 0,
    };
    for j in 0..model.joints.len() {
        let joint = &mut model.joints[j];
        let Some((s, c)) = classes[j] else {
            if labels.get(j).copied().flatten() == Some(Segment::Pelvis) || j < 6 {
                joint.limits = JointLimits::UNBOUNDED;
                joint.actuated = false;
            }
            continue;
        };
        let share = if group(s) == 0 {
            1
        } else {
            classes
                .iter()
                .flatten()
                .filter(|(s2, c2)| group(*s2) == group(s) && c2.motion == c.motion)
                .count()
        };
        let offset = match (s, c.motion) {
            (Segment::LeftUpperArm | Segment::RightUpperArm, Motion::Lateral) => {
                shoulder_bind_abduction(long_of(s), lm.right, lm.up, s.side())
            }
            _ => 0.0,
        };
        let (lower, upper) = position_limits(s, c, share, offset);
        joint.limits = JointLimits {
            lower,
            upper,
            velocity: velocity_limit(s),
            effort: effort_per_kg(s, c.motion) * opts.body_mass,
        };
        joint.actuated = true;
    }
    model.capsules = capsules;
    model.self_collision_exclusions = excl;
    model.provenance.notes.push(format!(
        "masses: de Leva (1996) {:?} table for {} kg; stature {:.3} m; {} capsules, {} excluded pairs",
        opts.sex,
        opts.body_mass,
        stature,
        model.capsules.len(),
        model.self_collision_exclusions.len()
    ));
    if !touching.is_empty() {
        model.provenance.notes.push(format!(
            "capsule pairs touching at q = 0, excluded: {}",
            touching.join(", ")
        ));
    }
    Ok(())
}

/// Distance between segments [a1, b1] and [a2, b2] (m).
pub fn segment_distance(a1: DVec3, b1: DVec3, a2: DVec3, b2: DVec3) -> f64 {
    let d1 = b1 - a1;
    let d2 = b2 - a2;
    let r = a1 - a2;
    let (a, e, f) = (d1.dot(d1), d2.dot(d2), d2.dot(r));
    let (s, t);
    if a <= 1e-18 && e <= 1e-18 {
        return r.length();
    }
    if a <= 1e-18 {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(r);
        if e <= 1e-18 {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(d2);
            let den = a * e - b * b;
            let mut s0 = if den > 1e-18 {
                ((b * f - c * e) / den).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((b - c) / a).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    ((a1 + d1 * s) - (a2 + d2 * t)).length()
}

/// Both arms' landmarks (shoulder, elbow, wrist, hand end; left first), or `None` when either arm
/// is missing: `arm_of(upper arm, forearm, hand)` finds one arm.
pub fn both_arms(
    arm_of: impl Fn(Segment, Segment, Segment) -> Option<[DVec3; 4]>,
) -> Option<[[DVec3; 4]; 2]> {
    let left = arm_of(
        Segment::LeftUpperArm,
        Segment::LeftForearm,
        Segment::LeftHand,
    )?;
    let right = arm_of(
        Segment::RightUpperArm,
        Segment::RightForearm,
        Segment::RightHand,
    )?;
    Some([left, right])
}

/// Joints from the root to `joint` (inclusive), root first, leaving out the floating base (the
/// joints listed in `model.root`).
pub fn chain_to(model: &Model, joint: usize) -> Vec<usize> {
    let base: Vec<usize> = model
        .root
        .translation
        .iter()
        .chain(model.root.rotation.iter())
        .copied()
        .collect();
    let mut v = Vec::new();
    let mut j = Some(joint);
    while let Some(i) = j {
        if base.contains(&i) {
            break;
        }
        v.push(i);
        j = model.joints[i].parent;
    }
    v.reverse();
    v
}

/// Adds an end-effector with a rectangular patch. The patch frame is on joint `joint` with its
/// origin at `center` (world, q = 0), y axis along `along` (toes / fingers), z axis = `-normal`
/// (into the limb); the four contact points are (±w/2, y_front) and (±w/2, -y_back) in the order
/// (+x, front), (-x, front), (-x, back), (+x, back), as in the Rocketbox URDF.
#[allow(clippy::too_many_arguments)]
pub fn add_patch(
    model: &mut Model,
    name: &str,
    limb: Limb,
    joint: usize,
    center: DVec3,
    along: DVec3,
    normal: DVec3,
    front: f64,
    back: f64,
    width: f64,
) {
    let world = forward_kinematics(&model.joints, &[]);
    let z = (-normal).normalize();
    let y = (along - z * along.dot(z)).normalize();
    let x = y.cross(z);
    let patch_world = DAffine3::from_mat3_translation(DMat3::from_cols(x, y, z), center);
    let placement = world[joint].inverse() * patch_world;
    let h = width * 0.5;
    let pts = vec![
        DVec3::new(h, front, 0.0),
        DVec3::new(-h, front, 0.0),
        DVec3::new(-h, -back, 0.0),
        DVec3::new(h, -back, 0.0),
    ];
    for (k, p) in pts.iter().enumerate() {
        model.frames.push(Frame {
            name: format!("{name}_cp_{}", k + 1),
            joint,
            placement: placement * DAffine3::from_translation(*p),
        });
    }
    model.frames.push(Frame {
        name: format!("{name}_patch"),
        joint,
        placement,
    });
    let frame = model.frames.len() - 1;
    let chain = chain_to(model, joint);
    model.end_effectors.push(EndEffector {
        name: name.to_string(),
        limb,
        frame,
        contact_points: pts,
        normal: DVec3::new(0.0, 0.0, -1.0),
        chain,
    });
}

/// Adds sole and palm patches from landmarks: feet on the foot bodies, hands on the hand bodies
/// (when present). Foot patch: heel to toe tip, width 0.38 × foot length (ANSUR II foot breadth /
/// foot length ≈ 0.38), on the sole. Hand patch: wrist to hand end, width 0.45 × hand length, on
/// the palm side, which is taken as world-down for a horizontal hand (T-pose) and medial for a
/// hanging hand.
pub fn add_limb_patches(model: &mut Model, labels: &[Option<Segment>], lm: &Landmarks) {
    for s in 0..2 {
        let [_, _, ha, _, _, ft] = side_segments(s);
        if let Some(j) = body_of(labels, ft) {
            let heel = lm.heel[s];
            let toe = lm.toe_tip[s];
            let mut along = toe - heel;
            along -= lm.up * along.dot(lm.up);
            let len = along.length();
            let along = along.normalize_or(lm.forward);
            let a = lm.ankle[s];
            let center = heel + along * (a - heel).dot(along);
            let front = (toe - center).dot(along);
            let back = (center - heel).dot(along);
            let (name, limb) = if s == 0 {
                ("left_foot", Limb::LeftFoot)
            } else {
                ("right_foot", Limb::RightFoot)
            };
            add_patch(
                model,
                name,
                limb,
                j,
                center,
                along,
                -lm.up,
                front,
                back,
                0.38 * len,
            );
        }
        if let (Some(j), Some(arm)) = (body_of(labels, ha), lm.arm) {
            let [_, _, wrist, end] = arm[s];
            let along = (end - wrist).normalize_or(-lm.up);
            let len = (end - wrist).length();
            let mut n = -lm.up - along * (-lm.up).dot(along);
            if n.length() < 0.5 {
                // Hanging hand: palm faces the midline.
                let medial = if s == 0 { lm.right } else { -lm.right };
                n = medial - along * medial.dot(along);
            }
            let n = n.normalize();
            let r = capsule_radius(SegmentKind::Hand, lm.stature());
            let center = wrist.lerp(end, 0.5) + n * r;
            let (name, limb) = if s == 0 {
                ("left_hand", Limb::LeftHand)
            } else {
                ("right_hand", Limb::RightHand)
            };
            add_patch(
                model,
                name,
                limb,
                j,
                center,
                along,
                n,
                len * 0.5,
                len * 0.5,
                0.45 * len,
            );
        }
    }
}

/// Checks the invariants every builder promises: topological order, unit axes, finite
/// placements, mass >= 0. Returns the first violation as a message.
pub fn check_model(model: &Model) -> Result<(), String> {
    for (i, j) in model.joints.iter().enumerate() {
        if let Some(p) = j.parent {
            if p >= i {
                return Err(format!("joint '{}' comes before its parent", j.name));
            }
        }
        if (j.axis.length() - 1.0).abs() > 1e-9 {
            return Err(format!("joint '{}' axis is not unit length", j.name));
        }
        if !j.placement.matrix3.is_finite() || !j.placement.translation.is_finite() {
            return Err(format!("joint '{}' placement is not finite", j.name));
        }
        if !(j.body.mass >= 0.0 && j.body.mass.is_finite()) {
            return Err(format!(
                "joint '{}' mass is not a finite number >= 0",
                j.name
            ));
        }
    }
    Ok(())
}
