//! The real scene files load with the expected counts and bounding boxes, after the known
//! transforms; malformed files give clear errors.

use glam::{DAffine3, DVec3};
use poise_core::io::collada::read_collada;
use poise_core::io::mesh::ReadLimits;
use poise_core::io::stl::read_stl;
use poise_core::scene::{itomp_scene_transform, PieceShape, Scene};

const TRUCK: &str = include_str!("fixtures/itomp/truck_simple.dae");
const CLIMB: &str = include_str!("fixtures/itomp/climbx90m.dae");
const DODGE: &str = include_str!("fixtures/itomp/dodge.dae");
const TUNNEL: &str = include_str!("fixtures/itomp/tunnelx90_2.dae");

fn near(a: DVec3, b: DVec3, tol: f64) -> bool {
    (a - b).abs().max_element() <= tol
}

fn itomp(text: &str, name: &str) -> (Scene, Scene) {
    let c = read_collada(text, name, &ReadLimits::default()).unwrap();
    let raw = Scene::from_parts(&c.parts, &DAffine3::IDENTITY).unwrap();
    let world = Scene::from_parts(&c.parts, &itomp_scene_transform(name).unwrap()).unwrap();
    (raw, world)
}

#[test]
fn itomp_triangle_counts_and_raw_bounds_match_the_notes() {
    // (file, triangles, raw bbox from itomp-data.md, declared up axis)
    let cases = [
        (
            TRUCK,
            "truck_simple",
            484,
            DVec3::new(-4.55, -4.05, -6.41),
            DVec3::new(3.144, -0.12, 1.29),
            "Z_UP",
        ),
        (
            CLIMB,
            "climbx90m",
            290,
            DVec3::new(0.0, -2.44, -0.05),
            DVec3::new(5.51, 2.56, 4.65),
            "Y_UP",
        ),
        (
            DODGE,
            "dodge",
            26,
            DVec3::new(-16.06, -2.87, -4.73),
            DVec3::new(11.76, 0.50, 4.05),
            "Z_UP",
        ),
        (
            TUNNEL,
            "tunnelx90_2",
            496,
            DVec3::new(-1.27, -5.21, 0.0),
            DVec3::new(8.73, 4.80, 5.0),
            "Y_UP",
        ),
    ];
    for (text, name, tris, lo, hi, up) in cases {
        let c = read_collada(text, name, &ReadLimits::default()).unwrap();
        assert_eq!(c.triangle_count(), tris, "{name}");
        assert_eq!(c.up_axis.as_deref(), Some(up), "{name}");
        let s = Scene::from_parts(&c.parts, &DAffine3::IDENTITY).unwrap();
        assert_eq!(s.triangle_count(), tris, "{name}");
        let (l, h) = s.bounds().unwrap();
        assert!(
            near(l, lo, 0.006) && near(h, hi, 0.006),
            "{name}: {l:?} {h:?}"
        );
    }
}

