//! Static balance of one pose: can its active contacts hold the character still?
//!
//! At rest the contact forces must cancel gravity: total force `(0, 0, m|g|)` (N, world) and zero
//! moment about the centre of mass G. The forces are solved inside friction pyramids, pushing
//! only (`contact_forces::solve_contact_forces`, the same solve the planner's metrics use). The
//! pose is **balanced** when the remaining residual is within `tolerance` of the body weight
//! (force) and of the body weight times 0.1 m (moment).
//!
//! When it is not, the verdict says why, trying the explanations in this order:
//! 1. `NoContact`: no limb is in contact;
//! 2. `ComOutsideSupport`: every contact is on near-horizontal ground (normals within 25° of up)
//!    and G's ground projection lies outside the support polygon (the convex hull of the contact
//!    points); `com_margin_m` says how far;
//! 3. `LeavesCone`: with unlimited friction (μ = 10) the contacts would balance it, so some force
//!    has to leave its friction cone: the limb whose force is most tangential is named;
//! 4. `WouldPull`: with pulling allowed (each contact also gets the mirrored pyramid) they would
//!    balance it: the limb whose normal force is most negative is named;
//! 5. `CannotHoldMoment`: even pulling with unlimited friction leaves a moment (contacts on one
//!    point or line).
//!
//! Units: m, N, N·m, world frame (z up). Contact normals are the patch normals reversed (after
//! the repair or a drag snaps a patch onto its surface, that is the surface normal).

use glam::DVec3;
use serde::Serialize;

use crate::algorithm::{center_of_mass, forward_kinematics};
use crate::data::Data;
use crate::error::{Error, Result};
use crate::model::{Limb, Model};
use crate::planner::contact_forces::{
    solve_contact_forces, ContactPoint, ForceSettings, ForceWorkspace,
};
use crate::planner::repair::patch_fk;

/// Why a pose is or is not statically balanced (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Verdict {
    /// The contacts hold the pose with pushing forces inside their cones.
    Balanced,
    /// No limb is in contact.
    NoContact,
    /// Ground contacts only, and the centre of mass is outside their support polygon.
    ComOutsideSupport,
    /// It would balance only with more friction than μ: `limb`'s force leaves its cone.
    LeavesCone { limb: Limb },
    /// It would balance only if `limb` pulled on its surface.
    WouldPull { limb: Limb },
    /// The contacts cannot produce the moment gravity needs about the centre of mass.
    CannotHoldMoment,
}

/// One contact point of the answer.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BalancePoint {
    /// The limb it belongs to.
    pub limb: Limb,
    /// Position (m, world).
    pub position: DVec3,
    /// Unit surface normal, into the character (world).
    pub normal: DVec3,
    /// Force the surface exerts on the character (N, world), from the friction-pyramid solve.
    pub force: DVec3,
    /// The limb grips: the force may pull and point any way (no friction cone).
    pub grip: bool,
}

/// The static balance of a pose.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StaticBalance {
    /// Whether the contacts hold the pose still.
    pub balanced: bool,
    /// Why (or why not).
    pub verdict: Verdict,
    /// One plain sentence for the user.
    pub explanation: String,
    /// Body weight m|g| (N), payloads included.
    pub weight_n: f64,
    /// Centre of mass (m, world).
    pub com: DVec3,
    /// Support polygon (convex hull of the contact points, counter-clockwise seen from above, at
    /// the mean contact height; m, world) when every contact is on near-horizontal ground;
    /// otherwise empty.
    pub support_polygon: Vec<DVec3>,
    /// Signed horizontal distance (m) from G's projection to the support polygon's boundary,
    /// positive inside; `None` when there is no polygon.
    pub com_margin_m: Option<f64>,
    /// The active contact points with their forces.
    pub points: Vec<BalancePoint>,
    /// Σ f − (0, 0, m|g|) (N).
    pub force_residual: DVec3,
    /// Σ (p − G) × f (N·m).
    pub moment_residual: DVec3,
    /// |force residual| as a percentage of the weight.
    pub residual_pct_weight: f64,
}

/// Cosine of the largest angle from "up" of a ground contact's normal (25°).
const GROUND_MIN_COS: f64 = 0.906;
/// Friction coefficient standing for "unlimited".
const LARGE_FRICTION: f64 = 10.0;
/// Lever arm (m) that turns the weight into the moment tolerance.
const MOMENT_ARM: f64 = 0.1;

