//! Image-difference metrics for judging a render against a reference.
//!
//! * Perceptual: CIE 1976 L\*a\*b\* ([`xyz_to_lab`], [`srgb8_to_lab`]) and the CIEDE2000
//!   colour difference ([`ciede2000`], [`mean_delta_e2000`]) of the *displayed* 8-bit sRGB
//!   images (what [`crate::render::output::to_srgb8`] produces).
//! * Radiometric: relative RMSE of linear RGB images ([`rel_rmse`]), RMSE of the
//!   polarisation components of Stokes images ([`stokes_rmse`]), and the error of a render
//!   estimated from two independent half-sample renders ([`noise_from_halves`]).
//!
//! All sums run in `f64`. Mismatched or empty inputs give a [`MetricError`], never a panic.

use crate::spectrum::colour::{linear_srgb_to_xyz, srgb_decode};

/// Why a metric could not be computed.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum MetricError {
    /// The two images have different sizes (pixels, or bytes for 8-bit images).
    #[error("image sizes differ: {test} vs {reference}")]
    LengthMismatch { test: usize, reference: usize },
    /// An 8-bit RGB buffer whose length is not a multiple of 3.
    #[error("8-bit RGB buffer of {0} bytes is not a whole number of 3-byte pixels")]
    NotRgb8(usize),
    /// No pixels: the mean over pixels is undefined.
    #[error("empty image")]
    Empty,
}

// ---------------------------------------------------------------------------------------
// CIELAB
// ---------------------------------------------------------------------------------------

/// `δ = 6/29`: the CIELAB junction, CIE 15:2004 §8.2.1 (the cube root is used above
/// `δ³ = 216/24389 ≈ 0.008856`, the tangent line below).
const LAB_DELTA: f64 = 6.0 / 29.0;

/// The CIELAB companding function of CIE 15:2004 §8.2.1 (Eqs. 8.3–8.8 there):
/// `f(t) = t^(1/3)` for `t > (6/29)³`, else `f(t) = (841/108)·t + 4/29`
/// (`841/108 = (29/6)²/3`), the tangent line that meets the cube root with equal value
/// and slope at `t = (6/29)³`.
fn lab_f(t: f64) -> f64 {
    if t > LAB_DELTA * LAB_DELTA * LAB_DELTA {
        t.cbrt()
    } else {
        t / (3.0 * LAB_DELTA * LAB_DELTA) + 4.0 / 29.0
    }
}

