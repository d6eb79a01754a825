//! The scene file, as written by people: TOML, lengths in millimetres, angles in degrees.
//!
//! Every table denies unknown keys, so a typo is an error rather than a silently ignored
//! setting. `docs/scene-format.md` documents each key; keep the two in step.

use serde::{Deserialize, Serialize};

use crate::geometry::cuts::{Cut, EmeraldCut};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneDesc {
    #[serde(default)]
    pub render: RenderDesc,
    pub camera: CameraDesc,
    #[serde(default, rename = "gem")]
    pub gems: Vec<GemDesc>,
    #[serde(default)]
    pub floor: Option<FloorDesc>,
    #[serde(default)]
    pub lighting: LightingDesc,
    /// A gemmological instrument the stones are looked at through (see [`Instrument`]).
    #[serde(default, skip_serializing_if = "Instrument::is_none")]
    pub instrument: Instrument,
}

/// An instrument the scene is seen through. Applied by [`SceneDesc::effective`] before the
/// scene is built, so the CLI and the viewer render the same thing.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Instrument {
    #[default]
    None,
    /// A polariscope: a polarizing light table under the stones (the dome and softboxes off,
    /// no floor), the camera looking straight down through an analyzer (crossed unless the
    /// camera's polarizer is set), and the stones turned about the vertical by `turn_deg`. A
    /// doubly refracting stone goes dark four times per turn (extinction with its vibration
    /// directions along polarizer and analyzer; Hurlbut & Kammerling, *Gemology* 2nd ed.,
    /// Wiley 1991, ch. 8); a singly refracting one stays dark.
    Polariscope {
        #[serde(default)]
        turn_deg: f64,
    },
    /// A dichroscope: two images through analyzers at 0° and 90°, side by side; a pleochroic
    /// stone shows its two colours. The scene is unchanged, but the transport must carry
    /// polarization.
    Dichroscope,
    /// A conoscope: the polariscope with a strongly converging lens (or a conoscopic sphere)
    /// on the stone. Polarized light crosses the stones in every direction up to `cone_deg`
    /// in air, and the image is seen at infinity: each pixel is one direction, where the o
    /// and e waves of that direction meet and interfere. A uniaxial stone seen along its
    /// axis shows the optic figure, a black cross of isogyres along the polarizers and
    /// colour rings; a tilted axis moves it off centre; a `compensator` tells the optic sign
    /// (Hurlbut & Kammerling, *Gemology*, ch. 8; Bloss, *An Introduction to the Methods of
    /// Optical Crystallography*, ch. 9).
    Conoscope {
        #[serde(default = "default_cone")]
        cone_deg: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        compensator: Option<Compensator>,
    },
}

