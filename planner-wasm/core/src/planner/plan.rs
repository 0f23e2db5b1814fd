//! The whole pipeline: repaired key poses → phase 1 → phase 2 → phase 3 → sampled frames with
//! metrics. Each phase's trajectory is kept as a snapshot (the paper's Fig. 6 ghosts).

use serde::Serialize;

use crate::collision::SelfCollisionPairs;
use crate::model::{Limb, Model};
use crate::planner::collision_free::{
    collision_free, CollisionFreeProblem, SegmentReport, WarmGuess,
};
use crate::planner::control::{Control, Progress};
use crate::planner::display::DisplayFrames;
use crate::planner::full_dof::{
    full_dof, BodyPoint, ForceCoefficients, FullDofProblem, FullDofStats, HeldContact,
};
use crate::planner::metrics::{
    key_contact_misses, measure_reusing, unchanged_frames, ForceSource, FrameContacts,
    FrameMetrics, KeyContactMiss, MetricsProblem, Reuse, SummaryMetrics,
};
use crate::planner::min_jerk::{
    inserted_keyframes, key_keyframes as key_keyframes_of, min_jerk_segments, KeyPoses,
};
use crate::planner::params::PlanParams;
use crate::planner::problem::RepairedPose;
use crate::planner::repair::RepairMemo;
use crate::planner::schedule::ContactSchedule;
use crate::planner::static_balance::static_balance;
use crate::scene::Scene;
use crate::trajectory::{Sample, Trajectory};
use crate::{Error, Result};

/// What to plan.
pub struct PlanInput<'a> {
    pub model: &'a Model,
    pub scene: &'a Scene,
    /// Repaired key poses (n ≥ 2).
    pub poses: &'a [RepairedPose],
    /// Segment durations (s), n − 1.
    pub durations: &'a [f64],
    /// Output frames (≥ 2), spread uniformly over the motion, first and last included.
    pub frames: usize,
    pub params: &'a PlanParams,
    /// A previous plan to start from: segments whose two key poses it shares keep its motion.
    pub warm: Option<&'a WarmStart>,
}

/// A previous plan of the same character, scene and parameters, to re-plan from after a local
/// edit: a segment whose two key poses (after hold consolidation) and whose timing are as they
/// were keeps that plan's keyframes exactly — phase 2 is not run there (its collision-free
/// keyframes and report are the previous plan's), and phase 3 holds the final keyframes — so
/// only the other segments are optimised again (their end keyframes shared with a kept segment
/// stay put, so the motion stays continuous).
#[derive(Clone, Debug)]
pub struct WarmStart {
    /// The key poses the plan went through (`PlanOutput::key_poses`).
    pub key_poses: Vec<RepairedPose>,
    /// Its segment durations (s).
    pub durations: Vec<f64>,
    /// Its output frame count.
    pub frames: usize,
    /// The poses it was given, before hold consolidation, and what consolidation found
    /// (`PlanOutput::snapped_holds`, `realigned_holds`, `stuck_holds`).
    pub input_poses: Vec<RepairedPose>,
    pub snapped_holds: Vec<(usize, Limb, f64)>,
    pub realigned_holds: Vec<(usize, Limb, f64, f64)>,
    pub stuck_holds: Vec<Regrasp>,
    /// Its three snapshots: phase 1's trajectory (what an edit changed is the difference from
    /// it), phase 2's and the final one, each with what was measured of it at every frame (a
    /// re-plan copies the frames it moves through as they were).
    pub initial: Snapshot,
    pub collision_free: Snapshot,
    pub final_: Snapshot,
    /// Where its final forces came from (its final frames are copied only into a re-plan
    /// whose forces come from the same).
    pub final_forces: FinalForces,
    /// Its phase-2 reports, per segment.
    pub phase2: Vec<SegmentReport>,
    /// Its phase-3 forces, held in the keyframe intervals a re-plan keeps.
    pub forces: ForceCoefficients,
    /// Its contact points, and per keyframe interval the contacts held and the capsules left
    /// out of the scene cost (a frame is copied only where they are the same).
    pub points: Vec<BodyPoint>,
    pub held: Vec<Vec<HeldContact>>,
    pub skip_scene: Vec<Vec<bool>>,
    /// Its phase-1 motion before the projection onto the holds, and the holds of each segment
    /// (`PlanOutput::interpolated`, `segment_held`).
    pub interpolated: Trajectory,
    pub segment_held: Vec<Vec<HeldContact>>,
    /// The input repair that made its key poses, for a re-plan that repairs again only the
    /// poses an edit reached (`pipeline::ScenarioPlan::warm_start`; `None` from `of`).
    pub repair: Option<RepairMemo>,
}

impl WarmStart {
    /// The warm start a plan's output offers.
    pub fn of(out: &PlanOutput) -> WarmStart {
        WarmStart {
            key_poses: out.key_poses.clone(),
            input_poses: out.input_poses.clone(),
            snapped_holds: out.snapped_holds.clone(),
            realigned_holds: out.realigned_holds.clone(),
            stuck_holds: out.stuck_holds.clone(),
            durations: out.durations.clone(),
            frames: out.times.len(),
            initial: out.initial.clone(),
            collision_free: out.collision_free.clone(),
            final_: out.final_.clone(),
            final_forces: out.final_forces,
            phase2: out.phase2.clone(),
            forces: out.force_coefficients.clone(),
            points: out.points.clone(),
            held: out.held.clone(),
            skip_scene: out.skip_scene.clone(),
            interpolated: out.interpolated.clone(),
            segment_held: out.segment_held.clone(),
            repair: None,
        }
    }

    /// Per segment of a new plan through `poses` with `durations` and `frames`: whether this
    /// plan's motion can be kept there.
    fn kept_segments(&self, poses: &[RepairedPose], durations: &[f64], frames: usize) -> Vec<bool> {
        let n = poses.len();
        let comparable =
            self.key_poses.len() == n && self.durations == durations && self.frames == frames;
        (0..n.saturating_sub(1))
            .map(|s| {
                comparable && self.key_poses[s] == poses[s] && self.key_poses[s + 1] == poses[s + 1]
            })
            .collect()
    }
}

/// A hold the key poses keep from one pose to the next on configurations of the limb that no
/// motion keeping it on the hold joins (the wrist turned by about π, the elbow bent the other
/// way), so the limb lets go and places itself again during the segment.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Regrasp {
    /// Segment (key poses `segment` → `segment + 1`).
    pub segment: usize,
    /// Index into `Model::end_effectors`.
    #[serde(skip)]
    pub effector: usize,
    pub limb: Limb,
    /// Largest change of the limb's own joints between the two key poses (rad).
    pub joint_gap_rad: f64,
}

impl Regrasp {
    /// The plain-language note for `PlanOutput::diagnostics`.
    fn describe(&self) -> String {
        format!(
            "segment {} (key poses {} to {}): the {} lets go of its hold and takes it again, because the two poses hold it with joints up to {:.1} rad apart and no motion that stays on the hold joins them; give both poses the same arm or leg configuration to keep it held",
            self.segment + 1,
            self.segment + 1,
            self.segment + 2,
            self.limb.label(),
            self.joint_gap_rad
        )
    }
}

/// Milliseconds per phase (wall clock of the injected clock).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Timings {
    pub phase1_ms: f64,
    pub phase2_ms: f64,
    /// Phase 3, and the final snapshot when its forces were resolved per frame (the resolve is
    /// part of the plan's output; the metrics come out of the same pass).
    pub phase3_ms: f64,
    /// The snapshots' metrics (each is measured as its phase ends), the final one's only when its
    /// forces are not resolved (see `phase3_ms`).
    pub metrics_ms: f64,
    pub total_ms: f64,
}

