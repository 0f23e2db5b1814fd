//! The whole pipeline on real inputs: repair, the three phases and the metrics, measured
//! independently of the optimisers' own costs.

mod common;

use common::{assert_diagnosis, load};
use poise_core::planner::control::unbounded;
use poise_core::planner::naturalness::naturalness;
use poise_core::planner::pipeline::{plan_scenario, ScenarioPlan};
use poise_core::scenario::LoadedScenario;

fn plan(sc: &LoadedScenario, params: &poise_core::planner::params::PlanParams) -> ScenarioPlan {
    unbounded(|control| plan_scenario(sc, params, control).unwrap_or_else(|e| panic!("{e}")))
}

#[test]
fn walking_comes_out_balanced_with_pushing_forces_inside_their_cones() {
    let sc = load("walk");
    let out = plan(&sc, &sc.spec.params).output;
    let (init, fin) = (&out.initial.summary, &out.final_.summary);
    assert_eq!(out.times.len(), 64);
    // Phase 1 interpolation is not balanced; phase 3 makes it so.
    assert!(init.rms_force_residual_pct_weight > 4.0, "{init:?}");
    assert!(fin.rms_force_residual_pct_weight < 1.0, "{fin:?}");
    assert!(fin.max_force_residual_pct_weight < 2.0, "{fin:?}");
    assert!(fin.max_moment_residual_nm < 6.0, "{fin:?}");
    // Each frame's forces are resolved near phase 3's planned ones (linear between keyframes):
    // they balance far better than those do (`phase3.max_force_residual`, the planned forces'
    // worst), and stay pushing, inside their cones.
    let planned_worst = 100.0 * out.phase3.max_force_residual;
    assert!(
        fin.max_force_residual_pct_weight < 0.1 * planned_worst,
        "resolved {} % against planned {planned_worst} %",
        fin.max_force_residual_pct_weight
    );
    assert_eq!((fin.friction_cone_violations, fin.pull_violations), (0, 0));
    assert!(fin.max_contact_slip_m < 0.01, "{fin:?}");
    assert!(
        fin.max_penetration_m <= 1e-3 && fin.max_self_penetration_m <= 1e-3,
        "{fin:?}"
    );
    // The stance foot carries the weight in the middle of the step.
    let mid = &out.final_.contacts[32];
    let fz: f64 = mid.forces.iter().map(|f| f.z).sum();
    let weight = sc.model.total_mass() * 9.81;
    assert!((fz - weight).abs() < 0.1 * weight, "{fz} N of {weight} N");
    // Its one note: the landing left foot ends 84 mm from its spot at key pose 2 (phase 3
    // slides the key poses, whose legs are 29–32 mm into each other as repaired; open).
    assert!(
        (out.diagnostics.iter()).all(|d| d.starts_with("key pose 2: the left foot ends")),
        "{:?}",
        out.diagnostics
    );
    // Closer to the captured in-between frames than phase 1's interpolation (issue 5's target).
    let nat = |t| naturalness(&sc.model, t, &sc.reference_motion).unwrap();
    let (n1, n3) = (nat(&out.initial.trajectory), nat(&out.final_.trajectory));
    assert!(
        n3.rms_joint_error_deg < n1.rms_joint_error_deg,
        "{n1:?} {n3:?}"
    );
    assert!(n3.rms_com_error_cm < n1.rms_com_error_cm, "{n1:?} {n3:?}");
}

/// 15 kg in the right hand loads the wrist near its 15 N·m limit: phase 3 aims inside the limits
/// (`torque_margin`, `range_margin`), so no output frame exceeds a torque or a joint range.
#[test]
fn carrying_a_suitcase_keeps_every_joint_and_torque_limit() {
    let sc = load("suitcase");
    let out = plan(&sc, &sc.spec.params).output;
    let fin = &out.final_.summary;
    assert_eq!(
        (fin.joint_limit_violations, fin.torque_limit_violations),
        (0, 0),
        "{fin:?}"
    );
    assert!(fin.max_force_residual_pct_weight < 2.0, "{fin:?}");
    assert!(fin.max_contact_slip_m < 2e-3, "{fin:?}");
}

