//! Small models for tests and benchmarks: a pendulum, a free rigid body, and a random branched
//! humanoid-like tree. Deterministic for a given seed.

use crate::model::{
    EndEffector, Frame, Inertia, Joint, JointKind, JointLimits, Limb, Model, Provenance, RootInfo,
};
use crate::rng::SplitMix64;
use glam::{DAffine3, DMat3, DQuat, DVec3};

const G: DVec3 = DVec3::new(0.0, 0.0, -9.81);

fn joint(
    name: &str,
    parent: Option<usize>,
    placement: DAffine3,
    kind: JointKind,
    axis: DVec3,
    body: Inertia,
) -> Joint {
    Joint {
        name: name.to_string(),
        parent,
        placement,
        kind,
        axis,
        limits: JointLimits {
            lower: -3.0,
            upper: 3.0,
            velocity: 10.0,
            effort: 500.0,
        },
        body,
        actuated: true,
    }
}

fn empty_model(name: &str, joints: Vec<Joint>, root: RootInfo) -> Model {
    Model {
        name: name.to_string(),
        joints,
        frames: Vec::new(),
        end_effectors: Vec::new(),
        capsules: Vec::new(),
        self_collision_exclusions: Vec::new(),
        payloads: Vec::new(),
        root,
        gravity: G,
        provenance: Provenance {
            source: "poise-core test_models".to_string(),
            notes: Vec::new(),
        },
    }
}

/// Pushes the six floating-base joints (prismatic x, y, z, then revolute z, y, x); the last one
/// carries `pelvis`. Returns the root info.
fn floating_base(joints: &mut Vec<Joint>, pelvis: Inertia) -> RootInfo {
    let axes = [DVec3::X, DVec3::Y, DVec3::Z, DVec3::Z, DVec3::Y, DVec3::X];
    let names = [
        "root_x", "root_y", "root_z", "root_rz", "root_ry", "root_rx",
    ];
    for (i, (axis, name)) in axes.iter().zip(names).enumerate() {
        let kind = if i < 3 {
            JointKind::Prismatic
        } else {
            JointKind::Revolute
        };
        let body = if i == 5 { pelvis } else { Inertia::ZERO };
        let mut j = joint(
            name,
            i.checked_sub(1),
            DAffine3::IDENTITY,
            kind,
            *axis,
            body,
        );
        j.limits = JointLimits::UNBOUNDED;
        j.actuated = false;
        joints.push(j);
    }
    RootInfo {
        translation: [0, 1, 2],
        rotation: [3, 4, 5],
        root_link: 5,
    }
}

/// A simple pendulum: one revolute joint about world y at the origin, attached to the world,
/// carrying a point mass `mass` (kg) at (0, 0, −`length`) m (hanging down at q = 0). The torque
/// needed to hold it at angle θ is m g l sin θ.
pub fn pendulum(mass: f64, length: f64) -> Model {
    let body = Inertia {
        mass,
        com: DVec3::new(0.0, 0.0, -length),
        inertia: DMat3::ZERO,
    };
    let j = joint(
        "hinge",
        None,
        DAffine3::IDENTITY,
        JointKind::Revolute,
        DVec3::Y,
        body,
    );
    empty_model(
        "pendulum",
        vec![j],
        RootInfo {
            translation: [0; 3],
            rotation: [0; 3],
            root_link: 0,
        },
    )
}

/// A single free rigid body on the six-joint floating base: random mass (1–10 kg), centre of mass
/// offset from the joint origin and rotational inertia, seeded.
pub fn free_body(seed: u64) -> Model {
    let mut rng = SplitMix64::new(seed);
    let mass = rng.range(1.0, 10.0);
    let body = Inertia {
        mass,
        com: rng.vec3(0.3),
        inertia: rng.inertia_matrix(mass, 0.5),
    };
    let mut joints = Vec::new();
    let root = floating_base(&mut joints, body);
    empty_model("free_body", joints, root)
}

