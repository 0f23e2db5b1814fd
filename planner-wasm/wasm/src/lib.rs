//! WebAssembly bindings of `poise-core`. This crate only converts types and holds handles; all
//! computation lives in the core. See `web/src/planner/` for the TypeScript side and
//! `ARCHITECTURE.md` for the boundary contract.

use wasm_bindgen::prelude::*;

pub mod heap;
pub mod session;

#[global_allocator]
static HEAP: heap::CountingAllocator = heap::CountingAllocator::new();

#[cfg(feature = "threads")]
pub use wasm_bindgen_rayon::init_thread_pool;

/// The message of the first panic since the last `takePanic` (any thread).
static PANIC: std::sync::Mutex<Option<String>> = std::sync::Mutex::new(None);

/// Installs the panic hook: a panic (on any thread) is kept for `takePanic` and written to the
/// console, then the module traps (`RuntimeError: unreachable`). The worker turns the pair into an
/// error the app shows and replaces itself (see `web/src/planner/worker.ts`): after a trap the
/// module's state cannot be trusted.
#[wasm_bindgen(start)]
pub fn start() {
    std::panic::set_hook(Box::new(|info| {
        // try_lock: a panic while the lock is held must not deadlock in the hook.
        if let Ok(mut slot) = PANIC.try_lock() {
            slot.get_or_insert_with(|| info.to_string());
        }
        console_error_panic_hook::hook(info);
    }));
}

/// The message of the first panic since the last call ("panicked at src/x.rs:1:2:\nmessage"),
/// or `undefined` when nothing panicked. Clears it.
#[wasm_bindgen(js_name = takePanic)]
pub fn take_panic() -> Option<String> {
    PANIC.lock().ok().and_then(|mut p| p.take())
}

/// Test hook: panics with `message` (on a rayon thread when `on_pool` and the module has threads),
/// so tests can check that a panic becomes an error the app shows and the worker is replaced.
#[wasm_bindgen(js_name = debugPanic)]
pub fn debug_panic(message: &str, on_pool: bool) {
    let message = message.to_string();
    #[cfg(feature = "threads")]
    if on_pool {
        rayon::spawn(move || panic!("{message}"));
        return;
    }
    let _ = on_pool;
    panic!("{message}");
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

/// Bytes the module's heap holds for the program now (live allocations of every thread; see
/// `heap.rs`). Unlike the linear memory's size, this goes down when things are freed.
#[wasm_bindgen(js_name = heapInUseBytes)]
pub fn heap_in_use_bytes() -> usize {
    HEAP.in_use()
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

/// Validates one file a user brings, with the same readers and builders the planner uses and the
/// same messages as `poise check` (`poise_core::io::check`).
///
/// - `name`: the file's name; its extension decides the kind (`.urdf`, `.bvh`, `.prm`/`.path`,
///   `.glb`/`.gltf`, `.dae`, `.stl`, scenario `.json`), as for `poise check`. It is also the
///   `source` of every problem.
/// - `bytes`: the file's content (copied into the module; the caller keeps its array).
///
/// Returns JSON text, never throws for a bad file:
/// `{"ok": boolean, "kind": "urdf"|"bvh"|"rbprm"|"gltf"|"collada"|"stl"|"scenario"|"unknown",
///   "summary": string, "problems": [{"source": string, "location": string, "message": string}]}`.
/// `ok` is true exactly when `problems` is empty; `summary` is one line on what a valid file
/// holds (empty otherwise); `location` is the place in the file ("line 12", "joint 'knee'
/// (line 40)", "skin 0"), empty when the problem concerns the whole file. Each reader stops at
/// its first problem, so `problems` has at most one entry today. Files beyond the limits of
/// `poise_core::io::limits` (e.g. 256 MiB, 5 million triangles) are problems, not crashes.
#[wasm_bindgen(js_name = checkFile)]
pub fn check_file(name: &str, bytes: &[u8]) -> String {
    poise_core::io::check::check(name, bytes)
        .to_json()
        .to_string()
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
