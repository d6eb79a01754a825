//! The radiance a pixel of a dispersive stone is predicted to show: its fire, noise-free, for
//! the denoiser to be guided by (`render::denoise`).
//!
//! A diamond's error in a young image is its colour: each pixel is lit by the narrow band of
//! wavelengths that its exit sends toward a softbox, which a few samples of four wavelengths
//! find a few times or not at all, and no other guide tells those colours apart (the
//! signature, the normal and the albedo follow one ray at the mean index; docs/performance.md,
//! "The diamond's error is its colour"). The prediction follows the guide's Fresnel tree
//! ([`guide::Inside::through`]) at [`WAVELENGTHS`] stratified wavelengths, each with the
//! stone's index and absorption at that wavelength, and adds what each branch sees as it
//! leaves: a softbox's emission, the dome's radiance, or the floor under the softboxes'
//! direct light. It is deterministic and free of noise, and it is a guide only,
//! never an estimate: what it leaves out (the floor's shading beyond that direct light, the
//! caustics, branches past [`EVENTS`] facets) is in the samples, not in the image.

use glam::DVec3;

use super::guide::{self, Inside, Leaves, Waves};
use super::{Hit, nearest};
use crate::geometry::Ray;
use crate::materials::{AbsorptionModel, Material};
use crate::optics::absorption;
use crate::optics::fresnel;
use crate::optics::uniaxial::{CrystalMode, Uniaxial};
use crate::scene::Scene;
use crate::spectrum::{N_LAMBDA, PathSpectrum};

/// Wavelengths per pixel: one set of the four of [`PathSpectrum::sample`], stratified over
/// the visible density. On the diamond at 8 spp (docs/performance.md, "A predicted radiance
/// for stones with fire") 8 and 16 wavelengths lowered the view's error by 0.4 % and 1.5 %
/// more, at 1.7× and 3.8× the price.
pub const WAVELENGTHS: usize = SETS * N_LAMBDA;
const SETS: usize = 1;
/// Facets inside the stone that the prediction follows; a branch past them counts as 0 (a
/// slab under a uniform dome loses less than 10⁻³ of its light so, `tests/prediction.rs`).
pub const EVENTS: u32 = 12;
/// Weight below which a branch is not followed.
const MIN_WEIGHT: f64 = 1e-3;
/// The B–G dispersion, n(430.8 nm) − n(686.7 nm), from which a stone is predicted: the
/// diamond's 0.044 gains (view error −15 % at 8 spp), the calcite rhomb's 0.017 loses (+20 %
/// at 1 spp: there the fire is faint and the prediction's edges only keep the filter from
/// averaging the noise away); the limit lies between them, where the sapphire (0.018) is not
/// predicted either and the cubic zirconia (0.060) is.
pub const FIRE_DISPERSION: f64 = 0.03;

/// The scale that makes a predicted radiance a guide on the albedo's scale:
/// [`GUIDE_CONTRAST`] over the luminance of the brightest softbox (the dome's zenith where
/// there is none), so that the filter's term (`render::denoise`, σ 0.02) keeps apart
/// neighbours whose predictions differ by a fifteenth of that light.
pub fn guide_scale(scene: &Scene) -> f64 {
    let luminance = |c: DVec3| crate::spectrum::colour::luminance(c.to_array());
    let brightest = scene
        .lights
        .iter()
        .map(|l| luminance(l.radiance))
        .fold(luminance(scene.dome.zenith), f64::max);
    if brightest > 0.0 {
        GUIDE_CONTRAST / brightest
    } else {
        0.0
    }
}

/// See [`guide_scale`]: on the diamond at 8 spp, 0.15, 0.3 and 0.6 gave RMS ΔE 2.509, 2.501
/// and 2.511.
pub const GUIDE_CONTRAST: f64 = 0.3;

/// Whether [`predicted_radiance`] applies to stone `g`: a spectral render of a stone with
/// fire ([`FIRE_DISPERSION`]), lit and seen without polarizers (the prediction is
/// unpolarized, and between polarizers what the camera sees is not).
pub fn predicts(scene: &Scene, g: usize) -> bool {
    let polarized =
        scene.analyzer_deg.is_some() || scene.lights.iter().any(|l| l.polarizer.is_some());
    let fire = scene.gems[g]
        .material
        .dispersion
        .as_ref()
        .is_some_and(|(o, e)| {
            o.dispersion_bg().abs().max(e.dispersion_bg().abs()) >= FIRE_DISPERSION
        });
    scene.models.spectral && fire && !polarized
}

