//! Analytic derivatives of inverse dynamics: ∂tau/∂q, ∂tau/∂v, ∂tau/∂a = M, ∂tau/∂f_c = −J_cᵀ.
//!
//! World-frame derivation (after Carpentier & Mansard 2018, derived here for this 1-dof-per-joint
//! tree). For k an ancestor of (or equal to) body i, with `S_k` the world motion subspace,
//! `ψ_k = v_parent(k) × S_k` (= Ṡ_k) and `c_k = a_gf,parent(k) × S_k + v_parent(k) × ψ_k`:
//! - `∂S_j/∂q_k = S_k × S_j`, `∂v_i/∂q_k = S_k × v_i + ψ_k`, `∂a_i/∂q_k = S_k × a_i + ψ_k × v_i + c_k`;
//! - `∂I_i/∂q_k = S_k ×* I_i − I_i S_k×`, so that with `İ_i = v_i ×* I_i − I_i v_i×` and
//!   `h_i = I_i v_i`: `∂f_i/∂q_k = S_k ×* f_i + I_i c_k + İ_i ψ_k + ψ_k ×* h_i`;
//! - a world-fixed contact force `f` at a point p moving with body i adds `(p × (ω_k × f), ω_k × f)`;
//! - `∂f_i/∂v_k = İ_i S_k + S_k ×* h_i + 2 I_i ψ_k`, `∂f_i/∂a_k = I_i S_k`.
//!
//! Summing over subtrees gives composite quantities (Ycrb, its rate, composite momentum and
//! contact sums); with `tau_j = S_j · F_j` and `(S_k × S_j)·F + S_j·(S_k ×* F) = 0`, each entry of
//! a related pair (j, k) costs O(1): for k ⪯ j, `∂tau_j/∂q_k = α_j·c_k + β_j·ψ_k + γ_j·ω_k` with
//! `α_j = Ycrb_j S_j`, `β_j = İcrb_j S_j − S_j ×* Hc_j`, `γ_j = E_jᵀ ω_j + fsum_j × v_j`; for
//! k ≻ j (k a strict descendant) `∂tau_j/∂q_k = S_j · ∂F_k/∂q_k`. Total cost O(nv · depth).

use super::contact::ContactForce;
use super::rnea::rnea_forward;
use crate::data::Data;
use crate::model::Model;
use crate::spatial::{outer, Force, Motion, SpatialInertia};
use glam::{DMat3, DVec3};

/// Runs RNEA with contacts and fills every composite needed by the derivatives:
/// `data.tau`, `data.fc`, `data.ycrb`, `data.dycrb`, `data.hc`, `data.ext_moment`,
/// `data.ext_force`, `data.dadq` (c_k), `data.dfdq`, `data.dfdv`, `data.dfda`.
pub(crate) fn derivative_pass(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    contacts: &[ContactForce],
) {
    let nv = model.nv();
    debug_assert!(q.len() == nv && v.len() == nv && a.len() == nv && data.nv == nv);
    rnea_forward(model, data, q, v, a);
    data.ext_moment.iter_mut().for_each(|m| *m = DMat3::ZERO);
    data.ext_force.iter_mut().for_each(|f| *f = DVec3::ZERO);
    for c in contacts {
        debug_assert!(c.joint < nv, "contact on joint {} out of range", c.joint);
        if c.joint >= nv {
            continue;
        }
        let p = data.omi[c.joint].transform_point3(c.point);
        let f = c.force;
        data.f[c.joint] -= Force::at_point(p, f);
        data.ext_moment[c.joint] += DMat3::from_diagonal(DVec3::splat(p.dot(f))) - outer(f, p);
        data.ext_force[c.joint] += f;
    }
    for i in 0..nv {
        data.ycrb[i] = data.inertia[i];
        data.dycrb[i] = if model.joints[i].body.is_zero() {
            SpatialInertia::ZERO
        } else {
            data.inertia[i].rate(&data.v[i])
        };
        data.hc[i] = data.h[i];
        data.fc[i] = data.f[i];
    }
    for i in (0..nv).rev() {
        data.tau[i] = data.s[i].dot(&data.fc[i]);
        if let Some(p) = model.joints[i].parent {
            let (y, dy, h, f) = (data.ycrb[i], data.dycrb[i], data.hc[i], data.fc[i]);
            let (em, ef) = (data.ext_moment[i], data.ext_force[i]);
            data.ycrb[p] += y;
            data.dycrb[p] += dy;
            data.hc[p] += h;
            data.fc[p] += f;
            data.ext_moment[p] += em;
            data.ext_force[p] += ef;
        }
    }
    let a_world = Motion::new(DVec3::ZERO, -model.gravity);
    for k in 0..nv {
        let (vp, agp) = match model.joints[k].parent {
            Some(p) => (data.v[p], data.a_gf[p]),
            None => (Motion::ZERO, a_world),
        };
        let s = data.s[k];
        let psi = data.psi[k];
        let ck = agp.cross(&s) + vp.cross(&psi);
        data.dadq[k] = ck;
        let (y, dy, hc) = (data.ycrb[k], data.dycrb[k], data.hc[k]);
        let ext = Force::new(
            data.ext_moment[k] * s.angular,
            s.angular.cross(data.ext_force[k]),
        );
        data.dfdq[k] = s.cross_force(&data.fc[k])
            + y.mul_motion(&ck)
            + dy.mul_motion(&psi)
            + psi.cross_force(&hc)
            + ext;
        let ys = y.mul_motion(&s);
        data.dfdv[k] = dy.mul_motion(&s) + s.cross_force(&hc) + y.mul_motion(&psi) * 2.0;
        data.dfda[k] = ys;
    }
}

