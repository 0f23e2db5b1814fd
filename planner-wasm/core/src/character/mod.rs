//! Character builders: a Poise [`crate::Model`] from the Rocketbox URDF, a CMU BVH skeleton or a
//! glTF skin, with de Leva masses, human joint limits, capsules and end-effectors.

pub mod anthropometry;
pub mod assemble;
pub mod from_bvh;
pub mod from_gltf;
pub mod humanoid;
pub mod joint_limits;
pub mod rocketbox;
