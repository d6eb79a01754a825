//! A denoised view that keeps facets sharp: an edge-aware à-trous wavelet filter in the manner
//! of SVGF (Schied et al., "Spatiotemporal Variance-Guided Filtering", HPG 2017, §4; the
//! à-trous scheme of Dammertz et al., "Edge-Avoiding À-Trous Wavelet Transform", HPG 2010;
//! docs/physics.md §10), guided by what a gem has: the first hit's facet normal, the path
//! signature of [`crate::integrator::guide`] (so that pixels of different optical routes never
//! mix) and the printed floor's albedo, and by each pixel's own noise, so that a converged
//! difference is never smoothed away.
//!
//! Weights of neighbour q for pixel p, at level i (taps 2^i apart, a 3×3 B3-spline kernel):
//! h(q) · [sig_p = sig_q] · max(0, n_p·n_q)^[`NORMAL_POWER`] ·
//! f(|a_p − a_q|∞/[`SIGMA_ALBEDO`]) · f(|P_p − P_q|∞/[`SIGMA_ALBEDO`]) ·
//! f(|Y_p − Y_q| / (σ_l·√Var(Y_p) + ε)),
//! σ_l = [`sigma_luminance`]`(spp)`, f ≈ e^(−x) ([`falloff`]), with a the floor albedo the
//! pixel sees and P the predicted radiance of a stone with fire, scaled to the brightest
//! light ([`crate::integrator::prediction`]; zero elsewhere, where its factor is 1, and not
//! computed where no pixel has one); the variance of the mean luminance comes from the
//! film's per-pixel moments, is averaged over a small box first and filtered with the
//! squared weights, as SVGF does. All
//! twelve Stokes channels are filtered with the same weights, so the camera's polarizer can
//! still be applied at display time.
//!
//! A pixel that sees nothing but the floor is filtered demodulated ([`denoise`]): its radiance
//! over the mean albedo its own samples met, multiplied back by the guide's finer albedo, so
//! the print's coverage noise (two samples on a grid line's edge) leaves with the light's.
//!
//! The filter trades noise for a bias that shrinks as the noise does (the luminance term
//! tightens as Var falls); on top of that the view fades to the raw image as samples
//! accumulate ([`blend_weight`]), so a long render shows the unbiased image. Written by hand:
//! no crate filters 12-channel float images under custom guides.

use rayon::prelude::*;

use super::film::{Film, PixelStokes};
use crate::integrator::guide::{self, Guide};
use crate::integrator::prediction;
use crate::scene::Scene;

/// Filter levels: taps 1, 2, 4, 8, 16 pixels apart (a 61-pixel footprint at most).
pub const LEVELS: u32 = 5;
/// How many standard deviations of the pixel's own noise a luminance difference may be and
/// still be averaged (SVGF's σ_l) once the image has [`SIGMA_LUMINANCE_SPP`] samples a pixel
/// or more; younger images are filtered with up to twice that
/// ([`sigma_luminance`]).
pub const SIGMA_LUMINANCE: f32 = 4.0;
/// Samples per pixel from which the luminance term is [`SIGMA_LUMINANCE`].
pub const SIGMA_LUMINANCE_SPP: u32 = 16;
/// Exponent of the normal weight (SVGF's σ_n): facets a few degrees apart do not mix.
pub const NORMAL_POWER: u32 = 128;
/// Albedo difference (largest over the channels) at which the weight falls by 1/e: pixels
/// that cover a grid line by different fractions (steps of 1/16) barely mix.
pub const SIGMA_ALBEDO: f32 = 0.02;
/// Half width of the box over which a pixel's variance is averaged before filtering (among
/// pixels of its signature): with few samples a pixel whose samples all missed a caustic
/// reports no noise, its neighbours do.
pub const VARIANCE_RADIUS: i64 = 2;
/// Samples per pixel up to which the view is fully denoised; beyond, the weight of the
/// denoised image falls as FADE_SPP / spp.
pub const FADE_SPP: u32 = 64;
/// [`FADE_SPP`] for a scene with a stone whose fire is predicted
/// ([`prediction::predicts`]): the filter cannot tell a fire's colours apart, and that bias
/// holds the view above the raw image's error from about 18 spp on (the diamond at 800×800:
/// view ΔE 1.179 against raw 1.165 at 20 spp, 1.139 against 1.070 at 24; docs/performance.md,
/// "The diamond measured to ΔE < 1, and its denoised view fading sooner"). Fading from 16
/// instead, the view there is 0.930 at 24 spp, closer than either.
pub const FIRE_FADE_SPP: u32 = 16;

