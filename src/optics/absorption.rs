//! Bulk absorption: Beer–Lambert attenuation, slab transmission with incoherent multiple
//! reflections, and the weak-absorption pleochroism model of uniaxial crystals.
//!
//! # Conventions (docs/physics.md §2)
//!
//! * `α` is the (natural-log, intensity) absorption coefficient in **1/mm**:
//!   `T = exp(−α·d)` with `d` in mm, measured along the **ray** (energy, Poynting) path
//!   (the Beer–Lambert law; docs/physics.md §2). Published data in cm⁻¹ or as decadic
//!   absorbance `A₁₀ = α·d / ln 10` must be converted on input ([`alpha_per_mm_from_per_cm`],
//!   [`alpha_from_decadic_absorbance`]).
//! * Pleochroism: absorption tensor `diag(α_o, α_o, α_e)` in the crystal frame (`c` = optic
//!   axis). An o-wave sees `α_o`; an e-wave whose **wave normal** makes angle θ with `c` and
//!   whose ray walks off by ρ sees, per unit ray length, `α = cos ρ · n³ (α_o cos²θ / n_o³ +
//!   α_e sin²θ / n_e³)` (docs/physics.md §9; [`alpha_extraordinary`]); for a small Δn that is
//!   `α_o cos²θ + α_e sin²θ` (docs/physics.md §2). At θ = 0 the e-wave is an o-wave (`α_o`),
//!   at 90° its field is along `c` (`α_e`).
//! * For the colour of an unpolarized view, average the polarized *transmittances*, never the
//!   absorption coefficients (docs/physics.md §2).

use super::uniaxial::Uniaxial;

/// Beer–Lambert transmittance `exp(−α·d)` for `alpha_per_mm` (1/mm) over `distance_mm` (mm).
///
/// Domain: `α ≥ 0`, `d ≥ 0` (a passive medium). Edge cases: negative values of either are
/// treated as `0` (no gain is modelled), `α = ∞` with `d > 0` gives `0`, `α·d` with `∞·0` gives
/// `1` (no path, no attenuation); `NaN` in either argument propagates.
pub fn transmittance(alpha_per_mm: f64, distance_mm: f64) -> f64 {
    if alpha_per_mm.is_nan() || distance_mm.is_nan() {
        return f64::NAN;
    }
    let a = alpha_per_mm.max(0.0);
    let d = distance_mm.max(0.0);
    if a == 0.0 || d == 0.0 {
        return 1.0;
    }
    (-a * d).exp()
}

/// The absorption coefficient (1/mm) at which a path of `distance_mm` transmits `t`: the
/// Beer–Lambert law solved for α, `α = −ln(T)/d` (docs/physics.md §2). The viewer's colour
/// pickers set α per channel from the colour a path should have. Domain: `0 < T ≤ 1`,
/// `d > 0`; `T ≥ 1` gives 0 (no gain is modelled), `T ≤ 0` gives `∞`, `d ≤ 0` or a NaN gives
/// `NaN`.
pub fn alpha_for_transmittance(t: f64, distance_mm: f64) -> f64 {
    if t.is_nan() || distance_mm.is_nan() || distance_mm <= 0.0 {
        return f64::NAN;
    }
    if t >= 1.0 {
        return 0.0;
    }
    if t <= 0.0 {
        return f64::INFINITY;
    }
    -t.ln() / distance_mm
}

/// Convert an absorption coefficient in 1/cm to 1/mm (`/10`).
pub fn alpha_per_mm_from_per_cm(alpha_per_cm: f64) -> f64 {
    alpha_per_cm / 10.0
}

/// Absorption coefficient (1/mm, natural log) from a decadic absorbance `A₁₀` measured over a
/// path of `path_mm`: `α = A₁₀·ln 10 / d`. Edge case: `path_mm ≤ 0` gives `NaN` (undefined).
pub fn alpha_from_decadic_absorbance(a10: f64, path_mm: f64) -> f64 {
    if path_mm > 0.0 {
        a10 * std::f64::consts::LN_10 / path_mm
    } else {
        f64::NAN
    }
}

