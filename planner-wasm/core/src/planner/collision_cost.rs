//! The collision cost of one configuration (the paper's Eq. 2) and its exact gradient.
//!
//! C_col(q) = Σ_capsules Σ_pieces max(0, δ − sd)² + Σ_pairs max(0, δ − sd)², where sd is the
//! signed distance (m) of a body capsule to a scene piece or to another body capsule and δ ≥ 0 a
//! safety margin (m): with δ = 0 this is the paper's sum of squared penetration depths; a small
//! δ keeps the optimiser's answer clear of the surfaces by that much, so the reported
//! penetration ends at zero instead of just under the stopping tolerance. Capsules the caller
//! marks (of limbs holding, taking or leaving a contact, which touch the scene by design) are
//! left out of the scene terms, or, given an allowance a ≥ 0, enter them with the margin −a:
//! they cost only deeper than a.
//!
//! Gradient: a capsule's signed distance changes as δsd = n · δp for its closest axis point p and
//! the unit normal n from the obstacle towards it (`crate::collision`), so
//! ∂C/∂q_k = −2 (δ − sd) n · (S_k × p) over the joints k that move the capsule — no finite
//! differences, and only the capsules near an obstacle cost anything.

use glam::DVec3;

use crate::collision::{
    self_collisions, CapsuleSceneQuery, SceneContact, SelfCollisionPairs, SelfContact, WorldCapsule,
};
use crate::data::Data;
use crate::model::Model;
use crate::scene::Scene;

/// Per-thread buffers of the collision cost.
#[derive(Default)]
pub struct CollisionWorkspace {
    /// World capsules of the current configuration, in `Model::capsules` order.
    pub capsules: Vec<WorldCapsule>,
    query: CapsuleSceneQuery,
    scene_contacts: Vec<SceneContact>,
    self_contacts: Vec<SelfContact>,
}

/// What one evaluation found.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CollisionReport {
    /// The cost C_col (m²).
    pub cost: f64,
    /// Deepest penetration of a body capsule into the scene (m, ≥ 0; margin not included).
    pub scene_penetration: f64,
    /// Deepest penetration between two body capsules (m, ≥ 0).
    pub self_penetration: f64,
}

/// The collision terms of one configuration.
pub struct CollisionCost<'a> {
    /// The character.
    pub model: &'a Model,
    /// The scene.
    pub scene: &'a Scene,
    /// Capsule pairs tested for self collision.
    pub pairs: &'a SelfCollisionPairs,
    /// Safety margin δ (m, ≥ 0).
    pub margin: f64,
    /// Weight of the self-collision terms relative to the scene terms.
    pub self_weight: f64,
    /// Depth (m, ≥ 0) the capsules `skip_scene` marks may reach before they cost anything
    /// (infinite: they never do): their scene terms are max(0, depth − allowance)², left out of
    /// `CollisionReport::scene_penetration`.
    pub skipped_allowance: f64,
}

/// `CollisionCost::skipped_allowance` of a `contact_limb_allowance` setting (phases 2 and 3):
/// infinite (the capsules never cost) when it is `None`, negative or NaN.
pub(crate) fn skipped_allowance(setting: Option<f64>) -> f64 {
    setting.filter(|a| *a >= 0.0).unwrap_or(f64::INFINITY)
}

