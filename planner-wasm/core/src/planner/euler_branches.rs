//! Choosing between the two Euler-angle solutions of a three-axis joint.
//!
//! A three-axis joint written as a chain of three revolute joints with orthogonal axes (a
//! shoulder z-y-x, the root's x-y-z) reaches every orientation with two angle triples:
//! (a, b, c) and (a + π, π − b, c + π) (for a Tait-Bryan sequence; the middle sign depends on the
//! axes and is checked numerically). Key-pose files mix the two from pose to pose (the ITOMP
//! climb poses swing a shoulder by up to 4.5 rad between consecutive poses for the same arm
//! pose), and joint-space interpolation then whirls the limb through a full turn. Per chain and
//! pose, this picks the triple closest to the previous pose, or for the first pose the one within
//! (or nearest) the joint limits.

use glam::{DMat3, DQuat};

use crate::model::{JointKind, Model};

/// Three consecutive revolute joints with coincident origins and orthogonal axes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EulerChain {
    /// Joint indices, parent first.
    pub joints: [usize; 3],
}

/// The Euler chains of a model.
pub fn euler_chains(model: &Model) -> Vec<EulerChain> {
    let mut out = vec![];
    let n = model.nv();
    let mut i = 0;
    while i + 2 < n {
        let (a, b, c) = (i, i + 1, i + 2);
        let j = &model.joints;
        let revolute = [a, b, c].iter().all(|&k| j[k].kind == JointKind::Revolute);
        let linked = j[b].parent == Some(a) && j[c].parent == Some(b);
        let coincident = [b, c]
            .iter()
            .all(|&k| j[k].placement.translation.length() < 1e-12);
        if revolute && linked && coincident {
            // Axes of b and c in a's frame.
            let rb = j[b].placement.matrix3;
            let ax = [
                j[a].axis,
                rb * j[b].axis,
                rb * j[c].placement.matrix3 * j[c].axis,
            ];
            let orthogonal = ax[0].dot(ax[1]).abs() < 1e-9
                && ax[1].dot(ax[2]).abs() < 1e-9
                && ax[0].dot(ax[2]).abs() < 1e-9;
            if orthogonal {
                out.push(EulerChain { joints: [a, b, c] });
                i += 3;
                continue;
            }
        }
        i += 1;
    }
    out
}

fn chain_rotation(model: &Model, chain: &EulerChain, q: [f64; 3]) -> DMat3 {
    let mut r = DMat3::IDENTITY;
    for (k, &j) in chain.joints.iter().enumerate() {
        let joint = &model.joints[j];
        let p = if k == 0 {
            DMat3::IDENTITY
        } else {
            joint.placement.matrix3
        };
        r = r * p * DMat3::from_quat(DQuat::from_axis_angle(joint.axis, q[k]));
    }
    r
}

/// The other angle triple of `chain` giving the same rotation as `q`, if the chain has one of
/// the Tait-Bryan forms.
pub fn alternative(model: &Model, chain: &EulerChain, q: [f64; 3]) -> Option<[f64; 3]> {
    use std::f64::consts::PI;
    let target = chain_rotation(model, chain, q);
    let candidates = [
        [q[0] + PI, PI - q[1], q[2] + PI],
        [q[0] + PI, -PI - q[1], q[2] + PI],
        [q[0] + PI, -q[1], q[2] + PI],
    ];
    candidates.into_iter().find(|c| {
        let r = chain_rotation(model, chain, *c);
        (0..3).all(|i| (r.col(i) - target.col(i)).length() < 1e-9)
    })
}

