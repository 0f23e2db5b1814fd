// The page's first plan of a scenario through the app's Plan button, in headless Chromium (issue 6:
// truck in the browser at most 10 ms per frame). Serves the production build in dist/ with
// `vite preview`; for each run a fresh page (a fresh module, so V8 compiles it anew) opens the app,
// picks the scenario, waits --wait seconds after it has loaded (0: clicks at once, as an impatient
// user), clicks Plan and reads the plan's
// time from the page (`poise.lastPlan.elapsedMs`, the worker's time from request to result).
// With --replan, each run then drags a free hand or foot of the middle key pose by 8 cm (as the
// e2e drag test does) and clicks Plan again: the warm re-plan after a local edit, timed the same
// way; --replans N does that N times in the same page (the drag alternately out and back).
// Prints the table and writes JSON. Builds nothing: run `npm run build` first. Usage:
//   node scripts/bench-first-plan.mjs [--scenario truck] [--wait 0,3] [--runs 3] [--port 4194]
//                                     [--replan] [--replans 1] [--json bench-out/first-plan.json]
import { existsSync, mkdirSync, writeFileSync } from 'node:fs';
import { dirname } from 'node:path';
import { parseArgs } from 'node:util';
import { withPreviewBrowser } from './browser.mjs';

const { values: opt } = parseArgs({
  options: {
    scenario: { type: 'string', default: 'truck' },
    wait: { type: 'string', default: '0,3' },
    runs: { type: 'string', default: '3' },
    port: { type: 'string', default: '4194' },
    replan: { type: 'boolean', default: false },
    replans: { type: 'string', default: '1' },
    json: { type: 'string', default: 'bench-out/first-plan.json' },
  },
});
process.chdir(new URL('..', import.meta.url).pathname);
if (!existsSync('dist/index.html')) {
  console.error('dist/index.html is missing: run `npm run build` first');
  process.exit(2);
}
const waits = opt.wait.split(',').map(Number);
const runs = Number(opt.runs);
if (waits.some((w) => !(w >= 0)) || !(Number.isInteger(runs) && runs > 0)) {
  console.error(`--wait must be a list of seconds ≥ 0 and --runs a positive integer, got "${opt.wait}" and "${opt.runs}"`);
  process.exit(2);
}

