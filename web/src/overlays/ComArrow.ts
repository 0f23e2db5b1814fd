/**
 * An overlay that draws one arrow at the centre of mass each frame (the gravity and balance
 * residual wrenches). Subclasses say the arrow's direction and length (m) per frame.
 */
import type { CharacterInfo, Motion } from '../planner/motion';
import { type Arrow, ArrowKit } from './Arrow';
import { BaseOverlay, type OverlayId } from './Overlay';

export abstract class ComArrow extends BaseOverlay {
  private readonly kit = this.own(new ArrowKit(0.014));
  private readonly arrow: Arrow;

  constructor(id: OverlayId, colour: number) {
    super(id);
    this.arrow = this.own(this.kit.make(colour, true));
  }

  protected build() {
    this.object.add(this.arrow.object);
  }

  /** Direction (x, y, z; any length) and arrow length (m) at frame `f`. */
  protected abstract vector(f: number, motion: Motion, character: CharacterInfo): [number, number, number, number];

  update(f: number) {
    const m = this.motion, c = this.character;
    if (!m || !c) return;
    const com = [m.com[f * 3], m.com[f * 3 + 1], m.com[f * 3 + 2]];
    const [x, y, z, length] = this.vector(f, m, c);
    this.arrow.set(com, x, y, z, length);
  }
}
