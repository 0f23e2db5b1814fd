/**
 * Importing the user's own files: a BVH clip (key frames chosen in a dialog, foot contacts
 * detected), a rigged glTF character (bone-mapping report), a scene mesh, a malformed file
 * (an error naming it, nothing lost), a BVH the app exported, imported back and planned, and the
 * GLB export of a plan on the rigged glTF character (its own skinned mesh, read back with three.js).
 */
import { readFile } from 'node:fs/promises';
import type { Page } from '@playwright/test';
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { expect, test } from './fixtures';
import { changedFraction, openApp, settle } from './helpers';

const project = (page: Page) => page.evaluate(() => (window as any).poise.store.project);
const status = (page: Page) => page.getByRole('status', { name: 'Planner status' });
const rows = (page: Page) => page.getByRole('list', { name: 'Key pose timeline' }).getByRole('listitem');

async function importFile(page: Page, file: { name: string; mimeType: string; buffer: Buffer }) {
  await page.getByRole('button', { name: 'Import…' }).click();
  await page.getByLabel('File to import').setInputFiles(file);
}

async function importBvh(page: Page, name: string, buffer: Buffer, frames: string) {
  await importFile(page, { name, mimeType: 'text/plain', buffer });
  const dialog = page.getByRole('dialog', { name: 'Import a motion-capture clip' });
  await expect(dialog).toBeVisible();
  await dialog.getByRole('textbox', { name: 'Key frames' }).fill(frames);
  await dialog.getByRole('button', { name: 'Import', exact: true }).click();
}

test('a BVH clip imports with chosen key frames and detected foot contacts, and plans', async ({ page }) => {
  await openApp(page);
  const bvh = await readFile('public/mocap/131_02.bvh');
  // A bad frame list is answered in the dialog, then a good one imports.
  await importFile(page, { name: '131_02.bvh', mimeType: 'text/plain', buffer: bvh });
  const dialog = page.getByRole('dialog', { name: 'Import a motion-capture clip' });
  await dialog.getByRole('textbox', { name: 'Key frames' }).fill('288, 233');
  await dialog.getByRole('button', { name: 'Import', exact: true }).click();
  await expect(dialog).toContainText('key frames must increase');
  await dialog.getByRole('textbox', { name: 'Key frames' }).fill('233, 260, 288');
  await dialog.getByRole('button', { name: 'Import', exact: true }).click();
  await expect(page.getByRole('alert').filter({ hasText: 'Imported “131_02.bvh”' })).toBeVisible();
  await expect(rows(page)).toHaveCount(3);
  await expect(page.getByRole('combobox', { name: 'Scenario' })).toHaveValue('custom');
  await expect(page.getByRole('combobox', { name: 'Scenario' }).locator('option:checked')).toHaveText('Imported: 131_02.bvh');
  const p = await project(page);
  expect(p.custom.scenario.poses).toEqual({ kind: 'bvh-frames', frames: [233, 260, 288] });
  // 28 frames of the clip's frame time: shown to the millisecond, kept exact in the project
  const dt = p.keyPoses[1].duration / 28;
  expect(dt).toBeCloseTo(1 / 120, 4);
  await expect(page.getByRole('spinbutton', { name: 'Duration after key pose 2 (s)' })).toHaveValue(String(+(28 * dt).toFixed(3)));
  // Foot contacts were detected in every key pose (both feet down at 233 and 288).
  for (const k of [p.keyPoses[0], p.keyPoses[2]]) {
    expect(k.contacts.filter((c: any) => c.limb.endsWith('foot') && c.active && c.detected)).toHaveLength(2);
  }
  await page.getByRole('button', { name: 'Plan', exact: true }).click();
  await expect(status(page)).toHaveAttribute('data-notice', 'planned', { timeout: 120_000 });
  const plan = await page.evaluate(() => (window as any).poise.lastPlan);
  expect(plan.frames).toBe(Math.round((288 - 233) / 120 * 30) + 1);
  // The import's report goes by itself (INFO_TOAST_MS), uncovering the plan card; errors stay.
  await expect(page.getByRole('alert').filter({ hasText: 'Imported “131_02.bvh”' })).toBeHidden({ timeout: 25_000 });
  // Reload: the imported clip comes back from the autosave with the project.
  await page.evaluate(() => (window as any).poise.flushAutosave());
  await page.reload();
  await openApp(page);
  await expect(page.getByRole('combobox', { name: 'Scenario' })).toHaveValue('custom');
  await expect(rows(page)).toHaveCount(3);
});

