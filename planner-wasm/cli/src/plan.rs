//! `poise plan <scenario> --out DIR`: plans one scenario and writes its interchange files:
//! `result.json` (metrics, timings, per-frame values, naturalness), `repair.json`, `model.urdf`
//! (the planned character, payloads merged), `motion.csv`, `motion.bvh`, `motion.glb`,
//! `motion.json` (playable without the planner, as `<poise-player>` reads it) and `scene.obj`.
//! Progress on stderr, the summary table on stdout.

use crate::planning::{self, RunOptions};
use crate::CmdResult;
use clap::ValueEnum;
use poise_core::io::{
    motion_bvh::motion_bvh, motion_csv::motion_csv, motion_glb::motion_glb,
    motion_json::motion_json, obj_export::scene_to_obj, urdf_export::export_urdf,
};
use poise_core::planner::display::snapshot_arrays;
use poise_core::planner::params::Solver;
use poise_core::scenario::LoadedScenario;
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SolverArg {
    Fast,
    Paper,
}

impl From<SolverArg> for Solver {
    fn from(s: SolverArg) -> Solver {
        match s {
            SolverArg::Fast => Solver::Fast,
            SolverArg::Paper => Solver::Paper,
        }
    }
}

#[derive(clap::Args)]
pub struct Args {
    /// A built-in scenario name (`poise scenarios`) or a path to a scenario file.
    scenario: String,
    /// Folder to write the files into (created if missing). Files of an earlier run there are
    /// not overwritten unless `--force` is given.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Overwrite the output files that already exist in DIR.
    #[arg(long)]
    force: bool,
    /// Threads of the rayon pool.
    #[arg(long, default_value_t = 2, value_parser = planning::thread_count)]
    threads: usize,
    /// Optimiser scheme of phase 3: Poise's analytic gradients or the paper's numerical ones.
    #[arg(long, value_enum, default_value_t = SolverArg::Fast)]
    solver: SolverArg,
    /// Output frame rate: the frame count becomes round(duration · F) + 1 (default: the
    /// scenario's own frame count).
    #[arg(long, value_name = "F")]
    fps: Option<f64>,
    /// Seed of the random choices (default: the scenario's).
    #[arg(long, value_name = "S")]
    seed: Option<u64>,
    /// Wall-clock budget of the run (default: the scenario's, 120 s unless it says otherwise).
    #[arg(long, value_name = "SECONDS")]
    time_budget: Option<f64>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Folder that scenario names are looked up in (default: the built-in scenarios).
    #[arg(long, value_name = "DIR")]
    dir: Option<PathBuf>,
}

