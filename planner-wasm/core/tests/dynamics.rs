//! Tests of the rigid-body kernels: every analytic derivative against central finite
//! differences, and known answers.

#![allow(clippy::needless_range_loop)] // index loops read clearer in matrix tests

use glam::{DQuat, DVec3};
use poise_core::algorithm::*;
use poise_core::data::Data;
use poise_core::dense::Mat;
use poise_core::model::Model;
use poise_core::rng::SplitMix64;
use poise_core::spatial::Force;
use poise_core::test_models::{free_body, pendulum, random_humanoid};

const H: f64 = 1e-6;
const TOL: f64 = 1e-5;

fn state(rng: &mut SplitMix64, nv: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut q = vec![0.0; nv];
    let mut v = vec![0.0; nv];
    let mut a = vec![0.0; nv];
    rng.fill(&mut q, 1.0);
    rng.fill(&mut v, 1.0);
    rng.fill(&mut a, 1.0);
    (q, v, a)
}

/// Random contacts on a few bodies (including the feet and a massless base joint).
fn contacts(rng: &mut SplitMix64, model: &Model) -> Vec<ContactForce> {
    let nv = model.nv();
    let mut out = Vec::new();
    for joint in [0, 5, nv / 2, nv - 1, 12] {
        if joint < nv {
            out.push(ContactForce {
                joint,
                point: rng.vec3(0.3),
                force: rng.vec3(80.0),
            });
        }
    }
    out
}

/// Central finite-difference Jacobian (ny × nx) of `f` at `x0`.
fn fd(x0: &[f64], ny: usize, mut f: impl FnMut(&[f64], &mut [f64])) -> Mat {
    let nx = x0.len();
    let mut m = Mat::zeros(ny, nx);
    let mut x = x0.to_vec();
    let (mut yp, mut ym) = (vec![0.0; ny], vec![0.0; ny]);
    for k in 0..nx {
        x[k] = x0[k] + H;
        f(&x, &mut yp);
        x[k] = x0[k] - H;
        f(&x, &mut ym);
        x[k] = x0[k];
        for r in 0..ny {
            m[(r, k)] = (yp[r] - ym[r]) / (2.0 * H);
        }
    }
    m
}

fn assert_close(name: &str, analytic: &Mat, numeric: &Mat) {
    assert_eq!(
        (analytic.rows, analytic.cols),
        (numeric.rows, numeric.cols),
        "{name}: shape"
    );
    let scale = numeric.max_abs().max(1.0);
    let mut worst = (0.0, 0, 0);
    for r in 0..analytic.rows {
        for c in 0..analytic.cols {
            let e = (analytic[(r, c)] - numeric[(r, c)]).abs();
            if e > worst.0 {
                worst = (e, r, c);
            }
        }
    }
    assert!(
        worst.0 <= TOL * scale,
        "{name}: max error {:.3e} at ({}, {}) (analytic {}, numeric {}), scale {scale:.3e}",
        worst.0,
        worst.1,
        worst.2,
        analytic[(worst.1, worst.2)],
        numeric[(worst.1, worst.2)]
    );
}

fn force6(f: &Force) -> [f64; 6] {
    [
        f.linear.x,
        f.linear.y,
        f.linear.z,
        f.angular.x,
        f.angular.y,
        f.angular.z,
    ]
}

fn models() -> Vec<Model> {
    vec![
        random_humanoid(1),
        random_humanoid(2),
        free_body(3),
        pendulum(2.0, 0.7),
    ]
}

