//! The immutable collision scene: named triangle meshes and primitives placed in the world.
//!
//! **Frame and units.** World frame, z-up, metres (the frame of the character and the poses).
//! Readers' outputs are placed with a transform (`SceneBuilder::add_mesh`); for the ITOMP scenes
//! that transform is `itomp_scene_transform`.
//!
//! **Collision pieces.** Building a scene turns every part into *pieces*, the things the narrow
//! phase tests, and builds the acceleration structures once:
//! - A triangle mesh is welded (vertices closer than `WELD_TOLERANCE` merged) and split into
//!   connected components. A component that is **closed** (every edge shared by exactly two
//!   triangles) and **convex** (every triangle's plane leaves all component vertices on one
//!   side) becomes a solid: a `Cuboid` when it is a box (8 vertices, 3 orthogonal face
//!   directions), otherwise a `ConvexPolyhedron` (its convex hull). Solids report the true
//!   penetration depth even when a capsule is entirely inside them. Exact duplicates of a solid
//!   are dropped (the truck scene has some), so penetration is not counted twice.
//! - Every other component (open quads, planes, non-convex closed meshes) is kept as a parry
//!   `TriMesh` (with its BVH) and treated as a **surface**: its depth is that of the capsule
//!   through the nearest triangles, so a capsule entirely inside a closed non-convex component
//!   is not seen as deep. The ITOMP scenes are unions of boxes plus open quads, so this limit does
//!   not apply to them (see `SceneStats`).
//! - Boxes, half-spaces and capsules added as primitives are pieces as they are.
//! - A flat mesh part added as the ground (`SceneBuilder::add_ground_mesh`) becomes the
//!   half-space below its plane, drawn as its own triangles: a surface counts from both sides,
//!   so a limb that went through a floor surface would be pushed on down (crawl's hands,
//!   before dodge's floor was named its ground).
//!
//! A BVH over the pieces' bounding boxes (half-spaces excepted) finds the candidates of a query.

use crate::error::{Error, Result};
use crate::io::mesh::{bounds_of, MeshPart};
use glam::{DAffine3, DMat3, DQuat, DVec3};
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::Pose;
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy};
use parry3d_f64::shape::{ConvexPolyhedron, Cuboid, Shape, TriMesh};
use std::collections::{HashMap, HashSet};

/// Vertices closer than this (m, per coordinate after rounding to this grid) are merged when a
/// mesh is split into connected components.
pub const WELD_TOLERANCE: f64 = 1e-6;

/// Distance (m) a vertex may lie on the wrong side of a face plane of a component that is still
/// taken as convex (grown to 1e-5 of the component's diagonal for large ones; the files are f32).
pub const CONVEX_TOLERANCE: f64 = 1e-6;

/// Distance (m) a vertex of a ground part (`SceneBuilder::add_ground_mesh`) may lie off its
/// plane.
pub const GROUND_FLATNESS: f64 = 1e-3;

/// Largest component (triangles) tested for convexity; larger ones stay triangle meshes (the test
/// is quadratic).
pub const MAX_CONVEX_TEST_TRIANGLES: usize = 4096;

/// What a scene part was made from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PartKind {
    /// A triangle mesh (file or `from_triangles`).
    Mesh,
    /// A box primitive.
    Box,
    /// A half-space primitive (its triangles are a 100 m × 100 m display square).
    HalfSpace,
    /// A flat mesh part taken as the ground (`SceneBuilder::add_ground_mesh`): its triangles are
    /// its own, its piece the half-space below them.
    Ground,
    /// A capsule primitive (its triangles are a coarse display mesh).
    Capsule,
}

/// One named part of a scene with its triangles in the world frame (m, z-up), as given (for
/// display and export; primitives get a generated mesh) and the range of its pieces.
#[derive(Clone, Debug)]
pub struct ScenePart {
    /// The part's triangles in world coordinates; `mesh.name` is the part name.
    pub mesh: MeshPart,
    /// What the part was made from.
    pub kind: PartKind,
    /// Indices into the scene's pieces (`Scene::pieces`).
    pub pieces: std::ops::Range<usize>,
}