#[test]
fn pushing_a_box_keeps_both_hands_on_it_and_the_hands_push() {
    use poise_core::model::Limb;
    let sc = load("push");
    let plan = plan(&sc, &sc.spec.params);
    // The stated hand contacts are far from the captured arms; repair reaches them (the scenario
    // allows a 1 m move) instead of dropping them.
    for r in &plan.repair {
        for c in r
            .contacts
            .iter()
            .filter(|c| matches!(c.limb, Limb::LeftHand | Limb::RightHand))
        {
            assert!(c.active, "pose {} {:?}: {:?}", r.pose, c.limb, c.note);
            assert!(c.patch_to_target_before_m > 0.15, "{c:?}");
            assert!(c.patch_to_target_after_m < 1e-3, "{c:?}");
        }
    }
    let out = &plan.output;
    let fin = &out.final_.summary;
    assert!(fin.max_force_residual_pct_weight < 2.0, "{fin:?}");
    assert!(fin.rms_force_residual_pct_weight < 0.5, "{fin:?}");
    assert!(fin.max_contact_slip_m < 2e-3, "{fin:?}");
    assert!(
        fin.max_penetration_m <= 1e-3 && fin.max_self_penetration_m <= 1e-3,
        "{fin:?}"
    );
    assert_eq!((fin.friction_cone_violations, fin.pull_violations), (0, 0));
    // Both hands are held on the box face (normal +y, towards the character) in every frame, and
    // somewhere in the motion they push on it with a sizeable force.
    let hands: Vec<usize> = (0..out.points.len())
        .filter(|&i| {
            let limb = sc.model.end_effectors[out.points[i].effector].limb;
            matches!(limb, Limb::LeftHand | Limb::RightHand)
        })
        .collect();
    assert_eq!(hands.len(), 8);
    let mut most = 0.0f64;
    for fc in &out.final_.contacts {
        assert!(
            hands.iter().all(|&i| fc.active[i]),
            "a hand left the box: {:?}",
            out.diagnostics
        );
        assert!(hands.iter().all(|&i| (fc.normals[i].y - 1.0).abs() < 1e-6));
        most = most.max(hands.iter().map(|&i| fc.forces[i].y).sum::<f64>());
    }
    assert!(most > 50.0, "the hands never push: at most {most} N");
}

