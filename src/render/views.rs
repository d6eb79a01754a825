//! Display-only views of the Stokes film: colour, S0, the signed S1/S2/S3 maps, degree and
//! angle of polarization. They turn what the film holds into display pixels; none changes the
//! render. Polarization quantities are taken on the luminance of each Stokes component,
//! Y_i = 0.2126 S_i,R + 0.7152 S_i,G + 0.0722 S_i,B (IEC 61966-2-1 weights), so the maps read as
//! "how polarized is what the eye sees".
//!
//! Two debug views show the paths rather than the light: the mean number of segments per
//! sample (path depth), and the share of in-stone segments travelled as the extraordinary wave.

use super::film::{PixelPaths, PixelStokes};
use super::output::{colour, to_srgb8};
use super::tone::Display;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum ViewMode {
    #[default]
    Colour,
    S0,
    S1,
    S2,
    S3,
    /// Degree of polarization √(S1² + S2² + S3²)/S0.
    Dop,
    /// Angle of polarization ½·atan2(S2, S1), hue, brightness = degree of linear polarization.
    Aop,
    /// Mean ray segments per sample (shadow rays included), 0 to [`depth_scale`] (the number
    /// at the legend's right end).
    Depth,
    /// Share of the in-stone segments travelled as the extraordinary wave; grey where no
    /// path entered a stone.
    ERays,
}

/// Segments per sample at the top of the depth view's scale.
pub fn depth_scale(max_depth: u32) -> u32 {
    max_depth.clamp(2, 32)
}

/// Where no sample entered a stone, the e-ray view shows this grey (off the ramp).
pub const NO_STONE: [u8; 3] = [48, 48, 48];

impl ViewMode {
    pub const ALL: [ViewMode; 9] = [
        ViewMode::Colour,
        ViewMode::S0,
        ViewMode::S1,
        ViewMode::S2,
        ViewMode::S3,
        ViewMode::Dop,
        ViewMode::Aop,
        ViewMode::Depth,
        ViewMode::ERays,
    ];

    pub fn label(self) -> &'static str {
        match self {
            ViewMode::Colour => "colour",
            ViewMode::S0 => "S0 (intensity)",
            ViewMode::S1 => "S1 (0° − 90°)",
            ViewMode::S2 => "S2 (45° − 135°)",
            ViewMode::S3 => "S3 (right − left circular)",
            ViewMode::Dop => "degree of polarization",
            ViewMode::Aop => "angle of polarization",
            ViewMode::Depth => "path depth (debug)",
            ViewMode::ERays => "e-ray share (debug)",
        }
    }
}

/// Luminance of each Stokes component of a pixel: [Y0, Y1, Y2, Y3].
pub fn stokes_luminance(p: &PixelStokes) -> [f64; 4] {
    std::array::from_fn(|i| {
        crate::spectrum::colour::luminance([p[i], p[4 + i], p[8 + i]].map(f64::from))
    })
}

/// Degree of polarization and angle of polarization (radians, in (−π/2, π/2], from the image's
/// right towards its top) of a pixel; (0, 0) where nothing arrives.
pub fn dop_aop(p: &PixelStokes) -> (f64, f64) {
    let s = crate::optics::polarization::Stokes(stokes_luminance(p));
    (
        s.degree_of_polarization().min(1.0),
        s.angle_of_polarization(),
    )
}

/// Diverging map for a signed fraction in [−1, 1]: blue (−1) · black (0) · red (+1).
pub fn diverging(t: f64) -> [u8; 3] {
    let t = t.clamp(-1.0, 1.0);
    let a = (255.0 * t.abs()).round() as u8;
    if t >= 0.0 {
        [a, (a as f64 * 0.25) as u8, 0]
    } else {
        [0, (a as f64 * 0.45) as u8, a]
    }
}

/// A perceptually ordered ramp for [0, 1] (dark blue → teal → yellow), after the shape of
/// viridis (van der Walt & Smith, matplotlib 2015), in five linear pieces.
pub fn ramp(t: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let x = t.clamp(0.0, 1.0) * 4.0;
    let i = (x.floor() as usize).min(3);
    let f = x - i as f64;
    std::array::from_fn(|c| (STOPS[i][c] + (STOPS[i + 1][c] - STOPS[i][c]) * f).round() as u8)
}

