//! The humanoid segment map: which bone of a rig is which body segment.
//!
//! [`map_humanoid`] recognises, without configuration, the bone names of
//! - Mixamo (`mixamorig:Hips`, `mixamorig:Spine1`, `mixamorig:LeftUpLeg`, `mixamorig:LeftArm`...),
//! - VRM humanoid (`hips`, `spine`, `chest`, `upperChest`, `leftUpperLeg`, `leftLowerArm`...),
//! - CMU / Biovision BVH in the MotionBuilder style (`Hips`, `LHipJoint`, `LeftUpLeg`, `LeftLeg`,
//!   `LowerBack`, `Spine1`, `Neck1`, `LeftShoulder`, `LeftArm`, `LeftForeArm`...) and in the
//!   3dsMax style (`LeftHip`, `LeftKnee`, `LeftAnkle`, `LeftToe`, `lowerback`, `Chest2`,
//!   `lowerneck`, `LeftCollar`, `LeftShoulder` = upper arm, `LeftElbow`, `LeftWrist`, `lhand`...),
//! - the Rocketbox / ITOMP URDF (`pelvis_link`, `torso_z_joint`, `upper_left_leg_z_joint`,
//!   `lower_left_arm_joint`, `upper_left_specula_joint`...),
//! - Cesium's RiggedFigure (`torso_joint_1..3`, `neck_joint_1..2`, `arm_joint_L_1..3`,
//!   `leg_joint_L_1..5`) and Quaternius' RobotExpressive (`Hips`, `Abdomen`, `Torso`,
//!   `UpperLeg.L`, `LowerArm.L`, `Palm2.L`...).
//!
//! A bone names the *proximal* joint of its segment (`LeftUpLeg` sits at the hip and moves the
//! thigh). When several bones map to one segment (`LowerBack` and `Spine` both to
//! [`Segment::Spine`]), the primary one is the best-ranked, then the one nearest the root; the
//! others are reported as secondary.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::anthropometry::SegmentKind;
use crate::error::{Error, Result};

/// Body side.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Side {
    Left,
    Right,
    Center,
}

/// A body segment of the humanoid template. The bone of a segment is its proximal joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Segment {
    Pelvis,
    /// Lower spine / abdomen.
    Spine,
    /// Upper spine / thorax.
    Chest,
    Neck,
    Head,
    LeftClavicle,
    RightClavicle,
    LeftUpperArm,
    RightUpperArm,
    LeftForearm,
    RightForearm,
    LeftHand,
    RightHand,
    LeftFingers,
    RightFingers,
    LeftThigh,
    RightThigh,
    LeftShank,
    RightShank,
    LeftFoot,
    RightFoot,
    LeftToe,
    RightToe,
}

impl Segment {
    /// All segments in template (topological) order.
    pub const ALL: [Segment; 23] = [
        Segment::Pelvis,
        Segment::Spine,
        Segment::Chest,
        Segment::Neck,
        Segment::Head,
        Segment::LeftClavicle,
        Segment::RightClavicle,
        Segment::LeftUpperArm,
        Segment::RightUpperArm,
        Segment::LeftForearm,
        Segment::RightForearm,
        Segment::LeftHand,
        Segment::RightHand,
        Segment::LeftFingers,
        Segment::RightFingers,
        Segment::LeftThigh,
        Segment::RightThigh,
        Segment::LeftShank,
        Segment::RightShank,
        Segment::LeftFoot,
        Segment::RightFoot,
        Segment::LeftToe,
        Segment::RightToe,
    ];

    /// Segments a rig must have to be built as a humanoid (plus one of Spine or Chest).
    pub const REQUIRED: [Segment; 7] = [
        Segment::Pelvis,
        Segment::LeftThigh,
        Segment::RightThigh,
        Segment::LeftShank,
        Segment::RightShank,
        Segment::LeftFoot,
        Segment::RightFoot,
    ];

    /// Body side of the segment.
    pub fn side(self) -> Side {
        use Segment::*;
        match self {
            LeftClavicle | LeftUpperArm | LeftForearm | LeftHand | LeftFingers | LeftThigh
            | LeftShank | LeftFoot | LeftToe => Side::Left,
            RightClavicle | RightUpperArm | RightForearm | RightHand | RightFingers
            | RightThigh | RightShank | RightFoot | RightToe => Side::Right,
            _ => Side::Center,
        }
    }

