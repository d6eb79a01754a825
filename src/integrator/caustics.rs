//! Caustics traced from the lights: paths that leave a softbox, pass through the stones and
//! land on the floor, each joined to the camera where the camera sees that floor point, and
//! added to the pixel there (light tracing: Arvo 1986; Veach 1997, §10.2, the t = 1
//! strategy of bidirectional path tracing; pbrt-v4 §13.4 for the camera's importance).
//!
//! A camera path finds such light only when the floor's diffuse bounce happens to leave
//! through the stone toward a softbox: the green glow under the default tourmaline was the
//! most concentrated error of its image, speckle that stayed for tens of samples
//! (docs/performance.md, "Caustics from the lights"). A path from the light reaches the floor
//! through the stone every time it hits the stone, and one floor point of it lands in one
//! pixel. The formulas with their sources: docs/physics.md §12.
//!
//! **Nothing is counted twice.** The two strategies split path space (multiple importance
//! sampling with weights 0 and 1, which Veach 1997, §9.2, shows unbiased whenever the weights
//! of the strategies that can make a path sum to one): a path camera → floor (its first
//! hit) → one or more stone events → a *traced* softbox belongs to the light paths, whose
//! camera paths skip that emission (`PathState::seen_floor`); every other path stays with the
//! camera. The floor's shadow rays never count light through a stone (the stones are opaque
//! to them), so they need no weight. Which softboxes are traced: [`Scene::traced_lights`].
//!
//! **The same physics in reverse.** A light path is followed with the camera path's own
//! machinery ([`super::stone_event`], the same transport), so each event's matrices are
//! those of light going the other way, from the floor toward the softbox. For unpolarized
//! emission that lands on a depolarizing floor only the element M₀₀ of the whole path's
//! Mueller matrix matters, and Mueller-matrix reciprocity (the reversed path's matrix is
//! Q·Mᵀ·Q, Q = diag(1, 1, −1, 1); Sekera, JOSA 56, 1966) leaves M₀₀ unchanged: so the reversed
//! computation gives the forward light exactly. Branch choices need not be the camera's:
//! each is divided by its own probability.
//!
//! **The estimate.** A softbox point q (uniform, pdf 1/A) and a direction ω toward a stone's
//! bounding sphere (uniform in the cone from q; pdf the mixture over the stones) carry
//! β = L·cos θ_q / (P_light · pdf(q) · pdf(ω)) times the path's throughput. Landing at floor
//! point x, seen from the camera at distance d under cos θ_x from the floor's normal, the
//! pixel gains β · (albedo/π) · cos θ_x / d² · du/dω ([`crate::scene::Camera::look_at_point`]),
//! over the number of light paths traced: the pixel's mean over its area of the radiance
//! the floor sends the camera (the measurement equation in area form, Veach 1997, eq. 8.7).

use glam::DVec3;

use super::{
    Channels, FirstFacet, Hit, PathSamples, PathState, PathStats, Polarized, STRATIFIED_EVENTS,
    Scalar, Transport, nearest, segment_end, stone_event, survives_roulette,
};
use crate::geometry::Ray;
use crate::sampling::{Rng, mix64};
use crate::scene::Scene;
use crate::spectrum::PathSpectrum;

/// Light paths per pixel and nominal sample. On the default tourmaline an eighth costs 0–12 %
/// more time per sample at 800×800 and a quarter 30–45 %, for RMS ΔE 2.02–2.06 and 1.98–2.02
/// at 8 spp and 400×400 (camera paths alone: 2.26–2.27), so an eighth reaches a given error
/// soonest (docs/performance.md, "Caustics from the lights").
pub const PATHS_PER_PIXEL: f64 = 0.125;

/// Light paths per nominal sample on a `pixels`-pixel film.
pub fn paths_per_sample(pixels: u64) -> u64 {
    (pixels as f64 * PATHS_PER_PIXEL).ceil() as u64
}