await withPreviewBrowser(opt.port, async (browser, base) => {
  const rows = [];
  let env = null;
  for (const wait of waits) {
    for (let run = 1; run <= runs; run++) {
      const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
      const page = await context.newPage();
      const errors = [];
      page.on('pageerror', (e) => errors.push(e.message));
      await page.goto(base);
      await page.getByRole('status', { name: 'Planner status' }).and(page.locator('[data-state="ready"]')).waitFor({ timeout: 60_000 });
      await page.evaluate(() => window.poise.restored);
      await page.getByRole('combobox', { name: 'Scenario' }).selectOption(opt.scenario);
      await page.waitForFunction((n) => window.poise.loadedScenario === n, opt.scenario, { timeout: 60_000 });
      await page.waitForTimeout(wait * 1000);
      await page.getByRole('button', { name: 'Plan', exact: true }).click();
      await page.waitForFunction(() => document.querySelector('[aria-label="Planner status"]')?.getAttribute('data-notice') === 'planned', undefined, { timeout: 300_000 });
      const r = await page.evaluate(() => {
        const p = window.poise.lastPlan;
        return { elapsedMs: p.elapsedMs, frames: p.frames, threads: p.report.threads, iterations: p.report.phase3?.iterations ?? null };
      });
      if (opt.replan) {
        const poses = await page.evaluate(() => window.poise.store.project.keyPoses.map((k) => k.contacts));
        const mid = Math.floor(poses.length / 2);
        const free = ['left_hand', 'right_hand', 'left_foot', 'right_foot']
          .find((l) => !poses[mid].some((c) => c.limb === l && c.active)) ?? 'right_hand';
        // Each re-plan follows a drag of the same limb (alternately out and back), from the last plan.
        let last = r.elapsedMs;
        const replans = [];
        for (let k = 0; k < Number(opt.replans); k++) {
          const sign = k % 2 === 0 ? 1 : -1;
          // (another key pose first: selecting the one already selected shows nothing new)
          if (k > 0) await page.getByRole('button', { name: `Key pose ${mid}`, exact: true }).click();
          await page.getByRole('button', { name: `Key pose ${mid + 1}`, exact: true }).click();
          // (the editor drags the pose on screen: wait until that is this one)
          await page.waitForFunction((i) => window.poise.shown === 'pose' && window.poise.poseEditor.shownPose?.index === i, mid);
          // (the drag button toggles: pressed again, it would put the gizmo away)
          if (!(await page.evaluate(() => window.poise.poseEditor.handlePosition()))) {
            await page.getByRole('button', { name: `Drag ${free.replace('_', ' ')}` }).click();
          }
          await page.evaluate(async (sgn) => {
            const e = window.poise.poseEditor;
            const h = e.handlePosition();
            return e.dragTo([h[0] + sgn * 0.04, h[1] - sgn * 0.04, h[2] + sgn * 0.06]);
          }, sign);
          await page.getByRole('button', { name: 'Plan', exact: true }).click();
          await page.waitForFunction((ms) => window.poise.lastPlan?.elapsedMs !== ms
            && document.querySelector('[aria-label="Planner status"]')?.getAttribute('data-notice') === 'planned', last, { timeout: 300_000 });
          const again = await page.evaluate(() => {
            const p = window.poise.lastPlan;
            return { ms: p.elapsedMs, segments: p.report.phase3?.reoptimised_segments ?? null, start: p.report.phase3?.start ?? null, timings: p.report.timings_ms ?? null, repair_ms: p.report.repair_ms ?? null, wall_ms: p.report.wall_ms ?? null, iterations: p.report.phase3?.iterations ?? null };
          });
          last = again.ms;
          replans.push(again);
        }
        const again = replans[0];
        Object.assign(r, { replan_ms: again.ms, replan_segments: again.segments, replan_start: again.start, replan_timings_ms: again.timings, replan_repair_ms: again.repair_ms, replan_iterations: again.iterations, replan_limb: free, replan_pose: mid, replans_ms: replans.map((a) => a.ms), replans: replans.slice(1) });
      }
      env ??= await page.evaluate(() => ({ userAgent: navigator.userAgent, hardwareConcurrency: navigator.hardwareConcurrency }));
      if (errors.length) throw new Error(`the page reported errors:\n${errors.join('\n')}`);
      rows.push({ scenario: opt.scenario, wait_s: wait, run, ...r, ms_per_frame: r.elapsedMs / r.frames });
      await context.close();
    }
  }
  console.log(`${env.userAgent}\nhardwareConcurrency ${env.hardwareConcurrency}, planner threads ${rows[0].threads}; a fresh page per run`);
  const head = ['scenario', 'wait after load s', 'run', 'frames', 'phase-3 iterations', 'plan ms', 'ms/frame'];
  const cells = (r) => [r.scenario, String(r.wait_s), String(r.run), String(r.frames), String(r.iterations ?? '–'), r.elapsedMs.toFixed(0), r.ms_per_frame.toFixed(2)];
  const more = (r) => [r.replans_ms.map((ms) => ms.toFixed(0)).join(', '), (r.replan_segments ?? []).map((s) => s + 1).join(',') || '–', r.replan_start ?? '–'];
  const table = opt.replan
    ? [[...head, 're-plan ms (each)', 'segments', 'phase 3 from'], ...rows.map((r) => [...cells(r), ...more(r)])]
    : [head, ...rows.map(cells)];
  const ws = table[0].map((_, i) => Math.max(...table.map((row) => row[i].length)));
  for (const row of table) console.log(row.map((c, i) => (i === 0 ? c.padEnd(ws[i]) : c.padStart(ws[i]))).join('  '));
  mkdirSync(dirname(opt.json), { recursive: true });
  writeFileSync(opt.json, `${JSON.stringify({ ...env, rows }, null, 2)}\n`);
  console.log(`wrote ${opt.json}`);
});
