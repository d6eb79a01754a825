//! A stone cut from a triangle mesh, and how a scene refers to its file.
//!
//! A mesh read from a file is written by reference — its absolute path and the SHA-256 of the
//! file's bytes, without vertices or triangles — wherever a scene is written (the text in a
//! PNG or EXR, the viewer's saved state, a saved scene, a reference's cache key): a
//! 1 M-triangle OBJ is 36 MB inline. Reading such a scene loads the file again and refuses it
//! when its hash differs, so an image never silently pairs with another mesh. A mesh that
//! came from no file (vertices given inline) stays inline. SHA-256 (FIPS 180-4) through the
//! `sha2` crate: a standard hash a user can check with `sha256sum`.

use std::sync::Arc;

use glam::DVec3;
use serde::Deserialize;
use serde::ser::{Serialize, SerializeStruct, Serializer};
use sha2::{Digest, Sha256};

use super::CutError;
use crate::geometry::convex::{ConvexSolid, MAX_FACETS};
use crate::geometry::mesh::{MeshReport, ObjOptions, TriMesh};
use crate::geometry::shape::Shape;

/// A closed triangle mesh, in the file's own units and frame (centred on its bounding box; the
/// stone's `size_mm` scales its longest horizontal dimension).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshCut {
    /// The OBJ file, relative to the scene file, read when the scene is loaded (unless
    /// `vertices` are given inline, as an exported scene carries them). Once read it is the
    /// file's absolute path, so that a scene saved elsewhere still finds it.
    #[serde(default)]
    pub file: String,
    /// The SHA-256 of the file's bytes when it was read (lower-case hex). With it the scene
    /// is written by reference (see the module doc); on reading, a file whose hash differs is
    /// refused.
    #[serde(default)]
    pub sha256: String,
    /// Interpolate area-weighted vertex normals instead of flat facets. Off by default: gem
    /// facets are flat, and interpolated normals would fake a curvature the stone does not have.
    #[serde(default)]
    pub smooth: bool,
    #[serde(default)]
    pub vertices: Vec<[f64; 3]>,
    /// Vertex indices, three per triangle, any consistent or inconsistent winding (repaired).
    #[serde(default)]
    pub triangles: Vec<[usize; 3]>,
}

impl MeshCut {
    /// The repaired mesh, centred on its bounding box, with its report.
    pub fn mesh(&self) -> Result<(TriMesh, MeshReport), CutError> {
        if self.vertices.is_empty() {
            return Err(CutError::Mesh(if self.file.is_empty() {
                "the mesh has no vertices".into()
            } else {
                format!("{} was not loaded", self.file)
            }));
        }
        let pts: Vec<DVec3> = self.vertices.iter().map(|v| DVec3::from(*v)).collect();
        let (lo, hi) = pts.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        );
        let centre = 0.5 * (lo + hi);
        let pts = pts.into_iter().map(|p| p - centre).collect();
        TriMesh::from_triangles(
            pts,
            self.triangles.clone(),
            None,
            &ObjOptions {
                smooth: self.smooth,
            },
        )
        .map_err(|e| CutError::Mesh(e.to_string()))
    }

    /// The shape: exact planes when the mesh is convex and flat-shaded, the BVH otherwise.
    pub fn shape(&self) -> Result<Shape, CutError> {
        let (mesh, _) = self.mesh()?;
        // Past the facet limit a convex mesh stays a mesh: its BVH costs O(log n) a ray.
        if !mesh.is_smooth()
            && let Some(planes) = mesh.to_planes()
            && planes.len() <= MAX_FACETS
        {
            return Ok(Shape::Convex(ConvexSolid::new(planes)?));
        }
        Ok(Shape::Mesh(Arc::new(mesh)))
    }
}

impl Serialize for MeshCut {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let by_reference = !self.file.is_empty() && !self.sha256.is_empty();
        let mut st = s.serialize_struct("MeshCut", 5)?;
        if self.file.is_empty() {
            st.skip_field("file")?;
        } else {
            st.serialize_field("file", &self.file)?;
        }
        if self.sha256.is_empty() {
            st.skip_field("sha256")?;
        } else {
            st.serialize_field("sha256", &self.sha256)?;
        }
        st.serialize_field("smooth", &self.smooth)?;
        if by_reference {
            st.skip_field("vertices")?;
            st.skip_field("triangles")?;
        } else {
            st.serialize_field("vertices", &self.vertices)?;
            st.serialize_field("triangles", &self.triangles)?;
        }
        st.end()
    }
}

/// The SHA-256 of a file's bytes, lower-case hex.
pub fn file_sha256(path: &std::path::Path) -> std::io::Result<String> {
    let bytes = std::fs::read(path)?;
    Ok(Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect())
}
