//! `poise check <file>...`: validates every file with the core's readers (`io::check`) and
//! prints, per file, what it holds or what is wrong and where. Exit status 0 only when every
//! file is valid.

use crate::CmdResult;

/// Arguments of `poise check`.
#[derive(clap::Args)]
pub struct Args {
    /// Files to validate (.urdf, .bvh, .prm/.path, .glb/.gltf, .dae, .stl, scenario .json).
    #[arg(required = true)]
    pub files: Vec<std::path::PathBuf>,
}

pub fn run(args: &Args) -> CmdResult {
    let mut bad = 0;
    for path in &args.files {
        let name = path.display().to_string();
        let result = std::fs::read(path)
            .map_err(|e| format!("{name}: cannot read: {e}"))
            .and_then(|bytes| {
                poise_core::io::check::check_file(&name, &bytes).map_err(|e| e.to_string())
            });
        match result {
            Ok(what) => println!("ok    {name}: {what}"),
            Err(e) => {
                bad += 1;
                println!("error {e}");
            }
        }
    }
    if bad == 0 {
        Ok(())
    } else {
        Err(format!("{bad} of {} files have problems", args.files.len()))
    }
}
