//! File formats: URDF in and out, BVH, and the RB-PRM / ITOMP key-pose files.

pub mod rbprm;
pub mod urdf;
pub mod bvh;
pub mod urdf_export;