/// The fade's start for `scene` ([`FADE_SPP`] or [`FIRE_FADE_SPP`]).
pub fn fade_spp(scene: &Scene) -> u32 {
    if (0..scene.gems.len()).any(|g| prediction::predicts(scene, g)) {
        FIRE_FADE_SPP
    } else {
        FADE_SPP
    }
}

/// Whether the denoised view is made for `scene`: not for a conoscopic image, whose optic
/// figure (isogyres, colour rings) is all in the radiance of pixels that see the same facets
/// along the same route, so no guide tells its rings apart and the filter would blur them.
pub fn applies(scene: &Scene) -> bool {
    scene.desc.effective().camera.projection != crate::scene::description::Projection::Conoscopic
}

/// Weight of the denoised image in the view after `spp` samples per pixel (the rest is raw),
/// for a fade that starts at `fade` samples ([`fade_spp`]).
pub fn blend_weight(spp: u32, fade: u32) -> f64 {
    if spp <= fade {
        1.0
    } else {
        f64::from(fade) / f64::from(spp)
    }
}

/// The guides of every pixel of `scene`, row-major, on the current rayon pool.
pub fn guides(scene: &Scene) -> Vec<Guide> {
    guides_unless(scene, &|| false).unwrap_or_default()
}

/// [`guides`], given up (None) as soon as `stop` says so, checked once per row: a stone with
/// fire takes about 2 s at 800×800 on 2 threads (its prediction), and a restart must not
/// wait for the guides of a scene it replaces.
fn guides_unless(scene: &Scene, stop: &(dyn Fn() -> bool + Sync)) -> Option<Vec<Guide>> {
    let (w, h) = (scene.width, scene.height);
    let vw = w + 1;
    let prediction = prediction::Prediction::of(scene);
    let corners: Vec<_> = (0..vw * (h + 1))
        .into_par_iter()
        .map(|i| guide::corner_floor_point(scene, i % vw, i / vw))
        .collect();
    let rows: Option<Vec<Vec<Guide>>> = (0..h)
        .into_par_iter()
        .map(|y| {
            (!stop()).then(|| {
                (0..w)
                    .map(|x| {
                        let at = |dx: u32, dy: u32| corners[((y + dy) * vw + x + dx) as usize];
                        guide::guide(
                            scene,
                            prediction.as_ref(),
                            x,
                            y,
                            &[at(0, 0), at(1, 0), at(0, 1), at(1, 1)],
                        )
                    })
                    .collect()
            })
        })
        .collect();
    Some(rows?.concat())
}

/// The denoised views of a session's films: a scene's guides are traced at its first view,
/// and kept for the next scene while what they depend on is the same ([`GuideKey`]): moving
/// α_o, α_e or the polarizer restarts the render but not the guides, nor does the optic axis
/// where no stone splits o and e.
#[derive(Debug, Default)]
pub struct Denoiser {
    guides: Option<(GuideKey, Vec<Guide>)>,
    buffers: Buffers,
}

/// What a scene's guides are made of: its description less what [`guide`] never reads (the
/// stones' absorption and optic axis, the camera's polarizer, the render settings other than
/// the image's size), the waves the guides follow in each stone ([`guide::Waves`]: the
/// index the crystal model gives, or where o and e split, the crystal with its optic axis),
/// and which stones have a predicted radiance ([`prediction::predicts`]), whose absorption
/// it keeps.
#[derive(Debug, PartialEq)]
struct GuideKey {
    desc: crate::scene::description::SceneDesc,
    waves: Vec<guide::Waves>,
    predicted: Vec<bool>,
}

