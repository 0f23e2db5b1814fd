/**
 * The serialisable project: what the user edits and what is saved (`.poise.json`, autosave).
 *
 * Frames and units: positions are in the planner world frame (z-up, x forward, y left, metres);
 * times in seconds; masses in kilograms; angles (inside `q`) in radians, lengths in metres, in the
 * planner's joint order (see `CharacterInfo.jointNames`).
 *
 * The project is plain JSON data, treated as immutable: every edit makes a new object (see
 * `Store` and `commands.ts`), so old versions can be kept for undo without copying.
 */

/** A limb that can make contact. Same strings as `ContactPointInfo.limb` in `planner/motion.ts`. */
export type Limb = 'left_foot' | 'right_foot' | 'left_hand' | 'right_hand';

/** Every limb, in the order chips are shown: LF, RF, LH, RH. */
export const LIMBS: readonly Limb[] = ['left_foot', 'right_foot', 'left_hand', 'right_hand'];

/** Short chip labels and long names of the limbs. */
export const LIMB_SHORT: Record<Limb, string> = { left_foot: 'LF', right_foot: 'RF', left_hand: 'LH', right_hand: 'RH' };
export const LIMB_NAME: Record<Limb, string> = {
  left_foot: 'left foot', right_foot: 'right foot', left_hand: 'left hand', right_hand: 'right hand',
};

/** One limb's contact in a key pose. */
export interface KeyContact {
  limb: Limb;
  /** Whether the limb is in contact (supports the body) in this key pose. */
  active: boolean;
  /**
   * Where the contact patch's centre should be (planner world frame, m). Absent: wherever the
   * key pose's configuration puts the end-effector.
   */
  position?: [number, number, number];
  /**
   * True when the scenario does not state this contact and `active` is what the planner's contact
   * detection found (the planner detects it again when planning). Editing the contact makes it
   * stated (the flag goes).
   */
  detected?: boolean;
}

/** A key pose: a configuration of the character with its contacts, and the time to the next one. */
export interface KeyPose {
  /** Unique within the project, stable across edits (e.g. "k3"). */
  id: string;
  /**
   * Configuration, one value per degree of freedom (length `nv` of the character; rad for
   * revolute joints, m for prismatic ones, floating base first: x, y, z, then three rotations).
   * Empty (`[]`) means the character's rest configuration. All non-empty `q` of a project have
   * the same length.
   */
  q: number[];
  /** At most one entry per limb; a limb without an entry is not in contact. */
  contacts: KeyContact[];
  /**
   * Duration (s, > 0) of the segment from this key pose to the next one. The last key pose's
   * duration is kept (it is used again if a pose is added after it) but does not count.
   */
  duration: number;
}

/** Extra mass the character carries (a suitcase, a beam). */
export interface ProjectPayload {
  /** Display name, e.g. "suitcase". */
  name: string;
  /** Name of the body (joint) that carries it, as in `CharacterInfo.jointNames`. */
  body: string;
  /** Mass (kg, > 0). */
  mass: number;
  /** Centre of mass of the payload in that body's frame (m). */
  offset: [number, number, number];
}

/** How the key poses are passed in phase 1 (the planner's `KeyVelocities`). */
export type KeyVelocities = 'free_limbs' | 'zero';

/**
 * Planner settings of the project, each over the scenario's own: a field that is absent leaves
 * the scenario's value (its file's `params`, else the planner's default). Ranges are checked by
 * `validateProject` and by the settings panel (`SETTING_RANGES`).
 */
export interface ProjectSettings {
  /** Coulomb friction coefficient μ of every contact (dimensionless). Planner default 0.8. */
  friction?: number;
  /**
   * Velocities at the key poses in phase 1: `free_limbs`, limbs that touch nothing keep moving
   * through a key pose (Poise's default, natural); `zero`, everything stops there (the paper's).
   */
  keyVelocities?: KeyVelocities;
  /** Most phase-3 iterations (a whole number). Planner default 300. */
  iterations?: number;
  /** Wall-clock budget of one plan (s); the optimisers stop at it and keep their best. Default 120. */
  timeBudget?: number;
  /** Seed of the planner's random choices (a whole number): the same seed plans the same motion. Default 1. */
  seed?: number;
}

