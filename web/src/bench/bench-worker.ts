/// <reference lib="webworker" />
/**
 * The benchmark worker: loads one of the two wasm builds (the same generated packages as the
 * app's planner worker, the threaded one with its rayon pool started the same way) and runs the
 * kernel and collision benchmarks of the module on the texts the page sends.
 */
import type { BenchReply, BenchRequest, BenchResult, CollisionRecord, KernelRecord } from './protocol';

interface BenchModule {
  version(): string;
  hasThreads(): boolean;
  threadCount(): number;
  benchKernels(urdfText: string, bvhText: string, iterations: number): string;
  benchCollision(sceneName: string, daeText: string, iterations: number): string;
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

async function run(req: BenchRequest): Promise<BenchResult> {
  const wasm = await load(req.build);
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
  return {
    build: wasm.hasThreads() ? 'threads' : 'single',
    poolThreads: wasm.threadCount(),
    version: wasm.version(),
    isolated: self.crossOriginIsolated === true,
    userAgent: navigator.userAgent,
    kernels,
    collision,
  };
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
