//! Exact convex solids given by facet planes.
//!
//! A faceted gem is, for every convex design, the intersection of the half-spaces
//! `n_i · x <= d_i` of its facets. Intersecting a ray with that set is exact and watertight by
//! construction: the entering and leaving distances come from one interval computation
//! (Kay & Kajiya, "Ray tracing complex scenes", SIGGRAPH 1986, the slab method generalised to
//! arbitrary planes; also Haines, "Fast ray–convex polyhedron intersection", Graphics Gems II,
//! 1991), so a ray can never slip between two facets the way it can between two triangles.
//! Planes are stored as separate x/y/z/d arrays, padded to a multiple of [`LANES`], and
//! the entering loop processes [`LANES`] at a time with branch-free selects where the build
//! allows AVX2. A ray from inside is tested only against the facets it can leave by, listed
//! per direction cell and per facet it starts on ([`facing`]): about an eighth of a round
//! brilliant's planes, with the full loop's answer.
//!
//! The facet outlines (for display, OBJ export, volume and area) come from clipping a large
//! square in each plane against all other half-spaces (Sutherland–Hodgman), nearest planes
//! first so that building a solid of n facets costs O(n²) plane tests (see [`facet_polygons`]).
//! A half-space intersection by duality (a 3-D convex hull of the dual points) would be
//! O(n log n), but it needs an interior point found by linear programming and exact
//! predicates to survive the many coplanar dual points of a ring of facets; at the facet
//! limit [`MAX_FACETS`] the clipping takes about a second, so the simpler exact-enough method
//! stays.

use std::sync::{Arc, OnceLock, PoisonError, Weak};

use glam::{DMat3, DQuat, DVec3};

use super::ray::Ray;

/// One facet half-space `normal · x <= d` (outward unit normal), with the facet's name.
#[derive(Clone, Debug, PartialEq)]
pub struct FacetPlane {
    pub normal: DVec3,
    pub d: f64,
    pub name: String,
}

impl FacetPlane {
    pub fn new(normal: DVec3, d: f64, name: impl Into<String>) -> Self {
        Self {
            normal,
            d,
            name: name.into(),
        }
    }

    /// The plane with outward normal `normal` that passes through `point`.
    pub fn through(normal: DVec3, point: DVec3, name: impl Into<String>) -> Self {
        let normal = normal.normalize();
        Self::new(normal, normal.dot(point), name)
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SolidError {
    #[error("a solid needs at least 4 facet planes, got {0}")]
    TooFewPlanes(usize),
    #[error("facet {index} ({name}) has a zero or non-finite normal or distance")]
    BadPlane { index: usize, name: String },
    #[error(
        "the facet half-spaces do not close a bounded solid: it is open towards ({:.3}, {:.3}, {:.3})",
        .0.x, .0.y, .0.z
    )]
    Unbounded(DVec3),
    #[error("the facet half-spaces have an empty (or flat) intersection")]
    Empty,
    #[error(
        "{count} facet planes is more than the {MAX_FACETS} a stone may have \
         (real designs have a few hundred; each ray tests every facet)"
    )]
    TooManyPlanes { count: usize },
}

/// The most facet planes a solid may have. The most elaborate published designs have a few
/// hundred facets; this is far above them, and a solid this size still builds in about a
/// second on two cores (docs/reliability.md), while every ray's cost grows with the count.
pub const MAX_FACETS: usize = 10_000;

/// Where a ray meets the surface: distance along the ray and the facet index.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceHit {
    pub t: f64,
    pub facet: usize,
}

/// Planes per chunk of the intersection loops: 8 f64 lanes fill two AVX2 or one AVX-512
/// register and four SSE2 ones, so the same code vectorises for every x86-64 level.
const LANES: usize = 8;

