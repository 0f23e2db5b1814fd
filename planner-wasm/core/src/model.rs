//! The immutable character model: a kinematic tree of one-degree-of-freedom joints.
//!
//! Conventions (all SI: metres, kilograms, seconds, radians, newtons):
//! - The world frame is z-up; gravity is `Model::gravity` (default (0, 0, -9.81) m/s²).
//! - Every joint has exactly one degree of freedom, so the configuration `q`, the velocity `v`
//!   and the acceleration `a` all have length `Model::nv()` and entry `i` belongs to joint `i`.
//! - The floating base is the first six joints: prismatic x, y, z along the world axes, then
//!   three revolute joints in the order the source format writes them (see `Model::root`). This
//!   is the paper's "6-DOF root"; it keeps `q` and `v` the same size and every derivative plain.
//!   Its one singular orientation (the middle root axis at ±90°) is documented on `RootInfo`.
//! - Joints are stored in topological order: a joint's parent always has a smaller index.
//! - Each joint moves one rigid body (the links fixed to it are merged into it), whose inertia is
//!   expressed in that joint's frame.
//!
//! Pinocchio's split applies: this `Model` is constant; per-thread computation buffers live in
//! `crate::data::Data`, made from a model once and reused.

use glam::{DAffine3, DMat3, DVec3};
use serde::{Deserialize, Serialize};

/// Which kind of motion a joint allows along its `axis`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum JointKind {
    /// Rotation about `axis` by `q` radians.
    Revolute,
    /// Translation along `axis` by `q` metres.
    Prismatic,
}

/// Position, velocity and effort limits of one joint.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointLimits {
    /// Lowest position (rad or m). `-inf` when unbounded (the floating base).
    pub lower: f64,
    /// Highest position (rad or m). `+inf` when unbounded.
    pub upper: f64,
    /// Largest absolute velocity (rad/s or m/s). `+inf` when unbounded.
    pub velocity: f64,
    /// Largest absolute torque (N·m) or force (N). `+inf` when unbounded (the floating base is
    /// unactuated: its "torque" must be supplied by contacts and is not limited here).
    pub effort: f64,
}

impl JointLimits {
    /// No limit at all (used for the floating base).
    pub const UNBOUNDED: JointLimits = JointLimits {
        lower: f64::NEG_INFINITY,
        upper: f64::INFINITY,
        velocity: f64::INFINITY,
        effort: f64::INFINITY,
    };
}

/// One joint and the rigid body it moves.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Joint {
    /// Unique name (the source file's joint name).
    pub name: String,
    /// Index of the parent joint, `None` for a joint attached to the world.
    pub parent: Option<usize>,
    /// Pose of this joint's frame in its parent joint's frame (or the world) at `q = 0`.
    pub placement: DAffine3,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Unit axis of motion in this joint's own frame.
    pub axis: DVec3,
    /// Limits of this joint.
    pub limits: JointLimits,
    /// The rigid body moved by this joint (links fixed to it are merged in).
    pub body: Inertia,
    /// Whether the joint is driven by a muscle/motor (false for the floating base).
    pub actuated: bool,
}

/// Mass properties of a rigid body, in the frame of the joint that moves it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Inertia {
    /// Mass (kg), >= 0. A massless body (mass 0) is allowed for intermediate Euler-chain joints.
    pub mass: f64,
    /// Centre of mass in the joint frame (m).
    pub com: DVec3,
    /// Rotational inertia about the centre of mass, joint-frame axes (kg·m²). Symmetric,
    /// positive semi-definite.
    pub inertia: DMat3,
}

impl Inertia {
    /// A body without mass.
    pub const ZERO: Inertia = Inertia {
        mass: 0.0,
        com: DVec3::ZERO,
        inertia: DMat3::ZERO,
    };

    /// No mass and no rotational inertia (an intermediate joint of an Euler chain): its
    /// spatial inertia, momentum and wrench are zero whatever its motion.
    #[inline]
    pub fn is_zero(&self) -> bool {
        self.mass == 0.0 && self.inertia == DMat3::ZERO
    }

    /// Sum of two bodies expressed in the same frame (parallel-axis theorem).
    pub fn add(&self, other: &Inertia) -> Inertia {
        let mass = self.mass + other.mass;
        if mass <= 0.0 {
            return Inertia::ZERO;
        }
        let com = (self.com * self.mass + other.com * other.mass) / mass;
        let shift = |i: &Inertia| i.inertia + parallel_axis(i.mass, i.com - com);
        Inertia {
            mass,
            com,
            inertia: shift(self) + shift(other),
        }
    }

