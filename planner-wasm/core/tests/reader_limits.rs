//! Every reader against crafted bad inputs: each over-limit, non-finite or malformed input is an
//! error naming the file and the place, never a panic, a hang or a huge allocation.

use poise_core::character::from_bvh::{build_from_bvh, BvhOptions};
use poise_core::character::from_gltf::{build_from_gltf, GltfOptions};
use poise_core::io::bvh::parse_bvh;
use poise_core::io::collada::read_collada;
use poise_core::io::limits::{
    MAX_BVH_JOINTS, MAX_COLUMNS, MAX_NAME_BYTES, MAX_URDF_BYTES, MAX_URDF_JOINTS,
};
use poise_core::io::mesh::ReadLimits;
use poise_core::io::rbprm::parse_pose_file;
use poise_core::io::stl::read_stl;
use poise_core::io::urdf::parse_urdf;
use poise_core::scenario::parse_scenario;
use poise_core::Error;

/// Asserts an error about `file` whose message contains `what`; returns it.
#[track_caller]
fn err_about<T: std::fmt::Debug>(r: Result<T, Error>, file: &str, what: &str) -> Error {
    let e = r.expect_err("expected an error");
    assert_eq!(e.source, file, "{e}");
    assert!(e.message.contains(what), "expected '{what}' in: {e}");
    e
}

const URDF: &str = r#"<robot name="r">
  <link name="a"><inertial><origin xyz="0 0 0.1"/><mass value="2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="b"/>
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/><origin xyz="1 2 3" rpy="0 0 0"/><axis xyz="0 0 1"/></joint>
</robot>"#;

#[test]
fn urdf_limits() {
    parse_urdf(URDF, "ok.urdf").unwrap();
    let big = format!("{URDF}<!--{}-->", " ".repeat(MAX_URDF_BYTES));
    err_about(parse_urdf(&big, "big.urdf"), "big.urdf", "limit");
    let mut many = String::from("<robot name=\"m\"><link name=\"l0\"/>");
    for i in 0..=MAX_URDF_JOINTS {
        many += &format!(
            "<link name=\"l{}\"/><joint name=\"j{i}\" type=\"fixed\"><parent link=\"l{i}\"/><child link=\"l{}\"/></joint>",
            i + 1,
            i + 1
        );
    }
    many += "</robot>";
    err_about(parse_urdf(&many, "many.urdf"), "many.urdf", "4098 links");
    let long = URDF.replace(
        "name=\"j\"",
        &format!("name=\"{}\"", "j".repeat(MAX_NAME_BYTES + 1)),
    );
    let e = err_about(parse_urdf(&long, "long.urdf"), "long.urdf", "joint name");
    assert!(e.location.contains("line 4"), "{e}");
    for bad in ["NaN", "inf", "-inf", "1e999"] {
        let t = URDF.replace("xyz=\"1 2 3\"", &format!("xyz=\"1 {bad} 3\""));
        let e = err_about(parse_urdf(&t, "n.urdf"), "n.urdf", "not a finite number");
        assert!(e.location.contains("joint 'j'"), "{e}");
    }
    let laughs = format!("<!DOCTYPE r [<!ENTITY a \"aaaa\">]>{URDF}");
    err_about(parse_urdf(&laughs, "dtd.urdf"), "dtd.urdf", "malformed");
}

const BVH: &str = "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n JOINT A\n {\n  OFFSET 1 0 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 1 0\n  }\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.5\n0 0 0 0 0 0 90 0 0\n1 2 3 0 0 0 0 0 0\n";