/// The geometry of one collision piece, in world coordinates (m).
#[derive(Clone)]
pub enum PieceShape {
    /// An oriented box: `pose` maps the box frame (centred, axes along the half extents) to the world.
    Cuboid { shape: Cuboid, pose: Pose },
    /// A closed convex mesh (convex hull), vertices in world coordinates.
    Convex(ConvexPolyhedron),
    /// A triangle surface in world coordinates, with its BVH.
    Mesh(TriMesh),
    /// The solid half-space `{x : normal · x <= offset}`; `normal` is unit and points out of it.
    HalfSpace { normal: DVec3, offset: f64 },
    /// A solid capsule: the segment `a`–`b` (m) swept by a sphere of `radius` (m).
    Capsule { a: DVec3, b: DVec3, radius: f64 },
}

/// One collision piece: its geometry, the part it belongs to, and its world bounding box.
#[derive(Clone)]
pub struct Piece {
    /// Index into `Scene::parts`.
    pub part: usize,
    /// The geometry.
    pub shape: PieceShape,
    /// World-frame bounding box (m); infinite for a half-space.
    pub aabb: Aabb,
}

/// Counts of what scene building made of the input.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SceneStats {
    /// Connected components found in the triangle meshes.
    pub components: usize,
    /// Components that are closed (watertight).
    pub closed: usize,
    /// Closed components that are convex (made solid).
    pub convex: usize,
    /// Of those, boxes (made `Cuboid`s).
    pub boxes: usize,
    /// Convex solids dropped as exact duplicates of another.
    pub duplicates: usize,
    /// Components kept as triangle-mesh surfaces (open or non-convex; one TriMesh per part holds them).
    pub surface_components: usize,
}

/// An immutable collision scene (world frame, z-up, metres). See the module documentation.
pub struct Scene {
    parts: Vec<ScenePart>,
    pieces: Vec<Piece>,
    /// BVH over the finite pieces; leaf data = index into `finite`.
    bvh: Bvh,
    finite: Vec<u32>,
    halfspaces: Vec<u32>,
    stats: SceneStats,
}

impl std::fmt::Debug for Scene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Scene")
            .field("parts", &self.parts.len())
            .field("pieces", &self.pieces.len())
            .field("stats", &self.stats)
            .finish()
    }
}

enum PartInput {
    Mesh(MeshPart),
    Box {
        name: String,
        pose: DAffine3,
        half: DVec3,
    },
    HalfSpace {
        name: String,
        normal: DVec3,
        offset: f64,
        /// What is drawn: a 100 m square when `None`.
        display: Option<MeshPart>,
    },
    Capsule {
        name: String,
        a: DVec3,
        b: DVec3,
        radius: f64,
    },
}

/// Collects parts, then builds a `Scene` once (`build`).
#[derive(Default)]
pub struct SceneBuilder {
    parts: Vec<PartInput>,
}

fn bad(name: &str, msg: impl Into<String>) -> Error {
    Error::new("scene", name, msg)
}

/// `positions` (m) mapped to the world by `transform`, checked: finite, indices in range.
fn world_mesh(
    name: &str,
    positions: &[DVec3],
    indices: &[[u32; 3]],
    transform: &DAffine3,
) -> Result<MeshPart> {
    let mut out = Vec::with_capacity(positions.len());
    for (i, p) in positions.iter().enumerate() {
        let w = transform.transform_point3(*p);
        if !w.is_finite() {
            return Err(bad(name, format!("vertex {i} is not finite: {w:?}")));
        }
        out.push(w);
    }
    if let Some((t, tri)) = indices
        .iter()
        .enumerate()
        .find(|(_, t)| t.iter().any(|&i| i as usize >= out.len()))
    {
        return Err(bad(
            name,
            format!(
                "triangle {t} {tri:?} indexes past the {} vertices",
                out.len()
            ),
        ));
    }
    Ok(MeshPart {
        name: name.to_string(),
        positions: out,
        indices: indices.to_vec(),
    })
}

impl SceneBuilder {
    /// An empty builder.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a triangle mesh: `positions` (m) are mapped to the world by `transform` (an affine
    /// map, e.g. `itomp_scene_transform`). Errors on non-finite positions or indices out of range.
    pub fn add_mesh(
        &mut self,
        name: &str,
        positions: &[DVec3],
        indices: &[[u32; 3]],
        transform: &DAffine3,
    ) -> Result<&mut Self> {
        let mesh = world_mesh(name, positions, indices, transform)?;
        self.parts.push(PartInput::Mesh(mesh));
        Ok(self)
    }

