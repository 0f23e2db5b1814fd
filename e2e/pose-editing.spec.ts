/**
 * Editing a key pose in the view: drag an end-effector with the gizmo (the planner's IK keeps the
 * other contacts put), watch the static balance answer change, undo the drag.
 */
import type { Page } from '@playwright/test';
import { expect, test } from './fixtures';
import { openApp, pickScenario } from './helpers';

const state = (page: Page) => page.evaluate(() => {
  const w = (window as any).poise;
  return { project: w.store.project, balance: w.poseEditor.balance, steps: w.poseEditor.dragSteps as number };
});
/** The shown pose's foot contact points (planner world, m), flattened. */
const feet = (page: Page) => page.evaluate(() => {
  const w = (window as any).poise, m = w.player.motion, c = w.player.character;
  return c.contactPoints.flatMap((p: any, i: number) =>
    p.limb.endsWith('foot') ? [0, 1, 2].map((k) => m.contactPositions[3 * i + k]) : []) as number[];
});
const balance = (page: Page) => page.getByRole('status', { name: 'Static balance' });
const chip = (page: Page, limb: string, pose: number) =>
  page.getByRole('button', { name: `${limb} contact in key pose ${pose}` });

test('the static balance of the shown key pose flips when the support changes', async ({ page }) => {
  await openApp(page);
  // Walk's first key pose stands on both feet.
  await expect(balance(page)).toHaveAttribute('data-balanced', 'true');
  await expect(balance(page)).toContainText('inside the support polygon');
  // On one foot, the centre of mass (between the feet) is outside that foot's polygon.
  await chip(page, 'left foot', 1).click();
  await expect(balance(page)).toHaveAttribute('data-balanced', 'false');
  await expect(balance(page)).toHaveAttribute('data-verdict', 'com_outside_support');
  await expect(balance(page)).toContainText('outside the support polygon');
  await chip(page, 'right foot', 1).click();
  await expect(balance(page)).toHaveAttribute('data-verdict', 'no_contact');
  await page.keyboard.press('Control+z');
  await page.keyboard.press('Control+z');
  await expect(balance(page)).toHaveAttribute('data-balanced', 'true');
});

test("the shown key pose's static balance uses the friction of the planner settings, before any plan", async ({ page }) => {
  await openApp(page);
  // The friction coefficient each active contact point of the shown pose was balanced with.
  const mu = () => page.evaluate(() => {
    const m = (window as any).poise.player.motion;
    return [...new Set(Array.from(m.friction as Float64Array).filter((_, i) => m.contactActive[i] === 1))];
  });
  const scenarios = await mu();
  expect(scenarios).toHaveLength(1);
  expect(scenarios[0]).not.toBeCloseTo(0.3, 6);
  await page.getByText('Planner settings').click();
  const friction = page.getByRole('spinbutton', { name: 'Friction μ' });
  await friction.fill('0.3');
  await friction.press('Tab');
  await expect.poll(mu).toEqual([0.3]);
  await expect(balance(page)).toHaveAttribute('data-balanced', 'true');
  await page.getByRole('button', { name: 'Undo' }).click();
  await expect.poll(mu).toEqual(scenarios);
});

test('dragging a hand with the mouse moves it, keeps the feet, and undoes in one step', async ({ page }, testInfo) => {
  await openApp(page);
  const before = (await state(page)).project.keyPoses[0];
  const feetBefore = await feet(page);
  const drag = page.getByRole('button', { name: 'Drag right hand' });
  await drag.click();
  await expect(drag).toHaveAttribute('aria-pressed', 'true');
  const at = await page.evaluate(() => (window as any).poise.poseEditor.handleScreenPosition());
  const start = await page.evaluate(() => (window as any).poise.poseEditor.handlePosition());
  expect(at).not.toBeNull();
  const box = (await page.getByRole('img', { name: '3D view of the character and scene' }).boundingBox())!;
  // Grab the gizmo's centre and move the mouse up and sideways, as a user would.
  await page.mouse.move(box.x + at.x, box.y + at.y);
  await page.mouse.down();
  for (let i = 1; i <= 8; i++) await page.mouse.move(box.x + at.x - 5 * i, box.y + at.y - 8 * i, { steps: 2 });
  await expect.poll(async () => (await state(page)).steps).toBeGreaterThan(0);
  await page.mouse.up();
  await expect.poll(async () => (await state(page)).project.keyPoses[0].q).not.toEqual(before.q);
  await page.screenshot({ path: 'test-results/pose-drag-after.png' });
  const after = (await state(page)).project.keyPoses[0];
  expect(after.contacts).toEqual(before.contacts); // a free hand: no contact target added
  // The hand went where the mouse took it (up, in the view), the feet stayed where they were.
  const moved = await page.evaluate(() => (window as any).poise.poseEditor.handlePosition());
  testInfo.annotations.push({ type: 'drag', description: `hand handle ${JSON.stringify(start)} -> ${JSON.stringify(moved)}` });
  expect(moved[2]).toBeGreaterThan(start[2] + 0.05);
  const feetAfter = await feet(page);
  feetAfter.forEach((v, i) => expect(Math.abs(v - feetBefore[i])).toBeLessThan(1e-3));
  await page.keyboard.press('Control+z');
  expect((await state(page)).project.keyPoses[0].q).toEqual(before.q);
});

