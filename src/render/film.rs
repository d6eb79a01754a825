//! Per-pixel sample sums, tiles, and the work of one wave.
//!
//! A wave adds `count` samples to every pixel. Each tile copies its sums out of the film, adds
//! its samples in sample order, and the finished tiles replace the film's: so a pixel's sum
//! is always s₀ + s₁ + … in order, whatever the wave sizes or the thread count, and a cancelled
//! wave leaves the film as it was.
//!
//! The film keeps its sums tile by tile, each tile's pixels in one buffer, so a finished wave
//! replaces a tile's buffer by the new one instead of copying it into a row-major image, and
//! an empty film holds no buffers at all: the first pass writes every sum once, on the thread
//! that rendered its tile (a row-major film cost the first 800×800 pass about 55 ms, a tenth
//! of its time, faulting in and copying 76 MB on one thread; docs/performance.md).

use std::sync::Arc;

use glam::DVec3;
use rayon::prelude::*;

use super::adaptive::{self, PILOT_SPP, Plan};
use crate::integrator::{self, PathSamples, PathStats, StokesRgb};
use crate::sampling::{PixelPoint, Rng, pixel_point};
use crate::scene::Scene;
use crate::scene::description::Sampling;
use crate::spectrum::wavelength_sample;

pub const TILE: u32 = 32;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    pub x0: u32,
    pub y0: u32,
    pub w: u32,
    pub h: u32,
}

pub fn tiles(width: u32, height: u32) -> Vec<Tile> {
    let mut out = Vec::new();
    for y0 in (0..height).step_by(TILE as usize) {
        for x0 in (0..width).step_by(TILE as usize) {
            out.push(Tile {
                x0,
                y0,
                w: TILE.min(width - x0),
                h: TILE.min(height - y0),
            });
        }
    }
    out
}

/// A sample whose value came out NaN or infinite: zeroed, counted, and kept for reproduction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BadSample {
    pub x: u32,
    pub y: u32,
    pub sample: u32,
}

#[derive(Clone, Debug, Default)]
pub struct WaveStats {
    pub paths: PathStats,
    /// The light paths' counters ([`integrator::caustics`]).
    pub light: PathStats,
    pub bad_samples: u64,
    pub first_bad: Option<BadSample>,
}

impl WaveStats {
    fn add(&mut self, o: &WaveStats) {
        self.paths += o.paths;
        self.light += o.light;
        self.bad_samples += o.bad_samples;
        if self.first_bad.is_none() {
            self.first_bad = o.first_bad;
        }
    }
}

/// Per pixel: Stokes S0…S3 of each linear-sRGB channel, `[c * 4 + i]`.
pub type PixelStokes = [f32; 12];
type Sum = [f64; 12];

/// Per pixel, mean per sample: segments traced, of them inside a stone, of them as an
/// extraordinary wave (the path-statistics views).
pub type PixelPaths = [f32; 3];
type PathSum = [f64; 3];

/// What a film or a preview yields: Stokes and path statistics per pixel.
pub type Image = (Vec<PixelStokes>, Vec<PixelPaths>);

fn path_sum(s: PathStats) -> PathSum {
    [s.segments, s.stone_inner, s.e_segments].map(|v| v as f64)
}

fn flatten(s: &StokesRgb) -> Sum {
    let mut out = [0.0; 12];
    for c in 0..3 {
        out[c * 4..c * 4 + 4].copy_from_slice(&s[c]);
    }
    out
}

/// Accumulated Stokes sums. With uniform sampling every pixel holds `spp` samples; with
/// adaptive sampling `spp` is the nominal count and each pixel holds what its rate gives
/// ([`adaptive::Plan::count`]).
#[derive(Clone, Debug)]
pub struct Film {
    pub width: u32,
    pub height: u32,
    pub spp: u32,
    /// The adaptive rates, fixed once the pilot is done; None: every pixel holds `spp`.
    plan: Option<Arc<Plan>>,
    tiles: Vec<Tile>,
    /// Per tile of `tiles`, its pixels row by row; empty while `spp` is 0.
    sums: Vec<TileSums>,
    /// Tile buffers no longer read (a replaced wave's, or those of the film this one was
    /// recycled from), which the next wave writes into: their pages are already faulted in.
    /// A fresh 800×800 film is 102 MB, and faulting 77 MB of it in was about 35 ms of a first pass
    /// (docs/performance.md, "Film memory"). At most two films' worth: a wave's output and the
    /// one it replaced.
    spare: Vec<TileSums>,
    /// The light-traced caustics ([`integrator::caustics`]): per pixel, row-major, the sum of
    /// the splats (linear sRGB) and of their squared luminance (the caustic's own noise, for
    /// [`Film::luminance_variance`]); empty where the scene traces none.
    caustics: Vec<[f64; 4]>,
    /// Light paths traced: `spp` × [`crate::integrator::caustics::paths_per_sample`] once any are.
    light_paths: u64,
    pub stats: WaveStats,
}