/// Where a plan's final forces come from (result.json's `phase3.final_forces`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FinalForces {
    /// Phase 3's, resolved at each frame near the planned ones (`metrics::ForceSource::Resolved`).
    Resolved,
    /// Phase 3's as planned: a run stopped by a cancel or its time budget.
    Planned,
    /// Phase 3 did not run: the best pyramid forces of each frame of the collision-free motion.
    Best,
}

/// A trajectory with its measured quality.
#[derive(Clone, Debug, Serialize)]
pub struct Snapshot {
    #[serde(skip)]
    pub trajectory: Trajectory,
    pub summary: SummaryMetrics,
    pub per_frame: FrameMetrics,
    #[serde(skip)]
    pub contacts: Vec<FrameContacts>,
    /// Every body's pose and the centre of mass per output frame, for a viewer (measured with
    /// the metrics, so that showing a snapshot does not run the kinematics again).
    #[serde(skip)]
    pub display: DisplayFrames,
}

/// The result of a plan.
#[derive(Clone, Debug, Serialize)]
pub struct PlanOutput {
    /// Output frame times (s).
    pub times: Vec<f64>,
    /// Sampled states of the final plan, one per frame.
    #[serde(skip)]
    pub samples: Vec<Sample>,
    /// Every contact point of the character.
    #[serde(skip)]
    pub points: Vec<BodyPoint>,
    /// Keyframes inserted in each segment (`min_jerk::inserted_keyframes`: about
    /// `keyframe_spacing_s` apart) and the keyframe count (l).
    pub inserted_per_segment: Vec<usize>,
    pub keyframes: usize,
    /// Phase snapshots: initial (phase 1), collision-free (phase 2), final (phase 3).
    pub initial: Snapshot,
    pub collision_free: Snapshot,
    #[serde(rename = "final")]
    pub final_: Snapshot,
    pub phase2: Vec<SegmentReport>,
    /// Phase 3's worst values, with its planned forces (linear between keyframes).
    pub phase3: FullDofStats,
    /// Where the final snapshot's forces come from.
    pub final_forces: FinalForces,
    /// Phase 3's forces as friction-pyramid coefficients (empty when phase 3 did not run).
    #[serde(skip)]
    pub force_coefficients: ForceCoefficients,
    pub phase3_iterations: usize,
    /// Why phase 3 stopped: "Reached" (the quality bars of `FullDofSettings::stop_*`),
    /// "QualityStalled" (the worst residual, slip and penetration stopped improving far from
    /// those bars: `FullDofSettings::stall_window`), "MaxIterations", "Interrupted" (time budget
    /// or cancel), or another L-BFGS-B stop.
    pub phase3_stop: String,
    pub timings: Timings,
    /// True when the run was cancelled (the result is the best so far).
    pub cancelled: bool,
    /// Limbs whose placement at a key pose was moved onto the previous pose's hold, because the
    /// two were closer than `HOLD_SNAP_DISTANCE`, or turned back onto it (the same centre,
    /// turned): (pose, limb, largest distance a patch point moved, m).
    pub snapped_holds: Vec<(usize, Limb, f64)>,
    /// Held limbs solved again on the previous key pose's branch (see `consolidate_holds`):
    /// (pose, limb, largest change of the limb's own joints from the previous pose before and
    /// after, rad).
    pub realigned_holds: Vec<(usize, Limb, f64, f64)>,
    /// The poses given to the plan (before hold consolidation) and every hold consolidation
    /// found it could not keep (`regrasps` holds those the schedule lets go): what a warm
    /// start needs to consolidate again only the poses an edit reached.
    #[serde(skip)]
    pub input_poses: Vec<RepairedPose>,
    #[serde(skip)]
    pub stuck_holds: Vec<Regrasp>,
    /// Holds released for a regrasp: the limb leaves its hold and comes back to it within the
    /// segment, because the two key poses hold it on arm (or leg) configurations that no motion
    /// keeping it on the hold joins.
    pub regrasps: Vec<Regrasp>,
    /// Plain-language findings about the problem (segments nothing holds, unmet contacts). For
    /// people, as the app lists them: key poses, segments and frames are numbered from 1
    /// (segment j joins key poses j and j + 1). Error locations and repair tags ("pose 0")
    /// are indices into the input's lists, from 0.
    pub diagnostics: Vec<String>,
    /// Per keyframe interval: the contacts held and the capsules left out of the scene cost.
    #[serde(skip)]
    pub held: Vec<Vec<HeldContact>>,
    #[serde(skip)]
    pub skip_scene: Vec<Vec<bool>>,
    /// Phase 1's motion before its keyframes were moved onto the holds, and per segment the
    /// contacts held there (`ContactSchedule::segment_held`): a warm start moves again only the
    /// keyframes whose interpolation or holds changed (`project_onto_contacts`).
    #[serde(skip)]
    pub interpolated: Trajectory,
    #[serde(skip)]
    pub segment_held: Vec<Vec<HeldContact>>,
    /// Segments phase 3 optimised (all of them, unless a warm start kept some).
    pub reoptimised_segments: Vec<usize>,
    /// Phase 3 started those segments from the previous plan moved by the edit (a warm start's
    /// guess, when it cost less than phase 2's motion).
    pub phase3_from_previous: bool,
    /// The key poses planned through, after hold consolidation (for a later warm start).
    #[serde(skip)]
    pub key_poses: Vec<RepairedPose>,
    /// Segment durations (s).
    #[serde(skip)]
    pub durations: Vec<f64>,
}

