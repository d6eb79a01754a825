//! The tracer's ray queries ([`TriMesh::enter`], [`TriMesh::exit`]): the nearest hit through the
//! BVH, and a graze at an edge or vertex followed on. The per-ray hot path, kept on its own.

use glam::DVec3;

use super::bvh::{STACK, slab};
use super::triangle::RayTx;
use super::{MeshHit, TriMesh};
use crate::geometry::ray::Ray;

impl TriMesh {
    /// The nearest **front** face (`dir · n < 0`) with `t_eps < t < t_max`: where a ray from
    /// outside enters the solid.
    ///
    /// A ray that only touches the surface at an edge or a vertex (a graze: it is outside again
    /// right after) does not enter there; the query goes on to where it really enters, if
    /// anywhere. So a ray reported entering always has an [`exit`](Self::exit).
    pub fn enter(&self, ray: &Ray, t_max: f64) -> Option<MeshHit> {
        let mut hit = self.nearest(ray, self.t_eps, t_max, true)?;
        for _ in 0..GRAZE_STEPS {
            match self.beyond(ray, &hit) {
                Beyond::Nothing => return Some(hit),
                // Touched and left: nothing further along at all.
                Beyond::Hit(None) => return None,
                // Still outside after the touch: the next face is the next candidate.
                Beyond::Hit(Some(next)) if self.is_front(next.tri, ray.dir) => {
                    if !(next.t < t_max) {
                        return None;
                    }
                    hit = next;
                }
                Beyond::Hit(Some(_)) => return Some(hit),
            }
        }
        Some(hit)
    }

    /// The nearest face of either side with `t > t_eps`: from inside (or from a point on the
    /// surface heading in) that is where the ray leaves, on a back face.
    ///
    /// A ray from inside that only touches the surface at an edge or a vertex and stays inside
    /// (at a reflex edge) does not leave there; the query goes on to where it really leaves.
    pub fn exit(&self, ray: &Ray) -> Option<MeshHit> {
        let mut hit = self.nearest(ray, self.t_eps, f64::INFINITY, false)?;
        for _ in 0..GRAZE_STEPS {
            match self.beyond(ray, &hit) {
                // Still inside after the touch: the next (back) face is where it leaves.
                Beyond::Hit(Some(next)) if !self.is_front(next.tri, ray.dir) => hit = next,
                _ => return Some(hit),
            }
        }
        Some(hit)
    }

    fn is_front(&self, tri: usize, dir: DVec3) -> bool {
        self.face_normals[tri].dot(dir) < 0.0
    }

    /// For a hit on or next to an edge of its triangle (where the ray may only touch the
    /// surface), the next surface hit along the ray, with `t` counted from the ray's origin.
    /// A hit inside its triangle crosses the surface for sure: `Nothing` to check.
    fn beyond(&self, ray: &Ray, hit: &MeshHit) -> Beyond {
        let b0 = 1.0 - hit.b1 - hit.b2;
        if b0.min(hit.b1).min(hit.b2) >= NEAR_EDGE {
            return Beyond::Nothing;
        }
        let from = Ray::new(ray.at(hit.t), ray.dir);
        Beyond::Hit(
            self.nearest(&from, self.t_eps, f64::INFINITY, false)
                .map(|h| MeshHit {
                    t: hit.t + h.t,
                    ..h
                }),
        )
    }

    pub(super) fn nearest(
        &self,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        front_only: bool,
    ) -> Option<MeshHit> {
        let tx = RayTx::new(ray)?;
        let nodes = &self.bvh.nodes;
        let mut best = t_max;
        let mut hit = None;
        let mut stack = [(0u32, 0.0f64); STACK];
        let mut sp = 0;
        let mut node = 0usize;
        slab(&tx, &nodes[0], t_min, best)?;
        loop {
            let nd = &nodes[node];
            if nd.count > 0 {
                let (s, n) = (nd.start as usize, nd.count as usize);
                for &ti in &self.bvh.order[s..s + n] {
                    let ti = ti as usize;
                    if front_only && !self.is_front(ti, tx.dir) {
                        continue;
                    }
                    if let Some((t, b1, b2)) = self.hit_triangle(&tx, ti)
                        && t > t_min
                        && t < best
                    {
                        best = t;
                        hit = Some(MeshHit { t, tri: ti, b1, b2 });
                    }
                }
            } else {
                let l = nd.start as usize;
                let tl = slab(&tx, &nodes[l], t_min, best);
                let tr = slab(&tx, &nodes[l + 1], t_min, best);
                match (tl, tr) {
                    (Some(a), Some(b)) => {
                        let (near, far, t_far) = if a <= b { (l, l + 1, b) } else { (l + 1, l, a) };
                        stack[sp] = (far as u32, t_far);
                        sp += 1;
                        node = near;
                        continue;
                    }
                    (Some(_), None) => {
                        node = l;
                        continue;
                    }
                    (None, Some(_)) => {
                        node = l + 1;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            // Next node from the stack that can still hold something nearer.
            let mut next = None;
            while sp > 0 {
                sp -= 1;
                let (n, t_entry) = stack[sp];
                if t_entry <= best {
                    next = Some(n as usize);
                    break;
                }
            }
            match next {
                Some(n) => node = n,
                None => break,
            }
        }
        hit
    }

    #[cfg(test)]
    pub(super) fn nearest_brute(
        &self,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        front_only: bool,
    ) -> Option<MeshHit> {
        let tx = RayTx::new(ray)?;
        let mut best: Option<MeshHit> = None;
        for ti in 0..self.tris.len() {
            if front_only && !(self.face_normals[ti].dot(tx.dir) < 0.0) {
                continue;
            }
            if let Some((t, b1, b2)) = self.hit_triangle(&tx, ti)
                && t > t_min
                && t < t_max
                && best.is_none_or(|h| t < h.t)
            {
                best = Some(MeshHit { t, tri: ti, b1, b2 });
            }
        }
        best
    }
}

/// Barycentric distance from an edge below which a hit may be a graze and is checked, and how
/// many touches in a row one query follows.
const NEAR_EDGE: f64 = 1e-6;
const GRAZE_STEPS: usize = 8;

enum Beyond {
    /// The hit is well inside its triangle.
    Nothing,
    /// The next hit after a hit at an edge.
    Hit(Option<MeshHit>),
}
