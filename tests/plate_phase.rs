//! The phase between a plate's o and e waves, and where they stay coherent, through the real
//! renderer (docs/optics.md §7): δ = k₀·t·(q_e − q_o), the retardation of the segment itself
//! deciding coherence. Only the direct transmission is kept (`max_depth = 3`: in, across,
//! out), so the closed form is one pass: between a polarizer and an analyzer whose axes
//! make 45° with the o (s) and e (p) vibrations, I = ⅛(T_s + T_p ∓ 2√(T_s T_p)·cos δ) of a
//! unit unpolarized emitter (the sheet passes half), − crossed, + parallel, with T = (1 − R)²
//! the two faces' Fresnel transmittances at the model's index n_o.

mod common;

use common::{mean_and_sigma, render};
use gemscope::render::output::colour;

const N_O: f64 = 1.65836;
const N_E: f64 = 1.48641;
const K0_PER_MM: f64 = std::f64::consts::TAU / 589.3e-6;

/// A 10 mm calcite slab `thickness_mm` thick, turned `tilt_deg` about x, optic axis at
/// (`polar`, `azimuth`) in the slab's frame (polar 0: its normal), over a unit emitter behind
/// a polarizing sheet at `sheet_deg`, seen straight down at 589.3 nm. The emitter is small
/// enough that the mirror direction of a face turned 60° misses it.
fn slab(thickness_mm: f64, tilt_deg: f64, polar: f64, azimuth: f64, sheet_deg: f64) -> String {
    format!(
        r#"
[render]
width = 16
height = 16
max_depth = 3
seed = 7
colour = "rgb"
rgb_wavelengths_nm = [589.3, 589.3, 589.3]
[camera]
position_mm = [0.0, 0.0, 50.0]
look_at_mm = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
projection = "orthographic"
view_width_mm = 2.0
[[gem]]
size_mm = 10.0
rotation_deg = [{tilt_deg}, 0.0, 0.0]
[gem.cut]
style = "slab"
thickness = {}
[gem.material]
n_o = {N_O}
n_e = {N_E}
axis_polar_deg = {polar}
axis_azimuth_deg = {azimuth}
[lighting.dome]
zenith = [0.0, 0.0, 0.0]
horizon = [0.0, 0.0, 0.0]
ground = [0.0, 0.0, 0.0]
[[lighting.softbox]]
elevation_deg = -90.0
distance_mm = 100.0
width_mm = 100.0
height_mm = 100.0
radiance = [1.0, 1.0, 1.0]
polarizer_deg = {sheet_deg}
"#,
        thickness_mm / 10.0
    )
}

/// One face's Fresnel transmittances (s, p) at incidence `deg` into index `n`.
fn fresnel(deg: f64, n: f64) -> (f64, f64) {
    let (ci, si) = (deg.to_radians().cos(), deg.to_radians().sin());
    let ct = (1.0 - (si / n).powi(2)).sqrt();
    let rs = (ci - n * ct) / (ci + n * ct);
    let rp = (n * ci - ct) / (n * ci + ct);
    (1.0 - rs * rs, 1.0 - rp * rp)
}

/// The closed form above for both faces at `deg`.
fn between_polarizers(deg: f64, delta: f64, crossed: bool) -> f64 {
    let (ts, tp) = fresnel(deg, N_O);
    let (ts, tp) = (ts * ts, tp * tp);
    let sign = if crossed { -1.0 } else { 1.0 };
    (ts + tp + sign * 2.0 * (ts * tp).sqrt() * delta.cos()) / 8.0
}

/// Mean and standard error of the first channel through the analyzer at `deg`.
fn seen(stokes: &[[f32; 12]], deg: f64) -> (f64, f64) {
    let v: Vec<f64> = colour(stokes, Some(deg))
        .iter()
        .map(|p| f64::from(p[0]))
        .collect();
    mean_and_sigma(&v)
}

/// The render through the analyzer crossed (135°) and parallel (45°) to the sheet at 45°
/// against the closed form at incidence `deg` and phase `delta`, within 4σ + 1e-3.
fn matches_between_polarizers(stokes: &[[f32; 12]], deg: f64, delta: f64) {
    for (analyzer, crossed) in [(135.0, true), (45.0, false)] {
        let want = between_polarizers(deg, delta, crossed);
        let (got, sigma) = seen(stokes, analyzer);
        assert!(
            (got - want).abs() < 1e-3 + 4.0 * sigma,
            "analyzer {analyzer}°: {got} ± {sigma}, want {want}"
        );
    }
}

/// 15 µm of calcite, axis in the plate and in the plane of incidence, light at 60°:
/// δ = k₀·t·(q_e − q_o) = −23.453 rad, sin²(δ/2) = 0.5546 (the first-order k₀·L·(n(θ) − n_o)
/// gives −24.46 and about 0.11), polarizers crossed at ±45° to the axis.
#[test]
fn a_thin_plate_retards_by_the_exact_plate_phase() {
    let s = 60f64.to_radians().sin();
    let q_o = (N_O * N_O - s * s).sqrt();
    let q_e = N_E * (1.0 - s * s / (N_O * N_O)).sqrt();
    let delta = K0_PER_MM * 0.015 * (q_e - q_o);
    assert!((delta - -23.453).abs() < 1e-3, "{delta}");
    assert!(((delta / 2.0).sin().powi(2) - 0.5546).abs() < 1e-4);
    // Turned 60° about x, the plane of incidence is the image's vertical; the axis (the
    // slab's y) lies in it.
    let (scene, stokes) = render(&slab(0.015, 60.0, 90.0, 90.0, 45.0), 64);
    assert!(
        scene.model_reasons.iter().any(|r| r.contains("thin plate")),
        "{:?}",
        scene.model_reasons
    );
    matches_between_polarizers(&stokes, 60.0, delta);
}

/// A c-cut calcite plate 5 mm thick seen 2° off its axis: the stone is thick (its
/// retardation across the axis is 0.86 mm), but this segment retards by δ = −4.7925 rad and
/// its o and e waves part by ~26 µm, within a 125 µm pixel: they interfere. With the plane
/// of tilt at 45° to crossed polarizers the phase factor is sin²(δ/2) = 0.4600; with it
/// along either polarizer, extinction. The incoherent sum gives ½ in the first case.
#[test]
fn near_the_optic_axis_a_thick_plate_interferes() {
    let s = 2f64.to_radians().sin();
    let q_o = (N_O * N_O - s * s).sqrt();
    let q_e = N_O * (1.0 - s * s / (N_E * N_E)).sqrt();
    let delta = K0_PER_MM * 5.0 * (q_e - q_o);
    assert!((delta - -4.7925).abs() < 1e-3, "{delta}");
    assert!(((delta / 2.0).sin().powi(2) - 0.4600).abs() < 1e-4);
    // Tilted 2° about x: the plane of tilt is the image's vertical.
    let (scene, at45) = render(&slab(5.0, 2.0, 0.0, 0.0, 45.0), 64);
    assert!(
        scene
            .model_reasons
            .iter()
            .any(|r| r.contains("per segment")),
        "{:?}",
        scene.model_reasons
    );
    matches_between_polarizers(&at45, 2.0, delta);
    for sheet in [0.0, 90.0] {
        let (_, along) = render(&slab(5.0, 2.0, 0.0, 0.0, sheet), 16);
        let (crossed, _) = seen(&along, sheet + 90.0);
        let (open, _) = seen(&along, sheet);
        assert!(crossed < 1e-4 * open, "sheet {sheet}°: {crossed} vs {open}");
    }
}
