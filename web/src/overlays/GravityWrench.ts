/** The gravity wrench at the centre of mass: an arrow m·g straight down, 1 m per body weight. */
import { type Arrow, ArrowKit } from './Arrow';
import { BaseOverlay } from './Overlay';
import { forceArrowLength, G } from './overlayMath';

export class GravityWrench extends BaseOverlay {
  private readonly kit = this.own(new ArrowKit(0.014));
  private readonly arrow: Arrow;

  constructor(readonly metresPerBodyWeight = 1) {
    super('gravity');
    this.arrow = this.own(this.kit.make(0x4a5a6c, true));
  }

  protected build() {
    this.object.add(this.arrow.object);
  }

  update(f: number) {
    const m = this.motion, c = this.character;
    if (!m || !c) return;
    const com = [m.com[f * 3], m.com[f * 3 + 1], m.com[f * 3 + 2]];
    this.arrow.set(com, 0, 0, -1, forceArrowLength(c.mass * G, c.mass, this.metresPerBodyWeight));
  }
}
