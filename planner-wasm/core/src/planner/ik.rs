//! Inverse kinematics by damped least squares (Levenberg–Marquardt) over the configuration q.
//!
//! **Residuals** (stacked, each row multiplied by its weight; the cost is ½‖r‖²):
//! - point goals: `w (p − t)` (3 rows, m) for a point `p` fixed on a body and a world target `t`;
//! - plane goals: `w n·(p − s)` (1 row, m) for a point that must lie on the plane through `s`
//!   with unit normal `n`;
//! - penetration: `w (δ − sd)` (1 row per capsule–piece pair with signed distance `sd` below the
//!   margin `δ`, m), whose Jacobian row is `−w n·∂a/∂q` for the capsule's axis point `a` and the
//!   normal `n` from the scene to the capsule (`crate::collision`); the rows come and go as
//!   contacts appear, so the cost is piecewise smooth;
//! - regularisation: `w_r (q − q_ref)` (one row per free joint, rad or m), which keeps the answer
//!   close to the reference pose.
//!
//! **Step.** `(JᵀJ + λ (diag(JᵀJ) + ε)) δ = −Jᵀ r` by Cholesky (`Mat::cholesky_solve`); the step
//! is clamped into the joint bounds (joints at a bound that the gradient pushes outwards are held
//! for the step: an active set) and accepted when the cost drops (λ shrinks), otherwise λ
//! grows and the step is retried. Joints outside `free` do not move.
//!
//! **Stopping.** Converged when every point goal is within `point_tolerance` (m), every plane goal
//! within it, and no capsule penetrates deeper than `penetration_tolerance` (m), or when the cost
//! stops decreasing (a local minimum: an unreachable target ends at the closest pose reachable
//! and is reported in `IkResult`, not looped on), or after `max_iterations` tries. Never panics:
//! sizes are checked and non-finite inputs are errors.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::algorithm::{forward_kinematics, world_point_jacobian};
use crate::collision::{CapsuleSceneQuery, SceneContact, WorldCapsule};
use crate::data::Data;
use crate::dense::Mat;
use crate::error::{Error, Result};
use crate::model::Model;
use crate::scene::Scene;

/// A point fixed on the body of `joint` (given in that joint's frame, m) that should reach the
/// world point `target` (m). Residual `weight · (p − target)`, 3 rows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointGoal {
    /// Joint whose body carries the point.
    pub joint: usize,
    /// The point in the joint's frame (m).
    pub local: DVec3,
    /// World target (m).
    pub target: DVec3,
    /// Weight (1/m scale of the row; > 0).
    pub weight: f64,
}

/// A point fixed on the body of `joint` (joint frame, m) that should lie on the world plane
/// through `point` (m) with unit `normal`. Residual `weight · normal·(p − point)`, 1 row.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaneGoal {
    /// Joint whose body carries the point.
    pub joint: usize,
    /// The point in the joint's frame (m).
    pub local: DVec3,
    /// A point of the plane (m, world).
    pub point: DVec3,
    /// Unit plane normal (world).
    pub normal: DVec3,
    /// Weight (> 0).
    pub weight: f64,
}

/// Push the model's capsules out of a scene: one row `weight · (margin − sd)` per capsule–piece
/// pair closer than `margin` (m). Capsules with `skip[i]` set (index into `Model::capsules`) are
/// left out (those of limbs in contact).
#[derive(Clone, Debug)]
pub struct PenetrationGoal<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// Per capsule of the model: leave it out. Shorter than the capsule list means "not skipped".
    pub skip: Vec<bool>,
    /// Clearance wanted (m, >= 0).
    pub margin: f64,
    /// Weight (> 0).
    pub weight: f64,
}

/// An inverse-kinematics problem over the model's q (nv entries).
#[derive(Clone, Debug)]
pub struct IkProblem<'a> {
    /// The character.
    pub model: &'a Model,
    /// Reference configuration (nv) of the regularisation.
    pub q_ref: Vec<f64>,
    /// Weight of the regularisation rows `q − q_ref` (per rad or m, >= 0).
    pub regularization: f64,
    /// Point goals.
    pub points: Vec<PointGoal>,
    /// Plane goals.
    pub planes: Vec<PlaneGoal>,
    /// Optional penetration rows.
    pub penetration: Option<PenetrationGoal<'a>>,
    /// Per joint (nv): whether the solver may move it.
    pub free: Vec<bool>,
    /// Per joint (nv): lower bound (rad or m; may be −inf).
    pub lower: Vec<f64>,
    /// Per joint (nv): upper bound (rad or m; may be +inf).
    pub upper: Vec<f64>,
}

