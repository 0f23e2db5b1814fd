//! Scenario files: a planning problem described by the files it is made of.
//!
//! A scenario (`public/scenarios/<name>.json`, shared by the app and the CLI) names a character
//! file, a key-pose file, scene files with their transforms, payloads, the frame count and the
//! planner parameters. `load_scenario` reads it through a caller-supplied file reader (the CLI
//! reads the disk, the browser fetches), so the core never touches a filesystem. Paths are
//! relative to the scenario file.

use glam::{DAffine3, DMat3, DVec3};
use serde::{Deserialize, Serialize};

use crate::character::from_bvh::{build_from_bvh, bvh_frame_to_q, BvhOptions};
use crate::character::from_gltf::{build_from_gltf, GltfJointMapping, GltfOptions};
use crate::character::rocketbox::{build_rocketbox, pose_to_q, RocketboxOptions};
use crate::io::bvh::parse_bvh;
use crate::io::collada::read_collada;
use crate::io::gltf_scene::read_gltf_scene;
use crate::io::limits::{
    all_finite, check_bytes, check_count, check_name, check_text, MAX_ABS_COORDINATE,
    MAX_JSON_BYTES, MAX_KEY_POSES, MAX_PLAN_FRAMES, MAX_TEXT_FIELD_BYTES,
};
use crate::io::mesh::{MeshPart, ReadLimits};
use crate::io::rbprm::parse_pose_file;
use crate::io::stl::read_stl;
use crate::model::{Capsule, Inertia, Limb, Model, Payload};
use crate::planner::params::PlanParams;
use crate::planner::problem::{KeyPose, LimbContact};
use crate::scene::{itomp_scene_transform, Scene, SceneBuilder};
use crate::{Error, Result};

/// The format tag of scenario files.
pub const SCENARIO_FORMAT: &str = "poise-scenario";
/// The version this build reads and writes.
pub const SCENARIO_VERSION: u32 = 1;

/// A scenario file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// Always "poise-scenario".
    pub format: String,
    /// File version (1).
    pub version: u32,
    /// Short name, e.g. "climb".
    pub name: String,
    /// Title shown to users.
    pub title: String,
    /// A sentence or two on what happens.
    #[serde(default)]
    pub description: String,
    pub character: CharacterSpec,
    pub poses: PosesSpec,
    pub scene: SceneSpec,
    /// Output frames of the whole motion (the paper's frame counts).
    pub frames: usize,
    /// Duration of the whole motion (s); segments share it equally.
    pub duration_s: f64,
    /// Extra masses carried by the character.
    #[serde(default)]
    pub payloads: Vec<PayloadSpec>,
    /// Contacts stated for particular key poses, overriding what the pose source says.
    #[serde(default)]
    pub contacts: Vec<StatedContact>,
    /// Contact points replacing a limb's own (the character's sole or palm corners), for
    /// surfaces smaller than the patch: a climber's foot stands on a 10 cm hold on a line across
    /// the sole, not on the four corners of a 35 cm sole (`public/scenarios/climb.json`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub contact_points: Vec<ContactPointsSpec>,
    /// Planner parameters (defaults where absent).
    #[serde(default)]
    pub params: PlanParams,
    /// Where the data comes from and under which licence.
    #[serde(default)]
    pub credits: Vec<String>,
    /// The direction (planner world frame, z up, any length) the app's camera first looks at the
    /// character from, when the default (from front right, above) would look through the scene.
    /// Display only: the planner ignores it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub view_from: Option<[f64; 3]>,
    /// The app first draws the scene translucent, so that a character inside it shows (truck's
    /// key poses are inside the truck, hidden from every side). Display only, as `view_from`;
    /// the user's "See-through scene" switch changes it.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub see_through: bool,
}

