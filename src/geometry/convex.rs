//! Exact convex solids given by facet planes.
//!
//! A faceted gem is, for every convex design, the intersection of the half-spaces
//! `n_i · x <= d_i` of its facets. Intersecting a ray with that set is exact and watertight by
//! construction: the entering and leaving distances come from one interval computation
//! (Kay & Kajiya, "Ray tracing complex scenes", SIGGRAPH 1986, the slab method generalised to
//! arbitrary planes; also Haines, "Fast ray–convex polyhedron intersection", Graphics Gems II,
//! 1991), so a ray can never slip between two facets the way it can between two triangles.
//! Planes are stored as separate x/y/z/d arrays, padded to a multiple of [`LANES`], and
//! processed [`LANES`] at a time with branch-free selects so the loop vectorises.
//!
//! The facet outlines (for display, OBJ export, volume and area) come from clipping a large
//! square in each plane against all other half-spaces (Sutherland–Hodgman).

use glam::{DQuat, DVec3};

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
}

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
}

/// Relative size of the clipping square against the solid's scale; a vertex this far out means
/// the half-spaces leave the solid open.
const FAR: f64 = 1.0e6;

impl ConvexSolid {
    /// Builds the solid, dropping facets that do not touch it (redundant planes).
    pub fn new(planes: Vec<FacetPlane>) -> Result<Self, SolidError> {
        if planes.len() < 4 {
            return Err(SolidError::TooFewPlanes(planes.len()));
        }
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
        let solid = Self {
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
        };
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
        self.exit_planes(ray)
    }

