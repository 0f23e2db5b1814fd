/**
 * Planning in the browser, end to end on the built-in scenarios: the worker loads the scenario
 * (scene and character drawn), Plan runs the real planner (progress per phase, three snapshots,
 * the result's metrics), Cancel stops it, and the exports download the plan's files.
 */
import { readFile } from 'node:fs/promises';
import type { Page } from '@playwright/test';
import { expect, test } from './fixtures';
import { changedFraction, changedPixels, NON_ISOLATED_URL, openApp, settle } from './helpers';

test.use({ viewport: { width: 1280, height: 720 } });

const poise = (page: Page) => ({
  get: <T>(f: string) => page.evaluate((k) => k.split('.').reduce((o: any, p) => o?.[p], (window as any).poise) as T, f),
});
const status = (page: Page) => page.getByRole('status', { name: 'Planner status' });

async function shot(page: Page) {
  await settle(page);
  await page.waitForTimeout(150);
  return page.screenshot();
}

/** Clicks Plan and waits for the notice `planned`; returns the plan's summary. */
async function planToEnd(page: Page) {
  await page.getByRole('button', { name: 'Plan', exact: true }).click();
  await expect(status(page)).toHaveAttribute('data-notice', 'planned', { timeout: 120_000 });
  return page.evaluate(() => (window as any).poise.lastPlan);
}

test('the page opens on walk with the scene and the character standing in the first key pose', async ({ page }, testInfo) => {
  const t0 = Date.now();
  await openApp(page);
  await page.evaluate(() => (window as any).poise.characterLoaded);
  const openMs = Date.now() - t0;
  testInfo.annotations.push({ type: 'timing', description: `walk drawn ${openMs} ms after navigation` });
  expect(openMs).toBeLessThan(10_000);
  await expect(page.getByRole('combobox', { name: 'Scenario' })).toHaveValue('walk');
  expect(await poise(page).get('loadedScenario')).toBe('walk');
  expect(await poise(page).get('shown')).toBe('pose');
  // the key-pose panel lists the scenario's two poses with their (detected) foot contacts
  const rows = page.getByRole('list', { name: 'Key pose timeline' }).getByRole('listitem');
  await expect(rows).toHaveCount(2);
  const project = await page.evaluate(() => (window as any).poise.store.project);
  const nv = (await page.evaluate(() => (window as any).poise.planner.hello())) && project.keyPoses[0].q.length;
  expect(nv).toBeGreaterThan(20);
  for (const n of [1, 2]) {
    await expect(page.getByRole('button', { name: `left foot contact in key pose ${n}` })).toHaveAttribute('aria-pressed', 'true');
    await expect(page.getByRole('button', { name: `right foot contact in key pose ${n}` })).toHaveAttribute('aria-pressed', 'true');
    await expect(page.getByRole('button', { name: `left hand contact in key pose ${n}` })).toHaveAttribute('aria-pressed', 'false');
  }
  await expect(page.locator('#frame')).toHaveText('1 / 1 · 0.00 s');

  const box = await page.evaluate(() => (window as any).poise.characterScreenBox());
  expect(box, 'the character has a place on screen').not.toBeNull();
  expect(box.height).toBeGreaterThan(150);
  const view = (await page.locator('#viewport').boundingBox())!;
  expect(box.y).toBeGreaterThanOrEqual(view.y - 1);
  expect(box.y + box.height).toBeLessThanOrEqual(view.y + view.height + 1);
  await page.waitForTimeout(300); // orbit damping
  const shown = await shot(page);
  await page.screenshot({ path: testInfo.outputPath('walk-open.png') });
  await page.evaluate(() => (window as any).poise.setCharacterVisible(false));
  const hidden = await shot(page);
  await page.evaluate(() => (window as any).poise.setCharacterVisible(true));
  expect(changedFraction(shown, hidden, box), 'pixels of the character box that show the character').toBeGreaterThan(0.05);
});

