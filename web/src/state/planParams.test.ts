import { describe, expect, it } from 'vitest';
import { planParams } from './planParams';

describe('planParams', () => {
  it('leaves every parameter to the scenario when no setting is made', () => {
    expect(planParams({})).toEqual({});
  });

  it('names each setting as the planner does', () => {
    expect(planParams({ friction: 0.3, keyVelocities: 'zero', iterations: 50, timeBudget: 2.5, seed: 7 })).toEqual({
      friction: 0.3, key_velocities: 'zero', full_dof: { max_iterations: 50 }, time_budget_s: 2.5, seed: 7,
    });
  });

  it('keeps a seed of 0 (a setting, not an absent one)', () => {
    expect(planParams({ seed: 0 })).toEqual({ seed: 0 });
  });
});
