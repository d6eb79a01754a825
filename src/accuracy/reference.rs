//! Converged reference renders: the full model (spectral, polarized, full o/e, pleochroic) with a
//! deep bounce limit, rendered as two independent halves so that the reference states its own
//! noise (the halves differ only by noise; see [`metrics::noise_from_halves`]).

use std::time::Instant;

use crate::render::film::{Film, PixelStokes};
use crate::render::output::{colour, to_srgb8};
use crate::render::progressive::{self, Budget};
use crate::render::tone::Display;
use crate::scene::Scene;
use crate::scene::description::Tone;
use crate::scene::description::{AbsorptionSwitch, ColourSwitch, CrystalSwitch, SceneDesc, Switch};

use super::metrics::{self, MetricError};

/// The bounce limit of a reference: the renderer's default safety net, so that a reference
/// cuts no path that Russian roulette would let live (the chart's depth sweep shows what a
/// lower limit cuts, and what it saves).
pub const REFERENCE_DEPTH: u32 = 1000;

/// The scene with every physical model switched to its most complete form.
pub fn full_model(desc: &SceneDesc) -> SceneDesc {
    let mut d = desc.clone();
    d.render.polarization = Switch::On;
    d.render.colour = ColourSwitch::Spectral;
    d.render.crystal = CrystalSwitch::Full;
    d.render.absorption = AbsorptionSwitch::Pleochroic;
    d.render.max_depth = REFERENCE_DEPTH;
    d
}

/// A reference image with its noise.
pub struct Reference {
    pub width: u32,
    pub height: u32,
    pub spp: u32,
    /// Mean Stokes image of both halves.
    pub stokes: Vec<PixelStokes>,
    /// Relative RMSE of `stokes` against the truth, estimated from the halves.
    pub noise_rel_rmse: f64,
    /// Mean ΔE2000 between the halves, halved: the displayed reference's own ΔE noise.
    pub noise_delta_e: f64,
    /// The RMS linearised S-CIELAB ΔE2000 of its noise ([`metrics::DeltaEField`]).
    pub noise_rms_delta_e: f64,
    /// The same of its noise as shown through the `compress` display transform
    /// ([`Reference::display_field`]).
    pub noise_rms_delta_e_compress: f64,
    /// Colour differences to this reference.
    pub field: metrics::DeltaEField,
    pub seconds: f64,
    /// The camera polarizer and exposure its displayed image uses.
    pub polarizer_deg: Option<f64>,
    pub exposure_ev: f64,
}

impl Reference {
    pub fn colour(&self) -> Vec<[f32; 3]> {
        colour(&self.stokes, self.polarizer_deg)
    }

    pub fn display(&self) -> Vec<u8> {
        to_srgb8(&self.colour(), self.exposure_ev)
    }

    /// How the reference is shown through `tone`: the display values of linear colours (at
    /// the reference's exposure) and the S-CIELAB field of the reference's own. For `clip`
    /// that is [`Reference::field`] on the linear colours themselves.
    pub fn display_field(
        &self,
        tone: Tone,
    ) -> Result<(Option<Display>, metrics::DeltaEField), MetricError> {
        display_field(
            &self.colour(),
            self.width,
            self.height,
            self.exposure_ev,
            tone,
        )
    }
}

/// See [`Reference::display_field`].
fn display_field(
    truth: &[[f32; 3]],
    width: u32,
    height: u32,
    exposure_ev: f64,
    tone: Tone,
) -> Result<(Option<Display>, metrics::DeltaEField), MetricError> {
    let (display, shown, ev) = match tone {
        Tone::Clip => (None, truth.to_vec(), exposure_ev),
        Tone::Compress => {
            let d = Display { exposure_ev, tone };
            (Some(d), d.map(truth), 0.0)
        }
    };
    let field = metrics::DeltaEField::new(
        &shown,
        width as usize,
        height as usize,
        metrics::DISPLAY_SAMPLES_PER_DEGREE,
        ev,
    )?;
    Ok((display, field))
}

