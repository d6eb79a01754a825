//! Hero-wavelength spectral sampling and the spectral → XYZ Monte-Carlo estimator.
//!
//! Sources:
//! - A. Wilkie, S. Nawaz, M. Droske, A. Weidlich, J. Hanika, "Hero Wavelength Spectral
//!   Sampling", Computer Graphics Forum 33(4) (EGSR 2014): one uniformly sampled *hero*
//!   wavelength plus C − 1 companions rotated by multiples of (λ_max − λ_min)/C.
//! - pbrt-v4 (M. Pharr, W. Jakob, G. Humphreys), `src/pbrt/util/spectrum.h`:
//!   `SampledWavelengths::SampleUniform`, `TerminateSecondary`, `SecondaryTerminated`, and
//!   `src/pbrt/util/spectrum.cpp`: `SampledSpectrum::ToXYZ`. This module follows them
//!   line by line (with `f64`, and `NSpectrumSamples` = [`N_LAMBDA`] = 4, 360–830 nm).
//! - docs/physics.md §7 (u = 0.3, C = 4 → 501.0, 618.5, 736.0, 383.5 nm).
//!
//! # Normalisation convention
//!
//! Radiance is spectral (per nm). [`to_xyz`] estimates
//!
//! ```text
//! XYZ = ∫ L(λ) [x̄, ȳ, z̄](λ) dλ / CIE_Y_INTEGRAL,      CIE_Y_INTEGRAL = Σ ȳ (1 nm) = 106.857
//! ```
//!
//! (pbrt-v4's convention). Hence:
//! - a spectrally constant radiance `L ≡ 1` (equal-energy white, CIE illuminant E) has
//!   **Y = 1**, xy = (1/3, 1/3), and linear sRGB ≈ (1.205, 0.948, 0.909), *not* (1, 1, 1),
//!   because sRGB's white is D65;
//! - **the renderer's lights emit D65-shaped spectra**: an RGB light of colour (1, 1, 1) (and
//!   intensity 1) becomes [`illuminant_d65_normalized`] = `D65(λ)·D65_NORMALIZATION`, scaled
//!   so that its Y is exactly 1 under the estimator above. A white (reflectance 1) surface lit
//!   by it therefore gives **Y = 1** and **linear sRGB ≈ (1, 1, 1)** (to ~1·10⁻⁴, the
//!   precision of the IEC matrix). A coloured RGB light `s·(r, g, b)` (components in [0, 1],
//!   intensity `s`) can be made spectral as `s · illuminant_d65_normalized(λ) ·`
//!   [`crate::spectrum::rgb_basis::rgb_reflectance_to_spectrum`]`((r, g, b), λ)`, whose linear sRGB is
//!   `s·(r, g, b)` (the basis is fitted for exactly this).

use crate::spectrum::colour::{CIE_Y_INTEGRAL, D65_Y_SUM, cmf, d65};

/// Number of wavelengths carried by a path (pbrt-v4 `NSpectrumSamples`).
pub const N_LAMBDA: usize = 4;
/// Lower end of the sampled range in nm (pbrt-v4 `Lambda_min`; the CMF table starts here).
pub const LAMBDA_MIN: f64 = 360.0;
/// Upper end of the sampled range in nm (pbrt-v4 `Lambda_max`; the CMF table ends here).
pub const LAMBDA_MAX: f64 = 830.0;

/// Scale turning the table D65 (100 at 560 nm) into the renderer's white light of Y = 1:
/// `CIE_Y_INTEGRAL / Σ_{1 nm} D65·ȳ` (≈ 0.010 0);
/// see the [module documentation](self#normalisation-convention).
pub const D65_NORMALIZATION: f64 = CIE_Y_INTEGRAL / D65_Y_SUM;

/// The renderer's white light: D65 scaled so that [`to_xyz`] of it (and of its product with a
/// reflectance 1) has Y = 1 and linear sRGB ≈ (1, 1, 1). Zero outside 300–830 nm.
pub fn illuminant_d65_normalized(lambda_nm: f64) -> f64 {
    d65(lambda_nm) * D65_NORMALIZATION
}

/// The wavelengths carried by one path and their sampling densities (1/nm).
///
/// `lambda[0]` is the hero wavelength. A `pdf` of 0 marks a terminated companion, whose
/// radiance is ignored by [`to_xyz`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wavelengths {
    /// Wavelengths in nm; `lambda[0]` is the hero.
    pub lambda: [f64; N_LAMBDA],
    /// Probability densities (1/nm) with which each wavelength was sampled.
    pub pdf: [f64; N_LAMBDA],
}

