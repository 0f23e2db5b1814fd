//! Known answers for capsule–scene and capsule–capsule queries, and finite-difference checks of
//! the depth gradient (δdepth = −n · δp).

use glam::{DAffine3, DVec3};
use poise_core::collision::{
    capsule_capsule, self_collisions, CapsuleSceneQuery, SelfCollisionPairs, WorldCapsule,
};
use poise_core::io::collada::read_collada;
use poise_core::io::mesh::ReadLimits;
use poise_core::scene::{itomp_scene_transform, Scene, SceneBuilder};

/// A 2 m × 2 m × 1 m ground box with its top face at z = 0, as a triangle mesh (closed, convex).
fn ground_box_mesh() -> Scene {
    let mut b = SceneBuilder::new();
    b.add_box("tmp", DAffine3::IDENTITY, DVec3::new(1.0, 1.0, 0.5))
        .unwrap();
    let tmp = b.build().unwrap();
    let m = &tmp.parts()[0].mesh;
    let t = DAffine3::from_translation(DVec3::new(0.0, 0.0, -0.5));
    let mut b = SceneBuilder::new();
    b.add_mesh("ground", &m.positions, &m.indices, &t).unwrap();
    b.build().unwrap()
}

fn lying(z: f64, r: f64) -> WorldCapsule {
    WorldCapsule::new(DVec3::new(-0.2, 0.1, z), DVec3::new(0.2, 0.1, z), r)
}

#[test]
fn capsule_resting_on_ground_box_reports_depth_and_up_normal() {
    let s = ground_box_mesh();
    assert_eq!(s.stats().convex, 1);
    let mut q = CapsuleSceneQuery::new();
    for d in [0.001, 0.01, 0.03] {
        let c = q.deepest(&s, &lying(0.05 - d, 0.05), 0.0).unwrap();
        assert!((c.depth - d).abs() < 1e-9, "{d} {c:?}");
        assert!((c.normal - DVec3::Z).length() < 1e-9, "{c:?}");
        assert!(
            c.scene_point.z.abs() < 1e-9 && (c.capsule_point.z + d).abs() < 1e-9,
            "{c:?}"
        );
        let diff = c.capsule_point - c.scene_point - c.normal * c.signed_distance;
        assert!(diff.length() < 1e-9);
    }
    // Separated by 3 cm: depth 0 and the distance.
    assert!(q.deepest(&s, &lying(0.08, 0.05), 0.0).is_none());
    assert_eq!(q.depth(&s, &lying(0.08, 0.05)), 0.0);
    let c = q.deepest(&s, &lying(0.08, 0.05), 0.1).unwrap();
    assert!(
        (c.signed_distance - 0.03).abs() < 1e-9 && c.depth == 0.0,
        "{c:?}"
    );
    // Touching: depth 0.
    assert!(q.depth(&s, &lying(0.05, 0.05)) < 1e-9);
}

#[test]
fn capsule_deep_inside_a_box_reports_depth_to_the_nearest_face() {
    let s = ground_box_mesh(); // x, y in [-1, 1], z in [-1, 0]
    let mut q = CapsuleSceneQuery::new();
    // Axis at z = -0.3, nearest face is the top (0.3 away), far from the sides: depth 0.3 + r.
    let c = q.deepest(&s, &lying(-0.3, 0.05), 0.0).unwrap();
    assert!((c.depth - 0.35).abs() < 1e-7, "{c:?}");
    assert!((c.normal - DVec3::Z).length() < 1e-6, "{c:?}");
    // Near the +x side: axis x 0.7..0.9 at z = -0.5. The depth is the smallest translation that
    // frees the whole capsule: 0.3 + r along +x (0.5 + r through the top or bottom).
    let cap = WorldCapsule::new(DVec3::new(0.7, 0.0, -0.5), DVec3::new(0.9, 0.0, -0.5), 0.05);
    let c = q.deepest(&s, &cap, 0.0).unwrap();
    assert!(
        (c.depth - 0.35).abs() < 1e-7 && (c.normal - DVec3::X).length() < 1e-6,
        "{c:?}"
    );
    assert!(
        (c.axis_point - DVec3::new(0.7, 0.0, -0.5)).length() < 1e-6,
        "{c:?}"
    );
    // The same with a Cuboid primitive and with a half-space.
    let mut b = SceneBuilder::new();
    b.add_box(
        "b",
        DAffine3::from_translation(DVec3::new(0.0, 0.0, -0.5)),
        DVec3::new(1.0, 1.0, 0.5),
    )
    .unwrap();
    let sb = b.build().unwrap();
    assert!((q.depth(&sb, &lying(-0.3, 0.05)) - 0.35).abs() < 1e-7);
    let g = Scene::ground_plane(0.0).unwrap();
    let c = q.deepest(&g, &lying(-0.3, 0.05), 0.0).unwrap();
    assert!((c.depth - 0.35).abs() < 1e-12 && c.normal == DVec3::Z);
}

