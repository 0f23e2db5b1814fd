/**
 * The planner parameters a project's settings ask for: a partial `PlanParams`
 * (planner-wasm/core/src/planner/params.rs) that the worker's `Session.start` merges over the
 * scenario's own. A setting that is absent is left out, so the scenario's value stands.
 */
import type { ProjectSettings } from './Project';

export function planParams(s: ProjectSettings): Record<string, unknown> {
  const p: Record<string, unknown> = {};
  if (s.friction !== undefined) p.friction = s.friction;
  if (s.keyVelocities !== undefined) p.key_velocities = s.keyVelocities;
  if (s.timeBudget !== undefined) p.time_budget_s = s.timeBudget;
  if (s.seed !== undefined) p.seed = s.seed;
  if (s.iterations !== undefined) p.full_dof = { max_iterations: s.iterations };
  return p;
}
