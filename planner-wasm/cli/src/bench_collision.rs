//! `poise bench-collision`: times capsule queries on the ITOMP truck and dodge scenes
//! (`poise_core::bench_suite`), prints query × scene with the coal reference, and optionally
//! writes the records as JSON.

use crate::{fixtures, report, CmdResult};
use poise_core::bench_suite::bench_collision;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Write the records (a JSON list) to FILE.
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// Timed queries per case and scene.
    #[arg(long, default_value_t = 200_000)]
    iterations: usize,
}

pub fn run(args: &Args) -> CmdResult {
    let recs = bench_collision(
        &fixtures::SCENES,
        args.iterations,
        "native",
        &fixtures::clock(),
    )
    .map_err(|e| e.to_string())?;
    println!(
        "{} {} queries per case, 1 thread, native (µs per query)\n",
        poise_core::version(),
        args.iterations.max(1)
    );
    let rows = report::unique(recs.iter().map(|r| r.query.as_str()));
    let cols: Vec<String> = report::unique(recs.iter().map(|r| r.scene.as_str()));
    let cell = |query: &str, scene: &str| {
        recs.iter()
            .find(|r| r.query == query && r.scene == scene)
            .map(|r| r.microseconds)
    };
    let refs = report::reference();
    let coal = |query: &str| {
        refs.collision.get(query).map_or(String::new(), |e| {
            format!("{} ({})", e.microseconds, e.operation)
        })
    };
    report::print_table("query", &rows, &cols, cell, ("coal", &coal));
    if let Some(path) = &args.json {
        report::write_json(path, &recs)?;
    }
    Ok(())
}
