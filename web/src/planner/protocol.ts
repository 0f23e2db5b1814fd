/**
 * Messages between the page and the planner worker. Every request carries an `id`; the worker
 * answers each with exactly one `Reply` of the same id. While a `plan` runs the worker also posts
 * `Progress` messages carrying the plan request's id (not replies: a request may get many).
 * Values are structured-cloned copies: the page never sees a view into wasm memory (see
 * ARCHITECTURE.md, "The JS boundary").
 */
import type { KeyContact, Limb, Project, ProjectSettings } from '../state/Project';
import type { CharacterInfo, Motion } from './motion';

/** Which WebAssembly build the worker runs. */
export type BuildKind = 'threads' | 'single';

/** What the worker reports once its module is loaded. */
export interface PlannerInfo {
  /** The build that runs: `threads` (rayon on web workers) or `single`. */
  build: BuildKind;
  /** Threads the planner computes with (the rayon pool size, 1 for `single`). */
  threads: number;
  /** The wasm module's own version string, read from inside the module. */
  version: string;
  /** Whether the worker is cross-origin isolated (the precondition of `threads`). */
  isolated: boolean;
  /** Why the threaded build is not used, when it is not. */
  fallbackReason?: string;
  /** The request kinds this worker answers (a build without the planner answers only `hello`). */
  requests: RequestKind[];
}

/** The request kinds a worker may answer; `PlannerInfo.requests` says which this one does. */
export type RequestKind = Request['kind'];

/** The files `export` can make of the last plan (`motion`: motion.json, playable without the planner). */
export type ExportFormat = 'glb' | 'bvh' | 'json' | 'urdf' | 'csv' | 'motion';

/**
 * `hello`: load the module, reply `PlannerInfo`.
 * `load`: fetch the scenario file at `url` and the files it names (relative to it), make it the
 *   worker's session, reply `LoadedScenario`. With `custom`, the scenario is `custom.json` and its
 *   `user:` files come from `custom.files`; its other paths are fetched relative to `url`.
 *   `scenario` is the session's key (a scenario id, or `custom:<hash>`). A load that fails keeps
 *   the previous session.
 * `pose`: one key pose of the loaded scenario's character as a one-frame `Motion` (`index`: the
 *   scenario's key pose to take `q` from when `pose.q` is empty).
 * `plan`: plan a motion through the project's key poses in the loaded session (`session` must be
 *   the loaded one's key), reply `PlanResult`; `Progress` messages come meanwhile.
 *   `params`: planner parameters over the scenario's (a partial `PlanParams` of
 *   planner-wasm/core/src/planner/params.rs, e.g. `{time_budget_s: 1}`); absent: the scenario's.
 * `cancel`: (threaded build) ask the running plan to stop; it returns its best so far within
 *   about 100 ms and its `plan` reply says `cancelled`. Replies whether a plan was running.
 *   The single-threaded worker is inside wasm while it plans and cannot read this message: the
 *   page terminates it instead (`PlannerClient.terminate`).
 * `export`: a file of the last plan, reply `ExportFile`.
 * `drag`: move `limb`'s contact patch of a key pose (or the body's root) to `target` (planner
 *   world, m) with the pose's other active contacts held (an active dragged contact snaps onto the surface under it), reply
 *   `DragReply`. `index`, `pose` as for `pose`; `hold` (nv, optional): the configuration whose
 *   contacts are held, the pose as the drag began (each step starts from the last one's `q`).
 * `pose` and `drag` are answered at once while a plan runs (threaded build): editing
 * goes on while the planner works.
 * `check`: validate a file the user brings (`name` decides its kind by the extension, `bytes` its
 *   content) with the planner's own readers, reply `CheckReport` (the messages of `poise check`).
 * `debugPanic`: (test hook) make the module panic with `message`, on a rayon thread when `onPool`
 *   and the build has threads; the reply is the crash (`crashed: true`).
 */
export type Request =
  | { id: number; kind: 'hello' }
  | { id: number; kind: 'load'; scenario: string; url: string; custom?: CustomLoad }
  | { id: number; kind: 'pose'; index: number; pose: SessionKeyPose; settings: ProjectSettings }
  | { id: number; kind: 'plan'; session: string; project: Project; params?: Record<string, unknown> }
  | { id: number; kind: 'cancel' }
  | { id: number; kind: 'export'; format: ExportFormat }
  | { id: number; kind: 'drag'; index: number; pose: SessionKeyPose; limb: DragTarget; target: Vec3; settings: ProjectSettings; hold?: number[] }
  | { id: number; kind: 'check'; name: string; bytes: Uint8Array }
  | { id: number; kind: 'debugPanic'; message: string; onPool: boolean };

