//! What `poise plan` and `poise bench` share: finding and loading a scenario, planning it on a
//! rayon pool of a chosen size with a wall-clock deadline, and the result.json value of a run
//! (the core's `result_json` plus `naturalness`, `repair_ms`, `wall_ms` and the options used).

use crate::progress::Bar;
use poise_core::planner::control::Control;
use poise_core::planner::naturalness::{naturalness, Naturalness};
use poise_core::planner::params::{PlanParams, Solver};
use poise_core::planner::pipeline::{plan_scenario_warm, ScenarioPlan};
use poise_core::planner::plan::WarmStart;
use poise_core::scenario::{load_scenario, parse_scenario, LoadedScenario};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// The built-in scenarios: `public/scenarios` of the source tree this binary was built from.
pub fn default_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../public/scenarios");
    dir.canonicalize().unwrap_or(dir)
}

/// The scenario files (`*.json`) of `dir`, sorted by file name; `index.json`, the app's list of
/// them, is not one.
pub fn scenario_files(dir: &Path) -> Result<Vec<PathBuf>, String> {
    let entries =
        std::fs::read_dir(dir).map_err(|e| format!("scenario folder {}: {e}", dir.display()))?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .filter(|p| p.file_name().is_some_and(|n| n != "index.json"))
        .collect();
    files.sort();
    Ok(files)
}

/// The scenarios a benchmark runs: `given`, or every scenario file of `dir` when none is.
pub fn scenario_names(dir: &Path, given: &[String]) -> Result<Vec<String>, String> {
    if !given.is_empty() {
        return Ok(given.to_vec());
    }
    Ok(scenario_files(dir)?
        .iter()
        .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .collect())
}

/// A scenario argument: a path when it names a file or ends in `.json` or holds a `/`,
/// otherwise the name of a file `<name>.json` in `dir`.
pub fn resolve(arg: &str, dir: &Path) -> Result<PathBuf, String> {
    let as_path = Path::new(arg);
    if as_path.is_file() || arg.ends_with(".json") || arg.contains('/') {
        if !as_path.is_file() {
            return Err(format!("scenario file {arg}: no such file"));
        }
        return Ok(as_path.to_path_buf());
    }
    let file = dir.join(format!("{arg}.json"));
    if file.is_file() {
        return Ok(file);
    }
    let names: Vec<String> = scenario_files(dir)
        .unwrap_or_default()
        .iter()
        .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .collect();
    Err(format!(
        "no scenario \"{arg}\": {} does not exist (built-in scenarios in {}: {})",
        file.display(),
        dir.display(),
        if names.is_empty() {
            "none".to_string()
        } else {
            names.join(", ")
        }
    ))
}

/// Reads, parses and loads the scenario file at `path` (its files relative to it). With `fps`,
/// the frame count becomes round(duration · fps) + 1.
pub fn load(path: &Path, fps: Option<f64>) -> Result<LoadedScenario, String> {
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| format!("scenario file {shown}: {e}"))?;
    let mut spec = parse_scenario(&text, &shown).map_err(|e| e.to_string())?;
    if let Some(f) = fps {
        if !(f.is_finite() && f > 0.0) {
            return Err(format!("--fps must be a positive number, got {f}"));
        }
        let frames = (spec.duration_s * f).round() + 1.0;
        if !(2.0..=100_000.0).contains(&frames) {
            return Err(format!(
                "--fps {f} gives {frames} frames over {} s; allowed are 2 to 100000",
                spec.duration_s
            ));
        }
        spec.frames = frames as usize;
    }
    let base = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    let read = |p: &str| {
        let full = base.join(p);
        std::fs::read(&full).map_err(|e| {
            poise_core::Error::new(
                full.display().to_string(),
                "",
                format!("{e} (named in {shown})"),
            )
        })
    };
    load_scenario(&spec, &read).map_err(|e| e.to_string())
}

/// The most threads a pool may be asked for (a typo such as 2000 is refused, not spawned).
pub const MAX_THREADS: usize = 256;

/// Parses a `--threads` value: a whole number from 1 to `MAX_THREADS`.
pub fn thread_count(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(n) if (1..=MAX_THREADS).contains(&n) => Ok(n),
        _ => Err(format!(
            "must be a whole number from 1 to {MAX_THREADS}, got {s:?}"
        )),
    }
}

