/**
 * The benchmark page: fetches the fixture texts from `public/`, runs the kernel and collision
 * benchmarks of the wasm module in a worker, shows the tables, and exposes the result as
 * `window.poiseBench` (a promise; `scripts/bench-wasm.mjs` and `e2e/bench.spec.ts` read it).
 * With `?plan=truck,walk` (and `&runs=N`) it plans those built-in scenarios instead.
 */
import type { BenchReply, BenchRequest, BenchResult } from './protocol';

declare global {
  interface Window {
    poiseBench: Promise<BenchResult>;
  }
}

const SCENES = ['truck_simple', 'dodge'];

function positiveInt(v: string | null, fallback: number): number {
  const n = Number(v);
  return v !== null && Number.isInteger(n) && n > 0 ? n : fallback;
}

async function text(path: string): Promise<string> {
  const r = await fetch(path);
  if (!r.ok) throw new Error(`${path}: HTTP ${r.status}`);
  return r.text();
}

async function runBench(): Promise<BenchResult> {
  const params = new URLSearchParams(location.search);
  const plans = (params.get('plan') ?? '').split(',').filter((n) => /^[a-z0-9_-]+$/.test(n));
  if (plans.length > 0) {
    return inWorker({
      kind: 'plans',
      build: params.get('build') === 'single' ? 'single' : 'auto',
      plans,
      runs: positiveInt(params.get('runs'), 1),
      scenarioBase: new URL('./scenarios/', location.href).href,
    });
  }
  const [urdf, bvh, ...sceneTexts] = await Promise.all([
    text('./characters/rocketbox_male.urdf'),
    text('./mocap/131_02.bvh'),
    ...SCENES.map((s) => text(`./scenes/${s}.dae`)),
  ]);
  const req: BenchRequest = {
    kind: 'kernels',
    build: params.get('build') === 'single' ? 'single' : 'auto',
    iterations: positiveInt(params.get('iterations'), 20_000),
    collisionIterations: positiveInt(params.get('collision'), 100_000),
    urdf,
    bvh,
    scenes: SCENES.map((name, i) => ({ name, text: sceneTexts[i] })),
  };
  return inWorker(req);
}

async function inWorker(req: BenchRequest): Promise<BenchResult> {
  const worker = new Worker(new URL('./bench-worker.ts', import.meta.url), { type: 'module' });
  try {
    const reply = await new Promise<BenchReply>((resolve, reject) => {
      worker.onmessage = (ev: MessageEvent<BenchReply>) => resolve(ev.data);
      worker.onerror = (ev) => reject(new Error(`benchmark worker failed: ${ev.message}`));
      worker.postMessage(req);
    });
    if (!reply.ok) throw new Error(reply.error);
    return reply.value;
  } finally {
    worker.terminate();
  }
}

/** A table: rows × columns of microseconds. */
function table(title: string, corner: string, rows: string[], cols: string[], cell: (r: string, c: string) => number | undefined): HTMLElement {
  const wrap = document.createElement('section');
  const h = document.createElement('h2');
  h.textContent = title;
  const t = document.createElement('table');
  const head = t.createTHead().insertRow();
  for (const c of [corner, ...cols]) {
    const th = document.createElement('th');
    th.textContent = c;
    head.append(th);
  }
  const body = t.createTBody();
  for (const r of rows) {
    const tr = body.insertRow();
    tr.insertCell().textContent = r;
    for (const c of cols) {
      const td = tr.insertCell();
      const v = cell(r, c);
      td.className = 'num';
      td.textContent = v === undefined ? '-' : v.toFixed(3);
    }
  }
  wrap.append(h, t);
  return wrap;
}

const unique = (xs: string[]) => [...new Set(xs)];

function showPlans(res: BenchResult): void {
  const status = document.getElementById('bench-status')!;
  status.textContent = `${res.version}, ${res.build} build (pool of ${res.poolThreads}), cross-origin isolated: ${res.isolated}`;
  status.dataset.state = 'done';
  status.dataset.build = res.build;
  const p = res.plans;
  const rowOf = (r: (typeof p)[number]) => `${r.scenario} #${r.run + 1}`;
  const cols: [string, (r: (typeof p)[number]) => number][] = [
    ['ms/frame (phases 1-3)', (r) => r.ms_per_frame],
    ['wall ms', (r) => r.wall_ms],
    ['phase 2 ms', (r) => r.timings.phase2],
    ['phase 3 ms', (r) => r.timings.phase3],
    ['phase 3 iterations', (r) => r.phase3_iterations],
  ];
  document.getElementById('bench-tables')!.append(
    table('Plans of the built-in scenarios', 'scenario', p.map(rowOf), cols.map(([c]) => c), (row, col) => {
      const r = p.find((x) => rowOf(x) === row);
      const f = cols.find(([c]) => c === col)?.[1];
      return r && f ? f(r) : undefined;
    }),
  );
}

function show(res: BenchResult): void {
  if (res.plans.length > 0) return showPlans(res);
  const status = document.getElementById('bench-status')!;
  const k = res.kernels;
  status.textContent =
    `${res.version}, ${res.build} build (pool of ${res.poolThreads}), ${k[0]?.iterations ?? 0} iterations per kernel, ` +
    `cross-origin isolated: ${res.isolated}`;
  status.dataset.state = 'done';
  status.dataset.build = res.build;
  const chars = unique(k.map((r) => r.character));
  const label = (c: string) => `${c} (${k.find((r) => r.character === c)?.dof})`;
  const out = document.getElementById('bench-tables')!;
  out.append(
    table(
      'Kernels (µs per call)',
      'kernel',
      unique(k.map((r) => r.kernel)),
      chars.map(label),
      (kernel, col) => k.find((r) => r.kernel === kernel && label(r.character) === col)?.microseconds,
    ),
  );
  const c = res.collision;
  out.append(
    table(
      'Capsule queries (µs per query)',
      'query',
      unique(c.map((r) => r.query)),
      unique(c.map((r) => r.scene)),
      (query, scene) => c.find((r) => r.query === query && r.scene === scene)?.microseconds,
    ),
  );
}

window.poiseBench = runBench();
window.poiseBench.then(show, (e: unknown) => {
  const status = document.getElementById('bench-status')!;
  status.textContent = `benchmark failed: ${e instanceof Error ? e.message : String(e)}`;
  status.dataset.state = 'error';
});