/// The character of a scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum CharacterSpec {
    /// The paper's character, `rocketbox_male.urdf`, with anthropometric masses.
    RocketboxUrdf {
        file: String,
        #[serde(default = "default_mass")]
        body_mass_kg: f64,
    },
    /// A character built from a BVH skeleton (CMU units by default).
    Bvh {
        file: String,
        #[serde(default = "default_mass")]
        body_mass_kg: f64,
    },
    /// A character built from the skin of a glTF / GLB file (humanoid bones mapped by name).
    Gltf {
        file: String,
        #[serde(default = "default_mass")]
        body_mass_kg: f64,
        /// Standing height (m) to scale to; absent: the file's own size (see `from_gltf`).
        #[serde(default)]
        height_m: Option<f64>,
    },
}

fn default_mass() -> f64 {
    75.0
}

/// Where the key poses come from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum PosesSpec {
    /// An RB-PRM / ITOMP key-pose file (`.prm`, `.path`) for the Rocketbox character. Its contact
    /// columns, when present, are left foot, right foot, left hand, right hand.
    Rbprm { file: String },
    /// Frames of a BVH clip (the character's own file); contacts are detected.
    BvhFrames { frames: Vec<usize> },
    /// `count` (≥ 2) copies of the character's rest pose standing on both feet (a start for
    /// authoring poses by hand); both feet are stated in contact.
    Standing { count: usize },
}

/// The scene: meshes from files plus primitives.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneSpec {
    #[serde(default)]
    pub meshes: Vec<MeshSpec>,
    /// A solid ground below z (m), if any.
    #[serde(default)]
    pub ground_z: Option<f64>,
    #[serde(default)]
    pub boxes: Vec<BoxSpec>,
    /// Put a solid ground at the height of the lowest foot contact point of the key poses (for a
    /// clip or a character whose floor height is not known). Ignored when `ground_z` is given.
    #[serde(default)]
    pub ground_under_feet: bool,
    /// Names of flat mesh parts (as the mesh files name them) that are the ground: each becomes
    /// the solid below its plane (`SceneBuilder::add_ground_mesh`), so that a limb that went
    /// through it is pushed back up, not on down as through a two-sided surface.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ground_parts: Vec<String>,
}

/// A mesh file placed in the world.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshSpec {
    /// `.dae` (COLLADA), `.stl`, or `.glb` / `.gltf` (y-up, turned z-up).
    pub file: String,
    /// "itomp:<file name>" for the measured transform of an ITOMP scene, or absent for identity.
    #[serde(default)]
    pub transform: Option<String>,
}

/// An axis-aligned box (m, world).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    pub name: String,
    pub center: [f64; 3],
    pub half_extents: [f64; 3],
}

/// A contact stated for one key pose.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StatedContact {
    /// Key pose index.
    pub pose: usize,
    pub limb: Limb,
    /// Whether the limb touches the scene there.
    pub active: bool,
    /// Centre of its contact patch (world, m), when active.
    #[serde(default)]
    pub position: Option<[f64; 3]>,
}

/// A limb's contact points, in its patch frame (m; the patch plane is z = 0, x across the
/// sole or palm, y along it, the origin where the pose files place the contact).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactPointsSpec {
    pub limb: Limb,
    /// 1 to 8 points, each with z = 0.
    pub points: Vec<[f64; 3]>,
}

/// A payload carried by a limb: a box of uniform density fixed to the limb's end body.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadSpec {
    pub name: String,
    /// Which hand (or foot) carries it.
    pub limb: Limb,
    /// Mass (kg), > 0.
    pub mass_kg: f64,
    /// Box size (m).
    pub size: [f64; 3],
    /// Centre of the box from the limb's contact-patch centre, in the patch frame (m).
    pub offset: [f64; 3],
}