/// Dodge's ground, a two-triangle surface, taken as the ground: the solid below its plane, so a
/// capsule that went through it is as deep as it is under it, and pushed up, not on down.
#[test]
fn a_ground_part_is_the_solid_below_its_plane() {
    use poise_core::collision::capsule_scene::CapsuleSceneQuery;
    use poise_core::collision::WorldCapsule;
    use poise_core::scene::{PartKind, SceneBuilder};
    let c = read_collada(DODGE, "dodge", &ReadLimits::default()).unwrap();
    let t = itomp_scene_transform("dodge").unwrap();
    let name = "Plane_001/Plane.001";
    let mut b = SceneBuilder::new();
    for part in &c.parts {
        if part.name == name {
            b.add_ground_mesh(part, &t).unwrap();
        } else {
            b.add_parts(std::slice::from_ref(part), &t).unwrap();
        }
    }
    let s = b.build().unwrap();
    let (_, surface) = itomp(DODGE, "dodge");
    assert_eq!(
        s.triangle_count(),
        surface.triangle_count(),
        "drawn as itself"
    );
    let ground = s.parts().iter().find(|p| p.mesh.name == name).unwrap();
    assert_eq!(ground.kind, PartKind::Ground);
    let PieceShape::HalfSpace { normal, offset } = s.pieces()[ground.pieces.start].shape else {
        panic!("not a half-space");
    };
    assert!(
        normal.z > 0.999 && (normal.x / normal.z + 0.029).abs() < 1e-3,
        "{normal:?}"
    );
    // A level capsule at x = 0, 20 cm under the plane (z = -0.033 there), radius 5 cm.
    let under = -0.033 - 0.2;
    let cap = WorldCapsule::new(
        DVec3::new(-0.1, 0.0, under),
        DVec3::new(0.1, 0.0, under),
        0.05,
    );
    let mut q = CapsuleSceneQuery::new();
    let deep = q.deepest(&s, &cap, 0.0).unwrap();
    let expected = [cap.a, cap.b]
        .map(|p| offset - normal.dot(p))
        .into_iter()
        .fold(f64::MIN, f64::max)
        + cap.radius;
    assert!((expected - 0.25).abs() < 5e-3, "{expected}");
    assert!(
        (deep.depth - expected).abs() < 1e-9,
        "{deep:?} against {expected}"
    );
    assert!(deep.normal.z > 0.999, "pushed up: {deep:?}");
    // As a surface, the same capsule is clear of it: nothing pushes it back.
    let d = q.deepest(&surface, &cap, 0.0);
    assert!(d.is_none_or(|c| c.depth == 0.0), "{d:?}");
    // Not a ground: a folded sheet, a wall.
    let part = |name: &str, positions: Vec<DVec3>, indices: Vec<[u32; 3]>| {
        poise_core::io::mesh::MeshPart {
            name: name.into(),
            positions,
            indices,
        }
    };
    let folded = part(
        "folded",
        vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::new(1.0, 1.0, 0.1)],
        vec![[0, 1, 2], [1, 3, 2]],
    );
    let wall = part(
        "wall",
        vec![DVec3::ZERO, DVec3::X, DVec3::Z],
        vec![[0, 1, 2]],
    );
    let error = |p| {
        SceneBuilder::new()
            .add_ground_mesh(p, &DAffine3::IDENTITY)
            .err()
            .unwrap()
            .to_string()
    };
    let e = error(&folded);
    assert!(e.contains("folded") && e.contains("m off its plane"), "{e}");
    let e = error(&wall);
    assert!(e.contains("wall") && e.contains("60°"), "{e}");
}

#[test]
fn truck_after_rx_minus_90_has_ground_at_0_208_and_38_solid_boxes() {
    let (raw, s) = itomp(TRUCK, "truck_simple");
    let (l, h) = s.bounds().unwrap();
    let (rl, rh) = raw.bounds().unwrap();
    // (x, y, z) -> (x, z, -y)
    assert!(
        near(l, DVec3::new(rl.x, rl.z, -rh.y), 1e-9)
            && near(h, DVec3::new(rh.x, rh.z, -rl.y), 1e-9)
    );
    assert!(
        (l.z - 0.116).abs() < 0.005 && (h.z - 4.047).abs() < 0.005,
        "{l:?} {h:?}"
    );
    let st = s.stats();
    assert_eq!(
        (st.closed, st.convex, st.surface_components),
        (38, 38, 8),
        "{st:?}"
    );
    assert_eq!(st.duplicates, 4, "{st:?}");
    // The ground: a flat surface piece at z 0.208 spanning the scene.
    let ground = s
        .pieces()
        .iter()
        .find(|p| matches!(p.shape, PieceShape::Mesh(_)) && p.aabb.maxs.z - p.aabb.mins.z < 1e-5)
        .unwrap();
    assert!(
        (ground.aabb.mins.z - 0.208).abs() < 0.001,
        "{:?}",
        ground.aabb
    );
}

