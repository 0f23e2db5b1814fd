//! Phase 2: collision-free planning of the free limbs (the paper's Sec. 4.2, Eq. 1-2).
//!
//! In each segment between two key poses only the joints on the chains of end-effectors without
//! an active contact move (plus any the caller adds); the key poses themselves stay fixed. The
//! cost is the mean over the segment's samples of `w_col C_col(q_t) + w_acc ‖q̈_t‖²`, plus a small
//! pull towards the initial trajectory, minimised by L-BFGS with box constraints (joint position
//! and velocity limits) using the exact gradient of `collision_cost`.
//!
//! Because key poses are fixed, segments are independent problems: they run in parallel, and in
//! each, restart 0 starts from the phase-1 trajectory; only if it does not come out collision-free
//! do `restarts − 1` seeded, perturbed starts run (in parallel) and the best is kept — the
//! paper's parallel stochastic optimisation (after Park et al. 2012). Every restart has its own
//! seed, so the result is the same for any thread count.

use std::ops::ControlFlow;

use crate::algorithm::forward_kinematics;
use crate::collision::{self_collisions, SelfCollisionPairs, WorldCapsule};
use crate::data::Data;
use crate::model::Model;
use crate::optim::lbfgsb::{minimize, LbfgsbSettings};
use crate::parallel::par_range;
use crate::planner::collision_cost::{skipped_allowance, CollisionCost, CollisionWorkspace};
use crate::planner::control::{Control, Progress};
use crate::planner::keyframe_vars::{KeyframeVars, Slot};
use crate::rng::SplitMix64;
use crate::scene::Scene;
use crate::trajectory::{HermiteWeights, Trajectory};

/// Settings of phase 2.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct CollisionFreeSettings {
    /// Starts per segment (the first unperturbed).
    pub restarts: usize,
    /// L-BFGS iterations per start.
    pub max_iterations: usize,
    /// A trajectory is collision-free when no sample penetrates deeper than this (m).
    pub tolerance: f64,
    /// Clearance the cost asks for (m).
    pub margin: f64,
    /// Depth (m) the hand and foot capsules left out of the scene cost (of limbs holding,
    /// taking or leaving a contact) may reach before they cost anything; `None`: they never do.
    /// See `FullDofSettings::contact_limb_allowance`.
    pub contact_limb_allowance: Option<f64>,
    /// Weight of the collision cost (1/m²): 1e4 makes 1 cm of penetration cost 1.
    pub collision_weight: f64,
    /// Weight of squared accelerations (s⁴/rad²).
    pub acceleration_weight: f64,
    /// Weight of the squared distance to the initial keyframes (1/rad²).
    pub deviation_weight: f64,
    /// Standard deviation of the perturbation of restarts (rad, or m for prismatic joints).
    pub noise: f64,
    /// Base seed; restart r of segment j uses a seed derived from (seed, j, r).
    pub seed: u64,
}

impl Default for CollisionFreeSettings {
    fn default() -> Self {
        CollisionFreeSettings {
            restarts: 4,
            max_iterations: 80,
            tolerance: 1e-3,
            margin: 0.01,
            contact_limb_allowance: None,
            collision_weight: 1e4,
            acceleration_weight: 1e-3,
            deviation_weight: 1e-2,
            noise: 0.3,
            seed: 1,
        }
    }
}

/// What moves in one segment and which capsules may touch the scene there.
#[derive(Clone, Debug, PartialEq)]
pub struct SegmentFreedom {
    /// Per joint (nv): true when the joint may move in this segment.
    pub free_joints: Vec<bool>,
    /// Per capsule: true for capsules of limbs in contact through the segment, left out of the
    /// scene cost in its interior keyframe intervals.
    pub skip_scene: Vec<bool>,
    /// ... in its first and last interval, which also leave out the capsules of limbs lifting
    /// off or touching down at its key poses (they touch the scene there by design). In the
    /// interior such a limb swings free: a foot stepping forward must clear the floor.
    pub skip_scene_ends: Vec<bool>,
}

/// How one segment came out.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SegmentReport {
    /// Deepest penetration over the segment's samples before phase 2 (m), of the capsules
    /// and pairs phase 2 can move apart there (`movable_terms`; the metrics count all).
    pub penetration_before: f64,
    /// ... and after (m).
    pub penetration_after: f64,
    /// Starts run (1 when the first came out collision-free or there was nothing to do; the
    /// decision looks at the segment's interior intervals only, see `SegmentObjective::judged`).
    pub starts: usize,
    /// Which start was kept.
    pub chosen: usize,
    /// L-BFGS iterations summed over starts.
    pub iterations: usize,
    /// Whether the kept trajectory is collision-free as far as phase 2 can make it
    /// (`penetration_after` ≤ tolerance).
    pub collision_free: bool,
    /// Its first start was a warm start's guess (`CollisionFreeProblem::warm`).
    pub from_previous: bool,
}

