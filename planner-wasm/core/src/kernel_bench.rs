//! Timing of the rigid-body kernels on random seeded states. Not a test: it measures, it does
//! not check. The clock is injected because `std::time::Instant` is unavailable on
//! `wasm32-unknown-unknown`; natively pass a closure over `Instant`, in the browser
//! `performance.now()`.

use crate::algorithm::{
    balance_derivatives, balance_residual, centroidal_momentum, centroidal_momentum_derivative,
    com_jacobian, crba, forward_kinematics, frame_jacobian, rnea, rnea_derivatives, ContactForce,
};
use crate::data::Data;
use crate::model::Model;
use crate::rng::SplitMix64;
use std::hint::black_box;

/// Mean time of one call of one kernel.
#[derive(Clone, Debug, PartialEq)]
pub struct KernelTiming {
    /// Kernel name, e.g. "rnea".
    pub name: String,
    /// Mean wall time per call (µs).
    pub microseconds: f64,
}

const STATES: usize = 8;

/// A kernel under test: called with (q, v, a, workspace).
type Kernel<'a> = dyn FnMut(&[f64], &[f64], &[f64], &mut Data) + 'a;

/// Times each kernel `iterations` times (at least once) on `STATES` random seeded states
/// (q, v, a uniform in [−1, 1]; a contact force at every end-effector contact point) and returns
/// the mean time per call. `now` returns a monotonic time in milliseconds. Prints nothing.
/// Kernels: forward kinematics, all frame Jacobians (kinematics + one 6 × nv Jacobian per frame),
/// CoM + Jacobian, centroidal momentum, centroidal momentum derivative, RNEA, RNEA derivatives,
/// CRBA, balance residual, balance derivatives.
pub fn run_kernel_bench(
    model: &Model,
    iterations: usize,
    now: &dyn Fn() -> f64,
) -> Vec<KernelTiming> {
    let nv = model.nv();
    let iterations = iterations.max(1);
    let mut rng = SplitMix64::new(0x5EED);
    let mut states = Vec::with_capacity(STATES);
    for _ in 0..STATES {
        let mut x = vec![0.0; 3 * nv];
        rng.fill(&mut x, 1.0);
        states.push(x);
    }
    let mut contacts = Vec::new();
    for ee in &model.end_effectors {
        let Some(frame) = model.frames.get(ee.frame) else {
            continue;
        };
        for p in &ee.contact_points {
            let point = frame.placement.transform_point3(*p);
            let force = rng.vec3(50.0) + glam::DVec3::new(0.0, 0.0, 200.0);
            contacts.push(ContactForce {
                joint: frame.joint,
                point,
                force,
            });
        }
    }
    let mut data = Data::new(model);
    let mut jac = vec![0.0; 6 * nv];
    let mut timings = Vec::new();
    let mut time = |name: &str, f: &mut Kernel| {
        // One warm-up pass over the states, then the timed loop.
        for s in &states {
            f(&s[..nv], &s[nv..2 * nv], &s[2 * nv..], &mut data);
        }
        let t0 = now();
        for it in 0..iterations {
            let s = &states[it % STATES];
            f(&s[..nv], &s[nv..2 * nv], &s[2 * nv..], &mut data);
        }
        let t1 = now();
        black_box(&data);
        timings.push(KernelTiming {
            name: name.to_string(),
            microseconds: (t1 - t0) * 1e3 / iterations as f64,
        });
    };
    time("forward_kinematics", &mut |q, _, _, d| {
        forward_kinematics(model, d, q)
    });
    time("frame_jacobians_all", &mut |q, _, _, d| {
        forward_kinematics(model, d, q);
        for f in 0..model.frames.len() {
            frame_jacobian(model, d, f, &mut jac);
            black_box(&jac);
        }
    });
    time("com_jacobian", &mut |q, _, _, d| {
        black_box(com_jacobian(model, d, q));
    });
    time("centroidal_momentum", &mut |q, v, _, d| {
        black_box(centroidal_momentum(model, d, q, v));
    });
    time("centroidal_momentum_derivative", &mut |q, v, a, d| {
        black_box(centroidal_momentum_derivative(model, d, q, v, a));
    });
    time("rnea", &mut |q, v, a, d| {
        black_box(rnea(model, d, q, v, a, &contacts));
    });
    time("rnea_derivatives", &mut |q, v, a, d| {
        rnea_derivatives(model, d, q, v, a, &contacts)
    });
    time("crba", &mut |q, _, _, d| crba(model, d, q));
    time("balance_residual", &mut |q, v, a, d| {
        black_box(balance_residual(model, d, q, v, a, &contacts));
    });
    time("balance_derivatives", &mut |q, v, a, d| {
        black_box(balance_derivatives(model, d, q, v, a, &contacts));
    });
    timings
}
