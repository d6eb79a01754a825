//! Uniaxial crystals: wave normals, ray (energy) directions, eigen-polarisations, refraction and
//! reflection at a plane interface, the full interface amplitude problem, and pleochroic
//! absorption.
//!
//! # References
//!
//! * **\[BW\]** M. Born, E. Wolf, *Principles of Optics*, 7th ed. (Cambridge 1999).
//!   §1.5.2 Fresnel formulae (isotropic r∥, r⊥, t∥, t⊥: the convention used for s and p here);
//!   ch. 15 "Optics of crystals": §15.2 structure of a plane wave in an anisotropic medium
//!   (D ⊥ k, E ⊥ S, phase and ray velocities, Fresnel's equation of wave normals), §15.3.2 light
//!   propagation in uniaxial crystals (ordinary and extraordinary waves, the index ellipsoid
//!   form of n(θ)), §15.3.4 refraction in crystals.
//! * **\[YY\]** A. Yariv, P. Yeh, *Optical Waves in Crystals* (Wiley 1984), ch. 4 "Electromagnetic
//!   propagation in anisotropic media": plane-wave eigenmodes from k × (k × E) + ω²μεE = 0, the
//!   normal (index) surface, uniaxial o and e waves, the Poynting vector and walk-off, double
//!   refraction at a boundary (conservation of the tangential wave vector).
//! * **\[L91\]** J. Lekner, "Reflection and refraction by uniaxial crystals", J. Phys.: Condens.
//!   Matter 3 (1991) 6121: explicit o and e field vectors for s or p incidence on an arbitrary
//!   crystal face, the amplitudes r_ss, r_sp, r_ps, r_pp, t_so, t_se, t_po, t_pe; §5.4 the
//!   normal-incidence case (re-derived in Lekner, J. Phys.: Condens. Matter 4 (1992) 1387).
//! * **\[S87\]** M. C. Simon, "Ray tracing formulas for monoaxial optical components",
//!   Appl. Opt. 26 (1987) 3878: the quadratic for the normal component of the e-wave vector.
//! * **\[WW08\]** A. Weidlich, A. Wilkie, "Realistic rendering of birefringency in uniaxial
//!   crystals", ACM Trans. Graph. 27(1) (2008): the renderer's use of o/e branches,
//!   ray directions and per-mode Fresnel factors.
//! * gemscope `physics.md` §3 (worked numbers reproduced by the tests of this module).
//!
//! Provenance of the citations: the Lekner 1991 content and its §5.4 were checked against the
//! paper's abstract and Lekner 1992's introduction; the Born & Wolf, Yariv & Yeh, Simon and
//! Weidlich & Wilkie section numbers and titles are from memory and were **not** checked against
//! the texts on this machine, and no equation numbers could be checked at all. Every formula is
//! therefore stated and derived here in full (not cited by equation number) and tested.
//!
//! # Units and notation
//!
//! Plane waves are `E exp(i k₀ N·r − iωt)` with k₀ = ω/c₀ and the *refractive vector*
//! N = n k̂ (complex for evanescent waves). With μ = μ₀ everywhere and fields in reduced units
//! (H̃ = Z₀H, D̃ = D/ε₀), Maxwell's curl equations become
//!
//! ```text
//!   H̃ = N × E,        D̃ = ε E = −N × H̃ = −N × (N × E),
//!   ε = n_o² I + (n_e² − n_o²) c cᵀ                     (relative permittivity, c = optic axis)
//! ```
//!
//! and the time-averaged Poynting vector is S = ½ Re(E × H*) = (1/2Z₀) Re(E × (N × E)*).
//! Only ratios of S·ν enter flux fractions, so the constant 1/(2Z₀) is dropped.
//!
//! # Uniaxial plane waves (derivations)
//!
//! * **o-wave**: E ⊥ c. Then εE = n_o²E and the wave equation gives N·N = n_o² for any
//!   direction; E ⊥ N and E ⊥ c, so E_o ∝ k × c.
//! * **e-wave**: try E = αc + βN in (N·E)N − (N·N)E + εE = 0. The N-component gives
//!   β = −α(N·c)/n_o², the c-component then requires Nᵀ ε N = n_o² n_e², i.e.
//!   `(N·c)²/n_o² + |N × c|²/n_e² = 1`, which for N = n k̂ at angle θ to c is
//!   **1/n(θ)² = cos²θ/n_o² + sin²θ/n_e²** (\[BW\] §15.3.2). Hence
//!   `E_e ∝ (N·c)N − n_o² c` (valid for complex N as well). For real N this equals, up to the
//!   positive factor n_o²n², ε⁻¹ D with D ∝ k × (k × c) = −(k × c) × k: the brief's route
//!   "D ∝ (k×c)×k, E = ε⁻¹D" (sign chosen so that (E_o, E_e, k) is right-handed when
//!   n_o = n_e). H_e ∝ N × c ∥ E_o, so D_e ∝ k × E_o and D_e ⊥ D_o for a common k.
//! * **Ray direction**: for real N and E, S ∝ E × (N × E) = N|E|² − E(E·N). S ⊥ E and S ⊥ H.
//!   The vector εk is also ⊥ E (since (εk)·E = k·(εE) = k·D = 0) and lies in the (k, c) plane,
//!   which is ⊥ H_e ∥ k × c; two vectors ⊥ both E and H are parallel, and k·S > 0, k·εk > 0,
//!   so **S ∝ ε k = n_o² k + (n_e² − n_o²)(k·c) c** — the permittivity, not its inverse
//!   (the inverse maps back: k ∝ ε⁻¹ S). In components along (c, c⊥):
//!   tan θ_S = (n_o/n_e)² tan θ_k, and the walk-off ρ = θ_S − θ_k obeys
//!   tan ρ = (n_o² − n_e²) tan θ / (n_e² + n_o² tan²θ), maximal at tan θ = n_e/n_o with
//!   tan ρ_max = |n_o² − n_e²| / (2 n_o n_e).
//! * **Flux of a unit-|E| e-wave** (not n|E|²): for real unit E, E × (N × E) = n(k̂ − (k̂·E)E),
//!   the projection of n k̂ perpendicular to E; since E is at 90° − ρ from k̂, |S| = n cos ρ
//!   (in units of 1/(2Z₀)), and the normal flux is S·ν = N·ν − (E·N)(E·ν). The solver evaluates
//!   Re(E × (N × E)*)·ν for every mode, which is exact for all media and polarisations, from the
//!   tangential components of E and H̃ = N × E that the boundary conditions use anyway:
//!   Re(E_s H̃*_e₂ − E_e₂ H̃*_s) with e₂ = ν × s.
//!
//! # Refraction (normal component of N)
//!
//! The tangential part T of N is continuous across the interface (\[YY\] ch. 4; phase matching).
//! With unit normal d pointing away from the interface into the medium where the wave lives,
//! N = T + q d. For the o-wave (and isotropic media) q² = n² − |T|². For the e-wave (\[S87\])
//! substituting into Nᵀ ε N = n_o² n_e² gives, with Δ = n_e² − n_o², γ = d·c, τ = T·c:
//!
//! ```text
//!   A q² + 2 b q + C = 0,   A = n_o² + Δγ²,  b = Δτγ,  C = n_o²|T|² + Δτ² − n_o²n_e².
//! ```
//!
//! **Root choice by energy, not by k·d.** The normal component of the (unnormalised) ray
//! vector εN is (εN)·d = A q + b, and the two roots q± = (−b ± √(b² − AC))/A give
//! (εN)·d = ±√(b² − AC). So the root that carries energy away from the interface is always q₊
//! (the larger root along d, since A > 0), even when q₊ < 0, i.e. when the wave *normal* points
//! back towards the interface. For an axis oblique to the surface the two roots can have the
//! same sign (the index ellipse is tilted): if both are negative a "k·d > 0" rule finds no root,
//! if both are positive it is ambiguous and the smaller one sends energy *into* the interface;
//! either way energy balance breaks (a test constructs the backward case). When b² < AC the mode
//! is evanescent; the principal complex square root gives Im q > 0, i.e. decay away from the
//! interface — the same formula q₊. q₊ is evaluated without cancellation as C/(−b − √D) when
//! b > 0.
//!
//! # Interface amplitudes
//!
//! Unknowns: two reflected modes (in the incident medium, d = −ν) and two transmitted modes
//! (d = +ν). Continuity of the tangential components (along s and ν × s) of E and H̃ = N × E
//! gives a 4×4 complex linear system, solved by Gaussian elimination with partial pivoting, for
//! each incident column (unit s and unit p, or the single incident crystal eigenwave).
//! Evanescent modes enter with complex N (so the system stays 4×4) and are reported with zero
//! flux. When every wave propagates, N, the fields and the system are real, and the same
//! elimination runs in `f64`; total internal reflection at an isotropic medium keeps the
//! crystal's columns real and writes the evanescent s and p columns in closed form (see
//! `Amp` and `solve_tir`; both tested equal to the complex solve). For any two distinct
//! eigenmodes of one medium the cross terms of the normal flux vanish (Σ|a_m|²F_m is
//! conserved), which is what makes incoherent branch selection by flux valid.
//!
//! # Conventions (sign and frame)
//!
//! * ν (`InterfaceResult::normal`) is the unit interface normal oriented along the incident
//!   *energy* flow (S_in·ν > 0), i.e. into the `to` medium, whatever sign the caller's normal has.
//! * s = normalize(T × ν) = normalize(k_in × ν); at exactly normal incidence (T = 0) the
//!   deterministic fallback `ν.any_orthonormal_vector()` is used. Every isotropic wave (incident,
//!   reflected, transmitted) has p = k̂ × s, so (s, p, k̂) is right-handed for each wave. This
//!   reproduces Born & Wolf §1.5.2: r_p = (n₂cosθᵢ − n₁cosθₜ)/(n₂cosθᵢ + n₁cosθₜ),
//!   r_s = (n₁cosθᵢ − n₂cosθₜ)/(n₁cosθᵢ + n₂cosθₜ), t_s = 2n₁cosθᵢ/(n₁cosθᵢ + n₂cosθₜ),
//!   t_p = 2n₁cosθᵢ/(n₂cosθᵢ + n₁cosθₜ); so r_p = −r_s at normal incidence.
//! * Crystal eigen-polarisations: E_o = normalize(k × c), E_e = normalize(ε⁻¹(k × E_o)), both
//!   real for propagating waves; they change sign with c → −c (the amplitudes change sign with
//!   them, fluxes do not). Within |k̂ × c| < 10⁻⁷ (k along the axis, where o and e are
//!   degenerate) both are replaced by E_o = s, E_e ∝ ε⁻¹(k × s).
//! * Amplitudes are complex E-field amplitudes for a unit-|E| incident column. Jones vectors are
//!   (E_s, E_p) in the (s, p) basis above; Stokes: S1 = |E_s|² − |E_p|², S2 = 2Re(E_s* E_p),
//!   S3 = 2Im(E_s* E_p). With e^{−iωt}, S3 > 0 means E turns from s towards p, i.e.
//!   counter-clockwise for an observer looking back at the source (left-handed in Born & Wolf's
//!   naming); map onto the renderer's own handedness convention once, where it is defined.
//! * Mode order in [`InterfaceResult::modes`]: `[reflected S/O, reflected P/E, transmitted S/O,
//!   transmitted P/E]`.
//!
//! # Usage (renderer)
//!
//! ```
//! use glam::DVec3;
//! use num_complex::Complex64;
//! use gemscope::optics::uniaxial::*;
//!
//! let c = DVec3::new(0.7, 0.0, 0.7).normalize();
//! let calcite = Uniaxial::new(1.65834, 1.48613, c);
//! let wi = DVec3::new(0.3, 0.1, -0.95).normalize(); // ray from air onto the +z face
//! let ev = interface(wi, DVec3::Z, IncidentWave::Isotropic(1.0), &Medium::Uniaxial(calcite))
//!     .expect("not grazing");
//! let (o, e) = (ev.modes[2], ev.modes[3]); // TransmittedO, TransmittedE: follow .ray, keep .k
//! let unpolarised = ev.flux_fractions_stokes([1.0, 0.0, 0.0, 0.0]); // [R_s, R_p, T_o, T_e]
//! let jones = [Complex64::new(1.0, 0.0), Complex64::new(0.0, 1.0)]; // in the (ev.s, p) frame
//! let t_e = e.flux_fraction(jones); // = |e.flux_row · J|² / |J|²
//! let alpha_e = alpha_for_mode(0.1, 0.3, CrystalMode::E, e.k.dot(c));
//! assert!((unpolarised.iter().sum::<f64>() - 1.0).abs() < 1e-12);
//! assert!(o.ray.z < 0.0 && e.ray.z < 0.0 && t_e > 0.0 && alpha_e > 0.1);
//! ```

