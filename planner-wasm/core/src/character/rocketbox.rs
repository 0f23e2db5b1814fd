//! The Rocketbox male character of the ITOMP benchmarks, built from `rocketbox_male.urdf`.
//!
//! What is kept from the URDF: the skeleton geometry (joint origins), the joint axes, the
//! end-effector frames and their contact points. What is replaced: masses and inertias (the
//! URDF's are implausible: 60.0 kg in total, with a 20 kg torso box and 0.25 kg hands) by de Leva (1996) segments for
//! the chosen body mass, and the joint limits (all body joints are `continuous`, whose limits ROS
//! tools ignore, and the poses violate them) by human range of motion
//! ([`crate::character::joint_limits`]).
//!
//! Joints: the floating base is `base_prismatic_joint_x/y/z` (the first has origin z = 1.21, so
//! q = 0 puts the pelvis at 1.21 m with the soles on z = 0) and `base_revolute_joint_x → y → z`.
//! Every `revolute` joint whose range is at most 0.002 rad (the `*_endeffector_joint` and
//! `*_cp_N_joint`, range 0 or ±0.001) and every `fixed` joint becomes a frame on its parent's
//! body. The two `upper_*_specula_joint` (continuous, limits [0, 0], 0 in every pose file) are
//! kept as shoulder-girdle joints by default ([`RocketboxOptions::keep_specula`]): that gives the
//! 42 DOF of the pose files and of the paper's URDF character; they get a ±15° girdle range. With
//! `keep_specula = false` they become frames and the model has 40 DOF.
//!
//! Frames (x right, y forward, z up, every joint frame world-aligned at q = 0).
//! End-effectors: `left_foot`, `right_foot` on `*_foot_endeffector_link` (cp 1..4 at (±0.08,
//! 0.27) and (±0.08, −0.08) in its z = 0 plane, the sole), `left_hand`, `right_hand` on
//! `*_hand_endeffector_link` (cp at (±0.06, 0.14), (±0.06, −0.05)). The patch normal is (0, 0, −1)
//! in the patch frame for all four: down for the feet, and medial for the hands (the hand patch
//! frame sits 15 mm medial of the hand axis, so the palm faces the body at q = 0; inferred from
//! the geometry, the URDF does not say).

use glam::{DAffine3, DQuat, DVec3, EulerRot};

use super::assemble::{chain_to, check_model, dress, forward_kinematics, BodyOptions, Landmarks};
use super::humanoid::{map_humanoid, segment_of, Bone, Segment};
use crate::error::{Error, Result};
use crate::io::urdf::{parse_urdf, UrdfJointType};
use crate::model::{
    EndEffector, Frame, Inertia, Joint, JointKind, JointLimits, Limb, Model, Provenance,
};

/// The 60 column names of the ITOMP pose files, in their HIERARCHY order.
pub const ROCKETBOX_POSE_COLUMNS: [&str; 60] = [
    "base_prismatic_joint_x",
    "base_prismatic_joint_y",
    "base_prismatic_joint_z",
    "base_revolute_joint_z",
    "base_revolute_joint_y",
    "base_revolute_joint_x",
    "torso_z_joint",
    "torso_y_joint",
    "torso_x_joint",
    "head_z_joint",
    "head_y_joint",
    "head_x_joint",
    "upper_left_specula_joint",
    "upper_left_arm_z_joint",
    "upper_left_arm_y_joint",
    "upper_left_arm_x_joint",
    "lower_left_arm_joint",
    "left_hand_z_joint",
    "left_hand_y_joint",
    "left_hand_x_joint",
    "left_hand_endeffector_joint",
    "left_hand_cp_1_joint",
    "left_hand_cp_2_joint",
    "left_hand_cp_3_joint",
    "left_hand_cp_4_joint",
    "upper_right_specula_joint",
    "upper_right_arm_z_joint",
    "upper_right_arm_y_joint",
    "upper_right_arm_x_joint",
    "lower_right_arm_joint",
    "right_hand_z_joint",
    "right_hand_y_joint",
    "right_hand_x_joint",
    "right_hand_endeffector_joint",
    "right_hand_cp_1_joint",
    "right_hand_cp_2_joint",
    "right_hand_cp_3_joint",
    "right_hand_cp_4_joint",
    "upper_left_leg_z_joint",
    "upper_left_leg_y_joint",
    "upper_left_leg_x_joint",
    "lower_left_leg_joint",
    "left_foot_z_joint",
    "left_foot_y_joint",
    "left_foot_x_joint",
    "left_foot_cp_1_joint",
    "left_foot_cp_2_joint",
    "left_foot_cp_3_joint",
    "left_foot_cp_4_joint",
    "upper_right_leg_z_joint",
    "upper_right_leg_y_joint",
    "upper_right_leg_x_joint",
    "lower_right_leg_joint",
    "right_foot_z_joint",
    "right_foot_y_joint",
    "right_foot_x_joint",
    "right_foot_cp_1_joint",
    "right_foot_cp_2_joint",
    "right_foot_cp_3_joint",
    "right_foot_cp_4_joint",
];

