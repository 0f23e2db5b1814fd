/**
 * The planner's character drawn as its collision capsules: one shaded three.js mesh per capsule,
 * in planner coordinates (add `object` to the viewport's `world` group). `showFrame` places every
 * capsule from its body's world pose in `Motion.bodyPoses`.
 *
 * Colours: left-side segments blue, right-side orange, the rest grey (as animators expect), or one
 * colour for a ghost. `setTint` colours the whole character (penetration highlight).
 */
import * as THREE from 'three';
import type { BodyCapsule, CharacterInfo, Motion } from '../planner/motion';

export interface CapsuleStyle {
  /** One colour for every capsule; undefined: colour by side. */
  color?: THREE.ColorRepresentation;
  /** 1 = opaque; below 1 the character is translucent and casts no shadow (ghosts). */
  opacity: number;
}

const LEFT = 0x5b8fd0, RIGHT = 0xd98b52, CENTRE = 0xb4bcc6;
const Y = new THREE.Vector3(0, 1, 0);

function sideColour(name: string): number {
  if (/left|^l_|_l$/i.test(name)) return LEFT;
  if (/right|^r_|_r$/i.test(name)) return RIGHT;
  return CENTRE;
}

/** The capsule's local placement in its body frame: centre at (a+b)/2, y axis along b − a. */
export function capsuleLocalMatrix(c: BodyCapsule): THREE.Matrix4 {
  const a = new THREE.Vector3(...c.a), b = new THREE.Vector3(...c.b);
  const axis = b.clone().sub(a);
  const q = axis.lengthSq() > 1e-18 ? new THREE.Quaternion().setFromUnitVectors(Y, axis.normalize()) : new THREE.Quaternion();
  return new THREE.Matrix4().compose(a.clone().add(b).multiplyScalar(0.5), q, new THREE.Vector3(1, 1, 1));
}

export class CapsuleCharacter {
  readonly object = new THREE.Group();
  private readonly meshes: THREE.Mesh[] = [];
  private readonly locals: THREE.Matrix4[] = [];
  private readonly materials: THREE.MeshStandardMaterial[] = [];
  private readonly baseColours: THREE.Color[] = [];
  private readonly bodyMatrix = new THREE.Matrix4();
  private readonly p = new THREE.Vector3();
  private readonly q = new THREE.Quaternion();
  private readonly one = new THREE.Vector3(1, 1, 1);
  private tinted = false;

  constructor(readonly character: CharacterInfo, style: CapsuleStyle = { opacity: 1 }) {
    this.object.name = `capsules-${character.name}`;
    const byColour = new Map<number, THREE.MeshStandardMaterial>();
    const translucent = style.opacity < 1;
    for (const c of character.capsules) {
      const colour = new THREE.Color(style.color ?? sideColour(c.name)).getHex();
      let mat = byColour.get(colour);
      if (!mat) {
        mat = new THREE.MeshStandardMaterial({
          color: colour, roughness: 0.55, metalness: 0.05,
          transparent: translucent, opacity: style.opacity, depthWrite: !translucent,
        });
        byColour.set(colour, mat);
        this.materials.push(mat);
        this.baseColours.push(new THREE.Color(colour));
      }
      const length = Math.hypot(c.b[0] - c.a[0], c.b[1] - c.a[1], c.b[2] - c.a[2]);
      const g = new THREE.CapsuleGeometry(c.radius, length, 6, 16, 1);
      const mesh = new THREE.Mesh(g, mat);
      mesh.name = c.name;
      mesh.matrixAutoUpdate = false;
      mesh.castShadow = !translucent;
      mesh.receiveShadow = !translucent;
      if (translucent) mesh.renderOrder = 3;
      this.meshes.push(mesh);
      this.locals.push(capsuleLocalMatrix(c));
      this.object.add(mesh);
    }
  }

  /** Places every capsule at frame `f` of `motion` (which must belong to this character). */
  showFrame(motion: Motion, f: number) {
    const nv = this.character.nv;
    const P = motion.bodyPoses;
    this.character.capsules.forEach((c, i) => {
      const o = (f * nv + c.body) * 7;
      this.p.set(P[o], P[o + 1], P[o + 2]);
      this.q.set(P[o + 3], P[o + 4], P[o + 5], P[o + 6]);
      this.bodyMatrix.compose(this.p, this.q, this.one);
      const m = this.meshes[i];
      m.matrix.multiplyMatrices(this.bodyMatrix, this.locals[i]);
      m.matrixWorldNeedsUpdate = true;
    });
  }

  /** Colours the whole character (e.g. red for a penetration), or restores its colours (null). */
  setTint(color: THREE.ColorRepresentation | null) {
    if (color === null && !this.tinted) return;
    this.tinted = color !== null;
    this.materials.forEach((m, i) => {
      if (color === null) {
        m.color.copy(this.baseColours[i]);
        m.emissive.setHex(0);
      } else {
        m.color.set(color);
        m.emissive.set(color).multiplyScalar(0.35);
      }
    });
  }

  get isTinted(): boolean { return this.tinted; }

  dispose() {
    for (const m of this.meshes) m.geometry.dispose();
    for (const m of this.materials) m.dispose();
    this.object.clear();
  }
}