impl Film {
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            spp: 0,
            plan: None,
            tiles: tiles(width, height),
            sums: Vec::new(),
            spare: Vec::new(),
            caustics: Vec::new(),
            light_paths: 0,
            stats: WaveStats::default(),
        }
    }

    /// An empty film of the given size that reuses this one's buffers: what a restart does,
    /// so that the first pass after a slider change writes into memory already in use.
    pub fn recycle(mut self, width: u32, height: u32) -> Self {
        let mut film = Self::new(width, height);
        self.spare.append(&mut self.sums);
        film.spare = self.spare;
        film.trim_spare();
        film
    }

    /// Lets the spare buffers go, keeping the sums: for a film that is done and waits, so that
    /// it holds one film's worth (enough for the first pass of a [`Film::recycle`]d one), not
    /// two.
    pub fn shed_spares(&mut self) {
        self.spare = Vec::new();
    }

    /// The adaptive rates, once the pilot is done.
    pub fn plan(&self) -> Option<&Plan> {
        self.plan.as_deref()
    }

    /// Samples pixel (x, y) holds.
    pub fn samples_at(&self, x: u32, y: u32) -> u32 {
        let pixel = (y * self.width + x) as usize;
        self.plan
            .as_ref()
            .map_or(self.spp, |p| p.count(pixel, self.spp))
    }

    /// Each pixel's sum over its sample count, row-major from the top-left. One band of tiles
    /// per task on the current rayon pool: on one thread an 800×800 image took 10 ms, 27 ms
    /// with its 38 MB freshly faulted in, after every wave the viewer shows
    /// (docs/performance.md, "Film memory").
    fn means<const N: usize>(
        &self,
        sums: impl Fn(&TileSums) -> &[[f64; N]] + Sync,
    ) -> Vec<[f32; N]> {
        let w = self.width as usize;
        let mut image = vec![[0.0; N]; w * self.height as usize];
        let inverse = |n: u32| if n > 0 { 1.0 / n as f64 } else { 0.0 };
        let k = inverse(self.spp);
        if image.is_empty() {
            return image;
        }
        let cols = self.width.div_ceil(TILE) as usize;
        let bands = image.par_chunks_mut(w * TILE as usize);
        let tiles = self.tiles.par_chunks(cols).zip(self.sums.par_chunks(cols));
        bands.zip(tiles).for_each(|(band, (tiles, tile_sums))| {
            for (tile, s) in tiles.iter().zip(tile_sums) {
                for (row, src) in sums(s).chunks_exact(tile.w as usize).enumerate() {
                    let start = row * w + tile.x0 as usize;
                    let dst = band[start..start + src.len()].iter_mut().zip(src);
                    match &self.plan {
                        None => dst.for_each(|(d, v)| *d = v.map(|x| (x * k) as f32)),
                        Some(plan) => {
                            let first = (tile.y0 as usize + row) * w + tile.x0 as usize;
                            for (i, (d, v)) in dst.enumerate() {
                                let k = inverse(plan.count(first + i, self.spp));
                                *d = v.map(|x| (x * k) as f32);
                            }
                        }
                    }
                }
            }
        });
        image
    }

    /// Per pixel, the variance of its mean clipped luminance, from the sample moments; with one
    /// sample, the square of that sample (noise as large as the value, for want of better).
    pub fn luminance_variance(&self) -> Vec<f32> {
        let m = self.means(|s| &s.moments);
        m.iter()
            .enumerate()
            .map(|(i, &[y, y2])| {
                let (x, row) = (i as u32 % self.width.max(1), i as u32 / self.width.max(1));
                let n = self.samples_at(x, row) as f32;
                let camera = if n >= 2.0 {
                    ((y2 - y * y) / (n - 1.0)).max(0.0)
                } else {
                    y2
                };
                camera + self.caustic_variance(i)
            })
            .collect()
    }

    /// The variance of pixel `i`'s light-traced caustic, a mean over N light paths of which
    /// most add nothing to it: (Σ Y²/N − (ΣY/N)²)/N.
    fn caustic_variance(&self, i: usize) -> f32 {
        let Some(c) = self.caustics.get(i) else {
            return 0.0;
        };
        let n = self.light_paths.max(1) as f64;
        let y = crate::spectrum::colour::luminance([c[0], c[1], c[2]]) / n;
        ((c[3] / n - y * y).max(0.0) / n) as f32
    }

    /// Mean radiance per pixel, row-major from the top-left: the camera samples' mean and
    /// the light paths' splats over their number (unpolarized: S0 of each channel).
    pub fn mean(&self) -> Vec<PixelStokes> {
        let mut image = self.means(|s| &s.stokes);
        if self.light_paths > 0 && self.caustics.len() == image.len() {
            let k = 1.0 / self.light_paths as f64;
            image
                .par_iter_mut()
                .zip(self.caustics.par_iter())
                .for_each(|(px, c)| {
                    for (ch, v) in c[..3].iter().enumerate() {
                        px[ch * 4] = (f64::from(px[ch * 4]) + v * k) as f32;
                    }
                });
        }
        image
    }

    /// Mean albedo of the floor's plane where each pixel's samples meet it (1 where they do
    /// not), in the order of [`Film::mean`]: a floor pixel's radiance over it is the light
    /// the floor receives, with the print's coverage noise divided out.
    pub fn sample_albedo(&self) -> Vec<[f32; 3]> {
        self.means(|s| &s.albedo)
    }

    /// Mean path statistics per pixel and sample, in the order of [`Film::mean`].
    pub fn mean_paths(&self) -> Vec<PixelPaths> {
        self.means(|s| &s.paths)
    }

    /// Adds `count` samples per pixel (nominal, with adaptive sampling), numbered from the
    /// film's current count. Returns false, leaving the film untouched, if `cancelled` turned
    /// true before every tile was done. Runs on the current rayon pool.
    ///
    /// With adaptive sampling a wave that crosses the end of the pilot is rendered as two, so
    /// that the rates are fixed from exactly [`PILOT_SPP`] samples whatever the wave sizes; a
    /// cancel during the second part keeps the first.
    pub fn add_wave(
        &mut self,
        scene: &Scene,
        count: u32,
        cancelled: &(dyn Fn() -> bool + Sync),
    ) -> bool {
        let adaptive = scene.desc.render.sampling == Sampling::Adaptive;
        if adaptive && self.spp < PILOT_SPP && self.spp + count > PILOT_SPP {
            let pilot = PILOT_SPP - self.spp;
            return self.add_wave(scene, pilot, cancelled)
                && self.add_wave(scene, count - pilot, cancelled);
        }
        if !self.add_samples(scene, count, cancelled) {
            return false;
        }
        if adaptive && self.spp == PILOT_SPP && self.plan.is_none() {
            let moments = self.means(|s| &s.moments);
            let moments: Vec<[f64; 2]> = moments
                .iter()
                .map(|m| m.map(|v| f64::from(v) * f64::from(PILOT_SPP)))
                .collect();
            let cost: Vec<f64> = self.mean_paths().iter().map(|p| f64::from(p[0])).collect();
            self.plan = Some(Arc::new(Plan::from_pilot(
                self.width,
                self.height,
                &moments,
                &cost,
            )));
        }
        true
    }

    /// One wave of [`Film::add_wave`].
    fn add_samples(
        &mut self,
        scene: &Scene,
        count: u32,
        cancelled: &(dyn Fn() -> bool + Sync),
    ) -> bool {
        let first = self.spp;
        let plan = self.plan.as_deref();
        let width = self.width;
        let range = |x: u32, y: u32| match plan {
            None => (first, first + count),
            Some(p) => {
                let pixel = (y * width + x) as usize;
                (p.count(pixel, first), p.count(pixel, first + count))
            }
        };
        let old = &self.sums;
        let keep = self.spare.len().saturating_sub(self.tiles.len());
        let mut into: Vec<TileSums> = self.spare.split_off(keep);
        into.resize_with(self.tiles.len(), Default::default);
        // A cancelled tile hands its buffers back unused (`Err`), so that a restart, which
        // cancels the wave in flight, keeps every buffer for the film that follows.
        let done: Vec<Result<(TileSums, WaveStats), TileSums>> = self
            .tiles
            .par_iter()
            .zip(into)
            .enumerate()
            .map(|(i, (&tile, into))| {
                if cancelled() {
                    return Err(into);
                }
                let out = render_tile(scene, tile, old.get(i), &range, into);
                std::thread::yield_now();
                Ok(out)
            })
            .collect();
        let light = if done.iter().any(Result::is_err) {
            Err(())
        } else {
            super::light_wave::light_wave(scene, &self.caustics, first, count, cancelled)
        };
        let Ok(light) = light else {
            self.spare
                .extend(done.into_iter().map(|r| r.map_or_else(|b| b, |(s, _)| s)));
            self.trim_spare();
            return false;
        };
        let mut sums = Vec::with_capacity(done.len());
        for (s, stats) in done.into_iter().flatten() {
            sums.push(s);
            self.stats.add(&stats);
        }
        self.spare
            .append(&mut std::mem::replace(&mut self.sums, sums));
        self.trim_spare();
        if let Some((caustics, paths, stats)) = light {
            self.caustics = caustics;
            self.light_paths += paths;
            self.stats.light += stats;
        }
        self.spp += count;
        true
    }

    /// The spare buffers the next waves can use, and no more: one film's worth while the film
    /// holds sums (each wave hands back the set it replaces), two while it is empty (its
    /// first wave replaces nothing). So a film and its spares never exceed two films'
    /// worth, what a wave needs anyway (the sums it reads and those it writes).
    fn trim_spare(&mut self) {
        let sets = if self.sums.is_empty() { 2 } else { 1 };
        self.spare.truncate(sets * self.tiles.len());
    }
}

