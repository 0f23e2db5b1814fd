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

use glam::DVec3;

use crate::model::{Limb, Model};
use crate::planner::collision_free::SegmentFreedom;
use crate::planner::full_dof::{BodyPoint, HeldContact};
use crate::planner::problem::RepairedPose;

/// Two targets of a limb at consecutive poses closer than this (m) are the same hold.
pub const HOLD_TOLERANCE: f64 = 0.02;

/// The schedule of a plan.
#[derive(Clone, Debug)]
pub struct ContactSchedule {
    /// Every contact point of every end-effector, effector-major.
    pub points: Vec<BodyPoint>,
    /// Per segment: phase-2 freedom.
    pub segments: Vec<SegmentFreedom>,
    /// Per segment: the held contacts.
    pub segment_held: Vec<Vec<HeldContact>>,
    /// Per segment: capsules skipped in the scene terms in its interior intervals, and in its
    /// first and last interval (which also skip the capsules of limbs touching down or lifting off).
    pub segment_skip: Vec<Vec<bool>>,
    pub segment_skip_ends: Vec<Vec<bool>>,
}

impl ContactSchedule {
    /// The schedule of the repaired key poses; the contacts of the limbs in `grips` are grips.
    pub fn new(model: &Model, poses: &[RepairedPose], grips: &[Limb]) -> ContactSchedule {
        let mut points = vec![];
        let mut first_point = vec![];
        for (ei, ee) in model.end_effectors.iter().enumerate() {
            first_point.push(points.len());
            let fr = &model.frames[ee.frame];
            for cp in &ee.contact_points {
                points.push(BodyPoint {
                    effector: ei,
                    joint: fr.joint,
                    local: fr.placement.transform_point3(*cp),
                });
            }
        }
        let end_capsules = |ei: usize| -> Vec<usize> {
            let joint = model.frames[model.end_effectors[ei].frame].joint;
            model
                .capsules
                .iter()
                .enumerate()
                .filter(|(_, c)| c.joint == joint)
                .map(|(i, _)| i)
                .collect()
        };
        let nv = model.nv();
        let ncap = model.capsules.len();
        let (mut segments, mut segment_held, mut segment_skip, mut segment_skip_ends) =
            (vec![], vec![], vec![], vec![]);
        for w in poses.windows(2) {
            let mut free = vec![false; nv];
            let mut held = vec![];
            let mut skip = vec![false; ncap];
            let mut skip_ends = vec![false; ncap];
            for (ei, ee) in model.end_effectors.iter().enumerate() {
                let a = w[0].contacts.iter().find(|c| c.effector == ei);
                let b = w[1].contacts.iter().find(|c| c.effector == ei);
                let is_held = match (a, b) {
                    (Some(a), Some(b)) => {
                        centre(&a.points).distance(centre(&b.points)) < HOLD_TOLERANCE
                    }
                    _ => false,
                };
                if is_held {
                    let a = a.expect("held implies active");
                    for (k, target) in a.points.iter().enumerate() {
                        held.push(HeldContact {
                            point: first_point[ei] + k,
                            target: *target,
                            normal: a.normal,
                            grip: grips.contains(&ee.limb),
                        });
                    }
                    for c in end_capsules(ei) {
                        skip[c] = true;
                        skip_ends[c] = true;
                    }
                } else {
                    for &j in &ee.chain {
                        free[j] = true;
                    }
                    if a.is_some() || b.is_some() {
                        for c in end_capsules(ei) {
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
                skip_scene: skip_ends.clone(),
            });
            segment_held.push(held);
            segment_skip.push(skip);
            segment_skip_ends.push(skip_ends);
        }
        ContactSchedule {
            points,
            segments,
            segment_held,
            segment_skip,
            segment_skip_ends,
        }
    }

    /// Per keyframe interval: held contacts and skipped capsules, given the keyframe index of
    /// each key pose.
    pub fn per_interval(&self, key_keyframes: &[usize]) -> (Vec<Vec<HeldContact>>, Vec<Vec<bool>>) {
        let mut held = vec![];
        let mut skip = vec![];
        for (j, w) in key_keyframes.windows(2).enumerate() {
            for k in w[0]..w[1] {
                held.push(self.segment_held[j].clone());
                let end = k == w[0] || k + 1 == w[1];
                skip.push(if end {
                    self.segment_skip_ends[j].clone()
                } else {
                    self.segment_skip[j].clone()
                });
            }
        }
        (held, skip)
    }
}

fn centre(points: &[DVec3]) -> DVec3 {
    points.iter().copied().sum::<DVec3>() / points.len().max(1) as f64
}
