//! WebAssembly bindings of `poise-core`. This crate only converts types and holds handles; all
//! computation lives in the core. See `web/src/planner/` for the TypeScript side and
//! `ARCHITECTURE.md` for the boundary contract.

use wasm_bindgen::prelude::*;

pub mod session;

#[cfg(feature = "threads")]
pub use wasm_bindgen_rayon::init_thread_pool;

/// Install the panic hook so a panic becomes a console error instead of a silent trap.
#[wasm_bindgen(start)]
pub fn start() {
    console_error_panic_hook::set_once();
}

/// Version of the core in this module, e.g. "poise-core 0.1.0 (threads)".
#[wasm_bindgen]
pub fn version() -> String {
    let build = if cfg!(feature = "threads") {
        "threads"
    } else {
        "single"
    };
    format!("{} ({build})", poise_core::version())
}

/// Whether this module was built with threads.
#[wasm_bindgen(js_name = hasThreads)]
pub fn has_threads() -> bool {
    cfg!(feature = "threads")
}

/// Threads the core computes with (rayon pool size; 1 in the single-threaded build).
#[wasm_bindgen(js_name = threadCount)]
pub fn thread_count() -> usize {
    poise_core::thread_count()
}

#[wasm_bindgen]
extern "C" {
    /// `performance.now()` (ms, sub-millisecond where the page allows; a global in windows and
    /// workers). `Date.now()` would be too coarse for calls of a few microseconds.
    #[wasm_bindgen(js_namespace = performance, js_name = now)]
    fn performance_now() -> f64;
}

fn bench_target() -> &'static str {
    if cfg!(feature = "threads") {
        "wasm-threads"
    } else {
        "wasm-single"
    }
}

fn to_js(e: impl std::fmt::Display) -> JsError {
    JsError::new(&e.to_string())
}

/// Times the rigid-body kernels on the three benchmark characters (Rocketbox from `urdf_text`,
/// CMU from `bvh_text`, the test humanoid), `iterations` calls each. Returns the records of
/// `poise_core::bench_suite::bench_kernels` as a JSON list.
#[wasm_bindgen(js_name = benchKernels)]
pub fn bench_kernels(
    urdf_text: &str,
    bvh_text: &str,
    iterations: usize,
) -> Result<String, JsError> {
    let now = || performance_now();
    let recs = poise_core::bench_suite::bench_kernels(
        &poise_core::bench_suite::CHARACTERS,
        urdf_text,
        bvh_text,
        iterations,
        bench_target(),
        &now,
    )
    .map_err(to_js)?;
    serde_json::to_string(&recs).map_err(to_js)
}

/// Times the capsule queries on one ITOMP scene (`scene_name` e.g. "truck_simple", its COLLADA
/// text), `iterations` queries per case. Returns the records as a JSON list.
#[wasm_bindgen(js_name = benchCollision)]
pub fn bench_collision(
    scene_name: &str,
    dae_text: &str,
    iterations: usize,
) -> Result<String, JsError> {
    let now = || performance_now();
    let recs = poise_core::bench_suite::bench_collision(
        &[(scene_name, dae_text)],
        iterations,
        bench_target(),
        &now,
    )
    .map_err(to_js)?;
    serde_json::to_string(&recs).map_err(to_js)
}