test('a rigged glTF character imports standing, with the bones it mapped; undo goes back', async ({ page }) => {
  await openApp(page);
  const before = await project(page);
  await importFile(page, { name: 'RiggedFigure.glb', mimeType: 'model/gltf-binary', buffer: await readFile('public/characters/RiggedFigure.glb') });
  const report = page.getByRole('alert').filter({ hasText: 'Imported “RiggedFigure.glb”' });
  await expect(report).toContainText(/Bones: \d+ mapped/);
  await expect(rows(page)).toHaveCount(2);
  await expect(page.getByRole('status', { name: 'Static balance' })).toHaveAttribute('data-balanced', 'true');
  // The file's own mesh is drawn instead of the capsules, posed where they are.
  await expect.poll(() => page.evaluate(() => (window as any).poise.player.skinned)).toBe(true);
  const sameBox = async () => {
    const b = await page.evaluate(() => (window as any).poise.player.skinAndCapsuleBoxes());
    const [s, c] = [b.skin, b.capsules];
    for (let k = 0; k < 3; k++) {
      expect(Math.abs((s[0][k] + s[1][k]) / 2 - (c[0][k] + c[1][k]) / 2), `centre ${k}: ${JSON.stringify(b)}`).toBeLessThan(0.15);
    }
    // Height (three.js y): the mesh and its capsules both stand about as tall.
    expect((s[1][1] - s[0][1]) / (c[1][1] - c[0][1])).toBeGreaterThan(0.8);
    expect((s[1][1] - s[0][1]) / (c[1][1] - c[0][1])).toBeLessThan(1.25);
  };
  await sameBox();
  // Raise the right hand 40 cm: the mesh's arm goes with it (the capsules are hidden, so the
  // pixels that change are the mesh's).
  const view = page.getByRole('img', { name: '3D view of the character and scene' });
  const box = (await view.boundingBox())!;
  await page.getByRole('button', { name: 'Drag right hand' }).click();
  await settle(page);
  const shot = await page.screenshot();
  const reply = await page.evaluate(async () => {
    const e = (window as any).poise.poseEditor;
    const p = e.handlePosition() as number[];
    return e.dragTo([p[0], p[1], p[2] + 0.4]);
  });
  expect(reply.max_point_error_m).toBeLessThan(0.01);
  await settle(page);
  const changed = changedFraction(shot, await page.screenshot(), box);
  expect(changed).toBeGreaterThan(0.008);
  await sameBox();
  await page.screenshot({ path: 'test-results/import-gltf.png' });
  // Planned, it follows the motion.
  await page.getByRole('button', { name: 'Plan', exact: true }).click();
  await expect(page.getByRole('status', { name: 'Planner status' })).toHaveAttribute('data-notice', 'planned', { timeout: 120_000 });
  await expect.poll(() => page.evaluate(() => (window as any).poise.player.skinned)).toBe(true);
  await page.evaluate(() => (window as any).poise.player.clock.seekFrame(10));
  await sameBox();
  // A frame that penetrates tints the mesh red, as it tints the capsules (the highlight is on by
  // default): mark frame 20 as 1 cm inside the scene.
  const tintedAt = (f: number) => page.evaluate((f) => {
    const pl = (window as any).poise.player;
    pl.clock.seekFrame(f);
    return pl.tinted as boolean;
  }, f);
  expect(await tintedAt(20)).toBe(false);
  await page.evaluate(() => { (window as any).poise.player.motion.metrics.penetration[20] = 0.01; });
  expect(await tintedAt(21)).toBe(false);
  expect(await tintedAt(20)).toBe(true);
  await settle(page);
  const red = await page.screenshot({ path: 'test-results/import-gltf-penetration.png' });
  await page.evaluate(() => (window as any).poise.player.setOverlay('penetration', false));
  expect(await tintedAt(20)).toBe(false);
  await settle(page);
  expect(changedFraction(red, await page.screenshot(), box)).toBeGreaterThan(0.003);
  await page.evaluate(() => (window as any).poise.player.setOverlay('penetration', true));
  await page.getByRole('button', { name: 'Undo' }).click(); // the drag
  await page.getByRole('button', { name: 'Undo' }).click(); // the import
  await expect(page.getByRole('combobox', { name: 'Scenario' })).toHaveValue('walk');
  expect(await project(page)).toEqual(before);
  await expect.poll(() => page.evaluate(() => (window as any).poise.player.skinned)).toBe(false);
});

