//! Centre of mass, total mass and the centre-of-mass Jacobian.
//!
//! Column k of the Jacobian is the velocity of the subtree's centre of mass per unit velocity of
//! joint k, weighted by the subtree's share of the mass:
//! `J_com[:, k] = (m_k S_k.linear + S_k.angular × Σ_subtree m_i c_i) / m_total`.

use super::kinematics::joint_world;
use crate::data::Data;
use crate::model::Model;

/// Centre of mass (m, world) at `q` (nv); also writes `data.com`, `data.mass` (kg), `data.omi`,
/// `data.s`. A massless model gives the origin.
pub fn center_of_mass(model: &Model, data: &mut Data, q: &[f64]) -> glam::DVec3 {
    let nv = model.nv();
    debug_assert!(q.len() == nv && data.nv == nv);
    let mut mass = 0.0;
    let mut moment = glam::DVec3::ZERO;
    for (i, &qi) in q.iter().enumerate().take(nv) {
        joint_world(model, data, i, qi);
        let body = &model.joints[i].body;
        mass += body.mass;
        moment += data.omi[i].transform_point3(body.com) * body.mass;
    }
    data.mass = mass;
    data.com = if mass > 0.0 {
        moment / mass
    } else {
        glam::DVec3::ZERO
    };
    data.com
}

/// Centre of mass (m, world) of the placements already in `data.omi` (after forward
/// kinematics), without recomputing them; the origin for a massless model.
pub fn center_of_mass_placed(model: &Model, data: &Data) -> glam::DVec3 {
    let (mut mass, mut moment) = (0.0, glam::DVec3::ZERO);
    for (joint, pose) in model.joints.iter().zip(&data.omi) {
        mass += joint.body.mass;
        moment += pose.transform_point3(joint.body.com) * joint.body.mass;
    }
    if mass > 0.0 {
        moment / mass
    } else {
        glam::DVec3::ZERO
    }
}

/// Fills `data.sub_mass` and `data.sub_first_moment` from `data.omi` (subtree sums).
pub(crate) fn subtree_mass(model: &Model, data: &mut Data) {
    let nv = model.nv();
    for i in 0..nv {
        let body = &model.joints[i].body;
        data.sub_mass[i] = body.mass;
        data.sub_first_moment[i] = data.omi[i].transform_point3(body.com) * body.mass;
    }
    for i in (0..nv).rev() {
        if let Some(p) = model.joints[i].parent {
            data.sub_mass[p] += data.sub_mass[i];
            let h = data.sub_first_moment[i];
            data.sub_first_moment[p] += h;
        }
    }
}

/// Writes the 3 × nv centre-of-mass Jacobian into `data.jcom` from `data.s` and the subtree
/// sums (zero when the model has no mass).
pub(crate) fn fill_com_jacobian(model: &Model, data: &mut Data) {
    let nv = model.nv();
    let inv = if data.mass > 0.0 {
        1.0 / data.mass
    } else {
        0.0
    };
    for k in 0..nv {
        let s = data.s[k];
        let col = (s.linear * data.sub_mass[k] + s.angular.cross(data.sub_first_moment[k])) * inv;
        data.jcom.data[k] = col.x;
        data.jcom.data[nv + k] = col.y;
        data.jcom.data[2 * nv + k] = col.z;
    }
}

/// Centre of mass (m, world) and its 3 × nv Jacobian `data.jcom` (ċ = J v, world axes) at `q`.
/// Also writes `data.com`, `data.mass`, `data.omi`, `data.s`, `data.sub_mass`,
/// `data.sub_first_moment`.
pub fn com_jacobian(model: &Model, data: &mut Data, q: &[f64]) -> glam::DVec3 {
    let nv = model.nv();
    debug_assert!(q.len() == nv && data.nv == nv);
    for (i, &qi) in q.iter().enumerate().take(nv) {
        joint_world(model, data, i, qi);
    }
    subtree_mass(model, data);
    let roots = model
        .joints
        .iter()
        .enumerate()
        .filter(|(_, j)| j.parent.is_none());
    let (mut mass, mut moment) = (0.0, glam::DVec3::ZERO);
    for (i, _) in roots {
        mass += data.sub_mass[i];
        moment += data.sub_first_moment[i];
    }
    data.mass = mass;
    data.com = if mass > 0.0 {
        moment / mass
    } else {
        glam::DVec3::ZERO
    };
    fill_com_jacobian(model, data);
    data.com
}
