//! What the denoiser is guided by: per pixel, the normal of the first surface a camera ray
//! meets, a **path signature** (the facets that the ray's main specular chain meets inside a
//! stone and what it leaves toward) and the **albedo** of the printed floor that the pixel
//! sees, directly or through the stone (so that the grid and the text stay sharp).
//!
//! A facet edge seen *through* a stone is an edge of the signature even where the first hit
//! is one flat facet: so a filter that never mixes pixels of different signatures keeps the
//! edges of the pavilion's reflections sharp. The chain follows one deterministic ray with the
//! index of [`Waves`] (the mean (n_o + n_e)/2 where o and e split), refracting where it can
//! and reflecting where it cannot (total internal reflection), for up to
//! [`SIGNATURE_EVENTS`] events inside the stone. The albedo follows every wave the render
//! follows, the o and the e wave of a doubly refracting stone each with its own images.
//! Where a stone has fire, the guide also holds its predicted radiance
//! ([`super::prediction`]), which walks the same Fresnel tree ([`Inside::through`]) at
//! dispersed wavelengths. All are features for the filter, never a radiance estimate.

use glam::DVec3;

use super::prediction::Prediction;
use super::{Hit, nearest};
use crate::geometry::Ray;
use crate::optics::fresnel;
use crate::optics::uniaxial::{self as waves, CrystalMode, Medium, PlaneWave, Uniaxial};
use crate::scene::{Floor, Scene};

/// Events inside a stone that the signature records.
pub const SIGNATURE_EVENTS: usize = 4;

/// The guide of one pixel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Guide {
    /// Hash of what the main chain met (kind of first hit, facets, where it left to); equal
    /// signatures mean the same optical route.
    pub signature: u64,
    /// Unit normal at the first hit (zero where the ray escapes or meets a light).
    pub normal: [f32; 3],
    /// The floor's albedo where the pixel sees the floor, averaged over
    /// [`ALBEDO_RAYS`]² positions in the pixel where its corners disagree
    /// ([`FLOOR_ALBEDO_POINTS`] where the pixel sees nothing but the floor; where it sees a
    /// stone: the floor's albedo as the light divides at its facets, [`through_albedo`]).
    pub albedo: [f32; 3],
    /// Where the pixel's centre sees a stone with fire ([`super::prediction::predicts`]), its
    /// predicted radiance times [`super::prediction::guide_scale`]; zero elsewhere.
    pub radiance: [f32; 3],
    /// The pixel sees the floor alone, at its centre and its corners: its radiance is the
    /// albedo times the light the floor receives, which the denoiser filters apart from the
    /// print (`render::denoise`).
    pub floor_only: bool,
}

/// Rays per pixel side for the albedo of a pixel that sees more than the floor.
pub const ALBEDO_RAYS: u32 = 4;
/// Points for the albedo of a pixel that sees the floor alone, those of a Hammersley set (a
/// (0, 6, 2)-net in base 2: every elementary box of area 1/64 holds one point, so an edge
/// along either axis of the pixel is placed to 1/64; Niederreiter, *Random Number Generation
/// and Quasi-Monte Carlo Methods*, SIAM 1992, §4.1). This albedo is the coverage the denoised
/// view shows: a regular 8×8 grid put a line a fifth of a pixel wide at 0 or 1/8.
pub const FLOOR_ALBEDO_POINTS: u32 = 64;

/// The signature of a pixel whose centre sees the floor.
fn floor_signature() -> u64 {
    fold(1, 0)
}

