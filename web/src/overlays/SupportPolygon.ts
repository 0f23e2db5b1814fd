/**
 * The support polygon: the convex hull of the active contact points projected on the ground plane
 * (z of the lowest active contact), drawn as a line loop over a translucent fill; green when the
 * centre of mass projects inside it, red when outside.
 */
import * as THREE from 'three';
import type { CharacterInfo, Motion } from '../planner/motion';
import { INSIDE_COLOUR, OUTSIDE_COLOUR } from './CentreOfMass';
import { BaseOverlay } from './Overlay';
import { insideConvex, supportPolygon } from './overlayMath';

export class SupportPolygon extends BaseOverlay {
  private loop: THREE.LineLoop | null = null;
  private fill: THREE.Mesh | null = null;
  private readonly lineMaterial = this.own(new THREE.LineBasicMaterial({ color: INSIDE_COLOUR }));
  private readonly fillMaterial = this.own(new THREE.MeshBasicMaterial({
    color: INSIDE_COLOUR, transparent: true, opacity: 0.18, side: THREE.DoubleSide, depthWrite: false,
  }));
  private perMotion: THREE.BufferGeometry[] = [];
  /** Whether the CoM projection was inside in the last updated frame (for tests and the UI). */
  inside = false;

  constructor() { super('support'); }

  protected build(_m: Motion, c: CharacterInfo) {
    const P = Math.max(3, c.contactPoints.length);
    const lg = new THREE.BufferGeometry();
    lg.setAttribute('position', new THREE.BufferAttribute(new Float32Array(P * 3), 3));
    const fg = new THREE.BufferGeometry();
    fg.setAttribute('position', new THREE.BufferAttribute(new Float32Array(P * 3 * 3), 3));
    this.perMotion = [lg, fg];
    this.loop = new THREE.LineLoop(lg, this.lineMaterial);
    this.fill = new THREE.Mesh(fg, this.fillMaterial);
    this.loop.frustumCulled = this.fill.frustumCulled = false;
    this.fill.renderOrder = 1;
    this.object.add(this.fill, this.loop);
  }

  protected clearPerMotion() {
    super.clearPerMotion();
    for (const g of this.perMotion) g.dispose();
    this.perMotion = [];
    this.loop = this.fill = null;
  }

  update(f: number) {
    const m = this.motion, c = this.character;
    if (!m || !c || !this.loop || !this.fill) return;
    const { hull, z } = supportPolygon(m, f, c.contactPoints.length);
    const zz = z + 0.002;
    const lp = this.loop.geometry.getAttribute('position') as THREE.BufferAttribute;
    hull.forEach(([x, y], i) => lp.setXYZ(i, x, y, zz));
    lp.needsUpdate = true;
    this.loop.geometry.setDrawRange(0, hull.length >= 2 ? hull.length : 0);
    const fp = this.fill.geometry.getAttribute('position') as THREE.BufferAttribute;
    let v = 0;
    for (let i = 1; i + 1 < hull.length; i++) {
      for (const [x, y] of [hull[0], hull[i], hull[i + 1]]) fp.setXYZ(v++, x, y, zz);
    }
    fp.needsUpdate = true;
    this.fill.geometry.setDrawRange(0, v);
    this.inside = insideConvex(hull, m.com[f * 3], m.com[f * 3 + 1]);
    const colour = this.inside ? INSIDE_COLOUR : OUTSIDE_COLOUR;
    this.lineMaterial.color.setHex(colour);
    this.fillMaterial.color.setHex(colour);
  }
}