#[test]
fn climb_has_22_holds_two_stray_boxes_a_high_plane_and_no_floor() {
    let (_, s) = itomp(CLIMB, "climbx90m");
    let st = s.stats();
    assert_eq!(
        (st.components, st.closed, st.convex, st.surface_components),
        (25, 24, 24, 1),
        "{st:?}"
    );
    let solids: Vec<_> = s
        .pieces()
        .iter()
        .filter(|p| !matches!(p.shape, PieceShape::Mesh(_)))
        .collect();
    let (stray, holds): (
        Vec<&poise_core::scene::Piece>,
        Vec<&poise_core::scene::Piece>,
    ) = solids
        .iter()
        .copied()
        .partition(|p| (p.aabb.maxs - p.aabb.mins).max_element() < 0.01);
    assert_eq!((holds.len(), stray.len()), (22, 2));
    for p in &stray {
        assert!(
            near(p.aabb.center(), DVec3::new(0.0, -0.3, 0.0), 0.005),
            "{:?}",
            p.aabb
        );
    }
    let top = holds.iter().map(|p| p.aabb.maxs.z).fold(f64::MIN, f64::max);
    assert!((top - 4.22).abs() < 0.01, "{top}");
    for p in &holds {
        let e = p.aabb.maxs - p.aabb.mins;
        assert!(p.aabb.mins.x > 0.40 && p.aabb.maxs.x < 0.51, "{:?}", p.aabb);
        assert!(
            (e.x - 0.1).abs() < 0.01 && (e.y - 0.2).abs() < 0.01 && (e.z - 0.2).abs() < 0.01,
            "{e:?}"
        );
    }
    let plane = s
        .pieces()
        .iter()
        .find(|p| matches!(p.shape, PieceShape::Mesh(_)))
        .unwrap();
    assert!(
        (plane.aabb.mins.z - 4.648).abs() < 0.001 && plane.aabb.maxs.z - plane.aabb.mins.z < 1e-6
    );
    // No floor: the lowest thing is a hold at z -0.05, and only the top plane is wider than a hold.
    let low = holds.iter().map(|p| p.aabb.mins.z).fold(f64::MAX, f64::min);
    assert!((low + 0.051).abs() < 0.002, "{low}");
    let wide = s
        .pieces()
        .iter()
        .filter(|p| (p.aabb.maxs - p.aabb.mins).truncate().max_element() > 0.25)
        .count();
    assert_eq!(wide, 1);
}

#[test]
fn dodge_ground_is_tilted_and_the_obstacles_are_where_the_notes_say() {
    let (_, s) = itomp(DODGE, "dodge");
    let st = s.stats();
    assert_eq!((st.boxes, st.surface_components), (2, 1), "{st:?}");
    let ground = s
        .parts()
        .iter()
        .find(|p| p.mesh.indices.len() == 2)
        .unwrap();
    for p in &ground.mesh.positions {
        assert!((p.z - (-0.033 + 0.029 * p.x)).abs() < 0.01, "{p:?}");
    }
    let mut boxes: Vec<_> = s
        .pieces()
        .iter()
        .filter(|p| matches!(p.shape, PieceShape::Cuboid { .. }))
        .map(|p| p.aabb)
        .collect();
    boxes.sort_by(|a, b| a.mins.x.total_cmp(&b.mins.x));
    let (over, wall) = (boxes[0], boxes[1]);
    assert!(
        (over.mins.x - 1.17).abs() < 0.01 && (over.maxs.x - 1.65).abs() < 0.01,
        "{over:?}"
    );
    assert!(
        (over.mins.z - 0.96).abs() < 0.01 && (over.maxs.z - 2.87).abs() < 0.01,
        "{over:?}"
    );
    assert!(
        (wall.mins.x - 2.59).abs() < 0.01
            && (wall.maxs.x - 2.72).abs() < 0.01
            && (wall.maxs.z - 0.73).abs() < 0.01,
        "{wall:?}"
    );
}

#[test]
fn tunnel_is_identity_and_open() {
    let (raw, s) = itomp(TUNNEL, "tunnelx90_2");
    assert_eq!(raw.bounds(), s.bounds());
    assert_eq!(s.stats().closed, 0);
    assert_eq!(
        itomp_scene_transform("scenes/tunnelx90_2.dae"),
        Some(DAffine3::IDENTITY)
    );
    assert_eq!(itomp_scene_transform("unknown"), None);
}