test('dragging a foot in contact snaps it onto the floor and stores its target', async ({ page }) => {
  await openApp(page);
  await page.getByRole('button', { name: 'Key pose 2', exact: true }).click();
  await page.getByRole('button', { name: 'Drag left foot' }).click();
  await expect.poll(() => page.evaluate(() => (window as any).poise.poseEditor.shownPose?.index)).toBe(1);
  const r = await page.evaluate(async () => {
    const e = (window as any).poise.poseEditor;
    const from = e.handlePosition() as number[];
    // 8 cm forward, 4 cm sideways and 5 cm up: an active contact comes back down onto the floor.
    const reply = await e.dragTo([from[0] + 0.08, from[1] + 0.04, from[2] + 0.05]);
    return { from, reply, after: (window as any).poise.store.project.keyPoses[1] };
  });
  expect(r.reply.reached).toBe(true);
  // The target was above the floor: the patch lands straight below it, flat.
  expect(r.reply.snapped_to[2]).toBeLessThan(r.from[2] + 0.05);
  expect(r.reply.patch_centre[2]).toBeCloseTo(r.reply.snapped_to[2], 3);
  expect(r.reply.snapped_to[0] - r.from[0]).toBeCloseTo(0.08, 2);
  expect(r.reply.snapped_to[1] - r.from[1]).toBeCloseTo(0.04, 2);
  const lf = r.after.contacts.find((c: any) => c.limb === 'left_foot');
  expect(lf.active).toBe(true);
  expect(lf.detected).toBeUndefined();
  expect(lf.position[0]).toBeCloseTo(r.reply.snapped_to[0], 6);
  await expect(balance(page)).toHaveAttribute('data-verdict', /balanced|com_outside_support/);
});

test('a key pose dragged into itself shows how deep its legs are in each other', async ({ page }) => {
  await openApp(page);
  await page.getByRole('button', { name: 'Key pose 2', exact: true }).click();
  await expect(page.locator('#metrics td[data-metric="self"]')).toHaveText('0.0 mm');
  await page.getByRole('button', { name: 'Drag right foot' }).click();
  await expect.poll(() => page.evaluate(() => (window as any).poise.poseEditor.shownPose?.index)).toBe(1);
  // Walk goes along −y: +x carries the right foot across the left one (a crossed step).
  const reply = await page.evaluate(async () => {
    const e = (window as any).poise.poseEditor;
    const p = e.handlePosition() as number[];
    return e.dragTo([p[0] + 0.5, p[1], p[2]]);
  });
  expect(reply.reached).toBe(true);
  const deep = () => page.evaluate(() => (window as any).poise.player.motion.metrics.selfPenetration[0] as number);
  await expect.poll(deep).toBeGreaterThan(0.05);
  await expect(page.locator('#metrics td[data-metric="self"]')).toHaveText(`${(await deep() * 1000).toFixed(1)} mm`);
  await page.keyboard.press('Control+z');
  await expect.poll(deep).toBeLessThan(0.001);
});

