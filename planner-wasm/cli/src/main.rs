//! `poise`: the command line of the Poise planner. Each subcommand is one variant of [`Command`]
//! and one module with an `Args` struct and a `run` function.

mod bench;
mod bench_collision;
mod bench_edit;
mod bench_kernels;
mod check;
mod fixtures;
mod plan;
mod planning;
mod progress;
mod report;
mod scenarios;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "poise", version, about = "Poise planner, natively")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the version of the core.
    Version,
    /// Time the rigid-body kernels on the benchmark characters.
    BenchKernels(bench_kernels::Args),
    /// Time capsule-vs-scene queries on the ITOMP truck and dodge scenes.
    BenchCollision(bench_collision::Args),
    /// List the built-in scenarios.
    Scenarios(scenarios::Args),
    /// Plan a scenario and write result.json, model.urdf, motion.csv/.bvh/.glb, scene.obj.
    Plan(plan::Args),
    /// Plan scenarios with both solvers and several thread counts; tables and JSON.
    Bench(bench::Args),
    /// Time a re-plan after a local edit (one key pose's head turned) against planning anew.
    BenchEdit(bench_edit::Args),
    /// Validate input files and say what is wrong where.
    Check(check::Args),
}

/// What a subcommand returns: a message for stderr on failure.
pub type CmdResult = Result<(), String>;

fn main() -> ExitCode {
    let result = match Cli::parse().command {
        Command::Version => {
            println!("{}", poise_core::version());
            Ok(())
        }
        Command::BenchKernels(args) => bench_kernels::run(&args),
        Command::BenchCollision(args) => bench_collision::run(&args),
        Command::Scenarios(args) => scenarios::run(&args),
        Command::Plan(args) => plan::run(&args),
        Command::Bench(args) => bench::run(&args),
        Command::BenchEdit(args) => bench_edit::run(&args),
        Command::Check(args) => check::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("poise: {e}");
            ExitCode::FAILURE
        }
    }
}
