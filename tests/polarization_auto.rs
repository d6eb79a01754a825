//! Why `auto` keeps polarized transport for an isotropic stone: the image-wide error of
//! dropping it is small, but on the facets that see a light after two or more reflections it
//! is visible (docs/optics.md §6, docs/speed-vs-accuracy.md, `brilliant-lights`).

mod common;

use gemscope::accuracy::metrics::{block_bias, quantile};
use gemscope::render::output::colour;
use gemscope::scene::{Scene, load_file};

/// The brilliant-lights scene at `size`² px, `spp` samples, with polarization `pol`, seed
/// `seed` (`dome_only`: its softboxes off and a brighter sky instead): the scene and its
/// linear colour.
fn render(size: u32, spp: u32, pol: &str, seed: u64, dome_only: bool) -> (Scene, Vec<[f32; 3]>) {
    let sets = [
        format!("render.width={size}"),
        format!("render.height={size}"),
        format!("render.seed={seed}"),
        format!("render.polarization={pol}"),
    ];
    let mut desc = load_file("scenes/brilliant-lights.toml".as_ref(), &sets).expect("scene");
    if dome_only {
        desc.lighting.softbox.clear();
        desc.lighting.dome.zenith = [1.0; 3];
        desc.lighting.dome.horizon = [0.3; 3];
    }
    let scene = Scene::build(&desc).expect("build");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("pool");
    let film = gemscope::render::render_film(&scene, spp, &pool);
    assert_eq!(film.stats.bad_samples, 0);
    let c = colour(&film.mean(), None);
    (scene, c)
}

/// The 99th percentile and the largest of the 4×4 blocks' bias of `test` against `truth`
/// (two halves each, [`block_bias`]), 128 px across.
fn blocks(test: [&[[f32; 3]]; 2], truth: [&[[f32; 3]]; 2]) -> (f64, f64) {
    let b = block_bias(test, truth, 128).expect("blocks");
    (quantile(&b, 0.99), b.last().copied().unwrap_or(0.0))
}

/// Auto keeps polarization on under small lights, and rightly: rendered unpolarized, the
/// stone's most changed 4×4-pixel blocks (128 px across) differ from the polarized render by
/// several times the Weber fraction (2 %) — the facets that see a light after two or more
/// reflections — while the image's mean moves by a fraction of that. Polarized and
/// unpolarized renders from the same seeds follow the same paths, so the noise of their
/// difference is small and is taken out by the halves; two seed pairs must agree.
#[test]
fn polarization_stays_on_where_small_lights_make_it_visible() {
    let (scene, _) = render(16, 1, "auto", 1, false);
    assert!(scene.models.polarized, "{:?}", scene.model_reasons);
    assert!(
        scene
            .model_reasons
            .iter()
            .any(|r| r.contains("two or more reflections")),
        "{:?}",
        scene.model_reasons
    );
    let [on_a, on_b, off_a, off_b] = [("on", 1), ("on", 2), ("off", 1), ("off", 2)]
        .map(|(p, s)| render(128, 256, p, s, false).1);
    let (p99, max) = blocks([&off_a, &off_b], [&on_a, &on_b]);
    let [on_c, on_d, off_c, off_d] = [("on", 3), ("on", 4), ("off", 3), ("off", 4)]
        .map(|(p, s)| render(128, 256, p, s, false).1);
    let (_, again) = blocks([&off_c, &off_d], [&on_c, &on_d]);
    let mean = |c: &[[f32; 3]]| c.iter().map(|p| f64::from(p[1])).sum::<f64>() / c.len() as f64;
    let shift = (mean(&off_a) + mean(&off_b)) / (mean(&on_a) + mean(&on_b)) - 1.0;
    assert!(max > 0.04, "largest block {max} (p99 {p99})");
    assert!(
        (again / max - 1.0).abs() < 0.25,
        "seed pairs disagree: {max} vs {again}"
    );
    assert!(
        shift.abs() < 0.25 * max,
        "mean {shift} vs largest block {max}"
    );
}

/// Under the graded dome alone, without the small lights, the same holds: the facets that
/// see the bright zenith after two reflections change as visibly, so auto keeps polarization
/// on for any stone, not only under small lights.
#[test]
fn under_the_dome_alone_polarization_still_shows() {
    let (scene, _) = render(16, 1, "auto", 1, true);
    assert!(scene.models.polarized, "{:?}", scene.model_reasons);
    let [on_a, on_b, off_a, off_b] =
        [("on", 1), ("on", 2), ("off", 1), ("off", 2)].map(|(p, s)| render(128, 64, p, s, true).1);
    let (p99, max) = blocks([&off_a, &off_b], [&on_a, &on_b]);
    assert!(max > 0.04, "largest block {max} (p99 {p99})");
}
