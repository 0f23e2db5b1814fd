//! The balance residual of one frame (the paper's Eq. 6) and the actuated joint torques (Eq. 7).
//!
//! Newton-Euler balance of the whole character: the contact forces, gravity and the rate of
//! centroidal momentum must agree,
//! `r = (Σ_c f_c + m g − m c̈,  Σ_c (p_c − c) × f_c − L̇_G)`.
//! It is computed exactly through the RNEA identity `r = −(total root wrench)` (moment taken
//! about the centre of mass c): the wrench the world would have to add to the contacts to
//! produce the motion. It is zero iff the motion is consistent with the contact forces, and then
//! the floating-base entries of `tau` vanish too.

pub use super::contact::ContactForce;
use super::rnea::rnea;
use crate::data::Data;
use crate::model::Model;
use crate::spatial::Force;
use glam::DVec3;

/// Sum over the world-attached joints of the subtree wrenches `data.fc` (the total wrench the
/// world must supply), the total mass and the centre of mass from `data.inertia`.
pub(crate) fn total_wrench(model: &Model, data: &mut Data) -> Force {
    let mut total = Force::ZERO;
    let (mut mass, mut moment) = (0.0, DVec3::ZERO);
    for (i, joint) in model.joints.iter().enumerate() {
        if joint.parent.is_none() {
            total += data.fc[i];
        }
        mass += data.inertia[i].mass;
        moment += data.inertia[i].first_moment;
    }
    data.mass = mass;
    data.com = if mass > 0.0 {
        moment / mass
    } else {
        DVec3::ZERO
    };
    total
}

/// Balance residual from the total root wrench: force part `−F.linear`, moment about the
/// centre of mass `−F.angular + c × F.linear`.
#[inline]
pub(crate) fn residual_from_total(total: &Force, com: DVec3) -> Force {
    Force::new(com.cross(total.linear) - total.angular, -total.linear)
}

/// Balance residual (paper Eq. 6) at `(q, v, a)` (nv each) with the given contact forces:
/// returned `Force` has `linear` = `Σ f_c + m g − m c̈` (N) and `angular` =
/// `Σ (p_c − c) × f_c − L̇_G` (N·m, about the centre of mass), world axes. Also writes
/// `data.balance`, `data.com`, `data.mass` and everything `rnea` writes.
pub fn balance_residual(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    contacts: &[ContactForce],
) -> Force {
    rnea(model, data, q, v, a, contacts);
    let total = total_wrench(model, data);
    data.balance = residual_from_total(&total, data.com);
    data.balance
}

/// Number of actuated joints of `model` (the length of [`joint_torques`]' output).
pub fn actuated_count(model: &Model) -> usize {
    model.joints.iter().filter(|j| j.actuated).count()
}

/// Actuated joint torques (paper Eq. 7): the entries of `RNEA(q, v, a) − Σ J_cᵀ f_c` of the joints
/// with `actuated == true`, in joint order, written to `out` (N·m or N). Returns the number
/// written: `min(out.len(), actuated_count(model))`. The full vector stays in `data.tau`.
pub fn joint_torques(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    contacts: &[ContactForce],
    out: &mut [f64],
) -> usize {
    let tau = rnea(model, data, q, v, a, contacts);
    let actuated = model.joints.iter().zip(tau).filter(|(j, _)| j.actuated);
    let mut n = 0;
    for (slot, (_, t)) in out.iter_mut().zip(actuated) {
        *slot = *t;
        n += 1;
    }
    n
}
