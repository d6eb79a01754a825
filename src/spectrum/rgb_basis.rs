//! RGB → spectrum: absorption coefficients (1/mm, unbounded) and reflectances ([0, 1]) via a
//! fixed linear basis `α(λ) = r·b_r(λ) + g·b_g(λ) + b·b_b(λ)`.
//!
//! # The basis
//!
//! A linear basis, in the spirit of B. Mallett and C. Yuksel, "Spectral Primary
//! Decomposition for Rendering with sRGB Reflectance", EGSR 2019 (three non-negative spectra
//! that sum to 1 and reproduce the sRGB primaries under D65), but shaped for
//! *absorption*: `b_r, b_g, b_b` are smoothed indicator functions of wavelength segments,
//! each segment owned by one channel:
//!
//! ```text
//!  360 ── R ── 396.6 ─ G ─ 421.8 ──── B ──── 490.8 R 494.9 ──── G ──── 563.7 B 566.0 G 591.4 ── R ── 830
//! ```
//!
//! (boundaries rounded here; exact values in `src/rgb_basis/params.rs`). Each boundary is a
//! C² quintic "smootherstep" transition of full width 10 nm, so the functions are C², lie
//! in [0, 1] and sum to 1 at every λ (a partition of unity). The two narrow segments
//! (490.8–494.9 nm for R, 563.7–566.0 nm for B) are narrower than the transition width and
//! become low bumps.
//!
//! *Why this shape.* With a 5 mm path the spectral transmittance is `T(λ) = exp(−d·α(λ))`.
//! Where only one `b_c` is non-zero (and so equals 1), `T(λ) = exp(−d·c_c)` exactly, so the
//! spectral and the per-channel RGB render agree *at any strength* provided the colour of each
//! channel's set of wavelengths (under D65) is exactly that channel's primary. Disagreement
//! comes only from wavelengths where two basis functions overlap (Jensen's inequality). Broad,
//! overlapping functions do worse for strongly coloured stones: a plain B|G|R three-band
//! split with 10–20 nm transitions, made to reproduce the primaries by a non-negative 3×3
//! mixing, gave 0.056–0.069 max error at 5 mm on the same triples instead of 0.022; broad
//! lobes (Gaussians, raised cosines, the Mallett–Yuksel curves) overlap more still (not
//! measured). A single R|G|B split cannot reproduce the primaries (spectral bands lie
//! outside the sRGB gamut), hence the extra segments: red owns the violet end (its colour
//! desaturates the red band towards the sRGB red primary), green owns 396–422 nm, and the two
//! small bumps fix the remaining components. The 7 boundaries satisfy the 6 independent
//! linear conditions "linear sRGB of D65·b_c = primary c" (relative to the colour of D65,
//! which is (1, 1, 1) to 1·10⁻⁴) to ~1·10⁻¹⁵; the one remaining degree of freedom and the
//! segment pattern were chosen to minimise the RGB-vs-spectral error. The fit is
//! `tools/fit_rgb_basis.py` (Python stdlib), which writes `src/rgb_basis/params.rs`; the
//! segment pattern and starting guess came from an exploratory linear program over 5 nm bins
//! (one-hot assignment of bins to channels under the same constraints; not kept).
//!
//! Consequences: first-order (weak-absorption) agreement between RGB and spectral renders is
//! exact; neutral (grey) absorption gives a flat α and agrees exactly at any strength; the
//! measured worst case for the tourmaline-like triples is in the tests
//! (`rgb_vs_spectral_5mm`): max 0.022 in linear sRGB.
//!
//! Smoothness trade-off (same model and pattern, re-fitted per width; max over the report
//! triples): transition
//! width 5 nm → max error 0.013; 8 nm → 0.019; **10 nm → 0.022**; 20 nm → 0.038; 30 nm → 0.048.
//!
//! # Evaluation
//!
//! Both mappings are evaluated as `m + Σ_c (x_c − m)·b_c(λ)` with `m = min(x_r, x_g, x_b)`,
//! which equals `Σ x_c b_c` because the basis sums to 1, and makes neutral inputs exact in
//! floating point: reflectance (1, 1, 1) is exactly 1.0 at every λ.

