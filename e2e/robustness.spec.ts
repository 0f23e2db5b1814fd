/**
 * Robustness of the app (issue 8): a panic in the planner becomes an error and the worker is
 * replaced with the project's session; the page asks only its own origin for anything while it
 * loads and plans, under its Content-Security-Policy; many plans in a row leave the bytes the
 * wasm heap holds where they were.
 */
import { test as base, expect, type Page } from '@playwright/test';
import { NON_ISOLATED_URL, openApp } from './helpers';

/**
 * Like `fixtures.ts`, every page error or console error fails the test, except those matching
 * `allowed`: the panic a test provokes (the module's panic hook writes it to the console, and a
 * rayon thread's trap is an uncaught "unreachable" in its worker, which Playwright reports as a
 * page error), or the CSP refusals a test provokes.
 */
const test = base.extend<{ page: Page; allowed: RegExp | null }>({
  allowed: [null, { option: true }],
  page: async ({ page, allowed }, use) => {
    const problems: string[] = [];
    page.on('pageerror', (e) => { if (!allowed?.test(e.message)) problems.push(`pageerror: ${e.message}`); });
    page.on('console', (m) => {
      if (m.type() === 'error' && !allowed?.test(m.text())) problems.push(`console error: ${m.text()}`);
    });
    await use(page);
    expect(problems, 'the page reported errors').toEqual([]);
  },
});

const SINGLE = NON_ISOLATED_URL;
const poise = (page: Page) => page.evaluate(() => (window as any).poise.loadedScenario as string | null);

test.describe('a panic in the planner', () => {
  test.use({ allowed: /robustness test panic|^(RuntimeError: )?unreachable$/ });
  for (const [label, url, onPool] of [['threads, on a pool thread', '/', true], ['single-threaded', SINGLE, false]] as const) {
    test(`becomes an error, and a new worker loads the project's scenario (${label})`, async ({ page }) => {
      await openApp(page, url);
      const build = await page.evaluate(() => (window as any).poise.planner.hello().then((i: { build: string }) => i.build));
      expect(build).toBe(onPool ? 'threads' : 'single');
      const error = await page.evaluate((pool) => (window as any).poise.planner.debugPanic('robustness test panic', pool)
        .then(() => 'no error', (e: Error) => e.message), onPool);
      expect(error).toMatch(/^the planner crashed \(panicked at .*lib\.rs.*robustness test panic\)$/);
      // onRestart: the new worker has the project's scenario again and draws its key pose.
      await expect.poll(() => poise(page), { timeout: 30_000 }).toBe('walk');
      const info = await page.evaluate(() => (window as any).poise.planner.hello());
      expect(info.build).toBe(build);
      const frames = await page.evaluate(async () => {
        const p = (window as any).poise;
        const r = await p.planner.plan(p.store.project.scenario, p.store.project, { time_budget_s: 0.5 });
        return r.motions.final.frames;
      });
      expect(frames).toBe(64);
    });
  }
});

test('a file the user brings is checked by the planner\'s readers, with the messages of poise check', async ({ page }) => {
  await openApp(page);
  const reports = await page.evaluate(async () => {
    const planner = (window as any).poise.planner;
    const enc = (t: string) => new TextEncoder().encode(t);
    const urdf = new Uint8Array(await (await fetch('characters/rocketbox_male.urdf')).arrayBuffer());
    return Promise.all([
      planner.checkFile('rocketbox_male.urdf', urdf),
      planner.checkFile('cut.urdf', urdf.slice(0, 1000)),
      planner.checkFile('pose.bvh', enc('HIERARCHY\nROOT Hips\n{\n OFFSET 0 NaN 0\n')),
      planner.checkFile('notes.txt', enc('hello')),
    ]);
  });
  expect(reports[0]).toMatchObject({ ok: true, kind: 'urdf', problems: [] });
  expect(reports[0].summary).toMatch(/^URDF robot "\S+": \d+ links, \d+ joints$/);
  expect(reports[1]).toMatchObject({ ok: false, kind: 'urdf', summary: '' });
  expect(reports[1].problems[0]).toMatchObject({ source: 'cut.urdf', location: expect.stringMatching(/^line \d+, column \d+$/) });
  expect(reports[2].problems[0]).toMatchObject({ source: 'pose.bvh', message: expect.stringContaining('MOTION') });
  expect(reports[3]).toMatchObject({ ok: false, kind: 'unknown' });
});

