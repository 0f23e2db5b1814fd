/**
 * Scenarios made from the user's own files (see `CustomScenario` in Project.ts): what each kind of
 * imported file becomes, the session key of a project's scenario, and base64 for the files.
 *
 * Paths in a custom scenario either start with `user:` (a file carried in the project) or are
 * relative to `public/scenarios/` (built-in assets, e.g. the Rocketbox URDF).
 */
import type { CustomLoad } from '../planner/protocol';
import { CUSTOM_SCENARIO, type CustomScenario, MAX_CUSTOM_BYTES, type Project } from './Project';

/** Frame rate (frames/s) of the output of imported scenarios. */
export const IMPORT_FPS = 30;

/** What kind of file this is, by its name and, for glTF, whether it has a skin. */
export type ImportKind = 'bvh' | 'gltf-character' | 'scene' | 'rbprm';

export function importKind(name: string, bytes: Uint8Array): ImportKind | null {
  const ext = name.toLowerCase().split('.').pop() ?? '';
  if (ext === 'bvh') return 'bvh';
  if (ext === 'prm' || ext === 'path') return 'rbprm';
  if (ext === 'dae' || ext === 'stl') return 'scene';
  if (ext === 'glb' || ext === 'gltf') return gltfHasSkin(bytes) ? 'gltf-character' : 'scene';
  return null;
}

/** Whether a glTF (JSON) or GLB (binary) file declares a skin. Unreadable files count as scenes (the planner then says what is wrong). */
export function gltfHasSkin(bytes: Uint8Array): boolean {
  let json: string;
  const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (bytes.length >= 20 && dv.getUint32(0, true) === 0x46546c67) {
    const len = dv.getUint32(12, true);
    json = new TextDecoder().decode(bytes.subarray(20, Math.min(bytes.length, 20 + len)));
  } else {
    json = new TextDecoder().decode(bytes);
  }
  try {
    const doc = JSON.parse(json) as { skins?: unknown[] };
    return Array.isArray(doc.skins) && doc.skins.length > 0;
  } catch {
    return false;
  }
}

/** Frame count and frame time (s) from a BVH header's MOTION section. */
export function bvhClipInfo(text: string): { frames: number; frameTime: number } {
  const frames = /^\s*Frames:\s*(\d+)/m.exec(text);
  const time = /^\s*Frame Time:\s*([0-9.eE+-]+)/m.exec(text);
  const f = frames ? Number(frames[1]) : NaN, t = time ? Number(time[1]) : NaN;
  if (!(f >= 1) || !(t > 0)) throw new Error('the BVH file has no MOTION section with "Frames:" and "Frame Time:"');
  return { frames: f, frameTime: t };
}

/** Parses "0, 60, 120" into increasing frame numbers within the clip. */
export function parseKeyFrames(text: string, clipFrames: number): number[] {
  const v = text.split(/[\s,;]+/).filter(Boolean).map(Number);
  if (v.length < 2) throw new Error('give at least two key frames, e.g. "0, 60"');
  v.forEach((f, i) => {
    if (!Number.isInteger(f) || f < 0 || f >= clipFrames) throw new Error(`key frame ${i + 1} (“${f}”) must be a whole number from 0 to ${clipFrames - 1}`);
    if (i > 0 && f <= v[i - 1]) throw new Error('key frames must increase');
  });
  return v;
}

/** Key frames offered for a clip: its first frame, one a second later (or the middle), and its last. */
export function defaultKeyFrames(clipFrames: number, frameTime: number): number[] {
  const last = clipFrames - 1;
  const step = Math.min(Math.round(1 / frameTime), Math.floor(last / 2));
  return step >= 1 && 2 * step <= last ? [0, step, 2 * step] : [0, last];
}

const base = (title: string, description: string) => ({
  format: 'poise-scenario', version: 1, name: 'imported', title, description,
});

const frameCount = (seconds: number) => Math.max(2, Math.round(seconds * IMPORT_FPS) + 1);

/** A BVH clip: its skeleton as the character, the chosen frames as key poses, contacts detected, ground under the feet. */
export function bvhScenario(file: string, bytes: Uint8Array, frames: number[], frameTime: number): CustomScenario {
  const duration = (frames[frames.length - 1] - frames[0]) * frameTime;
  return {
    title: `Imported: ${file}`,
    scenario: {
      ...base(`Imported clip ${file}`, `Key frames ${frames.join(', ')} of ${file}; contacts detected.`),
      character: { kind: 'bvh', file: `user:${file}` },
      poses: { kind: 'bvh-frames', frames },
      scene: { ground_under_feet: true },
      frames: frameCount(duration), duration_s: duration,
    },
    files: { [file]: toBase64(bytes) },
  };
}

/** A rigged glTF character standing in its rest pose (two key poses, 1 s apart) on a ground under its feet. */
export function gltfCharacterScenario(file: string, bytes: Uint8Array): CustomScenario {
  return {
    title: `Imported: ${file}`,
    scenario: {
      ...base(`Imported character ${file}`, `The skin of ${file}, standing in its rest pose.`),
      character: { kind: 'gltf', file: `user:${file}` },
      poses: { kind: 'standing', count: 2 },
      scene: { ground_under_feet: true },
      frames: frameCount(1), duration_s: 1,
    },
    files: { [file]: toBase64(bytes) },
  };
}