mod params;

use crate::spectrum::sampling::{N_LAMBDA, Wavelengths};
use params::{BOUNDARIES_NM, SEGMENT_CHANNEL, TRANSITION_WIDTH_NM};

/// Full width (nm) of the smoothed transitions between basis segments.
pub const BASIS_TRANSITION_WIDTH_NM: f64 = TRANSITION_WIDTH_NM;

/// Quintic smootherstep `6x⁵ − 15x⁴ + 10x³` on [0, 1], clamped outside: C², monotone.
fn smootherstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * x * (x * (x * 6.0 - 15.0) + 10.0)
}

/// The basis functions `[b_r, b_g, b_b](λ)`: smooth, in [0, 1], summing to 1 (to rounding)
/// at every λ. Outside 360–830 nm they are constant (pure R). NaN gives [0, 0, 0]
/// (each term's `max` drops the NaN).
pub fn rgb_basis(lambda_nm: f64) -> [f64; 3] {
    // Most wavelengths lie beyond REACH of every boundary, where the basis is exactly one
    // channel's 1: the table says which, without the loop (about 60 instructions a call).
    let t = lambda_nm - ONE_HOT_FROM_NM;
    if (0.0..ONE_HOT.len() as f64).contains(&t) {
        // Through u32, as in `colour::lerp_1nm`: a direct f64 → usize is a branchy sequence.
        let c = ONE_HOT[t as u32 as usize] as usize;
        if c < 3 {
            let mut b = [0.0; 3];
            b[c] = 1.0;
            return b;
        }
    }
    let mut b = [0.0; 3];
    let mut h_prev = 1.0;
    for (j, &channel) in SEGMENT_CHANNEL.iter().enumerate() {
        let h_next = match BOUNDARIES_NM.get(j) {
            Some(&t) if lambda_nm >= t + REACH => 1.0,
            Some(&t) if lambda_nm <= t - REACH => 0.0,
            Some(&t) => smootherstep((lambda_nm - t) / TRANSITION_WIDTH_NM + 0.5),
            None => 0.0,
        };
        // h is non-increasing in j; max() guards against rounding.
        b[channel] += (h_prev - h_next).max(0.0);
        h_prev = h_next;
    }
    b
}

/// Beyond half a transition width (with a margin far above rounding) from its boundary a
/// smootherstep is clamped to exactly 1 (below λ) or 0 (above), so [`rgb_basis`] evaluates only
/// the one to three boundaries near λ, with the same arithmetic: the same bits, for about two
/// thirds of the instructions (four calls per spectral path; 146 fewer per path).
const REACH: f64 = 0.5 * TRANSITION_WIDTH_NM + 1e-6;

/// Start of [`ONE_HOT`]'s first 1 nm interval.
const ONE_HOT_FROM_NM: f64 = 360.0;

/// Per 1 nm interval [360 + n, 361 + n] nm: the channel whose basis function is exactly 1 on
/// all of it, or 255 where a boundary is within [`REACH`] (widened by 10⁻⁶ nm, far above the
/// rounding of `λ − 360`). There every smootherstep of [`rgb_basis`]'s loop is clamped to 0 or
/// 1, so the loop would give that channel 1 and the others 0: the table gives the same bits
/// (tested against the full evaluation on a 0.001 nm grid). About 80 % of a spectral path's
/// wavelengths take it (the visible-response density puts them mostly 450–650 nm).
const ONE_HOT: [u8; 471] = {
    let mut table = [255u8; 471];
    let mut n = 0;
    while n < table.len() {
        let (lo, hi) = (
            ONE_HOT_FROM_NM + n as f64 - 1e-6,
            ONE_HOT_FROM_NM + n as f64 + 1.0 + 1e-6,
        );
        let (mut passed, mut near) = (0, false);
        let mut j = 0;
        while j < BOUNDARIES_NM.len() {
            let t = BOUNDARIES_NM[j];
            if lo >= t + REACH {
                passed += 1;
            } else if hi > t - REACH {
                near = true;
            }
            j += 1;
        }
        if !near {
            table[n] = SEGMENT_CHANNEL[passed] as u8;
        }
        n += 1;
    }
    table
};