/// A scenario ready to plan.
#[derive(Clone, Debug)]
pub struct LoadedScenario {
    pub spec: ScenarioSpec,
    pub model: Model,
    /// Shared: scenes are immutable and can be large.
    pub scene: std::sync::Arc<Scene>,
    pub poses: Vec<KeyPose>,
    /// Segment durations (s), one per pair of consecutive poses.
    pub durations: Vec<f64>,
    /// The character's joint values for the BVH frames between the key poses (for naturalness
    /// comparison), with their times (s); empty for other sources.
    pub reference_motion: Vec<(f64, Vec<f64>)>,
    /// How the character was built from its file, in plain lines ("LeftUpLeg -> left_thigh",
    /// the scale applied); empty for the Rocketbox URDF.
    pub character_report: Vec<String>,
    /// For a glTF character: how each joint of the file's skin (in skin order) follows the
    /// model, so a viewer can pose the file's own mesh; empty for other character files.
    pub skin: Vec<GltfJointMapping>,
}

impl ScenarioSpec {
    /// The files the scenario reads, as it names them (relative to the scenario file): the
    /// character, the key-pose file if any, the scene meshes.
    pub fn files(&self) -> Vec<String> {
        let mut v = vec![match &self.character {
            CharacterSpec::RocketboxUrdf { file, .. }
            | CharacterSpec::Bvh { file, .. }
            | CharacterSpec::Gltf { file, .. } => file.clone(),
        }];
        if let PosesSpec::Rbprm { file } = &self.poses {
            v.push(file.clone());
        }
        v.extend(self.scene.meshes.iter().map(|m| m.file.clone()));
        v
    }
}

/// Parses a scenario file. Besides the JSON shape it checks the limits of
/// [`crate::io::limits`] (file size, name and text lengths, counts, frames) and that every
/// number is finite and in range; errors name the field.
pub fn parse_scenario(text: &str, file: &str) -> Result<ScenarioSpec> {
    check_bytes(file, text.len(), MAX_JSON_BYTES)?;
    let spec: ScenarioSpec = serde_json::from_str(text).map_err(|e| {
        Error::new(
            file,
            format!("line {}, column {}", e.line(), e.column()),
            e.to_string(),
        )
    })?;
    if spec.format != SCENARIO_FORMAT {
        return Err(Error::new(
            file,
            "format",
            format!("expected \"{SCENARIO_FORMAT}\", got \"{}\"", spec.format),
        ));
    }
    if spec.version != SCENARIO_VERSION {
        return Err(Error::new(
            file,
            "version",
            format!(
                "this build reads version {SCENARIO_VERSION}, the file is version {}",
                spec.version
            ),
        ));
    }
    if spec.frames < 2 || spec.frames > MAX_PLAN_FRAMES {
        return Err(Error::new(
            file,
            "frames",
            format!(
                "must be between 2 and {MAX_PLAN_FRAMES}, got {}",
                spec.frames
            ),
        ));
    }
    if let Some(v) = spec.view_from {
        if !v.iter().all(|x| x.is_finite()) || v.iter().all(|&x| x == 0.0) {
            return Err(Error::new(
                file,
                "view_from",
                format!("must be a non-zero direction of finite numbers, got {v:?}"),
            ));
        }
    }
    if !(spec.duration_s > 0.0 && spec.duration_s.is_finite()) {
        return Err(Error::new(
            file,
            "duration_s",
            format!(
                "must be a positive number of seconds, got {}",
                spec.duration_s
            ),
        ));
    }
    check_limits(&spec, file)?;
    Ok(spec)
}

