//! URDF export of any [`Model`].
//!
//! Layout: a root link `world`; for every model joint `J` a link `J_link` (the body `J` moves)
//! and a URDF joint named `J` from its parent's link (or `world`) with `<origin>` = the joint
//! placement (xyz, and rpy = roll, pitch, yaw with R = Rz·Ry·Rx), `<axis>`, and `<limit>`.
//! The floating base is written as the model stores it, a chain of 3 prismatic and 3 revolute
//! joints: Pinocchio's `buildModelFromUrdf` (without a root joint argument) and the ROS tools
//! (robot_state_publisher, MoveIt, RViz) then load the same configuration vector as Poise, while
//! a URDF `floating` joint is ignored by robot_state_publisher and KDL and is not a single-dof
//! joint. Joints with infinite position limits are written `continuous` (revolute) or as
//! prismatic with ±1e6 m; infinite velocity/effort (the unactuated base) are written as 0, which
//! ROS reads as "no limit given".
//!
//! Inertials: each body's mass (payloads are already merged into the bodies), centre of mass
//! (`<origin xyz>`) and inertia about it in the link axes; massless bodies get no `<inertial>`.
//! One fixed link per end-effector contact point, named after it (`left_foot_cp_1`), plus one per
//! patch frame (`left_foot_patch`). Each collision capsule becomes three `<collision>` elements of
//! its body's link: a cylinder between the end points and a sphere at each end, same radius.

use std::fmt::Write;

use glam::{DAffine3, DQuat, DVec3};

use super::urdf::mat_to_rpy;
use crate::model::{JointKind, Model};

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn v3(v: DVec3) -> String {
    format!("{:?} {:?} {:?}", v.x, v.y, v.z)
}

fn origin(p: &DAffine3) -> String {
    format!(
        "<origin xyz=\"{}\" rpy=\"{}\"/>",
        v3(p.translation),
        v3(mat_to_rpy(p.matrix3))
    )
}

fn link_of(model: &Model, j: Option<usize>) -> String {
    match j {
        Some(j) => format!("{}_link", model.joints[j].name),
        None => "world".to_string(),
    }
}

/// The URDF text of `model` (see the module documentation for the layout).
pub fn export_urdf(model: &Model) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "<?xml version=\"1.0\"?>\n<!-- Exported by poise-core from {} -->\n<robot name=\"{}\">",
        esc(&model.provenance.source),
        esc(&model.name)
    );
    let _ = writeln!(out, "  <link name=\"world\"/>");
    for (j, joint) in model.joints.iter().enumerate() {
        let _ = writeln!(out, "  <link name=\"{}\">", esc(&link_of(model, Some(j))));
        let b = &joint.body;
        if b.mass > 0.0 {
            let i = b.inertia;
            let _ = writeln!(
                out,
                "    <inertial><origin xyz=\"{}\" rpy=\"0 0 0\"/><mass value=\"{:?}\"/><inertia ixx=\"{:?}\" ixy=\"{:?}\" ixz=\"{:?}\" iyy=\"{:?}\" iyz=\"{:?}\" izz=\"{:?}\"/></inertial>",
                v3(b.com),
                b.mass,
                i.x_axis.x,
                i.y_axis.x,
                i.z_axis.x,
                i.y_axis.y,
                i.z_axis.y,
                i.z_axis.z
            );
        }
        for c in model.capsules.iter().filter(|c| c.joint == j) {
            let d = c.b - c.a;
            let len = d.length();
            let rot = if len > 1e-12 {
                DQuat::from_rotation_arc(DVec3::Z, d / len)
            } else {
                DQuat::IDENTITY
            };
            let mid = DAffine3::from_rotation_translation(rot, (c.a + c.b) * 0.5);
            let _ = writeln!(out, "    <collision name=\"{}_cylinder\">{}<geometry><cylinder radius=\"{:?}\" length=\"{:?}\"/></geometry></collision>", esc(&c.name), origin(&mid), c.radius, len);
            for (k, p) in [c.a, c.b].iter().enumerate() {
                let _ = writeln!(
                    out,
                    "    <collision name=\"{}_sphere_{}\">{}<geometry><sphere radius=\"{:?}\"/></geometry></collision>",
                    esc(&c.name),
                    if k == 0 { "a" } else { "b" },
                    origin(&DAffine3::from_translation(*p)),
                    c.radius
                );
            }
        }
        let _ = writeln!(out, "  </link>");
        let ty = match (
            joint.kind,
            joint.limits.lower.is_finite() && joint.limits.upper.is_finite(),
        ) {
            (JointKind::Prismatic, _) => "prismatic",
            (JointKind::Revolute, true) => "revolute",
            (JointKind::Revolute, false) => "continuous",
        };
        let fin = |v: f64, big: f64| if v.is_finite() { v } else { big };
        let (lo, hi) = (fin(joint.limits.lower, -1e6), fin(joint.limits.upper, 1e6));
        let eff = if joint.limits.effort.is_finite() {
            joint.limits.effort
        } else {
            0.0
        };
        let vel = if joint.limits.velocity.is_finite() {
            joint.limits.velocity
        } else {
            0.0
        };
        let _ = writeln!(
            out,
            "  <joint name=\"{}\" type=\"{ty}\">\n    <parent link=\"{}\"/>\n    <child link=\"{}\"/>\n    {}\n    <axis xyz=\"{}\"/>\n    <limit lower=\"{lo:?}\" upper=\"{hi:?}\" effort=\"{eff:?}\" velocity=\"{vel:?}\"/>\n  </joint>",
            esc(&joint.name),
            esc(&link_of(model, joint.parent)),
            esc(&link_of(model, Some(j))),
            origin(&joint.placement),
            v3(joint.axis)
        );
    }
    for ee in &model.end_effectors {
        let Some(f) = model.frames.get(ee.frame) else {
            continue;
        };
        let parent = link_of(model, Some(f.joint));
        let mut fixed = |name: String, pose: DAffine3| {
            let _ = writeln!(
                out,
                "  <link name=\"{n}\"/>\n  <joint name=\"{n}_joint\" type=\"fixed\"><parent link=\"{}\"/><child link=\"{n}\"/>{}</joint>",
                esc(&parent),
                origin(&pose),
                n = esc(&name)
            );
        };
        fixed(format!("{}_patch", ee.name), f.placement);
        for (k, p) in ee.contact_points.iter().enumerate() {
            fixed(
                format!("{}_cp_{}", ee.name, k + 1),
                f.placement * DAffine3::from_translation(*p),
            );
        }
    }
    out.push_str("</robot>\n");
    out
}
