//! The path loop: one readable loop, the physics behind the material calls.
//!
//! Unidirectional path tracing (Kajiya 1986; pbrt-v4 ch. 13, `PathIntegrator`):
//! - the floor is Lambertian and gathers the softboxes by next-event estimation, with the
//!   stones treated as opaque occluders for those shadow rays;
//! - emission reached by a path is counted only when no shadow ray could have counted it:
//!   after the camera or after a specular event (a stone), never straight after the floor;
//!   and not where the floor the camera sees is lit through stones alone by a softbox whose
//!   caustics light paths trace ([`caustics`]);
//! - the dome has no next-event estimation, so escaped paths always collect it;
//! - at a stone the material chooses one branch (reflected; refracted, o or e in a crystal)
//!   and returns its Mueller matrix and 1/probability ([`crate::materials`]); absorption acts
//!   along each segment inside; at a spectral path's first dispersive refraction its
//!   wavelengths part into sub-paths, each followed on its own ([`Forks`]);
//! - Russian roulette after three events (pbrt-v4 §13.1.1), survival ∝ the throughput.

use glam::{DVec3, DVec4};

pub mod caustics;
mod event;
mod forks;
pub mod guide;
pub mod prediction;
pub mod transport;

use crate::geometry::{Ray, ShapeHit};
use crate::materials::Inside;
use crate::optics::uniaxial::CrystalMode;
use crate::sampling::Rng;
use crate::scene::{RectLight, Scene};
use crate::spectrum::PathSpectrum;
use event::{FirstFacet, StoneCache, stone_event};
use forks::{Forks, Walk};
pub use transport::{CHANNELS, Polarized, Scalar, StokesCh, StokesRgb, Transport};

/// Counters a render accumulates per tile (and, per pixel, for the path-statistics views).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PathStats {
    pub paths: u64,
    /// Ray segments traced, shadow rays to the lights included.
    pub segments: u64,
    /// Segments that ended on a stone from outside (an `enter` hit and a `from_outside`
    /// event) and segments inside a stone (an `exit` query and a `from_inside` event): the
    /// kernel counts behind [`crate::accuracy::bound`].
    pub stone_entries: u64,
    pub stone_inner: u64,
    /// Of the segments inside a stone, those travelled as the extraordinary wave.
    pub e_segments: u64,
}

impl std::ops::AddAssign for PathStats {
    fn add_assign(&mut self, o: PathStats) {
        self.paths += o.paths;
        self.segments += o.segments;
        self.stone_entries += o.stone_entries;
        self.stone_inner += o.stone_inner;
        self.e_segments += o.e_segments;
    }
}

impl std::ops::Sub for PathStats {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self {
            paths: self.paths - o.paths,
            segments: self.segments - o.segments,
            stone_entries: self.stone_entries - o.stone_entries,
            stone_inner: self.stone_inner - o.stone_inner,
            e_segments: self.e_segments - o.e_segments,
        }
    }
}

/// Where a segment of a path ends.
enum Hit {
    /// A stone's facet: stone index, and distance, outward normal and facet.
    Gem(usize, ShapeHit),
    Floor(f64),
    Light(usize),
    /// Nothing: the dome.
    Escaped,
}

/// The nearest surface along a ray outside every stone (`skip_stone`: the convex stone just
/// left, which the ray cannot meet again).
fn nearest(scene: &Scene, ray: &Ray, skip_stone: Option<usize>) -> Hit {
    nearest_on(scene, ray, skip_stone, true)
}

/// [`nearest`], meeting the softboxes from the side `front` names: a path from a light
/// ([`caustics`]) meets them from behind where the camera's path along it would meet their
/// front.
fn nearest_on(scene: &Scene, ray: &Ray, skip_stone: Option<usize>, front: bool) -> Hit {
    let mut best = Hit::Escaped;
    let mut t_best = f64::INFINITY;
    for (i, gem) in scene.gems.iter().enumerate() {
        if Some(i) == skip_stone {
            continue;
        }
        if let Some(h) = gem.solid.enter(ray, t_best) {
            t_best = h.t;
            best = Hit::Gem(i, h);
        }
    }
    if let Some(f) = &scene.floor
        && ray.dir.z < 0.0
        && ray.origin.z > f.z
    {
        let t = (f.z - ray.origin.z) / ray.dir.z;
        if t < t_best {
            t_best = t;
            best = Hit::Floor(t);
        }
    }
    for (i, l) in scene.lights.iter().enumerate() {
        if let Some(t) = l.hit_side(ray, t_best, front) {
            t_best = t;
            best = Hit::Light(i);
        }
    }
    best
}