/// The limits and ranges of a parsed scenario (see [`parse_scenario`]).
fn check_limits(spec: &ScenarioSpec, file: &str) -> Result<()> {
    check_name(file, "name", "name", &spec.name)?;
    check_text(file, "title", "title", &spec.title, MAX_TEXT_FIELD_BYTES)?;
    let description = &spec.description;
    check_text(
        file,
        "description",
        "description",
        description,
        MAX_TEXT_FIELD_BYTES,
    )?;
    for (i, c) in spec.credits.iter().enumerate() {
        check_text(
            file,
            &format!("credits[{i}]"),
            "credit",
            c,
            MAX_TEXT_FIELD_BYTES,
        )?;
    }
    let mass = match &spec.character {
        CharacterSpec::RocketboxUrdf {
            file: f,
            body_mass_kg,
        }
        | CharacterSpec::Bvh {
            file: f,
            body_mass_kg,
        }
        | CharacterSpec::Gltf {
            file: f,
            body_mass_kg,
            ..
        } => {
            check_name(file, "character.file", "file name", f)?;
            *body_mass_kg
        }
    };
    if let CharacterSpec::Gltf {
        height_m: Some(h), ..
    } = &spec.character
    {
        if !(h.is_finite() && (0.3..=3.0).contains(h)) {
            return Err(Error::new(
                file,
                "character.height_m",
                format!("must be between 0.3 and 3 m, got {h}"),
            ));
        }
    }
    if !(mass.is_finite() && (1.0..=1000.0).contains(&mass)) {
        return Err(Error::new(
            file,
            "character.body_mass_kg",
            format!("must be between 1 and 1000 kg, got {mass}"),
        ));
    }
    match &spec.poses {
        PosesSpec::Rbprm { file: f } => check_name(file, "poses.file", "file name", f)?,
        PosesSpec::BvhFrames { frames } => {
            check_count(
                file,
                "poses.frames",
                "key poses",
                frames.len(),
                MAX_KEY_POSES,
            )?;
            if let Some(i) = (1..frames.len()).find(|&i| frames[i] <= frames[i - 1]) {
                return Err(Error::new(
                    file,
                    format!("poses.frames[{i}]"),
                    format!(
                        "key frames must increase, got {} after {}",
                        frames[i],
                        frames[i - 1]
                    ),
                ));
            }
        }
        PosesSpec::Standing { count } => {
            check_count(file, "poses.count", "key poses", *count, MAX_KEY_POSES)?
        }
    }
    for (i, m) in spec.scene.meshes.iter().enumerate() {
        check_name(
            file,
            &format!("scene.meshes[{i}].file"),
            "file name",
            &m.file,
        )?;
    }
    check_count(
        file,
        "scene.meshes",
        "meshes",
        spec.scene.meshes.len(),
        1000,
    )?;
    check_count(file, "scene.boxes", "boxes", spec.scene.boxes.len(), 10_000)?;
    check_count(file, "payloads", "payloads", spec.payloads.len(), 100)?;
    check_count(
        file,
        "contacts",
        "contacts",
        spec.contacts.len(),
        4 * MAX_KEY_POSES,
    )?;
    let in_range = |at: &str, v: &[f64]| -> Result<()> {
        all_finite(file, at, "value", v)?;
        match v.iter().position(|x| x.abs() > MAX_ABS_COORDINATE) {
            Some(k) => Err(Error::new(
                file,
                at,
                format!("value[{k}] = {} is beyond ±{MAX_ABS_COORDINATE} m", v[k]),
            )),
            None => Ok(()),
        }
    };
    if let Some(z) = spec.scene.ground_z {
        in_range("scene.ground_z", &[z])?;
    }
    for (i, b) in spec.scene.boxes.iter().enumerate() {
        check_name(file, &format!("scene.boxes[{i}].name"), "box name", &b.name)?;
        in_range(&format!("scene.boxes[{i}].center"), &b.center)?;
        in_range(&format!("scene.boxes[{i}].half_extents"), &b.half_extents)?;
    }
    for (i, c) in spec.contacts.iter().enumerate() {
        if let Some(p) = &c.position {
            in_range(&format!("contacts[{i}].position"), p)?;
        }
    }
    check_count(
        file,
        "contact_points",
        "entries",
        spec.contact_points.len(),
        4,
    )?;
    for (i, c) in spec.contact_points.iter().enumerate() {
        let at = format!("contact_points[{i}].points");
        if c.points.is_empty() || c.points.len() > 8 {
            return Err(Error::new(
                file,
                &at,
                format!("needs 1 to 8 points, got {}", c.points.len()),
            ));
        }
        for (k, p) in c.points.iter().enumerate() {
            let at = format!("{at}[{k}]");
            in_range(&at, p)?;
            if p[2].abs() > 1e-9 {
                return Err(Error::new(
                    file,
                    &at,
                    format!(
                        "has z = {}: contact points lie in the patch plane, z = 0",
                        p[2]
                    ),
                ));
            }
        }
        if spec.contact_points[..i].iter().any(|o| o.limb == c.limb) {
            return Err(Error::new(
                file,
                format!("contact_points[{i}].limb"),
                format!("the {} has contact points twice", c.limb.label()),
            ));
        }
    }
    for (i, p) in spec.payloads.iter().enumerate() {
        check_name(
            file,
            &format!("payloads[{i}].name"),
            "payload name",
            &p.name,
        )?;
        in_range(&format!("payloads[{i}].offset"), &p.offset)?;
        in_range(&format!("payloads[{i}].size"), &p.size)?;
    }
    let pp = &spec.params;
    let positive = |at: &str, v: f64| -> Result<()> {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(Error::new(
                file,
                at,
                format!("must be a positive number, got {v}"),
            ))
        }
    };
    positive("params.time_budget_s", pp.time_budget_s)?;
    positive("params.keyframe_spacing_s", pp.keyframe_spacing_s)?;
    if !(pp.friction.is_finite() && (0.0..=10.0).contains(&pp.friction)) {
        return Err(Error::new(
            file,
            "params.friction",
            format!("must be between 0 and 10, got {}", pp.friction),
        ));
    }
    Ok(())
}

