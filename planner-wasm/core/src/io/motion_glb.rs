//! `motion.glb`: a planned motion as an animated glTF 2.0 binary that plays as is in three.js,
//! Blender and Unity (glTFast / UnityGLTF).
//!
//! **Frame and units.** glTF is y-up; the model world is z-up. Node 0 (named after the motion)
//! is the only scene root and carries the fixed rotation of −90° about x that maps world
//! (x, y, z) → glTF (x, z, −y) (the convention of [`crate::io::gltf_export::world_to_gltf`]);
//! everything below it is in the model's own frames. Metres, seconds.
//!
//! **Nodes.** One node per exported body ([`crate::io::motion_bvh::motion_bodies`]: Euler chains
//! collapsed exactly as in `motion.bvh`), named alike, as children of node 0 in the body tree.
//! A body node's frame is the model body frame (`data.omi` of the chain's last joint): its local
//! transform is translation = the body's offset in its parent body (the world position for the
//! root body) and rotation = (parent body world rotation)⁻¹ · (own world rotation). The rest TRS
//! of every node is its transform at the first sample.
//!
//! **Animation.** One animation named after the motion, with one `rotation` channel per body node
//! and one `translation` channel for the root body (the only translation that changes: every
//! other chain is revolute, so its offset is constant). LINEAR interpolation; the shared input
//! accessor holds the sample times minus the first one (s, starting at 0). Quaternions are kept
//! in one hemisphere from frame to frame so that interpolation takes the short way.
//!
//! **Mesh.** Each body with collision capsules gets one mesh (one triangle primitive, smooth
//! normals, u32 indices): each capsule as a low-poly capsule (12 segments around, 3 rings per
//! hemisphere) in the body frame. One shared grey material.
//!
//! **Errors** ([`crate::Error`], source "motion.glb"): no samples, a configuration of the wrong
//! length, a NaN or infinite value, times that do not increase strictly (also after rounding to
//! f32), or a model the body layout cannot express.

use glam::{DQuat, DVec3};
use serde_json::{json, Value};

use super::glb::{f32_bytes, u32_bytes, BinBuffer, ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER};
use super::motion_bvh::{body_locals, check_samples, motion_bodies};
use crate::data::Data;
use crate::error::{Error, Result};
use crate::model::{Capsule, Model};
use crate::trajectory::Sample;

const SRC: &str = "motion.glb";
/// Segments around a capsule.
const SEGMENTS: usize = 12;
/// Latitude rings per hemisphere (the equator included, the pole excluded).
const RINGS: usize = 3;

