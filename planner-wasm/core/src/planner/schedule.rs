//! The contact schedule: which contact points are held where during each keyframe interval,
//! what may move in each segment, and which capsules may touch the scene.
//!
//! A limb is *held* through segment j (key poses j → j+1) when it is active at both poses with
//! targets less than `HOLD_TOLERANCE` apart: its points stay at pose j's targets and can carry
//! force. Every other limb is free in that segment: its chain moves in phase 2, except the joints
//! it shares with a held limb (the spine, when one hand holds and the other is free). The capsules of
//! a limb's end body (the foot or hand that carries the patch) are left out of the scene
//! collision terms in every interval where the limb is held, and in the first and last interval
//! of a segment in which it lifts off or touches down (its sole is on the surface at the key
//! pose, and the capsule rounds the sole).
//!
//! A limb active at a key pose but held through neither segment beside it (it touches down at
//! the last key pose, lifts off at the first, or only touches at one in between) *touches* there
//! (`ContactSchedule::touches`): its points belong at that pose's spots in the frame at the pose,
//! though they carry no force. Phase 3 keeps key poses only loosely, so it may leave them off
//! (a step added at the end of walk never landed: the foot stayed half a metre up); the metrics
//! say how far (`SummaryMetrics::max_key_contact_miss_m`) and the plan notes it.
//!
//! A limb that leaves its hold at a key pose where another limb takes the same spot (their patch
//! centres closer than `HANDOVER_DISTANCE`: climb's key pose 17 puts the left foot where the right
//! foot stands) lets go one keyframe interval before that key pose (a *handover*): two feet
//! cannot stand in one place at once, and holding both there trades the hold's slip against the
//! feet's collision. It lets go only while `MIN_HOLDS_LEFT` other limbs stay held there.
//!
//! A hold the key poses keep on limb configurations no motion on the hold joins (a *regrasp*,
//! see `plan::Regrasp`) is released: the limb is free in that segment, and touches down at its
//! end where it was. It is released only while at least `MIN_HOLDS_LEFT` other limbs stay
//! held in the segment, so that a regrasp never leaves the body unsupported.

use glam::DVec3;

use crate::model::{Limb, Model};
use crate::planner::collision_free::SegmentFreedom;
use crate::planner::full_dof::{BodyPoint, HeldContact};
use crate::planner::problem::{ContactTarget, RepairedPose};

/// Two targets of a limb at consecutive poses closer than this (m) are the same hold.
pub const HOLD_TOLERANCE: f64 = 0.02;

/// Holds are released for regrasps and handovers only if this many other limbs stay held there.
pub const MIN_HOLDS_LEFT: usize = 2;

/// A limb arriving at a key pose with its patch centre closer than this (m) to that of a limb
/// leaving there takes over its spot (a handover): about a hand's or a foot's width.
pub const HANDOVER_DISTANCE: f64 = 0.10;

/// The schedule of a plan.
#[derive(Clone, Debug)]
pub struct ContactSchedule {
    /// Every contact point of every end-effector, effector-major.
    pub points: Vec<BodyPoint>,
    /// Per segment: phase-2 freedom, and the capsules skipped in the scene terms in its interior
    /// keyframe intervals (`skip_scene`) and in its first and last (`skip_scene_ends`, which also
    /// skip the capsules of limbs touching down or lifting off); phase 3 and the metrics use them
    /// too, through `per_interval`.
    pub segments: Vec<SegmentFreedom>,
    /// Per segment: the held contacts.
    pub segment_held: Vec<Vec<HeldContact>>,
    /// The (segment, effector) holds released for a regrasp.
    pub released: Vec<(usize, usize)>,
    /// Handovers: (segment, effector leaving, effector arriving) where the leaving limb lets go
    /// in the last keyframe interval of the segment, since the arriving one takes its spot at the
    /// segment's end key pose.
    pub handovers: Vec<(usize, usize, usize)>,
    /// Per key pose: the points of the limbs that touch there (active at that pose, held through
    /// neither segment beside it), at that pose's targets.
    pub touches: Vec<Vec<HeldContact>>,
}