impl CollisionCost<'_> {
    /// Evaluates the cost at the configuration whose forward kinematics is in `data`
    /// (`forward_kinematics` must have run). Capsules with `skip_scene[i]` set (those of limbs in
    /// active contact, which touch the scene by design) are left out of the scene terms, or
    /// cost only beyond `skipped_allowance`.
    /// When `grad` is given (length nv), `scale · ∂C/∂q` is added to it.
    pub fn evaluate(
        &self,
        data: &Data,
        skip_scene: &[bool],
        ws: &mut CollisionWorkspace,
        mut grad: Option<(&mut [f64], f64)>,
    ) -> CollisionReport {
        let model = self.model;
        let mut report = CollisionReport::default();
        self.for_each_term(data, skip_scene, ws, |t| {
            report.cost += t.weight * t.gap * t.gap;
            if t.other.is_some() {
                report.self_penetration = report.self_penetration.max(t.depth);
            } else if !t.skipped {
                report.scene_penetration = report.scene_penetration.max(t.depth);
            }
            if let Some((g, scale)) = grad.as_mut() {
                let s = -2.0 * t.gap * t.weight * *scale;
                add_point_gradient(model, data, t.joint, t.point, t.normal, s, g);
                if let Some((joint, point)) = t.other {
                    add_point_gradient(model, data, joint, point, -t.normal, s, g);
                }
            }
        });
        report
    }

    /// Adds `scale ·` the Gauss-Newton diagonal of the cost, 2 Σ_terms w (∂sd/∂q_k)², to `diag`
    /// (nv) at the configuration whose forward kinematics is in `data`; `row` is scratch (nv).
    pub fn curvature(
        &self,
        data: &Data,
        skip_scene: &[bool],
        ws: &mut CollisionWorkspace,
        scale: f64,
        row: &mut [f64],
        diag: &mut [f64],
    ) {
        let model = self.model;
        self.for_each_term(data, skip_scene, ws, |t| {
            row.iter_mut().for_each(|v| *v = 0.0);
            add_point_gradient(model, data, t.joint, t.point, t.normal, 1.0, row);
            if let Some((joint, point)) = t.other {
                add_point_gradient(model, data, joint, point, -t.normal, 1.0, row);
            }
            for (d, r) in diag.iter_mut().zip(row.iter()) {
                *d += 2.0 * t.weight * scale * r * r;
            }
        });
    }

    /// Deepest penetration (m, ≥ 0) into the scene of the capsules `skip_scene` leaves out of the
    /// cost (those of limbs holding, taking or leaving a contact), at the configuration whose
    /// forward kinematics is in `data`: what `evaluate` does not see.
    pub fn skipped_scene_penetration(
        &self,
        data: &Data,
        skip_scene: &[bool],
        ws: &mut CollisionWorkspace,
    ) -> f64 {
        self.model
            .capsules
            .iter()
            .zip(skip_scene)
            .filter(|(_, &skip)| skip)
            .map(|(c, _)| ws.query.depth(self.scene, &WorldCapsule::of_body(c, data)))
            .fold(0.0, f64::max)
    }

    /// Calls `f` with every term inside the margin: scene pieces first, then capsule pairs.
    fn for_each_term(
        &self,
        data: &Data,
        skip_scene: &[bool],
        ws: &mut CollisionWorkspace,
        mut f: impl FnMut(&Term),
    ) {
        let model = self.model;
        ws.capsules.clear();
        ws.capsules.extend(
            model
                .capsules
                .iter()
                .map(|c| WorldCapsule::of_body(c, data)),
        );
        for (i, cap) in ws.capsules.iter().enumerate() {
            let skipped = skip_scene.get(i).copied().unwrap_or(false);
            let margin = if skipped {
                if !self.skipped_allowance.is_finite() {
                    continue;
                }
                -self.skipped_allowance
            } else {
                self.margin
            };
            ws.query
                .contacts(self.scene, cap, margin.max(0.0), &mut ws.scene_contacts);
            for c in &ws.scene_contacts {
                let gap = margin - c.signed_distance;
                if gap > 0.0 {
                    f(&Term {
                        gap,
                        skipped,
                        weight: 1.0,
                        depth: c.depth,
                        joint: model.capsules[i].joint,
                        point: c.axis_point,
                        normal: c.normal,
                        other: None,
                    });
                }
            }
        }
        self_collisions(self.pairs, &ws.capsules, self.margin, &mut ws.self_contacts);
        for sc in &ws.self_contacts {
            let c = &sc.contact;
            let gap = self.margin - c.signed_distance;
            if gap > 0.0 {
                f(&Term {
                    gap,
                    skipped: false,
                    weight: self.self_weight,
                    depth: c.depth,
                    joint: model.capsules[sc.i].joint,
                    point: c.axis_point_i,
                    normal: c.normal,
                    other: Some((model.capsules[sc.j].joint, c.axis_point_j)),
                });
            }
        }
    }
}

/// One term of the cost: a capsule closer than the margin to a scene piece or to another
/// capsule. Its signed distance changes as n · (δp − δp_other).
struct Term {
    /// Margin minus signed distance (m, > 0).
    gap: f64,
    /// A capsule `skip_scene` marks (deeper than the allowance): not reported as penetration.
    skipped: bool,
    weight: f64,
    /// Penetration depth (m, ≥ 0; margin not included).
    depth: f64,
    /// The capsule's joint and its closest axis point (world, m).
    joint: usize,
    point: DVec3,
    /// Unit normal from the obstacle towards the capsule (world).
    normal: DVec3,
    /// For a pair: the other capsule's joint and closest axis point.
    other: Option<(usize, DVec3)>,
}

