//! Prints `run_collision_bench` on the ITOMP truck and dodge scenes:
//! `cargo run --release -p poise-core --example collision_bench`.
use poise_core::collision::bench::run_collision_bench;
use poise_core::io::{collada::read_collada, mesh::ReadLimits};
use poise_core::scene::{itomp_scene_transform, Scene};

fn main() {
    let t0 = std::time::Instant::now();
    let now = move || t0.elapsed().as_secs_f64() * 1000.0;
    for (name, text) in [
        (
            "truck_simple",
            include_str!("../tests/fixtures/itomp/truck_simple.dae"),
        ),
        ("dodge", include_str!("../tests/fixtures/itomp/dodge.dae")),
    ] {
        let parts = read_collada(text, name, &ReadLimits::default())
            .expect("fixture reads")
            .parts;
        let scene = Scene::from_parts(&parts, &itomp_scene_transform(name).expect("known"))
            .expect("builds");
        for (label, us) in run_collision_bench(&scene, 200_000, &now) {
            println!("{name:14} {label:20} {us:8.3} us/query");
        }
    }
}