/// A bounded convex polyhedron.
#[derive(Clone, Debug)]
pub struct ConvexSolid {
    /// Number of real facets; the plane arrays are padded past it (see [`pad`]).
    n: usize,
    /// The plane arrays hold the facets largest first (`facet_of[slot]` is the facet in slot
    /// `slot`, `slot_of` the inverse): a ray that misses is most often cut off by one of the
    /// large facets, and the entering loop stops as soon as its interval is empty (3 % fewer
    /// instructions per path of the default scene). Facets keep the order they were given in,
    /// which a GemCad design's tiers follow.
    facet_of: Vec<usize>,
    slot_of: Vec<usize>,
    nx: Vec<f64>,
    ny: Vec<f64>,
    nz: Vec<f64>,
    d: Vec<f64>,
    names: Vec<String>,
    polygons: Vec<Vec<DVec3>>,
    center: DVec3,
    radius: f64,
    /// Each slot's `[nx, ny, nz, d]`, padded with zero rows to at least [`LISTED_ROWS`]: the
    /// exit loop reads its listed planes here, by byte slots without a bounds check.
    rows: Vec<[f64; 4]>,
    /// The planes a ray from inside can leave by ([`facing`]), built at the first exit
    /// query: a solid is built several times before one is placed and traced (checking a
    /// file, cutting, then placing the stone), and the lists take milliseconds.
    facing: OnceLock<Arc<Facing>>,
    /// The frame the lists are built in: the solid as first built, before it was moved,
    /// turned or scaled ([`Self::transformed`]). Lists hold slots and directions only, so a
    /// turned stone keeps them, and a direction is taken into their frame by `to_lists`.
    to_lists: DMat3,
    /// The untransformed solid's planes and outlines, as bits: the key its lists are
    /// remembered by in [`FACINGS`], the same for the stone in every pose.
    lists_key: ListsKey,
}

/// Below this many planes a solid builds in a few milliseconds and is not remembered.
const MEMO_MIN_PLANES: usize = 256;
/// How many large solids are remembered (a few MB each at the facet limit).
const MEMO_SOLIDS: usize = 4;
static MEMO: std::sync::Mutex<Vec<(Vec<FacetPlane>, ConvexSolid)>> =
    std::sync::Mutex::new(Vec::new());

/// The exit lists of the last few solids traced, keyed by their untransformed planes' and
/// outlines' bits.
static FACINGS: std::sync::Mutex<Vec<(ListsKey, Arc<Facing>)>> = std::sync::Mutex::new(Vec::new());
/// Whether a solid holds `lists` (or is about to): more owners than [`FACINGS`].
fn held_by_a_solid(lists: &Weak<Facing>) -> bool {
    let memo = FACINGS.lock().unwrap_or_else(PoisonError::into_inner);
    let in_memo = memo
        .iter()
        .any(|(_, f)| std::ptr::eq(Arc::as_ptr(f), lists.as_ptr()));
    lists.strong_count() > usize::from(in_memo)
}

/// The bits of a cut's untransformed planes and outlines ([`ConvexSolid::lists_key`]).
type ListsKey = Arc<[u64]>;
/// How many are kept (a round brilliant's take about 0.6 MB).
const FACINGS_KEPT: usize = 4;

/// Relative size of the clipping square against the solid's scale; a vertex this far out means
/// the half-spaces leave the solid open.
const FAR: f64 = 1.0e6;

impl ConvexSolid {
    /// Builds the solid, dropping facets that do not touch it (redundant planes).
    ///
    /// A scene's stone is built from the same planes several times (checking the file,
    /// placing the stone, each edit in the viewer rebuilding the scene), so solids of
    /// [`MEMO_MIN_PLANES`] planes or more are remembered: the last [`MEMO_SOLIDS`] are
    /// returned for equal planes without clipping again.
    pub fn new(planes: Vec<FacetPlane>) -> Result<Self, SolidError> {
        if planes.len() < 4 {
            return Err(SolidError::TooFewPlanes(planes.len()));
        }
        if planes.len() > MAX_FACETS {
            return Err(SolidError::TooManyPlanes {
                count: planes.len(),
            });
        }
        if planes.len() < MEMO_MIN_PLANES {
            return Self::build(planes);
        }
        let memo = || {
            MEMO.lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
        };
        if let Some((_, solid)) = memo().iter().find(|(p, _)| *p == planes) {
            return Ok(solid.clone());
        }
        let solid = Self::build(planes.clone())?;
        let mut memo = memo();
        memo.insert(0, (planes, solid.clone()));
        memo.truncate(MEMO_SOLIDS);
        Ok(solid)
    }