test('a drag begun right after picking another key pose cannot edit the pose shown before', async ({ page }) => {
  await openApp(page);
  await page.getByRole('button', { name: 'Drag left foot' }).click();
  const r = await page.evaluate(async () => {
    const w = (window as any).poise, e = w.poseEditor;
    const before = JSON.stringify(w.store.project.keyPoses);
    const onFirst = e.handlePosition() as number[];
    // In one task, so the second pose's motion (from the worker) cannot have arrived yet.
    w.store.select(w.store.project.keyPoses[1].id);
    const meanwhile = { handle: e.handlePosition(), shown: e.shownPose };
    let refused = '';
    try {
      await e.dragTo([onFirst[0] + 0.1, onFirst[1], onFirst[2] + 0.05]);
    } catch (err) {
      refused = (err as Error).message;
    }
    const unchanged = JSON.stringify(w.store.project.keyPoses) === before;
    const t0 = performance.now();
    while (e.shownPose?.index !== 1 && performance.now() - t0 < 10_000) await new Promise((f) => setTimeout(f, 10));
    return { onFirst, meanwhile, refused, unchanged, onSecond: e.handlePosition() as number[] | null };
  });
  expect(r.meanwhile.handle, 'a handle while the picked pose is on its way').toBeNull();
  expect(r.meanwhile.shown).toBeNull();
  expect(r.refused).toContain('select a limb of a shown key pose first');
  expect(r.unchanged, 'the key poses after a drag begun before the picked pose showed').toBe(true);
  // Then the handle is on the second pose's left foot, which is not where the first pose has it.
  expect(r.onSecond).not.toBeNull();
  const apart = Math.hypot(...r.onSecond!.map((v, k) => v - r.onFirst[k]));
  expect(apart).toBeGreaterThan(0.05);
});

test('after a drag, re-planning changes the motion only near the edited key pose', async ({ page }, testInfo) => {
  test.setTimeout(180_000);
  await openApp(page);
  await pickScenario(page, 'truck');
  const status = page.getByRole('status', { name: 'Planner status' });
  const planToEnd = async () => {
    await page.getByRole('button', { name: 'Plan', exact: true }).click();
    await expect(status).toHaveAttribute('data-notice', 'planned', { timeout: 150_000 });
    return page.evaluate(() => {
      const w = (window as any).poise;
      return { q: Array.from(w.lastPlanMotion.q as Float64Array), t: Array.from(w.lastPlanMotion.t as Float64Array),
        report: w.lastPlan.report, elapsedMs: w.lastPlan.elapsedMs };
    });
  };
  const first = await planToEnd();
  // truck's notes scroll inside the card, which stays within the view (on a short window)
  const size = page.viewportSize()!;
  await page.setViewportSize({ width: size.width, height: 560 });
  const [card, view] = await Promise.all([page.locator('#progress').boundingBox(), page.locator('#viewport').boundingBox()]);
  const overflow = await page.locator('#progress').evaluate((e) => e.scrollHeight - e.clientHeight);
  expect(overflow, 'the notes are longer than the view has room for').toBeGreaterThan(0);
  expect(card!.y + card!.height, 'the plan card ends inside the 3D view').toBeLessThanOrEqual(view!.y + view!.height);
  await page.setViewportSize(size);
  const poses = (await state(page)).project.keyPoses as { id: string; duration: number; contacts: { limb: string; active: boolean }[] }[];
  const mid = Math.floor(poses.length / 2);
  // A limb that is free in that key pose (drag it 6 cm); the key pose view comes back on select.
  const limbs = ['left_hand', 'right_hand', 'left_foot', 'right_foot'];
  const free = limbs.find((l) => !poses[mid].contacts.some((c) => c.limb === l && c.active)) ?? 'right_hand';
  await page.getByRole('button', { name: `Key pose ${mid + 1}`, exact: true }).click();
  await expect.poll(() => page.evaluate(() => (window as any).poise.shown)).toBe('pose');
  await page.getByRole('button', { name: `Drag ${free.replace('_', ' ')}` }).click();
  const reply = await page.evaluate(async () => {
    const e = (window as any).poise.poseEditor;
    const p = e.handlePosition() as number[];
    return e.dragTo([p[0] + 0.04, p[1] - 0.04, p[2] + 0.06]);
  });
  expect(reply.max_point_error_m).toBeLessThan(0.01);
  const second = await planToEnd();
  expect(second.report.phase3.reoptimised_segments).toEqual([mid - 1, mid]);
  await expect(status).toContainText(`re-optimised segments ${mid}–${mid + 1} of ${poses.length - 1}`);
  const timing = `truck plan: ${first.elapsedMs.toFixed(0)} ms for ${first.t.length} frames `
    + `(${(first.elapsedMs / first.t.length).toFixed(1)} ms/frame), warm re-plan ${second.elapsedMs.toFixed(0)} ms`;
  testInfo.annotations.push({ type: 'timing', description: timing });
  console.log(timing);

  // Frames before key pose mid−1 and after key pose mid+1 are the same; frames between changed.
  const starts = [0];
  for (const k of poses.slice(0, -1)) starts.push(starts[starts.length - 1] + k.duration);
  const nv = first.q.length / first.t.length;
  let kept = 0, changed = 0;
  first.t.forEach((t, f) => {
    const a = first.q.slice(f * nv, (f + 1) * nv), b = second.q.slice(f * nv, (f + 1) * nv);
    if (t <= starts[mid - 1] + 1e-9 || t >= starts[mid + 1] - 1e-9) {
      expect(b, `frame ${f} at ${t.toFixed(3)} s`).toEqual(a);
      kept++;
    } else if (a.some((v, i) => v !== b[i])) changed++;
  });
  expect(kept).toBeGreaterThan(first.t.length / 2);
  expect(changed).toBeGreaterThan(0);
});