impl GuideKey {
    fn of(scene: &Scene) -> Self {
        let mut desc = scene.desc.clone();
        desc.render = crate::scene::description::RenderDesc {
            width: desc.render.width,
            height: desc.render.height,
            ..Default::default()
        };
        desc.camera.polarizer_deg = None;
        let predicted: Vec<bool> = (0..scene.gems.len())
            .map(|g| prediction::predicts(scene, g))
            .collect();
        for (gem, &predicted) in desc.gems.iter_mut().zip(&predicted) {
            let m = &mut gem.material;
            if !predicted {
                (m.alpha_per_mm, m.alpha_o_per_mm, m.alpha_e_per_mm) = (None, [0.0; 3], [0.0; 3]);
            }
            (m.axis_polar_deg, m.axis_azimuth_deg) = (0.0, 0.0);
        }
        let waves = (0..scene.gems.len())
            .map(|g| guide::Waves::of(scene, g))
            .collect();
        Self {
            desc,
            waves,
            predicted,
        }
    }
}

/// The images a level reads and writes, kept between views: fresh ones (33 MB each at
/// 800×800) would be paged in and zeroed at every view. Every value is written before it is
/// read, so they are never cleared.
#[derive(Debug, Default)]
struct Buffers {
    image: Vec<f32>,
    next: Vec<f32>,
    lum: Vec<f32>,
    inv_scale: Vec<f32>,
}

impl Buffers {
    /// Sized for `n` pixels.
    fn for_pixels(&mut self, n: usize) -> &mut Self {
        self.image.resize(CHANNELS * n, 0.0);
        self.next.resize(CHANNELS * n, 0.0);
        self.lum.resize(n, 0.0);
        self.inv_scale.resize(n, 0.0);
        self
    }
}

impl Denoiser {
    /// The denoised view of `film` of `scene`, whose [`Film::mean`] is `mean` (see
    /// [`denoise`]), on the current rayon pool.
    pub fn view(&mut self, scene: &Scene, film: &Film, mean: &[PixelStokes]) -> Vec<PixelStokes> {
        self.view_unless(scene, film, mean, &|| false)
            .unwrap_or_default()
    }

