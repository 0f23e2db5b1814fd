//! Contact forces applied by the environment to the character.

use glam::DVec3;

/// A pure force the environment exerts on the body of a joint at a point fixed on that body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactForce {
    /// Index of the joint whose body is touched. Contacts with an out-of-range joint are ignored
    /// by the kernels (debug builds assert).
    pub joint: usize,
    /// Contact point in that joint's frame (m).
    pub point: DVec3,
    /// Force on the body, world axes (N).
    pub force: DVec3,
}