    /// This body expressed in another frame: `pose` maps this body's frame into the new one.
    pub fn transformed(&self, pose: &DAffine3) -> Inertia {
        let r = pose.matrix3;
        Inertia {
            mass: self.mass,
            com: pose.transform_point3(self.com),
            inertia: r * self.inertia * r.transpose(),
        }
    }
}

/// Inertia of a point mass `m` at offset `d` from the reference point: m (|d|² I − d dᵀ).
pub fn parallel_axis(m: f64, d: DVec3) -> DMat3 {
    let outer = DMat3::from_cols(d * d.x, d * d.y, d * d.z);
    (DMat3::IDENTITY * d.length_squared() - outer) * m
}

/// A named frame fixed to a joint's body: a URDF link, a contact point, an end-effector.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Frame {
    /// Unique name.
    pub name: String,
    /// Index of the joint whose body carries this frame.
    pub joint: usize,
    /// Pose of the frame in that joint's frame.
    pub placement: DAffine3,
}

/// Which limb an end-effector belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Limb {
    LeftFoot,
    RightFoot,
    LeftHand,
    RightHand,
}

impl Limb {
    /// All limbs in the column order of the RB-PRM pose files (left foot, right foot, left hand,
    /// right hand).
    pub const ALL: [Limb; 4] = [
        Limb::LeftFoot,
        Limb::RightFoot,
        Limb::LeftHand,
        Limb::RightHand,
    ];

    /// The limb in plain words, for messages ("left foot").
    pub fn label(self) -> &'static str {
        match self {
            Limb::LeftFoot => "left foot",
            Limb::RightFoot => "right foot",
            Limb::LeftHand => "left hand",
            Limb::RightHand => "right hand",
        }
    }
}

/// A body part that can touch the environment through a planar patch of contact points
/// (the paper's Fig. 2b: four corners of a foot sole).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EndEffector {
    /// Unique name, e.g. "left_foot".
    pub name: String,
    /// Which limb.
    pub limb: Limb,
    /// Index into `Model::frames` of the patch frame; contact points lie in its z = 0 plane.
    pub frame: usize,
    /// Contact points in the patch frame (m). Four for a foot or hand.
    pub contact_points: Vec<DVec3>,
    /// Outward normal of the patch in the patch frame (from the limb towards the surface it
    /// touches; for a foot sole this is "down" when standing). Unit length.
    pub normal: DVec3,
    /// Joints from the root (exclusive of the floating base) to this end-effector, root first:
    /// the chain the collision-free phase moves when this limb has no active contact.
    pub chain: Vec<usize>,
}

/// A capsule (segment swept by a sphere) fixed to a joint's body, used for collision.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Capsule {
    /// Name, usually the segment's ("left_thigh").
    pub name: String,
    /// Index of the joint whose body carries the capsule.
    pub joint: usize,
    /// Segment end points in that joint's frame (m).
    pub a: DVec3,
    pub b: DVec3,
    /// Radius (m), > 0.
    pub radius: f64,
}

/// Extra rigid mass carried by the character (a suitcase, an iron beam).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Payload {
    /// Name, e.g. "suitcase".
    pub name: String,
    /// Index of the joint whose body carries it.
    pub joint: usize,
    /// Its mass properties in that joint's frame.
    pub inertia: Inertia,
    /// Its collision shape, if any, in the joint frame.
    pub capsule: Option<Capsule>,
}

/// How the floating base is encoded in the first six joints.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RootInfo {
    /// Indices of the three prismatic joints (world x, y, z).
    pub translation: [usize; 3],
    /// Indices of the three revolute joints, outermost first. Their axes, read in order, give
    /// the Euler sequence (e.g. x, y, z for the URDF chain Rx·Ry·Rz). The orientation is singular
    /// when the middle angle is ±90°.
    pub rotation: [usize; 3],
    /// The joint whose frame is the root link (the pelvis): the last rotation joint.
    pub root_link: usize,
}

/// Where a character came from, for reports.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Provenance {
    /// Source file name or description.
    pub source: String,
    /// Notes from the builder (mapped bones, replaced values, ...).
    pub notes: Vec<String>,
}