/// [`rgb_basis`] evaluated at every boundary, as it was written first: the reference for the
/// windowed evaluation.
#[cfg(test)]
fn rgb_basis_every_boundary(lambda_nm: f64) -> [f64; 3] {
    let mut b = [0.0; 3];
    let mut h_prev = 1.0;
    for (j, &channel) in SEGMENT_CHANNEL.iter().enumerate() {
        let h_next = match BOUNDARIES_NM.get(j) {
            Some(&t) => smootherstep((lambda_nm - t) / TRANSITION_WIDTH_NM + 0.5),
            None => 0.0,
        };
        b[channel] += (h_prev - h_next).max(0.0);
        h_prev = h_next;
    }
    b
}

/// A reflectance component clamped to [0, 1] (NaN → 0).
pub(super) fn unit_component(v: f64) -> f64 {
    if v > 0.0 { v.min(1.0) } else { 0.0 }
}

fn combine(x: [f64; 3], lambda_nm: f64) -> f64 {
    let m = x[0].min(x[1]).min(x[2]);
    let b = rgb_basis(lambda_nm);
    m + (x[0] - m) * b[0] + (x[1] - m) * b[1] + (x[2] - m) * b[2]
}

/// Absorption coefficient α(λ) (same unit as the input, e.g. 1/mm, natural log) for linear-RGB
/// absorption coefficients `rgb`: `α = r·b_r + g·b_g + b·b_b`. Negative (and NaN) components
/// are treated as 0; the result is ≥ 0 and smooth in λ. A grey input `(c, c, c)` gives exactly
/// `c` at every λ.
pub fn rgb_absorption_to_spectrum(rgb: [f64; 3], lambda_nm: f64) -> f64 {
    let x = rgb.map(|v| if v > 0.0 { v } else { 0.0 });
    combine(x, lambda_nm).max(0.0)
}

/// Reflectance (albedo) ρ(λ) for a linear-sRGB reflectance `rgb`: `ρ = r·b_r + g·b_g + b·b_b`.
/// Components are clamped to [0, 1] (NaN → 0) and the result lies in [0, 1]; white (1, 1, 1)
/// gives exactly 1.0 at every λ. Under the renderer's white light
/// ([`crate::spectrum::sampling::illuminant_d65_normalized`]) the spectrum's linear sRGB is `rgb`
/// (to ~1·10⁻⁴, the precision of the IEC matrix; see the tests).
pub fn rgb_reflectance_to_spectrum(rgb: [f64; 3], lambda_nm: f64) -> f64 {
    let x = rgb.map(unit_component);
    combine(x, lambda_nm).clamp(0.0, 1.0)
}

/// [`rgb_absorption_to_spectrum`] at a path's wavelengths.
pub fn rgb_absorption_sampled(rgb: [f64; 3], wavelengths: &Wavelengths) -> [f64; N_LAMBDA] {
    wavelengths
        .lambda
        .map(|l| rgb_absorption_to_spectrum(rgb, l))
}

