//! Colorimetry: CIE 1931 colour-matching functions, illuminant D65, XYZ ↔ linear sRGB,
//! the sRGB transfer function and chromaticity.
//!
//! Sources:
//! - CIE 15:2004 *Colorimetry* (3rd ed.) / ISO 11664-1 (CIE 1931 2° observer) and
//!   ISO 11664-2 (illuminant D65); the tables are in [`crate::spectrum::cie_tables`], with their
//!   provenance. Both tables are interpolated linearly between entries (CIE 15:2004
//!   recommends linear interpolation of the D illuminants' 5 nm tables; the clause was
//!   not re-checked for this crate).
//! - IEC 61966-2-1:1999 (sRGB): the 4-decimal RGB → XYZ and XYZ → RGB matrices
//!   (0.4124 … and 3.2406 …, the values in universal use) and the piecewise transfer
//!   function (thresholds 0.0031308 / 0.04045, exponent 2.4). The two printed matrices are
//!   inverses of each other only to about 2·10⁻⁴; we use them as printed rather than
//!   re-deriving them from the primaries and white point.
//! - docs/physics.md §7 (Σ ȳ = 106.857 at 1 nm over 360–830 nm, D65 xy = (0.3127, 0.3290)).
//!
//! Units: wavelengths in nm. [`d65`] is in the table's relative units (100 at 560 nm);
//! the renderer's normalised light is [`crate::spectrum::sampling::illuminant_d65_normalized`].

use crate::spectrum::cie_tables::{
    CIE1931_2DEG, CMF_LAMBDA_MAX, CMF_LAMBDA_MIN, CMF_LEN, D65, D65_LAMBDA_MAX, D65_LAMBDA_MIN,
    D65_LEN, D65_STEP,
};

/// Σ ȳ(λ) over the 1 nm table, 360–830 nm (nm·unit). This is the normalisation of every
/// XYZ value in this crate (pbrt-v4's `CIE_Y_integral` = 106.856895). The exact integral of
/// the linearly interpolated ȳ over [360, 830] is smaller by (ȳ(360) + ȳ(830))/2 ≈ 2·10⁻⁶,
/// a relative 2·10⁻⁸, which we neglect.
pub const CIE_Y_INTEGRAL: f64 = y_sum();

/// Σ D65(λ)·ȳ(λ) over λ = 360, 361, …, 830 nm (D65 linearly interpolated, in its table units).
pub const D65_Y_SUM: f64 = d65_y_sum();

/// IEC 61966-2-1 XYZ → linear sRGB matrix (D65 white, XYZ scaled so that white has Y = 1).
pub const XYZ_TO_SRGB: [[f64; 3]; 3] = [
    [3.2406, -1.5372, -0.4986],
    [-0.9689, 1.8758, 0.0415],
    [0.0557, -0.2040, 1.0570],
];

/// IEC 61966-2-1 linear sRGB → XYZ matrix.
pub const SRGB_TO_XYZ: [[f64; 3]; 3] = [
    [0.4124, 0.3576, 0.1805],
    [0.2126, 0.7152, 0.0722],
    [0.0193, 0.1192, 0.9505],
];

/// Relative luminance Y of linear sRGB: the middle row of [`SRGB_TO_XYZ`].
pub fn luminance(rgb: [f64; 3]) -> f64 {
    let w = SRGB_TO_XYZ[1];
    w[0] * rgb[0] + w[1] * rgb[1] + w[2] * rgb[2]
}

const fn y_sum() -> f64 {
    let mut s = 0.0;
    let mut i = 0;
    while i < CMF_LEN {
        s += CIE1931_2DEG[i][1];
        i += 1;
    }
    s
}

/// D65 at the integer wavelength `nm` (300 ≤ nm ≤ 830), linearly interpolated; `const`.
const fn d65_at_integer_nm(nm: usize) -> f64 {
    let off = nm - 300;
    let i = off / 5;
    let r = off % 5;
    if r == 0 {
        D65[i]
    } else {
        D65[i] + (D65[i + 1] - D65[i]) * (r as f64 / 5.0)
    }
}

const fn d65_y_sum() -> f64 {
    let mut s = 0.0;
    let mut i = 0;
    while i < CMF_LEN {
        s += d65_at_integer_nm(360 + i) * CIE1931_2DEG[i][1];
        i += 1;
    }
    s
}

/// CIE 1931 2° colour-matching functions `[x̄, ȳ, z̄](λ)`, linearly interpolated between the
/// 1 nm table entries; `[0, 0, 0]` outside 360–830 nm (and for NaN).
pub fn cmf(lambda_nm: f64) -> [f64; 3] {
    lerp_1nm(&CIE1931_2DEG, lambda_nm)
}