    /// Adds reader output (`MeshPart`s) under one transform.
    pub fn add_parts(&mut self, parts: &[MeshPart], transform: &DAffine3) -> Result<&mut Self> {
        for p in parts {
            self.add_mesh(&p.name, &p.positions, &p.indices, transform)?;
        }
        Ok(self)
    }

    /// Adds a solid box with half extents `half` (m, all > 0) whose centred frame is placed by
    /// `pose` (a rigid transform: rotation + translation; scale is rejected).
    pub fn add_box(&mut self, name: &str, pose: DAffine3, half: DVec3) -> Result<&mut Self> {
        if !(half.is_finite() && half.min_element() > 0.0) {
            return Err(bad(
                name,
                format!("box half extents must be finite and > 0, got {half:?}"),
            ));
        }
        let m = pose.matrix3;
        if !pose.is_finite()
            || (m.transpose() * m - DMat3::IDENTITY)
                .abs()
                .to_cols_array()
                .iter()
                .any(|v| *v > 1e-9)
            || m.determinant() < 0.0
        {
            return Err(bad(
                name,
                "box pose must be a finite rotation plus translation",
            ));
        }
        self.parts.push(PartInput::Box {
            name: name.to_string(),
            pose,
            half,
        });
        Ok(self)
    }

    /// Adds the solid half-space `{x : normal · x <= offset}` (normal need not be unit; it points
    /// out of the solid).
    pub fn add_halfspace(&mut self, name: &str, normal: DVec3, offset: f64) -> Result<&mut Self> {
        let len = normal.length();
        if !(len.is_finite() && len > 1e-12 && offset.is_finite()) {
            return Err(bad(
                name,
                "half-space needs a finite non-zero normal and a finite offset",
            ));
        }
        self.parts.push(PartInput::HalfSpace {
            name: name.to_string(),
            normal: normal / len,
            offset: offset / len,
            display: None,
        });
        Ok(self)
    }

