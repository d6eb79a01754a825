//! A denoised view that keeps facets sharp: an edge-aware à-trous wavelet filter in the manner
//! of SVGF (Schied et al., "Spatiotemporal Variance-Guided Filtering", HPG 2017, §4; the
//! à-trous scheme of Dammertz et al., "Edge-Avoiding À-Trous Wavelet Transform", HPG 2010;
//! docs/physics.md §10), guided by what a gem has: the first hit's facet normal, the path
//! signature of [`crate::integrator::guide`] (so that pixels of different optical routes never
//! mix) and the printed floor's albedo, and by each pixel's own noise, so that a converged
//! difference is never smoothed away.
//!
//! Weights of neighbour q for pixel p, at level i (taps 2^i apart, a 3×3 B3-spline kernel):
//! h(q) · [sig_p = sig_q] · max(0, n_p·n_q)^[`NORMAL_POWER`] · f(|a_p − a_q|∞/[`SIGMA_ALBEDO`]) ·
//! f(|Y_p − Y_q| / ([`SIGMA_LUMINANCE`]·√Var(Y_p) + ε)), f ≈ e^(−x) ([`falloff`]), with a the floor albedo the pixel
//! sees; the variance of the mean luminance comes from the film's per-pixel moments, is
//! averaged over a small box first and filtered with the squared weights, as SVGF does. All twelve Stokes channels are filtered with the same weights, so the camera's
//! polarizer can still be applied at display time.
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
use crate::scene::Scene;

/// Filter levels: taps 1, 2, 4, 8, 16 pixels apart (a 61-pixel footprint at most).
pub const LEVELS: u32 = 5;
/// How many standard deviations of the pixel's own noise a luminance difference may be and
/// still be averaged (SVGF's σ_l).
pub const SIGMA_LUMINANCE: f64 = 4.0;
/// Exponent of the normal weight (SVGF's σ_n): facets a few degrees apart do not mix.
pub const NORMAL_POWER: i32 = 128;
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

/// Whether the denoised view is made for `scene`: not for a conoscopic image, whose optic
/// figure (isogyres, colour rings) is all in the radiance of pixels that see the same facets
/// along the same route, so no guide tells its rings apart and the filter would blur them.
pub fn applies(scene: &Scene) -> bool {
    scene.desc.effective().camera.projection != crate::scene::description::Projection::Conoscopic
}

/// Weight of the denoised image in the view after `spp` samples per pixel (the rest is raw).
pub fn blend_weight(spp: u32) -> f64 {
    if spp <= FADE_SPP {
        1.0
    } else {
        f64::from(FADE_SPP) / f64::from(spp)
    }
}

/// The guides of every pixel of `scene`, row-major, on the current rayon pool.
pub fn guides(scene: &Scene) -> Vec<Guide> {
    let w = scene.width;
    (0..w * scene.height)
        .into_par_iter()
        .map(|i| guide::guide(scene, i % w, i / w))
        .collect()
}

/// The denoised views of one scene's films: its guides are traced once, at the first view.
#[derive(Debug, Default)]
pub struct Denoiser {
    guides: Option<Vec<Guide>>,
}

impl Denoiser {
    /// The denoised view of `film` of `scene`, whose [`Film::mean`] is `mean` (see
    /// [`denoise`]), on the current rayon pool.
    pub fn view(&mut self, scene: &Scene, film: &Film, mean: &[PixelStokes]) -> Vec<PixelStokes> {
        let guides = self.guides.get_or_insert_with(|| guides(scene));
        denoise(
            film.width,
            film.height,
            mean,
            &film.luminance_variance(),
            guides,
            &film.sample_albedo(),
            film.spp,
        )
    }
}

/// Whether the view after `spp` samples per pixel still differs from the raw image.
pub fn is_active(spp: u32) -> bool {
    blend_weight(spp) >= 1.0 / 1024.0
}

fn luminance(p: &PixelStokes) -> f64 {
    crate::spectrum::colour::luminance([p[0], p[4], p[8]].map(f64::from))
}

/// The B3-spline's 3-tap kernel (1/4, 1/2, 1/4).
const KERNEL: [f64; 3] = [0.25, 0.5, 0.25];

