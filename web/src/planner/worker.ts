/// <reference lib="webworker" />
/**
 * The planner worker: loads one of the two wasm builds and answers requests. The planner never
 * runs on the main thread. The threaded build is chosen when the worker is cross-origin isolated
 * (SharedArrayBuffer available); otherwise, or if it fails to start, the single-threaded one.
 *
 * It holds one `Session` (the loaded scenario). `plan` starts the session's plan and polls it
 * every 50 ms with `setTimeout`, so in the threaded build the worker keeps reading messages (a
 * `cancel` is answered at once) while the plan runs on the rayon pool. In the single-threaded
 * build `start` returns only when the plan is done; progress then comes from the plan itself
 * through `globalThis.poiseProgress`.
 *
 * A panic in the module (on this thread or a rayon thread) is reported by the module's panic hook
 * (`takePanic`); the request it broke is answered with `crashed: true` and the panic's message,
 * and the page replaces this worker (`PlannerClient`): after a trap the module cannot be trusted.
 */
import type { KeyContact, Project } from '../state/Project';
import type { CharacterInfo, Motion } from './motion';
import { fromBase64 } from '../state/customScenario';
import { planParams } from '../state/planParams';
import { plannerUnsupported } from './support';
import type {
  CheckReport, CustomLoad, DragReply, ExportFile, ExportFormat, LoadedScenario, PlannerInfo, PlanReport, PlanResult, Progress, Reply,
  Request, RequestKind, SceneMesh, PoseMotion, SessionKeyPose,
} from './protocol';

/** The request kinds `handle` answers; reported in `PlannerInfo.requests`. */
const HANDLED: RequestKind[] = ['hello', 'load', 'pose', 'plan', 'cancel', 'export', 'drag', 'check', 'debugPanic'];

/** The part of the wasm Session class this worker uses (see planner-wasm/wasm/src/session.rs). */
interface WasmSession {
  free(): void;
  character(): string;
  keyPoses(): string;
  setKeyPoses(json: string): void;
  sceneMesh(): object;
  setParams(paramsJson: string): void;
  poseMotion(index: number, poseJson: string): object;
  dragPose(index: number, poseJson: string, limb: string, x: number, y: number, z: number, hold?: Float64Array): string;
  start(paramsJson: string): void;
  poll(): string;
  cancel(): void;
  finish(): string;
  motion(which: string): object;
  exportFile(which: string): Uint8Array;
}

interface WasmModule {
  version(): string;
  /** The first panic's message since the last call, if any (see planner-wasm/wasm/src/lib.rs). */
  takePanic(): string | undefined;
  checkFile(name: string, bytes: Uint8Array): string;
  debugPanic(message: string, onPool: boolean): void;
  hasThreads(): boolean;
  threadCount(): number;
  heapInUseBytes(): number;
  scenarioFiles(json: string, name: string): string[];
  Session: new (json: string, name: string, paths: string[], blobs: Uint8Array[]) => WasmSession;
}

let ready: Promise<{ wasm: WasmModule; info: PlannerInfo }> | null = null;
/** The module once loaded, and its linear memory (for `wasmMemoryBytes`). */
let loaded: { wasm: WasmModule; memory: WebAssembly.Memory } | null = null;

/** A panic of the module: the request fails with its message and the worker is replaced. */
class Crash extends Error {}

/** The panic the module reported, as a `Crash`, or null. */
function takeCrash(): Crash | null {
  const m = loaded?.wasm.takePanic();
  return m ? new Crash(`the planner crashed (${m.replace(/\s+/g, ' ').trim()})`) : null;
}

async function loadThreaded(): Promise<WasmModule> {
  const m = await import('../../generated/poise-mt/poise.js');
  loaded = { wasm: m, memory: (await m.default()).memory };
  await m.initThreadPool(Math.max(1, navigator.hardwareConcurrency || 1));
  return m;
}

async function loadSingle(): Promise<WasmModule> {
  const m = await import('../../generated/poise-st/poise.js');
  loaded = { wasm: m, memory: (await m.default()).memory };
  return m;
}

/** False in the embeddable player's build (`vite.embed.config.ts`, mode "embed"): it bundles only the single-threaded module. */
const THREADED_BUNDLED = import.meta.env.MODE !== 'embed';

