//! Forward kinematics: world placements of the joints, world motion subspaces, and optionally
//! body velocities and accelerations.
//!
//! Joint `i` sits at `oMi[i] = oMi[parent] · placement_i · J(q_i)` where `J` rotates about (or
//! translates along) the joint's `axis` by `q_i`. Its motion subspace in the world at the origin
//! is `S_i = (ω, o_i × ω)` for a revolute joint (ω the world axis, o_i the joint origin) and
//! `S_i = (0, ω)` for a prismatic one.

use crate::data::Data;
use crate::model::{Joint, JointKind, Model};
use crate::spatial::Motion;
use glam::{DAffine3, DVec3};

/// Placement of joint `joint` in its parent's frame for coordinate `q` (rad or m).
#[inline]
pub fn joint_local_placement(joint: &Joint, q: f64) -> DAffine3 {
    match joint.kind {
        JointKind::Revolute => rotated(&joint.placement, joint.axis, q),
        JointKind::Prismatic => joint.placement * DAffine3::from_translation(joint.axis * q),
    }
}

/// `placement · DAffine3::from_axis_angle(axis, q)`. About a coordinate axis (as the joints of
/// Euler chains are) the rotation's zeros are left out of the product, which is then the general
/// one's to the bit (products by zero add nothing; only the sign of an exact zero can differ).
#[inline]
fn rotated(placement: &DAffine3, axis: DVec3, q: f64) -> DAffine3 {
    let m = &placement.matrix3;
    let (s, c) = q.sin_cos();
    // `from_axis_angle`'s diagonal entry on the axis: 1·(1 − cos) + cos, not always 1.
    let d = (1.0 - c) + c;
    let cols = if axis == DVec3::X {
        (
            m.x_axis * d,
            m.y_axis * c + m.z_axis * s,
            m.y_axis * -s + m.z_axis * c,
        )
    } else if axis == DVec3::Y {
        (
            m.x_axis * c + m.z_axis * -s,
            m.y_axis * d,
            m.x_axis * s + m.z_axis * c,
        )
    } else if axis == DVec3::Z {
        (
            m.x_axis * c + m.y_axis * s,
            m.x_axis * -s + m.y_axis * c,
            m.z_axis * d,
        )
    } else {
        return *placement * DAffine3::from_axis_angle(axis, q);
    };
    DAffine3 {
        matrix3: glam::DMat3::from_cols(cols.0, cols.1, cols.2),
        translation: placement.translation,
    }
}

/// World placement of joint `i` and its world motion subspace, given the parent placement.
#[inline]
pub(crate) fn joint_world(model: &Model, data: &mut Data, i: usize, qi: f64) {
    let joint = &model.joints[i];
    let local = joint_local_placement(joint, qi);
    let omi = match joint.parent {
        Some(p) => data.omi[p] * local,
        None => local,
    };
    // The world axis; about a coordinate axis, that column of the rotation (the product's other
    // two terms are products by zero).
    let w = if joint.axis == DVec3::X {
        omi.matrix3.x_axis
    } else if joint.axis == DVec3::Y {
        omi.matrix3.y_axis
    } else if joint.axis == DVec3::Z {
        omi.matrix3.z_axis
    } else {
        omi.matrix3 * joint.axis
    };
    data.s[i] = match joint.kind {
        JointKind::Revolute => Motion::new(w, omi.translation.cross(w)),
        JointKind::Prismatic => Motion::new(DVec3::ZERO, w),
    };
    data.omi[i] = omi;
}

/// Computes `data.omi` (world placement of every joint) and `data.s` (world motion subspaces,
/// i.e. the columns of the joint Jacobian) for configuration `q` (nv; rad or m).
/// Assumes `q.len() == model.nv()` and `data` made from `model`.
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64]) {
    debug_assert!(q.len() == model.nv() && data.nv == model.nv());
    for (i, &qi) in q.iter().enumerate().take(model.nv()) {
        joint_world(model, data, i, qi);
    }
}