/// The wavelengths of a prediction, [`SETS`] sets of four.
pub fn spectra() -> impl Iterator<Item = PathSpectrum> {
    (0..SETS).map(|s| PathSpectrum::sample((s as f64 + 0.5) / WAVELENGTHS as f64))
}

/// The linear-sRGB radiance predicted along camera ray `ray` where it meets a stone that
/// [`predicts`] applies to first; None elsewhere. One ray of a whole image is better asked of
/// [`Prediction`], which decides once which stones it applies to.
pub fn predicted_radiance(scene: &Scene, ray: &Ray) -> Option<[f32; 3]> {
    Prediction::of(scene)?.radiance(ray)
}

/// The prediction of one scene for a whole image: which stones it applies to ([`predicts`],
/// which reads each stone's Sellmeier coefficients) and its [`guide_scale`], decided once
/// rather than at every pixel.
pub struct Prediction<'a> {
    scene: &'a Scene,
    stones: Vec<bool>,
    scale: f32,
}

impl<'a> Prediction<'a> {
    /// None where no stone of `scene` is predicted: most scenes, which are spared the ray.
    pub fn of(scene: &'a Scene) -> Option<Self> {
        let stones: Vec<bool> = (0..scene.gems.len()).map(|g| predicts(scene, g)).collect();
        stones.contains(&true).then(|| Self {
            scene,
            stones,
            scale: guide_scale(scene) as f32,
        })
    }

    /// The predicted radiance along camera ray `ray` where the first thing it meets is a
    /// predicted stone; None elsewhere.
    pub fn radiance(&self, ray: &Ray) -> Option<[f32; 3]> {
        let scene = self.scene;
        let Hit::Gem(g, hit) = nearest(scene, ray, None) else {
            return None;
        };
        let (t, n) = (hit.t, hit.normal);
        if !self.stones[g] {
            return None;
        }
        let at = ray.at(t);
        let mirrored = Ray::new(at, guide::mirror(ray.dir, n));
        let mut rgb = [0.0; 3];
        for spectrum in spectra() {
            let mut radiance = [0.0; N_LAMBDA];
            for (c, r) in radiance.iter_mut().enumerate() {
                let light = Light {
                    scene,
                    spectrum: spectrum.rotated(c),
                };
                *r = light.through_stone(g, ray.dir, at, n, &mirrored);
            }
            let srgb = spectrum.to_linear_srgb(radiance);
            for (o, v) in rgb.iter_mut().zip(srgb) {
                *o += v / SETS as f64;
            }
        }
        Some(rgb.map(|v| v as f32))
    }

    /// [`Prediction::radiance`] on the guide's scale ([`guide_scale`]); zero where there is
    /// none.
    pub fn guide(&self, ray: &Ray) -> [f32; 3] {
        self.radiance(ray)
            .map_or([0.0; 3], |p| p.map(|v| v * self.scale))
    }
}

/// The scene's light at the first wavelength of `spectrum`.
struct Light<'a> {
    scene: &'a Scene,
    spectrum: PathSpectrum,
}

