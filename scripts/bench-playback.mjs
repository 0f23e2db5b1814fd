// Playback while planning, in headless Chromium (issue 6: 60 frames/s while the planner runs).
// Serves the production build in dist/ with `vite preview`, opens the app, plans a scenario
// (truck by default), then plays its motion for --seconds with nothing else running, and again
// while the same scenario is planned once more in the worker (until that plan ends, at most
// --seconds). For each it reports the animation
// frames the page got per second, the motion frames the player showed per second, and the page's
// main-thread time inside animation-frame callbacks per frame (the player's tick, the overlays,
// three.js issuing the draw calls): the part of a frame that is this app's code. What is left of
// a frame is the browser's compositing and the GPU's drawing, which in this headless Chromium is
// SwiftShader's on the CPU, so the rates here say little about a machine with a GPU; the
// main-thread time does.
// Builds nothing: run `npm run build` first. Usage:
//   node scripts/bench-playback.mjs [--scenario truck] [--seconds 5] [--port 4192]
//                                   [--json bench-out/playback.json]
import { existsSync, mkdirSync, writeFileSync } from 'node:fs';
import { dirname } from 'node:path';
import { parseArgs } from 'node:util';
import { withPreviewBrowser } from './browser.mjs';

const { values: opt } = parseArgs({
  options: {
    scenario: { type: 'string', default: 'truck' },
    seconds: { type: 'string', default: '5' },
    port: { type: 'string', default: '4192' },
    json: { type: 'string', default: 'bench-out/playback.json' },
  },
});
process.chdir(new URL('..', import.meta.url).pathname);
if (!existsSync('dist/index.html')) {
  console.error('dist/index.html is missing: run `npm run build` first');
  process.exit(2);
}
const seconds = Number(opt.seconds);
if (!(seconds > 0)) {
  console.error(`--seconds must be a positive number, got "${opt.seconds}"`);
  process.exit(2);
}

await withPreviewBrowser(opt.port, async (browser, base) => {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  // Times every animation-frame callback of the page (the player's and the viewport's).
  await page.addInitScript(() => {
    const raf = window.requestAnimationFrame.bind(window);
    const stats = { on: false, t0: 0, perFrame: new Map(), busy: 0, changes: 0, last: -1 };
    window.__playback = stats;
    window.requestAnimationFrame = (cb) => raf((ts) => {
      const t0 = performance.now();
      try {
        cb(ts);
      } finally {
        if (stats.on) {
          const dt = performance.now() - t0;
          stats.busy += dt;
          stats.perFrame.set(ts, (stats.perFrame.get(ts) ?? 0) + dt);
          const f = window.poise.player.frame;
          if (f !== stats.last) { stats.changes++; stats.last = f; }
        }
      }
    });
  });
  await page.goto(base);
  await page.getByRole('status', { name: 'Planner status' }).and(page.locator('[data-state="ready"]')).waitFor({ timeout: 60_000 });
  await page.evaluate(() => window.poise.restored);
  await page.getByRole('combobox', { name: 'Scenario' }).selectOption(opt.scenario);
  await page.waitForFunction((n) => window.poise.loadedScenario === n, opt.scenario, { timeout: 60_000 });
  const status = page.getByRole('status', { name: 'Planner status' });
  const plan = async () => {
    await page.getByRole('button', { name: 'Plan', exact: true }).click();
  };
  const planned = (timeout = 300_000) => page.waitForFunction(() => document.querySelector('[aria-label="Planner status"]')?.getAttribute('data-notice') === 'planned', undefined, { timeout });
  await plan();
  await planned();
  const threads = await status.getAttribute('data-threads').catch(() => null);

  // Measures for `seconds`, or until the running plan ends when `untilPlanned`.
  const measure = async (label, untilPlanned = false) => {
    await page.evaluate(() => {
      const s = window.__playback;
      Object.assign(s, { perFrame: new Map(), busy: 0, changes: 0, last: window.poise.player.frame, t0: performance.now(), on: true });
    });
    if (untilPlanned) await planned(seconds * 1000).catch(() => {});
    else await page.waitForTimeout(seconds * 1000);
    return page.evaluate((lbl) => {
      const s = window.__playback;
      s.on = false;
      const elapsed = (performance.now() - s.t0) / 1000;
      const per = [...s.perFrame.values()].sort((a, b) => a - b);
      const q = (p) => (per.length ? per[Math.min(per.length - 1, Math.floor(p * per.length))] : 0);
      return {
        condition: lbl,
        seconds: elapsed,
        animation_frames_per_s: s.perFrame.size / elapsed,
        motion_frames_shown_per_s: s.changes / elapsed,
        main_thread_ms_per_frame_median: q(0.5),
        main_thread_ms_per_frame_p95: q(0.95),
        main_thread_ms_per_frame_max: per.length ? per[per.length - 1] : 0,
        main_thread_busy_fraction: s.busy / (elapsed * 1000),
      };
    }, label);
  };

  await page.evaluate(() => window.poise.player.clock.play());
  const idle = await measure('playing, planner idle');
  await plan();
  await page.waitForFunction(() => document.querySelector('[aria-label="Planner status"]')?.getAttribute('data-notice') !== 'planned');
  const busy = await measure(`playing while planning ${opt.scenario}`, true);
  await planned();
  if (errors.length) throw new Error(`the page reported errors:\n${errors.join('\n')}`);
  const ua = await page.evaluate(() => navigator.userAgent);
  const hwc = await page.evaluate(() => navigator.hardwareConcurrency);
  console.log(`${ua}\nhardwareConcurrency ${hwc}, planner threads ${threads ?? '?'}, window 1280 × 800, ${seconds} s per condition`);
  const rows = [idle, busy];
  const cols = [
    ['s', (r) => r.seconds.toFixed(1)],
    ['animation frames/s', (r) => r.animation_frames_per_s.toFixed(1)],
    ['motion frames shown/s', (r) => r.motion_frames_shown_per_s.toFixed(1)],
    ['main-thread ms/frame median', (r) => r.main_thread_ms_per_frame_median.toFixed(2)],
    ['p95', (r) => r.main_thread_ms_per_frame_p95.toFixed(2)],
    ['max', (r) => r.main_thread_ms_per_frame_max.toFixed(2)],
    ['main thread busy %', (r) => (100 * r.main_thread_busy_fraction).toFixed(1)],
  ];
  const table = [['condition', ...cols.map(([c]) => c)], ...rows.map((r) => [r.condition, ...cols.map(([, f]) => f(r))])];
  const ws = table[0].map((_, i) => Math.max(...table.map((row) => row[i].length)));
  for (const row of table) console.log(row.map((c, i) => (i === 0 ? c.padEnd(ws[i]) : c.padStart(ws[i]))).join('  '));
  mkdirSync(dirname(opt.json), { recursive: true });
  writeFileSync(opt.json, `${JSON.stringify({ scenario: opt.scenario, userAgent: ua, hardwareConcurrency: hwc, rows }, null, 2)}\n`);
  console.log(`wrote ${opt.json}`);
});

