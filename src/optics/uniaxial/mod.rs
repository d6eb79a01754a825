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
//! * docs/physics.md §3 (worked numbers reproduced by the tests of this module).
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
//! let alpha_e = gemscope::optics::absorption::alpha_extraordinary(
//!     0.1, 0.3, &calcite, e.k.dot(c), e.k.dot(e.ray.normalize()),
//! );
//! assert!((unpolarised.iter().sum::<f64>() - 1.0).abs() < 1e-12);
//! assert!(o.ray.z < 0.0 && e.ray.z < 0.0 && t_e > 0.0 && alpha_e > 0.1);
//! ```

mod complex;
mod crystal;
mod interface;
mod solve;
mod waves;

pub use crystal::{CrystalMode, Medium, Uniaxial};
pub use interface::{InterfaceResult, interface};
pub use waves::{IncidentWave, ModeKind, OutgoingMode, PlaneWave, outgoing_wave, reflect, refract};

#[cfg(test)]
mod tests;