impl<'a> IkProblem<'a> {
    /// A problem without goals: every joint free, regularisation weight 1e-3, bounds the model's
    /// joint limits widened to include `q_ref` (a joint that starts outside its range may move back
    /// towards it but never further out).
    pub fn new(model: &'a Model, q_ref: &[f64]) -> Self {
        let (lower, upper) = model
            .joints
            .iter()
            .zip(q_ref.iter().chain(std::iter::repeat(&0.0)))
            .map(|(j, &q)| (j.limits.lower.min(q), j.limits.upper.max(q)))
            .unzip();
        IkProblem {
            model,
            q_ref: q_ref.to_vec(),
            regularization: 1e-3,
            points: Vec::new(),
            planes: Vec::new(),
            penetration: None,
            free: vec![true; model.nv()],
            lower,
            upper,
        }
    }
}

/// Settings of [`solve_ik`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct IkSettings {
    /// Largest number of LM steps tried (accepted or not).
    pub max_iterations: usize,
    /// Point and plane goals count as met within this distance (m).
    pub point_tolerance: f64,
    /// Penetration deeper than this (m) keeps the solver going.
    pub penetration_tolerance: f64,
    /// Initial damping, relative to the largest diagonal entry of JᵀJ.
    pub initial_damping: f64,
    /// Stop when an accepted step lowers the cost by less than this fraction.
    pub min_relative_decrease: f64,
    /// When the solver stalls with goals unmet (the regularisation pulls against them), move the
    /// regularisation's reference to the current pose and continue, at most this many times
    /// (a proximal-point continuation: reachable goals are then met exactly). Stops early when a
    /// round improves the worst goal error by less than 10 %.
    pub max_reanchors: usize,
}

impl Default for IkSettings {
    fn default() -> Self {
        IkSettings {
            max_iterations: 200,
            point_tolerance: 1e-4,
            penetration_tolerance: 1e-3,
            initial_damping: 1e-3,
            min_relative_decrease: 1e-10,
            max_reanchors: 8,
        }
    }
}

/// The answer of [`solve_ik`].
#[derive(Clone, Debug, PartialEq)]
pub struct IkResult {
    /// The configuration found (nv).
    pub q: Vec<f64>,
    /// LM steps tried.
    pub iterations: usize,
    /// True when all goals are met within the tolerances (see the module documentation).
    pub converged: bool,
    /// Largest distance (m) of a point goal's point from its target.
    pub max_point_error: f64,
    /// Largest |n·(p − s)| (m) over the plane goals.
    pub max_plane_error: f64,
    /// Deepest penetration (m, >= 0) of a capsule counted by the penetration goal.
    pub penetration: f64,
    /// Final cost ½‖r‖².
    pub cost: f64,
}

/// Reusable buffers of the solver (one per thread).
pub struct IkWorkspace {
    data: Data,
    query: CapsuleSceneQuery,
    contacts: Vec<SceneContact>,
    jp: Vec<f64>,
}

impl IkWorkspace {
    /// Buffers for `model`.
    pub fn new(model: &Model) -> Self {
        IkWorkspace {
            data: Data::new(model),
            query: CapsuleSceneQuery::new(),
            contacts: Vec::new(),
            jp: vec![0.0; 3 * model.nv()],
        }
    }
}

/// Measures of one evaluation.
#[derive(Clone, Copy, Debug, Default)]
struct Measures {
    point: f64,
    plane: f64,
    penetration: f64,
}

/// Fills `r` (cleared) with the weighted residuals at `q` and, when given, `jac` with their
/// Jacobian (rows of nv, appended in the same order). Public for tests and for callers that want
/// the cost of a pose: returns the cost ½‖r‖².
pub fn ik_residuals(
    problem: &IkProblem,
    ws: &mut IkWorkspace,
    q: &[f64],
    r: &mut Vec<f64>,
    jac: Option<&mut Vec<f64>>,
) -> f64 {
    evaluate(problem, ws, q, r, jac).0
}