use glam::DVec3;
use num_complex::Complex64;
use std::ops::{Add, Div, Mul, Sub, SubAssign};

/// Complex 3-vector (components x, y, z).
#[cfg(test)]
type CVec3 = [Complex64; 3];

/// |k̂ × c| below which o and e are treated as degenerate (k along the optic axis).
const AXIS_EPS: f64 = 1e-7;
/// Relative pivot size below which the 4×4 interface system is reported as singular.
const PIVOT_EPS: f64 = 1e-13;

// ---------------------------------------------------------------------------------------------
// The scalar of the interface problem

/// The field amplitudes' number type: `Complex64` in general, `f64` when every wave of an
/// event propagates. Then all refractive vectors N are real, so are the eigenwaves' fields
/// (module doc: E_o ∝ N × c, E_e ∝ (N·c)N − n_o²c), the boundary rows and the amplitudes, and
/// the same elimination in real arithmetic costs a quarter of the products (a complex product is
/// four real ones and two sums). Entering the stone from air is always such an event; total
/// internal reflection never is (its transmitted waves are evanescent). The real and the complex
/// solution agree to rounding (tested).
trait Amp:
    Copy
    + From<f64>
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Mul<f64, Output = Self>
    + Div<Output = Self>
    + SubAssign
{
    const ZERO: Self;
    /// |z|².
    fn norm_sqr(self) -> f64;
    fn re(self) -> f64;
    fn conj(self) -> Self;
    /// 1/z with one real division (`Complex::inv` divides twice).
    fn inv(self) -> Self;
    fn complex(self) -> Complex64;
    /// A root of [`Medium::normal_component`]; for `f64` only propagating (real) roots.
    fn root(q: Complex64) -> Self;
}