/// CIE 1976 L\*a\*b\* of tristimulus `xyz` relative to the reference white `white`
/// (CIE 15:2004 §8.2.1):
///
/// `L* = 116·f(Y/Yn) − 16`, `a* = 500·[f(X/Xn) − f(Y/Yn)]`, `b* = 200·[f(Y/Yn) − f(Z/Zn)]`,
/// with `f` the cube root above `(6/29)³` and the linear segment `(841/108)·t + 4/29` below.
///
/// Both XYZ triples must use the same scale (here white Y = 1). The white itself maps to
/// `(100, 0, 0)`, black to `(0, 0, 0)`. A zero white component gives non-finite output.
pub fn xyz_to_lab(xyz: [f64; 3], white: [f64; 3]) -> [f64; 3] {
    let fx = lab_f(xyz[0] / white[0]);
    let fy = lab_f(xyz[1] / white[1]);
    let fz = lab_f(xyz[2] / white[2]);
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

/// The D65 white of the crate's sRGB → XYZ matrix: `linear_srgb_to_xyz([1, 1, 1])`
/// (IEC 61966-2-1 matrix rows summed, ≈ (0.9505, 1, 1.0890)).
fn d65_white() -> [f64; 3] {
    linear_srgb_to_xyz([1.0, 1.0, 1.0])
}

/// L\*a\*b\* of an 8-bit sRGB colour: each byte `v` is decoded with the IEC 61966-2-1
/// transfer function ([`srgb_decode`]`(v/255)`), converted to XYZ with the crate's
/// IEC 61966-2-1 matrix ([`linear_srgb_to_xyz`]), then to L\*a\*b\* ([`xyz_to_lab`])
/// relative to that matrix's white, `linear_srgb_to_xyz([1, 1, 1])` (D65), so
/// (255, 255, 255) ↦ (100, 0, 0).
pub fn srgb8_to_lab(rgb: [u8; 3]) -> [f64; 3] {
    let lin = rgb.map(|v| srgb_decode(f64::from(v) / 255.0));
    xyz_to_lab(linear_srgb_to_xyz(lin), d65_white())
}

// ---------------------------------------------------------------------------------------
// CIEDE2000
// ---------------------------------------------------------------------------------------

/// `25⁷`, the constant of the chroma terms `G` and `R_C` of CIEDE2000.
const POW25_7: f64 = 6_103_515_625.0;

/// Hue angle `h' = atan2(b, a')` in degrees on `[0°, 360°)`, and `h' = 0` when
/// `a' = b = 0` (Sharma, Wu & Dalal 2005, Eq. 7).
fn hue_deg(b: f64, a_prime: f64) -> f64 {
    if b == 0.0 && a_prime == 0.0 {
        return 0.0;
    }
    let h = b.atan2(a_prime).to_degrees();
    if h < 0.0 { h + 360.0 } else { h }
}

/// CIEDE2000 colour difference ΔE₀₀ of two CIELAB colours with the parametric factors
/// `k_L = k_C = k_H = 1`, exactly as in G. Sharma, W. Wu & E. N. Dalal, "The CIEDE2000
/// color-difference formula: implementation notes, supplementary test data, and
/// mathematical observations", *Color Res. Appl.* 30(1), 21–30 (2005): Eq. 1 (the ΔE₀₀
/// formula) evaluated by the three steps of Eqs. 2–22:
///
/// 1. `C*ᵢ = √(aᵢ² + bᵢ²)` (2), `C̄* = (C*₁ + C*₂)/2` (3),
///    `G = ½·(1 − √(C̄*⁷/(C̄*⁷ + 25⁷)))` (4), `a'ᵢ = (1 + G)·aᵢ` (5),
///    `C'ᵢ = √(a'ᵢ² + bᵢ²)` (6), `h'ᵢ = atan2(bᵢ, a'ᵢ)` in `[0°, 360°)`, and `h'ᵢ = 0` if
///    `a'ᵢ = bᵢ = 0` (7).
/// 2. `ΔL' = L₂ − L₁` (8), `ΔC' = C'₂ − C'₁` (9); `Δh' = 0` if `C'₁C'₂ = 0`, else
///    `h'₂ − h'₁` wrapped by ∓360° when `|h'₂ − h'₁| > 180°` (10);
///    `ΔH' = 2√(C'₁C'₂)·sin(Δh'/2)` (11).
/// 3. `L̄' = (L₁ + L₂)/2` (12), `C̄' = (C'₁ + C'₂)/2` (13); `h̄' = h'₁ + h'₂` if
///    `C'₁C'₂ = 0`, else `(h'₁ + h'₂)/2` when `|h'₁ − h'₂| ≤ 180°` and
///    `(h'₁ + h'₂ ± 360°)/2` (+ when the sum is < 360°, − otherwise) when it is > 180° (14);
///    `T = 1 − 0.17cos(h̄' − 30°) + 0.24cos(2h̄') + 0.32cos(3h̄' + 6°) − 0.20cos(4h̄' − 63°)`
///    (15); `Δθ = 30°·exp(−((h̄' − 275°)/25°)²)` (16); `R_C = 2√(C̄'⁷/(C̄'⁷ + 25⁷))` (17);
///    `S_L = 1 + 0.015(L̄' − 50)²/√(20 + (L̄' − 50)²)` (18); `S_C = 1 + 0.045C̄'` (19);
///    `S_H = 1 + 0.015C̄'T` (20); `R_T = −sin(2Δθ)·R_C` (21);
///    `ΔE₀₀ = √((ΔL'/S_L)² + (ΔC'/S_C)² + (ΔH'/S_H)² + R_T·(ΔC'/S_C)(ΔH'/S_H))` (22).
///
/// The predicate `|h'₂ − h'₁| > 180°` of (10) and (14) is decided from the exact sign of
/// the angle between the two `(a', b)` vectors, not from the rounded difference of the two
/// `atan2` results: for `h'₂ > h'₁` it holds iff the cross product
/// `a'₁b₂ − b₁a'₂` is negative (and for `h'₂ < h'₁` iff it is positive). That is the same
/// predicate in exact arithmetic, but exactly opposite hues (cross product exactly 0, as in
/// Sharma's pairs 10 and 14) then always take the `≤ 180°` branch as the paper's exact
/// arithmetic does, instead of falling to either side by one ulp of rounding.
///
/// The result is symmetric in its arguments and 0 for identical colours.
pub fn ciede2000(lab1: [f64; 3], lab2: [f64; 3]) -> f64 {
    let [l1, a1, b1] = lab1;
    let [l2, a2, b2] = lab2;

    // Step 1: C'ᵢ, h'ᵢ (Eqs. 2–7).
    let c_mean_ab = 0.5 * (a1.hypot(b1) + a2.hypot(b2));
    let c7 = c_mean_ab.powi(7);
    let g = 0.5 * (1.0 - (c7 / (c7 + POW25_7)).sqrt());
    let a1p = (1.0 + g) * a1;
    let a2p = (1.0 + g) * a2;
    let c1p = a1p.hypot(b1);
    let c2p = a2p.hypot(b2);
    let h1p = hue_deg(b1, a1p);
    let h2p = hue_deg(b2, a2p);

    // |h'₂ − h'₁| > 180°, decided from the sign of the cross product (see the doc comment).
    let cross = a1p * b2 - b1 * a2p;
    let wraps = (h2p > h1p && cross < 0.0) || (h2p < h1p && cross > 0.0);
    let achromatic = c1p * c2p == 0.0;

    // Step 2: ΔL', ΔC', ΔH' (Eqs. 8–11).
    let dl = l2 - l1;
    let dc = c2p - c1p;
    let dh_deg = if achromatic {
        0.0
    } else if !wraps {
        h2p - h1p
    } else if h2p > h1p {
        h2p - h1p - 360.0
    } else {
        h2p - h1p + 360.0
    };
    let dh = 2.0 * (c1p * c2p).sqrt() * (0.5 * dh_deg).to_radians().sin();

    // Step 3: weights and ΔE₀₀ (Eqs. 12–22).
    let l_mean = 0.5 * (l1 + l2);
    let c_mean = 0.5 * (c1p + c2p);
    let h_sum = h1p + h2p;
    let h_mean = if achromatic {
        h_sum
    } else if !wraps {
        0.5 * h_sum
    } else if h_sum < 360.0 {
        0.5 * (h_sum + 360.0)
    } else {
        0.5 * (h_sum - 360.0)
    };
    let cos_deg = |d: f64| d.to_radians().cos();
    let t = 1.0 - 0.17 * cos_deg(h_mean - 30.0)
        + 0.24 * cos_deg(2.0 * h_mean)
        + 0.32 * cos_deg(3.0 * h_mean + 6.0)
        - 0.20 * cos_deg(4.0 * h_mean - 63.0);
    let d_theta = 30.0 * (-((h_mean - 275.0) / 25.0).powi(2)).exp();
    let cm7 = c_mean.powi(7);
    let r_c = 2.0 * (cm7 / (cm7 + POW25_7)).sqrt();
    let l50 = (l_mean - 50.0).powi(2);
    let s_l = 1.0 + 0.015 * l50 / (20.0 + l50).sqrt();
    let s_c = 1.0 + 0.045 * c_mean;
    let s_h = 1.0 + 0.015 * c_mean * t;
    let r_t = -(2.0 * d_theta).to_radians().sin() * r_c;

    let (tl, tc, th) = (dl / s_l, dc / s_c, dh / s_h);
    // The sum is ≥ 0 in exact arithmetic (|R_T| < 2); clamp rounding below zero.
    (tl * tl + tc * tc + th * th + r_t * tc * th)
        .max(0.0)
        .sqrt()
}

/// Mean CIEDE2000 ([`ciede2000`]) over the pixels of two 8-bit sRGB images (3 bytes per
/// pixel, as [`crate::render::output::to_srgb8`] writes), each pixel converted with
/// [`srgb8_to_lab`]: `(1/N)·Σₚ ΔE₀₀(Lab(aₚ), Lab(bₚ))`.
///
/// Errors: different lengths, a length that is not a multiple of 3, or no pixels.
pub fn mean_delta_e2000(a: &[u8], b: &[u8]) -> Result<f64, MetricError> {
    Ok(delta_e2000_stats(a, b)?.mean)
}

/// Mean and root-mean-square of the per-pixel CIEDE2000 between two 8-bit sRGB images.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeltaEStats {
    pub mean: f64,
    /// sqrt((1/N)·Σₚ ΔE₀₀²): squared differences add (bias² + noise²) where means do not, which
    /// is what separating a bias floor from Monte Carlo noise needs.
    pub rms: f64,
}