/// A 1 nm table over 360–830 nm, linearly interpolated; zero outside (and for NaN).
fn lerp_1nm<const N: usize>(table: &[[f64; N]; CMF_LEN], lambda_nm: f64) -> [f64; N] {
    let mut out = [0.0; N];
    if !(CMF_LAMBDA_MIN..=CMF_LAMBDA_MAX).contains(&lambda_nm) {
        return out;
    }
    // t ≥ 0 here, so truncation is the floor (`f64::floor` is a libm call on the x86-64
    // baseline, which has no SSE4.1 rounding instruction: 1.5 % of a spectral path). Through
    // u32: the baseline converts a double to a 64-bit unsigned only with a branchy sequence
    // (15 instructions here against 4; t < 471).
    let t = lambda_nm - CMF_LAMBDA_MIN;
    let i = (t as u32 as usize).min(CMF_LEN - 2);
    let f = t - i as f64;
    let (a, b) = (table[i], table[i + 1]);
    for c in 0..N {
        out[c] = a[c] + (b[c] - a[c]) * f;
    }
    out
}

/// Per 1 nm entry: the table of [`cmf`] taken to linear sRGB ([`XYZ_TO_SRGB`] applied), then
/// the renderer's white light (D65 at that wavelength times `CIE_Y_INTEGRAL / D65_Y_SUM`,
/// [`crate::spectrum::sampling::illuminant_d65_normalized`]). Interpolated directly: the matrix
/// is linear, so the first three equal `xyz_to_linear_srgb(cmf(λ))` up to rounding, and D65's
/// 5 nm table interpolated linearly is linear between these 1 nm points, so the fourth equals
/// the white light up to rounding (both tested), for one lookup where a spectral path made
/// two and a 3×3 product.
const CMF_SRGB_WHITE: [[f64; 4]; CMF_LEN] = cmf_srgb_white_table();

const fn cmf_srgb_white_table() -> [[f64; 4]; CMF_LEN] {
    let mut t = [[0.0; 4]; CMF_LEN];
    let mut i = 0;
    while i < CMF_LEN {
        let v = CIE1931_2DEG[i];
        let mut r = 0;
        while r < 3 {
            let m = XYZ_TO_SRGB[r];
            t[i][r] = m[0] * v[0] + m[1] * v[1] + m[2] * v[2];
            r += 1;
        }
        t[i][3] = d65_at_integer_nm(360 + i) * (CIE_Y_INTEGRAL / D65_Y_SUM);
        i += 1;
    }
    t
}

/// `xyz_to_linear_srgb(cmf(λ))`, to rounding: the colour-matching functions in linear sRGB,
/// interpolated like [`cmf`]; `[0, 0, 0]` outside 360–830 nm (and for NaN).
pub fn cmf_linear_srgb(lambda_nm: f64) -> [f64; 3] {
    let [r, g, b, _] = cmf_linear_srgb_and_white(lambda_nm);
    [r, g, b]
}

/// [`cmf_linear_srgb`] and the renderer's white light
/// ([`crate::spectrum::sampling::illuminant_d65_normalized`]) at `lambda_nm`, from one lookup:
/// `[r̄, ḡ, b̄, white]`. Zero outside 360–830 nm, where the white light is not (it starts at
/// 300 nm); a path's wavelengths are never there.
pub fn cmf_linear_srgb_and_white(lambda_nm: f64) -> [f64; 4] {
    lerp_1nm(&CMF_SRGB_WHITE, lambda_nm)
}

/// CIE illuminant D65 relative spectral power (100 at 560 nm), linearly interpolated
/// between the 5 nm table entries; 0 outside 300–830 nm (and for NaN).
pub fn d65(lambda_nm: f64) -> f64 {
    if !(D65_LAMBDA_MIN..=D65_LAMBDA_MAX).contains(&lambda_nm) {
        return 0.0;
    }
    let t = (lambda_nm - D65_LAMBDA_MIN) / D65_STEP;
    let i = (t as usize).min(D65_LEN - 2);
    let f = t - i as f64;
    D65[i] + (D65[i + 1] - D65[i]) * f
}

fn mat_vec(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}

/// CIE XYZ (white Y = 1) → linear sRGB with the IEC 61966-2-1 matrix [`XYZ_TO_SRGB`].
/// No clamping: out-of-gamut colours give components < 0 or > 1.
pub fn xyz_to_linear_srgb(xyz: [f64; 3]) -> [f64; 3] {
    mat_vec(&XYZ_TO_SRGB, xyz)
}

