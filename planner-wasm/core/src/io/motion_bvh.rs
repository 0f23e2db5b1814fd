//! `motion.bvh`: a planned motion as a Biovision BVH file, for Blender, MotionBuilder and other
//! animation tools.
//!
//! **Units and frame.** The file is in **metres**, **z-up**, angles in degrees: it is the
//! model's world frame written as is (BVH files are usually y-up centimetres or inches; in
//! Blender's BVH importer set *Scale* 1 and *Forward* Y, *Up* Z). BVH cannot say this in the file.
//!
//! **Hierarchy = the model's bodies** ([`motion_bodies`]). The model has one-dof joints; a
//! spherical joint is an Euler chain of three revolute joints whose later placements have zero
//! translation, with massless intermediate bodies. Each such chain is collapsed into one BVH
//! joint: a joint is merged into its parent's BVH joint when its placement has zero translation,
//! it is the only child of its parent, and its parent carries no capsule (so every capsule sits on
//! the last joint of a BVH joint). The floating base (three prismatic, three revolute joints)
//! collapses this way into the ROOT, which is the pelvis body. The frame of every BVH joint is the
//! frame of the last model joint of its chain (the body frame, `data.omi`).
//!
//! **Channels.** The ROOT has `OFFSET 0 0 0` and `CHANNELS 6 Xposition Yposition Zposition
//! Zrotation Xrotation Yrotation`: the position channels are the world position of the pelvis
//! (absolute, so readers that add the offset and readers that replace it agree). Every other
//! joint has `CHANNELS 3 Zrotation Xrotation Yrotation` (R = Rz·Rx·Ry, intrinsic) and `OFFSET` =
//! the placement translation of the first model joint of its chain, in the parent body's frame.
//! BVH has no rest rotation, so the model's rest rotations (URDF rpy) are baked into the
//! channels: each joint's rotation is (parent body world rotation)⁻¹ · (own body world rotation),
//! and the ROOT's is its world rotation. Composing the file's offsets and rotations therefore
//! gives exactly the body world poses of forward kinematics. Euler angles are unwrapped from frame
//! to frame (no ±360° jumps). Non-root chains must be revolute (a prismatic joint elsewhere than
//! in the floating base cannot be written with rotation channels and is an error).
//!
//! **End Sites** close every leaf: at the tip of the body's capsule (the capsule end farthest
//! from the joint, plus its radius), else at the farthest model frame on the body, else 5 cm
//! beyond the joint along its offset.
//!
//! **Names** are the URDF link / BVH joint names of the bodies (the first model frame fixed at the
//! body's origin), else the common prefix of the chain's joint names; characters other than
//! ASCII letters, digits, `_`, `-`, `.` become `_`, and duplicates get a numeric suffix.
//!
//! **Errors.** Empty `samples`, a configuration of the wrong length, a NaN or infinite value, a
//! non-positive frame time, or a model the layout above cannot express return a
//! [`crate::Error`] (source "motion.bvh"); nothing is written half-way.

use std::fmt::Write;

use glam::{DMat3, DQuat, DVec3};

use crate::algorithm::forward_kinematics;
use crate::data::Data;
use crate::error::{Error, Result};
use crate::model::{JointKind, Model};
use crate::trajectory::Sample;

const SRC: &str = "motion.bvh";

/// One exported body: a run of model joints collapsed into one BVH joint / glTF node.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionBody {
    /// Sanitised unique name (no spaces).
    pub name: String,
    /// The model joints of the chain, parent first. The body frame is the last one's.
    pub joints: Vec<usize>,
    /// Index of the parent body in the list, `None` for the root (the pelvis).
    pub parent: Option<usize>,
    /// Position of the chain's first joint in the parent body's frame (m): the first joint's
    /// placement translation. Zero for the root.
    pub offset: DVec3,
    /// Children body indices.
    pub children: Vec<usize>,
}

