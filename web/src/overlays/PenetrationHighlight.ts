/**
 * Penetration highlight: tints the whole character red in frames where the body penetrates the
 * scene or itself by more than 1 mm (`metrics.penetration`, `metrics.selfPenetration`). The motion
 * contract has no per-capsule penetration, so the tint cannot single out the offending capsule.
 */
import type { CapsuleCharacter } from '../player/CapsuleCharacter';
import { BaseOverlay } from './Overlay';

/** Penetration (m) above which a frame is highlighted. */
export const PENETRATION_THRESHOLD = 1e-3;
export const PENETRATION_COLOUR = 0xd93a3a;

export class PenetrationHighlight extends BaseOverlay {
  private target: CapsuleCharacter | null = null;
  private lastFrame = 0;

  constructor() { super('penetration'); }

  /** The character to tint (the player's main one). */
  setTarget(c: CapsuleCharacter | null) {
    this.target = c;
  }

  protected build() {}

  setVisible(v: boolean) {
    super.setVisible(v);
    this.update(this.lastFrame);
  }

  /** Whether frame `f` penetrates by more than the threshold. */
  penetrates(f: number): boolean {
    const m = this.motion;
    if (!m) return false;
    return Math.max(m.metrics.penetration[f] ?? 0, m.metrics.selfPenetration[f] ?? 0) > PENETRATION_THRESHOLD;
  }

  update(f: number) {
    this.lastFrame = f;
    this.target?.setTint(this.object.visible && this.penetrates(f) ? PENETRATION_COLOUR : null);
  }
}
