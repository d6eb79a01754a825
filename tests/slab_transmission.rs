//! A 10 mm slab (n = 1.5) seen orthographically against a uniform emitter behind it, rendered by
//! the real path tracer. docs/physics.md §2: with all incoherent internal bounces the
//! transmittance is (1 − R)²Tᵢ/(1 − R²Tᵢ²) = 0.339111 for α = 0.1/mm, and (1 − R)/(1 + R) =
//! 0.923077 for a clear slab. Tolerance: 3σ of the render's own noise (σ from the spread of
//! independent pixels), and σ itself is bounded so the test keeps its power.

mod common;

/// The scene: 128×128 orthographic pixels through the slab at normal incidence.
fn slab(alpha: f64) -> String {
    format!(
        r#"
[render]
width = 128
height = 128
max_depth = 400
seed = 7
[camera]
position_mm = [0.0, 0.0, 50.0]
look_at_mm = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
projection = "orthographic"
view_width_mm = 20.0
[[gem]]
size_mm = 100.0
[gem.cut]
style = "slab"
thickness = 0.1
[gem.material]
n = 1.5
alpha_per_mm = [{alpha}, {alpha}, {alpha}]
[lighting.dome]
zenith = [0.0, 0.0, 0.0]
horizon = [0.0, 0.0, 0.0]
ground = [1.0, 1.0, 1.0]
"#
    )
}

/// Mean and standard error over the pixels of the red channel's S0.
fn slab_mean(alpha: f64, spp: u32) -> (f64, f64) {
    let (_, stokes) = common::render(&slab(alpha), spp);
    let px: Vec<f64> = stokes.iter().map(|p| p[0] as f64).collect();
    common::mean_and_sigma(&px)
}

#[test]
fn absorbing_slab_transmits_the_incoherent_multi_bounce_value() {
    let (mean, sigma) = slab_mean(0.1, 32);
    assert!(sigma < 6e-4, "too noisy to be a test: σ = {sigma}");
    assert!(
        (mean - 0.339111).abs() < 3.0 * sigma,
        "mean {mean} ± {sigma}, expected 0.339111"
    );
}

#[test]
fn clear_slab_transmits_one_minus_r_over_one_plus_r() {
    let (mean, sigma) = slab_mean(0.0, 32);
    assert!(sigma < 5e-4, "too noisy to be a test: σ = {sigma}");
    assert!(
        (mean - 0.923077).abs() < 3.0 * sigma,
        "mean {mean} ± {sigma}, expected 0.923077"
    );
    // A single-bounce model would give (1 − R)² = 0.9216: 4σ away at this sample count.
    assert!((mean - 0.9216).abs() > 3.0 * sigma);
}

/// A calcite slab (n_o 1.65836, n_e 1.48641) with its axis 45° from the normal, α_o 0.9 and
/// α_e 0.25 per mm, seen at normal incidence through a polarizer that passes the e wave: its
/// attenuation exponent per mm of thickness is n³(α_o cos²θ/n_o³ + α_e sin²θ/n_e³) = 0.5244
/// (docs/physics.md §9; α per unit ray length times the ray's t/cos ρ), not the 0.5784 of the
/// first-order α_o cos²θ + α_e sin²θ along the walked-off ray. Measured as ln(T(1 mm)/T(2 mm)),
/// so the Fresnel factors, the same at both thicknesses, cancel (the internal reflections'
/// share differs by < 0.05 % between them); the o wave's is 0.9.
#[test]
fn a_calcite_slab_attenuates_its_e_wave_along_the_ray() {
    let transmitted = |thickness_mm: f64, polarizer_deg: f64| {
        let toml = slab(0.0)
            .replace(
                "thickness = 0.1",
                &format!("thickness = {}", thickness_mm / 100.0),
            )
            .replace(
                "n = 1.5\nalpha_per_mm = [0, 0, 0]",
                "n_o = 1.65836\nn_e = 1.48641\naxis_polar_deg = 45.0\naxis_azimuth_deg = 0.0\n\
                 alpha_o_per_mm = [0.9, 0.9, 0.9]\nalpha_e_per_mm = [0.25, 0.25, 0.25]",
            )
            .replace(
                "[camera]",
                &format!("[camera]\npolarizer_deg = {polarizer_deg}"),
            );
        let (scene, stokes) = common::render(&toml, 16);
        assert!(scene.models.polarized && scene.gems[0].material.birefringent());
        let px: Vec<f64> = gemscope::render::output::colour(&stokes, scene.analyzer_deg)
            .iter()
            .map(|p| f64::from(p[1]))
            .collect();
        common::mean_and_sigma(&px)
    };
    let exponent = |pol: f64| {
        let ((t1, s1), (t2, s2)) = (transmitted(1.0, pol), transmitted(2.0, pol));
        let rel = ((s1 / t1).powi(2) + (s2 / t2).powi(2)).sqrt();
        ((t1 / t2).ln(), rel)
    };
    let (a, b) = (exponent(0.0), exponent(90.0));
    // The e wave is the one the slab attenuates less.
    let ((e, se), (o, so)) = if a.0 < b.0 { (a, b) } else { (b, a) };
    assert!(se < 0.002 && so < 0.004, "too noisy: ±{se}, ±{so}");
    assert!(
        (e - 0.52443).abs() < 0.003 + 3.0 * se,
        "e exponent {e} ± {se}, want 0.5244"
    );
    assert!(
        (o - 0.9).abs() < 0.005 + 3.0 * so,
        "o exponent {o} ± {so}, want 0.9"
    );
}