/// Whether anything blocks the segment from `p` to `q` (excluding light `target`).
fn occluded(scene: &Scene, p: DVec3, q: DVec3, target: usize) -> bool {
    let d = q - p;
    let dist = d.length();
    let ray = Ray::new(p, d / dist);
    let t_max = dist * (1.0 - 1e-9);
    scene
        .gems
        .iter()
        .any(|g| g.solid.enter(&ray, t_max).is_some())
        || scene
            .lights
            .iter()
            .enumerate()
            .any(|(i, l)| i != target && l.hit(&ray, t_max).is_some())
}

/// Cosine-weighted direction about +z (Malley's method, pbrt-v4 §A.5.3): a uniform point of
/// the unit disk, by rejection from its square (exact; 4/π ≈ 1.27 tries on average), lifted to
/// the hemisphere. The polar form r = √u₁, φ = 2πu₂ needs a sine and a cosine, and glibc's
/// `sincos` (which saves and restores the rounding mode) was 1.4–2.3 % of a full-model render
/// (docs/performance.md, "Tried and rejected"). After 64 rejections, (1 − π/4)⁶⁴ ≈ 10⁻⁴³, straight up.
fn cosine_hemisphere(rng: &mut Rng) -> DVec3 {
    for _ in 0..64 {
        let x = 2.0 * rng.next_f64() - 1.0;
        let y = 2.0 * rng.next_f64() - 1.0;
        let r2 = x * x + y * y;
        if r2 < 1.0 {
            return DVec3::new(x, y, (1.0 - r2).sqrt());
        }
    }
    DVec3::Z
}

/// The sample values of a path that the pixel's scrambled Sobol' sequences stratify
/// ([`crate::sampling::pixel_point`]; each uniform in [0, 1)): the wavelengths, and the
/// branch choices of the path's first [`STRATIFIED_EVENTS`] stone
/// events, where most of a stone's noise is made (reflected or refracted at the first
/// facet, out or back at the next). Every later choice draws from the path's own stream.
#[derive(Clone, Copy, Debug)]
pub struct PathSamples {
    pub u_lambda: f64,
    pub events: [f64; STRATIFIED_EVENTS],
}

/// Stone events whose branch choice is stratified: three coordinates of the pixel's second
/// sequence ([`crate::sampling::PixelPoint::events`]). The first event gives most of the
/// gain (RGB error 0.0207 with it alone, 0.0180 with three; docs/performance.md).
pub const STRATIFIED_EVENTS: usize = 3;

/// Russian roulette spares every path that still carries this fraction of its light.
const RR_THRESHOLD: f64 = 0.1;

/// The branch-choice sample of the next stone event: the stratified ones first.
fn event_sample(samples: &PathSamples, events: &mut usize, rng: &mut Rng) -> f64 {
    let u = samples.events.get(*events).copied();
    *events += 1;
    u.unwrap_or_else(|| rng.next_f64())
}

/// Stokes vectors (per linear-sRGB channel, camera frame) arriving along a camera ray, with
/// the transport the scene's model asks for. `split`: the paths that [`caustics`] traces from
/// the softboxes (the floor seen directly, lit through stones alone by a traced softbox) are
/// left to it, as a film's samples do; without, the camera path counts all of its light (a
/// preview, which has no light paths beside it).
pub fn radiance(
    scene: &Scene,
    ray: Ray,
    samples: &PathSamples,
    rng: &mut Rng,
    stats: &mut PathStats,
    split: bool,
) -> StokesRgb {
    let x = scene.camera.frame_x(ray.dir);
    let channels = if scene.models.spectral { CHANNELS } else { 3 };
    if scene.models.polarized {
        let beta = Polarized::start(x, channels);
        trace(scene, ray, beta, samples, rng, stats, split)
    } else {
        let beta = Scalar::start(x, channels);
        trace(scene, ray, beta, samples, rng, stats, split)
    }
}

