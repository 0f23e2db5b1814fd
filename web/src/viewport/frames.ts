/**
 * The one frame conversion of the app. The planner's world is z-up (x forward, y left, z up,
 * metres); three.js and glTF are y-up. A planner point (x, y, z) is (x, z, -y) in three.js.
 */
import * as THREE from 'three';

/** A group whose children are placed in planner (z-up) coordinates. */
export function makePlannerWorldGroup(): THREE.Group {
  const g = new THREE.Group();
  g.name = 'planner-world';
  g.rotation.x = -Math.PI / 2;
  g.updateMatrix();
  return g;
}

/** A planner-frame point as a three.js vector (copy). */
export function plannerToThree(x: number, y: number, z: number): THREE.Vector3 {
  return new THREE.Vector3(x, z, -y);
}

/**
 * The conversion as a matrix (a fresh copy): planner world (z-up) → three.js / glTF world
 * (y-up), exactly (x, y, z) → (x, z, −y); what the `world` group applies.
 */
export function plannerToThreeMatrix(): THREE.Matrix4 {
  return new THREE.Matrix4().set(
    1, 0, 0, 0,
    0, 0, 1, 0,
    0, -1, 0, 0,
    0, 0, 0, 1,
  );
}