#[test]
fn scene_capsule_primitive() {
    let mut b = SceneBuilder::new();
    b.add_capsule(
        "bar",
        DVec3::new(0.0, -1.0, 1.0),
        DVec3::new(0.0, 1.0, 1.0),
        0.1,
    )
    .unwrap();
    let s = b.build().unwrap();
    let mut q = CapsuleSceneQuery::new();
    let c = q
        .deepest(
            &s,
            &WorldCapsule::new(
                DVec3::new(-0.5, 0.3, 1.12),
                DVec3::new(0.5, 0.3, 1.12),
                0.05,
            ),
            0.0,
        )
        .unwrap();
    assert!(
        (c.depth - 0.03).abs() < 1e-12 && (c.normal - DVec3::Z).length() < 1e-12,
        "{c:?}"
    );
}

#[test]
fn capsule_capsule_closed_form_cases() {
    let x = |a: f64, b: f64, y: f64, z: f64| {
        WorldCapsule::new(DVec3::new(a, y, z), DVec3::new(b, y, z), 0.1)
    };
    // Parallel, overlapping in x, 0.15 apart in z: depth 0.05, normal +z (from j to i).
    let c = capsule_capsule(&x(0.0, 1.0, 0.0, 0.15), &x(0.5, 2.0, 0.0, 0.0));
    assert!(
        (c.depth - 0.05).abs() < 1e-12 && (c.normal - DVec3::Z).length() < 1e-12,
        "{c:?}"
    );
    assert!(c.axis_point_i.x >= 0.5 && c.axis_point_i.x <= 1.0);
    // Crossing (x axis over y axis) 0.12 apart: depth 0.08.
    let j = WorldCapsule::new(DVec3::new(0.3, -1.0, 0.0), DVec3::new(0.3, 1.0, 0.0), 0.1);
    let c = capsule_capsule(&x(0.0, 1.0, 0.2, 0.12), &j);
    assert!((c.depth - 0.08).abs() < 1e-12, "{c:?}");
    assert!((c.axis_point_i - DVec3::new(0.3, 0.2, 0.12)).length() < 1e-12);
    // End to end along x, gap 0.3 between axis ends: separated by 0.1.
    let c = capsule_capsule(&x(0.0, 1.0, 0.0, 0.0), &x(1.3, 2.0, 0.0, 0.0));
    assert!(
        (c.signed_distance - 0.1).abs() < 1e-12
            && c.depth == 0.0
            && (c.normal + DVec3::X).length() < 1e-12,
        "{c:?}"
    );
    // Intersecting axes: depth = r1 + r2, normal perpendicular to both.
    let c = capsule_capsule(
        &x(-1.0, 1.0, 0.0, 0.0),
        &WorldCapsule::new(DVec3::new(0.0, -1.0, 0.0), DVec3::new(0.0, 1.0, 0.0), 0.1),
    );
    assert!((c.depth - 0.2).abs() < 1e-12 && c.normal.z.abs() > 1.0 - 1e-12);
}

#[test]
fn self_collisions_skip_exclusions() {
    let caps = [
        WorldCapsule::new(DVec3::ZERO, DVec3::X, 0.1),
        WorldCapsule::new(DVec3::new(0.0, 0.15, 0.0), DVec3::new(1.0, 0.15, 0.0), 0.1),
        WorldCapsule::new(DVec3::new(0.0, 0.0, 0.1), DVec3::new(1.0, 0.0, 0.1), 0.1),
        WorldCapsule::new(DVec3::new(0.0, 0.0, 5.0), DVec3::new(1.0, 0.0, 5.0), 0.1),
    ];
    let pairs = SelfCollisionPairs::from_exclusions(4, &[(2, 0)]);
    assert_eq!(pairs.pairs.len(), 5);
    let mut out = Vec::new();
    self_collisions(&pairs, &caps, 0.0, &mut out);
    let found: Vec<(usize, usize)> = out.iter().map(|c| (c.i, c.j)).collect();
    assert_eq!(found, vec![(0, 1), (1, 2)]);
    assert!((out[0].contact.depth - 0.05).abs() < 1e-12);
}

