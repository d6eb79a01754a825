//! The bounding volume hierarchy over the triangles: the binned SAH build, the conservative slab
//! test of a node's box, and the plane query behind the convexity check.

use glam::DVec3;

use super::TriMesh;
use super::triangle::RayTx;

/// Relative widening of a slab interval: 2γ₃ (pbrt-v4 §6.8, conservative ray–bounds
/// intersections), which covers the rounding of `(bound − origin) · (1/dir)`, so a box test
/// never misses a ray that touches the box.
const SLAB_SLACK: f64 = 2.0 * (3.0 * f64::EPSILON * 0.5) / (1.0 - 3.0 * f64::EPSILON * 0.5);

/// The entry distance of the ray into a node's box, clipped to `[t0, t1]`, or `None` when it
/// misses. An axis the ray does not move along only asks whether the origin is in the slab, so
/// no `0 · ∞` (NaN) arises.
pub(super) fn slab(tx: &RayTx, node: &Node, t0: f64, t1: f64) -> Option<f64> {
    let mut tn = t0;
    let mut tf = t1;
    for a in 0..3 {
        let (lo, hi, o) = (node.lo[a], node.hi[a], tx.org[a]);
        if tx.parallel[a] {
            if o < lo || o > hi {
                return None;
            }
            continue;
        }
        let ta = (lo - o) * tx.inv[a];
        let tb = (hi - o) * tx.inv[a];
        let (n, f) = if ta <= tb { (ta, tb) } else { (tb, ta) };
        tn = tn.max(n - n.abs() * SLAB_SLACK);
        tf = tf.min(f + f.abs() * SLAB_SLACK);
        if tn > tf {
            return None;
        }
    }
    Some(tn)
}

/// Leaf size limit, SAH bins, depth after which splits fall back to the median (which bounds
/// the depth, and so the traversal stack), and the traversal stack size.
pub(super) const LEAF: usize = 4;
const BINS: usize = 16;
const SAH_DEPTH: usize = 60;
pub(super) const STACK: usize = 128;

/// A BVH node: a leaf holds `count > 0` triangles `order[start..start + count]`; an interior
/// node (`count == 0`) has its children at `start` and `start + 1`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Node {
    pub(super) lo: DVec3,
    pub(super) hi: DVec3,
    pub(super) start: u32,
    pub(super) count: u32,
}

impl Node {
    const EMPTY: Node = Node {
        lo: DVec3::INFINITY,
        hi: DVec3::NEG_INFINITY,
        start: 0,
        count: 0,
    };
}

#[derive(Clone, Debug)]
pub(super) struct Bvh {
    pub(super) nodes: Vec<Node>,
    pub(super) order: Vec<u32>,
}

fn half_area(lo: DVec3, hi: DVec3) -> f64 {
    let e = (hi - lo).max(DVec3::ZERO);
    e.x * e.y + e.y * e.z + e.z * e.x
}

