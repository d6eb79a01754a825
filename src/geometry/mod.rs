//! Shapes and ray queries: rays, exact convex facet solids (a gem is the intersection of its
//! facet half-spaces), the cut generators that produce them, and the triangle mesh of a solid.

pub mod convex;
pub mod cuts;
pub mod gemcad;
pub mod mesh;
pub mod ray;
pub mod shape;
pub mod shaped_brilliants;

pub use convex::{ConvexSolid, FacetPlane, SolidError};
pub use mesh::{MeshError, MeshHit, MeshReport, ObjOptions, TriMesh};
pub use ray::Ray;
pub use shape::{Shape, ShapeHit};
