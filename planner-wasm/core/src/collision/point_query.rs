//! Point against scene: the nearest scene surface point to a world point, with the outward surface
//! normal and the signed distance.
//!
//! **Frame and units.** World frame (z-up), metres. The normal is unit and points out of the
//! scene (away from the solid, towards free space); `signed_distance` is > 0 outside, < 0 inside
//! a solid piece, and `query − point = signed_distance · normal` up to rounding (exactly for flat
//! faces; on a box edge or corner the normal is the direction from the corner to the query point).
//!
//! **Pieces.** Candidates come from the scene BVH (pieces whose box meets the query point grown
//! by `max_distance`) plus every half-space. Boxes and half-spaces are closed form (a point inside
//! a box projects onto its nearest face); convex polyhedra use parry's projection outside and the
//! face planes inside; triangle-mesh *surfaces* (open quads, the ITOMP grounds) have no inside, so
//! their side is chosen by the caller's `side` hint (the triangle normal is flipped to make
//! `normal · side >= 0`; without a hint, towards the query point), and a point behind the surface
//! gets a negative signed distance. Capsule pieces are closed form.
//!
//! [`nearest_surface_point`] keeps the candidate with the smallest signed distance (the deepest
//! piece for a point inside, the nearest for a point outside), as `CapsuleSceneQuery::deepest`
//! does; [`surface_candidates`] lists one candidate per face of a box (and per piece otherwise),
//! so a caller can prefer a face by its normal.

use crate::scene::{PieceShape, Scene};
use glam::DVec3;
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::Pose;
use parry3d_f64::query::PointQuery;

/// The nearest point of one scene piece (or one face of a box) to a query point. World, metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// The point on the scene surface (m, world).
    pub point: DVec3,
    /// Unit outward surface normal at `point` (out of the solid, towards free space).
    pub normal: DVec3,
    /// Signed distance (m) of the query point: > 0 outside, < 0 inside.
    pub signed_distance: f64,
    /// Index of the piece (`Scene::pieces`).
    pub piece: usize,
    /// Index of the part (`Scene::parts`).
    pub part: usize,
}

/// Distances below this (m) count as "on the surface": the normal then comes from the face, not
/// from the (undefined) direction between the query point and its projection.
const ON_SURFACE: f64 = 1e-10;

/// The nearest scene surface point to `p` (m, world) among pieces within `max_distance` (m, >= 0)
/// of it: the candidate with the smallest signed distance. `side` orients triangle-mesh surfaces
/// (see the module documentation); it is ignored by solid pieces. `None` when nothing is within
/// `max_distance`, or `p` or `max_distance` is not finite / negative.
pub fn nearest_surface_point(
    scene: &Scene,
    p: DVec3,
    max_distance: f64,
    side: Option<DVec3>,
) -> Option<SurfacePoint> {
    let mut best: Option<SurfacePoint> = None;
    each_candidate(scene, p, max_distance, side, false, |c| {
        if best.is_none_or(|b| c.signed_distance < b.signed_distance) {
            best = Some(c);
        }
    });
    best
}

/// Appends to `out` (cleared first) the candidate surface points within `max_distance` (m) of
/// `p`: for a box one per face (the face rectangle's nearest point; for a point inside, the
/// nearer face of each axis, not the one across the box), one per piece otherwise. Their `signed_distance` is measured to that face or piece alone.
pub fn surface_candidates(
    scene: &Scene,
    p: DVec3,
    max_distance: f64,
    side: Option<DVec3>,
    out: &mut Vec<SurfacePoint>,
) {
    out.clear();
    each_candidate(scene, p, max_distance, side, true, |c| out.push(c));
}

