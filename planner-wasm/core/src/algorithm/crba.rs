//! Composite rigid body algorithm: the joint-space mass matrix M(q).
//!
//! World-frame form: with composite inertias `Ycrb_j = Σ_subtree(j) I_i` (world, about the
//! origin), `M[j][k] = M[k][j] = S_k · (Ycrb_j S_j)` for every ancestor k of j (k = j included);
//! all other entries are zero.

use super::kinematics::joint_world;
use crate::data::Data;
use crate::model::Model;
use crate::spatial::SpatialInertia;

/// Computes the mass matrix at `q` (nv) into `data.mass_matrix` (nv × nv, symmetric positive
/// definite when every joint moves some mass; units kg, kg·m, kg·m²). Also fills `data.omi`,
/// `data.s`, `data.inertia`, `data.ycrb` and `data.dfda` (= Ycrb_j S_j).
pub fn crba(model: &Model, data: &mut Data, q: &[f64]) {
    let nv = model.nv();
    debug_assert!(q.len() == nv && data.nv == nv);
    for (i, &qi) in q.iter().enumerate().take(nv) {
        joint_world(model, data, i, qi);
        let inertia = SpatialInertia::from_body(&model.joints[i].body, &data.omi[i]);
        data.inertia[i] = inertia;
        data.ycrb[i] = inertia;
    }
    for i in (0..nv).rev() {
        if let Some(p) = model.joints[i].parent {
            let y = data.ycrb[i];
            data.ycrb[p] += y;
        }
    }
    let m = &mut data.mass_matrix;
    m.fill_zero();
    for j in 0..nv {
        let fj = data.ycrb[j].mul_motion(&data.s[j]);
        data.dfda[j] = fj;
        let mut k = Some(j);
        while let Some(kk) = k {
            let x = data.s[kk].dot(&fj);
            m.data[j * nv + kk] = x;
            m.data[kk * nv + j] = x;
            k = model.joints[kk].parent;
        }
    }
}
