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
/// At 2 spp, as the viewer's first waves, the view has under 0.85× the raw error (measured
/// 0.74×); at 8 spp, where the raw image's stratified positions have caught up with much of
/// it, still less (measured 0.87×: 1.52 against 1.74).
#[test]
fn a_young_denoised_view_is_closer_to_the_converged_image() {
    let w = 128;
    let (_, truth, _) = views(w, 77, 512);
    for (spp, most) in [(2, 0.85), (8, 1.0)] {
        let (_, raw, view) = views(w, 1, spp);
        let (e_raw, e_view) = (rms_delta_e(&raw, &truth, w), rms_delta_e(&view, &truth, w));
        eprintln!("{spp} spp: denoised ΔE {e_view:.3}, raw {e_raw:.3}");
        assert!(
            e_view < most * e_raw,
            "{spp} spp: denoised ΔE {e_view:.3}, raw {e_raw:.3}"
        );
    }
}

#[test]
fn after_1024_samples_the_view_is_the_raw_image_within_delta_e_0_3() {
    let w = 48;
    let (_, raw, view) = views(w, 2, 1024);
    let e = rms_delta_e(&view, &raw, w);
    assert!(e < 0.3, "ΔE {e:.3} between denoised and raw at 1024 spp");
    assert!(e > 0.0, "the view still filters at 1024 spp");
}

