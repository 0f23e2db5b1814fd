/**
 * Teaching mode: the free-body diagram of the pose on screen, with the numbers, and its answer
 * flipping when the pose is dragged off balance; lessons set up their scene.
 */
import type { Page } from '@playwright/test';
import { expect, test } from './fixtures';
import { openApp } from './helpers';

const answer = (page: Page) => page.getByRole('status', { name: 'Balance answer' });
const diagram = (page: Page) => page.getByRole('img', { name: 'Free-body diagram' });

test('teaching mode draws the free-body diagram and flips its answer when the pose is dragged off balance', async ({ page }) => {
  await openApp(page);
  await page.getByRole('button', { name: 'Teach', exact: true }).click();
  await expect(page.getByRole('button', { name: 'Teach', exact: true })).toHaveAttribute('aria-pressed', 'true');
  // Walk's first key pose stands on both feet: weight, two contact forces, their sum; no residual.
  await expect(answer(page)).toHaveAttribute('data-balanced', 'true');
  await expect(diagram(page).locator('[data-arrow="g"]')).toHaveCount(1);
  await expect(diagram(page).locator('[data-arrow="f"]')).toHaveCount(2);
  await expect(diagram(page).locator('[data-arrow="r"]')).toHaveCount(0);
  await expect(diagram(page).locator('[data-cone]')).toHaveCount(4);
  const forces = page.getByRole('table', { name: 'Forces' });
  await expect(forces).toContainText('Weight m g');
  await expect(forces).toContainText('Force at the left foot');
  const fb = await page.evaluate(() => (window as any).poise.teach.last);
  expect(Math.abs(fb.contactSum[2] + fb.gravity[2])).toBeLessThan(0.01 * -fb.gravity[2]);

  // Lesson "Standing on one foot": the right foot is lifted, the centre of mass is outside.
  await page.getByRole('combobox', { name: 'Lesson' }).selectOption({ label: 'Standing on one foot' });
  await expect(page.locator('#teach-text')).toContainText('support polygon');
  await page.getByRole('button', { name: 'Start lesson' }).click();
  await expect(answer(page)).toHaveAttribute('data-balanced', 'false');
  await expect(answer(page)).toContainText('outside the support polygon');
  await expect(diagram(page).locator('[data-arrow="r"]')).toHaveCount(1);
  await page.screenshot({ path: 'test-results/teach-one-foot.png' });

  // The lesson picked "body": move the hips over the standing foot, aiming again as the centre
  // of mass follows (as a user would), until it is balanced. Then drag the foot away: not.
  await expect(page.getByRole('button', { name: 'Drag body' })).toHaveAttribute('aria-pressed', 'true');
  const under = await page.evaluate(async () => {
    const e = (window as any).poise.poseEditor;
    for (let i = 0; i < 5 && !e.balance.balanced; i++) {
      const b = e.balance, foot = b.points.filter((p: any) => p.limb === 'left_foot');
      const fx = foot.reduce((s: number, p: any) => s + p.position[0], 0) / foot.length;
      const fy = foot.reduce((s: number, p: any) => s + p.position[1], 0) / foot.length;
      const root = e.handlePosition() as number[];
      await e.dragTo([root[0] + fx - b.com[0], root[1] + fy - b.com[1], root[2]]);
      await new Promise((r) => setTimeout(r, 300)); // the handle follows the committed pose
    }
    return e.balance.balanced;
  });
  expect(under).toBe(true);
  await expect(answer(page)).toHaveAttribute('data-balanced', 'true');
  await page.screenshot({ path: 'test-results/teach-balanced.png' });
  await page.getByRole('button', { name: 'Drag left foot' }).click();
  await page.evaluate(async () => {
    const e = (window as any).poise.poseEditor;
    const p = e.handlePosition() as number[];
    await e.dragTo([p[0] + 0.25, p[1] + 0.1, p[2]]);
  });
  await expect(answer(page)).toHaveAttribute('data-balanced', 'false');
  await expect(answer(page)).toContainText('outside the support polygon');
});

