//! End-to-end validation of the tables and the colour pipeline against gemscope
//! docs/physics.md §4: a retarder of retardation Γ (Δn constant in λ) at 45° between crossed
//! polarizers transmits T(λ) = sin²(π Γ / λ). Under D65 with the CIE 1931 observer, the
//! relative luminance (T ≡ 1 → Y = 1) and chromaticity must match the printed values
//! (Michel-Lévy interference colours).

use gemscope::spectrum::{
    N_LAMBDA, Wavelengths, illuminant_d65_normalized, integrate_xyz, to_xyz, xyz_to_linear_srgb,
    xyz_to_xy,
};
use std::f64::consts::PI;

fn crossed_retarder(gamma_nm: f64) -> impl Fn(f64) -> f64 {
    move |l: f64| (PI * gamma_nm / l).sin().powi(2)
}

fn xyz_under_d65(t: impl Fn(f64) -> f64) -> [f64; 3] {
    integrate_xyz(|l| illuminant_d65_normalized(l) * t(l))
}

#[test]
fn white_reference_has_y_one() {
    let w = xyz_under_d65(|_| 1.0);
    assert!((w[1] - 1.0).abs() < 1e-12, "{w:?}");
}

#[test]
fn interference_colours_physics_md_section_4() {
    // (Γ nm, Y, optional xy) as printed in docs/physics.md §4; ±0.002 for Y, ±0.003 for xy.
    let cases: [(f64, f64, Option<[f64; 2]>); 6] = [
        (100.0, 0.290, None),
        (273.0, 0.986, None),
        (400.0, 0.583, None),
        (550.0, 0.052, Some([0.221, 0.086])),
        (800.0, 0.871, None),
        (1100.0, 0.177, None),
    ];
    let white_y = xyz_under_d65(|_| 1.0)[1];
    for (gamma, y_expect, xy_expect) in cases {
        let xyz = xyz_under_d65(crossed_retarder(gamma));
        let y = xyz[1] / white_y;
        let xy = xyz_to_xy(xyz);
        println!(
            "Γ = {gamma} nm: Y = {y:.4}, xy = ({:.4}, {:.4})",
            xy[0], xy[1]
        );
        assert!((y - y_expect).abs() <= 0.002, "Γ = {gamma}: Y = {y}");
        if let Some(e) = xy_expect {
            assert!((xy[0] - e[0]).abs() <= 0.003, "Γ = {gamma}: xy = {xy:?}");
            assert!((xy[1] - e[1]).abs() <= 0.003, "Γ = {gamma}: xy = {xy:?}");
        }
    }
}

#[test]
fn interference_colour_hues() {
    // Qualitative names of docs/physics.md §4, in linear sRGB: 550 nm red-violet (R, B > G),
    // 273 nm near (slightly yellowish) white, 800 nm green-yellow (G > B), 1100 nm violet (B > G).
    let rgb = |g: f64| xyz_to_linear_srgb(xyz_under_d65(crossed_retarder(g)));
    let c = rgb(550.0);
    assert!(c[0] > 2.0 * c[1] && c[2] > 2.0 * c[1], "{c:?}");
    let c = rgb(273.0);
    assert!(c.iter().all(|&v| (v - 0.986).abs() < 0.12), "{c:?}");
    let c = rgb(800.0);
    assert!(c[1] > c[2] && c[0] > c[2], "{c:?}");
    let c = rgb(1100.0);
    assert!(c[2] > c[1], "{c:?}");
}

#[test]
fn interference_colour_by_hero_wavelength_monte_carlo() {
    // Same Γ = 550 nm colour through the renderer path: hero sampling with stratified u,
    // N = 4096 strata (deterministic), estimator of spectrum::to_xyz.
    let n = 4096;
    let t = crossed_retarder(550.0);
    let mut xyz = [0.0; 3];
    for i in 0..n {
        let wl = Wavelengths::sample_visible_uniform((i as f64 + 0.5) / n as f64);
        let mut radiance = [0.0; N_LAMBDA];
        for (r, &l) in radiance.iter_mut().zip(&wl.lambda) {
            *r = illuminant_d65_normalized(l) * t(l);
        }
        let e = to_xyz(radiance, &wl);
        for k in 0..3 {
            xyz[k] += e[k] / n as f64;
        }
    }
    let reference = xyz_under_d65(t);
    for k in 0..3 {
        assert!(
            (xyz[k] - reference[k]).abs() < 2e-4,
            "{xyz:?} vs {reference:?}"
        );
    }
}