async function load(): Promise<{ wasm: WasmModule; info: PlannerInfo }> {
  const unsupported = await plannerUnsupported();
  if (unsupported) throw new Error(`the planner cannot start: ${unsupported}`);
  const isolated = self.crossOriginIsolated === true && typeof SharedArrayBuffer !== 'undefined';
  let wasm: WasmModule | null = null;
  let fallbackReason: string | undefined;
  if (!THREADED_BUNDLED) {
    fallbackReason = 'the embedded player bundles only the single-threaded build';
  } else if (isolated) {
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

// ---- the session ----------------------------------------------------------------------------
/** The loaded scenario: its session key, the wasm session, its character, and the stem of its exported files. */
let session: { name: string; s: WasmSession; character: CharacterInfo; fileStem: string } | null = null;
/** The running plan (its request id), if any. */
let planning: number | null = null;

async function fetchBytes(url: URL): Promise<Uint8Array> {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url.pathname}: HTTP ${r.status}`);
  return new Uint8Array(await r.arrayBuffer());
}

/**
 * Fetches the scenario and its files (or takes a custom one's from the request) and makes it the
 * session; the previous one is freed only once the new one is built.
 */
async function loadScenario(wasm: WasmModule, name: string, url: string, custom?: CustomLoad): Promise<LoadedScenario> {
  const base = new URL(url);
  let json: string;
  if (custom) {
    json = custom.json;
  } else {
    const r = await fetch(base);
    if (!r.ok) throw new Error(`scenario ${name}: ${base.pathname}: HTTP ${r.status}`);
    json = await r.text();
  }
  const file = custom ? 'the imported scenario' : `${name}.json`;
  const paths = wasm.scenarioFiles(json, file);
  const blobs = await Promise.all(paths.map((p) => {
    if (!p.startsWith('user:')) return fetchBytes(new URL(p, base));
    const b64 = custom?.files[p.slice(5)];
    if (b64 === undefined) throw new Error(`${p.slice(5)}: the imported scenario names it but the project does not carry it`);
    return fromBase64(b64);
  }));
  const s = new wasm.Session(json, file, paths, blobs);
  scheduleWarmUp(wasm, json, file, paths, blobs);
  session?.s.free();
  const character = JSON.parse(s.character()) as CharacterInfo & { report?: string[] };
  const report = character.report ?? [];
  delete character.report;
  session = { name, s, character, fileStem: fileStem(custom ? json : null, name) };
  const keyPoses = JSON.parse(s.keyPoses()) as SessionKeyPose[];
  const scene = s.sceneMesh() as SceneMesh;
  const pose = s.poseMotion(0, JSON.stringify(toSession(keyPoses[0]))) as Motion;
  // Checked by the Session (`see_through` must be a boolean there).
  const display = JSON.parse(json) as { view_from?: [number, number, number]; see_through?: boolean };
  return {
    scenario: name, character, report, keyPoses, scene, pose,
    viewFrom: display.view_from ?? null, seeThrough: display.see_through === true,
  };
}

function requireSession(name: string) {
  if (!session) throw new Error('no scenario is loaded');
  if (session.name !== name) throw new Error(`the loaded scenario is "${session.name}", not "${name}"`);
  return session;
}

/** A key pose as the wasm session reads it: detected contacts are detected again (`null`). */
function toSession(k: { q: number[]; contacts: KeyContact[]; duration: number }) {
  return {
    q: k.q,
    contacts: k.contacts.map((c) => ({ limb: c.limb, active: c.detected ? null : c.active, position: c.position ?? null })),
    duration: k.duration,
  };
}

interface PollState { done: boolean; phase: Progress['phase'] | null; fraction: number | null; iteration: number | null; costs: Record<string, number> | null }

/**
 * Least time (ms) between two progress messages of one phase. Each message redraws the page's
 * progress card; in a software-rendered page (headless Chromium) a redraw costs the planner's
 * cores real time, so 5 a second is what a person reads and no more.
 */
const PROGRESS_INTERVAL_MS = 200;
let lastProgress = { id: -1, phase: '', at: 0 };

function postProgress(id: number, p: PollState, started: number) {
  if (!p.phase) return;
  const now = performance.now();
  const l = lastProgress;
  if (l.id === id && l.phase === p.phase && now - l.at < PROGRESS_INTERVAL_MS) return;
  lastProgress = { id, phase: p.phase, at: now };
  const msg: Progress = {
    kind: 'progress', id, phase: p.phase, fraction: p.fraction ?? 0, iteration: p.iteration ?? 0, costs: p.costs ?? {},
    elapsedMs: now - started,
  };
  self.postMessage(msg);
}

const sleep = (ms: number) => new Promise((r) => setTimeout(r, ms));

/**
 * Between two polls of a running plan: a quarter of the time it has run so far, from 2 ms up to
 * POLL_MS, so a warm re-plan of 20 ms is seen done within a few ms (a fixed 50 ms pause made
 * every re-plan take at least that long) while a long plan is asked 20 times a second. After a
 * cancel, the plan returns within tens of ms.
 */
const POLL_FIRST_MS = 2, POLL_MS = 50, POLL_AFTER_CANCEL_MS = 5;
let cancelling = false;
/** Ends the current pause between two polls at once (set while a plan pauses). */
let wakePoll: (() => void) | null = null;
function pollPause(runningMs: number): Promise<void> {
  const ms = cancelling ? POLL_AFTER_CANCEL_MS : Math.min(Math.max(runningMs / 4, POLL_FIRST_MS), POLL_MS);
  return new Promise((resolve) => {
    const t = setTimeout(resolve, ms);
    wakePoll = () => { clearTimeout(t); resolve(); };
  });
}

/**
 * V8 runs a wasm function on its baseline compiler until it has run long enough to be optimised,
 * and a function entered once per plan (a phase's loop) stays on that code for the whole plan, so
 * a page's first plan ran up to a third slower than the next (truck 10.9 against 8.0 ms/frame).
 * A second after the first scenario loads, a plan of it with three iterations per phase, in a
 * session of its own whose result is dropped, gets those functions optimised before the user's
 * first plan. Once per worker: a warm-up of each scenario as it loads (truck's and climb's mesh
 * scenes run collision code the default's half-space does not) was tried and measured no faster
 * (truck's first plan through the Plan button, clicked at once or 3 s after it loaded: 34–38
 * against 35–40 ms/frame, three fresh pages each, 2026-12-17). Threaded build only (the
 * single-threaded one would hold the worker while it runs); a plan request cancels it and waits
 * for it first.
 */
const WARM_UP_PARAMS = JSON.stringify({ full_dof: { max_iterations: 3 }, collision_free: { max_iterations: 3, restarts: 1 } });
const WARM_UP_DELAY_MS = 1000;
/** A warm-up gives up after this long (a module that broke meanwhile never says "done"). */
const WARM_UP_LIMIT_MS = 10_000;
let warmUp: { s: WasmSession; done: Promise<void> } | null = null;
let warmUpScheduled = false;
/** What the e2e tests read (in the worker's global scope): the file warmed up, and whether its warm-up runs now. */
const warmUpLog = { files: [] as string[], running: false };
(globalThis as { poiseWarmUps?: typeof warmUpLog }).poiseWarmUps = warmUpLog;

function scheduleWarmUp(wasm: WasmModule, json: string, file: string, paths: string[], blobs: Uint8Array[]) {
  if (warmUpScheduled || !wasm.hasThreads()) return;
  warmUpScheduled = true;
  setTimeout(() => {
    if (planning !== null) return;
    let made: WasmSession | undefined;
    try {
      made = new wasm.Session(json, file, paths, blobs);
      made.start(WARM_UP_PARAMS);
    } catch {
      made?.free();
      return; // the real session reports what is wrong with the scenario
    }
    const s = made;
    warmUpLog.files.push(file);
    warmUpLog.running = true;
    const done = (async () => {
      const started = performance.now();
      try {
        while (!(JSON.parse(s.poll()) as { done: boolean }).done) {
          if (performance.now() - started > WARM_UP_LIMIT_MS) return;
          await sleep(20);
        }
        s.finish();
      } catch {
        // a warm-up's result and errors are not used
      } finally {
        s.free();
        warmUp = null;
        warmUpLog.running = false;
      }
    })();
    warmUp = { s, done };
  }, WARM_UP_DELAY_MS);
}

async function plan(id: number, name: string, project: Project, params?: Record<string, unknown>): Promise<PlanResult> {
  if (planning !== null) throw new Error('a plan is already running');
  if (warmUp) {
    warmUp.s.cancel();
    await warmUp.done;
    // Another plan request may have started while this one waited.
    if (planning !== null) throw new Error('a plan is already running');
  }
  const { s, character } = requireSession(name);
  s.setKeyPoses(JSON.stringify(project.keyPoses.map(toSession)));
  planning = id;
  const started = performance.now();
  const g = globalThis as { poiseProgress?: (json: string) => void };
  g.poiseProgress = (json) => postProgress(id, JSON.parse(json) as PollState, started);
  try {
    // The project's settings over the scenario's, and a request's own parameters over both.
    s.start(JSON.stringify({ ...planParams(project.settings), ...params }));
    for (;;) {
      // A panic on a rayon thread leaves the job unfinished forever: stop polling.
      const crash = takeCrash();
      if (crash) throw crash;
      const p = JSON.parse(s.poll()) as PollState;
      if (p.done) {
        // The core reports repair and phases 1–3; the metrics of the snapshots are measured at
        // the end of the run, so "done" means the metrics phase is complete.
        postProgress(id, { ...p, phase: 'metrics', fraction: 1, iteration: 0, costs: {} }, started);
        break;
      }
      postProgress(id, p, started);
      await pollPause(performance.now() - started);
    }
    const report = JSON.parse(s.finish()) as PlanReport;
    const elapsedMs = performance.now() - started;
    return {
      character,
      motions: {
        initial: s.motion('initial') as Motion,
        collisionFree: s.motion('collision_free') as Motion,
        final: s.motion('final') as Motion,
      },
      report,
      cancelled: report.cancelled === true,
      elapsedMs,
      wasmMemoryBytes: loaded?.memory.buffer.byteLength ?? 0,
      wasmHeapInUseBytes: loaded?.wasm.heapInUseBytes() ?? 0,
    };
  } finally {
    planning = null;
    cancelling = false;
    wakePoll = null;
    delete g.poiseProgress;
  }
}

const EXPORTS: Record<ExportFormat, { suffix: string; mime: string }> = {
  glb: { suffix: '.glb', mime: 'model/gltf-binary' },
  bvh: { suffix: '.bvh', mime: 'text/plain' },
  json: { suffix: '.result.json', mime: 'application/json' },
  urdf: { suffix: '.urdf', mime: 'application/xml' },
  csv: { suffix: '.csv', mime: 'text/csv' },
  motion: { suffix: '.motion.json', mime: 'application/json' },
};

/**
 * The scenario's part of an exported file's name: a built-in's name, or an imported scenario's own
 * `name` (its session key holds colons, which some file systems refuse), in `[\w.-]`.
 */
function fileStem(customJson: string | null, name: string): string {
  // The session was built from this JSON, so it parses.
  const own = customJson === null ? name : (JSON.parse(customJson) as { name?: unknown }).name;
  const stem = typeof own === 'string' && own.trim() ? own : 'imported';
  return stem.replace(/[^\w.-]+/g, '_');
}

function exportFile(format: ExportFormat): ExportFile {
  const e = EXPORTS[format];
  if (!e) throw new Error(`unknown export format "${format}"`);
  if (!session) throw new Error('no scenario is loaded');
  return { name: `poise-${session.fileStem}${e.suffix}`, mime: e.mime, bytes: session.s.exportFile(format) };
}

async function handle(req: Request): Promise<unknown> {
  ready ??= load();
  const { wasm, info } = await ready;
  switch (req.kind) {
    case 'hello':
      return info;
    case 'load':
      return loadScenario(wasm, req.scenario, req.url, req.custom);
    case 'pose': {
      if (!session) throw new Error('no scenario is loaded');
      session.s.setParams(JSON.stringify(planParams(req.settings)));
      return session.s.poseMotion(req.index, JSON.stringify(toSession(req.pose)));
    }
    case 'plan':
      return plan(req.id, req.session, req.project, req.params);
    case 'cancel':
      if (planning === null || !session) return { cancelled: false };
      session.s.cancel();
      cancelling = true;
      wakePoll?.();
      return { cancelled: true };
    case 'export':
      return exportFile(req.format);
    case 'drag': {
      if (!session) throw new Error('no scenario is loaded');
      const s = session.s;
      s.setParams(JSON.stringify(planParams(req.settings)));
      const hold = req.hold ? Float64Array.from(req.hold) : undefined;
      const r = JSON.parse(s.dragPose(req.index, JSON.stringify(toSession(req.pose)), req.limb, ...req.target, hold)) as
        Omit<DragReply, 'motion'>;
      const motion = s.poseMotion(req.index, JSON.stringify(toSession({ ...req.pose, q: r.q }))) as PoseMotion;
      return { ...r, motion } satisfies DragReply;
    }
    case 'check':
      return JSON.parse(wasm.checkFile(req.name, req.bytes)) as CheckReport;
    case 'debugPanic':
      wasm.debugPanic(req.message, req.onPool);
      if (req.onPool) {
        // The panic happens on a pool thread; wait for its hook to report it.
        for (let i = 0; i < 200; i++) {
          const crash = takeCrash();
          if (crash) throw crash;
          await sleep(10);
        }
      }
      return null;
    default:
      throw new Error(`this planner build does not answer "${(req as { kind: string }).kind}" requests`);
  }
}

/**
 * The buffers of a plan reply's motions, which the worker keeps no reference to: moved to the page
 * instead of copied (three motions of climb are about 5 MB).
 */
function planBuffers(value: unknown): ArrayBuffer[] {
  const motions = (value as Partial<PlanResult> | undefined)?.motions;
  if (!motions) return [];
  const buffers = new Set<ArrayBuffer>();
  const walk = (x: unknown) => {
    if (ArrayBuffer.isView(x)) {
      // Only a buffer that is wholly this array's own copy (never a view into wasm memory).
      const own = x.buffer instanceof ArrayBuffer && x.byteOffset === 0 && x.byteLength === x.buffer.byteLength;
      if (own && x.buffer !== loaded?.memory.buffer) buffers.add(x.buffer as ArrayBuffer);
    } else if (x !== null && typeof x === 'object') {
      Object.values(x).forEach(walk);
    }
  };
  walk(motions);
  return [...buffers];
}

async function answer(req: Request) {
  let reply: Reply;
  let transfer: ArrayBuffer[] = [];
  try {
    const value = await handle(req);
    reply = { id: req.id, ok: true, value };
    if (req.kind === 'plan') transfer = planBuffers(value);
  } catch (e) {
    // A trap (RuntimeError) after a panic, or a panic found while polling.
    const crash = e instanceof Crash ? e : takeCrash() ?? (e instanceof WebAssembly.RuntimeError ? new Crash(`the planner crashed (${e.message})`) : null);
    reply = crash
      ? { id: req.id, ok: false, error: crash.message, crashed: true }
      : { id: req.id, ok: false, error: e instanceof Error ? e.message : String(e) };
  }
  self.postMessage(reply, { transfer });
}

// A panic on a rayon thread traps that thread's worker (nested in this one); its uncaught
// "unreachable" arrives here. The poll loop reports the panic itself (`takeCrash`), so the error
// stops here instead of reaching the page's `Worker.onerror` as a second, anonymous failure.
self.addEventListener('error', (ev) => {
  if (ev.message?.includes('unreachable')) ev.preventDefault();
});

/** Requests that read the session without changing it: answered at once while a plan runs. */
const EDITING: ReadonlySet<RequestKind> = new Set(['pose', 'drag']);

/**
 * Requests run one after another (a `load` never interleaves with a plan); `cancel` at once, and
 * the editing requests too while a plan runs (the plan is on the rayon pool; the session's key
 * poses for editing come with each request).
 */
let queue: Promise<void> = Promise.resolve();
self.onmessage = (ev: MessageEvent<Request>) => {
  const req = ev.data;
  if (req.kind === 'cancel' || (planning !== null && EDITING.has(req.kind))) void answer(req);
  else queue = queue.then(() => answer(req));
};
