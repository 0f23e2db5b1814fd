import { describe, expect, it } from 'vitest';
import type { CharacterInfo, Motion } from '../planner/motion';
import { motionSeries, motionSummary } from '../plots/series';
import { G, residualForce, supportPolygon } from './overlayMath';

/** A point mass (10 kg) with one contact point; CoM z(t) = 1 + 0.5 a t² (constant vertical acceleration a). */
function fallingMotion(a: number, contactFz: number): { m: Motion; c: CharacterInfo } {
  const F = 5, mass = 10;
  const t = Float64Array.from({ length: F }, (_, i) => i * 0.1);
  const com = new Float64Array(F * 3);
  t.forEach((ti, i) => com.set([0.2, 0, 1 + 0.5 * a * ti * ti], i * 3));
  const forces = new Float64Array(F * 3);
  for (let i = 0; i < F; i++) forces.set([3, 0, contactFz], i * 3);
  const normals = new Float64Array(F * 3);
  for (let i = 0; i < F; i++) normals.set([0, 0, 1], i * 3);
  const zeros = () => new Float64Array(F);
  const m: Motion = {
    frames: F, t, q: new Float64Array(F), bodyPoses: new Float64Array(F * 7), com,
    contactPositions: Float64Array.from({ length: F * 3 }, (_, i) => (i % 3 === 2 ? 0.05 : 0.1)),
    contactForces: forces, contactActive: Uint8Array.from({ length: F }, (_, i) => (i < 3 ? 1 : 0)),
    friction: new Float64Array(F).fill(0.5), contactNormals: normals,
    metrics: {
      penetration: Float64Array.from([0, 0.002, 0, 0, 0]), selfPenetration: zeros(),
      forceResidualPct: Float64Array.from([1, 2, 3, 4, 5]), momentResidual: zeros(), torqueCost: Float64Array.from([2, 2, 2, 2, 2]),
    },
  };
  const c: CharacterInfo = {
    name: 'point', nv: 1, jointNames: ['base'], parents: [-1], mass,
    capsules: [], contactPoints: [{ effector: 'left_foot', limb: 'left_foot', index: 0 }],
  };
  return { m, c };
}

describe('balance residual direction', () => {
  it('is zero when contact forces and gravity explain the CoM acceleration', () => {
    const { m, c } = fallingMotion(2, 10 * (G + 2));
    const withoutTangent = { ...m, contactForces: m.contactForces.map((v, i) => (i % 3 === 0 ? 0 : v)) };
    for (const f of [0, 2, 4]) {
      const r = residualForce(withoutTangent, f, 1, c.mass);
      expect(Math.hypot(...r)).toBeLessThan(1e-9);
    }
  });
  it('points where the missing force is', () => {
    const { m, c } = fallingMotion(0, 50); // static CoM, half the weight carried, 3 N sideways
    const [x, y, z] = residualForce(m, 2, 1, c.mass);
    expect(x).toBeCloseTo(-3, 9);
    expect(y).toBeCloseTo(0, 9);
    expect(z).toBeCloseTo(10 * G - 50, 9);
  });
});

describe('support polygon of a frame and plotted series', () => {
  it('uses only active contacts; the ground is at the lowest one', () => {
    const { m } = fallingMotion(0, 50);
    expect(supportPolygon(m, 0, 1)).toEqual({ hull: [[0.1, 0.1]], z: 0.05 });
    expect(supportPolygon(m, 4, 1)).toEqual({ hull: [], z: 0 });
  });
  it('sums normal force per limb, converts penetration to mm, summarises', () => {
    const { m, c } = fallingMotion(0, 50);
    const s = motionSeries(m, c);
    expect(s.normalForce.left_foot).toEqual([50, 50, 50, 50, 50]);
    expect(s.normalForce.right_hand).toEqual([0, 0, 0, 0, 0]);
    expect(s.penetrationMm[1]).toBeCloseTo(2, 12);
    // series the motion lacks are nulls (no line), those it has are scaled to their units
    expect(s.torquePct).toEqual([null, null, null, null, null]);
    const rated = motionSeries({ ...m, metrics: { ...m.metrics, torqueRatio: Float64Array.from([0.5, 1.25, 0, 0, 0]), contactLimbPenetration: Float64Array.from([0.003, 0, 0, 0, 0]) } }, c);
    expect(rated.torquePct.slice(0, 2)).toEqual([50, 125]);
    expect(s.torqueJoint).toEqual([null, null, null, null, null]);
    const named = motionSeries({ ...m, metrics: { ...m.metrics, torqueRatio: Float64Array.from([0.5, 1.25, 0, 0, 0]), torqueWorstJoint: Float64Array.from([0, -1, 0, -1, -1]) } }, c);
    expect(named.torqueJoint.slice(0, 3)).toEqual(['base', null, 'base']);
    expect(rated.contactLimbPenetrationMm[0]).toBeCloseTo(3, 12);
    const sum = motionSummary(m);
    expect(sum.duration).toBeCloseTo(0.4, 12);
    expect(sum.fps).toBeCloseTo(10, 9);
    expect(sum.maxResidualPct).toBe(5);
    expect(sum.meanResidualPct).toBe(3);
    expect(sum.penetratingFrames).toBe(1);
  });
});
