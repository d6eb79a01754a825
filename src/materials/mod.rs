//! What happens where a path meets a stone: the choice of branch (reflected, transmitted; o or
//! e in a birefringent crystal), its Mueller matrix and reference frames, and absorption along
//! the segments inside.
//!
//! Paths are traced from the camera, so at each interface the *camera ray* continues along one
//! of the directions light could have come from. For each candidate we need (a) its direction
//! and (b) the Mueller matrix of the physical process that sends light from that candidate into
//! the wave travelling back towards the camera.
//! - Isotropic refraction: the candidates are the mirror and Snell directions; Fresnel is
//!   reciprocal, so the reflectance at the camera ray's own angle is the probability.
//! - Birefringent refraction (model `Full`): the directions come from the *time-reversed*
//!   problem, a wave along the camera ray hitting the interface (time reversal maps each of its
//!   outgoing waves onto a physical incident wave, J. Lekner 1991 §2; Born & Wolf §15.3.4). Its
//!   flux fractions choose the branch; the Mueller matrix is that of the *physical* incident
//!   wave of the chosen branch, which reciprocity reads off the same solution (the
//!   flux-normalised scattering matrix is symmetric; see `Material::outside_branch`), and the
//!   estimate is divided by the choice probability, so it stays unbiased whatever the
//!   probabilities (they need only be non-zero wherever the physical coefficient is).
//!
//! Inside a crystal (model `Full`) each segment carries one eigenwave, o or e, which is fully
//! linearly polarised; its Stokes vector lives in the mode's own frame (x = its E vector), so no
//! frame rotation is ever needed between two crystal events ([`Frame::Mode`]).
//!
//! The phasor convention of [`crate::optics::uniaxial`] is exp(−iωt), that of
//! [`crate::optics::polarization`] exp(+iωt): Jones matrices from the first are conjugated
//! before they become Mueller matrices (tested against the isotropic Fresnel matrices).

mod coherence;
mod crystal;
mod spectral;

pub use coherence::{Coherence, MAX_COHERENT_RETARDATION_MM};
pub use spectral::{ChannelMatrices, SpectralMaterial};

use glam::{DVec3, DVec4};
use num_complex::Complex64;

use crate::optics::absorption;
use crate::optics::dispersion::IndexModel;
use crate::optics::fresnel::{self, s_axis};
use crate::optics::polarization::{Jones, Mueller, diattenuator, linear_retarder};
use crate::optics::uniaxial::{CrystalMode, Uniaxial};

/// How refraction in a crystal is modelled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CrystalModel {
    /// One index, the mean of n_o and n_e: no double refraction.
    IsotropicMean,
    /// Snell's law with n_o for every ray, as in the seed paper (Guy & Soler 2004 likewise).
    OrdinaryOnly,
    /// Every refraction splits into o and e waves, e with its angle-dependent index and walk-off.
    Full,
}

/// How absorption is modelled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AbsorptionModel {
    /// One coefficient per channel, the mean of the tensor's trace, (2α_o + α_e)/3.
    Isotropic,
    /// α_o for the o-wave, α_o cos²θ + α_e sin²θ for the e-wave (docs/physics.md §2).
    Pleochroic,
}

/// The physical model a render uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Models {
    pub polarized: bool,
    /// Three hero wavelengths with CIE matching instead of three linear-sRGB channels.
    pub spectral: bool,
    pub crystal: CrystalModel,
    pub absorption: AbsorptionModel,
}

impl Models {
    pub const FULL: Models = Models {
        polarized: true,
        spectral: true,
        crystal: CrystalModel::Full,
        absorption: AbsorptionModel::Pleochroic,
    };
}

/// Optical constants of one stone, in world space.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub n_o: f64,
    pub n_e: f64,
    /// Unit optic axis c.
    pub axis: DVec3,
    /// Absorption coefficients (1/mm) for E ⊥ c and E ∥ c, per path channel: linear sRGB
    /// (r, g, b, unused), or — in [`SpectralMaterial::hero`] — the path's four wavelengths.
    pub alpha_o: DVec4,
    pub alpha_e: DVec4,
    /// Dispersion shapes for the o and e indices: n(λ) = n + m(λ) − m(589.3 nm), so the
    /// indices above stay the values at the sodium D line. `None`: no dispersion.
    pub dispersion: Option<(IndexModel, IndexModel)>,
    /// How its o and e waves combine ([`Coherence`]).
    pub coherence: Coherence,
}

/// How much each polarization state arriving on the current segment would contribute at the
/// camera: the first row of the path's Mueller product (an analyzer vector), in the frame with
/// x = `frame_x` for light travelling along the segment towards the camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Importance {
    pub stokes: [f64; 4],
    pub frame_x: DVec3,
}