/** The range of each numeric setting: [lowest, highest, unit, whole number]. */
export const SETTING_RANGES = {
  friction: [0.05, 2, '', false],
  iterations: [1, 5000, '', true],
  timeBudget: [0.5, 600, 's', false],
  seed: [0, 2 ** 32 - 1, '', true],
} as const satisfies Record<string, readonly [number, number, string, boolean]>;

/** The numeric settings. */
export type NumericSetting = keyof typeof SETTING_RANGES;

/**
 * A scenario made from the user's own files (an imported character, clip, pose file or scene):
 * `scenario` is a poise-scenario file (planner-wasm/core/src/scenario.rs) whose paths either start
 * with `user:` and name an entry of `files`, or are relative to `public/scenarios/` (the built-in
 * assets). The files travel inside the project (base64), so a saved or autosaved project opens
 * anywhere.
 */
export interface CustomScenario {
  /** What the user sees in the scenario picker, e.g. "Imported: 131_02.bvh". */
  title: string;
  /** The scenario file's JSON object. */
  scenario: Record<string, unknown>;
  /** File name (without the `user:` prefix) → its bytes as base64. */
  files: Record<string, string>;
}

/** The scenario id of a project whose scenario is its own (`Project.custom`). */
export const CUSTOM_SCENARIO = 'custom';
/** Largest total size of a custom scenario's files (bytes, before base64). */
export const MAX_CUSTOM_BYTES = 48 << 20;

/** The project file, version 2. */
export interface Project {
  format: 'poise-project';
  version: 2;
  /** Scenario id (see `scenarios.ts`), or `CUSTOM_SCENARIO` with `custom`: the scene the character moves in. */
  scenario: string;
  /** The user's own scenario, when `scenario` is `CUSTOM_SCENARIO`. */
  custom?: CustomScenario;
  /** Key poses in time order; at least one. */
  keyPoses: KeyPose[];
  payloads: ProjectPayload[];
  settings: ProjectSettings;
}

export const PROJECT_FORMAT = 'poise-project';
export const PROJECT_VERSION = 2;
/** Every setting the scenario's. */
export const DEFAULT_SETTINGS: ProjectSettings = {};

/** A fresh project: the given scenario, one key pose at rest standing on both feet. */
export function newProject(scenario: string): Project {
  return {
    format: PROJECT_FORMAT,
    version: PROJECT_VERSION,
    scenario,
    keyPoses: [{ id: 'k1', q: [], contacts: standingContacts(), duration: 1 }],
    payloads: [],
    settings: { ...DEFAULT_SETTINGS },
  };
}

/** Both feet active, hands free. */
export function standingContacts(): KeyContact[] {
  return [{ limb: 'left_foot', active: true }, { limb: 'right_foot', active: true }];
}

/** The total duration (s) of the key-pose timeline: every segment but the last pose's. */
export function timelineDuration(p: Project): number {
  let d = 0;
  for (let i = 0; i + 1 < p.keyPoses.length; i++) d += p.keyPoses[i].duration;
  return d;
}

/** A project id not yet used: "k" + the smallest integer above every numeric suffix in use. */
export function freshKeyPoseId(p: Project): string {
  let max = 0;
  for (const k of p.keyPoses) {
    const m = /^k(\d+)$/.exec(k.id);
    if (m) max = Math.max(max, Number(m[1]));
  }
  return `k${max + 1}`;
}

/** Whether a limb is in contact in a key pose. */
export function isContactActive(k: KeyPose, limb: Limb): boolean {
  return k.contacts.some((c) => c.limb === limb && c.active);
}

/** A validation failure: `path` names the field (e.g. `keyPoses[1].duration`). */
export class ProjectError extends Error {
  constructor(readonly path: string, readonly problem: string) {
    super(path ? `${path} ${problem}` : problem);
    this.name = 'ProjectError';
  }
}