/// What the path carries per channel for an RGB quantity: itself (linear sRGB, fourth channel
/// unused), or its spectrum at the path's four hero wavelengths (Wilkie et al., CGF 33(4)
/// 2014; [`crate::spectrum::sample_visible`]).
#[derive(Clone, Copy)]
struct Channels(Option<PathSpectrum>);

impl Channels {
    /// The wavelength each channel stands for (RGB mode: the scene's representative ones).
    fn wavelengths(&self, scene: &Scene) -> [f64; CHANNELS] {
        match &self.0 {
            Some(w) => w.wavelengths.lambda,
            None => {
                let [r, g, b] = scene.desc.render.rgb_wavelengths_nm;
                [r, g, b, b]
            }
        }
    }

    /// Emitted radiance: white (1, 1, 1) is D65 with luminance 1.
    fn radiance(&self, rgb: DVec3) -> DVec4 {
        match &self.0 {
            None => rgb.extend(0.0),
            Some(w) => DVec4::from(w.radiance(rgb.to_array())),
        }
    }

    /// A softbox's emitted radiance.
    fn light(&self, light: &RectLight) -> DVec4 {
        match &self.0 {
            None => light.radiance.extend(0.0),
            Some(w) => DVec4::from(w.emission(&light.emission)),
        }
    }

    fn reflectance(&self, rgb: DVec3) -> DVec4 {
        match &self.0 {
            None => rgb.extend(0.0),
            Some(w) => DVec4::from(w.reflectance(rgb.to_array())),
        }
    }

    /// Per-channel Stokes vectors → linear sRGB Stokes vectors: in spectral mode each
    /// component through the hero-wavelength estimator [`to_xyz`] (CIE 1931) and the sRGB
    /// matrix; terminated secondaries carry zero and the hero ×4, which that estimator expects.
    fn into_rgb(self, l: StokesCh) -> StokesRgb {
        let mut out = [[0.0; 4]; 3];
        let Some(w) = self.0 else {
            out.copy_from_slice(&l[..3]);
            return out;
        };
        for i in 0..4 {
            let rgb = w.to_linear_srgb([l[0][i], l[1][i], l[2][i], l[3][i]]);
            for c in 0..3 {
                out[c][i] = rgb[c];
            }
        }
        out
    }
}

/// A camera path: its start (the compensator on the camera side), then the path loop
/// [`follow_camera`] for it and for each of its wavelength sub-paths ([`Forks`]).
fn trace<T: Transport>(
    scene: &Scene,
    ray: Ray,
    mut beta: T,
    samples: &PathSamples,
    rng: &mut Rng,
    stats: &mut PathStats,
    split: bool,
) -> StokesRgb {
    let models = &scene.models;
    let channels = Channels(
        models
            .spectral
            .then(|| PathSpectrum::sample(samples.u_lambda)),
    );
    // The compensator lies between the stones and the analyzer: the camera side of the path.
    if let Some((nm, fast)) = scene.camera.compensator(ray.dir) {
        let delta = channels
            .wavelengths(scene)
            .map(|l| std::f64::consts::TAU * nm / l);
        let plate = crate::materials::Absorption::Retarder {
            t_o: DVec4::ONE,
            t_e: DVec4::ONE,
            delta: DVec4::from(delta),
            frame_x: fast,
        };
        beta.absorb(&plate, -ray.dir);
    }
    let path = PathState {
        events: 0,
        secondaries: models.spectral,
        count_emission: true,
        inside: None,
        facet: None,
        skip_stone: None,
        seen_floor: false,
        first_facet: if scene.split_reflection {
            FirstFacet::Split
        } else {
            FirstFacet::Choose
        },
        split_exits: true,
    };
    stats.paths += 1;
    let mut forks = Forks::new(scene.wavelength_paths);
    let start = Walk {
        depth: 0,
        ray,
        hit: None,
        beta,
        path,
        channels,
    };
    let mut stone = None;
    let mut out = follow_camera(
        scene, start, &mut stone, samples, rng, stats, split, &mut forks,
    );
    while let Some(sub) = forks.pop() {
        // A parted sub-path has wavelengths of its own: the stone is seen at them afresh.
        let mut stone = None;
        let part = follow_camera(
            scene, sub, &mut stone, samples, rng, stats, split, &mut forks,
        );
        add_to(&mut out, part);
    }
    out
}