/// One tile's sums, its pixels row by row.
#[derive(Clone, Debug, Default)]
struct TileSums {
    stokes: Vec<Sum>,
    paths: Vec<PathSum>,
    /// Σ Y and Σ Y² of the clipped sample luminance ([`adaptive::clipped_luminance`]): the
    /// adaptive pilot's noise and the denoiser's variance.
    moments: Vec<[f64; 2]>,
    /// Σ of the floor's albedo where each sample's camera ray meets the floor's plane (1
    /// where it does not): what the denoiser divides a floor pixel's radiance by.
    albedo: Vec<[f64; 3]>,
}

/// Renders samples `range(x, y)` of every pixel of `tile` onto its sums so far (`old`; none:
/// zero), into the buffers of `into` (emptied first; their allocation is what is reused).
fn render_tile(
    scene: &Scene,
    tile: Tile,
    old: Option<&TileSums>,
    range: &(impl Fn(u32, u32) -> (u32, u32) + Sync),
    into: TileSums,
) -> (TileSums, WaveStats) {
    let n = (tile.w * tile.h) as usize;
    let mut out = into;
    out.stokes.clear();
    out.paths.clear();
    out.moments.clear();
    out.albedo.clear();
    out.stokes.reserve(n);
    out.paths.reserve(n);
    out.moments.reserve(n);
    out.albedo.reserve(n);
    let mut stats = WaveStats::default();
    for y in tile.y0..tile.y0 + tile.h {
        for x in tile.x0..tile.x0 + tile.w {
            let pixel = out.stokes.len();
            let mut acc = old.map_or([0.0; 12], |o| o.stokes[pixel]);
            let mut moments = old.map_or([0.0; 2], |o| o.moments[pixel]);
            let mut albedo = old.map_or([0.0; 3], |o| o.albedo[pixel]);
            let before = stats.paths;
            let (from, to) = range(x, y);
            for s in from..to {
                let (v, a) = sample_and_albedo(scene, x, y, s, &mut stats.paths, true);
                let v = flatten(&v);
                if v.iter().all(|x| x.is_finite()) {
                    for (a, b) in acc.iter_mut().zip(v) {
                        *a += b;
                    }
                    for (sum, a) in albedo.iter_mut().zip(a.to_array()) {
                        *sum += a;
                    }
                    let y = adaptive::clipped_luminance([v[0], v[4], v[8]]);
                    moments[0] += y;
                    moments[1] += y * y;
                } else {
                    stats.bad_samples += 1;
                    stats.first_bad.get_or_insert(BadSample { x, y, sample: s });
                }
            }
            out.stokes.push(acc);
            out.moments.push(moments);
            out.albedo.push(albedo);
            let mut p = old.map_or([0.0; 3], |o| o.paths[pixel]);
            for (a, b) in p.iter_mut().zip(path_sum(stats.paths - before)) {
                *a += b;
            }
            out.paths.push(p);
        }
    }
    (out, stats)
}

