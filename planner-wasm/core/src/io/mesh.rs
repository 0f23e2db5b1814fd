//! Triangle meshes as the scene readers produce them, and the size limits every reader enforces.

use crate::error::{Error, Result};
use glam::DVec3;

/// One named triangle mesh: positions in metres in the frame the reader documents (world frame
/// of the file for COLLADA after node transforms and unit scaling; the file's frame for STL),
/// and counter-clockwise triangles (indices into `positions`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshPart {
    /// Name of the part (COLLADA: "node/geometry"; STL: the solid name or the file name).
    pub name: String,
    /// Vertex positions (m). Every coordinate is finite.
    pub positions: Vec<DVec3>,
    /// Triangles as indices into `positions`; every index is `< positions.len()`.
    pub indices: Vec<[u32; 3]>,
}

impl MeshPart {
    /// Axis-aligned bounds `(min, max)` in metres, `None` when there is no vertex.
    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        bounds_of(self.positions.iter().copied())
    }
}

/// Axis-aligned bounds of points, `None` when the iterator is empty.
pub fn bounds_of(points: impl Iterator<Item = DVec3>) -> Option<(DVec3, DVec3)> {
    let mut it = points.peekable();
    it.peek()?;
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for p in it {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    Some((lo, hi))
}

/// Size limits applied by the readers so that a hostile or broken file cannot exhaust the
/// browser worker's memory.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReadLimits {
    /// Largest accepted input, in bytes.
    pub max_bytes: usize,
    /// Largest number of vertices in the whole file (all parts together).
    pub max_vertices: usize,
    /// Largest number of triangles in the whole file (all parts together, after triangulation).
    pub max_triangles: usize,
}

impl Default for ReadLimits {
    /// 256 MiB, 5 million vertices, 5 million triangles.
    fn default() -> Self {
        ReadLimits {
            max_bytes: 256 << 20,
            max_vertices: 5_000_000,
            max_triangles: 5_000_000,
        }
    }
}

impl ReadLimits {
    /// Error unless `bytes <= max_bytes`.
    pub fn check_bytes(&self, file: &str, bytes: usize) -> Result<()> {
        if bytes > self.max_bytes {
            return Err(Error::new(
                file,
                "",
                format!(
                    "file is {bytes} bytes, more than the limit of {} bytes",
                    self.max_bytes
                ),
            ));
        }
        Ok(())
    }

    /// Error unless `count <= max_vertices`.
    pub fn check_vertices(&self, file: &str, location: &str, count: usize) -> Result<()> {
        if count > self.max_vertices {
            return Err(Error::new(
                file,
                location,
                format!(
                    "{count} vertices, more than the limit of {}",
                    self.max_vertices
                ),
            ));
        }
        Ok(())
    }

    /// Error unless `count <= max_triangles`.
    pub fn check_triangles(&self, file: &str, location: &str, count: usize) -> Result<()> {
        if count > self.max_triangles {
            return Err(Error::new(
                file,
                location,
                format!(
                    "{count} triangles, more than the limit of {}",
                    self.max_triangles
                ),
            ));
        }
        Ok(())
    }
}

/// Error unless every coordinate of `p` is finite.
pub(crate) fn check_finite(file: &str, location: &str, p: DVec3) -> Result<()> {
    if p.is_finite() {
        Ok(())
    } else {
        Err(Error::new(
            file,
            location,
            format!("non-finite coordinate {p:?} (NaN or infinity)"),
        ))
    }
}
