//! The conoscope's optic figure through the real renderer (docs/optics.md §7): ring radii
//! from the exact plate phase |δ| = 2πm, the isogyres along the polarizers, the figure of a
//! tilted axis off centre, and the compensator's quadrant colours for the optic sign.

mod common;

use common::render;
use gemscope::render::output::colour;
use gemscope::scene::Scene;

/// A c-cut plate 10 mm across and `thickness_mm` thick (axis `tilt_deg` from the normal,
/// towards the image's right), in the conoscope out to `cone_deg`. `extra`: more `[render]`
/// lines; `instrument`: more `[instrument]` lines.
fn plate(
    n_o: f64,
    n_e: f64,
    thickness_mm: f64,
    tilt_deg: f64,
    cone_deg: f64,
    extra: &str,
) -> String {
    format!(
        r#"
[render]
width = 240
height = 240
seed = 5
{extra}
[camera]
position_mm = [0.0, 0.0, 50.0]
look_at_mm = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
[[gem]]
size_mm = 10.0
[gem.cut]
style = "slab"
thickness = {}
[gem.material]
n_o = {n_o}
n_e = {n_e}
axis_polar_deg = {tilt_deg}
axis_azimuth_deg = 0.0
[instrument]
kind = "conoscope"
cone_deg = {cone_deg}
"#,
        thickness_mm / 10.0
    )
}

const CALCITE: (f64, f64) = (1.65836, 1.48641);
const QUARTZ: (f64, f64) = (1.54421, 1.55331);
const SODIUM: &str = "colour = \"rgb\"\nrgb_wavelengths_nm = [589.3, 589.3, 589.3]";

/// The figure through the crossed analyzer: per pixel (x, y) in units of sin θ (right, up)
/// and the linear RGB seen.
struct Figure {
    pixels: Vec<(f64, f64, [f64; 3])>,
}

fn figure(toml: &str, spp: u32, sin_cone: f64) -> (Scene, Figure) {
    let (scene, stokes) = render(toml, spp);
    let (w, h) = (scene.width as usize, scene.height as usize);
    let seen = colour(&stokes, scene.analyzer_deg);
    let pixels = seen
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let x = (2.0 * ((i % w) as f64 + 0.5) / w as f64 - 1.0) * sin_cone;
            let y = (1.0 - 2.0 * ((i / w) as f64 + 0.5) / h as f64) * sin_cone;
            (x, y, c.map(f64::from))
        })
        .collect();
    (scene, Figure { pixels })
}

impl Figure {
    /// The mean of channel 0 in bins of `bin` (sin θ) along the direction `azimuth_deg` from
    /// (x0, y0), over pixels within `half_width_deg` of it: (bin centre, mean).
    fn profile(&self, x0: f64, azimuth_deg: f64, half_width_deg: f64, bin: f64) -> Vec<(f64, f64)> {
        let mut sums: Vec<(f64, f64, u32)> = Vec::new();
        for &(x, y, c) in &self.pixels {
            let (dx, dy) = (x - x0, y);
            let r = dx.hypot(dy);
            let off = (dy.atan2(dx).to_degrees() - azimuth_deg + 540.0).rem_euclid(360.0) - 180.0;
            if off.abs() > half_width_deg || r < 1e-9 {
                continue;
            }
            let k = (r / bin) as usize;
            if sums.len() <= k {
                sums.resize(k + 1, (0.0, 0.0, 0));
            }
            sums[k].0 += r;
            sums[k].1 += c[0];
            sums[k].2 += 1;
        }
        sums.into_iter()
            .filter(|s| s.2 > 0)
            .map(|(r, v, n)| (r / n as f64, v / n as f64))
            .collect()
    }
}

/// The minimum of `profile` within `lo..hi`, refined by a parabola through its bin and the
/// two beside it.
fn minimum(profile: &[(f64, f64)], lo: f64, hi: f64) -> f64 {
    let inside: Vec<usize> = (1..profile.len() - 1)
        .filter(|&i| profile[i].0 > lo && profile[i].0 < hi)
        .collect();
    let i = *inside
        .iter()
        .min_by(|&&a, &&b| profile[a].1.total_cmp(&profile[b].1))
        .expect("bins in the window");
    let ((x0, y0), (x1, y1), (x2, y2)) = (profile[i - 1], profile[i], profile[i + 1]);
    // Vertex of the parabola through the three points.
    let d = (x0 - x1) * (x0 - x2) * (x1 - x2);
    let a = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / d;
    let b = (x2 * x2 * (y0 - y1) + x1 * x1 * (y2 - y0) + x0 * x0 * (y1 - y2)) / d;
    -b / (2.0 * a)
}

/// docs/optics.md §7: a 1 mm c-cut calcite plate at 589.3 nm has its dark rings where
/// |δ| = k₀·t·|q_e − q_o| = 2πm, at 5.123°, 7.249° and 8.882° from the axis in air. Measured
/// along the four diagonals (away from the isogyres), within 1 %.
#[test]
fn a_c_cut_calcite_plate_has_its_dark_rings_at_whole_waves() {
    let cone = 12f64;
    let s = cone.to_radians().sin();
    let (scene, fig) = figure(&plate(CALCITE.0, CALCITE.1, 1.0, 0.0, cone, SODIUM), 8, s);
    assert!(scene.models.polarized, "{:?}", scene.model_reasons);
    for azimuth in [45.0, 135.0, 225.0, 315.0] {
        let p = fig.profile(0.0, azimuth, 10.0, 0.5 * s / 120.0);
        for want in [5.123f64, 7.249, 8.882] {
            let sin = want.to_radians().sin();
            let got = minimum(&p, 0.93 * sin, 1.07 * sin).asin().to_degrees();
            assert!(
                (got / want - 1.0).abs() < 0.01,
                "ring at {want}° measured at {got}° along {azimuth}°"
            );
        }
    }
}

