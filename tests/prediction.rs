//! The predicted radiance of a stone with fire (`integrator::prediction`), which guides the
//! denoiser: against closed forms on a slab under a uniform dome, and where it applies.

use gemscope::geometry::Ray;
use gemscope::integrator::prediction::{self, predicted_radiance, predicts};
use gemscope::scene::Scene;
use gemscope::spectrum::{N_LAMBDA, PathSpectrum, rgb_absorption_to_spectrum};

const DOME: [f64; 3] = [0.5, 0.4, 0.3];

/// A slab `thickness_mm` thick of diamond-like glass (n_d 2.41726, the diamond's dispersion)
/// with absorption `alpha` (1/mm, linear sRGB), seen straight down by an orthographic camera
/// in a dome of radiance [`DOME`] everywhere (no floor, no softboxes, no head shadow).
fn slab_in_a_furnace(thickness_mm: f64, alpha: [f64; 3], extra: &str) -> Scene {
    let toml = format!(
        r#"
[render]
width = 8
height = 8
[camera]
position_mm = [0.0, 0.0, 50.0]
look_at_mm = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
projection = "orthographic"
view_width_mm = 10.0
{extra}
[[gem]]
size_mm = 100.0
[gem.cut]
style = "slab"
thickness = {}
[gem.material]
n = 2.41726
dispersion = "diamond"
alpha_per_mm = {alpha:?}
[lighting.dome]
model = "iso"
zenith = {DOME:?}
horizon = {DOME:?}
ground = {DOME:?}
head_shadow_deg = 0.0
"#,
        thickness_mm / 100.0
    );
    let desc = gemscope::scene::parse(&toml, "slab-in-a-furnace.toml", &[]).expect("scene");
    Scene::build(&desc).expect("scene")
}

fn centre_ray(scene: &Scene) -> Ray {
    scene.camera.ray(4.5, 4.5).expect("ray")
}

/// What the prediction's own wavelengths make of `per_wavelength(spectrum, c)`, the radiance
/// at channel c: the same conversion to linear sRGB the prediction uses, so that the test
/// compares the transport, not the colour estimate.
fn through_the_wavelengths(per_wavelength: impl Fn(&PathSpectrum, usize) -> f64) -> [f64; 3] {
    let mut rgb = [0.0; 3];
    let spectra: Vec<_> = prediction::spectra().collect();
    for s in &spectra {
        let radiance: [f64; N_LAMBDA] = std::array::from_fn(|c| per_wavelength(s, c));
        for (o, v) in rgb.iter_mut().zip(s.to_linear_srgb(radiance)) {
            *o += v / spectra.len() as f64;
        }
    }
    rgb
}

fn assert_close(got: [f32; 3], want: [f64; 3], rel: f64, what: &str) {
    for c in 0..3 {
        let err = (f64::from(got[c]) - want[c]).abs() / want[c];
        assert!(
            err < rel,
            "{what}: channel {c}: {} against {} ({err:.2e})",
            got[c],
            want[c]
        );
    }
}

/// White furnace: a clear stone in a uniform dome shows the dome. At every facet the
/// prediction's tree divides the light into R and 1 − R (energy conserved), and every branch
/// that leaves sees the dome; what is lost is the branches cut below a weight of 10⁻³.
#[test]
fn a_clear_stone_in_a_uniform_dome_predicts_the_dome() {
    let scene = slab_in_a_furnace(5.0, [0.0; 3], "");
    assert!(predicts(&scene, 0), "a diamond's fire is predicted");
    let got = predicted_radiance(&scene, &centre_ray(&scene)).expect("the ray meets the slab");
    let want = through_the_wavelengths(|s, c| s.radiance(DOME)[c]);
    assert_close(got, want, 2e-3, "furnace");
}

/// Diamond's index at `lambda_nm`, Peter's Sellmeier fit (Z. Phys. 15, 358, 1923):
/// n² = 1 + 0.3306 λ²/(λ² − 0.1750²) + 4.3356 λ²/(λ² − 0.1060²), λ in µm; n(589.3) = 2.41726.
fn peter_1923(lambda_nm: f64) -> f64 {
    let l2 = (lambda_nm / 1000.0).powi(2);
    (1.0 + 0.3306 * l2 / (l2 - 0.1750f64.powi(2)) + 4.3356 * l2 / (l2 - 0.1060f64.powi(2))).sqrt()
}

/// An absorbing dispersive slab at normal incidence: the light seen is the dome's times
/// R_total + T_total, the incoherent sums of the reflections back and forth (Born & Wolf
/// §1.6.4's series without phase): R + (1 − R)² R τ²/(1 − R²τ²) + (1 − R)² τ/(1 − R²τ²), with
/// R = ((n − 1)/(n + 1))² at each wavelength's own index (Born & Wolf §1.5.3) and
/// τ = exp(−α(λ) t) (Beer–Lambert), α(λ) the stone's RGB absorption as a spectrum.
#[test]
fn an_absorbing_dispersive_slab_matches_the_incoherent_airy_sum() {
    let (t, alpha) = (4.0, [0.05, 0.12, 0.25]);
    let scene = slab_in_a_furnace(t, alpha, "");
    let got = predicted_radiance(&scene, &centre_ray(&scene)).expect("the ray meets the slab");
    let want = through_the_wavelengths(|s, c| {
        let l = s.wavelengths.lambda[c];
        let n = peter_1923(l);
        let r = ((n - 1.0) / (n + 1.0)).powi(2);
        let tau = (-rgb_absorption_to_spectrum(alpha, l) * t).exp();
        let back = 1.0 - r * r * tau * tau;
        let seen = r + (1.0 - r).powi(2) * (r * tau * tau + tau) / back;
        s.radiance(DOME)[c] * seen
    });
    assert_close(got, want, 1e-3, "absorbing slab");
    // The absorption is in it: the clear slab shows more in every channel.
    let clear = slab_in_a_furnace(t, [0.0; 3], "");
    let bright = predicted_radiance(&clear, &centre_ray(&clear)).expect("ray");
    assert!(
        (0..3).all(|c| got[c] < 0.95 * bright[c]),
        "{got:?} against {bright:?}"
    );
}

/// Where the prediction does not apply: between polarizers, and for a stone whose fire is
/// faint (the sapphire's B–G dispersion, 0.018).
#[test]
fn the_prediction_is_for_unpolarized_stones_with_fire() {
    let polarized = slab_in_a_furnace(5.0, [0.0; 3], "polarizer_deg = 30.0");
    assert!(!predicts(&polarized, 0));
    assert!(predicted_radiance(&polarized, &centre_ray(&polarized)).is_none());
    let mut desc =
        gemscope::scene::load_desc(std::path::Path::new("scenes/sapphire-oval.toml"), &[])
            .expect("sapphire");
    (desc.render.width, desc.render.height) = (16, 16);
    let sapphire = Scene::build(&desc).expect("scene");
    assert!(!predicts(&sapphire, 0));
    let mut desc = gemscope::scene::load_desc(std::path::Path::new("scenes/diamond.toml"), &[])
        .expect("diamond");
    (desc.render.width, desc.render.height) = (16, 16);
    let diamond = Scene::build(&desc).expect("scene");
    assert!(predicts(&diamond, 0));
    let guides = gemscope::render::denoise::guides(&diamond);
    assert!(guides.iter().any(|g| g.radiance != [0.0; 3]));
}