/// Plans the motion through `input.poses`.
pub fn plan_repaired(input: &PlanInput, control: &Control) -> Result<PlanOutput> {
    let model = input.model;
    let nv = model.nv();
    let n = input.poses.len();
    let start = (control.now)();
    if n < 2 {
        return Err(Error::new(
            "plan",
            "poses",
            format!("needs at least 2 key poses, got {n}"),
        ));
    }
    if input.durations.len() != n - 1 {
        return Err(Error::new(
            "plan",
            "durations",
            format!(
                "{n} poses need {} durations, got {}",
                n - 1,
                input.durations.len()
            ),
        ));
    }
    if input.frames < 2 {
        return Err(Error::new(
            "plan",
            "frames",
            "needs at least 2 output frames",
        ));
    }
    for (i, p) in input.poses.iter().enumerate() {
        if p.q.len() != nv {
            return Err(Error::new(
                "plan",
                format!("pose {i}"),
                format!(
                    "has {} values, the character has {nv} degrees of freedom",
                    p.q.len()
                ),
            ));
        }
    }
    let params = input.params;
    let given = input.poses;
    let memo = input.warm.map(|w| Consolidated {
        inputs: &w.input_poses,
        poses: &w.key_poses,
        snapped: &w.snapped_holds,
        realigned: &w.realigned_holds,
        stuck: &w.stuck_holds,
    });
    let (consolidated, snapped, realigned, stuck) =
        consolidate_holds(model, input.scene, input.poses, params, memo);
    let input = &PlanInput {
        poses: &consolidated,
        ..*input
    };
    let inserted = inserted_keyframes(input.durations, params.keyframe_spacing_s);

    // Phase 1.
    let schedule = schedule_of(model, input.poses, &stuck, params);
    let regrasps: Vec<Regrasp> = stuck
        .iter()
        .filter(|r| schedule.released.contains(&(r.segment, r.effector)))
        .cloned()
        .collect();
    let poses: Vec<f64> = input
        .poses
        .iter()
        .flat_map(|p| p.q.iter().copied())
        .collect();
    let mut free = vec![false; n * nv];
    for (i, p) in input.poses.iter().enumerate() {
        for (ei, ee) in model.end_effectors.iter().enumerate() {
            if !p.contacts.iter().any(|c| c.effector == ei) {
                for &j in &ee.chain {
                    free[i * nv + j] = true;
                }
            }
        }
    }
    let interpolated = min_jerk_segments(
        &KeyPoses {
            nv,
            poses: &poses,
            durations: input.durations,
            free: Some(&free),
        },
        &inserted,
        params.key_velocities,
    )?;
    let key_keyframes = key_keyframes_of(&inserted);
    let (held, skip) = schedule.per_interval(&key_keyframes);
    let initial = project_onto_contacts(
        model,
        &schedule,
        &key_keyframes,
        &interpolated,
        params,
        input.warm,
    );
    let times = initial.frame_times(input.frames);
    let pairs = SelfCollisionPairs::new(model);
    let t1 = (control.now)();
    control.report(Progress {
        phase: "phase1",
        fraction: 1.0,
        iteration: 0,
        costs: vec![],
    });

    // Each snapshot is measured as soon as its phase ends, so that a cancel (or the time budget)
    // during phase 3 waits only for the final snapshot's metrics with the planned forces, the
    // cheapest (no force solve per frame): climb's phase-1 and phase-2 snapshots take 90 ms each
    // natively on 2 threads, its final one 10 (39 with the forces resolved).
    let mp = MetricsProblem {
        model,
        scene: input.scene,
        pairs: &pairs,
        points: &schedule.points,
        held: &held,
        skip_scene: &skip,
        friction: params.friction,
        torque_margin: params.full_dof.torque_margin,
    };
    // A warm start's snapshots hold the frames a re-plan moves through as they were: those
    // are copied (`metrics::unchanged_frames`), in intervals whose contacts are the same.
    let prev = input.warm.filter(|w| {
        // The same frame times (the same frame count over the same durations).
        w.frames == input.frames && w.durations == input.durations && w.points == schedule.points
    });
    // Keyframe interval k holds the contacts and leaves out the capsules it did in plan w.
    let same_holds = |w: &WarmStart, k: usize| {
        w.held.get(k) == held.get(k) && w.skip_scene.get(k) == skip.get(k)
    };
    let same_contacts = |k: usize| prev.is_some_and(|w| same_holds(w, k));
    let snap = |traj: &Trajectory,
                src: ForceSource,
                was: Option<&Snapshot>,
                same: &dyn Fn(usize) -> bool| {
        let copy = was.map(|w| unchanged_frames(traj, &w.trajectory, &times, same));
        let reuse = was.zip(copy.as_deref()).map(|(w, copy)| Reuse {
            per_frame: &w.per_frame,
            contacts: &w.contacts,
            display: &w.display,
            copy,
        });
        let m = measure_reusing(&mp, traj, &times, src, reuse);
        Snapshot {
            trajectory: traj.clone(),
            summary: m.summary,
            per_frame: m.per_frame,
            contacts: m.contacts,
            display: m.display,
        }
    };
    let mut initial_snap = snap(
        &initial,
        ForceSource::BestPerFrame,
        prev.map(|w| &w.initial),
        &same_contacts,
    );
    let t1m = (control.now)();

    // Segments a warm start keeps: phase 2 takes their collision-free keyframes from it, phase 3
    // holds its final keyframes there.
    let comparable = input
        .warm
        .filter(|w| w.final_.trajectory.len() == initial.len() && w.final_.trajectory.nv == nv);
    let kept = match comparable {
        Some(w) => w.kept_segments(input.poses, input.durations, input.frames),
        None => vec![false; n - 1],
    };
    // The warm start, when it keeps some segment.
    let keeping = comparable.filter(|_| kept.contains(&true));
    let warm_copy = |into: &mut Trajectory, from: &Trajectory, ends: bool| {
        for (s, w) in key_keyframes.windows(2).enumerate() {
            if kept[s] {
                let ks = if ends { w[0]..w[1] + 1 } else { w[0] + 1..w[1] };
                into.q[ks.start * nv..ks.end * nv]
                    .copy_from_slice(&from.q[ks.start * nv..ks.end * nv]);
                into.qd[ks.start * nv..ks.end * nv]
                    .copy_from_slice(&from.qd[ks.start * nv..ks.end * nv]);
            }
        }
    };

    // Phase 2.
    let cf_settings = crate::planner::collision_free::CollisionFreeSettings {
        seed: params.seed,
        ..params.collision_free
    };
    let mut initial2 = initial.clone();
    if let Some(w) = keeping {
        warm_copy(&mut initial2, &w.collision_free.trajectory, false);
    }
    // The keyframes of the segments kept, ends included.
    let mut fixed = vec![false; initial.len()];
    for (s, w) in key_keyframes.windows(2).enumerate() {
        if kept[s] {
            fixed[w[0]..=w[1]].iter_mut().for_each(|f| *f = true);
        }
    }
    // `base` where `fixed`, elsewhere the previous plan's `was` moved by the edit: plus what
    // phase 1 now gives less what it gave then (`then`).
    let moved_by_edit = |base: &Trajectory, was: &Trajectory, then: &Trajectory| {
        let mut guess = base.clone();
        for k in (0..guess.len()).filter(|&k| !fixed[k]) {
            for (into, was, now, then) in [
                (&mut guess.q, &was.q, &initial.q, &then.q),
                (&mut guess.qd, &was.qd, &initial.qd, &then.qd),
            ] {
                for c in k * nv..(k + 1) * nv {
                    into[c] = was[c] + (now[c] - then[c]);
                }
            }
        }
        guess
    };
    // Phase 2 may start the segments it solves from the previous plan's collision-free motion,
    // moved by what the edit changed in phase 1 (as phase 3 below), and is done there once they
    // are as free as they were, where they hold the contacts they held.
    let guess2 = comparable.map(|w| {
        moved_by_edit(
            &initial2,
            &w.collision_free.trajectory,
            &w.initial.trajectory,
        )
    });
    let depth2: Vec<Option<f64>> = key_keyframes
        .windows(2)
        .enumerate()
        .map(|(s, e)| {
            let w = comparable?;
            let same = (e[0]..e[1]).all(|k| same_holds(w, k));
            w.phase2
                .get(s)
                .filter(|_| same)
                .map(|r| r.penetration_after)
        })
        .collect();
    let p2 = CollisionFreeProblem {
        model,
        scene: input.scene,
        pairs: &pairs,
        key_keyframes: &key_keyframes,
        segments: &schedule.segments,
        sample_times: &times,
        keep: &kept,
        warm: guess2.as_ref().map(|trajectory| WarmGuess {
            trajectory,
            depth: &depth2,
        }),
    };
    let (collision_free_traj, mut phase2) = collision_free(&p2, &initial2, &cf_settings, control);
    if let Some(w) = input.warm {
        for (s, r) in phase2.iter_mut().enumerate() {
            if let (true, Some(prev)) = (kept[s], w.phase2.get(s)) {
                *r = prev.clone();
            }
        }
    }
    let t2 = (control.now)();
    let mut cf_snap = snap(
        &collision_free_traj,
        ForceSource::BestPerFrame,
        prev.map(|w| &w.collision_free),
        &same_contacts,
    );
    let t2m = (control.now)();

    // Phase 3, from the previous plan where a warm start keeps a segment.
    let mut start3 = collision_free_traj.clone();
    if let Some(w) = keeping {
        warm_copy(&mut start3, &w.final_.trajectory, true);
    }
    // Phase 3 may start the segments it re-plans from the previous plan too, moved by what the
    // edit changed in phase 1 (a turned head, a dragged hand): near its optimum when the edit is
    // small. It takes that start when it costs less than phase 2's (also when the edit reached
    // every segment, as any edit of a two-pose motion does).
    let warm_guess =
        comparable.map(|w| moved_by_edit(&start3, &w.final_.trajectory, &w.initial.trajectory));
    let p3 = FullDofProblem {
        model,
        scene: input.scene,
        pairs: &pairs,
        points: &schedule.points,
        held: &held,
        skip_scene: &skip,
        key_keyframes: &key_keyframes,
        sample_times: &times,
        fixed_keyframes: if keeping.is_some() { &fixed } else { &[] },
        kept_forces: comparable.map(|w| &w.forces),
        warm_guess: warm_guess.as_ref(),
        previous: comparable.map(|w| &w.final_.trajectory),
    };
    // A cancel (or the end of the budget) before phase 3 keeps the collision-free motion as the
    // final one: phase 3's set-up alone (a force solve at every sample) takes longer than a
    // cancel may.
    let result = (!control.should_stop())
        .then(|| full_dof(&p3, &start3, &params.full_dof_settings(), control));
    let t3 = (control.now)();

    // The final snapshot's metrics, and the final frames. Phase 3's forces are linear between
    // keyframes; each frame's are then resolved on their own, near the planned ones (climb's
    // worst residual 9.2 → 0.7 % of body weight), unless the plan was stopped early, when a
    // cancel waits only for the planned forces' measurement.
    let (mut final_snap, final_forces) = match &result {
        Some(r) if control.should_stop() => (
            snap(
                &r.trajectory,
                ForceSource::Planned(&r.forces),
                None,
                &|_| false,
            ),
            FinalForces::Planned,
        ),
        Some(r) => {
            // Copied where the interval's forces are the previous plan's too (phase 3 held them).
            let same_forces = |k: usize| {
                let (a, b) = (&r.coefficients, prev.map(|w| &w.forces));
                same_contacts(k)
                    && b.is_some_and(|b| {
                        a.points.get(k) == b.points.get(k)
                            && a.start.get(k) == b.start.get(k)
                            && a.end.get(k) == b.end.get(k)
                    })
            };
            let was = prev
                .filter(|w| w.final_forces == FinalForces::Resolved)
                .map(|w| &w.final_);
            (
                snap(
                    &r.trajectory,
                    ForceSource::Resolved(&r.forces),
                    was,
                    &same_forces,
                ),
                FinalForces::Resolved,
            )
        }
        None => (cf_snap.clone(), FinalForces::Best),
    };
    // How far each snapshot leaves the points that only touch at their key poses.
    let key_times: Vec<f64> = key_keyframes.iter().map(|&k| initial.times[k]).collect();
    let misses = |s: &Snapshot| {
        key_contact_misses(
            &schedule.points,
            &schedule.touches,
            &key_times,
            &times,
            &s.contacts,
        )
    };
    let worst = |m: &[KeyContactMiss]| m.iter().map(|m| m.distance_m).fold(0.0, f64::max);
    let final_misses = misses(&final_snap);
    final_snap.summary.max_key_contact_miss_m = worst(&final_misses);
    initial_snap.summary.max_key_contact_miss_m = worst(&misses(&initial_snap));
    cf_snap.summary.max_key_contact_miss_m = worst(&misses(&cf_snap));
    let samples = times
        .iter()
        .map(|&t| final_snap.trajectory.eval(t))
        .collect();
    let t4 = (control.now)();
    let resolved = final_forces == FinalForces::Resolved;
    let mut diagnostics = diagnose(&schedule, input.durations);
    if diagnostics.is_empty() {
        diagnostics.extend(unbalanced(&final_snap, &times, model.total_mass()));
    }
    if !params.full_dof.free_end_velocities {
        diagnostics.extend(unbalanced_rest_poses(
            model,
            input.poses,
            params,
            &final_snap.per_frame.force_residual_pct_weight,
        ));
        diagnostics.extend(overloaded_rest_poses(model, &final_snap, n - 1));
    }
    diagnostics.extend(
        (final_misses.iter())
            .filter(|m| m.distance_m > KEY_CONTACT_MISS_NOTE)
            .map(|m| {
                format!(
                    "key pose {}: the {} ends {:.0} mm from its contact there (it holds through neither segment beside the pose, and phase 3 keeps key poses only loosely)",
                    m.pose + 1,
                    model.end_effectors[m.effector].limb.label(),
                    1000.0 * m.distance_m
                )
            }),
    );
    diagnostics.extend(regrasps.iter().map(Regrasp::describe));
    diagnostics.extend(schedule.handovers.iter().map(|&(j, leaving, arriving)| {
        let k = key_keyframes[j + 1];
        format!(
            "key pose {}: the {} takes the {}'s hold, so the {} lets go {:.2} s before it (one keyframe), not at the key pose",
            j + 2,
            model.end_effectors[arriving].limb.label(),
            model.end_effectors[leaving].limb.label(),
            model.end_effectors[leaving].limb.label(),
            initial.times[k] - initial.times[k - 1]
        )
    }));
    Ok(PlanOutput {
        samples,
        points: schedule.points.clone(),
        inserted_per_segment: inserted,
        keyframes: initial.len(),
        initial: initial_snap,
        collision_free: cf_snap,
        final_: final_snap,
        phase2,
        phase3: result.as_ref().map_or_else(Default::default, |r| r.stats),
        final_forces,
        force_coefficients: result
            .as_ref()
            .map_or_else(Default::default, |r| r.coefficients.clone()),
        phase3_iterations: result.as_ref().map_or(0, |r| r.report.iterations),
        phase3_stop: match &result {
            Some(r) => match r.early_stop {
                Some(e) => format!("{e:?}"),
                None => format!("{:?}", r.report.stop),
            },
            None => "Interrupted".to_string(),
        },
        timings: Timings {
            phase1_ms: t1 - start,
            phase2_ms: t2 - t1m,
            phase3_ms: t3 - t2m + if resolved { t4 - t3 } else { 0.0 },
            metrics_ms: (t1m - t1) + (t2m - t2) + if resolved { 0.0 } else { t4 - t3 },
            total_ms: t4 - start,
        },
        cancelled: control.cancelled(),
        diagnostics,
        snapped_holds: snapped,
        realigned_holds: realigned,
        input_poses: given.to_vec(),
        stuck_holds: stuck,
        regrasps,
        times,
        reoptimised_segments: (0..n - 1).filter(|&s| !kept[s]).collect(),
        held,
        skip_scene: skip,
        interpolated,
        segment_held: schedule.segment_held.clone(),
        phase3_from_previous: result.as_ref().is_some_and(|r| r.from_warm_guess),
        key_poses: input.poses.to_vec(),
        durations: input.durations.to_vec(),
    })
}