    /// Adds a flat mesh part that is the ground as the solid half-space below its plane (the side
    /// its upward normal leaves), drawn as the part itself. A surface counts from both sides, so a
    /// limb that went through a ground surface would be pushed on down; a half-space pushes it
    /// back up however deep it is. Errors when the part is not flat (a vertex farther than
    /// `GROUND_FLATNESS` from the plane of its largest triangle) or steeper than 60°.
    pub fn add_ground_mesh(&mut self, part: &MeshPart, transform: &DAffine3) -> Result<&mut Self> {
        let mesh = world_mesh(&part.name, &part.positions, &part.indices, transform)?;
        let (name, v) = (&mesh.name, &mesh.positions);
        let normal = mesh
            .indices
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| v[i as usize]);
                (b - a).cross(c - a)
            })
            .max_by(|x, y| x.length_squared().total_cmp(&y.length_squared()))
            .and_then(|n| n.try_normalize())
            .ok_or_else(|| bad(name, "a ground part needs a triangle of non-zero area"))?;
        let normal = if normal.z < 0.0 { -normal } else { normal };
        if normal.z < 0.5 {
            return Err(bad(
                name,
                format!("a ground part must be within 60° of level; its normal is {normal:?}"),
            ));
        }
        let offset = normal.dot(v[mesh.indices[0][0] as usize]);
        if let Some((i, d)) = v
            .iter()
            .map(|p| (normal.dot(*p) - offset).abs())
            .enumerate()
            .find(|(_, d)| *d > GROUND_FLATNESS)
        {
            return Err(bad(
                name,
                format!("a ground part must be flat; vertex {i} is {d:.4} m off its plane"),
            ));
        }
        self.parts.push(PartInput::HalfSpace {
            name: name.clone(),
            normal,
            offset,
            display: Some(mesh),
        });
        Ok(self)
    }

    /// Adds a solid floor filling everything below height `z` (m): the half-space `z' <= z`.
    pub fn add_ground_plane(&mut self, z: f64) -> Result<&mut Self> {
        self.add_halfspace("ground", DVec3::Z, z)
    }

    /// Adds a solid capsule: segment `a`–`b` (m, world) swept by a sphere of `radius` (m, > 0).
    pub fn add_capsule(
        &mut self,
        name: &str,
        a: DVec3,
        b: DVec3,
        radius: f64,
    ) -> Result<&mut Self> {
        if !(a.is_finite() && b.is_finite() && radius.is_finite() && radius > 0.0) {
            return Err(bad(
                name,
                "capsule needs finite end points and a radius > 0",
            ));
        }
        self.parts.push(PartInput::Capsule {
            name: name.to_string(),
            a,
            b,
            radius,
        });
        Ok(self)
    }

    /// Builds the pieces and the BVHs. Errors only on geometry parry refuses.
    pub fn build(self) -> Result<Scene> {
        let mut parts = Vec::new();
        let mut pieces: Vec<Piece> = Vec::new();
        let mut stats = SceneStats::default();
        let mut seen_solids: HashSet<Vec<[i64; 3]>> = HashSet::new();
        for input in self.parts {
            let part = parts.len();
            let start = pieces.len();
            let (mesh, kind) = match input {
                PartInput::Mesh(mesh) => {
                    split_mesh(&mesh, part, &mut pieces, &mut stats, &mut seen_solids)?;
                    (mesh, PartKind::Mesh)
                }
                PartInput::Box { name, pose, half } => {
                    let pose_p =
                        Pose::from_parts(pose.translation, DQuat::from_mat3(&pose.matrix3));
                    let shape = Cuboid::new(half);
                    let aabb = shape.compute_aabb(&pose_p);
                    pieces.push(Piece {
                        part,
                        shape: PieceShape::Cuboid {
                            shape,
                            pose: pose_p,
                        },
                        aabb,
                    });
                    (box_mesh(&name, &pose, half), PartKind::Box)
                }
                PartInput::HalfSpace {
                    name,
                    normal,
                    offset,
                    display,
                } => {
                    let inf = DVec3::splat(f64::INFINITY);
                    pieces.push(Piece {
                        part,
                        shape: PieceShape::HalfSpace { normal, offset },
                        aabb: Aabb::new(-inf, inf),
                    });
                    match display {
                        Some(mesh) => (mesh, PartKind::Ground),
                        None => (halfspace_mesh(&name, normal, offset), PartKind::HalfSpace),
                    }
                }
                PartInput::Capsule { name, a, b, radius } => {
                    let aabb = Aabb::new(
                        a.min(b) - DVec3::splat(radius),
                        a.max(b) + DVec3::splat(radius),
                    );
                    pieces.push(Piece {
                        part,
                        shape: PieceShape::Capsule { a, b, radius },
                        aabb,
                    });
                    (capsule_mesh(&name, a, b, radius), PartKind::Capsule)
                }
            };
            parts.push(ScenePart {
                mesh,
                kind,
                pieces: start..pieces.len(),
            });
        }
        let mut finite = Vec::new();
        let mut halfspaces = Vec::new();
        for (i, p) in pieces.iter().enumerate() {
            if matches!(p.shape, PieceShape::HalfSpace { .. }) {
                halfspaces.push(i as u32);
            } else {
                finite.push(i as u32);
            }
        }
        let leaves: Vec<Aabb> = finite.iter().map(|&i| pieces[i as usize].aabb).collect();
        let bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &leaves);
        Ok(Scene {
            parts,
            pieces,
            bvh,
            finite,
            halfspaces,
            stats,
        })
    }
}

impl Scene {
    /// A scene of one triangle mesh already in world coordinates (m, z-up).
    pub fn from_triangles(name: &str, positions: &[DVec3], indices: &[[u32; 3]]) -> Result<Scene> {
        let mut b = SceneBuilder::new();
        b.add_mesh(name, positions, indices, &DAffine3::IDENTITY)?;
        b.build()
    }

    /// A scene of reader output placed by `transform` (e.g. `itomp_scene_transform(name)`).
    pub fn from_parts(parts: &[MeshPart], transform: &DAffine3) -> Result<Scene> {
        let mut b = SceneBuilder::new();
        b.add_parts(parts, transform)?;
        b.build()
    }