impl Amp for f64 {
    const ZERO: Self = 0.0;
    fn norm_sqr(self) -> f64 {
        self * self
    }
    fn re(self) -> f64 {
        self
    }
    fn conj(self) -> Self {
        self
    }
    fn inv(self) -> Self {
        1.0 / self
    }
    fn complex(self) -> Complex64 {
        Complex64::new(self, 0.0)
    }
    fn root(q: Complex64) -> Self {
        q.re
    }
}

impl Amp for Complex64 {
    const ZERO: Self = Complex64::ZERO;
    fn norm_sqr(self) -> f64 {
        Complex64::norm_sqr(&self)
    }
    fn re(self) -> f64 {
        self.re
    }
    fn conj(self) -> Self {
        Complex64::conj(&self)
    }
    fn inv(self) -> Self {
        Complex64::conj(&self) * (1.0 / Complex64::norm_sqr(&self))
    }
    fn complex(self) -> Complex64 {
        self
    }
    fn root(q: Complex64) -> Self {
        q
    }
}

// Small vector helpers over [`Amp`] (bilinear dot products: no conjugation unless stated).

fn cv<A: Amp>(v: DVec3) -> [A; 3] {
    [v.x.into(), v.y.into(), v.z.into()]
}

fn cre<A: Amp>(a: [A; 3]) -> DVec3 {
    DVec3::new(a[0].re(), a[1].re(), a[2].re())
}

fn cdot_r<A: Amp>(a: [A; 3], b: DVec3) -> A {
    a[0] * b.x + a[1] * b.y + a[2] * b.z
}