/// A random humanoid-like tree: the floating base (6 joints) and 30 joints with random unit
/// axes (all revolute except the prismatic `neck_1`, which exercises a sliding joint below
/// rotating bodies), random placement rotations, plausible segment offsets with noise, and random
/// inertias (two intermediate joints are massless). Legs (hip ×3, knee, ankle ×2), spine ×3,
/// neck ×2, head, arms (shoulder ×3, elbow, wrist ×2). Frames: one per joint
/// ("<joint>_link") plus "left_foot" and "right_foot" sole frames, which are the patch frames of
/// two foot end-effectors with four contact points each. nv = 36.
pub fn random_humanoid(seed: u64) -> Model {
    let mut rng = SplitMix64::new(seed);
    let body = |rng: &mut SplitMix64, size: f64| {
        let mass = rng.range(0.5, 8.0);
        Inertia {
            mass,
            com: rng.vec3(size),
            inertia: rng.inertia_matrix(mass, 2.0 * size),
        }
    };
    let pelvis = body(&mut rng, 0.1);
    let mut joints = Vec::new();
    let root = floating_base(&mut joints, pelvis);
    let chain = |joints: &mut Vec<Joint>,
                 rng: &mut SplitMix64,
                 parent: usize,
                 prefix: &str,
                 offsets: &[DVec3]| {
        let mut p = parent;
        let mut ids = Vec::new();
        for (n, off) in offsets.iter().enumerate() {
            let rot = DQuat::from_scaled_axis(rng.vec3(0.6));
            let placement = DAffine3::from_rotation_translation(rot, *off + rng.vec3(0.03));
            let b = if (n == 0 && prefix.ends_with("hip"))
                || (n == 1 && prefix.ends_with("shoulder"))
            {
                Inertia::ZERO
            } else {
                body(rng, 0.1)
            };
            let name = format!("{prefix}_{n}");
            let kind = if name == "neck_1" {
                JointKind::Prismatic
            } else {
                JointKind::Revolute
            };
            joints.push(joint(&name, Some(p), placement, kind, rng.unit_vec3(), b));
            p = joints.len() - 1;
            ids.push(p);
        }
        ids
    };
    let z = DVec3::ZERO;
    let leg = |side: f64| {
        [
            DVec3::new(0.0, 0.1 * side, -0.1),
            z,
            z,
            DVec3::new(0.0, 0.0, -0.42),
            DVec3::new(0.0, 0.0, -0.4),
            z,
        ]
    };
    let left_leg = chain(&mut joints, &mut rng, 5, "left_hip", &leg(1.0));
    let right_leg = chain(&mut joints, &mut rng, 5, "right_hip", &leg(-1.0));
    let spine = chain(
        &mut joints,
        &mut rng,
        5,
        "spine",
        &[
            DVec3::new(0.0, 0.0, 0.1),
            DVec3::new(0.0, 0.0, 0.15),
            DVec3::new(0.0, 0.0, 0.15),
        ],
    );
    let top = spine[2];
    chain(
        &mut joints,
        &mut rng,
        top,
        "neck",
        &[DVec3::new(0.0, 0.0, 0.2), z, DVec3::new(0.0, 0.0, 0.1)],
    );
    let arm = |side: f64| {
        [
            DVec3::new(0.0, 0.18 * side, 0.15),
            z,
            z,
            DVec3::new(0.0, 0.0, -0.3),
            DVec3::new(0.0, 0.0, -0.27),
            z,
        ]
    };
    chain(&mut joints, &mut rng, top, "left_shoulder", &arm(1.0));
    chain(&mut joints, &mut rng, top, "right_shoulder", &arm(-1.0));

    let mut model = empty_model("random_humanoid", joints, root);
    for (i, j) in model.joints.iter().enumerate() {
        let placement = DAffine3::from_rotation_translation(rng.rotation(), rng.vec3(0.1));
        model.frames.push(Frame {
            name: format!("{}_link", j.name),
            joint: i,
            placement,
        });
    }
    for (limb, name, leg) in [
        (Limb::LeftFoot, "left_foot", &left_leg),
        (Limb::RightFoot, "right_foot", &right_leg),
    ] {
        let ankle = leg[leg.len() - 1];
        let placement = DAffine3::from_rotation_translation(
            DQuat::from_scaled_axis(rng.vec3(0.2)),
            DVec3::new(0.05, 0.0, -0.08),
        );
        model.frames.push(Frame {
            name: name.to_string(),
            joint: ankle,
            placement,
        });
        let contact_points = vec![
            DVec3::new(0.12, 0.05, 0.0),
            DVec3::new(0.12, -0.05, 0.0),
            DVec3::new(-0.08, 0.05, 0.0),
            DVec3::new(-0.08, -0.05, 0.0),
        ];
        model.end_effectors.push(EndEffector {
            name: name.to_string(),
            limb,
            frame: model.frames.len() - 1,
            contact_points,
            normal: DVec3::NEG_Z,
            chain: leg.clone(),
        });
    }
    model
}

/// `model` with one collision capsule on every body that has mass (outside the floating base):
/// from the joint origin 0.25 m down its local −z, radius 0.05 m. For collision tests.
pub fn with_body_capsules(mut model: Model) -> Model {
    model.capsules = (6..model.nv())
        .filter(|&j| model.joints[j].body.mass > 0.0)
        .map(|j| crate::model::Capsule {
            name: model.joints[j].name.clone(),
            joint: j,
            a: DVec3::ZERO,
            b: DVec3::new(0.0, 0.0, -0.25),
            radius: 0.05,
        })
        .collect();
    model
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn humanoid_is_topological_and_deterministic() {
        let m = random_humanoid(7);
        assert_eq!(m.nv(), 36);
        for (i, j) in m.joints.iter().enumerate() {
            assert!(j.parent.is_none_or(|p| p < i));
            assert!((j.axis.length() - 1.0).abs() < 1e-12);
        }
        assert_eq!(
            m.joints.iter().filter(|j| j.body.mass == 0.0).count(),
            5 + 4
        );
        let m2 = random_humanoid(7);
        assert_eq!(m.joints[20].placement, m2.joints[20].placement);
        assert_ne!(
            random_humanoid(8).joints[20].placement,
            m.joints[20].placement
        );
    }
}
