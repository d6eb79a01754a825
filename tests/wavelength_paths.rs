//! Wavelength sub-paths past a dispersive refraction (`render.wavelength_paths`,
//! `integrator::forks`): over many seeds, a dispersive diamond rendered with every wavelength
//! going on has the mean of the pbrt rule (the hero alone, ×4) within 4σ in every block of
//! the image and every channel, with scalar and with polarized transport; and its colour noise
//! is several times lower at the same sample count, which is what the sub-paths are for.

mod common;

use gemscope::render::progressive::render_film;

use gemscope::scene::{DEFAULT_SCENE_TOML, SceneDesc, parse};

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
        // The light paths keep the hero alone either way; left out (the helper's camera-path
        // caustics), the test sees the camera paths' sub-paths only.
        let scene = common::seeded_scene(desc, SIZE, seed, |d| {
            d.render.wavelength_paths = wavelength_paths;
        });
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
    let names = ["the hero alone", "four wavelengths"];
    let worst = common::assert_blocks_agree(&one.blocks, &four.blocks, names);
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
