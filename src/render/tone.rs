//! The display transform: how linear radiance, after the exposure, becomes a display value in
//! [0, 1] for the sRGB encoding of PNGs and the viewer (docs/physics.md §11).
//!
//! `clip` takes each channel to at most 1. It is exact below 1, but a young estimate of a bright white facet, (1.5, 0.8, 0.9) say, becomes the pink (1, 0.8, 0.9):
//! unconverged highlights show as coloured speckle. `compress` rolls the luminance Y off above
//! a knee with Reinhard's curve x/(1 + x) (Reinhard, Stark, Shirley, Ferwerda, "Photographic
//! Tone Reproduction for Digital Images", SIGGRAPH 2002, eq. 3), shifted so that it is the
//! identity below [`KNEE`] and continuous in value and slope there, and scales the three
//! channels alike, so hue and saturation are kept. A colour that still has a channel above 1
//! is then mixed with the grey of its own luminance just enough to bring that channel to 1:
//! its luminance and hue stay and it loses saturation, so a bright speckle pales toward white
//! (as an overexposed highlight does on film) where the clip would shift its hue and keep it
//! saturated. `compress` is the default: with it the viewer's image comes as close to the
//! converged one in a fraction of the time on a dispersive diamond and no later elsewhere
//! (docs/performance.md, "The display transform"). Both are written by hand: a few lines
//! each, in f32 on every displayed pixel.

use crate::scene::description::Tone;

/// Below this luminance `compress` changes nothing.
pub const KNEE: f32 = 0.8;

/// How the viewer and PNG exports show linear values: the exposure and the transform.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Display {
    pub exposure_ev: f64,
    pub tone: Tone,
}

impl Display {
    /// Clipped at `exposure_ev` (what the metrics compare).
    pub fn clip(exposure_ev: f64) -> Self {
        Self {
            exposure_ev,
            tone: Tone::Clip,
        }
    }

    /// The display a scene asks for.
    pub fn of(render: &crate::scene::description::RenderDesc) -> Self {
        Self {
            exposure_ev: render.exposure_ev,
            tone: render.tone,
        }
    }

    /// Display values in [0, 1] of linear pixels (NaN and negative values as 0).
    pub fn map(&self, pixels: &[[f32; 3]]) -> Vec<[f32; 3]> {
        let scale = 2f32.powf(self.exposure_ev as f32);
        pixels
            .iter()
            .map(|p| {
                let v = p.map(|c| {
                    if c.is_nan() {
                        0.0
                    } else {
                        (c * scale).clamp(0.0, 1e30)
                    }
                });
                match self.tone {
                    Tone::Clip => v.map(|c| c.min(1.0)),
                    Tone::Compress => compress(v),
                }
            })
            .collect()
    }
}

/// The identity up to [`KNEE`], then KNEE + (1 − KNEE)·x/(1 + x) with x = (y − KNEE)/(1 − KNEE):
/// slope 1 at the knee, 1 at infinity.
pub fn shoulder(y: f32) -> f32 {
    if y <= KNEE {
        return y;
    }
    let x = (y - KNEE) / (1.0 - KNEE);
    KNEE + (1.0 - KNEE) * x / (1.0 + x)
}

/// `compress` for one pixel of non-negative linear values (see the module doc).
pub fn compress(c: [f32; 3]) -> [f32; 3] {
    let y = crate::spectrum::colour::luminance(c.map(f64::from)) as f32;
    if y <= 0.0 {
        return c.map(|v| v.min(1.0));
    }
    let target = shoulder(y);
    let scaled = c.map(|v| v * (target / y));
    let top = scaled.iter().copied().fold(0.0f32, f32::max);
    if top <= 1.0 {
        return scaled;
    }
    // y' = target + t·(c − target) keeps the luminance (the weights sum to 1).
    let t = (1.0 - target) / (top - target);
    scaled.map(|v| (target + t * (v - target)).clamp(0.0, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectrum::colour::luminance;

    fn y(c: [f32; 3]) -> f32 {
        luminance(c.map(f64::from)) as f32
    }

    #[test]
    fn below_the_knee_compress_is_the_identity() {
        for c in [
            [0.1, 0.5, 0.3],
            [0.79, 0.79, 0.79],
            [0.0, 0.0, 0.0],
            [0.9, 0.7, 0.2],
        ] {
            if y(c) <= KNEE && c.iter().all(|v| *v <= 1.0) {
                assert_eq!(compress(c), c);
            }
        }
    }

    #[test]
    fn the_shoulder_is_smooth_monotone_and_bounded() {
        let h = 1e-3;
        let slope = (shoulder(KNEE + h) - shoulder(KNEE)) / h;
        assert!((slope - 1.0).abs() < 0.01, "{slope}");
        let mut last = 0.0;
        for k in 0..2000 {
            let v = shoulder(k as f32 * 0.01);
            assert!(v >= last && v < 1.0, "{k}: {v}");
            last = v;
        }
    }

    #[test]
    fn a_bright_speckle_loses_colour_at_its_luminance() {
        let c = compress([1.5, 0.8, 0.9]);
        assert!(c.iter().all(|v| (0.0..=1.0).contains(v)), "{c:?}");
        assert!((y(c) - shoulder(y([1.5, 0.8, 0.9]))).abs() < 1e-5);
        let spread = |c: [f32; 3]| {
            c.iter().copied().fold(0.0, f32::max) - c.iter().copied().fold(1.0, f32::min)
        };
        let clipped = [1.0, 0.8, 0.9];
        assert!(
            spread(c) < 0.75 * spread(clipped),
            "{c:?} against the clip's {clipped:?}"
        );
        // The hue stays: red is still the largest channel and green the smallest.
        assert!(c[0] > c[2] && c[2] > c[1], "{c:?}");
    }

    #[test]
    fn hue_is_kept_while_in_gamut() {
        let c = [0.6, 1.1, 0.3];
        let m = compress(c);
        assert!(m.iter().all(|v| *v <= 1.0));
        // In gamut after the luminance roll-off: the ratios are the original ones.
        if m[1] < 1.0 {
            assert!((m[0] / m[1] - c[0] / c[1]).abs() < 1e-5);
        }
    }

    #[test]
    fn the_display_maps_nan_and_inf() {
        let d = Display {
            exposure_ev: 0.0,
            tone: Tone::Compress,
        };
        let out = d.map(&[[f32::NAN, f32::INFINITY, -1.0]]);
        assert!(
            out[0]
                .iter()
                .all(|v| v.is_finite() && (0.0..=1.0).contains(v)),
            "{out:?}"
        );
        assert_eq!(
            Display::clip(1.0).map(&[[0.25, 0.75, 0.0]]),
            vec![[0.5, 1.0, 0.0]]
        );
    }
}
