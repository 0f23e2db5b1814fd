//! Capsule against scene: penetration depth, contact points, normal and signed distance.
//!
//! Method: the capsule's axis segment is tested against each candidate piece (found with the
//! scene's BVH over the capsule's box grown by the radius and the margin) and the radius is
//! subtracted. Separated axis: GJK gives the exact closest points. Axis inside a solid piece
//! (deep penetration): EPA gives the smallest translation that separates the axis, and the
//! depth is that plus the radius, so a capsule deep inside a box reports its depth to the
//! nearest face. Half-spaces and capsule pieces are closed form. Triangle-mesh surfaces are
//! tested per triangle (see `crate::scene` for what that means for closed non-convex meshes).
//!
//! A `CapsuleSceneQuery` holds the GJK simplex and the EPA buffers; reuse one per thread. After
//! the EPA buffers have grown no query allocates.

use super::self_collision::closest_points_segments;
use super::WorldCapsule;
use crate::scene::{PieceShape, Scene};
use glam::DVec3;
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::Pose;
use parry3d_f64::query::epa::EPA;
use parry3d_f64::query::gjk::{self, CsoPoint, GJKResult, VoronoiSimplex};
use parry3d_f64::shape::{ConvexPolyhedron, Segment, SupportMap, Triangle};

/// Contact of a capsule with one scene piece, world frame, metres.
///
/// Invariant: `capsule_point − scene_point = signed_distance · normal` (up to rounding).
/// Gradient (see `crate::collision`): `δdepth = −normal · δaxis_point`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneContact {
    /// Distance between capsule surface and scene (m): > 0 separated, 0 touching, < 0 penetrating.
    pub signed_distance: f64,
    /// Penetration depth `max(0, −signed_distance)` (m), >= 0.
    pub depth: f64,
    /// Unit normal pointing from the scene towards the capsule: the direction to push it out.
    pub normal: DVec3,
    /// The point of the capsule's axis segment that is deepest in (or closest to) the piece (m).
    pub axis_point: DVec3,
    /// `axis_point − radius · normal`: the capsule surface point deepest in the scene (m).
    pub capsule_point: DVec3,
    /// The matching point on the scene surface (m).
    pub scene_point: DVec3,
    /// Index of the piece (`Scene::pieces`).
    pub piece: usize,
    /// Index of the part (`Scene::parts`).
    pub part: usize,
}

/// Reusable capsule-vs-scene query state (GJK simplex, EPA buffers). One per thread.
#[derive(Default)]
pub struct CapsuleSceneQuery {
    simplex: VoronoiSimplex,
    epa: EPA,
}

impl CapsuleSceneQuery {
    /// A new query state.
    pub fn new() -> Self {
        CapsuleSceneQuery {
            simplex: VoronoiSimplex::new(),
            epa: EPA::new(),
        }
    }

    /// The piece contact with the smallest signed distance among the pieces within
    /// `max_distance` (m, >= 0) of the capsule: the deepest penetration, or when nothing
    /// penetrates, the closest piece (its signed distance is the margin the planner wants).
    /// `None` when no piece is within `max_distance` or the capsule is not finite.
    pub fn deepest(
        &mut self,
        scene: &Scene,
        capsule: &WorldCapsule,
        max_distance: f64,
    ) -> Option<SceneContact> {
        let mut best: Option<SceneContact> = None;
        self.each(scene, capsule, max_distance, |c| {
            if best.is_none_or(|b| c.signed_distance < b.signed_distance) {
                best = Some(c);
            }
        });
        best
    }

    /// Penetration depth (m, >= 0) of the capsule in the scene: `deepest(.., 0)`'s depth, 0 when
    /// separated or touching.
    pub fn depth(&mut self, scene: &Scene, capsule: &WorldCapsule) -> f64 {
        self.deepest(scene, capsule, 0.0).map_or(0.0, |c| c.depth)
    }

