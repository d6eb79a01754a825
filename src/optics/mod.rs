//! Pure optics: functions of directions, indices and wavelengths; no scene and no UI.
//!
//! All quantities are `f64`; vectors are [`glam::DVec3`], complex numbers
//! [`num_complex::Complex64`]. The reference numbers the tests reproduce come from
//! docs/physics.md (copied into `docs/optics.md` with their derivations).
//!
//! Conventions, fixed once here:
//! - directions are unit vectors; `wi`/`wo` point away from the surface (pbrt's convention);
//!   `eta` is n_transmitted / n_incident;
//! - phasors use exp(+iωt) (Collett; Mitsuba 3) in [`polarization`] and [`fresnel`]. The
//!   one exception is [`uniaxial`], whose interface solver is written in exp(−iωt), the
//!   convention of its sources (Yeh; Lekner 1991), so that its equations can be checked
//!   against them line by line. Its Jones matrices enter the rest of the renderer only
//!   through one conversion, `materials::jones_from_solver` (complex conjugation), tested against the
//!   isotropic Fresnel matrices;
//! - a Stokes vector's frame is derived from its direction ([`polarization::frame_basis`]),
//!   right-handed (x, y, k), and S3 > 0 is right-circular: clockwise for an observer looking
//!   back towards the source ([`polarization`] documents it in full);
//! - at an interface, s = normalize(k × n) and p = k × s for every wave (Born & Wolf's r_p, so
//!   r_p = −r_s at normal incidence).
//!
//! Modules:
//! - [`polarization`]: Stokes vectors, Mueller and Jones matrices, reference frames;
//! - [`fresnel`]: Snell's law, Fresnel amplitudes with total internal reflection, Mueller
//!   matrices of reflection and refraction;
//! - [`uniaxial`]: uniaxial crystals: e-wave index, walk-off, eigen-polarizations, and the
//!   general interface problem that couples s/p into o/e;
//! - [`dispersion`]: Sellmeier and Cauchy index models and material presets;
//! - [`absorption`]: Beer–Lambert, slab transmission, pleochroism.

pub mod absorption;
pub mod dispersion;
pub mod fresnel;
pub mod polarization;
pub mod uniaxial;