    /// [`Denoiser::view`], given up (None) while its guides are traced if `stop` says so.
    pub fn view_unless(
        &mut self,
        scene: &Scene,
        film: &Film,
        mean: &[PixelStokes],
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Option<Vec<PixelStokes>> {
        let key = GuideKey::of(scene);
        if self.guides.as_ref().is_some_and(|(k, _)| *k != key) {
            self.guides = None;
        }
        if self.guides.is_none() {
            self.guides = Some((key, guides_unless(scene, stop)?));
        }
        let (_, guides) = self.guides.as_ref()?;
        Some(denoise(
            &mut self.buffers,
            (film.width, film.height),
            mean,
            &film.luminance_variance(),
            guides,
            &film.sample_albedo(),
            (film.spp, fade_spp(scene)),
        ))
    }
}

/// The luminance term's width σ_l after `spp` samples per pixel: while the image is young,
/// 2·[`SIGMA_LUMINANCE`] up to a quarter of [`SIGMA_LUMINANCE_SPP`], falling as 1/√spp to
/// [`SIGMA_LUMINANCE`] at it.
///
/// A young image's noise is a few bright samples among dark ones (a softbox met through the
/// stone by one path in many): its variance, estimated from so few samples over a small box,
/// keeps a narrow term from spreading them, which leaves dark facets spotted with bright
/// pixels. Measured on the default tourmaline at 800×800 (RMS S-CIELAB ΔE of the view against
/// a 128-spp reference, docs/performance.md "The albedo seen through the stone, and a wider
/// luminance term while the image is young"): a term twice as wide is the better one up to
/// 4 spp, and the worse one by 16. It holds for a doubly refracting stone as well, because
/// the albedo guide follows its o and its e wave ([`guide::Waves`]), so the second image of
/// the print is kept by the albedo term (the calcite rhomb at 2 spp: ΔE 1.47 → 1.34).
pub fn sigma_luminance(spp: u32) -> f32 {
    let wide = 2.0 * SIGMA_LUMINANCE;
    let quarter = SIGMA_LUMINANCE_SPP / 4;
    if spp <= quarter {
        wide
    } else {
        (wide * (quarter as f32 / spp as f32).sqrt()).max(SIGMA_LUMINANCE)
    }
}

/// Whether the view of `scene` after `spp` samples per pixel still differs from the raw
/// image.
pub fn is_active(scene: &Scene, spp: u32) -> bool {
    active(spp, fade_spp(scene))
}

fn active(spp: u32, fade: u32) -> bool {
    blend_weight(spp, fade) >= 1.0 / 1024.0
}

/// The B3-spline's 3-tap kernel (1/4, 1/2, 1/4).
const KERNEL: [f32; 3] = [0.25, 0.5, 0.25];

/// Sample albedo below which a floor pixel is filtered as it is (a print that black leaves
/// nothing to divide out).
const MIN_ALBEDO: f32 = 1e-3;

/// The denoised image of `stokes` (row-major, `width`×`height`), with `variance` the variance
/// of each pixel's mean luminance, `guides` its guide and `sample_albedo` the mean floor
/// albedo its samples met ([`Film::sample_albedo`]), blended with the raw image by
/// [`blend_weight`]`(spp, fade)`, with the luminance term [`sigma_luminance`]`(spp)` wide,
/// worked out in `buffers`.
///
/// A pixel that sees the floor alone is filtered *demodulated*, as SVGF filters the light
/// with the albedo divided out (Schied et al. 2017): its radiance over its samples' mean
/// albedo is the light the floor receives there, which the print does not change, so the
/// filter averages it across the grid's lines and the text; the result is multiplied by the
/// guide's albedo, the pixel's coverage measured on 64 points of a Hammersley set. So the few
/// samples that happen to fall on a line no longer make its edge ragged.
fn denoise(
    buffers: &mut Buffers,
    (width, height): (u32, u32),
    stokes: &[PixelStokes],
    variance: &[f32],
    guides: &[Guide],
    sample_albedo: &[[f32; 3]],
    (spp, fade): (u32, u32),
) -> Vec<PixelStokes> {
    let (w, n) = (width as usize, width as usize * height as usize);
    let sigma_l = sigma_luminance(spp);
    let sizes = [
        stokes.len(),
        variance.len(),
        guides.len(),
        sample_albedo.len(),
    ];
    if sizes.iter().any(|&s| s != n) || n == 0 {
        return stokes.to_vec();
    }
    if !active(spp, fade) {
        // Faded out: the raw image, exactly.
        return stokes.to_vec();
    }
    let beta = blend_weight(spp, fade) as f32;
    let planes = GuidePlanes::new(guides, sample_albedo);
    let demodulated = |p: usize| planes.demodulated[p] != 0;
    // The variance of a demodulated pixel is that of its radiance over its albedo's luminance.
    let var: Vec<f32> = (0..n)
        .into_par_iter()
        .map(|p| {
            if demodulated(p) {
                let y = crate::spectrum::colour::luminance(sample_albedo[p].map(f64::from)) as f32;
                variance[p] / (y * y)
            } else {
                variance[p]
            }
        })
        .collect();
    let var = box_variance(width, height, &var, guides);
    let Buffers {
        image,
        next,
        lum,
        inv_scale,
    } = buffers.for_pixels(n);
    image
        .par_chunks_mut(CHANNELS * w)
        .enumerate()
        .for_each(|(y, row)| {
            for x in 0..w {
                let p = y * w + x;
                for (c, v) in stokes[p].iter().enumerate() {
                    row[c * w + x] = if demodulated(p) {
                        v / sample_albedo[p][c / 4]
                    } else {
                        *v
                    };
                }
                row[VAR * w + x] = var[p];
            }
        });
    // Two images taken in turn.
    for level in 0..LEVELS {
        let level = Level {
            image,
            guides: &planes,
            width: w,
            rows: n / w,
            step: 1 << level,
            sigma_l,
        };
        level.filter(next, lum, inv_scale);
        std::mem::swap(image, next);
    }
    // Back to pixels: the albedo multiplied back in, blended with the raw image.
    let mut out = vec![[0.0f32; 12]; n];
    out.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        let planar = &image[y * CHANNELS * w..(y + 1) * CHANNELS * w];
        for (x, px) in row.iter_mut().enumerate() {
            let p = y * w + x;
            for (c, d) in px.iter_mut().enumerate() {
                let mut v = planar[c * w + x];
                if demodulated(p) {
                    v *= guides[p].albedo[c / 4];
                }
                *d = beta * v + (1.0 - beta) * stokes[p][c];
            }
        }
    });
    out
}