/// Builds the model, scene and key poses of `spec`. `read(path)` returns a file's bytes, `path`
/// relative to the scenario file.
pub fn load_scenario(
    spec: &ScenarioSpec,
    read: &dyn Fn(&str) -> Result<Vec<u8>>,
) -> Result<LoadedScenario> {
    let text = |path: &str| -> Result<String> {
        String::from_utf8(read(path)?).map_err(|_| Error::new(path, "", "is not UTF-8 text"))
    };
    let mut character_report = Vec::new();
    let mut skin = Vec::new();
    let (mut model, poses, bvh_reference) = match (&spec.character, &spec.poses) {
        (
            CharacterSpec::RocketboxUrdf { file, body_mass_kg },
            PosesSpec::Rbprm { file: pose_file },
        ) => {
            let mut opts = RocketboxOptions::default();
            opts.body.body_mass = *body_mass_kg;
            let model = build_rocketbox(&text(file)?, file, &opts)?;
            let pf = parse_pose_file(&text(pose_file)?, pose_file)?;
            let mut poses = Vec::with_capacity(pf.poses.len());
            for (i, values) in pf.poses.iter().enumerate() {
                let q = pose_to_q(&model, values, pose_file, i)?;
                let contacts = match pf.contacts.get(i) {
                    Some(records) => records
                        .iter()
                        .zip(Limb::ALL)
                        .map(|(r, limb)| LimbContact {
                            limb,
                            active: Some(r.active),
                            stated: r.active.then_some(r.position),
                        })
                        .collect(),
                    None => vec![],
                };
                poses.push(KeyPose { q, contacts });
            }
            (model, poses, vec![])
        }
        (CharacterSpec::Bvh { file, body_mass_kg }, PosesSpec::BvhFrames { frames }) => {
            let bvh = parse_bvh(&text(file)?, file)?;
            let mut opts = BvhOptions::default();
            opts.body.body_mass = *body_mass_kg;
            let ch = build_from_bvh(&bvh, file, &opts)?;
            character_report = ch.map.report_lines();
            let mut poses = vec![];
            for &f in frames {
                if f >= bvh.frames.len() {
                    return Err(Error::new(
                        file,
                        format!("frame {f}"),
                        format!("the clip has {} frames", bvh.frames.len()),
                    ));
                }
                poses.push(KeyPose {
                    q: bvh_frame_to_q(&ch, &bvh, f)?,
                    contacts: vec![],
                });
            }
            // The captured frames between the first and last key frame, timed from the first.
            let mut reference = vec![];
            if let (Some(&a), Some(&b)) = (frames.first(), frames.last()) {
                for f in a..=b.min(bvh.frames.len() - 1) {
                    reference.push((
                        (f - a) as f64 * bvh.frame_time,
                        bvh_frame_to_q(&ch, &bvh, f)?,
                    ));
                }
            }
            (ch.model, poses, reference)
        }
        (
            CharacterSpec::Gltf {
                file,
                body_mass_kg,
                height_m,
            },
            PosesSpec::Standing { count },
        ) => {
            let mut opts = GltfOptions::default();
            opts.body.body_mass = *body_mass_kg;
            opts.height = *height_m;
            let ch = build_from_gltf(&read(file)?, file, &opts)?;
            character_report = std::iter::once(format!("scale: {}", ch.scale_rule))
                .chain(ch.map.report_lines())
                .collect();
            skin = ch.joints;
            let poses = standing_poses(&ch.model, *count);
            (ch.model, poses, vec![])
        }
        (CharacterSpec::RocketboxUrdf { file, body_mass_kg }, PosesSpec::Standing { count }) => {
            let mut opts = RocketboxOptions::default();
            opts.body.body_mass = *body_mass_kg;
            let model = build_rocketbox(&text(file)?, file, &opts)?;
            let poses = standing_poses(&model, *count);
            (model, poses, vec![])
        }
        (CharacterSpec::Bvh { file, body_mass_kg }, PosesSpec::Standing { count }) => {
            let bvh = parse_bvh(&text(file)?, file)?;
            let mut opts = BvhOptions::default();
            opts.body.body_mass = *body_mass_kg;
            let ch = build_from_bvh(&bvh, file, &opts)?;
            character_report = ch.map.report_lines();
            let poses = standing_poses(&ch.model, *count);
            (ch.model, poses, vec![])
        }
        _ => {
            return Err(Error::new(
                &spec.name,
                "poses",
                "this pose source does not fit this character kind",
            ))
        }
    };
    if poses.len() < 2 {
        return Err(Error::new(
            &spec.name,
            "poses",
            format!("a motion needs at least 2 key poses, got {}", poses.len()),
        ));
    }
    for (i, c) in spec.contact_points.iter().enumerate() {
        let ee = model
            .end_effectors
            .iter_mut()
            .find(|e| e.limb == c.limb)
            .ok_or_else(|| {
                Error::new(
                    &spec.name,
                    format!("contact_points[{i}].limb"),
                    format!("the character has no {}", c.limb.label()),
                )
            })?;
        character_report.push(format!(
            "{}: {} contact points from the scenario instead of the character's {}",
            c.limb.label(),
            c.points.len(),
            ee.contact_points.len()
        ));
        ee.contact_points = c.points.iter().map(|&p| DVec3::from(p)).collect();
    }
    for p in &spec.payloads {
        model = model.with_payload(payload(&model, p, &spec.name)?);
    }
    let mut poses = poses;
    for c in &spec.contacts {
        let n = poses.len();
        let pose = poses.get_mut(c.pose).ok_or_else(|| {
            Error::new(
                &spec.name,
                "contacts",
                format!("pose {} does not exist ({n} poses)", c.pose),
            )
        })?;
        pose.contacts.retain(|l| l.limb != c.limb);
        pose.contacts.push(LimbContact {
            limb: c.limb,
            active: Some(c.active),
            stated: c.position.map(DVec3::from),
        });
    }
    // The key poses' angles as repair will unwrap them, so that no key pose is outside its
    // character's joint ranges (see `joint_limits::widen_to_poses`).
    let mut unwrapped: Vec<Vec<f64>> = Vec::with_capacity(poses.len());
    for p in &poses {
        let mut q = p.q.clone();
        crate::planner::repair::unwrap_angles(&model, &mut q, unwrapped.last().map(|v| &v[..]));
        unwrapped.push(q);
    }
    let refs: Vec<&[f64]> = unwrapped.iter().map(|q| &q[..]).collect();
    let widened = crate::character::joint_limits::widen_to_poses(&mut model, &refs);
    if !widened.is_empty() {
        character_report.push(format!(
            "joint ranges widened to include the key poses ({} joints):",
            widened.len()
        ));
        character_report.extend(widened.into_iter().map(|l| format!("  {l}")));
    }
    let ground = match spec.scene.ground_z {
        Some(z) => Some(z),
        None if spec.scene.ground_under_feet => Some(lowest_foot_point(&model, &poses)),
        None => None,
    };
    let scene = build_scene(&spec.scene, ground, read)?;
    let n = poses.len();
    // Frames of a clip keep the clip's own timing between them, scaled to the duration; other
    // poses share it evenly.
    let durations = match &spec.poses {
        PosesSpec::BvhFrames { frames } if n > 1 => {
            let span = (frames[n - 1] - frames[0]) as f64;
            (frames.windows(2))
                .map(|w| spec.duration_s * (w[1] - w[0]) as f64 / span)
                .collect()
        }
        _ => vec![spec.duration_s / (n - 1) as f64; n - 1],
    };
    // A BVH reference is timed by the clip; rescale to the scenario's duration.
    let reference_motion = match bvh_reference.last() {
        Some((t_end, _)) if *t_end > 0.0 => {
            let s = spec.duration_s / t_end;
            bvh_reference.into_iter().map(|(t, q)| (t * s, q)).collect()
        }
        _ => vec![],
    };
    Ok(LoadedScenario {
        spec: spec.clone(),
        model,
        scene: std::sync::Arc::new(scene),
        poses,
        durations,
        reference_motion,
        character_report,
        skin,
    })
}

