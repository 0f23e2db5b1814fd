/**
 * Friction cones at active contact points: translucent cones with the apex at the point, opening
 * along the contact normal, half-angle atan μ (μ from `Motion.friction`), 0.15 m tall.
 */
import * as THREE from 'three';
import type { CharacterInfo, Motion } from '../planner/motion';
import { BaseOverlay } from './Overlay';

const Y = new THREE.Vector3(0, 1, 0);
/** Cone height (m). */
export const CONE_HEIGHT = 0.15;

export class FrictionCones extends BaseOverlay {
  /** Unit cone: apex at the origin, base of radius 1 at y = 1 (opening along +y). */
  private readonly geometry = this.own(new THREE.ConeGeometry(1, 1, 24, 1, true).translate(0, -0.5, 0).rotateX(Math.PI));
  private readonly material = this.own(new THREE.MeshStandardMaterial({
    color: 0x3f9d7a, transparent: true, opacity: 0.2, side: THREE.DoubleSide, depthWrite: false,
  }));
  private cones: THREE.Mesh[] = [];
  private readonly n = new THREE.Vector3();

  constructor() { super('cones'); }

  protected build(_m: Motion, c: CharacterInfo) {
    this.cones = c.contactPoints.map(() => {
      const k = new THREE.Mesh(this.geometry, this.material);
      k.renderOrder = 2;
      this.object.add(k);
      return k;
    });
  }

  protected clearPerMotion() {
    super.clearPerMotion();
    this.cones = [];
  }

  update(f: number) {
    const m = this.motion;
    if (!m) return;
    const P = this.cones.length;
    for (let p = 0; p < P; p++) {
      const k = this.cones[p];
      const mu = m.friction[f * P + p];
      const i = (f * P + p) * 3;
      this.n.set(m.contactNormals[i], m.contactNormals[i + 1], m.contactNormals[i + 2]);
      // A grip (negative μ) has no cone: its force may point any way.
      if (!m.contactActive[f * P + p] || this.n.lengthSq() < 1e-12 || mu < 0) {
        k.visible = false;
        continue;
      }
      k.visible = true;
      k.position.set(m.contactPositions[i], m.contactPositions[i + 1], m.contactPositions[i + 2]);
      k.quaternion.setFromUnitVectors(Y, this.n.normalize());
      k.scale.set(CONE_HEIGHT * mu, CONE_HEIGHT, CONE_HEIGHT * mu);
    }
  }
}
