import { expect, test } from './fixtures';
import { changedFraction, changedPixels, loadMotion, openApp, settle } from './helpers';

const poise = (page: import('@playwright/test').Page) => ({
  frame: () => page.evaluate(() => (window as any).poise.player.frame as number),
  playing: () => page.evaluate(() => (window as any).poise.player.playing as boolean),
  setOverlay: (id: string, v: boolean) => page.evaluate(([i, b]) => (window as any).poise.player.setOverlay(i, b), [id, v] as const),
});

async function viewShot(page: import('@playwright/test').Page) {
  await settle(page);
  return page.screenshot();
}

test('the player draws the capsule character and frames differ on screen', async ({ page }, testInfo) => {
  await openApp(page);
  const { frames } = await loadMotion(page);
  const view = (await page.locator('#viewport').boundingBox())!;
  await expect(page.getByRole('button', { name: 'Play' })).toBeEnabled();
  await expect(page.locator('#frame')).toHaveText(`1 / ${frames} · 0.00 s`);
  const first = await viewShot(page);
  await page.screenshot({ path: testInfo.outputPath('player-frame0.png') });
  await page.evaluate(() => (window as any).poise.player.clock.seekFrame(15));
  const mid = await viewShot(page);
  await page.screenshot({ path: testInfo.outputPath('player-frame15.png') });
  expect(changedFraction(first, mid, view), 'frame 15 differs from frame 0').toBeGreaterThan(0.003);

  // the character itself is drawn: clearing the motion changes the view much more than nothing
  await page.evaluate(() => (window as any).poise.player.clear());
  const cleared = await viewShot(page);
  expect(changedFraction(mid, cleared, view)).toBeGreaterThan(0.01);
});

test('overlays add pixels when toggled on', async ({ page }, testInfo) => {
  await openApp(page);
  await loadMotion(page, true);
  const p = poise(page);
  const all = ['contacts', 'forces', 'cones', 'com', 'path', 'support', 'gravity', 'residual', 'penetration', 'ghosts'];
  for (const id of all) await p.setOverlay(id, false);
  await page.evaluate(() => (window as any).poise.player.clock.seekFrame(10));
  const view = (await page.locator('#viewport').boundingBox())!;
  const bare = await viewShot(page);
  for (const id of ['contacts', 'forces', 'cones', 'com', 'path', 'support', 'gravity', 'residual', 'ghosts']) {
    await p.setOverlay(id, true);
    const shown = await viewShot(page);
    expect(changedPixels(bare, shown, view, 20).changed, `overlay ${id} draws something`).toBeGreaterThan(150);
    await page.screenshot({ path: testInfo.outputPath(`overlay-${id}.png`) });
    await p.setOverlay(id, false);
  }
  // the checkboxes show the state, and drive the same switch
  await expect(page.getByRole('checkbox', { name: 'Centre of mass' })).not.toBeChecked();
  await page.getByRole('checkbox', { name: 'Centre of mass' }).check();
  await page.getByRole('checkbox', { name: 'Centre of mass' }).uncheck();
  await page.getByRole('checkbox', { name: 'Centre of mass' }).check();
  expect(changedPixels(bare, await viewShot(page), view, 20).changed).toBeGreaterThan(150);
  await p.setOverlay('com', false);

  // the centre-of-mass path: full colour up to the shown frame, faded after it, so it changes
  // along the path as the frame does (nothing else drawn)
  await page.evaluate(() => (window as any).poise.setCharacterVisible(false));
  await p.setOverlay('path', true);
  await page.evaluate(() => (window as any).poise.player.clock.seekFrame(5));
  const early = await viewShot(page);
  await page.evaluate(() => (window as any).poise.player.clock.seekFrame(55));
  const late = await viewShot(page);
  expect(changedPixels(early, late, view, 20).changed, 'the bright part of the path grows with the frame').toBeGreaterThan(100);
  await p.setOverlay('path', false);
  await page.evaluate(() => (window as any).poise.setCharacterVisible(true));
  await page.evaluate(() => (window as any).poise.player.clock.seekFrame(10));

  // penetration: frames 40–49 are tinted, others are not, and only with the overlay on
  await p.setOverlay('penetration', true);
  await page.evaluate(() => (window as any).poise.player.clock.seekFrame(45));
  expect(await page.evaluate(() => (window as any).poise.player.tinted)).toBe(true);
  const tinted = await viewShot(page);
  await page.screenshot({ path: testInfo.outputPath('overlay-penetration.png') });
  await p.setOverlay('penetration', false);
  expect(await page.evaluate(() => (window as any).poise.player.tinted)).toBe(false);
  expect(changedFraction(tinted, await viewShot(page), view, 20)).toBeGreaterThan(0.001);
  await p.setOverlay('penetration', true);
  await page.evaluate(() => (window as any).poise.player.clock.seekFrame(30));
  expect(await page.evaluate(() => (window as any).poise.player.tinted)).toBe(false);
});