/// The problem of phase 2.
pub struct CollisionFreeProblem<'a> {
    pub model: &'a Model,
    pub scene: &'a Scene,
    pub pairs: &'a SelfCollisionPairs,
    /// Keyframe index of each key pose (n, increasing, first 0, last l − 1).
    pub key_keyframes: &'a [usize],
    /// One per segment (n − 1).
    pub segments: &'a [SegmentFreedom],
    /// Times (s) at which the cost is evaluated (the output frames); sorted.
    pub sample_times: &'a [f64],
    /// Per segment: leave it as it is in the initial trajectory (a warm start already holds its
    /// collision-free keyframes); its report is then empty (no start run). Empty: solve all.
    pub keep: &'a [bool],
    /// A warm start's: the previous plan's collision-free trajectory moved by what the edit
    /// changed in phase 1, and per segment the deepest penetration that plan's phase 2 left
    /// there (`SegmentReport::penetration_after`) when the segment holds the same contacts as
    /// then. See `WarmGuess`.
    pub warm: Option<WarmGuess<'a>>,
}

/// A second starting point for the segments phase 2 solves, from a previous plan (a re-plan
/// after a local edit). A segment starts from it when it costs less than the initial motion;
/// it is done, without the restarts, once its deepest penetration is within the tolerance or
/// no deeper than the previous plan's there: that plan's restarts already searched for a way
/// out, and a segment that cannot be freed (the truck's torso in its wall) would run all of
/// them again for the depth it had.
#[derive(Clone, Copy, Debug)]
pub struct WarmGuess<'a> {
    /// Equal to the initial trajectory at the key poses and the kept segments.
    pub trajectory: &'a Trajectory,
    /// Per segment: the previous deepest penetration (m), `None` where its contacts changed.
    pub depth: &'a [Option<f64>],
}

/// Runs phase 2 on `initial` and returns the collision-free trajectory with a report per segment.
pub fn collision_free(
    problem: &CollisionFreeProblem,
    initial: &Trajectory,
    settings: &CollisionFreeSettings,
    control: &Control,
) -> (Trajectory, Vec<SegmentReport>) {
    let nseg = problem.segments.len();
    let results = par_range(nseg, |j| {
        let keep = problem.keep.get(j).copied().unwrap_or(false);
        (!keep).then(|| solve_segment(problem, initial, j, settings, control))
    });
    let mut out = initial.clone();
    let mut reports = Vec::with_capacity(nseg);
    for (j, result) in results.into_iter().enumerate() {
        let Some((traj, report)) = result else {
            reports.push(SegmentReport {
                penetration_before: 0.0,
                penetration_after: 0.0,
                starts: 0,
                chosen: 0,
                iterations: 0,
                collision_free: true,
                from_previous: false,
            });
            continue;
        };
        let (a, b) = (problem.key_keyframes[j], problem.key_keyframes[j + 1]);
        let nv = initial.nv;
        out.q[(a + 1) * nv..b * nv].copy_from_slice(&traj.q[(a + 1) * nv..b * nv]);
        out.qd[(a + 1) * nv..b * nv].copy_from_slice(&traj.qd[(a + 1) * nv..b * nv]);
        reports.push(report);
    }
    (out, reports)
}

/// Samples of segment j: output frames inside it and its interior keyframes.
fn segment_samples(
    problem: &CollisionFreeProblem,
    traj: &Trajectory,
    j: usize,
) -> Vec<(usize, HermiteWeights, f64)> {
    let (a, b) = (problem.key_keyframes[j], problem.key_keyframes[j + 1]);
    let (t0, t1) = (traj.times[a], traj.times[b]);
    let mut times: Vec<f64> = problem
        .sample_times
        .iter()
        .copied()
        .filter(|t| *t > t0 && *t < t1)
        .collect();
    times.extend(&traj.times[a + 1..b]);
    times.sort_by(f64::total_cmp);
    times.dedup_by(|x, y| (*x - *y).abs() < 1e-9);
    times
        .into_iter()
        .map(|t| {
            let (k, s) = traj.locate(t);
            (
                k,
                HermiteWeights::at(s, traj.times[k + 1] - traj.times[k]),
                t,
            )
        })
        .collect()
}