impl Importance {
    /// The same preference as the Stokes vector of the time-reversed wave (travelling against
    /// `light_dir`) in the (s, p) frame of the reversed interface problem: the frame's y axis
    /// flips, so S2 changes sign; the circular part is dropped, which keeps the state physical
    /// whatever the phasor conventions. `None` if the importance is not positive.
    fn reversed(&self, light_dir: DVec3, s: DVec3) -> Option<[f64; 4]> {
        let m = crate::optics::polarization::rotate_stokes_basis(light_dir, self.frame_x, s);
        let w = m * crate::optics::polarization::Stokes(self.stokes);
        let [s0, s1, s2, _] = w.0;
        if !(s0 > 0.0) {
            return None;
        }
        let lin = (s1 * s1 + s2 * s2).sqrt();
        let k = if lin > s0 { s0 / lin } else { 1.0 };
        Some([1.0, k * s1 / s0, -k * s2 / s0, 0.0])
    }
}

/// The Stokes reference frame on one side of an event.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Frame {
    /// x axis of a frame ⟂ the propagation direction.
    Basis(DVec3),
    /// The frame of a crystal eigenwave (its own E vector); pure (I, I, 0, 0) states only.
    Mode,
}

/// What the camera ray carries inside a stone.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Inside {
    /// Isotropic refraction model: a general polarisation state.
    Iso,
    /// One crystal eigenwave; `k` is the wave normal of the time-reversed wave (along the
    /// camera ray's travel), the physical wave's normal is −k.
    Mode { mode: CrystalMode, k: DVec3 },
}

/// One interface event chosen for the path.
#[derive(Clone, Copy, Debug)]
pub struct Interaction {
    /// Where the camera ray goes on.
    pub dir: DVec3,
    /// The medium after the event: `None` in air.
    pub inside: Option<Inside>,
    /// Physical Mueller matrix: Stokes of the light arriving along −`dir` (in `in_frame`) to
    /// the Stokes of the light leaving towards the camera (in `out_frame`).
    pub mueller: Mueller,
    pub in_frame: Frame,
    pub out_frame: Frame,
    /// 1 / (probability of this branch).
    pub weight: f64,
}

/// The one place where the exp(−iωt) convention of [`crate::optics::uniaxial`] becomes the
/// exp(+iωt) of [`crate::optics::polarization`]: a Jones matrix is complex-conjugated.
fn jones_from_solver(j: [[Complex64; 2]; 2]) -> Jones {
    j.map(|row| row.map(|z| z.conj()))
}

/// The Mueller matrix for polarized transport; for scalar transport only its M₀₀ is ever
/// read, and that is the unpolarized coefficient `m00` already at hand (Fresnel R or 1 − R).
fn mueller_for_transport(models: &Models, m00: f64, mueller: impl FnOnce() -> Mueller) -> Mueller {
    if models.polarized {
        mueller()
    } else {
        Mueller::IDENTITY.scaled(m00)
    }
}

/// The (s, p) frame of a wave along `k` at normal `n`; scalar transport never reads frames.
fn frame(models: &Models, k: DVec3, n: DVec3) -> Frame {
    Frame::Basis(if models.polarized {
        s_axis(k, n)
    } else {
        DVec3::X
    })
}

fn pick(probabilities: &[f64], u: f64) -> Option<(usize, f64)> {
    let total: f64 = probabilities.iter().sum();
    if !(total > 0.0) || !total.is_finite() {
        return None;
    }
    let mut acc = 0.0;
    let target = u * total;
    let mut last = None;
    for (i, &p) in probabilities.iter().enumerate() {
        if p > 0.0 {
            acc += p;
            last = Some((i, p / total));
            if target < acc {
                return last;
            }
        }
    }
    last
}

impl Material {
    /// An isotropic, non-dispersive stone (tests and simple scenes).
    pub fn isotropic(n: f64, alpha: DVec3) -> Self {
        Self {
            n_o: n,
            n_e: n,
            axis: DVec3::Z,
            alpha_o: alpha.extend(0.0),
            alpha_e: alpha.extend(0.0),
            dispersion: None,
            coherence: Coherence::Split,
        }
    }

    pub fn birefringent(&self) -> bool {
        (self.n_o - self.n_e).abs() > 1e-12
    }

    pub fn pleochroic(&self) -> bool {
        self.alpha_o != self.alpha_e
    }

    fn uniaxial(&self) -> Uniaxial {
        Uniaxial::new(self.n_o, self.n_e, self.axis)
    }

