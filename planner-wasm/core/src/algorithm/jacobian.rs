//! World-frame Jacobians of points and frames fixed on joint bodies.
//!
//! All functions read `data.omi` and `data.s` as left by `forward_kinematics` (or any kernel
//! that runs it) at the configuration of interest. Outputs are row-major with `nv` columns;
//! column k is the contribution of joint velocity k. Columns of joints that are not ancestors of
//! the body are zero.

use crate::data::Data;
use crate::model::Model;
use glam::DVec3;

/// 3 × nv linear Jacobian of the point `p_world` (m, world) moving with the body of `joint`:
/// `ṗ = J v` (m/s). Writes `out` (len 3·nv, row-major, rows x, y, z). Assumes
/// `out.len() == 3 * nv`; does nothing for an out-of-range joint (debug builds assert).
pub fn world_point_jacobian(
    model: &Model,
    data: &Data,
    joint: usize,
    p_world: DVec3,
    out: &mut [f64],
) {
    let nv = model.nv();
    debug_assert!(out.len() == 3 * nv && joint < nv);
    out.iter_mut().for_each(|x| *x = 0.0);
    if joint >= nv || out.len() < 3 * nv {
        return;
    }
    let mut k = Some(joint);
    while let Some(j) = k {
        let col = data.s[j].point_velocity(p_world);
        out[j] = col.x;
        out[nv + j] = col.y;
        out[2 * nv + j] = col.z;
        k = model.joints[j].parent;
    }
}

/// 3 × nv linear Jacobian (world axes) of a point fixed on the body of `joint`, given in that
/// joint's frame (m). See [`world_point_jacobian`] for the output layout.
pub fn point_jacobian(
    model: &Model,
    data: &Data,
    joint: usize,
    local_point: DVec3,
    out: &mut [f64],
) {
    debug_assert!(joint < model.nv());
    if joint >= model.nv() {
        out.iter_mut().for_each(|x| *x = 0.0);
        return;
    }
    let p = data.omi[joint].transform_point3(local_point);
    world_point_jacobian(model, data, joint, p, out);
}

/// 6 × nv Jacobian of frame `frame_idx` at its origin, world axes: rows 0..3 the linear velocity
/// of the frame origin (m/s), rows 3..6 the angular velocity (rad/s) ("local world aligned").
/// Assumes `out.len() == 6 * nv`; writes zeros for an out-of-range frame (debug builds assert).
pub fn frame_jacobian(model: &Model, data: &Data, frame_idx: usize, out: &mut [f64]) {
    let nv = model.nv();
    debug_assert!(out.len() == 6 * nv && frame_idx < model.frames.len());
    out.iter_mut().for_each(|x| *x = 0.0);
    let Some(frame) = model.frames.get(frame_idx) else {
        return;
    };
    if frame.joint >= nv || out.len() < 6 * nv {
        return;
    }
    let p = data.omi[frame.joint].transform_point3(frame.placement.translation);
    let mut k = Some(frame.joint);
    while let Some(j) = k {
        let s = data.s[j];
        let lin = s.point_velocity(p);
        out[j] = lin.x;
        out[nv + j] = lin.y;
        out[2 * nv + j] = lin.z;
        out[3 * nv + j] = s.angular.x;
        out[4 * nv + j] = s.angular.y;
        out[5 * nv + j] = s.angular.z;
        k = model.joints[j].parent;
    }
}
