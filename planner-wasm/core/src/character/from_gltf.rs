//! A Poise character from the skin of a glTF 2.0 / GLB file.
//!
//! Steps: read the first skin's joints and inverse bind matrices (the bind pose: a joint's bind
//! transform is the inverse of its inverse bind matrix, in the skinned mesh's space); map the
//! joint names to humanoid segments ([`crate::character::humanoid`]); find the up axis (the
//! coordinate axis closest to feet → head in the bind pose; RiggedFigure's and RobotExpressive's
//! bind poses are both Y-up) and rotate it to +z; scale to metres ([`GltfOptions::height`], or
//! the sanity rule: a skeleton whose standing height is 1.0–2.5 units is taken to be in metres,
//! any other is scaled to 1.75 m; the report says which was applied. Heights are measured in the inverse-bind space: RobotExpressive is 0.037 units tall there, about 4.5 in its scene). The model is the humanoid
//! template: a floating base (3 prismatic, then revolute z → y → x at the pelvis bone) and a
//! revolute z → y → x chain at every other mapped segment's primary bone (spine, chest, neck,
//! head, clavicles, upper arms, forearms, hands, thighs, shanks, feet, toes), parented along the
//! template (so RobotExpressive's IK-style feet, parented to the armature root in the file,
//! still hang below the shanks). All joint frames are world-aligned at q = 0 (the bind pose).
//! Fingers and other bones are not joints; the report says which model joint drives each.

use glam::{DAffine3, DMat4, DQuat, DVec3};
use serde::{Deserialize, Serialize};

use super::assemble::{
    add_limb_patches, both_arms, check_model, dress, forward_kinematics, BodyOptions, Landmarks,
};
use super::humanoid::{map_humanoid, Bone, HumanoidMap, Segment};
use crate::error::{Error, Result};
use crate::io::limits::{check_bytes, check_count, check_name, MAX_GLTF_NODES, MAX_SKIN_JOINTS};
use crate::model::{Frame, Inertia, Joint, JointKind, JointLimits, Model, Provenance};

/// Largest GLB accepted (bytes).
pub const MAX_GLB_BYTES: usize = crate::io::limits::MAX_FILE_BYTES;

/// Options of [`build_from_gltf`].
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct GltfOptions {
    /// Body mass and table.
    pub body: BodyOptions,
    /// Standing height (m) to scale to; `None` applies the sanity rule.
    pub height: Option<f64>,
}

/// How one skin joint (glTF node) follows the model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GltfJointMapping {
    /// glTF node index.
    pub node: usize,
    /// Node name.
    pub name: String,
    /// Segment it was mapped to, if any.
    pub segment: Option<Segment>,
    /// True when it is the segment's primary bone (the model has a joint chain there).
    pub primary: bool,
    /// The model joint whose frame drives it: the last joint of its segment's chain, or for other
    /// bones the joint of the nearest primary ancestor bone (the pelvis joint if none).
    pub joint: usize,
    /// Bone bind transform relative to that joint's frame at q = 0, in model space (metres,
    /// z-up): bone_model(q) = world(joint, q) · offset. Includes the bind rotation and the scale.
    pub offset: DAffine3,
}

/// A character built from a glTF skin.
#[derive(Clone, Debug)]
pub struct GltfCharacter {
    /// The model.
    pub model: Model,
    /// Metres per glTF unit that was applied.
    pub scale: f64,
    /// Rotation from glTF (mesh) space to model space (before scaling).
    pub axes: DQuat,
    /// Why this scale: "height given", "already metres", or "scaled from X units to 1.75 m".
    pub scale_rule: String,
    /// One entry per skin joint, in skin order.
    pub joints: Vec<GltfJointMapping>,
    /// Bone-to-segment report.
    pub map: HumanoidMap,
}

fn mat(m: [[f32; 4]; 4]) -> DMat4 {
    let c = |i: usize| {
        glam::DVec4::new(
            m[i][0] as f64,
            m[i][1] as f64,
            m[i][2] as f64,
            m[i][3] as f64,
        )
    };
    DMat4::from_cols(c(0), c(1), c(2), c(3))
}

