//! glTF 2.0 binary (`.glb`) export of triangle meshes, for the app's 3-D view.
//!
//! **Frame.** glTF is y-up; the world is z-up. Every position and normal is mapped
//! world (x, y, z) → glTF (x, z, −y), a rotation of −90° about x (so windings and handedness are
//! kept). Units stay metres.
//!
//! Layout: one glTF mesh (one triangle primitive) and one node per part, named after it, all in
//! scene 0. Flat shading: every triangle gets its own three vertices with the face normal. Per
//! primitive: `POSITION` and `NORMAL` (f32 VEC3, with the required min/max on positions) and
//! `u32` indices. One double-sided grey material (the scene has open quads). Parts without
//! triangles are left out.

use super::glb::{BinBuffer, ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER};
use super::mesh::MeshPart;
use crate::scene::Scene;
use glam::DVec3;
use serde_json::json;

/// World z-up (m) → glTF y-up (m): (x, y, z) → (x, z, −y).
pub fn world_to_gltf(p: DVec3) -> DVec3 {
    DVec3::new(p.x, p.z, -p.y)
}

/// The scene's parts as a GLB file (see the module documentation).
pub fn scene_to_glb(scene: &Scene) -> Vec<u8> {
    let parts: Vec<&MeshPart> = scene.parts().iter().map(|p| &p.mesh).collect();
    meshes_to_glb(&parts)
}

/// Triangle meshes (world frame, z-up, m) as a GLB file (see the module documentation).
pub fn meshes_to_glb(parts: &[&MeshPart]) -> Vec<u8> {
    let mut buf = BinBuffer::default();
    let mut accessors = Vec::new();
    let mut meshes = Vec::new();
    let mut nodes = Vec::new();
    for part in parts {
        let tris: Vec<[DVec3; 3]> = part
            .indices
            .iter()
            .filter_map(|t| {
                let g = |i: u32| part.positions.get(i as usize).map(|p| world_to_gltf(*p));
                Some([g(t[0])?, g(t[1])?, g(t[2])?])
            })
            .collect();
        if tris.is_empty() {
            continue;
        }
        let mut pos = Vec::with_capacity(tris.len() * 36);
        let mut nrm = Vec::with_capacity(tris.len() * 36);
        let mut idx = Vec::with_capacity(tris.len() * 12);
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for (k, t) in tris.iter().enumerate() {
            let n = (t[1] - t[0])
                .cross(t[2] - t[0])
                .try_normalize()
                .unwrap_or(DVec3::Y);
            for (c, p) in t.iter().enumerate() {
                let pf = p.as_vec3().to_array();
                for a in 0..3 {
                    lo[a] = lo[a].min(pf[a]);
                    hi[a] = hi[a].max(pf[a]);
                    pos.extend_from_slice(&pf[a].to_le_bytes());
                    nrm.extend_from_slice(&(n.as_vec3().to_array()[a]).to_le_bytes());
                }
                idx.extend_from_slice(&((3 * k + c) as u32).to_le_bytes());
            }
        }
        let count = tris.len() * 3;
        let vp = buf.push_view(&pos, Some(ARRAY_BUFFER));
        let vn = buf.push_view(&nrm, Some(ARRAY_BUFFER));
        let vi = buf.push_view(&idx, Some(ELEMENT_ARRAY_BUFFER));
        let a0 = accessors.len();
        accessors.push(json!({"bufferView": vp, "componentType": 5126, "count": count, "type": "VEC3", "min": lo, "max": hi}));
        accessors
            .push(json!({"bufferView": vn, "componentType": 5126, "count": count, "type": "VEC3"}));
        accessors.push(
            json!({"bufferView": vi, "componentType": 5125, "count": count, "type": "SCALAR"}),
        );
        meshes.push(json!({"name": part.name, "primitives": [{
            "attributes": {"POSITION": a0, "NORMAL": a0 + 1}, "indices": a0 + 2, "material": 0, "mode": 4}]}));
        nodes.push(json!({"name": part.name, "mesh": meshes.len() - 1}));
    }
    let node_ids: Vec<usize> = (0..nodes.len()).collect();
    let doc = json!({
        "asset": {"version": "2.0", "generator": concat!("poise-core ", env!("CARGO_PKG_VERSION"))},
        "scene": 0,
        "scenes": [{"name": "scene", "nodes": node_ids}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": [{"name": "scene", "doubleSided": true,
            "pbrMetallicRoughness": {"baseColorFactor": [0.62, 0.64, 0.68, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.9}}],
        "accessors": accessors,
    });
    buf.finish(doc)
}
