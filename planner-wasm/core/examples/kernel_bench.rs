//! Times the rigid-body kernels on the 36-dof random test humanoid:
//! `cargo run --release -p poise-core --example kernel_bench [iterations]`.

use poise_core::kernel_bench::run_kernel_bench;
use poise_core::test_models::random_humanoid;
use std::time::Instant;

fn main() {
    let iterations = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_000);
    let model = random_humanoid(1);
    let t0 = Instant::now();
    let now = move || t0.elapsed().as_secs_f64() * 1e3;
    println!(
        "model {} (nv = {}), {iterations} iterations",
        model.name,
        model.nv()
    );
    for t in run_kernel_bench(&model, iterations, &now) {
        println!("{:32} {:8.3} us", t.name, t.microseconds);
    }
}