    fn build(planes: Vec<FacetPlane>) -> Result<Self, SolidError> {
        let mut clean = Vec::with_capacity(planes.len());
        for (index, p) in planes.into_iter().enumerate() {
            let len = p.normal.length();
            if !(len.is_finite() && len > 1e-12 && p.d.is_finite()) {
                return Err(SolidError::BadPlane {
                    index,
                    name: p.name,
                });
            }
            clean.push(FacetPlane::new(p.normal / len, p.d / len, p.name));
        }
        let scale = clean.iter().map(|p| p.d.abs()).fold(1e-9, f64::max);
        let far = FAR * scale;
        let polygons = facet_polygons(&clean, far);
        // A vertex on the clipping square means the solid is open in that direction.
        for poly in &polygons {
            if let Some(v) = poly.iter().find(|v| v.abs().max_element() > 0.5 * far) {
                return Err(SolidError::Unbounded(v.normalize()));
            }
        }
        // Clip again from a square fitted to the solid: outlines cut from a square 10⁶ times
        // too large lose about six digits.
        let extent = polygons
            .iter()
            .flatten()
            .map(|v| v.abs().max_element())
            .fold(0.0, f64::max);
        let polygons = facet_polygons(&clean, 4.0 * extent + scale);
        let min_area = 1e-12 * scale * scale;
        let mut kept = Vec::new();
        let mut kept_polys = Vec::new();
        for (p, poly) in clean.into_iter().zip(polygons) {
            if polygon_area(&poly) > min_area {
                kept.push(p);
                kept_polys.push(poly);
            }
        }
        if kept.len() < 4 {
            return Err(SolidError::Empty);
        }
        let verts: Vec<DVec3> = kept_polys.iter().flatten().copied().collect();
        let center = verts.iter().copied().sum::<DVec3>() / verts.len() as f64;
        let radius = verts.iter().map(|v| v.distance(center)).fold(0.0, f64::max) * (1.0 + 1e-9);
        let mut facet_of: Vec<usize> = (0..kept.len()).collect();
        facet_of.sort_by(|&a, &b| {
            polygon_area(&kept_polys[b]).total_cmp(&polygon_area(&kept_polys[a]))
        });
        let mut slot_of = vec![0; kept.len()];
        for (slot, &f) in facet_of.iter().enumerate() {
            slot_of[f] = slot;
        }
        let by_slot = || facet_of.iter().map(|&f| &kept[f]);
        let (nx, ny, nz) = (
            pad(by_slot().map(|p| p.normal.x), 0.0),
            pad(by_slot().map(|p| p.normal.y), 0.0),
            pad(by_slot().map(|p| p.normal.z), 0.0),
        );
        let d = pad(by_slot().map(|p| p.d), f64::MAX);
        let lists_key = facet_of
            .iter()
            .flat_map(|&f| {
                let p = &kept[f];
                [p.normal.x, p.normal.y, p.normal.z, p.d]
                    .into_iter()
                    .chain(kept_polys[f].iter().flat_map(|v| v.to_array()))
            })
            .chain([radius])
            .map(f64::to_bits)
            .collect();
        let mut solid = Self {
            n: kept.len(),
            nx,
            ny,
            nz,
            d,
            facet_of,
            slot_of,
            names: kept.into_iter().map(|p| p.name).collect(),
            polygons: kept_polys,
            center,
            radius,
            rows: Vec::new(),
            facing: OnceLock::new(),
            to_lists: DMat3::IDENTITY,
            lists_key,
        };
        solid.rows = solid.slot_rows();
        if solid.volume() <= 1e-12 * scale.powi(3) {
            return Err(SolidError::Empty);
        }
        Ok(solid)
    }

    pub fn facet_count(&self) -> usize {
        self.n
    }

    pub fn normal(&self, facet: usize) -> DVec3 {
        let s = self.slot_of[facet];
        DVec3::new(self.nx[s], self.ny[s], self.nz[s])
    }

    pub fn facet_name(&self, facet: usize) -> &str {
        &self.names[facet]
    }

    pub fn planes(&self) -> Vec<FacetPlane> {
        (0..self.facet_count())
            .map(|i| {
                let d = self.d[self.slot_of[i]];
                FacetPlane::new(self.normal(i), d, self.names[i].clone())
            })
            .collect()
    }

    /// Facet outlines, counter-clockwise seen from outside.
    pub fn facet_polygons(&self) -> &[Vec<DVec3>] {
        &self.polygons
    }

    pub fn bounding_sphere(&self) -> (DVec3, f64) {
        (self.center, self.radius)
    }

    /// True when `p` is inside or on the surface (within `eps`).
    pub fn contains(&self, p: DVec3, eps: f64) -> bool {
        (0..self.facet_count()).all(|i| self.normal(i).dot(p) - self.d[self.slot_of[i]] <= eps)
    }