#[test]
fn hpp_stl_counts_and_bounds_match_sources() {
    let cases: [(&[u8], &str, usize, DVec3, DVec3); 5] = [
        (
            include_bytes!("fixtures/hpp/truck.stl"),
            "truck",
            340,
            DVec3::new(-2.66, -3.64, 0.05),
            DVec3::new(3.50, 2.52, 2.43),
        ),
        (
            include_bytes!("fixtures/hpp/climb.stl"),
            "climb",
            206,
            DVec3::new(-1.0, -1.0, 0.0),
            DVec3::new(1.0, 1.0, 2.53),
        ),
        (
            include_bytes!("fixtures/hpp/ground.stl"),
            "ground",
            12,
            DVec3::new(-6.25, -2.94, -0.5),
            DVec3::new(6.25, 2.94, 0.0),
        ),
        (
            include_bytes!("fixtures/hpp/stepladder.stl"),
            "stepladder",
            34,
            DVec3::new(-1.0, -1.0, 0.0),
            DVec3::new(1.0, 1.0, 1.95),
        ),
        (
            include_bytes!("fixtures/hpp/darpareduced.stl"),
            "darpareduced",
            376,
            DVec3::new(-3.22, -0.76, 0.0),
            DVec3::new(3.65, 0.67, 0.34),
        ),
    ];
    for (bytes, name, tris, lo, hi) in cases {
        let m = read_stl(bytes, name, &ReadLimits::default()).unwrap();
        assert_eq!(m.indices.len(), tris, "{name}");
        let (l, h) = m.bounds().unwrap();
        assert!(
            near(l, lo, 0.006) && near(h, hi, 0.006),
            "{name} {l:?} {h:?}"
        );
    }
    // truck.stl: 28 closed boxes, all convex.
    let m = read_stl(cases[0].0, "truck", &ReadLimits::default()).unwrap();
    let s = Scene::from_triangles("truck", &m.positions, &m.indices).unwrap();
    assert_eq!((s.stats().closed, s.stats().convex), (28, 28));
}

#[test]
fn ascii_stl_reads_and_reports_bad_lines() {
    let good = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
    let m = read_stl(good.as_bytes(), "t.stl", &ReadLimits::default()).unwrap();
    assert_eq!(
        (m.name.as_str(), m.indices.len(), m.positions[1]),
        ("t", 1, DVec3::X)
    );
    let bad = good.replace("vertex 1 0 0", "vertex 1 x 0");
    let e = read_stl(bad.as_bytes(), "t.stl", &ReadLimits::default()).unwrap_err();
    assert_eq!(
        (e.source.as_str(), e.location.as_str()),
        ("t.stl", "line 5"),
        "{e}"
    );
    let nan = good.replace("vertex 1 0 0", "vertex nan 0 0");
    let e = read_stl(nan.as_bytes(), "t.stl", &ReadLimits::default()).unwrap_err();
    assert!(e.message.contains("non-finite"), "{e}");
    let short = good.replace("vertex 0 1 0\n", "");
    let e = read_stl(short.as_bytes(), "t.stl", &ReadLimits::default()).unwrap_err();
    assert!(e.message.contains("2 vertices"), "{e}");
}

#[test]
fn truncated_binary_stl_and_limits_are_errors() {
    let bytes = include_bytes!("fixtures/hpp/climb.stl");
    let e = read_stl(
        &bytes[..bytes.len() - 10],
        "climb.stl",
        &ReadLimits::default(),
    )
    .unwrap_err();
    assert!(
        e.message.contains("206 triangles") && e.message.contains("truncated"),
        "{e}"
    );
    let e = read_stl(&bytes[..40], "climb.stl", &ReadLimits::default()).unwrap_err();
    assert!(e.message.contains("at least 84"), "{e}");
    let small = ReadLimits {
        max_triangles: 100,
        ..ReadLimits::default()
    };
    let e = read_stl(bytes, "climb.stl", &small).unwrap_err();
    assert!(
        e.message
            .contains("206 triangles, more than the limit of 100"),
        "{e}"
    );
    let tiny = ReadLimits {
        max_bytes: 1000,
        ..ReadLimits::default()
    };
    assert!(read_stl(bytes, "climb.stl", &tiny)
        .unwrap_err()
        .message
        .contains("limit"));
    // A NaN coordinate in a binary STL.
    let mut b = bytes.to_vec();
    b[84 + 12..84 + 16].copy_from_slice(&f32::NAN.to_le_bytes());
    let e = read_stl(&b, "climb.stl", &ReadLimits::default()).unwrap_err();
    assert_eq!(e.location, "triangle 0");
}