/// An articulated character. Immutable once built; see the module documentation for frames and
/// units.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Model {
    /// Character name.
    pub name: String,
    /// Joints in topological order (parent index < child index).
    pub joints: Vec<Joint>,
    /// Named frames (links, contact points).
    pub frames: Vec<Frame>,
    /// Feet and hands.
    pub end_effectors: Vec<EndEffector>,
    /// Collision capsules of the body.
    pub capsules: Vec<Capsule>,
    /// Pairs of capsule indices that never collide (adjacent links and configured exclusions).
    pub self_collision_exclusions: Vec<(usize, usize)>,
    /// Payloads whose mass is already merged into `joints[..].body`.
    pub payloads: Vec<Payload>,
    /// The floating base.
    pub root: RootInfo,
    /// Gravity in the world frame (m/s²).
    pub gravity: DVec3,
    /// Where it came from.
    pub provenance: Provenance,
}

impl Model {
    /// A model whose floating base is its first six joints (prismatic x, y, z, then three
    /// revolute; `root_link` = joint 5), standard gravity, and no end-effectors, capsules or
    /// payloads yet (the builders add them).
    pub fn with_floating_base(
        name: impl Into<String>,
        joints: Vec<Joint>,
        frames: Vec<Frame>,
        provenance: Provenance,
    ) -> Model {
        Model {
            name: name.into(),
            joints,
            frames,
            end_effectors: Vec::new(),
            capsules: Vec::new(),
            self_collision_exclusions: Vec::new(),
            payloads: Vec::new(),
            root: RootInfo {
                translation: [0, 1, 2],
                rotation: [3, 4, 5],
                root_link: 5,
            },
            gravity: DVec3::new(0.0, 0.0, -9.81),
            provenance,
        }
    }

    /// Number of degrees of freedom (= length of q, v, a, tau).
    pub fn nv(&self) -> usize {
        self.joints.len()
    }

    /// The joints of end-effector `effector`'s chain that no other effector's chain shares (the
    /// leg, or the arm without the spine).
    pub fn own_chain(&self, effector: usize) -> impl Iterator<Item = usize> + '_ {
        let ee = &self.end_effectors[effector];
        ee.chain.iter().copied().filter(move |&q| {
            !self
                .end_effectors
                .iter()
                .enumerate()
                .any(|(o, other)| o != effector && other.chain.contains(&q))
        })
    }

    /// Total mass (kg), payloads included.
    pub fn total_mass(&self) -> f64 {
        self.joints.iter().map(|j| j.body.mass).sum()
    }

    /// Index of the joint called `name`.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Index of the frame called `name`.
    pub fn frame_index(&self, name: &str) -> Option<usize> {
        self.frames.iter().position(|f| f.name == name)
    }

    /// The end-effector of a limb, if the character has one.
    pub fn end_effector(&self, limb: Limb) -> Option<&EndEffector> {
        self.end_effectors.iter().find(|e| e.limb == limb)
    }

    /// True when joint `ancestor` is `joint` or lies on the path from `joint` to the world.
    pub fn is_ancestor(&self, ancestor: usize, joint: usize) -> bool {
        let mut j = Some(joint);
        while let Some(i) = j {
            if i == ancestor {
                return true;
            }
            if i < ancestor {
                return false;
            }
            j = self.joints[i].parent;
        }
        false
    }

    /// A copy of this model carrying `payload`: its mass merged into the carrying body, and its
    /// capsule (if any) added to the collision capsules, excluded from self collision with the
    /// capsules of the carrying body and of the nearest ancestor that has capsules (the hand and
    /// forearm that hold it; a wrist split into single-axis joints puts capsule-less joints
    /// between the two).
    pub fn with_payload(&self, payload: Payload) -> Model {
        let mut m = self.clone();
        let body = &mut m.joints[payload.joint].body;
        *body = body.add(&payload.inertia);
        if let Some(c) = &payload.capsule {
            let new = m.capsules.len();
            let mut parent = m.joints[payload.joint].parent;
            while let Some(p) = parent.filter(|&p| !m.capsules.iter().any(|c| c.joint == p)) {
                parent = m.joints[p].parent;
            }
            for (i, other) in m.capsules.iter().enumerate() {
                if other.joint == payload.joint || Some(other.joint) == parent {
                    m.self_collision_exclusions.push((i, new));
                }
            }
            m.capsules.push(c.clone());
        }
        m.payloads.push(payload);
        m
    }
}
