//! `poise scenarios`: lists the scenario files of a folder (the built-in `public/scenarios` by
//! default) with their title, key poses, output frames and degrees of freedom. Each is loaded,
//! so a broken scenario shows its error in the list (and the exit status is non-zero).

use crate::{planning, CmdResult};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Folder of scenario files (default: the source tree's public/scenarios).
    #[arg(long, value_name = "DIR")]
    dir: Option<PathBuf>,
}

pub fn run(args: &Args) -> CmdResult {
    let dir = args.dir.clone().unwrap_or_else(planning::default_dir);
    let files = planning::scenario_files(&dir)?;
    if files.is_empty() {
        return Err(format!("no scenario files (*.json) in {}", dir.display()));
    }
    println!(
        "{:<10} {:<32} {:>5} {:>6} {:>4}",
        "name", "title", "poses", "frames", "DOF"
    );
    let mut failed = vec![];
    for f in &files {
        match planning::load(f, None) {
            Ok(sc) => println!(
                "{:<10} {:<32} {:>5} {:>6} {:>4}",
                sc.spec.name,
                sc.spec.title,
                sc.poses.len(),
                sc.spec.frames,
                sc.model.nv()
            ),
            Err(e) => {
                println!("{:<10} error: {e}", f.display());
                failed.push(f.display().to_string());
            }
        }
    }
    println!("\n({})", dir.display());
    if failed.is_empty() {
        Ok(())
    } else {
        Err(format!("cannot load {}", failed.join(", ")))
    }
}