/// One light path's contribution: linear-sRGB radiance (unpolarized) added to `pixel`
/// (row-major from the top-left).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Splat {
    pub pixel: u32,
    pub rgb: [f64; 3],
}

/// Where light paths start: a (softbox, stone) pair chosen in proportion to the light the
/// softbox sends toward the stone (luminance × area × the stone's solid angle from the
/// softbox's centre × the cosine there), with a floor on the cosine so that no pair that a
/// corner of the softbox could light is left out.
///
/// The dome is not a source: its light through a stone is broad and dim, which camera paths
/// find well, and tracing it too took about half the light paths from the softboxes'
/// concentrated caustics (RMS ΔE 2.05 against 1.98 without it; docs/performance.md).
#[derive(Clone, Debug)]
pub struct Emitters {
    /// (softbox, stone, probability of the pair).
    pairs: Vec<(usize, usize, f64)>,
    /// Per softbox, the probability of choosing it.
    light_p: Vec<f64>,
}

impl Emitters {
    /// None where no softbox is traced (or none sends light toward a stone).
    pub fn new(scene: &Scene) -> Option<Self> {
        let mut pairs = Vec::new();
        for (i, l) in scene.lights.iter().enumerate() {
            if !scene.traced_lights.get(i).copied().unwrap_or(false) {
                continue;
            }
            let y = crate::spectrum::colour::luminance(l.radiance.to_array());
            for (g, gem) in scene.gems.iter().enumerate() {
                let (c, r) = gem.solid.bounding_sphere();
                let v = c - l.center;
                let dist = v.length();
                let solid = cone(dist, r).1;
                let cos = (v.dot(l.normal) / dist).max(0.05);
                let w = y * l.area * solid * cos;
                if w > 0.0 && w.is_finite() {
                    pairs.push((i, g, w));
                }
            }
        }
        let total: f64 = pairs.iter().map(|p| p.2).sum();
        if !(total > 0.0) {
            return None;
        }
        let mut light_p = vec![0.0; scene.lights.len()];
        for p in &mut pairs {
            p.2 /= total;
            light_p[p.0] += p.2;
        }
        Some(Self { pairs, light_p })
    }

    /// The pair whose share of [0, 1) holds `u`.
    fn pick(&self, u: f64) -> (usize, usize) {
        let mut acc = 0.0;
        for &(i, g, p) in &self.pairs {
            acc += p;
            if u < acc {
                return (i, g);
            }
        }
        let last = self.pairs[self.pairs.len() - 1];
        (last.0, last.1)
    }

    /// The density of direction `dir` from point `q` of softbox `light`: the mixture of its
    /// pairs' cones.
    fn direction_pdf(&self, scene: &Scene, light: usize, q: DVec3, dir: DVec3) -> f64 {
        let mut pdf = 0.0;
        for &(i, g, p) in &self.pairs {
            if i != light {
                continue;
            }
            let (axis, cos_max, solid) = cone_from(scene, g, q, scene.lights[i].normal);
            if dir.dot(axis) >= cos_max {
                pdf += p / self.light_p[i] / solid;
            }
        }
        pdf
    }
}

/// The cone of directions a sphere of radius `r` fills at distance `dist`: cos of its
/// half-angle and its solid angle; the whole hemisphere (cos 0, 2π) from inside it.
fn cone(dist: f64, r: f64) -> (f64, f64) {
    if dist <= r {
        return (0.0, std::f64::consts::TAU);
    }
    let sin2 = (r / dist).powi(2);
    let cos_max = (1.0 - sin2).max(0.0).sqrt();
    // 1 − cos written as sin²/(1 + cos): exact for a distant stone's narrow cone.
    (cos_max, std::f64::consts::TAU * sin2 / (1.0 + cos_max))
}