pub fn run(args: &Args) -> CmdResult {
    let dir = args.dir.clone().unwrap_or_else(planning::default_dir);
    let path = planning::resolve(&args.scenario, &dir)?;
    let sc = planning::load(&path, args.fps)?;
    // Before the run, so that a refusal costs nothing.
    refuse_overwrite(&args.out, args.force)?;
    let run = planning::run(
        &sc,
        &RunOptions {
            threads: args.threads,
            solver: args.solver.into(),
            seed: args.seed,
            time_budget_s: args.time_budget,
            progress: !args.quiet,
        },
    )?;
    let result = planning::result_value(&sc, &run);
    write_files(&args.out, &sc, &run, &result)?;
    print_summary(&sc, &run, &result);
    println!("\nwrote {}", args.out.display());
    Ok(())
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> CmdResult {
    let p = dir.join(name);
    std::fs::write(&p, bytes).map_err(|e| format!("cannot write {}: {e}", p.display()))
}

/// The files `plan` writes into its output folder.
pub const OUTPUT_FILES: [&str; 8] = [
    "result.json",
    "repair.json",
    "model.urdf",
    "motion.csv",
    "scene.obj",
    "motion.bvh",
    "motion.glb",
    "motion.json",
];

/// An error naming the output files that already exist in `dir`, unless `force`.
fn refuse_overwrite(dir: &Path, force: bool) -> CmdResult {
    let existing: Vec<&str> = OUTPUT_FILES
        .iter()
        .copied()
        .filter(|f| dir.join(f).exists())
        .collect();
    if force || existing.is_empty() {
        return Ok(());
    }
    Err(format!(
        "{} already holds {} of an earlier run; nothing was written (--force overwrites them)",
        dir.display(),
        existing.join(", ")
    ))
}

/// Writes the eight files of a run (`OUTPUT_FILES`) into `dir`.
pub fn write_files(
    dir: &Path,
    sc: &LoadedScenario,
    run: &planning::Run,
    result: &serde_json::Value,
) -> CmdResult {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let out = &run.plan.output;
    let model = &sc.model;
    let json = |v: &serde_json::Value| serde_json::to_vec_pretty(v).expect("JSON values print");
    write(dir, "result.json", &json(result))?;
    write(
        dir,
        "repair.json",
        &json(&serde_json::to_value(&run.plan.repair).map_err(|e| e.to_string())?),
    )?;
    write(dir, "model.urdf", export_urdf(model).as_bytes())?;
    let forces: Vec<_> = out
        .final_
        .contacts
        .iter()
        .map(|c| c.forces.clone())
        .collect();
    write(
        dir,
        "motion.csv",
        motion_csv(model, &out.samples, &forces).as_bytes(),
    )?;
    write(dir, "scene.obj", scene_to_obj(&sc.scene).as_bytes())?;
    let frame_time = match out.times.as_slice() {
        [a, b, ..] => b - a,
        _ => 1.0 / 30.0,
    };
    let bvh = motion_bvh(model, &out.samples, frame_time).map_err(|e| e.to_string())?;
    write(dir, "motion.bvh", bvh.as_bytes())?;
    let glb = motion_glb(model, &out.samples, &sc.spec.name).map_err(|e| e.to_string())?;
    write(dir, "motion.glb", &glb)?;
    let playable = snapshot_arrays(out, &out.final_, run.params.friction);
    let playable = motion_json(&sc.spec.name, model, &sc.scene, &playable);
    write(dir, "motion.json", playable.to_string().as_bytes())?;
    Ok(())
}

fn num(v: &serde_json::Value) -> String {
    match v.as_f64() {
        Some(x) if v.is_u64() || v.is_i64() => format!("{x:.0}"),
        Some(x) if x != 0.0 && x.abs() < 1e-3 => format!("{x:.3e}"),
        Some(x) => format!("{x:.4}"),
        None => v.to_string(),
    }
}

/// The summary table: metrics of each phase's snapshot, timings, naturalness.
pub fn print_summary(sc: &LoadedScenario, run: &planning::Run, result: &serde_json::Value) {
    let out = &run.plan.output;
    println!(
        "{} ({}): {} key poses, {} frames, {} DOF, solver {}, {} thread(s), seed {}",
        sc.spec.name,
        sc.spec.title,
        sc.poses.len(),
        out.times.len(),
        sc.model.nv(),
        planning::solver_name(run.params.solver),
        run.threads,
        run.params.seed
    );
    let snaps = [
        &result["phases"]["initial"],
        &result["phases"]["collision_free"],
        &result["metrics"],
    ];
    println!(
        "\n{:<32} {:>14} {:>14} {:>14}",
        "metric", "phase 1", "phase 2", "final"
    );
    if let Some(keys) = result["metrics"].as_object() {
        // Scalars only: the per-joint torque list is printed below the table.
        for k in keys.keys().filter(|k| !result["metrics"][*k].is_array()) {
            println!(
                "{k:<32} {:>14} {:>14} {:>14}",
                num(&snaps[0][k]),
                num(&snaps[1][k]),
                num(&snaps[2][k])
            );
        }
    }
    if let Some((i, f)) = &run.naturalness {
        println!(
            "{:<32} {:>14.3} {:>14} {:>14.3}",
            "rms_joint_error_deg (vs mocap)", i.rms_joint_error_deg, "", f.rms_joint_error_deg
        );
        println!(
            "{:<32} {:>14.3} {:>14} {:>14.3}",
            "rms_com_error_cm (vs mocap)", i.rms_com_error_cm, "", f.rms_com_error_cm
        );
    }
    if let Some(over) = result["metrics"]["torque_limit_by_joint"].as_array() {
        if !over.is_empty() {
            let shown: Vec<String> = over
                .iter()
                .take(5)
                .map(|o| {
                    format!(
                        "{} {} frames (up to {:.2} × its limit)",
                        o["joint"].as_str().unwrap_or("?"),
                        o["frames"],
                        o["max_ratio"].as_f64().unwrap_or(f64::NAN)
                    )
                })
                .collect();
            let more = over.len().saturating_sub(5);
            println!(
                "\nover their torque limit (final): {}{}",
                shown.join(", "),
                if more > 0 {
                    format!(", and {more} joints more")
                } else {
                    String::new()
                }
            );
        }
    }
    let t = &out.timings;
    println!(
        "\ntimings (ms): repair {:.1}, phase 1 {:.1}, phase 2 {:.1}, phase 3 {:.1} ({} iterations, {}), metrics {:.1}; total {:.1}; {:.2} ms per frame (phases 1-3)",
        run.plan.repair_ms,
        t.phase1_ms,
        t.phase2_ms,
        t.phase3_ms,
        out.phase3_iterations,
        out.phase3_stop,
        t.metrics_ms,
        t.total_ms,
        result["ms_per_frame"].as_f64().unwrap_or(f64::NAN)
    );
    for d in &out.diagnostics {
        println!("note: {d}");
    }
    if out.cancelled {
        println!("note: the run was cancelled; this is its best result so far");
    }
}