test('keyboard: space plays and pauses, arrows step, Home/End jump; not while typing', async ({ page }) => {
  await openApp(page);
  const { frames } = await loadMotion(page);
  const p = poise(page);
  await page.locator('#viewport').click();
  await page.keyboard.press('Space');
  expect(await p.playing()).toBe(true);
  await expect.poll(() => p.frame()).toBeGreaterThan(3);
  await page.keyboard.press('Space');
  expect(await p.playing()).toBe(false);
  const f = await p.frame();
  await page.keyboard.press('ArrowRight');
  expect(await p.frame()).toBe(f + 1);
  await page.keyboard.press('ArrowLeft');
  await page.keyboard.press('ArrowLeft');
  expect(await p.frame()).toBe(f - 1);
  await page.keyboard.press('End');
  expect(await p.frame()).toBe(frames - 1);
  await expect(page.locator('#frame')).toHaveText(`${frames} / ${frames} · 2.00 s`);
  await page.keyboard.press('Home');
  expect(await p.frame()).toBe(0);
  await expect(page.getByRole('slider', { name: 'Time' })).toHaveValue('0');

  // typing in the duration field: keys stay in the field
  const field = page.getByRole('spinbutton', { name: 'Duration after key pose 1 (s)' });
  await page.getByRole('button', { name: 'Add key pose' }).click();
  await field.focus();
  await page.keyboard.press('End');
  await page.keyboard.press('ArrowRight');
  await page.keyboard.press('Space');
  expect(await p.frame()).toBe(0);
  expect(await p.playing()).toBe(false);

  // the speed select and loop checkbox drive the clock
  await page.getByRole('combobox', { name: 'Speed' }).selectOption('2');
  expect(await page.evaluate(() => (window as any).poise.player.clock.speed)).toBe(2);
  await page.getByRole('checkbox', { name: 'Loop' }).uncheck();
  await page.getByRole('button', { name: 'Play' }).click();
  await expect.poll(() => p.playing(), { timeout: 5000 }).toBe(false); // 2 s of motion at 2× stops at the end
  expect(await p.frame()).toBe(frames - 1);
});

test('Follow keeps the walking character in place on screen; F toggles it', async ({ page }) => {
  await openApp(page);
  const { frames } = await loadMotion(page);
  type Box = { x: number; y: number; width: number; height: number };
  const boxAt = async (f: number): Promise<Box> => {
    await page.evaluate((n) => (window as any).poise.player.clock.seekFrame(n), f);
    await settle(page);
    return page.evaluate(() => (window as any).poise.characterScreenBox());
  };
  const centre = (b: Box) => [b.x + b.width / 2, b.y + b.height / 2];
  const shift = (a: Box, b: Box) => Math.hypot(centre(a)[0] - centre(b)[0], centre(a)[1] - centre(b)[1]);
  // without: the camera frames the whole walk and the character crosses the view (0.6 m)
  const still0 = await boxAt(0), still1 = await boxAt(frames - 1);
  const follow = page.getByRole('checkbox', { name: 'Follow' });
  await expect(follow).not.toBeChecked();
  expect(shift(still0, still1), 'the character walks across the fixed view').toBeGreaterThan(40);

  await page.evaluate(() => (window as any).poise.player.clock.seekFrame(0));
  await follow.check();
  const on0 = await boxAt(0), on1 = await boxAt(frames - 1);
  const view = (await page.locator('#viewport').boundingBox())!;
  expect(on0.height, 'turning Follow on frames the character: it fills much of the view').toBeGreaterThan(0.4 * view.height);
  // the torso's lean moves the box a little about the centre of mass; the walk does not
  expect(shift(on0, on1)).toBeLessThan(0.25 * shift(still0, still1) * (on0.height / still0.height));
  expect(shift(on0, on1)).toBeLessThan(0.2 * on0.height);

  // F turns it off again (the checkbox follows), and the view then stays where it is
  await page.locator('#viewport').click();
  await page.keyboard.press('f');
  await expect(follow).not.toBeChecked();
  const off0 = await boxAt(0);
  expect(shift(off0, await boxAt(frames - 1)), 'after F the view no longer travels').toBeGreaterThan(3 * shift(on0, on1) + 20);
});

test('plots follow playback and clicking a plot seeks', async ({ page }, testInfo) => {
  await openApp(page);
  // The key pose shown at start: one frame, in the middle of a one-second time axis, cursor on it
  // (placed once uPlot has set its scales; it used to sit at the left edge).
  const at = async (plot: string) => {
    const over = (await page.locator(`.plot[data-plot="${plot}"] .u-over`).boundingBox())!;
    return ((await page.locator(`.plot[data-plot="${plot}"] .plot-cursor`).boundingBox())!.x - over.x) / over.width;
  };
  await expect.poll(() => at('residual')).toBeGreaterThan(0.45);
  expect(await at('residual')).toBeLessThan(0.55);
  await loadMotion(page);
  expect(await page.evaluate(() => (window as any).poise.player.plots)).toBe(4);
  await expect(page.locator('.plot')).toHaveCount(4);
  await expect(page.locator('.plots-empty')).toBeHidden();
  const over = page.locator('.plot[data-plot="residual"] .u-over');
  const box = (await over.boundingBox())!;
  await over.click({ position: { x: box.width * 0.75, y: box.height / 2 } });
  const t = await page.evaluate(() => (window as any).poise.player.time as number);
  expect(t).toBeGreaterThan(1.3);
  expect(t).toBeLessThan(1.7);
  const cursor = page.locator('.plot[data-plot="forces"] .plot-cursor');
  const cx = (await cursor.boundingBox())!.x - (await page.locator('.plot[data-plot="forces"] .u-over').boundingBox())!.x;
  const fw = (await page.locator('.plot[data-plot="forces"] .u-over').boundingBox())!.width;
  expect(cx / fw).toBeGreaterThan(0.7);
  expect(cx / fw).toBeLessThan(0.8);
  await expect(page.locator('#metrics td[data-metric="frames"]')).toHaveText('61 @ 30 fps');
  await expect(page.locator('#metrics td[data-metric="penFrames"]')).toHaveText('10');
  await expect(page.locator('#metrics td[data-metric="penetration"]')).toHaveText('5.0 mm');
  await page.screenshot({ path: testInfo.outputPath('plots.png') });
});
