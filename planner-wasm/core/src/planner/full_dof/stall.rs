//! Stops phase 3 once the quality it is run for has stopped improving, far from its bars.
//!
//! Phase 3 ends early when the worst force residual, slip and penetration are all below their
//! bars (`FullDofSettings::stop_*`). A problem that cannot reach them (poses whose contacts
//! cannot hold the body, as the truck's) would otherwise spend every remaining iteration
//! trading one small cost for another while those three worst values stay where they are. So
//! after each iteration this watch keeps the best value each of the three has had so far; when,
//! over the last `window` iterations, none of those still farther than twice its bar from zero
//! improved by at least the fraction `improvement`, the run has stalled.
//!
//! The best values, not the current ones, are compared: the worst sample moves between frames
//! from one iteration to the next, and a single lucky iteration must not restart the count. A
//! value within twice its bar is left out, so a run about to reach its bars is never cut short
//! (it ends through them instead).

/// The three quality measures watched, in the order of `bars`: worst force residual (fraction
/// of body weight), worst slip (m) and deepest penetration (m).
pub(super) type Worst = [f64; 3];

pub(super) struct StallWatch {
    /// Iterations over which some measure must improve; 0 never stalls.
    window: usize,
    /// Fraction of its best value a measure must lose over `window` to count as improving.
    improvement: f64,
    /// The bars of the three measures (same units).
    bars: Worst,
    /// The best values so far after each iteration (index = iteration − 1).
    best: Vec<Worst>,
}

impl StallWatch {
    pub(super) fn new(window: usize, improvement: f64, bars: Worst) -> StallWatch {
        StallWatch {
            window,
            improvement,
            bars,
            best: Vec::new(),
        }
    }

    /// Records one iteration's worst values; true when the run has stalled.
    pub(super) fn stalled(&mut self, worst: Worst) -> bool {
        let mut best = self.best.last().copied().unwrap_or([f64::INFINITY; 3]);
        for (b, w) in best.iter_mut().zip(worst) {
            // NaN never becomes a best value.
            if w < *b {
                *b = w;
            }
        }
        self.best.push(best);
        if self.window == 0 || self.best.len() <= self.window {
            return false;
        }
        let before = self.best[self.best.len() - 1 - self.window];
        let mut far = false;
        for i in 0..3 {
            if best[i] <= 2.0 * self.bars[i] {
                continue;
            }
            far = true;
            if best[i] < (1.0 - self.improvement) * before[i] {
                return false;
            }
        }
        far
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BARS: Worst = [0.01, 0.0015, 0.0005];

    #[test]
    fn a_run_that_keeps_improving_never_stalls() {
        let mut w = StallWatch::new(10, 0.02, BARS);
        // The residual falls 1 % per iteration: 10 % per window.
        let mut r = 1.0;
        for _ in 0..200 {
            assert!(!w.stalled([r, 0.1, 0.1]));
            r *= 0.99;
        }
    }

    #[test]
    fn flat_values_far_from_the_bars_stall_after_one_window() {
        let mut w = StallWatch::new(10, 0.02, BARS);
        let stalls: Vec<bool> = (0..12).map(|_| w.stalled([1.8, 0.05, 0.2])).collect();
        assert_eq!(stalls.iter().position(|&s| s), Some(10));
    }

    #[test]
    fn improving_too_slowly_is_stalling() {
        // 0.1 % per iteration is 1 % per window, below the 2 % asked for.
        let mut w = StallWatch::new(10, 0.02, BARS);
        let mut r = 1.0;
        let stalls: Vec<bool> = (0..12)
            .map(|_| {
                r *= 0.999;
                w.stalled([r, 0.05, 0.2])
            })
            .collect();
        assert_eq!(stalls.iter().position(|&s| s), Some(10));
    }

    #[test]
    fn one_measure_improving_is_enough_to_go_on() {
        let mut w = StallWatch::new(10, 0.02, BARS);
        let mut pen = 0.2;
        for _ in 0..100 {
            assert!(!w.stalled([1.8, 0.05, pen]));
            pen *= 0.99;
        }
    }

    #[test]
    fn a_worse_iteration_does_not_undo_the_best() {
        let mut w = StallWatch::new(4, 0.02, BARS);
        // Good iterations improving 4 % each, every other iteration far worse.
        for i in 0..40 {
            let r = if i % 2 == 0 {
                1.0 - 0.02 * i as f64
            } else {
                5.0
            };
            assert!(!w.stalled([r, 1.0, 1.0]), "iteration {i}");
        }
    }

    #[test]
    fn measures_near_their_bars_never_stall_a_run() {
        let mut w = StallWatch::new(5, 0.02, BARS);
        for _ in 0..50 {
            // Residual and slip below their bars, penetration within twice its bar.
            assert!(!w.stalled([0.005, 0.001, 0.0009]));
        }
    }

    #[test]
    fn a_zero_window_never_stalls() {
        let mut w = StallWatch::new(0, 0.02, BARS);
        for _ in 0..50 {
            assert!(!w.stalled([1.0, 1.0, 1.0]));
        }
    }

    #[test]
    fn nan_is_never_a_best_value() {
        let mut w = StallWatch::new(3, 0.02, BARS);
        let mut r = 1.0;
        for _ in 0..20 {
            assert!(!w.stalled([r, 1.0, 1.0]));
            assert!(!w.stalled([f64::NAN, 1.0, 1.0]));
            r *= 0.9;
        }
        assert!(w.best.iter().all(|b| b.iter().all(|v| v.is_finite())));
    }
}
