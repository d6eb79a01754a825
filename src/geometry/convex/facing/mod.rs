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
//! square. That leaves 56 % of a round brilliant's planes per cell.
//!
//! Nearly every exit query starts on a facet (the one the path just met), and from a facet F
//! a ray can only leave through a facet whose polygon it can reach with a direction in the
//! square ([`reach`]): that leaves 12 % of the planes (docs/performance.md, "Faster exits").
//! These lists take tens of milliseconds and are built on a thread of their own
//! ([`Facing::list_per_facet`]); the cell lists serve meanwhile.
//!
//! Both lists are exact, not heuristic: a plane left out is one the full loop could not
//! answer with (facing away, or its polygon out of the ray's reach), the margins are far
//! above rounding, and the lists keep slot order so that ties go as in the full loop: the
//! answer is the full loop's bit for bit whichever list serves (tested on random rays from
//! random facet points, towards every other facet's corners and along the cells' edges). A
//! facet pair whose polygons touch or nearly do keeps the pair listed in every square that
//! faces it.
//!
//! The lists name slots and cells of directions, nothing placed: they are built once per cut,
//! in the frame of the solid as cut, and a moved, turned or scaled copy reads them with its
//! directions turned back into that frame (`ConvexSolid::to_lists`).
//!
//! No crate does this: it is a few lines over the solid's own planes, and a general spatial
//! index (a BVH over facets) would not use what makes it exact, the solid's convexity.

mod reach;

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, OnceLock, PoisonError, Weak};

use glam::DVec3;

/// Squares per cube face along each side: 6 × 8 × 8 = 384 cells, a face's in one word of
/// [`CellSet`]. On the round brilliant's paths an exit tests 15.9 planes with these, 22.7
/// with 4 × 4 squares (docs/performance.md, "Exits by reach"); the lists' size and build time
/// grow as the square of this.
pub(super) const CELLS: usize = 8;
pub(super) const PER_FACE: usize = CELLS * CELLS;
const CELL_COUNT: usize = 6 * PER_FACE;

/// Per-facet lists are built up to this many facets: they take about `facets² × 384 / 8`
/// bytes and a starting index per facet and cell (0.5 MB at a round brilliant's 89 facets),
/// and a hull per facet pair and cube face. Larger solids use the cell lists alone.
pub(super) const MAX_LISTED_FACETS: usize = 192;

/// How far below zero a corner's `n · corner` must be for the plane to be left out. Corners
/// are not normalised (their length is 1 to √3) and normals are unit, so rounding in a ray's
/// `denom` or its cell (about 10⁻¹⁶) is far inside it.
const MARGIN: f64 = 1e-9;

/// How far (share of the solid's radius) a ray's origin may be from its facet's plane for the
/// facet's list to be used; farther, the cell list is.
pub(super) const ON_FACET: f64 = 1e-12;

/// Rows of a solid listed per facet: slots fit a byte, and a byte indexes this many rows
/// with no bounds check.
pub(super) const LISTED_ROWS: usize = 256;
const _: () = assert!(MAX_LISTED_FACETS <= LISTED_ROWS);

