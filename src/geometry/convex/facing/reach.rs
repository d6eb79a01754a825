//! Which cells of directions a ray from one facet can take to reach another.
//!
//! From facet F a ray can only leave through a facet Q whose polygon it can reach: its
//! direction lies in the cone of the differences `q − p` of points q of Q and p of F, which
//! is spanned by the vertices' differences (the differences of two polytopes are the
//! polytope of their vertices' differences). Two tests, the cheap one first:
//!
//! - a circular cone around the mean of the normalised vertex differences holds that cone,
//!   and a square's circular cone that misses it leaves the square out (bounding directions
//!   by cones as the cone-of-normals test bounds a patch's normals for culling: Shirman &
//!   Abi-Ezzi, "The cone of normals technique for fast processing of curved patches",
//!   Computer Graphics Forum 12(3), 1993);
//! - the exact one: on a cube face the cone lies in front of, its central projection is the
//!   convex hull of the projected vertex differences (a central projection keeps convexity
//!   in front of its plane), and a square is met when it overlaps that hull (separating
//!   axes: the square's two and the hull's edge normals; Gottschalk, Lin & Manocha,
//!   "OBBTree", SIGGRAPH 1996, §4). The long, thin girdle facets of a brilliant are where the
//!   circular bound is loosest.
//!
//! Every test is widened by [`CONE_MARGIN`], so a square left out is one no ray from F (to
//! rounding) can leave through Q in. Written here: a 2-D hull and a box test over a few
//! dozen points, simpler than a geometry crate's general polygon types.

use glam::DVec3;

use super::{CELLS, CellSet, PER_FACE, square_edge};

/// Angular margin (radians) added to every cone test: a ray's origin lies on its facet only
/// to rounding (about 10⁻¹⁵ of the solid's size; [`super::ON_FACET`] admits 10⁻¹²). Off the plane
/// by that much, it is off the polygon by that over the sine of the dihedral angle at the
/// nearest edge, which turns the direction to a facet at least [`NEAR`] away by under this
/// margin for every dihedral angle above 10⁻⁴ rad (0.006°).
const CONE_MARGIN: f64 = 1e-4;

/// Facet pairs with two vertices closer than this share of the solid's radius are listed
/// wherever they face the ray.
const NEAR: f64 = 1e-4;

/// A circular cone: unit axis, cosine and sine of its half-angle.
#[derive(Clone, Copy, Debug)]
struct Cone {
    axis: DVec3,
    cos: f64,
    sin: f64,
}

impl Cone {
    /// Whether two cones may share a direction: the angle between their axes is at most
    /// the sum of their half-angles, `cos(θ₁ + θ₂) = c₁c₂ − s₁s₂` (past π/2: always).
    fn meets(&self, other: &Cone) -> bool {
        let c = self.cos * other.cos - self.sin * other.sin;
        c <= 0.0 || self.axis.dot(other.axis) >= c
    }
}

/// The cone of directions from a point of outline `from` to one of outline `to` (see the
/// module doc), widened by [`CONE_MARGIN`]; `None` (every direction) where two of their
/// vertices are closer than `near` or the cone is a half-space or more.
fn pair_cone(from: &[DVec3], to: &[DVec3], near: f64) -> Option<Cone> {
    let mut dirs = Vec::with_capacity(from.len() * to.len());
    for &q in to {
        for &p in from {
            let d = q - p;
            let len = d.length();
            if len < near {
                return None;
            }
            dirs.push(d / len);
        }
    }
    let axis = dirs.iter().copied().sum::<DVec3>().try_normalize()?;
    let cos = dirs.iter().map(|d| d.dot(axis)).fold(1.0, f64::min);
    // Widened: cos(θ + μ) = cos θ cos μ − sin θ sin μ.
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    let (s, c) = CONE_MARGIN.sin_cos();
    let cos = cos * c - sin * s;
    (cos > 0.0).then(|| Cone {
        axis,
        cos,
        sin: (1.0 - cos * cos).max(0.0).sqrt(),
    })
}

/// The circular cone around the normalised `dirs`' mean that holds them all, or `None` when
/// it would be a half-space or more.
fn cone_around(dirs: &[DVec3]) -> Option<Cone> {
    let axis = dirs.iter().copied().sum::<DVec3>().try_normalize()?;
    let cos = dirs.iter().map(|d| d.dot(axis)).fold(1.0, f64::min);
    (cos > 0.0).then(|| Cone {
        axis,
        cos,
        sin: (1.0 - cos * cos).max(0.0).sqrt(),
    })
}