#[test]
fn bvh_limits() {
    parse_bvh(BVH, "ok.bvh").unwrap();
    let e = err_about(
        parse_bvh(
            &BVH.replace("1 2 3 0 0 0 0 0 0", "1 2 NaN 0 0 0 0 0 0"),
            "n.bvh",
        ),
        "n.bvh",
        "'NaN' is not a finite number",
    );
    assert_eq!(e.location, "line 20");
    err_about(
        parse_bvh(&BVH.replace("OFFSET 1 0 0", "OFFSET 1 inf 0"), "o.bvh"),
        "o.bvh",
        "not a finite",
    );
    // 9 joints of 6 channels: a million frames would be 54 million values.
    let mut wide = String::from("HIERARCHY\nROOT R\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n");
    for i in 0..8 {
        wide += &format!("JOINT J{i}\n{{\nOFFSET 0 0 1\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n}}\n");
    }
    wide += "}\nMOTION\nFrames: 1000000\nFrame Time: 1\n";
    err_about(
        parse_bvh(&wide, "v.bvh"),
        "v.bvh",
        "54000000 values (frames × channels), more than the limit",
    );
    err_about(
        parse_bvh(&BVH.replace("Frame Time: 0.5", "Frame Time: NaN"), "t.bvh"),
        "t.bvh",
        "t > 0",
    );
    err_about(
        parse_bvh(
            &BVH.replace(
                "JOINT A",
                &format!("JOINT {}", "A".repeat(MAX_NAME_BYTES + 1)),
            ),
            "l.bvh",
        ),
        "l.bvh",
        "joint name",
    );
    // A chain of more joints than the limit.
    let mut deep = String::from("HIERARCHY\nROOT R\n{\nOFFSET 0 0 0\nCHANNELS 0\n");
    for i in 0..MAX_BVH_JOINTS {
        deep += &format!("JOINT J{i}\n{{\nOFFSET 0 0 1\nCHANNELS 0\n");
    }
    deep += &"}\n".repeat(MAX_BVH_JOINTS + 1);
    deep += "MOTION\nFrames: 0\nFrame Time: 1\n";
    err_about(
        parse_bvh(&deep, "deep.bvh"),
        "deep.bvh",
        "more than 512 joints",
    );
    // A valid clip whose skeleton is not a humanoid: an error from the builder, not a panic.
    let b = parse_bvh(BVH, "tiny.bvh").unwrap();
    assert_eq!(
        build_from_bvh(&b, "tiny.bvh", &BvhOptions::default())
            .unwrap_err()
            .source,
        "tiny.bvh"
    );
}

#[test]
fn rbprm_limits() {
    let ok = "HIERARCHY\na\nb\nMOTION\nFrames: 1\nFrame Time: 1\n1 2\n";
    parse_pose_file(ok, "ok.prm").unwrap();
    let e = err_about(
        parse_pose_file(&ok.replace("1 2", "1 nan"), "n.prm"),
        "n.prm",
        "not a finite number",
    );
    assert_eq!(e.location, "line 7");
    let cols: String = (0..=MAX_COLUMNS).map(|i| format!("c{i}\n")).collect();
    let many = format!("HIERARCHY\n{cols}MOTION\nFrames: 0\nFrame Time: 1\n");
    err_about(
        parse_pose_file(&many, "c.prm"),
        "c.prm",
        "more than 1000 columns",
    );
    let long = ok.replace("\na\n", &format!("\n{}\n", "a".repeat(MAX_NAME_BYTES + 1)));
    err_about(parse_pose_file(&long, "l.prm"), "l.prm", "joint name");
    err_about(
        parse_pose_file(&format!("{ok}CONTACT EFFECTORS 17\n"), "e.prm"),
        "e.prm",
        "more than 16",
    );
    err_about(
        parse_pose_file(
            &format!("{ok}CONTACT EFFECTORS 1\n1 0 0 inf 0 0 0 1\n"),
            "ci.prm",
        ),
        "ci.prm",
        "not a finite",
    );
}

fn dae(body: &str, scene: &str) -> String {
    format!(
        r##"<?xml version="1.0"?><COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<library_geometries><geometry id="g" name="g"><mesh>
<source id="p"><float_array id="pa" count="9">{body}</float_array>
<technique_common><accessor source="#pa" count="3" stride="3"/></technique_common></source>
<vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
<triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
</mesh></geometry></library_geometries>
{scene}
</COLLADA>"##
    )
}

