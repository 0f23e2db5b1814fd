import { fileURLToPath } from 'node:url';
import { defineConfig } from 'vite';

// Threads need cross-origin isolation (SharedArrayBuffer). POISE_NO_ISOLATION=1 serves the same
// build without these headers, which is how the e2e tests check the single-threaded fallback.
const isolation = process.env.POISE_NO_ISOLATION
  ? {}
  : { 'Cross-Origin-Opener-Policy': 'same-origin', 'Cross-Origin-Embedder-Policy': 'require-corp' };

export default defineConfig({
  root: 'web',
  publicDir: '../public',
  base: './',
  // three.js alone is ~640 kB minified; one chunk for it is expected. Two pages: the app and the
  // kernel benchmark (bench.html, see scripts/bench-wasm.mjs).
  build: {
    outDir: '../dist',
    emptyOutDir: true,
    target: 'es2022',
    chunkSizeWarningLimit: 1024,
    rolldownOptions: {
      input: {
        main: fileURLToPath(new URL('./web/index.html', import.meta.url)),
        bench: fileURLToPath(new URL('./web/bench.html', import.meta.url)),
      },
    },
  },
  worker: { format: 'es' },
  server: { headers: isolation, host: '127.0.0.1', port: 5173 },
  preview: { headers: isolation, host: '127.0.0.1', port: 4173, strictPort: true },
});