/// The bounding-sphere rejection in `self_collisions` keeps every pair the closed form alone
/// would keep: random capsules of body-part sizes, margins from 0 to 10 cm.
#[test]
fn self_collisions_find_every_pair_the_closed_form_finds() {
    let mut rng = Rng(7);
    let mut p = || DVec3::new(rng.unit(), rng.unit(), rng.unit()) * 0.6;
    let caps: Vec<WorldCapsule> = (0..40)
        .map(|i| {
            let a = p();
            let b = if i % 7 == 0 { a } else { a + p() * 0.5 };
            WorldCapsule::new(a, b, 0.02 + 0.002 * (i % 30) as f64)
        })
        .collect();
    let pairs = SelfCollisionPairs::from_exclusions(caps.len(), &[]);
    let mut out = Vec::new();
    let mut kept = 0;
    for margin in [0.0, 0.03, 0.1] {
        self_collisions(&pairs, &caps, margin, &mut out);
        let expected: Vec<(usize, usize)> = pairs
            .pairs
            .iter()
            .copied()
            .filter(|&(i, j)| capsule_capsule(&caps[i], &caps[j]).signed_distance <= margin)
            .collect();
        let found: Vec<(usize, usize)> = out.iter().map(|c| (c.i, c.j)).collect();
        assert_eq!(found, expected, "margin {margin}");
        assert!(found.len() < pairs.pairs.len(), "some pairs must be apart");
        kept += found.len();
    }
    assert!(kept > 0, "some pairs must touch");
}

/// One of the paper's COLLADA scenes (a test fixture) placed as the pose files need it.
fn itomp_scene(text: &str, name: &str) -> Scene {
    let c = read_collada(text, name, &ReadLimits::default()).unwrap();
    Scene::from_parts(&c.parts, &itomp_scene_transform(name).unwrap()).unwrap()
}

/// The query reports every piece of the real truck scene within the margin of a capsule, as
/// parry's own segment–shape distance judges it: the slab rejection in front of GJK must never
/// drop a near piece. Random limb-sized capsules across the scene's bounds.
#[test]
fn scene_contacts_include_every_piece_within_the_margin() {
    use parry3d_f64::math::Pose;
    use parry3d_f64::query::distance;
    use parry3d_f64::shape::Segment;
    use poise_core::scene::PieceShape;
    let s = itomp_scene(
        include_str!("fixtures/itomp/truck_simple.dae"),
        "truck_simple",
    );
    let mut rng = Rng(11);
    let mut q = CapsuleSceneQuery::new();
    let mut out = Vec::new();
    let (mut near, mut far) = (0, 0);
    for _ in 0..3000 {
        let a = DVec3::new(
            -4.5 + 7.6 * rng.unit(),
            -4.0 + 3.9 * rng.unit(),
            4.0 * rng.unit(),
        );
        let b = a + rng.dir() * (0.5 * rng.unit());
        let cap = WorldCapsule::new(a, b, 0.05);
        let margin = 0.05;
        q.contacts(&s, &cap, margin, &mut out);
        let seg = Segment::new(a, b);
        for (i, piece) in s.pieces().iter().enumerate() {
            let d = match &piece.shape {
                PieceShape::Cuboid { shape, pose } => {
                    distance(&Pose::IDENTITY, &seg, pose, shape)
                        .unwrap()
                        .distance
                }
                PieceShape::Convex(cv) => {
                    distance(&Pose::IDENTITY, &seg, &Pose::IDENTITY, cv)
                        .unwrap()
                        .distance
                }
                PieceShape::Mesh(tm) => {
                    distance(&Pose::IDENTITY, &seg, &Pose::IDENTITY, tm)
                        .unwrap()
                        .distance
                }
                _ => continue,
            };
            let reported = out.iter().any(|c| c.piece == i);
            if d - cap.radius < margin - 1e-9 {
                near += 1;
                assert!(reported, "piece {i} at {d} m from {a} {b} was not reported");
            } else if d - cap.radius > margin + 1e-9 {
                far += 1;
                assert!(!reported, "piece {i} at {d} m from {a} {b} was reported");
            }
        }
    }
    assert!(near > 100 && far > 1000, "{near} near, {far} far");
}

