//! A full-body Poise character from a CMU (or any humanoid) BVH skeleton.
//!
//! - The skeleton is converted from the BVH's units and Y-up axes to metres and z-up:
//!   p_world = s · C · p_bvh with s = [`BvhOptions::unit_scale`] (CMU: 0.05644 m per unit) and
//!   C = Rx(+90°), i.e. (x, y, z)_bvh → (x, −z, y). Model joint frames are the BVH joint frames
//!   conjugated by C, so the model reproduces the BVH exactly: a rotation channel about the BVH
//!   axis e becomes a revolute joint about C·e with the same angle (converted to radians).
//! - The root becomes 3 prismatic joints along world x, y, z (`Hips:Xposition` ...; their
//!   values are the components of s·C·t for the root's position channels t) and 3 revolute
//!   joints in the root's channel order (CMU `Zrotation Yrotation Xrotation`: axes −y, z, x).
//! - Every other BVH joint with 3 rotation channels becomes 3 revolute joints named
//!   `<joint>:<channel>` in its channel order, the first placed at the joint's offset. Not turned
//!   into joints, but kept as frames (named after the BVH joint) on the body they are fixed to:
//!   the joints below the primary hand bone (finger base, fingers, thumb: their mass is part of
//!   de Leva's hand), and, with [`BvhOptions::drop_static`], joints whose rotation channels are 0
//!   in every frame of the file (CMU: `LHipJoint`, `RHipJoint` and the collar bones), so the
//!   character's FK still reproduces every frame exactly. End Sites are frames `<joint>_end`.
//! - Masses: de Leva (1996) for [`BvhOptions::body`]; limits: human ROM; capsules; end-effectors
//!   at the feet (sole patch from heel to toe tip) and hands (palm patch). See
//!   [`crate::character::assemble`].
//!
//! DOF of the CMU clips with the defaults: 66 (6 + 20 joints × 3) for both naming styles.

use std::collections::BTreeMap;

use glam::{DAffine3, DQuat, DVec3};

use super::assemble::{
    add_limb_patches, both_arms, check_model, dress, forward_kinematics, BodyOptions, Landmarks,
};
use super::humanoid::{map_humanoid, Bone, HumanoidMap, Segment};
use crate::error::{Error, Result};
use crate::io::bvh::Bvh;
use crate::model::{Frame, Inertia, Joint, JointKind, JointLimits, Model, Provenance};

/// CMU BVH units to metres: (1 / 0.45) · 0.0254.
pub const CMU_UNIT: f64 = 0.0254 / 0.45;

/// Options of [`build_from_bvh`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BvhOptions {
    /// Body mass and table.
    pub body: BodyOptions,
    /// Metres per file unit (default [`CMU_UNIT`]).
    pub unit_scale: f64,
    /// The file is Y-up (default true); false keeps its axes (already z-up).
    pub y_up: bool,
    /// Make joints whose rotation channels are 0 in all frames fixed (default true).
    pub drop_static: bool,
}

impl Default for BvhOptions {
    fn default() -> Self {
        BvhOptions {
            body: BodyOptions::default(),
            unit_scale: CMU_UNIT,
            y_up: true,
            drop_static: true,
        }
    }
}

/// A character built from a BVH skeleton, with what is needed to turn frames into configurations.
#[derive(Clone, Debug)]
pub struct BvhCharacter {
    /// The model.
    pub model: Model,
    /// Metres per BVH unit.
    pub scale: f64,
    /// Rotation from BVH axes to the model's world axes (C).
    pub axes: DQuat,
    /// For each model joint, the index of its BVH channel in a frame line.
    pub channel: Vec<usize>,
    /// For each BVH joint, the model joint whose frame sits at it (its first revolute joint), or
    /// `None` when it became a frame.
    pub joint_of_bvh: Vec<Option<usize>>,
    /// For each BVH joint, the index of its frame in `model.frames` (every BVH joint gets one).
    pub frame_of_bvh: Vec<usize>,
    /// Bone-to-segment report.
    pub map: HumanoidMap,
}

