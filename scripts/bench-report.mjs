// Turns benchmark JSON files into the Markdown tables of BENCHMARKS.md (prints them; writes
// nothing). Each option takes a comma-separated list of runs of the same benchmark; every run is
// shown, and ratios use the fastest run of each side. Usage:
//   node scripts/bench-report.mjs --native n1.json,n2.json --wasm w1.json,w2.json \
//        [--collision-native c1.json,c2.json] [--collision-wasm d1.json,d2.json]
// The Pinocchio / coal figures come from planner-wasm/cli/src/reference.json (the CLI's too):
// linear in nv between the measured nv, the nearest measured nv outside that range.
import { readFileSync } from 'node:fs';
import { parseArgs } from 'node:util';

const { values: opt } = parseArgs({
  options: {
    native: { type: 'string' },
    wasm: { type: 'string' },
    'collision-native': { type: 'string' },
    'collision-wasm': { type: 'string' },
  },
});
const load = (list) => (list ? list.split(',').map((f) => JSON.parse(readFileSync(f, 'utf8'))) : []);
const ref = JSON.parse(readFileSync(new URL('../planner-wasm/cli/src/reference.json', import.meta.url), 'utf8'));
const f = (v, d = 2) => (v === undefined || Number.isNaN(v) ? '–' : v.toFixed(d));
const unique = (xs) => [...new Set(xs)];

/** Pinocchio time at `nv`: interpolated inside the measured range, the nearest end outside. */
function pinocchio(kernel, nv) {
  const e = ref.kernels[kernel];
  if (!e) return undefined;
  const xs = ref.nv, ys = e.microseconds;
  if (nv <= xs[0]) return ys[0];
  if (nv >= xs[xs.length - 1]) return ys[ys.length - 1];
  const i = xs.findIndex((x) => x >= nv);
  const t = (nv - xs[i - 1]) / (xs[i] - xs[i - 1]);
  return ys[i - 1] + t * (ys[i] - ys[i - 1]);
}

const native = load(opt.native), wasm = load(opt.wasm);
const pick = (runs, pred) => runs.map((r) => r.find(pred)?.microseconds);
const best = (xs) => Math.min(...xs.filter((x) => x !== undefined));
if (native.length) {
  for (const character of unique(native[0].map((r) => r.character))) {
    const dof = native[0].find((r) => r.character === character).dof;
    const nvs = ref.nv;
    const how = dof < nvs[0] ? `nearest measured nv ${nvs[0]}` : dof > nvs[nvs.length - 1] ? `nearest measured nv ${nvs[nvs.length - 1]} (not extrapolated)` : nvs.includes(dof) ? `nv ${dof}` : `interpolated to nv ${dof}`;
    console.log(`\n### ${character}, nv = ${dof} (Pinocchio: ${how})\n`);
    console.log('| kernel | native µs (runs) | wasm µs (runs) | wasm / native | Pinocchio µs | native / Pinocchio |');
    console.log('|---|---|---|---|---|---|');
    for (const kernel of unique(native[0].filter((r) => r.character === character).map((r) => r.kernel))) {
      const is = (r) => r.character === character && r.kernel === kernel;
      const n = pick(native, is), w = pick(wasm, is);
      const nb = best(n), wb = wasm.length ? best(w) : undefined;
      const p = pinocchio(kernel, dof);
      console.log(`| ${kernel} | ${n.map((x) => f(x)).join(' / ')} | ${w.map((x) => f(x)).join(' / ') || '–'} | ${f(wb / nb)} | ${f(p)} | ${p ? f(nb / p) : '–'} |`);
    }
  }
}
const cn = load(opt['collision-native']), cw = load(opt['collision-wasm']);
if (cn.length) {
  console.log('\n### Capsule queries\n');
  console.log('| scene (triangles) | query | native µs (runs) | wasm µs (runs) | wasm / native | coal µs | native / coal |');
  console.log('|---|---|---|---|---|---|---|');
  for (const rec of cn[0]) {
    const is = (r) => r.scene === rec.scene && r.query === rec.query;
    const n = pick(cn, is), w = pick(cw, is);
    const nb = best(n), wb = cw.length ? best(w) : undefined;
    const c = ref.collision[rec.query]?.microseconds;
    console.log(`| ${rec.scene} (${rec.triangles}) | ${rec.query} | ${n.map((x) => f(x, 3)).join(' / ')} | ${w.map((x) => f(x, 3)).join(' / ') || '–'} | ${f(wb / nb)} | ${c ?? '–'} | ${c ? f(nb / c) : '–'} |`);
  }
}