/// Renders the full-model reference of `desc` with `spp` samples per pixel on `pool`.
pub fn render_reference(
    desc: &SceneDesc,
    spp: u32,
    pool: &rayon::ThreadPool,
    progress: &(dyn Fn(u32, u32) + Sync),
) -> Result<Reference, String> {
    render_halves_reporting(&full_model(desc), spp, pool, progress)
}

/// Renders `desc` as it stands in two independent halves of `spp / 2` samples (different
/// seeds) and averages them, keeping the noise estimate.
pub fn render_halves(
    full: &SceneDesc,
    spp: u32,
    pool: &rayon::ThreadPool,
) -> Result<Reference, String> {
    render_halves_reporting(full, spp, pool, &|_, _| {})
}

/// [`render_halves`], calling `progress(samples done, samples in all)` after each wave.
pub fn render_halves_reporting(
    full: &SceneDesc,
    spp: u32,
    pool: &rayon::ThreadPool,
    progress: &(dyn Fn(u32, u32) + Sync),
) -> Result<Reference, String> {
    let desc = full;
    let half_spp = (spp / 2).max(1);
    let t = Instant::now();
    let mut halves = Vec::new();
    for k in 0..2 {
        let mut d = full.clone();
        d.render.seed = desc.render.seed.wrapping_mul(2).wrapping_add(k + 1_000_003);
        let scene = Scene::build(&d)?;
        let mut film = Film::new(scene.width, scene.height);
        // Waves of up to 64 samples: nobody watches a reference refine.
        let budget = Budget::Samples(half_spp);
        let done = if k == 0 { 0 } else { half_spp };
        progressive::render(&scene, &mut film, budget, 64, pool, &|| false, |f| {
            progress(done + f.spp, 2 * half_spp);
        });
        halves.push(pool.install(|| film.mean()));
    }
    let seconds = t.elapsed().as_secs_f64();
    let (a, b) = (&halves[0], &halves[1]);
    let stokes: Vec<PixelStokes> = a
        .iter()
        .zip(b)
        .map(|(x, y)| std::array::from_fn(|i| 0.5 * (x[i] + y[i])))
        .collect();
    let polarizer_deg = desc.effective().camera.polarizer_deg;
    let exposure_ev = desc.render.exposure_ev;
    let err = |e: MetricError| e.to_string();
    let (ca, cb) = (colour(a, polarizer_deg), colour(b, polarizer_deg));
    let noise_rel_rmse = metrics::noise_from_halves(&ca, &cb).map_err(err)?;
    // |a − b| has √2 times the noise of one half, the average of the halves 1/√2 times it.
    let (da, db) = (to_srgb8(&ca, exposure_ev), to_srgb8(&cb, exposure_ev));
    let plain = metrics::delta_e2000_stats(&da, &db).map_err(err)?;
    let (w, h) = (desc.render.width as usize, desc.render.height as usize);
    let field = metrics::DeltaEField::new(
        &colour(&stokes, polarizer_deg),
        w,
        h,
        metrics::DISPLAY_SAMPLES_PER_DEGREE,
        exposure_ev,
    )
    .map_err(err)?;
    let noise_delta_e = 0.5 * plain.mean;
    let noise_rms_delta_e = (0.25 * field.mean_square(&ca, &cb).map_err(err)?).sqrt();
    let truth = colour(&stokes, polarizer_deg);
    let (w32, h32) = (desc.render.width, desc.render.height);
    let (shown, compressed) =
        display_field(&truth, w32, h32, exposure_ev, Tone::Compress).map_err(err)?;
    let map = |c: &[[f32; 3]]| shown.map_or_else(|| c.to_vec(), |d| d.map(c));
    let noise_rms_delta_e_compress =
        (0.25 * compressed.mean_square(&map(&ca), &map(&cb)).map_err(err)?).sqrt();
    Ok(Reference {
        width: full.render.width,
        height: full.render.height,
        spp: 2 * half_spp,
        stokes,
        noise_rel_rmse,
        noise_delta_e,
        noise_rms_delta_e,
        noise_rms_delta_e_compress,
        field,
        seconds,
        polarizer_deg,
        exposure_ev,
    })
}