/// The static balance of configuration `q` (nv) with the limbs in `active` in contact, friction
/// `mu`, the limbs in `grips` gripping (their forces may pull). `tolerance` is the fraction of the
/// weight the residual may reach (e.g. 0.01).
pub fn static_balance(
    model: &Model,
    q: &[f64],
    active: &[Limb],
    grips: &[Limb],
    mu: f64,
    tolerance: f64,
) -> Result<StaticBalance> {
    if q.len() != model.nv() || q.iter().any(|v| !v.is_finite()) {
        return Err(Error::new(
            "static balance",
            "q",
            format!("needs {} finite values, got {}", model.nv(), q.len()),
        ));
    }
    if !(mu.is_finite() && mu >= 0.0 && tolerance.is_finite() && tolerance > 0.0) {
        return Err(Error::new(
            "static balance",
            "settings",
            "friction must be finite and >= 0, tolerance > 0",
        ));
    }
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, q);
    let com = center_of_mass(model, &mut data, q);
    let weight = model.total_mass() * model.gravity.length();

    let mut limbs = Vec::new();
    let mut points = Vec::new();
    for (e, ee) in model.end_effectors.iter().enumerate() {
        if !active.contains(&ee.limb) || ee.contact_points.is_empty() {
            continue;
        }
        let fk = patch_fk(model, &data, e);
        for p in fk.points {
            limbs.push(ee.limb);
            points.push(ContactPoint {
                position: p,
                normal: -fk.normal,
                friction: mu,
                grip: grips.contains(&ee.limb),
            });
        }
    }

    let required = -model.gravity * model.total_mass();
    let mut ws = ForceWorkspace::default();
    let settings = ForceSettings::default();
    let solve = |pts: &[ContactPoint], ws: &mut ForceWorkspace| {
        solve_contact_forces(pts, com, required, DVec3::ZERO, weight, &settings, ws)
    };
    let holds = |f: DVec3, m: DVec3| {
        f.length() <= tolerance * weight && m.length() <= tolerance * weight * MOMENT_ARM
    };
    let sol = solve(&points, &mut ws);

    let ground = !points.is_empty() && points.iter().all(|p| p.normal.z >= GROUND_MIN_COS);
    let (support_polygon, com_margin_m) = if ground {
        let hull = convex_hull_xy(&points.iter().map(|p| p.position).collect::<Vec<_>>());
        let z = points.iter().map(|p| p.position.z).sum::<f64>() / points.len() as f64;
        let margin = signed_margin_xy(&hull, com);
        (
            hull.into_iter().map(|p| DVec3::new(p.x, p.y, z)).collect(),
            Some(margin),
        )
    } else {
        (vec![], None)
    };

    let verdict = if points.is_empty() {
        Verdict::NoContact
    } else if holds(sol.force_residual, sol.moment_residual) {
        Verdict::Balanced
    } else if com_margin_m.is_some_and(|m| m < 0.0) {
        Verdict::ComOutsideSupport
    } else {
        let slippery: Vec<ContactPoint> = points
            .iter()
            .map(|p| ContactPoint {
                friction: LARGE_FRICTION,
                ..*p
            })
            .collect();
        let wide = solve(&slippery, &mut ws);
        if holds(wide.force_residual, wide.moment_residual) {
            let worst = (0..points.len()).max_by(|&a, &b| {
                tangential_ratio(wide.forces[a], points[a].normal)
                    .total_cmp(&tangential_ratio(wide.forces[b], points[b].normal))
            });
            Verdict::LeavesCone {
                limb: limbs[worst.unwrap_or(0)],
            }
        } else {
            let mirrored: Vec<ContactPoint> = slippery
                .iter()
                .chain(slippery.iter())
                .enumerate()
                .map(|(i, p)| ContactPoint {
                    normal: if i < points.len() {
                        p.normal
                    } else {
                        -p.normal
                    },
                    ..*p
                })
                .collect();
            let pull = solve(&mirrored, &mut ws);
            if holds(pull.force_residual, pull.moment_residual) {
                let n = points.len();
                let normal_force =
                    |i: usize| (pull.forces[i] + pull.forces[i + n]).dot(points[i].normal);
                let worst = (0..n).min_by(|&a, &b| normal_force(a).total_cmp(&normal_force(b)));
                Verdict::WouldPull {
                    limb: limbs[worst.unwrap_or(0)],
                }
            } else {
                Verdict::CannotHoldMoment
            }
        }
    };
    let explanation = explain(verdict, com_margin_m, mu);
    Ok(StaticBalance {
        balanced: verdict == Verdict::Balanced,
        verdict,
        explanation,
        weight_n: weight,
        com,
        support_polygon,
        com_margin_m,
        points: limbs
            .iter()
            .zip(&points)
            .zip(&sol.forces)
            .map(|((&limb, p), &force)| BalancePoint {
                limb,
                position: p.position,
                normal: p.normal,
                force,
                grip: p.grip,
            })
            .collect(),
        force_residual: sol.force_residual,
        moment_residual: sol.moment_residual,
        residual_pct_weight: 100.0 * sol.force_residual.length() / weight.max(1e-12),
    })
}

