//! Parameters of a planning run (serde, every field defaulted, so a scenario names only what it
//! changes).

use serde::{Deserialize, Serialize};

use crate::model::Limb;
use crate::planner::collision_free::CollisionFreeSettings;
use crate::planner::full_dof::{FullDofSettings, Gradient};
use crate::planner::min_jerk::KeyVelocities;
use crate::planner::repair::RepairSettings;

/// Which optimiser scheme runs phases 2 and 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Solver {
    /// Exact analytic gradients, friction-pyramid forces (Poise).
    #[default]
    Fast,
    /// The paper's scheme: central numerical derivatives over each variable's local support,
    /// L-BFGS with box constraints, on the same cost.
    Paper,
}

/// All parameters of a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlanParams {
    pub solver: Solver,
    /// Target spacing of keyframes (s): m = round(T / spacing) − 1 inserted per segment of
    /// duration T, at least 1 and at most 64, each segment its own (`min_jerk::inserted_keyframes`).
    pub keyframe_spacing_s: f64,
    /// Velocities at the key poses in phase 1.
    pub key_velocities: KeyVelocities,
    /// Coulomb friction coefficient of every contact.
    pub friction: f64,
    /// Limbs that grip what they touch (a hand closed around a climbing hold, a rung, a bar): their
    /// contact forces may pull and point any way. The other limbs' forces push inside their
    /// friction cones.
    pub grip_limbs: Vec<Limb>,
    /// Seed of every random choice (phase-2 restarts).
    pub seed: u64,
    /// Wall-clock budget of the whole run (s); optimisers stop at it and keep their best.
    pub time_budget_s: f64,
    pub repair: RepairSettings,
    pub collision_free: CollisionFreeSettings,
    pub full_dof: FullDofSettings,
}

impl Default for PlanParams {
    fn default() -> Self {
        PlanParams {
            solver: Solver::Fast,
            keyframe_spacing_s: 0.15,
            key_velocities: KeyVelocities::FreeLimbs,
            friction: 0.8,
            grip_limbs: vec![],
            seed: 1,
            time_budget_s: 120.0,
            repair: RepairSettings::default(),
            collision_free: CollisionFreeSettings::default(),
            full_dof: FullDofSettings::default(),
        }
    }
}

impl PlanParams {
    /// Phase-3 settings with this run's friction and solver applied. The paper's scheme is plain
    /// L-BFGS-B on numerical derivatives, so `Solver::Paper` never preconditions, whatever the
    /// scenario asks: the baseline stays the paper's.
    pub fn full_dof_settings(&self) -> FullDofSettings {
        let paper = self.solver == Solver::Paper;
        FullDofSettings {
            friction: self.friction,
            gradient: if paper {
                Gradient::Numerical
            } else {
                Gradient::Analytic
            },
            precondition: self.full_dof.precondition && !paper,
            ..self.full_dof
        }
    }
}
