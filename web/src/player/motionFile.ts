/**
 * Reads a playable motion file (`motion.json`, format "poise-motion", version 1): a planned motion
 * with its character and scene, which the player shows without the planner. Written by the core
 * (`planner-wasm/core/src/io/motion_json.rs`): `poise plan … --out DIR` and the app's "Motion JSON"
 * motion" export. Planner world frame (z-up), SI units.
 *
 * The file is the `Motion` and `CharacterInfo` of `planner/motion.ts` as JSON arrays, except that
 * `motion.bodyPoses` holds only the bodies listed in `motion.bodies` (those carrying a capsule);
 * the reader gives every other body the identity pose (nothing is drawn from them).
 */
import type { BodyCapsule, CharacterInfo, ContactPointInfo, FrameMetrics, Motion } from '../planner/motion';
import type { SceneMesh } from '../planner/protocol';
import { checkMotion } from './checkMotion';

export const MOTION_FORMAT = 'poise-motion';
export const MOTION_VERSION = 1;

/** What a playable motion file holds, ready for `Player.load` and `Viewport.setScene`. */
export interface PlayableMotion {
  /** The scenario it was planned in (a name, for display). */
  scenario: string;
  character: CharacterInfo;
  motion: Motion;
  scene: SceneMesh;
}

type Obj = Record<string, unknown>;
const isObj = (v: unknown): v is Obj => typeof v === 'object' && v !== null && !Array.isArray(v);

function field(o: Obj, key: string, at: string): unknown {
  if (!(key in o)) throw new Error(`${at}${key} is missing`);
  return o[key];
}

function obj(o: Obj, key: string, at: string): Obj {
  const v = field(o, key, at);
  if (!isObj(v)) throw new Error(`${at}${key} must be an object`);
  return v;
}

function numbers(o: Obj, key: string, at: string): number[] {
  const v = field(o, key, at);
  if (!Array.isArray(v)) throw new Error(`${at}${key} must be an array of numbers`);
  for (let i = 0; i < v.length; i++) {
    if (typeof v[i] !== 'number' || !Number.isFinite(v[i])) throw new Error(`${at}${key}[${i}] must be a number, got ${JSON.stringify(v[i])}`);
  }
  return v as number[];
}

function num(o: Obj, key: string, at: string): number {
  const v = field(o, key, at);
  if (typeof v !== 'number' || !Number.isFinite(v)) throw new Error(`${at}${key} must be a number, got ${JSON.stringify(v)}`);
  return v;
}

function vec3(v: unknown, at: string): [number, number, number] {
  if (!Array.isArray(v) || v.length !== 3 || !v.every((x) => typeof x === 'number' && Number.isFinite(x))) {
    throw new Error(`${at} must be [x, y, z]`);
  }
  return [v[0], v[1], v[2]];
}

function readCharacter(c: Obj): CharacterInfo {
  const at = 'character.';
  const nv = num(c, 'nv', at);
  if (!Number.isInteger(nv) || nv < 1) throw new Error(`character.nv must be a positive integer, got ${nv}`);
  const names = field(c, 'jointNames', at);
  if (!Array.isArray(names) || !names.every((n) => typeof n === 'string')) throw new Error('character.jointNames must be a list of names');
  const capsules = field(c, 'capsules', at);
  if (!Array.isArray(capsules)) throw new Error('character.capsules must be a list');
  const points = field(c, 'contactPoints', at);
  if (!Array.isArray(points)) throw new Error('character.contactPoints must be a list');
  return {
    name: String(c.name ?? 'character'),
    nv,
    jointNames: names as string[],
    parents: numbers(c, 'parents', at),
    mass: num(c, 'mass', at),
    capsules: capsules.map((k, i): BodyCapsule => {
      const ka = `character.capsules[${i}]`;
      if (!isObj(k)) throw new Error(`${ka} must be an object`);
      return {
        name: String(k.name ?? ''), body: Number(k.body), a: vec3(k.a, `${ka}.a`), b: vec3(k.b, `${ka}.b`), radius: Number(k.radius),
      };
    }),
    contactPoints: points.map((p, i): ContactPointInfo => {
      if (!isObj(p)) throw new Error(`character.contactPoints[${i}] must be an object`);
      return { effector: String(p.effector), limb: p.limb as ContactPointInfo['limb'], index: Number(p.index) };
    }),
  };
}

