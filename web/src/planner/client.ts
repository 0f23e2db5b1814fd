/**
 * The page's handle on the planner worker: a promise per request, progress of a running plan
 * (`onProgress`), and a restart when the worker dies or reports that the module panicked (a reply
 * with `crashed`), so the app keeps running: the request that crashed rejects with the panic's
 * message, the others with the same. After any restart the new worker has no session:
 * `onRestart` tells the page, which loads the project's scenario again.
 */
import type { Project, ProjectSettings } from '../state/Project';
import type {
  CheckReport, CustomLoad, DragReply, DragTarget, ExportFile, ExportFormat, LoadedScenario, PlannerInfo, PlanResult, Progress,
  Request, SessionKeyPose, PoseMotion, Vec3, WorkerMessage,
} from './protocol';
import { isProgress } from './protocol';

type Pending = { resolve: (v: unknown) => void; reject: (e: Error) => void };
type RequestBody = Request extends infer R ? (R extends { id: number } ? Omit<R, 'id'> : never) : never;

export class PlannerClient {
  private worker: Worker;
  private nextId = 1;
  private pending = new Map<number, Pending>();
  /** Called with every progress message of a running plan. */
  onProgress: ((p: Progress) => void) | null = null;
  /** Called after a new worker replaced a terminated or crashed one (it has no scenario loaded). */
  onRestart: (() => void) | null = null;

  constructor() {
    this.worker = this.spawn();
  }

  private spawn(): Worker {
    const w = new Worker(new URL('./worker.ts', import.meta.url), { type: 'module', name: 'poise-planner' });
    w.onmessage = (ev: MessageEvent<WorkerMessage>) => {
      const m = ev.data;
      if (isProgress(m)) {
        if (this.pending.has(m.id)) this.onProgress?.(m);
        return;
      }
      const p = this.pending.get(m.id);
      if (m.ok) {
        this.pending.delete(m.id);
        p?.resolve(m.value);
      } else if (m.crashed) {
        this.restart(m.error);
      } else {
        this.pending.delete(m.id);
        p?.reject(new Error(m.error));
      }
    };
    w.onerror = (ev) => {
      ev.preventDefault();
      this.restart(`the planner worker stopped: ${ev.message || 'unknown error'}`);
    };
    return w;
  }

  /** Rejects every pending request with `message` and replaces the worker. */
  private restart(message: string) {
    this.failAll(message);
    this.worker.terminate();
    this.worker = this.spawn();
    this.onRestart?.();
  }

  private failAll(message: string) {
    for (const p of this.pending.values()) p.reject(new Error(message));
    this.pending.clear();
  }

  private call<T>(body: RequestBody): Promise<T> {
    const id = this.nextId++;
    return new Promise<T>((resolve, reject) => {
      this.pending.set(id, { resolve: resolve as (v: unknown) => void, reject });
      this.worker.postMessage({ ...body, id });
    });
  }

  /** Loads the wasm module (if not yet loaded) and reports which build runs. */
  hello(): Promise<PlannerInfo> {
    return this.call<PlannerInfo>({ kind: 'hello' });
  }

  /** Makes the scenario at `url` (its JSON file), or a custom one, the worker's session `scenario`. */
  load(scenario: string, url: string, custom?: CustomLoad): Promise<LoadedScenario> {
    return this.call<LoadedScenario>({ kind: 'load', scenario, url, ...(custom ? { custom } : {}) });
  }

  /** A key pose of the loaded scenario as a one-frame motion, its static balance under the project's `settings` (friction). */
  pose(index: number, pose: SessionKeyPose, settings: ProjectSettings): Promise<PoseMotion> {
    return this.call<PoseMotion>({ kind: 'pose', index, pose, settings });
  }

  /**
   * Drags `limb`'s contact patch of a key pose to `target` (planner world, m), the other contacts
   * held where they are in `hold` (a configuration, nv; default: `pose`'s); balance as `pose`.
   */
  drag(index: number, pose: SessionKeyPose, limb: DragTarget, target: Vec3, settings: ProjectSettings, hold?: number[]): Promise<DragReply> {
    return this.call<DragReply>({ kind: 'drag', index, pose, limb, target, settings, hold });
  }

  /**
   * Plans a motion through the project's key poses in session `session` (only when
   * `PlannerInfo.requests` has `plan`); `params` override the scenario's planner parameters (see `Request`).
   */
  plan(session: string, project: Project, params?: Record<string, unknown>): Promise<PlanResult> {
    return this.call<PlanResult>({ kind: 'plan', session, project, ...(params ? { params } : {}) });
  }

  /**
   * Asks the running plan to stop (threaded build only): its `plan` promise then resolves with
   * the best result so far, flagged `cancelled`. Resolves whether a plan was running.
   */
  stopPlan(): Promise<{ cancelled: boolean }> {
    return this.call<{ cancelled: boolean }>({ kind: 'cancel' });
  }

  /** A file of the last plan. */
  exportFile(format: ExportFormat): Promise<ExportFile> {
    return this.call<ExportFile>({ kind: 'export', format });
  }

  /**
   * Stops whatever the worker computes when it cannot be asked to (the single-threaded build is
   * inside wasm while it plans): the worker is terminated and a new one started. Pending requests
   * reject with "cancelled"; `onRestart` runs.
   */
  cancel() {
    this.restart('cancelled');
  }

  /**
   * Validates a file the user brings with the planner's readers (the messages of `poise check`):
   * `name` decides the kind by its extension. Resolves with the report whether the file is good or
   * not; `bytes` is copied to the worker.
   */
  checkFile(name: string, bytes: Uint8Array): Promise<CheckReport> {
    return this.call<CheckReport>({ kind: 'check', name, bytes });
  }

  /** Test hook: makes the module panic (on a rayon thread with `onPool`); rejects with the crash. */
  debugPanic(message: string, onPool = false): Promise<null> {
    return this.call<null>({ kind: 'debugPanic', message, onPool });
  }

  dispose() {
    this.failAll('the planner was closed');
    this.worker.terminate();
  }
}
