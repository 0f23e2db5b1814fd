/**
 * What every overlay implements. Overlays live in the viewport's `world` group, so they work in
 * planner coordinates (z-up, m). `setMotion` (re)builds what depends on the character (one object
 * per contact point, ...); `update(frame)` moves them to a frame. `dispose` frees GPU memory.
 */
import * as THREE from 'three';
import type { CharacterInfo, Motion } from '../planner/motion';

/** The overlays the Overlays panel can toggle. */
export type OverlayId =
  | 'contacts' | 'forces' | 'cones' | 'com' | 'path' | 'support' | 'gravity' | 'residual' | 'penetration' | 'ghosts';

export interface Overlay {
  readonly id: OverlayId;
  /** The root of what it draws (added to the world group by the player). */
  readonly object: THREE.Object3D;
  setVisible(visible: boolean): void;
  setMotion(motion: Motion | null, character: CharacterInfo | null): void;
  update(frame: number): void;
  dispose(): void;
}

/** Shared bookkeeping: a group, visibility, the current motion, and owned GPU resources. */
export abstract class BaseOverlay implements Overlay {
  readonly object = new THREE.Group();
  protected motion: Motion | null = null;
  protected character: CharacterInfo | null = null;
  protected readonly owned: { dispose(): void }[] = [];

  constructor(readonly id: OverlayId) {
    this.object.name = `overlay-${id}`;
  }

  setVisible(visible: boolean) {
    this.object.visible = visible;
  }

  setMotion(motion: Motion | null, character: CharacterInfo | null) {
    this.motion = motion;
    this.character = character;
    this.clearPerMotion();
    if (motion && character) this.build(motion, character);
  }

  /** Builds the per-motion objects (called after the previous ones were removed). */
  protected abstract build(motion: Motion, character: CharacterInfo): void;
  abstract update(frame: number): void;

  /** Removes per-motion children; subclasses dispose per-motion resources here too. */
  protected clearPerMotion() {
    this.object.clear();
  }

  /** Registers a geometry or material this overlay owns for its whole life. */
  protected own<T extends { dispose(): void }>(r: T): T {
    this.owned.push(r);
    return r;
  }

  dispose() {
    this.clearPerMotion();
    for (const r of this.owned) r.dispose();
    this.owned.length = 0;
  }
}
