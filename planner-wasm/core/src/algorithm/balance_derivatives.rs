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
    derivative_pass(model, data, q, v, a, contacts);
    let total = total_wrench(model, data);
    let c = data.com;
    data.balance = residual_from_total(&total, c);
    for k in 0..model.nv() {
        data.sub_mass[k] = data.ycrb[k].mass;
        data.sub_first_moment[k] = data.ycrb[k].first_moment;
    }
    fill_com_jacobian(model, data);
    let nv = model.nv();
    for k in 0..nv {
        let jc = DVec3::new(
            data.jcom.data[k],
            data.jcom.data[nv + k],
            data.jcom.data[2 * nv + k],
        );
        let d = data.dfdq[k];
        let moment = c.cross(d.linear) - d.angular + jc.cross(total.linear);
        write_col(&mut data.dbal_dq, k, -d.linear, moment);
        let d = data.dfdv[k];
        write_col(
            &mut data.dbal_dv,
            k,
            -d.linear,
            c.cross(d.linear) - d.angular,
        );
        let d = data.dfda[k];
        write_col(
            &mut data.dbal_da,
            k,
            -d.linear,
            c.cross(d.linear) - d.angular,
        );
    }
    data.balance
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