/// The collision terms phase 2 can change in a segment: a capsule no free joint moves (the
/// torso, while only the arms move) keeps every scene term it has, and a pair of two such
/// capsules keeps its distance, so they are constants. Left in, a torso inside the truck's
/// wall stays the segment's deepest penetration whatever the arms do, and phase 2 runs every
/// restart to its cap for nothing; phase 3, which moves the whole body, takes them (the metrics
/// count them). Returns the scene skip lists (in contact, or unmoved) of the interior intervals
/// and of the first and last, and the pairs kept.
fn movable_terms(
    model: &Model,
    seg: &SegmentFreedom,
    mut pairs: SelfCollisionPairs,
) -> ([Vec<bool>; 2], SelfCollisionPairs) {
    let moved: Vec<bool> = model
        .capsules
        .iter()
        .map(|c| {
            std::iter::successors(Some(c.joint), |&j| model.joints[j].parent)
                .any(|j| seg.free_joints[j])
        })
        .collect();
    let skip = |contact: &[bool]| {
        contact
            .iter()
            .zip(&moved)
            .map(|(&contact, &m)| contact || !m)
            .collect()
    };
    pairs.pairs.retain(|&(i, j)| moved[i] || moved[j]);
    ([skip(&seg.skip_scene), skip(&seg.skip_scene_ends)], pairs)
}

/// The self-collision pairs phase 2 works on in a segment: the problem's, less those that
/// already penetrate at one of the segment's key poses `ends`. Phase 2 cannot move a key pose,
/// and the only way its free chains have to pull such a pair apart between the key poses is to
/// bend what the key poses hold (walk's captured arm lies 3 cm inside the torso capsule at both
/// of its key poses, and phase 2 twisted the spine by 4° to free it for a few frames): those
/// pairs are left to phase 3, which moves the whole body and counts them (metrics count them
/// too).
fn pairs_apart_at_key_poses(
    model: &Model,
    pairs: &SelfCollisionPairs,
    ends: [&[f64]; 2],
) -> SelfCollisionPairs {
    let mut data = Data::new(model);
    let mut touching = vec![];
    let mut contacts = vec![];
    for q in ends {
        forward_kinematics(model, &mut data, q);
        let capsules: Vec<WorldCapsule> = model
            .capsules
            .iter()
            .map(|c| WorldCapsule::of_body(c, &data))
            .collect();
        self_collisions(pairs, &capsules, 0.0, &mut contacts);
        touching.extend(
            contacts
                .iter()
                .filter(|c| c.contact.depth > 0.0)
                .map(|c| (c.i, c.j)),
        );
    }
    SelfCollisionPairs {
        pairs: pairs
            .pairs
            .iter()
            .copied()
            .filter(|p| !touching.contains(p))
            .collect(),
        capsule_count: pairs.capsule_count,
    }
}

struct SegmentObjective<'p, 'a> {
    problem: &'p CollisionFreeProblem<'a>,
    /// The self-collision pairs of this segment (`pairs_apart_at_key_poses`).
    pairs: SelfCollisionPairs,
    vars: KeyframeVars,
    samples: Vec<(usize, HermiteWeights, f64)>,
    x0: Vec<f64>,
    /// Per capsule: left out of the scene terms (in contact, or not moved by the free joints),
    /// in the interior intervals and in the first and last (`SegmentFreedom`).
    skip: [Vec<bool>; 2],
    settings: CollisionFreeSettings,
    /// The segment's key keyframes (a, b).
    span: (usize, usize),
}

struct SegmentWork {
    data: Data,
    col: CollisionWorkspace,
    traj: Trajectory,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    gq: Vec<f64>,
    gqdd: Vec<f64>,
    zeros: Vec<f64>,
}