import { migrateScenario } from './scenarios';

type Json = unknown;
const isObj = (v: Json): v is Record<string, Json> => typeof v === 'object' && v !== null && !Array.isArray(v);
const isNum = (v: Json): v is number => typeof v === 'number' && Number.isFinite(v);

function num(v: Json, path: string, lo: number, hi: number, unit: string): number {
  if (!isNum(v)) throw new ProjectError(path, `must be a number${unit ? ` (${unit})` : ''}, got ${describe(v)}`);
  if (v < lo || v > hi) throw new ProjectError(path, `must be between ${lo} and ${hi}${unit ? ` ${unit}` : ''}, got ${v}`);
  return v;
}

function vec3(v: Json, path: string): [number, number, number] {
  if (!Array.isArray(v) || v.length !== 3) throw new ProjectError(path, `must be [x, y, z] (m), got ${describe(v)}`);
  return [num(v[0], `${path}[0]`, -1e4, 1e4, 'm'), num(v[1], `${path}[1]`, -1e4, 1e4, 'm'), num(v[2], `${path}[2]`, -1e4, 1e4, 'm')];
}

function str(v: Json, path: string): string {
  if (typeof v !== 'string' || v.length === 0) throw new ProjectError(path, `must be a non-empty string, got ${describe(v)}`);
  return v;
}

function describe(v: Json): string {
  if (v === undefined) return 'nothing';
  if (Array.isArray(v)) return `an array of ${v.length}`;
  if (isObj(v)) return 'an object';
  const s = JSON.stringify(v);
  return s.length > 40 ? `${s.slice(0, 40)}…` : s;
}

/** One migration step: a project object of version n in, the same project in version n + 1 out. */
export type ProjectMigration = (p: Record<string, Json>) => Record<string, Json>;

/**
 * The steps from each earlier project version to the next: `PROJECT_MIGRATIONS[n]` turns a
 * version-n file into version n + 1. When the format changes, bump `PROJECT_VERSION` and add the
 * step from the version before it here (its test goes beside the others in `Project.test.ts`).
 * Files and autosaves are migrated when they are read.
 *
 * 1 → 2: version 1's `settings` (`frameRate`, `friction`) were saved but never reached the
 * planner, which planned with the scenario's own; they go, so a version-1 project plans as it did.
 */
export const PROJECT_MIGRATIONS: Readonly<Record<number, ProjectMigration>> = {
  1: (p) => ({ ...p, version: 2, settings: {} }),
};

/**
 * Brings a parsed project file to version `current` by applying `migrations` in turn. Throws a
 * `ProjectError` for a missing or invalid version, a version newer than this app's, or a gap in
 * the steps.
 */
export function migrateProject(
  v: Json, migrations: Readonly<Record<number, ProjectMigration>> = PROJECT_MIGRATIONS, current: number = PROJECT_VERSION,
): Json {
  if (!isObj(v) || v.format !== PROJECT_FORMAT) return v; // validateProject names what is wrong
  let p: Record<string, Json> = v;
  const from = p.version;
  if (typeof from !== 'number' || !Number.isInteger(from) || from < 1) {
    throw new ProjectError('version', `must be a whole number from 1 to ${current}, got ${describe(from)}`);
  }
  if (from > current) {
    throw new ProjectError('version', `is ${from}: the file was written by a newer Poise (this app reads versions 1 to ${current})`);
  }
  for (let n = from; n < current; n++) {
    const step = migrations[n];
    if (!step) throw new ProjectError('version', `is ${from}, and this app cannot migrate version ${n} files`);
    p = step(p);
    if (p.version !== n + 1) throw new ProjectError('version', `migration from version ${n} did not give version ${n + 1}`);
  }
  return p;
}

/**
 * Checks parsed JSON against the format and returns a clean copy (unknown fields dropped). A file
 * of an earlier version is migrated first (`migrateProject`).
 * Throws a `ProjectError` naming the first wrong field. `knownScenarios`, when given, must
 * contain the project's scenario; a legacy id (`LEGACY_SCENARIOS`) becomes its replacement.
 */
