import * as THREE from 'three';
import { describe, expect, it } from 'vitest';
import type { Motion, SkinJoint } from '../planner/motion';
import { skinBoneMatrix } from '../player/skinPlacement';
import { plannerToThreeMatrix } from '../viewport/frames';
import { skinnedAnimation, type SkinnedGlbSource } from './skinnedGlb';

/** A deterministic generator in [0, 1). */
function lcg(seed: number) {
  let s = seed >>> 0;
  return () => ((s = (Math.imul(s, 1664525) + 1013904223) >>> 0) / 2 ** 32);
}

const NV = 3, FRAMES = 7;

/** A motion of NV bodies turning and moving at random, each quaternion's sign chosen at random. */
function randomMotion(seed: number): Motion {
  const r = lcg(seed);
  const t = Float64Array.from({ length: FRAMES }, (_, f) => 0.5 + f / 30);
  const bodyPoses = new Float64Array(FRAMES * NV * 7);
  const q = new THREE.Quaternion();
  for (let k = 0; k < FRAMES * NV; k++) {
    q.setFromEuler(new THREE.Euler(6 * r() - 3, 6 * r() - 3, 6 * r() - 3));
    const sign = r() < 0.5 ? -1 : 1;
    bodyPoses.set([2 * r() - 1, 2 * r() - 1, r(), sign * q.x, sign * q.y, sign * q.z, sign * q.w], k * 7);
  }
  const empty = new Float64Array(0);
  return {
    frames: FRAMES, t, q: new Float64Array(FRAMES * NV), bodyPoses, com: new Float64Array(FRAMES * 3),
    contactPositions: empty, contactForces: empty, contactActive: new Uint8Array(0), friction: empty, contactNormals: empty,
    metrics: { penetration: empty, selfPenetration: empty, forceResidualPct: empty, momentResidual: empty, torqueCost: empty },
  };
}

function joint(name: string, body: number, p: number[], e: number[], s: number[]): SkinJoint {
  const m = new THREE.Matrix4().compose(new THREE.Vector3(...p), new THREE.Quaternion().setFromEuler(new THREE.Euler(...e)), new THREE.Vector3(...s));
  return { name, joint: body, offset: m.toArray() };
}

/**
 * Four joints: a root scaled uniformly (a file in centimetres), a child of it, a grandchild under
 * a non-uniformly scaled parent driven by another body (a TRS cannot hold that: it must hang from
 * the root), and a joint whose name holds the characters track names reserve.
 */
function source(): SkinnedGlbSource {
  const skin = [
    joint('hips', 0, [0, 0, 0.1], [0.1, 0, 0], [0.01, 0.01, 0.01]),
    joint('spine', 0, [0, 0.05, 0.3], [0, 0.2, 0], [1, 1.5, 0.7]),
    joint('arm', 1, [0.1, 0, 0], [0, 0, 0.4], [1, 1, 1]),
    joint('leg.L:1', 2, [0, 0, -0.4], [0.3, 0, 0], [1, 1, 1]),
  ];
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.Float32BufferAttribute([0, 0, 0, 1, 0, 0, 0, 1, 0], 3));
  geometry.setAttribute('skinIndex', new THREE.Uint16BufferAttribute([0, 1, 0, 0, 2, 3, 0, 0, 3, 0, 0, 0], 4));
  geometry.setAttribute('skinWeight', new THREE.Float32BufferAttribute([0.5, 0.5, 0, 0, 0.7, 0.3, 0, 0, 1, 0, 0, 0], 4));
  const boneInverses = skin.map((_, i) => new THREE.Matrix4().makeTranslation(i, -i, 0.5 * i));
  return { name: 'figure', nv: NV, skin, parents: [-1, 0, 1, 0], meshes: [{ name: 'body', geometry, material: new THREE.MeshStandardMaterial(), boneInverses }] };
}