/// Absorption coefficient, per unit **ray** length, of an extraordinary wave in `crystal` whose
/// wave normal makes angle θ with the optic axis and whose ray is ρ (the walk-off) from its
/// wave normal, to first order in the absorption (a dielectric tensor with a small imaginary
/// part, whose absorption coefficients are α_o for E ⊥ c and α_e for E ∥ c):
/// `α = cos ρ · n³ · (α_o cos²θ / n_o³ + α_e sin²θ / n_e³)`, n = n(θ) (docs/physics.md §9,
/// derived in docs/optics.md §5). It is α_o along the axis and α_e across it; for Δn → 0 it is
/// α_o cos²θ + α_e sin²θ. The ordinary wave sees `α_o`.
///
/// The one copy of this formula: generic so that the renderer applies it to all four channels
/// at once (`DVec4`) and the tests to one (`f64`). Domain: `α_o, α_e ≥ 0`; the sign of
/// `cos_theta` and `cos_rho` is irrelevant, and both are capped at 1 in magnitude, where
/// rounding in a dot product of unit vectors can put them.
pub fn alpha_extraordinary<T>(
    alpha_o: T,
    alpha_e: T,
    crystal: &Uniaxial,
    cos_theta: f64,
    cos_rho: f64,
) -> T
where
    T: std::ops::Mul<f64, Output = T> + std::ops::Add<Output = T>,
{
    let c2 = (cos_theta * cos_theta).min(1.0);
    let n3 = crystal.n_e_of_theta(cos_theta).powi(3);
    let w = cos_rho.abs().min(1.0) * n3;
    alpha_o * (w * c2 / crystal.n_o.powi(3)) + alpha_e * (w * (1.0 - c2) / crystal.n_e.powi(3))
}

/// The isotropic model's single coefficient, the mean of the absorption tensor's trace,
/// `(2α_o + α_e)/3`: what a stone absorbs averaged over every direction and polarization.
pub fn alpha_isotropic_mean<T>(alpha_o: T, alpha_e: T) -> T
where
    T: std::ops::Mul<f64, Output = T> + std::ops::Add<Output = T> + std::ops::Div<f64, Output = T>,
{
    (alpha_o * 2.0 + alpha_e) / 3.0
}

/// Transmittance of a plane-parallel slab for a single straight pass:
/// `(1 − R)²·T_i`, with `R` the reflectance of each face and `T_i` the internal transmittance.
pub fn slab_single_pass(r: f64, t_internal: f64) -> f64 {
    (1.0 - r) * (1.0 - r) * t_internal
}

