//! Editing a key pose: dragging an end-effector with the other contacts held, and the static
//! balance verdict of the pose (what the app shows live while the user drags).

mod common;

use common::load;
use glam::DVec3;
use poise_core::algorithm::{forward_kinematics, frame_placement};
use poise_core::data::Data;
use poise_core::model::{Limb, Model};
use poise_core::planner::pose_drag::{
    drag_end_effector, drag_holding, handle_position, DragHandle,
};
use poise_core::planner::repair::{repair, RepairSettings};
use poise_core::planner::static_balance::{static_balance, Verdict};
use poise_core::scenario::LoadedScenario;

/// The walk's first key pose after repair (both feet flat on the floor) and its active limbs.
fn standing() -> (LoadedScenario, Vec<f64>, Vec<Limb>) {
    let sc = load("walk");
    let (poses, _) = repair(
        &sc.model,
        &sc.scene,
        &sc.poses[..1],
        &RepairSettings::default(),
    )
    .unwrap();
    let active: Vec<Limb> = poses[0].contacts.iter().map(|c| c.limb).collect();
    (sc, poses[0].q.clone(), active)
}

fn patch(model: &Model, q: &[f64], limb: Limb) -> Vec<DVec3> {
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, q);
    let e = model.end_effectors.iter().find(|e| e.limb == limb).unwrap();
    let t = frame_placement(model, &data, e.frame);
    e.contact_points
        .iter()
        .map(|p| t.transform_point3(*p))
        .collect()
}

fn centre(points: &[DVec3]) -> DVec3 {
    points.iter().sum::<DVec3>() / points.len() as f64
}

#[test]
fn standing_on_both_feet_is_balanced_and_the_feet_carry_the_weight() {
    let (sc, q, active) = standing();
    assert_eq!(active.len(), 2, "{active:?}");
    let b = static_balance(&sc.model, &q, &active, &[], 0.8, 0.01).unwrap();
    assert!(b.balanced, "{b:?}");
    assert_eq!(b.verdict, Verdict::Balanced);
    assert!(b.com_margin_m.unwrap() > 0.0, "{b:?}");
    let fz: f64 = b.points.iter().map(|p| p.force.z).sum();
    assert!(
        (fz - b.weight_n).abs() < 0.01 * b.weight_n,
        "{fz} of {}",
        b.weight_n
    );
    for p in &b.points {
        let n = p.force.dot(p.normal);
        assert!(n >= -1e-9, "pulls: {p:?}");
        assert!(
            (p.force - p.normal * n).length() <= 0.8 * n + 1e-6,
            "leaves its cone: {p:?}"
        );
    }
    assert!(b.support_polygon.len() >= 3);
}

#[test]
fn the_verdict_names_why_a_pose_is_not_balanced() {
    let (sc, q, _) = standing();
    let none = static_balance(&sc.model, &q, &[], &[], 0.8, 0.01).unwrap();
    assert_eq!(none.verdict, Verdict::NoContact);
    assert!(!none.balanced);

    // On one foot of a two-footed stance, the centre of mass hangs between the feet.
    let one = static_balance(&sc.model, &q, &[Limb::LeftFoot], &[], 0.8, 0.01).unwrap();
    let other = static_balance(&sc.model, &q, &[Limb::RightFoot], &[], 0.8, 0.01).unwrap();
    let outside: Vec<_> = [&one, &other].into_iter().filter(|b| !b.balanced).collect();
    assert!(!outside.is_empty(), "{one:?} {other:?}");
    for b in outside {
        assert_eq!(b.verdict, Verdict::ComOutsideSupport, "{b:?}");
        assert!(b.com_margin_m.unwrap() < 0.0);
        assert!(
            b.explanation.contains("outside the support polygon"),
            "{}",
            b.explanation
        );
    }

    // Bad input is an error naming what is wrong.
    let mut bad = q.clone();
    bad[3] = f64::NAN;
    let e = static_balance(&sc.model, &bad, &[Limb::LeftFoot], &[], 0.8, 0.01).unwrap_err();
    assert!(e.to_string().contains("finite"), "{e}");
}

