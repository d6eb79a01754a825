//! The planes a ray from inside can leave by, listed per cell of directions and, for a ray
//! that starts on a facet, per facet and cell.
//!
//! A ray that starts inside a convex solid leaves by a facet it moves towards, `n · dir > 0`;
//! the others cannot stop it. The directions are split as a cube map is: the face is the
//! direction's largest component and its sign, and the two other components over it,
//! `u, v ∈ [−1, 1]`, fall in one of `CELLS × CELLS` squares. Within one square the direction
//! is a positive multiple of `a + u·b + v·c` (unit axes a, b, c), so `n · dir` has the sign of
//! a function *linear* in (u, v): its largest value over the square is at one of the four
//! corners, and a plane whose four corner values are below zero faces away from the whole
//! square. That leaves about 60 % of a round brilliant's planes per cell.
//!
//! Nearly every exit query starts on a facet (the one the path just met), and from a facet F
//! a ray can only leave through a facet whose polygon it can reach: its direction lies in
//! the cone spanned by the differences `q − p` of points q of that polygon and p of F's. That
//! cone is bounded by a circular one around the mean of the normalised vertex differences
//! (the cone of a polytope's differences is spanned by its vertices' differences), the
//! square by a circular cone around its centre, and a facet whose cone does not meet the
//! square's is left out of F's list for that square (bounding directions by cones as the
//! cone-of-normals test bounds a patch's normals for culling: Shirman & Abi-Ezzi, "The cone
//! of normals technique for fast processing of curved patches", Computer Graphics Forum
//! 12(3), 1993). That leaves about a fifth of the planes (docs/performance.md, "Faster
//! exits").
//!
//! Both lists are exact, not heuristic: a plane left out is one the full loop could not
//! answer with (facing away, or its polygon out of the ray's reach), the margins below are
//! far above rounding, and the lists keep slot order so that ties go as in the full loop: the
//! answer is the full loop's bit for bit (tested on random rays from random facet points and
//! along the cells' edges). A facet pair whose polygons touch or nearly do (any two vertices
//! closer than [`NEAR`] of the solid's size), or whose differences span a half-space or more,
//! keeps the pair listed in every square that faces it.
//!
//! The lists name slots and cells of directions, nothing placed: they are built once per cut,
//! in the frame of the solid as cut, and a moved, turned or scaled copy reads them with its
//! directions turned back into that frame (`ConvexSolid::to_lists`).
//!
//! No crate does this: it is a few lines over the solid's own planes, and a general spatial
//! index (a BVH over facets) would not use what makes it exact, the solid's convexity.

use glam::DVec3;

/// Squares per cube face along each side: 6 × 4 × 4 = 96 cells. Finer squares approach the
/// lists' floor slowly while their number grows as the square of this (measured on the
/// round brilliant, docs/performance.md).
pub(super) const CELLS: usize = 4;
const CELL_COUNT: usize = 6 * CELLS * CELLS;
// The builder keeps a bit per cell in a u128.
const _: () = assert!(CELL_COUNT <= 128);

/// Per-facet lists are built up to this many facets: they take about `facets² × 96 / 5`
/// bytes (117 kB at a round brilliant's 89 facets) and `facets² × 96` cone tests at most.
/// Larger solids use the cell lists alone.
pub(super) const MAX_LISTED_FACETS: usize = 192;

/// How far below zero a corner's `n · corner` must be for the plane to be left out. Corners
/// are not normalised (their length is 1 to √3) and normals are unit, so rounding in a ray's
/// `denom` or its cell (about 10⁻¹⁶) is far inside it.
const MARGIN: f64 = 1e-9;

/// Angular margin (radians) added to every cone test: a ray's origin lies on its facet only
/// to rounding (about 10⁻¹⁵ of the solid's size; [`ON_FACET`] admits 10⁻¹²). Off the plane
/// by that much, it is off the polygon by that over the sine of the dihedral angle at the
/// nearest edge, which turns the direction to a facet at least [`NEAR`] away by under this
/// margin for every dihedral angle above 10⁻⁴ rad (0.006°).
const CONE_MARGIN: f64 = 1e-4;