test('Plan walk runs to the end: 64 frames, three snapshots, metrics, progress per phase; scrubbing and overlays draw', async ({ page }, testInfo) => {
  await openApp(page);
  await page.evaluate(() => (window as any).poise.characterLoaded);
  const plan = await planToEnd(page);
  testInfo.annotations.push({ type: 'timing', description: `walk plan ${plan.elapsedMs.toFixed(0)} ms in the worker (${plan.report.threads} threads)` });
  console.log(`walk plan: ${plan.elapsedMs.toFixed(0)} ms, ${plan.report.threads} threads`);
  expect(plan.cancelled).toBe(false);
  expect(plan.frames).toBe(64);
  expect(plan.report.frames).toBe(64);
  await expect(page.locator('#frame')).toHaveText(/^1 \/ 64 · /);
  expect(await poise(page).get('player.ghosts')).toEqual(['initial', 'collision-free']);
  expect(await poise(page).get('shown')).toBe('plan');

  // the metrics panel shows the planner's own numbers
  const m = plan.report.metrics;
  await expect(page.locator('#metrics td[data-metric="frames"]')).toHaveText(/^64 @ /);
  await expect(page.locator('#metrics td[data-metric="rmsTorque"]')).toHaveText(`${m.rms_torque_nm.toFixed(1)} N·m`);
  await expect(page.locator('#metrics td[data-metric="rmsResidual"]')).toHaveText(`${m.rms_force_residual_pct_weight.toFixed(2)} % BW`);
  await expect(page.locator('#metrics td[data-metric="cones"]')).toHaveText(String(m.friction_cone_violations));
  expect(m.max_contact_limb_penetration_m).toBeDefined();
  await expect(page.locator('#metrics td[data-metric="contactLimbs"]')).toHaveText(`${(m.max_contact_limb_penetration_m! * 1000).toFixed(1)} mm`);
  // walk keeps every joint within its effort limit: the peak torque is below 100 % and no joint is named
  expect(m.max_torque_ratio).toBeGreaterThan(0.1);
  expect(m.max_torque_ratio).toBeLessThan(1);
  expect(m.torque_limit_by_joint).toEqual([]);
  await expect(page.locator('#metrics td[data-metric="peakTorque"]')).toHaveText(`${(m.max_torque_ratio! * 100).toFixed(0)} % of limit`);
  await expect(page.locator('#metrics td[data-metric="peakTorque"]')).toHaveAttribute('title', 'No joint over its torque limit');
  // the plotted per-frame series are the ones the summary was taken from
  const peaks = await page.evaluate(() => {
    const met = (window as any).poise.lastPlanMotion.metrics;
    const max = (a: Float64Array) => a.reduce((x, y) => Math.max(x, y), 0);
    return { torque: max(met.torqueRatio), limbs: max(met.contactLimbPenetration) };
  });
  expect(peaks.torque).toBeCloseTo(m.max_torque_ratio!, 9);
  expect(peaks.limbs).toBeCloseTo(m.max_contact_limb_penetration_m!, 9);
  await expect(page.locator('#metrics td[data-metric="planTime"]')).toHaveText(`${(plan.report.timings_ms.total / 1000).toFixed(2)} s`);

  // progress: messages came, every phase bar ended full
  expect(await poise(page).get<number>('progress.events')).toBeGreaterThan(2);
  const card = page.getByRole('region', { name: 'Planned' });
  await expect(card).toBeVisible();
  await expect(card).toHaveAttribute('data-phase', 'metrics');
  // the card ends on phase 3's own last iterate, not on the last (rate-limited) progress message
  await expect(card.locator('#progress-costs')).toContainText(`Phase 3 · balance, ${plan.report.phase3!.iterations} iterations (`);
  for (const name of ['Repair key poses', 'Phase 1 · interpolate', 'Phase 2 · collision-free', 'Phase 3 · balance', 'Metrics']) {
    await expect(card.locator(`[role="progressbar"][aria-label="${name}"]`)).toHaveAttribute('aria-valuenow', '100');
  }
  // finished, the card drops its full bars and keeps the summary: it covers less of the view
  await expect(card.locator('#progress-phases')).toBeHidden();
  await expect(card.locator('#progress-costs')).toBeVisible();
  // (walk's note, that the landing foot ends off its spot, comes on top)
  const notes = (await card.locator('#progress-notes').boundingBox())?.height ?? 0;
  expect((await card.boundingBox())!.height - notes).toBeLessThan(110);
  await page.screenshot({ path: testInfo.outputPath('walk-planned.png') });

  // scrubbing changes the drawn frame; overlays draw
  const view = (await page.locator('#viewport').boundingBox())!;
  const first = await shot(page);
  await page.getByRole('slider', { name: 'Time' }).fill(String(plan.report.per_frame.t[40]));
  await expect.poll(() => poise(page).get<number>('player.frame')).toBe(40);
  const later = await shot(page);
  await page.screenshot({ path: testInfo.outputPath('walk-frame40.png') });
  expect(changedFraction(first, later, view), 'frame 40 differs from frame 0').toBeGreaterThan(0.002);
  // the joint torque plot names the frame's most loaded joint, as the planner measured it
  const worst: number = plan.report.per_frame.final.torque_worst_joint[40];
  const names = await poise(page).get<string[]>('player.character.jointNames');
  await expect(page.locator('.plot[data-plot="torque"] .plot-readout'))
    .toHaveText(`${names[worst]} ${Math.round(plan.report.per_frame.final.torque_ratio[40] * 100)} %`);
  for (const id of ['forces', 'com', 'contacts', 'ghosts']) {
    await page.evaluate((i) => (window as any).poise.player.setOverlay(i, false), id);
    const off = await shot(page);
    await page.evaluate((i) => (window as any).poise.player.setOverlay(i, true), id);
    const on = await shot(page);
    expect(changedPixels(off, on, view, 20).changed, `overlay ${id} draws on the planned motion`).toBeGreaterThan(100);
  }
  await page.screenshot({ path: testInfo.outputPath('walk-overlays.png') });
});