fn evaluate(
    problem: &IkProblem,
    ws: &mut IkWorkspace,
    q: &[f64],
    r: &mut Vec<f64>,
    mut jac: Option<&mut Vec<f64>>,
) -> (f64, Measures) {
    let model = problem.model;
    let nv = model.nv();
    r.clear();
    if let Some(j) = jac.as_mut() {
        j.clear();
    }
    let mut m = Measures::default();
    forward_kinematics(model, &mut ws.data, q);
    let data = &ws.data;
    for g in &problem.points {
        let p = data.omi[g.joint].transform_point3(g.local);
        let e = p - g.target;
        m.point = m.point.max(e.length());
        r.extend([g.weight * e.x, g.weight * e.y, g.weight * e.z]);
        if let Some(j) = jac.as_mut() {
            world_point_jacobian(model, data, g.joint, p, &mut ws.jp);
            j.extend(ws.jp.iter().map(|v| v * g.weight));
        }
    }
    for g in &problem.planes {
        let p = data.omi[g.joint].transform_point3(g.local);
        let h = g.normal.dot(p - g.point);
        m.plane = m.plane.max(h.abs());
        r.push(g.weight * h);
        if let Some(j) = jac.as_mut() {
            world_point_jacobian(model, data, g.joint, p, &mut ws.jp);
            let (x, rest) = ws.jp.split_at(nv);
            let (y, z) = rest.split_at(nv);
            j.extend(
                (0..nv).map(|k| {
                    g.weight * (g.normal.x * x[k] + g.normal.y * y[k] + g.normal.z * z[k])
                }),
            );
        }
    }
    if let Some(pen) = &problem.penetration {
        for (i, c) in model.capsules.iter().enumerate() {
            if pen.skip.get(i).copied().unwrap_or(false) {
                continue;
            }
            let cap = WorldCapsule::of_body(c, data);
            ws.query
                .contacts(pen.scene, &cap, pen.margin.max(0.0), &mut ws.contacts);
            for sc in &ws.contacts {
                let gap = pen.margin - sc.signed_distance;
                if gap <= 0.0 {
                    continue;
                }
                m.penetration = m.penetration.max(sc.depth);
                r.push(pen.weight * gap);
                if let Some(j) = jac.as_mut() {
                    world_point_jacobian(model, data, c.joint, sc.axis_point, &mut ws.jp);
                    let n = sc.normal;
                    let (x, rest) = ws.jp.split_at(nv);
                    let (y, z) = rest.split_at(nv);
                    j.extend((0..nv).map(|k| -pen.weight * (n.x * x[k] + n.y * y[k] + n.z * z[k])));
                }
            }
        }
    }
    for k in 0..nv {
        if problem.free[k] {
            r.push(problem.regularization * (q[k] - problem.q_ref[k]));
            if let Some(j) = jac.as_mut() {
                j.extend((0..nv).map(|c| if c == k { problem.regularization } else { 0.0 }));
            }
        }
    }
    let cost = 0.5 * r.iter().map(|v| v * v).sum::<f64>();
    (cost, m)
}

/// A finite weight >= 0.
fn good_weight(w: f64) -> bool {
    w.is_finite() && w >= 0.0
}

fn check(problem: &IkProblem, q0: &[f64]) -> Result<()> {
    let nv = problem.model.nv();
    let bad = |what: &str, msg: String| Err(Error::new("inverse kinematics", what, msg));
    for (name, len) in [
        ("q0", q0.len()),
        ("q_ref", problem.q_ref.len()),
        ("free", problem.free.len()),
        ("lower", problem.lower.len()),
        ("upper", problem.upper.len()),
    ] {
        if len != nv {
            return bad(name, format!("{len} entries, the model has {nv} joints"));
        }
    }
    if let Some(k) = (0..nv).find(|&k| !q0[k].is_finite() || !problem.q_ref[k].is_finite()) {
        return bad(
            "q0",
            format!("joint {k} ({}) is not finite", problem.model.joints[k].name),
        );
    }
    if let Some(k) = (0..nv).find(|&k| {
        problem.lower[k].is_nan()
            || problem.upper[k].is_nan()
            || problem.lower[k] > problem.upper[k]
    }) {
        return bad("bounds", format!("joint {k}: lower > upper or NaN"));
    }
    for (i, g) in problem.points.iter().enumerate() {
        if g.joint >= nv || !g.local.is_finite() || !g.target.is_finite() || !good_weight(g.weight)
        {
            return bad(
                "point goal",
                format!("goal {i} has a bad joint, point or weight"),
            );
        }
    }
    for (i, g) in problem.planes.iter().enumerate() {
        if g.joint >= nv
            || !g.local.is_finite()
            || !g.point.is_finite()
            || !g.normal.is_finite()
            || !good_weight(g.weight)
        {
            return bad(
                "plane goal",
                format!("goal {i} has a bad joint, point, normal or weight"),
            );
        }
    }
    if !good_weight(problem.regularization) {
        return bad("regularization", "must be finite and >= 0".into());
    }
    Ok(())
}

