//! Birefringent events (crystal model `Full`): the time-reversed interface problem gives the
//! branches and their choice probabilities, and reciprocity reads the chosen branch's
//! physical Jones matrix off the same solution (one 4×4 solve per event; docs/optics.md §4).

use glam::DVec3;
use num_complex::Complex64;

use super::{Frame, Importance, Inside, Interaction, Material, jones_from_solver, pick};
use crate::optics::polarization::jones_to_mueller;
use crate::optics::uniaxial::{
    CrystalMode, IncidentWave, InterfaceResult, Medium, ModeKind, interface,
};

/// Where a camera ray that meets a crystal facet from outside goes on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum FromOutside {
    /// The mirror direction, back into the air.
    Reflected,
    /// Into the crystal as one eigenwave.
    Refracted(CrystalMode),
}

/// The branches from outside in the order of their choice probabilities.
pub(super) const FROM_OUTSIDE: [FromOutside; 3] = [
    FromOutside::Reflected,
    FromOutside::Refracted(CrystalMode::O),
    FromOutside::Refracted(CrystalMode::E),
];

/// Where a camera ray inside a crystal, travelling as one eigenwave, goes on at a facet.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum FromInside {
    /// Back into the crystal as this eigenwave.
    Reflected(CrystalMode),
    /// Out into the air.
    Transmitted,
}

/// The branches from inside in the order of their choice probabilities.
pub(super) const FROM_INSIDE: [FromInside; 3] = [
    FromInside::Reflected(CrystalMode::O),
    FromInside::Reflected(CrystalMode::E),
    FromInside::Transmitted,
];

impl Material {
    /// The time-reversed problem for a camera ray arriving from outside and the choice
    /// probabilities of its branches: reflected, o, e.
    ///
    /// With an importance, the probabilities are a defensive half-and-half mixture of the
    /// unpolarized fractions and those for the importance's (time-reversed, linear part of the)
    /// polarization state, so no branch that can carry light ever gets probability zero.
    pub(super) fn reversed_outside(
        &self,
        d: DVec3,
        n: DVec3,
        importance: Option<&Importance>,
    ) -> Option<(InterfaceResult, [f64; 3])> {
        let rev = interface(
            d,
            n,
            IncidentWave::Isotropic(1.0),
            &Medium::Uniaxial(self.uniaxial()),
        )?;
        let f = rev.flux_fractions_stokes([1.0, 0.0, 0.0, 0.0]);
        let mut p = [f[0] + f[1], f[2], f[3]];
        if let Some(w) = importance.and_then(|w| w.reversed(-d, rev.s)) {
            let g = rev.flux_fractions_stokes(w);
            p = [
                0.5 * (p[0] + g[0] + g[1]),
                0.5 * (p[1] + g[2]),
                0.5 * (p[2] + g[3]),
            ];
        }
        Some((rev, p))
    }

    pub(super) fn crystal_from_outside(
        &self,
        d: DVec3,
        n: DVec3,
        u: f64,
        importance: Option<&Importance>,
    ) -> Option<Interaction> {
        let (rev, probs) = self.reversed_outside(d, n, importance)?;
        let (b, p) = pick(&probs, u)?;
        self.outside_branch(&rev, FROM_OUTSIDE[b], p)
    }

    /// [`Material::from_outside_split`] for a splitting crystal: the reflected branch (weight
    /// 1) and o or e, chosen by `u` in proportion to their probabilities.
    pub(super) fn crystal_split_outside(
        &self,
        d: DVec3,
        n: DVec3,
        u: f64,
        importance: Option<&Importance>,
    ) -> [Option<Interaction>; 2] {
        let Some((rev, probs)) = self.reversed_outside(d, n, importance) else {
            return [None, None];
        };
        let reflected = self.outside_branch(&rev, FromOutside::Reflected, 1.0);
        let refracted = pick(&probs[1..], u)
            .and_then(|(b, q)| self.outside_branch(&rev, FROM_OUTSIDE[b + 1], q));
        [reflected, refracted]
    }

