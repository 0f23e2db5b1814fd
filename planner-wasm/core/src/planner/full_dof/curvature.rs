//! The Gauss-Newton diagonal of phase 3's cost, L-BFGS's preconditioner.
//!
//! Phase 3's variables differ in how strongly the cost bends along them by nine orders of
//! magnitude: the root's height moves the whole body's weight through the balance residual, a
//! wrist angle moves a hand, a force coefficient one contact's share of the weight. L-BFGS
//! starts from a scalar Hessian and learns the rest from 50 steps, which is far too few for
//! that spread. So the optimiser works in variables y_i = x_i √D_i, where D_i approximates the
//! cost's second derivative along x_i.
//!
//! Most of the cost is a sum of weighted squares, C = Σ w r², whose Hessian is
//! 2 Σ w (∂r/∂x)(∂r/∂x)ᵀ plus terms that vanish with the residuals; its diagonal,
//! D_i = 2 Σ w (∂r/∂x_i)², needs only first derivatives, per sample, with the same local
//! support as the gradient. Terms: the balance residual (6 rows per sample, from the
//! derivatives of the Newton-Euler wrench); the joint torques' dependence on the contact forces
//! (the torques' dependence on the motion is left out: it needs the whole ∂τ/∂q, and the
//! torque terms are small beside balance and contacts); slip of the held points; every
//! collision term within the margin; joints beyond their ranges; accelerations; the pull
//! towards the reference keyframes. The held points' velocity term is left out: with its
//! diagonal in, crawl (`hold_velocity_weight` 1500) ended at 1.97 % of body weight and 345
//! joint-frames over a torque limit instead of 1.85 % and 252.

use super::{Blocks, Objective, Work};
use crate::algorithm::balance_derivatives;
use crate::parallel::par_map;
use crate::planner::keyframe_vars::Slot;

impl Objective<'_, '_> {
    /// The Gauss-Newton diagonal D (length `n_vars`, in the units of the cost over the squared
    /// units of each variable) at x. Held variables get one too; they are not moved anyway.
    pub(super) fn curvature(&self, x: &[f64]) -> Vec<f64> {
        let nv = self.p.model.nv();
        let outs: Vec<(usize, Blocks)> = par_map(&self.tasks, |(k, part)| {
            let mut w = self.take();
            self.vars.scatter_keyframes(x, &mut w.traj, *k, k + 1);
            let b = self.interval_curvature(x, *k, part.clone(), &mut w);
            self.put(w);
            (*k, b)
        });
        let mut d = vec![0.0; self.n_vars()];
        for (k, b) in &outs {
            self.add_blocks(*k, b, &mut d);
        }
        let l = self.base.len();
        for i in 0..l {
            for c in 0..nv {
                if let Some(v) = self.vars.var(i, Slot::Position, c) {
                    d[v] += 2.0 * self.key_weight[i] / l as f64;
                }
            }
        }
        d
    }

    /// The diagonal blocks of the samples `part` of interval k (`x` scattered into `w.traj`).
    fn interval_curvature(
        &self,
        x: &[f64],
        k: usize,
        part: std::ops::Range<usize>,
        w: &mut Work,
    ) -> Blocks {
        let p = self.p;
        let model = p.model;
        let nv = model.nv();
        let st = &self.settings;
        let inv_n = 1.0 / self.sample_count.max(1) as f64;
        let ne = self.forces.edges;
        let held = &p.held[k];
        let mut out = Blocks::zeros(nv, held.len() * ne);
        let col = self.collision_cost();
        let (wf, wm) = self.balance_weights();
        let row_weight = [wf, wf, wf, wm, wm, wm];
        for (s, hw) in &self.samples[k][part] {
            self.load_sample(x, k, *s, w);
            balance_derivatives(model, &mut w.data, &w.q, &w.qd, &w.qdd, &w.contacts);
            let d = &w.data;
            // Per joint coordinate, what bends the cost along q(t) alone (w.gq): slip,
            // collisions and ranges; the balance rows mix q, q̇ and q̈ and are taken per slot.
            w.gq.iter_mut().for_each(|v| *v = 0.0);
            for hc in held {
                let bp = p.points[hc.point];
                let pw = d.omi[bp.joint].transform_point3(bp.local);
                let mut j = Some(bp.joint);
                while let Some(c) = j {
                    w.gq[c] += 2.0 * st.slip_weight * d.s[c].point_velocity(pw).length_squared();
                    j = model.joints[c].parent;
                }
            }
            col.curvature(
                d,
                &p.skip_scene[k],
                &mut w.col,
                st.collision_weight,
                &mut w.h,
                &mut w.gq,
            );
            for c in 0..nv {
                let l = &model.joints[c].limits;
                let m = st.range_margin.min(0.25 * (l.upper - l.lower).max(0.0));
                if w.q[c] > l.upper - m || w.q[c] < l.lower + m {
                    w.gq[c] += 2.0 * st.position_limit_weight;
                }
            }
            for wi in 0..4 {
                let (a, b, e) = (hw.pos[wi], hw.vel[wi], hw.acc[wi]);
                for c in 0..nv {
                    let mut bal = 0.0;
                    for (r, rw) in row_weight.iter().enumerate() {
                        let i = r * nv + c;
                        let jr =
                            a * d.dbal_dq.data[i] + b * d.dbal_dv.data[i] + e * d.dbal_da.data[i];
                        bal += rw * jr * jr;
                    }
                    out.keys[wi * nv + c] += inv_n
                        * (2.0 * bal + a * a * w.gq[c] + 2.0 * st.acceleration_weight * e * e);
                }
            }
            // Forces: f = W Σ_e β_e u_e, linear between the interval's ends.
            let com = d.com;
            for (ci, ct) in w.contacts.iter().enumerate() {
                let pw = d.omi[ct.joint].transform_point3(ct.point);
                let arm = pw - com;
                for (e, edge) in self.edges[k][ci].iter().enumerate() {
                    let f = *edge * self.weight;
                    let mut v = wf * f.length_squared() + wm * arm.cross(f).length_squared();
                    let mut j = Some(ct.joint);
                    while let Some(c) = j {
                        if model.joints[c].actuated {
                            let (tau, scale) = (d.tau[c], self.torque_scale[c]);
                            let over = tau.abs()
                                > (1.0 - st.torque_margin) * model.joints[c].limits.effort;
                            let tw =
                                st.torque_weight + if over { st.torque_limit_weight } else { 0.0 };
                            v += tw * (d.s[c].point_velocity(pw).dot(f) / scale).powi(2);
                        }
                        j = model.joints[c].parent;
                    }
                    out.beta_start[ci * ne + e] += 2.0 * inv_n * (1.0 - s) * (1.0 - s) * v;
                    out.beta_end[ci * ne + e] += 2.0 * inv_n * s * s * v;
                }
            }
        }
        out
    }
}
