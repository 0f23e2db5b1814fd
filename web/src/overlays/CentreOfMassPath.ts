/**
 * The centre of mass's path over the whole motion (Cascadeur draws the same): a line through its
 * position in every frame (planner frame, m), drawn over the scene and the character like the
 * centre-of-mass ball; the part up to the shown frame in full colour, the rest faded, so playback
 * shows where the body has been and where it goes. A one-frame motion (a key pose) has no path.
 */
import * as THREE from 'three';
import type { Motion } from '../planner/motion';
import { ON_TOP } from './Arrow';
import { BaseOverlay } from './Overlay';

export const PATH_COLOUR = 0xc98a00;

export class CentreOfMassPath extends BaseOverlay {
  private readonly pastMaterial = this.own(new THREE.LineBasicMaterial({ color: PATH_COLOUR, depthTest: false }));
  private readonly futureMaterial = this.own(new THREE.LineBasicMaterial({
    color: PATH_COLOUR, depthTest: false, transparent: true, opacity: 0.35,
  }));
  /** The past and the future part: two geometries sharing one position buffer, each a draw range of it. */
  private parts: { past: THREE.BufferGeometry; future: THREE.BufferGeometry } | null = null;
  private frames = 0;

  constructor() { super('path'); }

  protected build(m: Motion) {
    this.frames = m.frames;
    if (m.frames < 2) return;
    const positions = new THREE.BufferAttribute(Float32Array.from(m.com.subarray(0, 3 * m.frames)), 3);
    const past = new THREE.BufferGeometry(), future = new THREE.BufferGeometry();
    past.setAttribute('position', positions);
    future.setAttribute('position', positions);
    this.parts = { past, future };
    const pastLine = new THREE.Line(past, this.pastMaterial), futureLine = new THREE.Line(future, this.futureMaterial);
    for (const l of [pastLine, futureLine]) {
      l.renderOrder = ON_TOP;
      l.frustumCulled = false;
    }
    this.object.add(futureLine, pastLine);
  }

  protected clearPerMotion() {
    super.clearPerMotion();
    this.parts?.past.dispose();
    this.parts?.future.dispose();
    this.parts = null;
  }

  update(f: number) {
    if (!this.parts) return;
    const shown = Math.max(0, Math.min(f, this.frames - 1));
    this.parts.past.setDrawRange(0, shown + 1);
    this.parts.future.setDrawRange(shown, this.frames - shown);
  }
}