/// Weight of `q − q_interpolated` in the keyframe projection (per rad), against contact rows
/// weighted `RepairSettings::contact_weight` per metre.
const PROJECTION_REGULARIZATION: f64 = 0.05;

/// A projection whose contact points end farther than this from their targets (m) retries with
/// the whole body free.
const PROJECTION_TOLERANCE: f64 = 0.005;

/// Joint-space interpolation between two poses that share a hold moves the held limb off it.
/// Each interior keyframe is moved, by inverse kinematics regularised towards the interpolated
/// configuration, so that the segment's held contact points sit on their targets; keyframe
/// velocities are then the central differences of the projected positions. Keyframes of the key
/// poses are left as they are.
fn project_onto_contacts(
    model: &Model,
    schedule: &ContactSchedule,
    key_keyframes: &[usize],
    traj: &Trajectory,
    params: &PlanParams,
    warm: Option<&WarmStart>,
) -> Trajectory {
    use crate::planner::ik::{solve_ik, IkProblem, PointGoal};
    // A keyframe interpolated as in a warm start's plan, holding the same contacts at the same
    // points, comes out as it did there (the solve depends on nothing else).
    let memo = warm.filter(|w| {
        w.points == schedule.points
            && w.interpolated.len() == traj.len()
            && w.interpolated.nv == traj.nv
    });
    let nv = model.nv();
    let interior: Vec<(usize, usize)> = key_keyframes
        .windows(2)
        .enumerate()
        .flat_map(|(j, w)| (w[0] + 1..w[1]).map(move |i| (j, i)))
        .collect();
    let projected = crate::parallel::par_map(&interior, |&(j, i)| {
        let held = &schedule.segment_held[j];
        let q = traj.q_at(i);
        if held.is_empty() {
            return q.to_vec();
        }
        if let Some(w) = memo {
            if w.segment_held.get(j) == Some(held) && w.interpolated.q_at(i) == q {
                return w.initial.trajectory.q_at(i).to_vec();
            }
        }
        // Only the joints of the held limbs' own chains move (not the root or the spine, which
        // would drag the other limbs), close to the interpolated values.
        let mut problem = IkProblem::new(model, q);
        problem.regularization = PROJECTION_REGULARIZATION;
        problem.free = vec![false; nv];
        for h in held {
            let bp = schedule.points[h.point];
            problem.points.push(PointGoal {
                joint: bp.joint,
                local: bp.local,
                target: h.target,
                weight: params.repair.contact_weight,
            });
            for c in model.own_chain(bp.effector) {
                problem.free[c] = true;
            }
        }
        let settings = crate::planner::ik::IkSettings {
            max_reanchors: 0,
            ..params.repair.ik
        };
        let limb_only = solve_ik(&problem, q, &settings);
        if let Ok(r) = &limb_only {
            if r.max_point_error <= PROJECTION_TOLERANCE {
                return r.q.clone();
            }
        }
        // The held limbs cannot reach on their own: let the whole body move as well.
        problem.free = vec![true; nv];
        match (solve_ik(&problem, q, &settings), limb_only) {
            (Ok(a), Ok(b)) => {
                if a.max_point_error < b.max_point_error {
                    a.q
                } else {
                    b.q
                }
            }
            (Ok(a), Err(_)) | (Err(_), Ok(a)) => a.q,
            _ => q.to_vec(),
        }
    });
    let mut out = traj.clone();
    for (&(_, i), q) in interior.iter().zip(projected) {
        out.q[i * nv..(i + 1) * nv].copy_from_slice(&q);
    }
    for &(_, i) in &interior {
        let dt = out.times[i + 1] - out.times[i - 1];
        for c in 0..nv {
            out.qd[i * nv + c] = (out.q[(i + 1) * nv + c] - out.q[(i - 1) * nv + c]) / dt;
        }
    }
    out
}

