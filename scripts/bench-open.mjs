// How soon the page shows its default scenario after it opens, in headless Chromium (issue 6:
// "the page shows the default scenario within 2 s of opening"). Serves the production build in
// dist/ with `vite preview`; each run opens the app in a fresh browser context (its own caches,
// so the bundle, the wasm module and the scenario files are fetched and compiled anew) and
// records, in the page's own clock (ms since navigation started), when
//   - the planner worker reports ready (the status line's `data-state="ready"`),
//   - the worker holds the default scenario (`poise.loadedScenario`), and
//   - the character stands on screen (`poise.characterScreenBox()`), then the end of the next
//     animation frame, the one that draws it.
// Prints the table and writes JSON. Builds nothing: run `npm run build` first. Usage:
//   node scripts/bench-open.mjs [--runs 5] [--port 4195] [--json bench-out/open.json]
import { existsSync, mkdirSync, writeFileSync } from 'node:fs';
import { dirname } from 'node:path';
import { parseArgs } from 'node:util';
import { withPreviewBrowser } from './browser.mjs';

const { values: opt } = parseArgs({
  options: {
    runs: { type: 'string', default: '5' },
    port: { type: 'string', default: '4195' },
    json: { type: 'string', default: 'bench-out/open.json' },
  },
});
process.chdir(new URL('..', import.meta.url).pathname);
if (!existsSync('dist/index.html')) {
  console.error('dist/index.html is missing: run `npm run build` first');
  process.exit(2);
}
const runs = Number(opt.runs);
if (!(Number.isInteger(runs) && runs > 0)) {
  console.error(`--runs must be a positive integer, got "${opt.runs}"`);
  process.exit(2);
}

/** Runs in the page before its own scripts: notes when each stage is first seen. */
function watchOpening() {
  const marks = {};
  window.__poiseOpening = marks;
  const id = setInterval(() => {
    const t = performance.now();
    const p = window.poise;
    if (marks.ready_ms === undefined && document.querySelector('[aria-label="Planner status"][data-state="ready"]')) marks.ready_ms = t;
    if (marks.loaded_ms === undefined && p?.loadedScenario) marks.loaded_ms = t;
    if (marks.character_ms === undefined && p?.characterScreenBox?.()) {
      marks.character_ms = t;
      requestAnimationFrame(() => setTimeout(() => { marks.drawn_ms = performance.now(); }, 0));
    }
    if (marks.ready_ms !== undefined && marks.loaded_ms !== undefined && marks.character_ms !== undefined) clearInterval(id);
  }, 5);
}

await withPreviewBrowser(opt.port, async (browser, base) => {
  const rows = [];
  let env = null;
  for (let run = 1; run <= runs; run++) {
    const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
    await context.addInitScript(watchOpening);
    const page = await context.newPage();
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    await page.goto(base);
    await page.waitForFunction(() => window.__poiseOpening?.drawn_ms !== undefined, undefined, { timeout: 60_000 });
    const marks = await page.evaluate(() => ({ ...window.__poiseOpening, scenario: window.poise.loadedScenario }));
    env ??= await page.evaluate(() => ({ userAgent: navigator.userAgent, hardwareConcurrency: navigator.hardwareConcurrency }));
    if (errors.length) throw new Error(`the page reported errors:\n${errors.join('\n')}`);
    rows.push({ run, ...marks });
    await context.close();
  }
  console.log(`${env.userAgent}\nhardwareConcurrency ${env.hardwareConcurrency}; a fresh browser context per run; ms since navigation started`);
  const head = ['run', 'scenario', 'planner ready', 'scenario loaded', 'character on screen', 'drawn'];
  const table = [head, ...rows.map((r) => [String(r.run), r.scenario, ...[r.ready_ms, r.loaded_ms, r.character_ms, r.drawn_ms].map((v) => v.toFixed(0))])];
  const ws = head.map((_, i) => Math.max(...table.map((row) => row[i].length)));
  for (const row of table) console.log(row.map((c, i) => (i < 2 ? c.padEnd(ws[i]) : c.padStart(ws[i]))).join('  '));
  const drawn = rows.map((r) => r.drawn_ms).sort((a, b) => a - b);
  const median = drawn[Math.floor((drawn.length - 1) / 2)];
  console.log(`drawn: median ${median.toFixed(0)} ms, slowest ${drawn.at(-1).toFixed(0)} ms; ${drawn.filter((v) => v <= 2000).length} of ${drawn.length} runs within 2 s`);
  mkdirSync(dirname(opt.json), { recursive: true });
  writeFileSync(opt.json, `${JSON.stringify({ ...env, rows }, null, 2)}\n`);
  console.log(`wrote ${opt.json}`);
});
