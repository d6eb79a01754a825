//! Adaptive sampling: samples go where the visible error is.
//!
//! Every pixel first takes [`PILOT_SPP`] samples. From them the film knows, per pixel, the mean
//! and variance of its luminance; a [`Plan`] then fixes, once, a rate for each pixel, and after
//! a nominal `S` samples per pixel the pixel holds [`Plan::count`] = `PILOT + ⌊r·(S − PILOT)⌋`.
//! The rates average 1, so a nominal sample count costs what the uniform sampler's does.
//!
//! **Unbiased.** A pixel's mean is the plain mean of its own samples, and its count is a fixed
//! function of the *neighbours'* pilot samples, never of its own: each pixel's samples come from
//! its own streams, independent of its neighbours', so the count is independent of the values
//! it averages and the mean stays unbiased (a count that looked at the pixel's own samples
//! would, for example, stop early after a lucky dark run). Rates are fixed after the pilot and
//! never revised, for the same reason.
//!
//! **Deterministic.** The count depends only on the nominal sample count and the pilot, and a
//! pixel's samples are numbered 0, 1, … as in the uniform sampler, so the image at nominal `S`
//! is the same whatever the wave sizes or thread count, in the viewer and the CLI alike.
//!
//! **Where the error is.** What a viewer sees is lightness: CIELAB's L* = 116·Y^(1/3) − 16
//! (CIE 15:2004, docs/physics.md §10), so an error δY shows as δL* ∝ Y^(−2/3)·δY. The mean of n
//! samples errs by σ/√n; minimising the summed squared visible error Σ (w_i σ_i)²/n_i at a fixed
//! total Σ n_i gives n_i ∝ w_i σ_i (a Lagrange multiplier; the allocation of Neyman, 1934), and
//! at a fixed total *time* Σ n_i c_i, with c_i the cost of one sample there, n_i ∝ w_i σ_i/√c_i.
//! So a pixel's need is σ·(Ȳ + 0.01)^(−2/3)/√c, with c the path segments per sample, over its
//! eight neighbours' pilots, with each sample's
//! luminance clipped at [`CLIP_Y`] so that a firefly far above white does not draw the budget
//! (the display clips at 1). Rates are clamped to [[`MIN_RATE`], [`MAX_RATE`]]: no pixel starves
//! and none takes a whole wave.

/// Samples every pixel takes before the rates are fixed.
pub const PILOT_SPP: u32 = 8;
/// The fewest and most samples a pixel gets, relative to the nominal count.
pub const MIN_RATE: f64 = 0.125;
pub const MAX_RATE: f64 = 8.0;
/// Sample luminance above this counts as this much in the pilot's moments.
pub const CLIP_Y: f64 = 4.0;
/// Added to the mean luminance before the L* weight, so that black pixels' weight stays finite
/// (about the lightness step between black and the darkest displayed grey).
const DARK_Y: f64 = 0.01;

/// Luminance of a sample's linear-sRGB S0, clipped at [`CLIP_Y`].
pub fn clipped_luminance(rgb_s0: [f64; 3]) -> f64 {
    crate::spectrum::colour::luminance(rgb_s0).clamp(0.0, CLIP_Y)
}

/// The fixed per-pixel rates of an adaptive render.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Row-major, mean 1.
    rates: Vec<f32>,
}

impl Plan {
    /// Rates from the pilot's luminance moments per pixel (row-major; Σ Y and Σ Y² over
    /// [`PILOT_SPP`] samples) and the cost of a sample there (path segments per sample, or
    /// any measure proportional to time).
    pub fn from_pilot(width: u32, height: u32, moments: &[[f64; 2]], cost: &[f64]) -> Self {
        let (w, h) = (width as usize, height as usize);
        debug_assert_eq!(moments.len(), w * h);
        debug_assert_eq!(cost.len(), w * h);
        let n = PILOT_SPP as f64;
        let own: Vec<f64> = moments
            .iter()
            .zip(cost)
            .map(|(&[s, s2], &c)| {
                let mean = s / n;
                let var = ((s2 - s * mean) / (n - 1.0)).max(0.0);
                var.sqrt() * (mean + DARK_Y).powf(-2.0 / 3.0) / c.max(1.0).sqrt()
            })
            .collect();
        let mut need = vec![0.0; w * h];
        for y in 0..h {
            for x in 0..w {
                let (mut sum, mut k) = (0.0, 0.0);
                for yy in y.saturating_sub(1)..(y + 2).min(h) {
                    for xx in x.saturating_sub(1)..(x + 2).min(w) {
                        if (xx, yy) != (x, y) {
                            sum += own[yy * w + xx];
                            k += 1.0;
                        }
                    }
                }
                need[y * w + x] = if k > 0.0 { sum / k } else { 0.0 };
            }
        }
        Self {
            rates: normalised_rates(&need),
        }
    }