    /// A scene holding only a solid floor below height `z` (m).
    pub fn ground_plane(z: f64) -> Result<Scene> {
        let mut b = SceneBuilder::new();
        b.add_ground_plane(z)?;
        b.build()
    }

    /// The parts, in the order they were added.
    pub fn parts(&self) -> &[ScenePart] {
        &self.parts
    }

    /// The collision pieces (see the module documentation).
    pub fn pieces(&self) -> &[Piece] {
        &self.pieces
    }

    /// What building made of the meshes.
    pub fn stats(&self) -> SceneStats {
        self.stats
    }

    /// World bounding box `(min, max)` (m) of the finite parts' triangles, `None` when there is
    /// none. Half-spaces are unbounded and left out.
    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        bounds_of(
            self.parts
                .iter()
                .filter(|p| p.kind != PartKind::HalfSpace)
                .flat_map(|p| p.mesh.positions.iter().copied()),
        )
    }

    /// Number of triangles over all parts (as given for meshes; generated display meshes for
    /// primitives).
    pub fn triangle_count(&self) -> usize {
        self.parts.iter().map(|p| p.mesh.indices.len()).sum()
    }

    /// Calls `f(piece_index)` for every piece whose box overlaps `aabb` (m, world), half-spaces
    /// always. No allocation.
    pub fn for_each_candidate(&self, aabb: &Aabb, mut f: impl FnMut(usize)) {
        for &h in &self.halfspaces {
            f(h as usize);
        }
        for leaf in self.bvh.intersect_aabb(aabb) {
            f(self.finite[leaf as usize] as usize);
        }
    }
}

/// The transform that puts an ITOMP scene file (`/itomp/scenes/*.dae`, read by
/// `io::collada::read_collada`) onto the ITOMP pose files, by file name (with or without the
/// `.dae` extension and directories). `None` for an unknown name.
///
/// Evidence (shared notes "itomp-data.md", verified by this crate's tests on the real files):
/// the `up_axis` tags are inverted, the Z_UP files hold −y-up geometry and the Y_UP files are
/// already z-up.
/// - `truck_simple`, `dodge`: Rx(−90°), (x, y, z) → (x, z, −y). After it the truck ground is at
///   z 0.208, the dodge ground at z ≈ −0.033 + 0.029x, and the stated contacts of the dodge poses
///   lie on the surfaces (< 0.01 mm).
/// - `climbx90m`: translate (0, −0.3, 0), as the upstream planner does; contacts then lie within
///   0.2 cm (median) of the holds.
/// - `tunnelx90_2`: identity (no poses; already z-up).
pub fn itomp_scene_transform(name: &str) -> Option<DAffine3> {
    let base = name.rsplit(['/', '\\']).next().unwrap_or(name);
    let base = base.strip_suffix(".dae").unwrap_or(base);
    let rx = DAffine3::from_cols(DVec3::X, DVec3::new(0.0, 0.0, -1.0), DVec3::Y, DVec3::ZERO);
    match base {
        "truck_simple" | "dodge" => Some(rx),
        "climbx90m" => Some(DAffine3::from_translation(DVec3::new(0.0, -0.3, 0.0))),
        "tunnelx90_2" => Some(DAffine3::IDENTITY),
        _ => None,
    }
}

fn key(p: DVec3) -> [i64; 3] {
    let q = (p / WELD_TOLERANCE).round();
    [q.x as i64, q.y as i64, q.z as i64]
}