/// The animated GLB of `samples` (their times `t` in seconds, strictly increasing); `name`
/// names the root node, the scene and the animation. See the module documentation.
pub fn motion_glb(model: &Model, samples: &[Sample], name: &str) -> Result<Vec<u8>> {
    check_samples(model, samples, SRC)?;
    let times = relative_times(samples)?;
    let bodies = motion_bodies(model)?;
    let name = if name.is_empty() { "motion" } else { name };

    // Local TRS of every body at every sample.
    let mut data = Data::new(model);
    let mut locals = Vec::with_capacity(bodies.len());
    let mut rot: Vec<Vec<DQuat>> = vec![Vec::with_capacity(samples.len()); bodies.len()];
    let mut root_pos: Vec<DVec3> = Vec::with_capacity(samples.len());
    let mut first: Vec<(DQuat, DVec3)> = Vec::new();
    for (f, s) in samples.iter().enumerate() {
        body_locals(model, &bodies, &mut data, &s.q, &mut locals);
        for (k, (r, t)) in locals.iter().enumerate() {
            if !(r.is_finite() && t.is_finite()) {
                return Err(Error::new(
                    SRC,
                    format!("sample {f}"),
                    format!("body '{}' has a non-finite pose", bodies[k].name),
                ));
            }
            // Same hemisphere as the previous key: LINEAR (slerp / nlerp) goes the short way.
            let r = match rot[k].last() {
                Some(p) if p.dot(*r) < 0.0 => -*r,
                _ => *r,
            };
            rot[k].push(r);
        }
        root_pos.push(locals[0].1);
        if f == 0 {
            first = locals.clone();
        }
    }

    let mut buf = BinBuffer::default();
    let mut accessors: Vec<Value> = Vec::new();
    let mut meshes: Vec<Value> = Vec::new();
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let mut nodes: Vec<Value> = vec![json!({
        "name": name,
        "rotation": [-s, 0.0, 0.0, s],
        "children": [1],
    })];
    for (k, b) in bodies.iter().enumerate() {
        let (r, t) = first[k];
        let mut node = json!({
            "name": b.name,
            "translation": [t.x, t.y, t.z],
            "rotation": [r.x, r.y, r.z, r.w],
        });
        if !b.children.is_empty() {
            node["children"] = json!(b.children.iter().map(|c| c + 1).collect::<Vec<_>>());
        }
        let caps: Vec<&Capsule> = model
            .capsules
            .iter()
            .filter(|c| c.joint == b.joint())
            .collect();
        if !caps.is_empty() {
            let (pos, nrm, idx) = capsule_mesh(&caps);
            let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
            for p in &pos {
                for a in 0..3 {
                    lo[a] = lo[a].min(p[a]);
                    hi[a] = hi[a].max(p[a]);
                }
            }
            let vp = buf.push_view(
                &f32_bytes(pos.iter().flatten().copied()),
                Some(ARRAY_BUFFER),
            );
            let vn = buf.push_view(
                &f32_bytes(nrm.iter().flatten().copied()),
                Some(ARRAY_BUFFER),
            );
            let vi = buf.push_view(&u32_bytes(idx.iter().copied()), Some(ELEMENT_ARRAY_BUFFER));
            let a0 = accessors.len();
            accessors.push(json!({"bufferView": vp, "componentType": 5126, "count": pos.len(), "type": "VEC3", "min": lo, "max": hi}));
            accessors.push(json!({"bufferView": vn, "componentType": 5126, "count": nrm.len(), "type": "VEC3"}));
            accessors.push(json!({"bufferView": vi, "componentType": 5125, "count": idx.len(), "type": "SCALAR"}));
            meshes.push(json!({"name": b.name, "primitives": [{
                "attributes": {"POSITION": a0, "NORMAL": a0 + 1}, "indices": a0 + 2, "material": 0, "mode": 4}]}));
            node["mesh"] = json!(meshes.len() - 1);
        }
        nodes.push(node);
    }

    // Animation.
    let n = times.len();
    let vt = buf.push_view(&f32_bytes(times.iter().copied()), None);
    let input = accessors.len();
    accessors.push(
        json!({"bufferView": vt, "componentType": 5126, "count": n, "type": "SCALAR",
        "min": [times[0]], "max": [times[n - 1]]}),
    );
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    for (k, keys) in rot.iter().enumerate() {
        let bytes = f32_bytes(keys.iter().flat_map(|q| q.as_quat().normalize().to_array()));
        let v = buf.push_view(&bytes, None);
        accessors.push(json!({"bufferView": v, "componentType": 5126, "count": n, "type": "VEC4"}));
        samplers.push(
            json!({"input": input, "output": accessors.len() - 1, "interpolation": "LINEAR"}),
        );
        channels.push(
            json!({"sampler": samplers.len() - 1, "target": {"node": k + 1, "path": "rotation"}}),
        );
    }
    let bytes = f32_bytes(root_pos.iter().flat_map(|p| p.as_vec3().to_array()));
    let v = buf.push_view(&bytes, None);
    accessors.push(json!({"bufferView": v, "componentType": 5126, "count": n, "type": "VEC3"}));
    samplers
        .push(json!({"input": input, "output": accessors.len() - 1, "interpolation": "LINEAR"}));
    channels
        .push(json!({"sampler": samplers.len() - 1, "target": {"node": 1, "path": "translation"}}));

    let mut doc = json!({
        "asset": {"version": "2.0", "generator": concat!("poise-core ", env!("CARGO_PKG_VERSION"))},
        "scene": 0,
        "scenes": [{"name": name, "nodes": [0]}],
        "nodes": nodes,
        "materials": [{"name": "body",
            "pbrMetallicRoughness": {"baseColorFactor": [0.80, 0.62, 0.48, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.8}}],
        "animations": [{"name": name, "channels": channels, "samplers": samplers}],
        "accessors": accessors,
    });
    if !meshes.is_empty() {
        doc["meshes"] = Value::Array(meshes);
    }
    Ok(buf.finish(doc))
}

/// Sample times minus the first, as f32 (s); errors unless finite and strictly increasing.
fn relative_times(samples: &[Sample]) -> Result<Vec<f32>> {
    let t0 = samples[0].t;
    let mut out: Vec<f32> = Vec::with_capacity(samples.len());
    for (f, s) in samples.iter().enumerate() {
        let t = (s.t - t0) as f32;
        if !s.t.is_finite() || !t.is_finite() {
            return Err(Error::new(
                SRC,
                format!("sample {f}"),
                format!("time is {}", s.t),
            ));
        }
        if let Some(&p) = out.last() {
            if t <= p {
                return Err(Error::new(
                    SRC,
                    format!("sample {f}"),
                    format!(
                        "times must increase strictly (also as f32 seconds from the start): {} after {}",
                        s.t,
                        samples[f - 1].t
                    ),
                ));
            }
        }
        out.push(t);
    }
    Ok(out)
}

/// Positions, normals and triangle indices of low-poly capsules (in their body frame).
fn capsule_mesh(caps: &[&Capsule]) -> (Vec<[f32; 3]>, Vec<[f32; 3]>, Vec<u32>) {
    let (mut pos, mut nrm, mut idx) = (Vec::new(), Vec::new(), Vec::new());
    for c in caps {
        let base = pos.len() as u32;
        let axis = c.b - c.a;
        let u = axis.try_normalize().unwrap_or(DVec3::Z);
        let (v, w) = u.any_orthonormal_pair();
        let r = c.radius;
        let mut vert = |p: DVec3, n: DVec3| {
            pos.push(p.as_vec3().to_array());
            nrm.push(n.as_vec3().to_array());
        };
        // Rings from the `a` end to the `b` end: (centre, latitude φ in (−π/2, π/2)).
        let half = std::f64::consts::FRAC_PI_2;
        let mut rings: Vec<(DVec3, f64)> = Vec::new();
        for k in 1..=RINGS {
            rings.push((c.a, -half + half * k as f64 / RINGS as f64));
        }
        for k in 0..RINGS {
            rings.push((c.b, half * k as f64 / RINGS as f64));
        }
        for &(centre, phi) in &rings {
            for j in 0..SEGMENTS {
                let th = std::f64::consts::TAU * j as f64 / SEGMENTS as f64;
                let radial = v * th.cos() + w * th.sin();
                let n = radial * phi.cos() + u * phi.sin();
                vert(centre + n * r, n);
            }
        }
        let bottom = base + (rings.len() * SEGMENTS) as u32;
        vert(c.a - u * r, -u);
        vert(c.b + u * r, u);
        let top = bottom + 1;
        let at = |ring: usize, j: usize| base + (ring * SEGMENTS + j % SEGMENTS) as u32;
        // (v, w, u) is right-handed, so increasing θ runs counter-clockwise seen from +u and
        // (lower j, lower j+1, upper j+1) faces outwards.
        for j in 0..SEGMENTS {
            idx.extend([bottom, at(0, j + 1), at(0, j)]);
            for ring in 0..rings.len() - 1 {
                let (a, b, cc, d) = (
                    at(ring, j),
                    at(ring, j + 1),
                    at(ring + 1, j + 1),
                    at(ring + 1, j),
                );
                idx.extend([a, b, cc, a, cc, d]);
            }
            let last = rings.len() - 1;
            idx.extend([at(last, j), at(last, j + 1), top]);
        }
    }
    (pos, nrm, idx)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn capsule_triangles_face_outwards_and_cover_the_radius() {
        let c = Capsule {
            name: "c".into(),
            joint: 0,
            a: DVec3::new(0.1, -0.2, 0.3),
            b: DVec3::new(0.4, 0.2, -0.1),
            radius: 0.07,
        };
        let (pos, nrm, idx) = capsule_mesh(&[&c]);
        assert_eq!(pos.len(), 2 * RINGS * SEGMENTS + 2);
        assert_eq!(
            idx.len(),
            3 * (2 * SEGMENTS + 2 * SEGMENTS * (2 * RINGS - 1))
        );
        let p = |i: u32| DVec3::from(pos[i as usize].map(f64::from));
        let mid = (c.a + c.b) / 2.0;
        for t in idx.chunks(3) {
            let (a, b, cc) = (p(t[0]), p(t[1]), p(t[2]));
            let n = (b - a).cross(cc - a);
            assert!(n.length() > 1e-9, "degenerate triangle");
            assert!(
                n.dot((a + b + cc) / 3.0 - mid) > 0.0,
                "inward triangle {t:?}"
            );
        }
        // Every vertex lies at the radius from the segment, its normal unit and radial.
        for (q, n) in pos.iter().zip(&nrm) {
            let q = DVec3::from(q.map(f64::from));
            let s = ((q - c.a).dot(c.b - c.a) / (c.b - c.a).length_squared()).clamp(0.0, 1.0);
            let foot = c.a + (c.b - c.a) * s;
            assert!(((q - foot).length() - c.radius).abs() < 1e-6);
            let n = DVec3::from(n.map(f64::from));
            assert!((n - (q - foot) / c.radius).length() < 1e-5);
        }
    }
}