/// Channels of the image a level filters: the twelve Stokes values, then the variance.
const CHANNELS: usize = 13;
/// The variance's channel.
const VAR: usize = 12;

/// What the tap weights read of each pixel's guide, one plane per value, so that a level
/// computes a row's weights as vectors (the signature in two halves: SSE2, the baseline
/// x86-64, has no 64-bit compare).
struct GuidePlanes {
    signature: [Vec<u32>; 2],
    normal: [Vec<f32>; 3],
    albedo: [Vec<f32>; 3],
    /// The predicted radiance of a dispersive stone's pixels; empty where no pixel has one.
    radiance: [Vec<f32>; 3],
    /// 1 where the pixel is filtered with its albedo divided out.
    demodulated: Vec<u32>,
}

impl GuidePlanes {
    fn new(guides: &[Guide], sample_albedo: &[[f32; 3]]) -> Self {
        let plane = |f: &(dyn Fn(&Guide) -> f32 + Sync)| guides.par_iter().map(f).collect();
        let half = |shift: u32| {
            guides
                .par_iter()
                .map(|g| (g.signature >> shift) as u32)
                .collect()
        };
        Self {
            signature: [half(0), half(32)],
            normal: std::array::from_fn(|i| plane(&|g| g.normal[i])),
            albedo: std::array::from_fn(|i| plane(&|g| g.albedo[i])),
            radiance: if guides.par_iter().any(|g| g.radiance != [0.0; 3]) {
                std::array::from_fn(|i| plane(&|g| g.radiance[i]))
            } else {
                Default::default()
            },
            demodulated: guides
                .par_iter()
                .zip(sample_albedo)
                .map(|(g, a)| u32::from(g.floor_only && a.iter().all(|&a| a >= MIN_ALBEDO)))
                .collect(),
        }
    }
}

/// One à-trous level: taps `step` pixels apart over `image`, whose rows hold [`CHANNELS`]
/// planes of `width` values each.
struct Level<'a> {
    image: &'a [f32],
    guides: &'a GuidePlanes,
    width: usize,
    rows: usize,
    step: usize,
    /// The luminance term's width, [`sigma_luminance`].
    sigma_l: f32,
}