/// `count` rest poses (every joint at 0 but the floating base's height) with both feet stated in
/// contact. The base height keeps the model's own placement.
fn standing_poses(model: &Model, count: usize) -> Vec<KeyPose> {
    let q = vec![0.0; model.nv()];
    let feet = [Limb::LeftFoot, Limb::RightFoot]
        .into_iter()
        .filter(|l| model.end_effector(*l).is_some())
        .map(|limb| LimbContact {
            limb,
            active: Some(true),
            stated: None,
        })
        .collect::<Vec<_>>();
    (0..count)
        .map(|_| KeyPose {
            q: q.clone(),
            contacts: feet.clone(),
        })
        .collect()
}

/// Height (m) of the lowest foot contact point over the key poses (0 without feet).
fn lowest_foot_point(model: &Model, poses: &[KeyPose]) -> f64 {
    let mut data = crate::data::Data::new(model);
    let mut low = f64::INFINITY;
    for p in poses.iter().filter(|p| p.q.len() == model.nv()) {
        crate::algorithm::forward_kinematics(model, &mut data, &p.q);
        for ee in model
            .end_effectors
            .iter()
            .filter(|e| matches!(e.limb, Limb::LeftFoot | Limb::RightFoot))
        {
            let t = crate::algorithm::frame_placement(model, &data, ee.frame);
            for cp in &ee.contact_points {
                low = low.min(t.transform_point3(*cp).z);
            }
        }
    }
    if low.is_finite() {
        low
    } else {
        0.0
    }
}

