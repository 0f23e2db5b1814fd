//! File formats of scenes: readers (COLLADA, STL) and writers (glTF binary, Wavefront OBJ).
//!
//! Readers take the file's bytes or text plus its name (used in error messages only); the core
//! never touches the filesystem.

pub mod collada;
pub mod gltf_export;
pub mod mesh;
pub mod obj_export;
pub mod stl;