/// Two placements of a limb at consecutive key poses closer than this (m) are one hold: the later
/// pose is moved onto the earlier placement (RB-PRM and motion capture place a limb that stays
/// on a hold a few centimetres apart from pose to pose).
pub const HOLD_SNAP_DISTANCE: f64 = 0.1;

/// A held limb whose own joints differ by more than this (rad) between two key poses is tried on
/// the previous pose's branch (see `consolidate_holds`).
const BRANCH_GAP: f64 = 1.0;

/// The new solution is taken only when it is at least this much nearer the previous pose (a
/// branch flip: the same placement far away in joint space), not for an arm that reaches
/// differently because the body moved (the push scenario's right arm, 1.70 → 1.52 rad; the climb
/// has flips of 2.3 → 1.4 and 3.1 → 0.3 rad).
const BRANCH_GAIN: f64 = 0.7;

/// The contact schedule `plan` follows for repaired key poses `poses` (their holds made
/// consistent first, as `plan` does).
pub fn contact_schedule(
    model: &Model,
    scene: &Scene,
    poses: &[RepairedPose],
    params: &PlanParams,
) -> ContactSchedule {
    let (consolidated, _, _, stuck) = consolidate_holds(model, scene, poses, params, None);
    schedule_of(model, &consolidated, &stuck, params)
}

/// The schedule of consolidated key poses, the holds in `stuck` candidates for a regrasp.
fn schedule_of(
    model: &Model,
    consolidated: &[RepairedPose],
    stuck: &[Regrasp],
    params: &PlanParams,
) -> ContactSchedule {
    let candidates: Vec<(usize, usize)> = stuck.iter().map(|r| (r.segment, r.effector)).collect();
    ContactSchedule::new(model, consolidated, &params.grip_limbs, &candidates)
}

/// A previous consolidation: the poses it was given and what it made of them.
struct Consolidated<'a> {
    inputs: &'a [RepairedPose],
    poses: &'a [RepairedPose],
    snapped: &'a [(usize, Limb, f64)],
    realigned: &'a [(usize, Limb, f64, f64)],
    stuck: &'a [Regrasp],
}

/// Makes holds consistent across key poses: where a limb is active at poses j and j+1 with
/// placements (patch centres) less than `HOLD_SNAP_DISTANCE` apart, pose j+1 takes pose j's
/// targets, and inverse kinematics on that limb's own chain moves the pose onto them.
///
/// Where the limb's own chain cannot reach the snapped targets, the whole body moves, every
/// contact of the pose a goal. A limb on the very same centre but turned about it is turned back
/// onto pose j's patch in the same way, on its own.
///
/// Then every limb held from pose j to j+1 is kept on pose j's branch (`realign_held_limb`).
/// Returns the poses, the snapped holds (pose, limb, distance moved in m), the realigned limbs
/// (pose, limb, largest joint change from the previous pose before and after, rad) and the holds
/// no branch joins, candidates for a regrasp (see `ContactSchedule::new`). With `memo`, a pose
/// given as the memo's was, after a pose consolidated as the memo's was, comes out as it did.
#[allow(clippy::type_complexity)]
fn consolidate_holds(
    model: &Model,
    scene: &Scene,
    poses: &[RepairedPose],
    params: &PlanParams,
    memo: Option<Consolidated>,
) -> (
    Vec<RepairedPose>,
    Vec<(usize, Limb, f64)>,
    Vec<(usize, Limb, f64, f64)>,
    Vec<Regrasp>,
) {
    let centre =
        |pts: &[glam::DVec3]| pts.iter().copied().sum::<glam::DVec3>() / pts.len().max(1) as f64;
    // The largest distance between corresponding patch points (m).
    let farthest = |a: &[glam::DVec3], b: &[glam::DVec3]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| x.distance(*y))
            .fold(0.0, f64::max)
    };
    let mut out = poses.to_vec();
    let (mut snapped, mut realigned, mut stuck) = (vec![], vec![], vec![]);
    let memo = memo.filter(|m| m.inputs.len() == poses.len() && m.poses.len() == poses.len());
    for j in 1..out.len() {
        // Pose j comes from pose j as given and pose j − 1 as consolidated: where both are the
        // memo's, so is what became of it.
        if let Some(m) = memo
            .as_ref()
            .filter(|m| m.inputs[j] == poses[j] && m.poses[j - 1] == out[j - 1])
        {
            out[j] = m.poses[j].clone();
            snapped.extend(m.snapped.iter().filter(|e| e.0 == j).cloned());
            realigned.extend(m.realigned.iter().filter(|e| e.0 == j).cloned());
            stuck.extend(m.stuck.iter().filter(|r| r.segment + 1 == j).cloned());
            continue;
        }
        let mut moved_limbs = vec![];
        for c in 0..out[j].contacts.len() {
            let cur = &out[j].contacts[c];
            let Some(prev) = out[j - 1]
                .contacts
                .iter()
                .find(|p| p.effector == cur.effector)
            else {
                continue;
            };
            let d = centre(&prev.points).distance(centre(&cur.points));
            if d == 0.0 || d >= HOLD_SNAP_DISTANCE {
                continue;
            }
            let moved = farthest(&prev.points, &cur.points);
            let (points, normal) = (prev.points.clone(), prev.normal);
            moved_limbs.push(cur.effector);
            snapped.push((j, cur.limb, moved));
            let cur = &mut out[j].contacts[c];
            cur.points = points;
            cur.normal = normal;
        }
        if !moved_limbs.is_empty() {
            if let Some(r) = onto_holds(
                model,
                scene,
                &out[j].q,
                &out[j].contacts,
                &moved_limbs,
                params,
            ) {
                out[j].q = r.q;
            }
        }
        // A limb on the very same centre but turned about it: climb's RB-PRM poses sample a
        // limb's orientation on a hold anew, the centre written unchanged (the right foot at
        // pose 3 turned by about 45°, its points 6.5 cm from pose 2's), and the limb would pivot
        // on the hold through the segment. It is turned back as a snapped limb is (climb's right
        // foot at pose 5 by the whole body: its own chain falls 6.6 mm short), and left as it is
        // when that does not reach.
        for c in 0..out[j].contacts.len() {
            let cur = &out[j].contacts[c];
            let Some(prev) = out[j - 1]
                .contacts
                .iter()
                .find(|p| p.effector == cur.effector && p.points.len() == cur.points.len())
            else {
                continue;
            };
            let moved = farthest(&prev.points, &cur.points);
            if centre(&prev.points) != centre(&cur.points) || moved == 0.0 {
                continue;
            }
            let (limb, effector) = (cur.limb, cur.effector);
            let mut contacts = out[j].contacts.clone();
            contacts[c].points = prev.points.clone();
            contacts[c].normal = prev.normal;
            if let Some(r) = onto_holds(model, scene, &out[j].q, &contacts, &[effector], params)
                .filter(|r| r.max_point_error <= params.repair.contact_tolerance)
            {
                snapped.push((j, limb, moved));
                out[j].q = r.q;
                out[j].contacts = contacts;
            }
        }
        for c in 0..out[j].contacts.len() {
            let cur = &out[j].contacts[c];
            let held = out[j - 1]
                .contacts
                .iter()
                .any(|p| p.effector == cur.effector && p.points == cur.points);
            if !held {
                continue;
            }
            match realign_held_limb(model, &out[j - 1].q, &out[j], cur, params) {
                Realign::SameBranch => {}
                Realign::Realigned { q, before, after } => {
                    realigned.push((j, cur.limb, before, after));
                    out[j].q = q;
                }
                Realign::Stuck { gap } => stuck.push(Regrasp {
                    segment: j - 1,
                    effector: cur.effector,
                    limb: cur.limb,
                    joint_gap_rad: gap,
                }),
            }
        }
    }
    (out, snapped, realigned, stuck)
}