    /// The index used when refraction is modelled as isotropic.
    pub fn isotropic_index(&self, model: CrystalModel) -> f64 {
        match model {
            CrystalModel::IsotropicMean => 0.5 * (self.n_o + self.n_e),
            CrystalModel::OrdinaryOnly | CrystalModel::Full => self.n_o,
        }
    }

    /// Whether a camera ray entering this stone splits into o and e waves (before the
    /// per-segment rule of [`Coherence::PerSegment`], which the path loop applies).
    pub fn splits(&self, models: &Models) -> bool {
        models.crystal == CrystalModel::Full
            && self.birefringent()
            && self.coherence != Coherence::Retarder
    }

    /// The camera ray, travelling along `d` in air, meets the facet with outward normal `n`.
    ///
    /// `importance`: the path's polarization sensitivity so far (polarized transport), used to
    /// choose between o and e in proportion to the energy each would carry for it.
    pub fn from_outside(
        &self,
        models: &Models,
        d: DVec3,
        n: DVec3,
        u: f64,
        importance: Option<&Importance>,
    ) -> Option<Interaction> {
        self.enter(models, d, n, u, importance, self.splits(models))
    }

    /// [`Self::from_outside`] for a ray whose o and e waves stay one coherent wave on the
    /// segment ahead ([`Coherence::PerSegment`]): refracted with n_o, retarded inside.
    pub fn from_outside_as_one_wave(
        &self,
        models: &Models,
        d: DVec3,
        n: DVec3,
        u: f64,
    ) -> Option<Interaction> {
        self.enter(models, d, n, u, None, false)
    }

    /// [`Self::from_outside`] (with `one_wave`, [`Self::from_outside_as_one_wave`]) with its
    /// reflection split off (docs/physics.md §14): the reflected branch and the refracted one
    /// are both followed. The reflected has weight 1; the refracted is chosen by `u` among the
    /// refracted branches alone (o or e) and weighted by 1/its probability among them, so the
    /// two together estimate the sum over every branch without bias.
    pub fn from_outside_split(
        &self,
        models: &Models,
        d: DVec3,
        n: DVec3,
        u: f64,
        importance: Option<&Importance>,
        one_wave: bool,
    ) -> [Option<Interaction>; 2] {
        if !one_wave && self.splits(models) {
            return self.crystal_split_outside(d, n, u, importance);
        }
        self.iso_entry(models, d, n, None)
    }

    fn enter(
        &self,
        models: &Models,
        d: DVec3,
        n: DVec3,
        u: f64,
        importance: Option<&Importance>,
        split: bool,
    ) -> Option<Interaction> {
        if split {
            return self.crystal_from_outside(d, n, u, importance);
        }
        let [reflected, refracted] = self.iso_entry(models, d, n, Some(u));
        refracted.or(reflected)
    }

    /// The branches of an isotropic entry: with `u`, the one it chooses (refracted where
    /// u ≥ R), weighted by 1/its probability; without, both (the reflected first, the
    /// refracted where Snell's law has a solution), each with weight 1. Only the branches
    /// returned are built.
    fn iso_entry(
        &self,
        models: &Models,
        d: DVec3,
        n: DVec3,
        u: Option<f64>,
    ) -> [Option<Interaction>; 2] {
        let eta = self.isotropic_index(models.crystal);
        let wo = -d;
        let cos_o = wo.dot(n).clamp(0.0, 1.0);
        let f = fresnel::fresnel_amplitudes(cos_o, eta);
        let r = f.reflectance_unpolarized();
        // The incident, reflected and refracted waves share one s axis (k × n for any of
        // them, optics::fresnel), so each branch's frames are this one.
        let out_frame = frame(models, wo, n);
        let t = fresnel::refract(wo, n, eta);
        let choose_refracted = t.is_some() && u.is_some_and(|u| u >= r);
        let refracted = t.filter(|_| u.is_none() || choose_refracted).map(|t| {
            let cos_in = (-t).dot(n).clamp(0.0, 1.0);
            Interaction {
                dir: t,
                inside: Some(Inside::Iso),
                mueller: mueller_for_transport(models, 1.0 - r, || {
                    fresnel::mueller_transmission(cos_in, 1.0 / eta)
                }),
                in_frame: out_frame,
                out_frame,
                weight: if u.is_some() { 1.0 / (1.0 - r) } else { 1.0 },
            }
        });
        let reflected = (!choose_refracted).then(|| {
            let dir = fresnel::reflect(wo, n);
            Interaction {
                dir,
                inside: None,
                mueller: mueller_for_transport(models, r, || f.mueller_reflection()),
                in_frame: out_frame,
                out_frame,
                weight: if u.is_some() {
                    1.0 / r.max(f64::MIN_POSITIVE)
                } else {
                    1.0
                },
            }
        });
        [reflected, refracted]
    }