/// Stone `g`'s cone from `q` (axis, cos of the half-angle, solid angle); from inside its
/// bounding sphere, the hemisphere about `normal`.
fn cone_from(scene: &Scene, g: usize, q: DVec3, normal: DVec3) -> (DVec3, f64, f64) {
    let (c, r) = scene.gems[g].solid.bounding_sphere();
    let v = c - q;
    let dist = v.length();
    let (cos_max, solid) = cone(dist, r);
    let axis = if dist <= r { normal } else { v / dist };
    (axis, cos_max, solid)
}

/// A direction uniform in the cone about `axis` with half-angle cosine `cos_max`
/// (pbrt-v4 §A.5.4, `SampleUniformCone`).
fn sample_cone(axis: DVec3, cos_max: f64, u1: f64, u2: f64) -> DVec3 {
    let cos = 1.0 - u1 * (1.0 - cos_max);
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    let phi = std::f64::consts::TAU * u2;
    let (a, b) = axis.any_orthonormal_pair();
    (a * (sin * phi.cos()) + b * (sin * phi.sin()) + axis * cos).normalize()
}

/// The stream of light path `index`: apart from every pixel's.
fn light_rng(seed: u64, index: u64) -> Rng {
    Rng::for_sample(mix64(seed ^ 0x11C4_7A3C_0FF5_E7ED), index, u64::MAX)
}

/// Light path `index`: from a softbox through the stones to the floor, its splat pushed onto
/// `out` where the camera sees where it lands.
pub fn light_path(
    scene: &Scene,
    emitters: &Emitters,
    index: u64,
    out: &mut Vec<Splat>,
    stats: &mut PathStats,
) {
    let mut rng = light_rng(scene.seed, index);
    stats.paths += 1;
    let (i, g) = emitters.pick(rng.next_f64());
    let light = &scene.lights[i];
    let q = light.sample(rng.next_f64(), rng.next_f64());
    let (axis, cos_max, _) = cone_from(scene, g, q, light.normal);
    let dir = sample_cone(axis, cos_max, rng.next_f64(), rng.next_f64());
    let cos_l = dir.dot(light.normal);
    if !(cos_l > 0.0) {
        return;
    }
    let pdf = emitters.light_p[i] / light.area * emitters.direction_pdf(scene, i, q, dir);
    let weight = cos_l / pdf;
    let samples = PathSamples {
        u_lambda: rng.next_f64(),
        events: std::array::from_fn::<_, STRATIFIED_EVENTS, _>(|_| rng.next_f64()),
    };
    let frame_x = dir.any_orthonormal_vector();
    let channels = if scene.models.spectral {
        super::CHANNELS
    } else {
        3
    };
    // Off the softbox's own plane, which a path met from behind would otherwise hit at
    // t ≈ 0 by rounding.
    let ray = Ray::new(q + light.normal * 1e-7, dir);
    let splat = if scene.models.polarized {
        let beta = Polarized::start(frame_x, channels);
        follow(scene, ray, beta, i, weight, &samples, &mut rng, stats)
    } else {
        let beta = Scalar::start(frame_x, channels);
        follow(scene, ray, beta, i, weight, &samples, &mut rng, stats)
    };
    if let Some(s) = splat {
        out.push(s);
    }
}

