//! Caustics traced from the lights (`integrator::caustics`): over many seeds, a film whose
//! floor caustics come from light paths has the mean of plain camera path tracing within 4σ in
//! every block of the image and every channel, on a birefringent, pleochroic stone (polarized
//! transport) and a dispersive diamond (spectral, unpolarized transport); and the caustic
//! is many σ bright, so a light tracer off by a sixth of the tourmaline's caustic, or by a
//! third of the diamond's, would fail (with 48 seeds the diamond's worst block is 2.3σ and
//! its caustic 24σ).

mod common;

use gemscope::integrator::PathStats;
use gemscope::render::film::sample_pixel;
use gemscope::render::progressive::render_film;
use gemscope::scene::description::Caustics;
use gemscope::scene::{Scene, SceneDesc, default_desc};

const SIZE: u32 = 40;
const BLOCK: u32 = 8;
const SEEDS: u64 = 12;

/// Per block and linear-sRGB channel, S0 summed over the block's pixels.
type Blocks = Vec<[f64; 3]>;

fn blocks(image: &[[f32; 12]]) -> Blocks {
    common::block_sums(image, SIZE, BLOCK)
}

/// Mean and standard error over the seeds, per block and channel.
fn stats(runs: &[Blocks]) -> Vec<[(f64, f64); 3]> {
    let n = runs.len() as f64;
    (0..runs[0].len())
        .map(|b| {
            std::array::from_fn(|c| {
                let mean = runs.iter().map(|r| r[b][c]).sum::<f64>() / n;
                let var = runs.iter().map(|r| (r[b][c] - mean).powi(2)).sum::<f64>() / (n - 1.0);
                (mean, (var / n).sqrt())
            })
        })
        .collect()
}

fn with(desc: &SceneDesc, caustics: Caustics, seed: u64) -> Scene {
    common::seeded_scene(desc, SIZE, seed, |d| d.render.caustics = caustics)
}

/// Camera paths that leave the caustics to light paths, and no light paths: the image with
/// the traced caustics missing.
fn without_caustics(scene: &Scene, spp: u32) -> Vec<[f32; 12]> {
    let mut st = PathStats::default();
    (0..SIZE * SIZE)
        .map(|i| {
            let mut acc = [0.0f64; 12];
            for s in 0..spp {
                let v = sample_pixel(scene, i % SIZE, i / SIZE, s, &mut st, true);
                for c in 0..3 {
                    for k in 0..4 {
                        acc[c * 4 + k] += v[c][k] / f64::from(spp);
                    }
                }
            }
            acc.map(|v| v as f32)
        })
        .collect()
}

/// Checks the light-traced film against camera paths alone and returns the largest caustic
/// (camera-path mean minus the image without the traced caustics) over its σ.
fn agree(desc: &SceneDesc, path_spp: u32, light_spp: u32) -> f64 {
    let pool = common::pool();
    let (mut path, mut light, mut missing) = (Vec::new(), Vec::new(), Vec::new());
    for seed in 0..SEEDS {
        let p = with(desc, Caustics::Path, seed);
        assert!(!p.traced_lights.contains(&true));
        path.push(blocks(&render_film(&p, path_spp, &pool).mean()));
        let l = with(desc, Caustics::Light, seed);
        assert!(l.traced_lights.contains(&true), "the scene traces caustics");
        light.push(blocks(&render_film(&l, light_spp, &pool).mean()));
        missing.push(blocks(&pool.install(|| without_caustics(&l, path_spp))));
    }
    let (p, l, m) = (stats(&path), stats(&light), stats(&missing));
    let mut worst = 0.0f64;
    let mut caustic = 0.0f64;
    for b in 0..p.len() {
        for c in 0..3 {
            let ((pm, ps), (lm, ls), (mm, ms)) = (p[b][c], l[b][c], m[b][c]);
            let sigma = (ps * ps + ls * ls).sqrt().max(1e-9 * pm.abs());
            let z = (pm - lm) / sigma;
            worst = worst.max(z.abs());
            assert!(
                z.abs() < 4.0,
                "block {b} channel {c}: camera paths {pm:.4} ± {ps:.4}, with light paths \
                 {lm:.4} ± {ls:.4} ({z:.1}σ)"
            );
            caustic = caustic.max((pm - mm) / (ps * ps + ms * ms).sqrt());
        }
    }
    eprintln!("worst block {worst:.2}σ; brightest caustic {caustic:.1}σ");
    caustic
}

#[test]
fn caustics_of_a_pleochroic_birefringent_stone_agree_with_camera_paths() {
    let caustic = agree(&default_desc(), 192, 24);
    assert!(
        caustic > 25.0,
        "the caustic is {caustic:.1}σ: the test has no power"
    );
}

#[test]
fn caustics_of_a_dispersive_diamond_agree_with_camera_paths() {
    let desc = common::diamond_in_studio(&["render.polarization=\"off\"".into()]);
    let scene = with(&desc, Caustics::Light, 0);
    assert!(
        scene.models.spectral && !scene.models.polarized,
        "{:?}",
        scene.models
    );
    let caustic = agree(&desc, 192, 16);
    assert!(
        caustic > 12.0,
        "the caustic is {caustic:.1}σ: the test has no power"
    );
}

/// The film's per-pixel variance, which the denoised view is guided by, counts the light
/// paths' noise: over the pixels whose light is mostly the traced caustic, its mean is the
/// seed-to-seed variance of the pixels' mean luminance (0.129 against 0.136; without the light
/// paths' share it would be 0.036).
#[test]
fn the_film_variance_counts_the_caustic_noise() {
    let pool = common::pool();
    let desc = default_desc();
    let luminance =
        |p: &[f32; 12]| gemscope::spectrum::colour::luminance([p[0], p[4], p[8]].map(f64::from));
    let (mut means, mut estimates, mut camera) = (Vec::new(), Vec::new(), Vec::new());
    for seed in 0..SEEDS {
        let scene = with(&desc, Caustics::Light, seed);
        let film = render_film(&scene, 16, &pool);
        means.push(film.mean().iter().map(luminance).collect::<Vec<_>>());
        estimates.push(film.luminance_variance());
        let alone = pool.install(|| without_caustics(&scene, 16));
        camera.push(alone.iter().map(luminance).collect::<Vec<_>>());
    }
    let n = SEEDS as f64;
    let avg = |v: &[Vec<f64>], p: usize| v.iter().map(|m| m[p]).sum::<f64>() / n;
    let (mut seen, mut estimated, mut pixels) = (0.0, 0.0, 0);
    for p in 0..(SIZE * SIZE) as usize {
        let mean = avg(&means, p);
        if mean - avg(&camera, p) < 0.5 * mean {
            continue;
        }
        pixels += 1;
        seen += means.iter().map(|m| (m[p] - mean).powi(2)).sum::<f64>() / (n - 1.0);
        estimated += estimates.iter().map(|e| f64::from(e[p])).sum::<f64>() / n;
    }
    eprintln!("{pixels} caustic pixels: variance seen {seen:.5}, estimated {estimated:.5}");
    assert!(pixels >= 20, "{pixels} caustic pixels");
    assert!(
        (estimated / seen - 1.0).abs() < 0.3,
        "seen {seen}, estimated {estimated}"
    );
}