fn each_candidate(
    scene: &Scene,
    p: DVec3,
    max_distance: f64,
    side: Option<DVec3>,
    per_face: bool,
    mut f: impl FnMut(SurfacePoint),
) {
    if !p.is_finite() || max_distance.is_nan() || max_distance < 0.0 {
        return;
    }
    let r = max_distance.min(1e6);
    let aabb = Aabb::new(p - DVec3::splat(r), p + DVec3::splat(r));
    let side = side.and_then(|s| s.try_normalize());
    scene.for_each_candidate(&aabb, |i| {
        let piece = &scene.pieces()[i];
        let mut emit = |point: DVec3, normal: DVec3, sd: f64| {
            if sd <= r && point.is_finite() && normal.is_finite() {
                f(SurfacePoint {
                    point,
                    normal,
                    signed_distance: sd,
                    piece: i,
                    part: piece.part,
                });
            }
        };
        match &piece.shape {
            PieceShape::Cuboid { shape, pose } => {
                cuboid_points(shape.half_extents, pose, p, per_face, &mut emit)
            }
            PieceShape::HalfSpace { normal, offset } => {
                let sd = normal.dot(p) - offset;
                emit(p - *normal * sd, *normal, sd);
            }
            PieceShape::Capsule { a, b, radius } => {
                let ab = *b - *a;
                let t = if ab.length_squared() > 0.0 {
                    ((p - *a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let c = *a + ab * t;
                let d = p - c;
                let n = d
                    .try_normalize()
                    .unwrap_or_else(|| ab.any_orthonormal_vector());
                emit(c + n * *radius, n, d.length() - radius);
            }
            PieceShape::Convex(poly) => {
                // Inside (or on): the face plane the point is least deep behind.
                let mut inside_best: Option<(f64, DVec3)> = None;
                for face in poly.faces() {
                    let n = face.normal;
                    let v = poly.points()
                        [poly.vertices_adj_to_face()[face.first_vertex_or_edge as usize] as usize];
                    let h = n.dot(p - v);
                    if inside_best.is_none_or(|b| h > b.0) {
                        inside_best = Some((h, n));
                    }
                }
                let Some((h, n)) = inside_best else { return };
                if h <= ON_SURFACE {
                    emit(p - n * h, n, h);
                } else {
                    let proj = poly.project_point(&Pose::IDENTITY, p, true);
                    let d = p - proj.point;
                    let len = d.length();
                    let normal = if len > ON_SURFACE { d / len } else { n };
                    emit(proj.point, normal, len);
                }
            }
            PieceShape::Mesh(tm) => {
                // Nearest triangle within reach (two-sided surface, oriented by `side`).
                let mut best: Option<(f64, DVec3, DVec3)> = None;
                for t in tm.bvh().intersect_aabb(&aabb) {
                    let tri = tm.triangle(t);
                    let Some(mut n) = tri.normal() else { continue };
                    let proj = tri.project_point(&Pose::IDENTITY, p, false).point;
                    let d = p - proj;
                    let len = d.length();
                    let orient = side.unwrap_or(if len > ON_SURFACE { d } else { n });
                    if n.dot(orient) < 0.0 {
                        n = -n;
                    }
                    let sd = if n.dot(d) < 0.0 { -len } else { len };
                    if best.is_none_or(|b| len < b.0.abs()) {
                        best = Some((sd, proj, n));
                    }
                }
                if let Some((sd, point, n)) = best {
                    emit(point, n, sd);
                }
            }
        }
    });
}

/// Nearest point(s) of a solid box (half extents `h`, placed by `pose`) to `p`. With `per_face`,
/// one candidate per face that is no deeper than the nearest face; otherwise the nearest only.
fn cuboid_points(
    h: DVec3,
    pose: &Pose,
    p: DVec3,
    per_face: bool,
    emit: &mut impl FnMut(DVec3, DVec3, f64),
) {
    let l = pose.inverse_transform_point(p);
    let clamped = l.clamp(-h, h);
    let outside = l - clamped;
    let out_len = outside.length();
    // Nearest face (the one the point is closest to from inside, or the projection outside).
    let gaps = h - l.abs(); // per axis: distance to the nearer face of that axis (> 0 inside)
    let mut k = 0;
    for a in 1..3 {
        if gaps[a] < gaps[k] {
            k = a;
        }
    }
    let axis_normal = |a: usize, s: f64| {
        let mut n = DVec3::ZERO;
        n[a] = s;
        pose.rotation * n
    };
    let sign = |v: f64| if v < 0.0 { -1.0 } else { 1.0 };
    if !per_face {
        if out_len > ON_SURFACE {
            let n = pose.rotation * (outside / out_len);
            emit(pose.transform_point(clamped), n, out_len);
        } else {
            let mut q = l;
            q[k] = sign(l[k]) * h[k];
            emit(
                pose.transform_point(q),
                axis_normal(k, sign(l[k])),
                -gaps[k].max(0.0),
            );
        }
        return;
    }
    let inside = out_len <= ON_SURFACE;
    for a in 0..3 {
        for s in [-1.0, 1.0] {
            // Plane height of p over this face (> 0 in front of it).
            let height = s * l[a] - h[a];
            if inside && height < -gaps[a].max(0.0) - 1e-12 {
                continue;
            }
            let mut q = l.clamp(-h, h);
            q[a] = s * h[a];
            let d = l - q;
            let len = d.length();
            let sd = if height < 0.0 && inside { height } else { len };
            emit(pose.transform_point(q), axis_normal(a, s), sd);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::SceneBuilder;
    use glam::{DAffine3, DQuat};

    fn boxes() -> Scene {
        let mut b = SceneBuilder::new();
        // A unit cube centred at (0, 0, 0.5) and a rotated box at x = 3.
        b.add_box(
            "cube",
            DAffine3::from_translation(DVec3::new(0.0, 0.0, 0.5)),
            DVec3::splat(0.5),
        )
        .unwrap();
        b.add_box(
            "rot",
            DAffine3::from_rotation_translation(
                DQuat::from_rotation_z(std::f64::consts::FRAC_PI_4),
                DVec3::new(3.0, 0.0, 0.0),
            ),
            DVec3::new(0.5, 0.5, 0.2),
        )
        .unwrap();
        b.build().unwrap()
    }

    #[test]
    fn box_outside_inside_edge_and_rotated() {
        let s = boxes();
        // Above the top face.
        let c = nearest_surface_point(&s, DVec3::new(0.1, 0.2, 1.3), 1.0, None).unwrap();
        assert!((c.signed_distance - 0.3).abs() < 1e-12);
        assert!((c.normal - DVec3::Z).length() < 1e-12);
        assert!((c.point - DVec3::new(0.1, 0.2, 1.0)).length() < 1e-12);
        // Inside, nearest the +x face.
        let c = nearest_surface_point(&s, DVec3::new(0.4, 0.0, 0.5), 1.0, None).unwrap();
        assert!((c.signed_distance + 0.1).abs() < 1e-12);
        assert!((c.normal - DVec3::X).length() < 1e-12);
        assert!((c.point - DVec3::new(0.5, 0.0, 0.5)).length() < 1e-12);
        // Off an edge: the normal points from the edge to the point.
        let c = nearest_surface_point(&s, DVec3::new(0.8, 0.0, 1.4), 1.0, None).unwrap();
        assert!((c.signed_distance - 0.5).abs() < 1e-12);
        assert!((c.normal - DVec3::new(0.6, 0.0, 0.8)).length() < 1e-12);
        // On the face: distance 0 and the face normal.
        let c = nearest_surface_point(&s, DVec3::new(0.0, -0.5, 0.3), 1.0, None).unwrap();
        assert!(c.signed_distance.abs() < 1e-12 && (c.normal + DVec3::Y).length() < 1e-12);
        // The rotated box: along its local +x axis (world diagonal).
        let dir = DVec3::new(1.0, 1.0, 0.0).normalize();
        let c =
            nearest_surface_point(&s, DVec3::new(3.0, 0.0, 0.0) + dir * 0.7, 1.0, None).unwrap();
        assert!((c.signed_distance - 0.2).abs() < 1e-12, "{c:?}");
        assert!((c.normal - dir).length() < 1e-12);
        // Out of reach.
        assert!(nearest_surface_point(&s, DVec3::new(0.0, 0.0, 5.0), 1.0, None).is_none());
        assert!(nearest_surface_point(&s, DVec3::NAN, 1.0, None).is_none());
        assert!(nearest_surface_point(&s, DVec3::ZERO, -1.0, None).is_none());
        // Invariant: query − point = sd · normal.
        for q in [
            DVec3::new(0.3, -0.7, 0.2),
            DVec3::new(0.2, 0.1, 0.9),
            DVec3::new(2.9, 0.1, 0.3),
        ] {
            let c = nearest_surface_point(&s, q, 2.0, None).unwrap();
            assert!(
                (q - c.point - c.normal * c.signed_distance).length() < 1e-12,
                "{q} {c:?}"
            );
        }
    }

    #[test]
    fn box_face_candidates() {
        let s = boxes();
        let mut out = Vec::new();
        // Near the top front edge from outside: top and front faces both within reach.
        surface_candidates(&s, DVec3::new(0.0, 0.55, 1.05), 0.2, None, &mut out);
        let top = out.iter().find(|c| c.normal.z > 0.99).unwrap();
        let front = out.iter().find(|c| c.normal.y > 0.99).unwrap();
        assert!((top.point - DVec3::new(0.0, 0.5, 1.0)).length() < 1e-12);
        assert!((front.point - DVec3::new(0.0, 0.5, 1.0)).length() < 1e-12);
        // Inside near the top: the top face, not the far bottom face; and the nearer side face
        // of the other axes, deeper than the top (a caller that cannot use the top takes one).
        surface_candidates(&s, DVec3::new(0.0, 0.2, 0.95), 0.2, None, &mut out);
        assert!(out
            .iter()
            .any(|c| c.normal.z > 0.99 && (c.signed_distance + 0.05).abs() < 1e-12));
        assert!(!out.iter().any(|c| c.normal.z < -0.99));
        assert!(out
            .iter()
            .any(|c| c.normal.y > 0.99 && (c.signed_distance + 0.3).abs() < 1e-12));
        assert!(!out.iter().any(|c| c.normal.y < -0.99));
    }

    #[test]
    fn half_space_and_mesh_surface_sides() {
        let mut b = SceneBuilder::new();
        b.add_halfspace("tilted", DVec3::new(0.0, 0.1, 1.0), 0.0)
            .unwrap();
        let s = b.build().unwrap();
        let n = DVec3::new(0.0, 0.1, 1.0).normalize();
        let q = DVec3::new(1.0, 2.0, 0.5);
        let c = nearest_surface_point(&s, q, 1.0, None).unwrap();
        assert!((c.signed_distance - n.dot(q)).abs() < 1e-12);
        assert!((c.normal - n).length() < 1e-12 && c.point.dot(n).abs() < 1e-12);
        // A ground quad at z = 0.2 wound downwards: the hint makes it face up, a point 3 cm under
        // it is 3 cm inside.
        let pos = [
            DVec3::new(-5.0, -5.0, 0.2),
            DVec3::new(5.0, -5.0, 0.2),
            DVec3::new(5.0, 5.0, 0.2),
            DVec3::new(-5.0, 5.0, 0.2),
        ];
        let s = Scene::from_triangles("ground", &pos, &[[0, 2, 1], [0, 3, 2]]).unwrap();
        let q = DVec3::new(0.3, 0.1, 0.17);
        let c = nearest_surface_point(&s, q, 0.1, Some(DVec3::Z)).unwrap();
        assert!((c.signed_distance + 0.03).abs() < 1e-12 && (c.normal - DVec3::Z).length() < 1e-12);
        assert!((c.point - DVec3::new(0.3, 0.1, 0.2)).length() < 1e-12);
        // Without a hint it faces the query point.
        let c = nearest_surface_point(&s, q, 0.1, None).unwrap();
        assert!((c.signed_distance - 0.03).abs() < 1e-12 && (c.normal + DVec3::Z).length() < 1e-12);
    }
}