test('exports of the plan download: motion CSV (header, 64 frames), GLB, BVH, URDF, result JSON, motion JSON', async ({ page }, testInfo) => {
  await openApp(page);
  await expect(page.getByRole('button', { name: 'Motion CSV' })).toBeDisabled();
  await planToEnd(page);
  const download = async (name: string) => {
    const d = page.waitForEvent('download');
    await page.getByRole('button', { name, exact: true }).click();
    const file = await d;
    const path = testInfo.outputPath(file.suggestedFilename());
    await file.saveAs(path);
    return { name: file.suggestedFilename(), bytes: await readFile(path) };
  };
  const csv = await download('Motion CSV');
  expect(csv.name).toBe('poise-walk.csv');
  const text = csv.bytes.toString('utf8');
  expect(text.startsWith('t,base_x,base_y,base_z,base_qx')).toBe(true);
  expect(text.trimEnd().split('\n')).toHaveLength(65);
  const glb = await download('GLB animation');
  expect(glb.name).toBe('poise-walk.glb');
  expect(glb.bytes.subarray(0, 4).toString('latin1')).toBe('glTF');
  const bvh = await download('BVH');
  expect(bvh.name).toBe('poise-walk.bvh');
  expect(bvh.bytes.toString('utf8')).toMatch(/^HIERARCHY[\s\S]*Frames: 64/);
  const urdf = await download('URDF');
  expect(urdf.bytes.toString('utf8')).toContain('<robot');
  const json = await download('Result JSON');
  expect(json.name).toBe('poise-walk.result.json');
  expect(JSON.parse(json.bytes.toString('utf8'))).toMatchObject({ format: 'poise-result', scenario: 'walk', frames: 64 });
  const motion = await download('Motion JSON');
  expect(motion.name).toBe('poise-walk.motion.json');
  expect(JSON.parse(motion.bytes.toString('utf8'))).toMatchObject({ format: 'poise-motion', version: 1, scenario: 'walk', motion: { frames: 64 } });
  // and <poise-player> plays it
  await page.route('**/exported.motion.json', (r) => r.fulfill({ body: motion.bytes, contentType: 'application/json' }));
  await page.goto('/embed-example.html');
  await page.evaluate(() => {
    const e = document.createElement('poise-player');
    e.id = 'exported';
    e.setAttribute('src', 'exported.motion.json');
    document.body.append(e);
  });
  await expect.poll(() => page.evaluate(() => [(document.getElementById('exported') as any).state, (document.getElementById('exported') as any).frames]))
    .toEqual(['ready', 64]);
});