/** What a drag moves: a limb's contact patch, or the body (the pelvis, the root of the skeleton). */
export type DragTarget = Limb | 'body';

/** A point or vector in the planner world frame (z-up; m, N or N·m as the field says). */
export type Vec3 = [number, number, number];

/**
 * Why a pose is or is not statically balanced (`poise_core::planner::static_balance::Verdict`):
 * `com_outside_support` (ground contacts only), `leaves_cone` / `would_pull` (naming the limb),
 * `cannot_hold_moment` (contacts on a point or line), `no_contact`.
 */
export type Verdict =
  | { kind: 'balanced' } | { kind: 'no_contact' } | { kind: 'com_outside_support' } | { kind: 'cannot_hold_moment' }
  | { kind: 'leaves_cone'; limb: Limb } | { kind: 'would_pull'; limb: Limb };

/** The static balance of a pose (planner world frame; m, N, N·m). */
export interface StaticBalance {
  balanced: boolean;
  verdict: Verdict;
  /** One plain sentence, e.g. "Not balanced: the centre of mass is 6 cm outside the support polygon." */
  explanation: string;
  /** Body weight m|g| (N). */
  weight_n: number;
  com: Vec3;
  /** Convex hull of the contact points (ground contacts only; otherwise empty). */
  support_polygon: Vec3[];
  /** Signed distance (m) of the centre of mass's ground projection from the polygon's edge, + inside. */
  com_margin_m: number | null;
  /** Each active contact point with the force the surface exerts on the character; `grip`: the
   * limb grips (its force may pull, no friction cone). */
  points: { limb: Limb; position: Vec3; normal: Vec3; force: Vec3; grip: boolean }[];
  force_residual: Vec3;
  moment_residual: Vec3;
  /** |force residual| as % of the weight. */
  residual_pct_weight: number;
}

/** A key pose as a one-frame motion (the reply to `pose`), with its static balance. */
export type PoseMotion = Motion & { balance: StaticBalance };

/** The reply to `drag`. */
export interface DragReply {
  /** The new configuration of the key pose. */
  q: number[];
  /** Whether the dragged patch and the held contacts are within 1 mm of their goals. */
  reached: boolean;
  max_point_error_m: number;
  /** The surface point the dragged patch snapped to, if it did. */
  snapped_to: Vec3 | null;
  /** The dragged patch's centre after the drag. */
  patch_centre: Vec3;
  /** The new pose as a one-frame motion, with its static balance (whose forces it shows). */
  motion: PoseMotion;
}

/** A scenario of the user's own files (see `CustomScenario` in state/Project.ts). */
export interface CustomLoad {
  /** The scenario file's text. */
  json: string;
  /** File name (without `user:`) → bytes as base64. */
  files: Record<string, string>;
}

/** One problem of a checked file: the file, the place in it ("line 12", "joint 'knee' (line 40)"; empty for the whole file), what is wrong. */
export interface CheckProblem { source: string; location: string; message: string }

/**
 * The reply to `check` (wasm `checkFile`, planner-wasm/wasm/src/lib.rs): `ok` exactly when
 * `problems` is empty; `kind` the kind of input the name says; `summary` one line on what a valid
 * file holds. Each reader stops at its first problem, so there is at most one today.
 */
export interface CheckReport {
  ok: boolean;
  kind: 'urdf' | 'bvh' | 'rbprm' | 'gltf' | 'collada' | 'stl' | 'scenario' | 'unknown';
  summary: string;
  problems: CheckProblem[];
}

/** A key pose as the session reports it: the project's `KeyPose` without the id. */
export interface SessionKeyPose {
  q: number[];
  contacts: KeyContact[];
  /** Seconds to the next key pose (0 on the last). */
  duration: number;
}

/** The scene's triangles (planner world frame, z-up, m) and the floor height, if it has a floor. */
export interface SceneMesh {
  /** V × 3 vertex positions. */
  positions: Float64Array;
  /** T × 3 vertex indices. */
  indices: Uint32Array;
  /** Height (m) of a horizontal ground half-space, or null. */
  groundZ: number | null;
}

/** The reply to `load`. */
export interface LoadedScenario {
  scenario: string;
  character: CharacterInfo;
  /** How the character was built from its file ("LeftUpLeg -> left_thigh", the scale); may be empty. */
  report: string[];
  keyPoses: SessionKeyPose[];
  scene: SceneMesh;
  /** The first key pose as a one-frame motion. */
  pose: Motion;
  /** The scenario's `view_from`: the direction (planner frame) the camera first looks from, or null. */
  viewFrom: [number, number, number] | null;
  /** The scenario's `see_through`: draw its scene translucent at first (a character inside it shows). */
  seeThrough: boolean;
}