describe('skinned GLB animation', () => {
  it('puts every bone, at every frame time, where the skinned character draws it (y-up)', () => {
    const src = source(), motion = randomMotion(7);
    const { root, bones, clip } = skinnedAnimation(src, motion, 'walk');
    const mixer = new THREE.AnimationMixer(root);
    // Played once and held: a repeating clip would wrap to frame 0 at its end time.
    const action = mixer.clipAction(clip).setLoop(THREE.LoopOnce, 1);
    action.clampWhenFinished = true;
    action.play();
    const conv = plannerToThreeMatrix(), want = new THREE.Matrix4();
    for (let f = 0; f < FRAMES; f++) {
      mixer.setTime(motion.t[f] - motion.t[0]);
      root.updateMatrixWorld(true);
      bones.forEach((b, i) => {
        skinBoneMatrix(motion, NV, f, src.skin[i].joint, new THREE.Matrix4().fromArray(src.skin[i].offset), conv, want);
        for (let k = 0; k < 16; k++) {
          expect(Math.abs(b.matrixWorld.elements[k] - want.elements[k]), `frame ${f}, bone ${b.name}, element ${k}`).toBeLessThan(2e-6);
        }
      });
    }
  });

  it('keeps the file hierarchy where a TRS holds it and hangs the rest from the root', () => {
    const { root, bones, parents } = skinnedAnimation(source(), randomMotion(3), 'walk');
    expect(parents).toEqual([-1, 0, -1, 0]);
    expect(bones[0].parent).toBe(root);
    expect(bones[1].parent).toBe(bones[0]);
    expect(bones[2].parent).toBe(root);
    expect(bones[3].parent).toBe(bones[0]);
    expect(bones.map((b) => b.name)).toEqual(['hips', 'spine', 'arm', 'leg.L:1']);
    expect(root.name).toBe('figure');
    expect(root.matrix.equals(new THREE.Matrix4())).toBe(true);
  });

  it('keys one clip at the frame times from 0, a position and rotation track per bone, quaternions in one hemisphere', () => {
    const motion = randomMotion(11);
    const { bones, clip } = skinnedAnimation(source(), motion, 'suitcase');
    expect(clip.name).toBe('suitcase');
    expect(clip.duration).toBeCloseTo(motion.t[FRAMES - 1] - motion.t[0], 6);
    for (const b of bones) {
      const pos = clip.tracks.find((t) => t.name === `${b.uuid}.position`);
      const rot = clip.tracks.find((t) => t.name === `${b.uuid}.quaternion`);
      expect(pos, b.name).toBeDefined();
      expect(rot, b.name).toBeDefined();
      expect(Array.from(rot!.times)).toEqual(Array.from(motion.t, (t) => Math.fround(t - motion.t[0])));
      for (let f = 1; f < FRAMES; f++) {
        let dot = 0;
        for (let k = 0; k < 4; k++) dot += rot!.values[(f - 1) * 4 + k] * rot!.values[f * 4 + k];
        expect(dot, `${b.name} frames ${f - 1}, ${f}`).toBeGreaterThanOrEqual(0);
      }
    }
    // The scales are fixed (rigid offsets of rigid bodies): no scale tracks.
    expect(clip.tracks.filter((t) => t.name.endsWith('.scale'))).toEqual([]);
  });

  it('binds the meshes to the bones with the file\'s inverse bind matrices, attached, identity bind matrix', () => {
    const src = source();
    const { root, bones } = skinnedAnimation(src, randomMotion(5), 'walk');
    const mesh = root.children.find((o) => (o as THREE.SkinnedMesh).isSkinnedMesh) as THREE.SkinnedMesh;
    expect(mesh.name).toBe('body');
    expect(mesh.bindMode).toBe(THREE.AttachedBindMode);
    expect(mesh.bindMatrix.equals(new THREE.Matrix4())).toBe(true);
    expect(mesh.skeleton.bones.length).toBe(bones.length);
    mesh.skeleton.bones.forEach((b, i) => expect(b).toBe(bones[i]));
    mesh.skeleton.boneInverses.forEach((m, i) => expect(m.equals(src.meshes[0].boneInverses[i] as THREE.Matrix4)).toBe(true));
  });

  it('refuses a motion of another character', () => {
    const src = source(), m = randomMotion(1);
    expect(() => skinnedAnimation({ ...src, nv: 40 }, m, 'walk')).toThrow(/too few body poses/);
    expect(() => skinnedAnimation({ ...src, parents: [-1] }, m, 'walk')).toThrow(/1 parents for 4 skin joints/);
  });
});