    /// The template parent segment (the nearest one present should be used).
    pub fn parent(self) -> Option<Segment> {
        use Segment::*;
        Some(match self {
            Pelvis => return None,
            Spine => Pelvis,
            Chest => Spine,
            Neck => Chest,
            Head => Neck,
            LeftClavicle | RightClavicle => Chest,
            LeftUpperArm => LeftClavicle,
            RightUpperArm => RightClavicle,
            LeftForearm => LeftUpperArm,
            RightForearm => RightUpperArm,
            LeftHand => LeftForearm,
            RightHand => RightForearm,
            LeftFingers => LeftHand,
            RightFingers => RightHand,
            LeftThigh | RightThigh => Pelvis,
            LeftShank => LeftThigh,
            RightShank => RightThigh,
            LeftFoot => LeftShank,
            RightFoot => RightShank,
            LeftToe => LeftFoot,
            RightToe => RightFoot,
        })
    }

    /// The de Leva segment whose limb row applies (trunk and fingers/clavicles have none here).
    pub fn limb_kind(self) -> Option<SegmentKind> {
        use Segment::*;
        Some(match self {
            LeftUpperArm | RightUpperArm => SegmentKind::UpperArm,
            LeftForearm | RightForearm => SegmentKind::Forearm,
            LeftHand | RightHand => SegmentKind::Hand,
            LeftThigh | RightThigh => SegmentKind::Thigh,
            LeftShank | RightShank => SegmentKind::Shank,
            LeftFoot | RightFoot => SegmentKind::Foot,
            _ => return None,
        })
    }