impl Bvh {
    /// Top-down build with binned SAH splits on all three axes (pbrt-v4 §7.3.2). The tree's
    /// depth is at most `SAH_DEPTH + 32`, below the traversal stack size.
    pub(super) fn build(positions: &[DVec3], tris: &[[usize; 3]]) -> Bvh {
        let boxes: Vec<(DVec3, DVec3)> = tris
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| positions[i]);
                (a.min(b).min(c), a.max(b).max(c))
            })
            .collect();
        let centroid: Vec<DVec3> = boxes.iter().map(|(l, h)| 0.5 * (*l + *h)).collect();
        let mut order: Vec<u32> = (0..tris.len() as u32).collect();
        let mut nodes = vec![Node::EMPTY];
        let mut work = vec![(0usize, 0usize, tris.len(), 0usize)];
        while let Some((ni, begin, end, depth)) = work.pop() {
            let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
            let (mut clo, mut chi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
            for &i in &order[begin..end] {
                let i = i as usize;
                lo = lo.min(boxes[i].0);
                hi = hi.max(boxes[i].1);
                clo = clo.min(centroid[i]);
                chi = chi.max(centroid[i]);
            }
            nodes[ni].lo = lo;
            nodes[ni].hi = hi;
            let count = end - begin;
            if count <= LEAF {
                nodes[ni].start = begin as u32;
                nodes[ni].count = count as u32;
                continue;
            }
            let slice = &mut order[begin..end];
            let m = if depth < SAH_DEPTH {
                sah_split(slice, &boxes, &centroid, clo, chi)
            } else {
                None
            };
            let m = m.unwrap_or_else(|| {
                let axis = (chi - clo).max_position();
                let half = slice.len() / 2;
                slice.select_nth_unstable_by(half, |&a, &b| {
                    centroid[a as usize][axis].total_cmp(&centroid[b as usize][axis])
                });
                half
            });
            let left = nodes.len();
            nodes.push(Node::EMPTY);
            nodes.push(Node::EMPTY);
            nodes[ni].start = left as u32;
            nodes[ni].count = 0;
            work.push((left, begin, begin + m, depth + 1));
            work.push((left + 1, begin + m, end, depth + 1));
        }
        Bvh { nodes, order }
    }

    /// False when some vertex is strictly above the plane `n · x = limit`.
    pub(super) fn max_vertex_height(&self, mesh: &TriMesh, n: DVec3, limit: f64) -> bool {
        let mut stack = [0u32; STACK];
        let mut sp = 1;
        while sp > 0 {
            sp -= 1;
            let nd = &self.nodes[stack[sp] as usize];
            let c = 0.5 * (nd.lo + nd.hi);
            let e = 0.5 * (nd.hi - nd.lo);
            if n.dot(c) + n.abs().dot(e) <= limit {
                continue;
            }
            if nd.count > 0 {
                let (s, k) = (nd.start as usize, nd.count as usize);
                for &t in &self.order[s..s + k] {
                    if mesh.tris[t as usize]
                        .iter()
                        .any(|&i| n.dot(mesh.positions[i]) > limit)
                    {
                        return false;
                    }
                }
            } else {
                stack[sp] = nd.start;
                stack[sp + 1] = nd.start + 1;
                sp += 2;
            }
        }
        true
    }
}

/// Partitions `slice` at the cheapest of the bin boundaries on any axis and returns the size
/// of the left part, or `None` when no split separates anything.
fn sah_split(
    slice: &mut [u32],
    boxes: &[(DVec3, DVec3)],
    centroid: &[DVec3],
    clo: DVec3,
    chi: DVec3,
) -> Option<usize> {
    let ext = chi - clo;
    let bin_of = |i: u32, axis: usize| -> usize {
        let x = (centroid[i as usize][axis] - clo[axis]) * (BINS as f64 / ext[axis]);
        (x as usize).min(BINS - 1)
    };
    let mut best: Option<(f64, usize, usize)> = None;
    for axis in 0..3 {
        if !(ext[axis] > 0.0) {
            continue;
        }
        let mut count = [0usize; BINS];
        let mut blo = [DVec3::INFINITY; BINS];
        let mut bhi = [DVec3::NEG_INFINITY; BINS];
        for &i in slice.iter() {
            let b = bin_of(i, axis);
            count[b] += 1;
            blo[b] = blo[b].min(boxes[i as usize].0);
            bhi[b] = bhi[b].max(boxes[i as usize].1);
        }
        // Right-to-left sweep first, then combine with the left-to-right one.
        let mut right_cost = [0.0; BINS];
        let (mut rlo, mut rhi, mut rn) = (DVec3::INFINITY, DVec3::NEG_INFINITY, 0usize);
        for b in (1..BINS).rev() {
            rlo = rlo.min(blo[b]);
            rhi = rhi.max(bhi[b]);
            rn += count[b];
            right_cost[b] = if rn > 0 {
                rn as f64 * half_area(rlo, rhi)
            } else {
                f64::NAN
            };
        }
        let (mut llo, mut lhi, mut ln) = (DVec3::INFINITY, DVec3::NEG_INFINITY, 0usize);
        for split in 1..BINS {
            llo = llo.min(blo[split - 1]);
            lhi = lhi.max(bhi[split - 1]);
            ln += count[split - 1];
            if ln == 0 || ln == slice.len() {
                continue;
            }
            let cost = ln as f64 * half_area(llo, lhi) + right_cost[split];
            if best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, axis, split));
            }
        }
    }
    let (_, axis, split) = best?;
    let mut m = 0;
    for k in 0..slice.len() {
        if bin_of(slice[k], axis) < split {
            slice.swap(k, m);
            m += 1;
        }
    }
    (m > 0 && m < slice.len()).then_some(m)
}