/// The slots a ray may leave by: for a ray in cell c from facet f, `per_facet` (when built)
/// lists `slots[starts[f · CELL_COUNT + c]..]`; from elsewhere `cells` does. Slots and
/// directions only, no positions: the lists hold for the solid moved, turned or scaled, in
/// the frame they were built in.
#[derive(Debug)]
pub(super) struct Facing {
    cells: Lists<u32>,
    /// Set once built in the background ([`Facing::list_per_facet`]).
    per_facet: OnceLock<Lists<u8>>,
    /// Whether a thread is building `per_facet`.
    building: AtomicBool,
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

/// The `k`-th edge of the squares along a cube face's side, in its `u` or `v` coordinate
/// (`k = 0 ..= CELLS`, from −1 to 1).
fn square_edge(k: usize) -> f64 {
    2.0 * k as f64 / CELLS as f64 - 1.0
}

/// The four corner directions of every cell (not normalised), in [`cell_of`]'s order.
fn cell_corners() -> Vec<[DVec3; 4]> {
    let edge = square_edge;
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

/// A set of cells, a bit each: a cube face's squares in one word.
#[derive(Clone, Copy, Debug, PartialEq)]
struct CellSet([u64; 6]);
const _: () = assert!(PER_FACE <= 64);

impl CellSet {
    const EMPTY: Self = Self([0; 6]);

    /// The cells for which `test` holds.
    fn from_fn(test: impl Fn(usize) -> bool) -> Self {
        let mut set = Self::EMPTY;
        for cell in (0..CELL_COUNT).filter(|&c| test(c)) {
            set.insert(cell);
        }
        set
    }

    fn insert(&mut self, cell: usize) {
        self.0[cell / PER_FACE] |= 1 << (cell % PER_FACE);
    }

    fn contains(&self, cell: usize) -> bool {
        self.0[cell / PER_FACE] >> (cell % PER_FACE) & 1 == 1
    }

    fn and(mut self, other: &Self) -> Self {
        for (w, o) in self.0.iter_mut().zip(other.0) {
            *w &= o;
        }
        self
    }

    /// The cells, in increasing order.
    fn iter(self) -> impl Iterator<Item = usize> {
        self.0.into_iter().enumerate().flat_map(|(face, mut w)| {
            std::iter::from_fn(move || {
                (w != 0).then(|| {
                    let bit = w.trailing_zeros() as usize;
                    w &= w - 1;
                    face * PER_FACE + bit
                })
            })
        })
    }
}

/// The per-facet lists from the cells of every ordered facet pair (see [`reach::pair_cells`]).
fn per_facet_lists(met: &[CellSet], n: usize) -> Lists<u8> {
    let mut lists = Lists::new();
    let mut buckets: Vec<Vec<usize>> = vec![Vec::new(); CELL_COUNT];
    for f in 0..n {
        for j in 0..n {
            for cell in met[f * n + j].iter() {
                buckets[cell].push(j);
            }
        }
        for bucket in &mut buckets {
            lists.push(bucket.drain(..));
        }
    }
    lists
}

/// The per-facet lists for planes and outlines slot by slot in the lists' frame and the
/// solid's radius; `None` when `wanted` turns false first ([`reach::pair_cells`]).
fn build_per_facet(
    planes: &[DVec3],
    outlines: &[Vec<DVec3>],
    radius: f64,
    wanted: impl Fn() -> bool,
) -> Option<Lists<u8>> {
    let corners = cell_corners();
    let faced = faced(planes, &corners);
    let met = reach::pair_cells(outlines, &faced, &corners, radius, wanted)?;
    Some(per_facet_lists(&met, planes.len()))
}

/// The cells each plane faces: one of the cell's four corners has `n · corner ≥ 0`.
fn faced(planes: &[DVec3], corners: &[[DVec3; 4]]) -> Vec<CellSet> {
    planes
        .iter()
        .map(|n| CellSet::from_fn(|cell| corners[cell].iter().any(|&k| n.dot(k) >= -MARGIN)))
        .collect()
}

/// One per-facet build runs at a time: a cut dragged in the viewer asks for one per frame,
/// and all but the newest are no longer wanted by the time they would run.
static BUILDING: Mutex<()> = Mutex::new(());

impl Facing {
    /// The cell lists for planes given slot by slot (their outward unit normals) in the frame
    /// the lists are to be read in: under a millisecond for a round brilliant. The per-facet
    /// lists come later ([`Self::list_per_facet`]).
    pub(super) fn new(planes: &[DVec3]) -> Self {
        let faced = faced(planes, &cell_corners());
        let mut cells = Lists::new();
        for cell in 0..CELL_COUNT {
            cells.push((0..planes.len()).filter(|&s| faced[s].contains(cell)));
        }
        Self {
            cells,
            per_facet: OnceLock::new(),
            building: AtomicBool::new(false),
        }
    }

    /// Whether the per-facet lists are set, or the solid of `planes` slots is too large for
    /// them.
    pub(super) fn listed(&self, planes: usize) -> bool {
        planes > MAX_LISTED_FACETS || self.per_facet.get().is_some()
    }

    /// Builds the per-facet lists on this thread, after waiting for a build under way (which
    /// may have set them): for a render that wants them from its first sample more than its
    /// first pass at once, an offline one, whose instructions are then the same from run to
    /// run. Arguments as for [`Self::list_per_facet`].
    pub(super) fn list_now(&self, planes: &[DVec3], outlines: &[Vec<DVec3>], radius: f64) {
        let _one = BUILDING.lock().unwrap_or_else(PoisonError::into_inner);
        if self.listed(planes.len()) {
            return;
        }
        if let Some(lists) = build_per_facet(planes, outlines, radius, || true) {
            let _ = self.per_facet.set(lists);
        }
    }

    /// Whether the per-facet lists are still to be built: neither set nor being built, for
    /// a solid of `planes` slots.
    pub(super) fn unlisted(&self, planes: usize) -> bool {
        !self.listed(planes) && !self.building.load(Ordering::Acquire)
    }

    /// Builds the per-facet lists, for a solid of at most [`MAX_LISTED_FACETS`] facets, on a
    /// thread of their own: they take tens of milliseconds (a hull per facet pair and cube
    /// face), and exits use the cell lists until they are set, with the same answers. So a
    /// cut edited in the viewer shows its first pass at once. The planes and outlines are
    /// slot by slot in the lists' frame, with the solid's radius.
    ///
    /// A build stops at its next facet once `wanted` says no solid holds the lists (the cut
    /// was edited again); a solid that takes them up later asks again. Nothing happens while
    /// one is under way or when they are built; where no thread can be started, the cell
    /// lists serve alone.
    pub(super) fn list_per_facet(
        self: &Arc<Self>,
        planes: Vec<DVec3>,
        outlines: Vec<Vec<DVec3>>,
        radius: f64,
        wanted: impl Fn(&Weak<Self>) -> bool + Send + 'static,
    ) {
        if !self.unlisted(planes.len())
            || self
                .building
                .compare_exchange(false, true, Ordering::AcqRel, Ordering::Acquire)
                .is_err()
        {
            return;
        }
        let lists = Arc::downgrade(self);
        let build = move || {
            let wanted = || wanted(&lists);
            loop {
                let one = BUILDING.lock().unwrap_or_else(PoisonError::into_inner);
                let Some(facing) = lists.upgrade() else {
                    return;
                };
                if facing.per_facet.get().is_some() {
                    // Built meanwhile by [`Self::list_now`].
                    facing.building.store(false, Ordering::Release);
                    return;
                }
                drop(facing);
                let built = wanted()
                    .then(|| build_per_facet(&planes, &outlines, radius, wanted))
                    .flatten();
                drop(one);
                let Some(facing) = lists.upgrade() else {
                    return;
                };
                if let Some(built) = built {
                    let _ = facing.per_facet.set(built);
                }
                facing.building.store(false, Ordering::Release);
                // Stopped: a solid may have taken the lists up meanwhile and seen this build
                // under way.
                if facing.per_facet.get().is_some()
                    || !wanted()
                    || facing.building.swap(true, Ordering::AcqRel)
                {
                    return;
                }
            }
        };
        if std::thread::Builder::new()
            .name("exit lists".into())
            .spawn(build)
            .is_err()
        {
            self.building.store(false, Ordering::Release);
        }
    }

    /// The planes a ray in `cell` may leave by, from slot `from` when it starts on that
    /// facet (checked by the caller).
    pub(super) fn planes(&self, cell: usize, from: Option<usize>) -> Listed<'_> {
        match (from, self.per_facet.get()) {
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
                .get()
                .map(|l| share(l.slots.len(), l.starts.len())),
        )
    }

    /// Waits for the per-facet lists of a solid small enough to have them (for tests).
    #[cfg(test)]
    pub(super) fn wait_listed(&self) -> &Self {
        let start = std::time::Instant::now();
        while self.per_facet.get().is_none() {
            assert!(
                start.elapsed().as_secs() < 60,
                "the per-facet lists never came"
            );
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
        self
    }
}
