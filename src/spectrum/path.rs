//! One path's wavelengths with everything a spectral path asks of them, evaluated once.
//!
//! A spectral path turns RGB inputs into spectra (the dome and softboxes it reaches, the floor's
//! albedo, a stone's absorption) and its result into linear sRGB. Each of those evaluates the
//! RGB basis, D65 or the colour-matching functions at the same four wavelengths; evaluated by
//! each conversion, they were a quarter of the Mitsuba comparison's spectral render (12 % in
//! `rgb_basis` and 12 % in `to_xyz`, docs/performance.md).
//! [`PathSpectrum`] evaluates them once per path. The conversions give the values of
//! [`rgb_reflectance_to_spectrum`](super::rgb_reflectance_to_spectrum),
//! [`rgb_absorption_to_spectrum`](super::rgb_absorption_to_spectrum) and
//! `xyz_to_linear_srgb(to_xyz(..))` (the last to rounding, as the 3×3 matrix is applied per
//! wavelength instead of after the sum; tested).
//!
//! It also chooses the wavelengths: [`wavelength_sample`] takes the wavelength coordinate of
//! a pixel's scrambled quasi-random sequence ([`crate::sampling::sobol_owen`]), so each sample
//! is still uniform (unbiased) while the samples of one pixel spread over the spectrum
//! instead of clumping: the colour noise of a spectral render falls faster than 1/√N.

use super::colour::{CIE_Y_INTEGRAL, cmf_linear_srgb_and_white};
use super::rgb_basis::{rgb_basis, unit_component};
use super::sampling::{N_LAMBDA, Wavelengths, sample_visible};

/// The wavelength sample `u` ∈ [0, 1) for a pixel sample whose stratified value is `within` and
/// whose per-sample random number is `r` (both uniform in [0, 1)).
///
/// [`sample_visible`] spaces the four wavelengths a quarter of the unit interval apart, so the
/// set depends only on `u` modulo ¼ and the quarter picks which of them is the hero. The
/// position within the quarter is the stratified value; the quarter comes from `r`, so the hero
/// (which alone survives a dispersive refraction) is still drawn uniformly. Each `u` is
/// exactly uniform on [0, 1) when `within` and `r` are.
pub fn wavelength_sample(within: f64, r: f64) -> f64 {
    // Truncation through u32 is the floor clamped below at 0 (NaN gives 0), without the libm
    // call `f64::floor` is on the x86-64 baseline.
    let quarter = ((r * N_LAMBDA as f64) as u32).min(N_LAMBDA as u32 - 1) as f64;
    ((quarter + within) / N_LAMBDA as f64).min(1.0 - f64::EPSILON)
}

/// An RGB emitter (a softbox) prepared once for [`PathSpectrum::emission`]: its largest
/// component `scale` and its chromaticity `x = rgb / scale` (clamped to [0, 1]) split as the
/// basis combination uses it, `m = min x` and `d = x − m`. A spectral path reaches two
/// softboxes from every floor point; this spares each visit three divisions and the clamps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Emission {
    scale: f64,
    m: f64,
    d: [f64; 3],
}

impl Emission {
    pub fn new(rgb: [f64; 3]) -> Self {
        let scale = rgb[0].max(rgb[1]).max(rgb[2]);
        if !(scale > 0.0) {
            return Self {
                scale: 0.0,
                m: 0.0,
                d: [0.0; 3],
            };
        }
        let x = rgb.map(|v| unit_component(v / scale));
        let m = x[0].min(x[1]).min(x[2]);
        Self {
            scale,
            m,
            d: [x[0] - m, x[1] - m, x[2] - m],
        }
    }
}