impl ContactSchedule {
    /// The schedule of the repaired key poses; the contacts of the limbs in `grips` are grips.
    /// `regrasps` lists (segment, effector) holds to release where `MIN_HOLDS_LEFT` allows.
    pub fn new(
        model: &Model,
        poses: &[RepairedPose],
        grips: &[Limb],
        regrasps: &[(usize, usize)],
    ) -> ContactSchedule {
        let mut points = vec![];
        let mut first_point = vec![];
        for (ei, ee) in model.end_effectors.iter().enumerate() {
            first_point.push(points.len());
            points.extend(
                ee.contact_points
                    .iter()
                    .map(|cp| BodyPoint::on_effector(model, ei, *cp)),
            );
        }
        // The held points of a limb's patch at its targets in `c`.
        let on_targets = |c: &ContactTarget| -> Vec<HeldContact> {
            let grip = grips.contains(&c.limb);
            (c.points.iter().enumerate())
                .map(|(k, target)| HeldContact {
                    point: first_point[c.effector] + k,
                    target: *target,
                    normal: c.normal,
                    grip,
                })
                .collect()
        };
        let nv = model.nv();
        let ncap = model.capsules.len();
        let (mut segments, mut segment_held) = (vec![], vec![]);
        let mut released = vec![];
        for (j, w) in poses.windows(2).enumerate() {
            let mut free = vec![false; nv];
            let mut held = vec![];
            let mut skip = vec![false; ncap];
            let mut skip_ends = vec![false; ncap];
            let same_place = |ei: usize| {
                let a = w[0].contacts.iter().find(|c| c.effector == ei);
                let b = w[1].contacts.iter().find(|c| c.effector == ei);
                matches!((a, b), (Some(a), Some(b))
                    if centre(&a.points).distance(centre(&b.points)) < HOLD_TOLERANCE)
            };
            let regrasped = |ei: usize| regrasps.contains(&(j, ei));
            let others = (0..model.end_effectors.len())
                .filter(|&ei| same_place(ei) && !regrasped(ei))
                .count();
            for (ei, ee) in model.end_effectors.iter().enumerate() {
                let a = w[0].contacts.iter().find(|c| c.effector == ei);
                let b = w[1].contacts.iter().find(|c| c.effector == ei);
                let release = same_place(ei) && regrasped(ei) && others >= MIN_HOLDS_LEFT;
                if release {
                    released.push((j, ei));
                }
                let is_held = same_place(ei) && !release;
                if is_held {
                    held.extend(on_targets(a.expect("held implies active")));
                    for c in end_capsules(model, ei) {
                        skip[c] = true;
                        skip_ends[c] = true;
                    }
                } else {
                    for &j in &ee.chain {
                        free[j] = true;
                    }
                    if a.is_some() || b.is_some() {
                        for c in end_capsules(model, ei) {
                            skip_ends[c] = true;
                        }
                    }
                }
            }
            // A joint shared with a held limb's chain (the spine, for a hand) would drag the hold.
            for hc in &held {
                let mut j = Some(points[hc.point].joint);
                while let Some(k) = j {
                    free[k] = false;
                    j = model.joints[k].parent;
                }
            }
            segments.push(SegmentFreedom {
                free_joints: free,
                skip_scene: skip,
                skip_scene_ends: skip_ends,
            });
            segment_held.push(held);
        }
        let handovers = handovers(model, poses, &points, &segment_held);
        let held_in = |j: Option<usize>, ei: usize| {
            j.and_then(|j| segment_held.get(j))
                .is_some_and(|h| h.iter().any(|c| points[c.point].effector == ei))
        };
        let touches = (poses.iter().enumerate())
            .map(|(i, pose)| {
                (pose.contacts.iter())
                    .filter(|c| {
                        !held_in(i.checked_sub(1), c.effector) && !held_in(Some(i), c.effector)
                    })
                    .flat_map(on_targets)
                    .collect()
            })
            .collect();
        ContactSchedule {
            points,
            segments,
            segment_held,
            released,
            handovers,
            touches,
        }
    }

    /// Per keyframe interval: held contacts and skipped capsules, given the keyframe index of
    /// each key pose.
    pub fn per_interval(&self, key_keyframes: &[usize]) -> (Vec<Vec<HeldContact>>, Vec<Vec<bool>>) {
        let mut held = vec![];
        let mut skip = vec![];
        for (j, w) in key_keyframes.windows(2).enumerate() {
            for k in w[0]..w[1] {
                let mut h = self.segment_held[j].clone();
                if k + 1 == w[1] {
                    h.retain(|c| {
                        let e = self.points[c.point].effector;
                        !self
                            .handovers
                            .iter()
                            .any(|&(s, leaving, _)| s == j && leaving == e)
                    });
                }
                held.push(h);
                let end = k == w[0] || k + 1 == w[1];
                skip.push(if end {
                    self.segments[j].skip_scene_ends.clone()
                } else {
                    self.segments[j].skip_scene.clone()
                });
            }
        }
        (held, skip)
    }
}