    /// The same solid scaled about the origin, rotated, then translated.
    pub fn transformed(
        &self,
        scale: f64,
        rotation: DQuat,
        translation: DVec3,
    ) -> Result<Self, SolidError> {
        let planes = self
            .planes()
            .into_iter()
            .map(|p| {
                let n = rotation * p.normal;
                FacetPlane::new(n, p.d * scale + n.dot(translation), p.name)
            })
            .collect();
        Self::new(planes)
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

/// The plane loops, in two forms that give the same answers bit for bit (tested on rays
/// through edges and vertices too): branchy scalar code, fastest when the compiler may only
/// use SSE2 (the x86-64 baseline), which compares distances by cross-multiplying (one
/// division per ray, not one per plane: a division's latency is that of four products), and
/// branch-free lanes of [`LANES`] planes with selects, which vectorise well once AVX2 is
/// allowed. Measured on this machine (docs/performance.md): lanes are
/// 0.7–0.9× the scalar loop with the baseline target and 1.5–1.6× (enter) and 1.1× (exit) with
/// `-C target-cpu=x86-64-v3`; so a build for AVX2 picks the lanes, every other build the
/// scalar loop. Run-time dispatch is not worth a dependency: `multiversion` would need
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

    #[cfg(target_feature = "avx2")]
    fn exit_planes(&self, ray: &Ray) -> Option<SurfaceHit> {
        self.exit_lanes(ray)
    }

    #[cfg(not(target_feature = "avx2"))]
    fn exit_planes(&self, ray: &Ray) -> Option<SurfaceHit> {
        self.exit_scalar(ray)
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

    /// The exit facet: the smallest leaving distance over the planes the ray moves towards.
    #[cfg_attr(target_feature = "avx2", allow(dead_code))]
    fn exit_scalar(&self, ray: &Ray) -> Option<SurfaceHit> {
        let (o, dir) = (ray.origin, ray.dir);
        // t_out = a_out / b_out, compared by cross-multiplying as in `enter_scalar`.
        let (mut a_out, mut b_out) = (1.0, 0.0);
        let mut facet = usize::MAX;
        for (i, (((&nx, &ny), &nz), &d)) in self.plane_slices().enumerate() {
            let denom = nx * dir.x + ny * dir.y + nz * dir.z;
            if denom > 0.0 {
                let dist = d - (nx * o.x + ny * o.y + nz * o.z);
                let a = dist.max(0.0);
                if a * b_out < a_out * denom {
                    (a_out, b_out) = (a, denom);
                    facet = i;
                }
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

    /// [`Self::exit_scalar`] over lanes of planes.
    #[cfg_attr(not(target_feature = "avx2"), allow(dead_code))]
    fn exit_lanes(&self, ray: &Ray) -> Option<SurfaceHit> {
        let (o, dir) = (ray.origin, ray.dir);
        // Lane-wise smallest leaving distance, first facet on ties (as in `enter`).
        let mut t_out = [f64::INFINITY; LANES];
        let mut idx = [f64::INFINITY; LANES];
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
                let t = dist.max(0.0) / denom;
                let better = denom > 0.0 && t < t_out[l];
                t_out[l] = if better { t } else { t_out[l] };
                idx[l] = if better { base + l as f64 } else { idx[l] };
            }
        }
        let (mut best, mut facet) = (f64::INFINITY, f64::INFINITY);
        for l in 0..LANES {
            if t_out[l] < best || (t_out[l] == best && idx[l] < facet) {
                best = t_out[l];
                facet = idx[l];
            }
        }
        (facet.is_finite()).then_some(SurfaceHit {
            t: best,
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

fn facet_polygons(planes: &[FacetPlane], half: f64) -> Vec<Vec<DVec3>> {
    planes
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mut poly = square_in_plane(p, half);
            for (j, q) in planes.iter().enumerate() {
                if i != j {
                    poly = clip(&poly, q);
                    if poly.is_empty() {
                        break;
                    }
                }
            }
            poly
        })
        .collect()
}

fn square_in_plane(p: &FacetPlane, half: f64) -> Vec<DVec3> {
    let (u, v) = p.normal.any_orthonormal_pair();
    // any_orthonormal_pair gives u × v = n, so this order is counter-clockwise about n.
    let c = p.normal * p.d;
    vec![
        c - u * half - v * half,
        c + u * half - v * half,
        c + u * half + v * half,
        c - u * half + v * half,
    ]
}

/// Sutherland–Hodgman: keep the part of `poly` inside `q` (n·x <= d).
fn clip(poly: &[DVec3], q: &FacetPlane) -> Vec<DVec3> {
    let mut out = Vec::with_capacity(poly.len() + 1);
    for (k, &a) in poly.iter().enumerate() {
        let b = poly[(k + 1) % poly.len()];
        let da = q.normal.dot(a) - q.d;
        let db = q.normal.dot(b) - q.d;
        if da <= 0.0 {
            out.push(a);
        }
        if (da < 0.0 && db > 0.0) || (da > 0.0 && db < 0.0) {
            out.push(a + (b - a) * (da / (da - db)));
        }
    }
    out
}

fn polygon_area(poly: &[DVec3]) -> f64 {
    if poly.len() < 3 {
        return 0.0;
    }
    let mut sum = DVec3::ZERO;
    for k in 1..poly.len() - 1 {
        sum += (poly[k] - poly[0]).cross(poly[k + 1] - poly[0]);
    }
    0.5 * sum.length()
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    fn cube() -> ConvexSolid {
        let axes = [
            DVec3::X,
            DVec3::NEG_X,
            DVec3::Y,
            DVec3::NEG_Y,
            DVec3::Z,
            DVec3::NEG_Z,
        ];
        ConvexSolid::new(
            axes.iter()
                .map(|&n| FacetPlane::new(n, 1.0, "face"))
                .collect(),
        )
        .expect("cube")
    }

    /// A small deterministic generator for test rays (SplitMix64; Steele, Lea & Flood,
    /// OOPSLA 2014), shared by the geometry tests.
    pub(crate) struct Mix(pub(crate) u64);
    impl Mix {
        pub(crate) fn f(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        }
        pub(crate) fn dir(&mut self) -> DVec3 {
            let z = 2.0 * self.f() - 1.0;
            let phi = std::f64::consts::TAU * self.f();
            let r = (1.0 - z * z).sqrt();
            DVec3::new(r * phi.cos(), r * phi.sin(), z)
        }
    }

    #[test]
    fn cube_volume_area_and_facets() {
        let c = cube();
        assert_eq!(c.facet_count(), 6);
        assert!((c.volume() - 8.0).abs() < 1e-9);
        assert!((c.surface_area() - 24.0).abs() < 1e-9);
        for poly in c.facet_polygons() {
            assert_eq!(poly.len(), 4);
        }
    }

    #[test]
    fn known_ray_hits_known_facet_at_known_distance() {
        let c = cube();
        let hit = c
            .enter(
                &Ray::new(DVec3::new(-5.0, 0.3, 0.2), DVec3::X),
                f64::INFINITY,
            )
            .expect("hit");
        assert!((hit.t - 4.0).abs() < 1e-12);
        assert_eq!(c.normal(hit.facet), DVec3::NEG_X);
        let inside = Ray::new(DVec3::new(-1.0, 0.3, 0.2), DVec3::X);
        let out = c.exit(&inside).expect("exit");
        assert!((out.t - 2.0).abs() < 1e-12);
        assert_eq!(c.normal(out.facet), DVec3::X);
        // Oblique: from (0,0,5) along (0.5,0.5,-4) enters the top face at (0.5, 0.5, 1).
        let d = DVec3::new(0.5, 0.5, -4.0).normalize();
        let hit = c
            .enter(&Ray::new(DVec3::new(0.0, 0.0, 5.0), d), f64::INFINITY)
            .expect("hit");
        assert_eq!(c.normal(hit.facet), DVec3::Z);
        assert!((hit.t - DVec3::new(0.5, 0.5, -4.0).length()).abs() < 1e-12);
        // Exactly through a vertex: entering and leaving coincide, so it grazes (a miss).
        let corner = DVec3::new(1.0, 1.0, -4.0).normalize();
        assert!(
            c.enter(&Ray::new(DVec3::new(0.0, 0.0, 5.0), corner), f64::INFINITY)
                .is_none()
        );
        assert!(
            c.enter(&Ray::new(DVec3::new(0.0, 0.0, 5.0), DVec3::Z), 1e9)
                .is_none()
        );
        assert!(
            c.enter(&Ray::new(DVec3::new(-5.0, 0.0, 0.0), DVec3::X), 3.9)
                .is_none()
        );
    }

    #[test]
    fn rays_at_edges_and_vertices_never_leak() {
        let c = cube();
        let mut rng = Mix(7);
        // Aim at points on edges and vertices from random outside directions.
        let mut targets = vec![];
        for sx in [-1.0, 1.0] {
            for sy in [-1.0, 1.0] {
                for sz in [-1.0, 1.0] {
                    targets.push(DVec3::new(sx, sy, sz));
                    targets.push(DVec3::new(sx * 0.37, sy, sz));
                    targets.push(DVec3::new(sx, sy * 0.37, sz));
                    targets.push(DVec3::new(sx, sy, sz * 0.37));
                }
            }
        }
        let mut hits = 0;
        for target in targets {
            for _ in 0..200 {
                let d = rng.dir();
                let origin = target - d * 10.0;
                let ray = Ray::new(origin, d);
                if let Some(h) = c.enter(&ray, f64::INFINITY) {
                    hits += 1;
                    let p = ray.at(h.t);
                    assert!(c.contains(p, 1e-9), "entry point off the surface");
                    let exit = c.exit(&Ray::new(p, d)).expect("an entered ray must exit");
                    let q = p + d * exit.t;
                    assert!(c.contains(q, 1e-9));
                    // Past the exit the ray is outside and cannot enter again.
                    assert!(c.enter(&Ray::new(q, d), f64::INFINITY).is_none());
                    // The midpoint of the chord is inside.
                    assert!(c.contains(p + d * (0.5 * exit.t), 1e-9));
                } else {
                    // A miss must not cross the interior: sample the line densely.
                    for k in 0..=400 {
                        let x = origin + d * (k as f64 * 0.05);
                        assert!(!c.contains(x, -1e-9), "missed ray passed through the solid");
                    }
                }
            }
        }
        assert!(hits > 100, "too few rays hit to exercise the test: {hits}");
    }

    #[test]
    fn random_rays_from_inside_exit_exactly_once() {
        let c = cube()
            .transformed(
                2.5,
                DQuat::from_euler(glam::EulerRot::XYZ, 0.3, 0.7, 1.1),
                DVec3::ONE,
            )
            .expect("transformed");
        let mut rng = Mix(11);
        for _ in 0..5000 {
            let local = DVec3::new(rng.f(), rng.f(), rng.f()) * 2.0 - DVec3::ONE;
            let p =
                DQuat::from_euler(glam::EulerRot::XYZ, 0.3, 0.7, 1.1) * (local * 2.5) + DVec3::ONE;
            let d = rng.dir();
            let exit = c.exit(&Ray::new(p, d)).expect("exit");
            assert!(exit.t >= 0.0);
            let q = p + d * exit.t;
            assert!(c.contains(q, 1e-9));
            assert!(
                (c.normal(exit.facet).dot(q) - c.planes()[exit.facet].d).abs() < 1e-9,
                "exit point not on its facet"
            );
            assert!(c.enter(&Ray::new(q, d), f64::INFINITY).is_none());
        }
    }

    #[test]
    fn open_and_empty_sets_are_refused() {
        let open = [DVec3::X, DVec3::NEG_X, DVec3::Y, DVec3::NEG_Y, DVec3::Z];
        let err = ConvexSolid::new(open.iter().map(|&n| FacetPlane::new(n, 1.0, "f")).collect())
            .expect_err("open");
        assert!(matches!(err, SolidError::Unbounded(v) if v.z < -0.5));
        let mut planes: Vec<_> = [DVec3::X, DVec3::NEG_X, DVec3::Y, DVec3::NEG_Y, DVec3::Z]
            .iter()
            .map(|&n| FacetPlane::new(n, 1.0, "f"))
            .collect();
        planes.push(FacetPlane::new(DVec3::NEG_Z, -2.0, "f")); // z >= 2 and z <= 1
        assert!(matches!(ConvexSolid::new(planes), Err(SolidError::Empty)));
        assert_eq!(
            ConvexSolid::new(vec![FacetPlane::new(DVec3::X, 1.0, "f")]).expect_err("few"),
            SolidError::TooFewPlanes(1)
        );
        let mut bad: Vec<_> = cube().planes();
        bad[2].normal = DVec3::ZERO;
        assert!(matches!(
            ConvexSolid::new(bad),
            Err(SolidError::BadPlane { index: 2, .. })
        ));
    }

    #[test]
    fn lane_wise_loops_give_the_scalar_answers_bit_for_bit() {
        let mut rng = Mix(23);
        // 61 tangent planes of the unit sphere (not a multiple of the lane count), plus the
        // axis-aligned cube, whose planes rays along the axes meet edge-on (denom = 0).
        let mut planes: Vec<FacetPlane> = (0..61)
            .map(|_| FacetPlane::new(rng.dir(), 1.0, "f"))
            .collect();
        planes.extend(cube().planes());
        let solids = [ConvexSolid::new(planes).expect("solid"), cube()];
        for c in &solids {
            let (center, radius) = c.bounding_sphere();
            for k in 0..20_000 {
                let d = if k % 10 == 0 {
                    [DVec3::X, DVec3::NEG_Y, DVec3::Z][k % 3]
                } else {
                    rng.dir()
                };
                let target = center + (DVec3::new(rng.f(), rng.f(), rng.f()) - 0.5) * radius;
                let outside = Ray::new(target - d * 3.0 * radius, d);
                let t_max = if k % 7 == 0 { radius } else { f64::INFINITY };
                assert_eq!(
                    c.enter_lanes(&outside, t_max),
                    c.enter_scalar(&outside, t_max)
                );
                let inside = Ray::new(center + (target - center) * 0.5, d);
                assert_eq!(c.exit_lanes(&inside), c.exit_scalar(&inside));
            }
        }
    }

    /// The intersection loops visit the facets largest first, but facets keep their given
    /// order and every hit names the facet it lies on.
    #[test]
    fn facets_keep_their_order_whatever_order_the_loops_use() {
        // A 4 × 2 × 1 box, its faces given smallest first (areas 2, 4, 8).
        let faces = [
            (DVec3::X, 2.0, "right"),
            (DVec3::NEG_X, 2.0, "left"),
            (DVec3::Y, 1.0, "back"),
            (DVec3::NEG_Y, 1.0, "front"),
            (DVec3::Z, 0.5, "top"),
            (DVec3::NEG_Z, 0.5, "bottom"),
        ];
        let planes = faces
            .iter()
            .map(|&(n, d, name)| FacetPlane::new(n, d, name))
            .collect();
        let c = ConvexSolid::new(planes).expect("box");
        assert_ne!(c.facet_of, (0..6).collect::<Vec<_>>(), "the loops reorder");
        for (i, (n, d, name)) in faces.iter().enumerate() {
            assert_eq!(c.facet_name(i), *name);
            assert_eq!(c.normal(i), *n);
            assert_eq!(c.planes()[i].d, *d);
        }
        assert!((c.volume() - 8.0).abs() < 1e-12, "{}", c.volume());
        for (i, (n, d, _)) in faces.iter().enumerate() {
            let hit = c.enter(&Ray::new(*n * (d + 3.0) + 0.01, -*n), f64::INFINITY);
            assert_eq!(hit.map(|h| h.facet), Some(i));
            let out = c.exit(&Ray::new(DVec3::ZERO, *n));
            assert_eq!(out.map(|h| h.facet), Some(i));
        }
    }

    #[test]
    fn redundant_planes_are_dropped() {
        let mut planes = cube().planes();
        planes.push(FacetPlane::new(
            DVec3::new(1.0, 1.0, 1.0).normalize(),
            5.0,
            "far",
        ));
        let c = ConvexSolid::new(planes).expect("solid");
        assert_eq!(c.facet_count(), 6);
    }
}