    /// snake_case name, e.g. "left_thigh".
    pub fn name(self) -> &'static str {
        use Segment::*;
        match self {
            Pelvis => "pelvis",
            Spine => "spine",
            Chest => "chest",
            Neck => "neck",
            Head => "head",
            LeftClavicle => "left_clavicle",
            RightClavicle => "right_clavicle",
            LeftUpperArm => "left_upper_arm",
            RightUpperArm => "right_upper_arm",
            LeftForearm => "left_forearm",
            RightForearm => "right_forearm",
            LeftHand => "left_hand",
            RightHand => "right_hand",
            LeftFingers => "left_fingers",
            RightFingers => "right_fingers",
            LeftThigh => "left_thigh",
            RightThigh => "right_thigh",
            LeftShank => "left_shank",
            RightShank => "right_shank",
            LeftFoot => "left_foot",
            RightFoot => "right_foot",
            LeftToe => "left_toe",
            RightToe => "right_toe",
        }
    }

    fn sided(kind: Kind, side: Side) -> Option<Segment> {
        use Segment::*;
        let (l, r, c) = match kind {
            Kind::Pelvis => (None, None, Some(Pelvis)),
            Kind::Spine => (None, None, Some(Spine)),
            Kind::Chest => (None, None, Some(Chest)),
            Kind::Neck => (None, None, Some(Neck)),
            Kind::Head => (None, None, Some(Head)),
            Kind::Clavicle => (Some(LeftClavicle), Some(RightClavicle), None),
            Kind::UpperArm => (Some(LeftUpperArm), Some(RightUpperArm), None),
            Kind::Forearm => (Some(LeftForearm), Some(RightForearm), None),
            Kind::Hand => (Some(LeftHand), Some(RightHand), None),
            Kind::Fingers => (Some(LeftFingers), Some(RightFingers), None),
            Kind::Thigh => (Some(LeftThigh), Some(RightThigh), None),
            Kind::Shank => (Some(LeftShank), Some(RightShank), None),
            Kind::Foot => (Some(LeftFoot), Some(RightFoot), None),
            Kind::Toe => (Some(LeftToe), Some(RightToe), None),
        };
        match side {
            Side::Left => l,
            Side::Right => r,
            Side::Center => c,
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Kind {
    Pelvis,
    Spine,
    Chest,
    Neck,
    Head,
    Clavicle,
    UpperArm,
    Forearm,
    Hand,
    Fingers,
    Thigh,
    Shank,
    Foot,
    Toe,
}

/// Side and side-less core of a bone name: `mixamorig:LeftUpLeg` → (Left, "upleg"),
/// `UpperLeg.L` → (Left, "upperleg"), `leg_joint_L_1` → (Left, "legjoint1"),
/// `LHipJoint` → (Left, "hipjoint"), `upper_left_leg_z_joint` → (Left, "upperleg").
pub fn split_side(name: &str) -> (Side, String) {
    let base = name.rsplit([':', '|']).next().unwrap_or(name);
    let base = base
        .strip_prefix("mixamorig")
        .map(|s| s.trim_start_matches(|c: char| c.is_ascii_digit() || c == '_'))
        .unwrap_or(base);
    let mut lower = base.to_ascii_lowercase();
    // URDF joint/link suffixes: _joint, _link, then one axis letter.
    for suf in ["_joint", "_link"] {
        if let Some(s) = lower.strip_suffix(suf) {
            lower = s.to_string();
        }
    }
    for suf in ["_x", "_y", "_z"] {
        if let Some(s) = lower.strip_suffix(suf) {
            lower = s.to_string();
            break;
        }
    }
    let mut side = Side::Center;
    if let Some(p) = lower.find("left") {
        side = Side::Left;
        lower.replace_range(p..p + 4, "");
    } else if let Some(p) = lower.find("right") {
        side = Side::Right;
        lower.replace_range(p..p + 5, "");
    } else {
        // Tokens "l"/"r" between separators: "UpperLeg.L", "leg_joint_L_1", "l_hand".
        let tokens: Vec<&str> = lower.split(['.', '_', ' ', '-']).collect();
        if tokens.len() > 1 {
            if let Some(i) = tokens.iter().position(|t| *t == "l" || *t == "r") {
                side = if tokens[i] == "l" {
                    Side::Left
                } else {
                    Side::Right
                };
                let rest: Vec<&str> = tokens
                    .iter()
                    .enumerate()
                    .filter(|(k, _)| *k != i)
                    .map(|(_, t)| *t)
                    .collect();
                lower = rest.join("_");
            }
        }
        if side == Side::Center {
            // CMU style capital prefix: "LHipJoint", "RThumb", and lowercase "lhand", "rhand".
            let b: Vec<char> = base.chars().collect();
            if b.len() > 2 && (b[0] == 'L' || b[0] == 'R') && b[1].is_ascii_uppercase() {
                side = if b[0] == 'L' { Side::Left } else { Side::Right };
                lower = lower[1..].to_string();
            } else if lower == "lhand" || lower == "rhand" {
                side = if lower.starts_with('l') {
                    Side::Left
                } else {
                    Side::Right
                };
                lower = "fingerbase".to_string();
            }
        }
    }
    let core: String = lower
        .chars()
        .filter(|c| c.is_ascii_alphanumeric())
        .collect();
    (side, core)
}

/// (kind, rank): rank 0 is preferred over rank 1 when several bones map to one segment.
fn classify(core: &str, side: Side, collar_style: bool) -> Option<(Kind, u8)> {
    use Kind::*;
    let sided = side != Side::Center;
    let k = match core {
        "hips" | "pelvis" | "torsojoint1" => (Pelvis, 0),
        "spine" | "lowerback" | "abdomen" | "torsojoint2" | "spine01" => (Spine, 0),
        "spine1" | "chest" | "upperchest" | "torso" | "torsojoint3" | "thorax" | "spine02" => {
            (Chest, 0)
        }
        "spine2" | "chest2" | "spine03" => (Chest, 1),
        "neck" | "lowerneck" | "neckjoint1" => (Neck, 0),
        "neck1" | "upperneck" => (Neck, 1),
        "head" | "neckjoint2" => (Head, 0),
        "collar" | "clavicle" | "specula" | "upperspecula" | "upperarmspecula" if sided => {
            (Clavicle, 0)
        }
        "shoulder" if sided && collar_style => (UpperArm, 0),
        "shoulder" if sided => (Clavicle, 0),
        "arm" | "upperarm" | "armjoint1" if sided => (UpperArm, 0),
        "forearm" | "lowerarm" | "elbow" | "armjoint2" if sided => (Forearm, 0),
        "hand" | "wrist" | "armjoint3" | "palm2" if sided => (Hand, 0),
        "palm1" | "palm3" if sided => (Hand, 1),
        "fingerbase" | "fingers" | "thumb" | "thumb1" | "thumb2" | "handindex1" | "index"
        | "index1" | "index2" | "middle1" | "middle2" | "ring1" | "ring2" | "pinky1" | "pinky2"
            if sided =>
        {
            (Fingers, 0)
        }
        "upleg" | "upperleg" | "hip" | "thigh" | "legjoint1" if sided => (Thigh, 0),
        "leg" | "lowerleg" | "knee" | "shin" | "calf" | "legjoint2" if sided => (Shank, 0),
        "foot" | "ankle" | "legjoint3" if sided => (Foot, 0),
        "toebase" | "toe" | "toes" | "legjoint5" | "legjoint4" if sided => (Toe, 0),
        _ => return None,
    };
    Some(k)
}

/// The segment a single bone name denotes, by the same rules as [`map_humanoid`] (with the
/// MotionBuilder/Mixamo meaning of "Shoulder" = clavicle).
pub fn segment_of(name: &str) -> Option<Segment> {
    let (side, core) = split_side(name);
    classify(&core, side, false).and_then(|(k, _)| Segment::sided(k, side))
}

/// A bone as the mapper sees it: its name and its parent bone.
#[derive(Clone, Debug)]
pub struct Bone {
    /// Bone (or URDF joint, glTF node) name.
    pub name: String,
    /// Index of the parent bone in the same list, `None` for a root.
    pub parent: Option<usize>,
}

/// What one bone was mapped to.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoneMapping {
    /// Index in the bone list given to [`map_humanoid`].
    pub bone: usize,
    /// Bone name.
    pub name: String,
    /// The segment it names, if recognised.
    pub segment: Option<Segment>,
    /// True when it is the segment's primary bone (the joint the builder creates).
    pub primary: bool,
}

/// The mapping report of a rig.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HumanoidMap {
    /// One entry per bone, in the given order.
    pub bones: Vec<BoneMapping>,
    /// Primary bone index of each segment found.
    pub segments: BTreeMap<Segment, usize>,
    /// Optional segments not found (arms, hands, neck, head, clavicles, toes, fingers).
    pub missing_optional: Vec<Segment>,
}