#[test]
fn collada_limits() {
    let lim = ReadLimits::default();
    let scene = r##"<library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>"##;
    let good = dae("0 0 0 1 0 0 0 1 0", scene);
    assert_eq!(
        read_collada(&good, "ok.dae", &lim)
            .unwrap()
            .triangle_count(),
        1
    );
    err_about(
        read_collada(&dae("0 0 0 1 NaN 0 0 1 0", scene), "n.dae", &lim),
        "n.dae",
        "non-finite value",
    );
    err_about(
        read_collada(&dae("0 0 0 1 inf 0 0 1 0", scene), "i.dae", &lim),
        "i.dae",
        "non-finite value",
    );
    // A finite file whose transform overflows to infinity.
    let huge = scene.replace(
        "<node id=\"n\">",
        "<node id=\"n\"><scale>1e300 1e300 1e300</scale>",
    );
    let e = err_about(
        read_collada(&dae("0 0 0 1e10 0 0 0 1 0", &huge), "s.dae", &lim),
        "s.dae",
        "non-finite",
    );
    assert!(e.location.contains("instance_geometry"), "{e}");
    // Nested instance_nodes, each instancing the next twice: 2^30 copies of one triangle from a
    // 3 kB file. Stopped by the placed-triangle limit, quickly.
    let mut lib = String::from("<library_nodes>");
    for k in 0..30 {
        lib += &format!(
            r##"<node id="n{k}"><instance_node url="#n{}"/><instance_node url="#n{}"/></node>"##,
            k + 1,
            k + 1
        );
    }
    lib += r##"<node id="n30"><instance_geometry url="#g"/></node></library_nodes>"##;
    let bomb = format!(
        r##"{lib}<library_visual_scenes><visual_scene id="s"><node id="top"><instance_node url="#n0"/></node></visual_scene></library_visual_scenes>"##
    );
    let t = std::time::Instant::now();
    let small = ReadLimits {
        max_triangles: 1000,
        ..lim
    };
    err_about(
        read_collada(&dae("0 0 0 1 0 0 0 1 0", &bomb), "b.dae", &small),
        "b.dae",
        "more than the limit",
    );
    // With the default limits the node-visit limit stops it before 5 million copies are made.
    err_about(
        read_collada(&dae("0 0 0 1 0 0 0 1 0", &bomb), "b.dae", &lim),
        "b.dae",
        "expands the scene",
    );
    assert!(t.elapsed().as_secs_f64() < 10.0, "{:?}", t.elapsed());
    let accessor = good.replace(
        "count=\"3\" stride=\"3\"",
        "count=\"4000000000\" stride=\"3\"",
    );
    err_about(
        read_collada(&accessor, "a.dae", &small),
        "a.dae",
        "vertices, more than the limit",
    );
    let long = good.replace(
        "name=\"g\"",
        &format!("name=\"{}\"", "g".repeat(MAX_NAME_BYTES + 1)),
    );
    err_about(read_collada(&long, "l.dae", &lim), "l.dae", "geometry name");
}

