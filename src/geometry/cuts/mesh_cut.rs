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

/// Below this many triangles a mesh builds in milliseconds and is not remembered.
const MEMO_MIN_TRIANGLES: usize = 10_000;
/// How many large meshes are remembered.
const MEMO_MESHES: usize = 2;
static MEMO: std::sync::Mutex<Vec<(u64, Shape)>> = std::sync::Mutex::new(Vec::new());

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
    ///
    /// A scene's mesh is built several times (checking the file, placing the stone, every
    /// edit in the viewer rebuilding the scene) and a large one takes seconds each time
    /// (welding, repair, orientation), so meshes of [`MEMO_MIN_TRIANGLES`] or more are
    /// remembered by a hash of their contents: the last [`MEMO_MESHES`] are reused.
    pub fn shape(&self) -> Result<Shape, CutError> {
        if self.triangles.len() < MEMO_MIN_TRIANGLES {
            return self.build_shape();
        }
        let key = self.content_key();
        let memo = || {
            MEMO.lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
        };
        if let Some((_, shape)) = memo().iter().find(|(k, _)| *k == key) {
            return Ok(shape.clone());
        }
        let shape = self.build_shape()?;
        let mut memo = memo();
        memo.insert(0, (key, shape.clone()));
        memo.truncate(MEMO_MESHES);
        Ok(shape)
    }

    /// A 64-bit hash of what the shape is built from (not the file's name or hash).
    fn content_key(&self) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        self.smooth.hash(&mut h);
        self.vertices.len().hash(&mut h);
        for v in &self.vertices {
            v.map(f64::to_bits).hash(&mut h);
        }
        self.triangles.hash(&mut h);
        h.finish()
    }

    fn build_shape(&self) -> Result<Shape, CutError> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DQuat;

    /// A non-convex mesh of 2 × 80 × 80 triangles: a square grid wrapped into a torus.
    fn torus() -> MeshCut {
        let n = 80;
        let mut vertices = Vec::new();
        for i in 0..n {
            for j in 0..n {
                let (u, v) = (
                    std::f64::consts::TAU * i as f64 / n as f64,
                    std::f64::consts::TAU * j as f64 / n as f64,
                );
                let r = 3.0 + v.cos();
                vertices.push([r * u.cos(), r * u.sin(), v.sin()]);
            }
        }
        let at = |i: usize, j: usize| (i % n) * n + j % n;
        let mut triangles = Vec::new();
        for i in 0..n {
            for j in 0..n {
                triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
        MeshCut {
            file: String::new(),
            sha256: String::new(),
            smooth: false,
            vertices,
            triangles,
        }
    }

    #[test]
    fn a_large_mesh_is_built_and_moved_once_for_the_same_contents_and_transform() {
        let cut = torus();
        let (Shape::Mesh(a), Shape::Mesh(b)) = (cut.shape().expect("a"), cut.shape().expect("b"))
        else {
            panic!("a torus is not convex");
        };
        assert!(Arc::ptr_eq(&a, &b), "built twice");
        let rot = DQuat::from_rotation_z(0.3);
        let place = |s: &Shape| match s.transformed(2.0, rot, DVec3::X).expect("moved") {
            Shape::Mesh(m) => m,
            Shape::Convex(_) => panic!("convex"),
        };
        let shape = Shape::Mesh(Arc::clone(&a));
        let (p, q) = (place(&shape), place(&shape));
        assert!(Arc::ptr_eq(&p, &q), "moved twice");
        // Another transform, and other contents, are built afresh.
        let other = match shape.transformed(2.0, rot, DVec3::Y).expect("moved") {
            Shape::Mesh(m) => m,
            Shape::Convex(_) => panic!("convex"),
        };
        assert!(!Arc::ptr_eq(&p, &other));
        let mut changed = cut.clone();
        changed.vertices[0][2] += 1e-3;
        match changed.shape().expect("c") {
            Shape::Mesh(c) => assert!(!Arc::ptr_eq(&a, &c)),
            Shape::Convex(_) => panic!("convex"),
        }
    }
}
