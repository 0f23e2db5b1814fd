/** Contact points as small spheres: amber when active in the frame, grey and translucent when not. */
import * as THREE from 'three';
import type { CharacterInfo, Motion } from '../planner/motion';
import { BaseOverlay } from './Overlay';

export const CONTACT_ACTIVE_COLOUR = 0xf0a22e;
export const CONTACT_INACTIVE_COLOUR = 0x8c96a0;

export class ContactPoints extends BaseOverlay {
  private readonly geometry = this.own(new THREE.SphereGeometry(0.022, 16, 10));
  private readonly active = this.own(new THREE.MeshStandardMaterial({ color: CONTACT_ACTIVE_COLOUR, roughness: 0.4 }));
  private readonly inactive = this.own(new THREE.MeshStandardMaterial({ color: CONTACT_INACTIVE_COLOUR, transparent: true, opacity: 0.55 }));
  private spheres: THREE.Mesh[] = [];

  constructor() { super('contacts'); }

  protected build(_m: Motion, c: CharacterInfo) {
    this.spheres = c.contactPoints.map(() => {
      const s = new THREE.Mesh(this.geometry, this.inactive);
      this.object.add(s);
      return s;
    });
  }

  protected clearPerMotion() {
    super.clearPerMotion();
    this.spheres = [];
  }

  update(f: number) {
    const m = this.motion;
    if (!m) return;
    const P = this.spheres.length;
    for (let p = 0; p < P; p++) {
      const i = (f * P + p) * 3;
      this.spheres[p].position.set(m.contactPositions[i], m.contactPositions[i + 1], m.contactPositions[i + 2]);
      this.spheres[p].material = m.contactActive[f * P + p] ? this.active : this.inactive;
    }
  }
}
