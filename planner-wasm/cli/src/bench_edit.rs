//! `poise bench-edit`: how long a re-plan after a local edit takes (the anchors' goal: one key
//! pose edited and re-planned in under 100 ms). Per scenario: plan it; edit its middle key pose
//! (`--edit head`: turn the head by `--angle`, no contact moves; `--edit hand`: drag the patch of
//! a free hand or foot by (4, −4, 6) cm with the app's inverse kinematics, the limbs in contact
//! held, as the e2e drag test does, or a hand in contact where none is free), so that only the
//! two segments beside that pose need planning again; re-plan from the first plan (`ScenarioPlan::warm_start`) and, for
//! comparison, from scratch; print a table and write the records as JSON.
//!
//! Each record holds both re-plans' times (phases 1-3, as `poise bench`; and wall time with
//! repair and metrics), the segments the warm re-plan optimised, how many output frames it
//! changed and how many of those lie outside those segments (none should), and both re-plans'
//! quality (the `metrics` of result.json).

use crate::planning::{self, Run, RunOptions};
use crate::{report, CmdResult};
use glam::DVec3;
use poise_core::model::{JointKind, Limb};
use poise_core::planner::params::Solver;
use poise_core::planner::pose_drag::{drag_end_effector, handle_position, DragHandle};
use poise_core::scenario::LoadedScenario;
use serde_json::{json, Value};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Write the records (a JSON list) to FILE.
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// Threads of every plan.
    #[arg(long, value_name = "N", default_value_t = 2, value_parser = planning::thread_count)]
    threads: usize,
    /// Scenarios to run (repeat; default every scenario of the folder).
    #[arg(long = "scenario", value_name = "NAME")]
    scenarios: Vec<String>,
    /// What the edit of the middle key pose is.
    #[arg(long, value_enum, default_value_t = Edit::Head)]
    edit: Edit,
    /// The turn of the head (rad), for `--edit head`.
    #[arg(long, value_name = "RAD", default_value_t = 0.2)]
    angle: f64,
    /// Folder of the scenario files (default: the built-in scenarios).
    #[arg(long, value_name = "DIR")]
    dir: Option<PathBuf>,
    /// Seed of every run (default: each scenario's).
    #[arg(long)]
    seed: Option<u64>,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Edit {
    Head,
    Hand,
}

/// How far `--edit hand` drags the patch (m, world).
const DRAG: DVec3 = DVec3::new(0.04, -0.04, 0.06);

/// Drags the patch of the first free hand or foot of repaired key pose `pose` of `first` by
/// `DRAG`, the other limbs in contact held (when every limb is in contact, as on climb's wall,
/// the first hand: its patch then snaps onto the surface under it, a move of its hold); returns
/// the new configuration, the limb and whether it was in contact.
fn drag_limb(
    sc: &LoadedScenario,
    first: &Run,
    pose: usize,
) -> Result<(Vec<f64>, Limb, bool), String> {
    let model = &sc.model;
    let rep = &first.plan.repaired[pose];
    let active: Vec<Limb> = rep.contacts.iter().map(|c| c.limb).collect();
    let limbs = [
        Limb::LeftHand,
        Limb::RightHand,
        Limb::LeftFoot,
        Limb::RightFoot,
    ];
    let (limb, centre) = limbs
        .iter()
        .filter(|l| !active.contains(l))
        .chain(limbs.iter())
        .find_map(|&l| Some((l, handle_position(model, &rep.q, DragHandle::Limb(l))?)))
        .ok_or_else(|| {
            format!(
                "scenario {}: its character has no hand or foot to drag",
                sc.spec.name
            )
        })?;
    let r = drag_end_effector(
        model,
        &sc.scene,
        &rep.q,
        limb,
        centre + DRAG,
        &active,
        &first.params.repair,
    )
    .map_err(|e| format!("scenario {}: dragging key pose {pose}: {e}", sc.spec.name))?;
    Ok((r.q, limb, active.contains(&limb)))
}

/// The first actuated revolute joint whose name says "head": turning it moves no contact.
fn head_joint(sc: &LoadedScenario) -> Result<usize, String> {
    sc.model
        .joints
        .iter()
        .position(|j| {
            j.actuated && j.kind == JointKind::Revolute && j.name.to_lowercase().contains("head")
        })
        .ok_or_else(|| {
            format!(
                "scenario {}: its character has no joint named like a head to turn",
                sc.spec.name
            )
        })
}

fn plan_ms(run: &Run) -> f64 {
    let t = &run.plan.output.timings;
    t.phase1_ms + t.phase2_ms + t.phase3_ms
}

