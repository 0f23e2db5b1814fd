/**
 * The GLB export of a planned motion on the user's own glTF character: the file's skinned meshes
 * (geometry, materials, inverse bind matrices) bound to bones that the motion animates, so the
 * motion can be taken to Blender, Unity or three.js. Written by three.js's `GLTFExporter`.
 *
 * Frames and units: glTF's (y-up, metres, seconds). A bone's world placement in frame f is
 * `plannerToThreeMatrix() · pose(body, f) · offset` (`player/skinPlacement.ts`), the placement
 * `SkinnedCharacter` draws it at. The bones keep the file's hierarchy among the skin's joints (a
 * joint's parent is its nearest ancestor in the file that is a joint) with local TRS
 * `parent world⁻¹ · world`; a joint without a parent joint, or one whose local placement a TRS
 * cannot hold (a shear, under a non-uniformly scaled parent), hangs from the root group, which is
 * the identity. The meshes sit at the root in the normal (attached) bind mode with identity bind
 * matrices, so a skinned vertex is `bone world · inverse bind matrix · vertex` in any loader.
 * One animation clip: per bone a position and a rotation track (and a scale track when its local
 * scale changes), keyed at the motion's frame times counted from 0, linear; each bone's
 * quaternions stay in one hemisphere from frame to frame. The nodes' own TRS is frame 0's.
 */
import * as THREE from 'three';
import { GLTFExporter } from 'three/addons/exporters/GLTFExporter.js';
import type { Motion, SkinJoint } from '../planner/motion';
import { skinBoneMatrix } from '../player/skinPlacement';
import { plannerToThreeMatrix } from '../viewport/frames';

/** One skinned mesh of the file: what is exported of it. */
export interface SkinnedGlbMesh {
  name: string;
  /** Vertices in the file's bind space, with `skinIndex` (skin order) and `skinWeight`. */
  geometry: THREE.BufferGeometry;
  material: THREE.Material | THREE.Material[];
  /** The file's inverse bind matrices, one per skin joint (skin order). */
  boneInverses: readonly THREE.Matrix4[];
}

/** A glTF character as the export needs it (`SkinnedCharacter.exportSource()`). */
export interface SkinnedGlbSource {
  /** The character's name: the root node's name. */
  name: string;
  /** Bodies of the planner's character: `Motion.bodyPoses` has frames × nv × 7 numbers. */
  nv: number;
  /** The skin's joints in skin order: name, driving body, offset (`CharacterInfo.skin`). */
  skin: readonly SkinJoint[];
  /** Per joint (skin order) the index of its parent joint in the file, −1 for none. */
  parents: readonly number[];
  meshes: readonly SkinnedGlbMesh[];
}

/** The scene the GLB is written from. */
export interface SkinnedAnimation {
  /** The root group (identity): the bones' hierarchy roots and the meshes. */
  root: THREE.Group;
  /** The bones in skin order (named after the joints). */
  bones: THREE.Bone[];
  /** Per bone (skin order) the index of its parent bone, −1 when it hangs from the root. */
  parents: number[];
  clip: THREE.AnimationClip;
}

/** Largest error (m, or unit-less for the rotation part) a bone's local TRS may leave in its world placement. */
const TRS_TOLERANCE = 1e-5;

/**
 * Builds the bones, their animation by `motion` (a motion of the character `src` was made for)
 * and the meshes bound to them; `clipName` names the clip (the scenario).
 */