/// Crawl's key poses 19 and 20 keep the right hand on one spot of the floor with the wrist
/// turned by about π between them: no motion keeps the hand there, and the plan used to sweep it
/// 25 cm across the floor. Now the hand lets go and takes the hold again (a regrasp, reported),
/// carried by the other limbs. And every key pose sits on its holds (repair left some 1-3 cm
/// off, and the hold consolidation now moves the whole body where the limb alone cannot reach).
/// Climb's RB-PRM file states the left foot of key poses 13 and 14 a few millimetres from the
/// back of a hold, against the wall the scene leaves out: the foot had to reach behind the hold
/// and the thigh stayed wedged between two holds after it (45 mm). And moving the whole body
/// onto a hold at key poses 15 and 16 put the free leg into two others. Now the feet stand on
/// faces they reach from the front, the moves onto holds push the body out as repair does, and
/// the plan stays out of the holds; a hand or foot touching down or lifting off goes no deeper
/// into its hold than the scenario's `contact_limb_allowance` (30 mm) and a little.
#[test]
fn climbing_feet_stand_on_the_holds_and_the_body_stays_out_of_them_within_the_bars() {
    use poise_core::data::Data;
    use poise_core::model::Limb;
    let sc = load("climb");
    let out = plan(&sc, &sc.spec.params).output;
    let model = &sc.model;
    let mut data = Data::new(model);
    let mut feet = 0;
    for (i, pose) in out.key_poses.iter().enumerate() {
        poise_core::algorithm::forward_kinematics(model, &mut data, &pose.q);
        for c in &pose.contacts {
            let ee = &model.end_effectors[c.effector];
            if !matches!(c.limb, Limb::LeftFoot | Limb::RightFoot) {
                continue;
            }
            feet += 1;
            let hip = data.omi[ee.chain[0]].translation;
            let centre = c.points.iter().sum::<glam::DVec3>() / c.points.len() as f64;
            assert!(
                (hip - centre).dot(c.normal) > 0.1,
                "key pose {i} {:?}: on a face (normal {}) its hip is behind",
                c.limb,
                c.normal
            );
        }
    }
    assert!(feet >= 30, "{feet} foot holds");
    // The benchmark issue's bars; before repair slid the right palm along its hold for the
    // wrist's clearance (key poses 9 and 10), its forearm stayed 3.0 mm in and the hand slid 2.9 mm.
    let fin = &out.final_.summary;
    assert!(fin.max_penetration_m <= 1e-3, "{fin:?}");
    assert!(fin.max_self_penetration_m <= 1e-3, "{fin:?}");
    assert!(fin.max_force_residual_pct_weight < 2.0, "{fin:?}");
    assert!(fin.rms_force_residual_pct_weight < 0.5, "{fin:?}");
    assert!(fin.max_contact_slip_m <= 2e-3, "{fin:?}");
    assert_eq!(
        fin.friction_cone_violations + fin.pull_violations + fin.joint_limit_violations,
        0
    );
    assert_eq!(sc.spec.params.full_dof.contact_limb_allowance, Some(0.03));
    assert!(fin.max_contact_limb_penetration_m < 0.035, "{fin:?}");
}

#[test]
fn crawling_regrasps_a_hold_no_motion_can_keep_instead_of_sliding_on_it() {
    use poise_core::data::Data;
    use poise_core::model::Limb;
    let sc = load("crawl");
    let out = plan(&sc, &sc.spec.params).output;
    let model = &sc.model;

    let mut data = Data::new(model);
    for (i, pose) in out.key_poses.iter().enumerate() {
        poise_core::algorithm::forward_kinematics(model, &mut data, &pose.q);
        for c in &pose.contacts {
            let ee = &model.end_effectors[c.effector];
            let frame = &model.frames[ee.frame];
            for (cp, target) in ee.contact_points.iter().zip(&c.points) {
                let x =
                    data.omi[frame.joint].transform_point3(frame.placement.transform_point3(*cp));
                assert!(
                    x.distance(*target) < 2e-3,
                    "pose {i} {:?}: {:.1} mm off its hold",
                    c.limb,
                    1e3 * x.distance(*target)
                );
            }
        }
    }

    let r = out
        .regrasps
        .iter()
        .find(|r| r.segment == 19)
        .unwrap_or_else(|| panic!("no regrasp in segment 19: {:?}", out.regrasps));
    assert_eq!(r.limb, Limb::RightHand);
    assert!(r.joint_gap_rad > 2.0, "{r:?}");
    assert_diagnosis(&out.diagnostics, &["segment 20", "right hand lets go"]);
    let keys = poise_core::planner::min_jerk::key_keyframes(&out.inserted_per_segment);
    let key_times = &out.final_.trajectory.times;
    let (t0, t1) = (key_times[keys[19]], key_times[keys[20]]);
    let hand: Vec<usize> = (0..out.points.len())
        .filter(|&p| model.end_effectors[out.points[p].effector].limb == Limb::RightHand)
        .collect();
    let mut frames = 0;
    for (f, &t) in out.times.iter().enumerate() {
        if t <= t0 || t >= t1 {
            continue;
        }
        frames += 1;
        let slip = out.final_.per_frame.contact_slip_m[f];
        assert!(slip < 0.02, "frame {f}: held contacts slide {slip} m");
        let fc = &out.final_.contacts[f];
        assert!(hand
            .iter()
            .all(|&p| !fc.active[p] && fc.forces[p] == glam::DVec3::ZERO));
    }
    assert!(frames > 10, "{frames} frames inside the segment");
}

