/**
 * Contact-force arrows at active contact points: the force the environment exerts on the body,
 * 1 m per body weight (mass·g), coloured by friction-cone use |f_t| / (μ f_n): green (along the
 * normal) → yellow (half-way) → red (on or past the cone's edge, about to slip).
 */
import type { CharacterInfo, Motion } from '../planner/motion';
import { type Arrow, ArrowKit } from './Arrow';
import { BaseOverlay } from './Overlay';
import { forceArrowLength, frictionRatio, ratioColour } from './overlayMath';

export class ContactForces extends BaseOverlay {
  private readonly kit = this.own(new ArrowKit(0.009));
  private arrows: Arrow[] = [];

  constructor(
    /** Arrow length (m) of a force equal to the body weight. */
    readonly metresPerBodyWeight = 1,
  ) { super('forces'); }

  protected build(_m: Motion, c: CharacterInfo) {
    this.arrows = c.contactPoints.map(() => {
      const a = this.kit.make(0x40a060);
      this.object.add(a.object);
      return a;
    });
  }

  protected clearPerMotion() {
    super.clearPerMotion();
    for (const a of this.arrows) a.dispose();
    this.arrows = [];
  }

  update(f: number) {
    const m = this.motion, c = this.character;
    if (!m || !c) return;
    const P = this.arrows.length;
    for (let p = 0; p < P; p++) {
      const a = this.arrows[p];
      const i = (f * P + p) * 3;
      if (!m.contactActive[f * P + p]) {
        a.object.visible = false;
        continue;
      }
      const fx = m.contactForces[i], fy = m.contactForces[i + 1], fz = m.contactForces[i + 2];
      const n = [m.contactNormals[i], m.contactNormals[i + 1], m.contactNormals[i + 2]];
      const mag = Math.hypot(fx, fy, fz);
      a.set([m.contactPositions[i], m.contactPositions[i + 1], m.contactPositions[i + 2]], fx, fy, fz,
        forceArrowLength(mag, c.mass, this.metresPerBodyWeight));
      const [r, g, b] = ratioColour(frictionRatio([fx, fy, fz], n, m.friction[f * P + p]));
      a.material.color.setRGB(r, g, b);
    }
  }
}