/// As [`forward_kinematics`], and also body velocities `data.v` (world, at the origin) and
/// `data.psi` (Ṡ_i) for joint velocities `v` (nv; rad/s or m/s).
pub fn forward_kinematics_v(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) {
    debug_assert!(q.len() == model.nv() && v.len() == model.nv() && data.nv == model.nv());
    for i in 0..model.nv() {
        joint_world(model, data, i, q[i]);
        let vp = match model.joints[i].parent {
            Some(p) => data.v[p],
            None => Motion::ZERO,
        };
        data.psi[i] = vp.cross(&data.s[i]);
        data.v[i] = vp + data.s[i] * v[i];
    }
}

/// As [`forward_kinematics_v`], and also body spatial accelerations `data.a` (without gravity,
/// world at the origin; the time derivative of `data.v`) for joint accelerations `a` (nv; rad/s²
/// or m/s²): `a_i = a_parent + S_i a_i + Ṡ_i v_i`.
pub fn forward_kinematics_va(model: &Model, data: &mut Data, q: &[f64], v: &[f64], a: &[f64]) {
    debug_assert!(q.len() == model.nv() && v.len() == model.nv() && a.len() == model.nv());
    debug_assert!(data.nv == model.nv());
    for i in 0..model.nv() {
        joint_world(model, data, i, q[i]);
        let (vp, ap) = match model.joints[i].parent {
            Some(p) => (data.v[p], data.a[p]),
            None => (Motion::ZERO, Motion::ZERO),
        };
        let s = data.s[i];
        let psi = vp.cross(&s);
        data.psi[i] = psi;
        data.v[i] = vp + s * v[i];
        data.a[i] = ap + s * a[i] + psi * v[i];
    }
}

/// World placement of frame `frame_idx` (`model.frames`), from `data.omi` as left by
/// [`forward_kinematics`]. Returns the identity for an out-of-range index (debug builds assert).
pub fn frame_placement(model: &Model, data: &Data, frame_idx: usize) -> DAffine3 {
    debug_assert!(frame_idx < model.frames.len());
    match model.frames.get(frame_idx) {
        Some(f) if f.joint < data.nv => data.omi[f.joint] * f.placement,
        _ => DAffine3::IDENTITY,
    }
}

/// World position (m) of a point given in joint `joint`'s frame, from `data.omi`.
#[inline]
pub fn point_position(data: &Data, joint: usize, local_point: DVec3) -> DVec3 {
    data.omi[joint].transform_point3(local_point)
}

/// Classical linear acceleration (m/s², world) of a point given in joint `joint`'s frame, after
/// [`forward_kinematics_va`]: `a_p = a.linear + a.angular × p + ω × ṗ`.
pub fn point_acceleration(data: &Data, joint: usize, local_point: DVec3) -> DVec3 {
    let p = data.omi[joint].transform_point3(local_point);
    let v = data.v[joint];
    let a = data.a[joint];
    a.point_velocity(p) + v.angular.cross(v.point_velocity(p))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// About a coordinate axis the shortcut gives the general product's every entry exactly
    /// (`==`: an exact zero may have the other sign); about another axis it is the product.
    #[test]
    fn a_rotation_about_a_coordinate_axis_is_the_general_product_to_the_bit() {
        let placement = DAffine3::from_scale_rotation_translation(
            DVec3::ONE,
            glam::DQuat::from_euler(glam::EulerRot::ZYX, 0.7, -1.1, 2.3),
            DVec3::new(0.1, -0.25, 0.4),
        );
        let tilted = DVec3::new(0.3, -0.5, 0.8).normalize();
        for axis in [DVec3::X, DVec3::Y, DVec3::Z, tilted] {
            for k in -40..=40 {
                let q = 0.173 * k as f64 + 1e-3 * (k * k) as f64;
                let fast = rotated(&placement, axis, q);
                let general = placement * DAffine3::from_axis_angle(axis, q);
                assert_eq!(fast.matrix3, general.matrix3, "axis {axis}, q {q}");
                assert_eq!(fast.translation, general.translation, "axis {axis}, q {q}");
            }
        }
    }
}