/// A path's wavelengths with the RGB basis, the white light and the sRGB weight of each.
#[derive(Clone, Copy, Debug)]
pub struct PathSpectrum {
    pub wavelengths: Wavelengths,
    /// `rgb_basis(λ_i)`.
    basis: [[f64; 3]; N_LAMBDA],
    /// The renderer's white light at λ_i
    /// ([`illuminant_d65_normalized`](super::illuminant_d65_normalized); 360–830 nm).
    white: [f64; N_LAMBDA],
    /// Linear sRGB of a unit radiance at λ_i through the estimator of
    /// [`to_xyz`](super::to_xyz): `M_sRGB · cmf(λ_i) / (pdf_i · N · CIE_Y_INTEGRAL)`.
    srgb: [[f64; 3]; N_LAMBDA],
}

impl PathSpectrum {
    /// The wavelengths of [`sample_visible`]`(u)`.
    pub fn sample(u: f64) -> Self {
        Self::new(sample_visible(u))
    }

    /// Written as one plain loop: with `array::from_fn` and `map` (a closure per table) it
    /// was 8 % of a spectral floor path's time, most of it in the closures' plumbing.
    pub fn new(wavelengths: Wavelengths) -> Self {
        let mut s = Self {
            wavelengths,
            basis: [[0.0; 3]; N_LAMBDA],
            white: [0.0; N_LAMBDA],
            srgb: [[0.0; 3]; N_LAMBDA],
        };
        for i in 0..N_LAMBDA {
            let l = wavelengths.lambda[i];
            s.basis[i] = rgb_basis(l);
            let [r, g, b, white] = cmf_linear_srgb_and_white(l);
            s.white[i] = white;
            let p = wavelengths.pdf[i];
            if p != 0.0 {
                let k = 1.0 / (p * N_LAMBDA as f64 * CIE_Y_INTEGRAL);
                s.srgb[i] = [r * k, g * k, b * k];
            }
        }
        s
    }

    /// The same wavelengths with channel `c` first: the hero of a wavelength sub-path that
    /// goes on at `λ_c` after a dispersive refraction (`integrator::forks`).
    pub fn rotated(&self, c: usize) -> Self {
        let mut s = *self;
        s.wavelengths.lambda.rotate_left(c);
        s.wavelengths.pdf.rotate_left(c);
        s.basis.rotate_left(c);
        s.white.rotate_left(c);
        s.srgb.rotate_left(c);
        s
    }

    /// `m + Σ_c (x_c − m)·b_c(λ)`, as `rgb_basis::combine`.
    fn combine(&self, x: [f64; 3], i: usize) -> f64 {
        let b = self.basis[i];
        let m = x[0].min(x[1]).min(x[2]);
        m + (x[0] - m) * b[0] + (x[1] - m) * b[1] + (x[2] - m) * b[2]
    }

