//! Convexity: the check made at load, and the facet planes that hand a convex mesh to the exact
//! plane-based solid; apart from the ray queries, which do not depend on it.

use std::collections::HashMap;

use glam::DVec3;

use super::TriMesh;
use crate::geometry::convex::FacetPlane;

impl TriMesh {
    /// Every vertex lies on the inner side of every triangle's plane (within 10⁻⁹ of the
    /// bounding-box diagonal).
    pub fn is_convex(&self) -> bool {
        self.convex
    }

    pub(super) fn check_convex(&self) -> bool {
        let tol = 1e-9 * self.diag;
        (0..self.tris.len()).all(|t| {
            let n = self.face_normals[t];
            let [a, b, c] = self.triangle(t);
            let d = (n.dot(a) + n.dot(b) + n.dot(c)) / 3.0;
            self.bvh.max_vertex_height(self, n, d + tol)
        })
    }

    /// The facet planes of a convex mesh, coplanar triangles merged (normals that agree within
    /// 10⁻⁹ and distances within 10⁻⁹ of the diagonal), named "f0", "f1", …; `None` when the
    /// mesh is not convex.
    pub fn to_planes(&self) -> Option<Vec<FacetPlane>> {
        if !self.convex {
            return None;
        }
        const TOL_N: f64 = 1e-9;
        let tol_d = 1e-9 * self.diag;
        struct Group {
            normal: DVec3,
            d: f64,
            weighted_normal: DVec3,
            tris: Vec<usize>,
        }
        let key = |n: DVec3| -> [i64; 3] {
            let c = (n / TOL_N).floor();
            [c.x as i64, c.y as i64, c.z as i64]
        };
        let mut groups: Vec<Group> = Vec::new();
        let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
        for t in 0..self.tris.len() {
            let n = self.face_normals[t];
            let [a, b, c] = self.triangle(t);
            let d = n.dot(a + b + c) / 3.0;
            let area2 = (b - a).cross(c - a).length();
            let k = key(n);
            let mut found = None;
            'search: for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        if let Some(list) = grid.get(&[k[0] + dx, k[1] + dy, k[2] + dz])
                            && let Some(&g) = list.iter().find(|&&g| {
                                (groups[g].normal - n).abs().max_element() <= TOL_N
                                    && (groups[g].d - d).abs() <= tol_d
                            })
                        {
                            found = Some(g);
                            break 'search;
                        }
                    }
                }
            }
            match found {
                Some(g) => {
                    groups[g].weighted_normal += area2 * n;
                    groups[g].tris.push(t);
                }
                None => {
                    grid.entry(k).or_default().push(groups.len());
                    groups.push(Group {
                        normal: n,
                        d,
                        weighted_normal: area2 * n,
                        tris: vec![t],
                    });
                }
            }
        }
        Some(
            groups
                .iter()
                .enumerate()
                .map(|(i, g)| {
                    let n = g.weighted_normal.normalize_or(g.normal);
                    // The area-weighted mean height of the facet's triangles along n.
                    let (mut sum, mut weight) = (0.0, 0.0);
                    for &t in &g.tris {
                        let [a, b, c] = self.triangle(t);
                        let w = (b - a).cross(c - a).length();
                        sum += w * n.dot(a + b + c) / 3.0;
                        weight += w;
                    }
                    let d = if weight > 0.0 { sum / weight } else { g.d };
                    FacetPlane::new(n, d, format!("f{i}"))
                })
                .collect(),
        )
    }
}
