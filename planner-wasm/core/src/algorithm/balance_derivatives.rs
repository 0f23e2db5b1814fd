//! Analytic derivatives of the balance residual (paper Eq. 6) with respect to q, v, a and each
//! contact force.
//!
//! The residual is `r = (−F.linear, −F.angular + c × F.linear)` with F the total root wrench and c
//! the centre of mass. Only the subtree of joint k moves with q_k, so `∂F/∂q_k = ∂F_k/∂q_k`
//! (computed by the RNEA derivative pass); likewise for v and a. The moment also depends on c:
//! `∂c/∂q_k` is column k of the centre-of-mass Jacobian. For a contact force at world point p:
//! `∂r/∂f = (1, [p − c]×)`.

use super::balance::{residual_from_total, total_wrench, ContactForce};
use super::com::fill_com_jacobian;
use super::rnea_derivatives::derivative_pass;
use crate::data::Data;
use crate::dense::Mat;
use crate::model::Model;
use crate::spatial::Force;
use glam::DVec3;

#[inline]
fn write_col(m: &mut Mat, k: usize, force: DVec3, moment: DVec3) {
    let nv = m.cols;
    let d = &mut m.data;
    d[k] = force.x;
    d[nv + k] = force.y;
    d[2 * nv + k] = force.z;
    d[3 * nv + k] = moment.x;
    d[4 * nv + k] = moment.y;
    d[5 * nv + k] = moment.z;
}

/// Balance residual and its derivatives at `(q, v, a)` (nv each) with the given contact forces:
/// fills `data.balance` (returned, see `balance_residual`), `data.dbal_dq`, `data.dbal_dv`,
/// `data.dbal_da` (6 × nv; rows 0..3 force residual in N, rows 3..6 moment residual about the
/// centre of mass in N·m), and also `data.jcom`, `data.com`, `data.mass`, `data.tau` and the
/// derivative-pass buffers. Assumes slices of length nv.
pub fn balance_derivatives(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    contacts: &[ContactForce],
) -> Force {
    let total = balance_pass(model, data, q, v, a, contacts);
    for k in 0..model.nv() {
        let [dq, dv, da] = columns(data, &total, k);
        write_col(&mut data.dbal_dq, k, dq.0, dq.1);
        write_col(&mut data.dbal_dv, k, dv.0, dv.1);
        write_col(&mut data.dbal_da, k, da.0, da.1);
    }
    data.balance
}

/// `balance_derivatives`' products `gᵀ ∂r/∂q`, `gᵀ ∂r/∂v`, `gᵀ ∂r/∂a` (nv each, **written** to
/// `gq`, `gv`, `ga`) without forming its matrices, for the weights `g(r)` of the six residual
/// rows (force then moment, as the matrices' rows) at the residual `r` (returned, as
/// `balance_derivatives` returns it; every buffer but the three matrices is filled as there).
/// Each entry is summed over the rows in order, as a loop over a matrix column would: the same
/// bits as that product.
#[allow(clippy::too_many_arguments)]
pub fn balance_derivatives_vjp(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    contacts: &[ContactForce],
    g: impl FnOnce(&Force) -> [f64; 6],
    out: [&mut [f64]; 3],
) -> Force {
    let total = balance_pass(model, data, q, v, a, contacts);
    let g = g(&data.balance);
    let dot = |(force, moment): (DVec3, DVec3)| {
        let rows = [force.x, force.y, force.z, moment.x, moment.y, moment.z];
        rows.iter().zip(&g).fold(0.0, |acc, (r, w)| acc + r * w)
    };
    let [gq, gv, ga] = out;
    for k in 0..model.nv() {
        let [dq, dv, da] = columns(data, &total, k);
        gq[k] = dot(dq);
        gv[k] = dot(dv);
        ga[k] = dot(da);
    }
    data.balance
}

/// The derivative pass, the residual (`data.balance`) and the centre-of-mass Jacobian; returns
/// the total root wrench.
fn balance_pass(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    contacts: &[ContactForce],
) -> Force {
    derivative_pass(model, data, q, v, a, contacts);
    let total = total_wrench(model, data);
    data.balance = residual_from_total(&total, data.com);
    for k in 0..model.nv() {
        data.sub_mass[k] = data.ycrb[k].mass;
        data.sub_first_moment[k] = data.ycrb[k].first_moment;
    }
    fill_com_jacobian(model, data);
    total
}

/// Column k of `∂r/∂q`, `∂r/∂v` and `∂r/∂a`, each as (force rows, moment rows), from
/// `balance_pass`'s buffers and total wrench.
#[inline]
fn columns(data: &Data, total: &Force, k: usize) -> [(DVec3, DVec3); 3] {
    let nv = data.nv;
    let c = data.com;
    let jc = DVec3::new(
        data.jcom.data[k],
        data.jcom.data[nv + k],
        data.jcom.data[2 * nv + k],
    );
    let d = data.dfdq[k];
    let dq = (
        -d.linear,
        c.cross(d.linear) - d.angular + jc.cross(total.linear),
    );
    let d = data.dfdv[k];
    let dv = (-d.linear, c.cross(d.linear) - d.angular);
    let d = data.dfda[k];
    let da = (-d.linear, c.cross(d.linear) - d.angular);
    [dq, dv, da]
}

/// `∂r/∂f_c` (6 × 3, rows: force residual then moment residual; columns: world force
/// components) of one contact: `[1; [p − c]×]`. Uses `data.omi` and `data.com` from
/// `balance_residual` or `balance_derivatives` at the same q. Out-of-range joints give zeros.
pub fn balance_contact_derivative(
    model: &Model,
    data: &Data,
    contact: &ContactForce,
) -> [[f64; 3]; 6] {
    let mut out = [[0.0; 3]; 6];
    if contact.joint >= model.nv() {
        return out;
    }
    let r = data.omi[contact.joint].transform_point3(contact.point) - data.com;
    for (i, row) in out.iter_mut().take(3).enumerate() {
        row[i] = 1.0;
    }
    // [r]× rows.
    out[3] = [0.0, -r.z, r.y];
    out[4] = [r.z, 0.0, -r.x];
    out[5] = [-r.y, r.x, 0.0];
    out
}