/// Solves the problem from `q0` (nv). Errors on wrong sizes or non-finite inputs only; an unmet
/// goal is reported in the result (`converged` false, the errors).
pub fn solve_ik(problem: &IkProblem, q0: &[f64], settings: &IkSettings) -> Result<IkResult> {
    check(problem, q0)?;
    let mut current = problem.clone();
    let mut res = solve_once(&current, q0, settings, settings.max_iterations);
    let worst = |r: &IkResult| r.max_point_error.max(r.max_plane_error).max(r.penetration);
    let mut rounds = 0;
    while !res.converged
        && rounds < settings.max_reanchors
        && res.iterations < settings.max_iterations
    {
        rounds += 1;
        current.q_ref.clone_from(&res.q);
        let before = worst(&res);
        let spent = res.iterations;
        let mut next = solve_once(&current, &res.q, settings, settings.max_iterations - spent);
        next.iterations += spent;
        let improved = worst(&next) < 0.9 * before;
        if worst(&next) <= before {
            res = next;
        }
        if !improved {
            break;
        }
    }
    // Report the cost against the caller's reference.
    let mut ws = IkWorkspace::new(problem.model);
    res.cost = evaluate(problem, &mut ws, &res.q, &mut Vec::new(), None).0;
    Ok(res)
}

