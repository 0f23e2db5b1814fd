import { readFile } from 'node:fs/promises';
import { expect, test } from './fixtures';
import { onePoseProject, openApp, pickScenario } from './helpers';

const project = (page: import('@playwright/test').Page) => page.evaluate(() => (window as any).poise.store.project);
const rows = (page: import('@playwright/test').Page) => page.getByRole('list', { name: 'Key pose timeline' }).getByRole('listitem');

test('key-pose edits undo and redo with buttons and Ctrl+Z / Ctrl+Shift+Z / Ctrl+Y', async ({ page }) => {
  await openApp(page);
  await expect(rows(page)).toHaveCount(2); // walk's two key poses
  await onePoseProject(page);
  await expect(rows(page)).toHaveCount(1);
  await page.getByRole('button', { name: 'Add key pose' }).click();
  await page.getByRole('button', { name: 'Duplicate key pose' }).click();
  await expect(rows(page)).toHaveCount(3);
  const lh = page.getByRole('button', { name: 'left hand contact in key pose 3' });
  await expect(lh).toHaveAttribute('aria-pressed', 'false');
  await lh.click();
  await expect(lh).toHaveAttribute('aria-pressed', 'true');
  await page.getByRole('spinbutton', { name: 'Duration after key pose 1 (s)' }).fill('2.5');
  await page.getByRole('spinbutton', { name: 'Duration after key pose 1 (s)' }).press('Enter');
  await expect(page.locator('#timeline-total')).toHaveText('3 key poses · 3.50 s');

  await page.locator('body').click({ position: { x: 640, y: 400 } }); // focus out of the field
  await page.keyboard.press('Control+z');
  await expect(page.locator('#timeline-total')).toHaveText('3 key poses · 2.00 s');
  await page.keyboard.press('Control+z');
  await expect(page.getByRole('button', { name: 'left hand contact in key pose 3' })).toHaveAttribute('aria-pressed', 'false');
  await page.keyboard.press('Control+Shift+Z');
  await expect(page.getByRole('button', { name: 'left hand contact in key pose 3' })).toHaveAttribute('aria-pressed', 'true');
  await page.getByRole('button', { name: 'Undo' }).click();
  await page.getByRole('button', { name: 'Undo' }).click();
  await expect(rows(page)).toHaveCount(2);
  await page.keyboard.press('Control+y');
  await expect(rows(page)).toHaveCount(3);

  // moves and deletes
  await page.getByRole('button', { name: 'Key pose 1', exact: true }).click();
  await page.getByRole('button', { name: 'Move key pose down' }).click();
  expect((await project(page)).keyPoses.map((k: any) => k.id)).toEqual(['k2', 'k1', 'k3']);
  await page.getByRole('button', { name: 'Delete key pose' }).click();
  expect((await project(page)).keyPoses.map((k: any) => k.id)).toEqual(['k2', 'k3']);
  await page.keyboard.press('Control+z');
  await page.keyboard.press('Control+z');
  expect((await project(page)).keyPoses.map((k: any) => k.id)).toEqual(['k1', 'k2', 'k3']);
  await expect(page.getByRole('button', { name: 'Move key pose up' })).toBeDisabled();

  // Ctrl+Z works with the scenario select focused (it has no undo of its own)
  await pickScenario(page, 'suitcase');
  await page.getByRole('combobox', { name: 'Scenario' }).press('Control+z');
  await expect(page.getByRole('combobox', { name: 'Scenario' })).toHaveValue('walk');
  await expect.poll(() => page.evaluate(() => (window as any).poise.loadedScenario)).toBe('walk');
  await expect(rows(page)).toHaveCount(3);

  // typing in a field: Ctrl+Z belongs to the field, not the project
  const before = await project(page);
  const field = page.getByRole('spinbutton', { name: 'Duration after key pose 2 (s)' });
  await field.fill('4');
  await field.press('Control+z');
  expect(await project(page)).toEqual(before);
});

test('an undo and a redo of a scenario change in quick succession end with the redone scenario loaded', async ({ page }) => {
  await openApp(page);
  await pickScenario(page, 'suitcase');
  await pickScenario(page, 'crawl');
  const poseShown = () => page.evaluate(() => (window as any).poise.shown);
  // The redo comes while the undo's scenario is still on its way into the worker (the next task,
  // as two key presses close together can).
  const quickly = (steps: ('undo' | 'redo')[]) => page.evaluate(async (steps) => {
    const s = (window as any).poise.store;
    for (const step of steps) {
      s[step]();
      await new Promise((r) => setTimeout(r, 0));
    }
  }, steps);
  await quickly(['undo', 'redo']);
  await expect(page.getByRole('combobox', { name: 'Scenario' })).toHaveValue('crawl');
  await expect.poll(() => page.evaluate(() => (window as any).poise.loadedScenario), { timeout: 30_000 }).toBe('crawl');
  // and back, as fast: undo, redo, undo
  await quickly(['undo', 'redo', 'undo']);
  await expect(page.getByRole('combobox', { name: 'Scenario' })).toHaveValue('suitcase');
  await expect.poll(() => page.evaluate(() => (window as any).poise.loadedScenario), { timeout: 30_000 }).toBe('suitcase');
  await expect.poll(poseShown).toBe('pose');
});