/// Splits a world mesh into solids and one surface TriMesh (see the module documentation).
fn split_mesh(
    mesh: &MeshPart,
    part: usize,
    pieces: &mut Vec<Piece>,
    stats: &mut SceneStats,
    seen: &mut HashSet<Vec<[i64; 3]>>,
) -> Result<()> {
    // Weld.
    let mut ids: HashMap<[i64; 3], u32> = HashMap::new();
    let mut welded: Vec<DVec3> = Vec::new();
    let remap: Vec<u32> = mesh
        .positions
        .iter()
        .map(|&p| {
            *ids.entry(key(p)).or_insert_with(|| {
                welded.push(p);
                welded.len() as u32 - 1
            })
        })
        .collect();
    let tris: Vec<[u32; 3]> = mesh
        .indices
        .iter()
        .map(|t| {
            [
                remap[t[0] as usize],
                remap[t[1] as usize],
                remap[t[2] as usize],
            ]
        })
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
        .collect();
    // Connected components over shared vertices (union-find).
    let mut uf: Vec<u32> = (0..welded.len() as u32).collect();
    fn find(uf: &mut [u32], mut x: u32) -> u32 {
        while uf[x as usize] != x {
            uf[x as usize] = uf[uf[x as usize] as usize];
            x = uf[x as usize];
        }
        x
    }
    for t in &tris {
        let r0 = find(&mut uf, t[0]);
        for &v in &t[1..] {
            let r = find(&mut uf, v);
            uf[r as usize] = r0;
        }
    }
    let mut comps: HashMap<u32, Vec<usize>> = HashMap::new();
    let mut order = Vec::new();
    for (i, t) in tris.iter().enumerate() {
        let r = find(&mut uf, t[0]);
        comps
            .entry(r)
            .or_insert_with(|| {
                order.push(r);
                Vec::new()
            })
            .push(i);
    }
    let mut surface: Vec<[u32; 3]> = Vec::new();
    for r in order {
        let comp = &comps[&r];
        stats.components += 1;
        let ctris: Vec<[u32; 3]> = comp.iter().map(|&i| tris[i]).collect();
        let mut verts: Vec<u32> = ctris.iter().flatten().copied().collect();
        verts.sort_unstable();
        verts.dedup();
        let closed = is_closed(&ctris);
        let mut solid = None;
        if closed {
            stats.closed += 1;
            if ctris.len() <= MAX_CONVEX_TEST_TRIANGLES && is_convex(&ctris, &verts, &welded) {
                let pts: Vec<DVec3> = verts.iter().map(|&v| welded[v as usize]).collect();
                if let Some(b) = as_box(&ctris, &pts, &welded) {
                    solid = Some((b, true, pts));
                } else if let Some(c) = ConvexPolyhedron::from_convex_hull(&pts) {
                    solid = Some((PieceShape::Convex(c), false, pts));
                }
            }
        }
        match solid {
            Some((shape, is_box, pts)) => {
                stats.convex += 1;
                stats.boxes += is_box as usize;
                let mut k: Vec<[i64; 3]> = pts.iter().map(|&p| key(p)).collect();
                k.sort_unstable();
                if !seen.insert(k) {
                    stats.duplicates += 1;
                    continue;
                }
                let aabb = Aabb::from_points(pts.iter().copied());
                pieces.push(Piece { part, shape, aabb });
            }
            None => {
                stats.surface_components += 1;
                surface.extend_from_slice(&ctris);
            }
        }
    }
    if !surface.is_empty() {
        let tm = TriMesh::new(welded, surface)
            .map_err(|e| bad(&mesh.name, format!("triangle mesh rejected: {e:?}")))?;
        let aabb = tm.local_aabb();
        pieces.push(Piece {
            part,
            shape: PieceShape::Mesh(tm),
            aabb,
        });
    }
    Ok(())
}

/// Every undirected edge used by exactly two triangles.
fn is_closed(tris: &[[u32; 3]]) -> bool {
    let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
    for t in tris {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *edges.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    edges.values().all(|&c| c == 2)
}

/// Every non-degenerate triangle's plane has all vertices on one side (within tolerance).
fn is_convex(tris: &[[u32; 3]], verts: &[u32], pos: &[DVec3]) -> bool {
    let pts: Vec<DVec3> = verts.iter().map(|&v| pos[v as usize]).collect();
    let (lo, hi) = bounds_of(pts.iter().copied()).unwrap_or_default();
    let eps = CONVEX_TOLERANCE.max(1e-5 * (hi - lo).length());
    let mut any = false;
    for t in tris {
        let (a, b, c) = (pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]);
        let n = (b - a).cross(c - a);
        let len = n.length();
        if len < 1e-14 {
            continue;
        }
        any = true;
        let n = n / len;
        let (mut above, mut below) = (false, false);
        for p in &pts {
            let d = n.dot(*p - a);
            above |= d > eps;
            below |= d < -eps;
        }
        if above && below {
            return false;
        }
    }
    any
}

