//! Reflection and refraction at a planar interface between two non-absorbing isotropic
//! dielectrics: Snell's law, complex Fresnel amplitudes (including total internal reflection),
//! reflectances/transmittances and the Mueller matrices of both.
//!
//! # Conventions
//!
//! * `eta = n_t / n_i` (transmitted over incident index), as in pbrt-v4. `eta > 1`: entering the
//!   denser medium; `eta < 1`: leaving it (total internal reflection beyond `sin θc = eta`).
//! * `cos_theta_i ∈ [0, 1]` is the cosine of the angle between the incident ray and the normal on
//!   the incident side (values outside are clamped, `NaN` propagates).
//! * Phasors use the `exp(+iωt)` convention of [`crate::optics::polarization`] (Collett; Mitsuba 3).
//!   Under total internal reflection `cos θt = −i·√(sin²θi/eta² − 1)`, the root whose transmitted
//!   field `exp(i(ωt − k·r))` decays away from the interface.
//! * **s/p basis**, for each of the incident, reflected and transmitted waves with direction of
//!   travel `k`: `s = normalize(k × n)` and `p = k × s`, so `(s, p, k)` is right-handed and is the
//!   Stokes frame `(x, y, k)` of [`crate::optics::polarization`] with `x = s`. `k × n` is parallel for all
//!   three waves (they share the plane of incidence), so the three waves share the same `s`
//!   ([`s_axis`]); their `p` vectors differ. At normal incidence `k × n = 0` and `s` falls back to
//!   [`crate::optics::polarization::frame_basis`]`(n)`, again common to all three waves.
//! * **Sign of `r_p`.** Continuity of tangential `E` and `H = (n/μ₀c) k × E` in this basis gives
//!   (Born & Wolf, *Principles of Optics*, 7th ed., §1.5.2 eq. (20)–(21), with `n₁ = 1`,
//!   `n₂ = eta` after dividing by `n₁`):
//!
//!   ```text
//!   r_s = (cos θi − η cos θt) / (cos θi + η cos θt)     t_s = 2 cos θi / (cos θi + η cos θt)
//!   r_p = (η cos θi − cos θt) / (η cos θi + cos θt)     t_p = 2 cos θi / (η cos θi + cos θt)
//!   ```
//!
//!   This is also the form of the `r_∥` formula in Hecht, *Optics*, 5th ed., §4.6.2 and of
//!   docs/physics.md §1 (the Hecht equation number was not checked against the book). With this sign
//!   **`r_p = −r_s` at normal incidence**, and that is correct rather than a quirk: the reflected
//!   wave travels the other way, so with a common `s` its `p = k × s` is spatially antiparallel to
//!   the incident `p`; both components are physically flipped the same way. In Stokes terms the
//!   normal-incidence mirror is `R·diag(1, 1, −1, −1)`: `S2` and `S3` change sign because the
//!   right-handed frame of the reflected beam is mirrored (a right-circular beam comes back
//!   left-circular). Mitsuba 3's `fresnel_polarized` uses the opposite sign for its `a_p`
//!   (Fresnel's 1823 convention, citing Clarke, *Stellar Polarimetry*, App. A.1); `R_p` is the same.
//! * Transmittance includes the flux factor (Born & Wolf §1.5.3; Hecht §4.6.3):
//!   `T = (η · Re(cos θt) / cos θi)·|t|²`, so that `R + T = 1` for each polarization.
//! * Retardance on reflection: `Δ = arg(r_p) − arg(r_s)` is the phase lag of the s wave behind the
//!   p wave (`δs − δp` with `δ` a phase *lag*). Under total internal reflection
//!   `tan(Δ/2) = cos θ·√(sin²θ − η²)/sin²θ` (Born & Wolf §1.5.4, the formula for `δ = δ⊥ − δ∥`;
//!   Hecht §8.7 for the Fresnel rhomb; docs/physics.md §1), and the reflection is a linear retarder with
//!   its fast axis along `p` (`mueller_reflection == linear_retarder(π/2, Δ)`).

use crate::optics::polarization::{Mueller, frame_basis};
use glam::DVec3;
use num_complex::Complex64;

/// Specular reflection of `wo` (pointing away from the surface) about the normal `n`:
/// `−wo + 2(wo·n)n` (pbrt-v4 `Reflect`). Works for either orientation of `n`.
pub fn reflect(wo: DVec3, n: DVec3) -> DVec3 {
    -wo + 2.0 * wo.dot(n) * n
}