/// Hero-wavelength sampling, as pbrt-v4 `SampledWavelengths::SampleUniform(u, lambda_min,
/// lambda_max)`: the hero is `lerp(u, lambda_min, lambda_max)`, companion `i` is the previous
/// one plus `(lambda_max − lambda_min)/N_LAMBDA`, wrapped back into the range when it exceeds
/// `lambda_max`; every pdf is `1/(lambda_max − lambda_min)`. Each wavelength is marginally
/// uniform on the range.
///
/// `u` is one sample dimension in [0, 1) (from a stratified or low-discrepancy sequence if
/// wanted: the companions are a deterministic function of it). Values outside [0, 1] are
/// clamped, so `u = 1` gives `lambda_max`. Use [`LAMBDA_MIN`], [`LAMBDA_MAX`] for the visible
/// range (CMFs are zero outside it).
pub fn sample_uniform(u: f64, lambda_min: f64, lambda_max: f64) -> Wavelengths {
    let u = u.clamp(0.0, 1.0);
    let mut lambda = [0.0; N_LAMBDA];
    lambda[0] = (1.0 - u) * lambda_min + u * lambda_max;
    let delta = (lambda_max - lambda_min) / N_LAMBDA as f64;
    for i in 1..N_LAMBDA {
        lambda[i] = lambda[i - 1] + delta;
        if lambda[i] > lambda_max {
            lambda[i] = lambda_min + (lambda[i] - lambda_max);
        }
    }
    Wavelengths {
        lambda,
        pdf: [1.0 / (lambda_max - lambda_min); N_LAMBDA],
    }
}

/// Density of [`sample_visible_wavelength`] on 360–830 nm (0 outside): a fit to the
/// luminance-weighted visible response, p(λ) = 0.0039398042 / cosh²(0.0072 (λ − 538)), after
/// Radziszewski, Boryczko & Alda, "An improved technique for full spectral rendering",
/// J. WSCG 17 (2009), in the form of pbrt-v4 `VisibleWavelengthsPDF` (Pharr, Jakob &
/// Humphreys, *Physically Based Rendering*, 4th ed., §4.6.5).
pub fn visible_wavelength_pdf(lambda: f64) -> f64 {
    if !(360.0..=830.0).contains(&lambda) {
        return 0.0;
    }
    let c = (0.0072 * (lambda - 538.0)).cosh();
    0.0039398042 / (c * c)
}

/// The inverse of the cumulative [`visible_wavelength_pdf`]: λ = 538 − 138.888889 ·
/// atanh(0.85691062 − 1.82750197 u) (pbrt-v4 `SampleVisibleWavelengths`, §4.6.5).
pub fn sample_visible_wavelength(u: f64) -> f64 {
    sample_visible_with_pdf(u).0
}

/// [`sample_visible_wavelength`] and its density, without a `cosh`: with x = 0.85691062 −
/// 1.82750197 u and λ − 538 = −138.888889 atanh x, the density of the map is the inverse of
/// dλ/du = 138.888889 · 1.82750197 / (1 − x²), i.e. p = (1 − x²) / 253.8197…, which is
/// [`visible_wavelength_pdf`] since 0.0072 · 138.888889 = 1 (to 10⁻⁹) makes cosh² = 1/(1 − x²)
/// (the two agree to 3·10⁻⁸, tested; this one is the exact density of the map).
///
/// atanh x is taken as ½ ln((1 + x)/(1 − x)): glibc's `log1p`, behind `f64::atanh`, was 9 %
/// of a spectral path's time on the floor (four calls per path), `ln` costs half of it, and
/// for |x| ≤ 0.97 the two agree to 10⁻¹² nm in λ (tested), far below any table's step.
fn sample_visible_with_pdf(u: f64) -> (f64, f64) {
    const SCALE: f64 = 138.888889;
    const SLOPE: f64 = 1.82750197;
    let x = 0.85691062 - SLOPE * u.clamp(0.0, 1.0);
    let atanh = 0.5 * ((1.0 + x) / (1.0 - x)).ln();
    (538.0 - SCALE * atanh, (1.0 - x * x) / (SCALE * SLOPE))
}