#[test]
fn rnea_derivatives_match_finite_differences() {
    let mut rng = SplitMix64::new(11);
    for model in models() {
        let nv = model.nv();
        let mut data = Data::new(&model);
        let mut scratch = Data::new(&model);
        for _ in 0..3 {
            let (q, v, a) = state(&mut rng, nv);
            let cs = contacts(&mut rng, &model);
            rnea_derivatives(&model, &mut data, &q, &v, &a, &cs);
            let tau = data.tau.clone();
            let expect = rnea(&model, &mut scratch, &q, &v, &a, &cs).to_vec();
            for (x, y) in tau.iter().zip(&expect) {
                assert!(
                    (x - y).abs() <= 1e-12 * (1.0 + y.abs()),
                    "tau from derivative pass"
                );
            }
            let dq = fd(&q, nv, |x, y| {
                y.copy_from_slice(rnea(&model, &mut scratch, x, &v, &a, &cs))
            });
            let dv = fd(&v, nv, |x, y| {
                y.copy_from_slice(rnea(&model, &mut scratch, &q, x, &a, &cs))
            });
            let da = fd(&a, nv, |x, y| {
                y.copy_from_slice(rnea(&model, &mut scratch, &q, &v, x, &cs))
            });
            assert_close(&format!("{} dtau/dq", model.name), &data.dtau_dq, &dq);
            assert_close(&format!("{} dtau/dv", model.name), &data.dtau_dv, &dv);
            assert_close(&format!("{} dtau/da", model.name), &data.mass_matrix, &da);
        }
    }
}

#[test]
fn rnea_matrices_after_the_balance_derivative_pass_equal_a_fresh_rnea_derivative_pass() {
    // Phase 3 runs the derivative pass once (in balance_derivatives) for both.
    let mut rng = SplitMix64::new(12);
    for model in models() {
        let nv = model.nv();
        let (mut a, mut b) = (Data::new(&model), Data::new(&model));
        let (q, v, acc) = state(&mut rng, nv);
        let cs = contacts(&mut rng, &model);
        balance_derivatives(&model, &mut a, &q, &v, &acc, &cs);
        rnea_derivative_matrices(&model, &mut a);
        rnea_derivatives(&model, &mut b, &q, &v, &acc, &cs);
        assert_eq!(a.dtau_dq.data, b.dtau_dq.data, "{}", model.name);
        assert_eq!(a.dtau_dv.data, b.dtau_dv.data, "{}", model.name);
        assert_eq!(a.mass_matrix.data, b.mass_matrix.data, "{}", model.name);
        assert_eq!(a.tau, b.tau, "{}", model.name);
    }
}

#[test]
fn rnea_derivative_products_equal_weights_times_the_matrices() {
    let mut rng = SplitMix64::new(13);
    for model in models() {
        let nv = model.nv();
        let mut data = Data::new(&model);
        let (q, v, acc) = state(&mut rng, nv);
        let cs = contacts(&mut rng, &model);
        rnea_derivatives(&model, &mut data, &q, &v, &acc, &cs);
        // Some weights zero, as for unactuated joints.
        let h: Vec<f64> = (0..nv)
            .map(|j| if j % 3 == 0 { 0.0 } else { rng.normal() })
            .collect();
        let (mut gq, mut gv, mut ga) = (vec![0.5; nv], vec![0.5; nv], vec![0.5; nv]);
        rnea_derivatives_vjp(&model, &mut data, &h, &mut gq, &mut gv, &mut ga);
        for c in 0..nv {
            let col = |m: &Mat| 0.5 + (0..nv).map(|j| h[j] * m.data[j * nv + c]).sum::<f64>();
            for (name, got, want) in [
                ("dq", gq[c], col(&data.dtau_dq)),
                ("dv", gv[c], col(&data.dtau_dv)),
                ("da", ga[c], col(&data.mass_matrix)),
            ] {
                assert!(
                    (got - want).abs() <= 1e-9 * (1.0 + want.abs()),
                    "{} {name}[{c}]: {got} vs {want}",
                    model.name
                );
            }
        }
    }
}

