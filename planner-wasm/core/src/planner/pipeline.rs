//! A scenario from files to frames: input repair, then `plan::plan_repaired`.

use crate::planner::control::{Control, Progress};
use crate::planner::params::PlanParams;
use crate::planner::plan::{plan_repaired, PlanInput, PlanOutput, WarmStart};
use crate::planner::problem::{KeyPose, PoseRepair, RepairedPose};
use crate::planner::repair::{repair_with, RepairMemo};
use crate::scenario::LoadedScenario;
use crate::Result;

/// Everything a plan of a scenario produced.
#[derive(Clone, Debug)]
pub struct ScenarioPlan {
    /// The key poses after repair.
    pub repaired: Vec<RepairedPose>,
    /// What repair did, per pose.
    pub repair: Vec<PoseRepair>,
    /// Time spent in repair (ms).
    pub repair_ms: f64,
    /// The key poses repair was given and each one's configuration after unwrapping (for
    /// `warm_start`).
    pub given: Vec<KeyPose>,
    pub unwrapped: Vec<Vec<f64>>,
    /// The plan.
    pub output: PlanOutput,
}

impl ScenarioPlan {
    /// The warm start this plan offers a re-plan of the same scenario and parameters after an
    /// edit: the plan's (`WarmStart::of`) and its repair's.
    pub fn warm_start(&self) -> WarmStart {
        WarmStart {
            repair: Some(RepairMemo {
                inputs: self.given.clone(),
                unwrapped: self.unwrapped.clone(),
                poses: self.repaired.clone(),
                reports: self.repair.clone(),
            }),
            ..WarmStart::of(&self.output)
        }
    }
}

/// Repairs the scenario's key poses and plans through them.
pub fn plan_scenario(
    sc: &LoadedScenario,
    params: &PlanParams,
    control: &Control,
) -> Result<ScenarioPlan> {
    plan_scenario_warm(sc, params, None, control)
}

/// `plan_scenario` from a previous plan of the same scenario and parameters (after an edit of
/// its key poses): the segments the edit did not touch keep their motion (see `WarmStart`).
pub fn plan_scenario_warm(
    sc: &LoadedScenario,
    params: &PlanParams,
    warm: Option<&WarmStart>,
    control: &Control,
) -> Result<ScenarioPlan> {
    let t0 = (control.now)();
    let memo = warm.and_then(|w| w.repair.as_ref());
    let RepairMemo {
        inputs: given,
        unwrapped,
        poses: repaired,
        reports: report,
    } = repair_with(&sc.model, &sc.scene, &sc.poses, &params.repair, memo)?;
    let repair_ms = (control.now)() - t0;
    control.report(Progress {
        phase: "repair",
        fraction: 1.0,
        iteration: 0,
        costs: vec![],
    });
    let output = plan_repaired(
        &PlanInput {
            model: &sc.model,
            scene: &sc.scene,
            poses: &repaired,
            durations: &sc.durations,
            frames: sc.spec.frames,
            params,
            warm,
        },
        control,
    )?;
    Ok(ScenarioPlan {
        repaired,
        repair: report,
        repair_ms,
        given,
        unwrapped,
        output,
    })
}