/// Per-pixel CIEDE2000 statistics over two 8-bit sRGB images (see [`mean_delta_e2000`]).
pub fn delta_e2000_stats(a: &[u8], b: &[u8]) -> Result<DeltaEStats, MetricError> {
    if a.len() != b.len() {
        return Err(MetricError::LengthMismatch {
            test: a.len(),
            reference: b.len(),
        });
    }
    if !a.len().is_multiple_of(3) {
        return Err(MetricError::NotRgb8(a.len()));
    }
    if a.is_empty() {
        return Err(MetricError::Empty);
    }
    // Decode each byte once: the same IEC 61966-2-1 decode as `srgb8_to_lab`.
    let decode: Vec<f64> = (0..=255u8)
        .map(|v| srgb_decode(f64::from(v) / 255.0))
        .collect();
    let white = d65_white();
    let lab = |p: &[u8]| {
        let lin = [
            decode[usize::from(p[0])],
            decode[usize::from(p[1])],
            decode[usize::from(p[2])],
        ];
        xyz_to_lab(linear_srgb_to_xyz(lin), white)
    };
    let (sum, sum2) = a
        .chunks_exact(3)
        .zip(b.chunks_exact(3))
        .map(|(pa, pb)| {
            if pa == pb {
                0.0
            } else {
                ciede2000(lab(pa), lab(pb))
            }
        })
        .fold((0.0, 0.0), |(s, s2), d| (s + d, s2 + d * d));
    let n = (a.len() / 3) as f64;
    Ok(DeltaEStats {
        mean: sum / n,
        rms: (sum2 / n).sqrt(),
    })
}