/// Hero-wavelength sampling with the visible-response density (pbrt-v4
/// `SampledWavelengths::SampleVisible`): wavelength i comes from u + i/N (wrapped into
/// [0, 1)) through [`sample_visible_wavelength`], with its own pdf. Against
/// [`sample_uniform`] it spends few samples where the colour-matching functions are nearly
/// zero (below 400 and above 700 nm), which is where uniform sampling's colour noise comes
/// from.
pub fn sample_visible(u: f64) -> Wavelengths {
    let u = u.clamp(0.0, 1.0);
    let mut lambda = [0.0; N_LAMBDA];
    let mut pdf = [0.0; N_LAMBDA];
    for i in 0..N_LAMBDA {
        let mut up = u + i as f64 / N_LAMBDA as f64;
        if up > 1.0 {
            up -= 1.0;
        }
        (lambda[i], pdf[i]) = sample_visible_with_pdf(up);
    }
    Wavelengths { lambda, pdf }
}

impl Wavelengths {
    /// [`sample_uniform`] over the visible range [`LAMBDA_MIN`]–[`LAMBDA_MAX`].
    pub fn sample_visible_uniform(u: f64) -> Self {
        sample_uniform(u, LAMBDA_MIN, LAMBDA_MAX)
    }

    /// Keep only the hero wavelength (call when the wavelengths' paths diverge, e.g. at a
    /// dispersive refraction), exactly as pbrt-v4 `SampledWavelengths::TerminateSecondary`:
    /// if not already terminated, the companions' pdfs are set to 0 and the hero's pdf is
    /// divided by `N_LAMBDA`. The division keeps [`to_xyz`] unbiased: the estimator still
    /// averages over `N_LAMBDA` slots, so the single surviving term must be weighted `N_LAMBDA`
    /// times more (it is a one-sample estimator with the hero's uniform density, divided by
    /// `N_LAMBDA` in the average). Idempotent.
    pub fn terminate_secondary(&mut self) {
        if self.secondary_terminated() {
            return;
        }
        for p in &mut self.pdf[1..] {
            *p = 0.0;
        }
        self.pdf[0] /= N_LAMBDA as f64;
    }

    /// True when every companion's pdf is 0 (pbrt-v4 `SecondaryTerminated`).
    pub fn secondary_terminated(&self) -> bool {
        self.pdf[1..].iter().all(|&p| p == 0.0)
    }
}

/// Monte-Carlo estimate of XYZ from the radiance carried at the path's wavelengths, as
/// pbrt-v4 `SampledSpectrum::ToXYZ`:
/// `XYZ = (1/N_LAMBDA) Σ_i cmf(λ_i)·L_i / pdf_i / CIE_Y_INTEGRAL`, with a term whose pdf is 0
/// counting as 0 (pbrt's `SafeDiv`).
///
/// Unbiased for `∫ L(λ) cmf(λ) dλ / CIE_Y_INTEGRAL` over the sampled range, before and after
/// [`Wavelengths::terminate_secondary`]. See the
/// [normalisation convention](self#normalisation-convention).
pub fn to_xyz(radiance: [f64; N_LAMBDA], wavelengths: &Wavelengths) -> [f64; 3] {
    let mut xyz = [0.0; 3];
    for ((&l, &p), &r) in wavelengths
        .lambda
        .iter()
        .zip(&wavelengths.pdf)
        .zip(&radiance)
    {
        if p == 0.0 {
            continue;
        }
        let c = cmf(l);
        let w = r / p;
        xyz[0] += c[0] * w;
        xyz[1] += c[1] * w;
        xyz[2] += c[2] * w;
    }
    xyz.map(|v| v / (N_LAMBDA as f64 * CIE_Y_INTEGRAL))
}