/// Analytic derivatives of `tau = RNEA(q, v, a) − Σ J_cᵀ f_c` (see the module documentation):
/// fills `data.dtau_dq` (nv × nv), `data.dtau_dv` (nv × nv) and `data.mass_matrix` (= ∂tau/∂a,
/// nv × nv), row = torque index, column = variable index; also `data.tau` and everything the
/// RNEA writes. Contacts are world-fixed forces at body-fixed points; `∂tau/∂f_c` is given by
/// `rnea_contact_derivative`. Assumes slices of length nv.
pub fn rnea_derivatives(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    contacts: &[ContactForce],
) {
    derivative_pass(model, data, q, v, a, contacts);
    rnea_derivative_matrices(model, data);
}

/// The matrices of [`rnea_derivatives`] from a derivative pass already run at the same state
/// and contacts: `balance_derivatives` (and `balance_derivatives_vjp`) runs one, so a caller that
/// wants both runs the pass once.
pub fn rnea_derivative_matrices(model: &Model, data: &mut Data) {
    let nv = model.nv();
    data.dtau_dq.fill_zero();
    data.dtau_dv.fill_zero();
    data.mass_matrix.fill_zero();
    let dq = &mut data.dtau_dq.data;
    let dv = &mut data.dtau_dv.data;
    let mm = &mut data.mass_matrix.data;
    for j in 0..nv {
        let sj = data.s[j];
        let alpha = data.dfda[j];
        let beta = data.dycrb[j].mul_motion(&sj) - sj.cross_force(&data.hc[j]);
        let gamma =
            data.ext_moment[j].transpose() * sj.angular + data.ext_force[j].cross(sj.linear);
        let (dfq, dfv, dfa) = (data.dfdq[j], data.dfdv[j], data.dfda[j]);
        let mut next = Some(j);
        while let Some(k) = next {
            let sk = data.s[k];
            let psik = data.psi[k];
            dq[j * nv + k] = data.dadq[k].dot(&alpha) + psik.dot(&beta) + sk.angular.dot(gamma);
            dv[j * nv + k] = sk.dot(&beta) + 2.0 * psik.dot(&alpha);
            let m = sk.dot(&alpha);
            mm[j * nv + k] = m;
            if k != j {
                dq[k * nv + j] = sk.dot(&dfq);
                dv[k * nv + j] = sk.dot(&dfv);
                mm[k * nv + j] = sk.dot(&dfa);
            }
            next = model.joints[k].parent;
        }
    }
}

/// `hᵀ ∂τ/∂q`, `hᵀ ∂τ/∂v` and `hᵀ M` (each nv) **added** to `gq`, `gv`, `ga`, from a derivative
/// pass already run at the state: the products of [`rnea_derivative_matrices`] with a torque
/// weight vector `h` (nv, e.g. the gradient of a torque cost) without forming the nv × nv
/// matrices, in O(nv).
///
/// Entry (j, k) of the matrices, for k an ancestor of j or j itself, is a bilinear form of a
/// quantity of k and one of j (`∂τ_j/∂q_k = ∂a_k·α_j + ψ_k·β_j + S_k,ω·γ_j`), and entry (k, j)
/// is `S_k·∂f_j`. So column k of `hᵀ·` needs the subtree sums Σ h_j α_j, Σ h_j β_j, Σ h_j γ_j
/// (one backward pass), and column j the sum Σ h_k S_k over j's strict ancestors (one forward
/// pass).
pub fn rnea_derivatives_vjp(
    model: &Model,
    data: &mut Data,
    h: &[f64],
    gq: &mut [f64],
    gv: &mut [f64],
    ga: &mut [f64],
) {
    let nv = model.nv();
    for j in 0..nv {
        let sj = data.s[j];
        let beta = data.dycrb[j].mul_motion(&sj) - sj.cross_force(&data.hc[j]);
        let gamma =
            data.ext_moment[j].transpose() * sj.angular + data.ext_force[j].cross(sj.linear);
        data.vjp_alpha[j] = data.dfda[j] * h[j];
        data.vjp_beta[j] = beta * h[j];
        data.vjp_gamma[j] = gamma * h[j];
    }
    // Subtree sums: children come after their parents.
    for j in (0..nv).rev() {
        if let Some(p) = model.joints[j].parent {
            let (a, b, g) = (data.vjp_alpha[j], data.vjp_beta[j], data.vjp_gamma[j]);
            data.vjp_alpha[p] += a;
            data.vjp_beta[p] += b;
            data.vjp_gamma[p] += g;
        }
    }
    for k in 0..nv {
        let above = match model.joints[k].parent {
            Some(p) => data.vjp_above[p] + data.s[p] * h[p],
            None => Motion::ZERO,
        };
        data.vjp_above[k] = above;
        let (sk, psik) = (data.s[k], data.psi[k]);
        let (a, b, g) = (data.vjp_alpha[k], data.vjp_beta[k], data.vjp_gamma[k]);
        gq[k] += data.dadq[k].dot(&a) + psik.dot(&b) + sk.angular.dot(g) + above.dot(&data.dfdq[k]);
        gv[k] += sk.dot(&b) + 2.0 * psik.dot(&a) + above.dot(&data.dfdv[k]);
        ga[k] += sk.dot(&a) + above.dot(&data.dfda[k]);
    }
}
