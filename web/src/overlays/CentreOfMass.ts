/**
 * The centre of mass: a sphere, a vertical line down to the ground plane (z of the lowest active
 * contact point, or 0), and a disc there, green when that projection lies inside the support
 * polygon, red outside, grey with no support.
 */
import * as THREE from 'three';
import type { CharacterInfo, Motion } from '../planner/motion';
import { ON_TOP } from './Arrow';
import { BaseOverlay } from './Overlay';
import { insideConvex, supportPolygon } from './overlayMath';

export const INSIDE_COLOUR = 0x2e9d5b;
export const OUTSIDE_COLOUR = 0xd64545;
export const NO_SUPPORT_COLOUR = 0x8c96a0;

export class CentreOfMass extends BaseOverlay {
  private readonly sphere: THREE.Mesh;
  private readonly line: THREE.Line;
  private readonly disc: THREE.Mesh;
  private readonly discMaterial: THREE.MeshBasicMaterial;
  private readonly linePositions = new Float32Array(6);

  constructor() {
    super('com');
    this.sphere = new THREE.Mesh(
      this.own(new THREE.SphereGeometry(0.045, 24, 16)),
      this.own(new THREE.MeshStandardMaterial({ color: 0xf4c430, emissive: 0x3a2a00, roughness: 0.35, depthTest: false })),
    );
    // A ring around the ball so it reads against both light and dark capsules.
    const rim = new THREE.Mesh(this.own(new THREE.SphereGeometry(0.058, 24, 16)), this.own(new THREE.MeshBasicMaterial({ color: 0x1d2530, side: THREE.BackSide, depthTest: false })));
    rim.renderOrder = ON_TOP;
    this.sphere.add(rim);
    this.sphere.renderOrder = ON_TOP + 1;
    const lg = this.own(new THREE.BufferGeometry());
    lg.setAttribute('position', new THREE.BufferAttribute(this.linePositions, 3));
    this.line = new THREE.Line(lg, this.own(new THREE.LineBasicMaterial({ color: 0x1d2530, depthTest: false })));
    this.line.renderOrder = ON_TOP;
    this.line.frustumCulled = false;
    this.discMaterial = this.own(new THREE.MeshBasicMaterial({ color: NO_SUPPORT_COLOUR, side: THREE.DoubleSide }));
    this.disc = new THREE.Mesh(this.own(new THREE.RingGeometry(0.03, 0.055, 32)), this.discMaterial);
  }

  protected build() {
    this.object.add(this.sphere, this.line, this.disc);
  }

  update(f: number) {
    const m = this.motion, c: CharacterInfo | null = this.character;
    if (!m || !c) return;
    const x = m.com[f * 3], y = m.com[f * 3 + 1], z = m.com[f * 3 + 2];
    const { hull, z: ground } = supportPolygon(m as Motion, f, c.contactPoints.length);
    this.sphere.position.set(x, y, z);
    this.linePositions.set([x, y, z, x, y, ground]);
    (this.line.geometry.getAttribute('position') as THREE.BufferAttribute).needsUpdate = true;
    this.disc.position.set(x, y, ground + 0.003);
    this.discMaterial.color.setHex(hull.length < 3 ? NO_SUPPORT_COLOUR : insideConvex(hull, x, y) ? INSIDE_COLOUR : OUTSIDE_COLOUR);
  }
}