/// Sample albedo below which a floor pixel is filtered as it is (a print that black leaves
/// nothing to divide out).
const MIN_ALBEDO: f32 = 1e-3;

/// The denoised image of `stokes` (row-major, `width`×`height`), with `variance` the variance
/// of each pixel's mean luminance, `guides` its guide and `sample_albedo` the mean floor
/// albedo its samples met ([`Film::sample_albedo`]), blended with the raw image by
/// [`blend_weight`]`(spp)`.
///
/// A pixel that sees the floor alone is filtered *demodulated*, as SVGF filters the light
/// with the albedo divided out (Schied et al. 2017): its radiance over its samples' mean
/// albedo is the light the floor receives there, which the print does not change, so the
/// filter averages it across the grid's lines and the text; the result is multiplied by the
/// guide's albedo, the pixel's coverage measured on 64 points of a Hammersley set. So the few
/// samples that happen to fall on a line no longer make its edge ragged.
pub fn denoise(
    width: u32,
    height: u32,
    stokes: &[PixelStokes],
    variance: &[f32],
    guides: &[Guide],
    sample_albedo: &[[f32; 3]],
    spp: u32,
) -> Vec<PixelStokes> {
    let n = width as usize * height as usize;
    let sizes = [
        stokes.len(),
        variance.len(),
        guides.len(),
        sample_albedo.len(),
    ];
    if sizes.iter().any(|&s| s != n) || n == 0 {
        return stokes.to_vec();
    }
    if !is_active(spp) {
        // Faded out: the raw image, exactly.
        return stokes.to_vec();
    }
    let beta = blend_weight(spp) as f32;
    let demodulated: Vec<bool> = guides
        .par_iter()
        .zip(sample_albedo)
        .map(|(g, a)| g.floor_only && a.iter().all(|&a| a >= MIN_ALBEDO))
        .collect();
    let mut image = stokes.to_vec();
    let mut var = variance.to_vec();
    image
        .par_iter_mut()
        .zip(var.par_iter_mut())
        .zip(sample_albedo.par_iter().zip(&demodulated))
        .filter(|(_, (_, d))| **d)
        .for_each(|((px, v), (a, _))| {
            for (i, x) in px.iter_mut().enumerate() {
                *x /= a[i / 4];
            }
            let y = crate::spectrum::colour::luminance(a.map(f64::from)) as f32;
            *v /= y * y;
        });
    let mut var = box_variance(width, height, &var, guides);
    for level in 0..LEVELS {
        let step = 1 << level;
        (image, var) = a_trous_level(width, height, &image, &var, guides, &demodulated, step);
    }
    image
        .par_iter_mut()
        .zip(guides.par_iter().zip(&demodulated))
        .filter(|(_, (_, d))| **d)
        .for_each(|(px, (g, _))| {
            for (i, x) in px.iter_mut().enumerate() {
                *x *= g.albedo[i / 4];
            }
        });
    image
        .iter_mut()
        .zip(stokes)
        .for_each(|(d, r)| *d = std::array::from_fn(|i| beta * d[i] + (1.0 - beta) * r[i]));
    image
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

/// One à-trous level with taps `step` pixels apart: the filtered image and its variance.
/// In f32 with each pixel's luminance computed once: the filter runs after every wave the
/// viewer shows, so its cost is part of the time to a clean image.
fn a_trous_level(
    width: u32,
    height: u32,
    image: &[PixelStokes],
    var: &[f32],
    guides: &[Guide],
    demodulated: &[bool],
    step: i64,
) -> (Vec<PixelStokes>, Vec<f32>) {
    let (w, h) = (i64::from(width), i64::from(height));
    let lum: Vec<f32> = image.par_iter().map(|p| luminance(p) as f32).collect();
    let mut out = vec![[0.0f32; 12]; image.len()];
    let mut out_var = vec![0.0f32; image.len()];
    out.par_chunks_mut(w as usize)
        .zip(out_var.par_chunks_mut(w as usize))
        .enumerate()
        .for_each(|(y, (row, row_var))| {
            let y = y as i64;
            for x in 0..w {
                let p = (y * w + x) as usize;
                let gp = &guides[p];
                let inv_scale = 1.0 / (SIGMA_LUMINANCE as f32 * var[p].max(0.0).sqrt() + 1e-6);
                let mut acc = [0.0f32; 12];
                let (mut sum_w, mut sum_v) = (0.0f32, 0.0f32);
                for (dy, ky) in KERNEL.iter().enumerate() {
                    let qy = y + (dy as i64 - 1) * step;
                    if !(0..h).contains(&qy) {
                        continue;
                    }
                    for (dx, kx) in KERNEL.iter().enumerate() {
                        let qx = x + (dx as i64 - 1) * step;
                        if !(0..w).contains(&qx) {
                            continue;
                        }
                        let q = (qy * w + qx) as usize;
                        let wq = (ky * kx) as f32
                            * guide_weight(gp, &guides[q], demodulated[p] && demodulated[q])
                            * falloff((lum[p] - lum[q]).abs() * inv_scale);
                        if wq < 1e-6 {
                            continue;
                        }
                        for (a, v) in acc.iter_mut().zip(&image[q]) {
                            *a += wq * v;
                        }
                        sum_w += wq;
                        sum_v += wq * wq * var[q];
                    }
                }
                // The centre tap always counts (weight 0.25), so sum_w > 0.
                row[x as usize] = acc.map(|a| a / sum_w);
                row_var[x as usize] = sum_v / (sum_w * sum_w);
            }
        });
    (out, out_var)
}

/// The weight the guides give neighbour q of pixel p: 0 across signatures, falling with the
/// angle between the normals and with the albedo difference (unless both are `demodulated`,
/// when the albedo is divided out of both).
fn guide_weight(p: &Guide, q: &Guide, demodulated: bool) -> f32 {
    if p.signature != q.signature {
        return 0.0;
    }
    let w_n = if p.normal == q.normal {
        1.0
    } else {
        let dot: f32 = (0..3).map(|i| p.normal[i] * q.normal[i]).sum();
        dot.max(0.0).powi(NORMAL_POWER)
    };
    let da = (0..3)
        .map(|i| (p.albedo[i] - q.albedo[i]).abs())
        .fold(0.0f32, f32::max);
    if da == 0.0 || demodulated {
        w_n
    } else {
        w_n * falloff(da / SIGMA_ALBEDO)
    }
}

/// (1 − x/8)⁸ for 0 ≤ x < 8, else 0: the edge-stopping function in place of SVGF's e^(−x),
/// which it follows closely (never more than 0.04 below it) at a fraction
/// of the cost, and it reaches 0, so that far-apart values never mix at all.
fn falloff(x: f32) -> f32 {
    if x >= 8.0 {
        return 0.0;
    }
    let t = 1.0 - x * 0.125;
    let t2 = t * t;
    let t4 = t2 * t2;
    t4 * t4
}

#[cfg(test)]
mod tests {
    use super::*;

    fn guide(signature: u64) -> Guide {
        Guide {
            signature,
            normal: [0.0, 0.0, 1.0],
            albedo: [0.5; 3],
            floor_only: false,
        }
    }

    /// Noise on a flat field falls; an edge between two signatures stays exact.
    #[test]
    fn flat_noise_falls_and_signature_edges_stay() {
        let (w, h) = (64u32, 32u32);
        let mut rng = crate::sampling::Rng::for_sample(1, 2, 3);
        let n = (w * h) as usize;
        let truth = |x: u32| if x < w / 2 { 0.2f32 } else { 0.8 };
        let stokes: Vec<PixelStokes> = (0..n)
            .map(|i| {
                let v = truth(i as u32 % w) * (0.5 + rng.next_f64() as f32);
                let mut p = [0.0; 12];
                for c in 0..3 {
                    p[c * 4] = v;
                }
                p
            })
            .collect();
        // Uniform noise of half width 0.5·truth: variance truth²/12.
        let variance: Vec<f32> = (0..n).map(|i| truth(i as u32 % w).powi(2) / 12.0).collect();
        let guides: Vec<Guide> = (0..n)
            .map(|i| guide(u64::from(i as u32 % w < w / 2)))
            .collect();
        let ones = vec![[1.0f32; 3]; n];
        let out = denoise(w, h, &stokes, &variance, &guides, &ones, 1);
        let rms = |img: &[PixelStokes]| {
            (img.iter()
                .enumerate()
                .map(|(i, p)| (f64::from(p[0]) - f64::from(truth(i as u32 % w))).powi(2))
                .sum::<f64>()
                / n as f64)
                .sqrt()
        };
        assert!(
            rms(&out) < 0.25 * rms(&stokes),
            "{} vs {}",
            rms(&out),
            rms(&stokes)
        );
        // No light crosses the edge: each side's mean stays its own.
        for side in 0..2 {
            let xs = if side == 0 { 0..w / 2 } else { w / 2..w };
            let mean_in = |img: &[PixelStokes]| {
                let mut s = 0.0;
                for y in 0..h {
                    for x in xs.clone() {
                        s += f64::from(img[(y * w + x) as usize][0]);
                    }
                }
                s / f64::from(h * w / 2)
            };
            assert!((mean_in(&out) - mean_in(&stokes)).abs() < 0.01 * mean_in(&stokes));
        }
        // Fully faded: the raw image.
        assert_eq!(
            denoise(w, h, &stokes, &variance, &guides, &ones, u32::MAX),
            stokes
        );
        assert!(blend_weight(FADE_SPP) == 1.0 && blend_weight(4 * FADE_SPP) == 0.25);
    }

    /// A printed floor under even light, two samples per pixel: each sample lands on a line
    /// (albedo 0.1) or on the paper (0.8) by the pixel's coverage, so the raw pixels along the
    /// lines are as ragged as two samples make them. Filtered demodulated, the image is
    /// several times closer to the truth than the same filter with the albedo as a guide
    /// only, and the paper and the lines keep their brightness.
    #[test]
    fn a_floor_pixel_is_filtered_with_its_print_divided_out() {
        let (w, h) = (64u32, 64u32);
        let n = (w * h) as usize;
        let light = 1.0f32;
        // A vertical line 2.5 pixels wide every 16 pixels: coverage per pixel column.
        let coverage = |x: u32| {
            let x0 = f64::from(x % 16);
            ((x0 + 1.0).min(6.75) - x0.max(4.25)).clamp(0.0, 1.0) as f32
        };
        let albedo = |c: f32| 0.8 - 0.7 * c;
        let mut rng = crate::sampling::Rng::for_sample(5, 6, 7);
        let (mut stokes, mut sample_albedo) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for i in 0..n {
            let c = coverage(i as u32 % w);
            let a: f32 = (0..2)
                .map(|_| {
                    if (rng.next_f64() as f32) < c {
                        0.1
                    } else {
                        0.8
                    }
                })
                .sum::<f32>()
                / 2.0;
            let v = a * light * (0.9 + 0.2 * rng.next_f64() as f32);
            let mut p = [0.0; 12];
            for ch in 0..3 {
                p[ch * 4] = v;
            }
            stokes.push(p);
            sample_albedo.push([a; 3]);
        }
        let variance: Vec<f32> = stokes.iter().map(|p| 0.05 * p[0] * p[0]).collect();
        let floor = |only: bool| -> Vec<Guide> {
            (0..n)
                .map(|i| Guide {
                    albedo: [albedo(coverage(i as u32 % w)); 3],
                    floor_only: only,
                    ..guide(1)
                })
                .collect()
        };
        let rms = |img: &[PixelStokes]| {
            let se: f64 = img
                .iter()
                .enumerate()
                .map(|(i, p)| f64::from(p[0] - albedo(coverage(i as u32 % w)) * light).powi(2))
                .sum();
            (se / n as f64).sqrt()
        };
        let demodulated = denoise(w, h, &stokes, &variance, &floor(true), &sample_albedo, 2);
        let guided = denoise(w, h, &stokes, &variance, &floor(false), &sample_albedo, 2);
        let (raw, d, g) = (rms(&stokes), rms(&demodulated), rms(&guided));
        assert!(
            d < 0.25 * g && d < 0.1 * raw,
            "raw {raw:.4}, guided {g:.4}, demodulated {d:.4}"
        );
        // The paper (coverage 0) keeps its brightness.
        let paper: Vec<f64> = (0..n)
            .filter(|&i| coverage(i as u32 % w) == 0.0)
            .map(|i| f64::from(demodulated[i][0]))
            .collect();
        let mean = paper.iter().sum::<f64>() / paper.len() as f64;
        assert!((mean - 0.8).abs() < 0.01, "paper {mean:.4}");
    }
}