/// One sample of pixel (x, y): a camera ray through the pixel traced to its radiance. Its
/// position in the pixel, its wavelengths and the first stone events' branch choices are the
/// pixel's scrambled Sobol' points numbered by the sample ([`pixel_point`], [`PathSamples`]):
/// each sample is uniform, so the estimate stays unbiased, while a pixel's samples spread
/// over its area and split between the branches in proportion to their probabilities instead
/// of at random. `split`: as [`integrator::radiance`] takes it, true for a film's samples,
/// which light paths complete.
pub fn sample_pixel(
    scene: &Scene,
    x: u32,
    y: u32,
    sample: u32,
    stats: &mut PathStats,
    split: bool,
) -> StokesRgb {
    sample_and_albedo(scene, x, y, sample, stats, split).0
}

/// [`sample_pixel`], and the floor's albedo where the sample's camera ray meets the floor's
/// plane (1 where it does not; see [`crate::scene::Floor::albedo_along`]).
fn sample_and_albedo(
    scene: &Scene,
    x: u32,
    y: u32,
    sample: u32,
    stats: &mut PathStats,
    split: bool,
) -> (StokesRgb, DVec3) {
    let pixel = y as u64 * scene.width as u64 + x as u64;
    let mut rng = Rng::for_sample(scene.seed, pixel, sample as u64);
    let PixelPoint {
        position: [u, v],
        wavelength,
        events,
    } = pixel_point(scene.seed, pixel, sample);
    let Some(ray) = scene.camera.ray(x as f64 + u, y as f64 + v) else {
        stats.paths += 1;
        return ([[0.0; 4]; 3], DVec3::ONE);
    };
    let albedo = scene.floor.as_ref().and_then(|f| f.albedo_along(&ray));
    let samples = PathSamples {
        u_lambda: if scene.models.spectral {
            wavelength_sample(wavelength, rng.next_f64())
        } else {
            0.0
        },
        events,
    };
    let l = integrator::radiance(scene, ray, &samples, &mut rng, stats, split);
    (l, albedo.unwrap_or(DVec3::ONE))
}