    /// The chosen branch of an event from outside, read off the time-reversed solution.
    ///
    /// The physical incident wave of each branch is the time reverse of one outgoing wave of
    /// `rev`, and for a reciprocal medium (symmetric real ε: lossless uniaxial crystals and
    /// air) the flux-normalised scattering matrix is symmetric, S_ij = S_ji, with each wave's
    /// basis taken for the reversed wave (Lorentz reciprocity: R. J. Potton, "Reciprocity in
    /// optics", Rep. Prog. Phys. 67 (2004) 717; the Stokes relations for an isotropic
    /// interface are its simplest case; cited from memory, no section checked on this
    /// machine, which is why the test below carries the proof). So the physical Jones matrix
    /// is the transpose of the reversed one, with the sign flips of the (s, p) bases under
    /// k → −k: s = normalize(k × ν), p = k̂ × s (module doc of [`crate::optics::uniaxial`];
    /// the flips were derived from these definitions and confirmed by the test, which fails
    /// for each other choice). A crystal eigenwave's own
    /// sign only multiplies a one-column or one-row Jones matrix by ±1, which no Mueller matrix
    /// sees. That saves the second 4×4 solve per event; the test
    /// `reciprocal_branches_match_explicit_solves` checks the result against that solve.
    pub(super) fn outside_branch(
        &self,
        rev: &InterfaceResult,
        branch: FromOutside,
        p: f64,
    ) -> Option<Interaction> {
        let z = Complex64::ZERO;
        let FromOutside::Refracted(mode) = branch else {
            // The physical incident wave comes along −(mirror direction): its tangential
            // vector and so its s are reversed, the p of each air wave is unchanged.
            let dir = rev.mode(ModeKind::ReflectedS)?.ray;
            let rs = rev.mode(ModeKind::ReflectedS)?.flux_row;
            let rp = rev.mode(ModeKind::ReflectedP)?.flux_row;
            let j = jones_from_solver([[rs[0], -rp[0]], [-rs[1], rp[1]]]);
            let s = -rev.s;
            return Some(Interaction {
                dir,
                inside: None,
                mueller: jones_to_mueller(j),
                in_frame: Frame::Basis(s),
                out_frame: Frame::Basis(s),
                weight: 1.0 / p,
            });
        };
        let m = rev.mode(ModeKind::transmitted(mode))?;
        // Crystal → air: s is shared with the reversed event, the outgoing air wave's p is
        // the reversed incident p with k̂ reversed, hence −p.
        let j = jones_from_solver([[m.flux_row[0], z], [-m.flux_row[1], z]]);
        Some(Interaction {
            dir: m.ray,
            inside: Some(Inside::Mode { mode, k: m.k }),
            mueller: jones_to_mueller(j),
            in_frame: Frame::Mode,
            out_frame: Frame::Basis(rev.s),
            weight: 1.0 / p,
        })
    }

    /// The time-reversed problem for a camera ray inside, in eigenwave `mode` with wave normal
    /// `k`, and the choice probabilities of its branches: reflected o, reflected e, from air.
    pub(super) fn reversed_inside(
        &self,
        mode: CrystalMode,
        k: DVec3,
        n_out: DVec3,
    ) -> Option<(InterfaceResult, [f64; 3])> {
        let rev = interface(
            k,
            n_out,
            IncidentWave::Crystal(self.uniaxial(), mode),
            &Medium::Isotropic(1.0),
        )?;
        let f = rev.flux_fractions([Complex64::new(1.0, 0.0), Complex64::ZERO]);
        Some((rev, [f[0], f[1], f[2] + f[3]]))
    }

    pub(super) fn crystal_from_inside(
        &self,
        mode: CrystalMode,
        k: DVec3,
        n_out: DVec3,
        u: f64,
    ) -> Option<Interaction> {
        let (rev, probs) = self.reversed_inside(mode, k, n_out)?;
        let (b, p) = pick(&probs, u)?;
        self.inside_branch(&rev, FROM_INSIDE[b], p)
    }

    /// [`Self::crystal_from_inside`] with its way out split off: the transmitted branch with
    /// weight 1, and a reflected one (o or e) chosen by `u` among the reflected branches
    /// alone, weighted by 1/its probability among them, so the two together estimate the sum
    /// over every branch without bias.
    pub(super) fn crystal_split_inside(
        &self,
        mode: CrystalMode,
        k: DVec3,
        n_out: DVec3,
        u: f64,
    ) -> [Option<Interaction>; 2] {
        let Some((rev, probs)) = self.reversed_inside(mode, k, n_out) else {
            return [None, None];
        };
        let transmitted = (probs[2] > 0.0)
            .then(|| self.inside_branch(&rev, FromInside::Transmitted, 1.0))
            .flatten();
        let reflected =
            pick(&probs[..2], u).and_then(|(b, q)| self.inside_branch(&rev, FROM_INSIDE[b], q));
        [reflected, transmitted]
    }

    /// The chosen branch of an event from inside, read off the time-reversed solution by
    /// reciprocity, as in [`Self::outside_branch`].
    pub(super) fn inside_branch(
        &self,
        rev: &InterfaceResult,
        branch: FromInside,
        p: f64,
    ) -> Option<Interaction> {
        let z = Complex64::ZERO;
        if let FromInside::Reflected(from) = branch {
            let rm = rev.mode(ModeKind::reflected(from))?;
            // Eigenwave to eigenwave: a 1×1 Jones matrix, only |S|² = |S_rev|² matters.
            let j = jones_from_solver([[rm.flux_row[0], z], [z, z]]);
            return Some(Interaction {
                dir: rm.ray,
                inside: Some(Inside::Mode {
                    mode: from,
                    k: rm.k,
                }),
                mueller: jones_to_mueller(j),
                in_frame: Frame::Mode,
                out_frame: Frame::Mode,
                weight: 1.0 / p,
            });
        }
        // Air → crystal: s is shared with the reversed event, the incident air wave's p is the
        // reversed transmitted p with k̂ reversed, hence −p.
        let (ts, tp) = (
            rev.mode(ModeKind::TransmittedS)?,
            rev.mode(ModeKind::TransmittedP)?,
        );
        let dir = ts.ray;
        let row = [ts.flux_row[0], -tp.flux_row[0]];
        let j = jones_from_solver([row, [z, z]]);
        Some(Interaction {
            dir,
            inside: None,
            mueller: jones_to_mueller(j),
            in_frame: Frame::Basis(rev.s),
            out_frame: Frame::Mode,
            weight: 1.0 / p,
        })
    }
}