/// Options of [`build_rocketbox`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RocketboxOptions {
    /// Body mass and de Leva table.
    pub body: BodyOptions,
    /// Keep the two `upper_*_specula_joint` as joints (42 DOF, default) or make them frames (40).
    pub keep_specula: bool,
    /// Stature (m) the capsule radii are computed for. The URDF skeleton measures 2.29 m from sole
    /// to `head_endeffector_link` with a 0.97 m hip-to-neck trunk, so radii for its own height
    /// would make the thighs (hip joints 0.20 m apart) overlap; default 1.75 m.
    pub capsule_stature: f64,
}

impl Default for RocketboxOptions {
    fn default() -> Self {
        RocketboxOptions {
            body: BodyOptions::default(),
            keep_specula: true,
            capsule_stature: 1.75,
        }
    }
}

/// Builds the Poise model of `rocketbox_male.urdf` (`text`; `file` names it in errors).
/// DOF: 42 with the default options, 40 without the specula joints.
pub fn build_rocketbox(text: &str, file: &str, opts: &RocketboxOptions) -> Result<Model> {
    let urdf = parse_urdf(text, file)?;
    let order = urdf.topological_joints();
    // Carrier of each link: (model joint or None = world, link pose in that joint's frame).
    let mut carrier: Vec<Option<(Option<usize>, DAffine3)>> = vec![None; urdf.links.len()];
    carrier[urdf.root] = Some((None, DAffine3::IDENTITY));
    let mut joints: Vec<Joint> = Vec::new();
    let mut frames: Vec<Frame> = Vec::new();
    let notes = Vec::new();
    for &ji in &order {
        let uj = &urdf.joints[ji];
        let loc = format!("joint '{}' (line {})", uj.name, uj.line);
        let (pc, pose) = carrier[uj.parent]
            .ok_or_else(|| Error::new(file, &loc, "parent link is not connected to the root"))?;
        let range = uj.limit.and_then(|l| Some(l.upper? - l.lower?));
        let is_specula = uj.name.contains("specula");
        let movable = match uj.kind {
            UrdfJointType::Fixed => false,
            UrdfJointType::Floating => {
                return Err(Error::new(
                    file,
                    &loc,
                    "floating joints are not supported; the root is the base_* chain",
                ))
            }
            UrdfJointType::Revolute | UrdfJointType::Prismatic => range.is_none_or(|r| r > 0.002),
            UrdfJointType::Continuous => !is_specula || opts.keep_specula,
        };
        if movable {
            let kind = if uj.kind == UrdfJointType::Prismatic {
                JointKind::Prismatic
            } else {
                JointKind::Revolute
            };
            joints.push(Joint {
                name: uj.name.clone(),
                parent: pc,
                placement: pose * uj.origin,
                kind,
                axis: uj.axis,
                limits: JointLimits::UNBOUNDED,
                body: Inertia::ZERO,
                actuated: true,
            });
            let j = joints.len() - 1;
            carrier[uj.child] = Some((Some(j), DAffine3::IDENTITY));
        } else {
            carrier[uj.child] = Some((pc, pose * uj.origin));
        }
        let (cj, cpose) = carrier[uj.child].unwrap_or((None, DAffine3::IDENTITY));
        let Some(cj) = cj else {
            return Err(Error::new(
                file,
                &loc,
                "a fixed joint attached to the world is not supported",
            ));
        };
        frames.push(Frame {
            name: urdf.links[uj.child].name.clone(),
            joint: cj,
            placement: cpose,
        });
    }
    let need_in = |joints: &[Joint], name: &str| {
        joints.iter().position(|j| j.name == name).ok_or_else(|| {
            Error::new(
                file,
                format!("joint '{name}'"),
                "missing: not the Rocketbox ITOMP character",
            )
        })
    };
    let base = [
        "base_prismatic_joint_x",
        "base_prismatic_joint_y",
        "base_prismatic_joint_z",
        "base_revolute_joint_x",
        "base_revolute_joint_y",
        "base_revolute_joint_z",
    ];
    let mut base_idx = [0usize; 6];
    for (k, n) in base.iter().enumerate() {
        base_idx[k] = need_in(&joints, n)?;
        if base_idx[k] != k {
            return Err(Error::new(
                file,
                format!("joint '{n}'"),
                "the floating base must be the first six joints",
            ));
        }
    }
    let labels: Vec<Option<Segment>> = joints
        .iter()
        .enumerate()
        .map(|(i, j)| {
            if i < 6 {
                Some(Segment::Pelvis)
            } else {
                segment_of(&j.name)
            }
        })
        .collect();
    let bones: Vec<Bone> = std::iter::once(Bone {
        name: "pelvis_link".into(),
        parent: None,
    })
    .chain(joints.iter().skip(6).map(|j| Bone {
        name: j.name.clone(),
        parent: Some(j.parent.map_or(0, |p| p.saturating_sub(5))),
    }))
    .collect();
    let map = map_humanoid(file, &bones)?;
    let mut model = Model::with_floating_base(
        if urdf.name.is_empty() {
            "rocketbox_male".into()
        } else {
            urdf.name.clone()
        },
        joints,
        frames,
        Provenance {
            source: file.to_string(),
            notes,
        },
    );
    let world = forward_kinematics(&model.joints, &[]);
    let need = |name: &str| need_in(&model.joints, name);
    let frame_world = |name: &str| -> Result<DAffine3> {
        let f = model
            .frame_index(name)
            .ok_or_else(|| Error::new(file, format!("link '{name}'"), "missing"))?;
        let f = &model.frames[f];
        Ok(world[f.joint] * f.placement)
    };
    let jw = |name: &str| -> Result<DVec3> { Ok(world[need(name)?].translation) };
    let cp = |ee: &str, k: usize| -> Result<DVec3> {
        let name = format!("{ee}_cp_{k}_link");
        Ok(frame_world(&name)?.translation)
    };
    let mut lm_legs = [[DVec3::ZERO; 5]; 2];
    let mut arm = [[DVec3::ZERO; 4]; 2];
    for (s, side) in ["left", "right"].iter().enumerate() {
        let f = format!("{side}_foot");
        lm_legs[s] = [
            jw(&format!("upper_{side}_leg_z_joint"))?,
            jw(&format!("lower_{side}_leg_joint"))?,
            jw(&format!("{side}_foot_z_joint"))?,
            (cp(&f, 3)? + cp(&f, 4)?) * 0.5,
            (cp(&f, 1)? + cp(&f, 2)?) * 0.5,
        ];
        let h = format!("{side}_hand");
        let wrist = jw(&format!("{side}_hand_z_joint"))?;
        let tip = (cp(&h, 1)? + cp(&h, 2)?) * 0.5;
        arm[s] = [
            jw(&format!("upper_{side}_arm_z_joint"))?,
            jw(&format!("lower_{side}_arm_joint"))?,
            wrist,
            wrist.lerp(tip, 0.5),
        ];
    }
    let (right, forward, up) = Landmarks::axes_from_hips(lm_legs[0][0], lm_legs[1][0]);
    let lm = Landmarks {
        hip: [lm_legs[0][0], lm_legs[1][0]],
        knee: [lm_legs[0][1], lm_legs[1][1]],
        ankle: [lm_legs[0][2], lm_legs[1][2]],
        heel: [lm_legs[0][3], lm_legs[1][3]],
        toe_tip: [lm_legs[0][4], lm_legs[1][4]],
        arm: Some(arm),
        cerv: jw("head_z_joint")?,
        vertex: frame_world("head_endeffector_link")?.translation,
        right,
        forward,
        up,
    };
    let cap_scale = opts.capsule_stature / lm.stature();
    dress(&mut model, &labels, &lm, &opts.body).map_err(|m| Error::new(file, "skeleton", m))?;
    if cap_scale.is_finite() && cap_scale > 0.0 {
        for c in &mut model.capsules {
            c.radius *= cap_scale;
        }
    }
    // End-effectors from the URDF patches.
    for (limb, ee) in [
        (Limb::LeftFoot, "left_foot"),
        (Limb::RightFoot, "right_foot"),
        (Limb::LeftHand, "left_hand"),
        (Limb::RightHand, "right_hand"),
    ] {
        let link = format!("{ee}_endeffector_link");
        let fi = model.frame_index(&link).ok_or_else(|| {
            Error::new(file, format!("link '{link}'"), "missing end-effector link")
        })?;
        let patch_inv = model.frames[fi].placement.inverse();
        let mut pts = Vec::new();
        for k in 1..=4 {
            let name = format!("{ee}_cp_{k}_link");
            let ci = model.frame_index(&name).ok_or_else(|| {
                Error::new(file, format!("link '{name}'"), "missing contact point")
            })?;
            if model.frames[ci].joint != model.frames[fi].joint {
                return Err(Error::new(
                    file,
                    format!("link '{name}'"),
                    "contact point is not on the end-effector's body",
                ));
            }
            let p = (patch_inv * model.frames[ci].placement).translation;
            if p.z.abs() > 1e-9 {
                return Err(Error::new(
                    file,
                    format!("link '{name}'"),
                    format!(
                        "contact point is not in the z = 0 plane of {link} (z = {})",
                        p.z
                    ),
                ));
            }
            pts.push(p);
        }
        let chain = chain_to(&model, model.frames[fi].joint);
        model.end_effectors.push(EndEffector {
            name: ee.to_string(),
            limb,
            frame: fi,
            contact_points: pts,
            normal: DVec3::new(0.0, 0.0, -1.0),
            chain,
        });
    }
    let dof = model.nv();
    model.provenance.notes.push(format!(
        "{dof} DOF: 6 floating base + {} body joints; zero-range revolute and fixed joints became frames; specula joints {}",
        dof - 6,
        if opts.keep_specula { "kept (shoulder girdle, ±15°)" } else { "made frames" }
    ));
    model.provenance.notes.push(format!(
        "URDF masses replaced: they summed to {:.2} kg",
        urdf.links
            .iter()
            .filter_map(|l| l.inertial.map(|i| i.mass))
            .sum::<f64>()
    ));
    model.provenance.notes.extend(
        map.report_lines()
            .into_iter()
            .filter(|l| l.starts_with("optional")),
    );
    check_model(&model).map_err(|m| Error::new(file, "model", m))?;
    Ok(model)
}

