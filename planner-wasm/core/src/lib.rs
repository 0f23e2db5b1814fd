//! # poise-core
//!
//! The planner of Poise as a plain Rust library: the character model, rigid-body dynamics,
//! collision, and the three-phase trajectory planner. It knows nothing of the web; the wasm
//! bindings (`poise-wasm`) and the command line (`poise-cli`) are thin layers on top.
//!
//! Layout: `model` (immutable character), `data` (per-thread workspace), `algorithm/` (one file
//! per rigid-body algorithm, free functions over model and workspace), `character/` (builders
//! from URDF, BVH and glTF skins, anthropometry), `io/` (file formats).

// Index loops read best in the numerical kernels, where several arrays share one index.
#![allow(clippy::needless_range_loop)]

pub mod algorithm;
pub mod bench_suite;
pub mod character;
pub mod collision;
pub mod data;
pub mod dense;
pub mod error;
pub mod io;
pub mod kernel_bench;
pub mod model;
pub mod optim;
pub mod parallel;
pub mod planner;
pub mod rng;
pub mod scenario;
pub mod scene;
pub mod spatial;
pub mod test_models;
pub mod trajectory;

pub use error::{Error, Result};
pub use model::Model;

/// Version string of this build of the core, shown by the app as proof the module loaded.
pub fn version() -> String {
    format!("poise-core {}", env!("CARGO_PKG_VERSION"))
}

/// Number of threads the core computes with: rayon's pool size when built with `parallel`,
/// otherwise 1.
pub fn thread_count() -> usize {
    #[cfg(feature = "parallel")]
    {
        rayon::current_num_threads()
    }
    #[cfg(not(feature = "parallel"))]
    {
        1
    }
}
