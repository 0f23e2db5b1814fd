//! Centroidal momentum `h_G = (linear momentum, angular momentum about the centre of mass)` and
//! its time derivative, world axes.
//!
//! With the world spatial momentum at the origin `H = Σ I_i v_i = (n_O, p)`, the angular
//! momentum about the centre of mass c is `L_G = n_O − c × p`. Its derivative uses
//! `Ḣ = Σ (I_i a_i + v_i ×* I_i v_i)` (a_i without gravity): `ṗ = Ḣ.linear` and
//! `L̇_G = Ḣ.angular − c × ṗ` (the term ċ × p vanishes since p = m ċ).

use super::kinematics::{forward_kinematics_v, forward_kinematics_va};
use crate::data::Data;
use crate::model::Model;
use crate::spatial::{Force, SpatialInertia};

fn finish(data: &mut Data, mass: f64, moment: glam::DVec3, h: Force) -> Force {
    data.mass = mass;
    data.com = if mass > 0.0 {
        moment / mass
    } else {
        glam::DVec3::ZERO
    };
    data.hg = Force::new(h.moment_about(data.com), h.linear);
    data.hg
}

/// Centroidal momentum at `(q, v)` (nv each): returned `Force` has `linear` = linear momentum
/// (kg·m/s) and `angular` = angular momentum about the centre of mass (kg·m²/s), world axes.
/// Also writes `data.hg`, `data.com`, `data.mass`, kinematics, `data.inertia`, `data.h`.
pub fn centroidal_momentum(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Force {
    forward_kinematics_v(model, data, q, v);
    let (mut mass, mut moment, mut h) = (0.0, glam::DVec3::ZERO, Force::ZERO);
    for i in 0..model.nv() {
        let inertia = SpatialInertia::from_body(&model.joints[i].body, &data.omi[i]);
        let hi = inertia.mul_motion(&data.v[i]);
        data.inertia[i] = inertia;
        data.h[i] = hi;
        mass += inertia.mass;
        moment += inertia.first_moment;
        h += hi;
    }
    finish(data, mass, moment, h)
}

/// Time derivative of the centroidal momentum at `(q, v, a)` (nv each): `linear` = ṗ (N),
/// `angular` = L̇_G (N·m), world axes. Also writes `data.dhg` and everything
/// [`centroidal_momentum`] writes (`data.hg` included), and `data.a`.
pub fn centroidal_momentum_derivative(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
) -> Force {
    forward_kinematics_va(model, data, q, v, a);
    let (mut mass, mut moment, mut h, mut dh) = (0.0, glam::DVec3::ZERO, Force::ZERO, Force::ZERO);
    for i in 0..model.nv() {
        let inertia = SpatialInertia::from_body(&model.joints[i].body, &data.omi[i]);
        let vi = data.v[i];
        let hi = inertia.mul_motion(&vi);
        data.inertia[i] = inertia;
        data.h[i] = hi;
        mass += inertia.mass;
        moment += inertia.first_moment;
        h += hi;
        dh += inertia.mul_motion(&data.a[i]) + vi.cross_force(&hi);
    }
    finish(data, mass, moment, h);
    data.dhg = Force::new(dh.moment_about(data.com), dh.linear);
    data.dhg
}
