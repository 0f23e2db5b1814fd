/**
 * The benchmark page's harness (not its speed): with a tiny iteration count it must produce a
 * finite timing for every kernel on every character, and for every capsule query on both scenes.
 */
import { test, expect } from './fixtures';

const KERNELS = [
  'forward_kinematics', 'frame_jacobians_all', 'com_jacobian', 'centroidal_momentum',
  'centroidal_momentum_derivative', 'rnea', 'rnea_derivatives', 'crba', 'balance_residual',
  'balance_derivatives',
];
const CHARACTERS: [string, number][] = [['rocketbox', 42], ['cmu', 66], ['test-humanoid', 36]];

test('bench.html times every kernel on every character', async ({ page }) => {
  await page.goto('bench.html?iterations=3&collision=3');
  const res = await page.evaluate(() => window.poiseBench);
  expect(res.build).toBe('threads');
  for (const [character, dof] of CHARACTERS) {
    const recs = res.kernels.filter((r) => r.character === character);
    expect(recs.map((r) => r.kernel).sort(), character).toEqual([...KERNELS].sort());
    for (const r of recs) {
      expect(r.dof, `${character} dof`).toBe(dof);
      expect(Number.isFinite(r.microseconds) && r.microseconds >= 0, `${character} ${r.kernel}: ${r.microseconds}`).toBe(true);
      expect([r.iterations, r.threads, r.target]).toEqual([3, 1, 'wasm-threads']);
    }
  }
  expect(res.kernels).toHaveLength(KERNELS.length * CHARACTERS.length);
  for (const scene of ['truck_simple', 'dodge']) {
    const recs = res.collision.filter((r) => r.scene === scene);
    expect(recs.map((r) => r.query), scene).toContain('box penetrating');
    expect(recs.every((r) => Number.isFinite(r.microseconds) && r.triangles > 0), scene).toBe(true);
  }
  const status = page.getByRole('status', { name: 'Benchmark status' });
  await expect(status).toHaveAttribute('data-state', 'done');
  await expect(page.locator('table').first()).toContainText('rnea_derivatives');
});

test('bench.html?plan= plans a built-in scenario and reports it as poise bench does', async ({ page }) => {
  test.setTimeout(120_000);
  await page.goto('bench.html?plan=walk&runs=1');
  const res = await page.evaluate(() => window.poiseBench);
  expect([res.kernels.length, res.collision.length, res.plans.length]).toEqual([0, 0, 1]);
  const r = res.plans[0];
  expect([r.scenario, r.solver, r.threads, r.frames, r.dof, r.run, r.target]).toEqual(['walk', 'fast', 2, 64, 66, 0, 'wasm-threads']);
  const p = r.timings;
  // ms_per_frame is phases 1-3 over the frames; the worker's wall clock also holds repair and metrics.
  expect(r.ms_per_frame * r.frames).toBeCloseTo(p.phase1 + p.phase2 + p.phase3, 0);
  expect(r.wall_ms).toBeGreaterThan(p.phase1 + p.phase2 + p.phase3 + p.metrics);
  expect(r.phase3_stop).toBe('Reached');
  expect(r.metrics.max_force_residual_pct_weight).toBeLessThan(2);
  await expect(page.getByRole('status', { name: 'Benchmark status' })).toHaveAttribute('data-state', 'done');
  await expect(page.locator('table').first()).toContainText('walk #1');
});
