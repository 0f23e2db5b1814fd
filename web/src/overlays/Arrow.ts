/**
 * A 3-D arrow (cylinder shaft + cone head) in planner coordinates, for forces and wrenches.
 * `ArrowKit` owns the two unit geometries shared by its arrows; each arrow owns its material.
 */
import * as THREE from 'three';

const Y = new THREE.Vector3(0, 1, 0);
/** Render order of what is drawn over the character (CoM marks). */
export const ON_TOP = 10;

export class ArrowKit {
  /** Unit shaft: radius 1, from y = 0 to y = 1. */
  readonly shaft = new THREE.CylinderGeometry(1, 1, 1, 10).translate(0, 0.5, 0);
  /** Unit head: base radius 1 at y = 0, tip at y = 1. */
  readonly head = new THREE.ConeGeometry(1, 1, 14).translate(0, 0.5, 0);

  constructor(
    /** Shaft radius (m). */
    readonly radius = 0.012,
  ) {}

  /** `onTop`: drawn over everything (for arrows at the centre of mass, inside the body). */
  make(color: THREE.ColorRepresentation, onTop = false): Arrow {
    return new Arrow(this, color, onTop);
  }

  dispose() {
    this.shaft.dispose();
    this.head.dispose();
  }
}

export class Arrow {
  readonly object = new THREE.Group();
  readonly material: THREE.MeshStandardMaterial;
  private readonly shaftMesh: THREE.Mesh;
  private readonly headMesh: THREE.Mesh;
  private readonly dir = new THREE.Vector3();

  constructor(private readonly kit: ArrowKit, color: THREE.ColorRepresentation, onTop = false) {
    this.material = new THREE.MeshStandardMaterial({ color, roughness: 0.5, metalness: 0.05, depthTest: !onTop });
    this.shaftMesh = new THREE.Mesh(kit.shaft, this.material);
    this.headMesh = new THREE.Mesh(kit.head, this.material);
    if (onTop) this.shaftMesh.renderOrder = this.headMesh.renderOrder = ON_TOP;
    this.object.add(this.shaftMesh, this.headMesh);
  }

  /**
   * Places the arrow from `from` along `(dx, dy, dz)` (any length, normalised here) with total
   * `length` (m). Hides it when the length or direction is (near) zero.
   */
  set(from: readonly number[], dx: number, dy: number, dz: number, length: number) {
    this.dir.set(dx, dy, dz);
    const n = this.dir.length();
    if (!(length > 1e-4) || !(n > 1e-12)) {
      this.object.visible = false;
      return;
    }
    this.object.visible = true;
    this.dir.divideScalar(n);
    this.object.position.set(from[0], from[1], from[2]);
    this.object.quaternion.setFromUnitVectors(Y, this.dir);
    const r = this.kit.radius;
    const head = Math.min(r * 6, length * 0.45);
    this.shaftMesh.scale.set(r, length - head, r);
    this.headMesh.position.set(0, length - head, 0);
    this.headMesh.scale.set(r * 2.6, head, r * 2.6);
  }

  dispose() {
    this.material.dispose();
  }
}