/// glTF validation (what `gltf::Gltf::from_slice` does), after checking the mesh attributes'
/// accessor indices: gltf-json 1.4.1's primitive hook indexes the accessors with the POSITION
/// index before any index is checked (found by fuzzing, `tests/fixtures/fuzz-regressions/gltf/`).
fn validate_gltf(root: &gltf::json::Root, file: &str) -> Result<()> {
    use gltf::json::validation::Validate;
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (k, p) in mesh.primitives.iter().enumerate() {
            if let Some(i) = p
                .attributes
                .values()
                .map(|i| i.value())
                .find(|&i| i >= root.accessors.len())
            {
                return Err(Error::new(
                    file,
                    format!("mesh {m} primitive {k}"),
                    format!(
                        "an attribute names accessor {i}, but the file has {} accessors",
                        root.accessors.len()
                    ),
                ));
            }
        }
    }
    let mut errors = vec![];
    root.validate(root, gltf::json::Path::new, &mut |path, e| {
        if errors.len() < 5 {
            errors.push(format!("{}: {e}", path()));
        }
    });
    match errors.is_empty() {
        true => Ok(()),
        false => Err(Error::new(
            file,
            "",
            format!("not a valid glTF/GLB: {}", errors.join("; ")),
        )),
    }
}

/// Error unless a GLB's header length is at least the header's 12 bytes and at most the file:
/// gltf 1.4.1 subtracts 12 from it unchecked (a panic in debug builds; found by fuzzing,
/// `tests/fixtures/fuzz-regressions/gltf/`). Text glTF passes.
pub(crate) fn check_glb_header(bytes: &[u8], file: &str) -> Result<()> {
    if !bytes.starts_with(b"glTF") {
        return Ok(());
    }
    let declared = bytes
        .get(8..12)
        .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize);
    match declared {
        Some(n) if (12..=bytes.len()).contains(&n) => Ok(()),
        Some(n) => Err(Error::new(
            file,
            "GLB header",
            format!(
                "declares a length of {n} bytes, but the file has {} (a GLB is at least its 12-byte header)",
                bytes.len()
            ),
        )),
        None => Err(Error::new(
            file,
            "GLB header",
            format!("truncated: {} bytes, a GLB header has 12", bytes.len()),
        )),
    }
}

/// Error unless `acc` holds `dims` elements of one of `types`, densely or with a stride, inside
/// its buffer view and its buffer, whose length `buffer_len` gives (`None`: not known here, an
/// external buffer the reader will not load; only the view is checked). gltf 1.4.1's reader
/// trusts all of it, debug-asserts the element type and computes `count − 1` and the end offset
/// unchecked (found by fuzzing, `tests/fixtures/fuzz-regressions/gltf/`).
pub(crate) fn check_accessor(
    acc: &gltf::Accessor,
    types: &[gltf::accessor::DataType],
    dims: gltf::accessor::Dimensions,
    buffer_len: &dyn Fn(&gltf::Buffer) -> Option<usize>,
    file: &str,
    loc: &str,
) -> Result<()> {
    let at = format!("{loc}, accessor {}", acc.index());
    let err = |m: String| Err(Error::new(file, &at, m));
    if acc.dimensions() != dims || !types.contains(&acc.data_type()) {
        return err(format!(
            "must be {dims:?} of {types:?}, found {:?} of {:?}",
            acc.dimensions(),
            acc.data_type()
        ));
    }
    if acc.sparse().is_some() {
        return err("sparse accessors are not supported".into());
    }
    let Some(view) = acc.view() else {
        return err("has no buffer view".into());
    };
    let elem = acc.size();
    let stride = view.stride().unwrap_or(elem);
    let count = acc.count() as u128;
    let need = if count == 0 {
        0
    } else {
        (count - 1) * stride as u128 + elem as u128
    } + acc.offset() as u128;
    let view_end = view.offset() as u128 + view.length() as u128;
    let buffer_len = buffer_len(&view.buffer()).map(|n| n as u128);
    if stride < elem || need > view.length() as u128 || buffer_len.is_some_and(|n| view_end > n) {
        return err(format!(
            "{count} elements of stride {stride} from offset {} need {need} bytes of a buffer view of {} bytes (ending at byte {view_end} of a {}-byte buffer)",
            acc.offset(),
            view.length(),
            buffer_len.map_or("?".to_string(), |n| n.to_string())
        ));
    }
    Ok(())
}