/// Builds a character from a parsed BVH. `file` names the input in errors.
pub fn build_from_bvh(bvh: &Bvh, file: &str, opts: &BvhOptions) -> Result<BvhCharacter> {
    if !(opts.unit_scale.is_finite() && opts.unit_scale > 0.0) {
        return Err(Error::new(
            file,
            "options",
            format!("unit scale must be > 0, found {}", opts.unit_scale),
        ));
    }
    let bones: Vec<Bone> = bvh
        .joints
        .iter()
        .map(|j| Bone {
            name: j.name.clone(),
            parent: j.parent,
        })
        .collect();
    let map = map_humanoid(file, &bones)?;
    let c = if opts.y_up {
        DQuat::from_rotation_x(std::f64::consts::FRAC_PI_2)
    } else {
        DQuat::IDENTITY
    };
    let s = opts.unit_scale;
    let conv = |v: DVec3| c * v * s;
    let root = &bvh.joints[0];
    let rot_ch: Vec<(usize, DVec3)> = root
        .channels
        .iter()
        .enumerate()
        .filter(|(_, ch)| ch.is_rotation())
        .map(|(k, ch)| (k, ch.axis()))
        .collect();
    if rot_ch.len() != 3 {
        return Err(Error::new(
            file,
            format!("ROOT '{}' (line {})", root.name, root.line),
            format!("the root needs 3 rotation channels, found {}", rot_ch.len()),
        ));
    }
    // Which BVH joints are below a primary hand bone.
    let mut below_hand = vec![false; bvh.joints.len()];
    let hands: Vec<usize> = [Segment::LeftHand, Segment::RightHand]
        .iter()
        .filter_map(|s| map.bone(*s))
        .collect();
    for (i, j) in bvh.joints.iter().enumerate() {
        if let Some(p) = j.parent {
            below_hand[i] = below_hand[p] || hands.contains(&p);
        }
    }
    let seg_of: Vec<Option<Segment>> = map.bones.iter().map(|b| b.segment).collect();
    let mut joints: Vec<Joint> = Vec::new();
    let mut channel = Vec::new();
    let mut labels: Vec<Option<Segment>> = Vec::new();
    let mut joint_of_bvh: Vec<Option<usize>> = vec![None; bvh.joints.len()];
    // For each BVH joint: (model joint carrying its frame, pose of its frame in that joint's frame).
    let mut carrier: Vec<(usize, DAffine3)> = Vec::with_capacity(bvh.joints.len());
    let mut dropped = Vec::new();
    let pj =
        |name: String, parent: Option<usize>, placement: DAffine3, kind: JointKind, axis: DVec3| {
            Joint {
                name,
                parent,
                placement,
                kind,
                axis,
                limits: JointLimits::UNBOUNDED,
                body: Inertia::ZERO,
                actuated: false,
            }
        };
    // Root: prismatic x, y, z then the rotations.
    let pos_index = |axis: DVec3| {
        root.channels
            .iter()
            .position(|ch| !ch.is_rotation() && ch.axis() == axis)
            .map(|k| root.first_channel + k)
    };
    for (k, (nm, ax)) in [
        ("Xposition", DVec3::X),
        ("Yposition", DVec3::Y),
        ("Zposition", DVec3::Z),
    ]
    .iter()
    .enumerate()
    {
        let placement = if k == 0 {
            DAffine3::from_translation(conv(root.offset))
        } else {
            DAffine3::IDENTITY
        };
        joints.push(pj(
            format!("{}:world_{}", root.name, ["x", "y", "z"][k]),
            if k == 0 { None } else { Some(k - 1) },
            placement,
            JointKind::Prismatic,
            *ax,
        ));
        channel.push(pos_index(DVec3::X).unwrap_or(usize::MAX)); // fixed up in bvh_frame_to_q
        labels.push(Some(Segment::Pelvis));
        let _ = nm;
    }
    for (k, (ci, ax)) in rot_ch.iter().enumerate() {
        joints.push(pj(
            format!("{}:{:?}", root.name, root.channels[*ci]),
            Some(joints.len() - 1),
            DAffine3::IDENTITY,
            JointKind::Revolute,
            (c * *ax).normalize(),
        ));
        channel.push(root.first_channel + ci);
        labels.push(Some(Segment::Pelvis));
        let _ = k;
    }
    joint_of_bvh[0] = Some(3);
    carrier.push((5, DAffine3::IDENTITY));
    let zero_in_all = |j: usize| -> bool {
        let bj = &bvh.joints[j];
        bvh.frames.iter().all(|f| {
            bj.channels
                .iter()
                .enumerate()
                .all(|(k, ch)| !ch.is_rotation() || f[bj.first_channel + k] == 0.0)
        })
    };
    for (i, bj) in bvh.joints.iter().enumerate().skip(1) {
        let p = bj.parent.unwrap_or(0);
        let (pc, ppose) = carrier[p];
        let loc = format!("JOINT '{}' (line {})", bj.name, bj.line);
        if bj.channels.iter().any(|ch| !ch.is_rotation()) {
            return Err(Error::new(
                file,
                loc,
                "position channels are only supported on the ROOT",
            ));
        }
        let offset = DAffine3::from_translation(conv(bj.offset));
        let keep =
            !(below_hand[i] || bj.channels.is_empty() || (opts.drop_static && zero_in_all(i)));
        if !keep {
            carrier.push((pc, ppose * offset));
            dropped.push(bj.name.clone());
            continue;
        }
        // Label: own segment, else nearest mapped ancestor (not the pelvis).
        let mut label = seg_of[i];
        let mut a = bj.parent;
        while label.is_none() {
            let Some(x) = a else { break };
            label = seg_of[x].filter(|s| *s != Segment::Pelvis);
            if seg_of[x] == Some(Segment::Pelvis) {
                break;
            }
            a = bvh.joints[x].parent;
        }
        let mut parent = pc;
        let mut placement = ppose * offset;
        for (k, ch) in bj.channels.iter().enumerate() {
            joints.push(pj(
                format!("{}:{:?}", bj.name, ch),
                Some(parent),
                placement,
                JointKind::Revolute,
                (c * ch.axis()).normalize(),
            ));
            channel.push(bj.first_channel + k);
            labels.push(label);
            parent = joints.len() - 1;
            placement = DAffine3::IDENTITY;
            if k == 0 {
                joint_of_bvh[i] = Some(parent);
            }
        }
        carrier.push((parent, DAffine3::IDENTITY));
    }
    let mut frames = Vec::new();
    let mut frame_of_bvh = Vec::new();
    for (i, bj) in bvh.joints.iter().enumerate() {
        let (j, pose) = carrier[i];
        frames.push(Frame {
            name: bj.name.clone(),
            joint: j,
            placement: pose,
        });
        frame_of_bvh.push(frames.len() - 1);
        for (k, e) in bj.end_sites.iter().enumerate() {
            let suffix = if k == 0 {
                String::new()
            } else {
                format!("_{k}")
            };
            frames.push(Frame {
                name: format!("{}_end{suffix}", bj.name),
                joint: j,
                placement: pose * DAffine3::from_translation(conv(*e)),
            });
        }
    }
    let mut model = Model::with_floating_base(
        file.trim_end_matches(".bvh").to_string(),
        joints,
        frames,
        Provenance {
            source: file.to_string(),
            notes: Vec::new(),
        },
    );
    // Landmarks at q = 0.
    let world = forward_kinematics(&model.joints, &[]);
    let fw = |i: usize| (world[carrier[i].0] * carrier[i].1).translation;
    let pos = |s: Segment| map.bone(s).map(fw);
    let req = |s: Segment| {
        pos(s).ok_or_else(|| Error::new(file, "skeleton", format!("no bone for {}", s.name())))
    };
    let end_of = |b: usize| -> Option<DVec3> {
        let (j, pose) = carrier[b];
        bvh.joints[b]
            .end_sites
            .first()
            .map(|e| (world[j] * pose).transform_point3(conv(*e)))
    };
    let first_child = |b: usize| bvh.joints.iter().position(|x| x.parent == Some(b)).map(fw);
    let mut legs = [[DVec3::ZERO; 4]; 2];
    for (k, (th, sh, ft, toe)) in [
        (
            Segment::LeftThigh,
            Segment::LeftShank,
            Segment::LeftFoot,
            Segment::LeftToe,
        ),
        (
            Segment::RightThigh,
            Segment::RightShank,
            Segment::RightFoot,
            Segment::RightToe,
        ),
    ]
    .iter()
    .enumerate()
    {
        let ankle = req(*ft)?;
        let foot_bone = map.bone(*ft).unwrap_or(0);
        let tip = map
            .bone(*toe)
            .and_then(|t| end_of(t).or_else(|| Some(fw(t))))
            .or_else(|| end_of(foot_bone))
            .unwrap_or(ankle);
        legs[k] = [req(*th)?, req(*sh)?, ankle, tip];
    }
    let (right, forward, up) = Landmarks::axes_from_hips(legs[0][0], legs[1][0]);
    let cerv = pos(Segment::Neck)
        .or(pos(Segment::Head))
        .or(pos(Segment::Chest))
        .unwrap_or(legs[0][0]);
    let head = pos(Segment::Head).unwrap_or(cerv);
    let leg_len = (legs[0][0] - legs[0][1]).length() + (legs[0][1] - legs[0][2]).length();
    let vertex = map
        .bone(Segment::Head)
        .and_then(end_of)
        .filter(|v| v.z > head.z)
        .unwrap_or(head + up * 0.12 * leg_len);
    let mut heel = [DVec3::ZERO; 2];
    let mut toe_tip = [DVec3::ZERO; 2];
    for k in 0..2 {
        let [_, _, ankle, tip] = legs[k];
        let sole = ankle.z.min(tip.z);
        let mut d = tip - ankle;
        d.z = 0.0;
        let dir = d.normalize_or(forward);
        // The ankle sits about a third of the heel-to-toe length in front of the heel.
        heel[k] = DVec3::new(ankle.x, ankle.y, sole) - dir * 0.33 * d.length().max(0.05 * leg_len);
        toe_tip[k] = DVec3::new(tip.x, tip.y, sole);
    }
    let arm_of = |ua: Segment, fa: Segment, ha: Segment| -> Option<[DVec3; 4]> {
        let (s, e, w) = (pos(ua)?, pos(fa)?, pos(ha)?);
        let hb = map.bone(ha)?;
        let end = first_child(hb)
            .or_else(|| end_of(hb))
            .unwrap_or(w + (w - e).normalize_or(-up) * 0.3 * (w - e).length());
        Some([s, e, w, end])
    };
    let arm = both_arms(arm_of);
    let lm = Landmarks {
        hip: [legs[0][0], legs[1][0]],
        knee: [legs[0][1], legs[1][1]],
        ankle: [legs[0][2], legs[1][2]],
        heel,
        toe_tip,
        arm,
        cerv,
        vertex,
        right,
        forward,
        up,
    };
    dress(&mut model, &labels, &lm, &opts.body).map_err(|m| Error::new(file, "skeleton", m))?;
    // Joints without a segment (unmapped bones between mapped ones): a generic ±45° range.
    for (j, l) in labels.iter().enumerate() {
        if l.is_none() {
            let joint = &mut model.joints[j];
            joint.limits = JointLimits {
                lower: -45f64.to_radians(),
                upper: 45f64.to_radians(),
                velocity: 6.0,
                effort: opts.body.body_mass,
            };
            joint.actuated = true;
        }
    }
    add_limb_patches(&mut model, &labels, &lm);
    model.provenance.notes.push(format!(
        "{} DOF; units ×{s} m, {}; joints made frames: {}",
        model.nv(),
        if opts.y_up {
            "Y-up → z-up"
        } else {
            "axes kept"
        },
        dropped.join(", ")
    ));
    model.provenance.notes.extend(map.report_lines());
    check_model(&model).map_err(|m| Error::new(file, "model", m))?;
    Ok(BvhCharacter {
        model,
        scale: s,
        axes: c,
        channel,
        joint_of_bvh,
        frame_of_bvh,
        map,
    })
}

