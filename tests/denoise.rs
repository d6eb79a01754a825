//! The denoised view (`render::denoise`): it lowers the error of a young image against a
//! converged one, keeps facet edges seen through the stone, and after 1024 samples per pixel
//! stays within RMS S-CIELAB ΔE 0.3 of the raw image. (The instruments measured on the
//! denoised view are in `optics_scenes.rs`: the tongs' transmission, the calcite double image.)

use gemscope::accuracy::metrics::{DISPLAY_SAMPLES_PER_DEGREE, DeltaEField};
use gemscope::render::output::colour;
use gemscope::render::{denoise, render_film};
use gemscope::scene::{Scene, default_desc};

fn pool() -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("pool")
}

/// The default scene at `w`×`w` with `seed`: the raw mean and the denoised view at `spp`.
fn views(w: u32, seed: u64, spp: u32) -> (Scene, Vec<[f32; 3]>, Vec<[f32; 3]>) {
    let mut desc = default_desc();
    (desc.render.width, desc.render.height, desc.render.seed) = (w, w, seed);
    let scene = Scene::build(&desc).expect("scene");
    let pool = pool();
    let film = render_film(&scene, spp, &pool);
    let raw = film.mean();
    let view = pool.install(|| denoise::Denoiser::default().view(&scene, &film, &raw));
    let pol = scene.analyzer_deg;
    (scene, colour(&raw, pol), colour(&view, pol))
}

fn rms_delta_e(a: &[[f32; 3]], reference: &[[f32; 3]], w: u32) -> f64 {
    DeltaEField::new(
        reference,
        w as usize,
        w as usize,
        DISPLAY_SAMPLES_PER_DEGREE,
        0.0,
    )
    .expect("field")
    .mean_square(a, reference)
    .expect("same size")
    .sqrt()
}

/// At 128×128: S-CIELAB's filter (the eye at the display's resolution) spans several pixels,
/// and on a smaller image it averages away most of the raw noise that the filter removes.
#[test]
fn a_young_denoised_view_is_closer_to_the_converged_image() {
    let w = 128;
    let (_, truth, _) = views(w, 77, 512);
    let (_, raw, view) = views(w, 1, 8);
    let (e_raw, e_view) = (rms_delta_e(&raw, &truth, w), rms_delta_e(&view, &truth, w));
    eprintln!("8 spp: denoised ΔE {e_view:.3}, raw {e_raw:.3}");
    assert!(
        e_view < 0.85 * e_raw,
        "8 spp: denoised ΔE {e_view:.3}, raw {e_raw:.3}"
    );
}

#[test]
fn after_1024_samples_the_view_is_the_raw_image_within_delta_e_0_3() {
    let w = 48;
    let (_, raw, view) = views(w, 2, 1024);
    let e = rms_delta_e(&view, &raw, w);
    assert!(e < 0.3, "ΔE {e:.3} between denoised and raw at 1024 spp");
    assert!(e > 0.0, "the view still filters at 1024 spp");
}

/// The guides split the stone by optical route: many signatures over the stone, so the filter
/// cannot blur the facet edges seen through it, and one over the plain floor.
#[test]
fn guides_tell_the_routes_through_the_stone_apart() {
    let mut desc = default_desc();
    (desc.render.width, desc.render.height) = (96, 96);
    let scene = Scene::build(&desc).expect("scene");
    let guides = pool().install(|| denoise::guides(&scene));
    let distinct: std::collections::BTreeSet<u64> = guides.iter().map(|g| g.signature).collect();
    assert!(
        distinct.len() > 40,
        "{} signatures: the pavilion's routes are not told apart",
        distinct.len()
    );
    // The top-left corner sees the floor: one signature, the paper's albedo.
    assert_eq!(guides[0].signature, guides[1].signature);
    assert!(guides[0].albedo.iter().all(|&a| a > 0.0 && a <= 1.0));
}

/// Where a pixel sees the floor through a clear slab, its albedo guide is the floor's albedo
/// as the light divides (docs/physics.md §10, "The albedo seen through a stone"): at normal
/// incidence, with R = ((n − 1)/(n + 1))², the share (1 − R)² that crosses both faces sees the
/// floor and the rest (the first face's reflection R, the light reflected back up from the
/// lower face, R(1 − R)) counts as 1, so a = R + R(1 − R) + (1 − R)²·a_floor. The grid line
/// under the slab then differs from the paper by (1 − R)²·(a_paper − a_line).
#[test]
fn the_albedo_guide_sees_the_floor_through_a_slab_as_the_light_divides() {
    let toml = r#"
[render]
width = 64
height = 64
[camera]
position_mm = [0.0, 0.0, 50.0]
look_at_mm = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
projection = "orthographic"
view_width_mm = 20.0
[[gem]]
size_mm = 100.0
[gem.cut]
style = "slab"
thickness = 0.1
[gem.material]
n = 1.5
[floor]
z_mm = -20.0
albedo = [0.75, 0.75, 0.75]
grid_mm = 5.0
line_width_mm = 1.0
line_albedo = [0.05, 0.05, 0.05]
"#;
    let desc = gemscope::scene::parse(toml, "slab-over-grid.toml", &[]).expect("scene");
    let scene = Scene::build(&desc).expect("scene");
    let guides = pool().install(|| denoise::guides(&scene));
    let r = (0.5f64 / 2.5).powi(2);
    let expected = |a: f64| r + r * (1.0 - r) + (1.0 - r) * (1.0 - r) * a;
    let green: Vec<f64> = guides.iter().map(|g| f64::from(g.albedo[1])).collect();
    let (lo, hi) = green.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &a| {
        (lo.min(a), hi.max(a))
    });
    assert!(
        (hi - expected(0.75)).abs() < 1e-5,
        "paper under the slab: guide albedo {hi}, expected {}",
        expected(0.75)
    );
    assert!(
        (lo - expected(0.05)).abs() < 1e-5,
        "a grid line under the slab: guide albedo {lo}, expected {}",
        expected(0.05)
    );
}