/** Summary figures of the final plan: the `metrics` object of result.json (SI units). */
export interface PlanMetrics {
  max_penetration_m: number;
  /** Deepest penetration of a hand or foot capsule in contact (left out of max_penetration_m); absent in older results. */
  max_contact_limb_penetration_m?: number;
  max_self_penetration_m: number;
  max_force_residual_pct_weight: number;
  rms_force_residual_pct_weight: number;
  max_moment_residual_nm: number;
  rms_moment_residual_nm: number;
  max_contact_slip_m: number;
  /**
   * The farthest a point of a contact a limb only touches at its key pose (a foot landing at the
   * last one) ends from its spot (m); absent in reports from before it was measured.
   */
  max_key_contact_miss_m?: number;
  friction_cone_violations: number;
  pull_violations: number;
  joint_limit_violations: number;
  /** The largest excess over a position limit (rad, or m for a prismatic joint); absent in older results. */
  max_joint_limit_excess?: number;
  torque_limit_violations: number;
  /** The largest |τ| / effort limit of any joint in any frame; absent in older results. */
  max_torque_ratio?: number;
  /** The joints over their torque limit, the most frames first; absent in older results. */
  torque_limit_by_joint?: { joint: string; frames: number; max_ratio: number }[];
  rms_torque_nm: number;
}

/** The parts of result.json the page reads (the whole object is kept for the export). */
export interface PlanReport {
  format: 'poise-result';
  scenario: string;
  frames: number;
  fps: number;
  threads: number;
  timings_ms: { phase1: number; phase2: number; phase3: number; metrics: number; total: number };
  /** The input repair before phase 1, and the planner's run from start to result (ms). */
  repair_ms?: number;
  wall_ms?: number;
  metrics: PlanMetrics;
  cancelled: boolean;
  /** Threaded build, a cancelled plan: ms from the worker's cancel to the planner's return. */
  cancel_to_return_ms?: number;
  diagnostics?: string[];
  /** Phase 3: the segments it optimised (a re-plan after an edit keeps the others as they were). */
  phase3?: {
    iterations: number; stop: string; reoptimised_segments?: number[]; start?: 'phase2' | 'previous_plan';
    /** The cost terms (and worst residual, slip, penetration) of the final iterate. */
    worst?: Record<string, number>;
  };
  [key: string]: unknown;
}

/**
 * The reply to `plan`: the character (with payloads) and the motion after each planner phase
 * (planner world frame, SI units; see `motion.ts`). `final` is the result; the other two are
 * the phase snapshots the player can show as ghosts.
 */
export interface PlanResult {
  character: CharacterInfo;
  motions: { initial: Motion; collisionFree: Motion; final: Motion };
  /** result.json, parsed. */
  report: PlanReport;
  /** The plan was cancelled: the motions are its best so far. */
  cancelled: boolean;
  /** Wall time of the plan in the worker (ms), from `start` to the finished result. */
  elapsedMs: number;
  /** Size of the module's linear memory after the plan (bytes; it only grows). */
  wasmMemoryBytes: number;
  /** Bytes the module's heap holds for the program after the plan (live allocations). */
  wasmHeapInUseBytes: number;
}

/** A file of the last plan (the reply to `export`). */
export interface ExportFile {
  /** Suggested file name, e.g. `poise-walk.glb`. */
  name: string;
  mime: string;
  bytes: Uint8Array;
}

/** The planner phases in order, as `Progress.phase` names them. */
export const PHASES = ['repair', 'phase1', 'phase2', 'phase3', 'metrics'] as const;
export type Phase = (typeof PHASES)[number];

/** Progress of a running plan (posted about every 50 ms; `id` is the plan request's). */
export interface Progress {
  kind: 'progress';
  id: number;
  phase: Phase;
  /** Fraction of the phase done, 0..1. */
  fraction: number;
  /** Iteration within the phase (optimiser iterations, or segments done). */
  iteration: number;
  /** Named cost terms at this point. */
  costs: Record<string, number>;
  /** Milliseconds since the plan started. */
  elapsedMs: number;
}

/**
 * The answer to a request. `crashed`: the module panicked (the message says where); the worker
 * cannot be trusted any more and the page replaces it (`PlannerClient.onRestart`).
 */
export type Reply =
  | { id: number; ok: true; value: unknown }
  | { id: number; ok: false; error: string; crashed?: true };

/** Everything the worker posts. */
export type WorkerMessage = Reply | Progress;

export const isProgress = (m: WorkerMessage): m is Progress => 'kind' in m && m.kind === 'progress';