test('switching the scenario to climb loads its scene and key poses; undo goes back to walk', async ({ page }, testInfo) => {
  await openApp(page);
  await page.evaluate(() => (window as any).poise.characterLoaded);
  await page.getByRole('combobox', { name: 'Scenario' }).selectOption('climb');
  await expect.poll(() => poise(page).get('loadedScenario'), { timeout: 30_000 }).toBe('climb');
  await expect.poll(() => poise(page).get('shown')).toBe('pose');
  expect(await poise(page).get<number>('sceneTriangles')).toBeGreaterThan(10);
  const rows = page.getByRole('list', { name: 'Key pose timeline' }).getByRole('listitem');
  expect(await rows.count()).toBeGreaterThan(2);
  await page.waitForTimeout(300);
  const view = (await page.locator('#viewport').boundingBox())!;
  const withScene = await shot(page);
  await page.screenshot({ path: testInfo.outputPath('climb-open.png') });
  await page.evaluate(() => (window as any).poise.setSceneVisible(false));
  const without = await shot(page);
  await page.evaluate(() => (window as any).poise.setSceneVisible(true));
  expect(changedFraction(withScene, without, view), 'the climbing wall covers part of the view').toBeGreaterThan(0.03);
  const box = await page.evaluate(() => (window as any).poise.characterScreenBox());
  expect(box.height).toBeGreaterThan(60);

  await page.getByRole('button', { name: 'Undo' }).click();
  await expect(page.getByRole('combobox', { name: 'Scenario' })).toHaveValue('walk');
  await expect.poll(() => poise(page).get('loadedScenario'), { timeout: 30_000 }).toBe('walk');
  await expect(rows).toHaveCount(2);
  await expect.poll(() => poise(page).get<number>('sceneTriangles')).toBe(0);
});

test('a key pose picked out of view is brought into view, from the same direction and distance; one in view moves nothing', async ({ page }) => {
  await openApp(page);
  await page.getByRole('combobox', { name: 'Scenario' }).selectOption('climb');
  await expect.poll(() => poise(page).get('loadedScenario'), { timeout: 30_000 }).toBe('climb');
  await expect.poll(() => poise(page).get('shown')).toBe('pose');
  const view = (await page.locator('#viewport').boundingBox())!;
  const inView = (b: { x: number; y: number; width: number; height: number }) =>
    b.x >= view.x - 1 && b.y >= view.y - 1 && b.x + b.width <= view.x + view.width + 1 && b.y + b.height <= view.y + view.height + 1;
  const pick = async (n: number) => {
    await page.getByRole('button', { name: `Key pose ${n}`, exact: true }).click();
    await expect.poll(() => poise(page).get('poseEditor.shownPose.index')).toBe(n - 1);
    await settle(page);
    return page.evaluate(() => (window as any).poise.characterScreenBox());
  };
  // The camera: its position, and its offset from the orbit target (three.js frame).
  const camera = () => page.evaluate(() => {
    const v = (window as any).poise.viewport;
    const [p, t] = [v.camera.position, v.controls.target];
    return { p: [p.x, p.y, p.z], d: [p.x - t.x, p.y - t.y, p.z - t.z] };
  });
  const first = await pick(2);
  expect(inView(first), `key pose 2 at ${JSON.stringify(first)}, the view ${JSON.stringify(view)}`).toBe(true);
  const before = await camera();
  const again = await pick(1); // low on the wall too: the camera stays
  expect(inView(again)).toBe(true);
  const still = await camera(); // (orbit damping recomputes the camera: equal to rounding)
  still.p.forEach((c, i) => expect(c).toBeCloseTo(before.p[i], 6));
  // Key pose 12 is high on the wall: from that view its head and arms are above it.
  const high = await pick(12);
  expect(inView(high), `key pose 12 at ${JSON.stringify(high)}, the view ${JSON.stringify(view)}`).toBe(true);
  const after = await camera();
  expect(Math.hypot(...after.p.map((c, i) => c - before.p[i])), 'the camera moved (m)').toBeGreaterThan(0.1);
  after.d.forEach((c, i) => expect(c).toBeCloseTo(before.d[i], 6));
});

test('a scenario with view_from (push) opens looking from its side; walk goes back to the default view', async ({ page }) => {
  await openApp(page);
  const dir = () => page.evaluate(() => (window as any).poise.viewport.viewDirection as number[]);
  const unit = (v: number[]) => v.map((x) => x / Math.hypot(...v));
  const near = (a: number[], b: number[]) => a.every((x, i) => Math.abs(x - b[i]) < 1e-6);
  const initial = await dir();
  expect(near(initial, unit([2.8, -3.6, 1.9])), `${initial}`).toBe(true);
  await page.getByRole('combobox', { name: 'Scenario' }).selectOption('push');
  await expect.poll(() => poise(page).get('loadedScenario'), { timeout: 30_000 }).toBe('push');
  expect(near(await dir(), unit([3.0, -1.0, 1.2])), `${await dir()}`).toBe(true);
  await expect.poll(() => poise(page).get('shown')).toBe('pose');
  expect(await poise(page).get<number>('sceneTriangles')).toBe(12); // the box
  await page.getByRole('button', { name: 'Undo' }).click();
  await expect.poll(() => poise(page).get('loadedScenario'), { timeout: 30_000 }).toBe('walk');
  expect(near(await dir(), initial), `${await dir()}`).toBe(true);
});

