//! The part of the benchmark programs that native and browser share: it builds the benchmark
//! characters and scenes from their file texts and turns the timings of
//! [`crate::kernel_bench`] and [`crate::collision::bench`] into records. The command line
//! (`poise bench-kernels`, `poise bench-collision`) and the wasm module (`benchKernels`,
//! `benchCollision`) both call it, so both measure the same code on the same inputs. Not a test:
//! it measures, it does not check. The clock is injected (milliseconds), as in `kernel_bench`.

use crate::character::from_bvh::{build_from_bvh, BvhOptions};
use crate::character::rocketbox::{build_rocketbox, RocketboxOptions};
use crate::collision::bench::run_collision_bench;
use crate::error::{Error, Result};
use crate::io::{bvh::parse_bvh, collada::read_collada, mesh::ReadLimits};
use crate::kernel_bench::run_kernel_bench;
use crate::model::Model;
use crate::scene::{itomp_scene_transform, Scene};
use crate::test_models::random_humanoid;
use serde::{Deserialize, Serialize};

/// The benchmark characters, in table order: the ITOMP Rocketbox URDF (42 DOF), the CMU BVH
/// skeleton (66 DOF), the seeded random test humanoid (36 DOF).
pub const CHARACTERS: [&str; 3] = ["rocketbox", "cmu", "test-humanoid"];

/// File names the character texts are reported under in errors.
pub const ROCKETBOX_FILE: &str = "rocketbox_male.urdf";
/// See [`ROCKETBOX_FILE`].
pub const CMU_FILE: &str = "131_02.bvh";

/// One kernel timing on one character.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KernelRecord {
    /// One of [`CHARACTERS`].
    pub character: String,
    /// Velocity dimension nv of the character's model.
    pub dof: usize,
    /// Kernel name as in [`run_kernel_bench`], e.g. "rnea".
    pub kernel: String,
    /// Mean wall time per call (µs).
    pub microseconds: f64,
    /// Timed calls.
    pub iterations: usize,
    /// Threads one call uses (the kernels are sequential: 1).
    pub threads: usize,
    /// What ran it: "native", "wasm-threads", "wasm-single".
    pub target: String,
}

/// One capsule query timing on one scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CollisionRecord {
    /// Scene name, e.g. "truck_simple".
    pub scene: String,
    /// Triangles of the scene after building.
    pub triangles: usize,
    /// Query label as in [`run_collision_bench`], e.g. "box penetrating".
    pub query: String,
    /// Mean wall time per query (µs).
    pub microseconds: f64,
    /// Timed queries per case.
    pub iterations: usize,
    /// Threads one query uses (1).
    pub threads: usize,
    /// What ran it: "native", "wasm-threads", "wasm-single".
    pub target: String,
}

/// Builds benchmark character `name` (one of [`CHARACTERS`]); `urdf` is the text of
/// `rocketbox_male.urdf`, `bvh` that of a CMU BVH file (only the one `name` needs is read).
pub fn build_character(name: &str, urdf: &str, bvh: &str) -> Result<Model> {
    match name {
        "rocketbox" => build_rocketbox(urdf, ROCKETBOX_FILE, &RocketboxOptions::default()),
        "cmu" => {
            let parsed = parse_bvh(bvh, CMU_FILE)?;
            Ok(build_from_bvh(&parsed, CMU_FILE, &BvhOptions::default())?.model)
        }
        "test-humanoid" => Ok(random_humanoid(1)),
        _ => Err(Error::new(
            "character",
            name,
            format!(
                "unknown character; expected one of {}",
                CHARACTERS.join(", ")
            ),
        )),
    }
}

/// Times every kernel of [`run_kernel_bench`] on each of `characters`, `iterations` calls each.
pub fn bench_kernels(
    characters: &[&str],
    urdf: &str,
    bvh: &str,
    iterations: usize,
    target: &str,
    now: &dyn Fn() -> f64,
) -> Result<Vec<KernelRecord>> {
    let iterations = iterations.max(1);
    let mut out = Vec::new();
    for &name in characters {
        let model = build_character(name, urdf, bvh)?;
        for t in run_kernel_bench(&model, iterations, now) {
            out.push(KernelRecord {
                character: name.to_string(),
                dof: model.nv(),
                kernel: t.name,
                microseconds: t.microseconds,
                iterations,
                threads: 1,
                target: target.to_string(),
            });
        }
    }
    Ok(out)
}

/// Builds an ITOMP scene from its COLLADA text; `name` is its file name ("truck_simple",
/// "dodge", with or without ".dae"), which selects the transform onto the pose files.
pub fn build_scene(name: &str, dae: &str) -> Result<Scene> {
    let transform = itomp_scene_transform(name)
        .ok_or_else(|| Error::new(name, "", "not a known ITOMP scene"))?;
    let parts = read_collada(dae, name, &ReadLimits::default())?.parts;
    Scene::from_parts(&parts, &transform)
}

/// Times the capsule queries of [`run_collision_bench`] on each `(name, COLLADA text)` scene.
pub fn bench_collision(
    scenes: &[(&str, &str)],
    iterations: usize,
    target: &str,
    now: &dyn Fn() -> f64,
) -> Result<Vec<CollisionRecord>> {
    let iterations = iterations.max(1);
    let mut out = Vec::new();
    for &(name, dae) in scenes {
        let scene = build_scene(name, dae)?;
        for (query, microseconds) in run_collision_bench(&scene, iterations, now) {
            out.push(CollisionRecord {
                scene: name.trim_end_matches(".dae").to_string(),
                triangles: scene.triangle_count(),
                query,
                microseconds,
                iterations,
                threads: 1,
                target: target.to_string(),
            });
        }
    }
    Ok(out)
}