impl Light<'_> {
    /// What a camera ray along `d`, meeting stone `g` at `at` on the facet of normal `n`,
    /// sees at this wavelength: the facet's reflection (`mirrored`) and each wave through the
    /// stone, by the unpolarized Fresnel reflectance at the wave's index.
    fn through_stone(&self, g: usize, d: DVec3, at: DVec3, n: DVec3, mirrored: &Ray) -> f64 {
        let scene = self.scene;
        let stone = scene.gems[g].material.at_wavelengths(&self.spectrum).hero;
        let cos_i = (-d.dot(n)).clamp(0.0, 1.0);
        let mut reflected = 0.0;
        let mut through = 0.0;
        for (medium, mode, share) in waves_of(scene, g, &stone).each() {
            let inside = Inside { medium, mode, g };
            let Some(wave) = inside.enter(d, n) else {
                reflected += share;
                continue;
            };
            let r = fresnel::reflectance_unpolarized(cos_i, wave.index);
            reflected += share * r;
            let leaves = SpectralLeaves {
                light: self,
                g,
                alpha: alpha(scene, g, &stone, mode),
            };
            through += inside.through(scene, at, wave, share * (1.0 - r), EVENTS, &leaves);
        }
        through + reflected * self.seen(mirrored, Some(g))
    }

    /// The radiance at this wavelength arriving against `ray`, which leaves stone `from`: a
    /// softbox's, the dome's, or the floor's under the softboxes' direct light; nothing from
    /// another stone.
    fn seen(&self, ray: &Ray, from: Option<usize>) -> f64 {
        let scene = self.scene;
        let rgb = match nearest(scene, ray, from) {
            Hit::Light(i) => return self.spectrum.emission(&scene.lights[i].emission)[0],
            Hit::Escaped => scene.dome.radiance(ray.dir),
            Hit::Floor(t) => match &scene.floor {
                Some(f) => {
                    let p = ray.at(t);
                    f.albedo_at(p) * direct_irradiance(scene, p) / std::f64::consts::PI
                }
                None => DVec3::ZERO,
            },
            Hit::Gem(..) => DVec3::ZERO,
        };
        self.spectrum.radiance(rgb.to_array())[0]
    }
}

/// The irradiance (RGB) at floor point `p` from the softboxes it sees unblocked, each as a
/// small source at its centre (E = L A cos θ_l cos θ_p / d²), and from the dome as if its
/// zenith's radiance filled the upper hemisphere (E = π L).
fn direct_irradiance(scene: &Scene, p: DVec3) -> DVec3 {
    let mut e = scene.dome.radiance(DVec3::Z) * std::f64::consts::PI;
    for (i, l) in scene.lights.iter().enumerate() {
        let d = l.center - p;
        let dist2 = d.length_squared();
        let w = d / dist2.sqrt();
        let (cos_p, cos_l) = (w.z, -w.dot(l.normal));
        if cos_p > 0.0 && cos_l > 0.0 && !super::occluded(scene, p, l.center, i) {
            e += l.radiance * (l.area * cos_p * cos_l / dist2);
        }
    }
    e
}

/// The waves the render follows in stone `g`, at the wavelength `stone` is evaluated at.
fn waves_of(scene: &Scene, g: usize, stone: &Material) -> Waves {
    if scene.gems[g].material.splits(&scene.models) {
        Waves::Split(Uniaxial::new(stone.n_o, stone.n_e, stone.axis))
    } else {
        Waves::One(stone.isotropic_index(scene.models.crystal))
    }
}

/// The absorption coefficient (1/mm) of a wave at the first wavelength of `stone`: where o
/// and e split, α_o for the o wave and α_e for the e wave (its angular mix, docs/physics.md §2,
/// is left to the render); one wave takes the trace's mean, (2α_o + α_e)/3.
fn alpha(scene: &Scene, g: usize, stone: &Material, mode: CrystalMode) -> f64 {
    let splits = scene.gems[g].material.splits(&scene.models);
    match (
        splits && scene.models.absorption == AbsorptionModel::Pleochroic,
        mode,
    ) {
        (true, CrystalMode::O) => stone.alpha_o.x,
        (true, CrystalMode::E) => stone.alpha_e.x,
        (false, _) => absorption::alpha_isotropic_mean(stone.alpha_o.x, stone.alpha_e.x),
    }
}

/// The leaves of the prediction's tree at one wavelength.
struct SpectralLeaves<'a> {
    light: &'a Light<'a>,
    g: usize,
    alpha: f64,
}

impl Leaves for SpectralLeaves<'_> {
    type Value = f64;
    fn seen(&self, ray: &Ray, weight: f64) -> f64 {
        weight * self.light.seen(ray, Some(self.g))
    }
    fn cut(&self, _: f64) -> f64 {
        0.0
    }
    fn min_weight(&self) -> f64 {
        MIN_WEIGHT
    }
    fn transmittance(&self, dist: f64) -> f64 {
        (-self.alpha * dist).exp()
    }
}