    /// The camera ray, inside, travelling along `d`, meets the facet with outward normal `n_out`.
    pub fn from_inside(
        &self,
        models: &Models,
        inside: Inside,
        d: DVec3,
        n_out: DVec3,
        u: f64,
    ) -> Option<Interaction> {
        if let Inside::Mode { mode, k } = inside {
            return self.crystal_from_inside(mode, k, n_out, u);
        }
        let [reflected, refracted] = self.iso_exit(models, d, n_out, Some(u));
        refracted.or(reflected)
    }

    /// [`Self::from_inside`] with its way out split off: the reflected branch (chosen by `u`
    /// among o and e in a crystal that splits them) and the refracted one into air where there
    /// is one, each weighted so that the two estimate the sum over every branch.
    pub fn from_inside_split(
        &self,
        models: &Models,
        inside: Inside,
        d: DVec3,
        n_out: DVec3,
        u: f64,
    ) -> [Option<Interaction>; 2] {
        if let Inside::Mode { mode, k } = inside {
            return self.crystal_split_inside(mode, k, n_out, u);
        }
        self.iso_exit(models, d, n_out, None)
    }

    /// The branches of an isotropic event from inside, as [`Self::iso_entry`] gives those
    /// from outside: with `u`, the one it chooses (refracted into air where u ≥ R and Snell's
    /// law has a solution), weighted by 1/its probability; without, both (the reflected, and
    /// the refracted where there is one), each with weight 1. Only the branches returned are
    /// built.
    fn iso_exit(
        &self,
        models: &Models,
        d: DVec3,
        n_out: DVec3,
        u: Option<f64>,
    ) -> [Option<Interaction>; 2] {
        let eta = 1.0 / self.isotropic_index(models.crystal);
        let wo = -d;
        let n_in = -n_out;
        let cos_o = wo.dot(n_in).clamp(0.0, 1.0);
        let f = fresnel::fresnel_amplitudes(cos_o, eta);
        let r = f.reflectance_unpolarized();
        // One s axis for the three waves, as in `iso_entry`.
        let out_frame = frame(models, wo, n_in);
        let t = fresnel::refract(wo, n_in, eta);
        let refract = t.is_some() && u.is_none_or(|u| u >= r);
        let reflect = u.is_none() || !refract;
        let refracted = t.filter(|_| refract).map(|t| {
            let cos_air = t.dot(n_out).clamp(0.0, 1.0);
            Interaction {
                dir: t,
                inside: None,
                mueller: mueller_for_transport(models, 1.0 - r, || {
                    fresnel::mueller_transmission(cos_air, 1.0 / eta)
                }),
                in_frame: out_frame,
                out_frame,
                weight: if u.is_some() { 1.0 / (1.0 - r) } else { 1.0 },
            }
        });
        let reflected = reflect.then(|| {
            let dir = fresnel::reflect(wo, n_in);
            Interaction {
                dir,
                inside: Some(Inside::Iso),
                mueller: mueller_for_transport(models, r, || f.mueller_reflection()),
                in_frame: out_frame,
                out_frame,
                weight: if u.is_some() {
                    1.0 / r.max(f64::MIN_POSITIVE)
                } else {
                    1.0
                },
            }
        });
        [reflected, refracted]
    }