/// Inverse kinematics from `q` that puts the limbs `effectors` onto their targets in
/// `contacts`, only their own chains moving, so the other contacts stay where they are. Where
/// that falls short of `RepairParams::contact_tolerance` (climb's pose 13: the right hand stayed
/// 9 cm off; crawl's poses 21-24: the right foot 1 cm), the whole body moves, every contact a
/// goal. Takes whichever of the two solutions is nearer its goals (`None`: neither solved), and
/// then pushes the body out of `scene` as repair does (`repair::push_out`: the capsules of the
/// limbs in contact left out), when that keeps the contacts: a whole-body move onto a hold
/// must not put a free leg into another (climb's poses 15 and 16).
fn onto_holds(
    model: &Model,
    scene: &Scene,
    q: &[f64],
    contacts: &[crate::planner::problem::ContactTarget],
    effectors: &[usize],
    params: &PlanParams,
) -> Option<crate::planner::ik::IkResult> {
    use crate::planner::ik::{solve_ik, IkProblem};
    let goals = |moving: &dyn Fn(usize) -> bool| {
        contacts
            .iter()
            .filter(|c| moving(c.effector))
            .flat_map(|c| {
                crate::planner::repair::patch_goals(
                    model,
                    c.effector,
                    &c.points,
                    params.repair.contact_weight,
                )
            })
            .collect()
    };
    let mut problem = IkProblem::new(model, q);
    problem.regularization = PROJECTION_REGULARIZATION;
    problem.points = goals(&|e| effectors.contains(&e));
    problem.free = vec![false; model.nv()];
    for &e in effectors {
        for k in model.own_chain(e) {
            problem.free[k] = true;
        }
    }
    let limb_only = solve_ik(&problem, q, &params.repair.ik).ok();
    problem.points = goals(&|_| true);
    problem.free = vec![true; model.nv()];
    let solved = if limb_only
        .as_ref()
        .is_some_and(|r| r.max_point_error <= params.repair.contact_tolerance)
    {
        limb_only
    } else {
        let whole = solve_ik(&problem, q, &params.repair.ik).ok();
        match (whole, limb_only) {
            (Some(w), Some(l)) => Some(if w.max_point_error < l.max_point_error {
                w
            } else {
                l
            }),
            (w, l) => w.or(l),
        }
    }?;
    let mut skip = vec![false; model.capsules.len()];
    for c in contacts {
        crate::planner::repair::skip_contact_capsules(model, c.effector, &mut skip);
    }
    let tolerance = params.repair.contact_tolerance.max(solved.max_point_error);
    let pushed = crate::planner::repair::push_out(
        &mut problem,
        scene,
        &solved.q,
        &skip,
        &params.repair,
        &params.repair.ik,
    );
    match pushed {
        Ok(Some(p)) if p.max_point_error <= tolerance => Some(p),
        _ => Some(solved),
    }
}

/// What `realign_held_limb` found.
enum Realign {
    /// The limb's own joints are within `BRANCH_GAP` of the previous pose's, or the previous
    /// pose's branch reaches the hold no nearer.
    SameBranch,
    /// Solved again on the previous pose's branch: the new configuration, and the largest joint
    /// change from the previous pose before and after (rad).
    Realigned {
        q: Vec<f64>,
        before: f64,
        after: f64,
    },
    /// No solution on the previous branch reaches the hold: no motion that keeps the limb on its
    /// hold joins the two poses (its largest joint change, rad).
    Stuck { gap: f64 },
}

/// A limb held from the previous key pose (configuration `prev`) to `pose`, whose own joints jump
/// by more than `BRANCH_GAP`: the same placement of a hand can have wrist angles far apart
/// (RB-PRM's wrists are `continuous`, and Euler angles have two solutions), and joint-space
/// interpolation between the two swings the hand off its hold. Solves the limb again from
/// `prev`'s values of its own joints, and takes the solution when it is on the hold and nearer by
/// `BRANCH_GAIN`.
fn realign_held_limb(
    model: &Model,
    prev: &[f64],
    pose: &RepairedPose,
    contact: &crate::planner::problem::ContactTarget,
    params: &PlanParams,
) -> Realign {
    use crate::planner::ik::{solve_ik, IkProblem};
    let chain: Vec<usize> = model.own_chain(contact.effector).collect();
    let gap = |q: &[f64]| {
        chain
            .iter()
            .map(|&k| (q[k] - prev[k]).abs())
            .fold(0.0, f64::max)
    };
    let before = gap(&pose.q);
    if before <= BRANCH_GAP {
        return Realign::SameBranch;
    }
    let mut seed = pose.q.clone();
    for &k in &chain {
        seed[k] = prev[k];
    }
    let mut problem = IkProblem::new(model, &seed);
    problem.regularization = PROJECTION_REGULARIZATION;
    problem.points = crate::planner::repair::patch_goals(
        model,
        contact.effector,
        &contact.points,
        params.repair.contact_weight,
    )
    .collect();
    problem.free = vec![false; model.nv()];
    for &k in &chain {
        problem.free[k] = true;
    }
    match solve_ik(&problem, &seed, &params.repair.ik) {
        Ok(r) if r.max_point_error <= PROJECTION_TOLERANCE => {
            let after = gap(&r.q);
            if after < BRANCH_GAIN * before {
                Realign::Realigned {
                    before,
                    after,
                    q: r.q,
                }
            } else {
                // The previous branch reaches the hold about as far from `prev`: the limb
                // reaches differently because the body moved (push's right arm), no flip.
                Realign::SameBranch
            }
        }
        _ => Realign::Stuck { gap: before },
    }
}

/// Findings a user should read before trusting the plan: segments where no contact is held
/// (every limb moves, so the body would be in flight and cannot balance), in one note.
fn diagnose(schedule: &ContactSchedule, durations: &[f64]) -> Vec<String> {
    let unsupported: Vec<usize> = (0..schedule.segment_held.len())
        .filter(|&j| schedule.segment_held[j].is_empty())
        .collect();
    unsupported_note(&unsupported, durations)
        .into_iter()
        .collect()
}