/// Evaluates a spectrum at the path's wavelengths.
pub fn sample_spectrum(f: impl Fn(f64) -> f64, wavelengths: &Wavelengths) -> [f64; N_LAMBDA] {
    wavelengths.lambda.map(f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectrum::colour::{integrate_xyz, xyz_to_linear_srgb, xyz_to_xy};

    /// SplitMix64 (Steele, Lea, Flood, OOPSLA 2014), enough for tests.
    struct SplitMix64(u64);
    impl SplitMix64 {
        fn next_u64(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        }
        /// Uniform in [0, 1) with 53 random bits.
        fn next_f64(&mut self) -> f64 {
            (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
        }
    }

    #[test]
    fn hero_wavelengths_physics_md() {
        let wl = sample_uniform(0.3, 360.0, 830.0);
        let expect = [501.0, 618.5, 736.0, 383.5];
        for (l, e) in wl.lambda.iter().zip(expect) {
            assert!((l - e).abs() < 1e-9, "{:?}", wl.lambda);
        }
        assert_eq!(wl.pdf, [1.0 / 470.0; N_LAMBDA]);
        assert_eq!(Wavelengths::sample_visible_uniform(0.3), wl);
        assert!(!wl.secondary_terminated());
    }

    #[test]
    fn hero_wavelengths_edges() {
        let wl = sample_uniform(0.0, 360.0, 830.0);
        assert_eq!(wl.lambda, [360.0, 477.5, 595.0, 712.5]);
        let wl = sample_uniform(1.0, 360.0, 830.0);
        assert_eq!(wl.lambda, [830.0, 477.5, 595.0, 712.5]);
        assert_eq!(sample_uniform(1.5, 360.0, 830.0), wl);
        let wl = sample_uniform(0.999_999, 360.0, 830.0);
        for l in wl.lambda {
            assert!((360.0..=830.0).contains(&l), "{l}");
        }
    }

    #[test]
    fn terminate_secondary_as_pbrt() {
        let mut wl = sample_uniform(0.3, 360.0, 830.0);
        let lambda = wl.lambda;
        wl.terminate_secondary();
        assert_eq!(wl.lambda, lambda);
        assert_eq!(wl.pdf, [1.0 / 470.0 / 4.0, 0.0, 0.0, 0.0]);
        assert!(wl.secondary_terminated());
        wl.terminate_secondary(); // idempotent
        assert_eq!(wl.pdf, [1.0 / 470.0 / 4.0, 0.0, 0.0, 0.0]);
        // companions' radiance is ignored afterwards
        let a = to_xyz([1.0, 5.0, 7.0, 9.0], &wl);
        let b = to_xyz([1.0, 0.0, 0.0, 0.0], &wl);
        assert_eq!(a, b);
    }

    #[test]
    fn d65_normalized_white_is_y1_and_srgb_white() {
        let xyz = integrate_xyz(illuminant_d65_normalized);
        assert!((xyz[1] - 1.0).abs() < 1e-12, "{xyz:?}");
        let rgb = xyz_to_linear_srgb(xyz);
        for c in rgb {
            assert!((c - 1.0).abs() < 1e-3, "{rgb:?}");
        }
        assert!(
            (D65_NORMALIZATION - 0.01).abs() < 2e-4,
            "{D65_NORMALIZATION}"
        );
        // equal-energy white: Y = 1, xy = (1/3, 1/3), not sRGB white
        let e = integrate_xyz(|_| 1.0);
        assert!((e[1] - 1.0).abs() < 1e-12);
        let xy = xyz_to_xy(e);
        assert!((xy[0] - 1.0 / 3.0).abs() < 1e-4 && (xy[1] - 1.0 / 3.0).abs() < 1e-4);
        let rgb = xyz_to_linear_srgb(e);
        assert!(
            (rgb[0] - 1.205).abs() < 2e-3 && (rgb[2] - 0.909).abs() < 2e-3,
            "{rgb:?}"
        );
    }

    #[test]
    fn to_xyz_is_linear_in_radiance() {
        let wl = sample_uniform(0.3, 360.0, 830.0);
        let a = to_xyz([1.0; 4], &wl);
        let b = to_xyz([2.0; 4], &wl);
        for k in 0..3 {
            assert!((2.0 * a[k] - b[k]).abs() < 1e-15);
        }
    }

    /// Mean and standard error of the estimator over `n` independent hero samples.
    fn mc_xyz(
        n: usize,
        seed: u64,
        terminate: bool,
        f: impl Fn(f64) -> f64,
    ) -> ([f64; 3], [f64; 3]) {
        mc_xyz_with(n, seed, terminate, f, Wavelengths::sample_visible_uniform)
    }

    fn mc_xyz_with(
        n: usize,
        seed: u64,
        terminate: bool,
        f: impl Fn(f64) -> f64,
        sample: impl Fn(f64) -> Wavelengths,
    ) -> ([f64; 3], [f64; 3]) {
        let mut rng = SplitMix64(seed);
        let (mut s, mut s2) = ([0.0; 3], [0.0; 3]);
        for _ in 0..n {
            let mut wl = sample(rng.next_f64());
            if terminate {
                wl.terminate_secondary();
            }
            let xyz = to_xyz(sample_spectrum(&f, &wl), &wl);
            for k in 0..3 {
                s[k] += xyz[k];
                s2[k] += xyz[k] * xyz[k];
            }
        }
        let nf = n as f64;
        let mean = s.map(|v| v / nf);
        let mut se = [0.0; 3];
        for k in 0..3 {
            let var = (s2[k] / nf - mean[k] * mean[k]) * nf / (nf - 1.0);
            se[k] = (var / nf).sqrt();
        }
        (mean, se)
    }

    /// A smooth test spectrum with structure: D65-normalised light through an
    /// interference filter, plus a ramp.
    fn test_spectrum(l: f64) -> f64 {
        illuminant_d65_normalized(l)
            * ((std::f64::consts::PI * 550.0 / l).sin().powi(2) + 0.3 * (l - 360.0) / 470.0)
    }

    #[test]
    fn hero_estimator_is_unbiased() {
        // 200 000 hero samples (fixed seed); the 1 nm quadrature equals the exact integral
        // of the piecewise-linear CMF times this smooth spectrum to ~1e-6, far below 4σ.
        let reference = integrate_xyz(test_spectrum);
        for terminate in [false, true] {
            let (mean, se) = mc_xyz(200_000, 0x5eed_0001, terminate, test_spectrum);
            for k in 0..3 {
                assert!(se[k] > 0.0 && se[k] < 0.02 * reference[k].abs().max(1e-3));
                assert!(
                    (mean[k] - reference[k]).abs() < 4.0 * se[k],
                    "terminate={terminate} k={k}: {} vs {} (4σ = {})",
                    mean[k],
                    reference[k],
                    4.0 * se[k]
                );
            }
        }
    }

    #[test]
    fn visible_density_is_normalised_and_inverted_by_its_sampler() {
        // Midpoint rule at 0.01 nm over 360–830 nm.
        let n = 47_000;
        let h = 470.0 / n as f64;
        let mut cdf = 0.0;
        let mut at = Vec::new();
        for i in 0..n {
            let l = 360.0 + (i as f64 + 0.5) * h;
            cdf += visible_wavelength_pdf(l) * h;
            if i % 4700 == 4699 {
                at.push((360.0 + (i + 1) as f64 * h, cdf));
            }
        }
        // pbrt's constants normalise the density to 1 on the range within 2e-4.
        assert!((cdf - 1.0).abs() < 2e-4, "∫p = {cdf}");
        for (l, c) in at {
            let back = sample_visible_wavelength(c);
            assert!((back - l).abs() < 0.05, "F⁻¹(F({l})) = {back}");
        }
        assert_eq!(visible_wavelength_pdf(359.0), 0.0);
        // Inside the range (the ends map to 360 and 830 nm only to 10⁻⁵ nm).
        for k in 1..1000 {
            let u = k as f64 / 1000.0;
            let (l, p) = sample_visible_with_pdf(u);
            let fit = visible_wavelength_pdf(l);
            assert!((p / fit - 1.0).abs() < 3e-8, "λ = {l}: {p} vs {fit}");
            let exact = 538.0 - 138.888889 * (0.85691062 - 1.82750197 * u).atanh();
            assert!((l - exact).abs() < 1e-12, "λ = {l} vs {exact}");
        }
        assert!((sample_visible_wavelength(0.0) - 360.0).abs() < 0.5);
        assert!((sample_visible_wavelength(1.0) - 830.0).abs() < 0.5);
    }

    #[test]
    fn visible_sampling_is_unbiased_and_quieter_than_uniform() {
        let reference = integrate_xyz(test_spectrum);
        for terminate in [false, true] {
            let (mean, se) = mc_xyz_with(200_000, 0x5eed_0003, terminate, test_spectrum, |u| {
                sample_visible(u)
            });
            let (_, se_uniform) = mc_xyz(200_000, 0x5eed_0003, terminate, test_spectrum);
            for k in 0..3 {
                assert!(
                    (mean[k] - reference[k]).abs() < 4.0 * se[k],
                    "terminate={terminate} k={k}: {} vs {} (4σ = {})",
                    mean[k],
                    reference[k],
                    4.0 * se[k]
                );
                // Measured 0.59–0.89 on this spectrum (the luminance Y lowest).
                let limit = if k == 1 { 0.8 } else { 0.95 };
                assert!(
                    se[k] < limit * se_uniform[k],
                    "terminate={terminate} k={k}: σ {} against uniform {}",
                    se[k],
                    se_uniform[k]
                );
            }
        }
    }

    #[test]
    fn hero_estimator_detects_a_wrong_pdf() {
        // Guard against a too-weak unbiasedness test: forgetting the /N_LAMBDA in
        // terminate_secondary would be off by a factor 4, i.e. hundreds of σ.
        let reference = integrate_xyz(test_spectrum);
        let (mean, se) = mc_xyz(200_000, 0x5eed_0002, true, test_spectrum);
        let wrong = mean[1] / 4.0;
        assert!((wrong - reference[1]).abs() > 100.0 * se[1]);
    }
}