export function validateProject(json: Json, knownScenarios?: readonly string[]): Project {
  const v = migrateProject(json);
  if (!isObj(v)) throw new ProjectError('', `a project must be a JSON object, got ${describe(v)}`);
  if (v.format !== PROJECT_FORMAT) throw new ProjectError('format', `must be "${PROJECT_FORMAT}", got ${describe(v.format)}`);
  if (v.version !== PROJECT_VERSION) {
    throw new ProjectError('version', `must be ${PROJECT_VERSION} (this app reads version ${PROJECT_VERSION}), got ${describe(v.version)}`);
  }
  let scenario = str(v.scenario, 'scenario');
  if (knownScenarios) scenario = migrateScenario(scenario, knownScenarios);
  let custom: CustomScenario | undefined;
  if (scenario === CUSTOM_SCENARIO) custom = validateCustom(v.custom);
  else if (knownScenarios && !knownScenarios.includes(scenario)) {
    throw new ProjectError('scenario', `must be one of ${knownScenarios.map((s) => `"${s}"`).join(', ')}, got "${scenario}"`);
  }
  if (!Array.isArray(v.keyPoses)) throw new ProjectError('keyPoses', `must be an array, got ${describe(v.keyPoses)}`);
  if (v.keyPoses.length === 0) throw new ProjectError('keyPoses', 'must hold at least one key pose');
  const ids = new Set<string>();
  let nv = -1;
  const keyPoses = v.keyPoses.map((k, i): KeyPose => {
    const at = `keyPoses[${i}]`;
    if (!isObj(k)) throw new ProjectError(at, `must be an object, got ${describe(k)}`);
    const id = str(k.id, `${at}.id`);
    if (ids.has(id)) throw new ProjectError(`${at}.id`, `"${id}" is used twice`);
    ids.add(id);
    if (!Array.isArray(k.q)) throw new ProjectError(`${at}.q`, `must be an array of numbers, got ${describe(k.q)}`);
    const q = k.q.map((x, j) => num(x, `${at}.q[${j}]`, -1e4, 1e4, ''));
    if (q.length > 0) {
      if (nv >= 0 && q.length !== nv) throw new ProjectError(`${at}.q`, `has ${q.length} values but an earlier key pose has ${nv}`);
      nv = q.length;
    }
    if (!Array.isArray(k.contacts)) throw new ProjectError(`${at}.contacts`, `must be an array, got ${describe(k.contacts)}`);
    const limbs = new Set<Limb>();
    const contacts = k.contacts.map((c, j): KeyContact => {
      const cat = `${at}.contacts[${j}]`;
      if (!isObj(c)) throw new ProjectError(cat, `must be an object, got ${describe(c)}`);
      if (!LIMBS.includes(c.limb as Limb)) {
        throw new ProjectError(`${cat}.limb`, `must be one of ${LIMBS.join(', ')}, got ${describe(c.limb)}`);
      }
      const limb = c.limb as Limb;
      if (limbs.has(limb)) throw new ProjectError(`${cat}.limb`, `${limb} appears twice in this key pose`);
      limbs.add(limb);
      if (typeof c.active !== 'boolean') throw new ProjectError(`${cat}.active`, `must be true or false, got ${describe(c.active)}`);
      const out: KeyContact = { limb, active: c.active };
      if (c.position !== undefined) out.position = vec3(c.position, `${cat}.position`);
      if (c.detected !== undefined) {
        if (typeof c.detected !== 'boolean') throw new ProjectError(`${cat}.detected`, `must be true or false, got ${describe(c.detected)}`);
        if (c.detected) out.detected = true;
      }
      return out;
    });
    const duration = num(k.duration, `${at}.duration`, 1e-3, 3600, 's');
    return { id, q, contacts, duration };
  });
  if (!Array.isArray(v.payloads)) throw new ProjectError('payloads', `must be an array, got ${describe(v.payloads)}`);
  const payloads = v.payloads.map((p, i): ProjectPayload => {
    const at = `payloads[${i}]`;
    if (!isObj(p)) throw new ProjectError(at, `must be an object, got ${describe(p)}`);
    return {
      name: str(p.name, `${at}.name`),
      body: str(p.body, `${at}.body`),
      mass: num(p.mass, `${at}.mass`, 1e-6, 1e4, 'kg'),
      offset: vec3(p.offset, `${at}.offset`),
    };
  });
  const settings = validateSettings(v.settings);
  return {
    format: PROJECT_FORMAT, version: PROJECT_VERSION, scenario, ...(custom ? { custom } : {}), keyPoses, payloads, settings,
  };
}

