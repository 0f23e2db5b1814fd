//! Capsule–capsule penetration (closed-form segment–segment distance) and the self-collision
//! pass over a model's capsules.

use super::WorldCapsule;
use crate::model::Model;
use glam::DVec3;

/// Closest points of the segments `p1`–`q1` and `p2`–`q2` (m): returns `(s, t, c1, c2)` with
/// `c1 = p1 + s (q1 − p1)`, `c2 = p2 + t (q2 − p2)`, `s, t ∈ [0, 1]`. Closed form (Ericson,
/// Real-Time Collision Detection, 5.1.9); degenerate segments (points) are allowed. For parallel
/// segments the pair is taken at the middle of the overlap.
pub fn closest_points_segments(
    p1: DVec3,
    q1: DVec3,
    p2: DVec3,
    q2: DVec3,
) -> (f64, f64, DVec3, DVec3) {
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.length_squared();
    let e = d2.length_squared();
    let f = d2.dot(r);
    let eps = 1e-24;
    let (s, t);
    if a <= eps && e <= eps {
        s = 0.0;
        t = 0.0;
    } else if a <= eps {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(r);
        if e <= eps {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            if denom <= 1e-12 * a * e {
                // Parallel: project segment 2's ends onto segment 1, take the overlap's middle.
                let s0 = (-c / a).clamp(0.0, 1.0);
                let s1 = ((b - c) / a).clamp(0.0, 1.0);
                let sm = 0.5 * (s0 + s1);
                let tm = ((b * sm + f) / e).clamp(0.0, 1.0);
                s = ((b * tm - c) / a).clamp(0.0, 1.0);
                t = tm;
            } else {
                let mut s_ = ((b * f - c * e) / denom).clamp(0.0, 1.0);
                let mut t_ = (b * s_ + f) / e;
                if t_ < 0.0 {
                    t_ = 0.0;
                    s_ = (-c / a).clamp(0.0, 1.0);
                } else if t_ > 1.0 {
                    t_ = 1.0;
                    s_ = ((b - c) / a).clamp(0.0, 1.0);
                }
                s = s_;
                t = t_;
            }
        }
    }
    (s, t, p1 + d1 * s, p2 + d2 * t)
}

/// Contact between two capsules `i` and `j` (world, m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CapsulePairContact {
    /// Axis distance minus both radii (m): > 0 separated, < 0 penetrating.
    pub signed_distance: f64,
    /// Penetration depth `max(0, −signed_distance)` (m).
    pub depth: f64,
    /// Unit normal from capsule j towards capsule i (the direction that pushes i out of j).
    /// When the axes intersect it is perpendicular to both axes (sign arbitrary but fixed).
    pub normal: DVec3,
    /// Closest point on i's axis (m).
    pub axis_point_i: DVec3,
    /// Closest point on j's axis (m).
    pub axis_point_j: DVec3,
}

/// Closed-form contact of two capsules. Depth gradient: `δdepth = −normal · (δaxis_point_i −
/// δaxis_point_j)` while penetrating.
pub fn capsule_capsule(ci: &WorldCapsule, cj: &WorldCapsule) -> CapsulePairContact {
    let (_, _, pi, pj) = closest_points_segments(ci.a, ci.b, cj.a, cj.b);
    let d = pi - pj;
    let dist = d.length();
    let normal = if dist > 1e-12 {
        d / dist
    } else {
        let di = ci.b - ci.a;
        let dj = cj.b - cj.a;
        di.cross(dj)
            .try_normalize()
            .or_else(|| di.try_normalize().map(|u| u.any_orthonormal_vector()))
            .or_else(|| dj.try_normalize().map(|u| u.any_orthonormal_vector()))
            .unwrap_or(DVec3::Z)
    };
    let signed_distance = dist - ci.radius - cj.radius;
    CapsulePairContact {
        signed_distance,
        depth: (-signed_distance).max(0.0),
        normal,
        axis_point_i: pi,
        axis_point_j: pj,
    }
}

/// The capsule pairs of a model that are tested for self collision: all `(i, j)`, `i < j`,
/// not listed in `Model::self_collision_exclusions` (either order). Built once per model.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SelfCollisionPairs {
    /// The pairs, as indices into `Model::capsules`, `i < j`.
    pub pairs: Vec<(usize, usize)>,
    /// Number of capsules of the model.
    pub capsule_count: usize,
}

impl SelfCollisionPairs {
    /// All non-excluded pairs of `model.capsules`. Exclusions naming capsules out of range are
    /// ignored.
    pub fn new(model: &Model) -> Self {
        Self::from_exclusions(model.capsules.len(), &model.self_collision_exclusions)
    }

    /// All non-excluded pairs of `n` capsules.
    pub fn from_exclusions(n: usize, exclusions: &[(usize, usize)]) -> Self {
        let excluded: std::collections::HashSet<(usize, usize)> = exclusions
            .iter()
            .map(|&(a, b)| (a.min(b), a.max(b)))
            .collect();
        let pairs = (0..n)
            .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
            .filter(|p| !excluded.contains(p))
            .collect();
        SelfCollisionPairs {
            pairs,
            capsule_count: n,
        }
    }
}

/// One self-collision contact: the pair and its contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SelfContact {
    /// Index of capsule i (`i < j`).
    pub i: usize,
    /// Index of capsule j.
    pub j: usize,
    /// The contact; its normal points from j towards i.
    pub contact: CapsulePairContact,
}

/// Appends to `out` every pair of `pairs` whose signed distance is `<= max_distance` (m; 0 for
/// penetrations only, > 0 to include a margin). `capsules` are the model's capsules in world
/// coordinates, in `Model::capsules` order; pairs indexing past its end are skipped. `out` is
/// cleared first; no allocation once `out` has grown.
pub fn self_collisions(
    pairs: &SelfCollisionPairs,
    capsules: &[WorldCapsule],
    max_distance: f64,
    out: &mut Vec<SelfContact>,
) {
    out.clear();
    for &(i, j) in &pairs.pairs {
        let (Some(ci), Some(cj)) = (capsules.get(i), capsules.get(j)) else {
            continue;
        };
        // Every point of a capsule lies within half its axis plus its radius of the axis'
        // middle, so pairs whose bounding spheres are farther apart than `max_distance` cannot
        // qualify (most pairs of a body: a foot and the head).
        let reach = 0.5 * (ci.a.distance(ci.b) + cj.a.distance(cj.b))
            + ci.radius
            + cj.radius
            + max_distance;
        if (0.5 * (ci.a + ci.b - cj.a - cj.b)).length_squared() > reach * reach {
            continue;
        }
        let c = capsule_capsule(ci, cj);
        if c.signed_distance <= max_distance {
            out.push(SelfContact { i, j, contact: c });
        }
    }
}
