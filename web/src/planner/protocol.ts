/**
 * Messages between the page and the planner worker. Every request carries an `id`; the worker
 * answers each with exactly one `Reply` of the same id. Values are structured-cloned copies: the
 * page never sees a view into wasm memory (see ARCHITECTURE.md, "The JS boundary").
 */
import type { Project } from '../state/Project';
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

/**
 * `hello`: load the module, reply `PlannerInfo`.
 * `plan`: plan a motion through the project's key poses, reply `PlanResult`.
 */
export type Request =
  | { id: number; kind: 'hello' }
  | { id: number; kind: 'plan'; project: Project };

/**
 * The reply to `plan`: the character (with payloads) and the motion after each planner phase
 * (planner world frame, SI units; see `motion.ts`). `final` is the result; the other two are
 * the phase snapshots the player can show as ghosts.
 */
export interface PlanResult {
  character: CharacterInfo;
  motions: { initial: Motion; collisionFree: Motion; final: Motion };
}

export type Reply =
  | { id: number; ok: true; value: unknown }
  | { id: number; ok: false; error: string };