/// Facet pairs with two vertices closer than this share of the solid's radius are listed
/// wherever they face the ray.
const NEAR: f64 = 1e-4;

/// How far (share of the solid's radius) a ray's origin may be from its facet's plane for the
/// facet's list to be used; farther, the cell list is.
pub(super) const ON_FACET: f64 = 1e-12;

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

/// Rows of a solid listed per facet: slots fit a byte, and a byte indexes this many rows
/// with no bounds check.
pub(super) const LISTED_ROWS: usize = 256;
const _: () = assert!(MAX_LISTED_FACETS <= LISTED_ROWS);

/// The slots a ray may leave by: for a ray in cell c from facet f, `per_facet` (when built)
/// lists `slots[starts[f · CELL_COUNT + c]..]`; from elsewhere `cells` does. Slots and
/// directions only, no positions: the lists hold for the solid moved, turned or scaled, in
/// the frame they were built in.
#[derive(Clone, Debug)]
pub(super) struct Facing {
    cells: Lists<u32>,
    per_facet: Option<Lists<u8>>,
}

/// The slots of one list, in increasing order.
pub(super) enum Listed<'a> {
    Facet(&'a [u8]),
    Cell(&'a [u32]),
}

/// Compressed lists of slots (`starts[k]..starts[k + 1]` in `slots`).
#[derive(Clone, Debug)]
struct Lists<S> {
    starts: Vec<u32>,
    slots: Vec<S>,
}

impl<S: TryFrom<usize>> Lists<S> {
    fn new() -> Self {
        Self {
            starts: vec![0],
            slots: Vec::new(),
        }
    }

    fn get(&self, k: usize) -> &[S] {
        &self.slots[self.starts[k] as usize..self.starts[k + 1] as usize]
    }

    /// Appends a list. Slots are below the solid's facet count, which the caller keeps within
    /// `S` (at most [`super::MAX_FACETS`] for u32, [`MAX_LISTED_FACETS`] for u8).
    fn push(&mut self, slots: impl Iterator<Item = usize>) {
        self.slots.extend(slots.map(|s| {
            S::try_from(s).unwrap_or_else(|_| unreachable!("slot {s} beyond its list's type"))
        }));
        self.starts.push(self.slots.len() as u32);
    }
}

/// The cell of a direction, or `None` for a zero or non-finite one (the caller then tests
/// every plane, as the full loop would).
pub(super) fn cell_of(dir: DVec3) -> Option<usize> {
    let a = dir.abs();
    let axis = if a.x >= a.y && a.x >= a.z {
        0
    } else if a.y >= a.z {
        1
    } else {
        2
    };
    let major = dir[axis];
    if !(major != 0.0 && dir.is_finite()) {
        return None;
    }
    let face = 2 * axis + usize::from(major < 0.0);
    let scale = 1.0 / major.abs();
    let square = |x: f64| (((x * scale + 1.0) * 0.5 * CELLS as f64) as usize).min(CELLS - 1);
    let (u, v) = (square(dir[(axis + 1) % 3]), square(dir[(axis + 2) % 3]));
    Some((face * CELLS + u) * CELLS + v)
}

/// The four corner directions of every cell (not normalised), in [`cell_of`]'s order.
fn cell_corners() -> Vec<[DVec3; 4]> {
    let edge = |k: usize| 2.0 * k as f64 / CELLS as f64 - 1.0;
    let mut out = Vec::with_capacity(CELL_COUNT);
    for face in 0..6 {
        let (axis, sign) = (face / 2, if face % 2 == 0 { 1.0 } else { -1.0 });
        for u in 0..CELLS {
            for v in 0..CELLS {
                out.push(
                    [(u, v), (u + 1, v), (u, v + 1), (u + 1, v + 1)].map(|(i, j)| {
                        let mut corner = DVec3::ZERO;
                        corner[axis] = sign;
                        corner[(axis + 1) % 3] = edge(i);
                        corner[(axis + 2) % 3] = edge(j);
                        corner
                    }),
                );
            }
        }
    }
    out
}

/// The cells for which `test` holds, as bits.
fn mask(test: impl Fn(usize) -> bool) -> u128 {
    (0..CELL_COUNT).fold(0, |m, cell| if test(cell) { m | 1 << cell } else { m })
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

impl Facing {
    /// The lists for planes given slot by slot (their outward unit normals) with their
    /// facets' outlines, and the solid's radius, all in the frame the lists are to be read
    /// in.
    ///
    /// Built once per cut (a stone moved or turned keeps its lists), with masks of the 96
    /// cells: which cells a plane faces, which a facet pair's cone meets (tested first
    /// against the six cube faces' cones, which leaves out most cells at once).
    pub(super) fn new(planes: &[DVec3], outlines: &[Vec<DVec3>], radius: f64) -> Self {
        let corners = cell_corners();
        let faced: Vec<u128> = planes
            .iter()
            .map(|n| mask(|cell| corners[cell].iter().any(|&k| n.dot(k) >= -MARGIN)))
            .collect();
        let mut cells = Lists::new();
        for cell in 0..CELL_COUNT {
            cells.push((0..planes.len()).filter(|&s| faced[s] >> cell & 1 == 1));
        }
        let per_facet = (planes.len() <= MAX_LISTED_FACETS).then(|| {
            let cone_of = |k: &[DVec3]| {
                let dirs: Vec<DVec3> = k.iter().map(|v| v.normalize()).collect();
                cone_around(&dirs).expect("a cell is narrow")
            };
            let cell_cones: Vec<Cone> = corners.iter().map(|k| cone_of(k)).collect();
            let face_cones: Vec<Cone> = (0..6)
                .map(|face| {
                    let k = &corners[face * CELLS * CELLS..(face + 1) * CELLS * CELLS];
                    let far: Vec<DVec3> = k.iter().flatten().copied().collect();
                    cone_of(&far)
                })
                .collect();
            let near = NEAR * radius;
            let n = planes.len();
            // The cone from f to j is the one from j to f reversed: each pair computed once.
            let mut cones: Vec<Option<Cone>> = vec![None; n * n];
            for f in 0..n {
                for j in f..n {
                    let cone = pair_cone(&outlines[f], &outlines[j], near);
                    cones[f * n + j] = cone;
                    cones[j * n + f] = cone.map(|c| Cone { axis: -c.axis, ..c });
                }
            }
            let per_face = CELLS * CELLS;
            let cells_met = |c: &Cone| {
                let mut m = 0u128;
                for (face, face_cone) in face_cones.iter().enumerate() {
                    if c.meets(face_cone) {
                        for cell in face * per_face..(face + 1) * per_face {
                            if c.meets(&cell_cones[cell]) {
                                m |= 1 << cell;
                            }
                        }
                    }
                }
                m
            };
            let mut lists = Lists::new();
            let mut buckets: Vec<Vec<usize>> = vec![Vec::new(); CELL_COUNT];
            for f in 0..n {
                for j in 0..n {
                    let mut met = faced[j] & cones[f * n + j].as_ref().map_or(u128::MAX, cells_met);
                    while met != 0 {
                        buckets[met.trailing_zeros() as usize].push(j);
                        met &= met - 1;
                    }
                }
                for bucket in &mut buckets {
                    lists.push(bucket.drain(..));
                }
            }
            lists
        });
        Self { cells, per_facet }
    }

    /// The planes a ray in `cell` may leave by, from slot `from` when it starts on that
    /// facet (checked by the caller).
    pub(super) fn planes(&self, cell: usize, from: Option<usize>) -> Listed<'_> {
        match (from, &self.per_facet) {
            (Some(f), Some(lists)) => Listed::Facet(lists.get(f * CELL_COUNT + cell)),
            _ => Listed::Cell(self.cells.get(cell)),
        }
    }

    /// The mean share of a solid's `planes` a cell's list holds, and a facet's (for tests).
    #[cfg(test)]
    pub(super) fn mean_shares(&self, planes: usize) -> (f64, Option<f64>) {
        let n = planes as f64;
        let share = |slots: usize, starts: usize| slots as f64 / ((starts - 1) as f64 * n);
        (
            share(self.cells.slots.len(), self.cells.starts.len()),
            self.per_facet
                .as_ref()
                .map(|l| share(l.slots.len(), l.starts.len())),
        )
    }
}
