import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import {
  bvhClipInfo, bvhScenario, defaultKeyFrames, fromBase64, gltfHasSkin, importKind, parseKeyFrames, rbprmScenario, sessionKey, toBase64,
  withSceneMesh,
} from './customScenario';
import { newProject, ProjectError, validateProject } from './Project';

describe('imported files', () => {
  it('tells a rigged glTF character from a scene', () => {
    const figure = new Uint8Array(readFileSync('public/characters/RiggedFigure.glb'));
    expect(gltfHasSkin(figure)).toBe(true);
    expect(importKind('Figure.GLB', figure)).toBe('gltf-character');
    const scene = new TextEncoder().encode(JSON.stringify({ asset: { version: '2.0' }, meshes: [] }));
    expect(importKind('room.gltf', scene)).toBe('scene');
    expect(importKind('a.bvh', new Uint8Array())).toBe('bvh');
    expect(importKind('a.path', new Uint8Array())).toBe('rbprm');
    expect(importKind('a.txt', new Uint8Array())).toBeNull();
  });
  it('reads a BVH clip header and checks key frames', () => {
    expect(bvhClipInfo('HIERARCHY\n...\nMOTION\nFrames: 1247\nFrame Time: .0083333\n0 0 0')).toEqual({ frames: 1247, frameTime: 0.0083333 });
    expect(() => bvhClipInfo('HIERARCHY')).toThrow(/MOTION/);
    expect(parseKeyFrames('0, 60 ,120', 200)).toEqual([0, 60, 120]);
    expect(() => parseKeyFrames('0', 200)).toThrow(/at least two/);
    expect(() => parseKeyFrames('0, 300', 200)).toThrow(/from 0 to 199/);
    expect(() => parseKeyFrames('60, 0', 200)).toThrow(/increase/);
    expect(defaultKeyFrames(1247, 1 / 120)).toEqual([0, 120, 240]);
    expect(defaultKeyFrames(50, 1 / 120)).toEqual([0, 24, 48]);
    expect(defaultKeyFrames(2, 1 / 120)).toEqual([0, 1]);
  });
  it('an RB-PRM file plans with the preconditioned phase 3, as the built-in RB-PRM scenarios', () => {
    const custom = rbprmScenario('climb.path', new Uint8Array([1]));
    expect(custom.scenario).toMatchObject({ poses: { kind: 'rbprm' }, params: { full_dof: { precondition: true } } });
  });
  it('base64 round-trips bytes of every value', () => {
    const b = new Uint8Array(70_000).map((_, i) => (i * 31) & 255);
    expect(fromBase64(toBase64(b))).toEqual(b);
  });
  it('a custom scenario validates in a project and has a stable session key', () => {
    const custom = bvhScenario('clip.bvh', new Uint8Array([1, 2, 3]), [0, 10], 0.01);
    expect(custom.scenario).toMatchObject({ frames: 4, duration_s: 0.1, poses: { frames: [0, 10] } });
    const p = { ...newProject('custom'), custom };
    const v = validateProject(JSON.parse(JSON.stringify(p)), ['walk']);
    expect(v.custom).toEqual(custom);
    expect(sessionKey(v)).toBe(sessionKey(p));
    expect(sessionKey(p)).toMatch(/^custom:/);
    const other = { ...p, custom: withSceneMesh(custom, 'box.stl', new Uint8Array([9])) };
    expect(sessionKey(other)).not.toBe(sessionKey(p));
    expect(other.custom.files).toHaveProperty('clip.bvh');
    expect(() => validateProject({ ...p, custom: undefined }, ['walk'])).toThrow(ProjectError);
    expect(() => validateProject({ ...p, custom: { ...custom, files: { x: 'not base64!' } } })).toThrow(/base64/);
  });
});