// ---------------------------------------------------------------------------------------
// Radiometric errors
// ---------------------------------------------------------------------------------------

fn check_sizes(test: usize, reference: usize) -> Result<(), MetricError> {
    if test != reference {
        Err(MetricError::LengthMismatch { test, reference })
    } else if test == 0 {
        Err(MetricError::Empty)
    } else {
        Ok(())
    }
}

/// `rms / mean`, or `rms` itself when the mean is not positive (and finite).
fn normalise(rms: f64, mean: f64) -> f64 {
    if mean > 0.0 && mean.is_finite() {
        rms / mean
    } else {
        rms
    }
}

/// Relative RMSE of a linear RGB image against a reference of the same size:
///
/// `rel_rmse = √( (1/3N)·Σₚ Σₖ (tₚₖ − rₚₖ)² ) / ( (1/3N)·Σₚ Σₖ rₚₖ )`,
///
/// the RMS error over all pixels and channels divided by the reference's *mean* value
/// (one global normaliser rather than a per-pixel `(t − r)/r`, so that dark or black
/// reference pixels do not blow the figure up; it reads as "RMS error as a fraction of the
/// image's mean brightness").
///
/// When the reference mean is not positive (an all-black reference) the **absolute** RMSE
/// is returned instead, which is then 0 exactly when the images agree.
///
/// Errors: different lengths, or empty images.
pub fn rel_rmse(test: &[[f32; 3]], reference: &[[f32; 3]]) -> Result<f64, MetricError> {
    check_sizes(test.len(), reference.len())?;
    let (mut se, mut sum) = (0.0f64, 0.0f64);
    for (t, r) in test.iter().zip(reference) {
        for k in 0..3 {
            let d = f64::from(t[k]) - f64::from(r[k]);
            se += d * d;
            sum += f64::from(r[k]);
        }
    }
    let n = 3.0 * test.len() as f64;
    Ok(normalise((se / n).sqrt(), sum / n))
}

/// RMS error of the polarisation components of a Stokes image, as a fraction of intensity.
/// Pixel element `4k + j` is the Stokes component `S_j` of colour channel `k`
/// (`k = 0, 1, 2` = R, G, B; `j = 0..3`). For `j = 1, 2, 3` (entry `j − 1` of the result):
///
/// `e_j = √( (1/3N)·Σₚ Σₖ (S_j,test − S_j,ref)² ) / ( (1/3N)·Σₚ Σₖ S₀,ref )`,
///
/// the RMS difference over pixels and channels divided by the reference's mean intensity
/// `S₀`, so `e₁ = 0.01` means a 1 % (of mean intensity) error in the linear polarisation
/// `S₁`. As in [`rel_rmse`], a non-positive mean `S₀` gives the absolute RMS errors.
///
/// Errors: different lengths, or empty images.
pub fn stokes_rmse(test: &[[f32; 12]], reference: &[[f32; 12]]) -> Result<[f64; 3], MetricError> {
    check_sizes(test.len(), reference.len())?;
    let mut se = [0.0f64; 3];
    let mut s0_sum = 0.0f64;
    for (t, r) in test.iter().zip(reference) {
        for k in 0..3 {
            s0_sum += f64::from(r[4 * k]);
            for j in 1..4 {
                let d = f64::from(t[4 * k + j]) - f64::from(r[4 * k + j]);
                se[j - 1] += d * d;
            }
        }
    }
    let n = 3.0 * test.len() as f64;
    let mean_s0 = s0_sum / n;
    Ok(se.map(|s| normalise((s / n).sqrt(), mean_s0)))
}