    /// The first point where a ray that starts **outside** enters the solid, with `0 < t < t_max`.
    ///
    /// Grazing rays (entering and leaving at the same distance: along an edge or through a
    /// vertex) miss; any ray that is reported entering has a well-defined exit.
    pub fn enter(&self, ray: &Ray, t_max: f64) -> Option<SurfaceHit> {
        // Bounding-sphere rejection first: most rays of a frame never come near the stone.
        let oc = ray.origin - self.center;
        let b = oc.dot(ray.dir);
        let c = oc.length_squared() - self.radius * self.radius;
        if c > 0.0 && (b > 0.0 || b * b < c) {
            return None;
        }
        self.enter_planes(ray, t_max)
    }

    /// Where a ray that starts **inside** (or on the surface, heading in) leaves the solid.
    ///
    /// Only facets the ray moves towards can be the exit, so a ray that starts on the facet it
    /// just reflected from or refracted through never re-hits it: no epsilon offsets needed.
    pub fn exit(&self, ray: &Ray) -> Option<SurfaceHit> {
        self.exit_from(ray, None)
    }

    /// [`Self::exit`] for a ray that starts on facet `from` (the one a path just met): only
    /// the facets it can reach from there are tested ([`facing`]), the same answer as testing
    /// all. An origin off that facet's plane (beyond rounding) is answered as by `exit`.
    pub fn exit_from(&self, ray: &Ray, from: Option<usize>) -> Option<SurfaceHit> {
        let Some(cell) = facing::cell_of(self.to_lists * ray.dir) else {
            return self.exit_all(ray);
        };
        let o = ray.origin;
        let rows = &self.rows;
        let on = |&slot: &usize| {
            let [x, y, z, d] = rows[slot];
            (x * o.x + y * o.y + z * o.z - d).abs() <= facing::ON_FACET * self.radius
        };
        let from = from.and_then(|f| self.slot_of.get(f).copied()).filter(on);
        match self.facing().planes(cell, from) {
            Listed::Facet(slots) => {
                let Ok(rows) = <&[[f64; 4]; LISTED_ROWS]>::try_from(&rows[..LISTED_ROWS]) else {
                    return self.exit_all(ray);
                };
                let planes = slots
                    .iter()
                    .map(|&s| (rows[usize::from(s)], usize::from(s)));
                self.exit_over(ray, planes)
            }
            Listed::Cell(slots) => {
                self.exit_over(ray, slots.iter().map(|&s| (rows[s as usize], s as usize)))
            }
        }
    }

    /// The same solid scaled about the origin, rotated, then translated. Planes, outlines and
    /// the bounding sphere are mapped, not rebuilt: a similarity keeps every facet and its
    /// order, and this costs O(n) where rebuilding costs O(n²).
    pub fn transformed(
        &self,
        scale: f64,
        rotation: DQuat,
        translation: DVec3,
    ) -> Result<Self, SolidError> {
        if !(scale.is_finite() && scale > 0.0) {
            return Err(SolidError::Empty);
        }
        let rotation = rotation.normalize();
        let point = |v: DVec3| rotation * (v * scale) + translation;
        let mut out = self.clone();
        for slot in 0..self.n {
            let n = rotation * DVec3::new(self.nx[slot], self.ny[slot], self.nz[slot]);
            let d = self.d[slot] * scale + n.dot(translation);
            if !(n.is_finite() && d.is_finite()) {
                let facet = self.facet_of[slot];
                return Err(SolidError::BadPlane {
                    index: facet,
                    name: self.names[facet].clone(),
                });
            }
            (out.nx[slot], out.ny[slot], out.nz[slot], out.d[slot]) = (n.x, n.y, n.z, d);
        }
        for poly in &mut out.polygons {
            for v in poly.iter_mut() {
                *v = point(*v);
            }
        }
        out.center = point(self.center);
        out.radius = self.radius * scale;
        out.rows = out.slot_rows();
        // The lists (and the key, and a built `facing`) are the same for the moved solid;
        // its directions reach their frame through the inverse turn first.
        out.to_lists = self.to_lists * DMat3::from_quat(rotation.inverse());
        Ok(out)
    }

    /// [`Self::rows`] from the plane arrays.
    fn slot_rows(&self) -> Vec<[f64; 4]> {
        let mut rows = vec![[0.0; 4]; self.n.max(LISTED_ROWS)];
        for (slot, row) in rows.iter_mut().enumerate().take(self.n) {
            *row = [self.nx[slot], self.ny[slot], self.nz[slot], self.d[slot]];
        }
        rows
    }