    /// Appends to `out` (cleared first) one contact per piece within `max_distance` (m) of the
    /// capsule: the per-piece terms of a sum of squared depths.
    pub fn contacts(
        &mut self,
        scene: &Scene,
        capsule: &WorldCapsule,
        max_distance: f64,
        out: &mut Vec<SceneContact>,
    ) {
        out.clear();
        self.each(scene, capsule, max_distance, |c| out.push(c));
    }

    fn each(
        &mut self,
        scene: &Scene,
        cap: &WorldCapsule,
        max_distance: f64,
        mut f: impl FnMut(SceneContact),
    ) {
        if !cap.is_valid() || max_distance.is_nan() || max_distance < 0.0 {
            return;
        }
        let reach = cap.radius + max_distance.min(1e6);
        let aabb = Aabb::new(
            cap.a.min(cap.b) - DVec3::splat(reach),
            cap.a.max(cap.b) + DVec3::splat(reach),
        );
        let seg = Segment::new(cap.a, cap.b);
        scene.for_each_candidate(&aabb, |i| {
            let piece = &scene.pieces()[i];
            let hit = match &piece.shape {
                PieceShape::Cuboid { shape, pose } => {
                    let (a, b) = (
                        pose.inverse_transform_point(cap.a),
                        pose.inverse_transform_point(cap.b),
                    );
                    let h = shape.half_extents;
                    if !segment_meets_box(a, b, -h, h, reach) {
                        return;
                    }
                    self.support(&seg, pose, shape, reach)
                }
                PieceShape::Convex(c) => {
                    let (lo, hi) = (piece.aabb.mins, piece.aabb.maxs);
                    if !segment_meets_box(cap.a, cap.b, lo, hi, reach)
                        || beyond_a_face(c, cap.a, cap.b, reach)
                    {
                        return;
                    }
                    self.support(&seg, &Pose::IDENTITY, c, reach)
                }
                PieceShape::Mesh(tm) => {
                    let mut best: Option<(f64, DVec3, DVec3, DVec3)> = None;
                    for t in tm.bvh().intersect_aabb(&aabb) {
                        let tri: Triangle = tm.triangle(t);
                        let (lo, hi) = (tri.a.min(tri.b).min(tri.c), tri.a.max(tri.b).max(tri.c));
                        if !segment_meets_box(cap.a, cap.b, lo, hi, reach) {
                            continue;
                        }
                        let h = self
                            .support(&seg, &Pose::IDENTITY, &tri, reach)
                            .or_else(|| {
                                // EPA fails when the axis lies in the triangle's plane across it.
                                let n = tri.normal()?;
                                let (d, p) = segment_triangle_touch(&seg, &tri)?;
                                Some((-d, p, p, n))
                            });
                        if let Some(h) = h {
                            if best.is_none_or(|b| h.0 < b.0) {
                                best = Some(h);
                            }
                        }
                    }
                    best
                }
                PieceShape::HalfSpace { normal, offset } => {
                    let ha = normal.dot(cap.a) - offset;
                    let hb = normal.dot(cap.b) - offset;
                    let (h, p) = if (ha - hb).abs() < 1e-12 {
                        (0.5 * (ha + hb), 0.5 * (cap.a + cap.b))
                    } else if ha < hb {
                        (ha, cap.a)
                    } else {
                        (hb, cap.b)
                    };
                    (h <= reach).then(|| (h, p, p - *normal * h, *normal))
                }
                PieceShape::Capsule { a, b, radius } => {
                    let (_, _, pc, ps) = closest_points_segments(cap.a, cap.b, *a, *b);
                    let d = pc - ps;
                    let len = d.length();
                    let n = if len > 1e-12 {
                        d / len
                    } else {
                        (cap.b - cap.a)
                            .cross(*b - *a)
                            .try_normalize()
                            .unwrap_or(DVec3::Z)
                    };
                    let h = len - radius;
                    (h <= reach).then(|| (h, pc, ps + n * *radius, n))
                }
            };
            if let Some((seg_dist, axis_point, scene_point, normal)) = hit {
                let signed_distance = seg_dist - cap.radius;
                if signed_distance <= max_distance {
                    f(SceneContact {
                        signed_distance,
                        depth: (-signed_distance).max(0.0),
                        normal,
                        axis_point,
                        capsule_point: axis_point - normal * cap.radius,
                        scene_point,
                        piece: i,
                        part: piece.part,
                    });
                }
            }
        });
    }

