//! Time budget, cancellation and progress of a planning run.

use std::sync::atomic::{AtomicBool, Ordering};

/// One progress report: which phase, how far, and the current cost terms.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Progress {
    /// "repair", "phase1", "phase2", "phase3" or "metrics".
    pub phase: &'static str,
    /// Fraction of the phase done, in [0, 1].
    pub fraction: f64,
    /// Iteration within the phase (optimiser iterations, or segments done).
    pub iteration: usize,
    /// Named cost terms at this point (e.g. ("collision", 0.3)).
    pub costs: Vec<(&'static str, f64)>,
}

/// What a run may use and whom it tells. `now` is a clock in milliseconds (injected:
/// `std::time::Instant` does not exist in wasm32-unknown-unknown).
pub struct Control<'a> {
    /// Milliseconds since an arbitrary origin.
    pub now: &'a (dyn Fn() -> f64 + Sync),
    /// The run stops optimising (keeping its best result) once `now()` passes this.
    pub deadline_ms: f64,
    /// Set from another thread to stop the run as soon as possible.
    pub cancel: &'a AtomicBool,
    /// Receives progress; throttling is the receiver's business.
    pub progress: &'a (dyn Fn(Progress) + Sync),
}

impl Control<'_> {
    /// True when the run must stop: cancelled or out of time.
    pub fn should_stop(&self) -> bool {
        self.cancel.load(Ordering::Relaxed) || (self.now)() > self.deadline_ms
    }

    /// True when cancelled (as opposed to out of time).
    pub fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    /// Sends a progress report.
    pub fn report(&self, p: Progress) {
        (self.progress)(p)
    }
}

/// A control with no deadline, never cancelled, that drops progress: for tests and tools.
pub fn unbounded<R>(f: impl FnOnce(&Control) -> R) -> R {
    let cancel = AtomicBool::new(false);
    let now = || 0.0;
    let progress = |_p: Progress| {};
    f(&Control {
        now: &now,
        deadline_ms: f64::INFINITY,
        cancel: &cancel,
        progress: &progress,
    })
}
