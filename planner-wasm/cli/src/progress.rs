//! A one-line progress bar on stderr (`\r`, redrawn at most 10 times a second): scenario, phase,
//! the phase's fraction, elapsed time and an estimate of the phase's remaining time. Drawn only
//! when asked for and stderr is a terminal.
//!
//! The estimate extrapolates the phase's own rate. Phase 2 reports once per finished segment;
//! phase 3 reports its iteration out of the maximum, and usually stops earlier (converged), so
//! its estimate is an upper bound, marked `≤`. Neither goes past the time budget.

use poise_core::planner::control::Progress;
use std::io::{IsTerminal, Write};
use std::sync::Mutex;

struct State {
    phase: &'static str,
    phase_start_ms: f64,
    last_draw_ms: f64,
    segments_done: usize,
    drawn: bool,
}

pub struct Bar {
    name: String,
    segments: usize,
    budget_ms: f64,
    enabled: bool,
    state: Mutex<State>,
}

const WIDTH: usize = 24;

impl Bar {
    pub fn new(name: &str, segments: usize, budget_ms: f64, wanted: bool) -> Bar {
        Bar {
            name: name.to_string(),
            segments: segments.max(1),
            budget_ms,
            enabled: wanted && std::io::stderr().is_terminal(),
            state: Mutex::new(State {
                phase: "repair",
                phase_start_ms: 0.0,
                last_draw_ms: f64::NEG_INFINITY,
                segments_done: 0,
                drawn: false,
            }),
        }
    }

    /// Takes one progress report at time `now_ms` (since the run started).
    pub fn update(&self, p: Progress, now_ms: f64) {
        if !self.enabled {
            return;
        }
        let Ok(mut s) = self.state.lock() else {
            return;
        };
        let changed = s.phase != p.phase;
        if changed {
            s.phase = p.phase;
            s.phase_start_ms = now_ms;
        }
        let fraction = if p.phase == "phase2" {
            s.segments_done += 1;
            s.segments_done as f64 / self.segments as f64
        } else {
            p.fraction
        }
        .clamp(0.0, 1.0);
        if !changed && now_ms - s.last_draw_ms < 100.0 && fraction < 1.0 {
            return;
        }
        s.last_draw_ms = now_ms;
        s.drawn = true;
        let in_phase = now_ms - s.phase_start_ms;
        let left_budget = (self.budget_ms - now_ms).max(0.0);
        let eta = if fraction > 0.0 && fraction < 1.0 {
            let e = (in_phase * (1.0 - fraction) / fraction).min(left_budget);
            let bound = if p.phase == "phase3" { "≤ " } else { "" };
            format!("phase ETA {bound}{:.1} s", e / 1e3)
        } else {
            String::new()
        };
        let filled = (fraction * WIDTH as f64).round() as usize;
        let it = if p.phase == "phase3" {
            format!(" it {}", p.iteration)
        } else {
            String::new()
        };
        let line = format!(
            "\r\x1b[2K{} {:<6} [{}{}] {:>3.0}%{it}  {:.1} s  {eta}",
            self.name,
            p.phase,
            "#".repeat(filled),
            ".".repeat(WIDTH - filled.min(WIDTH)),
            fraction * 100.0,
            now_ms / 1e3,
        );
        let mut err = std::io::stderr().lock();
        let _ = err.write_all(line.as_bytes());
        let _ = err.flush();
    }

    /// Clears the bar's line.
    pub fn finish(&self) {
        if let Ok(s) = self.state.lock() {
            if s.drawn {
                let _ = write!(std::io::stderr(), "\r\x1b[2K");
            }
        }
    }
}
