//! The crystal and the media: a uniaxial crystal's indices, ray directions and
//! eigen-polarisations, its pleochroic absorption, and the medium on either side of an interface.

use glam::DVec3;
use num_complex::Complex64;

use super::complex::{Amp, ccross, cdot_r, cnorm_sqr, cnormalize, cscale, csub, cv};

/// |k̂ × c| below which o and e are treated as degenerate (k along the optic axis).
const AXIS_EPS: f64 = 1e-7;

/// The two eigenwaves of a uniaxial crystal.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CrystalMode {
    /// Ordinary wave: E ⊥ c, index n_o in every direction.
    O,
    /// Extraordinary wave: E in the (k, c) plane, index n(θ) between n_o and n_e.
    E,
}

/// A uniaxial crystal at one wavelength.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Uniaxial {
    /// Ordinary index (E ⊥ c).
    pub n_o: f64,
    /// Extraordinary principal index (E ∥ c).
    pub n_e: f64,
    /// Unit optic axis c (its sign is irrelevant physically; it fixes the sign of E_o, E_e).
    pub axis: DVec3,
}

impl Uniaxial {
    /// Crystal with the axis normalised (a zero axis gives +z).
    pub fn new(n_o: f64, n_e: f64, axis: DVec3) -> Self {
        Self {
            n_o,
            n_e,
            axis: axis.try_normalize().unwrap_or(DVec3::Z),
        }
    }

    /// e-wave index for a wave normal at angle θ to the axis:
    /// 1/n² = cos²θ/n_o² + sin²θ/n_e² (\[BW\] §15.3.2). `cos_theta` in [−1, 1] (clamped).
    pub fn n_e_of_theta(&self, cos_theta: f64) -> f64 {
        let c2 = (cos_theta * cos_theta).min(1.0);
        let s2 = 1.0 - c2;
        self.n_o * self.n_e / (self.n_e * self.n_e * c2 + self.n_o * self.n_o * s2).sqrt()
    }

    /// Index of `mode` for wave normal `k` (any length, non-zero).
    pub fn index(&self, mode: CrystalMode, k: DVec3) -> f64 {
        match mode {
            CrystalMode::O => self.n_o,
            CrystalMode::E => self.n_e_of_theta(k.normalize().dot(self.axis)),
        }
    }

    /// Relative permittivity applied to a vector: ε v = n_o² v + (n_e² − n_o²)(v·c)c.
    pub fn permittivity(&self, v: DVec3) -> DVec3 {
        let d = self.n_e * self.n_e - self.n_o * self.n_o;
        self.n_o * self.n_o * v + d * v.dot(self.axis) * self.axis
    }

    /// Inverse permittivity: ε⁻¹ v = v/n_o² + (1/n_e² − 1/n_o²)(v·c)c.
    pub fn inverse_permittivity(&self, v: DVec3) -> DVec3 {
        let io = 1.0 / (self.n_o * self.n_o);
        let ie = 1.0 / (self.n_e * self.n_e);
        io * v + (ie - io) * v.dot(self.axis) * self.axis
    }

    fn inverse_permittivity_c<A: Amp>(&self, v: [A; 3]) -> [A; 3] {
        let io = 1.0 / (self.n_o * self.n_o);
        let ie = 1.0 / (self.n_e * self.n_e);
        let vc = cdot_r(v, self.axis) * (ie - io);
        let c = self.axis;
        [
            v[0] * io + vc * c.x,
            v[1] * io + vc * c.y,
            v[2] * io + vc * c.z,
        ]
    }

    /// Unit ray (Poynting) direction of the e-wave with wave normal `k`:
    /// S ∝ ε k = n_o² k + (n_e² − n_o²)(k·c)c (derived in the module doc), so that
    /// tan θ_S = (n_o/n_e)² tan θ_k and S·k > 0.
    pub fn e_ray_direction(&self, k: DVec3) -> DVec3 {
        self.permittivity(k.normalize()).normalize()
    }

    /// Unit ray direction of `mode` (k itself for the o-wave).
    pub fn ray_direction(&self, mode: CrystalMode, k: DVec3) -> DVec3 {
        match mode {
            CrystalMode::O => k.normalize(),
            CrystalMode::E => self.e_ray_direction(k),
        }
    }

    /// Inverse of [`Self::e_ray_direction`]: the e-wave normal whose energy travels along the
    /// unit ray `s` (k ∝ ε⁻¹ s). A renderer that follows rays needs this to resume phase
    /// matching at the next interface.
    pub fn e_wave_normal_from_ray(&self, s: DVec3) -> DVec3 {
        self.inverse_permittivity(s.normalize()).normalize()
    }

    /// Signed walk-off ρ = θ_S − θ_k (radians) of the e-wave whose normal makes angle θ with the
    /// axis: tan ρ = (n_o² − n_e²) tanθ/(n_e² + n_o² tan²θ). Positive (ray farther from the
    /// axis than the normal) for negative crystals (n_e < n_o). Uses |cos θ| (the axis is a line).
    pub fn walk_off_angle(&self, cos_theta: f64) -> f64 {
        let c = cos_theta.abs().min(1.0);
        let s = (1.0 - c * c).sqrt();
        let (o2, e2) = (self.n_o * self.n_o, self.n_e * self.n_e);
        ((o2 - e2) * s * c).atan2(e2 * c * c + o2 * s * s)
    }

    /// Largest |walk-off|: tan ρ_max = |n_o² − n_e²|/(2 n_o n_e), reached at tan θ = n_e/n_o.
    pub fn max_walk_off_angle(&self) -> f64 {
        ((self.n_o * self.n_o - self.n_e * self.n_e).abs() / (2.0 * self.n_o * self.n_e)).atan()
    }