#[test]
fn balance_derivative_products_are_the_weights_times_the_matrices_to_the_bit() {
    // Phase 3 takes gᵀ ∂r/∂(q, v, a) without forming the matrices; summed over the rows in
    // order, as a product with the matrices is, they are the same numbers exactly.
    let mut rng = SplitMix64::new(14);
    for model in models() {
        let nv = model.nv();
        let (mut full, mut fused) = (Data::new(&model), Data::new(&model));
        let (q, v, acc) = state(&mut rng, nv);
        let cs = contacts(&mut rng, &model);
        let r = balance_derivatives(&model, &mut full, &q, &v, &acc, &cs);
        let g: [f64; 6] = std::array::from_fn(|_| rng.normal());
        let (mut gq, mut gv, mut ga) = (vec![f64::NAN; nv], vec![f64::NAN; nv], vec![f64::NAN; nv]);
        let mut seen = None;
        let r2 = balance_derivatives_vjp(
            &model,
            &mut fused,
            &q,
            &v,
            &acc,
            &cs,
            |r| {
                seen = Some(*r);
                g
            },
            [&mut gq, &mut gv, &mut ga],
        );
        assert_eq!(force6(&r), force6(&r2), "{}", model.name);
        assert_eq!(
            seen.map(|s| force6(&s)),
            Some(force6(&r)),
            "{}: the weights see the residual",
            model.name
        );
        for c in 0..nv {
            let col = |m: &Mat| {
                let mut s = 0.0;
                for (row, w) in g.iter().enumerate() {
                    s += m.data[row * nv + c] * w;
                }
                s
            };
            assert_eq!(gq[c], col(&full.dbal_dq), "{} dq[{c}]", model.name);
            assert_eq!(gv[c], col(&full.dbal_dv), "{} dv[{c}]", model.name);
            assert_eq!(ga[c], col(&full.dbal_da), "{} da[{c}]", model.name);
        }
        assert_eq!(full.tau, fused.tau, "{}", model.name);
    }
}