/// The handovers of the schedule (see `ContactSchedule::handovers`): at the end key pose of
/// segment j, an effector held through j and not through j + 1 whose spot an effector not held
/// through j, active there, takes, while `MIN_HOLDS_LEFT` other effectors stay held through j.
fn handovers(
    model: &Model,
    poses: &[RepairedPose],
    points: &[BodyPoint],
    segment_held: &[Vec<HeldContact>],
) -> Vec<(usize, usize, usize)> {
    let holds = |j: usize| -> Vec<usize> {
        let mut e: Vec<usize> = segment_held.get(j).map_or(vec![], |h| {
            h.iter().map(|c| points[c.point].effector).collect()
        });
        e.dedup();
        e
    };
    let mut out = vec![];
    for j in 0..segment_held.len() {
        let (now, next) = (holds(j), holds(j + 1));
        let at_end = |ei: usize| poses[j + 1].contacts.iter().find(|c| c.effector == ei);
        let mut leaving = 0;
        for &b in now.iter().filter(|b| !next.contains(b)) {
            let Some(cb) = at_end(b) else { continue };
            let taker = (0..model.end_effectors.len()).find(|&a| {
                a != b
                    && !now.contains(&a)
                    && at_end(a).is_some_and(|ca| {
                        centre(&ca.points).distance(centre(&cb.points)) < HANDOVER_DISTANCE
                    })
            });
            if let Some(a) = taker {
                if now.len() - leaving > MIN_HOLDS_LEFT {
                    leaving += 1;
                    out.push((j, b, a));
                }
            }
        }
    }
    out
}

/// The capsules (indices into `Model::capsules`) of end-effector `ei`'s end body, the foot or
/// hand that carries its patch: left out of the scene terms while the limb is in contact.
pub fn end_capsules(model: &Model, ei: usize) -> impl Iterator<Item = usize> + '_ {
    let joint = model.frames[model.end_effectors[ei].frame].joint;
    (model.capsules.iter().enumerate())
        .filter(move |(_, c)| c.joint == joint)
        .map(|(i, _)| i)
}

