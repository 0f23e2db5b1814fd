//! Helpers shared by the integration tests (`mod common;` in each test file that uses them).
#![allow(dead_code)] // each test file uses some of them

use std::path::{Path, PathBuf};

use poise_core::scenario::{load_scenario, parse_scenario, LoadedScenario};
use poise_core::Error;

/// The built-in scenarios' folder, `public/scenarios/` of the repository.
pub fn scenario_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../public/scenarios")
}

/// A built-in scenario loaded from the repository's own files.
pub fn load(name: &str) -> LoadedScenario {
    let dir = scenario_dir();
    let file = format!("{name}.json");
    let text = std::fs::read_to_string(dir.join(&file)).unwrap();
    let spec = parse_scenario(&text, &file).unwrap_or_else(|e| panic!("{e}"));
    let read = |p: &str| std::fs::read(dir.join(p)).map_err(|e| Error::new(p, "", e.to_string()));
    load_scenario(&spec, &read).unwrap_or_else(|e| panic!("{e}"))
}

/// Asserts that one of the diagnostics contains every one of `words`.
#[track_caller]
pub fn assert_diagnosis(diagnostics: &[String], words: &[&str]) {
    assert!(
        diagnostics
            .iter()
            .any(|d| words.iter().all(|w| d.contains(w))),
        "no diagnosis with {words:?} in {diagnostics:?}"
    );
}