/// Refracted direction by Snell's law, pbrt-v4 convention (Pharr, Jakob, Humphreys, *Physically
/// Based Rendering*, 4th ed., §9.3, `Refract()` in `util/scattering.h`).
///
/// * `wi`: unit vector pointing **away** from the surface on the incident side,
/// * `n`: unit normal on the same side as `wi`,
/// * `eta = n_t/n_i`.
///
/// Formula: `cos θt = √(1 − (1 − cos²θi)/η²)`, `wt = −wi/η + (cos θi/η − cos θt)·n`; `wt` is a
/// unit vector (for unit inputs) pointing into the transmitting side.
///
/// Edge cases: returns `None` under total internal reflection (`sin²θt ≥ 1`) and for an invalid
/// `eta` (`≤ 0` or not finite). As in pbrt-v4, if `wi` is on the other side of `n` (`wi·n < 0`) the interface is
/// flipped: `eta → 1/eta`, `n → −n`. With `eta = 1` the direction passes straight through
/// (`wt = −wi`), also at grazing incidence.
pub fn refract(wi: DVec3, n: DVec3, eta: f64) -> Option<DVec3> {
    if !(eta.is_finite() && eta > 0.0) {
        return None;
    }
    let mut cos_i = n.dot(wi);
    let (mut eta, mut n) = (eta, n);
    if cos_i < 0.0 {
        eta = 1.0 / eta;
        cos_i = -cos_i;
        n = -n;
    }
    let sin2_i = (1.0 - cos_i * cos_i).max(0.0);
    let sin2_t = sin2_i / (eta * eta);
    if sin2_t >= 1.0 && eta != 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).max(0.0).sqrt();
    Some(-wi / eta + (cos_i / eta - cos_t) * n)
}

/// The common `s` axis of the incident, reflected and transmitted waves:
/// `normalize(k × n)` for any of their directions of travel `k` (see module doc), or
/// `frame_basis(n)` at (numerically) normal incidence, `|k × n| ≤ 1e-12·|k||n|`.
///
/// Edge case: a zero or non-finite `n` gives `frame_basis`'s fallback (`DVec3::X`).
///
/// Called for every frame of every polarized event, so with one square root, not four: the
/// test compares squares, and `c` is scaled by the reciprocal of the length it took (what
/// `normalize` computes again).
pub fn s_axis(k: DVec3, n: DVec3) -> DVec3 {
    let c = k.cross(n);
    let len = c.length();
    if len * len > 1e-24 * (k.length_squared() * n.length_squared()) && c.is_finite() {
        c * len.recip()
    } else {
        frame_basis(n)
    }
}

/// Complex Fresnel amplitude coefficients and the (possibly complex) transmitted cosine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FresnelAmplitudes {
    /// Reflected/incident amplitude, s polarization.
    pub r_s: Complex64,
    /// Reflected/incident amplitude, p polarization (sign convention: module doc).
    pub r_p: Complex64,
    /// Transmitted/incident amplitude, s polarization (`0`-flux evanescent wave under TIR).
    pub t_s: Complex64,
    /// Transmitted/incident amplitude, p polarization.
    pub t_p: Complex64,
    /// `cos θt`: real in `[0, 1]` for ordinary refraction, `−i·√(sin²θi/η² − 1)` under total
    /// internal reflection.
    pub cos_theta_t: Complex64,
}

/// Fresnel amplitude coefficients for `cos_theta_i` and `eta = n_t/n_i` (formulas in the module
/// doc: Born & Wolf 7th ed. §1.5.2 eq. (20)–(21); under TIR §1.5.4).
///
/// Domain: `eta` finite and `> 0` (otherwise every field is `NaN`); `cos_theta_i` clamped to
/// `[0, 1]`.
///
/// Edge cases:
/// * `eta == 1`: `r = 0`, `t = 1`, `cos θt = cos θi` exactly (also at grazing incidence, where the
///   formulas would be `0/0`). For `eta` merely close to 1, `R → 0` smoothly except within the
///   grazing region where `R → 1` as it must for any `eta ≠ 1`.
/// * Grazing incidence (`cos θi = 0`, `eta ≠ 1`): `r_s = r_p = −1`, `t = 0`.
/// * At the critical angle `cos θt = 0`: `r_s = r_p = 1`, `t_s = 2`, `t_p = 2/η`, zero flux.
/// * Beyond it `|r_s| = |r_p| = 1` with the phases of the TIR retarder.
pub fn fresnel_amplitudes(cos_theta_i: f64, eta: f64) -> FresnelAmplitudes {
    let nan = Complex64::new(f64::NAN, f64::NAN);
    if !(eta.is_finite() && eta > 0.0) {
        return FresnelAmplitudes {
            r_s: nan,
            r_p: nan,
            t_s: nan,
            t_p: nan,
            cos_theta_t: nan,
        };
    }
    let ci = cos_theta_i.clamp(0.0, 1.0);
    let matched = FresnelAmplitudes {
        r_s: Complex64::new(0.0, 0.0),
        r_p: Complex64::new(0.0, 0.0),
        t_s: Complex64::new(1.0, 0.0),
        t_p: Complex64::new(1.0, 0.0),
        cos_theta_t: Complex64::new(ci, 0.0),
    };
    if eta == 1.0 {
        return matched;
    }
    let cos_t = cos_theta_t(ci, eta);
    let ci_c = Complex64::new(ci, 0.0);
    let den_s = ci_c + cos_t * eta;
    let den_p = ci_c * eta + cos_t;
    if den_s.norm_sqr() == 0.0 || den_p.norm_sqr() == 0.0 {
        // Only reachable for grazing incidence with 1/eta² rounding to exactly 1.
        return matched;
    }
    FresnelAmplitudes {
        r_s: (ci_c - cos_t * eta) / den_s,
        r_p: (ci_c * eta - cos_t) / den_p,
        t_s: ci_c * 2.0 / den_s,
        t_p: ci_c * 2.0 / den_p,
        cos_theta_t: cos_t,
    }
}