/// Error unless the skin's inverse bind matrices, if it has them, are at least one float 4×4
/// matrix that `check_accessor` accepts inside the GLB's binary chunk (`blob_len` bytes).
fn check_inverse_bind_matrices(
    skin: &gltf::Skin,
    blob_len: usize,
    file: &str,
    sname: &str,
) -> Result<()> {
    use gltf::accessor::{DataType, Dimensions};
    let Some(acc) = skin.inverse_bind_matrices() else {
        return Ok(()); // reported below, with the reader's result
    };
    let loc = format!("{sname} inverseBindMatrices");
    // An external buffer: the reader gives no matrices, which is reported below.
    let blob =
        |b: &gltf::Buffer| matches!(b.source(), gltf::buffer::Source::Bin).then_some(blob_len);
    check_accessor(&acc, &[DataType::F32], Dimensions::Mat4, &blob, file, &loc)?;
    if acc.count() == 0 {
        return Err(Error::new(
            file,
            format!("{loc}, accessor {}", acc.index()),
            "holds no matrices",
        ));
    }
    Ok(())
}

/// Parses and validates a glTF or GLB with the checks gltf 1.4.1 needs first (the GLB header,
/// the primitives' accessor indices): the one way in of every glTF reader here.
pub(crate) fn open_gltf(bytes: &[u8], file: &str) -> Result<gltf::Gltf> {
    check_bytes(file, bytes.len(), MAX_GLB_BYTES)?;
    check_glb_header(bytes, file)?;
    let g = gltf::Gltf::from_slice_without_validation(bytes)
        .map_err(|e| Error::new(file, "", format!("not a valid glTF/GLB: {e}")))?;
    validate_gltf(g.document.as_json(), file)?;
    Ok(g)
}