/** The current scenario with one more scene mesh (the file, in world coordinates). */
export function withSceneMesh(current: CustomScenario | { title: string; scenario: Record<string, unknown> }, file: string, bytes: Uint8Array): CustomScenario {
  const sc = structuredClone(current.scenario) as Record<string, unknown> & { scene?: { meshes?: unknown[] } };
  const scene = { ...(sc.scene ?? {}) } as { meshes?: unknown[] };
  scene.meshes = [...(scene.meshes ?? []), { file: `user:${file}` }];
  const files = 'files' in current ? { ...current.files } : {};
  files[file] = toBase64(bytes);
  return { title: `${current.title.replace(/^Imported: /, '')} + ${file}`, scenario: { ...sc, name: 'imported', scene }, files };
}

/** An RB-PRM / ITOMP key-pose file for the built-in Rocketbox character, on the current scenario's scene when that one is Rocketbox's too. */
export function rbprmScenario(file: string, bytes: Uint8Array, current?: Record<string, unknown>): CustomScenario {
  const rocketbox = (current?.character as { kind?: string } | undefined)?.kind === 'rocketbox-urdf';
  return {
    title: `Imported: ${file}`,
    scenario: {
      ...base(`Imported key poses ${file}`, `Key poses of ${file} for the Rocketbox character.`),
      character: { kind: 'rocketbox-urdf', file: '../characters/rocketbox_male.urdf' },
      poses: { kind: 'rbprm', file: `user:${file}` },
      scene: rocketbox && current?.scene ? current.scene : { ground_z: 0 },
      frames: frameCount(4), duration_s: 4,
      // As the built-in RB-PRM scenarios (FullDofSettings::precondition).
      params: { full_dof: { precondition: true } },
    },
    files: { [file]: toBase64(bytes) },
  };
}

/** Checks the size of a file about to go into a project. */
export function checkImportSize(file: string, bytes: Uint8Array) {
  if (bytes.length > MAX_CUSTOM_BYTES) {
    throw new Error(`${file} is ${(bytes.length / 2 ** 20).toFixed(1)} MiB; a project carries at most ${MAX_CUSTOM_BYTES / 2 ** 20} MiB of imported files`);
  }
}

/** The user's glTF file a custom scenario's character is built from (name and bytes), or null. */
export function gltfCharacterFile(p: Project): { name: string; bytes: Uint8Array } | null {
  const character = (p.scenario === CUSTOM_SCENARIO ? p.custom?.scenario.character : undefined) as { kind?: string; file?: string } | undefined;
  if (character?.kind !== 'gltf' || !character.file?.startsWith('user:')) return null;
  const name = character.file.slice(5);
  const b64 = p.custom?.files[name];
  return b64 === undefined ? null : { name, bytes: fromBase64(b64) };
}

// ---- session keys ---------------------------------------------------------------------------
/**
 * How a worker loads a project's scenario: its session key, the URL of the scenario file (a
 * built-in one, or for a custom scenario a URL in the same folder, against which its non-`user:`
 * paths resolve), and a custom scenario's text and files. `scenarioUrl(name)` is the built-in
 * scenario file's URL.
 */
export function sessionSource(p: Project, scenarioUrl: (name: string) => string): { key: string; url: string; custom?: CustomLoad } {
  if (p.scenario === CUSTOM_SCENARIO && p.custom) {
    return { key: sessionKey(p), url: scenarioUrl('imported'), custom: { json: JSON.stringify(p.custom.scenario), files: p.custom.files } };
  }
  return { key: p.scenario, url: scenarioUrl(p.scenario) };
}

const keys = new WeakMap<CustomScenario, string>();

/** The worker session a project needs: its scenario id, or for a custom scenario `custom:<hash of it>`. */
export function sessionKey(p: Project): string {
  if (p.scenario !== CUSTOM_SCENARIO || !p.custom) return p.scenario;
  let k = keys.get(p.custom);
  if (!k) {
    k = `${CUSTOM_SCENARIO}:${fnv1a(JSON.stringify(p.custom.scenario))}${Object.entries(p.custom.files)
      .map(([n, b]) => `:${fnv1a(n)}-${fnv1a(b)}`).join('')}`;
    keys.set(p.custom, k);
  }
  return k;
}

function fnv1a(s: string): string {
  let h = 0x811c9dc5;
  for (let i = 0; i < s.length; i++) {
    h ^= s.charCodeAt(i);
    h = Math.imul(h, 0x01000193);
  }
  return (h >>> 0).toString(36);
}

// ---- base64 ---------------------------------------------------------------------------------
export function toBase64(bytes: Uint8Array): string {
  let s = '';
  for (let i = 0; i < bytes.length; i += 0x8000) s += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  return btoa(s);
}

export function fromBase64(b64: string): Uint8Array {
  const s = atob(b64);
  const out = new Uint8Array(s.length);
  for (let i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
  return out;
}
