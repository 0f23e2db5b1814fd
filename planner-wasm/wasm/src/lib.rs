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
