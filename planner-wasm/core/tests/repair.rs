//! Input repair on the real ITOMP key poses (climb, dodge, truck) with the Rocketbox character.
//! Run with `--nocapture` to print the per-pose repair table (stated → surface distance, patch
//! distance before and after repair) that BENCHMARKS.md quotes.

use glam::DVec3;
use poise_core::algorithm::{forward_kinematics, frame_placement};
use poise_core::character::rocketbox::{build_rocketbox, pose_to_q, RocketboxOptions};
use poise_core::collision::point_query::nearest_surface_point;
use poise_core::collision::{CapsuleSceneQuery, WorldCapsule};
use poise_core::data::Data;
use poise_core::io::collada::read_collada;
use poise_core::io::mesh::ReadLimits;
use poise_core::io::rbprm::parse_pose_file;
use poise_core::model::{Limb, Model};
use poise_core::planner::problem::{KeyPose, LimbContact, PoseRepair, RepairedPose};
use poise_core::planner::repair::{limb_tag, repair, RepairSettings, MAX_CLEARANCE_SHIFT};
use poise_core::scene::{itomp_scene_transform, Scene};
use std::sync::OnceLock;

const URDF: &str = include_str!("fixtures/itomp/rocketbox_male.urdf");

struct Scenario {
    name: &'static str,
    model: Model,
    scene: Scene,
    poses: Vec<KeyPose>,
    repaired: Vec<RepairedPose>,
    reports: Vec<PoseRepair>,
}

fn load(name: &'static str, poses_text: &str, scene_name: &str, scene_text: &str) -> Scenario {
    let model = build_rocketbox(URDF, "rocketbox_male.urdf", &RocketboxOptions::default()).unwrap();
    let c = read_collada(scene_text, scene_name, &ReadLimits::default()).unwrap();
    let scene = Scene::from_parts(&c.parts, &itomp_scene_transform(scene_name).unwrap()).unwrap();
    let file = parse_pose_file(poses_text, name).unwrap();
    let poses: Vec<KeyPose> = file
        .poses
        .iter()
        .enumerate()
        .map(|(i, values)| KeyPose {
            q: pose_to_q(&model, values, name, i).unwrap(),
            contacts: file
                .contacts
                .get(i)
                .map(|recs| {
                    recs.iter()
                        .zip(Limb::ALL)
                        .map(|(r, limb)| LimbContact {
                            limb,
                            active: Some(r.active),
                            stated: Some(r.position),
                        })
                        .collect()
                })
                .unwrap_or_default(),
        })
        .collect();
    let (repaired, reports) = repair(&model, &scene, &poses, &RepairSettings::default()).unwrap();
    print_table(name, &reports);
    Scenario {
        name,
        model,
        scene,
        poses,
        repaired,
        reports,
    }
}

fn climb() -> &'static Scenario {
    static S: OnceLock<Scenario> = OnceLock::new();
    S.get_or_init(|| {
        load(
            "climb",
            include_str!("fixtures/itomp/climb.path"),
            "climbx90m",
            include_str!("fixtures/itomp/climbx90m.dae"),
        )
    })
}

fn dodge() -> &'static Scenario {
    static S: OnceLock<Scenario> = OnceLock::new();
    S.get_or_init(|| {
        load(
            "dodge",
            include_str!("fixtures/itomp/dodge_short.prm"),
            "dodge",
            include_str!("fixtures/itomp/dodge.dae"),
        )
    })
}

fn truck() -> &'static Scenario {
    static S: OnceLock<Scenario> = OnceLock::new();
    S.get_or_init(|| {
        load(
            "truck",
            include_str!("fixtures/itomp/truck.prm"),
            "truck_simple",
            include_str!("fixtures/itomp/truck_simple.dae"),
        )
    })
}

fn cm(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{:.1}", v * 100.0))
}

