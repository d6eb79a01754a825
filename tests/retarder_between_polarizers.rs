//! docs/physics.md §4: a birefringent plate between crossed polarizers, built from the dispersion
//! presets and the Mueller matrices (a cross-module check of sections 4 and 5).

use gemscope::optics::dispersion::{LAMBDA_D_NM, birefringence, quartz_e, quartz_o};
use gemscope::optics::polarization::{Stokes, linear_polarizer, linear_retarder};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// Transmittance of polarizer(0°) → retarder(φ, δ) → analyzer(90°) for light already polarized
/// by the first polarizer.
fn crossed(phi: f64, delta: f64) -> f64 {
    let out = linear_polarizer(FRAC_PI_2) * linear_retarder(phi, delta) * Stokes::linear(1.0, 0.0);
    out.0[0]
}

#[test]
fn quartz_plate_30_um_between_crossed_polarizers() {
    // The sheet's retardation 273.0 nm (30 µm × Δn, Δn = 0.00910).
    let delta = 2.0 * PI * 273.0 / LAMBDA_D_NM;
    assert!((crossed(FRAC_PI_4, delta) - 0.98674).abs() < 5e-6);
    assert!((crossed(PI / 8.0, delta) - 0.49337).abs() < 5e-6);
    assert!(crossed(0.0, delta).abs() < 1e-15);
    // Same with Δn from the Ghosh quartz fits: retardation 273.0 nm to its last digit.
    let dn = birefringence(&quartz_o(), &quartz_e(), LAMBDA_D_NM);
    let retardation_nm = 30_000.0 * dn;
    assert!((retardation_nm - 273.0).abs() < 0.05, "{retardation_nm}");
    // Closed form T = sin²(2φ) sin²(π d Δn / λ).
    for k in 0..12 {
        let phi = k as f64 * 0.13;
        let t = (2.0 * phi).sin().powi(2) * (delta / 2.0).sin().powi(2);
        assert!((crossed(phi, delta) - t).abs() < 1e-14);
    }
}

#[test]
fn quarter_wave_quartz_plate() {
    // 16.19 µm of quartz at 589.3 nm, fast axis at 45° to linear input: circular output.
    let dn = birefringence(&quartz_o(), &quartz_e(), LAMBDA_D_NM);
    let delta = 2.0 * PI * 16_190.0 * dn / LAMBDA_D_NM;
    assert!((delta - FRAC_PI_2).abs() < 2e-3, "{delta}");
    let out = linear_retarder(FRAC_PI_4, delta) * Stokes::linear(1.0, 0.0);
    assert!((out.0[3] / out.0[0]).abs() > 0.999_999, "{out:?}");
}