/// A coarse image: one sample per `block`×`block` square, drawn from streams that the full
/// render never uses, so previews do not perturb the converged image.
pub fn preview(scene: &Scene, block: u32, stats: &mut PathStats) -> Image {
    let (w, h) = (scene.width, scene.height);
    let bw = w.div_ceil(block);
    let bh = h.div_ceil(block);
    let cells: Vec<(Sum, PathStats)> = (0..bw * bh)
        .into_par_iter()
        .map(|i| {
            let (bx, by) = (i % bw, i / bw);
            let x = (bx * block + block / 2).min(w - 1);
            let y = (by * block + block / 2).min(h - 1);
            let mut st = PathStats::default();
            let v = flatten(&sample_pixel(scene, x, y, u32::MAX - block, &mut st, false));
            (
                if v.iter().all(|x| x.is_finite()) {
                    v
                } else {
                    [0.0; 12]
                },
                st,
            )
        })
        .collect();
    for (_, st) in &cells {
        *stats += *st;
    }
    // Spreading the cells over the full-size image is most of a preview's time (a fresh
    // 38 MB at 800×800, faulted in as it is written), so the rows are filled in parallel.
    let cell_values: Vec<(PixelStokes, PixelPaths)> = cells
        .iter()
        .map(|(v, st)| (v.map(|x| x as f32), path_sum(*st).map(|x| x as f32)))
        .collect();
    let mut out = vec![[0.0f32; 12]; (w * h) as usize];
    let mut out_paths = vec![[0.0f32; 3]; (w * h) as usize];
    out.par_chunks_mut(w as usize)
        .zip(out_paths.par_chunks_mut(w as usize))
        .enumerate()
        .for_each(|(y, (row, prow))| {
            let cells = &cell_values[(y as u32 / block * bw) as usize..][..bw as usize];
            for (x, (s, p)) in row.iter_mut().zip(prow.iter_mut()).enumerate() {
                (*s, *p) = cells[x / block as usize];
            }
        });
    (out, out_paths)
}