/// For each of the 60 pose-file columns ([`ROCKETBOX_POSE_COLUMNS`]), the model joint it sets, or
/// `None` for a column that became a frame (it must be 0). The three root rotation columns map to
/// the joints of the same name, but their values must not be copied by name: see [`pose_to_q`].
pub fn rocketbox_column_map(model: &Model) -> Vec<Option<usize>> {
    ROCKETBOX_POSE_COLUMNS
        .iter()
        .map(|c| model.joint_index(c))
        .collect()
}

/// The Poise configuration (length `model.nv()`) of one pose line of the ITOMP files, given the
/// columns in [`ROCKETBOX_POSE_COLUMNS`] order, with the convention measured in
/// `shared/notes/itomp-data.md`: `base_prismatic_joint_z` = file z − 1.21 (the first base
/// joint's origin height, read from the model), so the pelvis is at the file xyz; the root
/// rotation is R = Rz(c_z)·Ry(c_x)·Rx(−c_y) from the columns named base_revolute_joint_x/y/z,
/// decomposed into the model's Rx·Ry·Rz chain; other columns by name. Errors when a column that
/// became a frame holds a value other than 0 (beyond 1e-9) or the line has the wrong length.
pub fn pose_to_q(model: &Model, values: &[f64], source: &str, pose: usize) -> Result<Vec<f64>> {
    let loc = format!("pose {pose}");
    if values.len() != ROCKETBOX_POSE_COLUMNS.len() {
        return Err(Error::new(
            source,
            loc,
            format!(
                "{} values, expected {}",
                values.len(),
                ROCKETBOX_POSE_COLUMNS.len()
            ),
        ));
    }
    let map = rocketbox_column_map(model);
    let mut q = vec![0.0; model.nv()];
    for (c, (name, j)) in ROCKETBOX_POSE_COLUMNS.iter().zip(&map).enumerate() {
        match j {
            Some(j) if *j >= 6 => q[*j] = values[c],
            Some(_) => {}
            None if values[c].abs() > 1e-9 => {
                return Err(Error::new(
                    source,
                    &loc,
                    format!(
                        "column '{name}' is fixed in the model but holds {}",
                        values[c]
                    ),
                ))
            }
            None => {}
        }
    }
    let z0 = model.joints[model.root.translation[0]]
        .placement
        .translation
        .z;
    q[model.root.translation[0]] = values[0];
    q[model.root.translation[1]] = values[1];
    q[model.root.translation[2]] = values[2] - z0;
    let (cz, cy, cx) = (values[3], values[4], values[5]);
    let r = DQuat::from_rotation_z(cz) * DQuat::from_rotation_y(cx) * DQuat::from_rotation_x(-cy);
    let (a, b, c) = r.to_euler(EulerRot::XYZ);
    q[model.root.rotation[0]] = a;
    q[model.root.rotation[1]] = b;
    q[model.root.rotation[2]] = c;
    Ok(q)
}
