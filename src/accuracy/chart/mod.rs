//! The speed-against-accuracy chart: every model choice of every chart scene, rendered at
//! doubling sample counts and measured against a full-model reference, so that each
//! simplification shows what it costs (its bias floor) and what it saves (time per sample).
//!
//! Every render is made of two independent halves, so that each point of a curve splits its
//! error into noise and bias (see [`measure`]); the bias at the last point is the choice's
//! *bias floor*, what no number of samples removes. Colour error is CIEDE2000 after S-CIELAB's
//! spatial filtering ([`metrics::scielab_delta_e2000`]): per-pixel ΔE of a Monte Carlo image
//! is dominated by chromatic noise the eye does not resolve, which would hide every bias.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::materials::{AbsorptionModel, CrystalModel, Models};
use crate::render::denoise;
use crate::render::film::Film;
use crate::render::output::{colour, to_srgb8};
use crate::render::progressive::{self, Budget};
use crate::scene::Scene;
use crate::scene::description::{
    AbsorptionSwitch, ColourSwitch, CrystalSwitch, Sampling, SceneDesc, Switch,
};

mod report;

pub use report::write;

use super::metrics;
use super::reference::{self, REFERENCE_DEPTH, Reference};

/// Sizes and sample counts of one chart run.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ChartConfig {
    pub width: u32,
    pub height: u32,
    pub reference_spp: u32,
    /// The last sample count of every curve (a power of two).
    pub max_spp: u32,
    /// Bounce limits swept with the full model.
    pub depths: Vec<u32>,
    /// Birefringences for the ordinary-only sweep on the tourmaline.
    pub delta_n: Vec<f64>,
    pub delta_n_spp: u32,
    /// Render the full factorial of model switches (otherwise one switch at a time).
    pub factorial: bool,
}

impl ChartConfig {
    /// What `docs/speed-vs-accuracy.md` is made with.
    pub fn full() -> Self {
        Self {
            width: 96,
            height: 96,
            reference_spp: 2048,
            max_spp: 128,
            depths: vec![4, 8, 16, 32, 64],
            delta_n: vec![0.0, 0.01, 0.02, 0.05, 0.1, 0.15, 0.2],
            delta_n_spp: 512,
            factorial: true,
        }
    }

    /// A reduced run for CI: small images, few samples, one switch at a time.
    pub fn quick() -> Self {
        Self {
            width: 40,
            height: 40,
            reference_spp: 1024,
            max_spp: 64,
            depths: vec![4, 16],
            delta_n: vec![0.0, 0.05, 0.2],
            delta_n_spp: 256,
            factorial: false,
        }
    }
}

/// One model choice: the four switches and a bounce limit, and how the image is made from
/// the samples (uniform or adaptive sampling, raw or the denoised view).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Choice {
    pub spectral: bool,
    pub polarized: bool,
    pub crystal: CrystalModel,
    pub absorption: AbsorptionModel,
    pub depth: u32,
    #[serde(default)]
    pub sampling: Sampling,
    /// Measured on the denoised view ([`crate::render::denoise`]) instead of the raw mean.
    #[serde(default)]
    pub denoised: bool,
}

impl Choice {
    fn of(models: Models, depth: u32) -> Self {
        Self {
            spectral: models.spectral,
            polarized: models.polarized,
            crystal: models.crystal,
            absorption: models.absorption,
            depth,
            sampling: Sampling::Uniform,
            denoised: false,
        }
    }

    pub fn label(&self) -> String {
        format!(
            "{} {} {} {} d{}{}{}",
            if self.spectral { "spectral" } else { "RGB" },
            if self.polarized { "pol" } else { "unpol" },
            match self.crystal {
                CrystalModel::IsotropicMean => "iso-mean",
                CrystalModel::OrdinaryOnly => "o-only",
                CrystalModel::Full => "o/e",
            },
            match self.absorption {
                AbsorptionModel::Isotropic => "iso-abs",
                AbsorptionModel::Pleochroic => "pleo",
            },
            self.depth,
            if self.sampling == Sampling::Adaptive {
                " adaptive"
            } else {
                ""
            },
            if self.denoised { " denoised" } else { "" }
        )
    }