#[test]
fn dragging_a_foot_along_the_floor_keeps_the_other_foot_and_snaps_to_the_floor() {
    let (sc, q, active) = standing();
    let before_right = patch(&sc.model, &q, Limb::RightFoot);
    let before_left = centre(&patch(&sc.model, &q, Limb::LeftFoot));
    // Forward and a little up: the patch must come back down onto the floor.
    let target = before_left + DVec3::new(0.10, 0.0, 0.03);
    let s = RepairSettings::default();
    let r = drag_end_effector(
        &sc.model,
        &sc.scene,
        &q,
        Limb::LeftFoot,
        target,
        &active,
        &s,
    )
    .unwrap();
    assert!(r.reached, "{r:?}");
    let snapped = r.snapped_to.expect("snaps onto the floor");
    assert!(
        (snapped.z - before_left.z).abs() < 2e-3,
        "{snapped} vs {before_left}"
    );
    let after_left = patch(&sc.model, &r.q, Limb::LeftFoot);
    assert!((centre(&after_left) - snapped).length() < 1e-3);
    // Flat on the floor: every point at floor height.
    for p in &after_left {
        assert!((p.z - snapped.z).abs() < 1e-3, "{p}");
    }
    for (a, b) in patch(&sc.model, &r.q, Limb::RightFoot)
        .iter()
        .zip(&before_right)
    {
        assert!(
            (*a - *b).length() < 1e-3,
            "held foot moved {}",
            (*a - *b).length()
        );
    }
}

#[test]
fn dragging_a_free_hand_reaches_the_target_with_the_feet_held() {
    let (sc, q, active) = standing();
    let hand = centre(&patch(&sc.model, &q, Limb::RightHand));
    let target = hand + DVec3::new(0.15, -0.05, 0.2);
    let s = RepairSettings::default();
    let r = drag_end_effector(
        &sc.model,
        &sc.scene,
        &q,
        Limb::RightHand,
        target,
        &active,
        &s,
    )
    .unwrap();
    assert!(r.reached, "{r:?}");
    assert!(r.snapped_to.is_none());
    let at = handle_position(&sc.model, &r.q, DragHandle::Limb(Limb::RightHand)).unwrap();
    assert!(
        (at - r.patch_centre).length() < 1e-12,
        "{at} vs {}",
        r.patch_centre
    );
    assert!(handle_position(&sc.model, &r.q[1..], DragHandle::Body).is_none());
    assert!(
        (r.patch_centre - target).length() < 1e-3,
        "{} vs {target}",
        r.patch_centre
    );
    let feet =
        |q: &[f64]| [Limb::LeftFoot, Limb::RightFoot].map(|l| centre(&patch(&sc.model, q, l)));
    for (a, b) in feet(&r.q).iter().zip(feet(&q)) {
        assert!((*a - b).length() < 1e-3);
    }
    // Out of reach: reported as not reached, never a panic; the feet stay on the floor where
    // they were (they come first) and the hand goes as far towards the target as they allow.
    for far in [
        hand + DVec3::new(3.0, 0.0, 0.0),
        hand + DVec3::new(3.0, 0.0, 2.0),
    ] {
        let r =
            drag_end_effector(&sc.model, &sc.scene, &q, Limb::RightHand, far, &active, &s).unwrap();
        assert!(!r.reached && r.max_point_error_m > 0.5, "{r:?}");
        for (a, b) in [Limb::LeftFoot, Limb::RightFoot].iter().flat_map(|&l| {
            patch(&sc.model, &r.q, l)
                .into_iter()
                .zip(patch(&sc.model, &q, l))
        }) {
            assert!((a - b).length() < 1e-3, "a held foot moved: {a} vs {b}");
        }
        let gained = (hand - far).length() - (r.patch_centre - far).length();
        assert!(gained > 0.3, "the hand came {gained} m nearer {far}");
    }
    let nan = DVec3::new(f64::NAN, 0.0, 0.0);
    assert!(
        drag_end_effector(&sc.model, &sc.scene, &q, Limb::RightHand, nan, &active, &s).is_err()
    );
}

#[test]
fn a_drag_in_steps_holds_the_feet_where_the_drag_began() {
    let (sc, q, active) = standing();
    let s = RepairSettings::default();
    let feet =
        |q: &[f64]| [Limb::LeftFoot, Limb::RightFoot].map(|l| centre(&patch(&sc.model, q, l)));
    // A step that left the body 4 mm off (as a solve within `contact_tolerance` may, once per
    // step): the next step, held where the drag began, puts the feet back there.
    let mut slid = q.clone();
    slid[0] += 0.004;
    let hand = centre(&patch(&sc.model, &q, Limb::RightHand));
    let target = hand + DVec3::new(0.05, 0.0, 0.05);
    let handle = DragHandle::Limb(Limb::RightHand);
    let r = drag_holding(&sc.model, &sc.scene, &slid, &q, handle, target, &active, &s).unwrap();
    assert!(r.reached, "{r:?}");
    for (a, b) in feet(&r.q).iter().zip(feet(&q)) {
        assert!((*a - b).length() < 1e-3, "{a} vs {b}");
    }
    // Held where the step starts (as `drag` does), they stay slid.
    let from_slid = drag_end_effector(
        &sc.model,
        &sc.scene,
        &slid,
        Limb::RightHand,
        target,
        &active,
        &s,
    )
    .unwrap();
    for (a, b) in feet(&from_slid.q).iter().zip(feet(&q)) {
        assert!((*a - b).length() > 3e-3, "{a} vs {b}");
    }
    let short = [0.0; 3];
    assert!(drag_holding(&sc.model, &sc.scene, &q, &short, handle, target, &active, &s).is_err());
}