test('a step authored in the app (a copy of the last key pose, its right foot dragged on along the walk) plans clear of the floor', async ({ page }) => {
  test.setTimeout(120_000);
  await openApp(page);
  // The way the left foot stepped from key pose 1 to 2, on the floor.
  const handleOf = async (pose: number, limb: string) => {
    await page.getByRole('button', { name: `Key pose ${pose}`, exact: true }).click();
    const drag = page.getByRole('button', { name: `Drag ${limb}` });
    if (await drag.getAttribute('aria-pressed') !== 'true') await drag.click();
    await expect.poll(() => page.evaluate(() => (window as any).poise.poseEditor.shownPose?.index)).toBe(pose - 1);
    return page.evaluate(() => (window as any).poise.poseEditor.handlePosition() as number[]);
  };
  const [a, b] = [await handleOf(1, 'left foot'), await handleOf(2, 'left foot')];
  const along = Math.hypot(b[0] - a[0], b[1] - a[1]);
  const step = [0.5 * (b[0] - a[0]) / along, 0.5 * (b[1] - a[1]) / along];
  await page.getByRole('button', { name: 'Duplicate key pose' }).click();
  await expect(page.getByRole('button', { name: 'Key pose 3', exact: true })).toHaveAttribute('aria-pressed', 'true');
  const from = await handleOf(3, 'right foot');
  const reply = await page.evaluate((t) => (window as any).poise.poseEditor.dragTo(t), [from[0] + step[0], from[1] + step[1], from[2]]);
  expect(reply.reached).toBe(true);
  expect(Math.hypot(reply.snapped_to[0] - from[0], reply.snapped_to[1] - from[1])).toBeCloseTo(0.5, 2);
  // The step takes 0.6 s (the field of the segment it ends).
  const duration = page.getByRole('spinbutton', { name: 'Duration after key pose 2 (s)' });
  await duration.fill('0.6');
  await duration.press('Tab');
  const poses = (await state(page)).project.keyPoses as { duration: number }[];
  expect(poses).toHaveLength(3);
  expect(poses[1].duration).toBe(0.6);

  const status = page.getByRole('status', { name: 'Planner status' });
  await page.getByRole('button', { name: 'Plan', exact: true }).click();
  await expect(status).toHaveAttribute('data-notice', 'planned', { timeout: 100_000 });
  const plan = await page.evaluate(() => {
    const w = (window as any).poise, m = w.lastPlanMotion, c = w.player.character;
    const right = c.contactPoints.flatMap((p: any, i: number) => (p.limb === 'right_foot' ? [i] : []));
    // Per frame, the lowest of the right foot's contact points (m, z up).
    const low = Array.from(m.t as Float64Array, (_, f) =>
      Math.min(...right.map((i: number) => m.contactPositions[(f * c.contactPoints.length + i) * 3 + 2])));
    return { report: w.lastPlan.report, t: Array.from(m.t as Float64Array), low };
  });
  const t1 = poses[0].duration, t2 = t1 + poses[1].duration;
  expect(plan.t[plan.t.length - 1]).toBeCloseTo(t2, 6);
  const m = plan.report.metrics;
  // The minimum-jerk swing passes through the floor; the plan lifts the foot over it, and
  // keeps the legs apart.
  expect(m.max_penetration_m).toBeLessThan(1e-3);
  expect(m.max_self_penetration_m).toBeLessThan(1e-3);
  expect(m.max_force_residual_pct_weight).toBeLessThan(2);
  const swing = plan.low.filter((_, f) => plan.t[f] > t1 && plan.t[f] < t2);
  expect(Math.max(...swing) - plan.low[0], 'the foot lifts off the floor in its swing').toBeGreaterThan(0.01);
  // Where the foot ends against its spot is reported, and noted on the card when it is off.
  const miss = m.max_key_contact_miss_m;
  expect(miss).toBeGreaterThanOrEqual(0);
  await expect(page.locator('#metrics td[data-metric="keyContacts"]')).toHaveText(`${(miss * 1000).toFixed(1)} mm`);
  if (miss > 0.02) await expect(page.locator('#progress')).toContainText('key pose 3: the right foot ends');
});