/// Relative RMSE, against the (unknown) truth, of the average of two independent
/// half-sample renders `a` and `b`, estimated from the halves alone.
///
/// Derivation: write `a = T + e_a`, `b = T + e_b` with `T` the truth and `e_a`, `e_b`
/// independent, zero-mean errors of per-pixel variance `σ²` (the half-sample variance; it
/// may differ between pixels, all statements then hold for the mean over pixels of `σ²`).
/// Then
///
/// * `a − b = e_a − e_b` has `E[(a − b)²] = Var e_a + Var e_b = 2σ²`, so
///   `RMS(a − b) ≈ √2·σ`;
/// * the average `m = (a + b)/2 = T + (e_a + e_b)/2` has error variance
///   `(σ² + σ²)/4 = σ²/2`, so `RMS(m − T) = σ/√2 = RMS(a − b)/2`.
///
/// Hence `rel_rmse(m, T) ≈ rel_rmse(a, b)/2`. The normalising mean is taken from `m`, the
/// best available estimate of the truth's mean, which keeps the estimate symmetric in `a`
/// and `b` (normalising by `b`'s mean instead changes it only by the noise in that mean).
/// The RMS of the average of the halves is the RMS of a render with their combined samples.
/// Only the variance is seen: a bias common to both halves (a systematically wrong
/// estimator) does not show up here. When the mean of `m` is not positive, the absolute
/// RMSE estimate `RMS(a − b)/2` is returned, as in [`rel_rmse`].
///
/// Errors: different lengths, or empty images.
pub fn noise_from_halves(a: &[[f32; 3]], b: &[[f32; 3]]) -> Result<f64, MetricError> {
    check_sizes(a.len(), b.len())?;
    let (mut se, mut sum) = (0.0f64, 0.0f64);
    for (pa, pb) in a.iter().zip(b) {
        for k in 0..3 {
            let (x, y) = (f64::from(pa[k]), f64::from(pb[k]));
            se += (x - y) * (x - y);
            sum += 0.5 * (x + y);
        }
    }
    let n = 3.0 * a.len() as f64;
    Ok(normalise(0.5 * (se / n).sqrt(), sum / n))
}

/// The display S-CIELAB assumes: a 96 dpi monitor seen from 60 cm, about 39.5 pixels per degree
/// of visual angle (1 px = 0.0265 cm subtends 0.0253°). Noise per pixel does not depend on the
/// render's resolution, so the error of an image seen 1:1 on such a screen is the error a user
/// of the viewer sees.
pub const DISPLAY_SAMPLES_PER_DEGREE: f64 = 39.5;

/// S-CIELAB's opponent space, Poirson & Wandell (1993), from CIE XYZ: luminance, red–green,
/// blue–yellow (the `xyz2opp` matrix of the reference implementation, Zhang & Wandell 1997).
const XYZ_TO_OPP: [[f64; 3]; 3] = [
    [0.2787336, 0.7218031, -0.1065520],
    [-0.4487736, 0.2898056, 0.0771569],
    [0.0859513, -0.5899859, 0.5011089],
];

/// Spatial filters per opponent channel: (full width at half maximum in degrees, weight) of
/// each Gaussian (Zhang & Wandell 1997, `separableFilters`). The eye resolves chroma far worse
/// than luminance, so chromatic noise is blurred away first.
const OPP_FILTERS: [&[(f64, f64)]; 3] = [
    &[(0.05, 1.00327), (0.225, 0.114416), (7.0, -0.117686)],
    &[(0.0685, 0.616725), (0.826, 0.383275)],
    &[(0.0920, 0.567885), (0.6451, 0.432115)],
];

fn invert3(m: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let c = |r: usize, k: usize| {
        let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
        let (k1, k2) = ((k + 1) % 3, (k + 2) % 3);
        m[r1][k1] * m[r2][k2] - m[r1][k2] * m[r2][k1]
    };
    let det = m[0][0] * c(0, 0) + m[0][1] * c(0, 1) + m[0][2] * c(0, 2);
    std::array::from_fn(|i| std::array::from_fn(|j| c(j, i) / det))
}

fn mat3(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
}

