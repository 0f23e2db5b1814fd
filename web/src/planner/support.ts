/**
 * What the browser must offer before the planner's WebAssembly can start. Both builds use
 * WebAssembly SIMD (`scripts/build-wasm.sh`); a browser without it would fail to compile the
 * module with a message that names an opcode, not the browser, so this is asked first.
 */
import { simd } from 'wasm-feature-detect';

/** Why this browser cannot run the planner, or null when it can. */
export async function plannerUnsupported(): Promise<string | null> {
  if (typeof WebAssembly !== 'object') return 'this browser has no WebAssembly';
  if (!(await simd())) {
    return 'this browser lacks WebAssembly SIMD, which the planner needs (Chrome or Edge 91+, Firefox 89+, Safari 16.4+)';
  }
  return null;
}
