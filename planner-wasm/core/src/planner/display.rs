//! What a viewer needs to draw a motion: every body's world pose and the centre of mass per
//! frame, as flat row-major arrays (the layout of `web/src/planner/motion.ts`).

use glam::DQuat;

use crate::algorithm::{center_of_mass, forward_kinematics};
use crate::data::Data;
use crate::model::Model;

/// Flat per-frame arrays of a sequence of configurations.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DisplayFrames {
    /// frames × nv × 7: body origin (m) then orientation quaternion (x, y, z, w), world frame.
    pub body_poses: Vec<f64>,
    /// frames × 3: centre of mass (m, world).
    pub com: Vec<f64>,
}

/// Body poses and centres of mass of `qs` (each of length nv).
pub fn display_frames<'a>(model: &Model, qs: impl IntoIterator<Item = &'a [f64]>) -> DisplayFrames {
    let mut data = Data::new(model);
    let mut out = DisplayFrames::default();
    for q in qs {
        forward_kinematics(model, &mut data, q);
        for pose in &data.omi {
            let r = DQuat::from_mat3(&pose.matrix3).normalize();
            out.body_poses.extend([
                pose.translation.x,
                pose.translation.y,
                pose.translation.z,
                r.x,
                r.y,
                r.z,
                r.w,
            ]);
        }
        let c = center_of_mass(model, &mut data, q);
        out.com.extend([c.x, c.y, c.z]);
    }
    out
}