/// A convex component that is a box: 8 vertices, face normals along 3 orthogonal directions,
/// every vertex at a min or max of each direction.
fn as_box(tris: &[[u32; 3]], pts: &[DVec3], pos: &[DVec3]) -> Option<PieceShape> {
    if pts.len() != 8 {
        return None;
    }
    let mut dirs: Vec<DVec3> = Vec::new();
    for t in tris {
        let (a, b, c) = (pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]);
        let n = (b - a).cross(c - a).try_normalize()?;
        if !dirs.iter().any(|d| d.dot(n).abs() > 1.0 - 1e-6) {
            dirs.push(n);
            if dirs.len() > 3 {
                return None;
            }
        }
    }
    if dirs.len() != 3
        || dirs[0].dot(dirs[1]).abs() > 1e-9
        || dirs[0].dot(dirs[2]).abs() > 1e-9
        || dirs[1].dot(dirs[2]).abs() > 1e-9
    {
        return None;
    }
    // Orthonormalise (the data is often f32).
    let u = dirs[0];
    let v = (dirs[1] - u * u.dot(dirs[1])).normalize();
    let w = u.cross(v);
    let axes = [u, v, w];
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in pts {
        for k in 0..3 {
            let d = axes[k].dot(*p);
            lo[k] = lo[k].min(d);
            hi[k] = hi[k].max(d);
        }
    }
    let tol = CONVEX_TOLERANCE.max(1e-5 * (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max));
    for p in pts {
        for k in 0..3 {
            let d = axes[k].dot(*p);
            if (d - lo[k]).abs() > tol && (d - hi[k]).abs() > tol {
                return None;
            }
        }
    }
    let half = DVec3::new(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 2.0;
    if half.min_element() <= 0.0 {
        return None;
    }
    let centre = (0..3)
        .map(|k| axes[k] * (lo[k] + hi[k]) / 2.0)
        .sum::<DVec3>();
    let rot = DQuat::from_mat3(&DMat3::from_cols(u, v, w));
    Some(PieceShape::Cuboid {
        shape: Cuboid::new(half),
        pose: Pose::from_parts(centre, rot),
    })
}

fn box_mesh(name: &str, pose: &DAffine3, h: DVec3) -> MeshPart {
    let positions = (0..8)
        .map(|i| {
            let s = DVec3::new(
                if i & 1 == 0 { -1.0 } else { 1.0 },
                if i & 2 == 0 { -1.0 } else { 1.0 },
                if i & 4 == 0 { -1.0 } else { 1.0 },
            );
            pose.transform_point3(s * h)
        })
        .collect();
    // Outward, counter-clockwise faces of the cube with corner bits (x=1, y=2, z=4).
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let indices = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    MeshPart {
        name: name.to_string(),
        positions,
        indices,
    }
}

fn halfspace_mesh(name: &str, n: DVec3, offset: f64) -> MeshPart {
    let u = n.any_orthonormal_vector();
    let v = n.cross(u);
    let c = n * offset;
    let s = 50.0;
    let positions = vec![
        c - u * s - v * s,
        c + u * s - v * s,
        c + u * s + v * s,
        c - u * s + v * s,
    ];
    MeshPart {
        name: name.to_string(),
        positions,
        indices: vec![[0, 1, 2], [0, 2, 3]],
    }
}

fn capsule_mesh(name: &str, a: DVec3, b: DVec3, r: f64) -> MeshPart {
    // An 8-sided prism around the axis with a point cap at each end (display only).
    let axis = (b - a).try_normalize().unwrap_or(DVec3::Z);
    let u = axis.any_orthonormal_vector();
    let v = axis.cross(u);
    let mut positions = Vec::new();
    for end in [a, b] {
        for k in 0..8 {
            let t = k as f64 * std::f64::consts::TAU / 8.0;
            positions.push(end + (u * t.cos() + v * t.sin()) * r);
        }
    }
    positions.push(a - axis * r);
    positions.push(b + axis * r);
    let mut indices = Vec::new();
    for k in 0..8u32 {
        let k1 = (k + 1) % 8;
        indices.push([k, k1, 8 + k1]);
        indices.push([k, 8 + k1, 8 + k]);
        indices.push([16, k1, k]);
        indices.push([17, 8 + k, 8 + k1]);
    }
    MeshPart {
        name: name.to_string(),
        positions,
        indices,
    }
}
