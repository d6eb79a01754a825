//! The instruments do what a gemmologist relies on them for: in the polariscope a doubly
//! refracting stone blinks four times per turn and a singly refracting one stays dark; the
//! dichroscope's two windows show a pleochroic stone's two colours.

use gemscope::render::{Film, output};
use gemscope::scene::description::Instrument;
use gemscope::scene::{Scene, SceneDesc, default_desc};

/// Mean linear luminance of the image seen through the scene's analyzer, and the image.
fn render(desc: &SceneDesc, spp: u32) -> (f64, Vec<[f32; 3]>) {
    let scene = Scene::build(desc).expect("scene");
    let mut film = Film::new(scene.width, scene.height);
    assert!(film.add_wave(&scene, spp, &|| false));
    let rgb = output::colour(&film.mean(), scene.analyzer_deg);
    let y = rgb
        .iter()
        .map(|c| 0.2126 * c[0] as f64 + 0.7152 * c[1] as f64 + 0.0722 * c[2] as f64)
        .sum::<f64>()
        / rgb.len() as f64;
    (y, rgb)
}

fn small(mut d: SceneDesc) -> SceneDesc {
    d.render.width = 32;
    d.render.height = 32;
    d
}

/// Brightness over one turn in 16 steps, and the amplitude of its harmonics 1–4 relative to
/// its mean.
fn turn_harmonics(desc: &SceneDesc) -> (Vec<f64>, [f64; 4]) {
    let steps = 16;
    let y: Vec<f64> = (0..steps)
        .map(|k| {
            let mut d = desc.clone();
            d.instrument = Instrument::Polariscope {
                turn_deg: 360.0 * k as f64 / steps as f64,
            };
            render(&d, 4).0
        })
        .collect();
    let mean = y.iter().sum::<f64>() / steps as f64;
    let harmonic = |m: usize| {
        let (mut c, mut s) = (0.0, 0.0);
        for (k, v) in y.iter().enumerate() {
            let phi = std::f64::consts::TAU * (m * k) as f64 / steps as f64;
            c += v * phi.cos();
            s += v * phi.sin();
        }
        2.0 * (c * c + s * s).sqrt() / steps as f64 / mean
    };
    let h = [1, 2, 3, 4].map(harmonic);
    (y, h)
}

#[test]
fn polariscope_blinks_four_times_per_turn() {
    let (y, h) = turn_harmonics(&small(default_desc()));
    // Brightness ∝ sin²(2φ): all of the variation is in the fourth harmonic.
    assert!(h[3] > 0.5, "fourth harmonic {:.3} of the mean; {y:?}", h[3]);
    for (m, a) in h[..3].iter().enumerate() {
        assert!(
            *a < 0.25 * h[3],
            "harmonic {} is {a:.3}, the fourth {:.3}",
            m + 1,
            h[3]
        );
    }
    // Four dark positions, a quarter turn apart: the darkest steps are 4 apart (mod 16).
    let min = (0..16)
        .min_by(|&a, &b| y[a].total_cmp(&y[b]))
        .expect("steps");
    for q in 1..4 {
        let other = y[(min + 4 * q) % 16];
        let bright = y.iter().cloned().fold(0.0, f64::max);
        assert!(other < 0.25 * bright, "{y:?}");
    }
}

#[test]
fn singly_refracting_stone_stays_dark_in_the_polariscope() {
    let mut iso = small(default_desc());
    let m = &mut iso.gems[0].material;
    m.n_e = m.n_o;
    m.alpha_e_per_mm = m.alpha_o_per_mm;
    let mut biref = small(default_desc());
    let (mut dark, mut bright) = (0.0f64, 0.0f64);
    for turn in [0.0, 22.5, 45.0, 67.5] {
        iso.instrument = Instrument::Polariscope { turn_deg: turn };
        biref.instrument = Instrument::Polariscope { turn_deg: turn };
        dark = dark.max(render(&iso, 16).0);
        bright = bright.max(render(&biref, 16).0);
    }
    // Only the Fresnel rotation of the polarization at oblique facets and in total internal
    // reflection lets light through an isotropic stone: 0.10 of the birefringent one's
    // brightest when measured (2026-12-13, 16 spp; 0.09 at 64 spp); a stone that leaked like
    // a birefringent one would read near 1. (At 4 spp one rare bright path through the
    // 32×32 image could read 0.22.)
    assert!(
        dark < 0.2 * bright,
        "isotropic {dark:.4} vs birefringent {bright:.4}"
    );
}