/// Bytes a render of one pixel holds at its peak: two sets of tile sums (a wave reads one and
/// writes the other; Stokes 96, path statistics 24, luminance moments 16, sample albedo 24,
/// light-traced caustics 32 bytes each) and the
/// images taken from them (means, the denoised view, display pixels: about 130 bytes).
pub const PEAK_BYTES_PER_PIXEL: u64 = 2 * (96 + 24 + 16 + 24 + 32) + 130;

/// Refuses, with the figures, a render that needs more memory than this machine has available
/// (Linux's MemAvailable; elsewhere nothing is checked): an allocation that fails aborts the
/// process, with no message that says why.
pub fn check_memory(width: u32, height: u32) -> Result<(), String> {
    let need = u64::from(width) * u64::from(height) * PEAK_BYTES_PER_PIXEL;
    let available = std::fs::read_to_string("/proc/meminfo").ok().and_then(|m| {
        m.lines()
            .find_map(|l| l.strip_prefix("MemAvailable:"))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
            .map(|kb| kb * 1024)
    });
    match available {
        Some(avail) if need > avail => Err(format!(
            "a {width}×{height} render needs about {:.1} GB ({PEAK_BYTES_PER_PIXEL} bytes per \
             pixel) and this machine has {:.1} GB available; render it smaller, or in crops \
             (camera.crop)",
            need as f64 / 1e9,
            avail as f64 / 1e9
        )),
        _ => Ok(()),
    }
}

