//! Numerical optimisation used by the planner phases.
//! - `lbfgsb`: L-BFGS with box constraints (the paper's optimiser, and Poise's outer loop).
//! - `nnls`: non-negative least squares (contact forces inside friction pyramids).
pub mod lbfgsb;
pub mod nnls;
