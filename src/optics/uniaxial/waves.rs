//! Plane waves: refraction and reflection of wave normals (phase matching), and the waves of an
//! interface event: what arrives, which outgoing wave is which, and what leaves.

use glam::DVec3;
use num_complex::Complex64;

use super::crystal::{CrystalMode, Medium, Uniaxial};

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
pub(super) fn incident_frame(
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
    pub(super) fn new(reflected: bool, isotropic: bool, slot: usize) -> Self {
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

    /// Its place in [`super::InterfaceResult::modes`]: reflected S/O, reflected P/E,
    /// transmitted S/O, transmitted P/E.
    pub fn slot(self) -> usize {
        use ModeKind::*;
        match self {
            ReflectedS | ReflectedO => 0,
            ReflectedP | ReflectedE => 1,
            TransmittedS | TransmittedO => 2,
            TransmittedP | TransmittedE => 3,
        }
    }

    /// The reflected crystal eigenwave `mode`.
    pub fn reflected(mode: CrystalMode) -> Self {
        match mode {
            CrystalMode::O => ModeKind::ReflectedO,
            CrystalMode::E => ModeKind::ReflectedE,
        }
    }

    /// The transmitted crystal eigenwave `mode`.
    pub fn transmitted(mode: CrystalMode) -> Self {
        match mode {
            CrystalMode::O => ModeKind::TransmittedO,
            CrystalMode::E => ModeKind::TransmittedE,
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
    pub(super) re_n: DVec3,
    /// Unit ray (energy) direction: follow this for geometry and absorption path length.
    pub ray: DVec3,
    /// Re E, unnormalised, kept for [`Self::e_field`].
    pub(super) re_field: DVec3,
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