impl Level<'_> {
    /// The filtered image and its variance into `out` (laid out as the input), with `lum` and
    /// `inv_scale` buffers for each pixel's luminance and luminance scale.
    ///
    /// In f32 and tap by tap over whole rows: each tap's weights for a row are a few short
    /// loops of selects, one factor each, that the compiler turns into vector code (a pixel
    /// among facets of many signatures would mispredict most branches; one loop of all the
    /// factors it judges not worth vectorising), then each channel one multiply-add loop.
    /// The filter runs after every wave the viewer shows, so its cost is part of the time to
    /// a clean image.
    fn filter(&self, out: &mut [f32], lum: &mut [f32], inv_scale: &mut [f32]) {
        let w = self.width;
        lum.par_chunks_mut(w)
            .zip(inv_scale.par_chunks_mut(w))
            .enumerate()
            .for_each(|(y, (lum, inv_scale))| {
                let row = &self.image[y * CHANNELS * w..(y + 1) * CHANNELS * w];
                for x in 0..w {
                    let rgb = [row[x], row[4 * w + x], row[8 * w + x]];
                    lum[x] = crate::spectrum::colour::luminance(rgb.map(f64::from)) as f32;
                    inv_scale[x] = 1.0 / (self.sigma_l * row[VAR * w + x].max(0.0).sqrt() + 1e-6);
                }
            });
        let (lum, inv_scale) = (&*lum, &*inv_scale);
        out.par_chunks_mut(CHANNELS * w)
            .enumerate()
            .for_each(|(y, row)| self.filter_row(y, row, lum, inv_scale));
    }

    /// Row `y` of the filtered image into `row`.
    fn filter_row(&self, y: usize, row: &mut [f32], lum: &[f32], inv_scale: &[f32]) {
        let (w, step) = (self.width, self.step);
        row.fill(0.0);
        let mut sum_w = vec![0.0f32; w];
        let mut weights = vec![0.0f32; w];
        for (dy, ky) in KERNEL.iter().enumerate() {
            let Some(qy) = (y + dy * step)
                .checked_sub(step)
                .filter(|&qy| qy < self.rows)
            else {
                continue;
            };
            for (dx, kx) in KERNEL.iter().enumerate() {
                // The columns x whose tap x + (dx − 1)·step lies in the image.
                let (lo, hi) = match dx {
                    0 => (step.min(w), w),
                    1 => (0, w),
                    _ => (0, w.saturating_sub(step)),
                };
                if lo >= hi {
                    continue;
                }
                let (len, qx) = (hi - lo, lo + dx * step - step);
                let weights = &mut weights[..len];
                self.tap_weights(
                    ky * kx,
                    (y * w + lo, qy * w + qx),
                    (lum, inv_scale),
                    weights,
                );
                let tap = &self.image[(qy * CHANNELS * w)..((qy + 1) * CHANNELS * w)];
                for c in 0..VAR {
                    let src = &tap[c * w + qx..c * w + qx + len];
                    let dst = &mut row[c * w + lo..c * w + hi];
                    for ((d, s), wq) in dst.iter_mut().zip(src).zip(&*weights) {
                        *d += wq * s;
                    }
                }
                let src = &tap[VAR * w + qx..VAR * w + qx + len];
                let dst = &mut row[VAR * w + lo..VAR * w + hi];
                for ((d, s), wq) in dst.iter_mut().zip(src).zip(&*weights) {
                    *d += wq * wq * s;
                }
                for (s, wq) in sum_w[lo..hi].iter_mut().zip(&*weights) {
                    *s += wq;
                }
            }
        }
        // The centre tap always counts (weight 0.25), so every sum is positive.
        for c in 0..VAR {
            for (d, s) in row[c * w..(c + 1) * w].iter_mut().zip(&sum_w) {
                *d /= s;
            }
        }
        for (d, s) in row[VAR * w..].iter_mut().zip(&sum_w) {
            *d /= s * s;
        }
    }

    /// The weights, kernel factor `k` included, of the taps of `weights.len()` pixels from
    /// pixel p0 on, whose taps are the pixels from q0 on: 0 across signatures, falling with
    /// the angle between the normals, with the albedo difference (unless both are
    /// demodulated, when the albedo is divided out of both), with the difference of predicted
    /// radiance (a dispersive stone's, [`crate::integrator::prediction`]; on the albedo's
    /// scale, [`crate::integrator::prediction::guide_scale`]) and with the luminance difference
    /// over the pixel's noise. Weights below 10⁻⁶ count as none.
    fn tap_weights(
        &self,
        k: f32,
        (p0, q0): (usize, usize),
        (lum, inv_scale): (&[f32], &[f32]),
        weights: &mut [f32],
    ) {
        let n = weights.len();
        let g = self.guides;
        let (p, q) = (p0..p0 + n, q0..q0 + n);
        let (sp, sq) = (
            [&g.signature[0][p.clone()], &g.signature[1][p.clone()]],
            [&g.signature[0][q.clone()], &g.signature[1][q.clone()]],
        );
        let np: [&[f32]; 3] = std::array::from_fn(|i| &g.normal[i][p.clone()]);
        let nq: [&[f32]; 3] = std::array::from_fn(|i| &g.normal[i][q.clone()]);
        let ap: [&[f32]; 3] = std::array::from_fn(|i| &g.albedo[i][p.clone()]);
        let aq: [&[f32]; 3] = std::array::from_fn(|i| &g.albedo[i][q.clone()]);
        let (dp, dq) = (&g.demodulated[p.clone()], &g.demodulated[q.clone()]);
        let (lp, lq, sc) = (&lum[p.clone()], &lum[q.clone()], &inv_scale[p.clone()]);
        for i in 0..n {
            let same = (sp[0][i] == sq[0][i]) & (sp[1][i] == sq[1][i]);
            weights[i] = if same { 1.0 } else { 0.0 };
        }
        for i in 0..n {
            let same_normal =
                (np[0][i] == nq[0][i]) & (np[1][i] == nq[1][i]) & (np[2][i] == nq[2][i]);
            let dot = np[0][i] * nq[0][i] + np[1][i] * nq[1][i] + np[2][i] * nq[2][i];
            let w_n = if same_normal {
                1.0
            } else {
                power_128(max(dot, 0.0))
            };
            weights[i] *= w_n;
        }
        for i in 0..n {
            let da = max(
                max((ap[0][i] - aq[0][i]).abs(), (ap[1][i] - aq[1][i]).abs()),
                (ap[2][i] - aq[2][i]).abs(),
            );
            // falloff(0) = 1: equal albedos need no case of their own.
            let w_a = falloff(da / SIGMA_ALBEDO);
            weights[i] *= if dp[i] & dq[i] != 0 { 1.0 } else { w_a };
        }
        if !g.radiance[0].is_empty() {
            let rp: [&[f32]; 3] = std::array::from_fn(|i| &g.radiance[i][p.clone()]);
            let rq: [&[f32]; 3] = std::array::from_fn(|i| &g.radiance[i][q.clone()]);
            for i in 0..n {
                let dr = max(
                    max((rp[0][i] - rq[0][i]).abs(), (rp[1][i] - rq[1][i]).abs()),
                    (rp[2][i] - rq[2][i]).abs(),
                );
                weights[i] *= falloff(dr / SIGMA_ALBEDO);
            }
        }
        for i in 0..n {
            let wq = k * weights[i] * falloff((lp[i] - lq[i]).abs() * sc[i]);
            weights[i] = if wq < 1e-6 { 0.0 } else { wq };
        }
    }
}