/** A numeric setting's value, or the problem with it (the message `validateProject` gives). */
export function checkSetting(key: NumericSetting, v: Json): { value: number } | { problem: string } {
  const [lo, hi, unit, whole] = SETTING_RANGES[key];
  const u = unit ? ` ${unit}` : '';
  if (!isNum(v)) return { problem: `must be a number${unit ? ` (${unit})` : ''}, got ${describe(v)}` };
  if (whole && !Number.isInteger(v)) return { problem: `must be a whole number, got ${v}` };
  if (v < lo || v > hi) return { problem: `must be between ${lo} and ${hi}${u}, got ${v}` };
  return { value: v };
}

function validateSettings(v: Json): ProjectSettings {
  if (!isObj(v)) throw new ProjectError('settings', `must be an object, got ${describe(v)}`);
  const out: ProjectSettings = {};
  for (const key of Object.keys(SETTING_RANGES) as NumericSetting[]) {
    if (v[key] === undefined) continue;
    const c = checkSetting(key, v[key]);
    if ('problem' in c) throw new ProjectError(`settings.${key}`, c.problem);
    out[key] = c.value;
  }
  if (v.keyVelocities !== undefined) {
    if (v.keyVelocities !== 'free_limbs' && v.keyVelocities !== 'zero') {
      throw new ProjectError('settings.keyVelocities', `must be "free_limbs" or "zero", got ${describe(v.keyVelocities)}`);
    }
    out.keyVelocities = v.keyVelocities;
  }
  return out;
}

function validateCustom(v: Json): CustomScenario {
  if (!isObj(v)) throw new ProjectError('custom', `must describe the imported scenario (scenario is "${CUSTOM_SCENARIO}"), got ${describe(v)}`);
  const title = str(v.title, 'custom.title');
  if (!isObj(v.scenario) || v.scenario.format !== 'poise-scenario') {
    throw new ProjectError('custom.scenario', `must be a poise-scenario object, got ${describe(v.scenario)}`);
  }
  if (!isObj(v.files)) throw new ProjectError('custom.files', `must be an object of base64 strings, got ${describe(v.files)}`);
  let bytes = 0;
  const files: Record<string, string> = {};
  for (const [name, b64] of Object.entries(v.files)) {
    if (typeof b64 !== 'string' || !/^[A-Za-z0-9+/]*={0,2}$/.test(b64)) {
      throw new ProjectError(`custom.files["${name}"]`, 'must be a base64 string');
    }
    bytes += Math.floor(b64.length * 3 / 4);
    files[name] = b64;
  }
  if (bytes > MAX_CUSTOM_BYTES) {
    throw new ProjectError('custom.files', `hold ${(bytes / 2 ** 20).toFixed(1)} MiB, more than ${MAX_CUSTOM_BYTES / 2 ** 20} MiB`);
  }
  return { title, scenario: structuredClone(v.scenario), files };
}

/** The project as file text (pretty JSON, stable field order). */
export function serialiseProject(p: Project): string {
  return `${JSON.stringify(p, null, 2)}\n`;
}

/** Parses and validates file text; a JSON syntax error becomes a `ProjectError` too. */
export function parseProject(text: string, knownScenarios?: readonly string[]): Project {
  let json: unknown;
  try {
    json = JSON.parse(text);
  } catch (e) {
    throw new ProjectError('', `is not valid JSON (${e instanceof Error ? e.message : String(e)})`);
  }
  return validateProject(json, knownScenarios);
}
