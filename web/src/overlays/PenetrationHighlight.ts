/**
 * Penetration highlight: tints the whole character red in frames where the body penetrates the
 * scene or itself by more than 1 mm (`metrics.penetration`, `metrics.selfPenetration`). The motion
 * contract has no per-capsule penetration, so the tint cannot single out the offending capsule.
 * It tints every target: the capsules and, when the user's own mesh is drawn, that mesh.
 */
import type * as THREE from 'three';
import { BaseOverlay } from './Overlay';

/** What the highlight colours: the capsule character, a skinned mesh. */
export interface Tintable {
  setTint(color: THREE.ColorRepresentation | null): void;
}

/** Penetration (m) above which a frame is highlighted. */
export const PENETRATION_THRESHOLD = 1e-3;
export const PENETRATION_COLOUR = 0xd93a3a;

export class PenetrationHighlight extends BaseOverlay {
  private targets: Tintable[] = [];
  private lastFrame = 0;

  constructor() { super('penetration'); }

  /** The characters to tint (the player's main one, and its skin when there is one). */
  setTargets(targets: Tintable[]) {
    for (const t of this.targets) if (!targets.includes(t)) t.setTint(null);
    this.targets = targets;
    this.update(this.lastFrame);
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
    const tint = this.object.visible && this.penetrates(f) ? PENETRATION_COLOUR : null;
    for (const t of this.targets) t.setTint(tint);
  }
}