/// The note on the segments `js` (increasing, from 0) in which no limb keeps its contact,
/// numbered from 1 as people read them; runs of neighbours are written as ranges (truck:
/// "segments 1 and 3–7").
fn unsupported_note(js: &[usize], durations: &[f64]) -> Option<String> {
    if js.is_empty() {
        return None;
    }
    let secs: f64 = js
        .iter()
        .map(|&j| durations.get(j).copied().unwrap_or(0.0))
        .sum();
    if let [j] = js {
        let n = j + 1;
        return Some(format!(
            "segment {n} (key poses {n} to {}): no limb keeps its contact, so the character is unsupported for {secs:.2} s and cannot balance there; add a key pose in which some limb stays on its hold",
            n + 1
        ));
    }
    // Runs (first, last) of neighbouring segments, numbered from 1.
    let mut runs: Vec<(usize, usize)> = vec![];
    for n in js.iter().map(|j| j + 1) {
        match runs.last_mut() {
            Some(run) if run.1 + 1 == n => run.1 = n,
            _ => runs.push((n, n)),
        }
    }
    let and = |parts: Vec<String>| match parts.split_last() {
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} and {last}", rest.join(", ")),
        None => String::new(),
    };
    let range = |&(a, b): &(usize, usize)| {
        if a == b {
            format!("{a}")
        } else {
            format!("{a}–{b}")
        }
    };
    let segments = and(runs.iter().map(range).collect());
    let poses = and(runs
        .iter()
        .map(|&(a, b)| format!("{a} to {}", b + 1))
        .collect());
    Some(format!(
        "segments {segments} (key poses {poses}): no limb keeps its contact in any of them, so the character is unsupported for {secs:.2} s in all and cannot balance there; add key poses in which some limb stays on its hold"
    ))
}

/// A plan notes each key-pose contact that a limb only touches (`ContactSchedule::touches`)
/// left farther than this (m) from its spot.
pub const KEY_CONTACT_MISS_NOTE: f64 = 0.02;

/// A final force residual above this (% of body weight) is reported as a diagnosis: a balanced
/// plan stays below 2 %.
pub const UNBALANCED_PCT_WEIGHT: f64 = 10.0;

/// The diagnosis of a final motion whose contact forces cannot carry the body (too heavy a
/// payload, supports that cannot push the right way, a run stopped early), naming the worst frame.
fn unbalanced(snap: &Snapshot, times: &[f64], mass: f64) -> Option<String> {
    let r = &snap.per_frame.force_residual_pct_weight;
    let (frame, worst) = r
        .iter()
        .copied()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(&b.1))?;
    (worst > UNBALANCED_PCT_WEIGHT).then(|| {
        format!(
            "the final motion is not balanced: the contact forces miss the weight and inertia of the character ({mass:.1} kg with payloads) by up to {worst:.0} % of its weight (frame {}, t = {:.2} s); the supports cannot carry it there, or the run stopped early",
            frame + 1,
            times.get(frame).copied().unwrap_or(0.0)
        )
    })
}

/// A key pose the motion holds at rest whose contacts cannot hold it still, as given, by more
/// than this fraction of the body weight is reported (the 2 % bar of a balanced frame).
pub const REST_POSE_TOLERANCE: f64 = 0.02;

/// The diagnoses of the first and last key poses, where the motion starts and ends at rest,
/// whose contacts cannot hold them still as given (`static_balance`) and whose final frame is
/// not balanced either (phase 3 moves a key pose only as far as its contacts stay held, and
/// often that is far enough: crawl's first pose, 23 cm outside its support, ends balanced, and
/// so does its last, on the left foot alone with its centre of mass 45 cm to the side, after 450
/// iterations; after 300 it kept 4.6 % of body weight). The truck's last pose is one.
fn unbalanced_rest_poses(
    model: &Model,
    poses: &[RepairedPose],
    params: &PlanParams,
    final_residual_pct: &[f64],
) -> Vec<String> {
    let last = poses.len().saturating_sub(1);
    let ends = if last == 0 { vec![0] } else { vec![0, last] };
    ends.into_iter()
        .filter_map(|i| {
            let active: Vec<Limb> = poses[i].contacts.iter().map(|c| c.limb).collect();
            let b = static_balance(
                model,
                &poses[i].q,
                &active,
                &params.grip_limbs,
                params.friction,
                REST_POSE_TOLERANCE,
            )
            .ok()?;
            let frame = if i == 0 { 0 } else { final_residual_pct.len().checked_sub(1)? };
            let residual = *final_residual_pct.get(frame)?;
            let end = if i == 0 { "starts" } else { "ends" };
            (!b.balanced && residual > 100.0 * REST_POSE_TOLERANCE).then(|| {
                format!(
                    "key pose {}: the motion {end} at rest there, but its contacts cannot hold it still as given ({}), and the final motion's residual there is {residual:.1} % of body weight; add the contact that carries it, or a pose after it that regains balance",
                    i + 1,
                    b.explanation.trim_start_matches("Not balanced: ").trim_end_matches('.'),
                )
            })
        })
        .collect()
}