test('the wall lesson builds a wall beside the hand; a planned frame shows the inertia force', async ({ page }) => {
  await openApp(page);
  await page.getByRole('button', { name: 'Teach', exact: true }).click();
  const triangles = await page.evaluate(() => (window as any).poise.sceneTriangles);
  await page.getByRole('combobox', { name: 'Lesson' }).selectOption({ label: 'Leaning on a wall' });
  await page.getByRole('button', { name: 'Start lesson' }).click();
  await expect.poll(() => page.evaluate(() => (window as any).poise.sceneTriangles)).toBeGreaterThan(triangles);
  await expect(page.getByRole('combobox', { name: 'Scenario' }).locator('option:checked')).toContainText('beside a wall');
  // Put the hand on the wall: it snaps onto it and carries some of the weight.
  await page.getByRole('button', { name: 'right hand contact in key pose 1' }).click();
  const hand = await page.evaluate(async () => {
    const w = (window as any).poise;
    const p = w.poseEditor.handlePosition() as number[];
    const r = await w.poseEditor.dragTo([p[0], p[1], p[2] + 0.02]);
    return { snapped: r.snapped_to, carried: w.poseEditor.balance.points.filter((q: any) => q.limb === 'right_hand').length };
  });
  expect(hand.snapped).not.toBeNull();
  expect(hand.carried).toBe(4);
  await expect(page.getByRole('table', { name: 'Forces' })).toContainText('Force at the right hand');
  await page.screenshot({ path: 'test-results/teach-wall.png' });

  // In a planned motion, the diagram of a frame has the inertia force −m c̈.
  await page.getByRole('button', { name: 'Plan', exact: true }).click();
  await expect(page.getByRole('status', { name: 'Planner status' })).toHaveAttribute('data-notice', 'planned', { timeout: 120_000 });
  await page.evaluate(() => (window as any).poise.player.clock.seekFrame(20));
  await expect.poll(() => page.evaluate(() => Math.hypot(...(window as any).poise.teach.last.inertia))).toBeGreaterThan(1);
  await expect(page.getByRole('table', { name: 'Forces' })).toContainText('Inertia −m c̈');
});

test('the climbing lesson shows gripping hands that pull, with cones only at the feet', async ({ page }) => {
  await openApp(page);
  await page.getByRole('button', { name: 'Teach', exact: true }).click();
  await page.getByRole('combobox', { name: 'Lesson' }).selectOption({ label: 'Climbing with hands' });
  await expect(page.locator('#teach-text')).toContainText('The hands grip');
  await page.getByRole('button', { name: 'Start lesson' }).click();
  await expect.poll(() => page.evaluate(() => (window as any).poise.loadedScenario), { timeout: 30_000 }).toBe('climb');
  await expect(answer(page)).toHaveAttribute('data-balanced', 'true', { timeout: 30_000 });
  await expect(answer(page)).toContainText('gripping hands hold the centre of mass');
  const points = await page.evaluate(() => (window as any).poise.poseEditor.balance.points);
  const hands = points.filter((p: any) => p.limb.endsWith('_hand'));
  expect(hands.length).toBe(8);
  expect(hands.every((p: any) => p.grip)).toBe(true);
  expect(points.filter((p: any) => p.limb.endsWith('_foot')).every((p: any) => !p.grip)).toBe(true);
  // Some hand point does what a pushing contact cannot: pull, or shear beyond μ = 0.8.
  const beyond = Math.max(...hands.map((p: any) => {
    const fn = p.force[0] * p.normal[0] + p.force[1] * p.normal[1] + p.force[2] * p.normal[2];
    const ft = Math.hypot(...[0, 1, 2].map((k) => p.force[k] - fn * p.normal[k]));
    return ft - 0.8 * fn;
  }));
  expect(beyond).toBeGreaterThan(1);
  // The shown pose's Motion marks the grips with friction −1 (the 3-D view draws no cone there).
  const friction = await page.evaluate(() => {
    const { motion, character } = (window as any).poise.player;
    return character.contactPoints.map((p: any, i: number) => [p.limb, motion.contactActive[i] ? motion.friction[i] : null]);
  });
  for (const [limb, mu] of friction) expect(mu, limb).toBe(limb.endsWith('_hand') ? -1 : 0.8);
  // Two lines per friction cone: the two feet have cones, the gripping hands none.
  await expect(diagram(page).locator('[data-cone]')).toHaveCount(4);
  await expect(diagram(page).locator('[data-cone="left_hand"]')).toHaveCount(0);
  await page.screenshot({ path: 'test-results/teach-climb-grip.png' });
});