/// One line per pose and limb: active/detected, stated → surface (cm), patch → target before (cm)
/// and after (mm), plus the pose's penetration before/after and the notes.
fn print_table(name: &str, reports: &[PoseRepair]) {
    println!(
        "\n### {name}: per pose and limb (stated→surface cm, patch→target before cm / after mm)"
    );
    println!("| pose | LF | RF | LH | RH | penetration cm before→after | max Δq | IK steps | unwrapped |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for r in reports {
        let cell = |limb: Limb| {
            let Some(c) = r.contacts.iter().find(|c| c.limb == limb) else {
                return "".to_string();
            };
            if !c.active {
                return if c.note.is_some() {
                    "dropped".into()
                } else {
                    "·".into()
                };
            }
            format!(
                "{}{} {}/{:.1}/{:.2}",
                if c.detected { "det " } else { "" },
                if c.note.is_some() { "*" } else { "" },
                cm(c.stated_to_surface_m),
                c.patch_to_target_before_m * 100.0,
                c.patch_to_target_after_m * 1000.0
            )
        };
        println!(
            "| {} | {} | {} | {} | {} | {:.1}→{:.1} | {:.2} | {} | {} |",
            r.pose,
            cell(Limb::LeftFoot),
            cell(Limb::RightFoot),
            cell(Limb::LeftHand),
            cell(Limb::RightHand),
            r.penetration_before_m * 100.0,
            r.penetration_after_m * 100.0,
            r.max_joint_change,
            r.ik_iterations,
            r.unwrapped
                .iter()
                .map(|(j, s)| format!("{j} {s:+.2}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    for r in reports {
        for c in &r.contacts {
            if let Some(n) = &c.note {
                println!("note: {n}");
            }
        }
        for w in &r.warnings {
            println!("warning: {w}");
        }
    }
}

/// Checks every active contact of the repaired poses. Always: the target centre lies on the
/// scene surface (|signed distance| < 1 mm), the target points on its plane, and the report's
/// `patch_to_target_after_m` equals the measured distance. Returns (contacts, contacts whose
/// points all meet their targets within 1 mm with the patch normal opposing the surface normal,
/// cos > 0.999); unmet ones must carry a warning.
fn check_contacts(s: &Scenario) -> (usize, usize) {
    let mut data = Data::new(&s.model);
    let (mut n, mut met) = (0, 0);
    for (i, (rp, rep)) in s.repaired.iter().zip(&s.reports).enumerate() {
        assert_eq!(rp.q.len(), s.model.nv());
        forward_kinematics(&s.model, &mut data, &rp.q);
        for t in &rp.contacts {
            n += 1;
            let e = &s.model.end_effectors[t.effector];
            let pose = frame_placement(&s.model, &data, e.frame);
            let worst = e
                .contact_points
                .iter()
                .zip(&t.points)
                .map(|(cp, tp)| (pose.transform_point3(*cp) - *tp).length())
                .fold(0.0, f64::max);
            let centre = t.points.iter().sum::<DVec3>() / t.points.len() as f64;
            let sp = nearest_surface_point(&s.scene, centre, 0.01, Some(t.normal)).unwrap();
            assert!(
                sp.signed_distance.abs() < 1e-3,
                "{} pose {i}: target {}",
                s.name,
                sp.signed_distance
            );
            for tp in &t.points {
                assert!(t.normal.dot(*tp - centre).abs() < 1e-9);
            }
            let cos = -(pose.matrix3 * e.normal).normalize().dot(t.normal);
            let c = rep.contacts.iter().find(|c| c.limb == t.limb).unwrap();
            assert!(c.active && (c.patch_to_target_after_m - worst).abs() < 1e-9);
            if worst < 1e-3 && cos > 0.999 {
                met += 1;
            } else {
                println!(
                    "{} pose {i} {}: unmet, {:.1} mm, cos {cos:.4}",
                    s.name,
                    limb_tag(t.limb),
                    worst * 1e3
                );
                assert!(
                    rep.warnings.iter().any(|w| w.contains(limb_tag(t.limb))),
                    "{} pose {i}: unmet contact without a warning",
                    s.name
                );
            }
        }
    }
    (n, met)
}

/// Every pose left more than 1 cm inside the scene says so in its warnings.
fn assert_warned(s: &Scenario) {
    for r in &s.reports {
        if r.penetration_after_m > 0.01 {
            assert!(
                r.warnings.iter().any(|w| w.contains("inside the scene")),
                "{} pose {}: {} m deep without a warning",
                s.name,
                r.pose,
                r.penetration_after_m
            );
        }
    }
}

/// The worst non-contact penetration after repair over the poses, with its pose.
fn worst_penetration(s: &Scenario) -> (usize, f64) {
    s.reports
        .iter()
        .map(|r| (r.pose, r.penetration_after_m))
        .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a })
}

#[test]
fn climb_contacts_meet_the_holds_and_the_bogus_left_foot_is_dropped() {
    let s = climb();
    assert_eq!(s.poses.len(), 22);
    let (n, met) = check_contacts(s);
    println!("climb: {met} of {n} contacts met within 1 mm");
    assert!(met * 10 >= n * 8, "{met} of {n}");
    // Pose 10: the stated LF lies on the right foot's hold, 0.8 m from the foot: dropped, noted.
    let lf = &s.reports[10].contacts[0];
    assert_eq!(lf.limb, Limb::LeftFoot);
    assert!(!lf.active && lf.patch_to_target_before_m > 0.5, "{lf:?}");
    assert!(lf.note.as_deref().unwrap().contains("pose 10 LF"));
    assert!(s.repaired[10]
        .contacts
        .iter()
        .all(|c| c.limb != Limb::LeftFoot));
    // Pose 18: RF 24 cm off is dropped too; LH (13 cm) is moved onto its hold.
    let r18 = &s.reports[18];
    assert!(!r18.contacts[1].active && r18.contacts[1].note.is_some());
    assert!(r18.contacts[2].active && r18.contacts[2].patch_to_target_after_m < 1e-3);
    // Every other stated contact is kept (the median stated→surface distance is ~2 mm).
    let stated: usize = s
        .poses
        .iter()
        .map(|p| p.contacts.iter().filter(|c| c.active == Some(true)).count())
        .sum();
    let dropped = s
        .reports
        .iter()
        .flat_map(|r| &r.contacts)
        .filter(|c| c.note.is_some() && !c.active)
        .count();
    assert_eq!(n + dropped, stated);
    assert!(dropped <= 3, "{dropped} contacts dropped");
    // Poses 9 and 10 put the right palm on a hold's front face 7 mm from its side edge, the arm
    // reaching round that side and the wrist inside the side face: the palm slides along the
    // face until the forearm clears the hold (it was 2.4 and 3.7 mm in).
    let mut data = Data::new(&s.model);
    let mut query = CapsuleSceneQuery::new();
    for pose in [9, 10] {
        let rh = s.reports[pose]
            .contacts
            .iter()
            .find(|c| c.limb == Limb::RightHand)
            .unwrap();
        assert!(
            rh.active
                && rh.slid_for_clearance_m > 1e-3
                && rh.slid_for_clearance_m <= MAX_CLEARANCE_SHIFT,
            "pose {pose}: {rh:?}"
        );
        assert!(rh.patch_to_target_after_m < 1e-3, "pose {pose}: {rh:?}");
        forward_kinematics(&s.model, &mut data, &s.repaired[pose].q);
        let forearm = s
            .model
            .capsules
            .iter()
            .find(|c| c.name == "right_forearm")
            .unwrap();
        let depth = query.depth(&s.scene, &WorldCapsule::of_body(forearm, &data));
        assert!(
            depth < 1e-4,
            "pose {pose}: the right forearm {:.1} mm inside",
            depth * 1e3
        );
    }
    let (pose, worst) = worst_penetration(s);
    println!(
        "climb worst non-contact penetration after repair: {:.2} cm (pose {pose})",
        worst * 100.0
    );
    // Known limit (see the report): the IK can leave a part inside a hold; such poses carry a
    // warning.
    assert_warned(s);
}

#[test]
fn dodge_contacts_root_unwrap_and_penetration() {
    let s = dodge();
    assert_eq!(s.poses.len(), 28);
    let (n, met) = check_contacts(s);
    assert_eq!(n, 28 + 25 + 19 + 16, "every stated dodge contact is kept");
    assert_eq!(met, n, "every dodge contact is met within 1 mm");
    // The file's root z column wraps from −3.07 to +3.05 between poses 10 and 11; after pose_to_q
    // and repair the root angles of poses 10 and 11 differ by less than 0.3 rad.
    for w in s.repaired[10..12].windows(2) {
        for k in 3..6 {
            assert!(
                (w[1].q[k] - w[0].q[k]).abs() < 0.3,
                "{:?}",
                (k, w[0].q[k], w[1].q[k])
            );
        }
    }
    // Fed the wrapped column directly, repair unwraps it and reports the shift at pose 11.
    let tau = std::f64::consts::TAU;
    let mut wrapped = s.poses.clone();
    for p in &mut wrapped[11..] {
        p.q[5] += tau;
    }
    let (rp, rep) = repair(
        &s.model,
        &s.scene,
        &wrapped[..13],
        &RepairSettings::default(),
    )
    .unwrap();
    assert!(rep[11]
        .unwrapped
        .iter()
        .any(|(j, sh)| j == "base_revolute_joint_z" && (sh + tau).abs() < 1e-12));
    assert!((rp[11].q[5] - s.repaired[11].q[5]).abs() < 1e-6);
    let (pose, worst) = worst_penetration(s);
    println!(
        "dodge worst non-contact penetration after repair: {:.2} cm (pose {pose})",
        worst * 100.0
    );
    assert!(worst < 0.01, "pose {pose}: {worst}");
    assert_warned(s);
}

#[test]
fn truck_contacts_are_detected_on_the_ground_and_the_bed() {
    let s = truck();
    assert_eq!(s.poses.len(), 8);
    assert!(s.poses.iter().all(|p| p.contacts.is_empty()));
    let (n, met) = check_contacts(s);
    println!("truck: {met} of {n} contacts met within 1 mm");
    assert!(met * 10 >= n * 7, "{met} of {n}");
    let feet: usize = s
        .reports
        .iter()
        .flat_map(|r| &r.contacts)
        .filter(|c| c.active && matches!(c.limb, Limb::LeftFoot | Limb::RightFoot))
        .count();
    let all: usize = s
        .reports
        .iter()
        .flat_map(|r| &r.contacts)
        .filter(|c| c.active)
        .count();
    println!("truck: {feet} foot contacts of 16 detected, {all} contacts in all");
    assert!(s
        .reports
        .iter()
        .flat_map(|r| &r.contacts)
        .all(|c| !c.active || c.detected));
    assert!((14..=16).contains(&feet), "{feet}");
    for r in &s.reports {
        assert!(
            r.contacts.iter().any(|c| c.active),
            "pose {} has no contact",
            r.pose
        );
    }
    let (pose, worst) = worst_penetration(s);
    println!(
        "truck worst non-contact penetration after repair: {:.2} cm (pose {pose})",
        worst * 100.0
    );
    assert_warned(s);
}

/// A pose is no deeper in the scene after repair than it was given (beyond the push-out's 2 mm
/// margin, and a millimetre for the solver): a whole-body move onto the contacts that swings
/// another part into the scene is solved again (stage 4 of the repair; without it climb's pose
/// 11 fails here, its right upper arm 4.6 mm inside a hold). Two poses stay deeper, their
/// contacts out of reach otherwise: climb's pose 21, whose right sole on its hold (stated 4.8
/// cm off it) takes the right thigh 5.3 cm into the wall (the climb scenario's feet, a line
/// across the sole, stay out), and truck's pose 5, whose one contact, the left foot detected
/// 6.8 cm from its surface, takes the hips and thighs 11–13 cm into the truck.
#[test]
fn repair_leaves_no_pose_deeper_in_the_scene_than_it_was_given() {
    let deeper = |s: &Scenario| -> Vec<usize> {
        s.reports
            .iter()
            .filter(|r| r.penetration_after_m > r.penetration_before_m.max(0.002) + 1e-3)
            .map(|r| r.pose)
            .collect()
    };
    assert_eq!(deeper(climb()), vec![21]);
    assert_eq!(deeper(dodge()), Vec::<usize>::new());
    assert_eq!(deeper(truck()), vec![5]);
}