/// For every ordered facet pair (f, j), at `f · n + j`: the cells among `candidates[j]` (the
/// cells j's plane faces) that a ray from f can leave through j in, for outlines in the
/// lists' frame and the solid's `radius`; `corners` are the cells' corner directions.
/// `None` when `alive` turns false (asked once per facet: the lists are no longer wanted).
pub(super) fn pair_cells(
    outlines: &[Vec<DVec3>],
    candidates: &[CellSet],
    corners: &[[DVec3; 4]],
    radius: f64,
    alive: impl Fn() -> bool,
) -> Option<Vec<CellSet>> {
    let cone_of = |k: &[DVec3]| {
        let dirs: Vec<DVec3> = k.iter().map(|v| v.normalize()).collect();
        cone_around(&dirs).expect("a cell is narrow")
    };
    let cell_cones: Vec<Cone> = corners.iter().map(|k| cone_of(k)).collect();
    let face_cones: Vec<Cone> = (0..6)
        .map(|face| {
            let k = &corners[face * PER_FACE..(face + 1) * PER_FACE];
            let far: Vec<DVec3> = k.iter().flatten().copied().collect();
            cone_of(&far)
        })
        .collect();
    let cells_met = |c: &Cone| {
        let mut m = CellSet::EMPTY;
        for (face, face_cone) in face_cones.iter().enumerate() {
            if c.meets(face_cone) {
                for cell in face * PER_FACE..(face + 1) * PER_FACE {
                    if c.meets(&cell_cones[cell]) {
                        m.insert(cell);
                    }
                }
            }
        }
        m
    };
    let near = NEAR * radius;
    let n = outlines.len();
    let mut met = vec![CellSet::EMPTY; n * n];
    let mut scratch = Scratch::default();
    for f in 0..n {
        if !alive() {
            return None;
        }
        // A ray from f cannot leave through f (it faces away); listed where it faces, as the
        // full loop tests it.
        met[f * n + f] = candidates[f];
        for j in f + 1..n {
            // The cone from j to f is the one from f to j reversed.
            let (forward, back) = match pair_cone(&outlines[f], &outlines[j], near) {
                Some(c) => (
                    candidates[j].and(&cells_met(&c)),
                    candidates[f].and(&cells_met(&Cone { axis: -c.axis, ..c })),
                ),
                None => (candidates[j], candidates[f]),
            };
            let pair = (&outlines[f][..], &outlines[j][..]);
            (met[f * n + j], met[j * n + f]) =
                reach_cells(pair, near, (forward, back), &mut scratch);
        }
    }
    Some(met)
}

/// The cells (among `forward`) that directions from a point of outline `from` to one of
/// outline `to` can fall in, and those (among `back`) of directions from `to` to `from`.
///
/// The directions from `from` to `to` are the cone of the differences `q − p`, spanned by
/// the vertices' differences. Centrally projected onto a cube face it lies in front of, that
/// cone is the convex hull of the projected vertex differences (a central projection keeps
/// convexity in front of its plane), and a cell is met when its square, widened by the
/// projected [`CONE_MARGIN`], overlaps the hull (separating axes: the square's two and the
/// hull's edge normals; Gottschalk, Lin & Manocha, "OBBTree", SIGGRAPH 1996, §4). The
/// directions back are the same differences negated, whose hull on the opposite face is
/// this one turned by 180°: each pair's hulls are built once. A face the differences
/// straddle keeps all its candidates; a pair closer than `near` keeps them all.
fn reach_cells(
    (from, to): (&[DVec3], &[DVec3]),
    near: f64,
    (forward, back): (CellSet, CellSet),
    scratch: &mut Scratch,
) -> (CellSet, CellSet) {
    let diffs = &mut scratch.diffs;
    diffs.clear();
    for &q in to {
        for &p in from {
            let d = q - p;
            let len = d.length();
            if len < near {
                return (forward, back);
            }
            diffs.push((d, len));
        }
    }
    // A direction turned by μ moves its projection by at most (1 + u² + v²)·μ ≤ 3μ on a
    // face; 4μ leaves room for rounding.
    let widen = 4.0 * CONE_MARGIN;
    let (mut met, mut met_back) = (CellSet::EMPTY, CellSet::EMPTY);
    for face in 0..6 {
        // The differences on `face`; negated, on the opposite face.
        let opposite = face ^ 1;
        let (bits, bits_back) = (forward.0[face], back.0[opposite]);
        if bits | bits_back == 0 {
            continue;
        }
        let (a, sign) = (face / 2, if face % 2 == 0 { 1.0 } else { -1.0 });
        let (b, c) = ((a + 1) % 3, (a + 2) % 3);
        if diffs.iter().all(|(d, _)| d[a] * sign <= 0.0) {
            continue;
        }
        // Differences nearly parallel to the face project far out, which is harmless; only
        // those behind it or on its plane leave the projection unbounded.
        if !diffs.iter().all(|(d, len)| d[a] * sign > 1e-6 * len) {
            met.0[face] = bits;
            met_back.0[opposite] = bits_back;
            continue;
        }
        scratch.points.clear();
        scratch.points.extend(diffs.iter().map(|(d, _)| {
            let m = d[a] * sign;
            [d[b] / m, d[c] / m]
        }));
        convex_hull(&mut scratch.points, &mut scratch.hull, &mut scratch.edges);
        let edges = &scratch.edges;
        let (lo, hi) = scratch.points.iter().fold(
            ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
            |(lo, hi), p| {
                (
                    [lo[0].min(p[0]), lo[1].min(p[1])],
                    [hi[0].max(p[0]), hi[1].max(p[1])],
                )
            },
        );
        // Cell (i, j) of the face is the square [e_i, e_{i+1}] × [e_j, e_{j+1}], widened; the
        // one with k = i·CELLS + j on the opposite face holds the same square turned by 180°.
        let square = |i: usize| [square_edge(i) - widen, square_edge(i + 1) + widen];
        let squares = |lo: f64, hi: f64| {
            (0..CELLS).filter(move |&i| {
                let [s0, s1] = square(i);
                s1 >= lo && s0 <= hi
            })
        };
        for i in squares(lo[0], hi[0]) {
            for j in squares(lo[1], hi[1]) {
                let k = i * CELLS + j;
                if bits >> k & 1 == 1 && square_meets_hull(edges, square(i), square(j)) {
                    met.0[face] |= 1 << k;
                }
            }
        }
        for i in squares(-hi[0], -lo[0]) {
            for j in squares(-hi[1], -lo[1]) {
                let k = i * CELLS + j;
                let turned = |[s0, s1]: [f64; 2]| [-s1, -s0];
                if bits_back >> k & 1 == 1
                    && square_meets_hull(edges, turned(square(i)), turned(square(j)))
                {
                    met_back.0[opposite] |= 1 << k;
                }
            }
        }
    }
    (met, met_back)
}

