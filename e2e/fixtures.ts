/**
 * The test fixture every e2e test uses: a page on which any `pageerror`, console error or
 * three.js warning (a use of its API that it has deprecated or cannot honour) fails the test
 * (collected, and checked after the test body).
 */
import { test as base, expect, type Page } from '@playwright/test';

export const test = base.extend<{ page: Page }>({
  page: async ({ page }, use) => {
    const problems: string[] = [];
    page.on('pageerror', (e) => problems.push(`pageerror: ${e.message}`));
    page.on('console', (m) => {
      if (m.type() === 'error') problems.push(`console error: ${m.text()}`);
      else if (m.type() === 'warning' && m.text().startsWith('THREE.')) problems.push(`three.js warning: ${m.text()}`);
    });
    await use(page);
    expect(problems, 'the page reported errors').toEqual([]);
  },
});

export { expect };

/** Waits until the status line says the planner worker is ready and returns its data. */
export async function plannerStatus(page: Page) {
  const status = page.getByRole('status', { name: 'Planner status' });
  await expect(status).toHaveAttribute('data-state', 'ready');
  return {
    text: (await status.textContent()) ?? '',
    build: await status.getAttribute('data-build'),
    threads: Number(await status.getAttribute('data-threads')),
    version: (await status.getAttribute('data-version')) ?? '',
  };
}
