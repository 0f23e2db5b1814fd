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

/** What the page asks for: the fixture texts and the iteration counts. */
export interface BenchRequest {
  /** 'auto' takes the threaded build when cross-origin isolated, as the app does. */
  build: 'auto' | 'single';
  iterations: number;
  collisionIterations: number;
  urdf: string;
  bvh: string;
  scenes: { name: string; text: string }[];
}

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
}

export type BenchReply = { ok: true; value: BenchResult } | { ok: false; error: string };