    /// The exit lists, built on first use or taken from [`FACINGS`]: every edit in the
    /// viewer rebuilds the scene's solids, most often with the same cut (turning the stone,
    /// an index or absorption slider), and building the lists would add milliseconds to the
    /// first pass after each. The per-facet lists follow in the background.
    fn facing(&self) -> &Facing {
        self.facing.get_or_init(|| {
            let memo = || FACINGS.lock().unwrap_or_else(PoisonError::into_inner);
            let kept = memo()
                .iter()
                .find(|(k, _)| *k == self.lists_key)
                .map(|(_, f)| Arc::clone(f));
            let facing = kept.unwrap_or_else(|| {
                let facing = Arc::new(Facing::new(&self.list_frame_normals()));
                let mut memo = memo();
                memo.insert(0, (Arc::clone(&self.lists_key), Arc::clone(&facing)));
                memo.truncate(FACINGS_KEPT);
                facing
            });
            // A build stopped when no solid held the lists (the scene before dropped first)
            // starts again for this one.
            if facing.unlisted(self.n) {
                let (normals, outlines) = (self.list_frame_normals(), self.list_frame_outlines());
                facing.list_per_facet(normals, outlines, self.radius, held_by_a_solid);
            }
            facing
        })
    }

    /// Builds the exit lists now, the per-facet ones on this thread (or waits for the build
    /// under way), where they would otherwise follow in the background: for an offline
    /// render, which then uses them from its first sample.
    pub fn list_exits_now(&self) {
        let facing = self.facing();
        if !facing.listed(self.n) {
            let (normals, outlines) = (self.list_frame_normals(), self.list_frame_outlines());
            facing.list_now(&normals, &outlines, self.radius);
        }
    }

    /// The facets' outlines slot by slot, taken into the lists' frame.
    fn list_frame_outlines(&self) -> Vec<Vec<DVec3>> {
        (0..self.n)
            .map(|s| {
                let poly = &self.polygons[self.facet_of[s]];
                poly.iter().map(|&v| self.to_lists * v).collect()
            })
            .collect()
    }

    /// The planes' normals slot by slot, taken into the lists' frame (a turn: the cones
    /// between outlines are those of their differences, which a move leaves as they are).
    fn list_frame_normals(&self) -> Vec<DVec3> {
        (0..self.n)
            .map(|s| self.to_lists * DVec3::new(self.nx[s], self.ny[s], self.nz[s]))
            .collect()
    }

    /// Fan triangulation of every facet (outward winding).
    pub fn triangles(&self) -> Vec<[DVec3; 3]> {
        let mut tris = Vec::new();
        for poly in &self.polygons {
            for k in 1..poly.len().saturating_sub(1) {
                tris.push([poly[0], poly[k], poly[k + 1]]);
            }
        }
        tris
    }

    pub fn surface_area(&self) -> f64 {
        self.polygons.iter().map(|p| polygon_area(p)).sum()
    }

    /// Divergence theorem: V = (1/3) Σ A_i d_i for outward unit normals.
    pub fn volume(&self) -> f64 {
        self.polygons
            .iter()
            .zip(&self.slot_of)
            .map(|(p, &s)| polygon_area(p) * self.d[s])
            .sum::<f64>()
            / 3.0
    }
}

/// The plane loops. Entering comes in two forms that give the same answers bit for bit
/// (tested on rays through edges and vertices too): branchy scalar code, fastest when the
/// compiler may only use SSE2 (the x86-64 baseline), which compares distances by
/// cross-multiplying (one division per ray, not one per plane: a division's latency is that
/// of four products), and branch-free lanes of [`LANES`] planes with selects, which vectorise
/// well once AVX2 is allowed. Measured on this machine (docs/performance.md): lanes are
/// 0.7–0.9× the scalar loop with the baseline target and 1.5–1.6× with
/// `-C target-cpu=x86-64-v3`; so a build for AVX2 picks the lanes, every other build the
/// scalar loop. Leaving is one scalar loop over the listed planes ([`facing`]): the lanes
/// gained only 1.1× on all planes with AVX2, and the lists leave an eighth of them. Run-time
/// dispatch is not worth a dependency: `multiversion` would need
/// `unsafe` here, which this crate forbids, and `pulp` (safe) could at best give what a build
/// for this machine's AVX-512 gives the whole renderer, ≤ 5 % (docs/performance.md, "Tried and rejected").
impl ConvexSolid {
    #[cfg(target_feature = "avx2")]
    fn enter_planes(&self, ray: &Ray, t_max: f64) -> Option<SurfaceHit> {
        self.enter_lanes(ray, t_max)
    }