/// `cos θt` from Snell's law, `√(1 − sin²θi/η²)`, or `−i·√(sin²θi/η² − 1)` under TIR
/// (`ci` already clamped, `eta > 0`).
fn cos_theta_t(ci: f64, eta: f64) -> Complex64 {
    // (1 − ci)(1 + ci) is more accurate than 1 − ci² near grazing incidence.
    let sin2_i = ((1.0 - ci) * (1.0 + ci)).max(0.0);
    let cos2_t = 1.0 - sin2_i / (eta * eta);
    if cos2_t >= 0.0 {
        Complex64::new(cos2_t.sqrt(), 0.0)
    } else {
        Complex64::new(0.0, -(-cos2_t).sqrt())
    }
}

/// Reflectances `(R_s, R_p) = (|r_s|², |r_p|²)` (Born & Wolf §1.5.3; Hecht §4.6.3).
/// Same domain and edge cases as [`fresnel_amplitudes`]; both are `1` under TIR and at grazing
/// incidence (`eta ≠ 1`), `0` for `eta == 1`.
pub fn reflectance(cos_theta_i: f64, eta: f64) -> (f64, f64) {
    let a = fresnel_amplitudes(cos_theta_i, eta);
    (a.r_s.norm_sqr(), a.r_p.norm_sqr())
}

/// What an event needs from one set of amplitudes: a facet's choice of branch reads the
/// unpolarized reflectance and its reflected branch the Mueller matrix, both of the same
/// `r_s`, `r_p` (computed once, not once for each).
impl FresnelAmplitudes {
    /// [`reflectance_unpolarized`].
    pub fn reflectance_unpolarized(&self) -> f64 {
        0.5 * (self.r_s.norm_sqr() + self.r_p.norm_sqr())
    }

    /// [`mueller_reflection`].
    pub fn mueller_reflection(&self) -> Mueller {
        let w = self.r_s * self.r_p.conj();
        sp_mueller(self.r_s.norm_sqr(), self.r_p.norm_sqr(), w.re, w.im)
    }
}

/// Reflectance for unpolarized light, `(R_s + R_p)/2`.
pub fn reflectance_unpolarized(cos_theta_i: f64, eta: f64) -> f64 {
    fresnel_amplitudes(cos_theta_i, eta).reflectance_unpolarized()
}

/// Transmittances `(T_s, T_p)` with the flux factor, `T = (η·Re(cos θt)/cos θi)·|t|²`
/// (Born & Wolf §1.5.3; Hecht §4.6.3), evaluated as
/// `T_s = 4η cos θi Re(cos θt)/|cos θi + η cos θt|²`,
/// `T_p = 4η cos θi Re(cos θt)/|η cos θi + cos θt|²`, which has no `1/cos θi` singularity.
///
/// Edge cases: `0` under TIR and at grazing incidence (`eta ≠ 1`); `1` for `eta == 1`.
/// `R + T = 1` holds to rounding for every polarization.
pub fn transmittance(cos_theta_i: f64, eta: f64) -> (f64, f64) {
    if !(eta.is_finite() && eta > 0.0) {
        return (f64::NAN, f64::NAN);
    }
    let ci = cos_theta_i.clamp(0.0, 1.0);
    if eta == 1.0 {
        return (1.0, 1.0);
    }
    let ct = cos_theta_t(ci, eta);
    let den_s = (Complex64::new(ci, 0.0) + ct * eta).norm_sqr();
    let den_p = (Complex64::new(ci * eta, 0.0) + ct).norm_sqr();
    if den_s == 0.0 || den_p == 0.0 {
        return (1.0, 1.0);
    }
    let num = 4.0 * eta * ci * ct.re;
    (num / den_s, num / den_p)
}

/// Transmittance for unpolarized light, `(T_s + T_p)/2`.
pub fn transmittance_unpolarized(cos_theta_i: f64, eta: f64) -> f64 {
    let (ts, tp) = transmittance(cos_theta_i, eta);
    0.5 * (ts + tp)
}

/// Retardance on reflection, `Δ = arg(r_p · conj(r_s)) ∈ (−π, π]` (radians): the phase lag of
/// the s wave behind the p wave, i.e. `δs − δp` with `δ` the phase lag (see module doc).
///
/// Under total internal reflection (`eta < 1`, `sin θi > eta`):
/// `tan(Δ/2) = cos θi·√(sin²θi − η²)/sin²θi`, `Δ ∈ [0, π)` (Born & Wolf 7th ed. §1.5.4);
/// n = 1.5 at 45° (`eta = 1/1.5`) gives 36.870°. Edge cases: `0` at the critical angle and at
/// grazing incidence. Below the critical angle (or for `eta > 1`) `r_s` and `r_p` are real and
/// the result is `0` or `π` (their sign difference; `π` between normal incidence and Brewster's
/// angle for external reflection), and `0` if either amplitude vanishes.
pub fn tir_retardance(cos_theta_i: f64, eta: f64) -> f64 {
    let a = fresnel_amplitudes(cos_theta_i, eta);
    (a.r_p * a.r_s.conj()).arg()
}

/// Brewster's angle `atan(eta)` in radians (Born & Wolf §1.5.3; docs/physics.md §1), where `R_p = 0`.
/// Domain: `eta > 0`; also valid for internal reflection (`eta < 1`).
pub fn brewster_angle(eta: f64) -> f64 {
    eta.atan()
}