/// The path loop (pbrt-v4's `PathIntegrator::Li`, for camera paths through stones over a
/// Lambertian floor) of one [`Walk`]. Each pass of the loop follows one segment to its end
/// and handles what is there. `stone` is the last stone met at the walk's wavelengths, which
/// a way out split off the walk shares.
#[allow(clippy::too_many_arguments)]
fn follow_camera<T: Transport>(
    scene: &Scene,
    walk: Walk<T>,
    stone: &mut StoneCache,
    samples: &PathSamples,
    rng: &mut Rng,
    stats: &mut PathStats,
    split: bool,
    forks: &mut Forks<T>,
) -> StokesRgb {
    let Walk {
        depth: first,
        mut ray,
        mut hit,
        mut beta,
        mut path,
        channels,
    } = walk;
    let mut l: StokesCh = [[0.0; 4]; CHANNELS];
    // What the ways out split off this walk carry (`render.split_exits`).
    let mut out: StokesRgb = Default::default();
    for depth in first..scene.max_depth {
        let end = match hit.take() {
            Some((g, h)) => Hit::Gem(g, h),
            None => match segment_end(scene, &path, &ray, true, stats) {
                Some(end) => end,
                None => break,
            },
        };
        match end {
            // Escaped: the dome, or the background where the camera looks straight at it.
            Hit::Escaped => {
                let sky = match scene.background {
                    Some(b) if depth == 0 => b,
                    _ => scene.dome.radiance(ray.dir),
                };
                beta.add_unpolarized(&mut l, channels.radiance(sky));
                break;
            }
            // A softbox: its emission, unless a shadow ray from the floor counted it.
            Hit::Light(i) => {
                let traced = path.seen_floor && split && scene.traced_lights[i];
                if path.count_emission && !traced {
                    add_light(&beta, &mut l, &scene.lights[i], &channels, ray.dir);
                }
                break;
            }
            // A facet: the stone chooses a branch (reflected or refracted; o or e).
            Hit::Gem(g, h) => {
                if path.inside.is_none() {
                    stats.stone_entries += 1;
                }
                forks.depth = depth;
                let mut exit = None;
                let dir = stone_event(
                    scene,
                    &channels,
                    stone,
                    &mut path,
                    &mut beta,
                    &ray,
                    (g, h),
                    samples,
                    rng,
                    Some(&mut *forks),
                    Some(&mut exit),
                );
                if let Some(way_out) = exit {
                    let part =
                        follow_camera(scene, way_out, stone, samples, rng, stats, split, forks);
                    add_to(&mut out, part);
                }
                let Some(dir) = dir else { break };
                ray = Ray::new(ray.at(h.t), dir);
            }
            // The floor: next-event estimation towards every softbox, then a diffuse bounce.
            Hit::Floor(t) => {
                let Some(floor) = &scene.floor else { break };
                let p = ray.at(t);
                let albedo = channels.reflectance(floor.albedo_at(p));
                light_the_floor(scene, &beta, &mut l, p, albedo, &channels, rng, stats);
                let next = cosine_hemisphere(rng);
                beta.diffuse(albedo);
                ray = Ray::new(p, next);
                path.skip_stone = None;
                path.count_emission = false;
                path.seen_floor = depth == 0;
                path.first_facet = FirstFacet::Choose;
            }
        }
        // Russian roulette, from the fourth event on.
        if depth >= 3 && !survives_roulette(&mut beta, rng) {
            break;
        }
    }
    add_to(&mut out, channels.into_rgb(l));
    out
}

