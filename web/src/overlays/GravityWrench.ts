/** The gravity wrench at the centre of mass: an arrow m·g straight down, 1 m per body weight. */
import type { CharacterInfo, Motion } from '../planner/motion';
import { ComArrow } from './ComArrow';
import { forceArrowLength, G } from './overlayMath';

export class GravityWrench extends ComArrow {
  constructor(readonly metresPerBodyWeight = 1) {
    super('gravity', 0x4a5a6c);
  }

  protected vector(_f: number, _m: Motion, c: CharacterInfo): [number, number, number, number] {
    return [0, 0, -1, forceArrowLength(c.mass * G, c.mass, this.metresPerBodyWeight)];
  }
}