/// Folds a value into a hash (splitmix64's finaliser).
fn fold(h: u64, v: u64) -> u64 {
    crate::sampling::mix64(h ^ v.wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// A normal quantised to about half a degree, so that the pixels of one flat facet agree.
fn facet_key(n: DVec3) -> u64 {
    let q = |v: f64| ((v * 128.0).round() as i64 + 1024) as u64 & 0x7FF;
    q(n.x) | q(n.y) << 11 | q(n.z) << 22
}

/// `d` refracted through a surface of unit normal `n` (facing against `d`) with relative
/// index `eta` (incident over transmitted); None: total internal reflection.
fn refract(d: DVec3, n: DVec3, eta: f64) -> Option<DVec3> {
    fresnel::refract(-d, n, 1.0 / eta).map(DVec3::normalize)
}

/// `d` reflected by a surface of normal `n`.
pub(super) fn mirror(d: DVec3, n: DVec3) -> DVec3 {
    fresnel::reflect(-d, n)
}

/// The floor point that film point (x, y) (in pixels) sees, if it sees the floor: what
/// [`guide`] takes at the four corners of each pixel. Each corner is shared by four pixels,
/// so a grid of them, (W+1)×(H+1), is traced once for the whole image.
pub fn corner_floor_point(scene: &Scene, x: u32, y: u32) -> Option<DVec3> {
    floor_point_seen(scene, f64::from(x), f64::from(y))
}

/// The floor point the camera ray through film point (x, y) meets first, if it meets the
/// floor first.
fn floor_point_seen(scene: &Scene, x: f64, y: f64) -> Option<DVec3> {
    let ray = scene.camera.ray(x, y)?;
    match nearest(scene, &ray, None) {
        Hit::Floor(t) => Some(ray.at(t)),
        _ => None,
    }
}

/// The guide of pixel (x, y): the signature and normal of the ray through its centre, the
/// albedo over the pixel, with `corners` the floor points its corners (0, 0), (1, 0), (0, 1),
/// (1, 1) see ([`corner_floor_point`]), and `prediction` the scene's, where it has one.
pub fn guide(
    scene: &Scene,
    prediction: Option<&Prediction>,
    x: u32,
    y: u32,
    corners: &[Option<DVec3>; 4],
) -> Guide {
    // Outside a conoscope's field the camera sees nothing: one signature for all of it.
    let Some(centre) = scene.camera.ray(x as f64 + 0.5, y as f64 + 0.5) else {
        return Guide {
            signature: fold(8, 0),
            normal: [0.0; 3],
            albedo: [1.0; 3],
            radiance: [0.0; 3],
            floor_only: false,
        };
    };
    let (signature, normal, through) = chain(scene, &centre);
    let albedo = match &scene.floor {
        Some(floor) if signature == floor_signature() => {
            floor_only_albedo(scene, floor, x, y, corners)
        }
        _ => None,
    };
    let floor_only = albedo.is_some();
    let albedo = albedo.unwrap_or_else(|| mixed_albedo(scene, x, y, corners, through));
    let radiance = prediction.map_or([0.0; 3], |p| p.guide(&centre));
    Guide {
        signature,
        normal: normal.as_vec3().to_array(),
        albedo: albedo.as_vec3().to_array(),
        radiance,
        floor_only,
    }
}

/// The albedo of a pixel whose centre sees the floor, if it sees nothing else
/// ([`Guide::floor_only`]): where a corner sees something else (a stone beside the pixel),
/// the floor must be seen at four points a quarter of the pixel in from its corners.
fn floor_only_albedo(
    scene: &Scene,
    floor: &Floor,
    x: u32,
    y: u32,
    corners: &[Option<DVec3>; 4],
) -> Option<DVec3> {
    let ray_at = |u: f64, v: f64| scene.camera.ray(x as f64 + u, y as f64 + v);
    let sees_floor = |u, v| floor_point_seen(scene, x as f64 + u, y as f64 + v).is_some();
    let inner = [(0.25, 0.25), (0.75, 0.25), (0.25, 0.75), (0.75, 0.75)];
    if corners.iter().any(Option::is_none) && !inner.iter().all(|&(u, v)| sees_floor(u, v)) {
        return None;
    }
    // The corners' points on the floor's plane, seen or not.
    let mut points = [DVec3::ZERO; 4];
    for (i, (p, c)) in points.iter_mut().zip(corners).enumerate() {
        let (u, v) = ((i % 2) as f64, (i / 2) as f64);
        *p = match c {
            Some(c) => *c,
            None => floor.point_along(&ray_at(u, v)?)?,
        };
    }
    Some(floor_albedo(floor, points))
}

/// The albedo of a pixel that sees more than the floor: what its corners see (the floor's
/// albedo, else `through`, where its centre's chain lands), and where those disagree (an edge
/// of the print or of a stone) the mean over [`ALBEDO_RAYS`]² rays across the pixel.
fn mixed_albedo(
    scene: &Scene,
    x: u32,
    y: u32,
    corners: &[Option<DVec3>; 4],
    through: DVec3,
) -> DVec3 {
    let seen = |p: Option<DVec3>| match (p, &scene.floor) {
        (Some(p), Some(f)) => f.albedo_at(p),
        _ => through,
    };
    let at_corners = corners.map(seen);
    if at_corners.iter().all(|&c| c == at_corners[0]) {
        return at_corners[0];
    }
    let n = ALBEDO_RAYS;
    let sum = (0..n * n)
        .map(|i| {
            let u = (f64::from(i % n) + 0.5) / f64::from(n);
            let v = (f64::from(i / n) + 0.5) / f64::from(n);
            seen(floor_point_seen(scene, x as f64 + u, y as f64 + v))
        })
        .sum::<DVec3>();
    sum / f64::from(n * n)
}

/// The mean albedo of the floor's plane over a pixel whose corners see the floor at
/// `corners` ((0, 0), (1, 0), (0, 1), (1, 1)): the paper's where the pixel's footprint (the
/// box around those points) holds no print, else the mean over [`FLOOR_ALBEDO_POINTS`]
/// points of a Hammersley set. The points are placed bilinearly between the corners, not by
/// a ray each: the footprint is the projective image of the pixel, and across one pixel its
/// departure from bilinear is a thousandth of the pixel or less, where a camera ray per point
/// costs more than the lookup.
fn floor_albedo(floor: &Floor, corners: [DVec3; 4]) -> DVec3 {
    let lo = corners
        .iter()
        .fold([f64::INFINITY; 2], |m, p| [m[0].min(p.x), m[1].min(p.y)]);
    let hi = corners.iter().fold([f64::NEG_INFINITY; 2], |m, p| {
        [m[0].max(p.x), m[1].max(p.y)]
    });
    if !floor.print_within(lo, hi) {
        return floor.albedo;
    }
    let [p00, p10, p01, p11] = corners;
    let n = FLOOR_ALBEDO_POINTS;
    let mut sum = DVec3::ZERO;
    for i in 0..n {
        let u = (f64::from(i) + 0.5) / f64::from(n);
        let v = f64::from(i.reverse_bits()) / 4_294_967_296.0 + 0.5 / f64::from(n);
        sum += floor.albedo_at(p00.lerp(p10, u).lerp(p01.lerp(p11, u), v));
    }
    sum / f64::from(n)
}

/// Where a pixel's centre looks, for splitting an image's error by region
/// ([`crate::accuracy::regions`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Region {
    /// A stone: its facets, the softboxes and the dome reflected in them and seen through it.
    Stone,
    /// The floor where a stone stands between it and a softbox's centre: where light through
    /// the stone (the caustic) lands, and the stone's shadow.
    FloorThroughStone,
    /// The rest of the floor, lit by the softboxes directly and by the dome.
    Floor,
    /// A softbox seen directly, the dome or the background.
    Other,
}

/// The region pixel (x, y)'s centre sees.
pub fn region(scene: &Scene, x: u32, y: u32) -> Region {
    let Some(ray) = scene.camera.ray(x as f64 + 0.5, y as f64 + 0.5) else {
        return Region::Other;
    };
    match nearest(scene, &ray, None) {
        Hit::Gem(..) => Region::Stone,
        Hit::Floor(t) => {
            let p = ray.at(t);
            let behind_a_stone = scene.lights.iter().any(|l| {
                let d = l.center - p;
                let dist = d.length();
                let towards = Ray::new(p, d / dist);
                scene
                    .gems
                    .iter()
                    .any(|g| g.solid.enter(&towards, dist).is_some())
            });
            if behind_a_stone {
                Region::FloorThroughStone
            } else {
                Region::Floor
            }
        }
        Hit::Light(_) | Hit::Escaped => Region::Other,
    }
}

/// The waves a guide follows inside a stone, as the render does: one, at the index its
/// crystal model gives, or where the render splits o and e
/// ([`crate::materials::Material::splits`]) both, at half the weight each, so that each
/// image of a doubly refracting stone is in the albedo guide (docs/physics.md §10, "The
/// albedo seen through a stone").
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Waves {
    /// One wave at this index.
    One(f64),
    /// The o and the e wave of this crystal.
    Split(Uniaxial),
}

impl Waves {
    /// What the guide follows inside stone `g` of `scene`.
    pub fn of(scene: &Scene, g: usize) -> Self {
        let m = &scene.gems[g].material;
        if m.splits(&scene.models) {
            Waves::Split(Uniaxial::new(m.n_o, m.n_e, m.axis))
        } else {
            Waves::One(m.isotropic_index(scene.models.crystal))
        }
    }

    /// The index the signature's chain follows: the one wave's, or the mean of o and e.
    fn chain_index(self) -> f64 {
        match self {
            Waves::One(n) => n,
            Waves::Split(x) => 0.5 * (x.n_o + x.n_e),
        }
    }

    /// Each wave's medium, mode and share of the light.
    pub(super) fn each(self) -> impl Iterator<Item = (Medium, CrystalMode, f64)> {
        let (first, second) = match self {
            Waves::One(n) => ((Medium::Isotropic(n), CrystalMode::O, 1.0), None),
            // The o wave is an isotropic one of index n_o (Born & Wolf §15.3.3), and cheaper so.
            Waves::Split(x) => (
                (Medium::Isotropic(x.n_o), CrystalMode::O, 0.5),
                Some((Medium::Uniaxial(x), CrystalMode::E, 0.5)),
            ),
        };
        std::iter::once(first).chain(second)
    }
}

/// Follows `ray`'s main chain: its signature, the first hit's normal (zero where there is no
/// surface) and, where it meets a stone, the floor albedo seen in the first facet's
/// reflection and through the stone ([`through_albedo`]; 1 where it meets no stone).
fn chain(scene: &Scene, ray: &Ray) -> (u64, DVec3, DVec3) {
    let (g, first) = match nearest(scene, ray, None) {
        Hit::Gem(g, h) => (g, h),
        Hit::Floor(_) => return (floor_signature(), DVec3::Z, DVec3::ONE),
        Hit::Light(i) => return (fold(2, i as u64), DVec3::ZERO, DVec3::ONE),
        Hit::Escaped => return (fold(3, 0), DVec3::ZERO, DVec3::ONE),
    };
    let gem = &scene.gems[g];
    let waves = Waves::of(scene, g);
    let index = waves.chain_index();
    let (t, n) = (first.t, first.normal);
    let mut h = fold(fold(4, g as u64), facet_key(n));
    let Some(entered) = refract(ray.dir, n, 1.0 / index) else {
        return (h, n, DVec3::ONE);
    };
    let origin = ray.at(t);
    let (mut at, mut dir, mut from) = (origin, entered, first.facet);
    for _ in 0..SIGNATURE_EVENTS {
        let Some(exit) = gem.solid.exit(&Ray::new(at, dir), from) else {
            break;
        };
        from = exit.facet;
        h = fold(h, facet_key(exit.normal));
        at += dir * exit.t;
        match refract(dir, -exit.normal, index) {
            Some(out) => {
                // Where the chain leaves to: the floor, a light or the dome.
                let kind = match nearest(scene, &Ray::new(at, out), Some(g)) {
                    Hit::Gem(o, ..) => 10 + o as u64,
                    Hit::Floor(_) => 5,
                    Hit::Light(i) => 6 + ((i as u64) << 8),
                    Hit::Escaped => 7,
                };
                h = fold(h, kind);
                break;
            }
            None => dir = mirror(dir, exit.normal),
        }
    }
    // What the first facet reflects, then what is seen through the stone along each wave.
    let mut albedo = DVec3::ZERO;
    let mut reflected = 0.0;
    for (medium, mode, share) in waves.each() {
        let inside = Inside { medium, mode, g };
        let Some(wave) = inside.enter(ray.dir, n) else {
            reflected += share;
            continue;
        };
        let cos_i = (-ray.dir.dot(n)).clamp(0.0, 1.0);
        let r = fresnel::reflectance_unpolarized(cos_i, wave.index);
        reflected += share * r;
        albedo += inside.through_albedo(scene, origin, wave, share * (1.0 - r));
    }
    let mirrored = Ray::new(origin, mirror(ray.dir, n));
    albedo += reflected * seen_from(scene, &mirrored, Some(g));
    (h, n, albedo)
}

/// The floor's albedo where `ray`, leaving stone `from`, meets the floor; 1 where it meets
/// anything else.
pub(super) fn seen_from(scene: &Scene, ray: &Ray, from: Option<usize>) -> DVec3 {
    match (nearest(scene, ray, from), &scene.floor) {
        (Hit::Floor(t), Some(f)) => f.albedo_at(ray.at(t)),
        _ => DVec3::ONE,
    }
}

/// Facets inside a stone over which [`Inside::through_albedo`] follows what a pixel sees.
const THROUGH_EVENTS: u32 = 8;
/// Weight below which a branch of [`Inside::through_albedo`]'s tree is not followed.
const THROUGH_MIN_WEIGHT: f64 = 0.01;
/// The air around the stones.
const AIR: Medium = Medium::Isotropic(1.0);

/// An isotropic wave along unit `k`: its ray is its wave normal.
fn along(k: DVec3, index: f64) -> PlaneWave {
    PlaneWave { k, index, ray: k }
}

/// One wave inside stone `g` as the guide follows it: its medium and mode, which it keeps at
/// every reflection inside (the render may turn an o wave into an e wave there; for a guide
/// the wave's own images are what matters).
pub(super) struct Inside {
    pub medium: Medium,
    pub mode: CrystalMode,
    pub g: usize,
}

/// What a walk through a stone's Fresnel tree ([`Inside::through`]) adds up at its leaves:
/// the albedo guide's floor albedo, or a predicted radiance at one wavelength
/// ([`super::prediction`]).
pub(super) trait Leaves {
    type Value: Copy + std::ops::Add<Output = Self::Value>;
    /// What a branch of `weight` leaving the stone along `ray` sees.
    fn seen(&self, ray: &Ray, weight: f64) -> Self::Value;
    /// A branch of `weight` not followed further (past the facet limit, lighter than
    /// [`Leaves::min_weight`], or reflected where the wave has no reflected mode).
    fn cut(&self, weight: f64) -> Self::Value;
    /// The weight below which a branch is cut.
    fn min_weight(&self) -> f64;
    /// The wave's transmittance over `dist` mm inside the stone (Beer–Lambert).
    fn transmittance(&self, dist: f64) -> f64;
}

/// The albedo guide's leaves: the floor's albedo where a branch meets the floor, 1 for
/// anything else and for a cut branch.
struct AlbedoLeaves<'a> {
    scene: &'a Scene,
    g: usize,
}