/// The diagnoses of the first and last frames, where the motion is at rest in its first and
/// last key poses, in which the final motion still needs a joint beyond its effort limit: its
/// forces are resolved to spare the joints (`ForceSource::Resolved`), so what is left is what
/// the pose asks of the character's strength (climb's first pose hangs the body on its right
/// arm, the wrist at 1.8 × its 15 N·m). `last_pose` is the index of the last key pose.
fn overloaded_rest_poses(model: &Model, snap: &Snapshot, last_pose: usize) -> Vec<String> {
    let pf = &snap.per_frame;
    let last = pf.torque_ratio.len().saturating_sub(1);
    let ends = if last == 0 {
        vec![(0, 0)]
    } else {
        vec![(0, 0), (last, last_pose)]
    };
    ends.into_iter()
        .filter_map(|(frame, pose)| {
            if pf.torque_limit_violations.get(frame).copied()? == 0 {
                return None;
            }
            let joint = &model.joints[pf.torque_worst_joint.get(frame).copied()??];
            let end = if frame == 0 { "starts" } else { "ends" };
            Some(format!(
                "key pose {}: the motion {end} at rest there, and holding it still needs {} at {:.0} % of its effort limit ({:.0} N·m), with the contact forces chosen to spare the joints: the pose asks more than the character's strength; change that joint's angle, or add a contact that takes its load",
                pose + 1,
                joint.name,
                100.0 * pf.torque_ratio[frame],
                joint.limits.effort
            ))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::character::rocketbox::{build_rocketbox, RocketboxOptions};
    use crate::data::Data;
    use crate::planner::problem::ContactTarget;
    use crate::planner::repair::patch_fk;

    const URDF: &str = include_str!("../../tests/fixtures/itomp/rocketbox_male.urdf");

    #[test]
    fn unsupported_segments_are_named_in_one_note_with_runs_as_ranges() {
        let d = [1.5, 2.0, 0.5, 0.25, 1.0];
        assert_eq!(unsupported_note(&[], &d), None);
        let one = unsupported_note(&[1], &d).unwrap();
        assert!(
            one.starts_with("segment 2 (key poses 2 to 3): no limb keeps its contact"),
            "{one}"
        );
        assert!(one.contains("unsupported for 2.00 s"), "{one}");
        let many = unsupported_note(&[0, 2, 3, 4], &d).unwrap();
        assert!(
            many.starts_with("segments 1 and 3–5 (key poses 1 to 2 and 3 to 6): "),
            "{many}"
        );
        assert!(many.contains("unsupported for 3.25 s in all"), "{many}");
        let three = unsupported_note(&[0, 2, 4], &d).unwrap();
        assert!(
            three.starts_with("segments 1, 3 and 5 (key poses 1 to 2, 3 to 4 and 5 to 6)"),
            "{three}"
        );
    }

    #[test]
    fn a_held_hand_given_its_wrist_a_turn_more_is_solved_again_on_the_first_poses_branch() {
        // Rocketbox standing, the right hand on a hold at both poses, the second pose's wrist
        // turned by 2π (the same placement, as continuous joints allow): interpolating between
        // them would spin the hand off the hold.
        let mut model =
            build_rocketbox(URDF, "rocketbox_male.urdf", &RocketboxOptions::default()).unwrap();
        let wrist = model
            .joints
            .iter()
            .position(|j| j.name == "right_hand_z_joint")
            .unwrap();
        (
            model.joints[wrist].limits.lower,
            model.joints[wrist].limits.upper,
        ) = (-10.0, 10.0);
        let hand = model
            .end_effectors
            .iter()
            .position(|e| e.limb == Limb::RightHand)
            .unwrap();
        let q0 = vec![0.0; model.nv()];
        let mut data = Data::new(&model);
        crate::algorithm::forward_kinematics(&model, &mut data, &q0);
        let fk = patch_fk(&model, &data, hand);
        let contact = ContactTarget {
            limb: Limb::RightHand,
            effector: hand,
            points: fk.points.clone(),
            normal: -fk.normal,
        };
        let mut q1 = q0.clone();
        q1[wrist] += std::f64::consts::TAU;
        let poses = [q0.clone(), q1].map(|q| RepairedPose {
            q,
            contacts: vec![contact.clone()],
        });
        let (out, snapped, realigned, stuck) = consolidate_holds(
            &model,
            &crate::scene::SceneBuilder::new().build().unwrap(),
            &poses,
            &PlanParams::default(),
            None,
        );
        assert!(stuck.is_empty(), "{stuck:?}");
        assert!(snapped.is_empty(), "the hold is the same: {snapped:?}");
        assert_eq!(realigned.len(), 1, "{realigned:?}");
        let (pose, limb, before, after) = realigned[0];
        assert_eq!((pose, limb), (1, Limb::RightHand));
        assert!(
            (before - std::f64::consts::TAU).abs() < 1e-9 && after < 1e-3,
            "{realigned:?}"
        );
        assert!(out[1].q[wrist].abs() < 1e-3, "wrist {}", out[1].q[wrist]);
        // Still on the hold.
        crate::algorithm::forward_kinematics(&model, &mut data, &out[1].q);
        let on = patch_fk(&model, &data, hand);
        for (a, b) in on.points.iter().zip(&fk.points) {
            assert!(a.distance(*b) < 1e-3);
        }
    }

    #[test]
    fn a_held_hand_turned_about_its_hold_at_the_next_pose_is_turned_back_and_a_memo_of_it_is_reused_for_the_same_poses(
    ) {
        // The right hand on a hold at both poses, the second pose's patch turned by 0.3 rad about
        // the hold's normal through its centre (RB-PRM samples each pose's orientation on a hold
        // anew, the centre written unchanged): held through the segment, it would pivot on the
        // hold.
        let model =
            build_rocketbox(URDF, "rocketbox_male.urdf", &RocketboxOptions::default()).unwrap();
        let hand = model
            .end_effectors
            .iter()
            .position(|e| e.limb == Limb::RightHand)
            .unwrap();
        // The elbow bent half way, away from the straight arm's singularity.
        let mut q0 = vec![0.0; model.nv()];
        let elbow = model
            .joints
            .iter()
            .position(|j| j.name == "lower_right_arm_joint")
            .unwrap();
        let limits = &model.joints[elbow].limits;
        q0[elbow] = 0.5 * (limits.lower + limits.upper);
        let mut data = Data::new(&model);
        crate::algorithm::forward_kinematics(&model, &mut data, &q0);
        let fk = patch_fk(&model, &data, hand);
        // Both patches on a 1/4096 m grid, where sums are exact, so that they have the very
        // same centre, as the scenario files write it, not one rounded differently.
        let grid = |p: glam::DVec3| (p * 4096.0).round() / 4096.0;
        let sum = |pts: &[glam::DVec3]| pts.iter().copied().sum::<glam::DVec3>();
        let held: Vec<glam::DVec3> = fk.points.iter().map(|&p| grid(p)).collect();
        let centre = sum(&held) / held.len() as f64;
        let turn = glam::DQuat::from_axis_angle(fk.normal.normalize(), 0.3);
        let mut turned: Vec<glam::DVec3> = held
            .iter()
            .map(|&p| grid(centre + turn * (p - centre)))
            .collect();
        let last = turned.len() - 1;
        turned[last] = sum(&held) - sum(&turned[..last]);
        assert_eq!(sum(&turned) / turned.len() as f64, centre);
        let params = PlanParams::default();
        // The second pose: the hand's own chain placed on the turned patch.
        let mut problem = crate::planner::ik::IkProblem::new(&model, &q0);
        problem.points = crate::planner::repair::patch_goals(
            &model,
            hand,
            &turned,
            params.repair.contact_weight,
        )
        .collect();
        problem.free = vec![false; model.nv()];
        for q in model.own_chain(hand) {
            problem.free[q] = true;
        }
        let q1 = crate::planner::ik::solve_ik(&problem, &q0, &params.repair.ik)
            .unwrap()
            .q;
        let at = |q: &[f64], data: &mut Data| {
            crate::algorithm::forward_kinematics(&model, data, q);
            patch_fk(&model, data, hand).points
        };
        let moved = |a: &[glam::DVec3], b: &[glam::DVec3]| {
            a.iter()
                .zip(b)
                .map(|(x, y)| x.distance(*y))
                .fold(0.0, f64::max)
        };
        let e = moved(&at(&q1, &mut data), &turned);
        assert!(e < 1e-3, "the second pose is {e} m off its patch");
        let turn_size = moved(&turned, &held);
        assert!(
            turn_size > 0.02,
            "the turn moves the patch points {turn_size} m"
        );
        let contact = |points: &[glam::DVec3]| ContactTarget {
            limb: Limb::RightHand,
            effector: hand,
            points: points.to_vec(),
            normal: -fk.normal,
        };
        let poses = [
            RepairedPose {
                q: q0.clone(),
                contacts: vec![contact(&held)],
            },
            RepairedPose {
                q: q1,
                contacts: vec![contact(&turned)],
            },
        ];
        let (out, snapped, _, stuck) = consolidate_holds(
            &model,
            &crate::scene::SceneBuilder::new().build().unwrap(),
            &poses,
            &params,
            None,
        );
        assert!(stuck.is_empty(), "{stuck:?}");
        assert_eq!(snapped.len(), 1, "{snapped:?}");
        let (pose, limb, by) = snapped[0];
        assert_eq!((pose, limb), (1, Limb::RightHand));
        assert!((by - turn_size).abs() < 1e-9, "{by} against {turn_size}");
        assert_eq!(out[1].contacts[0].points, held);
        assert!(
            moved(&at(&out[1].q, &mut data), &held) <= params.repair.contact_tolerance,
            "the second pose's hand is back on the first pose's patch"
        );

        // Given the same poses, a memo of that consolidation is taken as it is (its record,
        // doctored here, shows through); given a second pose it does not know, it is not.
        let doctored = [(1, Limb::RightHand, 42.0)];
        let memo = |inputs| Consolidated {
            inputs,
            poses: &out,
            snapped: &doctored,
            realigned: &[],
            stuck: &[],
        };
        let scene = crate::scene::SceneBuilder::new().build().unwrap();
        let again = consolidate_holds(&model, &scene, &poses, &params, Some(memo(&poses)));
        assert_eq!((&again.0, &again.1), (&out, &doctored.to_vec()));
        let mut other = poses.clone();
        other[1].q[model.nv() - 1] += 0.01;
        let fresh = consolidate_holds(&model, &scene, &poses, &params, Some(memo(&other)));
        assert_eq!((&fresh.0, &fresh.1), (&out, &snapped));
    }
}
