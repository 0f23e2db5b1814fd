import { describe, expect, it } from 'vitest';
import { phase3Summary } from './PlanProgress';

describe('phase3Summary', () => {
  it("names phase 3's iterations, why it stopped and its last cost terms", () => {
    const worst = { balance: 0.226, collision: 0.0097, slip: 0.137, torque: 0.253, max_slip: 0.0015 };
    expect(phase3Summary({ iterations: 271, stop: 'Reached', start: 'phase2', worst }))
      .toBe('Phase 3 · balance, 271 iterations (quality bars reached): balance 0.226 · collision 9.70e-3 · slip 0.137 · torque 0.253');
  });

  it('says when it started from the last plan, and keeps a stop it does not know', () => {
    expect(phase3Summary({ iterations: 3, stop: 'QualityStalled', start: 'previous_plan' }))
      .toBe('Phase 3 · balance, 3 iterations (quality stopped improving, from the last plan)');
    expect(phase3Summary({ iterations: 0, stop: 'Something' })).toBe('Phase 3 · balance, 0 iterations (Something)');
  });
});