/// `part` added into `sum`.
fn add_to(sum: &mut StokesRgb, part: StokesRgb) {
    for (o, p) in sum.iter_mut().zip(part) {
        for (a, b) in o.iter_mut().zip(p) {
            *a += b;
        }
    }
}

/// Where a path's segment along `ray` ends, counted in `stats`: inside a stone at its own
/// exit (None where the ray cannot leave: a degenerate hit), outside at the nearest surface,
/// meeting the softboxes from the side `front` names ([`nearest_on`]).
fn segment_end(
    scene: &Scene,
    path: &PathState,
    ray: &Ray,
    front: bool,
    stats: &mut PathStats,
) -> Option<Hit> {
    stats.segments += 1;
    let Some((g, state)) = path.inside else {
        return Some(nearest_on(scene, ray, path.skip_stone, front));
    };
    stats.stone_inner += 1;
    if matches!(
        state,
        Inside::Mode {
            mode: CrystalMode::E,
            ..
        }
    ) {
        stats.e_segments += 1;
    }
    Some(Hit::Gem(g, scene.gems[g].solid.exit(ray, path.facet)?))
}

/// What a path remembers between its segments.
#[derive(Clone)]
struct PathState {
    /// Stone events so far (the first [`STRATIFIED_EVENTS`] take stratified samples).
    events: usize,
    /// The secondary wavelengths are still carried (until a refraction disperses them).
    secondaries: bool,
    /// Emission met next counts (false straight after the floor, whose shadow rays count it).
    count_emission: bool,
    /// The stone the path is inside, and as which wave.
    inside: Option<(usize, Inside)>,
    /// The facet the path's segment starts on, where its last stone event was: inside a
    /// stone, its exit is sought among the facets reachable from there.
    facet: Option<usize>,
    /// The convex stone just left, which the next segment cannot meet.
    skip_stone: Option<usize>,
    /// The last diffuse bounce was on the floor the camera sees directly: light that reaches
    /// the path from here through stones alone is a caustic that [`caustics`] traces from a
    /// traced softbox.
    seen_floor: bool,
    /// How the next stone event, if from outside, takes its branches: a camera path's first
    /// event, when that is a facet, can follow its reflection beside its refraction.
    first_facet: FirstFacet,
    /// The path may follow a way out of a stone beside its internal reflection (where the
    /// stone's [`Scene::split_exits`] says so): a camera path, not the way out itself, so each
    /// split makes one sub-path that never splits again.
    split_exits: bool,
}

impl PathState {
    /// The state a wavelength sub-path takes at the event where its path parts: as it was
    /// before that event's branch choice (which the sub-path makes again, with the same
    /// sample, at its own wavelength; among the refracted branches alone where the event,
    /// taken as `facet`, was split), its secondaries ended.
    fn before_parting(&self, facet: FirstFacet) -> Self {
        Self {
            events: self.events - 1,
            secondaries: false,
            count_emission: self.count_emission,
            inside: self.inside,
            facet: self.facet,
            skip_stone: self.skip_stone,
            seen_floor: self.seen_floor,
            split_exits: self.split_exits,
            first_facet: match facet {
                FirstFacet::Choose => FirstFacet::Choose,
                FirstFacet::Split | FirstFacet::Refract => FirstFacet::Refract,
            },
        }
    }
}

/// A softbox's emission reaching the path along `dir`: unpolarized, or linearly polarized
/// along the light's polarizing sheet.
fn add_light<T: Transport>(
    beta: &T,
    l: &mut StokesCh,
    light: &RectLight,
    channels: &Channels,
    dir: DVec3,
) {
    let radiance = channels.light(light);
    match light.polarizer {
        Some(axis) => {
            let k = -dir;
            let a = (axis - k * axis.dot(k)).normalize_or_zero();
            if a != DVec3::ZERO {
                beta.add_linear(l, radiance, a, k);
            }
        }
        None => beta.add_unpolarized(l, radiance),
    }
}