fn centre(points: &[DVec3]) -> DVec3 {
    points.iter().copied().sum::<DVec3>() / points.len().max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::character::rocketbox::{build_rocketbox, RocketboxOptions};
    use crate::data::Data;
    use crate::planner::problem::ContactTarget;
    use crate::planner::repair::patch_fk;

    const URDF: &str = include_str!("../../tests/fixtures/itomp/rocketbox_male.urdf");

    /// Two identical key poses with the given limbs in contact where the standing pose puts them.
    fn standing_on(model: &Model, limbs: &[Limb]) -> Vec<RepairedPose> {
        let q = vec![0.0; model.nv()];
        let mut data = Data::new(model);
        crate::algorithm::forward_kinematics(model, &mut data, &q);
        let contacts = limbs
            .iter()
            .map(|&limb| {
                let effector = model
                    .end_effectors
                    .iter()
                    .position(|e| e.limb == limb)
                    .unwrap();
                let fk = patch_fk(model, &data, effector);
                ContactTarget {
                    limb,
                    effector,
                    points: fk.points,
                    normal: -fk.normal,
                }
            })
            .collect();
        vec![RepairedPose { q, contacts }; 2]
    }

    fn rocketbox() -> Model {
        build_rocketbox(URDF, "rocketbox_male.urdf", &RocketboxOptions::default()).unwrap()
    }

    /// Index of `limb`'s end-effector.
    fn effector_of(model: &Model, limb: Limb) -> usize {
        model
            .end_effectors
            .iter()
            .position(|e| e.limb == limb)
            .unwrap()
    }

    fn held_effectors(s: &ContactSchedule) -> Vec<usize> {
        let mut e: Vec<usize> = s.segment_held[0]
            .iter()
            .map(|h| s.points[h.point].effector)
            .collect();
        e.dedup();
        e
    }

    /// Key pose 1 puts the left foot 3 cm from where the right foot stands, and the right foot
    /// leaves after it (climb's key pose 17): the right foot lets go in the last interval before
    /// key pose 1, while both hands stay held; not with only one hand held, nor when the left foot
    /// lands farther than `HANDOVER_DISTANCE` away.
    #[test]
    fn a_limb_whose_spot_another_takes_lets_go_one_interval_early() {
        let model = rocketbox();
        let effector = |limb| effector_of(&model, limb);
        let (lf, rf) = (effector(Limb::LeftFoot), effector(Limb::RightFoot));
        let three = |hands: &[Limb], offset: DVec3| -> Vec<RepairedPose> {
            let limbs: Vec<Limb> = [Limb::RightFoot].iter().chain(hands).copied().collect();
            let p0 = standing_on(&model, &limbs).remove(0);
            let right = p0.contacts[0].clone();
            let left = ContactTarget {
                limb: Limb::LeftFoot,
                effector: lf,
                points: right.points.iter().map(|p| *p + offset).collect(),
                normal: right.normal,
            };
            let mut p1 = p0.clone();
            p1.contacts.push(left.clone());
            let mut p2 = p0.clone();
            p2.contacts[0] = left;
            vec![p0, p1, p2]
        };
        let both_hands = [Limb::LeftHand, Limb::RightHand];
        let near = DVec3::new(0.03, 0.0, 0.0);
        let s = ContactSchedule::new(&model, &three(&both_hands, near), &[], &[]);
        assert_eq!(s.handovers, vec![(0, rf, lf)]);
        let (held, _) = s.per_interval(&[0, 3, 6]);
        let feet = |k: usize| -> Vec<usize> {
            let mut e: Vec<usize> = held[k]
                .iter()
                .map(|h| s.points[h.point].effector)
                .filter(|&e| e == lf || e == rf)
                .collect();
            e.dedup();
            e
        };
        assert_eq!((feet(0), feet(1), feet(2)), (vec![rf], vec![rf], vec![]));
        assert_eq!((feet(3), feet(5)), (vec![lf], vec![lf]));
        assert!((0..6).all(|k| held[k].len() >= 8), "both hands stay held");

        let one_hand = ContactSchedule::new(&model, &three(&[Limb::LeftHand], near), &[], &[]);
        assert!(one_hand.handovers.is_empty());
        let far = DVec3::new(HANDOVER_DISTANCE + 0.01, 0.0, 0.0);
        let apart = ContactSchedule::new(&model, &three(&both_hands, far), &[], &[]);
        assert!(apart.handovers.is_empty());
    }

    #[test]
    fn a_regrasp_releases_its_hold_only_while_two_other_limbs_stay_held() {
        let model = rocketbox();
        let effector = |limb| effector_of(&model, limb);
        let (lf, rf, rh) = (
            effector(Limb::LeftFoot),
            effector(Limb::RightFoot),
            effector(Limb::RightHand),
        );
        let poses = standing_on(&model, &[Limb::LeftFoot, Limb::RightFoot, Limb::RightHand]);

        // No regrasp: all three are held, the hand's chain is not free.
        let s = ContactSchedule::new(&model, &poses, &[], &[]);
        assert_eq!(held_effectors(&s), vec![lf, rf, rh]);
        assert!(s.released.is_empty());

        // The hand regrasps with both feet held: it is free in the segment and carries nothing.
        let s = ContactSchedule::new(&model, &poses, &[], &[(0, rh)]);
        assert_eq!(held_effectors(&s), vec![lf, rf]);
        assert_eq!(s.released, vec![(0, rh)]);
        let hand_chain = &model.end_effectors[rh].chain;
        assert!(model
            .own_chain(rh)
            .all(|j| s.segments[0].free_joints[j] && hand_chain.contains(&j)));
        // Its end capsules still skip the scene where it touches down and lifts off.
        let hand_joint = model.frames[model.end_effectors[rh].frame].joint;
        assert!(model
            .capsules
            .iter()
            .enumerate()
            .filter(|(_, c)| c.joint == hand_joint)
            .all(|(i, _)| s.segments[0].skip_scene_ends[i] && !s.segments[0].skip_scene[i]));

        // Feet and hand all asking to regrasp, or one foot with only one other hold left: nothing
        // is released, so the body is never left without support.
        let s = ContactSchedule::new(&model, &poses, &[], &[(0, lf), (0, rf), (0, rh)]);
        assert_eq!(held_effectors(&s), vec![lf, rf, rh]);
        let two = standing_on(&model, &[Limb::LeftFoot, Limb::RightFoot]);
        let s = ContactSchedule::new(&model, &two, &[], &[(0, lf)]);
        assert_eq!(held_effectors(&s), vec![lf, rf]);
        assert!(s.released.is_empty());
        // A regrasp of another segment changes nothing here.
        let s = ContactSchedule::new(&model, &poses, &[], &[(1, rh)]);
        assert_eq!(held_effectors(&s), vec![lf, rf, rh]);
    }
}