fn solve_once(problem: &IkProblem, q0: &[f64], settings: &IkSettings, budget: usize) -> IkResult {
    let nv = problem.model.nv();
    let mut ws = IkWorkspace::new(problem.model);
    let clamp = |q: &mut [f64]| {
        for k in 0..nv {
            q[k] = q[k].clamp(problem.lower[k], problem.upper[k]);
        }
    };
    let mut q = q0.to_vec();
    clamp(&mut q);
    let (mut r, mut jac) = (Vec::new(), Vec::new());
    let (mut cost, mut meas) = evaluate(problem, &mut ws, &q, &mut r, Some(&mut jac));
    let done = |m: &Measures| {
        m.point <= settings.point_tolerance
            && m.plane <= settings.point_tolerance
            && m.penetration <= settings.penetration_tolerance
    };
    let mut lambda = -1.0;
    let mut a = Mat::zeros(nv, nv);
    let mut g = vec![0.0; nv];
    let mut trial = vec![0.0; nv];
    let mut r_trial = Vec::new();
    let mut iterations = 0;
    let mut stalled = false;
    while !done(&meas) && iterations < budget && !stalled {
        // Normal equations.
        let rows = r.len();
        a.fill_zero();
        g.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..rows {
            let row = &jac[i * nv..(i + 1) * nv];
            for c in 0..nv {
                if row[c] == 0.0 {
                    continue;
                }
                g[c] += row[c] * r[i];
                for d in c..nv {
                    a[(c, d)] += row[c] * row[d];
                }
            }
        }
        for c in 0..nv {
            for d in 0..c {
                a[(c, d)] = a[(d, c)];
            }
        }
        if lambda < 0.0 {
            let dmax = (0..nv).map(|k| a[(k, k)]).fold(0.0, f64::max);
            lambda = settings.initial_damping.max(1e-12) * dmax.max(1e-12);
        }
        let diag: Vec<f64> = (0..nv).map(|k| a[(k, k)]).collect();
        let mut accepted = false;
        while iterations < budget {
            iterations += 1;
            let mut m = a.clone();
            let mut step: Vec<f64> = g.iter().map(|v| -v).collect();
            for k in 0..nv {
                // Active set: a joint at a bound whose steepest-descent direction points out of
                // the box does not move in this step (otherwise the clamp eats the step).
                let blocked = (q[k] <= problem.lower[k] && g[k] > 0.0)
                    || (q[k] >= problem.upper[k] && g[k] < 0.0);
                if problem.free[k] && !blocked {
                    m[(k, k)] = diag[k] + lambda * (diag[k] + 1e-9);
                } else {
                    for c in 0..nv {
                        m[(k, c)] = 0.0;
                        m[(c, k)] = 0.0;
                    }
                    m[(k, k)] = 1.0;
                    step[k] = 0.0;
                }
            }
            if !m.cholesky_solve(&mut step) || step.iter().any(|v| !v.is_finite()) {
                lambda *= 10.0;
                continue;
            }
            for k in 0..nv {
                trial[k] = q[k] + step[k];
            }
            clamp(&mut trial);
            let (c_new, _) = evaluate(problem, &mut ws, &trial, &mut r_trial, None);
            if c_new < cost {
                let rel = (cost - c_new) / cost.max(1e-300);
                q.copy_from_slice(&trial);
                let (c2, m2) = evaluate(problem, &mut ws, &q, &mut r, Some(&mut jac));
                cost = c2;
                meas = m2;
                lambda = (lambda / 3.0).max(1e-15);
                accepted = true;
                stalled = rel < settings.min_relative_decrease;
                break;
            }
            lambda *= 4.0;
            if lambda > 1e12 {
                break;
            }
        }
        if !accepted {
            stalled = true;
        }
    }
    IkResult {
        converged: done(&meas),
        q,
        iterations,
        max_point_error: meas.point,
        max_plane_error: meas.plane,
        penetration: meas.penetration,
        cost,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithm::forward_kinematics;
    use crate::model::Capsule;
    use crate::rng::SplitMix64;
    use crate::test_models::random_humanoid;

    fn hand(model: &Model) -> usize {
        model
            .end_effectors
            .first()
            .map(|e| model.frames[e.frame].joint)
            .unwrap_or(model.nv() - 1)
    }

    #[test]
    fn reaches_a_reachable_target_exactly() {
        let model = random_humanoid(5);
        let nv = model.nv();
        let mut rng = SplitMix64::new(3);
        let j = hand(&model);
        let local = DVec3::new(0.02, 0.01, -0.05);
        for trial in 0..4 {
            // A target made by a known pose is reachable.
            let mut q_goal = vec![0.0; nv];
            rng.fill(&mut q_goal[6..], 0.4);
            let mut data = Data::new(&model);
            forward_kinematics(&model, &mut data, &q_goal);
            let target = data.omi[j].transform_point3(local);
            let q0 = vec![0.0; nv];
            let mut p = IkProblem::new(&model, &q0);
            p.points.push(PointGoal {
                joint: j,
                local,
                target,
                weight: 1.0,
            });
            let s = IkSettings {
                point_tolerance: 1e-7,
                ..Default::default()
            };
            let res = solve_ik(&p, &q0, &s).unwrap();
            assert!(res.converged, "trial {trial}: {res:?}");
            forward_kinematics(&model, &mut data, &res.q);
            let err = (data.omi[j].transform_point3(local) - target).length();
            assert!(err < 1e-6, "trial {trial}: {err}");
            for k in 0..nv {
                assert!(res.q[k] >= p.lower[k] - 1e-15 && res.q[k] <= p.upper[k] + 1e-15);
            }
        }
    }

    #[test]
    fn unreachable_target_stops_at_the_closest_point() {
        let model = random_humanoid(5);
        let nv = model.nv();
        let j = hand(&model);
        let q0 = vec![0.0; nv];
        let mut p = IkProblem::new(&model, &q0);
        // Only the limb may move (root and torso fixed): a target 10 m away is out of reach.
        let chain = &model.end_effectors[0].chain;
        p.free = (0..nv).map(|k| chain.contains(&k)).collect();
        let mut data = Data::new(&model);
        forward_kinematics(&model, &mut data, &q0);
        let start = data.omi[j].translation;
        let target = start + DVec3::new(10.0, 0.0, 0.0);
        p.points.push(PointGoal {
            joint: j,
            local: DVec3::ZERO,
            target,
            weight: 1.0,
        });
        let res = solve_ik(&p, &q0, &IkSettings::default()).unwrap();
        assert!(!res.converged);
        assert!(res.iterations <= IkSettings::default().max_iterations);
        // It got closer, and the unmoved joints did not move.
        assert!(res.max_point_error < 10.0 - 0.05, "{}", res.max_point_error);
        for k in 0..nv {
            if !p.free[k] {
                assert_eq!(res.q[k], q0[k]);
            }
        }
        // Bad input is an error, not a panic.
        assert!(solve_ik(&p, &q0[1..], &IkSettings::default()).is_err());
        let mut qn = q0.clone();
        qn[7] = f64::NAN;
        assert!(solve_ik(&p, &qn, &IkSettings::default()).is_err());
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let model = crate::test_models::with_body_capsules(random_humanoid(7));
        let scene = Scene::ground_plane(0.6).unwrap();
        let nv = model.nv();
        let mut rng = SplitMix64::new(9);
        let mut q = vec![0.0; nv];
        rng.fill(&mut q, 0.5);
        q[2] = 0.9 - 1.0;
        let j = hand(&model);
        let mut p = IkProblem::new(&model, &vec![0.1; nv]);
        p.regularization = 0.3;
        p.points.push(PointGoal {
            joint: j,
            local: DVec3::new(0.1, 0.0, 0.0),
            target: DVec3::new(0.3, 0.2, 1.0),
            weight: 2.0,
        });
        p.planes.push(PlaneGoal {
            joint: 8,
            local: DVec3::new(0.0, 0.05, 0.0),
            point: DVec3::new(0.0, 0.0, 1.0),
            normal: DVec3::new(0.6, 0.0, 0.8),
            weight: 1.5,
        });
        p.penetration = Some(PenetrationGoal {
            scene: &scene,
            skip: Vec::new(),
            margin: 0.01,
            weight: 0.7,
        });
        let mut ws = IkWorkspace::new(&model);
        let (mut r, mut jac) = (Vec::new(), Vec::new());
        ik_residuals(&p, &mut ws, &q, &mut r, Some(&mut jac));
        let rows = r.len();
        assert!(
            rows > 3 + 1 + nv,
            "the pose must penetrate for the test to mean anything"
        );
        let h = 1e-6;
        let (mut rp, mut rm) = (Vec::new(), Vec::new());
        for k in 0..nv {
            let mut qp = q.clone();
            qp[k] += h;
            ik_residuals(&p, &mut ws, &qp, &mut rp, None);
            qp[k] -= 2.0 * h;
            ik_residuals(&p, &mut ws, &qp, &mut rm, None);
            assert_eq!(rp.len(), rows, "contact set changed under the step");
            for i in 0..rows {
                let fd = (rp[i] - rm[i]) / (2.0 * h);
                let an = jac[i * nv + k];
                assert!(
                    (fd - an).abs() < 1e-6 * (1.0 + an.abs()),
                    "row {i} col {k}: {an} vs {fd}"
                );
            }
        }
    }

    #[test]
    fn pushes_capsules_out_of_the_ground() {
        let mut model = random_humanoid(2);
        model.capsules = vec![Capsule {
            name: "shin".into(),
            joint: hand(&model),
            a: DVec3::ZERO,
            b: DVec3::new(0.0, 0.0, -0.3),
            radius: 0.05,
        }];
        let nv = model.nv();
        let q0 = vec![0.0; nv];
        let mut data = Data::new(&model);
        forward_kinematics(&model, &mut data, &q0);
        let low = data.omi[hand(&model)]
            .transform_point3(DVec3::new(0.0, 0.0, -0.3))
            .z
            - 0.05;
        let scene = Scene::ground_plane(low + 0.04).unwrap();
        let mut p = IkProblem::new(&model, &q0);
        p.penetration = Some(PenetrationGoal {
            scene: &scene,
            skip: Vec::new(),
            margin: 0.0,
            weight: 1.0,
        });
        let res = solve_ik(&p, &q0, &IkSettings::default()).unwrap();
        assert!(res.penetration < 1e-3, "{res:?}");
        assert!(res.converged);
    }
}