/// Critical angle `asin(eta)` in radians for `0 < eta < 1`; `None` otherwise (no total internal
/// reflection when entering a denser or equal medium).
pub fn critical_angle(eta: f64) -> Option<f64> {
    (eta > 0.0 && eta < 1.0).then(|| eta.asin())
}

/// Mueller matrix of the reflection, from the incident frame `(s, p_i, k_i)` to the reflected
/// frame `(s, p_r, k_r)` (module doc). It is the Mueller matrix of the Jones matrix
/// `diag(r_s, r_p)`:
///
/// ```text
/// [A  B  0  0]     A = (R_s + R_p)/2,  B = (R_s − R_p)/2,
/// [B  A  0  0]     u + i v = r_s · conj(r_p)
/// [0  0  u  v]
/// [0  0 −v  u]
/// ```
///
/// (Collett, *Field Guide*, "Mueller matrices for reflection and transmission"; Goldstein,
/// *Polarized Light*, ch. on Fresnel equations). At normal incidence this is
/// `R·diag(1, 1, −1, −1)`; under TIR it equals `linear_retarder(π/2, Δ)`.
/// Domain and edge cases as [`fresnel_amplitudes`].
pub fn mueller_reflection(cos_theta_i: f64, eta: f64) -> Mueller {
    fresnel_amplitudes(cos_theta_i, eta).mueller_reflection()
}

/// Mueller matrix of the refraction, from the incident frame `(s, p_i, k_i)` to the transmitted
/// frame `(s, p_t, k_t)`, including the flux factor `η·cos θt/cos θi` so that the entries are
/// power ratios: `A = (T_s + T_p)/2`, `B = (T_s − T_p)/2`, `u = √(T_s T_p)`, `v = 0`
/// (`t_s`, `t_p` are real and positive whenever any power is transmitted), in the layout of
/// [`mueller_reflection`]. For unpolarized incidence `M_r[0][0] + M_t[0][0] = 1`.
/// Edge cases: the zero matrix under TIR and at grazing incidence; identity for `eta == 1`.
///
/// Note: this is the matrix for radiant power (flux). Radiance additionally scales by `η²`
/// (the n² law), which is left to the renderer.
pub fn mueller_transmission(cos_theta_i: f64, eta: f64) -> Mueller {
    let (ts, tp) = transmittance(cos_theta_i, eta);
    sp_mueller(ts, tp, (ts * tp).sqrt(), 0.0)
}