/// Tiny deterministic generator (xorshift) for seeded random directions.
struct Rng(u64);
impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn dir(&mut self) -> DVec3 {
        loop {
            let v = DVec3::new(self.unit(), self.unit(), self.unit()) * 2.0 - 1.0;
            if v.length() > 0.1 && v.length() < 1.0 {
                return v.normalize();
            }
        }
    }
}

fn check_fd(s: &Scene, caps: &[WorldCapsule], rng: &mut Rng) -> usize {
    let mut q = CapsuleSceneQuery::new();
    let h = 1e-6;
    let mut checked = 0;
    for cap in caps {
        let c = q
            .deepest(s, cap, 0.0)
            .unwrap_or_else(|| panic!("{cap:?} should penetrate"));
        for _ in 0..4 {
            let u = rng.dir();
            let dp = q.depth(s, &cap.translated(u * h));
            let dm = q.depth(s, &cap.translated(-u * h));
            let fd = (dp - dm) / (2.0 * h);
            let an = -c.normal.dot(u);
            assert!(
                (fd - an).abs() < 1e-4,
                "{cap:?} dir {u:?}: fd {fd} analytic {an} ({c:?})"
            );
            checked += 1;
        }
    }
    checked
}

#[test]
fn depth_gradient_matches_finite_differences() {
    let mut rng = Rng(0x9e3779b97f4a7c15);
    // Box mesh (convex solid), shallow and deep, tilted capsules.
    let s = ground_box_mesh();
    let caps = [
        WorldCapsule::new(
            DVec3::new(-0.2, 0.1, 0.02),
            DVec3::new(0.2, 0.3, 0.09),
            0.05,
        ),
        WorldCapsule::new(
            DVec3::new(0.1, -0.2, -0.2),
            DVec3::new(0.3, 0.2, -0.1),
            0.05,
        ),
        WorldCapsule::new(
            DVec3::new(0.93, 0.0, -0.4),
            DVec3::new(0.7, 0.3, -0.6),
            0.04,
        ),
    ];
    assert_eq!(check_fd(&s, &caps, &mut rng), 12);
    // Capsule vs capsule.
    let j = WorldCapsule::new(DVec3::new(0.3, -1.0, 0.0), DVec3::new(0.35, 1.0, 0.1), 0.1);
    for _ in 0..8 {
        let i = WorldCapsule::new(DVec3::new(0.0, 0.2, 0.12), DVec3::new(1.0, 0.1, 0.2), 0.1);
        let c = capsule_capsule(&i, &j);
        assert!(c.depth > 0.0);
        let u = rng.dir();
        let h = 1e-6;
        let fd = (capsule_capsule(&i.translated(u * h), &j).depth
            - capsule_capsule(&i.translated(-u * h), &j).depth)
            / (2.0 * h);
        assert!((fd + c.normal.dot(u)).abs() < 1e-6, "{fd} {:?}", c.normal);
    }
}

#[test]
fn depth_gradient_on_the_real_dodge_scene() {
    let s = itomp_scene(include_str!("fixtures/itomp/dodge.dae"), "dodge");
    let mut rng = Rng(42);
    // A forearm-sized capsule in the overhead block (x 1.17–1.65, z 0.96–2.87), one in the low
    // wall (x 2.59–2.72, z < 0.73), and a foot 2 cm into the tilted ground at x = 0.
    let caps = [
        WorldCapsule::new(DVec3::new(1.1, 0.0, 1.5), DVec3::new(1.3, 0.1, 1.6), 0.05),
        WorldCapsule::new(DVec3::new(2.5, 0.0, 0.65), DVec3::new(2.65, 0.0, 0.7), 0.05),
        WorldCapsule::new(
            DVec3::new(-0.1, 0.0, -0.033 + 0.03),
            DVec3::new(0.1, 0.0, -0.033 + 0.03),
            0.05,
        ),
    ];
    assert_eq!(check_fd(&s, &caps, &mut rng), 12);
    let mut q = CapsuleSceneQuery::new();
    let g = q.deepest(&s, &caps[2], 0.0).unwrap();
    // The deepest end is x = 0.1, where the ground (z = -0.033 + 0.029 x) is 0.0271 below the axis.
    let expect = 0.05 - (0.03 - 0.029 * 0.1) / (1.0f64 + 0.029 * 0.029).sqrt();
    assert!(
        (g.depth - expect).abs() < 1e-3 && g.normal.z > 0.99 && g.normal.x < -0.02,
        "{g:?} {expect}"
    );
}