test.describe('the page', () => {
  // The two refusals this test provokes are logged by Chromium as console errors.
  test.use({ allowed: /^(Evaluating a string as JavaScript|Executing inline script) violates the following Content Security Policy/ });
test('loading and planning ask only the page\'s own origin, under a CSP that forbids inline scripts and eval', async ({ page }) => {
  const requests: string[] = [];
  page.on('request', (r) => requests.push(r.url()));
  page.context().on('request', (r) => requests.push(r.url())); // workers' requests too
  await openApp(page);
  const origin = new URL(page.url()).origin;
  const csp = await page.locator('meta[http-equiv="Content-Security-Policy"]').getAttribute('content');
  expect(csp).toContain("script-src 'self' 'wasm-unsafe-eval'");
  expect(csp).not.toContain("'unsafe-eval'");
  // A string run as code by the page (setTimeout with a string is eval) and an inline script are
  // refused. (Code Playwright evaluates itself is exempt from the page's CSP.)
  const evalRan = await page.evaluate(() => new Promise<boolean>((resolve) => {
    (window as any).__evaluated = false;
    (setTimeout as (code: string, ms: number) => number)('window.__evaluated = true', 0);
    setTimeout(() => resolve((window as any).__evaluated), 200);
  }));
  expect(evalRan).toBe(false);
  const inlineRan = await page.evaluate(() => new Promise<boolean>((resolve) => {
    (window as any).__inline = false;
    const s = document.createElement('script');
    s.textContent = 'window.__inline = true';
    document.addEventListener('securitypolicyviolation', () => resolve((window as any).__inline), { once: true });
    document.head.append(s);
    setTimeout(() => resolve((window as any).__inline), 2000);
  }));
  expect(inlineRan).toBe(false);
  await page.getByRole('button', { name: 'Plan', exact: true }).click();
  await expect(page.getByRole('status', { name: 'Planner status' })).toHaveAttribute('data-notice', 'planned', { timeout: 120_000 });
  const foreign = requests.filter((u) => !u.startsWith('data:') && !u.startsWith('blob:') && new URL(u).origin !== origin);
  expect(requests.length).toBeGreaterThan(5);
  expect(foreign, `requests to other origins (of ${requests.length})`).toEqual([]);
});
});

test('a hundred plans in a row leave the wasm heap where it was', async ({ page }, testInfo) => {
  test.setTimeout(240_000);
  await openApp(page);
  // walk is the smallest scenario (2 key poses, 64 frames); a 0.3 s budget keeps each plan short
  // (the optimisers stop at it), so the test runs the whole pipeline 100 times in about a minute.
  const runs = 100;
  const sizes = await page.evaluate(async (n) => {
    const p = (window as any).poise;
    const out: { memory: number; heap: number }[] = [];
    for (let i = 0; i < n; i++) {
      const r = await p.planner.plan(p.store.project.scenario, p.store.project, { time_budget_s: 0.3 });
      if (r.motions.final.frames !== 64) throw new Error(`plan ${i}: ${r.motions.final.frames} frames`);
      out.push({ memory: r.wasmMemoryBytes, heap: r.wasmHeapInUseBytes });
    }
    return out;
  }, runs);
  const mb = (b: number) => (b / 2 ** 20).toFixed(2);
  const heap = sizes.map((s) => s.heap);
  testInfo.annotations.push({ type: 'memory', description: `wasm heap in use after plan 1, 10, 100: ${heap[0]}, ${heap[9]}, ${heap[runs - 1]} bytes` });
  console.log(`wasm linear memory (MiB) after plan 1, 10, 100: ${mb(sizes[0].memory)} ${mb(sizes[9].memory)} ${mb(sizes[runs - 1].memory)}`);
  console.log(`wasm heap in use (bytes) after plan 1, 10, 100: ${heap[0]} ${heap[9]} ${heap[runs - 1]}; lowest ${Math.min(...heap)}, highest ${Math.max(...heap)}`);
  expect(sizes).toHaveLength(runs);
  expect(heap[0]).toBeGreaterThan(100_000);
  // The heap's bytes in use, not the linear memory's size: that is a high-water mark, and it grows
  // by a few pages now and then when one plan's peak is higher (the time budget stops the
  // optimisers at other iterations, two threads hold their workspaces at once), then stays. The
  // bytes in use move by a few bytes from plan to plan (the lengths of formatted numbers), so a
  // leak of even 100 bytes a plan, 9 000 bytes over these 90 plans, fails.
  expect(Math.abs(heap[runs - 1] - heap[9]), 'heap growth from plan 10 to plan 100 (bytes)').toBeLessThan(4096);
  expect(Math.max(...heap.slice(9)) - Math.min(...heap.slice(9)), 'heap range after plan 10 (bytes)').toBeLessThan(4096);
});