fn ccross<A: Amp>(a: [A; 3], b: [A; 3]) -> [A; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn cscale<A: Amp>(a: [A; 3], s: A) -> [A; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

fn csub<A: Amp>(a: [A; 3], b: [A; 3]) -> [A; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Hermitian norm √(Σ|aᵢ|²).
#[cfg(test)]
fn cnorm<A: Amp>(a: [A; 3]) -> f64 {
    cnorm_sqr(a).sqrt()
}

fn cnorm_sqr<A: Amp>(a: [A; 3]) -> f64 {
    a[0].norm_sqr() + a[1].norm_sqr() + a[2].norm_sqr()
}

fn cnormalize<A: Amp>(a: [A; 3]) -> [A; 3] {
    let n = cnorm_sqr(a).sqrt();
    if n > 0.0 {
        let inv = 1.0 / n;
        [a[0] * inv, a[1] * inv, a[2] * inv]
    } else {
        a
    }
}

/// Normal flux Re(E × H̃*)·ν of one plane wave (units of 1/(2Z₀)) from its tangential
/// components `[E·s, E·e₂, H̃·s, H̃·e₂]`, the rows of the boundary system: with (s, e₂, ν)
/// right-handed and orthonormal, the ν component of a cross product is
/// a_s b_e₂ − a_e₂ b_s, so Re(E_s H̃*_e₂ − E_e₂ H̃*_s). Exact, and it reuses the projections the
/// system needs instead of two more complex cross products per wave. The value is unchanged
/// when all four components change sign (as the reflected columns do).
fn normal_flux<A: Amp>(p: [A; 4]) -> f64 {
    (p[0] * p[3].conj() - p[1] * p[2].conj()).re()
}

// ---------------------------------------------------------------------------------------------
// Crystal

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
    fn near_axis<A: Amp>(&self, n_vec: [A; 3]) -> bool {
        cnorm_sqr(ccross(n_vec, cv(self.axis))) < AXIS_EPS * AXIS_EPS * cnorm_sqr(n_vec)
    }

    /// Complex unit field of an eigenwave with refractive vector `n_vec`. `fallback` selects
    /// the degenerate basis (E_o = s, E_e ∝ ε⁻¹(N × s)).
    fn mode_field<A: Amp>(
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

/// Pleochroic (weak) absorption coefficient seen by a mode: α_o for the o-wave,
/// α(θ) = α_o cos²θ + α_e sin²θ for an e-wave whose wave normal makes angle θ with c
/// (physics.md §2, absorption tensor diag(α_o, α_o, α_e) in the crystal frame). Units are the
/// caller's (1/mm in gemscope); apply along the ray (energy) path length.
pub fn alpha_for_mode(alpha_o: f64, alpha_e: f64, mode: CrystalMode, cos_theta_k: f64) -> f64 {
    match mode {
        CrystalMode::O => alpha_o,
        CrystalMode::E => {
            let c2 = (cos_theta_k * cos_theta_k).min(1.0);
            alpha_o * c2 + alpha_e * (1.0 - c2)
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Media and refraction of wave normals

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
    fn ray_direction_unit(&self, mode: CrystalMode, k: DVec3) -> DVec3 {
        match (self, mode) {
            (Medium::Uniaxial(x), CrystalMode::E) => x.permittivity(k).normalize(),
            _ => k,
        }
    }

    /// Normal component q of N = t + q d for `mode` (t ⊥ d, d unit), choosing the root whose
    /// energy flows along +d, or which decays along +d; `true` when propagating.
    fn normal_component(&self, mode: CrystalMode, t: DVec3, d: DVec3) -> (Complex64, bool) {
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

/// A propagating plane wave: unit wave normal, its index, and unit ray direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaneWave {
    /// Unit wave normal k̂.
    pub k: DVec3,
    /// Refractive index along k̂ (|N|).
    pub index: f64,
    /// Unit ray (energy) direction.
    pub ray: DVec3,
}

/// The wave of `mode` in `medium` with tangential refractive vector `tangential` (n k̂ projected
/// onto the interface plane; the part along `towards` is removed) that carries energy towards
/// `towards` (the side of the interface it leaves into). `None` if that mode is evanescent.
pub fn outgoing_wave(
    medium: &Medium,
    mode: CrystalMode,
    tangential: DVec3,
    towards: DVec3,
) -> Option<PlaneWave> {
    let d = towards.try_normalize()?;
    let t = tangential - tangential.dot(d) * d;
    let (q, propagating) = medium.normal_component(mode, t, d);
    if !propagating {
        return None;
    }
    let n_vec = t + q.re * d;
    let k = n_vec.try_normalize()?;
    Some(PlaneWave {
        k,
        index: n_vec.length(),
        ray: medium.ray_direction(mode, k),
    })
}

/// Oriented normal ν (S_in·ν > 0), tangential refractive vector, index and unit wave normal
/// of an incident wave. `k` is normalised once here: the index and the ray direction take the
/// unit vector as it is.
fn incident_frame(
    from: &Medium,
    mode_in: CrystalMode,
    k_in: DVec3,
    normal: DVec3,
) -> Option<(DVec3, DVec3, f64, DVec3)> {
    let k = k_in.try_normalize()?;
    let nrm = normal.try_normalize()?;
    let n_in = match (from, mode_in) {
        (Medium::Isotropic(n), _) => *n,
        (Medium::Uniaxial(x), CrystalMode::O) => x.n_o,
        (Medium::Uniaxial(x), CrystalMode::E) => x.n_e_of_theta(k.dot(x.axis)),
    };
    let sn = from.ray_direction_unit(mode_in, k).dot(nrm);
    // Also rejects NaN.
    if sn.abs().partial_cmp(&1e-12) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let nu = if sn > 0.0 { nrm } else { -nrm };
    let n_vec = k * n_in;
    Some((nu, n_vec - n_vec.dot(nu) * nu, n_in, k))
}

/// Refraction of a wave normal: the incident wave (`mode_in` in `from`, wave normal `k_in`)
/// crosses the interface with normal `normal` (either sign) into `to` as `mode_out`.
/// `None` if the incident ray is parallel to the interface or the mode is evanescent.
pub fn refract(
    from: &Medium,
    mode_in: CrystalMode,
    k_in: DVec3,
    normal: DVec3,
    to: &Medium,
    mode_out: CrystalMode,
) -> Option<PlaneWave> {
    let (nu, t, _, _) = incident_frame(from, mode_in, k_in, normal)?;
    outgoing_wave(to, mode_out, t, nu)
}

/// Reflection of a wave normal inside `medium` (for a crystal an incident o or e wave gives a
/// reflected o and a reflected e wave). The reflected root is chosen by S·ν < 0 (energy leaving
/// the interface), not by k·ν (see module doc). `None` if evanescent.
pub fn reflect(
    medium: &Medium,
    mode_in: CrystalMode,
    k_in: DVec3,
    normal: DVec3,
    mode_out: CrystalMode,
) -> Option<PlaneWave> {
    let (nu, t, _, _) = incident_frame(medium, mode_in, k_in, normal)?;
    outgoing_wave(medium, mode_out, t, -nu)
}

// ---------------------------------------------------------------------------------------------
// Interface amplitude problem

/// What arrives at the interface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IncidentWave {
    /// A wave in an isotropic medium of this index; the result has two columns: unit s and unit
    /// p incidence.
    Isotropic(f64),
    /// One eigenwave of a crystal with unit |E| (one column; column 1 of all outputs is zero).
    Crystal(Uniaxial, CrystalMode),
}

impl IncidentWave {
    /// The medium the incident wave travels in.
    pub fn medium(&self) -> Medium {
        match *self {
            IncidentWave::Isotropic(n) => Medium::Isotropic(n),
            IncidentWave::Crystal(x, _) => Medium::Uniaxial(x),
        }
    }
}

/// Which outgoing wave a mode is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ModeKind {
    /// Reflected into an isotropic medium, s-polarised.
    ReflectedS,
    /// Reflected into an isotropic medium, p-polarised.
    ReflectedP,
    /// Reflected ordinary wave inside a crystal.
    ReflectedO,
    /// Reflected extraordinary wave inside a crystal.
    ReflectedE,
    /// Transmitted into an isotropic medium, s-polarised.
    TransmittedS,
    /// Transmitted into an isotropic medium, p-polarised.
    TransmittedP,
    /// Transmitted ordinary wave in a crystal.
    TransmittedO,
    /// Transmitted extraordinary wave in a crystal.
    TransmittedE,
}

impl ModeKind {
    fn new(reflected: bool, isotropic: bool, slot: usize) -> Self {
        use ModeKind::*;
        match (reflected, isotropic, slot) {
            (true, true, 0) => ReflectedS,
            (true, true, _) => ReflectedP,
            (true, false, 0) => ReflectedO,
            (true, false, _) => ReflectedE,
            (false, true, 0) => TransmittedS,
            (false, true, _) => TransmittedP,
            (false, false, 0) => TransmittedO,
            (false, false, _) => TransmittedE,
        }
    }

    /// True for the two reflected kinds of either medium type.
    pub fn is_reflected(self) -> bool {
        use ModeKind::*;
        matches!(self, ReflectedS | ReflectedP | ReflectedO | ReflectedE)
    }

    /// The crystal mode of the wave (S ↦ O, P ↦ E: the direction is the same for both in an
    /// isotropic medium, so this is what [`Medium::index`] and friends expect).
    pub fn crystal_mode(self) -> CrystalMode {
        use ModeKind::*;
        match self {
            ReflectedS | ReflectedO | TransmittedS | TransmittedO => CrystalMode::O,
            _ => CrystalMode::E,
        }
    }
}

/// One outgoing wave of an interface event.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutgoingMode {
    /// Which wave.
    pub kind: ModeKind,
    /// False for an evanescent mode (total internal reflection of that mode): no flux, and
    /// `k`, `ray`, [`Self::e_field`] are then only indicative (Re N direction, Re E direction).
    pub propagating: bool,
    /// Unit wave normal (phase direction; use it for the next phase-matching step).
    pub k: DVec3,
    /// Re N, kept for [`Self::index`]: the renderer never asks for the index or the field, so
    /// neither square root is taken unless a caller does (they were a tenth of an event).
    re_n: DVec3,
    /// Unit ray (energy) direction: follow this for geometry and absorption path length.
    pub ray: DVec3,
    /// Re E, unnormalised, kept for [`Self::e_field`].
    re_field: DVec3,
    /// Complex E amplitude of this mode for unit incident column 0 (s, or the crystal mode) and
    /// column 1 (p; zero for crystal-side incidence), relative to the unit vector
    /// [`Self::e_field`].
    pub amplitude: [Complex64; 2],
    /// `amplitude · sqrt(F_mode/F_in)` (F = normal power flux per unit |E|²): for a normalised
    /// incident Jones vector J, |flux_row · J|² is this mode's share of the incident power.
    /// Stacking the reflected rows of an isotropic→any event gives the 2×2 Jones reflection
    /// matrix in the (s, p) bases of the incident and reflected waves.
    pub flux_row: [Complex64; 2],
}

impl OutgoingMode {
    /// Refractive index along `k` (|N|) for propagating modes, 0 for evanescent ones.
    pub fn index(&self) -> f64 {
        if self.propagating {
            self.re_n.length()
        } else {
            0.0
        }
    }

    /// Real unit polarisation (E-field) vector of the mode.
    pub fn e_field(&self) -> DVec3 {
        self.re_field.try_normalize().unwrap_or(DVec3::ZERO)
    }

    /// Fraction of the incident power flux carried by this mode for incident Jones vector
    /// `jones` (any non-zero norm; it is normalised here).
    pub fn flux_fraction(&self, jones: [Complex64; 2]) -> f64 {
        let norm = jones[0].norm_sqr() + jones[1].norm_sqr();
        (self.flux_row[0] * jones[0] + self.flux_row[1] * jones[1]).norm_sqr() / norm
    }

    /// Fraction of the incident power flux carried by this mode for a (partially polarised)
    /// incident Stokes vector in the (s, p) frame (conventions in the module doc); S0 > 0.
    pub fn flux_fraction_stokes(&self, stokes: [f64; 4]) -> f64 {
        let [s0, s1, s2, s3] = stokes;
        // Coherency ⟨E_s E_s*⟩ = (S0+S1)/2, ⟨E_p E_p*⟩ = (S0−S1)/2, ⟨E_s E_p*⟩ = (S2 − iS3)/2.
        let [r0, r1] = self.flux_row;
        let cross = r0 * r1.conj() * Complex64::new(s2, -s3) * 0.5;
        (r0.norm_sqr() * 0.5 * (s0 + s1) + r1.norm_sqr() * 0.5 * (s0 - s1) + 2.0 * cross.re) / s0
    }
}

/// Result of [`interface`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InterfaceResult {
    /// Unit normal oriented along the incident energy flow (into the `to` medium).
    pub normal: DVec3,
    /// The s vector of the plane of incidence (common to all waves of the event).
    pub s: DVec3,
    /// Real unit E vectors of the incident columns: `[s, p_in]` for isotropic incidence,
    /// `[E_mode, 0]` for crystal-side incidence.
    pub incident_fields: [DVec3; 2],
    /// Number of incident columns (2 for isotropic incidence, 1 for a crystal eigenwave).
    pub columns: usize,
    /// `[reflected S/O, reflected P/E, transmitted S/O, transmitted P/E]`.
    pub modes: [OutgoingMode; 4],
}

impl InterfaceResult {
    /// The two reflected modes.
    pub fn reflected(&self) -> &[OutgoingMode] {
        &self.modes[..2]
    }

    /// The two transmitted modes.
    pub fn transmitted(&self) -> &[OutgoingMode] {
        &self.modes[2..]
    }

    /// Mode of the given kind, if this event has it.
    pub fn mode(&self, kind: ModeKind) -> Option<&OutgoingMode> {
        self.modes.iter().find(|m| m.kind == kind)
    }

    /// Flux fractions of the four modes for incident Jones vector `jones` (sums to 1).
    pub fn flux_fractions(&self, jones: [Complex64; 2]) -> [f64; 4] {
        self.modes.map(|m| m.flux_fraction(jones))
    }

    /// Flux fractions of the four modes for an incident Stokes vector (sums to 1).
    pub fn flux_fractions_stokes(&self, stokes: [f64; 4]) -> [f64; 4] {
        self.modes.map(|m| m.flux_fraction_stokes(stokes))
    }
}

/// Per-mode internal data: refractive vector, unit field, propagating flag.
#[derive(Clone, Copy)]
struct ModeData<A> {
    n_vec: [A; 3],
    field: [A; 3],
    propagating: bool,
}

/// The normal components of `medium`'s two eigenwaves (the same twice for an isotropic one)
/// with tangential vector `t` leaving the interface along `d`
/// ([`Medium::normal_component`]).
fn roots(medium: &Medium, t: DVec3, d: DVec3) -> [(Complex64, bool); 2] {
    match medium {
        Medium::Isotropic(_) => [medium.normal_component(CrystalMode::O, t, d); 2],
        Medium::Uniaxial(_) => [
            medium.normal_component(CrystalMode::O, t, d),
            medium.normal_component(CrystalMode::E, t, d),
        ],
    }
}

/// The two eigenwaves of `medium` with tangential vector `t` leaving the interface along `d`,
/// given their normal components ([`roots`]; real ones only if `A` is `f64`).
fn mode_pair<A: Amp>(
    medium: &Medium,
    [(qo, po), (qe, pe)]: [(Complex64, bool); 2],
    t: DVec3,
    d: DVec3,
    s: DVec3,
) -> [ModeData<A>; 2] {
    let nv = |q: Complex64| -> [A; 3] {
        let q = A::root(q);
        [
            q * d.x + t.x.into(),
            q * d.y + t.y.into(),
            q * d.z + t.z.into(),
        ]
    };
    match medium {
        Medium::Isotropic(n) => {
            let (q, propagating) = (qo, po);
            let n_vec = nv(q);
            let p = cscale(ccross(n_vec, cv(s)), A::from(1.0 / n));
            [
                ModeData {
                    n_vec,
                    field: cv(s),
                    propagating,
                },
                ModeData {
                    n_vec,
                    field: p,
                    propagating,
                },
            ]
        }
        Medium::Uniaxial(x) => {
            let (no, ne) = (nv(qo), nv(qe));
            // Decide the degenerate basis jointly so the two fields never become parallel.
            let fallback = x.near_axis(no) || x.near_axis(ne);
            [
                ModeData {
                    n_vec: no,
                    field: x.mode_field(CrystalMode::O, no, s, fallback),
                    propagating: po,
                },
                ModeData {
                    n_vec: ne,
                    field: x.mode_field(CrystalMode::E, ne, s, fallback),
                    propagating: pe,
                },
            ]
        }
    }
}

/// Gaussian elimination with partial pivoting for M x = b, two right-hand sides.
fn solve4<A: Amp>(mut m: [[A; 4]; 4], mut b: [[A; 4]; 2]) -> Option<[[A; 4]; 2]> {
    // Squared moduli throughout: |z|² orders pivots like |z| and avoids `hypot` (a hot spot).
    let scale2 = m
        .iter()
        .flatten()
        .map(|z| z.norm_sqr())
        .fold(0.0_f64, f64::max);
    if !scale2.is_finite() || scale2 <= 0.0 {
        return None;
    }
    for col in 0..4 {
        let piv = (col..4)
            .max_by(|&i, &j| m[i][col].norm_sqr().total_cmp(&m[j][col].norm_sqr()))
            .unwrap_or(col);
        let p2 = m[piv][col].norm_sqr();
        if p2.is_nan() || p2 <= PIVOT_EPS * PIVOT_EPS * scale2 {
            return None;
        }
        m.swap(col, piv);
        for rhs in b.iter_mut() {
            rhs.swap(col, piv);
        }
        for r in col + 1..4 {
            let f = m[r][col] / m[col][col];
            let pivot_row = m[col];
            for (dst, v) in m[r].iter_mut().zip(pivot_row).skip(col) {
                *dst -= f * v;
            }
            for rhs in b.iter_mut() {
                let v = rhs[col];
                rhs[r] -= f * v;
            }
        }
    }
    for rhs in b.iter_mut() {
        for r in (0..4).rev() {
            let mut acc = rhs[r];
            for c in r + 1..4 {
                acc -= m[r][c] * rhs[c];
            }
            rhs[r] = acc / m[r][r];
        }
    }
    Some(b)
}

/// [`solve4`] for a system one of whose media is isotropic, with its two columns `[js, jp]`
/// (the s and the p wave of [`mode_pair`]) eliminated in closed form.
///
/// An isotropic s wave (E = s) has no E·e₂ and no H̃·s component, and a p wave
/// (E = N × s / n, H̃ = −n s) no E·s and no H̃·e₂ one (module doc: the boundary rows are E·s,
/// E·e₂, H̃·s, H̃·e₂). So the s unknown enters only rows 0 and 3 and the p unknown only rows 1
/// and 2; a cross-multiplied difference of each pair of rows removes it, which leaves a 2×2
/// system for the crystal's two waves ([`solve2`]); the isotropic amplitudes follow from the
/// row with the larger coefficient ([`back_substitute`]). Only the first `columns`
/// right-hand sides are solved (the others stay zero, as they are for a crystal eigenwave's
/// single column). Those zeros are exact in exact arithmetic only, so the coefficients that
/// are zero up to rounding are dropped: the answers agree with [`solve4`]'s to rounding
/// (tested). It takes about 650 instructions per call where the general elimination took
/// about 1 650 (a full-model path lost 1 000 of its 15 500); the interface problem was the
/// largest single cost of a full-model render (docs/performance.md, session 5).
fn solve_isotropic_block<A: Amp>(
    m: &[[A; 4]; 4],
    b: &[[A; 4]; 2],
    columns: usize,
    [js, jp]: [usize; 2],
) -> Option<[[A; 4]; 2]> {
    let [ja, jb] = match js {
        0 => [2, 3],
        _ => [0, 1],
    };
    // The one row left of the pair (r0, r1) that isotropic unknown j enters, with j removed.
    let pair = |j: usize, r0: usize, r1: usize| {
        let (c0, c1) = (m[r0][j], m[r1][j]);
        // c1·row r0 − c0·row r1 has no column-j term.
        let row = |k: usize| c1 * m[r0][k] - c0 * m[r1][k];
        let rhs = |c: usize| c1 * b[c][r0] - c0 * b[c][r1];
        ([row(ja), row(jb)], [rhs(0), rhs(1)])
    };
    let (row_s, rhs_s) = pair(js, 0, 3);
    let (row_p, rhs_p) = pair(jp, 1, 2);
    let crystal = solve2([row_s, row_p], [rhs_s, rhs_p], columns)?;
    let mut x = [[A::ZERO; 4]; 2];
    for (c, out) in x.iter_mut().enumerate().take(columns) {
        let [xa, xb] = crystal[c];
        out[ja] = xa;
        out[jb] = xb;
        let rest = |r: usize| b[c][r] - m[r][ja] * xa - m[r][jb] * xb;
        out[js] = back_substitute([m[0][js], m[3][js]], |i| rest([0, 3][i]));
        out[jp] = back_substitute([m[1][jp], m[2][jp]], |i| rest([1, 2][i]));
    }
    Some(x)
}

/// The 2×2 system `rows · [xa, xb] = rhs[c]` (c < `columns`) by partial pivoting on the first
/// column, with [`solve4`]'s singularity test; reciprocals taken once (a complex division is
/// two real ones).
fn solve2<A: Amp>(
    [row_s, row_p]: [[A; 2]; 2],
    [rhs_s, rhs_p]: [[A; 2]; 2],
    columns: usize,
) -> Option<[[A; 2]; 2]> {
    let scale2 = [row_s[0], row_s[1], row_p[0], row_p[1]]
        .iter()
        .map(|z| z.norm_sqr())
        .fold(0.0_f64, f64::max);
    if !scale2.is_finite() || scale2 <= 0.0 {
        return None;
    }
    let (top, bottom, rhs_top, rhs_bottom) = if row_s[0].norm_sqr() >= row_p[0].norm_sqr() {
        (row_s, row_p, rhs_s, rhs_p)
    } else {
        (row_p, row_s, rhs_p, rhs_s)
    };
    let tiny = |z: A| {
        let z2 = z.norm_sqr();
        z2.is_nan() || z2 <= PIVOT_EPS * PIVOT_EPS * scale2
    };
    if tiny(top[0]) {
        return None;
    }
    let inv_top = top[0].inv();
    let f = bottom[0] * inv_top;
    let d = bottom[1] - f * top[1];
    if tiny(d) {
        return None;
    }
    let inv_d = d.inv();
    let mut x = [[A::ZERO; 2]; 2];
    for (c, out) in x.iter_mut().enumerate().take(columns) {
        let xb = (rhs_bottom[c] - f * rhs_top[c]) * inv_d;
        out[0] = (rhs_top[c] - top[1] * xb) * inv_top;
        out[1] = xb;
    }
    Some(x)
}

/// An isotropic unknown from whichever of its two rows has the larger coefficient:
/// `coefficients[i] · x = rest(i)`.
fn back_substitute<A: Amp>(coefficients: [A; 2], rest: impl Fn(usize) -> A) -> A {
    let i = usize::from(coefficients[0].norm_sqr() < coefficients[1].norm_sqr());
    rest(i) * coefficients[i].inv()
}

/// Total internal reflection inside a crystal at an isotropic medium of index `n`: the
/// transmitted s and p waves are evanescent (N = T + qν with complex q, q² = n² − |T|²),
/// while the two reflected eigenwaves, the incident wave and their boundary rows are real.
///
/// The s and p columns are known in closed form (module doc: E = s, H̃ = N × s gives rows
/// (1, 0, 0, q); E = N × s / n, H̃ = −n s gives (0, q/n, −n, 0), using T ∥ e₂ and N·N = n²), so
/// [`solve_isotropic_block`]'s eliminated rows need only real × complex products:
/// q·row 0 − row 3 and −n·row 1 − (q/n)·row 2, with the crystal's columns real. Same
/// elimination, same pivots, so the same answers to rounding (tested); a TIR event was the
/// dearest interface event of a full-model render, at about 3 700 instructions in complex
/// arithmetic throughout (docs/performance.md, session 6).
fn solve_tir(
    f: &Frame,
    x: &Uniaxial,
    mode_in: CrystalMode,
    n: f64,
    [refl, trans]: [[(Complex64, bool); 2]; 2],
) -> Option<InterfaceResult> {
    let Frame {
        k, n_in, t, nu, s, ..
    } = *f;
    let from = Medium::Uniaxial(*x);
    let to = Medium::Isotropic(n);
    let n_vec_in = cv::<f64>(k * n_in);
    let field_in = x.mode_field(mode_in, n_vec_in, s, x.near_axis(n_vec_in));
    let rhs = f.rows(n_vec_in, field_in);
    let flux_in = normal_flux(rhs);
    if flux_in.is_nan() || flux_in <= 0.0 {
        return None;
    }
    let waves = mode_pair::<f64>(&from, refl, t, -nu, s);
    // The reflected columns enter the system with a minus sign (module doc).
    let [a, b] = waves.map(|w| f.rows(w.n_vec, w.field));
    let q = trans[0].0;
    let g = q * (1.0 / n);
    let row_s = [q * -a[0] + a[3], q * -b[0] + b[3]];
    let row_p = [g * a[2] + n * a[1], g * b[2] + n * b[1]];
    let rhs_s = q * rhs[0] - rhs[3];
    let rhs_p = g * -rhs[2] - n * rhs[1];
    let zero = Complex64::ZERO;
    let [[x0, x1], _] = solve2([row_s, row_p], [[rhs_s, zero], [rhs_p, zero]], 1)?;
    let rest = |r: usize| x0 * a[r] + x1 * b[r] + rhs[r];
    let xs = back_substitute([Complex64::ONE, q], |i| rest([0, 3][i]));
    let xp = back_substitute([g, Complex64::from(-n)], |i| rest([1, 2][i]));

    let reflected = |j: usize, w: &ModeData<f64>, col: &[f64; 4], amp: Complex64| {
        let kind = ModeKind::new(true, false, j);
        let flux = (-normal_flux(*col)).max(0.0);
        outgoing_mode(
            kind,
            &from,
            -nu,
            w.propagating,
            cre(w.n_vec),
            cre(w.field),
            (flux / flux_in).sqrt(),
            [amp, zero],
        )
    };
    let re_n = t + q.re * nu;
    let evanescent = |kind: ModeKind, re_field: DVec3, amp: Complex64| {
        outgoing_mode(kind, &to, nu, false, re_n, re_field, 0.0, [amp, zero])
    };
    Some(InterfaceResult {
        normal: nu,
        s,
        incident_fields: [cre(field_in), DVec3::ZERO],
        columns: 1,
        modes: [
            reflected(0, &waves[0], &a, x0),
            reflected(1, &waves[1], &b, x1),
            evanescent(ModeKind::TransmittedS, s, xs),
            evanescent(ModeKind::TransmittedP, re_n.cross(s) * (1.0 / n), xp),
        ],
    })
}

/// One outgoing wave from its solved amplitudes; `w` = √(F_mode/F_in).
fn outgoing_mode(
    kind: ModeKind,
    medium: &Medium,
    d: DVec3,
    propagating: bool,
    re_n: DVec3,
    re_field: DVec3,
    w: f64,
    amplitude: [Complex64; 2],
) -> OutgoingMode {
    let k = re_n.try_normalize().unwrap_or(d);
    OutgoingMode {
        kind,
        propagating,
        k,
        re_n,
        ray: if propagating {
            medium.ray_direction_unit(kind.crystal_mode(), k)
        } else {
            k
        },
        re_field,
        amplitude,
        flux_row: [amplitude[0] * w, amplitude[1] * w],
    }
}

/// Solve the plane-interface problem for any combination of isotropic and uniaxial media
/// (isotropic → crystal, crystal → isotropic with internal reflection and TIR, crystal →
/// crystal, isotropic → isotropic).
///
/// * `k_in`: incident wave normal (any length). For crystal-side incidence this is the wave
///   normal, not the ray; use [`Uniaxial::e_wave_normal_from_ray`] if only the ray is known.
/// * `normal`: interface normal, either sign (it is oriented along the incident energy flow).
/// * `incident`: incident medium and wave; `to`: the medium on the other side.
///
/// Returns `None` when the incident ray is parallel to the interface, when inputs are not
/// finite, or when the 4×4 system is numerically singular (only at exactly grazing geometry).
/// Formulation, root choices and conventions: see the module documentation.
pub fn interface(
    k_in: DVec3,
    normal: DVec3,
    incident: IncidentWave,
    to: &Medium,
) -> Option<InterfaceResult> {
    interface_solved(k_in, normal, incident, to, Solver::Structured)
}

/// How [`interface_solved`] solves its 4×4 system.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Solver {
    /// [`solve_isotropic_block`] when one medium is isotropic, else [`solve4`]; in real
    /// arithmetic when every wave propagates.
    Structured,
    /// [`Self::Structured`] always in complex arithmetic (the reference of the real one).
    #[cfg_attr(not(test), allow(dead_code))]
    StructuredComplex,
    /// Always [`solve4`] in complex arithmetic (the reference the structured solve is tested
    /// against).
    #[cfg_attr(not(test), allow(dead_code))]
    General,
}

fn interface_solved(
    k_in: DVec3,
    normal: DVec3,
    incident: IncidentWave,
    to: &Medium,
    solver: Solver,
) -> Option<InterfaceResult> {
    let from = incident.medium();
    let mode_in = match incident {
        IncidentWave::Isotropic(_) => CrystalMode::O,
        IncidentWave::Crystal(_, m) => m,
    };
    let (nu, t, n_in, k) = incident_frame(&from, mode_in, k_in, normal)?;
    let s = if t.length_squared() > 1e-24 * n_in * n_in {
        t.cross(nu).normalize()
    } else {
        nu.any_orthonormal_vector()
    };
    let frame = Frame {
        k,
        n_in,
        t,
        nu,
        s,
        e2: nu.cross(s),
    };
    let refl = roots(&from, t, -nu);
    let trans = roots(to, t, nu);
    let fast = solver == Solver::Structured;
    if let (true, IncidentWave::Crystal(x, mode), Medium::Isotropic(n)) = (fast, incident, to)
        && refl[0].1
        && refl[1].1
        && !trans[0].1
    {
        return solve_tir(&frame, &x, mode, *n, [refl, trans]);
    }
    let real = fast && refl.iter().chain(&trans).all(|r| r.1);
    if real {
        solve_event::<f64>(&frame, incident, &from, to, [refl, trans], solver)
    } else {
        solve_event::<Complex64>(&frame, incident, &from, to, [refl, trans], solver)
    }
}

/// The geometry of one event: unit incident wave normal, its index, the tangential refractive
/// vector, the oriented normal and the (s, e₂ = ν × s) basis of the interface plane.
struct Frame {
    k: DVec3,
    n_in: f64,
    t: DVec3,
    nu: DVec3,
    s: DVec3,
    e2: DVec3,
}

impl Frame {
    /// A wave's rows of the boundary system: the tangential components
    /// `[E·s, E·e₂, H̃·s, H̃·e₂]` with H̃ = N × E (module doc).
    fn rows<A: Amp>(&self, n_vec: [A; 3], field: [A; 3]) -> [A; 4] {
        let h = ccross(n_vec, field);
        [
            cdot_r(field, self.s),
            cdot_r(field, self.e2),
            cdot_r(h, self.s),
            cdot_r(h, self.e2),
        ]
    }
}

/// The boundary system of an event built and solved in arithmetic `A` (`f64` only when every
/// root in `roots` = [reflected, transmitted] propagates).
fn solve_event<A: Amp>(
    f: &Frame,
    incident: IncidentWave,
    from: &Medium,
    to: &Medium,
    [refl, trans]: [[(Complex64, bool); 2]; 2],
    solver: Solver,
) -> Option<InterfaceResult> {
    let Frame {
        k, n_in, t, nu, s, ..
    } = *f;
    // Incident columns.
    let n_vec_in = cv::<A>(k * n_in);
    let (in_fields, columns): ([[A; 3]; 2], usize) = match incident {
        IncidentWave::Isotropic(_) => ([cv(s), cv(k.cross(s))], 2),
        IncidentWave::Crystal(x, m) => {
            let fb = x.near_axis(n_vec_in);
            ([x.mode_field(m, n_vec_in, s, fb), [A::ZERO; 3]], 1)
        }
    };
    let mut rhs = [[A::ZERO; 4]; 2];
    for (c, fld) in in_fields.iter().enumerate().take(columns) {
        rhs[c] = f.rows(n_vec_in, *fld);
    }
    let flux_in = normal_flux(rhs[0]);
    if flux_in.is_nan() || flux_in <= 0.0 {
        return None;
    }

    let refl = mode_pair::<A>(from, refl, t, -nu, s);
    let trans = mode_pair::<A>(to, trans, t, nu, s);
    let all = [refl[0], refl[1], trans[0], trans[1]];

    let mut m = [[A::ZERO; 4]; 4];
    for (j, md) in all.iter().enumerate() {
        let sign = if j < 2 { -1.0 } else { 1.0 };
        for (row, v) in f.rows(md.n_vec, md.field).into_iter().enumerate() {
            m[row][j] = v * sign;
        }
    }
    let from_iso = matches!(from, Medium::Isotropic(_));
    let to_iso = matches!(to, Medium::Isotropic(_));
    let structured = solver != Solver::General;
    let x = match (structured, from_iso, to_iso) {
        (true, true, false) => solve_isotropic_block(&m, &rhs, columns, [0, 1])?,
        (true, false, true) => solve_isotropic_block(&m, &rhs, columns, [2, 3])?,
        _ => solve4(m, rhs)?,
    };

    // Written out rather than `std::array::from_fn`, whose guard-and-push construction
    // copied each 150-byte mode through memcpy (15 % of a full-model render's profile).
    let mode = |j: usize| -> OutgoingMode {
        let md = all[j];
        let reflected = j < 2;
        let (medium, iso, d) = if reflected {
            (from, from_iso, -nu)
        } else {
            (to, to_iso, nu)
        };
        let kind = ModeKind::new(reflected, iso, j % 2);
        let flux = if md.propagating {
            // Along d: −ν for the reflected waves.
            let along_nu = normal_flux([m[0][j], m[1][j], m[2][j], m[3][j]]);
            (if reflected { -along_nu } else { along_nu }).max(0.0)
        } else {
            0.0
        };
        let w = (flux / flux_in).sqrt();
        let amplitude = [
            x[0][j].complex(),
            if columns == 2 {
                x[1][j].complex()
            } else {
                Complex64::ZERO
            },
        ];
        outgoing_mode(
            kind,
            medium,
            d,
            md.propagating,
            cre(md.n_vec),
            cre(md.field),
            w,
            amplitude,
        )
    };
    let modes = [mode(0), mode(1), mode(2), mode(3)];
    Some(InterfaceResult {
        normal: nu,
        s,
        incident_fields: [cre(in_fields[0]), cre(in_fields[1])],
        columns,
        modes,
    })
}

#[cfg(test)]
mod tests;