#[cfg(test)]
impl Material {
    /// The branch with the physical problem solved explicitly (a second 4×4 solve): the
    /// reference for the reciprocity shortcut of [`Self::outside_branch`].
    pub(super) fn outside_branch_solved(
        &self,
        rev: &InterfaceResult,
        n: DVec3,
        branch: FromOutside,
        p: f64,
    ) -> Option<Interaction> {
        let x = self.uniaxial();
        let crystal = Medium::Uniaxial(x);
        let FromOutside::Refracted(mode) = branch else {
            let dir = rev.mode(ModeKind::ReflectedS)?.ray;
            let ph = interface(-dir, n, IncidentWave::Isotropic(1.0), &crystal)?;
            let j = jones_from_solver([
                ph.mode(ModeKind::ReflectedS)?.flux_row,
                ph.mode(ModeKind::ReflectedP)?.flux_row,
            ]);
            return Some(Interaction {
                dir,
                inside: None,
                mueller: jones_to_mueller(j),
                in_frame: Frame::Basis(ph.s),
                out_frame: Frame::Basis(ph.s),
                weight: 1.0 / p,
            });
        };
        let m = rev.mode(ModeKind::transmitted(mode))?;
        let ph = interface(
            -m.k,
            n,
            IncidentWave::Crystal(x, mode),
            &Medium::Isotropic(1.0),
        )?;
        let z = Complex64::ZERO;
        let j = jones_from_solver([
            [ph.mode(ModeKind::TransmittedS)?.flux_row[0], z],
            [ph.mode(ModeKind::TransmittedP)?.flux_row[0], z],
        ]);
        Some(Interaction {
            dir: m.ray,
            inside: Some(Inside::Mode { mode, k: m.k }),
            mueller: jones_to_mueller(j),
            in_frame: Frame::Mode,
            out_frame: Frame::Basis(ph.s),
            weight: 1.0 / p,
        })
    }

    /// Reference for [`Self::inside_branch`], with the second solve.
    pub(super) fn inside_branch_solved(
        &self,
        rev: &InterfaceResult,
        mode: CrystalMode,
        n_out: DVec3,
        branch: FromInside,
        p: f64,
    ) -> Option<Interaction> {
        let x = self.uniaxial();
        let crystal = Medium::Uniaxial(x);
        let air = Medium::Isotropic(1.0);
        let z = Complex64::ZERO;
        // The wave towards the camera is `mode`, one of the crystal-side outputs.
        if let FromInside::Reflected(from) = branch {
            let rm = rev.mode(ModeKind::reflected(from))?;
            let ph = interface(-rm.k, n_out, IncidentWave::Crystal(x, from), &air)?;
            let j =
                jones_from_solver([[ph.mode(ModeKind::reflected(mode))?.flux_row[0], z], [z, z]]);
            return Some(Interaction {
                dir: rm.ray,
                inside: Some(Inside::Mode {
                    mode: from,
                    k: rm.k,
                }),
                mueller: jones_to_mueller(j),
                in_frame: Frame::Mode,
                out_frame: Frame::Mode,
                weight: 1.0 / p,
            });
        }
        let dir = rev.mode(ModeKind::TransmittedS)?.ray;
        let ph: InterfaceResult = interface(-dir, n_out, IncidentWave::Isotropic(1.0), &crystal)?;
        let row = ph.mode(ModeKind::transmitted(mode))?.flux_row;
        let j = jones_from_solver([row, [z, z]]);
        Some(Interaction {
            dir,
            inside: None,
            mueller: jones_to_mueller(j),
            in_frame: Frame::Basis(ph.s),
            out_frame: Frame::Mode,
            weight: 1.0 / p,
        })
    }

    /// Every branch with a non-zero choice probability (tests only).
    pub(super) fn all_outside(&self, d: DVec3, n: DVec3) -> Vec<Interaction> {
        let Some((rev, probs)) = self.reversed_outside(d, n, None) else {
            return vec![];
        };
        let total: f64 = probs.iter().sum();
        (0..3)
            .filter(|&b| probs[b] > 0.0)
            .filter_map(|b| self.outside_branch(&rev, FROM_OUTSIDE[b], probs[b] / total))
            .collect()
    }

    pub(super) fn all_inside(&self, mode: CrystalMode, k: DVec3, n_out: DVec3) -> Vec<Interaction> {
        let Some((rev, probs)) = self.reversed_inside(mode, k, n_out) else {
            return vec![];
        };
        let total: f64 = probs.iter().sum();
        (0..3)
            .filter(|&b| probs[b] > 0.0)
            .filter_map(|b| self.inside_branch(&rev, FROM_INSIDE[b], probs[b] / total))
            .collect()
    }
}
