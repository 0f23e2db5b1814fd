/**
 * The balance residual at the centre of mass: the force that Newton's law still lacks, m·a_com −
 * (Σ contact forces + m·g). Length from the planner's `metrics.forceResidualPct` (1 m per body
 * weight, like the force arrows); direction derived from the motion (`residualForce`: CoM
 * acceleration by finite differences), since the contract carries only the magnitude. Magenta.
 */
import type { CharacterInfo, Motion } from '../planner/motion';
import { ComArrow } from './ComArrow';
import { residualForce } from './overlayMath';

export class BalanceResidual extends ComArrow {
  constructor(readonly metresPerBodyWeight = 1) {
    super('residual', 0xc0307a);
  }

  protected vector(f: number, m: Motion, c: CharacterInfo): [number, number, number, number] {
    const [rx, ry, rz] = residualForce(m, f, c.contactPoints.length, c.mass);
    return [rx, ry, rz, (m.metrics.forceResidualPct[f] / 100) * this.metresPerBodyWeight];
  }
}
