//! Output shared by the benchmark subcommands: a plain-text table, the JSON file, and the
//! reference figures (Pinocchio and coal, from the project's anchors) they are compared with.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// One reference operation: what it is and its time (µs), per `Reference::nv` for kernels.
#[derive(Deserialize)]
pub struct RefEntry<T> {
    pub operation: String,
    pub microseconds: T,
}

/// `reference.json`.
#[derive(Deserialize)]
pub struct Reference {
    pub nv: Vec<usize>,
    pub kernels: BTreeMap<String, RefEntry<Vec<f64>>>,
    pub collision: BTreeMap<String, RefEntry<f64>>,
}

/// The reference figures embedded in the binary.
pub fn reference() -> Reference {
    serde_json::from_str(include_str!("reference.json")).expect("reference.json is valid")
}

/// A text column: header and the text for a row.
pub type TextColumn<'a> = (&'a str, &'a dyn Fn(&str) -> String);

/// Prints a table: one row per `rows` entry, one column per `cols` entry (µs, 3 decimals or
/// "-"), then a last text column.
pub fn print_table(
    corner: &str,
    rows: &[String],
    cols: &[String],
    cell: impl Fn(&str, &str) -> Option<f64>,
    (last_header, last): TextColumn,
) {
    let w0 = rows
        .iter()
        .map(String::len)
        .chain([corner.len()])
        .max()
        .unwrap_or(0);
    let widths: Vec<usize> = cols.iter().map(|c| c.len().max(9)).collect();
    let mut line = format!("{corner:w0$}");
    for (c, w) in cols.iter().zip(&widths) {
        line += &format!("  {c:>w$}");
    }
    line += &format!("  {last_header}");
    println!("{line}");
    for r in rows {
        let mut line = format!("{r:w0$}");
        for (c, w) in cols.iter().zip(&widths) {
            match cell(r, c) {
                Some(v) => line += &format!("  {v:>w$.3}"),
                None => line += &format!("  {:>w$}", "-"),
            }
        }
        line += &format!("  {}", last(r));
        println!("{}", line.trim_end());
    }
}

/// Writes `value` as pretty JSON to `path`, creating its folder.
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), String> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let text = serde_json::to_string_pretty(value).map_err(|e| e.to_string())?;
    std::fs::write(path, text + "\n").map_err(|e| format!("{}: {e}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}

/// Rows in first-seen order.
pub fn unique<'a>(items: impl Iterator<Item = &'a str>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for s in items {
        if !out.iter().any(|o| o == s) {
            out.push(s.to_string());
        }
    }
    out
}