/// One normalised 1-D Gaussian of full width at half maximum `fwhm_px`, truncated at 3σ or at
/// `limit` taps each side.
fn gaussian_taps(fwhm_px: f64, limit: usize) -> Vec<f64> {
    let sigma = (fwhm_px / (2.0 * (2.0 * std::f64::consts::LN_2).sqrt())).max(1e-3);
    let radius = ((3.0 * sigma).ceil() as usize).min(limit);
    let taps: Vec<f64> = (0..=2 * radius)
        .map(|i| {
            let x = i as f64 - radius as f64;
            (-0.5 * x * x / (sigma * sigma)).exp()
        })
        .collect();
    let sum: f64 = taps.iter().sum();
    taps.into_iter().map(|t| t / sum).collect()
}

/// Separable convolution with clamped edges.
fn blur(plane: &[f64], width: usize, height: usize, taps: &[f64]) -> Vec<f64> {
    let r = (taps.len() / 2) as isize;
    let at = |i: isize, n: usize| i.clamp(0, n as isize - 1) as usize;
    let mut tmp = vec![0.0; plane.len()];
    for y in 0..height {
        for x in 0..width {
            tmp[y * width + x] = taps
                .iter()
                .enumerate()
                .map(|(k, t)| t * plane[y * width + at(x as isize + k as isize - r, width)])
                .sum();
        }
    }
    let mut out = vec![0.0; plane.len()];
    for y in 0..height {
        for x in 0..width {
            out[y * width + x] = taps
                .iter()
                .enumerate()
                .map(|(k, t)| t * tmp[at(y as isize + k as isize - r, height) * width + x])
                .sum();
        }
    }
    out
}

/// S-CIELAB's spatial stage: a linear-RGB image to the opponent space, each channel filtered
/// with its sum of Gaussians scaled to `samples_per_degree`, back to XYZ.
fn scielab_filter(
    rgb: &[[f64; 3]],
    width: usize,
    height: usize,
    samples_per_degree: f64,
) -> Vec<[f64; 3]> {
    let opp_to_xyz = invert3(XYZ_TO_OPP);
    let opp: Vec<[f64; 3]> = rgb
        .iter()
        .map(|p| mat3(&XYZ_TO_OPP, linear_srgb_to_xyz(*p)))
        .collect();
    let limit = width.max(height);
    let mut out = vec![[0.0; 3]; opp.len()];
    for (c, filters) in OPP_FILTERS.iter().enumerate() {
        let plane: Vec<f64> = opp.iter().map(|o| o[c]).collect();
        // The weights of each channel sum to 1: the filter keeps the mean colour.
        let wsum: f64 = filters.iter().map(|f| f.1).sum();
        for &(fwhm_deg, w) in filters.iter() {
            let taps = gaussian_taps(fwhm_deg * samples_per_degree, limit);
            for (o, v) in out.iter_mut().zip(blur(&plane, width, height, &taps)) {
                o[c] += w / wsum * v;
            }
        }
    }
    out.into_iter().map(|o| mat3(&opp_to_xyz, o)).collect()
}

/// S-CIELAB (Zhang & Wandell, "A spatial extension of CIELAB for digital color-image
/// reproduction", J. SID 5(1):61, 1997): each image is taken to the opponent space, each channel
/// filtered with its sum of Gaussians (scaled to `samples_per_degree`), taken back to XYZ and
/// to CIELAB, and CIEDE2000 is taken per pixel. It compares images as the eye sees them at that
/// viewing distance: Monte Carlo noise finer than the eye resolves (above all chromatic noise)
/// counts for what it is worth to a viewer, bias for all of it.
pub fn scielab_delta_e2000(
    a: &[u8],
    b: &[u8],
    width: usize,
    height: usize,
    samples_per_degree: f64,
) -> Result<DeltaEStats, MetricError> {
    if a.len() != b.len() {
        return Err(MetricError::LengthMismatch {
            test: a.len(),
            reference: b.len(),
        });
    }
    if a.is_empty() {
        return Err(MetricError::Empty);
    }
    if a.len() != 3 * width * height {
        return Err(MetricError::NotRgb8(a.len()));
    }
    let decode: Vec<f64> = (0..=255u8)
        .map(|v| srgb_decode(f64::from(v) / 255.0))
        .collect();
    let filtered = |img: &[u8]| {
        let rgb: Vec<[f64; 3]> = img
            .chunks_exact(3)
            .map(|p| [0, 1, 2].map(|k| decode[usize::from(p[k])]))
            .collect();
        scielab_filter(&rgb, width, height, samples_per_degree)
    };
    let (fa, fb) = (filtered(a), filtered(b));
    let white = d65_white();
    let (sum, sum2) = fa
        .iter()
        .zip(&fb)
        .map(|(x, y)| ciede2000(xyz_to_lab(*x, white), xyz_to_lab(*y, white)))
        .fold((0.0, 0.0), |(s, s2), d| (s + d, s2 + d * d));
    let n = (width * height) as f64;
    Ok(DeltaEStats {
        mean: sum / n,
        rms: (sum2 / n).sqrt(),
    })
}