#[test]
fn a_motion_without_any_support_ends_with_a_diagnosis() {
    // Lift both feet off between the two key poses: every limb moves, nothing can hold the body.
    let mut sc = load("walk");
    sc.poses[1].q[2] += 0.5;
    // From and to rest: with free end velocities the body could be in flight (thrown upwards
    // at the start, falling at the end), which needs no support and balances.
    let mut params = sc.spec.params.clone();
    params.full_dof.free_end_velocities = false;
    let out = plan(&sc, &params).output;
    assert_diagnosis(&out.diagnostics, &["segment 1", "cannot balance"]);
    // The motion ends at rest in the air: the end pose itself is named, and why.
    assert_diagnosis(
        &out.diagnostics,
        &["key pose 2", "ends at rest", "nothing supports the body"],
    );
    assert!(
        !(out.diagnostics.iter())
            .any(|d| d.starts_with("key pose 1") && !d.contains("from its contact there")),
        "the first pose stands: {:?}",
        out.diagnostics
    );
    assert!(
        out.final_.summary.max_force_residual_pct_weight > 50.0,
        "no support means no balance"
    );
}

#[test]
fn the_same_seed_gives_the_same_plan_on_one_thread_and_on_many() {
    let sc = load("walk");
    let mut params = sc.spec.params.clone();
    params.full_dof.max_iterations = 20;
    let a = plan(&sc, &params).output;
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let b = one.install(|| plan(&sc, &params).output);
    assert_eq!(a.samples, b.samples, "bitwise identical frames");
    assert_eq!(a.final_.per_frame, b.final_.per_frame);
}