    #[cfg(not(target_feature = "avx2"))]
    fn enter_planes(&self, ray: &Ray, t_max: f64) -> Option<SurfaceHit> {
        self.enter_scalar(ray, t_max)
    }

    /// The planes' x, y, z, d without their padding, zipped: iterating them needs no bounds
    /// checks, which indexing four arrays took (a fifth of the scalar loops' instructions).
    #[cfg_attr(target_feature = "avx2", allow(dead_code))]
    fn plane_slices(&self) -> impl Iterator<Item = (((&f64, &f64), &f64), &f64)> {
        let n = self.n;
        self.nx[..n]
            .iter()
            .zip(&self.ny[..n])
            .zip(&self.nz[..n])
            .zip(&self.d[..n])
    }

    /// Kay & Kajiya's interval over all planes: the largest entering distance (first facet on
    /// ties), the smallest leaving one; a plane parallel to the ray with the origin outside
    /// it is a miss. `t_in` only grows and `t_out` only shrinks, so the loop stops as soon as
    /// the interval is empty or lies outside (0, t_max): the answer is then a miss whatever
    /// the remaining planes say. (Measured: the share of `enter` in a full-model profile of the
    /// default scene fell from 15 % to 13.5 %; an extra bounding-box test gained nothing.)
    #[cfg_attr(target_feature = "avx2", allow(dead_code))]
    fn enter_scalar(&self, ray: &Ray, t_max: f64) -> Option<SurfaceHit> {
        let (o, dir) = (ray.origin, ray.dir);
        // t_in = a_in / b_in and t_out = a_out / b_out with b > 0, compared by cross-multiplying:
        // one division per ray instead of one per plane. b = 0 stands for −∞ and +∞.
        let (mut a_in, mut b_in) = (-1.0, 0.0);
        let (mut a_out, mut b_out) = (1.0, 0.0);
        let mut facet = usize::MAX;
        for (i, (((&nx, &ny), &nz), &d)) in self.plane_slices().enumerate() {
            let denom = nx * dir.x + ny * dir.y + nz * dir.z;
            let dist = d - (nx * o.x + ny * o.y + nz * o.z);
            if denom < 0.0 {
                // t = dist / denom = (−dist) / (−denom).
                let (a, b) = (-dist, -denom);
                if a * b_in > a_in * b {
                    (a_in, b_in) = (a, b);
                    facet = i;
                    // t_in < t_out and t_in < t_max.
                    if !(a_in * b_out < a_out * b_in && a_in < t_max * b_in) {
                        return None;
                    }
                }
            } else if denom > 0.0 {
                if dist * b_out < a_out * denom {
                    (a_out, b_out) = (dist, denom);
                    // t_in < t_out and t_out > 0.
                    if !(a_in * b_out < a_out * b_in && a_out > 0.0) {
                        return None;
                    }
                }
            } else if dist < 0.0 {
                return None;
            }
        }
        if b_in == 0.0 {
            return None;
        }
        let t_in = a_in / b_in;
        let t_out = if b_out > 0.0 {
            a_out / b_out
        } else {
            f64::INFINITY
        };
        (t_in < t_out && t_in > 0.0 && t_in < t_max).then(|| SurfaceHit {
            t: t_in,
            facet: self.facet_of[facet],
        })
    }

    /// [`Self::exit_over`] all planes.
    fn exit_all(&self, ray: &Ray) -> Option<SurfaceHit> {
        let n = self.n;
        let planes = (0..n).map(|i| ([self.nx[i], self.ny[i], self.nz[i], self.d[i]], i));
        self.exit_over(ray, planes)
    }

