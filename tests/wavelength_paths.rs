//! Wavelength sub-paths past a dispersive refraction (`render.wavelength_paths`,
//! `integrator::forks`): over many seeds, a dispersive diamond rendered with every wavelength
//! going on has the mean of the pbrt rule (the hero alone, ×4) within 4σ in every block of
//! the image and every channel, with scalar and with polarized transport; and its colour noise
//! is several times lower at the same sample count, which is what the sub-paths are for.

mod common;

use gemscope::render::progressive::render_film;
use gemscope::scene::description::{Caustics, Sampling};
use gemscope::scene::{DEFAULT_SCENE_TOML, Scene, SceneDesc, parse};

const SIZE: u32 = 40;
const BLOCK: u32 = 8;
const SEEDS: u64 = 12;

/// The default studio with a diamond cut as the tourmaline is, framed on the stone.
fn diamond(polarization: &str) -> SceneDesc {
    common::diamond_in_studio(&[
        "camera.fov_deg=10.0".into(),
        format!("render.polarization=\"{polarization}\""),
    ])
}

fn with(desc: &SceneDesc, wavelength_paths: u32, seed: u64) -> Scene {
    let mut d = desc.clone();
    d.render.width = SIZE;
    d.render.height = SIZE;
    d.render.sampling = Sampling::Uniform;
    // The light paths keep the hero alone either way; left out, the test sees the camera
    // paths' sub-paths only.
    d.render.caustics = Caustics::Path;
    d.render.wavelength_paths = wavelength_paths;
    d.render.seed = seed;
    Scene::build(&d).expect("scene")
}

/// The films of every seed, each with its blocks and its per-pixel chroma (r − g, b − g).
struct Runs {
    blocks: Vec<Vec<[f64; 3]>>,
    chroma: Vec<Vec<[f64; 2]>>,
}

fn runs(desc: &SceneDesc, wavelength_paths: u32, spp: u32) -> Runs {
    let pool = common::pool();
    let mut r = Runs {
        blocks: Vec::new(),
        chroma: Vec::new(),
    };
    for seed in 0..SEEDS {
        let scene = with(desc, wavelength_paths, seed);
        assert!(scene.models.spectral, "{:?}", scene.models);
        let mean = render_film(&scene, spp, &pool).mean();
        r.blocks.push(common::block_sums(&mean, SIZE, BLOCK));
        r.chroma.push(
            mean.iter()
                .map(|p| [f64::from(p[0] - p[4]), f64::from(p[8] - p[4])])
                .collect(),
        );
    }
    r
}

/// Seed-to-seed variance of the pixels' chroma, summed over the image.
fn chroma_variance(r: &Runs) -> f64 {
    let n = r.chroma.len() as f64;
    (0..r.chroma[0].len())
        .map(|p| {
            (0..2)
                .map(|k| {
                    let m = r.chroma.iter().map(|c| c[p][k]).sum::<f64>() / n;
                    r.chroma.iter().map(|c| (c[p][k] - m).powi(2)).sum::<f64>() / (n - 1.0)
                })
                .sum::<f64>()
        })
        .sum()
}

/// Every block and channel of the two settings' means within 4σ; returns the ratio of their
/// colour noise (one wavelength over four) at equal samples per pixel.
fn agree(polarization: &str) -> f64 {
    let desc = diamond(polarization);
    let (one, four) = (runs(&desc, 1, 32), runs(&desc, 4, 32));
    let mut worst = 0.0f64;
    for b in 0..one.blocks[0].len() {
        for c in 0..3 {
            let seeds = |r: &Runs| r.blocks.iter().map(|s| s[b][c]).collect::<Vec<_>>();
            let (m1, s1) = common::mean_and_sigma(&seeds(&one));
            let (m4, s4) = common::mean_and_sigma(&seeds(&four));
            let z = (m1 - m4) / (s1 * s1 + s4 * s4).sqrt().max(1e-9 * m1.abs());
            worst = worst.max(z.abs());
            assert!(
                z.abs() < 4.0,
                "block {b} channel {c}: the hero alone {m1:.4} ± {s1:.4}, four wavelengths \
                 {m4:.4} ± {s4:.4} ({z:.1}σ)"
            );
        }
    }
    let ratio = chroma_variance(&one) / chroma_variance(&four);
    eprintln!("{polarization}: worst block {worst:.2}σ; colour variance ÷{ratio:.1}");
    ratio
}

#[test]
fn four_wavelengths_past_dispersion_keep_the_mean_scalar() {
    let ratio = agree("off");
    assert!(ratio > 6.0, "colour variance only ÷{ratio:.2}");
}

#[test]
fn four_wavelengths_past_dispersion_keep_the_mean_polarized() {
    let ratio = agree("on");
    assert!(ratio > 6.0, "colour variance only ÷{ratio:.2}");
}

/// The setting's range is checked where the scene is read.
#[test]
fn wavelength_paths_outside_one_to_four_is_refused() {
    for bad in ["0", "5"] {
        let over = [format!("render.wavelength_paths={bad}")];
        let Err(err) = parse(DEFAULT_SCENE_TOML, "default", &over) else {
            panic!("render.wavelength_paths = {bad} accepted");
        };
        let msg = err.to_string();
        assert!(msg.contains("render.wavelength_paths"), "{msg}");
    }
}