/// The isogyres: along the polarizers (0° and 90°) the o and e vibration directions are the
/// polarizer's and the analyzer's, and the figure is dark at every radius, while the
/// diagonals between the rings are bright.
#[test]
fn the_isogyres_lie_along_the_polarizers() {
    let cone = 12f64;
    let s = cone.to_radians().sin();
    let (_, fig) = figure(&plate(CALCITE.0, CALCITE.1, 1.0, 0.0, cone, SODIUM), 4, s);
    let mean = |pick: &dyn Fn(f64) -> bool| {
        let v: Vec<f64> = fig
            .pixels
            .iter()
            .filter(|(x, y, _)| {
                let r = x.hypot(*y) / s;
                r > 0.15 && r < 0.9 && pick(y.atan2(*x).to_degrees())
            })
            .map(|p| p.2[0])
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    let near = |a: f64, to: f64| ((a - to + 540.0).rem_euclid(90.0) - 45.0).abs() > 45.0 - 2.0;
    let axes = mean(&|a| near(a, 0.0));
    let diagonals = mean(&|a| near(a, 45.0));
    assert!(diagonals > 0.05, "diagonals {diagonals}");
    assert!(
        axes < 0.01 * diagonals,
        "isogyres {axes} vs diagonals {diagonals}"
    );
}

/// An axis tilted 1° from the plate's normal towards the image's right: the figure's centre
/// (the melatope) moves to where the wave along the axis leaves, sin θ = n_o·sin 1° to the
/// right. Its position from the first dark ring measured along the four diagonals: for a
/// circle about (x_m, 0), r(45°) − r(135°) = √2·x_m.
#[test]
fn a_tilted_axis_moves_the_figure_off_centre() {
    let cone = 12f64;
    let s = cone.to_radians().sin();
    let (_, fig) = figure(&plate(CALCITE.0, CALCITE.1, 1.0, 1.0, cone, SODIUM), 8, s);
    let want = CALCITE.0 * 1f64.to_radians().sin();
    // The first ring along `azimuth`, searched within a third of the ring spacing of where a
    // circle of the centred radius about the predicted melatope would cross it.
    let ring = |azimuth: f64| {
        let p = fig.profile(0.0, azimuth, 4.0, 0.6 * s / 120.0);
        let r1 = 5.123f64.to_radians().sin();
        let guess = r1 + want * azimuth.to_radians().cos();
        minimum(&p, guess - 0.012, guess + 0.012)
    };
    for (right, left) in [(45.0, 135.0), (315.0, 225.0)] {
        let x_m = (ring(right) - ring(left)) / 2f64.sqrt();
        assert!(
            (x_m / want - 1.0).abs() < 0.02,
            "melatope at sin θ = {x_m}, want {want}"
        );
    }
}

/// The optic sign with the first-order red plate (slow axis NE–SW): where the crystal's slow
/// vibration is parallel to the plate's the retardations add (second-order blue), where it is
/// across it they subtract (first-order yellow). The e vibration is radial: slow in a positive
/// crystal (quartz: NE and SW blue), fast in a negative one (calcite: NE and SW yellow). Read
/// just inside the first-order ring, where the crystal retards 60–250 nm.
#[test]
fn the_compensator_colours_opposite_quadrants_by_the_optic_sign() {
    let cone = 20f64;
    let s = cone.to_radians().sin();
    for ((n_o, n_e), thickness, positive) in [(CALCITE, 1.0, false), (QUARTZ, 1.0, true)] {
        // Retardation t·|q_e − q_o| ≈ t·n_o·(sin²θ/2)·|1/n_e² − 1/n_o²| at small angles.
        let per_sin2 = thickness * n_o * 0.5 * (1.0 / (n_e * n_e) - 1.0 / (n_o * n_o)).abs();
        let band = |nm: f64| (nm * 1e-6 / per_sin2).sqrt();
        let (lo, hi) = (band(60.0), band(250.0));
        assert!(hi < s, "band beyond the cone");
        let toml =
            plate(n_o, n_e, thickness, 0.0, cone, "") + "compensator = \"first-order-red\"\n";
        let (scene, fig) = figure(&toml, 32, s);
        assert!(scene.models.spectral, "{:?}", scene.model_reasons);
        // Blue minus red, in the NE/SW and the NW/SE diagonal sectors.
        let tint = |diagonal: f64| {
            let (mut sum, mut n) = (0.0, 0);
            for &(x, y, c) in &fig.pixels {
                let r = x.hypot(y);
                let a = y.atan2(x).to_degrees().rem_euclid(180.0);
                if r > lo && r < hi && (a - diagonal).abs() < 20.0 {
                    sum += (c[2] - c[0]) / (c[0] + c[1] + c[2]);
                    n += 1;
                }
            }
            sum / n as f64
        };
        let (ne_sw, nw_se) = (tint(45.0), tint(135.0));
        let (blue, yellow) = if positive {
            (ne_sw, nw_se)
        } else {
            (nw_se, ne_sw)
        };
        assert!(
            blue > 0.1 && yellow < -0.1,
            "{} crystal: NE/SW {ne_sw}, NW/SE {nw_se}",
            if positive { "positive" } else { "negative" }
        );
    }
}