fn sp_mueller(a_s: f64, a_p: f64, u: f64, v: f64) -> Mueller {
    let a = 0.5 * (a_s + a_p);
    let b = 0.5 * (a_s - a_p);
    Mueller([
        [a, b, 0.0, 0.0],
        [b, a, 0.0, 0.0],
        [0.0, 0.0, u, v],
        [0.0, 0.0, -v, u],
    ])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optics::polarization::{
        Jones, Stokes, jones_to_mueller, linear_retarder, rotate_stokes_basis,
    };
    use proptest::prelude::*;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

    fn cosd(deg: f64) -> f64 {
        deg.to_radians().cos()
    }

    /// docs/physics.md §1 table: (θi, Rs(1.5), Rp(1.5), Rs(2.417), Rp(2.417)).
    const TABLE: [(f64, f64, f64, f64, f64); 6] = [
        (0.0, 0.040000, 0.040000, 0.171969, 0.171969),
        (30.0, 0.057796, 0.025249, 0.215189, 0.131731),
        (45.0, 0.092013, 0.008466, 0.282453, 0.079780),
        (60.0, 0.176571, 0.001802, 0.406054, 0.016469),
        (75.0, 0.399356, 0.106765, 0.625371, 0.035629),
        (89.0, 0.939472, 0.868898, 0.968773, 0.830719),
    ];

    #[test]
    fn reflectance_table() {
        // Tabulated to 6 decimals: a correct formula is within 5e-7 (plus rounding).
        for (th, rs15, rp15, rs24, rp24) in TABLE {
            let (rs, rp) = reflectance(cosd(th), 1.5);
            assert!((rs - rs15).abs() < 1e-6, "{th}: Rs {rs} vs {rs15}");
            assert!((rp - rp15).abs() < 1e-6, "{th}: Rp {rp} vs {rp15}");
            let (rs, rp) = reflectance(cosd(th), 2.417);
            assert!((rs - rs24).abs() < 1e-6, "{th}: Rs {rs} vs {rs24}");
            assert!((rp - rp24).abs() < 1e-6, "{th}: Rp {rp} vs {rp24}");
        }
    }

    #[test]
    fn normal_incidence_signs() {
        let a = fresnel_amplitudes(1.0, 1.5);
        assert!((a.r_s.re + 0.2).abs() < 1e-15 && a.r_s.im == 0.0);
        assert!((a.r_p.re - 0.2).abs() < 1e-15 && a.r_p.im == 0.0);
        assert!((a.t_s.re - 0.8).abs() < 1e-15);
        assert!((a.t_p.re - 0.8).abs() < 1e-15);
        // Normal-incidence mirror in Stokes terms: R·diag(1, 1, −1, −1).
        let m = mueller_reflection(1.0, 1.5);
        let expected = Mueller([
            [0.04, 0.0, 0.0, 0.0],
            [0.0, 0.04, 0.0, 0.0],
            [0.0, 0.0, -0.04, 0.0],
            [0.0, 0.0, 0.0, -0.04],
        ]);
        assert!(m.max_abs_diff(&expected) < 1e-15);
    }

    #[test]
    fn amplitudes_satisfy_boundary_conditions() {
        // Tangential E and H continuity in the (s, p, k) basis, checked with explicit vectors,
        // including total internal reflection (complex cos θt).
        for &eta in &[1.5, 2.417, 1.0 / 1.5, 0.4, 4.0] {
            for k in 0..=18 {
                let th = (k as f64 * 5.0).to_radians();
                let ci = th.cos();
                let f = fresnel_amplitudes(ci, eta);
                let ct = f.cos_theta_t;
                let st = Complex64::new(th.sin() / eta, 0.0);
                // Geometry: n = +z, k_i = (sin θi, 0, −cos θi), k_r = (sin θi, 0, cos θi),
                // k_t = (sin θt, 0, −cos θt); common s = normalize(k × n) = (0, −1, 0);
                // p = k × s: p_i = (−cos θi, 0, −sin θi), p_r = (cos θi, 0, −sin θi),
                // p_t = (−cos θt, 0, −sin θt). H ∝ n·k × E, with k × s = p and k × p = −s.
                // s wave: tangential E (along s): 1 + r_s = t_s.
                // Tangential H (x part of n·E_s·p): −cos θi + r_s cos θi = −η t_s cos θt.
                let lhs_e = Complex64::new(1.0, 0.0) + f.r_s;
                assert!((lhs_e - f.t_s).norm() < 1e-12, "s E, eta {eta} th {th}");
                let lhs_h = (Complex64::new(1.0, 0.0) - f.r_s) * ci;
                assert!(
                    (lhs_h - f.t_s * ct * eta).norm() < 1e-12,
                    "s H, eta {eta} th {th}"
                );
                // p wave: tangential E (x part of E_p·p): −cos θi + r_p cos θi = −t_p cos θt.
                // Tangential H (along −s, n·E_p): 1 + r_p = η t_p.
                let lhs_e = (f.r_p - 1.0) * ci;
                assert!(
                    (lhs_e + f.t_p * ct).norm() < 1e-12,
                    "p E, eta {eta} th {th}"
                );
                let lhs_h = f.r_p + 1.0;
                assert!(
                    (lhs_h - f.t_p * eta).norm() < 1e-12,
                    "p H, eta {eta} th {th}"
                );
                // Snell: cos² + sin² = 1 for the transmitted wave.
                assert!((ct * ct + st * st - 1.0).norm() < 1e-12);
                // The transmitted wave exp(i(ωt − k_t·r)) varies with z as exp(i η k0 cos θt z)
                // and lives in z < 0: with Im(cos θt) ≤ 0 it decays away from the interface.
                assert!(ct.im <= 0.0);
            }
        }
    }

    #[test]
    fn brewster_angles() {
        let tb = brewster_angle(1.5);
        assert!((tb.to_degrees() - 56.3099).abs() < 1e-4);
        let (rs, rp) = reflectance(tb.cos(), 1.5);
        assert!(rp < 1e-12, "Rp {rp}");
        assert!((rs - 0.147929).abs() < 1e-6, "Rs {rs}");
        let tb = brewster_angle(2.417);
        assert!((tb.to_degrees() - 67.5234).abs() < 1e-4);
        let (_, rp) = reflectance(tb.cos(), 2.417);
        assert!(rp < 1e-12, "Rp {rp}");
        // At the Brewster angle the p amplitude changes sign (r_p > 0 before, < 0 after).
        assert!(fresnel_amplitudes((tb - 0.01).cos(), 2.417).r_p.re > 0.0);
        assert!(fresnel_amplitudes((tb + 0.01).cos(), 2.417).r_p.re < 0.0);
        // Internal Brewster angle: atan(1/n).
        let tbi = brewster_angle(1.0 / 1.5);
        assert!(reflectance(tbi.cos(), 1.0 / 1.5).1 < 1e-12);
    }

    #[test]
    fn critical_angles() {
        for (n, deg) in [(1.5, 41.8103), (2.417, 24.4397)] {
            let eta = 1.0 / n;
            let tc = critical_angle(eta).expect("eta < 1 has a critical angle");
            assert!(
                (tc.to_degrees() - deg).abs() < 1e-4,
                "{n}: {}",
                tc.to_degrees()
            );
            // Just beyond: total reflection.
            let (rs, rp) = reflectance((tc + 1e-9).cos(), eta);
            assert!((rs - 1.0).abs() < 1e-12 && (rp - 1.0).abs() < 1e-12);
            assert_eq!(transmittance((tc + 1e-9).cos(), eta), (0.0, 0.0));
            assert!(
                refract(
                    DVec3::new((tc + 1e-9).sin(), 0.0, (tc + 1e-9).cos()),
                    DVec3::Z,
                    eta
                )
                .is_none()
            );
            // Well below: partial reflection.
            let (rs, rp) = reflectance((tc - 0.5f64.to_radians()).cos(), eta);
            assert!(rs < 0.75 && rp < 0.5, "{rs} {rp}");
            assert!(
                refract(
                    DVec3::new((tc - 1e-6).sin(), 0.0, (tc - 1e-6).cos()),
                    DVec3::Z,
                    eta
                )
                .is_some()
            );
            // Everything beyond stays at 1.
            for k in 1..20 {
                let th = tc + (FRAC_PI_2 - tc) * k as f64 / 20.0;
                let (rs, rp) = reflectance(th.cos(), eta);
                assert!((rs - 1.0).abs() < 1e-12 && (rp - 1.0).abs() < 1e-12);
            }
        }
        assert_eq!(critical_angle(1.5), None);
        assert_eq!(critical_angle(1.0), None);
    }

    #[test]
    fn degree_of_polarization_at_45_degrees() {
        let u = Stokes::unpolarized(1.0);
        let r = mueller_reflection(cosd(45.0), 1.5) * u;
        let t = mueller_transmission(cosd(45.0), 1.5) * u;
        let dop_r = r.degree_of_polarization();
        let dop_t = t.degree_of_polarization();
        // Exact: Rs = 0.0920133630, Rp = 0.0084664600 give (Rs − Rp)/(Rs + Rp) = 0.831479.
        // docs/physics.md §1 lists 0.83149, which is what the table's *rounded* Rs, Rp (0.092013,
        // 0.008466) give (0.831487); the sheet's last digit is off by one. We test the exact
        // value tightly and the sheet value to 1.5e-5.
        assert!((dop_r - 0.831479).abs() < 1e-6, "{dop_r}");
        assert!((dop_r - 0.83149).abs() < 1.5e-5, "{dop_r}");
        let from_rounded_table: f64 = (0.092013 - 0.008466) / (0.092013 + 0.008466);
        assert!((from_rounded_table - 0.83149).abs() < 5e-6);
        // Transmitted: (Rs − Rp)/(2 − Rs − Rp) = 0.043983; sheet 0.04398.
        assert!((dop_t - 0.04398).abs() < 5e-6, "{dop_t}");
        // Reflected light is s-polarized (S1 > 0 in the (s, p) frame), transmitted p-polarized.
        assert!(r.0[1] > 0.0 && t.0[1] < 0.0);
        assert!((r.0[0] + t.0[0] - 1.0).abs() < 1e-14);
    }

    #[test]
    fn robustness() {
        // eta -> 1: R -> 0 smoothly, no NaN.
        for &eta in &[1.0, 1.0 + 1e-12, 1.0 - 1e-12, 1.0 + 1e-6] {
            for k in 0..=10 {
                let ci = k as f64 / 10.0;
                let (rs, rp) = reflectance(ci, eta);
                let (ts, tp) = transmittance(ci, eta);
                assert!(rs.is_finite() && rp.is_finite() && ts.is_finite() && tp.is_finite());
                assert!((rs + ts - 1.0).abs() < 1e-12 && (rp + tp - 1.0).abs() < 1e-12);
                if ci >= 0.1 {
                    // First order in Δ = η − 1: |r| ≈ Δ/(2 cos²θi); allow a factor 2.
                    let bound = ((eta - 1.0) / (ci * ci)).powi(2);
                    assert!(rs <= bound && rp <= bound, "eta {eta} ci {ci}: {rs} {rp}");
                }
                assert!(tir_retardance(ci, eta).is_finite());
                assert!(
                    mueller_reflection(ci, eta)
                        .0
                        .iter()
                        .flatten()
                        .all(|v| v.is_finite())
                );
            }
        }
        assert_eq!(reflectance(0.0, 1.0), (0.0, 0.0));
        assert_eq!(transmittance(0.0, 1.0), (1.0, 1.0));
        // Grazing incidence: R -> 1.
        for &eta in &[1.5, 2.417, 4.0, 1.0 / 1.5, 1.0 + 1e-6] {
            let (rs, rp) = reflectance(0.0, eta);
            assert!(
                (rs - 1.0).abs() < 1e-12 && (rp - 1.0).abs() < 1e-12,
                "{eta}"
            );
            let (rs, rp) = reflectance(1e-7, eta);
            assert!(rs > 0.99 && rp > 0.99, "{eta}: {rs} {rp}");
        }
        // Clamping.
        assert_eq!(reflectance(1.7, 1.5), reflectance(1.0, 1.5));
        assert_eq!(reflectance(-0.3, 1.5), reflectance(0.0, 1.5));
        // Large index: normal incidence R = ((η−1)/(η+1))².
        let (rs, rp) = reflectance(1.0, 4.0);
        assert!((rs - 0.36).abs() < 1e-15 && (rp - 0.36).abs() < 1e-15);
        // Invalid eta: NaN, not a panic.
        assert!(reflectance(0.5, 0.0).0.is_nan());
        assert!(reflectance(0.5, f64::NAN).0.is_nan());
        assert!(transmittance(0.5, -1.0).0.is_nan());
        assert!(refract(DVec3::Z, DVec3::Z, 0.0).is_none());
    }

    #[test]
    fn inside_reflectance_equals_outside_reflectance_at_the_refracted_angle() {
        // Stokes relations / reciprocity: R(θt, 1/η) = R(θi, η).
        for k in 1..18 {
            let th = (k as f64 * 5.0).to_radians();
            let eta = 1.5;
            let ct = fresnel_amplitudes(th.cos(), eta).cos_theta_t.re;
            let a = reflectance(th.cos(), eta);
            let b = reflectance(ct, 1.0 / eta);
            assert!((a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12);
        }
    }

    proptest! {
        #[test]
        fn energy_is_conserved(ci in 0.0f64..=1.0, eta in 0.2f64..5.0) {
            let (rs, rp) = reflectance(ci, eta);
            let (ts, tp) = transmittance(ci, eta);
            prop_assert!((rs + ts - 1.0).abs() < 1e-12, "s: {} + {}", rs, ts);
            prop_assert!((rp + tp - 1.0).abs() < 1e-12, "p: {} + {}", rp, tp);
            prop_assert!((0.0..=1.0 + 1e-12).contains(&rs) && (0.0..=1.0 + 1e-12).contains(&rp));
            let mr = mueller_reflection(ci, eta);
            let mt = mueller_transmission(ci, eta);
            prop_assert!((mr.0[0][0] + mt.0[0][0] - 1.0).abs() < 1e-12);
            // Also for fully polarized input of any state: output power ≤ input, sum = input.
            let s = Stokes([1.0, 0.6, -0.0, 0.8]);
            let out = (mr * s).0[0] + (mt * s).0[0];
            prop_assert!((out - 1.0).abs() < 1e-12);
        }

        #[test]
        fn refract_obeys_snell(theta in 0.0f64..1.5, phi in 0.0f64..std::f64::consts::TAU, eta in 0.3f64..4.0) {
            let n = DVec3::new(0.3, -0.5, 0.8).normalize();
            let x = frame_basis(n);
            let y = n.cross(x);
            let wi = theta.cos() * n + theta.sin() * (phi.cos() * x + phi.sin() * y);
            match refract(wi, n, eta) {
                Some(wt) => {
                    prop_assert!((wt.length() - 1.0).abs() < 1e-12);
                    prop_assert!(wt.dot(n) <= 0.0);
                    // n_i sin θi = n_t sin θt, and coplanarity.
                    let sin_t = wt.cross(n).length();
                    prop_assert!((theta.sin() - eta * sin_t).abs() < 1e-12);
                    prop_assert!(wt.dot(wi.cross(n)).abs() < 1e-12);
                    let ct = fresnel_amplitudes(theta.cos(), eta).cos_theta_t;
                    prop_assert!((ct.re - (-wt.dot(n))).abs() < 1e-12 && ct.im == 0.0);
                    // Reversibility: light coming back along −wt (so pbrt's `wi` is wt, on the
                    // other side of n) leaves along wi. Skipped for grazing transmission, where
                    // rounding can flip the TIR test.
                    if -wt.dot(n) > 1e-3 {
                        let back = refract(wt, n, eta);
                        prop_assert!(back.is_some());
                        if let Some(b) = back {
                            prop_assert!((b - wi).length() < 1e-9);
                        }
                    }
                    // Common s axis for the incident, reflected and transmitted waves.
                    let s_i = s_axis(-wi, n);
                    let s_r = s_axis(reflect(wi, n), n);
                    let s_t = s_axis(wt, n);
                    prop_assert!((s_i - s_r).length() < 1e-9 && (s_i - s_t).length() < 1e-9);
                }
                None => prop_assert!(theta.sin() > eta - 1e-12),
            }
        }
    }

    #[test]
    fn tir_retardance_values() {
        // n = 1.5 at 45° from inside: 36.870°.
        let d = tir_retardance(cosd(45.0), 1.0 / 1.5).to_degrees();
        assert!((d - 36.870).abs() < 5e-4, "{d}");
        // Against the closed form over the TIR range.
        for &n in &[1.5f64, 1.51, 2.417] {
            let eta = 1.0 / n;
            let tc = eta.asin();
            for k in 1..40 {
                let th = tc + (FRAC_PI_2 - tc) * k as f64 / 40.0;
                let s2 = th.sin().powi(2);
                let closed = 2.0 * (th.cos() * (s2 - eta * eta).sqrt() / s2).atan();
                assert!((tir_retardance(th.cos(), eta) - closed).abs() < 1e-12);
                // |r| = 1 under TIR.
                let f = fresnel_amplitudes(th.cos(), eta);
                assert!((f.r_s.norm() - 1.0).abs() < 1e-12 && (f.r_p.norm() - 1.0).abs() < 1e-12);
                // The reflection is a linear retarder with its fast axis along p.
                let m = mueller_reflection(th.cos(), eta);
                let r = linear_retarder(FRAC_PI_2, tir_retardance(th.cos(), eta));
                assert!(m.max_abs_diff(&r) < 1e-12);
            }
        }
        // Edges: 0 at the critical angle and at grazing incidence.
        let tc = (1.0f64 / 1.5).asin();
        assert!(tir_retardance(tc.cos(), 1.0 / 1.5).abs() < 1e-12);
        assert!(tir_retardance(0.0, 1.0 / 1.5).abs() < 1e-12);
    }

    #[test]
    fn fresnel_rhomb() {
        let eta = 1.0 / 1.51;
        let d = tir_retardance(cosd(54.62), eta).to_degrees();
        assert!((d - 45.0).abs() < 0.01, "{d}");
        // Solve Δ(θ) = 45° on the branch above the maximum (51.3°): 54.62° to 0.01°.
        let (mut lo, mut hi) = (52.0f64, 60.0f64);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if tir_retardance(cosd(mid), eta).to_degrees() > 45.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        assert!((lo - 54.62).abs() < 0.01, "{lo}");
        // Two reflections turn linear light at 45° to the plane of incidence into circular.
        let m = mueller_reflection(cosd(lo), eta);
        let out = m * m * Stokes::linear(1.0, FRAC_PI_4);
        assert!((out.0[3] / out.0[0]).abs() > 0.9999, "{out:?}");
        assert!((out.0[0] - 1.0).abs() < 1e-12);
        // At exactly 54.62° (the rounded textbook angle) it is still circular to 1e-4.
        let m = mueller_reflection(cosd(54.62), eta);
        let out = m * m * Stokes::linear(1.0, FRAC_PI_4);
        assert!((out.0[3] / out.0[0]).abs() > 0.9999);
        // Intensity-only quantities are blind to this: both reflections have R_s = R_p = 1.
        let (rs, rp) = reflectance(cosd(54.62), eta);
        assert!((rs - 1.0).abs() < 1e-15 && (rp - 1.0).abs() < 1e-15);
    }

    #[test]
    fn fresnel_rhomb_with_explicit_geometry() {
        // The same rhomb traced with vectors: frames follow the beam and the reference axes are
        // converted with rotate_stokes_basis, so this also tests that the (s, p) frames of
        // successive reflections line up.
        let eta = 1.0 / 1.51;
        let th = 54.6231f64.to_radians();
        // First face normal +z (inside the glass is z < 0 ... the wave comes from inside, so the
        // normal on the incident side points into the glass: n1 = −z). Beam travels with +z part.
        let k0 = DVec3::new(th.sin(), 0.0, th.cos());
        let n1 = -DVec3::Z;
        let k1 = reflect(-k0, n1);
        // Second face parallel to the first: normal on the incident side is +z.
        let n2 = DVec3::Z;
        let k2 = reflect(-k1, n2);
        assert!((k2 - k0).length() < 1e-12);
        // Input: linear at 45° to the plane of incidence, expressed in the canonical frame.
        let s0 = s_axis(k0, n1);
        let input_sp = Stokes::linear(1.0, FRAC_PI_4);
        let input = rotate_stokes_basis(k0, s0, frame_basis(k0)) * input_sp;
        let m1 = rotate_stokes_basis(k1, s_axis(k1, n1), frame_basis(k1))
            * mueller_reflection(-k0.dot(n1), eta)
            * rotate_stokes_basis(k0, frame_basis(k0), s0);
        let s2 = s_axis(k1, n2);
        let m2 = rotate_stokes_basis(k2, s_axis(k2, n2), frame_basis(k2))
            * mueller_reflection(-k1.dot(n2), eta)
            * rotate_stokes_basis(k1, frame_basis(k1), s2);
        let out = m2 * m1 * input;
        assert!((out.0[3] / out.0[0]).abs() > 0.9999, "{out:?}");
    }

    #[test]
    fn normal_incidence_reflection_is_continuous_in_world_frames() {
        // Expressed in the canonical frames of the incident and reflected beams, the reflection
        // Mueller matrix at exact normal incidence (fallback s axis) must agree with the limit of
        // near-normal incidence from any azimuth.
        let n = DVec3::new(0.2, 0.3, 0.9).normalize();
        let world = |k_in: DVec3| {
            let k_r = reflect(-k_in, n);
            let s = s_axis(k_in, n);
            rotate_stokes_basis(k_r, s, frame_basis(k_r))
                * mueller_reflection(-k_in.dot(n), 1.5)
                * rotate_stokes_basis(k_in, frame_basis(k_in), s)
        };
        let m0 = world(-n);
        let x = frame_basis(n);
        let y = n.cross(x);
        for k in 0..8 {
            let phi = k as f64 * 0.8;
            let t: f64 = 1e-6;
            let k_in = -(t.cos() * n + t.sin() * (phi.cos() * x + phi.sin() * y));
            // The matrices differ by O(t) (the frames tilt with the beam); an inconsistent
            // fallback axis would differ by O(R) ≈ 0.04.
            let d = world(k_in).max_abs_diff(&m0);
            assert!(d < 1e-6, "azimuth {phi}: {d}");
        }
    }

    #[test]
    fn mueller_matrices_match_jones() {
        for &eta in &[1.5, 2.417, 1.0 / 1.5] {
            for k in 0..=18 {
                let ci = cosd(k as f64 * 5.0);
                let f = fresnel_amplitudes(ci, eta);
                let z = Complex64::new(0.0, 0.0);
                let jr: Jones = [[f.r_s, z], [z, f.r_p]];
                assert!(jones_to_mueller(jr).max_abs_diff(&mueller_reflection(ci, eta)) < 1e-12);
                // Transmission with the amplitude flux factor √(η Re cos θt / cos θi).
                if ci > 0.0 {
                    let g = (eta * f.cos_theta_t.re / ci).sqrt();
                    let jt: Jones = [[f.t_s * g, z], [z, f.t_p * g]];
                    let mt = mueller_transmission(ci, eta);
                    assert!(
                        jones_to_mueller(jt).max_abs_diff(&mt) < 1e-12,
                        "eta {eta} k {k}"
                    );
                }
            }
        }
    }
}