impl HumanoidMap {
    /// Primary bone of `segment`.
    pub fn bone(&self, segment: Segment) -> Option<usize> {
        self.segments.get(&segment).copied()
    }

    /// Human-readable lines: "LeftUpLeg -> left_thigh", "Bone -> (not mapped)".
    pub fn report_lines(&self) -> Vec<String> {
        let mut v: Vec<String> = self
            .bones
            .iter()
            .map(|b| match b.segment {
                Some(s) if b.primary => format!("{} -> {}", b.name, s.name()),
                Some(s) => format!(
                    "{} -> {} (secondary, follows the primary bone)",
                    b.name,
                    s.name()
                ),
                None => format!("{} -> (not mapped)", b.name),
            })
            .collect();
        if !self.missing_optional.is_empty() {
            let names: Vec<&str> = self.missing_optional.iter().map(|s| s.name()).collect();
            v.push(format!("optional segments not found: {}", names.join(", ")));
        }
        v
    }
}

/// Maps the bones of a rig to humanoid segments. `source` is the file name for errors.
///
/// Errors when a required segment (pelvis, both thighs, shanks and feet, and one of spine or
/// chest) has no bone; the message lists every missing one.
pub fn map_humanoid(source: &str, bones: &[Bone]) -> Result<HumanoidMap> {
    let depth = |mut i: usize| {
        let mut d = 0;
        while let Some(p) = bones[i].parent {
            i = p;
            d += 1;
            if d > bones.len() {
                break;
            }
        }
        d
    };
    let parts: Vec<(Side, String)> = bones.iter().map(|b| split_side(&b.name)).collect();
    let collar_style = parts
        .iter()
        .any(|(s, c)| *s != Side::Center && c == "collar");
    let mut best: BTreeMap<Segment, (u8, usize, usize)> = BTreeMap::new();
    let mut seg_of: Vec<Option<Segment>> = vec![None; bones.len()];
    for (i, (side, core)) in parts.iter().enumerate() {
        let Some((kind, rank)) = classify(core, *side, collar_style) else {
            continue;
        };
        let Some(seg) = Segment::sided(kind, *side) else {
            continue;
        };
        seg_of[i] = Some(seg);
        let key = (rank, depth(i), i);
        match best.get(&seg) {
            Some(k) if *k <= key => {}
            _ => {
                best.insert(seg, key);
            }
        }
    }
    let segments: BTreeMap<Segment, usize> = best.iter().map(|(s, k)| (*s, k.2)).collect();
    let mut missing: Vec<&str> = Segment::REQUIRED
        .iter()
        .filter(|s| !segments.contains_key(s))
        .map(|s| s.name())
        .collect();
    if !segments.contains_key(&Segment::Spine) && !segments.contains_key(&Segment::Chest) {
        missing.push("spine or chest");
    }
    if !missing.is_empty() {
        return Err(Error::new(
            source,
            "skeleton",
            format!(
                "not a humanoid rig: no bone found for {} (bones: {})",
                missing.join(", "),
                bones
                    .iter()
                    .take(40)
                    .map(|b| b.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ));
    }
    let missing_optional = Segment::ALL
        .iter()
        .filter(|s| !segments.contains_key(s) && !Segment::REQUIRED.contains(s))
        .copied()
        .collect();
    let mapped = bones
        .iter()
        .enumerate()
        .map(|(i, b)| BoneMapping {
            bone: i,
            name: b.name.clone(),
            segment: seg_of[i],
            primary: seg_of[i].is_some_and(|s| segments.get(&s) == Some(&i)),
        })
        .collect();
    Ok(HumanoidMap {
        bones: mapped,
        segments,
        missing_optional,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chain(names: &[&str]) -> Vec<Bone> {
        names
            .iter()
            .map(|n| Bone {
                name: n.to_string(),
                parent: None,
            })
            .collect()
    }

    #[test]
    fn naming_styles() {
        let cases: &[(&str, Segment)] = &[
            ("mixamorig:LeftUpLeg", Segment::LeftThigh),
            ("mixamorig:RightForeArm", Segment::RightForearm),
            ("mixamorig:Spine1", Segment::Chest),
            ("leftUpperLeg", Segment::LeftThigh),
            ("rightLowerArm", Segment::RightForearm),
            ("upperChest", Segment::Chest),
            ("LeftToeBase", Segment::LeftToe),
            ("UpperLeg.L", Segment::LeftThigh),
            ("LowerLeg.R", Segment::RightShank),
            ("Palm2.L", Segment::LeftHand),
            ("leg_joint_L_1", Segment::LeftThigh),
            ("arm_joint_R_2", Segment::RightForearm),
            ("upper_left_leg_z_joint", Segment::LeftThigh),
            ("lower_right_arm_joint", Segment::RightForearm),
            ("right_foot_x_joint", Segment::RightFoot),
            ("upper_left_specula_joint", Segment::LeftClavicle),
            ("torso_z_joint", Segment::Chest),
            ("LThumb", Segment::LeftFingers),
            ("lowerback", Segment::Spine),
        ];
        for (n, s) in cases {
            let (side, core) = split_side(n);
            let got = classify(&core, side, false).and_then(|(k, _)| Segment::sided(k, side));
            assert_eq!(got, Some(*s), "{n} -> {side:?} {core}");
        }
        // 3dsMax CMU style: LeftShoulder is the upper arm when LeftCollar exists.
        let m = map_humanoid(
            "t",
            &chain(&[
                "Hips",
                "LeftHip",
                "LeftKnee",
                "LeftAnkle",
                "RightHip",
                "RightKnee",
                "RightAnkle",
                "Chest",
                "LeftCollar",
                "LeftShoulder",
            ]),
        )
        .unwrap();
        assert_eq!(m.bone(Segment::LeftUpperArm), Some(9));
        assert_eq!(m.bone(Segment::LeftClavicle), Some(8));
    }

    #[test]
    fn missing_thighs_is_an_error() {
        let e = map_humanoid(
            "rig.glb",
            &chain(&[
                "Hips",
                "Spine",
                "LeftLeg",
                "RightLeg",
                "LeftFoot",
                "RightFoot",
            ]),
        )
        .unwrap_err();
        assert_eq!(e.source, "rig.glb");
        assert!(
            e.message.contains("left_thigh") && e.message.contains("right_thigh"),
            "{e}"
        );
        assert!(!e.message.contains("left_shank,"), "{e}");
    }
}