/// Builds a character from GLB or glTF (embedded buffers) bytes. `file` names it in errors.
pub fn build_from_gltf(bytes: &[u8], file: &str, opts: &GltfOptions) -> Result<GltfCharacter> {
    let g = open_gltf(bytes, file)?;
    let doc = &g.document;
    check_count(file, "nodes", "nodes", doc.nodes().len(), MAX_GLTF_NODES)?;
    for n in doc.nodes() {
        let at = format!("node {}", n.index());
        if let Some(name) = n.name() {
            check_name(file, &at, "node name", name)?;
        }
        // JSON has no NaN, and serde_json (float_roundtrip) rejects a number beyond f32's range
        // as it reads it; this keeps a non-finite transform out should a reader let one by.
        if n.transform()
            .matrix()
            .iter()
            .flatten()
            .any(|v| !v.is_finite())
        {
            return Err(Error::new(
                file,
                at,
                "the node's transform has a number that is not finite (beyond the range of f32)",
            ));
        }
    }
    let blob = g.blob.as_deref();
    let skin = doc.skins().next().ok_or_else(|| {
        Error::new(
            file,
            "skins",
            "the file has no skin, so no skeleton to build a character from",
        )
    })?;
    let sname = format!("skin {}", skin.index());
    let nodes: Vec<gltf::Node> = skin.joints().collect();
    if nodes.is_empty() {
        return Err(Error::new(file, &sname, "the skin has no joints"));
    }
    check_count(file, &sname, "joints", nodes.len(), MAX_SKIN_JOINTS)?;
    check_inverse_bind_matrices(&skin, blob.map_or(0, <[u8]>::len), file, &sname)?;
    let reader = skin.reader(|b| match b.source() {
        gltf::buffer::Source::Bin => blob,
        gltf::buffer::Source::Uri(_) => None,
    });
    let ibm: Vec<DMat4> = match reader.read_inverse_bind_matrices() {
        Some(it) => it.map(mat).collect(),
        None => return Err(Error::new(
            file,
            &sname,
            "no inverse bind matrices (or they are in an external buffer, which is not supported)",
        )),
    };
    if ibm.len() < nodes.len() {
        return Err(Error::new(
            file,
            &sname,
            format!(
                "{} inverse bind matrices for {} joints",
                ibm.len(),
                nodes.len()
            ),
        ));
    }
    // Node parents over the whole document. glTF requires a forest (each node at most one
    // parent, no cycles); the walks below rely on it, so it is checked here.
    let mut node_parent: Vec<Option<usize>> = vec![None; doc.nodes().len()];
    for n in doc.nodes() {
        for c in n.children() {
            if node_parent[c.index()].is_some() || c.index() == n.index() {
                return Err(Error::new(
                    file,
                    format!("node {}", c.index()),
                    "the node is a child of more than one node (or of itself): the node hierarchy must be a tree",
                ));
            }
            node_parent[c.index()] = Some(n.index());
        }
    }
    // Each node is walked up to a node known to be acyclic (state 2) once: linear time.
    let mut state = vec![0u8; node_parent.len()];
    for start in 0..node_parent.len() {
        let mut path = vec![];
        let mut at = Some(start);
        while let Some(x) = at {
            match state[x] {
                2 => break,
                1 => {
                    return Err(Error::new(
                        file,
                        format!("node {x}"),
                        "the node hierarchy has a cycle",
                    ))
                }
                _ => {
                    state[x] = 1;
                    path.push(x);
                    at = node_parent[x];
                }
            }
        }
        for x in path {
            state[x] = 2;
        }
    }
    let skin_index_of = |node: usize| nodes.iter().position(|n| n.index() == node);
    let bones: Vec<Bone> = nodes
        .iter()
        .map(|n| {
            let mut p = node_parent[n.index()];
            while let Some(x) = p {
                if skin_index_of(x).is_some() {
                    break;
                }
                p = node_parent[x];
            }
            Bone {
                name: n.name().unwrap_or("").to_string(),
                parent: p.and_then(skin_index_of),
            }
        })
        .collect();
    let map = map_humanoid(file, &bones)?;
    let bind: Vec<DAffine3> = ibm[..nodes.len()]
        .iter()
        .map(|m| DAffine3::from_mat4(m.inverse()))
        .collect();
    if bind
        .iter()
        .any(|b| !b.translation.is_finite() || !b.matrix3.is_finite())
    {
        return Err(Error::new(
            file,
            &sname,
            "an inverse bind matrix is singular or not finite",
        ));
    }
    let raw = |s: Segment| map.bone(s).map(|b| bind[b].translation);
    let need = |s: Segment| {
        raw(s).ok_or_else(|| Error::new(file, &sname, format!("no bone for {}", s.name())))
    };
    // Up axis: feet → neck/chest in the bind pose, snapped to the nearest coordinate axis.
    let feet = (need(Segment::LeftFoot)? + need(Segment::RightFoot)?) * 0.5;
    let top = raw(Segment::Head)
        .or(raw(Segment::Neck))
        .or(raw(Segment::Chest))
        .or(raw(Segment::Spine))
        .unwrap_or(feet);
    let d = top - feet;
    let up_src = {
        let a = d.abs();
        if a.x >= a.y && a.x >= a.z {
            DVec3::X * d.x.signum()
        } else if a.y >= a.z {
            DVec3::Y * d.y.signum()
        } else {
            DVec3::Z * d.z.signum()
        }
    };
    if d.length() < 1e-9 {
        return Err(Error::new(
            file,
            &sname,
            "feet and head coincide in the bind pose",
        ));
    }
    let axes = DQuat::from_rotation_arc(up_src, DVec3::Z);
    // Stature estimate (source units): head bone above the soles, plus the head's height.
    let rot = |p: DVec3| axes * p;
    let head_node = map.bone(Segment::Head).or(map.bone(Segment::Neck));
    let head_end_src = head_node.and_then(|h| {
        let n = &nodes[h];
        n.children()
            .next()
            .map(|c| (bind[h] * DAffine3::from_mat4(mat(c.transform().matrix()))).translation)
    });
    let sole_src = [
        Segment::LeftFoot,
        Segment::RightFoot,
        Segment::LeftToe,
        Segment::RightToe,
    ]
    .iter()
    .filter_map(|s| raw(*s))
    .map(|p| rot(p).z)
    .fold(f64::INFINITY, f64::min);
    let leg_src = (need(Segment::LeftThigh)? - need(Segment::LeftShank)?).length()
        + (need(Segment::LeftShank)? - need(Segment::LeftFoot)?).length();
    let vertex_src = match head_end_src.map(rot) {
        Some(v) if v.z > rot(top).z => v,
        _ => rot(top) + DVec3::Z * 0.25 * leg_src,
    };
    let stature_src = vertex_src.z - sole_src;
    let (scale, scale_rule) = match opts.height {
        Some(h) if h.is_finite() && h > 0.0 => (
            h / stature_src,
            format!("height given: {stature_src:.3} units scaled to {h} m"),
        ),
        Some(h) => {
            return Err(Error::new(
                file,
                "options",
                format!("height must be > 0, found {h}"),
            ))
        }
        None if (1.0..=2.5).contains(&stature_src) => (
            1.0,
            format!("already metres: standing height {stature_src:.3} units taken as metres"),
        ),
        None => (
            1.75 / stature_src,
            format!(
                "scaled from {stature_src:.3} units to 1.75 m (factor {:.5})",
                1.75 / stature_src
            ),
        ),
    };
    if !(scale.is_finite() && scale > 0.0) {
        return Err(Error::new(
            file,
            &sname,
            format!("cannot scale a skeleton of height {stature_src}"),
        ));
    }
    let to_model = |p: DVec3| axes * p * scale;
    // Template joints.
    let chain_segments: Vec<Segment> = Segment::ALL
        .iter()
        .copied()
        .filter(|s| {
            !matches!(s, Segment::LeftFingers | Segment::RightFingers) && map.bone(*s).is_some()
        })
        .collect();
    let mut joints: Vec<Joint> = Vec::new();
    let mut labels = Vec::new();
    let mut last_of: std::collections::BTreeMap<Segment, usize> = Default::default();
    let mk =
        |name: String, parent: Option<usize>, placement: DAffine3, kind: JointKind, axis: DVec3| {
            Joint {
                name,
                parent,
                placement,
                kind,
                axis,
                limits: JointLimits::UNBOUNDED,
                body: Inertia::ZERO,
                actuated: false,
            }
        };
    for s in &chain_segments {
        let b = map.bone(*s).unwrap_or(0);
        let pos = to_model(bind[b].translation);
        let bname = &nodes[b].name().unwrap_or("bone").to_string();
        if *s == Segment::Pelvis {
            for (k, ax) in [DVec3::X, DVec3::Y, DVec3::Z].iter().enumerate() {
                let pl = if k == 0 {
                    DAffine3::from_translation(pos)
                } else {
                    DAffine3::IDENTITY
                };
                joints.push(mk(
                    format!("{bname}:t{}", ["x", "y", "z"][k]),
                    if k == 0 { None } else { Some(k - 1) },
                    pl,
                    JointKind::Prismatic,
                    *ax,
                ));
                labels.push(Some(Segment::Pelvis));
            }
            for ax in ["z", "y", "x"] {
                let axis = match ax {
                    "z" => DVec3::Z,
                    "y" => DVec3::Y,
                    _ => DVec3::X,
                };
                joints.push(mk(
                    format!("{bname}:r{ax}"),
                    Some(joints.len() - 1),
                    DAffine3::IDENTITY,
                    JointKind::Revolute,
                    axis,
                ));
                labels.push(Some(Segment::Pelvis));
            }
            last_of.insert(*s, 5);
            continue;
        }
        let mut p = s.parent();
        while let Some(x) = p {
            if last_of.contains_key(&x) {
                break;
            }
            p = x.parent();
        }
        let parent_seg = p.unwrap_or(Segment::Pelvis);
        let pj = last_of[&parent_seg];
        let ppos = to_model(bind[map.bone(parent_seg).unwrap_or(0)].translation);
        let mut parent = pj;
        for (k, ax) in ["z", "y", "x"].iter().enumerate() {
            let axis = match *ax {
                "z" => DVec3::Z,
                "y" => DVec3::Y,
                _ => DVec3::X,
            };
            let pl = if k == 0 {
                DAffine3::from_translation(pos - ppos)
            } else {
                DAffine3::IDENTITY
            };
            joints.push(mk(
                format!("{bname}:r{ax}"),
                Some(parent),
                pl,
                JointKind::Revolute,
                axis,
            ));
            labels.push(Some(*s));
            parent = joints.len() - 1;
        }
        last_of.insert(*s, parent);
    }
    let mut model = Model::with_floating_base(
        file.trim_end_matches(".glb").trim_end_matches(".gltf"),
        joints,
        Vec::new(),
        Provenance {
            source: file.to_string(),
            notes: vec![scale_rule.clone()],
        },
    );
    // Mapping of every skin joint, and a frame per bone.
    let world0 = forward_kinematics(&model.joints, &[]);
    let a_scale = DAffine3::from_mat3(glam::DMat3::from_quat(axes) * scale);
    let mut mapping = Vec::new();
    for (i, n) in nodes.iter().enumerate() {
        let bm = &map.bones[i];
        let mut joint = None;
        if bm.primary {
            joint = bm.segment.and_then(|s| last_of.get(&s).copied());
        }
        let mut p = if joint.is_none() { Some(i) } else { None };
        while joint.is_none() {
            let Some(x) = p else { break };
            if map.bones[x].primary {
                joint = map.bones[x].segment.and_then(|s| last_of.get(&s).copied());
            }
            p = bones[x].parent;
        }
        let joint = joint.unwrap_or(5);
        let offset = world0[joint].inverse() * a_scale * bind[i];
        model.frames.push(Frame {
            name: n.name().unwrap_or("bone").to_string(),
            joint,
            placement: DAffine3::from_translation(offset.translation),
        });
        mapping.push(GltfJointMapping {
            node: n.index(),
            name: n.name().unwrap_or("").to_string(),
            segment: bm.segment,
            primary: bm.primary,
            joint,
            offset,
        });
    }
    // Landmarks in model space.
    let world = |s: Segment| -> Option<DVec3> { last_of.get(&s).map(|&j| world0[j].translation) };
    let req = |s: Segment| {
        world(s).ok_or_else(|| Error::new(file, &sname, format!("no bone for {}", s.name())))
    };
    let child_end = |b: usize| -> Option<DVec3> {
        nodes[b].children().next().map(|c| {
            to_model((bind[b] * DAffine3::from_mat4(mat(c.transform().matrix()))).translation)
        })
    };
    let hip = [req(Segment::LeftThigh)?, req(Segment::RightThigh)?];
    let (right, forward, up) = Landmarks::axes_from_hips(hip[0], hip[1]);
    let mut knee = [DVec3::ZERO; 2];
    let mut ankle = [DVec3::ZERO; 2];
    let mut heel = [DVec3::ZERO; 2];
    let mut toe_tip = [DVec3::ZERO; 2];
    for (k, (sh, ft, toe)) in [
        (Segment::LeftShank, Segment::LeftFoot, Segment::LeftToe),
        (Segment::RightShank, Segment::RightFoot, Segment::RightToe),
    ]
    .iter()
    .enumerate()
    {
        knee[k] = req(*sh)?;
        ankle[k] = req(*ft)?;
        let tip = match map.bone(*toe) {
            Some(t) => child_end(t).unwrap_or_else(|| world(*toe).unwrap_or(ankle[k])),
            None => map
                .bone(*ft)
                .and_then(child_end)
                .unwrap_or(ankle[k] + forward * 0.1 * scale * leg_src),
        };
        let sole = ankle[k].z.min(tip.z);
        let mut dd = tip - ankle[k];
        dd.z = 0.0;
        let len = dd.length().max(0.05 * scale * leg_src);
        let dir = dd.normalize_or(forward);
        heel[k] = DVec3::new(ankle[k].x, ankle[k].y, sole) - dir * 0.33 * len;
        toe_tip[k] = DVec3::new(tip.x, tip.y, sole);
    }
    let arm_of = |ua: Segment, fa: Segment, ha: Segment| -> Option<[DVec3; 4]> {
        let (s, e, w) = (world(ua)?, world(fa)?, world(ha)?);
        let hb = map.bone(ha)?;
        let fingers = map
            .bones
            .iter()
            .find(|b| {
                b.segment.is_some_and(|x| {
                    x == if ha == Segment::LeftHand {
                        Segment::LeftFingers
                    } else {
                        Segment::RightFingers
                    }
                }) && bones[b.bone].parent.is_some()
            })
            .map(|b| to_model(bind[b.bone].translation));
        let end = fingers
            .or_else(|| child_end(hb))
            .filter(|p| (*p - w).length() > 1e-6)
            .unwrap_or(w + (w - e).normalize_or(-up) * 0.3 * (w - e).length());
        Some([s, e, w, end])
    };
    let arm = both_arms(arm_of);
    let cerv = world(Segment::Neck)
        .or(world(Segment::Head))
        .or(world(Segment::Chest))
        .unwrap_or(hip[0]);
    let vertex = DVec3::new(cerv.x, cerv.y, 0.0) + DVec3::Z * (vertex_src.z * scale);
    let lm = Landmarks {
        hip,
        knee,
        ankle,
        heel,
        toe_tip,
        arm,
        cerv,
        vertex,
        right,
        forward,
        up,
    };
    dress(&mut model, &labels, &lm, &opts.body).map_err(|m| Error::new(file, &sname, m))?;
    add_limb_patches(&mut model, &labels, &lm);
    model.provenance.notes.push(format!(
        "{} DOF from {} skin joints; up axis {up_src} → +z",
        model.nv(),
        nodes.len()
    ));
    model.provenance.notes.extend(map.report_lines());
    check_model(&model).map_err(|m| Error::new(file, "model", m))?;
    Ok(GltfCharacter {
        model,
        scale,
        axes,
        scale_rule,
        joints: mapping,
        map,
    })
}
