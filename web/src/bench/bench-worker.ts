/// <reference lib="webworker" />
/**
 * The benchmark worker: loads one of the two wasm builds (the same generated packages as the
 * app's planner worker, the threaded one with its rayon pool started the same way) and runs the
 * kernel and collision benchmarks of the module on the texts the page sends, or plans built-in
 * scenarios through the module's `Session` as the app's planner worker does.
 */
import type { BenchReply, BenchRequest, BenchResult, CollisionRecord, KernelRecord, PlanRecord } from './protocol';

interface BenchSession {
  free(): void;
  start(paramsJson: string): void;
  poll(): string;
  finish(): string;
}

interface BenchModule {
  version(): string;
  hasThreads(): boolean;
  threadCount(): number;
  benchKernels(urdfText: string, bvhText: string, iterations: number): string;
  benchCollision(sceneName: string, daeText: string, iterations: number): string;
  scenarioFiles(json: string, name: string): string[];
  Session: new (json: string, name: string, paths: string[], blobs: Uint8Array[]) => BenchSession;
}

async function load(build: BenchRequest['build']): Promise<BenchModule> {
  const isolated = self.crossOriginIsolated === true && typeof SharedArrayBuffer !== 'undefined';
  if (build === 'auto' && isolated) {
    const m = await import('../../generated/poise-mt/poise.js');
    await m.default();
    await m.initThreadPool(Math.max(1, navigator.hardwareConcurrency || 1));
    return m;
  }
  const m = await import('../../generated/poise-st/poise.js');
  await m.default();
  return m;
}

async function bytes(url: URL): Promise<Uint8Array> {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url.pathname}: HTTP ${r.status}`);
  return new Uint8Array(await r.arrayBuffer());
}

const sleep = (ms: number) => new Promise((r) => setTimeout(r, ms));

/** Plans scenario `name` once with its own parameters; the files are fetched before the clock starts. */
async function planOnce(wasm: BenchModule, base: string, name: string, run: number): Promise<PlanRecord> {
  const url = new URL(`${name}.json`, base);
  const json = new TextDecoder().decode(await bytes(url));
  const paths = wasm.scenarioFiles(json, `${name}.json`);
  const blobs = await Promise.all(paths.map((p) => bytes(new URL(p, url))));
  const s = new wasm.Session(json, `${name}.json`, paths, blobs);
  try {
    const started = performance.now();
    s.start('{}');
    // The threaded build plans on the rayon pool and `start` returns at once; poll as the app's
    // worker does (every 50 ms). The single-threaded build returns from `start` when done.
    while (!(JSON.parse(s.poll()) as { done: boolean }).done) await sleep(50);
    const r = JSON.parse(s.finish());
    const wall = performance.now() - started;
    return {
      scenario: name,
      solver: r.solver,
      threads: r.threads,
      frames: r.frames,
      dof: r.dof,
      ms_per_frame: r.ms_per_frame,
      wall_ms: wall,
      repair_ms: r.repair_ms,
      timings: r.timings_ms,
      phase3_iterations: r.phase3.iterations,
      phase3_stop: r.phase3.stop,
      metrics: r.metrics,
      run,
      target: wasm.hasThreads() ? 'wasm-threads' : 'wasm-single',
    };
  } finally {
    s.free();
  }
}

async function run(req: BenchRequest): Promise<BenchResult> {
  const wasm = await load(req.build);
  const info = {
    build: wasm.hasThreads() ? 'threads' as const : 'single' as const,
    poolThreads: wasm.threadCount(),
    version: wasm.version(),
    isolated: self.crossOriginIsolated === true,
    userAgent: navigator.userAgent,
  };
  if (req.kind === 'plans') {
    const plans: PlanRecord[] = [];
    for (const name of req.plans) {
      for (let k = 0; k < req.runs; k++) plans.push(await planOnce(wasm, req.scenarioBase, name, k));
    }
    return { ...info, kernels: [], collision: [], plans };
  }
  // V8 first runs wasm through its baseline compiler and tiers hot functions up to the optimising
  // one while they run; a discarded pass at a tenth of the iterations times the optimised code.
  const warmup = Math.max(1, Math.floor(req.iterations / 10));
  wasm.benchKernels(req.urdf, req.bvh, warmup);
  for (const s of req.scenes) wasm.benchCollision(s.name, s.text, Math.max(1, Math.floor(req.collisionIterations / 10)));
  const kernels = JSON.parse(wasm.benchKernels(req.urdf, req.bvh, req.iterations)) as KernelRecord[];
  const collision: CollisionRecord[] = [];
  for (const s of req.scenes) {
    collision.push(...(JSON.parse(wasm.benchCollision(s.name, s.text, req.collisionIterations)) as CollisionRecord[]));
  }
  return { ...info, kernels, collision, plans: [] };
}

self.onmessage = async (ev: MessageEvent<BenchRequest>) => {
  let reply: BenchReply;
  try {
    reply = { ok: true, value: await run(ev.data) };
  } catch (e) {
    reply = { ok: false, error: e instanceof Error ? e.message : String(e) };
  }
  self.postMessage(reply);
};
