/// <reference lib="webworker" />
/**
 * The planner worker: loads one of the two wasm builds and answers requests. The planner never
 * runs on the main thread. The threaded build is chosen when the worker is cross-origin isolated
 * (SharedArrayBuffer available); otherwise, or if it fails to start, the single-threaded one.
 */
import type { PlannerInfo, Reply, Request, RequestKind } from './protocol';

/** The request kinds `handle` answers; reported in `PlannerInfo.requests`. */
const HANDLED: RequestKind[] = ['hello'];

interface WasmModule {
  version(): string;
  hasThreads(): boolean;
  threadCount(): number;
}

let ready: Promise<{ wasm: WasmModule; info: PlannerInfo }> | null = null;

async function loadThreaded(): Promise<WasmModule> {
  const m = await import('../../generated/poise-mt/poise.js');
  await m.default();
  await m.initThreadPool(Math.max(1, navigator.hardwareConcurrency || 1));
  return m;
}

async function loadSingle(): Promise<WasmModule> {
  const m = await import('../../generated/poise-st/poise.js');
  await m.default();
  return m;
}

async function load(): Promise<{ wasm: WasmModule; info: PlannerInfo }> {
  const isolated = self.crossOriginIsolated === true && typeof SharedArrayBuffer !== 'undefined';
  let wasm: WasmModule | null = null;
  let fallbackReason: string | undefined;
  if (isolated) {
    try {
      wasm = await loadThreaded();
    } catch (e) {
      fallbackReason = `threaded build failed to start: ${String(e)}`;
    }
  } else {
    fallbackReason = 'the page is not cross-origin isolated (no COOP/COEP headers)';
  }
  wasm ??= await loadSingle();
  const info: PlannerInfo = {
    build: wasm.hasThreads() ? 'threads' : 'single',
    threads: wasm.threadCount(),
    version: wasm.version(),
    isolated: self.crossOriginIsolated === true,
    requests: HANDLED,
    ...(fallbackReason ? { fallbackReason } : {}),
  };
  return { wasm, info };
}

async function handle(req: Request): Promise<unknown> {
  ready ??= load();
  const { info } = await ready;
  switch (req.kind) {
    case 'hello':
      return info;
    default:
      throw new Error(`this planner build does not answer "${req.kind}" requests`);
  }
}

self.onmessage = async (ev: MessageEvent<Request>) => {
  const req = ev.data;
  let reply: Reply;
  try {
    reply = { id: req.id, ok: true, value: await handle(req) };
  } catch (e) {
    reply = { id: req.id, ok: false, error: e instanceof Error ? e.message : String(e) };
  }
  self.postMessage(reply);
};
