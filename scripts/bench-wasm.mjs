// The kernel and collision benchmarks in headless Chromium: serves the production build in dist/
// with `vite preview` (cross-origin isolated, so the threaded module loads), opens bench.html in
// Debian's Chromium, waits for `window.poiseBench`, prints the tables and writes the JSON records.
// Builds nothing: run `npm run build` first. Port 4191 by default (4190 is on the Fetch standard's
// list of blocked ports; 4173/4174/5173 belong to the tests and the dev server). Usage:
//   node scripts/bench-wasm.mjs [--iterations N] [--collision N] [--single] [--port 4191]
//                               [--json bench-out/kernels-wasm.json] [--collision-json FILE]
//                               [--native bench-out/kernels-native.json]
// With a native JSON (from `npm run bench:kernels`) it also prints wasm / native per cell.
// With --plan it plans built-in scenarios instead (bench.html?plan=...), each --runs times, and
// prints their times per output frame beside a native `poise bench` JSON when one is given:
//   node scripts/bench-wasm.mjs --plan truck,walk --runs 3 [--plan-json bench-out/plans-wasm.json]
//                               [--plan-native bench-out/plans-native.json]
import { existsSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname } from 'node:path';
import { parseArgs } from 'node:util';
import { withPreviewBrowser } from './browser.mjs';

const { values: opt } = parseArgs({
  options: {
    iterations: { type: 'string', default: '20000' },
    collision: { type: 'string', default: '100000' },
    single: { type: 'boolean', default: false },
    port: { type: 'string', default: '4191' },
    json: { type: 'string', default: 'bench-out/kernels-wasm.json' },
    'collision-json': { type: 'string', default: 'bench-out/collision-wasm.json' },
    native: { type: 'string', default: 'bench-out/kernels-native.json' },
    plan: { type: 'string', default: '' },
    runs: { type: 'string', default: '2' },
    'plan-json': { type: 'string', default: 'bench-out/plans-wasm.json' },
    'plan-native': { type: 'string', default: '' },
  },
});
process.chdir(new URL('..', import.meta.url).pathname);
if (!existsSync('dist/bench.html')) {
  console.error('dist/bench.html is missing: run `npm run build` first');
  process.exit(2);
}

await withPreviewBrowser(opt.port, async (browser, base) => {
  const page = await browser.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => m.type() === 'error' && errors.push(m.text()));
  const query = opt.plan
    ? new URLSearchParams({ plan: opt.plan, runs: opt.runs })
    : new URLSearchParams({ iterations: opt.iterations, collision: opt.collision });
  if (opt.single) query.set('build', 'single');
  await page.goto(`${base}bench.html?${query}`);
  const res = await page.evaluate(() => window.poiseBench, undefined, { timeout: 0 });
  if (errors.length) throw new Error(`the page reported errors:\n${errors.join('\n')}`);
  const hwc = await page.evaluate(() => navigator.hardwareConcurrency);
  console.log(`${res.version}, ${res.build} build, rayon pool ${res.poolThreads} (hardwareConcurrency ${hwc}), ` +
    `cross-origin isolated ${res.isolated}\n${res.userAgent}\n`);
  if (opt.plan) {
    printPlans(res.plans, opt['plan-native'] && existsSync(opt['plan-native']) ? JSON.parse(readFileSync(opt['plan-native'], 'utf8')) : null);
    write(opt['plan-json'], res.plans);
  } else {
    const native = existsSync(opt.native) ? JSON.parse(readFileSync(opt.native, 'utf8')) : null;
    const k = res.kernels;
    const label = (r) => `${r.character} (${r.dof})`;
    const cols = unique(k.map(label));
    console.log(`kernels, µs per call (${k[0].iterations} iterations, ${k[0].target})`);
    printTable('kernel', unique(k.map((r) => r.kernel)), cols, (kernel, col) => k.find((r) => r.kernel === kernel && label(r) === col)?.microseconds);
    if (native) {
      console.log(`\nwasm / native (native from ${opt.native})`);
      printTable('kernel', unique(k.map((r) => r.kernel)), cols, (kernel, col) => {
        const w = k.find((r) => r.kernel === kernel && label(r) === col);
        const n = native.find((r) => r.kernel === kernel && r.character === w?.character);
        return w && n ? w.microseconds / n.microseconds : undefined;
      }, 2);
    }
    const c = res.collision;
    console.log(`\ncapsule queries, µs per query (${c[0].iterations} per case)`);
    printTable('query', unique(c.map((r) => r.query)), unique(c.map((r) => r.scene)), (q, s) => c.find((r) => r.query === q && r.scene === s)?.microseconds);
    write(opt.json, k);
    write(opt['collision-json'], c);
  }
});

/** The plans' table; with native `poise bench` records, the native ms/frame of the same scenario and thread count. */
function printPlans(plans, native) {
  console.log('plans in the browser (ms/frame counts phases 1-3 as `poise bench` does; wall = start to finish in the worker)');
  const cols = ['thr', 'frm', 'ms/frame', 'wall ms/frame', 'p1 ms', 'p2 ms', 'p3 ms', 'p3 it', 'p3 stop', 'res %w', 'pen mm'];
  if (native) cols.push('native ms/frame', 'wasm/native');
  const rows = plans.map((r) => {
    const cells = [r.threads, r.frames, r.ms_per_frame.toFixed(2), (r.wall_ms / r.frames).toFixed(2), r.timings.phase1.toFixed(1),
      r.timings.phase2.toFixed(1), r.timings.phase3.toFixed(1), r.phase3_iterations, r.phase3_stop,
      r.metrics.max_force_residual_pct_weight.toFixed(3), (1e3 * r.metrics.max_penetration_m).toFixed(2)];
    if (native) {
      const n = native.filter((x) => x.scenario === r.scenario && x.solver === r.solver && x.threads === r.threads);
      const best = n.length ? Math.min(...n.map((x) => x.ms_per_frame)) : undefined;
      cells.push(best === undefined ? '-' : best.toFixed(2), best === undefined ? '-' : (r.ms_per_frame / best).toFixed(2));
    }
    return [`${r.scenario} #${r.run + 1}`, ...cells.map(String)];
  });
  const all = [['scenario', ...cols], ...rows];
  const ws = all[0].map((_, i) => Math.max(...all.map((row) => row[i].length)));
  for (const row of all) console.log(row.map((c, i) => (i === 0 ? c.padEnd(ws[i]) : c.padStart(ws[i]))).join('  '));
}

function unique(xs) {
  return [...new Set(xs)];
}

function printTable(corner, rows, cols, cell, digits = 3) {
  const w0 = Math.max(corner.length, ...rows.map((r) => r.length));
  const ws = cols.map((c) => Math.max(9, c.length));
  console.log([corner.padEnd(w0), ...cols.map((c, i) => c.padStart(ws[i]))].join('  '));
  for (const r of rows) {
    const cells = cols.map((c, i) => {
      const v = cell(r, c);
      return (v === undefined ? '-' : v.toFixed(digits)).padStart(ws[i]);
    });
    console.log([r.padEnd(w0), ...cells].join('  '));
  }
}

function write(path, value) {
  mkdirSync(dirname(path), { recursive: true });
  writeFileSync(path, `${JSON.stringify(value, null, 2)}\n`);
  console.log(`wrote ${path}`);
}