impl MotionBody {
    /// The model joint whose frame is the body frame (the last of the chain).
    pub fn joint(&self) -> usize {
        *self.joints.last().expect("a body has at least one joint")
    }
}

/// The bodies of `model` as exported (see the module documentation), in depth-first order,
/// parents before children, children in joint order; index 0 is the root.
pub fn motion_bodies(model: &Model) -> Result<Vec<MotionBody>> {
    let n = model.nv();
    if n == 0 {
        return Err(Error::new(SRC, "", "the model has no joints"));
    }
    let mut children = vec![Vec::new(); n];
    for (i, j) in model.joints.iter().enumerate() {
        if let Some(p) = j.parent {
            if p >= i {
                return Err(Error::new(
                    SRC,
                    format!("joint '{}'", j.name),
                    "joints are not in topological order",
                ));
            }
            children[p].push(i);
        }
    }
    let has_capsule = |j: usize| model.capsules.iter().any(|c| c.joint == j);
    // Chains in joint order; group_of[j] = index of j's chain.
    let mut chains: Vec<(Vec<usize>, Option<usize>)> = Vec::new();
    let mut group_of = vec![0usize; n];
    for (i, j) in model.joints.iter().enumerate() {
        let merged = j.parent.filter(|&p| {
            j.placement.translation.length() <= 1e-12 && children[p].len() == 1 && !has_capsule(p)
        });
        match (j.parent, merged) {
            (None, _) => {
                if !chains.is_empty() {
                    return Err(Error::new(
                        SRC,
                        format!("joint '{}'", j.name),
                        "a second joint attached to the world: BVH has one root",
                    ));
                }
                chains.push((vec![i], None));
                group_of[i] = 0;
            }
            (Some(_), Some(p)) => {
                let g = group_of[p];
                chains[g].0.push(i);
                group_of[i] = g;
            }
            (Some(p), None) => {
                chains.push((vec![i], Some(group_of[p])));
                group_of[i] = chains.len() - 1;
            }
        }
    }
    if chains.first().is_none_or(|c| c.0[0] != 0) {
        return Err(Error::new(SRC, "", "joint 0 must be attached to the world"));
    }
    for (chain, _) in chains.iter().skip(1) {
        if let Some(&k) = chain
            .iter()
            .find(|&&k| model.joints[k].kind == JointKind::Prismatic)
        {
            return Err(Error::new(
                SRC,
                format!("joint '{}'", model.joints[k].name),
                "a prismatic joint outside the floating base cannot be written with rotation channels",
            ));
        }
    }
    // Depth-first order.
    let mut kids = vec![Vec::new(); chains.len()];
    for (g, (_, p)) in chains.iter().enumerate() {
        if let Some(p) = p {
            kids[*p].push(g);
        }
    }
    let mut order = Vec::with_capacity(chains.len());
    let mut stack = vec![0usize];
    while let Some(g) = stack.pop() {
        order.push(g);
        stack.extend(kids[g].iter().rev());
    }
    let mut new_index = vec![0usize; chains.len()];
    for (k, &g) in order.iter().enumerate() {
        new_index[g] = k;
    }
    let mut used = std::collections::BTreeSet::new();
    let mut bodies: Vec<MotionBody> = Vec::with_capacity(order.len());
    for &g in &order {
        let (chain, parent) = &chains[g];
        let mut name = sanitise(&body_name(model, chain));
        if name.is_empty() {
            name = format!("body{}", bodies.len());
        }
        let base = name.clone();
        let mut k = 2;
        while !used.insert(name.clone()) {
            name = format!("{base}_{k}");
            k += 1;
        }
        bodies.push(MotionBody {
            name,
            joints: chain.clone(),
            parent: parent.map(|p| new_index[p]),
            offset: if parent.is_some() {
                model.joints[chain[0]].placement.translation
            } else {
                DVec3::ZERO
            },
            children: kids[g].iter().map(|&c| new_index[c]).collect(),
        });
    }
    Ok(bodies)
}

