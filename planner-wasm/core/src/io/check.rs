//! `check_file`: validate any file Poise reads, by its name's extension, with the same readers
//! and builders the planner uses, and say in one line what it holds. The CLI's `poise check`
//! prints the result; every error names the file, the place in it, and what is wrong.

use crate::character::from_bvh::{build_from_bvh, BvhOptions};
use crate::character::from_gltf::{build_from_gltf, GltfOptions};
use crate::io::bvh::parse_bvh;
use crate::io::collada::read_collada;
use crate::io::mesh::ReadLimits;
use crate::io::rbprm::parse_pose_file;
use crate::io::stl::read_stl;
use crate::io::urdf::parse_urdf;
use crate::scenario::parse_scenario;
use crate::{Error, Result};

/// Validates the file called `name` with content `bytes`; returns a one-line description of what
/// it holds, or the first problem found.
pub fn check_file(name: &str, bytes: &[u8]) -> Result<String> {
    let lower = name.to_ascii_lowercase();
    let ext = lower.rsplit('.').next().unwrap_or("");
    let text = || {
        std::str::from_utf8(bytes).map_err(|e| {
            Error::new(
                name,
                format!("byte {}", e.valid_up_to()),
                "is not UTF-8 text",
            )
        })
    };
    match ext {
        "urdf" => {
            let u = parse_urdf(text()?, name)?;
            u.validate_inertials()?;
            Ok(format!("URDF robot \"{}\": {} links, {} joints", u.name, u.links.len(), u.joints.len()))
        }
        "bvh" => {
            let b = parse_bvh(text()?, name)?;
            let ch = build_from_bvh(&b, name, &BvhOptions::default())?;
            Ok(format!("BVH clip: {} joints, {} frames at {:.4} s; a {}-DOF character", b.joints.len(), b.frames.len(), b.frame_time, ch.model.nv()))
        }
        "prm" | "path" => {
            let p = parse_pose_file(text()?, name)?;
            Ok(format!("RB-PRM key poses: {} poses of {} columns, {} with contact records", p.poses.len(), p.columns.len(), p.contacts.len()))
        }
        "glb" | "gltf" => {
            let ch = build_from_gltf(bytes, name, &GltfOptions::default())?;
            Ok(format!("glTF character: {} skin joints mapped, a {}-DOF character", ch.joints.len(), ch.model.nv()))
        }
        "dae" => {
            let d = read_collada(text()?, name, &ReadLimits::default())?;
            Ok(format!("COLLADA scene: {} meshes, {} triangles", d.parts.len(), d.triangle_count()))
        }
        "stl" => {
            let m = read_stl(bytes, name, &ReadLimits::default())?;
            Ok(format!("STL mesh: {} triangles", m.indices.len()))
        }
        "json" => {
            let spec = parse_scenario(text()?, name)?;
            Ok(format!("scenario \"{}\": {} frames over {} s", spec.name, spec.frames, spec.duration_s))
        }
        _ => Err(Error::new(name, "", "unknown kind of file: Poise reads .urdf, .bvh, .prm/.path, .glb/.gltf, .dae, .stl and scenario .json")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn real_files_pass_and_broken_ones_name_the_problem() {
        let ok = [
            (
                "rocketbox_male.urdf",
                &include_bytes!("../../tests/fixtures/itomp/rocketbox_male.urdf")[..],
            ),
            (
                "131_01.bvh",
                include_bytes!("../../tests/fixtures/mocap/131_01.bvh"),
            ),
            (
                "climb.path",
                include_bytes!("../../tests/fixtures/itomp/climb.path"),
            ),
            (
                "RiggedFigure.glb",
                include_bytes!("../../tests/fixtures/characters/RiggedFigure.glb"),
            ),
            (
                "dodge.dae",
                include_bytes!("../../tests/fixtures/itomp/dodge.dae"),
            ),
            (
                "truck.stl",
                include_bytes!("../../tests/fixtures/hpp/truck.stl"),
            ),
        ];
        for (name, bytes) in ok {
            let d = check_file(name, bytes).unwrap_or_else(|e| panic!("{e}"));
            assert!(!d.is_empty());
        }
        let urdf = include_str!("../../tests/fixtures/itomp/rocketbox_male.urdf");
        let e = check_file("cut.urdf", &urdf.as_bytes()[..urdf.len() / 2]).unwrap_err();
        assert_eq!(e.source, "cut.urdf");
        let e = check_file("x.bvh", b"HIERARCHY\nROOT Hips\n{\n").unwrap_err();
        assert_eq!(e.source, "x.bvh");
        let e = check_file("x.stl", &[0u8; 90]).unwrap_err();
        assert_eq!(e.source, "x.stl");
        let e = check_file("notes.txt", b"hello").unwrap_err();
        assert!(e.message.contains("unknown kind"), "{e}");
        let e = check_file("s.json", b"{\"format\": \"poise-scenario\"").unwrap_err();
        assert!(e.location.starts_with("line"), "{e}");
    }
}
