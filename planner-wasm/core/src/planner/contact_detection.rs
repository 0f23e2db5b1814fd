//! Foot and hand contacts detected in a motion (motion capture): a limb touches the ground in a
//! frame when its lowest contact point is near the ground height and its patch barely moves.
//!
//! The ground height is not assumed: it is the low percentile of the feet's lowest points over
//! the clip (captured feet hover a few centimetres above the floor, and marker noise pushes
//! them below it).

use serde::Serialize;

use crate::algorithm::forward_kinematics;
use crate::data::Data;
use crate::model::{Limb, Model};

/// Thresholds of the detection.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct DetectionSettings {
    /// A limb is down when its lowest contact point is within this of the ground (m).
    pub height_tolerance: f64,
    /// ... and its patch centre moves slower than this (m/s).
    pub speed_tolerance: f64,
}

impl Default for DetectionSettings {
    fn default() -> Self {
        DetectionSettings {
            height_tolerance: 0.035,
            speed_tolerance: 0.35,
        }
    }
}

/// Per limb, per frame: height of its lowest contact point above the ground, patch speed, and
/// whether it is down.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ContactTrack {
    pub limb: Limb,
    pub height_m: Vec<f64>,
    pub speed_mps: Vec<f64>,
    pub down: Vec<bool>,
}

/// The detected contacts of a clip of configurations `qs` sampled every `dt` seconds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DetectedContacts {
    /// Estimated ground height (m, world z).
    pub ground_z: f64,
    pub tracks: Vec<ContactTrack>,
}

impl DetectedContacts {
    /// Frames where both feet are down.
    pub fn double_support(&self) -> Vec<usize> {
        let feet: Vec<&ContactTrack> = self
            .tracks
            .iter()
            .filter(|t| matches!(t.limb, Limb::LeftFoot | Limb::RightFoot))
            .collect();
        let n = feet.first().map_or(0, |t| t.down.len());
        (0..n)
            .filter(|&f| feet.len() == 2 && feet.iter().all(|t| t.down[f]))
            .collect()
    }
}

/// Detects contacts in `qs` (each of length nv), frames `dt` seconds apart.
pub fn detect_contacts(
    model: &Model,
    qs: &[Vec<f64>],
    dt: f64,
    settings: &DetectionSettings,
) -> DetectedContacts {
    let mut data = Data::new(model);
    // Per frame and effector: lowest point z and patch centre.
    let mut lowest = vec![vec![0.0; qs.len()]; model.end_effectors.len()];
    let mut centre = vec![vec![glam::DVec3::ZERO; qs.len()]; model.end_effectors.len()];
    for (f, q) in qs.iter().enumerate() {
        forward_kinematics(model, &mut data, q);
        for (e, ee) in model.end_effectors.iter().enumerate() {
            let fr = &model.frames[ee.frame];
            let pts: Vec<glam::DVec3> = ee
                .contact_points
                .iter()
                .map(|c| data.omi[fr.joint].transform_point3(fr.placement.transform_point3(*c)))
                .collect();
            lowest[e][f] = pts.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
            centre[e][f] = pts.iter().copied().sum::<glam::DVec3>() / pts.len().max(1) as f64;
        }
    }
    let mut feet_lows: Vec<f64> = model
        .end_effectors
        .iter()
        .enumerate()
        .filter(|(_, ee)| matches!(ee.limb, Limb::LeftFoot | Limb::RightFoot))
        .flat_map(|(e, _)| lowest[e].iter().copied())
        .filter(|z| z.is_finite())
        .collect();
    feet_lows.sort_by(f64::total_cmp);
    let ground_z = feet_lows.get(feet_lows.len() / 20).copied().unwrap_or(0.0);
    let tracks = model
        .end_effectors
        .iter()
        .enumerate()
        .map(|(e, ee)| {
            let n = qs.len();
            let speed: Vec<f64> = (0..n)
                .map(|f| {
                    let (a, b) = (f.saturating_sub(1), (f + 1).min(n - 1));
                    if b > a {
                        centre[e][b].distance(centre[e][a]) / ((b - a) as f64 * dt)
                    } else {
                        0.0
                    }
                })
                .collect();
            let height: Vec<f64> = lowest[e].iter().map(|z| z - ground_z).collect();
            let down = height
                .iter()
                .zip(&speed)
                .map(|(h, s)| *h < settings.height_tolerance && *s < settings.speed_tolerance)
                .collect();
            ContactTrack {
                limb: ee.limb,
                height_m: height,
                speed_mps: speed,
                down,
            }
        })
        .collect();
    DetectedContacts { ground_z, tracks }
}
