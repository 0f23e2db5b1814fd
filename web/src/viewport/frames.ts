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
