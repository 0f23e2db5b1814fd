//! `poise bench`: plans every (selected) scenario with each solver and thread count, prints the
//! tables (runs with time per phase, the paper's Fig. 5; 1 vs N threads, Fig. 4; fast vs paper
//! per phase-3 iteration and in total) and writes the records as a JSON list.
//!
//! The paper's scheme (numerical central differences) is far slower, so its runs are capped by
//! `--paper-budget` seconds. When a paper run stops at the budget, its measured time is the time
//! within the budget, and its total to completion is an *extrapolation*: its phases 1, 2 and
//! metrics as measured plus its measured ms per phase-3 iteration times the number of phase-3
//! iterations the fast solver needed on the same problem (both run L-BFGS-B on the same cost,
//! the gradients differ only by the finite-difference error). Records say which is which.
//!
//! Table 1 of the paper gives seconds per output frame for each benchmark (anchors.md); the
//! suitcase walk is not in it and is compared with the paper's walking figure.

use crate::planning::{self, RunOptions};
use crate::{report, CmdResult};
use clap::ValueEnum;
use poise_core::planner::params::Solver;
use serde_json::{json, Value};
use std::path::PathBuf;

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Solvers {
    Fast,
    Paper,
    Both,
}

#[derive(clap::Args)]
pub struct Args {
    /// Write the records (a JSON list) to FILE.
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// Thread counts to run with (repeat the option; default 1 and 2).
    #[arg(long = "threads", value_name = "N", value_parser = planning::thread_count)]
    threads: Vec<usize>,
    /// Scenarios to run (repeat; default every scenario of the folder).
    #[arg(long = "scenario", value_name = "NAME")]
    scenarios: Vec<String>,
    /// Which solvers to run.
    #[arg(long, value_enum, default_value_t = Solvers::Both)]
    solver: Solvers,
    /// Wall-clock budget (s) of each paper-solver run.
    #[arg(long, value_name = "SECONDS", default_value_t = 120.0)]
    paper_budget: f64,
    /// Folder of the scenario files (default: the built-in scenarios).
    #[arg(long, value_name = "DIR")]
    dir: Option<PathBuf>,
    /// Seed of every run (default: each scenario's).
    #[arg(long)]
    seed: Option<u64>,
}

/// The paper's Table 1 (s per output frame), from anchors.md: (scenario, benchmark, s/frame).
const TABLE1: [(&str, &str, f64); 7] = [
    ("climb", "Climbing blocks", 0.308),
    ("truck", "Escaping from a truck", 0.289),
    ("crawl", "Crawling on obstacles", 0.459),
    ("walk", "Walking", 0.413),
    ("iron-beam", "Iron beam", 0.532),
    (
        "suitcase",
        "Walking (no suitcase benchmark in the paper)",
        0.413,
    ),
    ("push", "Pushing", 0.471),
];

