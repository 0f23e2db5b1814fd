//! Collision queries of body capsules: against the scene (`capsule_scene`) and against each
//! other (`self_collision`), plus a small timing routine (`bench`).
//!
//! All quantities are in the world frame (z-up, metres). The caller computes the capsules' world
//! end points with forward kinematics from `Model::capsules`.
//!
//! **Gradient.** For a penetrating contact with depth `d`, unit normal `n` (pointing from the
//! obstacle towards the capsule, the direction that pushes the capsule out) and contact point
//! `p` on the capsule axis, a small rigid motion of the capsule that moves `p` by `δp` changes the
//! depth by `δd = −n · δp` (first order; exact for translations away from feature changes).
//! For solid pieces the depth is the minimum translation distance that frees the whole capsule
//! (so `axis_point` is the axis point farthest in along `n`, not a per-point depth).
//! Against the scene that is the whole derivative; between two capsules i and j (normal from j
//! to i) it is `δd = −n · (δp_i − δp_j)`. The planner's cost `d²` has derivative `−2 d n · δp`.

pub mod bench;
pub mod capsule_scene;
pub mod point_query;
pub mod self_collision;

use glam::DVec3;

/// A capsule in world coordinates: the segment `a`–`b` (m) swept by a sphere of `radius` (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldCapsule {
    /// First end point of the axis (m, world).
    pub a: DVec3,
    /// Second end point of the axis (m, world).
    pub b: DVec3,
    /// Radius (m), > 0.
    pub radius: f64,
}

impl WorldCapsule {
    /// A capsule from its axis end points and radius (m, world).
    pub fn new(a: DVec3, b: DVec3, radius: f64) -> Self {
        WorldCapsule { a, b, radius }
    }

    /// A body capsule of a model where the forward kinematics in `data` puts it (its joint's
    /// world placement `data.omi`).
    pub fn of_body(capsule: &crate::model::Capsule, data: &crate::data::Data) -> Self {
        let pose = &data.omi[capsule.joint];
        WorldCapsule {
            a: pose.transform_point3(capsule.a),
            b: pose.transform_point3(capsule.b),
            radius: capsule.radius,
        }
    }

    /// The same capsule moved by `d` (m).
    pub fn translated(&self, d: DVec3) -> Self {
        WorldCapsule {
            a: self.a + d,
            b: self.b + d,
            radius: self.radius,
        }
    }

    /// True when end points and radius are finite and the radius is >= 0.
    pub fn is_valid(&self) -> bool {
        self.a.is_finite() && self.b.is_finite() && self.radius.is_finite() && self.radius >= 0.0
    }
}

pub use capsule_scene::{CapsuleSceneQuery, SceneContact};
pub use self_collision::{
    capsule_capsule, closest_points_segments, self_collisions, CapsulePairContact,
    SelfCollisionPairs, SelfContact,
};
