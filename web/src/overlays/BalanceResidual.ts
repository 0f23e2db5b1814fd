/**
 * The balance residual at the centre of mass: the force that Newton's law still lacks, m·a_com −
 * (Σ contact forces + m·g). Length from the planner's `metrics.forceResidualPct` (1 m per body
 * weight, like the force arrows); direction derived from the motion (`residualForce`: CoM
 * acceleration by finite differences), since the contract carries only the magnitude. Magenta.
 */
import { type Arrow, ArrowKit } from './Arrow';
import { BaseOverlay } from './Overlay';
import { residualForce } from './overlayMath';

export class BalanceResidual extends BaseOverlay {
  private readonly kit = this.own(new ArrowKit(0.014));
  private readonly arrow: Arrow;

  constructor(readonly metresPerBodyWeight = 1) {
    super('residual');
    this.arrow = this.own(this.kit.make(0xc0307a, true));
  }

  protected build() {
    this.object.add(this.arrow.object);
  }

  update(f: number) {
    const m = this.motion, c = this.character;
    if (!m || !c) return;
    const com = [m.com[f * 3], m.com[f * 3 + 1], m.com[f * 3 + 2]];
    const [rx, ry, rz] = residualForce(m, f, c.contactPoints.length, c.mass);
    const length = (m.metrics.forceResidualPct[f] / 100) * this.metresPerBodyWeight;
    this.arrow.set(com, rx, ry, rz, length);
  }
}