/// The view of a stone whose fire is predicted fades to the raw image from
/// [`denoise::FIRE_FADE_SPP`], the others' from [`denoise::FADE_SPP`]: on the diamond the
/// filter's bias on the fire's colours leaves the view behind the raw image from about 18 spp
/// (docs/performance.md, "The diamond measured to ΔE < 1"). Its fire seen between polarizers
/// is not predicted, so it fades as any other view.
#[test]
fn the_view_of_a_stone_with_fire_fades_sooner() {
    let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/diamond.toml"));
    let diamond = |set: &[String]| {
        let desc = gemscope::scene::load_desc(path, set).expect("the diamond scene");
        Scene::build(&desc).expect("build")
    };
    assert_eq!(denoise::fade_spp(&diamond(&[])), denoise::FIRE_FADE_SPP);
    let between_polarizers = diamond(&["camera.polarizer_deg=30".into()]);
    assert_eq!(denoise::fade_spp(&between_polarizers), denoise::FADE_SPP);
    let tourmaline = Scene::build(&default_desc()).expect("build");
    assert_eq!(denoise::fade_spp(&tourmaline), denoise::FADE_SPP);
    const { assert!(denoise::FIRE_FADE_SPP < denoise::FADE_SPP) };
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
    let guides = slab_over_grid_guides(64, 0.0, "[gem.material]\nn = 1.5");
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

/// A doubly refracting slab gives the albedo guide both images of the print: a 10 mm calcite
/// slab, optic axis at θ = 45° to its normal in the x–z plane, over a grid, seen straight
/// down between two of the grid's lines along x. The o wave crosses with n_o and lands below
/// the pixel; the e wave's wave normal stays on the normal, with index
/// 1/n(θ)² = cos²θ/n_o² + sin²θ/n_e², and its ray walks off by
/// tan ρ = (n_o² − n_e²) tan θ / (n_e² + n_o² tan²θ) (Born & Wolf §15.3.3), so it lands
/// t·tan ρ = 1.09 mm aside. Each carries half the light and divides at the faces as in the
/// isotropic slab above, so the guide takes the level
/// ½ Σ_w [R_w + R_w(1 − R_w) + (1 − R_w)²·a_w] with a_w the albedo under wave w, and the
/// pixels where the o wave sees a grid line lie 1.09 mm from those where the e wave does.
#[test]
fn the_albedo_guide_sees_both_images_through_a_doubly_refracting_slab() {
    let calcite = "coherence = \"thick\"\n[gem.material]\nn_o = 1.65836\nn_e = 1.48641\n\
                   axis_polar_deg = 45.0\naxis_azimuth_deg = 0.0";
    let guides = slab_over_grid_guides(8, 2.5, calcite);
    let (n_o, n_e) = (1.65836f64, 1.48641f64);
    let (o2, e2) = (n_o * n_o, n_e * n_e);
    let n_theta = (0.5 / o2 + 0.5 / e2).powf(-0.5);
    let walk_off_mm = 10.0 * (o2 - e2) / (e2 + o2);
    let part = |n: f64, a: f64| {
        let r = ((n - 1.0) / (n + 1.0)).powi(2);
        0.5 * (r + r * (1.0 - r) + (1.0 - r) * (1.0 - r) * a)
    };
    let (paper, line) = (0.75, 0.05);
    let both_paper = part(n_o, paper) + part(n_theta, paper);
    let o_on_line = part(n_o, line) + part(n_theta, paper);
    let e_on_line = part(n_o, paper) + part(n_theta, line);
    let row: Vec<f64> = guides[4 * 64..5 * 64]
        .iter()
        .map(|g| f64::from(g.albedo[1]))
        .collect();
    let columns = |level: f64| -> Vec<f64> {
        (0..64)
            .filter(|&i| (row[i] - level).abs() < 1e-5)
            .map(|i| i as f64)
            .collect()
    };
    let hi = row.iter().cloned().fold(0.0f64, f64::max);
    assert!(
        (hi - both_paper).abs() < 1e-5,
        "paper under both waves: {hi}, expected {both_paper}; row {row:?}"
    );
    let lowest = row.iter().cloned().fold(f64::INFINITY, f64::min);
    let both_line = part(n_o, line) + part(n_theta, line);
    assert!(
        lowest > both_line + 0.1,
        "the two images of a line overlap: {lowest} (both waves on it: {both_line})"
    );
    let (o_cols, e_cols) = (columns(o_on_line), columns(e_on_line));
    assert!(
        !o_cols.is_empty() && !e_cols.is_empty(),
        "both images of a line in the guide: o {o_cols:?}, e {e_cols:?}; row {row:?}"
    );
    let (o_runs, e_runs) = (run_centres(&o_cols, 64.0), run_centres(&e_cols, 64.0));
    let px_mm = 20.0 / 64.0;
    // Each e image beside the o image of its line, where the frame holds both (the grid's
    // period is 16 pixels).
    let apart: Vec<f64> = e_runs
        .iter()
        .map(|e| {
            o_runs
                .iter()
                .map(|o| (e - o).abs())
                .fold(f64::INFINITY, f64::min)
        })
        .filter(|&d| d < 8.0)
        .map(|d| d * px_mm)
        .collect();
    assert!(
        !apart.is_empty(),
        "no whole image of a line: o {o_cols:?}, e {e_cols:?}"
    );
    let runs_apart = apart.iter().sum::<f64>() / apart.len() as f64;
    assert!(
        (runs_apart - walk_off_mm).abs() < 0.75 * px_mm,
        "the e image {runs_apart:.3} mm from the o image, expected {walk_off_mm:.3} mm; \
         o {o_cols:?}, e {e_cols:?}, row {row:?}"
    );
}

/// The centres of the runs of consecutive columns in `columns` (ascending), less the runs that
/// touch the edges of a frame `width` columns wide (the frame may cut them).
fn run_centres(columns: &[f64], width: f64) -> Vec<f64> {
    let mut runs: Vec<Vec<f64>> = Vec::new();
    for &x in columns {
        match runs.last_mut() {
            Some(run) if x - run[run.len() - 1] == 1.0 => run.push(x),
            _ => runs.push(vec![x]),
        }
    }
    runs.iter()
        .filter(|r| r[0] > 0.0 && r[r.len() - 1] < width - 1.0)
        .map(|r| r.iter().sum::<f64>() / r.len() as f64)
        .collect()
}

/// The guides of a 64-pixel-wide orthographic view, `height` pixels high and centred on
/// y = `centre_y` mm, straight down onto a 10 mm slab (100 mm wide) 20 mm above a grid of
/// 1 mm lines (albedo 0.05) every 5 mm on paper of albedo 0.75; `gem` is the rest of the
/// slab's `[[gem]]` table, its material included.
fn slab_over_grid_guides(
    height: u32,
    centre_y: f64,
    gem: &str,
) -> Vec<gemscope::integrator::guide::Guide> {
    let toml = format!(
        r#"
[render]
width = 64
height = {height}
[camera]
position_mm = [0.0, {centre_y}, 50.0]
look_at_mm = [0.0, {centre_y}, 0.0]
up = [0.0, 1.0, 0.0]
projection = "orthographic"
view_width_mm = 20.0
[[gem]]
size_mm = 100.0
{gem}
[gem.cut]
style = "slab"
thickness = 0.1
[floor]
z_mm = -20.0
albedo = [0.75, 0.75, 0.75]
grid_mm = 5.0
line_width_mm = 1.0
line_albedo = [0.05, 0.05, 0.05]
"#
    );
    let desc = gemscope::scene::parse(&toml, "slab-over-grid.toml", &[]).expect("scene");
    let scene = Scene::build(&desc).expect("scene");
    pool().install(|| denoise::guides(&scene))
}
