/**
 * Messages between the page and the planner worker. Every request carries an `id`; the worker
 * answers each with exactly one `Reply` of the same id. Values are structured-cloned copies: the
 * page never sees a view into wasm memory (see ARCHITECTURE.md, "The JS boundary").
 */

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
}

export type Request = { id: number; kind: 'hello' };

export type Reply =
  | { id: number; ok: true; value: unknown }
  | { id: number; ok: false; error: string };
