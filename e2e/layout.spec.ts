import { expect, test } from './fixtures';
import { loadMotion, openApp, settle } from './helpers';

test.use({ viewport: { width: 1280, height: 720 } });

test('every panel and control is there by role and name, with a tooltip, and nothing overlaps at 1280×720', async ({ page }, testInfo) => {
  await openApp(page);
  await expect(page.getByRole('status', { name: 'Planner status' })).toBeVisible();
  const controls = [
    page.getByRole('combobox', { name: 'Scenario' }),
    page.getByRole('button', { name: 'Plan', exact: true }),
    page.getByRole('button', { name: 'Cancel' }),
    page.getByRole('button', { name: 'Undo' }),
    page.getByRole('button', { name: 'Redo' }),
    page.getByRole('button', { name: 'Open project…' }),
    page.getByRole('button', { name: 'Save project' }),
    page.getByRole('button', { name: 'Add key pose' }),
    page.getByRole('button', { name: 'Duplicate key pose' }),
    page.getByRole('button', { name: 'Delete key pose' }),
    page.getByRole('button', { name: 'Move key pose up' }),
    page.getByRole('button', { name: 'Move key pose down' }),
    page.getByRole('button', { name: 'Key pose 1', exact: true }),
    page.getByRole('button', { name: 'left foot contact in key pose 1' }),
    page.getByRole('button', { name: 'right hand contact in key pose 1' }),
    page.getByRole('spinbutton', { name: 'Duration after key pose 1 (s)' }),
    ...['Contact points', 'Contact forces', 'Centre of mass', 'Centre-of-mass path', 'Support polygon', 'Friction cones', 'Balance residual',
      'Penetrations', 'Ghosts of phases', 'Gravity'].map((n) => page.getByRole('checkbox', { name: n })),
    page.getByRole('button', { name: 'Play' }),
    page.getByRole('button', { name: 'Previous frame' }),
    page.getByRole('button', { name: 'Next frame' }),
    page.getByRole('checkbox', { name: 'Loop' }),
    page.getByRole('combobox', { name: 'Speed' }),
    page.getByRole('slider', { name: 'Time' }),
  ];
  for (const c of controls) {
    await expect(c).toBeVisible();
    await expect(c).toHaveAttribute('title', /.+/);
  }
  await expect(page.getByRole('complementary', { name: 'Key poses' })).toBeVisible();
  await expect(page.getByRole('region', { name: 'Overlays' })).toBeVisible();
  await expect(page.getByRole('table', { name: 'Metrics' })).toBeVisible();
  await expect(page.getByRole('toolbar', { name: 'Transport' })).toBeVisible();
  await expect(page.getByRole('region', { name: 'Plots' })).toBeVisible();
  await expect(page.getByRole('img', { name: /3D view/ })).toBeVisible();
  const speeds = await page.getByRole('combobox', { name: 'Speed' }).locator('option').allTextContents();
  expect(speeds).toEqual(['0.25×', '0.5×', '1×', '1.5×', '2×']);
  const scenarios = await page.getByRole('combobox', { name: 'Scenario' }).locator('option').count();
  expect(scenarios).toBeGreaterThan(1);

  // Top-bar items sit side by side inside the window; the page does not scroll.
  const boxes = await page.locator('.topbar > *:not([hidden])').evaluateAll((es) => es.map((e) => {
    const r = e.getBoundingClientRect();
    return { id: e.id || e.className || e.tagName, left: r.left, right: r.right, top: r.top, bottom: r.bottom };
  }));
  for (let i = 1; i < boxes.length; i++) expect(boxes[i].left, `${boxes[i].id} starts after ${boxes[i - 1].id}`).toBeGreaterThanOrEqual(boxes[i - 1].right - 0.5);
  expect(boxes.at(-1)!.right).toBeLessThanOrEqual(1280);
  const scroll = await page.evaluate(() => ({ w: document.documentElement.scrollWidth, h: document.documentElement.scrollHeight }));
  expect(scroll).toEqual({ w: 1280, h: 720 });
  const view = await page.locator('#viewport').boundingBox();
  expect(view!.height).toBeGreaterThan(300);
  expect(view!.width).toBeGreaterThan(600);

  await page.screenshot({ path: testInfo.outputPath('layout-empty.png') });
  await loadMotion(page, true);
  await page.getByRole('checkbox', { name: 'Ghosts of phases' }).check();
  await page.getByRole('checkbox', { name: 'Friction cones' }).check();
  await page.getByRole('button', { name: 'Next frame' }).click();
  await settle(page);
  await page.screenshot({ path: testInfo.outputPath('layout-motion.png') });
  await page.getByRole('button', { name: 'Add key pose' }).click();
  await page.getByRole('button', { name: 'Add key pose' }).click();
  await page.getByRole('button', { name: 'right hand contact in key pose 2' }).click();
  await settle(page);
  await page.screenshot({ path: testInfo.outputPath('layout-keyposes.png') });
});