    /// [`rgb_reflectance_to_spectrum`](super::rgb_reflectance_to_spectrum) at each wavelength.
    pub fn reflectance(&self, rgb: [f64; 3]) -> [f64; N_LAMBDA] {
        let x = rgb.map(unit_component);
        let mut out = [0.0; N_LAMBDA];
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.combine(x, i).clamp(0.0, 1.0);
        }
        out
    }

    /// [`rgb_absorption_to_spectrum`](super::rgb_absorption_to_spectrum) at each wavelength.
    pub fn absorption(&self, rgb: [f64; 3]) -> [f64; N_LAMBDA] {
        let x = rgb.map(|v| if v > 0.0 { v } else { 0.0 });
        std::array::from_fn(|i| self.combine(x, i).max(0.0))
    }

    /// Emitted radiance of an RGB light: its largest component times the white light times
    /// the reflectance spectrum of its chromaticity (white (1, 1, 1) is D65 with Y = 1).
    pub fn radiance(&self, rgb: [f64; 3]) -> [f64; N_LAMBDA] {
        self.emission(&Emission::new(rgb))
    }

    /// [`PathSpectrum::radiance`] of a prepared emitter: the same values, without the
    /// divisions, clamps and minimum that depend on the light alone.
    pub fn emission(&self, e: &Emission) -> [f64; N_LAMBDA] {
        let mut out = [0.0; N_LAMBDA];
        if !(e.scale > 0.0) {
            return out;
        }
        for (i, o) in out.iter_mut().enumerate() {
            let b = self.basis[i];
            let r = e.m + e.d[0] * b[0] + e.d[1] * b[1] + e.d[2] * b[2];
            *o = r.clamp(0.0, 1.0) * (e.scale * self.white[i]);
        }
        out
    }

    /// Linear sRGB of the radiance carried at the wavelengths: `xyz_to_linear_srgb(to_xyz(..))`.
    pub fn to_linear_srgb(&self, radiance: [f64; N_LAMBDA]) -> [f64; 3] {
        let mut out = [0.0; 3];
        for (w, r) in self.srgb.iter().zip(radiance) {
            for c in 0..3 {
                out[c] += w[c] * r;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::sobol_owen;
    use crate::spectrum::{
        illuminant_d65_normalized, rgb_absorption_to_spectrum, rgb_reflectance_to_spectrum,
        sample_visible, to_xyz, xyz_to_linear_srgb,
    };

    const TRIPLES: [[f64; 3]; 6] = [
        [1.0, 1.0, 1.0],
        [0.9, 0.25, 0.8],
        [0.0, 0.5, 1.0],
        [2.0, -1.0, 0.3],
        [0.05, 0.05, 0.05],
        [0.75, 0.75, 0.72],
    ];

    /// A rotated spectrum is the same four wavelengths in another order: channel `c` first,
    /// and every conversion follows its wavelength.
    #[test]
    fn rotated_wavelengths_keep_their_conversions() {
        let p = PathSpectrum::sample(0.3);
        let radiance = [0.3, 1.7, 0.9, 2.5];
        for c in 0..N_LAMBDA {
            let r = p.rotated(c);
            assert_eq!(r.wavelengths.lambda[0], p.wavelengths.lambda[c]);
            let mut moved = radiance;
            moved.rotate_left(c);
            let (a, b) = (p.to_linear_srgb(radiance), r.to_linear_srgb(moved));
            for k in 0..3 {
                assert!(
                    (a[k] - b[k]).abs() < 1e-12 * a[k].abs().max(1.0),
                    "{a:?} {b:?}"
                );
            }
            let (e, f) = (
                p.reflectance([0.9, 0.25, 0.8]),
                r.reflectance([0.9, 0.25, 0.8]),
            );
            assert_eq!(f[0], e[c]);
            assert_eq!(
                r.radiance([1.0, 0.5, 0.2])[0],
                p.radiance([1.0, 0.5, 0.2])[c]
            );
        }
    }

    #[test]
    fn conversions_equal_the_pointwise_ones() {
        for k in 0..50 {
            let u = (k as f64 + 0.37) / 50.0;
            let p = PathSpectrum::sample(u);
            let w = sample_visible(u);
            for rgb in TRIPLES {
                let refl = p.reflectance(rgb);
                let abs = p.absorption(rgb);
                for i in 0..N_LAMBDA {
                    let l = w.lambda[i];
                    assert_eq!(refl[i], rgb_reflectance_to_spectrum(rgb, l));
                    assert_eq!(abs[i], rgb_absorption_to_spectrum(rgb, l));
                }
                let srgb = p.to_linear_srgb(abs);
                let direct = xyz_to_linear_srgb(to_xyz(abs, &w));
                for c in 0..3 {
                    assert!(
                        (srgb[c] - direct[c]).abs() <= 1e-12 * (1.0 + direct[c].abs()),
                        "{srgb:?} vs {direct:?}"
                    );
                }
            }
        }
    }

    /// A prepared emitter gives the bits of the definition: the reflectance spectrum of the
    /// chromaticity times the largest component times the white light.
    #[test]
    fn prepared_emission_is_the_definition() {
        let mut triples = TRIPLES.to_vec();
        triples.extend([
            [3.0, 1.5, 0.2],
            [0.0; 3],
            [-1.0, -2.0, 0.0],
            [f64::NAN, 1.0, 0.5],
        ]);
        for k in 0..50 {
            let p = PathSpectrum::sample((k as f64 + 0.61) / 50.0);
            for rgb in &triples {
                let s = rgb[0].max(rgb[1]).max(rgb[2]);
                let definition = if s > 0.0 {
                    let r = p.reflectance(rgb.map(|v| v / s));
                    std::array::from_fn(|i| r[i] * (s * p.white[i]))
                } else {
                    [0.0; N_LAMBDA]
                };
                assert_eq!(p.emission(&Emission::new(*rgb)), definition, "{rgb:?}");
            }
        }
    }

    #[test]
    fn white_light_is_d65_and_black_emits_nothing() {
        let p = PathSpectrum::sample(0.41);
        let white = p.radiance([1.0; 3]);
        let dim = p.radiance([0.25; 3]);
        for i in 0..N_LAMBDA {
            let l = p.wavelengths.lambda[i];
            let d = illuminant_d65_normalized(l);
            assert!((white[i] - d).abs() <= 1e-14 * d, "{} vs {d}", white[i]);
            assert!((dim[i] - 0.25 * white[i]).abs() < 1e-15);
        }
        assert_eq!(p.radiance([0.0; 3]), [0.0; N_LAMBDA]);
        assert_eq!(p.radiance([f64::NAN; 3]), [0.0; N_LAMBDA]);
    }

    /// Every sample is uniform: over many pixels (random seeds) the u of a fixed sample index
    /// has the moments of U(0, 1), and the wavelength set's quarter is uniform.
    #[test]
    fn each_wavelength_sample_is_uniform() {
        let mut rng = crate::sampling::Rng::new(7, 11);
        for n in [0u32, 1, 5, 1000, u32::MAX / 3] {
            let m = 40_000;
            let (mut s1, mut s2, mut quarters) = (0.0, 0.0, [0u32; N_LAMBDA]);
            for _ in 0..m {
                let seed = rng.next_u32();
                let u = wavelength_sample(sobol_owen(n, seed)[0], rng.next_f64());
                assert!((0.0..1.0).contains(&u));
                s1 += u;
                s2 += u * u;
                quarters[(u * 4.0) as usize] += 1;
            }
            let mean = s1 / m as f64;
            let var = s2 / m as f64 - mean * mean;
            // Standard errors: 1/√(12 m) = 0.0014 for the mean, ≈ 0.0004 for the variance.
            assert!((mean - 0.5).abs() < 0.006, "n = {n}: mean {mean}");
            assert!((var - 1.0 / 12.0).abs() < 0.002, "n = {n}: variance {var}");
            for q in quarters {
                assert!((q as f64 / m as f64 - 0.25).abs() < 0.012, "{quarters:?}");
            }
        }
    }

    /// The point of stratifying: the colour of the white light estimated from a pixel's 16
    /// samples has far less error than from 16 independent ones (the same estimator, 2 000
    /// pixels). Measured: a ratio of 0.07; it must be below half.
    #[test]
    fn stratified_wavelengths_cut_the_colour_noise() {
        let mut rng = crate::sampling::Rng::new(3, 5);
        let estimate = |u: f64| {
            let p = PathSpectrum::sample(u);
            let l = p.radiance([1.0; 3]);
            p.to_linear_srgb(l)
        };
        let (mut err_stratified, mut err_independent) = (0.0, 0.0);
        let (pixels, spp) = (2000, 16);
        for _ in 0..pixels {
            let seed = rng.next_u32();
            let (mut a, mut b) = ([0.0; 3], [0.0; 3]);
            for n in 0..spp {
                let ea = estimate(wavelength_sample(sobol_owen(n, seed)[0], rng.next_f64()));
                let eb = estimate(rng.next_f64());
                for c in 0..3 {
                    a[c] += ea[c] / spp as f64;
                    b[c] += eb[c] / spp as f64;
                }
            }
            for c in 0..3 {
                err_stratified += (a[c] - 1.0).powi(2);
                err_independent += (b[c] - 1.0).powi(2);
            }
        }
        let ratio = (err_stratified / err_independent).sqrt();
        assert!(ratio < 0.5, "stratified / independent rel. RMSE = {ratio}");
    }
}