test('the GLB export of a plan on a rigged glTF character is that file\'s skinned mesh, animated by the planned motion', async ({ page }, testInfo) => {
  await openApp(page);
  await importFile(page, { name: 'RiggedFigure.glb', mimeType: 'model/gltf-binary', buffer: await readFile('public/characters/RiggedFigure.glb') });
  await expect(page.getByRole('alert').filter({ hasText: 'Imported “RiggedFigure.glb”' })).toBeVisible();
  await expect.poll(() => page.evaluate(() => (window as any).poise.player.skinned)).toBe(true);
  await page.getByRole('button', { name: 'Plan', exact: true }).click();
  await expect(status(page)).toHaveAttribute('data-notice', 'planned', { timeout: 120_000 });
  await expect.poll(() => page.evaluate(() => (window as any).poise.player.skinned)).toBe(true);
  const glbButton = page.getByRole('button', { name: 'GLB animation', exact: true });
  await expect(glbButton).toHaveAttribute('title', /your own character's skinned mesh \(RiggedFigure\)/);
  const d = page.waitForEvent('download');
  await glbButton.click();
  const file = await d;
  expect(file.suggestedFilename()).toBe('poise-imported-RiggedFigure.glb');
  const path = testInfo.outputPath(file.suggestedFilename());
  await file.saveAs(path);
  const bytes = await readFile(path);
  expect(bytes.subarray(0, 4).toString('latin1')).toBe('glTF');

  // What the app draws: the skin's bones (scene coordinates, y-up) at every frame of the final motion.
  const shown = await page.evaluate(() => {
    const p = (window as any).poise;
    let mesh: any = null;
    p.viewport.scene.traverse((o: any) => { if (!mesh && o.isSkinnedMesh && o.parent?.name?.startsWith('skin-')) mesh = o; });
    const m = p.lastPlanMotion;
    const frames: { frame: number; positions: number[][] }[] = [];
    for (let f = 0; f < m.frames; f++) {
      p.player.clock.seekFrame(f);
      frames.push({ frame: p.player.frame, positions: mesh.skeleton.bones.map((b: any) => [b.matrixWorld.elements[12], b.matrixWorld.elements[13], b.matrixWorld.elements[14]]) });
    }
    return { finalShown: p.player.motion === m, t: Array.from(m.t as Float64Array), skinJoints: p.player.character.skin.length as number,
      names: mesh.skeleton.bones.map((b: any) => b.name as string) as string[], frames };
  });
  expect(shown.finalShown).toBe(true);
  expect(shown.frames.map((x) => x.frame)).toEqual(shown.t.map((_, f) => f));

  // The file, read as three.js reads it: one skinned mesh on bones of the character's skin, one
  // animation with a position and a rotation track on every bone, as long as the motion.
  const gltf = await new GLTFLoader().parseAsync(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength) as ArrayBuffer, '');
  const meshes: THREE.SkinnedMesh[] = [];
  gltf.scene.traverse((o) => { if ((o as THREE.SkinnedMesh).isSkinnedMesh) meshes.push(o as THREE.SkinnedMesh); });
  expect(meshes.length).toBeGreaterThan(0);
  const bones = meshes[0].skeleton.bones;
  expect(bones).toHaveLength(shown.skinJoints);
  expect(bones.map((b) => b.name)).toEqual(shown.names.map((n) => THREE.PropertyBinding.sanitizeNodeName(n)));
  for (const m of meshes) expect(m.skeleton.bones.every((b, i) => b === bones[i]), `${m.name} uses the same bones`).toBe(true);
  expect(gltf.animations).toHaveLength(1);
  const clip = gltf.animations[0];
  const trackNames = new Set(clip.tracks.map((t) => t.name));
  for (const b of bones) {
    expect(trackNames.has(`${b.name}.position`), `${b.name}.position`).toBe(true);
    expect(trackNames.has(`${b.name}.quaternion`), `${b.name}.quaternion`).toBe(true);
  }
  const t = shown.t, dt = t[1] - t[0];
  expect(Math.abs(clip.duration - (t[t.length - 1] - t[0]))).toBeLessThan(dt);

  // Sampled at each frame's time, the bones are where the app draws them in that frame; the
  // fastest bone moves well over the tolerance from one frame to the next, so a file a frame off
  // (or of another motion) fails.
  const mixer = new THREE.AnimationMixer(gltf.scene);
  const action = mixer.clipAction(clip).setLoop(THREE.LoopOnce, 1);
  action.clampWhenFinished = true;
  action.play();
  const v = (x: number[]) => new THREE.Vector3(x[0], x[1], x[2]);
  let worst = 0, fastest = 0;
  shown.frames.forEach(({ positions }, f) => {
    mixer.setTime(t[f] - t[0]);
    gltf.scene.updateMatrixWorld(true);
    bones.forEach((b, i) => {
      const d = new THREE.Vector3().setFromMatrixPosition(b.matrixWorld).distanceTo(v(positions[i]));
      if (d > worst) worst = d;
      if (f > 0) fastest = Math.max(fastest, v(positions[i]).distanceTo(v(shown.frames[f - 1].positions[i])));
    });
  });
  expect(worst, 'largest distance (m) between an exported bone and the app\'s in the same frame').toBeLessThan(1e-4);
  expect(fastest, 'largest step (m) of a bone from one frame to the next').toBeGreaterThan(1e-3);
});