    /// The smallest leaving distance over `planes` (`[nx, ny, nz, d]` and slot, in increasing
    /// slot order), first slot on ties.
    #[inline(always)]
    fn exit_over(
        &self,
        ray: &Ray,
        planes: impl Iterator<Item = ([f64; 4], usize)>,
    ) -> Option<SurfaceHit> {
        let (o, dir) = (ray.origin, ray.dir);
        // t_out = a_out / b_out, compared by cross-multiplying as in `enter_scalar`. Only
        // planes the ray leaves by (denom > 0) can win, and the comparison alone says so: with
        // a ≥ 0 and a_out ≥ 0 (b_out = 0 before the first), `a·b_out < a_out·denom` is false
        // wherever denom ≤ 0 or is NaN. A separate test of the sign was a branch
        // mispredicted on one plane in six.
        let (mut a_out, mut b_out) = (1.0, 0.0);
        let mut facet = usize::MAX;
        for ([nx, ny, nz, d], i) in planes {
            let denom = nx * dir.x + ny * dir.y + nz * dir.z;
            let dist = d - (nx * o.x + ny * o.y + nz * o.z);
            let a = dist.max(0.0);
            if a * b_out < a_out * denom {
                (a_out, b_out) = (a, denom);
                facet = i;
            }
        }
        (facet != usize::MAX).then(|| SurfaceHit {
            t: a_out / b_out,
            facet: self.facet_of[facet],
        })
    }

    /// [`Self::enter_scalar`] over lanes of planes.
    #[cfg_attr(not(target_feature = "avx2"), allow(dead_code))]
    fn enter_lanes(&self, ray: &Ray, t_max: f64) -> Option<SurfaceHit> {
        let (o, dir) = (ray.origin, ray.dir);
        // Per lane: the largest entering distance (first facet on ties), the smallest leaving
        // one, and whether a plane parallel to the ray has the origin outside. Lane-wise
        // selects in place of branches; the reduction below keeps the scalar loop's answer
        // exactly (max/min are exact, ties go to the lowest facet index as before).
        // Facet indices are carried as f64 (exact below 2⁵³) so every lane operation is on
        // one type, which LLVM turns into packed selects.
        let mut t_in = [f64::NEG_INFINITY; LANES];
        let mut idx = [f64::INFINITY; LANES];
        let mut t_out = [f64::INFINITY; LANES];
        let mut parallel = [f64::INFINITY; LANES];
        let chunks = self
            .nx
            .chunks_exact(LANES)
            .zip(self.ny.chunks_exact(LANES))
            .zip(self.nz.chunks_exact(LANES))
            .zip(self.d.chunks_exact(LANES));
        for (c, (((nx, ny), nz), d)) in chunks.enumerate() {
            let base = (c * LANES) as f64;
            for l in 0..LANES {
                let denom = nx[l] * dir.x + ny[l] * dir.y + nz[l] * dir.z;
                let dist = d[l] - (nx[l] * o.x + ny[l] * o.y + nz[l] * o.z);
                let t = dist / denom;
                let entering = if denom < 0.0 { t } else { f64::NEG_INFINITY };
                let better = entering > t_in[l];
                t_in[l] = if better { entering } else { t_in[l] };
                idx[l] = if better { base + l as f64 } else { idx[l] };
                t_out[l] = t_out[l].min(if denom > 0.0 { t } else { f64::INFINITY });
                parallel[l] = parallel[l].min(if denom == 0.0 { dist } else { f64::INFINITY });
            }
        }
        // A plane parallel to the ray with the origin outside it: a miss.
        if parallel.iter().any(|&p| p < 0.0) {
            return None;
        }
        let (mut best, mut facet) = (f64::NEG_INFINITY, f64::INFINITY);
        for l in 0..LANES {
            if t_in[l] > best || (t_in[l] == best && idx[l] < facet) {
                best = t_in[l];
                facet = idx[l];
            }
        }
        let t_in = best;
        let t_out = t_out.into_iter().fold(f64::INFINITY, f64::min);
        (t_in < t_out && t_in > 0.0 && t_in < t_max).then_some(SurfaceHit {
            t: t_in,
            facet: self.facet_of[facet as usize],
        })
    }
}

/// The values followed by `fill` up to a multiple of [`LANES`]. Padding planes have a zero
/// normal and `d = f64::MAX`: the ray is never parallel-outside them (dist > 0) and never
/// enters or leaves through them (denom = 0), so they change no answer.
fn pad(values: impl Iterator<Item = f64>, fill: f64) -> Vec<f64> {
    let mut v: Vec<f64> = values.collect();
    v.resize(v.len().div_ceil(LANES) * LANES, fill);
    v
}

mod facing;
mod outline;
use facing::{Facing, LISTED_ROWS, Listed};
use outline::{facet_polygons, polygon_area};

#[cfg(test)]
pub(crate) mod tests;