export function skinnedAnimation(src: SkinnedGlbSource, motion: Motion, clipName: string): SkinnedAnimation {
  const n = src.skin.length, frames = motion.frames;
  if (n === 0) throw new Error('the character has no skin joints');
  if (src.parents.length !== n) throw new Error(`${src.parents.length} parents for ${n} skin joints`);
  if (frames < 1 || motion.t.length < frames) throw new Error('the motion has no frames');
  if (motion.bodyPoses.length < frames * src.nv * 7) throw new Error('the motion is not one of this character (too few body poses)');
  for (const j of src.skin) {
    if (!(j.joint >= 0 && j.joint < src.nv)) throw new Error(`skin joint ${j.name} follows body ${j.joint}, not one of the ${src.nv}`);
  }
  for (const m of src.meshes) {
    if (m.boneInverses.length !== n) throw new Error(`mesh ${m.name} has ${m.boneInverses.length} inverse bind matrices for ${n} joints`);
  }

  // Target world placements, frame-major: world[f * n + i].
  const conv = plannerToThreeMatrix();
  const offsets = src.skin.map((j) => new THREE.Matrix4().fromArray(j.offset));
  const world: THREE.Matrix4[] = new Array(frames * n);
  for (let f = 0; f < frames; f++) {
    for (let i = 0; i < n; i++) {
      world[f * n + i] = skinBoneMatrix(motion, src.nv, f, src.skin[i].joint, offsets[i], conv, new THREE.Matrix4());
    }
  }

  const parents = validParents(src.parents);
  const order = topologicalOrder(parents);
  // Per bone and frame the local TRS; `placed` is the world placement that TRS chain gives, so a
  // child's local is taken against its parent's placement as written, not as wished.
  const pos = new Float32Array(frames * n * 3), rot = new Float32Array(frames * n * 4), scl = new Float32Array(frames * n * 3);
  const placed: THREE.Matrix4[] = new Array(frames * n);
  const p = new THREE.Vector3(), q = new THREE.Quaternion(), s = new THREE.Vector3();
  const local = new THREE.Matrix4(), inv = new THREE.Matrix4(), trs = new THREE.Matrix4();
  const localTrs = (i: number, parent: number, f: number): number => {
    const w = world[f * n + i];
    if (parent < 0) local.copy(w);
    else local.copy(inv.copy(placed[f * n + parent]).invert()).multiply(w);
    local.decompose(p, q, s);
    trs.compose(p, q, s);
    const out = placed[f * n + i] = parent < 0 ? trs.clone() : placed[f * n + parent].clone().multiply(trs);
    p.toArray(pos, (f * n + i) * 3);
    q.toArray(rot, (f * n + i) * 4);
    s.toArray(scl, (f * n + i) * 3);
    return maxDifference(out, w);
  };
  for (const i of order) {
    let err = 0;
    for (let f = 0; f < frames; f++) err = Math.max(err, localTrs(i, parents[i], f));
    if (parents[i] >= 0 && !(err <= TRS_TOLERANCE)) {
      parents[i] = -1; // its children keep it as parent: they are taken against what this gives
      for (let f = 0; f < frames; f++) localTrs(i, -1, f);
    }
  }

  // One hemisphere per bone from frame to frame.
  for (let i = 0; i < n; i++) {
    for (let f = 1; f < frames; f++) {
      const a = ((f - 1) * n + i) * 4, b = (f * n + i) * 4;
      if (rot[a] * rot[b] + rot[a + 1] * rot[b + 1] + rot[a + 2] * rot[b + 2] + rot[a + 3] * rot[b + 3] < 0) {
        for (let k = 0; k < 4; k++) rot[b + k] = -rot[b + k];
      }
    }
  }

  const root = new THREE.Group();
  root.name = src.name;
  const bones = src.skin.map((j) => {
    const b = new THREE.Bone();
    b.name = j.name;
    return b;
  });
  bones.forEach((b, i) => (parents[i] < 0 ? root : bones[parents[i]]).add(b));

  const t0 = motion.t[0];
  const times = Array.from(motion.t.subarray(0, frames), (t) => t - t0);
  const tracks: THREE.KeyframeTrack[] = [];
  const series = (values: Float32Array, i: number, width: number) => {
    const out = new Float32Array(frames * width);
    for (let f = 0; f < frames; f++) out.set(values.subarray((f * n + i) * width, (f * n + i + 1) * width), f * width);
    return out;
  };
  bones.forEach((b, i) => {
    const P = series(pos, i, 3), R = series(rot, i, 4), S = series(scl, i, 3);
    b.position.fromArray(P);
    b.quaternion.fromArray(R);
    b.scale.fromArray(S);
    // Bound by uuid: joint names need not be unique or free of the characters track names reserve.
    tracks.push(new THREE.VectorKeyframeTrack(`${b.uuid}.position`, times, P));
    tracks.push(new THREE.QuaternionKeyframeTrack(`${b.uuid}.quaternion`, times, R));
    let varies = false;
    for (let k = 3; k < S.length && !varies; k++) varies = Math.abs(S[k] - S[k % 3]) > TRS_TOLERANCE * Math.max(1, Math.abs(S[k % 3]));
    if (varies) tracks.push(new THREE.VectorKeyframeTrack(`${b.uuid}.scale`, times, S));
  });
  const clip = new THREE.AnimationClip(clipName, times[frames - 1], tracks);

  root.updateMatrixWorld(true);
  for (const m of src.meshes) {
    const mesh = new THREE.SkinnedMesh(m.geometry, m.material);
    mesh.name = m.name;
    root.add(mesh);
    mesh.bind(new THREE.Skeleton(bones, m.boneInverses.map((b) => b.clone())), new THREE.Matrix4());
  }
  return { root, bones, parents, clip };
}

/** The GLB file (bytes) of `motion` on the character of `src`; see `skinnedAnimation`. */
export async function skinnedGlb(src: SkinnedGlbSource, motion: Motion, clipName: string): Promise<Uint8Array> {
  const { root, clip } = skinnedAnimation(src, motion, clipName);
  const scene = new THREE.Scene();
  scene.name = src.name;
  scene.add(root);
  const out = await new GLTFExporter().parseAsync(scene, { binary: true, trs: true, onlyVisible: false, animations: [clip] });
  if (!(out instanceof ArrayBuffer)) throw new Error('the glTF exporter did not write a binary file');
  return new Uint8Array(out);
}

/** `parents` with out-of-range entries and cycles cut (to −1). */
function validParents(parents: readonly number[]): number[] {
  const n = parents.length;
  const out = parents.map((p, i) => (Number.isInteger(p) && p >= 0 && p < n && p !== i ? p : -1));
  for (let i = 0; i < n; i++) {
    let a = out[i];
    for (let steps = 0; a >= 0; steps++) {
      if (steps > n) { out[i] = -1; break; }
      a = out[a];
    }
  }
  return out;
}

/** The indices 0…n−1, every parent before its children. */
function topologicalOrder(parents: readonly number[]): number[] {
  const depth = (i: number): number => (parents[i] < 0 ? 0 : 1 + depth(parents[i]));
  const d = parents.map((_, i) => depth(i));
  return parents.map((_, i) => i).sort((a, b) => d[a] - d[b] || a - b);
}

/** Largest absolute difference of two matrices' elements. */
function maxDifference(a: THREE.Matrix4, b: THREE.Matrix4): number {
  let m = 0;
  for (let k = 0; k < 16; k++) m = Math.max(m, Math.abs(a.elements[k] - b.elements[k]));
  return m;
}