/** Expands poses of `bodies` (frames × bodies × 7) to frames × nv × 7, identity elsewhere; quaternions renormalised. */
function expandBodyPoses(stored: number[], bodies: number[], frames: number, nv: number): Float64Array {
  const n = bodies.length;
  if (stored.length !== frames * n * 7) throw new Error(`motion.bodyPoses has ${stored.length} values, expected ${frames * n * 7} (frames × bodies × 7)`);
  const out = new Float64Array(frames * nv * 7);
  for (let i = 6; i < out.length; i += 7) out[i] = 1; // identity quaternion (0, 0, 0, 1)
  for (let f = 0; f < frames; f++) {
    for (let j = 0; j < n; j++) {
      const src = (f * n + j) * 7, dst = (f * nv + bodies[j]) * 7;
      const [x, y, z, w] = [stored[src + 3], stored[src + 4], stored[src + 5], stored[src + 6]];
      const s = 1 / (Math.hypot(x, y, z, w) || 1);
      out.set([stored[src], stored[src + 1], stored[src + 2], x * s, y * s, z * s, w * s], dst);
    }
  }
  return out;
}

/**
 * Checks parsed JSON against the format and returns the motion, its character and its scene.
 * Throws an Error naming the first wrong field (sizes are checked against the character by
 * `checkMotion`).
 */
export function readMotionFile(json: unknown): PlayableMotion {
  if (!isObj(json)) throw new Error('a motion file must be a JSON object');
  if (json.format !== MOTION_FORMAT) {
    const hint = json.format === 'poise-result'
      ? ' (result.json holds the metrics of a plan but not its motion: use the playable motion, motion.json)' : '';
    throw new Error(`format must be "${MOTION_FORMAT}", got ${JSON.stringify(json.format ?? null)}${hint}`);
  }
  if (json.version !== MOTION_VERSION) throw new Error(`version must be ${MOTION_VERSION}, got ${JSON.stringify(json.version ?? null)}`);
  const character = readCharacter(obj(json, 'character', ''));
  const m = obj(json, 'motion', '');
  const at = 'motion.';
  const frames = num(m, 'frames', at);
  if (!Number.isInteger(frames) || frames < 1) throw new Error(`motion.frames must be a positive integer, got ${frames}`);
  const bodies = numbers(m, 'bodies', at);
  bodies.forEach((b, i) => {
    if (!Number.isInteger(b) || b < 0 || b >= character.nv) throw new Error(`motion.bodies[${i}] = ${b} is not a body (nv = ${character.nv})`);
  });
  const f64 = (o: Obj, key: string, where: string) => Float64Array.from(numbers(o, key, where));
  const met = obj(m, 'metrics', at);
  const metrics: FrameMetrics = {
    penetration: f64(met, 'penetration', 'motion.metrics.'),
    selfPenetration: f64(met, 'selfPenetration', 'motion.metrics.'),
    forceResidualPct: f64(met, 'forceResidualPct', 'motion.metrics.'),
    momentResidual: f64(met, 'momentResidual', 'motion.metrics.'),
    torqueCost: f64(met, 'torqueCost', 'motion.metrics.'),
  };
  // Measured since 2026-12-18; older files play without them.
  for (const key of ['contactLimbPenetration', 'torqueRatio', 'torqueWorstJoint'] as const) {
    if (key in met) metrics[key] = f64(met, key, 'motion.metrics.');
  }
  const motion: Motion = {
    frames,
    t: f64(m, 't', at),
    q: f64(m, 'q', at),
    bodyPoses: expandBodyPoses(numbers(m, 'bodyPoses', at), bodies, frames, character.nv),
    com: f64(m, 'com', at),
    contactPositions: f64(m, 'contactPositions', at),
    contactForces: f64(m, 'contactForces', at),
    contactActive: Uint8Array.from(numbers(m, 'contactActive', at)),
    friction: f64(m, 'friction', at),
    contactNormals: f64(m, 'contactNormals', at),
    metrics,
  };
  checkMotion(motion, character);
  const s = obj(json, 'scene', '');
  const positions = f64(s, 'positions', 'scene.'), indices = numbers(s, 'indices', 'scene.');
  if (positions.length % 3 !== 0) throw new Error(`scene.positions has ${positions.length} values, not a multiple of 3`);
  const vertices = positions.length / 3;
  if (indices.length % 3 !== 0) throw new Error(`scene.indices has ${indices.length} values, not a multiple of 3`);
  indices.forEach((v, i) => {
    if (!Number.isInteger(v) || v < 0 || v >= vertices) throw new Error(`scene.indices[${i}] = ${v} is not a vertex (${vertices} vertices)`);
  });
  const groundZ = s.groundZ;
  if (groundZ !== null && groundZ !== undefined && !(typeof groundZ === 'number' && Number.isFinite(groundZ))) {
    throw new Error('scene.groundZ must be a number (m) or null');
  }
  return {
    scenario: typeof json.scenario === 'string' ? json.scenario : '',
    character,
    motion,
    scene: { positions, indices: Uint32Array.from(indices), groundZ: (groundZ as number | null | undefined) ?? null },
  };
}