/// The file format of a cached reference: a magic line, the size, samples, noise figures and
/// render time, then the Stokes image as little-endian `f32`. A cache, not an exchange format:
/// a file that does not read back exactly is rendered again.
const CACHE_MAGIC: &[u8; 8] = b"GSREF02\n";

impl Reference {
    fn to_bytes(&self) -> Vec<u8> {
        let mut b = Vec::with_capacity(64 + self.stokes.len() * 48);
        b.extend_from_slice(CACHE_MAGIC);
        b.extend_from_slice(&self.width.to_le_bytes());
        b.extend_from_slice(&self.height.to_le_bytes());
        b.extend_from_slice(&self.spp.to_le_bytes());
        for v in [
            self.noise_rel_rmse,
            self.noise_delta_e,
            self.noise_rms_delta_e,
            self.seconds,
            self.noise_rms_delta_e_compress,
        ] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        for p in &self.stokes {
            for v in p {
                b.extend_from_slice(&v.to_le_bytes());
            }
        }
        b
    }

    /// Reads a cached reference of `desc`; None when the bytes are not one of its size.
    fn from_bytes(bytes: &[u8], desc: &SceneDesc) -> Option<Self> {
        let rest = bytes.strip_prefix(CACHE_MAGIC)?;
        let (head, image) = rest.split_at_checked(12 + 40)?;
        let u = |i: usize| u32::from_le_bytes(head[i..i + 4].try_into().unwrap_or_default());
        let f = |i: usize| f64::from_le_bytes(head[i..i + 8].try_into().unwrap_or_default());
        let (width, height, spp) = (u(0), u(4), u(8));
        if (width, height) != (desc.render.width, desc.render.height)
            || image.len() != width as usize * height as usize * 48
        {
            return None;
        }
        let stokes: Vec<PixelStokes> = image
            .chunks_exact(48)
            .map(|p| {
                std::array::from_fn(|i| {
                    f32::from_le_bytes(p[4 * i..4 * i + 4].try_into().unwrap_or_default())
                })
            })
            .collect();
        let polarizer_deg = desc.effective().camera.polarizer_deg;
        let exposure_ev = desc.render.exposure_ev;
        let field = metrics::DeltaEField::new(
            &colour(&stokes, polarizer_deg),
            width as usize,
            height as usize,
            metrics::DISPLAY_SAMPLES_PER_DEGREE,
            exposure_ev,
        )
        .ok()?;
        Some(Reference {
            width,
            height,
            spp,
            stokes,
            noise_rel_rmse: f(12),
            noise_delta_e: f(20),
            noise_rms_delta_e: f(28),
            noise_rms_delta_e_compress: f(44),
            field,
            seconds: f(36),
            polarizer_deg,
            exposure_ev,
        })
    }
}

/// A reference of `desc` as it stands (its own models, not the full model: what is measured
/// is how fast noise goes, not a model's bias) with `spp` samples, from the cache folder
/// `dir` when one was rendered before for the same scene, sample count and binary.
///
/// The key hashes the scene's TOML, `spp` and the running executable's bytes, so a rebuilt
/// renderer never compares against another renderer's reference.
pub fn cached_halves(
    desc: &SceneDesc,
    spp: u32,
    pool: &rayon::ThreadPool,
    dir: &std::path::Path,
) -> Result<(Reference, bool), String> {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    toml::to_string(desc)
        .map_err(|e| e.to_string())?
        .hash(&mut h);
    spp.hash(&mut h);
    let exe = std::env::current_exe()
        .and_then(std::fs::read)
        .map_err(|e| format!("cannot read the running binary to key the cache: {e}"))?;
    exe.hash(&mut h);
    let path = dir.join(format!("reference-{:016x}.bin", h.finish()));
    if let Some(r) = std::fs::read(&path)
        .ok()
        .and_then(|b| Reference::from_bytes(&b, desc))
    {
        return Ok((r, true));
    }
    let r = render_halves(desc, spp, pool)?;
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    crate::io::write_atomic(&path, &r.to_bytes()).map_err(|e| e.to_string())?;
    Ok((r, false))
}