/// Hue for an angle of polarization (period π), value for its strength.
pub fn hue(angle: f64, value: f64) -> [u8; 3] {
    let h = (angle / std::f64::consts::PI).rem_euclid(1.0) * 6.0;
    let v = value.clamp(0.0, 1.0);
    let x = 1.0 - ((h % 2.0) - 1.0).abs();
    let (r, g, b) = match h as u32 {
        0 => (1.0, x, 0.0),
        1 => (x, 1.0, 0.0),
        2 => (0.0, 1.0, x),
        3 => (0.0, x, 1.0),
        4 => (x, 0.0, 1.0),
        _ => (1.0, 0.0, x),
    };
    [r, g, b].map(|c: f64| (255.0 * c * v).round() as u8)
}

/// Display pixels (8-bit sRGB, RGB order) for a view. Colour and S0 follow the exposure; the
/// signed maps show S_i/S0 of the luminance; DoP, depth and e-ray share use [`ramp`], AoP
/// [`hue`]. `paths` matches `stokes` pixel for pixel; `max_depth` sets the depth scale.
pub fn view_pixels(
    stokes: &[PixelStokes],
    paths: &[PixelPaths],
    mode: ViewMode,
    polarizer_deg: Option<f64>,
    display: Display,
    max_depth: u32,
) -> Vec<u8> {
    let exposure_ev = display.exposure_ev;
    match mode {
        ViewMode::Depth => {
            let top = depth_scale(max_depth) as f64;
            paths.iter().flat_map(|p| ramp(p[0] as f64 / top)).collect()
        }
        ViewMode::ERays => paths
            .iter()
            .flat_map(|p| {
                if p[1] > 0.0 {
                    ramp((p[2] / p[1]) as f64)
                } else {
                    NO_STONE
                }
            })
            .collect(),
        ViewMode::Colour => to_srgb8(&display.map(&colour(stokes, polarizer_deg)), 0.0),
        ViewMode::S0 => {
            let grey: Vec<[f32; 3]> = stokes
                .iter()
                .map(|p| {
                    let y = stokes_luminance(p)[0] as f32;
                    [y, y, y]
                })
                .collect();
            to_srgb8(&grey, exposure_ev)
        }
        ViewMode::S1 | ViewMode::S2 | ViewMode::S3 => {
            let i = match mode {
                ViewMode::S1 => 1,
                ViewMode::S2 => 2,
                _ => 3,
            };
            stokes
                .iter()
                .flat_map(|p| {
                    let y = stokes_luminance(p);
                    diverging(if y[0] > 0.0 { y[i] / y[0] } else { 0.0 })
                })
                .collect()
        }
        ViewMode::Dop => stokes.iter().flat_map(|p| ramp(dop_aop(p).0)).collect(),
        ViewMode::Aop => stokes
            .iter()
            .flat_map(|p| {
                let [y0, y1, y2, _] = stokes_luminance(p);
                let dolp = if y0 > 0.0 {
                    ((y1 * y1 + y2 * y2).sqrt() / y0).min(1.0)
                } else {
                    0.0
                };
                hue(dop_aop(p).1, dolp)
            })
            .collect(),
    }
}

