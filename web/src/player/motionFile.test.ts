import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { readMotionFile } from './motionFile';

const walk = () => JSON.parse(readFileSync(new URL('../../../public/embed/walk.motion.json', import.meta.url), 'utf8'));

describe('readMotionFile', () => {
  it('reads the committed walk motion: sizes, body poses expanded, unit quaternions', () => {
    const raw = walk();
    const p = readMotionFile(raw);
    const { motion: m, character: c } = p;
    expect(p.scenario).toBe('walk');
    expect(m.frames).toBe(64);
    expect(c.nv).toBe(66);
    expect(m.bodyPoses.length).toBe(64 * 66 * 7);
    expect(m.q.length).toBe(64 * 66);
    expect(p.scene.groundZ).toBeCloseTo(0.026, 6);
    const bodies: number[] = raw.motion.bodies;
    // a stored body's pose is the stored one; another body has the identity pose
    const n = bodies.length, f = 10, j = 3, b = bodies[j];
    for (let k = 0; k < 3; k++) expect(m.bodyPoses[(f * 66 + b) * 7 + k]).toBe(raw.motion.bodyPoses[(f * n + j) * 7 + k]);
    const other = [...Array(66).keys()].find((i) => !bodies.includes(i))!;
    expect([...m.bodyPoses.slice((f * 66 + other) * 7, (f * 66 + other + 1) * 7)]).toEqual([0, 0, 0, 0, 0, 0, 1]);
    for (const body of bodies) {
      const o = (f * 66 + body) * 7;
      expect(Math.hypot(m.bodyPoses[o + 3], m.bodyPoses[o + 4], m.bodyPoses[o + 5], m.bodyPoses[o + 6])).toBeCloseTo(1, 12);
    }
    expect(m.contactActive).toBeInstanceOf(Uint8Array);
    expect(m.contactActive.some((a) => a === 1)).toBe(true);
  });

  it('reads the series measured since 2026-12-18 when a file has them, and plays a file without them', () => {
    const old = readMotionFile(walk());
    expect(old.motion.metrics.torqueRatio).toBeUndefined();
    expect(old.motion.metrics.contactLimbPenetration).toBeUndefined();
    const raw = walk();
    raw.motion.metrics.torqueRatio = Array.from({ length: 64 }, (_, f) => f / 100);
    raw.motion.metrics.contactLimbPenetration = new Array(64).fill(0.002);
    raw.motion.metrics.torqueWorstJoint = new Array(64).fill(12);
    const m = readMotionFile(raw).motion.metrics;
    expect(m.torqueRatio![63]).toBe(0.63);
    expect(m.torqueWorstJoint![0]).toBe(12);
    expect(m.contactLimbPenetration![0]).toBe(0.002);
  });

  it('names what is wrong', () => {
    expect(() => readMotionFile([])).toThrow('a motion file must be a JSON object');
    expect(() => readMotionFile({ ...walk(), format: 'poise-result' })).toThrow(/result\.json holds the metrics .* motion\.json/);
    expect(() => readMotionFile({ ...walk(), version: 2 })).toThrow('version must be 1, got 2');
    const short = walk();
    short.motion.q.pop();
    expect(() => readMotionFile(short)).toThrow('motion.q has 4223 values, expected 4224');
    const bad = walk();
    bad.motion.com[5] = 'x';
    expect(() => readMotionFile(bad)).toThrow('motion.com[5] must be a number, got "x"');
    const poses = walk();
    poses.motion.bodyPoses.length -= 7;
    expect(() => readMotionFile(poses)).toThrow(/motion\.bodyPoses has \d+ values, expected \d+ \(frames × bodies × 7\)/);
    const body = walk();
    body.motion.bodies[0] = 66;
    expect(() => readMotionFile(body)).toThrow('motion.bodies[0] = 66 is not a body (nv = 66)');
    const missing = walk();
    delete missing.motion.metrics.torqueCost;
    expect(() => readMotionFile(missing)).toThrow('motion.metrics.torqueCost is missing');
    const ratio = walk();
    ratio.motion.metrics.torqueRatio = [0.5];
    expect(() => readMotionFile(ratio)).toThrow('motion.metrics.torqueRatio has 1 values, expected 64');
    const joint = walk();
    joint.motion.metrics.torqueWorstJoint = new Array(64).fill(-1);
    joint.motion.metrics.torqueWorstJoint[7] = 66;
    expect(() => readMotionFile(joint)).toThrow('motion.metrics.torqueWorstJoint[7] = 66 is not a joint (nv = 66) or −1');
    const tri = walk();
    tri.scene = { positions: [0, 0, 0], indices: [0, 0, 1], groundZ: null };
    expect(() => readMotionFile(tri)).toThrow('scene.indices[2] = 1 is not a vertex (1 vertices)');
  });
});
