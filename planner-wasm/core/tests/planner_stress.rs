//! The planner under stress: an infeasible support, a contact out of reach, key poses inside the
//! scene, extreme payloads, a 10 000-frame request, NaN in a pose, a zero-length segment. Each run
//! gets a small time budget and must end — with a result (and a diagnosis where the problem has no
//! good answer) or an error naming the pose and contact — well within seconds, never panic or hang.

mod common;

use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use common::assert_diagnosis;
use glam::{DAffine3, DVec3};
use poise_core::model::Limb;
use poise_core::planner::control::{Control, Progress};
use poise_core::planner::params::PlanParams;
use poise_core::planner::pipeline::{plan_scenario, ScenarioPlan};
use poise_core::planner::problem::LimbContact;
use poise_core::scenario::{load_scenario, parse_scenario, LoadedScenario, PayloadSpec};
use poise_core::scene::SceneBuilder;
use poise_core::{Error, Result};

/// Seconds of optimisation every run may use.
const BUDGET_S: f64 = 1.0;
/// What a run may take beyond its budget (repair and the metrics are not budgeted; the test
/// machine is shared): a hang or a runaway run fails, a slow machine does not.
const SLACK_S: f64 = 30.0;

fn spec(name: &str) -> poise_core::scenario::ScenarioSpec {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../public/scenarios");
    let file = format!("{name}.json");
    parse_scenario(&std::fs::read_to_string(dir.join(&file)).unwrap(), &file).unwrap()
}

fn load_spec(spec: &poise_core::scenario::ScenarioSpec) -> Result<LoadedScenario> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../public/scenarios");
    load_scenario(spec, &|p: &str| {
        std::fs::read(dir.join(p)).map_err(|e| Error::new(p, "", e.to_string()))
    })
}

fn params(sc: &LoadedScenario) -> PlanParams {
    PlanParams {
        time_budget_s: BUDGET_S,
        ..sc.spec.params.clone()
    }
}

/// Plans with a real clock and the budget of `params`; returns the result and the seconds taken.
fn plan(sc: &LoadedScenario, params: &PlanParams) -> (Result<ScenarioPlan>, f64) {
    let t0 = Instant::now();
    let cancel = AtomicBool::new(false);
    let now = move || t0.elapsed().as_secs_f64() * 1e3;
    let progress = |_p: Progress| {};
    let control = Control {
        now: &now,
        deadline_ms: params.time_budget_s * 1e3,
        cancel: &cancel,
        progress: &progress,
    };
    let r = plan_scenario(sc, params, &control);
    let secs = t0.elapsed().as_secs_f64();
    assert!(
        secs < params.time_budget_s + SLACK_S,
        "took {secs:.1} s with a budget of {} s",
        params.time_budget_s
    );
    (r, secs)
}

fn walk() -> LoadedScenario {
    load_spec(&spec("walk")).unwrap()
}

#[test]
fn infeasible_support_ends_with_a_diagnosis() {
    // Both key poses say no limb touches anything: nothing can hold the body up.
    let mut sc = walk();
    for p in &mut sc.poses {
        p.contacts = Limb::ALL
            .iter()
            .map(|&limb| LimbContact {
                limb,
                active: Some(false),
                stated: None,
            })
            .collect();
    }
    let (r, secs) = plan(&sc, &params(&sc));
    let out = r.unwrap().output;
    println!(
        "infeasible: {secs:.2} s, phase 3 {} after {} iterations, {:?}",
        out.phase3_stop, out.phase3_iterations, out.diagnostics
    );
    assert_diagnosis(&out.diagnostics, &["segment 1", "cannot balance"]);
    // Phase 3 gives up once its worst residual stops improving, not at its last iteration.
    let most = params(&sc).full_dof.max_iterations;
    assert_eq!(out.phase3_stop, "QualityStalled");
    assert!(
        out.phase3_iterations < most,
        "{} of {most} iterations",
        out.phase3_iterations
    );
}

