//! Wavefront OBJ text of a scene's triangles (world frame, z-up, metres), one `o` object per part.

use crate::scene::Scene;
use std::fmt::Write;

/// The scene's part triangles as OBJ text: `o <part name>`, `v x y z` (m, world, z-up, not
/// converted), `f` with 1-based indices, counter-clockwise as stored.
pub fn scene_to_obj(scene: &Scene) -> String {
    let mut s = String::from("# poise scene: world frame, z-up, metres\n");
    let mut base = 1usize;
    for part in scene.parts() {
        let m = &part.mesh;
        let name: String = m
            .name
            .chars()
            .map(|c| if c.is_whitespace() { '_' } else { c })
            .collect();
        let _ = writeln!(s, "o {name}");
        for p in &m.positions {
            let _ = writeln!(s, "v {} {} {}", p.x, p.y, p.z);
        }
        for t in &m.indices {
            let _ = writeln!(
                s,
                "f {} {} {}",
                t[0] as usize + base,
                t[1] as usize + base,
                t[2] as usize + base
            );
        }
        base += m.positions.len();
    }
    s
}