/// Per chain, replaces `q`'s triple by its alternative when that is closer to `prev` (after
/// shifting each angle by the multiple of 2π nearest `prev`), or, without `prev`, when it
/// violates the joint limits less. Returns the first joint of every chain switched.
pub fn choose_branches(
    model: &Model,
    chains: &[EulerChain],
    q: &mut [f64],
    prev: Option<&[f64]>,
) -> Vec<usize> {
    let tau = std::f64::consts::TAU;
    let mut switched = vec![];
    for chain in chains {
        let [a, b, c] = chain.joints;
        let cur = [q[a], q[b], q[c]];
        if cur.iter().any(|v| !v.is_finite()) {
            continue;
        }
        let Some(alt) = alternative(model, chain, cur) else {
            continue;
        };
        let score = |t: [f64; 3]| -> f64 {
            match prev {
                Some(p) => (0..3)
                    .map(|k| {
                        let d = t[k] - p[chain.joints[k]];
                        let d = d - (d / tau).round() * tau;
                        d * d
                    })
                    .sum(),
                None => (0..3)
                    .map(|k| {
                        let l = &model.joints[chain.joints[k]].limits;
                        let v = t[k] - (t[k] / tau).round() * tau;
                        (l.lower - v).max(v - l.upper).max(0.0)
                    })
                    .sum(),
            }
        };
        if score(alt) + 1e-9 < score(cur) {
            q[a] = alt[0];
            q[b] = alt[1];
            q[c] = alt[2];
            switched.push(a);
        }
    }
    switched
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;
    use crate::test_models::random_humanoid;

    #[test]
    fn the_alternative_triple_gives_the_same_rotation() {
        let model = crate::character::rocketbox::build_rocketbox(
            include_str!("../../tests/fixtures/itomp/rocketbox_male.urdf"),
            "rocketbox_male.urdf",
            &Default::default(),
        )
        .unwrap();
        let chains = euler_chains(&model);
        // The root rotation, the torso, the head, and per arm the shoulder and wrist, per leg
        // the hip and ankle.
        assert!(chains.len() >= 9, "{} chains", chains.len());
        let mut rng = SplitMix64::new(4);
        for chain in &chains {
            for _ in 0..20 {
                let q = [
                    rng.range(-3.0, 3.0),
                    rng.range(-1.5, 1.5),
                    rng.range(-3.0, 3.0),
                ];
                let alt =
                    alternative(&model, chain, q).expect("Tait-Bryan chains have an alternative");
                let (r0, r1) = (
                    chain_rotation(&model, chain, q),
                    chain_rotation(&model, chain, alt),
                );
                assert!((0..3).all(|i| (r0.col(i) - r1.col(i)).length() < 1e-9));
                assert!((alt[1] - q[1]).abs() > 1e-6, "a different triple");
            }
        }
    }

    #[test]
    fn picks_the_branch_nearest_the_previous_pose() {
        let model = crate::character::rocketbox::build_rocketbox(
            include_str!("../../tests/fixtures/itomp/rocketbox_male.urdf"),
            "rocketbox_male.urdf",
            &Default::default(),
        )
        .unwrap();
        let chains = euler_chains(&model);
        let ch = chains[chains.len() / 2];
        let nv = model.nv();
        let mut prev = vec![0.0; nv];
        prev[ch.joints[0]] = 0.2;
        prev[ch.joints[1]] = 0.3;
        prev[ch.joints[2]] = -0.1;
        // The same orientation written with the other triple.
        let alt = alternative(&model, &ch, [0.25, 0.35, -0.05]).unwrap();
        let mut q = prev.clone();
        for k in 0..3 {
            q[ch.joints[k]] = alt[k];
        }
        let switched = choose_branches(&model, &chains, &mut q, Some(&prev));
        assert_eq!(switched, vec![ch.joints[0]]);
        let tau = std::f64::consts::TAU;
        for (k, want) in [0.25, 0.35, -0.05].iter().enumerate() {
            let v = q[ch.joints[k]];
            assert!(
                ((v - want) / tau - ((v - want) / tau).round()).abs() * tau < 1e-9,
                "joint {k}: {v} vs {want}"
            );
        }
        // A random tree has no such chains to switch wrongly.
        let m2 = random_humanoid(1);
        let mut q2 = vec![0.1; m2.nv()];
        let c2 = euler_chains(&m2);
        let before = q2.clone();
        choose_branches(&m2, &c2, &mut q2, Some(&before));
        assert_eq!(q2, before);
    }
}