#[test]
fn a_contact_out_of_reach_is_reported_for_its_pose_and_limb() {
    // The left hand is told to touch a point 3 m away from the character.
    let mut sc = walk();
    let far = sc.poses[1].q[..3].to_vec();
    sc.poses[1].contacts.retain(|c| c.limb != Limb::LeftHand);
    sc.poses[1].contacts.push(LimbContact {
        limb: Limb::LeftHand,
        active: Some(true),
        stated: Some(DVec3::new(far[0] + 3.0, far[1], 0.026)),
    });
    let (r, secs) = plan(&sc, &params(&sc));
    let plan = r.unwrap();
    let rep = &plan.repair[1];
    println!("out of reach: {secs:.2} s");
    // Repair drops the contact it cannot reach and says so, naming the pose and the limb.
    let lh = rep
        .contacts
        .iter()
        .find(|c| c.limb == Limb::LeftHand)
        .unwrap();
    assert!(!lh.active, "{lh:?}");
    let note = lh.note.as_deref().unwrap_or("");
    assert!(
        note.contains("pose 1 LH") && note.contains("dropped"),
        "{lh:?}"
    );
    assert_eq!(plan.output.times.len(), sc.spec.frames);
}

#[test]
fn key_poses_inside_the_scene_end_with_a_result() {
    // A box through the character's pelvis at both key poses.
    let mut sc = walk();
    let base = DVec3::from_slice(&sc.poses[0].q[..3]);
    let mut sb = SceneBuilder::new();
    sb.add_ground_plane(0.026).unwrap();
    sb.add_box(
        "block",
        DAffine3::from_translation(base + DVec3::new(0.2, 0.0, 0.0)),
        DVec3::new(0.4, 0.4, 0.3),
    )
    .unwrap();
    sc.scene = std::sync::Arc::new(sb.build().unwrap());
    let (r, secs) = plan(&sc, &params(&sc));
    let plan = r.unwrap();
    println!(
        "inside the scene: {secs:.2} s, penetration before repair {:.3} m, final {:.3} m",
        plan.repair[0].penetration_before_m, plan.output.final_.summary.max_penetration_m
    );
    assert!(plan.repair[0].penetration_before_m > 0.05);
    assert_eq!(plan.output.times.len(), sc.spec.frames);
}

#[test]
fn extreme_payloads_end_with_a_result() {
    for mass in [1e-3, 1e4] {
        let mut s = spec("walk");
        s.payloads.push(PayloadSpec {
            name: format!("{mass} kg"),
            limb: Limb::RightHand,
            mass_kg: mass,
            size: [0.2, 0.2, 0.2],
            offset: [0.0, 0.0, -0.1],
        });
        let sc = load_spec(&s).unwrap();
        let (r, secs) = plan(&sc, &params(&sc));
        let out = r.unwrap().output;
        let fin = &out.final_.summary;
        println!(
            "payload {mass} kg: {secs:.2} s, residual {:.2} % BW, diagnostics {:?}",
            fin.max_force_residual_pct_weight, out.diagnostics
        );
        assert!(out
            .samples
            .iter()
            .all(|s| s.q.iter().all(|x| x.is_finite())));
        assert!(fin.max_force_residual_pct_weight.is_finite());
        if mass > 1.0 {
            // 10 t in one hand: no contact forces can balance that, and the plan says so.
            assert_diagnosis(&out.diagnostics, &["not balanced", "frame"]);
        }
    }
}

#[test]
fn ten_thousand_frames_end_within_the_budget() {
    let mut sc = walk();
    sc.spec.frames = 10_000;
    let (r, secs) = plan(&sc, &params(&sc));
    let out = r.unwrap().output;
    println!("10 000 frames: {secs:.2} s, {:?}", out.timings);
    assert_eq!(out.times.len(), 10_000);
    assert_eq!(out.final_.per_frame.penetration_m.len(), 10_000);
}