test('a glTF character whose parts hang rigidly from its bones is drawn as capsules, with a notice saying why', async ({ page }) => {
  await openApp(page);
  await importFile(page, { name: 'RobotExpressive.glb', mimeType: 'model/gltf-binary', buffer: await readFile('public/characters/RobotExpressive.glb') });
  const status = page.getByRole('status', { name: 'Planner status' });
  await expect(status).toHaveAttribute('data-notice', 'skin-failed', { timeout: 30_000 });
  await expect(status).toContainText(/RobotExpressive\.glb: 15 of its meshes .* hang rigidly from bones/);
  await expect(status).toContainText('drawn as its capsules');
  expect(await page.evaluate(() => (window as any).poise.player.skinned)).toBe(false);
  await expect(rows(page)).toHaveCount(2); // the import itself stands
});

test('a scene mesh adds to the current scenario; a malformed file is refused and nothing is lost', async ({ page }) => {
  await openApp(page);
  const triangles = await page.evaluate(() => (window as any).poise.sceneTriangles);
  await importFile(page, { name: 'truck_simple.dae', mimeType: 'model/vnd.collada+xml', buffer: await readFile('public/scenes/truck_simple.dae') });
  await expect(page.getByRole('alert').filter({ hasText: 'Imported “truck_simple.dae”' })).toBeVisible();
  await expect.poll(() => page.evaluate(() => (window as any).poise.sceneTriangles)).toBeGreaterThan(triangles);
  const p = await project(page);
  expect(p.keyPoses.map((k: any) => k.id)).toEqual(['k1', 'k2']); // the walk's poses are kept
  expect(p.custom.scenario.scene.meshes).toEqual([{ file: 'user:truck_simple.dae' }]);

  const kept = await project(page);
  await importFile(page, { name: 'broken.glb', mimeType: 'model/gltf-binary', buffer: Buffer.from('glTF this is not a real file') });
  const alert = page.getByRole('alert').filter({ hasText: 'Could not import “broken.glb”' });
  await expect(alert).toContainText('broken.glb');
  await expect(alert).toContainText('Your project is unchanged');
  await importFile(page, { name: 'notes.txt', mimeType: 'text/plain', buffer: Buffer.from('hello') });
  await expect(page.getByRole('alert').filter({ hasText: 'Could not import “notes.txt”' })).toContainText('is not a file Poise imports');
  expect(await project(page)).toEqual(kept);
  await expect(status(page)).toHaveAttribute('data-state', 'ready');
});