test('save a project, open it again, reload and find it autosaved', async ({ page }, testInfo) => {
  await openApp(page);
  await pickScenario(page, 'suitcase');
  await page.getByRole('button', { name: 'Add key pose' }).click();
  await page.getByRole('button', { name: 'right hand contact in key pose 2' }).click();
  await page.getByRole('spinbutton', { name: 'Duration after key pose 1 (s)' }).fill('1.75');
  await page.getByRole('spinbutton', { name: 'Duration after key pose 1 (s)' }).press('Enter');
  const saved = await project(page);

  const downloading = page.waitForEvent('download');
  await page.getByRole('button', { name: 'Save project' }).click();
  const download = await downloading;
  expect(download.suggestedFilename()).toMatch(/^poise-suitcase-\d{4}-\d\d-\d\d\.poise\.json$/);
  const file = testInfo.outputPath('saved.poise.json');
  await download.saveAs(file);
  const text = await readFile(file, 'utf8');
  expect(JSON.parse(text)).toEqual(saved);
  expect(JSON.parse(text)).toMatchObject({ format: 'poise-project', version: 2, scenario: 'suitcase' });

  // change everything, then open the saved file with the picker
  await pickScenario(page, 'crawl');
  await page.getByRole('button', { name: 'Delete key pose' }).click();
  expect(await project(page)).not.toEqual(saved);
  await page.locator('#open-file').setInputFiles(file);
  await expect.poll(() => project(page)).toEqual(saved);
  await expect(page.getByRole('combobox', { name: 'Scenario' })).toHaveValue('suitcase');
  await expect.poll(() => page.evaluate(() => (window as any).poise.loadedScenario)).toBe('suitcase');
  expect(await project(page)).toEqual(saved); // the opened key poses are kept, not replaced by the scenario's
  // opening is undoable
  await page.keyboard.press('Control+z');
  await expect(page.getByRole('combobox', { name: 'Scenario' })).toHaveValue('crawl');
  await page.keyboard.press('Control+Shift+Z');
  await expect.poll(() => page.evaluate(() => (window as any).poise.loadedScenario)).toBe('suitcase');

  // drag and drop opens too
  await pickScenario(page, 'walk');
  const dt = await page.evaluateHandle((t) => {
    const d = new DataTransfer();
    d.items.add(new File([t], 'dropped.poise.json', { type: 'application/json' }));
    return d;
  }, text);
  await page.dispatchEvent('body', 'drop', { dataTransfer: dt });
  await expect(page.getByRole('combobox', { name: 'Scenario' })).toHaveValue('suitcase');
  await expect.poll(() => project(page)).toEqual(saved);

  // autosave (about a second after the last edit), then reload
  await expect(page.locator('#autosave')).toHaveAttribute('data-state', 'saved', { timeout: 5000 });
  await page.reload();
  await page.waitForFunction(() => (window as any).poise !== undefined); // the app module has run (it awaits the scenario list)
  await page.evaluate(() => (window as any).poise.restored);
  expect(await project(page)).toEqual(saved);
  await expect(page.locator('#autosave')).toHaveAttribute('data-state', 'restored');
  await expect(rows(page)).toHaveCount(saved.keyPoses.length);
  await expect(page.getByRole('button', { name: 'right hand contact in key pose 2' })).toHaveAttribute('aria-pressed', 'true');
});

test('a malformed project file shows an alert naming the file and the field; the project is unchanged', async ({ page }, testInfo) => {
  await openApp(page);
  await page.getByRole('button', { name: 'Add key pose' }).click();
  const before = await project(page);
  const bad = { ...before, keyPoses: [{ ...before.keyPoses[0], duration: -3 }] };
  await page.locator('#open-file').setInputFiles({ name: 'broken.poise.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(bad)) });
  const alert = page.getByRole('alert');
  await expect(alert).toContainText('broken.poise.json');
  await expect(alert).toContainText('keyPoses[0].duration');
  await expect(alert).toContainText('unchanged');
  expect(await project(page)).toEqual(before);
  await page.screenshot({ path: testInfo.outputPath('malformed-alert.png') });
  await page.getByRole('button', { name: 'Dismiss' }).click();
  await expect(alert).toHaveCount(0);

  await page.locator('#open-file').setInputFiles({ name: 'notjson.poise.json', mimeType: 'application/json', buffer: Buffer.from('{"format": "poise-project",') });
  await expect(page.getByRole('alert')).toContainText('notjson.poise.json');
  await expect(page.getByRole('alert')).toContainText('not valid JSON');
  expect(await project(page)).toEqual(before);
  await expect(page.getByRole('button', { name: 'Undo' })).toBeEnabled(); // history kept too
});

test('a corrupted newest autosave offers the previous good one', async ({ page }, testInfo) => {
  await openApp(page);
  await pickScenario(page, 'suitcase');
  await page.evaluate(() => (window as any).poise.flushAutosave());
  await pickScenario(page, 'climb');
  await page.evaluate(() => (window as any).poise.flushAutosave());
  await page.evaluate(async () => {
    const a = (window as any).poise.autosave;
    const [newest] = await a.list();
    await a.putRaw({ ...newest, text: newest.text.slice(0, 40) }); // a torn write
  });
  await page.reload();
  const dialog = page.getByRole('dialog');
  await expect(dialog).toContainText(/Restore autosave from .+\?/);
  await expect(dialog).toContainText('checksum mismatch');
  await page.screenshot({ path: testInfo.outputPath('restore-dialog.png') });
  await dialog.getByRole('button', { name: 'Restore' }).click();
  await page.evaluate(() => (window as any).poise.restored);
  await expect(page.getByRole('combobox', { name: 'Scenario' })).toHaveValue('suitcase');
  await expect(dialog).toBeHidden();

  await page.reload(); // the restored project is the newest good one now? no edit yet: the dialog comes again
  await page.getByRole('dialog').getByRole('button', { name: 'Start fresh' }).click();
  await page.evaluate(() => (window as any).poise.restored);
  await expect(page.getByRole('combobox', { name: 'Scenario' })).toHaveValue('walk');
});