impl SegmentObjective<'_, '_> {
    /// Cost, the deepest penetration over all samples, and over the samples phase 2 is judged by
    /// (see `judged`).
    fn cost(&self, x: &[f64], grad: Option<&mut [f64]>, w: &mut SegmentWork) -> (f64, f64, f64) {
        let p = self.problem;
        let nv = p.model.nv();
        let cost_fn = CollisionCost {
            model: p.model,
            scene: p.scene,
            pairs: &self.pairs,
            margin: self.settings.margin,
            self_weight: 1.0,
            skipped_allowance: skipped_allowance(self.settings.contact_limb_allowance),
        };
        self.vars.scatter(x, &mut w.traj);
        let inv_n = 1.0 / self.samples.len().max(1) as f64;
        let mut total = 0.0;
        let mut deepest: f64 = 0.0;
        let mut judged: f64 = 0.0;
        let mut grad = grad;
        if let Some(g) = grad.as_deref_mut() {
            g.iter_mut().for_each(|v| *v = 0.0);
        }
        for (k, hw, t) in &self.samples {
            w.traj.eval_into(*t, &mut w.q, &mut w.qd, &mut w.qdd);
            forward_kinematics(p.model, &mut w.data, &w.q);
            w.gq.iter_mut().for_each(|v| *v = 0.0);
            let scale = self.settings.collision_weight * inv_n;
            let r = cost_fn.evaluate(
                &w.data,
                &self.skip[usize::from(self.is_end(*k))],
                &mut w.col,
                grad.is_some().then_some((&mut w.gq[..], scale)),
            );
            let d = r.scene_penetration.max(r.self_penetration);
            deepest = deepest.max(d);
            if self.judged(*k) {
                judged = judged.max(d);
            }
            let acc: f64 = w.qdd.iter().map(|a| a * a).sum();
            total += scale * r.cost + self.settings.acceleration_weight * inv_n * acc;
            if let Some(g) = grad.as_deref_mut() {
                for c in 0..nv {
                    w.gqdd[c] = 2.0 * self.settings.acceleration_weight * inv_n * w.qdd[c];
                }
                self.vars
                    .add_sample_gradient(*k, hw, &w.gq, &w.zeros, &w.gqdd, g);
            }
        }
        let inv_v = 1.0 / self.vars.len().max(1) as f64;
        for (v, (xi, x0)) in x.iter().zip(&self.x0).enumerate() {
            let d = xi - x0;
            total += self.settings.deviation_weight * inv_v * d * d;
            if let Some(g) = grad.as_deref_mut() {
                g[v] += 2.0 * self.settings.deviation_weight * inv_v * d;
            }
        }
        (total, deepest, judged)
    }

    /// Whether a sample of keyframe interval `k` counts when phase 2 decides whether the segment
    /// is collision-free: the first and last interval end at a key pose, which phase 2 cannot
    /// move, so a key pose that penetrates (a captured arm capsule inside the torso) would keep
    /// it restarting to its iteration cap; the interior intervals are what it can change. A
    /// segment of two intervals has no interior: all count.
    fn judged(&self, k: usize) -> bool {
        let (a, b) = self.span;
        b - a < 3 || !self.is_end(k)
    }

    /// Whether keyframe interval `k` is the segment's first or last.
    fn is_end(&self, k: usize) -> bool {
        let (a, b) = self.span;
        k == a || k + 1 == b
    }
}

