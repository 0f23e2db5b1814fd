//! `poise bench-kernels`: times the rigid-body kernels on the benchmark characters
//! (`poise_core::bench_suite`), prints kernel × character with the Pinocchio reference, and
//! optionally writes the records as JSON.

use crate::{fixtures, report, CmdResult};
use clap::ValueEnum;
use poise_core::bench_suite::{bench_kernels, CHARACTERS};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Write the records (a JSON list) to FILE.
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// Timed calls per kernel and character.
    #[arg(long, default_value_t = 50_000)]
    iterations: usize,
    /// Which character to time.
    #[arg(long, value_enum, default_value_t = Character::All)]
    character: Character,
}

#[derive(Clone, Copy, PartialEq, ValueEnum)]
enum Character {
    Rocketbox,
    Cmu,
    TestHumanoid,
    All,
}

pub fn run(args: &Args) -> CmdResult {
    let names: Vec<&str> = match args.character {
        Character::Rocketbox => vec!["rocketbox"],
        Character::Cmu => vec!["cmu"],
        Character::TestHumanoid => vec!["test-humanoid"],
        Character::All => CHARACTERS.to_vec(),
    };
    let recs = bench_kernels(
        &names,
        fixtures::ROCKETBOX_URDF,
        fixtures::CMU_BVH,
        args.iterations,
        "native",
        &fixtures::clock(),
    )
    .map_err(|e| e.to_string())?;
    println!(
        "{} {} iterations per kernel, 1 thread, native (µs per call)\n",
        poise_core::version(),
        args.iterations.max(1)
    );
    let rows = report::unique(recs.iter().map(|r| r.kernel.as_str()));
    let cols: Vec<String> = names
        .iter()
        .filter_map(|&n| recs.iter().find(|r| r.character == n))
        .map(|r| format!("{} ({})", r.character, r.dof))
        .collect();
    let cell = |kernel: &str, col: &str| {
        recs.iter()
            .find(|r| r.kernel == kernel && col.starts_with(&format!("{} (", r.character)))
            .map(|r| r.microseconds)
    };
    let refs = report::reference();
    let nv: Vec<String> = refs.nv.iter().map(|n| n.to_string()).collect();
    let header = format!("Pinocchio (nv {})", nv.join("/"));
    let pin = |kernel: &str| {
        refs.kernels.get(kernel).map_or(String::new(), |e| {
            let v: Vec<String> = e.microseconds.iter().map(|x| format!("{x:.1}")).collect();
            format!("{} ({})", v.join(" / "), e.operation)
        })
    };
    report::print_table("kernel", &rows, &cols, cell, (&header, &pin));
    if let Some(path) = &args.json {
        report::write_json(path, &recs)?;
    }
    Ok(())
}