test('a BVH the app exported imports back as a clip and plans', async ({ page }, testInfo) => {
  await openApp(page);
  await page.getByRole('button', { name: 'Plan', exact: true }).click();
  await expect(status(page)).toHaveAttribute('data-notice', 'planned', { timeout: 120_000 });
  const d = page.waitForEvent('download');
  await page.getByRole('button', { name: 'BVH', exact: true }).click();
  const file = await d;
  const path = testInfo.outputPath(file.suggestedFilename());
  await file.saveAs(path);
  await importBvh(page, 'poise-walk.bvh', await readFile(path), '0, 63');
  await expect(page.getByRole('alert').filter({ hasText: 'Imported “poise-walk.bvh”' })).toBeVisible();
  await expect(rows(page)).toHaveCount(2);
  await page.getByRole('button', { name: 'Plan', exact: true }).click();
  await expect(status(page)).toHaveAttribute('data-notice', 'planned', { timeout: 120_000 });
  // The imported scenario's exports are named after it (its session key holds colons).
  const again = page.waitForEvent('download');
  await page.getByRole('button', { name: 'BVH', exact: true }).click();
  expect((await again).suggestedFilename()).toBe('poise-imported.bvh');
});

test('a payload added to a hand changes the character mass and undoes', async ({ page }) => {
  await openApp(page);
  await expect(page.getByRole('list', { name: 'Payloads carried' })).toContainText('Nothing carried');
  const poses = (await project(page)).keyPoses;
  await page.getByRole('combobox', { name: 'Hand that carries the new payload' }).selectOption('right_hand');
  await page.getByRole('spinbutton', { name: 'Mass of the new payload (kg)' }).fill('12');
  await page.getByRole('button', { name: 'Add payload' }).click();
  await expect(page.getByRole('list', { name: 'Payloads carried' })).toContainText('payload 1 in the right hand');
  await expect(page.getByRole('combobox', { name: 'Scenario' }).locator('option:checked')).toHaveText('Walking (carrying 12 kg)');
  const p = await project(page);
  expect(p.keyPoses).toEqual(poses); // the key poses are kept
  expect(p.custom.scenario.payloads).toEqual([expect.objectContaining({ limb: 'right_hand', mass_kg: 12 })]);
  // The balance readout weighs the payload: 75 kg + 12 kg.
  await expect(page.getByRole('status', { name: 'Static balance' })).toHaveAttribute('data-verdict', /./);
  const weight = await page.evaluate(() => (window as any).poise.poseEditor.balance.weight_n);
  expect(weight).toBeCloseTo(87 * 9.81, 0);
  const mass = page.getByRole('spinbutton', { name: 'Mass of payload 1 (kg)' });
  await mass.fill('800');
  await mass.press('Enter');
  await expect(page.getByRole('alert').filter({ hasText: 'That payload is not possible' })).toBeVisible();
  await page.getByRole('button', { name: 'Undo' }).click();
  await expect(page.getByRole('combobox', { name: 'Scenario' })).toHaveValue('walk');
  await expect(page.getByRole('list', { name: 'Payloads carried' })).toContainText('Nothing carried');
});
