//! The surface of a stone as the renderer sees it: an exact convex solid of facet planes (every
//! generated cut, every GemCad design, every convex mesh), or a closed triangle mesh behind a
//! BVH for the non-convex ones. Both answer the same two questions, where a ray from outside
//! enters and where a ray from inside leaves, with the outward normal there.

use std::sync::Arc;

use glam::{DQuat, DVec3};

use super::convex::ConvexSolid;
use super::mesh::{ObjOptions, TriMesh};
use super::ray::Ray;

// One per gem, built once and borrowed by every ray: boxing the solid would only add an
// indirection to the intersection loops.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub enum Shape {
    Convex(ConvexSolid),
    Mesh(Arc<TriMesh>),
}

/// A transform of a mesh: the mesh it was made from, the transform's bits, the result.
type MovedMesh = (Arc<TriMesh>, (u64, [u64; 4], [u64; 3]), Arc<TriMesh>);

/// How many transformed meshes are remembered.
const MOVED_MESHES: usize = 2;

/// The last transformed meshes: a mesh is re-placed with the same transform on every edit in
/// the viewer that leaves the stone where it is, and rebuilding its BVH takes seconds for a
/// large one. Keyed by the source mesh's identity (a remembered [`crate::geometry::cuts::MeshCut`]
/// shape keeps it the same) and the transform's exact bits.
static MOVED: std::sync::Mutex<Vec<MovedMesh>> = std::sync::Mutex::new(Vec::new());

/// Where a ray meets the surface, the outward (shading) normal there, and for a convex solid
/// the facet (which a ray from there may name to [`Shape::exit`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeHit {
    pub t: f64,
    pub normal: DVec3,
    pub facet: Option<usize>,
}

impl Shape {
    /// The first point where a ray from outside enters, with 0 < t < `t_max`.
    pub fn enter(&self, ray: &Ray, t_max: f64) -> Option<ShapeHit> {
        match self {
            Shape::Convex(s) => s.enter(ray, t_max).map(|h| ShapeHit {
                t: h.t,
                normal: s.normal(h.facet),
                facet: Some(h.facet),
            }),
            Shape::Mesh(m) => m.enter(ray, t_max).map(|h| ShapeHit {
                t: h.t,
                normal: m.shading_normal(h.tri, h.b1, h.b2),
                facet: None,
            }),
        }
    }

    /// Where a ray from inside (or starting on the surface, heading in) leaves; `from`, the
    /// facet of a convex solid the ray starts on where known, narrows the search (the answer
    /// is the same, [`ConvexSolid::exit_from`]).
    pub fn exit(&self, ray: &Ray, from: Option<usize>) -> Option<ShapeHit> {
        match self {
            Shape::Convex(s) => s.exit_from(ray, from).map(|h| ShapeHit {
                t: h.t,
                normal: s.normal(h.facet),
                facet: Some(h.facet),
            }),
            Shape::Mesh(m) => m.exit(ray).map(|h| ShapeHit {
                t: h.t,
                normal: m.shading_normal(h.tri, h.b1, h.b2),
                facet: None,
            }),
        }
    }

    /// A ray that has left a convex stone cannot meet it again.
    pub fn is_convex(&self) -> bool {
        matches!(self, Shape::Convex(_))
    }

    pub fn bounding_sphere(&self) -> (DVec3, f64) {
        match self {
            Shape::Convex(s) => s.bounding_sphere(),
            Shape::Mesh(m) => m.bounding_sphere(),
        }
    }

    /// The corner points of the surface.
    pub fn vertices(&self) -> Vec<DVec3> {
        match self {
            Shape::Convex(s) => s.facet_polygons().iter().flatten().copied().collect(),
            Shape::Mesh(m) => m.positions().to_vec(),
        }
    }

    /// Outward normals of the flat faces (one per facet or triangle).
    pub fn face_normals(&self) -> Vec<DVec3> {
        match self {
            Shape::Convex(s) => (0..s.facet_count()).map(|i| s.normal(i)).collect(),
            Shape::Mesh(m) => (0..m.triangle_count()).map(|i| m.normal(i)).collect(),
        }
    }

    /// The same shape scaled about the origin, rotated, then translated.
    pub fn transformed(
        &self,
        scale: f64,
        rotation: DQuat,
        translation: DVec3,
    ) -> Result<Self, String> {
        match self {
            Shape::Convex(s) => s
                .transformed(scale, rotation, translation)
                .map(Shape::Convex)
                .map_err(|e| e.to_string()),
            Shape::Mesh(m) => {
                let key = (
                    scale.to_bits(),
                    rotation.to_array().map(f64::to_bits),
                    translation.to_array().map(f64::to_bits),
                );
                let memo = || {
                    MOVED
                        .lock()
                        .unwrap_or_else(std::sync::PoisonError::into_inner)
                };
                if let Some((_, _, moved)) = memo()
                    .iter()
                    .find(|(from, k, _)| Arc::ptr_eq(from, m) && *k == key)
                {
                    return Ok(Shape::Mesh(Arc::clone(moved)));
                }
                let pts = m
                    .positions()
                    .iter()
                    .map(|p| rotation * (*p * scale) + translation)
                    .collect();
                let opts = ObjOptions {
                    smooth: m.is_smooth(),
                };
                let moved = TriMesh::from_triangles(pts, m.triangles().to_vec(), None, &opts)
                    .map(|(m, _)| Arc::new(m))
                    .map_err(|e| e.to_string())?;
                let mut memo = memo();
                memo.insert(0, (Arc::clone(m), key, Arc::clone(&moved)));
                memo.truncate(MOVED_MESHES);
                Ok(Shape::Mesh(moved))
            }
        }
    }

    /// The convex solid, if the stone is one.
    pub fn as_convex(&self) -> Option<&ConvexSolid> {
        match self {
            Shape::Convex(s) => Some(s),
            Shape::Mesh(_) => None,
        }
    }
}
