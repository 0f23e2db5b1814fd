// Checks the built modules: the threaded one must import a *shared* memory (since nightly 2025-10,
// +atomics alone can link an unshared one, and the page then fails with "#<Memory> could not be
// cloned"); the single-threaded one must not.
import { readFileSync } from 'node:fs';

let failed = false;
for (const v of process.argv.slice(2)) {
  const bytes = readFileSync(`web/generated/poise-${v}/poise_bg.wasm`);
  const memory = memoryImport(bytes);
  const ok = v === 'mt' ? memory === 'shared' : memory !== 'shared';
  console.log(`[wasm] poise-${v}: ${(bytes.length / 1024).toFixed(0)} KiB, memory import: ${memory} ${ok ? 'ok' : 'WRONG'}`);
  if (!ok) failed = true;
}
process.exit(failed ? 1 : 0);

/** 'shared', 'unshared' or 'none': reads the import section (id 2) of a wasm binary. */
function memoryImport(bytes) {
  let p = 8;
  const leb = () => {
    let r = 0, s = 0, b;
    do { b = bytes[p++]; r += (b & 0x7f) * 2 ** s; s += 7; } while (b & 0x80);
    return r;
  };
  const limits = () => { const flags = bytes[p++]; leb(); if (flags & 1) leb(); return flags; };
  while (p < bytes.length) {
    const id = bytes[p++];
    const size = leb();
    const end = p + size;
    if (id !== 2) { p = end; continue; }
    for (let i = 0, n = leb(); i < n; i++) {
      for (let k = 0; k < 2; k++) { const len = leb(); p += len; } // module, field
      const kind = bytes[p++];
      if (kind === 0) leb();                       // function: type index
      else if (kind === 1) { p++; limits(); }      // table: reftype, limits
      else if (kind === 2) return limits() & 2 ? 'shared' : 'unshared';
      else if (kind === 3) p += 2;                 // global: valtype, mutability
      else if (kind === 4) { p++; leb(); }         // tag
    }
    return 'none';
  }
  return 'none';
}