test('truck opens with its scene see-through so the character inside shows; the switch makes it opaque; walk opens opaque', async ({ page }, testInfo) => {
  await openApp(page);
  const toggle = page.getByRole('checkbox', { name: 'See-through scene' });
  await expect(toggle).not.toBeChecked();
  await page.getByRole('combobox', { name: 'Scenario' }).selectOption('truck');
  await expect.poll(() => poise(page).get('loadedScenario'), { timeout: 30_000 }).toBe('truck');
  await expect.poll(() => poise(page).get('shown')).toBe('pose');
  await expect(toggle).toBeChecked();
  expect(await poise(page).get('sceneSeeThrough')).toBe(true);
  // How much of the character's box changes when the character is hidden: little when the
  // truck's walls cover it.
  const box = await page.evaluate(() => (window as any).poise.characterScreenBox());
  expect(box.height).toBeGreaterThan(20);
  const characterShows = async () => {
    const withCharacter = await shot(page);
    await page.evaluate(() => (window as any).poise.setCharacterVisible(false));
    const without = await shot(page);
    await page.evaluate(() => (window as any).poise.setCharacterVisible(true));
    return changedFraction(withCharacter, without, box);
  };
  const through = await characterShows();
  await page.screenshot({ path: testInfo.outputPath('truck-see-through.png') });
  await toggle.uncheck();
  expect(await poise(page).get('sceneSeeThrough')).toBe(false);
  const opaque = await characterShows();
  await page.screenshot({ path: testInfo.outputPath('truck-opaque.png') });
  console.log(`truck: the character changes ${(100 * through).toFixed(1)} % of its box see-through, ${(100 * opaque).toFixed(1)} % opaque`);
  expect(through).toBeGreaterThan(0.1);
  expect(through).toBeGreaterThan(2 * opaque);
  await page.getByRole('combobox', { name: 'Scenario' }).selectOption('walk');
  await expect.poll(() => poise(page).get('loadedScenario'), { timeout: 30_000 }).toBe('walk');
  await expect(toggle).not.toBeChecked();
});