/// Next-event estimation at floor point `p`: one shadow ray to a point of each softbox, the
/// stones treated as opaque.
fn light_the_floor<T: Transport>(
    scene: &Scene,
    beta: &T,
    l: &mut StokesCh,
    p: DVec3,
    albedo: DVec4,
    channels: &Channels,
    rng: &mut Rng,
    stats: &mut PathStats,
) {
    for (i, light) in scene.lights.iter().enumerate() {
        let q = light.sample(rng.next_f64(), rng.next_f64());
        let d = q - p;
        let dist2 = d.length_squared();
        let wi = d / dist2.sqrt();
        let cos_p = wi.z;
        let cos_l = -wi.dot(light.normal);
        if cos_p > 0.0 && cos_l > 0.0 && !occluded(scene, p, q, i) {
            stats.segments += 1;
            // A polarizing sheet passes half of the unpolarized radiance; the paper
            // depolarizes what it reflects.
            let sheet = if light.polarizer.is_some() { 0.5 } else { 1.0 };
            let g = std::f64::consts::FRAC_1_PI * cos_p * cos_l * light.area / dist2 * sheet;
            beta.add_unpolarized(l, albedo * channels.light(light) * g);
        }
    }
}

/// Russian roulette on the throughput alone (Arvo & Kirk, SIGGRAPH 1990; pbrt-v4 §13.1.4
/// uses the same rule with a threshold of 1): a path carrying at least [`RR_THRESHOLD`] of
/// its light always survives, a fainter one survives with probability
/// throughput / [`RR_THRESHOLD`] and then carries [`RR_THRESHOLD`]. Returns false where the
/// path ends.
///
/// Why 0.1 and not pbrt's 1: with 1, every absorbing stone's paths were culled from their
/// fourth event on, and that culling was most of a spectral render's noise (on the Mitsuba
/// comparison's stone at 16 spp the spectral relative error is 0.019 with 0.1, 0.044 with 1;
/// 0.25 gives the same as 0.1), for 3–8 % more segments per path (docs/performance.md). A
/// fixed survival cap (say 0.95) would instead multiply every survivor's weight by 1/0.95
/// per bounce; in a clear high-index stone, which traps light by total internal reflection
/// for hundreds of bounces, that makes the variance infinite (the stability sweep's white
/// furnace at n = 3 shows it). Here a survivor's weight never exceeds [`RR_THRESHOLD`].
fn survives_roulette<T: Transport>(beta: &mut T, rng: &mut Rng) -> bool {
    let q = (beta.throughput().max_element() / RR_THRESHOLD).min(1.0);
    if !(q > 0.0) || (q < 1.0 && rng.next_f64() >= q) {
        return false;
    }
    if q < 1.0 {
        beta.scale(1.0 / q);
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Cosine-weighted: unit vectors in the upper hemisphere with E[z] = 2/3, E[z²] = 1/2
    /// (∫ cosⁿθ · cosθ/π dω = 2/(n + 2)), E[x] = E[y] = E[xy] = 0 and E[x²] = E[y²] = 1/4;
    /// the tolerances are about four standard errors of 200 000 samples.
    #[test]
    fn cosine_hemisphere_has_the_cosine_moments() {
        let mut rng = Rng::new(11, 3);
        let n = 200_000;
        let mut m = [0.0f64; 6];
        for _ in 0..n {
            let d = cosine_hemisphere(&mut rng);
            assert!((d.length() - 1.0).abs() < 1e-12 && d.z >= 0.0, "{d}");
            for (s, v) in m
                .iter_mut()
                .zip([d.z, d.z * d.z, d.x, d.y, d.x * d.y, d.x * d.x])
            {
                *s += v / n as f64;
            }
        }
        let want = [2.0 / 3.0, 0.5, 0.0, 0.0, 0.0, 0.25];
        let tol = [2.2e-3, 2.6e-3, 4.5e-3, 4.5e-3, 1.8e-3, 2.2e-3];
        for k in 0..6 {
            assert!(
                (m[k] - want[k]).abs() < tol[k],
                "moment {k}: {} vs {}",
                m[k],
                want[k]
            );
        }
    }
}