/// Transmittance of a slab summing all incoherent internal reflections (a geometric series):
/// `(1 − R)²·T_i / (1 − R²·T_i²)` (docs/physics.md §2; Hecht 5th ed. §9.6 treats the
/// coherent analogue). Without absorption (`T_i = 1`) this is `(1 − R)/(1 + R)`.
///
/// Domain: `R, T_i ∈ [0, 1]`. Edge case: `R = T_i = 1` (a lossless perfect mirror pair) is `0/0`;
/// its limit for `R → 1` is `0`, which is returned.
pub fn slab_incoherent(r: f64, t_internal: f64) -> f64 {
    let den = 1.0 - r * r * t_internal * t_internal;
    if den <= 0.0 {
        return 0.0;
    }
    (1.0 - r) * (1.0 - r) * t_internal / den
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optics::fresnel::reflectance_unpolarized;
    use glam::{DVec3, DVec4};

    #[test]
    fn alpha_for_a_transmittance_inverts_beer_lambert() {
        for (a, d) in [(0.05, 5.0), (1.3, 0.7), (19.0, 2.0)] {
            let t = transmittance(a, d);
            assert!((alpha_for_transmittance(t, d) - a).abs() < 1e-12 * a.max(1.0));
        }
        assert_eq!(alpha_for_transmittance(1.0, 5.0), 0.0);
        assert_eq!(alpha_for_transmittance(1.5, 5.0), 0.0);
        assert_eq!(alpha_for_transmittance(0.0, 5.0), f64::INFINITY);
        assert!(alpha_for_transmittance(0.5, 0.0).is_nan());
    }

    #[test]
    fn beer_lambert() {
        assert!((transmittance(0.1, 10.0) - (-1.0f64).exp()).abs() < 1e-15);
        assert_eq!(transmittance(0.0, 1e9), 1.0);
        assert_eq!(transmittance(f64::INFINITY, 0.0), 1.0);
        assert_eq!(transmittance(f64::INFINITY, 1.0), 0.0);
        assert_eq!(transmittance(-1.0, 5.0), 1.0);
        assert!(transmittance(f64::NAN, 1.0).is_nan());
        // Multiplicative over path segments.
        let t = transmittance(0.37, 2.0) * transmittance(0.37, 3.0);
        assert!((t - transmittance(0.37, 5.0)).abs() < 1e-15);
    }

    #[test]
    fn unit_conversions() {
        assert_eq!(alpha_per_mm_from_per_cm(2.5), 0.25);
        // A₁₀ = 1 over 10 mm is α = ln 10 / 10 per mm, i.e. T = 0.1.
        let a = alpha_from_decadic_absorbance(1.0, 10.0);
        assert!((transmittance(a, 10.0) - 0.1).abs() < 1e-15);
        assert!(alpha_from_decadic_absorbance(1.0, 0.0).is_nan());
    }

    #[test]
    fn slab_reference_values() {
        // docs/physics.md §2: n = 1.5, α = 0.1/mm, d = 10 mm, normal incidence, R from Fresnel.
        let r = reflectance_unpolarized(1.0, 1.5);
        assert!((r - 0.04).abs() < 1e-15);
        let ti = transmittance(0.1, 10.0);
        let single = slab_single_pass(r, ti);
        assert!((single - 0.339038).abs() < 1e-6, "{single}");
        let all = slab_incoherent(r, ti);
        assert!((all - 0.339111).abs() < 1e-6, "{all}");
        // The bounces add only a little here, but they must add.
        assert!(all > single);
        // Clear slab: (1 − R)/(1 + R).
        let clear = slab_incoherent(r, 1.0);
        assert!((clear - 0.923077).abs() < 1e-6, "{clear}");
        assert!((clear - (1.0 - r) / (1.0 + r)).abs() < 1e-15);
        // Energy: with T_i = 1 the slab's reflectance 2R/(1+R) plus transmittance is 1.
        assert!((clear + 2.0 * r / (1.0 + r) - 1.0).abs() < 1e-15);
        assert_eq!(slab_incoherent(1.0, 1.0), 0.0);
    }

    #[test]
    fn pleochroic_e_wave() {
        let (ao, ae) = (0.8, 0.1);
        let calcite = Uniaxial::new(1.65836, 1.48641, DVec3::Z);
        let a = |c: f64, rho: f64| alpha_extraordinary(ao, ae, &calcite, c, rho);
        assert!((a(1.0, 1.0) - ao).abs() < 1e-15); // θ = 0°: the o index, E ⊥ c
        assert!((a(0.0, 1.0) - ae).abs() < 1e-15); // θ = 90°: E ∥ c
        assert!((a(-1.0, -1.0) - ao).abs() < 1e-15);
        // cos θ and cos ρ capped at 1 (dot products of unit vectors rounded past 1).
        assert!((a(1.5, 1.5) - ao).abs() < 1e-15);
        // docs/physics.md §9: calcite, θ = 45°, α_o 0.9, α_e 0.25 per mm: 0.5244 per mm of
        // plate crossed at normal incidence (the ray's length there is t / cos ρ).
        let c45 = 45f64.to_radians().cos();
        let per_thickness = alpha_extraordinary(0.9, 0.25, &calcite, c45, 1.0);
        assert!((per_thickness - 0.52443).abs() < 5e-5, "{per_thickness}");
        // Δn → 0: the first-order mixture α_o cos²θ + α_e sin²θ. θ = 60°: cos² = 1/4.
        let iso = Uniaxial::new(1.6, 1.6, DVec3::Z);
        let c = 60f64.to_radians().cos();
        let mix = alpha_extraordinary(ao, ae, &iso, c, 1.0);
        assert!((mix - (0.25 * ao + 0.75 * ae)).abs() < 1e-15);
        // All four channels at once give what each gives alone.
        let v = alpha_extraordinary(
            DVec4::new(0.8, 0.1, 0.3, 0.0),
            DVec4::splat(0.1),
            &calcite,
            c,
            0.99,
        );
        assert_eq!(v.x, alpha_extraordinary(0.8, 0.1, &calcite, c, 0.99));
        assert_eq!(v.z, alpha_extraordinary(0.3, 0.1, &calcite, c, 0.99));
        assert!((alpha_isotropic_mean(0.8, 0.2) - 0.6).abs() < 1e-15);
        // Isotropic limit α_o = α_e and n_o = n_e: independent of direction (§8.5).
        for i in 0..10 {
            let c = -1.0 + 0.2 * i as f64;
            assert!((alpha_extraordinary(0.3, 0.3, &iso, c, 1.0) - 0.3).abs() < 1e-15);
        }
    }
}