    /// Unit o-wave polarisation E_o = normalize(k × c). When k ∥ c (|k̂ × c| < 10⁻⁷) the
    /// deterministic fallback `k̂.any_orthonormal_vector()` is returned.
    pub fn o_polarization(&self, k: DVec3) -> DVec3 {
        let k = k.normalize();
        let v = k.cross(self.axis);
        if v.length() < AXIS_EPS {
            k.any_orthonormal_vector()
        } else {
            v.normalize()
        }
    }

    /// Unit e-wave polarisation E_e = normalize(ε⁻¹ D_e), D_e ∝ k × E_o = k × (k × c); E_e lies in
    /// the (k, c) plane, ⊥ the ray direction, and (E_o, E_e, k) is right-handed when n_o = n_e.
    /// Uses the same fallback as [`Self::o_polarization`] along the axis.
    pub fn e_polarization(&self, k: DVec3) -> DVec3 {
        let k = k.normalize();
        self.inverse_permittivity(k.cross(self.o_polarization(k)))
            .normalize()
    }

    /// Unit displacement vector D = εE of `mode` (always ⊥ k).
    pub fn displacement(&self, mode: CrystalMode, k: DVec3) -> DVec3 {
        let e = match mode {
            CrystalMode::O => self.o_polarization(k),
            CrystalMode::E => self.e_polarization(k),
        };
        self.permittivity(e).normalize()
    }

    /// |N × c| < AXIS_EPS |N|, compared squared (no square roots; three calls per event).
    pub(super) fn near_axis<A: Amp>(&self, n_vec: [A; 3]) -> bool {
        cnorm_sqr(ccross(n_vec, cv(self.axis))) < AXIS_EPS * AXIS_EPS * cnorm_sqr(n_vec)
    }

    /// Complex unit field of an eigenwave with refractive vector `n_vec`. `fallback` selects
    /// the degenerate basis (E_o = s, E_e ∝ ε⁻¹(N × s)).
    pub(super) fn mode_field<A: Amp>(
        &self,
        mode: CrystalMode,
        n_vec: [A; 3],
        s: DVec3,
        fallback: bool,
    ) -> [A; 3] {
        match (mode, fallback) {
            (CrystalMode::O, true) => cv(s),
            (CrystalMode::E, true) => cnormalize(self.inverse_permittivity_c(ccross(n_vec, cv(s)))),
            (CrystalMode::O, false) => cnormalize(ccross(n_vec, cv(self.axis))),
            (CrystalMode::E, false) => {
                // E_e ∝ (N·c)N − n_o² c  (= n_o²n² ε⁻¹(k × (k × c)) for real N).
                let nc = cdot_r(n_vec, self.axis);
                let a = cscale(n_vec, nc);
                let b = cv::<A>(self.axis * (self.n_o * self.n_o));
                cnormalize(csub(a, b))
            }
        }
    }
}

/// An optical medium on one side of an interface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Medium {
    /// Isotropic, real refractive index.
    Isotropic(f64),
    /// Uniaxial crystal.
    Uniaxial(Uniaxial),
}

impl Medium {
    /// Index of `mode` along wave normal `k` (for an isotropic medium both modes coincide).
    pub fn index(&self, mode: CrystalMode, k: DVec3) -> f64 {
        match self {
            Medium::Isotropic(n) => *n,
            Medium::Uniaxial(x) => x.index(mode, k),
        }
    }

    /// Unit ray direction of `mode` with wave normal `k`.
    pub fn ray_direction(&self, mode: CrystalMode, k: DVec3) -> DVec3 {
        match self {
            Medium::Isotropic(_) => k.normalize(),
            Medium::Uniaxial(x) => x.ray_direction(mode, k),
        }
    }

    /// [`Self::ray_direction`] for a wave normal already of unit length: without normalising
    /// it again (an isotropic or ordinary wave's ray is `k` itself).
    pub(super) fn ray_direction_unit(&self, mode: CrystalMode, k: DVec3) -> DVec3 {
        match (self, mode) {
            (Medium::Uniaxial(x), CrystalMode::E) => x.permittivity(k).normalize(),
            _ => k,
        }
    }

    /// Normal component q of N = t + q d for `mode` (t ⊥ d, d unit), choosing the root whose
    /// energy flows along +d, or which decays along +d; `true` when propagating.
    pub(super) fn normal_component(
        &self,
        mode: CrystalMode,
        t: DVec3,
        d: DVec3,
    ) -> (Complex64, bool) {
        let (a, b, c) = match (self, mode) {
            (Medium::Isotropic(n), _) => (1.0, 0.0, t.length_squared() - n * n),
            (Medium::Uniaxial(x), CrystalMode::O) => (1.0, 0.0, t.length_squared() - x.n_o * x.n_o),
            (Medium::Uniaxial(x), CrystalMode::E) => {
                let (o2, e2) = (x.n_o * x.n_o, x.n_e * x.n_e);
                let delta = e2 - o2;
                let gamma = d.dot(x.axis);
                let tau = t.dot(x.axis);
                (
                    o2 + delta * gamma * gamma,
                    delta * tau * gamma,
                    o2 * t.length_squared() + delta * tau * tau - o2 * e2,
                )
            }
        };
        let disc = b * b - a * c;
        if disc >= 0.0 {
            let r = disc.sqrt();
            let q = if b > 0.0 { c / (-b - r) } else { (-b + r) / a };
            (q.into(), true)
        } else {
            (Complex64::new(-b / a, (-disc).sqrt() / a), false)
        }
    }
}