#[test]
fn rnea_contact_derivative_is_minus_jacobian_transpose() {
    let mut rng = SplitMix64::new(12);
    let model = random_humanoid(4);
    let nv = model.nv();
    let mut data = Data::new(&model);
    let (q, v, a) = state(&mut rng, nv);
    let cs = contacts(&mut rng, &model);
    rnea(&model, &mut data, &q, &v, &a, &cs);
    for (ci, c) in cs.iter().enumerate() {
        let mut analytic = Mat::zeros(nv, 3);
        rnea_contact_derivative(&model, &data, c.joint, c.point, &mut analytic.data);
        let f0 = [c.force.x, c.force.y, c.force.z];
        let mut scratch = Data::new(&model);
        let numeric = fd(&f0, nv, |x, y| {
            let mut cs2 = cs.clone();
            cs2[ci].force = DVec3::new(x[0], x[1], x[2]);
            y.copy_from_slice(rnea(&model, &mut scratch, &q, &v, &a, &cs2));
        });
        assert_close("dtau/df", &analytic, &numeric);
        // And it is −Jᵀ of the point Jacobian.
        let mut j = vec![0.0; 3 * nv];
        point_jacobian(&model, &data, c.joint, c.point, &mut j);
        for k in 0..nv {
            for r in 0..3 {
                assert!((analytic[(k, r)] + j[r * nv + k]).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn balance_derivatives_match_finite_differences() {
    let mut rng = SplitMix64::new(13);
    for model in models() {
        let nv = model.nv();
        let mut data = Data::new(&model);
        let mut scratch = Data::new(&model);
        let (q, v, a) = state(&mut rng, nv);
        let cs = contacts(&mut rng, &model);
        let r = balance_derivatives(&model, &mut data, &q, &v, &a, &cs);
        let r2 = balance_residual(&model, &mut scratch, &q, &v, &a, &cs);
        for (x, y) in force6(&r).iter().zip(force6(&r2)) {
            assert!((x - y).abs() <= 1e-12 * (1.0 + y.abs()));
        }
        let mut res = |q: &[f64], v: &[f64], a: &[f64], cs: &[ContactForce], y: &mut [f64]| {
            y.copy_from_slice(&force6(&balance_residual(
                &model,
                &mut scratch,
                q,
                v,
                a,
                cs,
            )));
        };
        let dq = fd(&q, 6, |x, y| res(x, &v, &a, &cs, y));
        let dv = fd(&v, 6, |x, y| res(&q, x, &a, &cs, y));
        let da = fd(&a, 6, |x, y| res(&q, &v, x, &cs, y));
        assert_close(&format!("{} dr/dq", model.name), &data.dbal_dq, &dq);
        assert_close(&format!("{} dr/dv", model.name), &data.dbal_dv, &dv);
        assert_close(&format!("{} dr/da", model.name), &data.dbal_da, &da);
        for (ci, c) in cs.iter().enumerate() {
            let d = balance_contact_derivative(&model, &data, c);
            let analytic = Mat {
                rows: 6,
                cols: 3,
                data: d.iter().flatten().copied().collect(),
            };
            let f0 = [c.force.x, c.force.y, c.force.z];
            let numeric = fd(&f0, 6, |x, y| {
                let mut cs2 = cs.clone();
                cs2[ci].force = DVec3::new(x[0], x[1], x[2]);
                res(&q, &v, &a, &cs2, y);
            });
            assert_close("dr/df", &analytic, &numeric);
        }
    }
}

#[test]
fn com_jacobian_matches_finite_differences_and_velocity() {
    let mut rng = SplitMix64::new(14);
    for model in models() {
        let nv = model.nv();
        let mut data = Data::new(&model);
        let mut scratch = Data::new(&model);
        let (q, v, _) = state(&mut rng, nv);
        let c = com_jacobian(&model, &mut data, &q);
        let c2 = center_of_mass(&model, &mut scratch, &q);
        assert!((c - c2).length() < 1e-12);
        // From the placements forward kinematics left, without recomputing them.
        forward_kinematics(&model, &mut scratch, &q);
        assert!((center_of_mass_placed(&model, &scratch) - c2).length() < 1e-12);
        assert!((data.mass - model.total_mass()).abs() < 1e-12);
        let numeric = fd(&q, 3, |x, y| {
            y.copy_from_slice(&center_of_mass(&model, &mut scratch, x).to_array())
        });
        assert_close("jcom", &data.jcom, &numeric);
        // Linear momentum = m J_com v.
        let mut cdot = [0.0; 3];
        data.jcom.mul_vec(&v, &mut cdot);
        let hg = centroidal_momentum(&model, &mut scratch, &q, &v);
        assert!(
            (hg.linear - DVec3::from_array(cdot) * data.mass).length()
                < 1e-10 * (1.0 + hg.linear.length())
        );
    }
}

#[test]
fn jacobians_match_finite_differences() {
    let mut rng = SplitMix64::new(15);
    let model = random_humanoid(5);
    let nv = model.nv();
    let mut data = Data::new(&model);
    let mut scratch = Data::new(&model);
    let (q, _, _) = state(&mut rng, nv);
    forward_kinematics(&model, &mut data, &q);
    for f in [3, 10, 20, nv - 1, model.frames.len() - 1] {
        let mut j = Mat::zeros(6, nv);
        frame_jacobian(&model, &data, f, &mut j.data);
        let r0 = frame_placement(&model, &data, f).matrix3;
        let numeric = fd(&q, 6, |x, y| {
            forward_kinematics(&model, &mut scratch, x);
            let m = frame_placement(&model, &scratch, f);
            y[..3].copy_from_slice(&m.translation.to_array());
            // Angular velocity from dR Rᵀ (skew part), to first order about R0.
            let w = m.matrix3 * r0.transpose();
            y[3] = 0.5 * (w.y_axis.z - w.z_axis.y);
            y[4] = 0.5 * (w.z_axis.x - w.x_axis.z);
            y[5] = 0.5 * (w.x_axis.y - w.y_axis.x);
        });
        assert_close("frame jacobian", &j, &numeric);
    }
    let p = DVec3::new(0.1, -0.2, 0.3);
    let joint = nv - 4;
    let mut j = Mat::zeros(3, nv);
    point_jacobian(&model, &data, joint, p, &mut j.data);
    let numeric = fd(&q, 3, |x, y| {
        forward_kinematics(&model, &mut scratch, x);
        y.copy_from_slice(&point_position(&scratch, joint, p).to_array());
    });
    assert_close("point jacobian", &j, &numeric);
}

#[test]
fn spatial_velocity_and_acceleration_are_time_derivatives() {
    let mut rng = SplitMix64::new(16);
    let model = random_humanoid(6);
    let nv = model.nv();
    let (q, v, a) = state(&mut rng, nv);
    let mut data = Data::new(&model);
    let mut plus = Data::new(&model);
    let mut minus = Data::new(&model);
    forward_kinematics_va(&model, &mut data, &q, &v, &a);
    let at = |t: f64| {
        let qt: Vec<f64> = (0..nv)
            .map(|i| q[i] + v[i] * t + 0.5 * a[i] * t * t)
            .collect();
        let vt: Vec<f64> = (0..nv).map(|i| v[i] + a[i] * t).collect();
        (qt, vt)
    };
    let (qp, vp) = at(H);
    let (qm, vm) = at(-H);
    forward_kinematics_v(&model, &mut plus, &qp, &vp);
    forward_kinematics_v(&model, &mut minus, &qm, &vm);
    let p = DVec3::new(0.05, 0.1, -0.2);
    for i in 0..nv {
        let da = (plus.v[i] - minus.v[i]) * (0.5 / H) - data.a[i];
        assert!(
            da.angular.length() + da.linear.length() < 1e-6 * (1.0 + data.a[i].linear.length()),
            "a[{i}]"
        );
        let pv = (point_position(&plus, i, p) - point_position(&minus, i, p)) / (2.0 * H);
        assert!((pv - data.v[i].point_velocity(point_position(&data, i, p))).length() < 1e-7);
        let vel = |d: &Data| d.v[i].point_velocity(point_position(d, i, p));
        let pa = (vel(&plus) - vel(&minus)) / (2.0 * H);
        assert!(
            (pa - point_acceleration(&data, i, p)).length() < 1e-6,
            "point acceleration {i}"
        );
    }
}

#[test]
fn centroidal_derivative_matches_trajectory_finite_difference() {
    let mut rng = SplitMix64::new(17);
    for model in models() {
        let nv = model.nv();
        let (q, v, a) = state(&mut rng, nv);
        let mut data = Data::new(&model);
        let dh = centroidal_momentum_derivative(&model, &mut data, &q, &v, &a);
        let hg = data.hg;
        let h_at = |t: f64, d: &mut Data| {
            let qt: Vec<f64> = (0..nv)
                .map(|i| q[i] + v[i] * t + 0.5 * a[i] * t * t)
                .collect();
            let vt: Vec<f64> = (0..nv).map(|i| v[i] + a[i] * t).collect();
            centroidal_momentum(&model, d, &qt, &vt)
        };
        let mut s = Data::new(&model);
        let h0 = h_at(0.0, &mut s);
        assert!((h0.linear - hg.linear).length() + (h0.angular - hg.angular).length() < 1e-12);
        let num = (h_at(H, &mut s) - h_at(-H, &mut s)) * (0.5 / H);
        let scale = 1.0 + dh.linear.length() + dh.angular.length();
        assert!(
            (num.linear - dh.linear).length() < 1e-6 * scale,
            "{}: dp/dt",
            model.name
        );
        assert!(
            (num.angular - dh.angular).length() < 1e-6 * scale,
            "{}: dL/dt",
            model.name
        );
    }
}

#[test]
fn balance_residual_matches_newton_euler_definition() {
    let mut rng = SplitMix64::new(18);
    let model = random_humanoid(7);
    let nv = model.nv();
    let (q, v, a) = state(&mut rng, nv);
    let cs = contacts(&mut rng, &model);
    let mut data = Data::new(&model);
    let mut s = Data::new(&model);
    let r = balance_residual(&model, &mut data, &q, &v, &a, &cs);
    let dh = centroidal_momentum_derivative(&model, &mut s, &q, &v, &a);
    let m = model.total_mass();
    let c = s.com;
    let mut force = model.gravity * m - dh.linear;
    let mut moment = -dh.angular;
    for ct in &cs {
        let p = s.omi[ct.joint].transform_point3(ct.point);
        force += ct.force;
        moment += (p - c).cross(ct.force);
    }
    assert!((r.linear - force).length() < 1e-9 * (1.0 + force.length()));
    assert!((r.angular - moment).length() < 1e-9 * (1.0 + moment.length()));
    // Joint torques are the actuated entries of tau.
    let mut out = vec![0.0; actuated_count(&model)];
    assert_eq!(
        joint_torques(&model, &mut data, &q, &v, &a, &cs, &mut out),
        nv - 6
    );
    assert_eq!(&out[..], &data.tau[6..]);
}

#[test]
fn static_standing_pose_is_balanced_by_least_squares_foot_forces() {
    let model = random_humanoid(9);
    let nv = model.nv();
    let mut q = vec![0.0; nv];
    q[2] = 0.95;
    let zero = vec![0.0; nv];
    let mut data = Data::new(&model);
    let mut cs = Vec::new();
    for ee in &model.end_effectors {
        let frame = &model.frames[ee.frame];
        for p in &ee.contact_points {
            cs.push(ContactForce {
                joint: frame.joint,
                point: frame.placement.transform_point3(*p),
                force: DVec3::ZERO,
            });
        }
    }
    assert_eq!(cs.len(), 8);
    // r(f) = r0 + A f, A = [1 ...; [p − c]× ...]; minimum-norm solution f = Aᵀ (A Aᵀ)⁻¹ (−r0).
    let r0 = force6(&balance_residual(&model, &mut data, &q, &zero, &zero, &cs));
    assert!(
        (r0[2] + 9.81 * model.total_mass()).abs() < 1e-9,
        "gravity alone"
    );
    let blocks: Vec<[[f64; 3]; 6]> = cs
        .iter()
        .map(|c| balance_contact_derivative(&model, &data, c))
        .collect();
    let mut aat = Mat::zeros(6, 6);
    for b in &blocks {
        for i in 0..6 {
            for j in 0..6 {
                aat[(i, j)] += (0..3).map(|k| b[i][k] * b[j][k]).sum::<f64>();
            }
        }
    }
    let mut lambda: Vec<f64> = r0.iter().map(|x| -x).collect();
    assert!(aat.cholesky_solve(&mut lambda));
    for (c, b) in cs.iter_mut().zip(&blocks) {
        let f: Vec<f64> = (0..3)
            .map(|k| (0..6).map(|i| b[i][k] * lambda[i]).sum())
            .collect();
        c.force = DVec3::new(f[0], f[1], f[2]);
    }
    let r = balance_residual(&model, &mut data, &q, &zero, &zero, &cs);
    assert!(
        r.linear.length() < 1e-9 && r.angular.length() < 1e-9,
        "residual {r:?}"
    );
    // The floating base then needs no wrench from the world.
    for (i, t) in data.tau[..6].iter().enumerate() {
        assert!(t.abs() < 1e-9, "base tau[{i}] = {t}");
    }
    let total: DVec3 = cs.iter().map(|c| c.force).sum();
    assert!((total.z - 9.81 * model.total_mass()).abs() < 1e-9);
}

#[test]
fn free_body_known_answers() {
    let model = free_body(21);
    let body = model.joints[5].body;
    let m = body.mass;
    let mut data = Data::new(&model);
    let mut rng = SplitMix64::new(22);
    let (q, _, _) = state(&mut rng, 6);
    let zero = [0.0; 6];
    // Free fall: base acceleration = gravity along the translations gives zero torque.
    let a = [0.0, 0.0, -9.81, 0.0, 0.0, 0.0];
    let tau = rnea(&model, &mut data, &q, &zero, &a, &[]);
    assert!(tau.iter().all(|t| t.abs() < 1e-12), "free fall {tau:?}");
    // At rest: the base must push with −m g, and hold the gravity moment of the offset com.
    let tau = rnea(&model, &mut data, &q, &zero, &zero, &[]).to_vec();
    assert!(tau[0].abs() < 1e-12 && tau[1].abs() < 1e-12 && (tau[2] - 9.81 * m).abs() < 1e-12);
    // Independent answer: the base rotates Rz(q3) Ry(q4) Rx(q5) about the point (q0, q1, q2);
    // the holding moment about that point is (c − o) × (m g up), projected on each axis.
    let o = DVec3::new(q[0], q[1], q[2]);
    let (rz, ry, rx) = (
        DQuat::from_rotation_z(q[3]),
        DQuat::from_rotation_y(q[4]),
        DQuat::from_rotation_x(q[5]),
    );
    let c = o + rz * ry * rx * body.com;
    let moment = (c - o).cross(DVec3::new(0.0, 0.0, 9.81 * m));
    let axes = [DVec3::Z, rz * DVec3::Y, rz * ry * DVec3::X];
    for (k, axis) in axes.iter().enumerate() {
        let t = tau[3 + k];
        assert!(
            (t - axis.dot(moment)).abs() < 1e-12,
            "moment on joint {}: {t}",
            3 + k
        );
    }
    assert!(
        moment.length() > 0.1,
        "the com offset makes the moment non-trivial"
    );
}

#[test]
fn pendulum_known_answers() {
    let (m, l, g) = (2.5, 0.8, 9.81);
    let model = pendulum(m, l);
    let mut data = Data::new(&model);
    for theta in [0.0, 0.3, -1.1, 2.5] {
        let tau = rnea(&model, &mut data, &[theta], &[0.0], &[0.0], &[])[0];
        assert!((tau - m * g * l * f64::sin(theta)).abs() < 1e-12);
        let acc = 1.7;
        let tau = rnea(&model, &mut data, &[theta], &[3.0], &[acc], &[])[0];
        assert!((tau - (m * g * l * f64::sin(theta) + m * l * l * acc)).abs() < 1e-12);
        crba(&model, &mut data, &[theta]);
        assert!((data.mass_matrix[(0, 0)] - m * l * l).abs() < 1e-12);
    }
}

#[test]
fn mass_matrix_is_spd_and_consistent_with_rnea() {
    let mut rng = SplitMix64::new(23);
    for model in models() {
        let nv = model.nv();
        let mut data = Data::new(&model);
        let mut s = Data::new(&model);
        let (q, _, a) = state(&mut rng, nv);
        crba(&model, &mut data, &q);
        let mm = data.mass_matrix.clone();
        for i in 0..nv {
            for j in 0..nv {
                assert_eq!(mm[(i, j)], mm[(j, i)]);
            }
        }
        let zero = vec![0.0; nv];
        let mut ma = vec![0.0; nv];
        mm.mul_vec(&a, &mut ma);
        let t1 = rnea(&model, &mut s, &q, &zero, &a, &[]).to_vec();
        let t0 = rnea(&model, &mut s, &q, &zero, &zero, &[]).to_vec();
        for i in 0..nv {
            assert!((ma[i] - (t1[i] - t0[i])).abs() < 1e-10 * (1.0 + ma[i].abs()));
        }
        rnea_derivatives(&model, &mut s, &q, &zero, &a, &[]);
        assert!(s
            .mass_matrix
            .data
            .iter()
            .zip(&mm.data)
            .all(|(x, y)| (x - y).abs() < 1e-12));
        let mut chol = mm.clone();
        let mut b = vec![1.0; nv];
        // The base's revolute joints carry the whole body and the humanoid has no massless
        // leaf, so M is positive definite.
        assert!(
            chol.cholesky_solve(&mut b),
            "{}: M not positive definite",
            model.name
        );
    }
}

#[test]
fn power_equals_rate_of_energy() {
    let mut rng = SplitMix64::new(24);
    let model = random_humanoid(10);
    let nv = model.nv();
    let (q, v, a) = state(&mut rng, nv);
    let mut data = Data::new(&model);
    let tau = rnea(&model, &mut data, &q, &v, &a, &[]).to_vec();
    let power: f64 = tau.iter().zip(&v).map(|(t, x)| t * x).sum();
    let energy = |t: f64, d: &mut Data| {
        let qt: Vec<f64> = (0..nv)
            .map(|i| q[i] + v[i] * t + 0.5 * a[i] * t * t)
            .collect();
        let vt: Vec<f64> = (0..nv).map(|i| v[i] + a[i] * t).collect();
        centroidal_momentum(&model, d, &qt, &vt);
        let kinetic: f64 = (0..nv).map(|i| 0.5 * d.v[i].dot(&d.h[i])).sum();
        kinetic - d.mass * model.gravity.dot(d.com)
    };
    let mut s = Data::new(&model);
    let rate = (energy(H, &mut s) - energy(-H, &mut s)) / (2.0 * H);
    assert!(
        (rate - power).abs() < 1e-6 * (1.0 + power.abs()),
        "power {power} vs {rate}"
    );
}

#[test]
fn kernel_bench_reports_every_kernel() {
    let model = random_humanoid(3);
    let t0 = std::time::Instant::now();
    let now = move || t0.elapsed().as_secs_f64() * 1e3;
    let timings = poise_core::kernel_bench::run_kernel_bench(&model, 3, &now);
    assert_eq!(timings.len(), 10);
    assert!(timings
        .iter()
        .all(|t| t.microseconds.is_finite() && t.microseconds >= 0.0));
}
