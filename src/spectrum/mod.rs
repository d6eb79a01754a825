//! Colour and spectral sampling: CIE tables, sRGB, hero wavelengths, RGB → spectrum.
//!
//! - [`cie_tables`]: CIE 1931 2° colour-matching functions (1 nm) and illuminant D65 (5 nm),
//!   generated from the CSV files in `assets/data` (CIE 15:2004 / ISO 11664).
//! - [`colour`]: interpolated CMFs and D65, IEC 61966-2-1 sRGB matrices and transfer function,
//!   chromaticity, and a 1 nm reference quadrature.
//! - [`sampling`]: hero-wavelength sampling (Wilkie et al. 2014, as in pbrt-v4) and the
//!   unbiased spectral → XYZ estimator, with the renderer's normalisation convention
//!   (lights emit D65 scaled to Y = 1; see [`sampling`]).
//! - [`path`]: one path's wavelengths with their basis, white light and sRGB weights
//!   evaluated once, and how a pixel's stratified sample chooses them.
//! - [`rgb_basis`](mod@rgb_basis): RGB absorption coefficients / reflectances → smooth spectra.
//!
//! References are in each module's documentation; the physics reference sheet is
//! docs/physics.md (§4 interference colours, §7 colour).

pub mod cie_tables;
pub mod colour;
pub mod path;
pub mod rgb_basis;
pub mod sampling;

pub use colour::{
    CIE_Y_INTEGRAL, cmf, d65, integrate_xyz, linear_srgb_to_xyz, srgb_decode, srgb_encode,
    xyz_to_linear_srgb, xyz_to_xy,
};
pub use path::{Emission, PathSpectrum, wavelength_sample};
pub use rgb_basis::{rgb_absorption_to_spectrum, rgb_basis, rgb_reflectance_to_spectrum};
pub use sampling::{
    LAMBDA_MAX, LAMBDA_MIN, N_LAMBDA, Wavelengths, illuminant_d65_normalized, sample_uniform,
    sample_visible, to_xyz,
};