    /// Segment (world) against a support-mapped piece placed by `pose`: `(signed axis distance,
    /// axis point, scene point, normal scene→capsule)`, `None` beyond `reach`.
    fn support<G: SupportMap + ?Sized>(
        &mut self,
        seg: &Segment,
        pose: &Pose,
        g: &G,
        reach: f64,
    ) -> Option<(f64, DVec3, DVec3, DVec3)> {
        let dir = (pose.translation - 0.5 * (seg.a + seg.b))
            .try_normalize()
            .unwrap_or(DVec3::X);
        self.simplex.reset(CsoPoint::from_shapes(pose, seg, g, dir));
        let (p1, p2, n1) = match gjk::closest_points(pose, seg, g, reach, true, &mut self.simplex) {
            GJKResult::ClosestPoints(p1, p2, n1) => (p1, p2, n1),
            GJKResult::Intersection => self.epa.closest_points(pose, seg, g, &self.simplex)?,
            _ => return None,
        };
        let d = (p2 - p1).dot(n1);
        Some((d, p1, p2, -n1))
    }
}

/// Whether the segment `a`–`b` meets the axis-aligned box `lo`–`hi` grown by `grow` on every
/// side (slab test). A segment that misses a piece's box grown by the reach is farther than the
/// reach from the piece: the grown box holds every point within the reach of it. This and
/// `beyond_a_face` spare GJK the candidates the BVH gives that are not near the limb.
fn segment_meets_box(a: DVec3, b: DVec3, lo: DVec3, hi: DVec3, grow: f64) -> bool {
    let (lo, hi) = (lo - DVec3::splat(grow), hi + DVec3::splat(grow));
    let d = b - a;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for k in 0..3 {
        if d[k].abs() < 1e-15 {
            if a[k] < lo[k] || a[k] > hi[k] {
                return false;
            }
        } else {
            let inv = 1.0 / d[k];
            let (mut u, mut v) = ((lo[k] - a[k]) * inv, (hi[k] - a[k]) * inv);
            if u > v {
                std::mem::swap(&mut u, &mut v);
            }
            t0 = t0.max(u);
            t1 = t1.min(v);
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

/// Whether both ends of the segment `a`–`b` lie more than `reach` outside one face plane of the
/// convex polyhedron: the segment is then farther than `reach` from it (the polyhedron lies on
/// the inner side of every face plane). Catches tilted solids whose world bounding box is loose
/// (the truck's boxes, tilted with the truck, are convex pieces).
fn beyond_a_face(c: &ConvexPolyhedron, a: DVec3, b: DVec3, reach: f64) -> bool {
    let (points, face_vertices) = (c.points(), c.vertices_adj_to_face());
    c.faces().iter().any(|f| {
        let on = points[face_vertices[f.first_vertex_or_edge as usize] as usize];
        f.normal.dot(a - on) > reach && f.normal.dot(b - on) > reach
    })
}

/// When the segment lies in the triangle's plane and crosses it: penetration of the axis is 0
/// along the normal; report depth 0 at the segment point nearest the triangle centroid.
fn segment_triangle_touch(seg: &Segment, tri: &Triangle) -> Option<(f64, DVec3)> {
    let n = tri.normal()?;
    let (ha, hb) = (n.dot(seg.a - tri.a), n.dot(seg.b - tri.a));
    if ha.abs() > 1e-9 || hb.abs() > 1e-9 {
        return None;
    }
    let c = (tri.a + tri.b + tri.c) / 3.0;
    let (_, _, p, _) = closest_points_segments(seg.a, seg.b, c, c);
    Some((0.0, p))
}
