/**
 * The page's handle on the planner worker: a promise per request, and a restart when the worker
 * dies (a wasm trap kills it) so the app keeps running.
 */
import type { Project } from '../state/Project';
import type { PlannerInfo, PlanResult, Reply, Request } from './protocol';

type Pending = { resolve: (v: unknown) => void; reject: (e: Error) => void };
type RequestBody = Request extends infer R ? (R extends { id: number } ? Omit<R, 'id'> : never) : never;

export class PlannerClient {
  private worker: Worker;
  private nextId = 1;
  private pending = new Map<number, Pending>();

  constructor() {
    this.worker = this.spawn();
  }

  private spawn(): Worker {
    const w = new Worker(new URL('./worker.ts', import.meta.url), { type: 'module', name: 'poise-planner' });
    w.onmessage = (ev: MessageEvent<Reply>) => {
      const p = this.pending.get(ev.data.id);
      if (!p) return;
      this.pending.delete(ev.data.id);
      if (ev.data.ok) p.resolve(ev.data.value);
      else p.reject(new Error(ev.data.error));
    };
    w.onerror = (ev) => {
      ev.preventDefault();
      this.failAll(`the planner worker stopped: ${ev.message || 'unknown error'}`);
      this.worker.terminate();
      this.worker = this.spawn();
    };
    return w;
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

  /** Plans a motion through the project's key poses (only when `PlannerInfo.requests` has `plan`). */
  plan(project: Project): Promise<PlanResult> {
    return this.call<PlanResult>({ kind: 'plan', project });
  }

  /**
   * Stops whatever the worker computes: a wasm computation cannot be interrupted, so the worker
   * is terminated and a new one started. Pending requests reject with "cancelled".
   */
  cancel() {
    this.failAll('cancelled');
    this.worker.terminate();
    this.worker = this.spawn();
  }

  dispose() {
    this.failAll('the planner was closed');
    this.worker.terminate();
  }
}