/// The light path's loop (the camera path's, [`super::trace`], from the other end): stone
/// events until the floor, where it is joined to the camera. At most `max_depth − 2` stone
/// events, as many as a camera path that meets the floor first may have before it reaches the
/// softbox.
#[allow(clippy::too_many_arguments)]
fn follow<T: Transport>(
    scene: &Scene,
    mut ray: Ray,
    mut beta: T,
    light: usize,
    weight: f64,
    samples: &PathSamples,
    rng: &mut Rng,
    stats: &mut PathStats,
) -> Option<Splat> {
    let channels = Channels(
        scene
            .models
            .spectral
            .then(|| PathSpectrum::sample(samples.u_lambda)),
    );
    let mut path = PathState {
        events: 0,
        secondaries: scene.models.spectral,
        count_emission: false,
        inside: None,
        facet: None,
        skip_stone: None,
        seen_floor: false,
        first_facet: FirstFacet::Choose,
        split_exits: false,
    };
    let mut stone = None;
    for depth in 0..scene.max_depth.saturating_sub(1) {
        match segment_end(scene, &path, &ray, false, stats)? {
            Hit::Escaped | Hit::Light(_) => return None,
            Hit::Gem(g, h) => {
                if path.inside.is_none() {
                    stats.stone_entries += 1;
                }
                let dir = stone_event(
                    scene,
                    &channels,
                    &mut stone,
                    &mut path,
                    &mut beta,
                    &ray,
                    (g, h),
                    samples,
                    rng,
                    None,
                    None,
                )?;
                ray = Ray::new(ray.at(h.t), dir);
            }
            Hit::Floor(t) if path.events > 0 => {
                return join_camera(scene, &beta, &channels, light, weight, ray.at(t), stats);
            }
            Hit::Floor(_) => return None,
        }
        if depth >= 3 && !survives_roulette(&mut beta, rng) {
            return None;
        }
    }
    None
}

/// The splat of light that reached floor point `p` with throughput `beta` from softbox
/// `light`: where the camera sees `p` as its first hit, inside the film.
fn join_camera<T: Transport>(
    scene: &Scene,
    beta: &T,
    channels: &Channels,
    light: usize,
    weight: f64,
    p: DVec3,
    stats: &mut PathStats,
) -> Option<Splat> {
    let floor = scene.floor.as_ref()?;
    let seen = scene.camera.look_at_point(p)?;
    let (w, h) = (f64::from(scene.width), f64::from(scene.height));
    if !(seen.x >= 0.0 && seen.x < w && seen.y >= 0.0 && seen.y < h) {
        return None;
    }
    // The camera's own first segment toward p must end there: the same test as its path's.
    stats.segments += 1;
    match nearest(scene, &seen.ray, None) {
        Hit::Floor(t) if (t - seen.dist).abs() <= 1e-6 * seen.dist => {}
        _ => return None,
    }
    let cos_floor = -seen.ray.dir.z;
    let k = weight * std::f64::consts::FRAC_1_PI * cos_floor / (seen.dist * seen.dist)
        * seen.pixels_per_sr;
    let radiance =
        channels.light(&scene.lights[light]) * channels.reflectance(floor.albedo_at(p)) * k;
    let mut l = [[0.0; 4]; super::CHANNELS];
    beta.add_unpolarized(&mut l, radiance);
    let rgb = channels.into_rgb(l).map(|c| c[0]);
    if !rgb.iter().all(|v| v.is_finite()) {
        return None;
    }
    let pixel = seen.y as u32 * scene.width + seen.x as u32;
    Some(Splat { pixel, rgb })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cone's solid angle is 2π(1 − cos θ_max), and its samples lie inside it with the
    /// mean cosine (1 + cos θ_max)/2 of a uniform cone.
    #[test]
    fn cone_samples_fill_the_cone_uniformly() {
        let (cos_max, solid) = cone(10.0, 3.0);
        let want = std::f64::consts::TAU * (1.0 - (1.0f64 - 0.09).sqrt());
        assert!((solid - want).abs() < 1e-12 * want, "{solid} vs {want}");
        let axis = DVec3::new(0.3, -0.5, 0.8).normalize();
        let mut rng = Rng::new(5, 9);
        let n = 100_000;
        let mut mean = 0.0;
        for _ in 0..n {
            let d = sample_cone(axis, cos_max, rng.next_f64(), rng.next_f64());
            let c = d.dot(axis);
            assert!(c >= cos_max - 1e-12, "{c} < {cos_max}");
            mean += c / n as f64;
        }
        // σ of the mean cosine: (1 − cos_max)/√12/√n ≈ 4.4e-5; 4σ.
        assert!((mean - 0.5 * (1.0 + cos_max)).abs() < 1.8e-4, "{mean}");
    }
}