#[test]
fn a_warm_re_plan_after_a_local_edit_changes_only_the_segments_it_touches() {
    use poise_core::planner::pipeline::plan_scenario_warm;
    use poise_core::planner::plan::WarmStart;
    let mut sc = load("truck");
    let mut params = sc.spec.params.clone();
    params.full_dof.max_iterations = 40;
    let first_plan = plan(&sc, &params);
    let first = &first_plan.output;
    let n = sc.poses.len();
    assert!(n >= 5, "truck has {n} key poses");
    assert_eq!(first.reoptimised_segments, (0..n - 1).collect::<Vec<_>>());

    // Turn the head of a middle key pose: only the two segments next to it may change.
    let edited = n / 2;
    let head = sc
        .model
        .joint_index("head_z_joint")
        .expect("rocketbox head joint");
    sc.poses[edited].q[head] += 0.2;
    let warm = first_plan.warm_start();
    let second_plan = unbounded(|c| plan_scenario_warm(&sc, &params, Some(&warm), c)).unwrap();
    let second = &second_plan.output;
    assert_eq!(second.reoptimised_segments, vec![edited - 1, edited]);
    // A head turned is a small edit: the previous plan, turned with it, is a better start for
    // phase 3 than phase 2's motion.
    assert!(second.phase3_from_previous);
    assert!(!first.phase3_from_previous);
    // Phase 2 starts them from the previous plan too; the truck's segments that phase 2 cannot
    // free (the torso in the wall is phase 3's) are done once as free as they were, without
    // running the restarts again.
    for s in [edited - 1, edited] {
        let (was, now) = (&first.phase2[s], &second.phase2[s]);
        assert!(now.from_previous, "segment {s}: {now:?}");
        assert!(now.iterations <= was.iterations, "{now:?} against {was:?}");
        if !was.collision_free {
            assert_eq!(now.starts, 1, "segment {s}: {now:?} against {was:?}");
        }
    }
    assert!(
        (edited - 1..=edited)
            .any(|s| !first.phase2[s].collision_free && first.phase2[s].starts > 1),
        "some re-planned segment had restarts: {:?}",
        first.phase2
    );
    // The key poses the edit did not reach were repaired and consolidated as they were, and
    // the frames it moved through as the first plan did were copied from that plan's
    // snapshots; repaired, consolidated and measured afresh (a warm start without the repair,
    // whose given poses and contact points differ, copies none of it) they are the same, to
    // the bit.
    let mut measuring = WarmStart::of(first);
    measuring.points.clear();
    measuring.input_poses.clear();
    let fresh_plan = unbounded(|c| plan_scenario_warm(&sc, &params, Some(&measuring), c)).unwrap();
    assert_eq!(fresh_plan.repaired, second_plan.repaired);
    assert_eq!(fresh_plan.repair, second_plan.repair);
    let fresh = &fresh_plan.output;
    assert_eq!(fresh.samples, second.samples);
    assert_eq!(fresh.key_poses, second.key_poses);
    assert_eq!(fresh.snapped_holds, second.snapped_holds);
    assert_eq!(fresh.realigned_holds, second.realigned_holds);
    assert_eq!(fresh.stuck_holds, second.stuck_holds);
    for (a, b) in [
        (&fresh.initial, &second.initial),
        (&fresh.collision_free, &second.collision_free),
        (&fresh.final_, &second.final_),
    ] {
        assert_eq!(a.per_frame, b.per_frame);
        assert_eq!(a.summary, b.summary);
        assert_eq!(a.contacts, b.contacts);
        assert_eq!(a.display, b.display);
    }
    // The last segment made 0.1 s longer moves every output frame in time: nothing measured
    // may be copied then, though the keyframes before that segment are the same.
    let mut slower = sc.clone();
    *slower.durations.last_mut().unwrap() += 0.1;
    let replan = |w: &WarmStart| {
        unbounded(|c| plan_scenario_warm(&slower, &params, Some(w), c))
            .unwrap()
            .output
    };
    let (copied, measured) = (replan(&warm), replan(&measuring));
    assert_eq!(copied.final_.per_frame, measured.final_.per_frame);
    assert_eq!(copied.initial.per_frame, measured.initial.per_frame);
    // Phase 2 did not run again on the kept segments: their reports are the first plan's.
    for s in (0..n - 1).filter(|s| !second.reoptimised_segments.contains(s)) {
        assert_eq!(second.phase2[s], first.phase2[s], "segment {s}");
    }

    // Key pose times: segment s spans [start[s], start[s + 1]].
    let mut start = vec![0.0];
    for d in &sc.durations {
        start.push(start.last().unwrap() + d);
    }
    let (lo, hi) = (start[edited - 1], start[edited + 1]);
    let (mut same, mut changed_inside) = (0, 0);
    for (i, &t) in second.times.iter().enumerate() {
        let (a, b) = (&first.samples[i], &second.samples[i]);
        if t <= lo || t >= hi {
            assert_eq!(
                a.q, b.q,
                "frame {i} at {t:.3} s is outside the edit and moved"
            );
            // Its contact forces are the first plan's too (phase 3 held them there).
            assert_eq!(
                first.final_.contacts[i].forces, second.final_.contacts[i].forces,
                "frame {i} at {t:.3} s is outside the edit and its forces changed"
            );
            same += 1;
        } else if a.q != b.q {
            changed_inside += 1;
        }
    }
    assert!(
        same > 0 && changed_inside > 0,
        "{same} kept, {changed_inside} changed"
    );
}

#[test]
fn a_long_segment_beside_a_short_one_is_resolved_as_finely() {
    // Walk's step, then back to its first pose in five times as long.
    let mut sc = load("walk");
    let first = sc.poses[0].clone();
    sc.poses.push(first);
    sc.durations = vec![0.3, 1.5];
    let out = plan(&sc, &sc.spec.params).output;
    // Keyframes about `keyframe_spacing_s` (0.15 s) apart in both: 1 and 9 inserted.
    assert_eq!(out.inserted_per_segment, vec![1, 9]);
    let times = &out.final_.trajectory.times;
    assert_eq!(times.len(), out.keyframes);
    for w in times.windows(2) {
        assert!((w[1] - w[0] - 0.15).abs() < 1e-9, "{times:?}");
    }
    let fin = &out.final_.summary;
    assert!(fin.max_force_residual_pct_weight < 2.0, "{fin:?}");
}