pub fn run(args: &Args) -> CmdResult {
    if !(args.angle.is_finite() && args.angle != 0.0) {
        return Err(format!(
            "--angle must be a non-zero number of radians, got {}",
            args.angle
        ));
    }
    let dir = args.dir.clone().unwrap_or_else(planning::default_dir);
    let names = planning::scenario_names(&dir, &args.scenarios)?;
    let opts = RunOptions {
        threads: args.threads,
        solver: Solver::Fast,
        seed: args.seed,
        time_budget_s: None,
        progress: true,
    };
    let mut records = vec![];
    for name in &names {
        let sc = planning::load(&planning::resolve(name, &dir)?, None)?;
        let first = planning::run(&sc, &opts)?;
        let mut edited = sc.clone();
        let n = edited.poses.len();
        let pose = n / 2;
        let edit = match args.edit {
            Edit::Head => {
                let joint = head_joint(&edited)?;
                edited.poses[pose].q[joint] += args.angle;
                json!({ "kind": "head", "joint": sc.model.joints[joint].name, "angle_rad": args.angle })
            }
            Edit::Hand => {
                let (q, limb, in_contact) = drag_limb(&sc, &first, pose)?;
                edited.poses[pose].q = q;
                json!({ "kind": "hand", "limb": limb, "in_contact": in_contact, "drag_m": [DRAG.x, DRAG.y, DRAG.z] })
            }
        };
        let warm = planning::run_warm(&edited, &opts, Some(&first.plan.warm_start()))?;
        let cold = planning::run(&edited, &opts)?;
        let record = record(&sc, &first, &warm, &cold, pose, edit);
        eprintln!(
            "{name}: warm re-plan {:.0} ms ({} of {} segments), from scratch {:.0} ms",
            f(&record["warm"]["plan_ms"]),
            warm.plan.output.reoptimised_segments.len(),
            n.saturating_sub(1),
            f(&record["cold"]["plan_ms"]),
        );
        records.push(record);
    }
    let what = match args.edit {
        Edit::Head => format!(
            "the head of the middle key pose turned by {} rad",
            args.angle
        ),
        Edit::Hand => format!(
            "a hand or foot of the middle key pose dragged by ({}, {}, {}) m",
            DRAG.x, DRAG.y, DRAG.z
        ),
    };
    println!(
        "{} native, {} thread(s); {what}; plan = phases 1-3\n",
        poise_core::version(),
        opts.threads,
    );
    print_table(&records);
    if let Some(path) = &args.json {
        report::write_json(path, &records)?;
    }
    Ok(())
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

/// One scenario's record.
fn record(
    sc: &LoadedScenario,
    first: &Run,
    warm: &Run,
    cold: &Run,
    pose: usize,
    edit: Value,
) -> Value {
    let (a, b) = (&first.plan.output, &warm.plan.output);
    let re = &b.reoptimised_segments;
    // Segment s spans key pose times [start[s], start[s + 1]]; a key pose it shares with a kept
    // segment stays put, but the edited pose itself is inside.
    let mut start = vec![0.0];
    for d in &sc.durations {
        start.push(start.last().unwrap() + d);
    }
    let inside = |t: f64| re.iter().any(|&s| t >= start[s] && t <= start[s + 1]);
    let changed: Vec<usize> = (0..b.samples.len())
        .filter(|&i| a.samples[i].q != b.samples[i].q)
        .collect();
    let outside = changed.iter().filter(|&&i| !inside(b.times[i])).count();
    let side = |run: &Run| {
        let r = planning::result_value(sc, run);
        json!({
            "plan_ms": plan_ms(run),
            "wall_ms": run.wall_ms,
            "timings": r["timings_ms"],
            "phase3_iterations": r["phase3"]["iterations"],
            "phase3_stop": r["phase3"]["stop"],
            "phase3_start": r["phase3"]["start"],
            "metrics": r["metrics"],
        })
    };
    json!({
        "scenario": sc.spec.name,
        "threads": warm.threads,
        "seed": warm.params.seed,
        "frames": b.samples.len(),
        "dof": sc.model.nv(),
        "key_poses": sc.poses.len(),
        "segments": sc.poses.len().saturating_sub(1),
        "edited_pose": pose,
        "edit": edit,
        "first_plan_ms": plan_ms(first),
        "reoptimised_segments": re,
        "frames_changed": changed.len(),
        "frames_changed_outside_reoptimised_segments": outside,
        "warm": side(warm),
        "cold": side(cold),
    })
}

fn print_table(records: &[Value]) {
    println!(
        "{:<9} {:>5} {:>5} {:>6} {:>9} {:>9} {:>9} {:>6} {:>7} {:>7} {:>9} {:>9} {:>8} {:>8} {:>8} {:>8}",
        "scenario", "frm", "poses", "re/seg", "first ms", "warm ms", "cold ms", "x", "changed",
        "outside", "warm res", "cold res", "warm pen", "cold pen", "w slip", "c slip"
    );
    for r in records {
        let (w, c) = (&r["warm"], &r["cold"]);
        let m = |side: &Value, key: &str| f(&side["metrics"][key]);
        println!(
            "{:<9} {:>5} {:>5} {:>6} {:>9.0} {:>9.0} {:>9.0} {:>6.1} {:>7} {:>7} {:>8.2}% {:>8.2}% {:>8.2} {:>8.2} {:>8.2} {:>8.2}",
            r["scenario"].as_str().unwrap_or(""),
            f(&r["frames"]),
            f(&r["key_poses"]),
            format!(
                "{}/{}",
                r["reoptimised_segments"].as_array().map_or(0, Vec::len),
                r["segments"]
            ),
            f(&r["first_plan_ms"]),
            f(&w["plan_ms"]),
            f(&c["plan_ms"]),
            f(&c["plan_ms"]) / f(&w["plan_ms"]),
            f(&r["frames_changed"]),
            f(&r["frames_changed_outside_reoptimised_segments"]),
            m(w, "max_force_residual_pct_weight"),
            m(c, "max_force_residual_pct_weight"),
            m(w, "max_penetration_m") * 1e3,
            m(c, "max_penetration_m") * 1e3,
            m(w, "max_contact_slip_m") * 1e3,
            m(c, "max_contact_slip_m") * 1e3,
        );
    }
    println!(
        "\n(res: worst force residual, % of body weight; pen and slip: worst, mm; x: cold / warm)"
    );
}
