/** Messages between the benchmark page (`bench.ts`) and its worker (`bench-worker.ts`). */

/** One kernel timing (the records of `poise_core::bench_suite`, as the CLI writes them). */
export interface KernelRecord {
  character: string;
  dof: number;
  kernel: string;
  microseconds: number;
  iterations: number;
  threads: number;
  target: string;
}

/** One capsule query timing on one scene. */
export interface CollisionRecord {
  scene: string;
  triangles: number;
  query: string;
  microseconds: number;
  iterations: number;
  threads: number;
  target: string;
}

/**
 * One whole plan of a built-in scenario in the browser, fields named as in the records of
 * `poise bench` (the CLI): the plan's time per output frame counts phases 1–3, `wall_ms` also
 * repair, the metrics and the worker's polling, from `Session.start` to `Session.finish`.
 */
export interface PlanRecord {
  scenario: string;
  solver: string;
  threads: number;
  frames: number;
  dof: number;
  /** Phases 1–3 (ms) / frames, as result.json's `ms_per_frame`. */
  ms_per_frame: number;
  /** Start to finish as the page's worker sees it (ms). */
  wall_ms: number;
  repair_ms: number;
  /** result.json's `timings_ms`: phase1, phase2, phase3, metrics, total (ms). */
  timings: Record<string, number>;
  phase3_iterations: number;
  phase3_stop: string;
  /** result.json's `metrics` summary. */
  metrics: Record<string, number>;
  /** Which run of this scenario (0 first; V8 tiers the module up during the first). */
  run: number;
  target: string;
}

/** What the page asks for: the kernels and queries on the fixture texts, or whole plans. */
export type BenchRequest = {
  /** 'auto' takes the threaded build when cross-origin isolated, as the app does. */
  build: 'auto' | 'single';
} & (
  | {
    kind: 'kernels';
    iterations: number;
    collisionIterations: number;
    urdf: string;
    bvh: string;
    scenes: { name: string; text: string }[];
  }
  | {
    kind: 'plans';
    /** Scenarios to plan (`<name>.json` in `scenarioBase`, an absolute URL of their folder). */
    plans: string[];
    /** Plans of each scenario. */
    runs: number;
    scenarioBase: string;
  }
);

/** The result `window.poiseBench` resolves to. */
export interface BenchResult {
  build: 'threads' | 'single';
  /** Size of the rayon pool of the module (each kernel call itself runs on one thread). */
  poolThreads: number;
  version: string;
  isolated: boolean;
  userAgent: string;
  kernels: KernelRecord[];
  collision: CollisionRecord[];
  plans: PlanRecord[];
}

export type BenchReply = { ok: true; value: BenchResult } | { ok: false; error: string };