impl Instrument {
    pub fn is_none(&self) -> bool {
        matches!(self, Instrument::None)
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RenderDesc {
    pub width: u32,
    pub height: u32,
    /// Samples per pixel at which refinement stops.
    pub spp: u32,
    /// Longest path, in scattering events: a safety net. Paths end by Russian roulette on what
    /// they carry; a lossless stone keeps all of it, and a cap low enough to cut its paths
    /// darkens it (16 left pixels of a clear diamond at 0.36; 1000 costs the diamond scene
    /// 2.5 % more segments per path and the tourmaline none, docs/performance.md).
    pub max_depth: u32,
    /// Any u64. TOML integers stop at 2⁶³ − 1, so larger seeds are written as a string
    /// (`seed = "18446744073709551615"`, or hex `"0x…"`), and saved that way.
    #[serde(with = "seed_u64")]
    pub seed: u64,
    /// Display exposure in stops; it never changes the rendered radiance.
    pub exposure_ev: f64,
    /// Physical model switches; `auto` picks the cheapest that is exact for the scene.
    pub polarization: Switch,
    /// `rgb` traces the three linear-sRGB channels; `spectral` four hero wavelengths with CIE
    /// colour matching (needed for dispersion).
    pub colour: ColourSwitch,
    /// The wavelengths at which RGB mode evaluates wavelength-dependent effects (the retardance
    /// of thin plates); about the dominant wavelengths of the sRGB primaries.
    pub rgb_wavelengths_nm: [f64; 3],
    pub crystal: CrystalSwitch,
    pub absorption: AbsorptionSwitch,
    /// How samples are spread over the pixels (`render::adaptive`).
    pub sampling: Sampling,
    /// How linear values become display values in PNGs and the viewer (`render::tone`);
    /// display only, like the exposure: EXRs, the probe and every measurement stay linear.
    pub tone: Tone,
    /// How light reaching the floor through a stone (a caustic) is found
    /// (`integrator::caustics`).
    pub caustics: Caustics,
    /// How many of a path's four wavelengths go on past its first dispersive refraction, each
    /// as its own sub-path (`integrator::forks`); 1 keeps the hero alone (pbrt-v4's rule).
    pub wavelength_paths: u32,
    /// Where a camera ray first meets a facet, its reflection is followed beside its
    /// refraction (`integrator::stone_event`), instead of one of them chosen by Fresnel.
    pub split_reflection: bool,
    /// Inside a stone, where light can leave through a facet, the way out is followed beside
    /// the internal reflection instead of one of them chosen by Fresnel
    /// (`integrator::stone_event`); `auto`: in stones of mean index 2 or more, where it pays
    /// (docs/physics.md §15).
    pub split_exits: Switch,
}

/// How the caustics a camera sees on the floor are sampled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Caustics {
    /// Only by camera paths: a floor point's diffuse bounce has to happen to leave through
    /// the stone toward a softbox.
    Path,
    /// Also traced from the softboxes through the stones onto the floor and splatted into
    /// the pixel that sees the floor point; the camera paths leave those paths to them, so
    /// nothing is counted twice. The default where the camera is a perspective one and a
    /// softbox is unpolarized (docs/performance.md, "Caustics from the lights").
    #[default]
    Light,
}

/// The display transform (`render::tone`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Tone {
    /// Each channel clipped at 1: exact below 1.
    Clip,
    /// Luminance rolled off above a knee, hue kept, and a colour too bright for the display
    /// moved toward white at its luminance (as little as it takes) instead of clipped per
    /// channel. The default: the viewer's image reaches a given ΔE no later than with the
    /// clip, and a dispersive diamond's in a fraction of the time (docs/performance.md, "The
    /// display transform").
    #[default]
    Compress,
}

/// How a render spreads its samples over the pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Sampling {
    /// Every pixel gets the same number of samples.
    Uniform,
    /// After a uniform pilot, each pixel gets samples in proportion to its neighbours'
    /// estimated visible error (`render::adaptive`); unbiased, the same number in all. The
    /// default: in the chart it reaches ΔE < 1 0.86–1.26 times as fast as uniform sampling on
    /// the tourmaline, the tongs, the calcite rhomb and the polariscope, and far faster on the
    /// diamond and the sapphire, whose noise is concentrated (docs/speed-vs-accuracy.md,
    /// docs/performance.md).
    #[default]
    Adaptive,
}

/// A seed over the whole u64 range in TOML, whose integers are 64-bit signed: an integer up
/// to 2⁶³ − 1, or a string of a decimal or `0x` hexadecimal u64.
mod seed_u64 {
    use serde::{Deserializer, Serializer, de};