for (const isolated of [true, false]) {
  test(`Cancel during a climb plan stops it and walk plans afterwards (${isolated ? 'threads' : 'single-threaded'})`, async ({ page }, testInfo) => {
    await openApp(page, isolated ? '/' : NON_ISOLATED_URL);
    await page.getByRole('combobox', { name: 'Scenario' }).selectOption('climb');
    await expect.poll(() => poise(page).get('loadedScenario'), { timeout: 30_000 }).toBe('climb');
    await page.getByRole('button', { name: 'Plan', exact: true }).click();
    await expect(status(page)).toHaveAttribute('data-notice', 'planning');
    if (isolated) await expect.poll(() => poise(page).get<number>('progress.events'), { timeout: 30_000 }).toBeGreaterThan(3);
    else await page.waitForTimeout(1500);
    await page.screenshot({ path: testInfo.outputPath(`climb-planning-${isolated ? 'mt' : 'st'}.png`) });
    // The page's own part, timed in the page: from the click event to the notice changing
    // (Playwright's click and polling add their own waits to the wall time below).
    await page.evaluate(() => {
      const w = window as unknown as { cancelTiming: { click?: number; notice?: number } };
      w.cancelTiming = {};
      document.getElementById('cancel')!.addEventListener('click', (e) => { w.cancelTiming.click = e.timeStamp; }, { capture: true, once: true });
      const status = document.querySelector('[aria-label="Planner status"]')!;
      new MutationObserver((_, o) => {
        if (status.getAttribute('data-notice') === 'cancelled') { w.cancelTiming.notice = performance.now(); o.disconnect(); }
      }).observe(status, { attributes: true, attributeFilter: ['data-notice'] });
    });
    const t0 = Date.now();
    await page.getByRole('button', { name: 'Cancel' }).click();
    // Far sooner than the plan would have ended (climb takes 10–25 s here): a cancel that waited
    // for the plan would fail. How soon is timed, not asserted: on a slow 2-core guest 0.3–0.45 s,
    // of which the planner's own stop (below) is 25–40 ms; the rest is the page's: the click and
    // the cancel message waiting for busy threads, copying the result out and drawing it.
    await expect(status(page)).toHaveAttribute('data-notice', 'cancelled', { timeout: 5000 });
    const stopMs = Date.now() - t0;
    const inPage = await page.evaluate(() => (window as unknown as { cancelTiming: { click: number; notice: number } }).cancelTiming);
    console.log(`cancel (${isolated ? 'threads' : 'single'}): ${stopMs} ms from the click to the cancelled notice; `
      + `${(inPage.notice - inPage.click).toFixed(0)} ms in the page, from the click event`);
    testInfo.annotations.push({ type: 'timing', description: `cancel took ${stopMs} ms` });
    await expect(page.getByRole('button', { name: 'Plan', exact: true })).toBeEnabled();
    if (isolated) {
      // the plan came back with its best so far, flagged
      const r = await page.evaluate(() => (window as any).poise.lastPlan);
      expect(r.cancelled).toBe(true);
      expect(r.report.phase3?.iterations ?? 0).toBeLessThan(300); // it stopped before phase 3's end
      expect(r.report.cancelled).toBe(true);
      // The planner's own part of it: from the worker's cancel to the plan's return.
      expect(r.report.cancel_to_return_ms).toBeGreaterThanOrEqual(0);
      console.log(`cancel (threads): the planner returned ${r.report.cancel_to_return_ms} ms after the worker's cancel`);
      testInfo.annotations.push({ type: 'timing', description: `the planner stopped in ${r.report.cancel_to_return_ms} ms` });
      await expect(page.getByRole('region', { name: /^Cancelled/ })).toBeVisible();
      // a cancelled plan's card keeps its bars: they show where it stopped
      await expect(page.getByRole('progressbar', { name: 'Phase 3 · balance' })).toBeVisible();
      expect(await poise(page).get('player.ghosts')).toEqual(['initial', 'collision-free']);
    }
    await page.screenshot({ path: testInfo.outputPath(`climb-cancelled-${isolated ? 'mt' : 'st'}.png`) });
    // the app keeps working: walk plans
    await page.getByRole('combobox', { name: 'Scenario' }).selectOption('walk');
    await expect.poll(() => poise(page).get('loadedScenario'), { timeout: 30_000 }).toBe('walk');
    const plan = await planToEnd(page);
    expect(plan.frames).toBe(64);
    console.log(`walk plan after cancel (${isolated ? 'threads' : 'single'}): ${plan.elapsedMs.toFixed(0)} ms`);
  });
}

test('the whole climb scenario (481 frames) plans to the end in the threaded build', async ({ page }, testInfo) => {
  test.setTimeout(180_000);
  await openApp(page);
  await page.getByRole('combobox', { name: 'Scenario' }).selectOption('climb');
  await expect.poll(() => poise(page).get('loadedScenario'), { timeout: 30_000 }).toBe('climb');
  // Count the page's animation frames while the planner runs (the page must stay responsive).
  await page.evaluate(() => {
    const w = window as any;
    w.rafCount = 0;
    const tick = () => { w.rafCount++; w.rafId = requestAnimationFrame(tick); };
    w.rafId = requestAnimationFrame(tick);
  });
  const plan = await planToEnd(page);
  const frames = await page.evaluate(() => { const w = window as any; cancelAnimationFrame(w.rafId); return w.rafCount as number; });
  const fps = frames / (plan.elapsedMs / 1000);
  console.log(`climb plan: ${plan.elapsedMs.toFixed(0)} ms, ${plan.report.threads} threads, ${plan.frames} frames; `
    + `the page ran ${fps.toFixed(0)} animation-frame callbacks/s meanwhile (nothing was playing)`);
  expect(fps).toBeGreaterThan(5); // the main thread was never blocked by the planner
  testInfo.annotations.push({ type: 'timing', description: `climb plan ${plan.elapsedMs.toFixed(0)} ms` });
  expect(plan.frames).toBe(plan.report.frames);
  await page.screenshot({ path: testInfo.outputPath('climb-planned.png') });
});