#[test]
fn dragging_the_body_over_the_standing_foot_balances_it_with_the_foot_held() {
    use poise_core::planner::pose_drag::{drag, DragHandle};
    let (sc, q, _) = standing();
    let stance = [Limb::LeftFoot];
    let before = static_balance(&sc.model, &q, &stance, &[], 0.8, 0.01).unwrap();
    let foot = centre(&patch(&sc.model, &q, Limb::LeftFoot));
    let s = RepairSettings::default();
    // Aim the hips over the foot (at their own height); the centre of mass follows.
    let mut data = Data::new(&sc.model);
    forward_kinematics(&sc.model, &mut data, &q);
    let root = data.omi[5].translation;
    let shift = DVec3::new(foot.x - before.com.x, foot.y - before.com.y, 0.0);
    let r = drag(
        &sc.model,
        &sc.scene,
        &q,
        DragHandle::Body,
        root + shift,
        &stance,
        &s,
    )
    .unwrap();
    assert!(r.reached, "{r:?}");
    assert!((r.patch_centre - (root + shift)).length() < 1e-3);
    let after = static_balance(&sc.model, &r.q, &stance, &[], 0.8, 0.01).unwrap();
    assert!(
        !before.balanced && after.balanced,
        "{:?} -> {:?}",
        before.com_margin_m,
        after.com_margin_m
    );
    for (a, b) in
        patch(&sc.model, &r.q, Limb::LeftFoot)
            .iter()
            .zip(patch(&sc.model, &q, Limb::LeftFoot))
    {
        assert!((*a - b).length() < 1e-3, "the standing foot moved");
    }
    // The hips a metre up: out of reach with the feet down; they stay down, the hips rise as
    // far as the legs allow.
    let both = [Limb::LeftFoot, Limb::RightFoot];
    let up = root + DVec3::new(0.0, 0.0, 1.0);
    let r = drag(&sc.model, &sc.scene, &q, DragHandle::Body, up, &both, &s).unwrap();
    assert!(!r.reached, "{r:?}");
    for (a, b) in both.iter().flat_map(|&l| {
        patch(&sc.model, &r.q, l)
            .into_iter()
            .zip(patch(&sc.model, &q, l))
    }) {
        assert!((a - b).length() < 1e-3, "a held foot moved: {a} vs {b}");
    }
    let rose = r.patch_centre.z - root.z;
    assert!(rose > 0.0 && rose < 0.3, "the hips rose {rose} m");
}

#[test]
fn the_climbing_key_poses_need_hands_that_grip() {
    // The RB-PRM climb puts the hands on the holds' faces: pushing hands cannot hold poses 13-16
    // and 18 (the body hangs off the wall: a force would leave its cone, or pull, or the centre
    // of mass hangs outside the supports; at 17 both feet stand on top of holds and carry it),
    // hands that close around the holds hold every pose.
    let sc = load("climb");
    let grips = &sc.spec.params.grip_limbs;
    assert_eq!(
        grips,
        &[Limb::LeftHand, Limb::RightHand],
        "the scenario's hands grip"
    );
    let (poses, _) = repair(&sc.model, &sc.scene, &sc.poses, &sc.spec.params.repair).unwrap();
    let mut pushing_fails = vec![];
    for (i, p) in poses.iter().enumerate() {
        let active: Vec<Limb> = p.contacts.iter().map(|c| c.limb).collect();
        let grip = static_balance(&sc.model, &p.q, &active, grips, 0.8, 0.01).unwrap();
        assert!(grip.balanced, "pose {i}: {:?}", grip.verdict);
        let push = static_balance(&sc.model, &p.q, &active, &[], 0.8, 0.01).unwrap();
        if !push.balanced {
            pushing_fails.push(i);
        }
    }
    assert!(
        [13, 14, 15, 16, 18]
            .iter()
            .all(|i| pushing_fails.contains(i)),
        "pushing hands fail at {pushing_fails:?}"
    );
}