    /// Samples pixel `pixel` (row-major index) holds after a nominal `nominal` per pixel.
    pub fn count(&self, pixel: usize, nominal: u32) -> u32 {
        count(self.rates[pixel], nominal)
    }

    pub fn rates(&self) -> &[f32] {
        &self.rates
    }
}

/// Samples a pixel of rate `rate` holds after a nominal `nominal` per pixel: the pilot, then
/// its share of the rest.
pub fn count(rate: f32, nominal: u32) -> u32 {
    if nominal <= PILOT_SPP {
        nominal
    } else {
        let extra = (f64::from(rate) * f64::from(nominal - PILOT_SPP)).floor();
        // A rate is at most MAX_RATE, so the product stays far below u32::MAX for any
        // nominal count the film reaches; the clamp keeps that true at the extreme.
        PILOT_SPP + extra.min(f64::from(u32::MAX - PILOT_SPP)) as u32
    }
}

/// `need` scaled to mean 1 and clamped to [MIN_RATE, MAX_RATE], the clamp and the scaling
/// repeated until the mean settles (a few rounds: each clamps fewer pixels). All-zero need (a
/// noiseless image): every rate 1.
fn normalised_rates(need: &[f64]) -> Vec<f32> {
    let len = need.len().max(1) as f64;
    let mean = need.iter().sum::<f64>() / len;
    if !(mean > 0.0 && mean.is_finite()) {
        return vec![1.0; need.len()];
    }
    let mut r: Vec<f64> = need.iter().map(|v| v / mean).collect();
    for _ in 0..8 {
        r.iter_mut().for_each(|v| *v = v.clamp(MIN_RATE, MAX_RATE));
        let m = r.iter().sum::<f64>() / len;
        if (m - 1.0).abs() < 1e-6 {
            break;
        }
        r.iter_mut().for_each(|v| *v /= m);
    }
    r.iter()
        .map(|&v| v.clamp(MIN_RATE, MAX_RATE) as f32)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_follow_the_pilot_then_the_rate() {
        assert_eq!(count(3.0, 0), 0);
        assert_eq!(count(3.0, PILOT_SPP), PILOT_SPP);
        assert_eq!(count(0.125, PILOT_SPP + 8), PILOT_SPP + 1);
        assert_eq!(count(8.0, PILOT_SPP + 2), PILOT_SPP + 16);
        // Monotone in the nominal count: a later wave never takes samples back.
        let mut last = 0;
        for s in 0..200 {
            let c = count(0.37, s);
            assert!(c >= last);
            last = c;
        }
    }

    #[test]
    fn rates_average_one_within_their_bounds() {
        let need: Vec<f64> = (0..1000)
            .map(|i| if i < 10 { 1e6 } else { (i % 7) as f64 })
            .collect();
        let r = normalised_rates(&need);
        let mean = r.iter().map(|&v| f64::from(v)).sum::<f64>() / r.len() as f64;
        assert!((mean - 1.0).abs() < 1e-3, "{mean}");
        assert!(
            r.iter()
                .all(|&v| (MIN_RATE as f32..=MAX_RATE as f32).contains(&v))
        );
        assert_eq!(normalised_rates(&[0.0; 4]), vec![1.0; 4]);
    }

    #[test]
    fn a_pixel_rate_ignores_its_own_pilot() {
        // A noisy pixel alone among noiseless ones: its own rate stays at the floor, its
        // neighbours' rises.
        let (w, h) = (5u32, 5u32);
        let mut m = vec![[PILOT_SPP as f64 * 0.5, PILOT_SPP as f64 * 0.25]; 25];
        m[12] = [4.0, 16.0];
        let plan = Plan::from_pilot(w, h, &m, &[1.0; 25]);
        assert_eq!(plan.rates()[12], MIN_RATE as f32);
        assert!(plan.rates()[11] > 1.0 && plan.rates()[7] > 1.0);
        assert_eq!(plan.rates()[0], MIN_RATE as f32);
    }
}