fn build_scene(
    spec: &SceneSpec,
    ground_z: Option<f64>,
    read: &dyn Fn(&str) -> Result<Vec<u8>>,
) -> Result<Scene> {
    let mut sb = SceneBuilder::new();
    let limits = ReadLimits::default();
    let mut names = vec![];
    let mut add = |sb: &mut SceneBuilder, parts: &[MeshPart], transform: &DAffine3| {
        for part in parts {
            names.push(part.name.clone());
            if spec.ground_parts.contains(&part.name) {
                sb.add_ground_mesh(part, transform)?;
            } else {
                sb.add_parts(std::slice::from_ref(part), transform)?;
            }
        }
        Ok::<_, Error>(())
    };
    for m in &spec.meshes {
        let bytes = read(&m.file)?;
        let transform = match &m.transform {
            None => DAffine3::IDENTITY,
            Some(t) => {
                let name = t.strip_prefix("itomp:").ok_or_else(|| {
                    Error::new(&m.file, "transform", format!("unknown transform \"{t}\""))
                })?;
                itomp_scene_transform(name).ok_or_else(|| {
                    Error::new(
                        &m.file,
                        "transform",
                        format!("no measured ITOMP transform for \"{name}\""),
                    )
                })?
            }
        };
        let lower = m.file.to_ascii_lowercase();
        if lower.ends_with(".dae") {
            let text = String::from_utf8(bytes)
                .map_err(|_| Error::new(&m.file, "", "is not UTF-8 text"))?;
            let dae = read_collada(&text, &m.file, &limits)?;
            add(&mut sb, &dae.parts, &transform)?;
        } else if lower.ends_with(".stl") {
            let part = read_stl(&bytes, &m.file, &limits)?;
            add(&mut sb, &[part], &transform)?;
        } else if lower.ends_with(".glb") || lower.ends_with(".gltf") {
            let parts = read_gltf_scene(&bytes, &m.file, &limits)?;
            add(&mut sb, &parts, &transform)?;
        } else {
            return Err(Error::new(
                &m.file,
                "",
                "scene meshes must be .dae, .stl, .glb or .gltf",
            ));
        }
    }
    if let Some(missing) = spec.ground_parts.iter().find(|g| !names.contains(g)) {
        return Err(Error::new(
            "scene",
            "ground_parts",
            format!("no mesh part is named \"{missing}\"; the meshes hold {names:?}"),
        ));
    }
    if let Some(z) = ground_z {
        sb.add_ground_plane(z)?;
    }
    for b in &spec.boxes {
        sb.add_box(
            &b.name,
            DAffine3::from_translation(DVec3::from(b.center)),
            DVec3::from(b.half_extents),
        )?;
    }
    sb.build()
}

