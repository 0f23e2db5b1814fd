//! The three-phase planner. One file per phase or algorithm:
//! - `min_jerk`: phase 1, minimum-jerk interpolation of the key poses.
//! - `contact_forces`: the per-frame force solve inside friction pyramids.
pub mod collision_cost;
pub mod contact_forces;
pub mod min_jerk;
