//! File formats: URDF in and out, BVH, and the RB-PRM / ITOMP key-pose files.

pub mod bvh;
pub mod rbprm;
pub mod urdf;
pub mod urdf_export;
