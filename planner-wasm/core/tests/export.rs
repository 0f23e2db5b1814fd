//! GLB layout and accessor bounds; OBJ text.

use glam::DVec3;
use poise_core::io::collada::read_collada;
use poise_core::io::gltf_export::{scene_to_glb, world_to_gltf};
use poise_core::io::mesh::ReadLimits;
use poise_core::io::obj_export::scene_to_obj;
use poise_core::scene::{itomp_scene_transform, Scene};

fn dodge() -> Scene {
    let c = read_collada(
        include_str!("fixtures/itomp/dodge.dae"),
        "dodge",
        &ReadLimits::default(),
    )
    .unwrap();
    Scene::from_parts(&c.parts, &itomp_scene_transform("dodge").unwrap()).unwrap()
}

fn u32_at(b: &[u8], o: usize) -> usize {
    u32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]) as usize
}

#[test]
fn glb_layout_and_accessor_bounds() {
    let s = dodge();
    let glb = scene_to_glb(&s);
    assert_eq!(&glb[0..4], b"glTF");
    assert_eq!(u32_at(&glb, 4), 2);
    assert_eq!(u32_at(&glb, 8), glb.len());
    let jlen = u32_at(&glb, 12);
    assert_eq!(&glb[16..20], b"JSON");
    assert_eq!(jlen % 4, 0);
    let blen = u32_at(&glb, 20 + jlen);
    assert_eq!(&glb[24 + jlen..28 + jlen], b"BIN\0");
    assert_eq!(blen % 4, 0);
    assert_eq!(28 + jlen + blen, glb.len());
    let doc: serde_json::Value = serde_json::from_slice(&glb[20..20 + jlen]).unwrap();
    assert_eq!(doc["asset"]["version"], "2.0");
    assert_eq!(
        doc["buffers"][0]["byteLength"].as_u64().unwrap() as usize,
        blen
    );
    let meshes = doc["meshes"].as_array().unwrap();
    assert_eq!(meshes.len(), s.parts().len());
    for (k, part) in s.parts().iter().enumerate() {
        assert_eq!(meshes[k]["name"], part.mesh.name.as_str());
        let acc = &doc["accessors"][meshes[k]["primitives"][0]["attributes"]["POSITION"]
            .as_u64()
            .unwrap() as usize];
        assert_eq!(
            acc["count"].as_u64().unwrap() as usize,
            3 * part.mesh.indices.len()
        );
        let (lo, hi) = part.mesh.bounds().unwrap();
        let (glo, ghi) = (world_to_gltf(lo), world_to_gltf(hi));
        let (elo, ehi) = (glo.min(ghi), glo.max(ghi)); // −y flips min and max
        let get = |v: &serde_json::Value| {
            DVec3::new(
                v[0].as_f64().unwrap(),
                v[1].as_f64().unwrap(),
                v[2].as_f64().unwrap(),
            )
        };
        assert!(
            (get(&acc["min"]) - elo).abs().max_element() < 1e-5,
            "{:?} {elo:?}",
            acc["min"]
        );
        assert!(
            (get(&acc["max"]) - ehi).abs().max_element() < 1e-5,
            "{:?} {ehi:?}",
            acc["max"]
        );
        // The buffer view holds the data the accessor describes, in bounds.
        let view = &doc["bufferViews"][acc["bufferView"].as_u64().unwrap() as usize];
        let (off, len) = (
            view["byteOffset"].as_u64().unwrap() as usize,
            view["byteLength"].as_u64().unwrap() as usize,
        );
        assert_eq!(len, 12 * 3 * part.mesh.indices.len());
        assert!(off % 4 == 0 && off + len <= blen);
    }
    assert_eq!(
        world_to_gltf(DVec3::new(1.0, 2.0, 3.0)),
        DVec3::new(1.0, 3.0, -2.0)
    );
}

#[test]
fn obj_lists_every_vertex_and_face() {
    let s = dodge();
    let obj = scene_to_obj(&s);
    let v = obj.lines().filter(|l| l.starts_with("v ")).count();
    let f = obj.lines().filter(|l| l.starts_with("f ")).count();
    assert_eq!(f, s.triangle_count());
    assert_eq!(
        v,
        s.parts()
            .iter()
            .map(|p| p.mesh.positions.len())
            .sum::<usize>()
    );
    assert_eq!(obj.lines().filter(|l| l.starts_with("o ")).count(), 3);
    let max_index = obj
        .lines()
        .filter(|l| l.starts_with("f "))
        .flat_map(|l| l[2..].split(' ').map(|x| x.parse::<usize>().unwrap()))
        .max()
        .unwrap();
    assert_eq!(max_index, v);
}