test('the worker warms the module up once, and a plan clicked during the warm-up waits for it and plans to the end', async ({ page }) => {
  test.setTimeout(120_000);
  await openApp(page);
  // The planner's worker is the one whose global scope carries the warm-up log (the rayon pool's are not).
  type WarmUps = { files: string[]; running: boolean };
  const plannerWorker = async () => {
    for (const w of page.workers()) {
      if (await w.evaluate(() => 'poiseWarmUps' in globalThis).catch(() => false)) return w;
    }
    return null;
  };
  await expect.poll(async () => (await plannerWorker()) !== null, { timeout: 10_000 }).toBe(true);
  const worker = (await plannerWorker())!;
  const warmUps = () => worker.evaluate(() => (globalThis as unknown as { poiseWarmUps: WarmUps }).poiseWarmUps);
  // Walk's warm-up starts a second after walk loads: click Plan while it runs.
  await expect.poll(warmUps, { timeout: 15_000, intervals: [5] }).toEqual({ files: ['walk.json'], running: true });
  const plan = await planToEnd(page);
  expect(plan.cancelled).toBe(false);
  expect(plan.frames).toBe(64);
  expect(plan.report.phase3.iterations).toBeGreaterThan(3); // the user's plan, not the warm-up's 3 iterations
  expect((await warmUps()).running).toBe(false);

  // Another scenario is not warmed up again.
  await page.getByRole('combobox', { name: 'Scenario' }).selectOption('climb');
  await expect.poll(() => poise(page).get('loadedScenario'), { timeout: 30_000 }).toBe('climb');
  await page.waitForTimeout(1500);
  expect(await warmUps()).toEqual({ files: ['walk.json'], running: false });
});

test('planner settings reach the plan (friction, iterations, seed); a value out of range is named and changes nothing; undo', async ({ page }) => {
  await openApp(page);
  await page.getByText('Planner settings').click();
  const friction = page.getByRole('spinbutton', { name: 'Friction μ' });
  const iterations = page.getByRole('spinbutton', { name: 'Iterations' });
  const seed = page.getByRole('spinbutton', { name: 'Seed' });
  const settings = () => poise(page).get<Record<string, unknown>>('store.project.settings');
  await expect(friction).toHaveAttribute('placeholder', "scenario's");

  await friction.fill('5');
  await friction.press('Tab');
  await expect(page.getByRole('alert').filter({ hasText: 'Friction' })).toHaveText("Friction must be between 0.05 and 2, got 5; the project keeps the scenario's value.");
  await expect(friction).toHaveAttribute('aria-invalid', 'true');
  expect(await settings()).toEqual({});
  // Another field's edit leaves the one being corrected as the user typed it, with its message.
  await iterations.fill('20');
  await iterations.press('Tab');
  expect(await settings()).toEqual({ iterations: 20 });
  await expect(friction).toHaveValue('5');
  await expect(friction).toHaveAttribute('aria-invalid', 'true');
  await expect(page.getByRole('alert').filter({ hasText: 'Friction' })).toBeVisible();

  await friction.fill('0.3');
  await friction.press('Tab');
  await expect(page.getByRole('alert').filter({ hasText: 'Friction' })).toHaveCount(0);
  await seed.fill('7');
  await seed.press('Tab');
  await page.getByRole('combobox', { name: 'At key poses' }).selectOption('zero');
  expect(await settings()).toEqual({ iterations: 20, friction: 0.3, seed: 7, keyVelocities: 'zero' });
  await expect(friction).not.toHaveAttribute('aria-invalid', 'true');

  const plan = await planToEnd(page);
  expect(plan.report.phase3.iterations).toBeLessThanOrEqual(20);
  expect(plan.report.seed).toBe(7);
  // The friction coefficient of every active contact of every frame (0 where a point is not in contact).
  const mu = await page.evaluate(() => {
    const m = (window as any).poise.lastPlanMotion;
    return Array.from(m.friction as Float64Array).filter((_, i) => m.contactActive[i] === 1);
  });
  expect(mu.length).toBeGreaterThan(64);
  for (const m of mu) expect(m).toBeCloseTo(0.3, 12);

  // Undo the four edits: the fields show the scenario's again.
  for (let i = 0; i < 4; i++) await page.getByRole('button', { name: 'Undo' }).click();
  expect(await settings()).toEqual({});
  await expect(friction).toHaveValue('');
  await expect(iterations).toHaveValue('');
});