#[test]
fn stl_limits() {
    let lim = ReadLimits::default();
    // Binary header declaring 2^32 - 1 triangles in a 134-byte file: not binary, not ASCII.
    let mut b = vec![0u8; 134];
    b[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
    err_about(
        read_stl(&b, "h.stl", &lim),
        "h.stl",
        "declares 4294967295 triangles",
    );
    let ascii = "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 NaN 0\nendloop\nendfacet\nendsolid\n";
    let e = err_about(
        read_stl(ascii.as_bytes(), "n.stl", &lim),
        "n.stl",
        "non-finite",
    );
    assert_eq!(e.location, "line 6");
    let mut one = vec![0u8; 134];
    one[80] = 1;
    one[84 + 12..84 + 16].copy_from_slice(&f32::INFINITY.to_le_bytes());
    err_about(read_stl(&one, "i.stl", &lim), "i.stl", "non-finite");
    let small = ReadLimits {
        max_triangles: 0,
        ..lim
    };
    err_about(
        read_stl(&one, "t.stl", &small),
        "t.stl",
        "triangles, more than the limit of 0",
    );
}

/// A glTF JSON document with the given nodes and one skin over nodes 0 and 1.
fn gltf_doc(nodes: &str) -> Vec<u8> {
    format!(r#"{{"asset":{{"version":"2.0"}},"nodes":{nodes},"skins":[{{"joints":[0,1]}}]}}"#)
        .into_bytes()
}

#[test]
fn gltf_limits() {
    let opts = GltfOptions::default();
    let cycle = gltf_doc(r#"[{"name":"a","children":[1]},{"name":"b","children":[0]}]"#);
    let r = build_from_gltf(&cycle, "c.gltf", &opts);
    assert_eq!(r.unwrap_err().source, "c.gltf");
    let two = gltf_doc(r#"[{"children":[2]},{"children":[2]},{}]"#);
    assert_eq!(
        build_from_gltf(&two, "p.gltf", &opts).unwrap_err().source,
        "p.gltf"
    );
    let long = gltf_doc(&format!(
        r#"[{{"name":"{}"}},{{}}]"#,
        "n".repeat(MAX_NAME_BYTES + 1)
    ));
    err_about(
        build_from_gltf(&long, "l.gltf", &opts),
        "l.gltf",
        "node name",
    );
    err_about(
        build_from_gltf(b"glTF\x02\0\0\0", "t.glb", &opts),
        "t.glb",
        "truncated",
    );
    err_about(
        build_from_gltf(b"glTF\x02\0\0\0\x04\0\0\0", "h.glb", &opts),
        "h.glb",
        "declares a length of 4 bytes",
    );
    // Beyond f32's range: refused as it is read, with where it is in the file.
    let inf = gltf_doc(r#"[{"name":"a","translation":[0,1e39,0]},{}]"#);
    err_about(
        build_from_gltf(&inf, "i.gltf", &opts),
        "i.gltf",
        "number out of range at line 1 column",
    );
    // No inverse bind matrices: named, not a panic.
    let ok = gltf_doc(r#"[{"name":"a","children":[1]},{"name":"b"}]"#);
    assert_eq!(
        build_from_gltf(&ok, "n.gltf", &opts).unwrap_err().source,
        "n.gltf"
    );
}

const SCENARIO: &str = include_str!("../../../public/scenarios/walk.json");

#[test]
fn scenario_limits() {
    parse_scenario(SCENARIO, "walk.json").unwrap();
    let e = err_about(
        parse_scenario(
            &SCENARIO.replacen(
                "\"name\": \"walk\"",
                &format!("\"name\": \"{}\"", "w".repeat(300)),
                1,
            ),
            "w.json",
        ),
        "w.json",
        "more than the limit of 256",
    );
    assert_eq!(e.location, "name");
    let v: serde_json::Value = serde_json::from_str(SCENARIO).unwrap();
    let with = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut v = v.clone();
        f(&mut v);
        serde_json::to_string(&v).unwrap()
    };
    let e = err_about(
        parse_scenario(
            &with(&|v| v["params"]["time_budget_s"] = (-1.0).into()),
            "b.json",
        ),
        "b.json",
        "positive",
    );
    assert_eq!(e.location, "params.time_budget_s");
    let e = err_about(
        parse_scenario(&with(&|v| v["frames"] = 1_000_000.into()), "f.json"),
        "f.json",
        "between 2 and 100000",
    );
    assert_eq!(e.location, "frames");
    let e = err_about(
        parse_scenario(
            &with(&|v| v["character"]["body_mass_kg"] = 0.0.into()),
            "m.json",
        ),
        "m.json",
        "between 1 and 1000",
    );
    assert_eq!(e.location, "character.body_mass_kg");
    let e = err_about(
        parse_scenario(&with(&|v| v["scene"]["ground_z"] = 1e9.into()), "g.json"),
        "g.json",
        "beyond",
    );
    assert_eq!(e.location, "scene.ground_z");
    // JSON has no NaN; a number beyond f64 is a syntax error with a line.
    let e = parse_scenario(&SCENARIO.replacen("75.0", "1e999", 1), "o.json").unwrap_err();
    assert!(e.location.starts_with("line"), "{e}");
    let big = format!("{SCENARIO}{}", " ".repeat(5 << 20));
    err_about(parse_scenario(&big, "big.json"), "big.json", "limit");
}