/// Colour differences to one reference image, linearised at the reference: the quadratic form
/// q(d) = lim_{s→0} [ΔE₀₀(Lab(X), Lab(X + s·dX)) / s]², with X the reference's S-CIELAB-filtered
/// colour and dX the filtered difference of the *displayed* images to first order (a channel
/// the display clips at the reference contributes nothing).
///
/// Why: Monte Carlo images are noisy, and to split an error into bias and noise the metric's
/// squares must add, E q(T − R) = q(bias) + E q(noise_T) + E q(noise_R), which holds exactly for
/// a quadratic form and not for ΔE itself (curved in Lab, and the display clips fireflies). Near
/// the differences that matter (ΔE ≈ 1, what CIEDE2000 was fitted to) the two agree.
pub struct DeltaEField {
    width: usize,
    height: usize,
    samples_per_degree: f64,
    scale: f64,
    /// Display-slope mask per pixel and channel: 1 where the reference is not clipped.
    slope: Vec<[f64; 3]>,
    /// The reference's filtered XYZ and its Lab.
    xyz: Vec<[f64; 3]>,
    lab: Vec<[f64; 3]>,
}

impl DeltaEField {
    /// `reference`: linear RGB, shown at `2^exposure_ev`, as the eye sees it at
    /// `samples_per_degree` ([`DISPLAY_SAMPLES_PER_DEGREE`]).
    pub fn new(
        reference: &[[f32; 3]],
        width: usize,
        height: usize,
        samples_per_degree: f64,
        exposure_ev: f64,
    ) -> Result<Self, MetricError> {
        if reference.is_empty() {
            return Err(MetricError::Empty);
        }
        if reference.len() != width * height {
            return Err(MetricError::LengthMismatch {
                test: reference.len(),
                reference: width * height,
            });
        }
        let scale = 2f64.powf(exposure_ev);
        let shown: Vec<[f64; 3]> = reference
            .iter()
            .map(|p| p.map(|c| (f64::from(c) * scale).clamp(0.0, 1.0)))
            .collect();
        let slope = reference
            .iter()
            .map(|p| p.map(|c| if f64::from(c) * scale < 1.0 { 1.0 } else { 0.0 }))
            .collect();
        let mut field = Self {
            width,
            height,
            samples_per_degree,
            scale,
            slope,
            xyz: Vec::new(),
            lab: Vec::new(),
        };
        field.xyz = field.filter(&shown);
        let white = d65_white();
        field.lab = field.xyz.iter().map(|x| xyz_to_lab(*x, white)).collect();
        Ok(field)
    }

    fn filter(&self, rgb: &[[f64; 3]]) -> Vec<[f64; 3]> {
        scielab_filter(rgb, self.width, self.height, self.samples_per_degree)
    }

    /// Mean over pixels of q(a − b): the mean square linearised ΔE2000 between two linear
    /// images (a test and the reference, or two independent halves).
    pub fn mean_square(&self, a: &[[f32; 3]], b: &[[f32; 3]]) -> Result<f64, MetricError> {
        let q = self.per_pixel(a, b)?;
        Ok(q.iter().sum::<f64>() / q.len() as f64)
    }

    /// q(a − b) at each pixel: where in the image the mean square comes from.
    pub fn per_pixel(&self, a: &[[f32; 3]], b: &[[f32; 3]]) -> Result<Vec<f64>, MetricError> {
        if a.len() != b.len() || a.len() != self.xyz.len() {
            return Err(MetricError::LengthMismatch {
                test: a.len(),
                reference: self.xyz.len(),
            });
        }
        let diff: Vec<[f64; 3]> = a
            .iter()
            .zip(b)
            .zip(&self.slope)
            .map(|((x, y), m)| {
                std::array::from_fn(|k| m[k] * self.scale * (f64::from(x[k]) - f64::from(y[k])))
            })
            .collect();
        let d_xyz = self.filter(&diff);
        let white = d65_white();
        // A small step keeps ΔE00 in its quadratic regime; relative to white (Y = 1).
        const S: f64 = 1e-5;
        Ok(self
            .xyz
            .iter()
            .zip(&self.lab)
            .zip(&d_xyz)
            .map(|((x, lab), d)| {
                let moved = std::array::from_fn(|k| x[k] + S * d[k]);
                let de = ciede2000(*lab, xyz_to_lab(moved, white)) / S;
                de * de
            })
            .collect())
    }
}

