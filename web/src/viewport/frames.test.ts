import * as THREE from 'three';
import { describe, expect, it } from 'vitest';
import { makePlannerWorldGroup, plannerToThree, plannerToThreeMatrix } from './frames';

describe('planner world frame', () => {
  it('maps planner z-up to three.js y-up', () => {
    const g = makePlannerWorldGroup();
    const p = new THREE.Vector3(1, 2, 3).applyMatrix4(g.matrix);
    const q = plannerToThree(1, 2, 3);
    expect(p.distanceTo(q)).toBeLessThan(1e-12);
    expect(q.toArray()).toEqual([1, 3, -2]);
  });

  it('keeps planner up as three.js up and is a rotation', () => {
    const g = makePlannerWorldGroup();
    const up = new THREE.Vector3(0, 0, 1).applyMatrix4(g.matrix);
    expect(up.distanceTo(new THREE.Vector3(0, 1, 0))).toBeLessThan(1e-12);
    expect(g.matrix.determinant()).toBeCloseTo(1, 12);
  });

  it('as a matrix is the world group\'s conversion', () => {
    const g = makePlannerWorldGroup();
    const m = plannerToThreeMatrix();
    for (let k = 0; k < 16; k++) expect(Math.abs(m.elements[k] - g.matrix.elements[k])).toBeLessThan(1e-12);
    expect(new THREE.Vector3(1, 2, 3).applyMatrix4(m).toArray()).toEqual([1, 3, -2]);
  });
});
