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
