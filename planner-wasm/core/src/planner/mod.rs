//! The three-phase planner. One file per phase or algorithm:
//! - `min_jerk`: phase 1, minimum-jerk interpolation of the key poses.
pub mod min_jerk;