/// The first frame fixed at the body origin, else the common prefix of the chain's joint names.
fn body_name(model: &Model, chain: &[usize]) -> String {
    let last = *chain.last().unwrap_or(&0);
    if let Some(f) = model.frames.iter().find(|f| {
        f.joint == last
            && f.placement.translation.length() <= 1e-12
            && (f.placement.matrix3 - DMat3::IDENTITY)
                .abs()
                .to_cols_array()
                .iter()
                .all(|x| *x <= 1e-12)
    }) {
        return f.name.clone();
    }
    let names: Vec<&str> = chain
        .iter()
        .map(|&j| model.joints[j].name.as_str())
        .collect();
    if names.len() == 1 {
        return names[0].to_string();
    }
    let first = names[0];
    let mut len = first.len();
    for n in &names[1..] {
        len = len.min(
            first
                .char_indices()
                .zip(n.chars())
                .take_while(|((_, a), b)| a == b)
                .map(|((i, a), _)| i + a.len_utf8())
                .last()
                .unwrap_or(0),
        );
    }
    let prefix = first[..len].trim_end_matches(['_', ':', '.', '-', ' ']);
    if prefix.is_empty() {
        names[names.len() - 1].to_string()
    } else {
        prefix.to_string()
    }
}

fn sanitise(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Checks the samples (non-empty, right length, finite values) for exporter `src`.
pub(crate) fn check_samples(model: &Model, samples: &[Sample], src: &str) -> Result<()> {
    if samples.is_empty() {
        return Err(Error::new(src, "", "no samples: nothing to export"));
    }
    for (f, s) in samples.iter().enumerate() {
        let loc = || format!("sample {f}");
        if s.q.len() != model.nv() {
            return Err(Error::new(
                src,
                loc(),
                format!(
                    "configuration has {} values, the model {} joints",
                    s.q.len(),
                    model.nv()
                ),
            ));
        }
        if let Some(j) = s.q.iter().position(|x| !x.is_finite()) {
            return Err(Error::new(
                src,
                loc(),
                format!("value of joint '{}' is {}", model.joints[j].name, s.q[j]),
            ));
        }
    }
    Ok(())
}

/// Per body, its local rotation (parent body frame, or world for the root) and its local
/// translation (the offset, or the world position for the root), for configuration `q`.
/// `data` is overwritten by forward kinematics.
pub(crate) fn body_locals(
    model: &Model,
    bodies: &[MotionBody],
    data: &mut Data,
    q: &[f64],
    out: &mut Vec<(DQuat, DVec3)>,
) {
    forward_kinematics(model, data, q);
    out.clear();
    for b in bodies {
        let w = data.omi[b.joint()];
        out.push(match b.parent {
            None => (quat_of(w.matrix3), w.translation),
            Some(p) => {
                let pw = data.omi[bodies[p].joint()];
                (quat_of(pw.matrix3.transpose() * w.matrix3), b.offset)
            }
        });
    }
}

/// Unit quaternion of a rotation matrix (re-orthonormalised against round-off).
fn quat_of(m: DMat3) -> DQuat {
    DQuat::from_mat3(&m).normalize()
}

/// Euler angles (a, b, c) in radians with R = Rz(a)·Rx(b)·Ry(c). b in [−π/2, π/2]; consistent at
/// and near gimbal lock (c is solved from the rotation left after a and b).
pub(crate) fn euler_zxy(r: DQuat) -> (f64, f64, f64) {
    let m = DMat3::from_quat(r);
    // Row-major entries m_rc = col c, row r.
    let e = |r: usize, c: usize| m.col(c)[r];
    // R = [[ca cc − sa sb sc, −sa cb, ca sc + sa sb cc],
    //      [sa cc + ca sb sc,  ca cb, sa sc − ca sb cc],
    //      [−cb sc,            sb,    cb cc]]
    let cb = e(0, 1).hypot(e(1, 1));
    let b = e(2, 1).atan2(cb);
    let a = if cb > 1e-9 {
        (-e(0, 1)).atan2(e(1, 1))
    } else {
        0.0
    };
    let rest = DQuat::from_rotation_x(-b) * DQuat::from_rotation_z(-a) * r;
    let rm = DMat3::from_quat(rest);
    // rest ≈ Ry(c) = [[cc, 0, sc], [0, 1, 0], [−sc, 0, cc]].
    let c = rm.col(2)[0].atan2(rm.col(0)[0]);
    (a, b, c)
}

/// `x` shifted by a multiple of 2π to lie within π of `prev`.
fn unwrap(x: f64, prev: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    x - ((x - prev) / tau).round() * tau
}

/// Where the End Site of leaf body `b` goes, in its frame (m).
fn end_site(model: &Model, b: &MotionBody) -> DVec3 {
    let j = b.joint();
    let mut best: Option<DVec3> = None;
    for c in model.capsules.iter().filter(|c| c.joint == j) {
        let (far, near) = if c.b.length() >= c.a.length() {
            (c.b, c.a)
        } else {
            (c.a, c.b)
        };
        let dir = (far - near)
            .try_normalize()
            .unwrap_or(far.normalize_or_zero());
        let tip = far + dir * c.radius;
        if best.is_none_or(|x| tip.length() > x.length()) {
            best = Some(tip);
        }
    }
    if let Some(t) = best.filter(|t| t.length() > 1e-9) {
        return t;
    }
    let far = model
        .frames
        .iter()
        .filter(|f| f.joint == j)
        .map(|f| f.placement.translation)
        .max_by(|x, y| x.length().total_cmp(&y.length()));
    match far.filter(|t| t.length() > 1e-9) {
        Some(t) => t,
        None => b.offset.try_normalize().unwrap_or(DVec3::Z) * 0.05,
    }
}

/// Writes `v` with 9 decimals (nanometres, or 1e-9 degree), without a negative zero.
fn num(out: &mut String, v: f64) {
    let s = format!("{v:.9}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    let s = if s == "-0" || s.is_empty() { "0" } else { s };
    out.push_str(s);
}

/// The BVH text of `samples` (one frame each, `frame_time` seconds apart; the samples' `t` are
/// not read). Metres, z-up, degrees; see the module documentation for the layout and errors.
pub fn motion_bvh(model: &Model, samples: &[Sample], frame_time: f64) -> Result<String> {
    if !(frame_time.is_finite() && frame_time > 0.0) {
        return Err(Error::new(
            SRC,
            "",
            format!("frame time must be a positive number of seconds, got {frame_time}"),
        ));
    }
    check_samples(model, samples, SRC)?;
    let bodies = motion_bodies(model)?;
    let mut out = String::new();
    out.push_str("HIERARCHY\n");
    write_body(&mut out, model, &bodies, 0, 0);
    out.push_str("MOTION\n");
    let _ = writeln!(out, "Frames: {}", samples.len());
    let _ = writeln!(out, "Frame Time: {frame_time}");
    let mut data = Data::new(model);
    let mut locals = Vec::with_capacity(bodies.len());
    let mut prev: Vec<(f64, f64, f64)> = Vec::new();
    for (f, s) in samples.iter().enumerate() {
        body_locals(model, &bodies, &mut data, &s.q, &mut locals);
        let mut line = String::new();
        for (k, (r, t)) in locals.iter().enumerate() {
            let (mut a, mut b, mut c) = euler_zxy(*r);
            if let Some(&(pa, pb, pc)) = prev.get(k) {
                // The alternative solution (a + π, π − b, c + π) may be closer to the last frame.
                let alt = (
                    unwrap(a + std::f64::consts::PI, pa),
                    unwrap(std::f64::consts::PI - b, pb),
                    unwrap(c + std::f64::consts::PI, pc),
                );
                let main = (unwrap(a, pa), unwrap(b, pb), unwrap(c, pc));
                let d = |x: (f64, f64, f64)| (x.0 - pa).abs() + (x.1 - pb).abs() + (x.2 - pc).abs();
                (a, b, c) = if d(alt) + 1e-9 < d(main) { alt } else { main };
            }
            if prev.len() <= k {
                prev.push((a, b, c));
            } else {
                prev[k] = (a, b, c);
            }
            let mut vals = Vec::with_capacity(6);
            if k == 0 {
                vals.extend([t.x, t.y, t.z]);
            }
            vals.extend([a.to_degrees(), b.to_degrees(), c.to_degrees()]);
            for v in vals {
                if !v.is_finite() {
                    return Err(Error::new(
                        SRC,
                        format!("sample {f}"),
                        format!("body '{}' has a non-finite pose", bodies[k].name),
                    ));
                }
                if !line.is_empty() {
                    line.push(' ');
                }
                num(&mut line, v);
            }
        }
        out.push_str(&line);
        out.push('\n');
    }
    Ok(out)
}

fn write_body(out: &mut String, model: &Model, bodies: &[MotionBody], b: usize, depth: usize) {
    let ind = "  ".repeat(depth);
    let body = &bodies[b];
    let kw = if body.parent.is_none() {
        "ROOT"
    } else {
        "JOINT"
    };
    let _ = writeln!(out, "{ind}{kw} {}", body.name);
    let _ = writeln!(out, "{ind}{{");
    let vec = |v: DVec3| {
        let mut s = String::new();
        for (i, x) in v.to_array().into_iter().enumerate() {
            if i > 0 {
                s.push(' ');
            }
            num(&mut s, x);
        }
        s
    };
    let _ = writeln!(out, "{ind}  OFFSET {}", vec(body.offset));
    if body.parent.is_none() {
        let _ = writeln!(
            out,
            "{ind}  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"
        );
    } else {
        let _ = writeln!(out, "{ind}  CHANNELS 3 Zrotation Xrotation Yrotation");
    }
    for &c in &body.children {
        write_body(out, model, bodies, c, depth + 1);
    }
    if body.children.is_empty() {
        let _ = writeln!(out, "{ind}  End Site");
        let _ = writeln!(out, "{ind}  {{");
        let _ = writeln!(out, "{ind}    OFFSET {}", vec(end_site(model, body)));
        let _ = writeln!(out, "{ind}  }}");
    }
    let _ = writeln!(out, "{ind}}}");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    #[test]
    fn euler_zxy_recomposes_including_gimbal() {
        let mut rng = SplitMix64::new(7);
        let mut cases: Vec<DQuat> = (0..500).map(|_| rng.rotation()).collect();
        for s in [1.0, -1.0] {
            for eps in [0.0, 1e-12, 1e-8, 1e-5] {
                cases.push(DQuat::from_euler(
                    glam::EulerRot::ZXY,
                    0.7,
                    s * (std::f64::consts::FRAC_PI_2 - eps),
                    -1.1,
                ));
            }
        }
        for r in cases {
            let (a, b, c) = euler_zxy(r);
            let back =
                DQuat::from_rotation_z(a) * DQuat::from_rotation_x(b) * DQuat::from_rotation_y(c);
            // Quaternion distance up to sign (acos-based angles lose digits near 0).
            let d = (back - r).length().min((back + r).length());
            assert!(d < 1e-12, "{r} -> {a} {b} {c}: {d}");
        }
    }

    #[test]
    fn unwrap_stays_near() {
        assert!((unwrap(3.1, -3.1) - (3.1 - std::f64::consts::TAU)).abs() < 1e-12);
        assert_eq!(unwrap(0.5, 0.4), 0.5);
    }
}