#[test]
fn a_cancel_before_phase_3_keeps_the_collision_free_motion() {
    // The cancel comes as phase 2 reports its (only) segment: phase 3 must not start (its set-up
    // alone would outlast the cancel), and the result is the collision-free motion, flagged.
    let sc = walk();
    let params = sc.spec.params.clone();
    let t0 = Instant::now();
    let cancel = AtomicBool::new(false);
    let now = move || t0.elapsed().as_secs_f64() * 1e3;
    let progress = |p: Progress| {
        if p.phase == "phase2" {
            cancel.store(true, std::sync::atomic::Ordering::Relaxed);
        }
    };
    let control = Control {
        now: &now,
        deadline_ms: f64::INFINITY,
        cancel: &cancel,
        progress: &progress,
    };
    let out = plan_scenario(&sc, &params, &control).unwrap().output;
    assert!(out.cancelled);
    assert_eq!(out.phase3_iterations, 0);
    assert_eq!(out.phase3_stop, "Interrupted");
    assert_eq!(out.phase3, Default::default(), "phase 3 evaluated its cost");
    assert_eq!(out.final_.summary, out.collision_free.summary);
    assert_eq!(out.final_.trajectory.q, out.collision_free.trajectory.q);
    let last = out.times.len() - 1;
    assert_eq!(
        out.samples[last].q,
        out.collision_free.trajectory.eval(out.times[last]).q
    );
    // The plain run does go through phase 3 and ends elsewhere.
    let (full, _) = plan(&sc, &params);
    let full = full.unwrap().output;
    assert!(full.phase3_iterations > 0);
    assert_ne!(full.final_.trajectory.q, full.collision_free.trajectory.q);
}

#[test]
fn nan_in_a_pose_is_an_error_naming_the_pose() {
    let mut sc = walk();
    sc.poses[1].q[7] = f64::NAN;
    let (r, _) = plan(&sc, &params(&sc));
    let e = r.unwrap_err();
    assert_eq!(e.location, "pose 1", "{e}");
    assert!(
        e.message.contains("q[7]") && e.message.contains("finite"),
        "{e}"
    );
    let mut sc = walk();
    sc.poses[0].contacts.push(LimbContact {
        limb: Limb::LeftHand,
        active: Some(true),
        stated: Some(DVec3::new(0.0, f64::INFINITY, 0.0)),
    });
    let e = plan(&sc, &params(&sc)).0.unwrap_err();
    assert_eq!(e.location, "pose 0", "{e}");
    assert!(
        e.message.contains("LH") && e.message.contains("not finite"),
        "{e}"
    );
}

#[test]
fn a_zero_length_segment_is_an_error_naming_it() {
    let mut sc = walk();
    sc.durations[0] = 0.0;
    let (r, _) = plan(&sc, &params(&sc));
    let e = r.unwrap_err();
    assert!(e.location.contains("segment 0"), "{e}");
    assert!(e.message.contains("duration"), "{e}");
}

#[test]
fn a_rest_pose_that_asks_more_than_the_characters_strength_is_named() {
    // The suitcase, 30 kg instead of 15, the walk starting and ending at rest: twice the load
    // that brings its right wrist near its 15 N·m: its right arm cannot hold it still.
    let mut s = spec("suitcase");
    s.payloads[0].mass_kg = 30.0;
    let sc = load_spec(&s).unwrap();
    let mut p = params(&sc);
    p.full_dof.free_end_velocities = false;
    let out = plan(&sc, &p).0.unwrap().output;
    println!("{:?}", out.diagnostics);
    // Each end held at rest beyond a joint's strength is named, with its share of the limit.
    let ratio = &out.final_.per_frame.torque_ratio;
    let ends = [(0, ratio[0]), (1, ratio[ratio.len() - 1])];
    assert!(ends.iter().any(|&(_, r)| r > 1.0), "{ends:?}");
    for (pose, r) in ends.into_iter().filter(|&(_, r)| r > 1.0) {
        let pct = format!("at {:.0} % of its effort limit", 100.0 * r);
        assert_diagnosis(
            &out.diagnostics,
            &[
                &format!("key pose {}:", pose + 1),
                "at rest",
                &pct,
                "strength",
            ],
        );
    }
    // The 15 kg the scenario carries stays within the wrist's strength: no such diagnosis.
    let sc = load_spec(&spec("suitcase")).unwrap();
    let mut p = params(&sc);
    p.full_dof.free_end_velocities = false;
    let out = plan(&sc, &p).0.unwrap().output;
    assert!(
        !out.diagnostics.iter().any(|d| d.contains("strength")),
        "{:?}",
        out.diagnostics
    );
}