fn table1(name: &str) -> Option<(&'static str, f64)> {
    TABLE1
        .iter()
        .find(|(n, _, _)| *n == name)
        .map(|(_, b, s)| (*b, *s))
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

pub fn run(args: &Args) -> CmdResult {
    let dir = args.dir.clone().unwrap_or_else(planning::default_dir);
    let names = planning::scenario_names(&dir, &args.scenarios)?;
    let threads = if args.threads.is_empty() {
        vec![1, 2]
    } else {
        args.threads.clone()
    };
    let solvers: Vec<Solver> = match args.solver {
        Solvers::Fast => vec![Solver::Fast],
        Solvers::Paper => vec![Solver::Paper],
        Solvers::Both => vec![Solver::Fast, Solver::Paper],
    };
    if !(args.paper_budget.is_finite() && args.paper_budget > 0.0) {
        return Err(format!(
            "--paper-budget must be a positive number of seconds, got {}",
            args.paper_budget
        ));
    }
    let mut records: Vec<Value> = vec![];
    for name in &names {
        let path = planning::resolve(name, &dir)?;
        let sc = planning::load(&path, None)?;
        for &solver in &solvers {
            for &n in &threads {
                let budget = (solver == Solver::Paper).then_some(args.paper_budget);
                let run = planning::run(
                    &sc,
                    &RunOptions {
                        threads: n,
                        solver,
                        seed: args.seed,
                        time_budget_s: budget,
                        progress: true,
                    },
                )?;
                let r = planning::result_value(&sc, &run);
                let rec = record(&sc.spec.name, &r, run.params.time_budget_s);
                eprintln!(
                    "{} {} {} thread(s): {:.1} s, {:.2} ms/frame, phase 3 {} iterations ({})",
                    sc.spec.name,
                    planning::solver_name(solver),
                    n,
                    f(&rec["plan_ms"]) / 1e3,
                    f(&rec["ms_per_frame"]),
                    rec["phase3_iterations"],
                    rec["phase3_stop"].as_str().unwrap_or("")
                );
                records.push(rec);
            }
        }
    }
    compare(&mut records);
    println!(
        "{} native, machine threads {}; plan = phases 1-3 (repair and metrics not included)\n",
        poise_core::version(),
        std::thread::available_parallelism().map_or(0, |n| n.get())
    );
    print_runs(&records);
    print_threads(&records);
    print_solvers(&records);
    if let Some(path) = &args.json {
        report::write_json(path, &records)?;
    }
    Ok(())
}

/// One run's record from its result.json value.
fn record(name: &str, r: &Value, budget_s: f64) -> Value {
    let t = &r["timings_ms"];
    let plan_ms = f(&t["phase1"]) + f(&t["phase2"]) + f(&t["phase3"]);
    let its = r["phase3"]["iterations"].as_u64().unwrap_or(0);
    let stop = r["phase3"]["stop"].as_str().unwrap_or("").to_string();
    let frames = r["frames"].as_u64().unwrap_or(0);
    let anchor = table1(name);
    json!({
        "scenario": name,
        "solver": r["solver"],
        "threads": r["threads"],
        "seed": r["seed"],
        "frames": frames,
        "dof": r["dof"],
        "keyframes": r["keyframes"],
        "ms_per_frame": r["ms_per_frame"],
        "plan_ms": plan_ms,
        "repair_ms": r["repair_ms"],
        "timings": t,
        "phase3_iterations": its,
        "phase3_stop": stop,
        "ms_per_phase3_iteration": if its > 0 { Value::from(f(&t["phase3"]) / its as f64) } else { Value::Null },
        "time_budget_s": budget_s,
        "stopped_by_budget": stop == "Interrupted",
        "metrics": r["metrics"],
        "naturalness": r["naturalness"],
        "paper_table1": anchor.map(|(b, s)| json!({
            "benchmark": b,
            "s_per_frame": s,
            "speedup": s * 1e3 / f(&r["ms_per_frame"]),
        })),
    })
}

/// Adds to each paper record `vs_fast`: the per-iteration and total comparison with the fast
/// run of the same scenario and thread count.
fn compare(records: &mut [Value]) {
    let fast: Vec<Value> = records
        .iter()
        .filter(|r| r["solver"] == "fast")
        .cloned()
        .collect();
    for p in records.iter_mut().filter(|r| r["solver"] == "paper") {
        let Some(fr) = fast
            .iter()
            .find(|r| r["scenario"] == p["scenario"] && r["threads"] == p["threads"])
        else {
            continue;
        };
        let (fit, pit) = (
            f(&fr["ms_per_phase3_iteration"]),
            f(&p["ms_per_phase3_iteration"]),
        );
        let t = &p["timings"];
        let budget_hit = p["stopped_by_budget"].as_bool().unwrap_or(false);
        let fast_its = fr["phase3_iterations"].as_f64().unwrap_or(0.0);
        let (paper_total, extrapolated) = if budget_hit {
            (
                f(&t["phase1"]) + f(&t["phase2"]) + pit * fast_its.max(f(&p["phase3_iterations"])),
                true,
            )
        } else {
            (f(&p["plan_ms"]), false)
        };
        let fast_total = f(&fr["plan_ms"]);
        p["vs_fast"] = json!({
            "fast_ms_per_phase3_iteration": fit,
            "paper_ms_per_phase3_iteration": pit,
            "ratio_fast_over_paper_per_iteration": fit / pit,
            "fast_plan_ms": fast_total,
            "paper_plan_ms_measured": f(&p["plan_ms"]),
            "paper_plan_ms_to_completion": paper_total,
            "paper_total_is_extrapolated": extrapolated,
            "extrapolation": if extrapolated {
                "paper phases 1-2 as measured + paper ms per phase-3 iteration x max(fast's, paper's) phase-3 iteration count"
            } else { "none: the paper run finished within its budget" },
            "ratio_fast_over_paper_total": fast_total / paper_total,
        });
    }
}

fn s(v: &Value) -> String {
    match v {
        Value::String(x) => x.clone(),
        Value::Null => "-".into(),
        _ => v.to_string(),
    }
}

fn print_runs(records: &[Value]) {
    println!("Runs (ms per phase: the paper's Fig. 5; Table 1 s/frame from the paper)");
    println!(
        "{:<9} {:<5} {:>3} {:>5} {:>3} {:>9} {:>8} {:>8} {:>9} {:>9} {:>8} {:>5} {:>8} {:<13} {:>8} {:>8} {:>8} {:>8} {:>8} {:>6} {:>6} {:>7} {:>7} {:>8}",
        "scenario", "solv", "thr", "frm", "dof", "ms/frame", "plan s", "p1 ms", "p2 ms", "p3 ms",
        "metr ms", "p3 it", "ms/it", "p3 stop", "pen mm", "limb mm", "slip mm", "res %w", "mom Nm", "τ/lim", "τ over", "nat deg", "com cm", "x Tab.1"
    );
    for r in records {
        let m = &r["metrics"];
        let t = &r["timings"];
        let nat = &r["naturalness"]["final"];
        let opt = |v: &Value, digits: usize| {
            v.as_f64()
                .map_or("-".to_string(), |x| format!("{x:.digits$}"))
        };
        println!(
            "{:<9} {:<5} {:>3} {:>5} {:>3} {:>9.2} {:>8.2} {:>8.1} {:>9.1} {:>9.1} {:>8.1} {:>5} {:>8} {:<13} {:>8.2} {:>8.2} {:>8.2} {:>8.3} {:>8.2} {:>6.2} {:>6} {:>7} {:>7} {:>8}",
            s(&r["scenario"]),
            s(&r["solver"]),
            s(&r["threads"]),
            s(&r["frames"]),
            s(&r["dof"]),
            f(&r["ms_per_frame"]),
            f(&r["plan_ms"]) / 1e3,
            f(&t["phase1"]),
            f(&t["phase2"]),
            f(&t["phase3"]),
            f(&t["metrics"]),
            s(&r["phase3_iterations"]),
            opt(&r["ms_per_phase3_iteration"], 2),
            s(&r["phase3_stop"]),
            f(&m["max_penetration_m"]) * 1e3,
            f(&m["max_contact_limb_penetration_m"]) * 1e3,
            f(&m["max_contact_slip_m"]) * 1e3,
            f(&m["max_force_residual_pct_weight"]),
            f(&m["max_moment_residual_Nm"]),
            f(&m["max_torque_ratio"]),
            s(&m["torque_limit_violations"]),
            opt(&nat["rms_joint_error_deg"], 2),
            opt(&nat["rms_com_error_cm"], 2),
            opt(&r["paper_table1"]["speedup"], 1),
        );
    }
    let nat: Vec<&Value> = records
        .iter()
        .filter(|r| !r["naturalness"].is_null())
        .collect();
    if !nat.is_empty() {
        println!(
            "\nNaturalness against the captured motion (RMS; phase 1 alone vs the final plan)"
        );
        println!(
            "{:<9} {:<5} {:>3} {:>14} {:>14} {:>14} {:>14}",
            "scenario", "solv", "thr", "p1 joint deg", "final joint", "p1 CoM cm", "final CoM cm"
        );
        for r in nat {
            let n = &r["naturalness"];
            println!(
                "{:<9} {:<5} {:>3} {:>14.3} {:>14.3} {:>14.3} {:>14.3}",
                s(&r["scenario"]),
                s(&r["solver"]),
                s(&r["threads"]),
                f(&n["initial"]["rms_joint_error_deg"]),
                f(&n["final"]["rms_joint_error_deg"]),
                f(&n["initial"]["rms_com_error_cm"]),
                f(&n["final"]["rms_com_error_cm"]),
            );
        }
    }
}

/// 1 vs more threads (the paper's Fig. 4): plan time of each thread count, speedup over 1.
fn print_threads(records: &[Value]) {
    let mut threads: Vec<u64> = records
        .iter()
        .filter_map(|r| r["threads"].as_u64())
        .collect();
    threads.sort();
    threads.dedup();
    if threads.len() < 2 {
        return;
    }
    println!("\nThreads (the paper's Fig. 4): plan s per thread count, speedup over the fewest");
    let mut header = format!("{:<9} {:<5}", "scenario", "solv");
    for t in &threads {
        header += &format!(" {:>10}", format!("{t} thr s"));
    }
    for t in &threads[1..] {
        header += &format!(" {:>10}", format!("x ({t})"));
    }
    println!("{header}");
    let mut seen = vec![];
    for r in records {
        let key = (s(&r["scenario"]), s(&r["solver"]));
        if seen.contains(&key) {
            continue;
        }
        seen.push(key.clone());
        let time = |t: u64| {
            records
                .iter()
                .find(|x| {
                    s(&x["scenario"]) == key.0
                        && s(&x["solver"]) == key.1
                        && x["threads"].as_u64() == Some(t)
                })
                .map(|x| f(&x["plan_ms"]) / 1e3)
        };
        let mut line = format!("{:<9} {:<5}", key.0, key.1);
        for &t in &threads {
            line += &time(t).map_or(format!(" {:>10}", "-"), |x| format!(" {x:>10.2}"));
        }
        let base = time(threads[0]);
        for &t in &threads[1..] {
            line += &match (base, time(t)) {
                (Some(b), Some(x)) => format!(" {:>10.2}", b / x),
                _ => format!(" {:>10}", "-"),
            };
        }
        let budget = records.iter().any(|x| {
            s(&x["scenario"]) == key.0 && s(&x["solver"]) == key.1 && x["stopped_by_budget"] == true
        });
        if budget {
            line += "  (stopped at the budget: equal times, not a scaling measure)";
        }
        println!("{line}");
    }
}

/// Fast vs paper: per phase-3 iteration (measured) and in total (measured or extrapolated).
fn print_solvers(records: &[Value]) {
    let cmp: Vec<&Value> = records.iter().filter(|r| !r["vs_fast"].is_null()).collect();
    if cmp.is_empty() {
        return;
    }
    println!("\nFast vs paper solver, same problem (ratio fast/paper: smaller is faster)");
    println!(
        "{:<9} {:>3} {:>12} {:>12} {:>10} {:>10} {:>11} {:>10} {:>10} {:>10}",
        "scenario",
        "thr",
        "fast ms/it",
        "paper ms/it",
        "ratio/it",
        "fast s",
        "paper s ≤bgt",
        "paper s",
        "ratio tot",
        "paper total"
    );
    for r in cmp {
        let c = &r["vs_fast"];
        println!(
            "{:<9} {:>3} {:>12.2} {:>12.2} {:>10.4} {:>10.2} {:>11.2} {:>10.2} {:>10.4} {:>10}",
            s(&r["scenario"]),
            s(&r["threads"]),
            f(&c["fast_ms_per_phase3_iteration"]),
            f(&c["paper_ms_per_phase3_iteration"]),
            f(&c["ratio_fast_over_paper_per_iteration"]),
            f(&c["fast_plan_ms"]) / 1e3,
            f(&c["paper_plan_ms_measured"]) / 1e3,
            f(&c["paper_plan_ms_to_completion"]) / 1e3,
            f(&c["ratio_fast_over_paper_total"]),
            if c["paper_total_is_extrapolated"] == true {
                "extrapol."
            } else {
                "measured"
            }
        );
    }
}