#[cfg(test)]
mod tests;

/// Side of the blocks of [`block_errors`], pixels.
pub const BLOCK: u32 = 4;

/// Mean luminance (Rec. 709 weights of linear sRGB) of each `BLOCK`×`BLOCK` block of a
/// `width`-pixel-wide image, row by row (a partial block at the right or bottom edge is left
/// out).
fn block_luminance(image: &[[f32; 3]], width: usize) -> Vec<f64> {
    let y = |p: &[f32; 3]| {
        0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2])
    };
    let (w, h, b) = (width, image.len() / width, BLOCK as usize);
    let mut out = Vec::with_capacity((w / b) * (h / b));
    for by in 0..h / b {
        for bx in 0..w / b {
            let sum: f64 = (by * b..(by + 1) * b)
                .flat_map(|yy| (bx * b..(bx + 1) * b).map(move |xx| yy * w + xx))
                .map(|i| y(&image[i]))
                .sum();
            out.push(sum / (b * b) as f64);
        }
    }
    out
}

fn check_blocks(a: &[[f32; 3]], b: &[[f32; 3]], width: u32) -> Result<(), MetricError> {
    if a.len() != b.len() || width == 0 || !a.len().is_multiple_of(width as usize) {
        return Err(MetricError::LengthMismatch {
            test: a.len(),
            reference: b.len(),
        });
    }
    Ok(())
}

/// What a viewer sees of a difference that the image-wide error averages away: per
/// `BLOCK`×`BLOCK` block, |T − R| / max(R, 5 % of the reference image's mean luminance), so
/// that black blocks do not divide by zero; sorted, ascending. A difference of a few per cent
/// over a facet is visible: the Weber fraction of luminance is about 1–2 % (Wyszecki & Stiles,
/// *Color Science* 2nd ed., §7.10).
pub fn block_errors(
    test: &[[f32; 3]],
    reference: &[[f32; 3]],
    width: u32,
) -> Result<Vec<f64>, MetricError> {
    check_blocks(test, reference, width)?;
    let (t, r) = (
        block_luminance(test, width as usize),
        block_luminance(reference, width as usize),
    );
    let floor = 0.05 * r.iter().sum::<f64>() / r.len().max(1) as f64;
    let mut out: Vec<f64> = t
        .iter()
        .zip(&r)
        .map(|(t, r)| (t - r).abs() / r.max(floor).max(f64::MIN_POSITIVE))
        .collect();
    out.sort_by(f64::total_cmp);
    Ok(out)
}

/// [`block_errors`] with the noise taken out, from two independent halves of each image: per
/// block, d = ½(d_A + d_B) with d_X = T_X − R_X, whose noise is estimated by ¼(d_A − d_B)²,
/// and the bias √max(0, d² − ¼(d_A − d_B)²) (squared errors add; the halves' difference
/// carries exactly the noise of their mean, correlations between T and R included, so where
/// both follow the same paths the noise cancels). Relative as in [`block_errors`].
pub fn block_bias(
    test: [&[[f32; 3]]; 2],
    reference: [&[[f32; 3]]; 2],
    width: u32,
) -> Result<Vec<f64>, MetricError> {
    for (t, r) in test.iter().zip(&reference) {
        check_blocks(t, r, width)?;
    }
    check_blocks(test[0], test[1], width)?;
    let w = width as usize;
    let [ta, tb, ra, rb] =
        [test[0], test[1], reference[0], reference[1]].map(|i| block_luminance(i, w));
    let r: Vec<f64> = ra.iter().zip(&rb).map(|(a, b)| 0.5 * (a + b)).collect();
    let floor = 0.05 * r.iter().sum::<f64>() / r.len().max(1) as f64;
    let mut out: Vec<f64> = (0..r.len())
        .map(|i| {
            let (da, db) = (ta[i] - ra[i], tb[i] - rb[i]);
            let d = 0.5 * (da + db);
            let bias = (d * d - 0.25 * (da - db).powi(2)).max(0.0).sqrt();
            bias / r[i].max(floor).max(f64::MIN_POSITIVE)
        })
        .collect();
    out.sort_by(f64::total_cmp);
    Ok(out)
}

/// The `q`-quantile (0…1) of sorted values (nearest rank); 0 for none.
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let i = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len()) - 1;
    sorted[i]
}
