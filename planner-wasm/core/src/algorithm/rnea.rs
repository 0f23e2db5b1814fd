//! Recursive Newton-Euler inverse dynamics in the world frame (Featherstone / Pinocchio
//! world-frame variant), with optional contact forces.
//!
//! `tau = M(q) a + h(q, v) − Σ_c J_cᵀ f_c`, gravity included: the forward pass propagates
//! `v_i = v_parent + S_i v_i` and `a_i = a_parent + S_i a_i + (v_parent × S_i) v_i` from
//! `a_world = (0, −gravity)`; each body needs `f_i = I_i a_i + v_i ×* I_i v_i`, minus the contact
//! wrenches it receives; the backward pass accumulates subtree wrenches `F_parent += F_i` and
//! projects `tau_i = S_i · F_i`. The floating base joints get the (unactuated) wrench the world
//! would have to supply; it is zero when the contacts balance the motion.

use super::contact::ContactForce;
use super::kinematics::joint_world;
use crate::data::Data;
use crate::model::Model;
use crate::spatial::{Force, Motion, SpatialInertia};

/// Forward pass: kinematics, velocities, accelerations (with and without gravity), world body
/// inertias, momenta and net body wrenches (without contacts).
pub(crate) fn rnea_forward(model: &Model, data: &mut Data, q: &[f64], v: &[f64], a: &[f64]) {
    let a_world = Motion::new(glam::DVec3::ZERO, -model.gravity);
    for i in 0..model.nv() {
        joint_world(model, data, i, q[i]);
        let joint = &model.joints[i];
        let (vp, ap, agp) = match joint.parent {
            Some(p) => (data.v[p], data.a[p], data.a_gf[p]),
            None => (Motion::ZERO, Motion::ZERO, a_world),
        };
        let s = data.s[i];
        let psi = vp.cross(&s);
        let vi = vp + s * v[i];
        let dv = s * a[i] + psi * v[i];
        data.psi[i] = psi;
        data.v[i] = vi;
        data.a[i] = ap + dv;
        let ag = agp + dv;
        data.a_gf[i] = ag;
        if joint.body.is_zero() {
            // Zero to the bit but for the sign of a zero (most joints are Euler-chain ones).
            data.inertia[i] = SpatialInertia::ZERO;
            data.h[i] = Force::ZERO;
            data.f[i] = Force::ZERO;
            continue;
        }
        let inertia = SpatialInertia::from_body(&joint.body, &data.omi[i]);
        let h = inertia.mul_motion(&vi);
        data.inertia[i] = inertia;
        data.h[i] = h;
        data.f[i] = inertia.mul_motion(&ag) + vi.cross_force(&h);
    }
}

/// Subtracts the contact wrenches from the body wrenches `data.f` (needs `data.omi`).
pub(crate) fn apply_contacts(model: &Model, data: &mut Data, contacts: &[ContactForce]) {
    for c in contacts {
        debug_assert!(
            c.joint < model.nv(),
            "contact on joint {} out of range",
            c.joint
        );
        if c.joint >= model.nv() {
            continue;
        }
        let p = data.omi[c.joint].transform_point3(c.point);
        data.f[c.joint] -= Force::at_point(p, c.force);
    }
}

/// Backward pass: subtree wrenches `data.fc` and torques `data.tau`.
pub(crate) fn rnea_backward(model: &Model, data: &mut Data) {
    data.fc.copy_from_slice(&data.f);
    for i in (0..model.nv()).rev() {
        let fi = data.fc[i];
        data.tau[i] = data.s[i].dot(&fi);
        if let Some(p) = model.joints[i].parent {
            data.fc[p] += fi;
        }
    }
}

/// Inverse dynamics `tau = RNEA(q, v, a)` (N·m for revolute, N for prismatic joints; length nv)
/// with gravity and the given contact forces; also written to `data.tau`. Fills `data.omi`,
/// `data.s`, `data.v`, `data.a`, `data.a_gf`, `data.psi`, `data.inertia`, `data.h`, `data.f`,
/// `data.fc`. Assumes `q`, `v`, `a` of length nv and `data` made from `model`.
pub fn rnea<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    contacts: &[ContactForce],
) -> &'a [f64] {
    let nv = model.nv();
    debug_assert!(q.len() == nv && v.len() == nv && a.len() == nv && data.nv == nv);
    rnea_forward(model, data, q, v, a);
    apply_contacts(model, data, contacts);
    rnea_backward(model, data);
    &data.tau
}

/// `∂tau/∂f_c = −J_cᵀ` for a contact at `local_point` (m, in joint `joint`'s frame): writes the
/// nv × 3 matrix (row-major; row = torque index, column = world force component) into `out`.
/// Uses `data.omi` and `data.s` from a kernel run at the same `q`. Assumes `out.len() == 3 nv`;
/// writes zeros for an out-of-range joint (debug builds assert).
pub fn rnea_contact_derivative(
    model: &Model,
    data: &Data,
    joint: usize,
    local_point: glam::DVec3,
    out: &mut [f64],
) {
    let nv = model.nv();
    debug_assert!(out.len() == 3 * nv && joint < nv);
    out.iter_mut().for_each(|x| *x = 0.0);
    if joint >= nv || out.len() < 3 * nv {
        return;
    }
    let p = data.omi[joint].transform_point3(local_point);
    let mut k = Some(joint);
    while let Some(j) = k {
        let col = data.s[j].point_velocity(p);
        out[3 * j] = -col.x;
        out[3 * j + 1] = -col.y;
        out[3 * j + 2] = -col.z;
        k = model.joints[j].parent;
    }
}