    fn apply(&self, desc: &SceneDesc) -> SceneDesc {
        let mut d = desc.clone();
        d.render.colour = if self.spectral {
            ColourSwitch::Spectral
        } else {
            ColourSwitch::Rgb
        };
        d.render.polarization = if self.polarized {
            Switch::On
        } else {
            Switch::Off
        };
        d.render.crystal = match self.crystal {
            CrystalModel::IsotropicMean => CrystalSwitch::IsotropicMean,
            CrystalModel::OrdinaryOnly => CrystalSwitch::OrdinaryOnly,
            CrystalModel::Full => CrystalSwitch::Full,
        };
        d.render.absorption = match self.absorption {
            AbsorptionModel::Isotropic => AbsorptionSwitch::Isotropic,
            AbsorptionModel::Pleochroic => AbsorptionSwitch::Pleochroic,
        };
        d.render.max_depth = self.depth;
        d.render.sampling = self.sampling;
        d
    }
}

/// What a scene's stones make distinct: a crystal model only matters for a birefringent stone,
/// an absorption model only for a pleochroic one. Choices equal after this are the same render.
fn effective(scene: &Scene, c: Choice) -> Choice {
    let birefringent = scene.gems.iter().any(|g| g.material.birefringent());
    let pleochroic = scene.gems.iter().any(|g| g.material.pleochroic());
    Choice {
        crystal: if birefringent {
            c.crystal
        } else {
            CrystalModel::IsotropicMean
        },
        absorption: if pleochroic {
            c.absorption
        } else {
            AbsorptionModel::Isotropic
        },
        ..c
    }
}