fn payload(model: &Model, p: &PayloadSpec, source: &str) -> Result<Payload> {
    let loc = format!("payload \"{}\"", p.name);
    if !(p.mass_kg > 0.0 && p.mass_kg.is_finite()) {
        return Err(Error::new(
            source,
            loc,
            format!("mass must be positive, got {}", p.mass_kg),
        ));
    }
    if p.size.iter().any(|s| !(*s > 0.0 && s.is_finite())) {
        return Err(Error::new(source, loc, "box size must be positive"));
    }
    let ee = model
        .end_effector(p.limb)
        .ok_or_else(|| Error::new(source, &loc, format!("the character has no {:?}", p.limb)))?;
    let frame = &model.frames[ee.frame];
    let n = ee.contact_points.len().max(1) as f64;
    let centre = ee.contact_points.iter().copied().sum::<DVec3>() / n;
    let local = frame
        .placement
        .transform_point3(centre + DVec3::from(p.offset));
    let [x, y, z] = p.size;
    let m = p.mass_kg;
    let box_inertia =
        DMat3::from_diagonal(DVec3::new(y * y + z * z, x * x + z * z, x * x + y * y) * (m / 12.0));
    let r = frame.placement.matrix3;
    let inertia = Inertia {
        mass: m,
        com: local,
        inertia: r * box_inertia * r.transpose(),
    };
    let half = DVec3::from(p.size) * 0.5;
    // A capsule along the box's longest axis, as wide as its second-longest half extent.
    let axis = if x >= y && x >= z {
        DVec3::X
    } else if y >= z {
        DVec3::Y
    } else {
        DVec3::Z
    };
    let long = half.dot(axis);
    let radius = {
        let mut e = [half.x, half.y, half.z];
        e.sort_by(f64::total_cmp);
        e[1]
    };
    let seg = (long - radius).max(0.0);
    let capsule = Capsule {
        name: p.name.clone(),
        joint: frame.joint,
        a: frame
            .placement
            .transform_point3(centre + DVec3::from(p.offset) - axis * seg),
        b: frame
            .placement
            .transform_point3(centre + DVec3::from(p.offset) + axis * seg),
        radius,
    };
    Ok(Payload {
        name: p.name.clone(),
        joint: frame.joint,
        inertia,
        capsule: Some(capsule),
    })
}
