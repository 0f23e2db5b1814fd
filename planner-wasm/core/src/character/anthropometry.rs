//! Body-segment inertia parameters and collision radii of an average adult.
//!
//! # Segment inertia: de Leva (1996)
//! P. de Leva, "Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters",
//! *Journal of Biomechanics* 29(9):1223–1230, 1996, **Table 4** (upper part, segments defined by
//! joint centres). For each segment the table gives, for females and males:
//! - the segment mass as a percentage of body mass,
//! - the longitudinal position of the centre of mass as a percentage of the segment length,
//!   measured from the segment's *origin* endpoint (the first landmark of the row),
//! - the radii of gyration about the sagittal (antero-posterior), transverse (medio-lateral) and
//!   longitudinal axes through the centre of mass, as percentages of the segment length.
//!
//! Endpoints (de Leva's landmark names): head+neck VERT (vertex, top of head) → CERV (C7);
//! trunk CERV → MIDH (mid point of the hip joint centres), split into upper trunk CERV → XYPH
//! (xiphoid), middle trunk XYPH → OMPH (navel), lower trunk OMPH → MIDH; upper arm SJC → EJC
//! (shoulder → elbow joint centre); forearm EJC → WJC (wrist); hand WJC → MET3 (third
//! metacarpale); thigh HJC → KJC; shank KJC → LMAL (lateral malleolus, ≈ ankle); foot HEEL → TTIP
//! (tip of the longest toe). The masses of the 14 segments (head, trunk, 2×3 arm, 2×3 leg) sum to
//! 100.0 % (male) and 99.99 % (female); [`mass_fraction`] renormalises so a built character weighs
//! exactly the chosen body mass.
//!
//! The trunk landmarks XYPH and OMPH are not in any skeleton: [`trunk_split`] places them on the
//! CERV → MIDH line at de Leva's mean sub-segment lengths (Table 1: male 170.7, 215.5, 145.7 mm;
//! female 142.5, 205.3, 181.5 mm).
//!
//! # Capsule radii
//! Collision capsules use radius = a fixed fraction of stature, [`capsule_radius_fraction`]. The
//! fractions are rounded from mean adult male ANSUR II measurements (Gordon et al. 2014, "2012
//! Anthropometric Survey of U.S. Army Personnel", stature 1756 mm): a limb's radius is its mean
//! circumference along the segment divided by 2π (thigh (622 + 390)/2 mm, calf/ankle, biceps/
//! forearm/wrist), the trunk's radius is half the chest/waist/hip depth, the head's half the head
//! breadth, the hand's half the hand breadth and the foot's half the foot breadth. They are
//! inscribed, slightly thin capsules suited to collision checking, not a body-shape model.

use glam::{DMat3, DVec3};
use serde::{Deserialize, Serialize};

use crate::model::Inertia;

/// Sex of the de Leva table used.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Sex {
    /// Male columns of de Leva Table 4.
    #[default]
    Male,
    /// Female columns of de Leva Table 4.
    Female,
}

/// The body segments of de Leva's table (a side-less kind; left and right use the same row).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum SegmentKind {
    /// Head and neck, VERT → CERV.
    HeadNeck,
    /// Upper trunk (thorax), CERV → XYPH.
    UpperTrunk,
    /// Middle trunk (abdomen), XYPH → OMPH.
    MiddleTrunk,
    /// Lower trunk (pelvis), OMPH → MIDH.
    LowerTrunk,
    /// Upper arm, shoulder → elbow joint centre.
    UpperArm,
    /// Forearm, elbow → wrist joint centre.
    Forearm,
    /// Hand, wrist → third metacarpale.
    Hand,
    /// Thigh, hip → knee joint centre.
    Thigh,
    /// Shank, knee joint centre → lateral malleolus.
    Shank,
    /// Foot, heel → toe tip.
    Foot,
}

/// One row of de Leva Table 4 for one sex. All values are fractions (not percent).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentParameters {
    /// Segment mass / body mass.
    pub mass: f64,
    /// Distance origin → centre of mass / segment length.
    pub com: f64,
    /// Radius of gyration about the sagittal (antero-posterior) axis / segment length.
    pub r_sagittal: f64,
    /// Radius of gyration about the transverse (medio-lateral) axis / segment length.
    pub r_transverse: f64,
    /// Radius of gyration about the longitudinal axis / segment length.
    pub r_longitudinal: f64,
}

const fn row(mass: f64, com: f64, rs: f64, rt: f64, rl: f64) -> SegmentParameters {
    SegmentParameters {
        mass: mass / 100.0,
        com: com / 100.0,
        r_sagittal: rs / 100.0,
        r_transverse: rt / 100.0,
        r_longitudinal: rl / 100.0,
    }
}

impl SegmentKind {
    /// All kinds, in table order.
    pub const ALL: [SegmentKind; 10] = [
        SegmentKind::HeadNeck,
        SegmentKind::UpperTrunk,
        SegmentKind::MiddleTrunk,
        SegmentKind::LowerTrunk,
        SegmentKind::UpperArm,
        SegmentKind::Forearm,
        SegmentKind::Hand,
        SegmentKind::Thigh,
        SegmentKind::Shank,
        SegmentKind::Foot,
    ];