/// One measurement on a curve.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct Point {
    pub spp: u32,
    pub seconds: f64,
    /// Relative RMSE of linear colour against the truth (reference noise removed).
    pub rel_rmse: f64,
    /// Mean per-pixel ΔE2000 of the displayed image.
    pub delta_e: f64,
    /// RMS S-CIELAB ΔE2000 of the displayed image against the truth (the reference's noise
    /// removed), seen 1:1 on a 96 dpi screen from 60 cm: what the chart draws.
    pub rms_delta_e: f64,
    /// The part of it that is this render's noise …
    pub noise_delta_e: f64,
    /// … and the part that is bias, which no number of samples removes.
    pub bias_delta_e: f64,
    /// Bias in the relative RMSE of linear colour.
    pub bias_rel_rmse: f64,
    /// S1, S2, S3 error as a fraction of the mean intensity (polarized renders only).
    pub stokes: Option<[f64; 3]>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Curve {
    pub choice: Choice,
    pub label: String,
    pub auto: bool,
    pub points: Vec<Point>,
    pub seconds_per_spp: f64,
    /// RMS ΔE2000 that remains at infinite samples.
    pub floor_delta_e: f64,
    pub floor_rel_rmse: f64,
    /// The floor beyond that of the full model at the reference's bounce limit, measured the
    /// same way (√(floor² − control floor²)): the control is unbiased, so whatever floor it
    /// shows is the estimate's own residual (noise not yet in the linear regime, clipping of
    /// fireflies), and this is what the simplification itself costs.
    pub excess_delta_e: f64,
    /// Seconds to reach an RMS ΔE below 1, and whether that was extrapolated from the fit.
    pub time_to_delta_e_1: Option<(f64, bool)>,
    /// What the choice changes on a few facets: the 99th percentile of the 4×4 blocks'
    /// relative bias at the last point against the full model at the reference's bounce
    /// limit in the same colour mode ([`metrics::block_bias`]; both from the same seeds, so
    /// where the choice follows the same paths their noise cancels). `None` where the choice
    /// changes the paths (crystal model, sampler) and the noise cannot be told from a bias.
    #[serde(default)]
    pub excess_block_p99: Option<f64>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SceneChart {
    pub name: String,
    pub reference_spp: u32,
    pub reference_seconds: f64,
    pub reference_noise_delta_e: f64,
    pub reference_noise_rel_rmse: f64,
    pub curves: Vec<Curve>,
    /// Why the auto mode chose its models (from the scene's resolution).
    pub auto_reasons: Vec<String>,
    /// The floor estimated for the unbiased full model at the reference's bounce limit: the
    /// smallest bias this run can tell from noise.
    #[serde(default)]
    pub resolution_delta_e: f64,
}

impl SceneChart {
    pub fn auto(&self) -> Option<&Curve> {
        self.curves.iter().find(|c| c.auto)
    }
}

/// Renders one choice as two independent halves (different seeds) at 1+1, 2+2 … samples up to
/// `max_spp` in all, and measures the average against the reference after each doubling.
///
/// Squared errors add: E|T − R|² = bias² + var T + var R, for T the test average and R the
/// reference (Veach, thesis, 1997, §2.4, for the variance of a Monte Carlo mean). The halves
/// give var T (|A − B|²/4), the reference's halves give var R, so every point carries both its
/// error against the truth, √(E|T − R|² − var R), and its bias, √(E|T − R|² − var T − var R),
/// without any fit. This holds for any error that is a sum of squares of small differences:
/// the linear RMSE exactly, the RMS S-CIELAB ΔE to first order.
fn measure(
    desc: &SceneDesc,
    denoised: bool,
    reference: &Reference,
    max_spp: u32,
    pool: &rayon::ThreadPool,
) -> Result<(Vec<Point>, Halves), String> {
    let scene_a = Scene::build(desc)?;
    let mut other = desc.clone();
    other.render.seed = desc.render.seed ^ 0x5EED_0F0B;
    let scene_b = Scene::build(&other)?;
    let ref_colour = reference.colour();
    let ref_display = reference.display();
    let polarized = scene_a.models.polarized;
    let err = |e: metrics::MetricError| e.to_string();
    let field = &reference.field;
    let mut films = [
        Film::new(scene_a.width, scene_a.height),
        Film::new(scene_b.width, scene_b.height),
    ];
    let mut seconds = 0.0;
    let mut points = Vec::new();
    let mut halves = Halves::default();
    let mut denoiser = denoise::Denoiser::default();
    let ref_noise2 = reference.noise_rms_delta_e.powi(2);
    let ref_rel2 = reference.noise_rel_rmse.powi(2);
    while 2 * films[0].spp < max_spp {
        // Each film doubles its samples in one wave (1, 2, 4 … spp), the chart's checkpoints.
        let budget = Budget::Samples(films[0].spp + films[0].spp.max(1));
        let t = Instant::now();
        for (film, scene) in films.iter_mut().zip([&scene_a, &scene_b]) {
            progressive::render(scene, film, budget, u32::MAX, pool, &|| false, |_| {});
        }
        let (sa, sb) = pool.install(|| {
            let [ma, mb] = films.each_ref().map(Film::mean);
            if !denoised {
                return (ma, mb);
            }
            // Both halves share the guides (they depend on the scene, not the seed).
            (
                denoiser.view(&scene_a, &films[0], &ma),
                denoiser.view(&scene_a, &films[1], &mb),
            )
        });
        seconds += t.elapsed().as_secs_f64();
        let stokes: Vec<_> = sa
            .iter()
            .zip(&sb)
            .map(|(x, y)| std::array::from_fn(|i| 0.5 * (x[i] + y[i])))
            .collect();
        let (ca, cb) = (
            colour(&sa, reference.polarizer_deg),
            colour(&sb, reference.polarizer_deg),
        );
        let c = colour(&stokes, reference.polarizer_deg);
        let shown = to_srgb8(&c, reference.exposure_ev);
        let d2 = field.mean_square(&c, &ref_colour).map_err(err)?;
        let noise2 = 0.25 * field.mean_square(&ca, &cb).map_err(err)?;
        let rel = metrics::rel_rmse(&c, &ref_colour).map_err(err)?;
        let rel_noise2 = metrics::noise_from_halves(&ca, &cb).map_err(err)?.powi(2);
        points.push(Point {
            spp: 2 * films[0].spp,
            seconds,
            rel_rmse: (rel * rel - ref_rel2).max(0.0).sqrt(),
            delta_e: metrics::mean_delta_e2000(&shown, &ref_display).map_err(err)?,
            rms_delta_e: (d2 - ref_noise2).max(0.0).sqrt(),
            noise_delta_e: noise2.sqrt(),
            bias_delta_e: (d2 - noise2 - ref_noise2).max(0.0).sqrt(),
            bias_rel_rmse: (rel * rel - rel_noise2 - ref_rel2).max(0.0).sqrt(),
            stokes: if polarized {
                Some(metrics::stokes_rmse(&stokes, &reference.stokes).map_err(err)?)
            } else {
                None
            },
        });
        halves = [ca, cb];
    }
    Ok((points, halves))
}

/// The two halves' displayed linear colour at a curve's last point.
type Halves = [Vec<[f32; 3]>; 2];

/// The choices charted for a scene: the factorial of the four switches (or each switch turned
/// down from the full model alone) at the scene's bounce limit, the full model at each bounce
/// limit, and the auto mode's choice; duplicates (choices the scene's stones do not tell apart)
/// rendered once.
fn choices(
    desc: &SceneDesc,
    cfg: &ChartConfig,
) -> Result<(Vec<Choice>, Choice, Vec<String>), String> {
    let auto_scene = Scene::build(desc)?;
    let depth = desc.render.max_depth;
    let auto = effective(&auto_scene, Choice::of(auto_scene.models, depth));
    let full = Choice::of(Models::FULL, depth);
    let mut raw = Vec::new();
    if cfg.factorial {
        for spectral in [false, true] {
            for polarized in [false, true] {
                for crystal in [
                    CrystalModel::IsotropicMean,
                    CrystalModel::OrdinaryOnly,
                    CrystalModel::Full,
                ] {
                    for absorption in [AbsorptionModel::Isotropic, AbsorptionModel::Pleochroic] {
                        raw.push(Choice {
                            spectral,
                            polarized,
                            crystal,
                            absorption,
                            depth,
                            ..full
                        });
                    }
                }
            }
        }
    } else {
        raw.push(full);
        raw.push(Choice {
            spectral: false,
            ..full
        });
        raw.push(Choice {
            polarized: false,
            ..full
        });
        raw.push(Choice {
            crystal: CrystalModel::OrdinaryOnly,
            ..full
        });
        raw.push(Choice {
            crystal: CrystalModel::IsotropicMean,
            ..full
        });
        raw.push(Choice {
            absorption: AbsorptionModel::Isotropic,
            ..full
        });
        raw.push(Choice {
            spectral: false,
            polarized: false,
            crystal: CrystalModel::IsotropicMean,
            absorption: AbsorptionModel::Isotropic,
            ..full
        });
    }
    for d in cfg.depths.iter().copied().chain([REFERENCE_DEPTH]) {
        raw.push(Choice { depth: d, ..full });
    }
    raw.push(auto);
    // How the auto model's samples become an image: adaptive sampling, the denoised view.
    raw.push(Choice {
        sampling: Sampling::Adaptive,
        ..auto
    });
    raw.push(Choice {
        denoised: true,
        ..auto
    });
    let mut out: Vec<Choice> = Vec::new();
    for c in raw {
        let e = effective(&auto_scene, c);
        if !out.contains(&e) {
            out.push(e);
        }
    }
    Ok((out, auto, auto_scene.model_reasons.clone()))
}

/// Charts one scene; `progress(fraction of the scene done, step)` before each step.
pub fn chart_scene(
    name: &str,
    desc: &SceneDesc,
    cfg: &ChartConfig,
    pool: &rayon::ThreadPool,
    mut progress: impl FnMut(f64, &str),
) -> Result<SceneChart, String> {
    let mut desc = desc.clone();
    desc.render.width = cfg.width;
    desc.render.height = cfg.height;
    let (list, auto, auto_reasons) = choices(&desc, cfg)?;
    // The reference and each choice count as one step.
    let steps = (list.len() + 1) as f64;
    progress(
        0.0,
        &format!("{name}: reference, {} spp", cfg.reference_spp),
    );
    let reference = reference::render_reference(&desc, cfg.reference_spp, pool, &|_, _| {})?;
    let mut curves = Vec::new();
    let mut halves = Vec::new();
    for (i, choice) in list.iter().enumerate() {
        progress(
            (i + 1) as f64 / steps,
            &format!("{name}: {}/{} {}", i + 1, list.len(), choice.label()),
        );
        let (points, last_halves) = measure(
            &choice.apply(&desc),
            choice.denoised,
            &reference,
            cfg.max_spp,
            pool,
        )?;
        let last = points.last().copied().ok_or("no samples rendered")?;
        let seconds_per_spp = last.seconds / last.spp as f64;
        let (floor_delta_e, floor_rel_rmse) = (last.bias_delta_e, last.bias_rel_rmse);
        // Noise² falls as 1/N: bias² + noise²(N_last)·N_last/N = 1 at N below.
        let time_to_delta_e_1 = time_to_one(&points).map(|t| (t, false)).or_else(|| {
            (floor_delta_e < 1.0).then(|| {
                let n =
                    last.noise_delta_e.powi(2) * last.spp as f64 / (1.0 - floor_delta_e.powi(2));
                (n * seconds_per_spp, true)
            })
        });
        curves.push(Curve {
            choice: *choice,
            label: choice.label(),
            auto: *choice == auto,
            points,
            seconds_per_spp,
            floor_delta_e,
            floor_rel_rmse,
            excess_delta_e: 0.0,
            time_to_delta_e_1,
            excess_block_p99: None,
        });
        halves.push(last_halves);
    }
    let control = effective(
        &Scene::build(&desc)?,
        Choice::of(Models::FULL, REFERENCE_DEPTH),
    );
    let control_floor = curves
        .iter()
        .find(|c| c.choice == control)
        .map_or(0.0, |c| c.floor_delta_e);
    // Blocks against the full model in the choice's own colour mode, from the same seeds:
    // where the choice follows the same paths (polarization, absorption, bounce limit, the
    // view's filter) their noise cancels and a bias of a per cent on a few facets shows;
    // a choice that changes the paths (the crystal model, the sampler) is not resolved.
    let scene = Scene::build(&desc)?;
    let mut blocks = Vec::with_capacity(curves.len());
    for (c, h) in curves.iter().zip(&halves) {
        let same = effective(
            &scene,
            Choice {
                spectral: c.choice.spectral,
                ..Choice::of(Models::FULL, REFERENCE_DEPTH)
            },
        );
        let comparable = c.choice.crystal == same.crystal && c.choice.sampling == same.sampling;
        blocks.push(match curves.iter().position(|k| k.choice == same) {
            Some(i) if comparable => {
                let [fa, fb] = &halves[i];
                let b = metrics::block_bias([&h[0], &h[1]], [fa, fb], desc.render.width)
                    .map_err(|e| e.to_string())?;
                Some(metrics::quantile(&b, 0.99))
            }
            _ => None,
        });
    }
    for (c, b) in curves.iter_mut().zip(blocks) {
        c.excess_block_p99 = b;
        c.excess_delta_e = (c.floor_delta_e.powi(2) - control_floor.powi(2))
            .max(0.0)
            .sqrt();
    }
    Ok(SceneChart {
        name: name.to_string(),
        reference_spp: reference.spp,
        reference_seconds: reference.seconds,
        reference_noise_delta_e: reference.noise_rms_delta_e,
        reference_noise_rel_rmse: reference.noise_rel_rmse,
        curves,
        auto_reasons,
        resolution_delta_e: control_floor,
    })
}

/// Time at which a curve first reaches RMS ΔE < 1, interpolated log–log between its samples.
fn time_to_one(points: &[Point]) -> Option<f64> {
    let i = points.iter().position(|p| p.rms_delta_e < 1.0)?;
    if i == 0 {
        return Some(points[0].seconds);
    }
    let (a, b) = (points[i - 1], points[i]);
    let f = a.rms_delta_e.ln() / (a.rms_delta_e.ln() - b.rms_delta_e.ln());
    Some((a.seconds.ln() + f * (b.seconds.ln() - a.seconds.ln())).exp())
}

/// The ordinary-only (and isotropic-mean) approximation's error against birefringence on the
/// tourmaline: n_e = n_o − Δn, everything else as in the scene. Returns per Δn: (Δn, ΔE of
/// ordinary-only, ΔE of isotropic-mean), noise removed in quadrature.
pub fn delta_n_sweep(
    desc: &SceneDesc,
    cfg: &ChartConfig,
    pool: &rayon::ThreadPool,
    mut progress: impl FnMut(f64, &str),
) -> Result<Vec<(f64, f64, f64)>, String> {
    let mut base = reference::full_model(desc);
    base.render.width = cfg.width;
    base.render.height = cfg.height;
    base.render.max_depth = desc.render.max_depth;
    let mut out = Vec::new();
    for (i, &dn) in cfg.delta_n.iter().enumerate() {
        progress(i as f64 / cfg.delta_n.len() as f64, &format!("Δn = {dn}"));
        let mut d = base.clone();
        for g in &mut d.gems {
            g.material.expand();
            g.material.n_e = g.material.n_o - dn;
        }
        let reference = reference::render_halves(&d, cfg.delta_n_spp, pool)?;
        let mut errors = [0.0; 2];
        for (k, crystal) in [CrystalSwitch::OrdinaryOnly, CrystalSwitch::IsotropicMean]
            .into_iter()
            .enumerate()
        {
            let mut t = d.clone();
            t.render.crystal = crystal;
            let test = reference::render_halves(&t, cfg.delta_n_spp, pool)?;
            let de2 = reference
                .field
                .mean_square(&test.colour(), &reference.colour())
                .map_err(|e| e.to_string())?;
            errors[k] =
                (de2 - reference.noise_rms_delta_e.powi(2) - test.noise_rms_delta_e.powi(2))
                    .max(0.0)
                    .sqrt();
        }
        out.push((dn, errors[0], errors[1]));
    }
    Ok(out)
}

/// The scenes of the chart, by file stem under `scenes/`. `brilliant-lights` is the one
/// whose bias sits on a few facets: a round brilliant lit by two small lights.
pub const CHART_SCENES: [&str; 7] = [
    "tourmaline",
    "diamond",
    "calcite-rhomb",
    "tourmaline-tongs",
    "polariscope",
    "sapphire-oval",
    "brilliant-lights",
];

/// A block error the chart calls visible: 2 % of an 8×8 block's luminance, about the Weber
/// fraction ([`metrics::block_errors`]).
pub const VISIBLE_BLOCK_ERROR: f64 = 0.02;

/// Everything one `gemscope chart` run produced.
#[derive(Debug, Serialize, Deserialize)]
pub struct ChartRun {
    pub config: ChartConfig,
    pub command: String,
    pub machine: String,
    pub date: String,
    pub total_seconds: f64,
    pub scenes: Vec<SceneChart>,
    pub delta_n: Vec<(f64, f64, f64)>,
}

/// Runs the whole chart: every chart scene from `scenes_dir`, the Δn sweep, and writes the SVGs
/// and `speed-vs-accuracy.md` into `out_dir` (charts under `out_dir/charts`);
/// `progress(fraction of the whole run done, step)` before each step (each scene and the
/// sweep count alike).
pub fn run(
    scenes_dir: &Path,
    out_dir: &Path,
    cfg: &ChartConfig,
    command: &str,
    pool: &rayon::ThreadPool,
    mut progress: impl FnMut(f64, &str),
) -> anyhow::Result<ChartRun> {
    let t = Instant::now();
    let mut scenes = Vec::new();
    let mut tourmaline = None;
    let parts = (CHART_SCENES.len() + 1) as f64;
    for (k, name) in CHART_SCENES.iter().enumerate() {
        let name = *name;
        let path = scenes_dir.join(format!("{name}.toml"));
        let desc = crate::scene::load_file(&path, &[])?;
        if name == "tourmaline" {
            tourmaline = Some(desc.clone());
        }
        scenes.push(
            chart_scene(name, &desc, cfg, pool, |f, m| {
                progress((k as f64 + f) / parts, m);
            })
            .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?,
        );
    }
    let tourmaline = tourmaline.ok_or_else(|| anyhow::anyhow!("no tourmaline scene"))?;
    let delta_n = delta_n_sweep(&tourmaline, cfg, pool, |f, m| {
        progress((parts - 1.0 + f) / parts, m)
    })
    .map_err(anyhow::Error::msg)?;
    let run = ChartRun {
        config: cfg.clone(),
        command: command.to_string(),
        machine: machine(pool.current_num_threads()),
        date: today(),
        total_seconds: t.elapsed().as_secs_f64(),
        scenes,
        delta_n,
    };
    write(&run, out_dir)?;
    Ok(run)
}

pub(crate) fn machine(threads: usize) -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    format!("{cpu}, {threads} render threads")
}

/// Today's UTC date (civil-from-days, H. Hinnant, "chrono-Compatible Low-Level Date
/// Algorithms", 2013).
pub(crate) fn today() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let z = (secs / 86_400) as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}

/// Redraws the report and charts of an earlier run from its `charts/chart-data.json` (the
/// numbers are that run's; only the presentation is made again).
pub fn replot(out_dir: &Path) -> anyhow::Result<ChartRun> {
    let path = out_dir.join("charts").join("chart-data.json");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
    let run: ChartRun =
        serde_json::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    write(&run, out_dir)?;
    Ok(run)
}

/// Where `gemscope chart` writes by default.
pub fn default_out_dir() -> PathBuf {
    PathBuf::from("docs")
}