/// [`rgb_reflectance_to_spectrum`] at a path's wavelengths.
pub fn rgb_reflectance_sampled(rgb: [f64; 3], wavelengths: &Wavelengths) -> [f64; N_LAMBDA] {
    wavelengths
        .lambda
        .map(|l| rgb_reflectance_to_spectrum(rgb, l))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectrum::colour::{integrate_xyz, xyz_to_linear_srgb};
    use crate::spectrum::sampling::illuminant_d65_normalized;

    /// Linear sRGB of a spectral transmittance/reflectance `f` under the renderer's white.
    fn srgb_under_d65(f: impl Fn(f64) -> f64) -> [f64; 3] {
        xyz_to_linear_srgb(integrate_xyz(|l| illuminant_d65_normalized(l) * f(l)))
    }

    /// Spectral render of a `d` mm path through RGB absorption `c` with basis `basis`, minus
    /// the RGB render `exp(−d·c)`; returns the spectral colour and the max abs difference.
    fn spectral_vs_rgb(c: [f64; 3], d: f64, basis: impl Fn(f64) -> [f64; 3]) -> ([f64; 3], f64) {
        let spec = srgb_under_d65(|l| {
            let b = basis(l);
            (-d * (c[0] * b[0] + c[1] * b[1] + c[2] * b[2])).exp()
        });
        let err = (0..3)
            .map(|k| (spec[k] - (-d * c[k]).exp()).abs())
            .fold(0.0, f64::max);
        (spec, err)
    }

    fn wavelengths_fine() -> impl Iterator<Item = f64> {
        (0..=6000).map(|i| 300.0 + 0.1 * i as f64)
    }

    /// The windowed evaluation gives the full one's bits, on a 0.001 nm grid through every
    /// transition and beyond the range.
    #[test]
    fn windowed_basis_is_the_full_evaluation() {
        for k in 0..=600_000 {
            let l = 300.0 + k as f64 * 0.001;
            assert_eq!(rgb_basis(l), rgb_basis_every_boundary(l), "λ = {l}");
        }
        for t in BOUNDARIES_NM {
            for d in [-5.0, 5.0] {
                for ulps in -3i64..=3 {
                    let l = f64::from_bits(((t + d).to_bits() as i64 + ulps) as u64);
                    assert_eq!(rgb_basis(l), rgb_basis_every_boundary(l), "λ = {l}");
                }
            }
        }
        assert_eq!(rgb_basis(f64::NAN), [0.0; 3]);
        assert_eq!(rgb_basis_every_boundary(f64::NAN), [0.0; 3]);
    }

    /// The one-hot table covers what its documentation says: 409 of its 471 intervals, 82 %
    /// of the visible-response density (a table that were all "near" would pass the bit test
    /// above and save nothing).
    #[test]
    fn one_hot_table_covers_most_wavelengths() {
        let flat: Vec<usize> = (0..ONE_HOT.len()).filter(|&n| ONE_HOT[n] < 3).collect();
        assert_eq!(flat.len(), 409);
        let p = |n: usize| crate::spectrum::sampling::visible_wavelength_pdf(360.5 + n as f64);
        let mass = flat.iter().map(|&n| p(n)).sum::<f64>() / (0..471).map(p).sum::<f64>();
        assert!((mass - 0.8156).abs() < 1e-3, "{mass}");
    }

    #[test]
    fn basis_is_a_smooth_partition_of_unity() {
        let mut prev = rgb_basis(299.9);
        for l in wavelengths_fine() {
            let b = rgb_basis(l);
            for k in 0..3 {
                assert!((0.0..=1.0).contains(&b[k]), "{l}: {b:?}");
                // 0.1 nm step; max slope of a 10 nm smootherstep is 1.875/10 per nm
                assert!((b[k] - prev[k]).abs() <= 0.019, "{l}: {b:?} {prev:?}");
            }
            assert!((b[0] + b[1] + b[2] - 1.0).abs() < 1e-15, "{l}");
            prev = b;
        }
        // the layout: blue dominates at 450 nm, green at 530, red at 650 and at 370 nm
        assert!(rgb_basis(450.0)[2] == 1.0 && rgb_basis(530.0)[1] == 1.0);
        assert!(rgb_basis(650.0)[0] == 1.0 && rgb_basis(370.0)[0] == 1.0);
        assert!(rgb_basis(410.0)[1] == 1.0);
    }

    #[test]
    fn basis_reproduces_the_primaries_under_d65() {
        let white = srgb_under_d65(|_| 1.0);
        for k in 0..3 {
            assert!((white[k] - 1.0).abs() < 2e-4, "{white:?}");
        }
        for c in 0..3 {
            let rgb = srgb_under_d65(|l| rgb_basis(l)[c]);
            for k in 0..3 {
                let expect = if k == c { white[k] } else { 0.0 };
                assert!((rgb[k] - expect).abs() < 1e-9, "basis {c}: {rgb:?}");
            }
        }
    }

    #[test]
    fn reflectance_white_is_exactly_one_and_stays_in_unit_range() {
        for l in wavelengths_fine() {
            assert_eq!(rgb_reflectance_to_spectrum([1.0; 3], l), 1.0, "{l}");
            assert_eq!(rgb_reflectance_to_spectrum([0.0; 3], l), 0.0, "{l}");
            assert_eq!(rgb_reflectance_to_spectrum([0.37; 3], l), 0.37, "{l}");
        }
        let mut x = 0.123_f64;
        for i in 0..20_000 {
            // cheap deterministic pseudo-random inputs in [−0.2, 1.2]
            x = (x * 997.0 + 0.618_033_988_7).fract();
            let rgb = [
                x * 1.4 - 0.2,
                (x * 7.0).fract() * 1.4 - 0.2,
                (x * 31.0).fract(),
            ];
            let l = 300.0 + 600.0 * ((x * 131.0).fract());
            let r = rgb_reflectance_to_spectrum(rgb, l);
            assert!((0.0..=1.0).contains(&r), "{i}: {rgb:?} {l} -> {r}");
        }
        assert_eq!(rgb_reflectance_to_spectrum([2.0, 5.0, 1.0], 500.0), 1.0);
    }

    #[test]
    fn reflectance_round_trips_under_the_renderer_white() {
        for rgb in [
            [0.8, 0.2, 0.1],
            [0.1, 0.6, 0.3],
            [0.05, 0.1, 0.9],
            [0.5, 0.5, 0.5],
        ] {
            let back = srgb_under_d65(|l| rgb_reflectance_to_spectrum(rgb, l));
            for k in 0..3 {
                assert!((back[k] - rgb[k]).abs() < 2e-4, "{rgb:?} -> {back:?}");
            }
        }
    }

    #[test]
    fn absorption_is_non_negative_and_grey_is_flat() {
        for l in wavelengths_fine() {
            assert_eq!(rgb_absorption_to_spectrum([0.3; 3], l), 0.3);
            assert_eq!(rgb_absorption_to_spectrum([-1.0, 0.0, f64::NAN], l), 0.0);
            let a = rgb_absorption_to_spectrum([0.6, 0.05, 0.5], l);
            assert!((0.05..=0.6).contains(&a), "{l}: {a}");
            let big = rgb_absorption_to_spectrum([40.0, 0.0, 3.0], l);
            assert!((0.0..=40.0).contains(&big));
        }
    }

    #[test]
    fn weak_absorption_agrees_to_first_order() {
        // α·d ≤ 1e-3: relative to the spectral white (which is (1, 1, 1) only to ~2e-4),
        // the difference is second order, ~ (α d)² ≲ 1e-6.
        let white = srgb_under_d65(|_| 1.0);
        for c in [
            [1e-3, 0.0, 0.0],
            [0.0, 1e-3, 0.0],
            [0.0, 0.0, 1e-3],
            [3e-4, 8e-4, 1e-4],
        ] {
            let (spec, _) = spectral_vs_rgb(c, 1.0, rgb_basis);
            for k in 0..3 {
                let err = (spec[k] / white[k] - (-c[k]).exp()).abs();
                assert!(err < 1e-6, "{c:?}: {spec:?} {err}");
            }
            // a swapped basis is wrong already at first order
            let (spec, _) = spectral_vs_rgb(c, 1.0, |l| {
                let b = rgb_basis(l);
                [b[1], b[2], b[0]]
            });
            let err = (0..3).map(|k| (spec[k] / white[k] - (-c[k]).exp()).abs());
            assert!(err.fold(0.0, f64::max) > 3e-4);
        }
    }

    /// The tourmaline-like check of the module doc: 5 mm path, linear sRGB of the spectral
    /// render under the renderer's D65 white vs the RGB render `exp(−5·c)` (1/mm).
    /// `(c, measured max |Δ| over the 3 channels, asserted tolerance)`.
    const CASES: [([f64; 3], f64, f64); 9] = [
        ([0.6, 0.05, 0.5], 0.0221, 0.024),   // green tourmaline
        ([0.05, 0.5, 0.2], 0.0123, 0.014),   // pink
        ([0.1, 0.02, 0.08], 0.0012, 0.0014), // pale green
        ([0.02, 0.1, 0.05], 0.0011, 0.0013), // pale pink
        ([0.2, 0.05, 0.02], 0.0024, 0.0027), // blue-green
        ([0.3, 0.3, 0.3], 0.0, 5e-5),        // grey: exact up to the IEC white (1e-4)
        ([0.4, 0.0, 0.0], 0.0106, 0.012),    // single channels
        ([0.0, 0.4, 0.0], 0.0200, 0.022),
        ([0.0, 0.0, 0.4], 0.0187, 0.021),
    ];

    #[test]
    fn rgb_vs_spectral_5mm() {
        for (c, measured, tol) in CASES {
            let (spec, err) = spectral_vs_rgb(c, 5.0, rgb_basis);
            let rgb = c.map(|x| (-5.0 * x).exp());
            println!("{c:?}: spectral {spec:.4?} rgb {rgb:.4?} max|d| {err:.4}");
            assert!(err <= tol, "{c:?}: {err} > {tol}");
            assert!(
                (err - measured).abs() < 1e-4 || measured == 0.0,
                "{c:?}: {err}"
            );
        }
    }

    #[test]
    fn rgb_vs_spectral_fails_with_a_swapped_basis() {
        // r <-> b, and a rotation r->g->b->r: the check above must be able to fail.
        let swap_rb = |l: f64| {
            let b = rgb_basis(l);
            [b[2], b[1], b[0]]
        };
        let rotate = |l: f64| {
            let b = rgb_basis(l);
            [b[1], b[2], b[0]]
        };
        for (c, _, tol) in CASES {
            if c[0] == c[1] && c[1] == c[2] {
                continue; // grey is basis-independent
            }
            let (_, err) = spectral_vs_rgb(c, 5.0, rotate);
            assert!(err > 1.5 * tol, "rotated, {c:?}: {err}");
            if c[0] != c[2] {
                // (r <-> b leaves a pure-green absorber unchanged)
                let (_, err) = spectral_vs_rgb(c, 5.0, swap_rb);
                assert!(err > 1.5 * tol, "r<->b, {c:?}: {err}");
            }
        }
    }

    #[test]
    fn sampled_helpers_match_pointwise() {
        let wl = crate::spectrum::sampling::sample_uniform(0.3, 360.0, 830.0);
        let c = [0.6, 0.05, 0.5];
        let a = rgb_absorption_sampled(c, &wl);
        let r = rgb_reflectance_sampled([0.2, 0.7, 0.4], &wl);
        for i in 0..N_LAMBDA {
            assert_eq!(a[i], rgb_absorption_to_spectrum(c, wl.lambda[i]));
            assert_eq!(
                r[i],
                rgb_reflectance_to_spectrum([0.2, 0.7, 0.4], wl.lambda[i])
            );
        }
    }
}