    /// How many of this segment a body has (2 for limbs, 1 otherwise).
    pub fn count(self) -> usize {
        match self {
            SegmentKind::HeadNeck
            | SegmentKind::UpperTrunk
            | SegmentKind::MiddleTrunk
            | SegmentKind::LowerTrunk => 1,
            _ => 2,
        }
    }
}

/// The raw de Leva (1996) Table 4 row (percentages converted to fractions, not renormalised).
pub fn de_leva(kind: SegmentKind, sex: Sex) -> SegmentParameters {
    use SegmentKind::*;
    match (sex, kind) {
        (Sex::Female, HeadNeck) => row(6.68, 58.94, 33.0, 35.9, 31.8),
        (Sex::Female, UpperTrunk) => row(15.45, 20.77, 74.6, 50.2, 71.8),
        (Sex::Female, MiddleTrunk) => row(14.65, 45.12, 43.3, 35.4, 41.5),
        (Sex::Female, LowerTrunk) => row(12.47, 49.20, 43.3, 40.2, 44.4),
        (Sex::Female, UpperArm) => row(2.55, 57.54, 27.8, 26.0, 14.8),
        (Sex::Female, Forearm) => row(1.38, 45.59, 26.1, 25.7, 9.4),
        (Sex::Female, Hand) => row(0.56, 74.74, 53.1, 45.4, 33.5),
        (Sex::Female, Thigh) => row(14.78, 36.12, 36.9, 36.4, 16.2),
        (Sex::Female, Shank) => row(4.81, 44.16, 27.1, 26.7, 9.3),
        (Sex::Female, Foot) => row(1.29, 40.14, 29.9, 27.9, 13.9),
        (Sex::Male, HeadNeck) => row(6.94, 59.76, 36.2, 37.6, 31.2),
        (Sex::Male, UpperTrunk) => row(15.96, 29.99, 71.6, 45.4, 65.9),
        (Sex::Male, MiddleTrunk) => row(16.33, 45.02, 48.2, 38.3, 46.8),
        (Sex::Male, LowerTrunk) => row(11.17, 61.15, 61.5, 55.1, 58.7),
        (Sex::Male, UpperArm) => row(2.71, 57.72, 28.5, 26.9, 15.8),
        (Sex::Male, Forearm) => row(1.62, 45.74, 27.6, 26.5, 12.1),
        (Sex::Male, Hand) => row(0.61, 79.00, 62.8, 51.3, 40.1),
        (Sex::Male, Thigh) => row(14.16, 40.95, 32.9, 32.9, 14.9),
        (Sex::Male, Shank) => row(4.33, 44.59, 25.5, 24.9, 10.3),
        (Sex::Male, Foot) => row(1.37, 44.15, 25.7, 24.5, 12.4),
    }
}

/// Sum of the raw mass fractions over the whole body (≈ 1.0000 male, 0.9999 female).
pub fn table_mass_sum(sex: Sex) -> f64 {
    SegmentKind::ALL
        .iter()
        .map(|&k| de_leva(k, sex).mass * k.count() as f64)
        .sum()
}

/// Mass fraction of one segment, renormalised so all 14 segments sum to exactly 1.
pub fn mass_fraction(kind: SegmentKind, sex: Sex) -> f64 {
    de_leva(kind, sex).mass / table_mass_sum(sex)
}

/// de Leva's mean segment lengths (m) of the trunk parts, Table 1: (upper, middle, lower).
pub fn trunk_sub_lengths(sex: Sex) -> [f64; 3] {
    match sex {
        Sex::Male => [0.1707, 0.2155, 0.1457],
        Sex::Female => [0.1425, 0.2053, 0.1815],
    }
}

/// The landmarks XYPH and OMPH on the straight line from `cerv` (C7) to `midh` (mid-hip), placed
/// at de Leva's mean sub-segment length ratios. Positions in any frame (m); returns (xyph, omph).
pub fn trunk_split(cerv: DVec3, midh: DVec3, sex: Sex) -> (DVec3, DVec3) {
    let [u, m, l] = trunk_sub_lengths(sex);
    let t = u + m + l;
    (cerv.lerp(midh, u / t), cerv.lerp(midh, (u + m) / t))
}