/// How to run a plan.
#[derive(Clone, Debug)]
pub struct RunOptions {
    pub threads: usize,
    pub solver: Solver,
    /// Replaces the scenario's seed.
    pub seed: Option<u64>,
    /// Replaces the scenario's time budget (s).
    pub time_budget_s: Option<f64>,
    /// Draw the progress bar (when stderr is a terminal).
    pub progress: bool,
}

/// A finished run.
pub struct Run {
    pub params: PlanParams,
    pub threads: usize,
    pub plan: ScenarioPlan,
    /// Wall time of repair plus planning (ms).
    pub wall_ms: f64,
    /// Phase 1 alone and the final plan against the captured motion (mocap scenarios).
    pub naturalness: Option<(Naturalness, Naturalness)>,
}

pub fn solver_name(s: Solver) -> &'static str {
    match s {
        Solver::Fast => "fast",
        Solver::Paper => "paper",
    }
}

/// Plans `sc` with `opts` on a rayon pool of `opts.threads` threads.
pub fn run(sc: &LoadedScenario, opts: &RunOptions) -> Result<Run, String> {
    run_warm(sc, opts, None)
}

/// `run` from a previous plan of the same scenario and options (see `WarmStart`).
pub fn run_warm(
    sc: &LoadedScenario,
    opts: &RunOptions,
    warm: Option<&WarmStart>,
) -> Result<Run, String> {
    let mut params = sc.spec.params.clone();
    params.solver = opts.solver;
    if let Some(s) = opts.seed {
        params.seed = s;
    }
    if let Some(b) = opts.time_budget_s {
        if !(b.is_finite() && b > 0.0) {
            return Err(format!(
                "--time-budget must be a positive number of seconds, got {b}"
            ));
        }
        params.time_budget_s = b;
    }
    let threads = opts.threads;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| format!("cannot start {threads} threads: {e}"))?;
    let t0 = std::time::Instant::now();
    let now = move || t0.elapsed().as_secs_f64() * 1e3;
    let cancel = AtomicBool::new(false);
    let bar = Bar::new(
        &sc.spec.name,
        sc.poses.len().saturating_sub(1),
        params.time_budget_s * 1e3,
        opts.progress,
    );
    let progress = |p| bar.update(p, now());
    let control = Control {
        now: &now,
        deadline_ms: now() + params.time_budget_s * 1e3,
        cancel: &cancel,
        progress: &progress,
    };
    let plan = pool.install(|| plan_scenario_warm(sc, &params, warm, &control));
    bar.finish();
    let plan = plan.map_err(|e| format!("planning {}: {e}", sc.spec.name))?;
    let wall_ms = now();
    let out = &plan.output;
    let naturalness = naturalness(&sc.model, &out.initial.trajectory, &sc.reference_motion).zip(
        naturalness(&sc.model, &out.final_.trajectory, &sc.reference_motion),
    );
    Ok(Run {
        params,
        threads,
        plan,
        wall_ms,
        naturalness,
    })
}

/// The result.json value of `run`.
pub fn result_value(sc: &LoadedScenario, run: &Run) -> Value {
    use poise_core::io::result_json::{result_json, RunMeta};
    let mut v = result_json(
        &RunMeta {
            scenario: &sc.spec.name,
            solver: solver_name(run.params.solver),
            threads: run.threads,
            seed: run.params.seed,
            dof: sc.model.nv(),
        },
        &run.plan.output,
        &run.plan.repair,
    );
    let obj = v.as_object_mut().expect("result_json is an object");
    obj.insert("repair_ms".into(), json!(run.plan.repair_ms));
    obj.insert("wall_ms".into(), json!(run.wall_ms));
    obj.insert("time_budget_s".into(), json!(run.params.time_budget_s));
    obj.insert("diagnostics".into(), json!(run.plan.output.diagnostics));
    // Where the final trajectory's pieces join (its accelerations may jump there).
    obj.insert(
        "keyframe_times".into(),
        json!(run.plan.output.final_.trajectory.times),
    );
    obj.insert(
        "naturalness".into(),
        match &run.naturalness {
            Some((initial, final_)) => json!({
                "reference_frames": initial.frames,
                "joints": initial.joints,
                "initial": initial,
                "final": final_,
            }),
            None => Value::Null,
        },
    );
    v
}