fn solve_segment(
    problem: &CollisionFreeProblem,
    initial: &Trajectory,
    j: usize,
    settings: &CollisionFreeSettings,
    control: &Control,
) -> (Trajectory, SegmentReport) {
    let model = problem.model;
    let nv = model.nv();
    let (a, b) = (problem.key_keyframes[j], problem.key_keyframes[j + 1]);
    let seg = &problem.segments[j];
    let vars = KeyframeVars::new(nv, initial.len(), |i, _slot, c| {
        i > a && i < b && seg.free_joints[c]
    });
    let samples = segment_samples(problem, initial, j);
    let (skip, pairs) = movable_terms(
        model,
        seg,
        pairs_apart_at_key_poses(model, problem.pairs, [initial.q_at(a), initial.q_at(b)]),
    );
    let objective = SegmentObjective {
        problem,
        pairs,
        x0: vars.gather(initial),
        vars,
        samples,
        skip,
        settings: *settings,
        span: (a, b),
    };
    let work = || SegmentWork {
        data: Data::new(model),
        col: CollisionWorkspace::default(),
        traj: initial.clone(),
        q: vec![0.0; nv],
        qd: vec![0.0; nv],
        qdd: vec![0.0; nv],
        gq: vec![0.0; nv],
        gqdd: vec![0.0; nv],
        zeros: vec![0.0; nv],
    };
    let mut w0 = work();
    let (initial_cost, before, before_judged) = objective.cost(&objective.x0, None, &mut w0);
    let mut report = SegmentReport {
        penetration_before: before,
        penetration_after: before,
        starts: 1,
        chosen: 0,
        iterations: 0,
        collision_free: before <= settings.tolerance,
        from_previous: false,
    };
    // A segment reached after a cancel (or the end of the time budget) keeps its initial motion.
    if before_judged <= settings.tolerance || objective.vars.is_empty() || control.should_stop() {
        return (initial.clone(), report);
    }
    let (lower, upper) = bounds(model, &objective.vars);
    let lbfgs = LbfgsbSettings {
        max_iterations: settings.max_iterations,
        ..Default::default()
    };
    // The depth as good as the previous plan's here (a warm start's), and when a start is done.
    let bar = problem
        .warm
        .and_then(|g| g.depth.get(j).copied().flatten())
        .map(|d| d.max(settings.tolerance));
    let done = |judged: f64, deepest: f64| {
        judged <= settings.tolerance || bar.is_some_and(|bar| deepest <= bar)
    };
    // Each start's (x, cost, deepest judged penetration, iterations, deepest penetration); the
    // first is a warm start's guess when that costs less than the initial motion.
    let guess = problem.warm.and_then(|g| {
        let mut x = objective.vars.gather(g.trajectory);
        crate::optim::lbfgsb::project(&mut x, &lower, &upper);
        let (cost, deepest, judged) = objective.cost(&x, None, &mut w0);
        (cost < initial_cost).then_some((x, cost, judged, 0, deepest))
    });
    report.from_previous = guess.is_some();
    let run = |r: usize| -> (Vec<f64>, f64, f64, usize, f64) {
        let mut w = work();
        let mut x = match (&guess, r) {
            (Some(g), 0) => g.0.clone(),
            _ => objective.x0.clone(),
        };
        // The last evaluation's (judged, deepest) penetration: the accepted step's when the
        // optimiser reports an iteration.
        let last = std::cell::Cell::new((f64::INFINITY, f64::INFINITY));
        if r > 0 {
            let mut rng = SplitMix64::new(
                settings.seed ^ ((j as u64) << 32) ^ (r as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15),
            );
            for (v, xi) in x.iter_mut().enumerate() {
                if objective.vars.owners[v].1 == Slot::Position {
                    *xi += settings.noise * rng.normal();
                }
            }
        }
        let rep = minimize(
            &mut x,
            &lower,
            &upper,
            &lbfgs,
            |x, g| {
                let (c, deepest, judged) = objective.cost(x, Some(g), &mut w);
                last.set((judged, deepest));
                c
            },
            |_, _| {
                let (judged, deepest) = last.get();
                // Only a warm start stops on its bar: a cold start runs on past the tolerance,
                // as it always has, for the clearance its margin asks.
                if control.should_stop() || (bar.is_some() && done(judged, deepest)) {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            },
            || control.should_stop(),
        );
        let (cost, deepest, judged) = objective.cost(&x, None, &mut w);
        (x, cost, judged, rep.iterations, deepest)
    };
    // A guess as good as the previous plan here already is taken as it is.
    let mut best = match &guess {
        Some(g) if bar.is_some() && done(g.2, g.4) => g.clone(),
        _ => run(0),
    };
    report.iterations = best.3;
    if !done(best.2, best.4) && settings.restarts > 1 && !control.should_stop() {
        let others = par_range(settings.restarts - 1, |r| run(r + 1));
        report.starts = settings.restarts;
        for (r, cand) in others.into_iter().enumerate() {
            report.iterations += cand.3;
            let better = match (cand.2 <= settings.tolerance, best.2 <= settings.tolerance) {
                (true, false) => true,
                (false, true) => false,
                (true, true) => cand.1 < best.1,
                (false, false) => cand.2 < best.2,
            };
            if better {
                best = cand;
                report.chosen = r + 1;
            }
        }
    }
    control.report(Progress {
        phase: "phase2",
        fraction: 1.0,
        iteration: j,
        costs: vec![("penetration_m", best.4)],
    });
    let mut traj = initial.clone();
    objective.vars.scatter(&best.0, &mut traj);
    report.penetration_after = best.4;
    report.collision_free = best.4 <= settings.tolerance;
    (traj, report)
}

/// Box bounds of the variables: joint position limits for positions, velocity limits for
/// velocities.
pub fn bounds(model: &Model, vars: &KeyframeVars) -> (Vec<f64>, Vec<f64>) {
    vars.owners
        .iter()
        .map(|&(_, slot, c)| {
            let l = &model.joints[c].limits;
            match slot {
                Slot::Position => (l.lower, l.upper),
                Slot::Velocity => (-l.velocity, l.velocity),
            }
        })
        .unzip()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Capsule, Inertia, Joint, JointKind, JointLimits, Provenance, RootInfo};
    use crate::planner::control::unbounded;
    use crate::planner::min_jerk::{min_jerk, KeyPoses, KeyVelocities};
    use glam::{DAffine3, DMat3, DVec3};

    /// A fixed base (six zero-range root joints) carrying a two-link planar arm in the x-z plane:
    /// shoulder at the origin rotating about y, upper arm and forearm 0.4 m along +x.
    fn arm() -> Model {
        let mut joints = vec![];
        for (i, axis) in [DVec3::X, DVec3::Y, DVec3::Z, DVec3::X, DVec3::Y, DVec3::Z]
            .into_iter()
            .enumerate()
        {
            joints.push(Joint {
                name: format!("root{i}"),
                parent: i.checked_sub(1),
                placement: DAffine3::IDENTITY,
                kind: if i < 3 {
                    JointKind::Prismatic
                } else {
                    JointKind::Revolute
                },
                axis,
                limits: JointLimits {
                    lower: 0.0,
                    upper: 0.0,
                    velocity: 0.0,
                    effort: f64::INFINITY,
                },
                body: Inertia::ZERO,
                actuated: false,
            });
        }
        let body = Inertia {
            mass: 1.0,
            com: DVec3::new(0.2, 0.0, 0.0),
            inertia: DMat3::IDENTITY * 0.01,
        };
        let limits = JointLimits {
            lower: -3.0,
            upper: 3.0,
            velocity: 20.0,
            effort: 100.0,
        };
        joints.push(Joint {
            name: "shoulder".into(),
            parent: Some(5),
            placement: DAffine3::IDENTITY,
            kind: JointKind::Revolute,
            axis: DVec3::Y,
            limits,
            body,
            actuated: true,
        });
        joints.push(Joint {
            name: "elbow".into(),
            parent: Some(6),
            placement: DAffine3::from_translation(DVec3::new(0.4, 0.0, 0.0)),
            kind: JointKind::Revolute,
            axis: DVec3::Y,
            limits,
            body,
            actuated: true,
        });
        let capsule = |name: &str, joint| Capsule {
            name: name.into(),
            joint,
            a: DVec3::new(0.05, 0.0, 0.0),
            b: DVec3::new(0.4, 0.0, 0.0),
            radius: 0.04,
        };
        Model {
            name: "arm".into(),
            joints,
            frames: vec![],
            end_effectors: vec![],
            capsules: vec![capsule("upper", 6), capsule("fore", 7)],
            self_collision_exclusions: vec![(0, 1)],
            payloads: vec![],
            root: RootInfo {
                translation: [0, 1, 2],
                rotation: [3, 4, 5],
                root_link: 5,
            },
            gravity: DVec3::new(0.0, 0.0, -9.81),
            provenance: Provenance::default(),
        }
    }

    /// One box (centre, half extents) as the scene.
    fn one_box(centre: DVec3, half: DVec3) -> Scene {
        let mut sb = crate::scene::SceneBuilder::new();
        sb.add_box("box", DAffine3::from_translation(centre), half)
            .unwrap();
        sb.build().unwrap()
    }

    /// The arm's min-jerk segment from `from` to `to` (shoulder, elbow angles about y; a
    /// negative shoulder angle raises the arm towards +z) in 1 s, with `inserted` keyframes.
    fn arm_segment(model: &Model, from: [f64; 2], to: [f64; 2], inserted: usize) -> Trajectory {
        let nv = model.nv();
        let (mut p0, mut p1) = (vec![0.0; nv], vec![0.0; nv]);
        p0[6..8].copy_from_slice(&from);
        p1[6..8].copy_from_slice(&to);
        let poses = [p0, p1].concat();
        let keys = KeyPoses {
            nv,
            poses: &poses,
            durations: &[1.0],
            free: None,
        };
        min_jerk(&keys, inserted, KeyVelocities::Zero).unwrap()
    }

    /// The times phase 2 samples on the arm's segment, and the tests check.
    fn arm_times() -> Vec<f64> {
        (0..=40).map(|i| i as f64 / 40.0).collect()
    }

    /// Phase 2 on the arm's one segment, both arm joints free.
    fn plan_arm(
        model: &Model,
        scene: &Scene,
        init: &Trajectory,
        settings: &CollisionFreeSettings,
    ) -> (Trajectory, Vec<SegmentReport>) {
        plan_arm_from(model, scene, init, settings, None)
    }

    /// `plan_arm`, with a warm start's guess.
    fn plan_arm_from(
        model: &Model,
        scene: &Scene,
        init: &Trajectory,
        settings: &CollisionFreeSettings,
        warm: Option<WarmGuess>,
    ) -> (Trajectory, Vec<SegmentReport>) {
        let pairs = SelfCollisionPairs::new(model);
        let segments = [SegmentFreedom {
            free_joints: (0..model.nv()).map(|j| j >= 6).collect(),
            skip_scene: vec![false; model.capsules.len()],
            skip_scene_ends: vec![false; model.capsules.len()],
        }];
        let sample_times = arm_times();
        let problem = CollisionFreeProblem {
            model,
            scene,
            pairs: &pairs,
            key_keyframes: &[0, init.len() - 1],
            segments: &segments,
            sample_times: &sample_times,
            keep: &[],
            warm,
        };
        unbounded(|c| collision_free(&problem, init, settings, c))
    }

    #[test]
    fn a_warm_guess_as_free_as_the_previous_plan_is_taken_without_restarts() {
        // A wall the upper arm must cross (its swing passes the horizontal, and the limits keep
        // it from swinging round the back): phase 2 cannot free the segment, and runs all its
        // restarts for the depth it can.
        let model = arm();
        let scene = one_box(DVec3::new(0.55, 0.0, 0.0), DVec3::new(0.45, 0.5, 0.02));
        let init = arm_segment(&model, [-1.2, 0.3], [1.2, -0.3], 4);
        let settings = CollisionFreeSettings::default();
        let (cold, rep) = plan_arm(&model, &scene, &init, &settings);
        let was = rep[0].clone();
        assert!(!was.collision_free, "{was:?}");
        assert_eq!(was.starts, settings.restarts, "{was:?}");
        assert!(!was.from_previous);
        // A re-plan given that result and its depth keeps it, and runs nothing.
        let depth = [Some(was.penetration_after)];
        let warm = WarmGuess {
            trajectory: &cold,
            depth: &depth,
        };
        let (out, rep) = plan_arm_from(&model, &scene, &init, &settings, Some(warm));
        assert_eq!(out, cold);
        assert_eq!((rep[0].starts, rep[0].iterations), (1, 0), "{:?}", rep[0]);
        assert!(rep[0].from_previous);
        assert_eq!(rep[0].penetration_after, was.penetration_after);
        // Where the contacts changed (no depth to match), the guess is only the first start:
        // the restarts run as without it.
        let warm = WarmGuess {
            trajectory: &cold,
            depth: &[None],
        };
        let (_, rep) = plan_arm_from(&model, &scene, &init, &settings, Some(warm));
        assert!(rep[0].from_previous);
        assert_eq!(rep[0].starts, settings.restarts, "{:?}", rep[0]);
        assert!(rep[0].penetration_after <= was.penetration_after + 1e-9);
        // A guess that costs more than the initial motion is not taken.
        let mut bad = cold.clone();
        bad.q
            .iter_mut()
            .skip(6)
            .step_by(model.nv())
            .for_each(|q| *q = 0.0);
        let warm = WarmGuess {
            trajectory: &bad,
            depth: &depth,
        };
        let (_, rep) = plan_arm_from(&model, &scene, &init, &settings, Some(warm));
        assert!(!rep[0].from_previous, "{:?}", rep[0]);
    }

    #[test]
    fn an_arm_swings_around_an_obstacle_and_the_result_is_thread_count_independent() {
        // The arm swings from pointing down-forward to up-forward (shoulder −1.2 → +1.2 rad about
        // y); a post stands in the way of the straight (min-jerk) path at the horizontal.
        let model = arm();
        let scene = one_box(DVec3::new(0.6, 0.0, 0.0), DVec3::new(0.06, 0.3, 0.06));
        let init = arm_segment(&model, [-1.2, 0.3], [1.2, -0.3], 6);
        // Smoothness weighted low: phase 2 trades accelerations against penetration, and the
        // default (tuned on whole plans, where phase 3 finishes the collision removal) keeps 3 cm
        // here rather than whirl the arm; with the weight low it must find the way around.
        let settings = CollisionFreeSettings {
            acceleration_weight: 1e-4,
            ..Default::default()
        };
        let (out, rep) = plan_arm(&model, &scene, &init, &settings);
        assert!(
            rep[0].penetration_before > 0.05,
            "the straight path hits the post: {:?}",
            rep[0]
        );
        assert!(rep[0].collision_free, "{:?}", rep[0]);
        assert!(rep[0].penetration_after <= 1e-3);
        // Key poses are untouched.
        assert_eq!(out.q_at(0), init.q_at(0));
        assert_eq!(out.q_at(out.len() - 1), init.q_at(init.len() - 1));
        // Check every output frame independently of the optimiser's own report.
        let pairs = SelfCollisionPairs::new(&model);
        let mut data = Data::new(&model);
        let mut ws = CollisionWorkspace::default();
        let cost = CollisionCost {
            model: &model,
            scene: &scene,
            pairs: &pairs,
            margin: 0.0,
            self_weight: 1.0,
            skipped_allowance: f64::INFINITY,
        };
        for t in arm_times() {
            forward_kinematics(&model, &mut data, &out.eval(t).q);
            let r = cost.evaluate(&data, &[false, false], &mut ws, None);
            assert!(
                r.scene_penetration <= 1e-3,
                "t = {t}: {}",
                r.scene_penetration
            );
        }
        #[cfg(feature = "parallel")]
        {
            let one = rayon::ThreadPoolBuilder::new()
                .num_threads(1)
                .build()
                .unwrap();
            let (out1, _) = one.install(|| plan_arm(&model, &scene, &init, &settings));
            assert_eq!(
                out1, out,
                "1 thread and N threads give bitwise the same trajectory"
            );
        }
    }

    #[test]
    fn a_key_pose_that_penetrates_does_not_keep_phase_2_restarting() {
        // The arm starts pointing up-forward with its hand inside a block, at the first key pose
        // (which phase 2 cannot move), and lowers to horizontal, clear of the block from the
        // first keyframe interval on: nothing to do in the interior.
        let model = arm();
        let hand = DVec3::new(0.8 * 1.2f64.cos(), 0.0, 0.8 * 1.2f64.sin());
        let scene = one_box(hand, DVec3::new(0.05, 0.3, 0.05));
        let init = arm_segment(&model, [-1.2, 0.0], [0.0, 0.0], 2);
        let (out, rep) = plan_arm(&model, &scene, &init, &CollisionFreeSettings::default());
        assert!(
            rep[0].penetration_before > 0.01,
            "the key pose penetrates: {:?}",
            rep[0]
        );
        assert!(
            !rep[0].collision_free,
            "and the report says so: {:?}",
            rep[0]
        );
        assert_eq!((rep[0].starts, rep[0].iterations), (1, 0), "{:?}", rep[0]);
        assert_eq!(out, init);
    }

    /// The arm with a fixed upright capsule (a "torso", on the base) at x = 0.6 that the
    /// forearm crosses when the arm is near horizontal; the upper arm stays clear of it.
    fn arm_and_torso(half_height: f64) -> Model {
        let mut m = arm();
        m.capsules.push(Capsule {
            name: "torso".into(),
            joint: 5,
            a: DVec3::new(0.6, 0.0, -half_height),
            b: DVec3::new(0.6, 0.0, half_height),
            radius: 0.05,
        });
        m
    }

    #[test]
    fn a_self_penetration_held_by_a_key_pose_is_left_to_phase_3() {
        let model = arm_and_torso(0.5);
        let pairs = SelfCollisionPairs::new(&model);
        assert_eq!(pairs.pairs, vec![(0, 2), (1, 2)]);
        // Both key poses put the forearm through the torso: phase 2 leaves that pair alone and
        // so the segment as it is.
        let init = arm_segment(&model, [0.0, 0.0], [0.3, 0.0], 2);
        let kept = pairs_apart_at_key_poses(&model, &pairs, [init.q_at(0), init.q_at(3)]);
        assert_eq!(kept.pairs, vec![(0, 2)]);
        let (out, rep) = plan_arm(
            &model,
            &one_box(DVec3::new(0.0, 0.0, -5.0), DVec3::splat(0.1)),
            &init,
            &CollisionFreeSettings::default(),
        );
        assert_eq!((rep[0].starts, rep[0].iterations), (1, 0), "{:?}", rep[0]);
        assert_eq!(out, init);
        // A short torso the forearm crosses only between the key poses (the arm swings from
        // 0.6 rad above to 0.6 rad below the horizontal): the pair stays phase 2's.
        let model = arm_and_torso(0.05);
        let init = arm_segment(&model, [-0.6, 0.0], [0.6, 0.0], 2);
        let kept = pairs_apart_at_key_poses(&model, &pairs, [init.q_at(0), init.q_at(3)]);
        assert_eq!(kept.pairs, pairs.pairs);
    }

    #[test]
    fn what_no_free_joint_moves_is_left_to_phase_3() {
        // The "torso" (on the base, which phase 2 does not move) stands inside a box for the
        // whole segment, while the arm moves high above it: phase 2 can change nothing there,
        // so it does nothing, instead of restarting to its cap.
        let model = arm_and_torso(0.05);
        let scene = one_box(DVec3::new(0.6, 0.0, 0.0), DVec3::splat(0.1));
        let seg = SegmentFreedom {
            free_joints: (0..model.nv()).map(|j| j >= 6).collect(),
            skip_scene: vec![false; 3],
            skip_scene_ends: vec![false; 3],
        };
        let pairs = SelfCollisionPairs::new(&model);
        let (skip, kept) = movable_terms(&model, &seg, pairs.clone());
        assert_eq!(skip, [vec![false, false, true], vec![false, false, true]]);
        assert_eq!(kept.pairs, pairs.pairs, "each pair has an arm capsule");
        let init = arm_segment(&model, [-1.2, 0.0], [-0.6, 0.0], 2);
        let (out, rep) = plan_arm(&model, &scene, &init, &CollisionFreeSettings::default());
        assert_eq!((rep[0].starts, rep[0].iterations), (1, 0), "{:?}", rep[0]);
        assert!(rep[0].collision_free, "{:?}", rep[0]);
        assert_eq!(out, init);
        // The same torso with the base free too: phase 2 sees it, and tries.
        let seg = SegmentFreedom {
            free_joints: vec![true; model.nv()],
            skip_scene: vec![false; 3],
            skip_scene_ends: vec![false; 3],
        };
        let (skip, _) = movable_terms(&model, &seg, pairs);
        assert_eq!(skip, [vec![false; 3], vec![false; 3]]);
    }
}