/// Samples per wave after a restart: 1, 1, 2, 2, 2, then `cap` per wave (at most 2 before
/// 8), never past `target`. The viewer shows a snapshot after each wave, at 1, 2, 4, 6 and
/// 8 spp: a young image changes most, and the default tourmaline's denoised view crosses
/// RMS ΔE 1 between 4 and 8 spp (docs/performance.md, "Time to a clean image"), where a
/// snapshot at 6 costs less than the two samples it spares.
pub fn wave_size(done: u32, target: u32, cap: u32) -> u32 {
    let cap = cap.max(1);
    let n = match done {
        0 | 1 => 1,
        2..=7 => 2.min(cap),
        d => d.min(cap),
    };
    n.min(target.saturating_sub(done))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Scene, default_desc};

    /// The default scene at 45×37, no multiple of the tile size.
    fn odd_sized() -> (crate::scene::SceneDesc, Scene) {
        let mut desc = default_desc();
        desc.render.width = 45;
        desc.render.height = 37;
        let scene = Scene::build(&desc).expect("scene");
        (desc, scene)
    }

    fn film_of(desc: &crate::scene::SceneDesc) -> Film {
        let scene = Scene::build(desc).expect("scene");
        let mut f = Film::new(scene.width, scene.height);
        assert!(f.add_wave(&scene, 2, &|| false));
        f
    }

    /// The film is kept tile by tile: its row-major means must put every pixel's own samples
    /// in its place (a size that is no multiple of the tile), waves of any split must give
    /// the same bits, and a cancelled wave must leave the film exactly as it was.
    #[test]
    fn tiles_land_in_place_and_cancelled_waves_change_nothing() {
        let (_, scene) = odd_sized();
        let mut one = Film::new(45, 37);
        assert!(one.add_wave(&scene, 3, &|| false));
        let mut split = Film::new(45, 37);
        for n in [1, 2] {
            assert!(split.add_wave(&scene, n, &|| false));
        }
        let before = split.mean();
        assert!(!split.add_wave(&scene, 4, &|| true));
        assert_eq!(split.spp, 3);
        assert_eq!(split.mean(), before);
        assert_eq!(one.mean(), before);
        assert_eq!(one.mean_paths(), split.mean_paths());
        for (x, y) in [(0, 0), (44, 0), (31, 31), (32, 32), (44, 36), (7, 33)] {
            let mut st = PathStats::default();
            let mut sum = [0.0; 12];
            for s in 0..3 {
                for (a, b) in sum
                    .iter_mut()
                    .zip(flatten(&sample_pixel(&scene, x, y, s, &mut st, true)))
                {
                    *a += b;
                }
            }
            let expect = sum.map(|v| (v * (1.0 / 3.0)) as f32);
            assert_eq!(before[(y * 45 + x) as usize], expect, "pixel ({x}, {y})");
            let paths = path_sum(st).map(|v| (v * (1.0 / 3.0)) as f32);
            assert_eq!(one.mean_paths()[(y * 45 + x) as usize], paths);
        }
        assert!(Film::new(45, 37).mean().iter().all(|p| *p == [0.0; 12]));
        assert!(Film::new(0, 37).mean().is_empty() && Film::new(45, 0).mean_paths().is_empty());
    }

    /// Where each tile buffer's pixels live: to see which allocations a wave reused.
    fn addresses(sums: &[TileSums]) -> Vec<(usize, usize)> {
        sums.iter()
            .map(|s| (s.stokes.as_ptr() as usize, s.paths.as_ptr() as usize))
            .collect()
    }

    /// Spare buffers change nothing but where the sums live: a recycled film (of the same
    /// size, or of another) gives the bits of a fresh one; from the third wave on a film
    /// writes into the buffers two waves old; a cancelled wave hands its buffers back; a film
    /// with its spares never holds more than two films' worth, one once it sheds them.
    #[test]
    fn recycled_buffers_give_the_same_bits() {
        let (desc, scene) = odd_sized();
        let mut fresh = Film::new(45, 37);
        for n in [1, 1, 2] {
            assert!(fresh.add_wave(&scene, n, &|| false));
        }
        let mut film = Film::new(45, 37);
        assert!(film.add_wave(&scene, 1, &|| false));
        let first = addresses(&film.sums);
        assert!(film.add_wave(&scene, 1, &|| false));
        assert_eq!(film.spare.len(), film.tiles.len());
        assert!(film.add_wave(&scene, 2, &|| false));
        assert_eq!(
            addresses(&film.sums),
            first,
            "the third wave reuses the first's buffers"
        );
        assert_eq!(film.mean(), fresh.mean());
        assert_eq!(film.mean_paths(), fresh.mean_paths());
        assert!(!film.add_wave(&scene, 4, &|| true));
        assert_eq!(
            film.spare.len(),
            film.tiles.len(),
            "cancelled: buffers handed back"
        );
        assert_eq!(film.mean(), fresh.mean());

        // Recycled at another size, then at this one again.
        let mut small = Film::new(20, 10);
        assert!(
            small.add_wave(
                &Scene::build(&{
                    let mut d = desc.clone();
                    (d.render.width, d.render.height) = (20, 10);
                    d
                })
                .expect("small"),
                1,
                &|| false
            )
        );
        let mut other = small.recycle(45, 37);
        assert!(other.spare.len() <= 2 * other.tiles.len());
        let mut shed = film.clone();
        shed.shed_spares();
        assert_eq!(
            shed.recycle(45, 37).spare.len(),
            film.tiles.len(),
            "shed: the sums only"
        );
        let mut again = film.recycle(45, 37);
        assert_eq!(again.spare.len(), 2 * again.tiles.len());
        for f in [&mut other, &mut again] {
            for n in [1, 1, 2] {
                assert!(f.add_wave(&scene, n, &|| false));
                assert!(f.spare.len() <= f.tiles.len());
            }
            assert_eq!(f.spp, 4);
            assert_eq!(f.mean(), fresh.mean());
            assert_eq!(f.mean_paths(), fresh.mean_paths());
        }
    }

    /// The path-statistics views count what the integrator did: every sample traces at least
    /// its camera segment, a birefringent stone sends a fair share of its in-stone segments
    /// down the e wave, and an isotropic one none.
    #[test]
    fn path_statistics_follow_the_stone() {
        let mut desc = default_desc();
        desc.render.width = 24;
        desc.render.height = 24;
        let paths = film_of(&desc).mean_paths();
        assert!(
            paths
                .iter()
                .all(|p| p[0] >= 1.0 && p[1] <= p[0] && p[2] <= p[1])
        );
        let (inner, e) = paths
            .iter()
            .fold((0.0, 0.0), |(i, e), p| (i + p[1] as f64, e + p[2] as f64));
        assert!(inner > 0.0, "the default stone is in view");
        let share = e / inner;
        assert!((0.2..0.8).contains(&share), "e share {share}");
        desc.gems[0].material.n_e = desc.gems[0].material.n_o;
        desc.gems[0].material.alpha_e_per_mm = desc.gems[0].material.alpha_o_per_mm;
        let iso = film_of(&desc).mean_paths();
        assert!(iso.iter().any(|p| p[1] > 0.0));
        assert!(iso.iter().all(|p| p[2] == 0.0));
    }
}