/// Adds `scale · dir · ∂p/∂q` to `grad` (nv) for the world point `p` moving with the body of
/// `joint`: column k is `S_k × p` for each joint k on the path to the root.
pub fn add_point_gradient(
    model: &Model,
    data: &Data,
    joint: usize,
    p: DVec3,
    dir: DVec3,
    scale: f64,
    grad: &mut [f64],
) {
    let mut k = Some(joint);
    while let Some(j) = k {
        grad[j] += scale * dir.dot(data.s[j].point_velocity(p));
        k = model.joints[j].parent;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithm::forward_kinematics;
    use crate::rng::SplitMix64;
    use crate::test_models::random_humanoid;

    /// The test humanoid with a capsule on every body, standing over a ground half-space that
    /// some capsules penetrate.
    fn setup() -> (Model, Scene) {
        let model = crate::test_models::with_body_capsules(random_humanoid(3));
        let scene = Scene::ground_plane(0.6).unwrap();
        (model, scene)
    }

    #[test]
    fn gradient_matches_finite_differences() {
        // With every capsule counted, and with every other capsule skipped but costing beyond
        // an allowance (per-capsule margins of 0.02 and −0.01 m).
        let (model, scene) = setup();
        let pairs = SelfCollisionPairs::from_exclusions(model.capsules.len(), &[]);
        let n = model.capsules.len();
        for (skip, allowance) in [
            (vec![false; n], f64::INFINITY),
            ((0..n).map(|i| i % 2 == 0).collect::<Vec<_>>(), 0.01),
        ] {
            let cost = CollisionCost {
                model: &model,
                scene: &scene,
                pairs: &pairs,
                margin: 0.02,
                self_weight: 0.5,
                skipped_allowance: allowance,
            };
            let mut rng = SplitMix64::new(11);
            let mut data = Data::new(&model);
            let mut ws = CollisionWorkspace::default();
            let (mut checked, mut allowed_terms) = (0, 0);
            for _ in 0..6 {
                let mut q = vec![0.0; model.nv()];
                rng.fill(&mut q, 0.6);
                q[2] = 0.9;
                forward_kinematics(&model, &mut data, &q);
                let mut g = vec![0.0; model.nv()];
                let r = cost.evaluate(&data, &skip, &mut ws, Some((&mut g, 1.0)));
                if r.cost == 0.0 {
                    continue;
                }
                checked += 1;
                let never = CollisionCost {
                    skipped_allowance: f64::INFINITY,
                    ..cost
                };
                if r.cost > never.evaluate(&data, &skip, &mut ws, None).cost {
                    allowed_terms += 1;
                }
                let h = 1e-6;
                for k in 0..model.nv() {
                    let mut qp = q.clone();
                    qp[k] += h;
                    forward_kinematics(&model, &mut data, &qp);
                    let cp = cost.evaluate(&data, &skip, &mut ws, None).cost;
                    qp[k] -= 2.0 * h;
                    forward_kinematics(&model, &mut data, &qp);
                    let cm = cost.evaluate(&data, &skip, &mut ws, None).cost;
                    let fd = (cp - cm) / (2.0 * h);
                    assert!(
                        (fd - g[k]).abs() <= 1e-5 * (1.0 + g[k].abs()),
                        "allowance {allowance}, joint {k}: analytic {} vs fd {fd}",
                        g[k]
                    );
                }
            }
            assert!(
                checked >= 3,
                "the poses must collide for the test to mean anything"
            );
            assert!(
                allowance.is_infinite() || allowed_terms >= 3,
                "skipped capsules must reach beyond the allowance: {allowed_terms} poses"
            );
        }
    }

    #[test]
    fn reports_penetration_depths_and_skips_contact_limbs() {
        let (model, scene) = setup();
        let pairs = SelfCollisionPairs::from_exclusions(model.capsules.len(), &[]);
        let cost = CollisionCost {
            model: &model,
            scene: &scene,
            pairs: &pairs,
            margin: 0.0,
            self_weight: 1.0,
            skipped_allowance: f64::INFINITY,
        };
        let mut data = Data::new(&model);
        let mut q = vec![0.0; model.nv()];
        q[2] = 0.5;
        forward_kinematics(&model, &mut data, &q);
        let mut ws = CollisionWorkspace::default();
        let r = cost.evaluate(&data, &vec![false; model.capsules.len()], &mut ws, None);
        // The deepest capsule point below z = 0.6 is its lowest end point minus the radius.
        let lowest = ws
            .capsules
            .iter()
            .map(|c| c.a.z.min(c.b.z) - c.radius)
            .fold(f64::INFINITY, f64::min);
        assert!(
            (r.scene_penetration - (0.6 - lowest)).abs() < 1e-9,
            "{} vs {}",
            r.scene_penetration,
            0.6 - lowest
        );
        let r_skip = cost.evaluate(&data, &vec![true; model.capsules.len()], &mut ws, None);
        assert_eq!(r_skip.scene_penetration, 0.0);
        // Skipped capsules beyond the allowance cost (depth − allowance)² more (the self terms
        // are the same), and are not reported.
        let allowed = CollisionCost {
            skipped_allowance: 0.01,
            ..cost
        };
        let all = vec![true; model.capsules.len()];
        let r_allowed = allowed.evaluate(&data, &all, &mut ws, None);
        assert_eq!(r_allowed.scene_penetration, 0.0);
        let expected: f64 = ws
            .capsules
            .iter()
            .map(|c| {
                (0.6 - (c.a.z.min(c.b.z) - c.radius) - 0.01)
                    .max(0.0)
                    .powi(2)
            })
            .sum();
        assert!(
            expected > 0.0 && (r_allowed.cost - r_skip.cost - expected).abs() < 1e-12,
            "{} vs {expected}",
            r_allowed.cost - r_skip.cost
        );
    }
}