/// The configuration (length `character.model.nv()`, metres and radians) of BVH frame `frame`:
/// root position s·C·t on the three prismatic joints, every rotation channel (degrees) converted
/// to radians on its revolute joint. Errors when the frame does not exist or the BVH has fewer
/// channels than the character was built from.
pub fn bvh_frame_to_q(character: &BvhCharacter, bvh: &Bvh, frame: usize) -> Result<Vec<f64>> {
    let Some(values) = bvh.frames.get(frame) else {
        return Err(Error::new(
            &character.model.provenance.source,
            format!("frame {frame}"),
            format!("the BVH has {} frames", bvh.frames.len()),
        ));
    };
    let root = &bvh.joints[0];
    let mut t = DVec3::ZERO;
    for (k, ch) in root.channels.iter().enumerate() {
        if !ch.is_rotation() {
            t += ch.axis() * values[root.first_channel + k];
        }
    }
    let p = character.axes * t * character.scale;
    let mut q = vec![0.0; character.model.nv()];
    let mut by_joint: BTreeMap<usize, f64> = BTreeMap::new();
    for (j, &ch) in character.channel.iter().enumerate().skip(3) {
        let v = values.get(ch).ok_or_else(|| {
            Error::new(
                &character.model.provenance.source,
                format!("frame {frame}"),
                format!("channel {ch} missing"),
            )
        })?;
        by_joint.insert(j, v.to_radians());
    }
    q[0] = p.x;
    q[1] = p.y;
    q[2] = p.z;
    for (j, v) in by_joint {
        q[j] = v;
    }
    Ok(q)
}
