/**
 * Where a glTF skin's bone is in a frame of a planned motion: `world · pose(body, f) · offset`,
 * with `pose(body, f)` the body's planner-world pose in that frame (`Motion.bodyPoses`), `offset`
 * the bone's fixed placement relative to that body (`CharacterInfo.skin`, planner coordinates,
 * metres) and `world` the map from planner coordinates into the space wanted (the viewport's
 * `world` group's matrix, or `plannerToThreeMatrix()` for three.js / glTF world coordinates).
 * `SkinnedCharacter` draws with it and the GLB export writes its animation with it.
 */
import * as THREE from 'three';
import type { Motion } from '../planner/motion';

const p = new THREE.Vector3();
const q = new THREE.Quaternion();
const one = new THREE.Vector3(1, 1, 1);
const pose = new THREE.Matrix4();

/**
 * Writes into `out` (and returns it) the placement of the bone driven by body `body` (joint
 * index) with fixed `offset` at frame `f` of `m`, a motion of a character of `nv` bodies.
 */
export function skinBoneMatrix(
  m: Motion, nv: number, f: number, body: number, offset: THREE.Matrix4, world: THREE.Matrix4, out: THREE.Matrix4,
): THREE.Matrix4 {
  const o = (f * nv + body) * 7;
  const bp = m.bodyPoses;
  p.set(bp[o], bp[o + 1], bp[o + 2]);
  q.set(bp[o + 3], bp[o + 4], bp[o + 5], bp[o + 6]);
  pose.compose(p, q, one);
  return out.multiplyMatrices(world, pose).multiply(offset);
}