/// Linear sRGB → CIE XYZ with the IEC 61966-2-1 matrix [`SRGB_TO_XYZ`].
pub fn linear_srgb_to_xyz(rgb: [f64; 3]) -> [f64; 3] {
    mat_vec(&SRGB_TO_XYZ, rgb)
}

/// sRGB opto-electronic transfer function (linear → encoded), IEC 61966-2-1:
/// `12.92·c` for `c ≤ 0.0031308`, else `1.055·c^(1/2.4) − 0.055`.
/// Negative input stays on the linear segment; no clamping.
pub fn srgb_encode(c: f64) -> f64 {
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// Inverse of [`srgb_encode`] (encoded → linear): `c/12.92` for `c ≤ 0.04045`, else
/// `((c + 0.055)/1.055)^2.4`. Negative input stays on the linear segment; no clamping.
pub fn srgb_decode(c: f64) -> f64 {
    if c <= 0.040_45 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Chromaticity `[x, y] = [X, Y]/(X + Y + Z)`; `[0, 0]` when X + Y + Z = 0.
pub fn xyz_to_xy(xyz: [f64; 3]) -> [f64; 2] {
    let s = xyz[0] + xyz[1] + xyz[2];
    if s == 0.0 {
        [0.0, 0.0]
    } else {
        [xyz[0] / s, xyz[1] / s]
    }
}

/// Reference quadrature: XYZ of the spectrum `f` (radiance per nm, in the renderer's units)
/// as `Σ_{λ = 360, 361, …, 830 nm} f(λ)·[x̄, ȳ, z̄](λ) / CIE_Y_INTEGRAL`, i.e. the same
/// normalisation as the Monte-Carlo estimator [`crate::spectrum::sampling::to_xyz`]: `f ≡ 1` gives Y = 1.
pub fn integrate_xyz(f: impl Fn(f64) -> f64) -> [f64; 3] {
    let mut xyz = [0.0; 3];
    for (i, c) in CIE1931_2DEG.iter().enumerate() {
        let v = f(CMF_LAMBDA_MIN + i as f64);
        xyz[0] += v * c[0];
        xyz[1] += v * c[1];
        xyz[2] += v * c[2];
    }
    xyz.map(|x| x / CIE_Y_INTEGRAL)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn d65_xyz() -> [f64; 3] {
        let xyz = integrate_xyz(d65);
        xyz.map(|v| v / xyz[1])
    }

    #[test]
    fn y_bar_sum_matches_physics_md() {
        assert!((CIE_Y_INTEGRAL - 106.857).abs() < 1e-3, "{CIE_Y_INTEGRAL}");
        // pbrt-v4 CIE_Y_integral
        assert!((CIE_Y_INTEGRAL - 106.856895).abs() < 1e-4);
    }

    #[test]
    fn table_spot_values() {
        // CIE 15:2004 table values (ȳ(555) = 1.0 is the definition of the photopic peak).
        assert_eq!(cmf(555.0)[1], 1.0);
        assert_eq!(cmf(360.0), [1.299e-4, 3.917e-6, 6.061e-4]);
        assert_eq!(d65(560.0), 100.0);
        assert_eq!(d65(830.0), 63.3828);
        assert_eq!(d65(300.0), 0.0341);
        let x = cmf(600.0);
        assert!((x[0] - 1.0622).abs() < 1e-4 && (x[1] - 0.631).abs() < 1e-4);
    }

    #[test]
    fn cmf_in_linear_srgb_is_the_matrix_applied() {
        for k in 0..=4800 {
            let l = 359.0 + k as f64 * 0.1;
            let direct = xyz_to_linear_srgb(cmf(l));
            let table = cmf_linear_srgb(l);
            for c in 0..3 {
                assert!(
                    (table[c] - direct[c]).abs() < 1e-14,
                    "λ = {l}: {table:?} vs {direct:?}"
                );
            }
        }
        assert_eq!(cmf_linear_srgb(f64::NAN), [0.0; 3]);
    }

    #[test]
    fn tabled_white_light_is_the_interpolated_d65() {
        use crate::spectrum::sampling::illuminant_d65_normalized;
        for k in 0..=4700 {
            let l = 360.0 + k as f64 * 0.1;
            let w = cmf_linear_srgb_and_white(l)[3];
            let d = illuminant_d65_normalized(l);
            assert!((w - d).abs() <= 1e-14 * d, "λ = {l}: {w} vs {d}");
        }
        for l in [359.9, 830.1, f64::NAN] {
            assert_eq!(cmf_linear_srgb_and_white(l), [0.0; 4]);
        }
    }

    #[test]
    fn interpolation_and_range() {
        let (a, b) = (cmf(500.0), cmf(501.0));
        let m = cmf(500.25);
        for k in 0..3 {
            assert!((m[k] - (0.75 * a[k] + 0.25 * b[k])).abs() < 1e-15);
        }
        assert_eq!(cmf(359.999), [0.0; 3]);
        assert_eq!(cmf(830.001), [0.0; 3]);
        assert_eq!(cmf(f64::NAN), [0.0; 3]);
        assert_ne!(cmf(830.0)[0], 0.0);
        assert!((d65(562.0) - (0.6 * d65(560.0) + 0.4 * d65(565.0))).abs() < 1e-12);
        assert_eq!(d65(299.0), 0.0);
        assert_eq!(d65(831.0), 0.0);
        assert_eq!(d65(f64::NAN), 0.0);
        // the const and runtime interpolations agree
        let s: f64 = (360..=830).map(|l| d65(l as f64) * cmf(l as f64)[1]).sum();
        assert!((s - D65_Y_SUM).abs() < 1e-9 * D65_Y_SUM);
    }

    #[test]
    fn d65_chromaticity() {
        let xy = xyz_to_xy(d65_xyz());
        assert!((xy[0] - 0.3127).abs() < 2e-4, "{xy:?}");
        assert!((xy[1] - 0.3290).abs() < 2e-4, "{xy:?}");
    }

    #[test]
    fn d65_white_is_srgb_white() {
        let rgb = xyz_to_linear_srgb(d65_xyz());
        for c in rgb {
            assert!((c - 1.0).abs() < 1e-3, "{rgb:?}");
        }
        // and the other way round: sRGB white is the D65 white point
        let xyz = linear_srgb_to_xyz([1.0; 3]);
        let w = d65_xyz();
        for k in 0..3 {
            assert!((xyz[k] - w[k]).abs() < 2e-3, "{xyz:?} vs {w:?}");
        }
    }

    #[test]
    fn matrices_are_near_inverses_and_primaries_right() {
        for v in [
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.2, 0.5, 0.9],
        ] {
            let r = xyz_to_linear_srgb(linear_srgb_to_xyz(v));
            for k in 0..3 {
                assert!((r[k] - v[k]).abs() < 3e-4, "{v:?} -> {r:?}");
            }
        }
        // sRGB primaries (ITU-R BT.709): R (0.64, 0.33), G (0.30, 0.60), B (0.15, 0.06)
        let p = [[0.64, 0.33], [0.30, 0.60], [0.15, 0.06]];
        for (i, e) in p.iter().enumerate() {
            let mut v = [0.0; 3];
            v[i] = 1.0;
            let xy = xyz_to_xy(linear_srgb_to_xyz(v));
            assert!(
                (xy[0] - e[0]).abs() < 2e-4 && (xy[1] - e[1]).abs() < 2e-4,
                "{xy:?}"
            );
        }
    }

    #[test]
    fn srgb_transfer() {
        assert!((srgb_encode(0.5) - 0.735_356_983_052_449_5).abs() < 1e-12);
        assert!((srgb_encode(0.18) - 0.461_356_129_500_441_6).abs() < 1e-12);
        assert!((srgb_decode(0.5) - 0.214_041_140_482_232_55).abs() < 1e-12);
        assert_eq!(srgb_encode(0.0), 0.0);
        assert!((srgb_encode(1.0) - 1.0).abs() < 1e-15);
        assert!((srgb_decode(1.0) - 1.0).abs() < 1e-15);
        assert!((srgb_encode(0.001) - 0.01292).abs() < 1e-17);
        // the two segments nearly meet at the thresholds (the standard's constants
        // leave a jump of ~1e-8)
        assert!((srgb_encode(0.003_130_8) - srgb_encode(0.003_130_800_1)).abs() < 1e-7);
        for i in 0..=100 {
            let x = i as f64 / 100.0;
            assert!((srgb_decode(srgb_encode(x)) - x).abs() < 1e-9, "{x}");
            assert!((srgb_encode(srgb_decode(x)) - x).abs() < 1e-9, "{x}");
        }
    }

    #[test]
    fn xy_of_black_is_zero() {
        assert_eq!(xyz_to_xy([0.0; 3]), [0.0, 0.0]);
        let xy = xyz_to_xy([1.0, 1.0, 1.0]);
        assert!((xy[0] - 1.0 / 3.0).abs() < 1e-15 && (xy[1] - 1.0 / 3.0).abs() < 1e-15);
    }
}
