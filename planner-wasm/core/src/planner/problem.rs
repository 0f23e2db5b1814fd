//! What the planner is asked: key poses with their contacts, timing and parameters, and what
//! input repair turns them into.
//!
//! World frame z-up, SI units. A key pose's `q` has the model's nv entries.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::model::Limb;

/// The contact of one limb at a key pose, as the input states it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LimbContact {
    /// Which limb.
    pub limb: Limb,
    /// Whether the limb touches the scene at this pose. `None`: not stated, detect it (the
    /// patch within `RepairSettings::detect_distance` of a surface).
    pub active: Option<bool>,
    /// Where the input puts the centre of the limb's contact patch (world, m), if it says.
    pub stated: Option<DVec3>,
}

/// One input pose p_i.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KeyPose {
    /// Configuration (nv).
    pub q: Vec<f64>,
    /// Per limb; limbs not listed are detected.
    pub contacts: Vec<LimbContact>,
}

/// Where the contact points of one active limb must be at a key pose, after repair.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactTarget {
    /// Which limb.
    pub limb: Limb,
    /// Index into `Model::end_effectors`.
    pub effector: usize,
    /// World targets of the effector's contact points, in `EndEffector::contact_points` order (m).
    pub points: Vec<DVec3>,
    /// Unit surface normal (world), out of the surface into the character.
    pub normal: DVec3,
}

/// A key pose after repair: a configuration whose active contact patches lie flat on their
/// surfaces and whose other body parts do not penetrate the scene (as far as repair could).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RepairedPose {
    /// Configuration (nv), angles unwrapped against the previous pose.
    pub q: Vec<f64>,
    /// Active contacts with their targets.
    pub contacts: Vec<ContactTarget>,
}

/// What repair did to one contact of one pose. Distances in metres.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactRepair {
    /// Which limb.
    pub limb: Limb,
    /// True when the contact was detected rather than stated.
    pub detected: bool,
    /// True when the contact ends up active.
    pub active: bool,
    /// Distance (m) from the stated contact position to the nearest surface (None if not stated).
    pub stated_to_surface_m: Option<f64>,
    /// Distance (m) from the limb's patch centre by forward kinematics to the stated position (or
    /// to the surface when not stated), before repair.
    pub patch_to_target_before_m: f64,
    /// The largest distance (m) of a contact point from its surface target after repair. For a
    /// contact that ends inactive: the patch centre's distance to the nearest surface after
    /// repair (as `patch_to_target_before_m` is for it before; `RepairSettings::search_radius`
    /// when no surface is that near).
    pub patch_to_target_after_m: f64,
    /// How far (m) the target was slid along its surface so that the end of the limb's parent
    /// body clears the scene (`RepairSettings::contact_clearance`); 0 when it was not.
    #[serde(default)]
    pub slid_for_clearance_m: f64,
    /// Why the contact was dropped or changed, if it was.
    pub note: Option<String>,
}

/// What repair did to one pose.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PoseRepair {
    /// Pose index.
    pub pose: usize,
    /// Joints whose angle was shifted by a multiple of 2π: (joint name, shift in rad).
    pub unwrapped: Vec<(String, f64)>,
    /// One entry per limb with an end-effector, in `Limb::ALL` order.
    pub contacts: Vec<ContactRepair>,
    /// Deepest penetration of a non-contact body part into the scene (m), before and after.
    pub penetration_before_m: f64,
    pub penetration_after_m: f64,
    /// Largest change of a joint value by the inverse kinematics (rad or m).
    pub max_joint_change: f64,
    /// Steps the inverse kinematics took (0 when nothing needed moving).
    pub ik_iterations: usize,
    /// What repair could not fix: a contact point left more than the tolerance from its target,
    /// a body part left inside the scene.
    pub warnings: Vec<String>,
}