/// A 1 mm tourmaline plate, optic axis along the image's right, over an unpolarized light
/// table, seen straight down through the dichroscope. At normal incidence the e wave
/// vibrates along the axis and the o wave across it (neither walks off), so the 0° window
/// passes the e wave and the 90° window the o wave, with equal Fresnel losses: each channel's
/// ratio of the two windows is Beer–Lambert's exp(−(α_e − α_o)·t).
const PLATE: &str = r#"
[render]
width = 16
height = 16
spp = 4
[camera]
position_mm = [0.0, 0.0, 50.0]
look_at_mm = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
projection = "orthographic"
view_width_mm = 4.0
[[gem]]
size_mm = 10.0
[gem.cut]
style = "slab"
thickness = 0.1
[gem.material]
n_o = 1.64
n_e = 1.62
alpha_o_per_mm = [0.9, 0.25, 0.8]
alpha_e_per_mm = [0.25, 0.05, 0.35]
axis_polar_deg = 90.0
axis_azimuth_deg = 0.0
[lighting.dome]
zenith = [0.0, 0.0, 0.0]
horizon = [0.0, 0.0, 0.0]
ground = [0.0, 0.0, 0.0]
[[lighting.softbox]]
elevation_deg = -90.0
distance_mm = 30.0
width_mm = 400.0
height_mm = 400.0
radiance = [1.0, 1.0, 1.0]
[instrument]
kind = "dichroscope"
"#;

#[test]
fn dichroscope_windows_show_the_o_and_e_colours_of_a_plate() {
    let desc = gemscope::scene::parse(PLATE, "plate", &[]).expect("plate scene");
    let scene = Scene::build(&desc).expect("scene");
    assert!(
        scene.models.polarized,
        "the dichroscope asks for polarized transport"
    );
    let mut film = Film::new(scene.width, scene.height);
    assert!(film.add_wave(&scene, 1024, &|| false));
    let stokes = film.mean();
    let zero = output::colour(&stokes, Some(0.0));
    let ninety = output::colour(&stokes, Some(90.0));
    let expect = [0.9 - 0.25, 0.25 - 0.05, 0.8 - 0.35].map(|d: f64| d.exp());
    let sum = |img: &[[f32; 3]], c: usize| img.iter().map(|p| p[c] as f64).sum::<f64>();
    for c in 0..3 {
        let ratio = sum(&zero, c) / sum(&ninety, c);
        // Each sample takes the o or the e wave at random (weighted) at both faces, so the
        // ratio of the windows over 262 144 samples was measured 1.2 % off at most (noise
        // plus light reflected twice inside, R² ≈ 0.3 %, which travels 3 mm). 2.5 % allows
        // that; a plate of twice the thickness, or the windows swapped, is off by 25–90 %.
        assert!(
            (ratio / expect[c] - 1.0).abs() < 0.025,
            "channel {c}: {ratio:.4} against {:.4}",
            expect[c]
        );
    }
    // An isotropic plate looks the same through both windows.
    let mut iso = desc.clone();
    iso.gems[0].material.n_e = 1.64;
    iso.gems[0].material.alpha_e_per_mm = [0.9, 0.25, 0.8];
    let scene = Scene::build(&iso).expect("iso");
    let mut film = Film::new(scene.width, scene.height);
    assert!(film.add_wave(&scene, 4, &|| false));
    let stokes = film.mean();
    let (a, b) = (
        output::colour(&stokes, Some(0.0)),
        output::colour(&stokes, Some(90.0)),
    );
    for (p, q) in a.iter().zip(&b) {
        for c in 0..3 {
            assert!((p[c] / q[c] - 1.0).abs() < 1e-3, "{p:?} {q:?}");
        }
    }
}
