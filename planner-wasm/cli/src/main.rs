//! `poise`: the command line of the Poise planner.

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("--version") | Some("version") => {
            println!("{}", poise_core::version());
            ExitCode::SUCCESS
        }
        _ => {
            eprintln!("usage: poise <command>\n\ncommands:\n  version    print the version");
            ExitCode::from(2)
        }
    }
}