/// The dichroscope's two windows side by side (`2·width` × `height`, 8-bit sRGB): the left
/// seen through an analyzer at 0° (image right), the right at 90°. A calcite dichroscope
/// shows the o and e images of one spot this way (Hurlbut & Kammerling, *Gemology*, ch. 8).
pub fn dichroscope_pixels(
    stokes: &[PixelStokes],
    width: u32,
    height: u32,
    display: Display,
) -> Vec<u8> {
    let left = to_srgb8(&display.map(&colour(stokes, Some(0.0))), 0.0);
    let right = to_srgb8(&display.map(&colour(stokes, Some(90.0))), 0.0);
    let row = 3 * width as usize;
    let mut out = Vec::with_capacity(2 * left.len());
    for y in 0..height as usize {
        out.extend_from_slice(&left[y * row..(y + 1) * row]);
        out.extend_from_slice(&right[y * row..(y + 1) * row]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn px(s: [f32; 4]) -> PixelStokes {
        let mut p = [0.0; 12];
        for c in 0..3 {
            p[4 * c..4 * c + 4].copy_from_slice(&s);
        }
        p
    }

    #[test]
    fn degree_and_angle_of_known_states() {
        // Linear at 30°: S = (1, cos 60°, sin 60°, 0).
        let (dop, aop) = dop_aop(&px([1.0, 0.5, 0.75f32.sqrt(), 0.0]));
        assert!((dop - 1.0).abs() < 1e-6 && (aop - 30f64.to_radians()).abs() < 1e-6);
        // Half polarized, vertical: (1, −0.5, 0, 0) → DoP 0.5, AoP 90°.
        let (dop, aop) = dop_aop(&px([1.0, -0.5, 0.0, 0.0]));
        assert!((dop - 0.5).abs() < 1e-6 && (aop - 90f64.to_radians()).abs() < 1e-6);
        // Circular: DoP 1, and the AoP view is black (no linear part).
        assert!((dop_aop(&px([2.0, 0.0, 0.0, 2.0])).0 - 1.0).abs() < 1e-6);
        assert_eq!(
            view_pixels(
                &[px([2.0, 0.0, 0.0, 2.0])],
                &[[0.0; 3]],
                ViewMode::Aop,
                None,
                Display::clip(0.0),
                8
            ),
            vec![0, 0, 0]
        );
        assert_eq!(dop_aop(&px([0.0; 4])), (0.0, 0.0));
    }

    #[test]
    fn signed_maps_and_ramps_are_ordered() {
        let s1 = |s| {
            view_pixels(
                &[px(s)],
                &[[0.0; 3]],
                ViewMode::S1,
                None,
                Display::clip(0.0),
                8,
            )
        };
        let pos = s1([1.0, 1.0, 0.0, 0.0]);
        let neg = s1([1.0, -1.0, 0.0, 0.0]);
        let zero = s1([1.0, 0.0, 0.0, 0.0]);
        assert_eq!(pos[0], 255);
        assert_eq!(neg[2], 255);
        assert_eq!(zero, vec![0, 0, 0]);
        let lum = |c: [u8; 3]| 0.2126 * c[0] as f64 + 0.7152 * c[1] as f64 + 0.0722 * c[2] as f64;
        for k in 0..10 {
            assert!(
                lum(ramp(k as f64 / 10.0)) < lum(ramp((k + 1) as f64 / 10.0)),
                "ramp must brighten"
            );
        }
        assert_eq!(hue(0.0, 1.0), [255, 0, 0]);
        assert_eq!(
            hue(std::f64::consts::PI, 1.0),
            [255, 0, 0],
            "AoP has period π"
        );
    }

    #[test]
    fn dichroscope_windows_are_the_two_analyzer_images() {
        // Two pixels: fully polarized along 0° (S1 = S0) and along 90° (S1 = −S0).
        let s = [px([1.0, 1.0, 0.0, 0.0]), px([1.0, -1.0, 0.0, 0.0])];
        let out = dichroscope_pixels(&s, 2, 1, Display::clip(0.0));
        assert_eq!(out.len(), 12);
        let lit = to_srgb8(&[[1.0; 3]], 0.0);
        // Left window (0°): the first pixel passes, the second is extinguished; the right
        // window the other way round.
        assert_eq!(&out[0..3], &lit[..]);
        assert_eq!(&out[3..6], &[0, 0, 0]);
        assert_eq!(&out[6..9], &[0, 0, 0]);
        assert_eq!(&out[9..12], &lit[..]);
    }

    #[test]
    fn path_views_read_the_path_statistics() {
        let s = [px([1.0, 0.0, 0.0, 0.0]); 3];
        // Depth: 0, half the scale, past the scale (clamped); max_depth 64 → scale 32.
        let depth = view_pixels(
            &s,
            &[[0.0, 0.0, 0.0], [16.0, 0.0, 0.0], [90.0, 0.0, 0.0]],
            ViewMode::Depth,
            None,
            Display::clip(0.0),
            64,
        );
        assert_eq!(&depth[0..3], &ramp(0.0));
        assert_eq!(&depth[3..6], &ramp(0.5));
        assert_eq!(&depth[6..9], &ramp(1.0));
        // e share: none inside, all o, a quarter e.
        let e = view_pixels(
            &s,
            &[[3.0, 0.0, 0.0], [5.0, 4.0, 0.0], [5.0, 4.0, 1.0]],
            ViewMode::ERays,
            None,
            Display::clip(0.0),
            64,
        );
        assert_eq!(&e[0..3], &NO_STONE);
        assert_eq!(&e[3..6], &ramp(0.0));
        assert_eq!(&e[6..9], &ramp(0.25));
        assert_eq!(depth_scale(1), 2);
        assert_eq!(depth_scale(12), 12);
    }
}