/// The larger of a and b, as a select: `f32::max`'s care for NaN (none reach here) keeps a
/// loop from vectorising.
#[inline(always)]
fn max(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}

/// x^[`NORMAL_POWER`] by repeated squaring.
#[inline(always)]
fn power_128(x: f32) -> f32 {
    const _: () = assert!(NORMAL_POWER == 128);
    let mut t = x;
    for _ in 0..7 {
        t *= t;
    }
    t
}

/// Each pixel's variance averaged over the box of half width [`VARIANCE_RADIUS`] around it,
/// among the pixels of its signature.
fn box_variance(width: u32, height: u32, variance: &[f32], guides: &[Guide]) -> Vec<f32> {
    let (w, h) = (i64::from(width), i64::from(height));
    (0..w * h)
        .into_par_iter()
        .map(|p| {
            let (x, y) = (p % w, p / w);
            let sig = guides[p as usize].signature;
            let (mut sum, mut k) = (0.0f32, 0.0f32);
            for qy in (y - VARIANCE_RADIUS).max(0)..(y + VARIANCE_RADIUS + 1).min(h) {
                for qx in (x - VARIANCE_RADIUS).max(0)..(x + VARIANCE_RADIUS + 1).min(w) {
                    let q = (qy * w + qx) as usize;
                    if guides[q].signature == sig {
                        sum += variance[q];
                        k += 1.0;
                    }
                }
            }
            sum / k
        })
        .collect()
}

/// (1 − x/8)⁸ for 0 ≤ x < 8, else 0: the edge-stopping function in place of SVGF's e^(−x),
/// which it follows closely (never more than 0.04 below it) at a fraction
/// of the cost, and it reaches 0, so that far-apart values never mix at all.
#[inline(always)]
fn falloff(x: f32) -> f32 {
    let t = max(1.0 - x * 0.125, 0.0);
    let t2 = t * t;
    let t4 = t2 * t2;
    t4 * t4
}

#[cfg(test)]
mod tests;

#[cfg(test)]
mod reuse_tests;
