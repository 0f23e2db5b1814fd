//! `result.json`: what a plan produced and how good it is, for people and scripts.
//!
//! Top level: `format` ("poise-result"), `version`, `poise` (core version), `scenario`, `solver`,
//! `threads`, `seed`, `dof`, `frames`, `fps`, `keyframes`, `timings_ms` (per phase and total),
//! `ms_per_frame`, `metrics` (the summary of the final plan: maxima, RMS and violation counts),
//! `phases` (the same summary for the initial and collision-free snapshots), `per_frame` (every
//! per-frame metric of the final plan, one array each), `phase2` (per segment), `phase3`
//! (iterations, stop reason, worst values with its planned forces, `final_forces`: where the
//! final frames' forces come from, the segments it optimised: all but those a warm start kept),
//! `repair` (per pose and contact), `cancelled`.

use serde_json::{json, Value};

use crate::planner::plan::PlanOutput;
use crate::planner::problem::PoseRepair;

/// Format tag and version of result.json.
pub const RESULT_FORMAT: &str = "poise-result";
pub const RESULT_VERSION: u32 = 1;

/// Facts about the run that the output itself does not know.
#[derive(Clone, Debug)]
pub struct RunMeta<'a> {
    pub scenario: &'a str,
    /// "fast" or "paper".
    pub solver: &'a str,
    pub threads: usize,
    pub seed: u64,
    pub dof: usize,
}

/// The result.json value of a plan.
pub fn result_json(meta: &RunMeta, out: &PlanOutput, repair: &[PoseRepair]) -> Value {
    let frames = out.times.len();
    let span = out.times.last().copied().unwrap_or(0.0) - out.times.first().copied().unwrap_or(0.0);
    let t = &out.timings;
    json!({
        "format": RESULT_FORMAT,
        "version": RESULT_VERSION,
        "poise": crate::version(),
        "scenario": meta.scenario,
        "solver": meta.solver,
        "threads": meta.threads,
        "seed": meta.seed,
        "dof": meta.dof,
        "frames": frames,
        "fps": if span > 0.0 { (frames as f64 - 1.0) / span } else { 0.0 },
        "keyframes": out.keyframes,
        "inserted_per_segment": out.inserted_per_segment,
        "timings_ms": {
            "phase1": t.phase1_ms, "phase2": t.phase2_ms, "phase3": t.phase3_ms,
            "metrics": t.metrics_ms, "total": t.total_ms,
        },
        "ms_per_frame": if frames > 0 { (t.phase1_ms + t.phase2_ms + t.phase3_ms) / frames as f64 } else { 0.0 },
        "metrics": out.final_.summary,
        "phases": { "initial": out.initial.summary, "collision_free": out.collision_free.summary },
        "per_frame": { "t": out.times, "final": out.final_.per_frame },
        "phase2": out.phase2,
        "phase3": { "iterations": out.phase3_iterations, "stop": out.phase3_stop, "worst": out.phase3, "final_forces": out.final_forces, "reoptimised_segments": out.reoptimised_segments, "start": if out.phase3_from_previous { "previous_plan" } else { "phase2" } },
        "repair": repair,
        "cancelled": out.cancelled,
    })
}