const MINI: &str = r##"<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
 <asset><unit name="centimeter" meter="0.01"/><up_axis>Z_UP</up_axis></asset>
 <library_geometries>
  <geometry id="g" name="quad"><mesh>
   <source id="g-pos"><float_array id="g-arr" count="16">9 0 0 0 1 0 0 0 1 1 0 0 0 1 1 0</float_array>
    <technique_common><accessor source="#g-arr" count="4" stride="4" offset="0"/></technique_common></source>
   <source id="g-n"><float_array id="g-narr" count="3">0 0 1</float_array></source>
   <vertices id="g-v"><input semantic="POSITION" source="#g-pos"/></vertices>
   <polylist count="1"><input semantic="VERTEX" source="#g-v" offset="0"/><input semantic="NORMAL" source="#g-n" offset="1"/>
    <vcount>4</vcount><p>0 0 1 0 2 0 3 0</p></polylist>
   <polygons count="1"><input semantic="VERTEX" source="#g-v" offset="0"/><p>0 1 2</p></polygons>
   <triangles count="1"><input semantic="VERTEX" source="#g-v" offset="0"/><p>0 2 3</p></triangles>
  </mesh></geometry>
 </library_geometries>
 <library_nodes><node id="lib"><translate>0 0 100</translate><instance_geometry url="#g"/></node></library_nodes>
 <library_visual_scenes><visual_scene id="vs">
  <node id="a" name="A"><translate>100 0 0</translate><rotate>0 0 1 90</rotate><scale>2 2 2</scale>
   <node id="b" name="B"><matrix>1 0 0 0 0 1 0 0 0 0 1 50 0 0 0 1</matrix><instance_geometry url="#g"/></node>
  </node>
  <node id="c" name="C"><instance_node url="#lib"/></node>
 </visual_scene></library_visual_scenes>
 <scene><instance_visual_scene url="#vs"/></scene>
</COLLADA>"##;

#[test]
fn collada_transforms_strides_polylists_and_units() {
    let c = read_collada(MINI, "mini.dae", &ReadLimits::default()).unwrap();
    assert_eq!(c.parts.len(), 2);
    assert_eq!(c.meter, 0.01);
    // polylist quad (2) + polygons (1) + triangles (1)
    assert_eq!(c.parts[0].indices.len(), 4);
    assert_eq!(c.parts[0].name, "B/quad");
    // Vertex 1 = (1, 0, 0) read with stride 4 (value 9 skipped).
    // World = 0.01 * (T(100,0,0) Rz(90) S(2) T(0,0,50)) (1,0,0) = 0.01 * (100, 2, 100) = (1, 0.02, 1).
    let p = c.parts[0].positions[1];
    assert!((p - DVec3::new(1.0, 0.02, 1.0)).length() < 1e-12, "{p:?}");
    let q = c.parts[1].positions[1];
    assert!((q - DVec3::new(0.01, 0.0, 1.0)).length() < 1e-12, "{q:?}");
}

#[test]
fn malformed_collada_names_file_and_element() {
    let lim = ReadLimits::default();
    let e = read_collada(
        &MINI.replace("source=\"#g-pos\"", "source=\"#nope\""),
        "m.dae",
        &lim,
    )
    .unwrap_err();
    assert_eq!(e.source, "m.dae");
    assert!(
        e.location.contains("<input") && e.message.contains("#nope"),
        "{e}"
    );
    let e = read_collada(&MINI.replace("9 0 0 0", "9 0 NaN 0"), "m.dae", &lim).unwrap_err();
    assert!(
        e.location.contains("float_array id=\"g-arr\"") && e.message.contains("non-finite"),
        "{e}"
    );
    let e = read_collada(
        &MINI.replace("<vcount>4</vcount>", "<vcount>5</vcount>"),
        "m.dae",
        &lim,
    )
    .unwrap_err();
    assert!(
        e.location.contains("vcount") && e.message.contains("5 corners"),
        "{e}"
    );
    let e = read_collada(&MINI.replace("<p>0 2 3</p>", "<p>0 2 7</p>"), "m.dae", &lim).unwrap_err();
    assert!(e.message.contains("index 7 out of range"), "{e}");
    let e = read_collada(
        &MINI.replace("url=\"#lib\"", "url=\"#none\""),
        "m.dae",
        &lim,
    )
    .unwrap_err();
    assert!(e.location.contains("instance_node"), "{e}");
    let e = read_collada("<COLLADA><asset>", "m.dae", &lim).unwrap_err();
    assert!(e.message.contains("XML"), "{e}");
    let small = ReadLimits {
        max_triangles: 300,
        ..lim
    };
    let e = read_collada(TRUCK, "truck_simple.dae", &small).unwrap_err();
    assert!(e.message.contains("more than the limit of 300"), "{e}");
    let e = read_collada(
        TRUCK,
        "t",
        &ReadLimits {
            max_vertices: 10,
            ..lim
        },
    )
    .unwrap_err();
    assert!(e.message.contains("vertices"), "{e}");
}