/// Buffers [`reach_cells`] reuses from pair to pair.
#[derive(Default)]
struct Scratch {
    diffs: Vec<(DVec3, f64)>,
    points: Vec<[f64; 2]>,
    hull: Vec<[f64; 2]>,
    edges: Vec<HullEdge>,
}

/// The convex hull of `points` into `hull`, counter-clockwise (Andrew's monotone chain;
/// one or two points for a degenerate set), and its edges into `edges`. Sorts `points`.
fn convex_hull(points: &mut [[f64; 2]], hull: &mut Vec<[f64; 2]>, edges: &mut Vec<HullEdge>) {
    points.sort_unstable_by(|p, q| p[0].total_cmp(&q[0]).then(p[1].total_cmp(&q[1])));
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    hull.clear();
    let chain = |hull: &mut Vec<[f64; 2]>, p: [f64; 2], start: usize| {
        while hull.len() >= start + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
        {
            hull.pop();
        }
        hull.push(p);
    };
    for &p in points.iter() {
        chain(hull, p, 0);
    }
    hull.pop();
    let start = hull.len();
    for &p in points.iter().rev() {
        chain(hull, p, start);
    }
    hull.pop();
    if hull.is_empty() {
        hull.extend(points.first());
    }
    // Each edge's normal as an axis, with the points' farthest extent along it: rounding
    // turns the normal of a short edge (outlines have near-twin vertices where several
    // facets meet) far from the true one, and a line through the edge would then cut off
    // part of the hull; an axis with its measured extent never does.
    edges.clear();
    edges.extend(
        hull.iter()
            .zip(hull.iter().cycle().skip(1))
            .map(|(&p, &q)| {
                let outward = [q[1] - p[1], p[0] - q[0]];
                let reach = points
                    .iter()
                    .map(|x| x[0] * outward[0] + x[1] * outward[1])
                    .fold(f64::NEG_INFINITY, f64::max);
                HullEdge { outward, reach }
            }),
    );
}

/// An edge of a convex hull as a separating axis: its outward normal (not normalised) and
/// the hull's farthest extent along it.
#[derive(Clone, Copy)]
struct HullEdge {
    outward: [f64; 2],
    reach: f64,
}

/// Whether the square `u × v` meets the convex hull of `edges`, whose box it is known to
/// meet: along no edge's normal does the square lie wholly beyond the hull, which is so when
/// the square's corner least far along it (chosen by the normal's signs) does not.
fn square_meets_hull(edges: &[HullEdge], u: [f64; 2], v: [f64; 2]) -> bool {
    edges.iter().all(|e| {
        let corner = [
            if e.outward[0] > 0.0 { u[0] } else { u[1] },
            if e.outward[1] > 0.0 { v[0] } else { v[1] },
        ];
        corner[0] * e.outward[0] + corner[1] * e.outward[1] <= e.reach
    })
}