/// Mass properties of one segment of a body of `body_mass` kg, from its de Leva endpoints.
///
/// - `origin`, `other`: the segment's two endpoints in de Leva's order (see the module docs:
///   VERT→CERV for the head, CERV→XYPH for the upper trunk, HEEL→TTIP for the foot, proximal →
///   distal joint centre for the limbs), in metres, in the frame the result is expressed in.
/// - `forward`: any vector not parallel to the segment that points anteriorly (for the foot,
///   which is itself antero-posterior, pass the upward direction). The transverse axis is
///   `longitudinal × forward` (medio-lateral); the third ("sagittal") axis completes the frame.
///
/// Returns mass (kg), centre of mass (same frame, m) and the inertia about the centre of mass
/// (kg·m², same frame axes): m·r² about each of the three anatomical axes. A zero-length segment
/// gives a point mass at `origin`. Inputs must be finite (the builders check their landmarks).
pub fn segment_inertia(
    kind: SegmentKind,
    sex: Sex,
    body_mass: f64,
    origin: DVec3,
    other: DVec3,
    forward: DVec3,
) -> Inertia {
    let p = de_leva(kind, sex);
    let mass = body_mass * mass_fraction(kind, sex);
    let d = other - origin;
    let len = d.length();
    let com = origin + d * p.com;
    if len < 1e-12 {
        return Inertia {
            mass,
            com,
            inertia: DMat3::ZERO,
        };
    }
    let long = d / len;
    let mut lat = long.cross(forward);
    if lat.length_squared() < 1e-18 {
        lat = long.any_orthonormal_vector();
    }
    let lat = lat.normalize();
    let sag = lat.cross(long).normalize();
    let (is, it, il) = (
        mass * (p.r_sagittal * len).powi(2),
        mass * (p.r_transverse * len).powi(2),
        mass * (p.r_longitudinal * len).powi(2),
    );
    // I = Σ I_k a_k a_kᵀ over the orthonormal anatomical axes a_k.
    let outer = |a: DVec3| DMat3::from_cols(a * a.x, a * a.y, a * a.z);
    let inertia = outer(sag) * is + outer(lat) * it + outer(long) * il;
    Inertia { mass, com, inertia }
}

/// Capsule radius of a segment as a fraction of stature (see the module docs for the rule).
pub fn capsule_radius_fraction(kind: SegmentKind) -> f64 {
    match kind {
        SegmentKind::HeadNeck => 0.050, // head breadth 155 mm / 2 ≈ 78 mm (neck is thinner)
        SegmentKind::UpperTrunk => 0.068, // chest depth 255 mm / 2
        SegmentKind::MiddleTrunk => 0.064, // waist depth 235 mm / 2
        SegmentKind::LowerTrunk => 0.062, // buttock depth 255 mm / 2, inscribed
        SegmentKind::UpperArm => 0.027, // (biceps 330 + elbow 270) / 2 / 2π ≈ 48 mm
        SegmentKind::Forearm => 0.021,  // (forearm 295 + wrist 175) / 2 / 2π ≈ 37 mm
        SegmentKind::Hand => 0.019,     // hand breadth 90 mm / 2 ≈ 45 mm, thinner palm
        SegmentKind::Thigh => 0.045,    // (thigh 622 + knee 390) / 2 / 2π ≈ 80 mm
        SegmentKind::Shank => 0.028,    // (calf 390 + ankle 235) / 2 / 2π ≈ 50 mm
        SegmentKind::Foot => 0.020,     // foot breadth 100 mm / 2 ≈ 50 mm, thinner foot
    }
}

/// Capsule radius (m) of a segment for a body of `stature` metres.
pub fn capsule_radius(kind: SegmentKind, stature: f64) -> f64 {
    capsule_radius_fraction(kind) * stature
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_sums_to_one() {
        assert!((table_mass_sum(Sex::Male) - 1.0).abs() < 2e-4);
        assert!((table_mass_sum(Sex::Female) - 1.0).abs() < 2e-4);
        let total: f64 = SegmentKind::ALL
            .iter()
            .map(|&k| mass_fraction(k, Sex::Male) * k.count() as f64)
            .sum();
        assert!((total - 1.0).abs() < 1e-12);
        // Trunk parts add up to de Leva's whole trunk (43.46 % male, 42.57 % female).
        for (sex, trunk) in [(Sex::Male, 0.4346), (Sex::Female, 0.4257)] {
            let s = de_leva(SegmentKind::UpperTrunk, sex).mass
                + de_leva(SegmentKind::MiddleTrunk, sex).mass
                + de_leva(SegmentKind::LowerTrunk, sex).mass;
            assert!((s - trunk).abs() < 1e-9);
        }
    }

    #[test]
    fn thigh_inertia_by_hand() {
        // 75 kg male thigh of 0.42 m along -z, forward +y.
        let i = segment_inertia(
            SegmentKind::Thigh,
            Sex::Male,
            75.0,
            DVec3::ZERO,
            DVec3::new(0.0, 0.0, -0.42),
            DVec3::Y,
        );
        let m = 75.0 * 0.1416 / table_mass_sum(Sex::Male);
        assert!((i.mass - m).abs() < 1e-12);
        assert!((i.com.z + 0.42 * 0.4095).abs() < 1e-12);
        // Longitudinal axis z: m (0.149·0.42)²; transverse x and sagittal y: m (0.329·0.42)².
        assert!((i.inertia.z_axis.z - m * (0.149 * 0.42f64).powi(2)).abs() < 1e-12);
        assert!((i.inertia.x_axis.x - m * (0.329 * 0.42f64).powi(2)).abs() < 1e-12);
        assert!((i.inertia.y_axis.y - m * (0.329 * 0.42f64).powi(2)).abs() < 1e-12);
        assert!(i.inertia.x_axis.y.abs() < 1e-15);
    }
}
