//! A stone at a path's wavelengths, and what dispersion does to the path at each event: a
//! mirror reflection keeps every wavelength (each with its own Fresnel matrix), a refraction
//! separates them, so the secondary wavelengths end there (pbrt-v4's rule; Wilkie et al.,
//! CGF 33(4) 2014, §4).

use glam::{DVec3, DVec4};

use super::{CrystalModel, Interaction, Material, Models};
use crate::optics::dispersion::{IndexModel, LAMBDA_D_NM};
use crate::optics::fresnel;
use crate::optics::polarization::Mueller;
use crate::spectrum::PathSpectrum;

/// The stone seen at four wavelengths: the hero's indices, per-channel absorption, and
/// every channel's indices (to tell whether a refraction separates them).
#[derive(Clone, Debug)]
pub struct SpectralMaterial {
    /// The stone at the hero's wavelength. Its indices are evaluated, so it carries no
    /// dispersion model: a path takes this once per stone it meets (and once more per
    /// wavelength sub-path), and the models' coefficient lists would be copied each time.
    pub hero: Material,
    pub n_o: [f64; 4],
    pub n_e: [f64; 4],
    /// The stone's index depends on the wavelength.
    pub dispersive: bool,
}

/// How the channels of a spectral path take one chosen event.
#[derive(Clone, Copy, Debug)]
// Returned by value and matched at once on the stack; boxing the matrices would allocate on
// every dispersive mirror event.
#[allow(clippy::large_enum_variant)]
pub enum ChannelMatrices {
    /// Every channel takes the hero's matrix (no dispersion, or one wavelength left).
    Shared,
    /// A mirror reflection: the same direction at every wavelength, each channel with the
    /// Fresnel matrix of its own index.
    PerChannel([Mueller; 4]),
    /// A refraction separates the wavelengths: the secondaries end here and the hero goes on
    /// with its own matrix.
    EndSecondaries,
}

impl Material {
    pub fn dispersive(&self) -> bool {
        self.dispersion.is_some()
    }

    /// The stone at a path's wavelengths (hero first). Absorption comes from the RGB triples
    /// through the smooth basis of [`crate::spectrum::rgb_basis`].
    pub fn at_wavelengths(&self, spectrum: &PathSpectrum) -> SpectralMaterial {
        let lambda_nm = &spectrum.wavelengths.lambda;
        let shift = |m: &IndexModel, l: f64| m.n(l) - m.n(LAMBDA_D_NM);
        let (n_o, n_e) = match &self.dispersion {
            Some((mo, me)) => (
                lambda_nm.map(|l| self.n_o + shift(mo, l)),
                lambda_nm.map(|l| self.n_e + shift(me, l)),
            ),
            None => ([self.n_o; 4], [self.n_e; 4]),
        };
        let spec = |a: DVec4| DVec4::from(spectrum.absorption(a.truncate().to_array()));
        SpectralMaterial {
            hero: Material {
                n_o: n_o[0],
                n_e: n_e[0],
                axis: self.axis,
                alpha_o: spec(self.alpha_o),
                alpha_e: spec(self.alpha_e),
                dispersion: None,
                coherence: self.coherence,
            },
            n_o,
            n_e,
            dispersive: self.dispersive(),
        }
    }

    /// Mueller matrix of the mirror reflection chosen for another wavelength's ray, at this
    /// stone's own index: used for the secondary wavelengths, which share the mirror direction.
    /// `inside`: the camera ray is inside (isotropic model only).
    pub fn mirror_mueller(&self, models: &Models, inside: bool, d: DVec3, n_out: DVec3) -> Mueller {
        let eta = self.isotropic_index(models.crystal);
        let cos_o = (-d)
            .dot(if inside { -n_out } else { n_out })
            .clamp(0.0, 1.0);
        fresnel::mueller_reflection(cos_o, if inside { 1.0 / eta } else { eta })
    }
}

impl SpectralMaterial {
    /// How the path's channels take the chosen event `it` of a camera ray along `d` at the
    /// facet with outward normal `n_out`. `mirror`: `it` is a mirror reflection (the same
    /// direction at every wavelength); `inside`: the camera ray was inside the stone.
    pub fn channel_matrices(
        &self,
        models: &Models,
        it: &Interaction,
        mirror: bool,
        inside: bool,
        d: DVec3,
        n_out: DVec3,
    ) -> ChannelMatrices {
        if !self.dispersive {
            return ChannelMatrices::Shared;
        }
        // Inside a birefringent crystal (model `Full`) a reflected eigenwave's direction
        // depends on its index, so only an isotropic mirror keeps every wavelength.
        if mirror && !(models.crystal == CrystalModel::Full && self.hero.birefringent()) {
            let at = |c: usize| {
                Material {
                    n_o: self.n_o[c],
                    n_e: self.n_e[c],
                    ..self.hero.clone()
                }
                .mirror_mueller(models, inside, d, n_out)
            };
            return ChannelMatrices::PerChannel([it.mueller, at(1), at(2), at(3)]);
        }
        ChannelMatrices::EndSecondaries
    }
}