#[test]
fn a_step_added_to_the_walk_clears_the_floor_and_says_where_it_lands() {
    // What a user does in the app: a third key pose, the second with its right foot dragged
    // 0.5 m on along the walk (the way the left foot stepped from the first pose to the second)
    // onto the floor. The minimum-jerk swing between them passes through the floor; phase 2
    // must lift the foot there (it left the stepping limb's foot out of its scene cost, and the
    // final plan kept it inside the floor). At the last key pose nothing holds the foot through
    // a segment (`schedule::ContactSchedule::touches`): how far it ends from its spot is
    // measured and noted.
    use glam::DVec3;
    use poise_core::model::Limb;
    use poise_core::planner::pose_drag::{drag_end_effector, handle_position, DragHandle};
    use poise_core::planner::problem::LimbContact;
    use poise_core::planner::repair::RepairSettings;
    let mut sc = load("walk");
    let q = sc.poses[1].q.clone();
    let feet = [Limb::LeftFoot, Limb::RightFoot];
    let s = RepairSettings::default();
    let at = |q: &[f64], limb| handle_position(&sc.model, q, DragHandle::Limb(limb)).unwrap();
    let walk = (at(&q, Limb::LeftFoot) - at(&sc.poses[0].q, Limb::LeftFoot)).with_z(0.0);
    let foot = at(&q, Limb::RightFoot);
    let target = foot + 0.5 * walk.normalize();
    let step =
        drag_end_effector(&sc.model, &sc.scene, &q, Limb::RightFoot, target, &feet, &s).unwrap();
    assert!(step.reached, "{step:?}");
    let mut third = sc.poses[1].clone();
    third.q = step.q;
    third.contacts = vec![
        LimbContact {
            limb: Limb::LeftFoot,
            active: Some(true),
            stated: None,
        },
        LimbContact {
            limb: Limb::RightFoot,
            active: Some(true),
            stated: step.snapped_to,
        },
    ];
    sc.poses.push(third);
    sc.durations.push(sc.durations[0]);
    let out = plan(&sc, &sc.spec.params).output;
    assert!(
        out.initial.summary.max_penetration_m > 0.01,
        "{:?}",
        out.initial.summary
    );
    let fin = &out.final_.summary;
    // Where the foot ends: the centre of its points at the last frame.
    let right = sc
        .model
        .end_effectors
        .iter()
        .position(|e| e.limb == Limb::RightFoot)
        .unwrap();
    let last = out.final_.contacts.last().unwrap();
    let on: Vec<DVec3> = (out.points.iter().enumerate())
        .filter(|(_, p)| p.effector == right)
        .map(|(i, _)| last.positions[i])
        .collect();
    let centre = on.iter().copied().sum::<DVec3>() / on.len() as f64;
    // Phase 3 keeps key poses loosely and leaves it 46 mm off (walk's key poses, as repaired,
    // have the legs 29–32 mm into each other, which phase 3 clears by moving them); the metrics
    // measure that, and the plan says so.
    let miss = centre.distance(step.snapped_to.unwrap());
    assert!(fin.max_key_contact_miss_m >= miss - 1e-9, "{miss} {fin:?}");
    assert!(
        fin.max_key_contact_miss_m < 0.02
            || out
                .diagnostics
                .iter()
                .any(|d| d.starts_with("key pose 3: the right foot ends")),
        "{:?}",
        out.diagnostics
    );
    assert!(fin.max_penetration_m < 1e-3, "{fin:?}");
    assert!(fin.max_self_penetration_m < 1e-3, "{fin:?}");
    assert!(fin.max_force_residual_pct_weight < 2.0, "{fin:?}");
    assert!(fin.max_contact_slip_m < 2e-3, "{fin:?}");
}