impl Leaves for AlbedoLeaves<'_> {
    type Value = DVec3;
    fn seen(&self, ray: &Ray, weight: f64) -> DVec3 {
        weight * seen_from(self.scene, ray, Some(self.g))
    }
    fn cut(&self, weight: f64) -> DVec3 {
        DVec3::splat(weight)
    }
    fn min_weight(&self) -> f64 {
        THROUGH_MIN_WEIGHT
    }
    fn transmittance(&self, _: f64) -> f64 {
        1.0
    }
}

impl Inside {
    /// The floor albedo a pixel sees through the stone along `wave` from `at`, times
    /// `weight` ([`Inside::through`] with [`AlbedoLeaves`]). The first facet's reflection
    /// and the partial reflections inside, beside the main chain, are what matters: a band of
    /// facets whose main chain leaves toward a softbox may still show the grid line in a
    /// reflection, and without it in the guide the filter would blur that line away
    /// (docs/performance.md, "The albedo seen through the stone").
    fn through_albedo(&self, scene: &Scene, at: DVec3, wave: PlaneWave, weight: f64) -> DVec3 {
        let leaves = AlbedoLeaves { scene, g: self.g };
        self.through(scene, at, wave, weight, THROUGH_EVENTS, &leaves)
    }

    /// The sum of `leaves` over the Fresnel tree of `wave` inside the stone from `at`, times
    /// `weight`: at each facet the light splits by the unpolarized Fresnel reflectance at the
    /// wave's index (Born & Wolf §1.5.3) into what leaves ([`Leaves::seen`]) and what is
    /// reflected back in, followed for up to `events` facets, attenuated along each segment
    /// ([`Leaves::transmittance`]). The wave's ray (its energy) carries it across the stone,
    /// its wave normal meets the facets (`optics::uniaxial::waves`; for an e wave the two
    /// differ by the walk-off).
    pub(super) fn through<L: Leaves>(
        &self,
        scene: &Scene,
        at: DVec3,
        wave: PlaneWave,
        weight: f64,
        events: u32,
        leaves: &L,
    ) -> L::Value {
        if events == 0 || weight < leaves.min_weight() {
            return leaves.cut(weight);
        }
        let Some(exit) = scene.gems[self.g].solid.exit(&Ray::new(at, wave.ray), None) else {
            return leaves.cut(weight);
        };
        let weight = weight * leaves.transmittance(exit.t);
        let at = at + wave.ray * exit.t;
        let cos_i = wave.k.dot(exit.normal).clamp(0.0, 1.0);
        let r = fresnel::reflectance_unpolarized(cos_i, 1.0 / wave.index);
        let back = match self.reflect(wave, exit.normal) {
            Some(back) => self.through(scene, at, back, weight * r, events - 1, leaves),
            None => leaves.cut(weight * r),
        };
        match self.leave(wave, exit.normal) {
            Some(out) => back + leaves.seen(&Ray::new(at, out), weight * (1.0 - r)),
            None => back,
        }
    }

    /// The wave a ray along `d` in air makes through the facet of outward normal `n`.
    pub(super) fn enter(&self, d: DVec3, n: DVec3) -> Option<PlaneWave> {
        match self.medium {
            Medium::Isotropic(index) => refract(d, n, 1.0 / index).map(|k| along(k, index)),
            _ => waves::refract(&AIR, CrystalMode::O, d, n, &self.medium, self.mode),
        }
    }

    /// `wave` reflected inside by the facet of outward normal `n`, in the same mode.
    fn reflect(&self, wave: PlaneWave, n: DVec3) -> Option<PlaneWave> {
        match self.medium {
            Medium::Isotropic(index) => Some(along(mirror(wave.k, n), index)),
            _ => waves::reflect(&self.medium, self.mode, wave.k, n, self.mode),
        }
    }

    /// The direction in air of `wave` leaving through the facet of outward normal `n`; None:
    /// total internal reflection.
    fn leave(&self, wave: PlaneWave, n: DVec3) -> Option<DVec3> {
        match self.medium {
            Medium::Isotropic(index) => refract(wave.k, -n, index),
            _ => waves::refract(&self.medium, self.mode, wave.k, n, &AIR, CrystalMode::O)
                .map(|w| w.ray),
        }
    }
}
