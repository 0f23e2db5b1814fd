// What the browser benchmarks share: serve the production build in dist/ with `vite preview`
// (cross-origin isolated, as the app is deployed) and drive Debian's Chromium headless with the
// flags of playwright.config.ts.
import { spawn } from 'node:child_process';
import { chromium } from '@playwright/test';

const chromiumArgs = [
  '--no-sandbox', '--disable-background-networking', '--disable-component-update', '--disable-sync',
  '--disable-quic', '--no-first-run', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
];

/**
 * Starts `vite preview` on `port`, launches Chromium, runs `fn(browser, baseUrl)`, and stops
 * both whatever `fn` does. Returns what `fn` returns.
 */
export async function withPreviewBrowser(port, fn) {
  const base = `http://127.0.0.1:${port}/`;
  const server = spawn(process.execPath, ['node_modules/vite/bin/vite.js', 'preview', '--port', String(port), '--strictPort', '--bypass-lock'], {
    stdio: ['ignore', 'ignore', 'inherit'],
  });
  let browser;
  try {
    await waitFor(base, server, port);
    browser = await chromium.launch({ executablePath: process.env.POISE_CHROMIUM ?? '/usr/bin/chromium', args: chromiumArgs });
    return await fn(browser, base);
  } finally {
    await browser?.close();
    server.kill();
  }
}

async function waitFor(url, server, port) {
  for (let i = 0; i < 300; i++) {
    try {
      if ((await fetch(url)).ok) return;
    } catch {
      // not up yet
    }
    if (server.exitCode !== null) throw new Error(`vite preview exited with ${server.exitCode} (port ${port} busy?)`);
    await new Promise((r) => setTimeout(r, 200));
  }
  throw new Error(`${url} did not come up`);
}