fn tangential_ratio(f: DVec3, n: DVec3) -> f64 {
    let fn_ = f.dot(n);
    (f - n * fn_).length() / fn_.max(1e-9)
}

fn explain(v: Verdict, margin: Option<f64>, mu: f64) -> String {
    match v {
        Verdict::Balanced => match margin {
            // Only gripping hands can hold a centre of mass outside the polygon.
            Some(m) if m < 0.0 => format!(
                "Balanced: the gripping hands hold the centre of mass {:.0} cm outside the support polygon.",
                -m * 100.0
            ),
            Some(m) => format!(
                "Balanced: the centre of mass is {:.0} cm inside the support polygon.",
                m * 100.0
            ),
            None => "Balanced: the contacts hold the body (pushing ones within their friction cones).".into(),
        },
        Verdict::NoContact => "Not balanced: nothing supports the body (no contact is on).".into(),
        Verdict::ComOutsideSupport => format!(
            "Not balanced: the centre of mass is {:.0} cm outside the support polygon.",
            -margin.unwrap_or(0.0) * 100.0
        ),
        Verdict::LeavesCone { limb } => format!(
            "Not balanced: the {} would need more friction than μ = {mu} (its force leaves the cone).",
            limb.label()
        ),
        Verdict::WouldPull { limb } => format!(
            "Not balanced: the {} would have to pull on its surface.",
            limb.label()
        ),
        Verdict::CannotHoldMoment => {
            "Not balanced: the contacts cannot stop the body from tipping (they lie on a point or a line).".into()
        }
    }
}

/// Convex hull of the points' (x, y), counter-clockwise, collinear points dropped (Andrew's
/// monotone chain). Fewer than three distinct points give those points.
pub fn convex_hull_xy(points: &[DVec3]) -> Vec<DVec3> {
    let mut p: Vec<DVec3> = points.iter().map(|v| DVec3::new(v.x, v.y, 0.0)).collect();
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup_by(|a, b| (*a - *b).length() < 1e-9);
    if p.len() < 3 {
        return p;
    }
    let cross =
        |o: DVec3, a: DVec3, b: DVec3| (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
    let mut hull: Vec<DVec3> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &DVec3>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &v in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], v) <= 1e-12
            {
                hull.pop();
            }
            hull.push(v);
        }
        hull.pop();
    }
    hull
}

/// Signed distance (m) in the xy plane from `c` to the boundary of the counter-clockwise convex
/// polygon `hull`, positive inside. A polygon of one or two points has no inside (negative: the
/// distance to the point or segment).
pub fn signed_margin_xy(hull: &[DVec3], c: DVec3) -> f64 {
    let c = DVec3::new(c.x, c.y, 0.0);
    let seg_dist = |a: DVec3, b: DVec3| {
        let ab = b - a;
        let t = ((c - a).dot(ab) / ab.length_squared().max(1e-18)).clamp(0.0, 1.0);
        (c - (a + ab * t)).length()
    };
    match hull.len() {
        0 => f64::NEG_INFINITY,
        1 => -(c - hull[0]).length(),
        2 => -seg_dist(hull[0], hull[1]),
        n => {
            let mut inside = true;
            let mut d = f64::INFINITY;
            for i in 0..n {
                let (a, b) = (hull[i], hull[(i + 1) % n]);
                let side = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
                inside &= side >= 0.0;
                d = d.min(seg_dist(a, b));
            }
            if inside {
                d
            } else {
                -d
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_a_square_with_an_inner_point() {
        let pts: Vec<DVec3> = [
            (0., 0.),
            (1., 0.),
            (1., 1.),
            (0., 1.),
            (0.5, 0.5),
            (1., 0.5),
        ]
        .iter()
        .map(|&(x, y)| DVec3::new(x, y, 0.3))
        .collect();
        let h = convex_hull_xy(&pts);
        assert_eq!(h.len(), 4, "{h:?}");
        assert!((signed_margin_xy(&h, DVec3::new(0.5, 0.5, 9.0)) - 0.5).abs() < 1e-12);
        assert!((signed_margin_xy(&h, DVec3::new(1.5, 0.5, 0.0)) + 0.5).abs() < 1e-12);
        assert!((signed_margin_xy(&h, DVec3::new(0.9, 0.5, 0.0)) - 0.1).abs() < 1e-12);
    }

    #[test]
    fn degenerate_hulls() {
        let a = DVec3::new(0.0, 0.0, 0.0);
        let b = DVec3::new(1.0, 0.0, 0.0);
        assert_eq!(convex_hull_xy(&[a, a]).len(), 1);
        let h = convex_hull_xy(&[a, b, DVec3::new(0.5, 0.0, 0.0)]);
        assert_eq!(h.len(), 2);
        assert!((signed_margin_xy(&h, DVec3::new(0.5, 0.2, 0.0)) + 0.2).abs() < 1e-12);
    }
}