    pub fn serialize<S: Serializer>(seed: &u64, s: S) -> Result<S::Ok, S::Error> {
        match i64::try_from(*seed) {
            Ok(v) => s.serialize_i64(v),
            Err(_) => s.serialize_str(&seed.to_string()),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
        struct Seed;
        impl de::Visitor<'_> for Seed {
            type Value = u64;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a seed: an integer 0 … 2⁶³ − 1, or a string of a u64 up to 18446744073709551615 (decimal or 0x hex)")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<u64, E> {
                u64::try_from(v).map_err(|_| {
                    E::custom(format!(
                        "seed {v} is negative: it must be 0 … 18446744073709551615"
                    ))
                })
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<u64, E> {
                Ok(v)
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<u64, E> {
                let t = v.trim();
                let parsed = match t.strip_prefix("0x").or_else(|| t.strip_prefix("0X")) {
                    Some(hex) => u64::from_str_radix(hex, 16),
                    None => t.parse(),
                };
                parsed.map_err(|_| {
                    let shown: String = v.chars().take(40).collect();
                    E::custom(format!("seed \"{shown}\" is not a u64 (0 … 18446744073709551615, decimal or 0x hex)"))
                })
            }
        }
        d.deserialize_any(Seed)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Switch {
    #[default]
    Auto,
    On,
    Off,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ColourSwitch {
    #[default]
    Auto,
    Rgb,
    Spectral,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum CrystalSwitch {
    #[default]
    Auto,
    IsotropicMean,
    OrdinaryOnly,
    Full,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum AbsorptionSwitch {
    #[default]
    Auto,
    Isotropic,
    Pleochroic,
}

impl Default for RenderDesc {
    fn default() -> Self {
        Self {
            width: 800,
            height: 800,
            spp: 1024,
            max_depth: 1000,
            seed: 0,
            exposure_ev: 0.0,
            polarization: Switch::Auto,
            colour: ColourSwitch::Auto,
            rgb_wavelengths_nm: [612.0, 549.0, 465.0],
            crystal: CrystalSwitch::Auto,
            absorption: AbsorptionSwitch::Auto,
            sampling: Sampling::Adaptive,
            tone: Tone::Compress,
            caustics: Caustics::Light,
            wavelength_paths: 4,
            split_reflection: true,
            split_exits: Switch::Auto,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Projection {
    #[default]
    Perspective,
    Orthographic,
    /// Each pixel one direction of propagation, as the back focal plane of a conoscope's
    /// objective shows it (observed at infinity): image height ∝ sin θ (the Abbe sine
    /// condition), out to `cone_deg` at the edge of the largest centred disc; light
    /// travelling towards the image's right appears on the right. Every ray of the image
    /// passes through `look_at_mm` (the field stop); outside the disc the image is black.
    Conoscopic,
}

/// A retarder plate between the stones and the analyzer, slow axis at 45° (from the image's
/// right towards its top), for reading a crystal's optic sign in the conoscope: opposite
/// quadrants of a uniaxial figure turn blue and yellow, swapped between a positive and a
/// negative crystal (Hurlbut & Kammerling, *Gemology*, ch. 8).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Compensator {
    /// The first-order red (gypsum) plate: 550 nm retardation.
    FirstOrderRed,
    /// A quarter-wave mica plate: 137.5 nm (λ/4 at 550 nm).
    QuarterWave,
}

impl Compensator {
    /// Retardation, nm (taken as the same at every wavelength).
    pub fn retardation_nm(self) -> f64 {
        match self {
            Compensator::FirstOrderRed => 550.0,
            Compensator::QuarterWave => 137.5,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraDesc {
    pub position_mm: [f64; 3],
    #[serde(default)]
    pub look_at_mm: [f64; 3],
    #[serde(default = "up_z")]
    pub up: [f64; 3],
    #[serde(default)]
    pub projection: Projection,
    /// Vertical field of view (perspective).
    #[serde(default = "default_fov")]
    pub fov_deg: f64,
    /// Width of the view (orthographic).
    #[serde(default = "default_view_width")]
    pub view_width_mm: f64,
    /// Half-angle in air of the cone of directions the image spans (conoscopic).
    #[serde(default = "default_cone")]
    pub cone_deg: f64,
    /// Tilts every stone about the camera's horizontal axis through its own centre, as a cutter
    /// rocks a stone to judge it (±30° in the viewer).
    #[serde(default)]
    pub rock_deg: f64,
    /// A linear polarizer in front of the lens: its axis, from the image's right towards its
    /// top. Absent: no filter. Display-only in the viewer (the film keeps full Stokes vectors).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub polarizer_deg: Option<f64>,
    /// A retarder plate in front of the polarizer ([`Compensator`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub compensator: Option<Compensator>,
    /// Render only a window of the image, magnified (the viewer's loupe; pbrt's crop window).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crop: Option<Crop>,
}

/// A magnified window of a full image: the rendered pixel (x, y) is the full image's
/// position (x0 + x/zoom, y0 + y/zoom), so the window sees exactly what the full image does.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Crop {
    /// Size of the full image in pixels (it fixes the aspect the window is cut from).
    pub full_width: u32,
    pub full_height: u32,
    /// Top-left corner of the window in full-image pixels.
    pub x0: f64,
    pub y0: f64,
    /// Rendered pixels per full-image pixel.
    pub zoom: f64,
}

fn up_z() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}
fn default_fov() -> f64 {
    30.0
}
fn default_view_width() -> f64 {
    20.0
}
fn default_cone() -> f64 {
    60.0
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GemDesc {
    #[serde(default = "default_cut")]
    pub cut: Cut,
    /// Longest girdle dimension.
    #[serde(default = "default_size")]
    pub size_mm: f64,
    /// Centre of the girdle.
    #[serde(default)]
    pub position_mm: [f64; 3],
    /// Intrinsic X, then Y, then Z rotation of the stone about its girdle centre.
    #[serde(default)]
    pub rotation_deg: [f64; 3],
    #[serde(default)]
    pub material: MaterialDesc,
    /// `thick`: o and e rays separate (double image); `thin`: they recombine coherently (a
    /// retarder: interference colours); `auto`: thin when the o/e separation at the exit is
    /// below the pixel footprint.
    #[serde(default)]
    pub coherence: Coherence,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Coherence {
    #[default]
    Auto,
    Thick,
    Thin,
}

fn default_cut() -> Cut {
    Cut::Emerald(EmeraldCut::default())
}
fn default_size() -> f64 {
    10.0
}

/// Optical constants of a stone. A uniaxial crystal has two indices and two absorption
/// triples; `n` and `alpha_per_mm` are shorthands that set both (an isotropic stone).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MaterialDesc {
    /// Shorthand: n_o = n_e = n.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub n: Option<f64>,
    /// Ordinary index (E ⊥ c).
    pub n_o: f64,
    /// Extraordinary index (E ∥ c, wave normal ⊥ c).
    pub n_e: f64,
    /// Shorthand: alpha_o = alpha_e.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alpha_per_mm: Option<[f64; 3]>,
    /// Beer–Lambert coefficient (natural log, 1/mm, per linear-sRGB channel) for E ⊥ c.
    pub alpha_o_per_mm: [f64; 3],
    /// The same for E ∥ c.
    pub alpha_e_per_mm: [f64; 3],
    /// Optic axis in the stone's frame: angle from the table normal (z)…
    pub axis_polar_deg: f64,
    /// …and azimuth from the length (x) towards the width (y).
    pub axis_azimuth_deg: f64,
    /// Shape of n(λ) around the indices above (which stay the values at 589.3 nm): `none`,
    /// `cauchy` (with `dispersion_bg`), or a material's published fit: `calcite`, `quartz`,
    /// `sapphire`, `diamond`, `cubic-zirconia`, `bk7`, `tourmaline`.
    pub dispersion: Dispersion,
    /// Gem "dispersion" n(430.8 nm) − n(686.7 nm), for `dispersion = "cauchy"`.
    pub dispersion_bg: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Dispersion {
    #[default]
    None,
    Cauchy,
    Calcite,
    Quartz,
    Sapphire,
    Diamond,
    CubicZirconia,
    Bk7,
    Tourmaline,
}

impl Default for MaterialDesc {
    fn default() -> Self {
        Self {
            n: None,
            n_o: 1.62,
            n_e: 1.62,
            alpha_per_mm: None,
            alpha_o_per_mm: [0.0; 3],
            alpha_e_per_mm: [0.0; 3],
            axis_polar_deg: 90.0,
            axis_azimuth_deg: 0.0,
            dispersion: Dispersion::None,
            dispersion_bg: 0.0,
        }
    }
}

impl MaterialDesc {
    /// Expands the shorthands into the full form (the viewer and exports use that form).
    pub fn expand(&mut self) {
        if let Some(n) = self.n.take() {
            self.n_o = n;
            self.n_e = n;
        }
        if let Some(a) = self.alpha_per_mm.take() {
            self.alpha_o_per_mm = a;
            self.alpha_e_per_mm = a;
        }
    }

    /// The (o, e) dispersion shapes, if any.
    pub fn dispersion_models(
        &self,
    ) -> Option<(
        crate::optics::dispersion::IndexModel,
        crate::optics::dispersion::IndexModel,
    )> {
        use crate::optics::dispersion as d;
        match self.dispersion {
            Dispersion::None => None,
            Dispersion::Cauchy => {
                let m = d::IndexModel::cauchy_from_nd_and_dispersion(self.n_o, self.dispersion_bg);
                Some((m.clone(), m))
            }
            Dispersion::Calcite => Some((d::calcite_o(), d::calcite_e())),
            Dispersion::Quartz => Some((d::quartz_o(), d::quartz_e())),
            Dispersion::Sapphire => Some((d::sapphire_o(), d::sapphire_e())),
            Dispersion::Diamond => Some((d::diamond(), d::diamond())),
            Dispersion::CubicZirconia => Some((d::cubic_zirconia(), d::cubic_zirconia())),
            Dispersion::Bk7 => Some((d::n_bk7(), d::n_bk7())),
            Dispersion::Tourmaline => Some((d::tourmaline_o(), d::tourmaline_e())),
        }
    }

    /// The lower of the two indices (whichever form is in use): the one that sets the critical
    /// angle a cut's default pavilion must clear.
    pub fn lowest_index(&self) -> f64 {
        self.n.unwrap_or(self.n_o.min(self.n_e))
    }

    /// Unit optic axis in the stone's frame.
    pub fn axis(&self) -> glam::DVec3 {
        let (p, a) = (
            self.axis_polar_deg.to_radians(),
            self.axis_azimuth_deg.to_radians(),
        );
        glam::DVec3::new(p.sin() * a.cos(), p.sin() * a.sin(), p.cos())
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FloorDesc {
    pub z_mm: f64,
    /// Diffuse reflectance (linear sRGB) of the paper.
    pub albedo: [f64; 3],
    /// Spacing of the printed grid; 0 prints none.
    pub grid_mm: f64,
    pub line_width_mm: f64,
    /// Reflectance of the printed lines and text.
    pub line_albedo: [f64; 3],
    /// Text printed on the paper (ASCII; `\n` starts a new line), centred on `text_center_mm`,
    /// reading along +x with its top towards +y. Empty prints none.
    pub text: String,
    /// Height of one line of text (the 8-dot glyph cell).
    pub text_height_mm: f64,
    pub text_center_mm: [f64; 2],
}

impl Default for FloorDesc {
    fn default() -> Self {
        Self {
            z_mm: 0.0,
            albedo: [0.75, 0.75, 0.75],
            grid_mm: 5.0,
            line_width_mm: 0.3,
            line_albedo: [0.05, 0.05, 0.05],
            text: String::new(),
            text_height_mm: 2.0,
            text_center_mm: [0.0, 0.0],
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LightingDesc {
    /// Turns every softbox about the vertical axis.
    pub rotation_deg: f64,
    /// What the camera sees where its rays miss everything (linear sRGB). Left out, it sees the
    /// dome. Only the backdrop changes: reflections and refractions still see the dome.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub background: Option<[f64; 3]>,
    pub dome: DomeDesc,
    pub softbox: Vec<SoftboxDesc>,
}

impl Default for LightingDesc {
    fn default() -> Self {
        Self {
            rotation_deg: 0.0,
            background: None,
            dome: DomeDesc::default(),
            softbox: Vec::new(),
        }
    }
}

/// Environment radiance: a vertical gradient from horizon to zenith, a flat value below.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DomeDesc {
    /// `gradient` (horizon → zenith), or the gem cutters' test lights: `iso` (uniform,
    /// `zenith` everywhere above the horizon) and `cos` (`zenith` × cosine of the angle from
    /// the zenith).
    pub model: DomeModel,
    pub zenith: [f64; 3],
    pub horizon: [f64; 3],
    pub ground: [f64; 3],
    /// Half-angle of the observer's head shadow: the dome is dark within this cone around the
    /// direction from the scene's centre to the camera (0 disables it; 10° by default, as in
    /// cutters' ISO/COS renders).
    pub head_shadow_deg: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum DomeModel {
    #[default]
    Gradient,
    Iso,
    Cos,
}

impl Default for DomeDesc {
    fn default() -> Self {
        Self {
            model: DomeModel::Gradient,
            zenith: [0.25, 0.25, 0.27],
            horizon: [0.05, 0.05, 0.05],
            ground: [0.02, 0.02, 0.02],
            // Real viewing: the observer's head hides about this much of the sky behind them.
            head_shadow_deg: 10.0,
        }
    }
}

/// A one-sided rectangular emitter aimed at the origin.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SoftboxDesc {
    pub azimuth_deg: f64,
    pub elevation_deg: f64,
    pub distance_mm: f64,
    pub width_mm: f64,
    pub height_mm: f64,
    /// Emitted radiance, linear sRGB (before any polarizing sheet).
    pub radiance: [f64; 3],
    /// A polarizing sheet over the softbox: its axis, from the box's horizontal edge towards
    /// its other edge. Absent: unpolarized.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub polarizer_deg: Option<f64>,
}

impl Default for SoftboxDesc {
    fn default() -> Self {
        Self {
            azimuth_deg: 0.0,
            elevation_deg: 45.0,
            distance_mm: 200.0,
            width_mm: 100.0,
            height_mm: 100.0,
            radiance: [5.0, 5.0, 5.0],
            polarizer_deg: None,
        }
    }
}
