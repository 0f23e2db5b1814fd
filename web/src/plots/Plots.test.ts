import { describe, expect, it } from 'vitest';
import { compact, nearestFrame } from './Plots';

describe('plots', () => {
  it('finds the frame nearest a time, clamped to the motion', () => {
    const t = [0, 0.1, 0.2, 0.3];
    expect(nearestFrame(t, 0)).toBe(0);
    expect(nearestFrame(t, 0.14)).toBe(1);
    expect(nearestFrame(t, 0.16)).toBe(2);
    expect(nearestFrame(t, 0.3)).toBe(3);
    expect(nearestFrame(t, -1)).toBe(0);
    expect(nearestFrame(t, 9)).toBe(3);
    expect(nearestFrame([0], 5)).toBe(0);
  });
  it('labels axis ticks compactly', () => {
    expect([12.5, 250, 1234, 35000, 1.5e6].map(compact)).toEqual(['12.5', '250', '1.23k', '35k', '1.5M']);
    expect([0, 0.01, 0.002, -0.0025, 5e-5].map(compact)).toEqual(['0', '0.01', '2e-3', '-2.5e-3', '5e-5']);
  });
});
