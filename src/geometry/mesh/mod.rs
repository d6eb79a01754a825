//! Closed triangle meshes: OBJ import, clean-up, and watertight ray queries.
//!
//! A design that is not convex (a concave cut, a carving, a scanned rough) cannot be written as
//! an intersection of facet half-spaces, so it comes in as a Wavefront OBJ mesh. This module
//! turns such a file into a solid the tracer can trust:
//!
//! * **Import** through [`tobj`], which only parses: polygons are fan-triangulated, the models
//!   of a file are merged, and only positions matter. Vertex normals (`vn`) are **ignored by
//!   default**: gem facets are planar, and interpolated normals would fake a curvature the stone
//!   does not have (and bend the light wrongly). Smoothing is opt-in ([`ObjOptions::smooth`]),
//!   for genuinely curved pieces such as cabochons.
//! * **Clean-up** ([`TriMesh::from_triangles`]): vertices closer than 10⁻⁹ of the bounding-box
//!   diagonal are welded (a hash grid, not a quadratic search); degenerate triangles are dropped;
//!   the mesh must be closed (every edge shared by exactly two triangles) and manifold, and its
//!   orientation is made consistent by a flood fill over edge neighbours, then outward per
//!   connected component by the sign of its volume. Holes and non-manifold edges are refused
//!   with a message that says how many edges and where one of them is. Each component is taken
//!   as a solid of its own; nested shells (cavities) are not supported.
//! * **Queries** mirror [`ConvexSolid`](super::ConvexSolid): [`TriMesh::enter`] (nearest front
//!   face) and [`TriMesh::exit`] (nearest face of any side), through a bounding volume
//!   hierarchy with binned surface-area-heuristic splits (Goldsmith & Salmon, "Automatic
//!   creation of object hierarchies for ray tracing", IEEE CG&A 7(5), 1987; MacDonald & Booth,
//!   "Heuristics for ray tracing using space subdivision", The Visual Computer 6(3), 1990;
//!   binning after Wald, "On fast construction of SAH-based bounding volume hierarchies",
//!   IEEE RT 2007, as in Pharr, Jakob & Humphreys, *Physically Based Rendering*, 4th ed.,
//!   §7.3). The ray–triangle test is the watertight one of Woop, Benthin & Wald, "Watertight
//!   Ray/Triangle Intersection", JCGT 2(1), 2013: a ray through a shared edge or vertex hits
//!   at least one of the triangles there, so no ray slips through the surface of a closed
//!   mesh. A ray that only touches the surface at an edge or vertex (a graze) is followed on,
//!   so an entered ray always finds its exit.
//! * **Convex meshes** are detected ([`TriMesh::is_convex`]) and can be handed to the exact
//!   plane-based solid ([`TriMesh::to_planes`]), coplanar triangles merged into one facet.
//!
//! Volume uses the divergence theorem: V = Σ (p₀ · (p₁ × p₂)) / 6 over outward triangles.
//!
//! Why hand-written: no well-kept crate we know of gives f64 watertight ray/triangle
//! intersection together with manifold checks, orientation repair and error messages that
//! tell the user where the file is broken; the BVH crates are mostly f32, and `tobj` only
//! parses.

mod bvh;
mod obj;
mod planes;
mod query;
mod repair;
mod report;
mod triangle;

use glam::DVec3;

use bvh::Bvh;

pub use obj::{ObjOptions, load_obj, parse_obj, parse_obj_str};
pub use report::{MeshError, MeshReport};

/// Where a ray meets the mesh: distance, triangle, and the barycentric weights of the
/// triangle's second and third vertex (the first has `1 - b1 - b2`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshHit {
    pub t: f64,
    pub tri: usize,
    pub b1: f64,
    pub b2: f64,
}

/// A closed, manifold, consistently outward triangle mesh with a BVH for ray queries.
#[derive(Clone, Debug)]
pub struct TriMesh {
    positions: Vec<DVec3>,
    tris: Vec<[usize; 3]>,
    face_normals: Vec<DVec3>,
    vertex_normals: Option<Vec<DVec3>>,
    lo: DVec3,
    hi: DVec3,
    diag: f64,
    t_eps: f64,
    convex: bool,
    bvh: Bvh,
}

impl TriMesh {
    pub fn triangle_count(&self) -> usize {
        self.tris.len()
    }

    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    pub fn positions(&self) -> &[DVec3] {
        &self.positions
    }

    /// Vertex indices of every triangle, counter-clockwise seen from outside.
    pub fn triangles(&self) -> &[[usize; 3]] {
        &self.tris
    }

    pub fn triangle(&self, tri: usize) -> [DVec3; 3] {
        self.tris[tri].map(|i| self.positions[i])
    }

    /// Axis-aligned bounds (min, max).
    pub fn bounds(&self) -> (DVec3, DVec3) {
        (self.lo, self.hi)
    }

    /// The smallest distance a query counts as a hit: 10⁻⁹ of the bounding-box diagonal, so a
    /// ray started on the surface does not find the point it starts from.
    pub fn t_eps(&self) -> f64 {
        self.t_eps
    }

    /// Whether shading normals are interpolated.
    pub fn is_smooth(&self) -> bool {
        self.vertex_normals.is_some()
    }

    /// Divergence theorem over the outward triangles.
    pub fn volume(&self) -> f64 {
        let c = 0.5 * (self.lo + self.hi);
        self.tris
            .iter()
            .map(|t| {
                let [a, b, d] = t.map(|i| self.positions[i] - c);
                a.dot(b.cross(d))
            })
            .sum::<f64>()
            / 6.0
    }

    pub fn surface_area(&self) -> f64 {
        (0..self.tris.len())
            .map(|t| {
                let [a, b, c] = self.triangle(t);
                0.5 * (b - a).cross(c - a).length()
            })
            .sum()
    }

    /// A sphere around every vertex (centred on the bounding box).
    pub fn bounding_sphere(&self) -> (DVec3, f64) {
        let c = 0.5 * (self.lo + self.hi);
        let r = self
            .positions
            .iter()
            .map(|p| p.distance(c))
            .fold(0.0, f64::max);
        (c, r * (1.0 + 1e-9))
    }

    /// Geometric outward unit normal of a triangle.
    pub fn normal(&self, tri: usize) -> DVec3 {
        self.face_normals[tri]
    }

    /// The normal to shade with at barycentrics (`b1`, `b2`) of a hit: the interpolated vertex
    /// normal for a smooth mesh, otherwise exactly the geometric normal.
    pub fn shading_normal(&self, tri: usize, b1: f64, b2: f64) -> DVec3 {
        let Some(normals) = &self.vertex_normals else {
            return self.face_normals[tri];
        };
        let [i0, i1, i2] = self.tris[tri];
        let n = (1.0 - b1 - b2) * normals[i0] + b1 * normals[i1] + b2 * normals[i2];
        let n = n.normalize_or_zero();
        if n == DVec3::ZERO {
            self.face_normals[tri]
        } else {
            n
        }
    }
}

#[cfg(test)]
mod tests;