    /// Absorption along `dist` mm of a segment the camera ray travels along `d` inside the
    /// stone, ending on the facet of normal `normal`. Returns per-channel scalar
    /// transmittances, or — for a wave refracted isotropically in a dichroic or coherent
    /// birefringent stone — a diattenuator, retarder or o/e intensity sum per channel with
    /// its frame (x = the o-wave's E direction).
    pub fn absorb(
        &self,
        models: &Models,
        inside: Inside,
        d: DVec3,
        dist: f64,
        normal: DVec3,
        lambda_nm: &[f64; 4],
    ) -> Absorption {
        let t = |a: DVec4| (-a * dist).exp();
        let pleochroic = models.absorption == AbsorptionModel::Pleochroic && self.pleochroic();
        let mean = || absorption::alpha_isotropic_mean(self.alpha_o, self.alpha_e);
        let alpha_e_at = |cos_theta: f64, cos_rho: f64| {
            if pleochroic {
                absorption::alpha_extraordinary(
                    self.alpha_o,
                    self.alpha_e,
                    &self.uniaxial(),
                    cos_theta,
                    cos_rho,
                )
            } else {
                mean()
            }
        };
        let alpha_o = if pleochroic { self.alpha_o } else { mean() };
        // One wave carrying both o and e: a thin plate, or a segment the per-segment rule
        // kept whole (under `full`, the only way a camera ray is inside as `Iso`).
        let coherent = self.birefringent()
            && inside == Inside::Iso
            && match self.coherence {
                Coherence::Split => false,
                Coherence::Retarder => true,
                Coherence::PerSegment { .. } => models.crystal == CrystalModel::Full,
            };
        if !pleochroic && !coherent {
            return Absorption::Scalar(t(alpha_o));
        }
        match inside {
            Inside::Mode {
                mode: CrystalMode::O,
                ..
            } => Absorption::Scalar(t(alpha_o)),
            Inside::Mode {
                mode: CrystalMode::E,
                k,
            } => Absorption::Scalar(t(alpha_e_at(k.dot(self.axis), k.dot(d)))),
            Inside::Iso => {
                // Without double refraction, the wave's component with E ⟂ (k, c) travels as
                // the o-wave and the other as the e-wave: a diattenuator (weak-absorption
                // dichroism) and, where o and e recombine coherently, a retarder with the
                // plate phase δ = k₀·t·(q_e − q_o) ([`Self::plate_path_difference`],
                // docs/optics.md §7).
                let k_light = -d;
                let e_o = k_light.cross(self.axis);
                let cos_theta = d.dot(self.axis);
                // One direction carries both waves here: no walk-off.
                let (to, te) = (t(alpha_o), t(alpha_e_at(cos_theta, 1.0)));
                if e_o.length_squared() < 1e-20 {
                    return Absorption::Scalar(to);
                }
                let frame_x = e_o.normalize();
                if coherent {
                    let opd = self.plate_path_difference(d, dist, normal);
                    if opd.abs() >= MAX_COHERENT_RETARDATION_MM
                        && self.coherence != Coherence::Retarder
                    {
                        return Absorption::Dephased {
                            t_o: to,
                            t_e: te,
                            frame_x,
                        };
                    }
                    let delta =
                        DVec4::from(lambda_nm.map(|l| std::f64::consts::TAU * opd * 1e6 / l));
                    return Absorption::Retarder {
                        t_o: to,
                        t_e: te,
                        delta,
                        frame_x,
                    };
                }
                Absorption::Diattenuator {
                    t_o: to,
                    t_e: te,
                    frame_x,
                }
            }
        }
    }
}

/// Attenuation of one segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Absorption {
    Scalar(DVec4),
    /// Transmittances for E along `frame_x` (o) and along k × frame_x (e), per channel.
    Diattenuator {
        t_o: DVec4,
        t_e: DVec4,
        frame_x: DVec3,
    },
    /// A diattenuator and a linear retarder on the same axes: the e component lags the o
    /// component by `delta` (radians, per channel).
    Retarder {
        t_o: DVec4,
        t_e: DVec4,
        delta: DVec4,
        frame_x: DVec3,
    },
    /// o and e on one path but past the coherence of white light: their intensities add
    /// (the retarder averaged over its phase), so S2 and S3 in the o/e frame are lost.
    Dephased {
        t_o: DVec4,
        t_e: DVec4,
        frame_x: DVec3,
    },
}

impl Absorption {
    /// Mueller matrix of channel `c` in the frame `frame_x` (identity frame for scalars).
    pub fn mueller(&self, c: usize) -> Mueller {
        match self {
            Absorption::Scalar(t) => Mueller::IDENTITY.scaled(t[c]),
            Absorption::Diattenuator { t_o, t_e, .. } => diattenuator(t_o[c], t_e[c]),
            // The x (o) axis leads by δ when n_e > n_o: a retarder with its fast axis along x.
            Absorption::Retarder {
                t_o, t_e, delta, ..
            } => diattenuator(t_o[c], t_e[c]) * linear_retarder(0.0, delta[c]),
            Absorption::Dephased { t_o, t_e, .. } => {
                let mut m = diattenuator(t_o[c], t_e[c]);
                m.0[2][2] = 0.0;
                m.0[3][3] = 0.0;
                m
            }
        }
    }

    /// Transmittance for unpolarized light: the mean of the two transmittances, never of the
    /// absorbances (docs/physics.md §2).
    pub fn unpolarized(&self) -> DVec4 {
        match self {
            Absorption::Scalar(t) => *t,
            Absorption::Diattenuator { t_o, t_e, .. }
            | Absorption::Retarder { t_o, t_e, .. }
            | Absorption::Dephased { t_o, t_e, .. } => (*t_o + *t_e) * 0.5,
        }
    }
}

#[cfg(test)]
mod tests;
