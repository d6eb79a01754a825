//! White furnace: a clear stone in a uniform environment must vanish (every pixel 1 within
//! noise) at every index, with polarization on and off, isotropic or birefringent: energy is
//! never created or lost at an interface. A loss (a dropped branch, a missing weight) or a gain
//! (a double-counted one) shows as a mean off 1.

mod common;

fn furnace(material: &str, polarization: &str, cut: &str) -> (f64, f64) {
    furnace_with(material, polarization, cut, "")
}

/// [`furnace`] with `render` settings added to the scene's.
fn furnace_with(material: &str, polarization: &str, cut: &str, render: &str) -> (f64, f64) {
    let toml = common::furnace_toml(&format!("style = \"{cut}\""), material, polarization)
        .replace("[render]\n", &format!("[render]\n{render}"));
    let (_, stokes) = common::render(&toml, 16);
    let (_, mean, sigma) = common::pixel_means(&stokes);
    (mean, sigma)
}

#[test]
fn clear_stones_vanish_in_a_uniform_environment() {
    for (material, cut) in [
        ("n = 1.0001", "round-brilliant"),
        ("n = 1.5", "emerald"),
        ("n = 2.417", "round-brilliant"),
        ("n = 4.0", "emerald"),
        ("n_o = 1.658\nn_e = 1.486\naxis_polar_deg = 40.0", "emerald"),
    ] {
        for polarization in ["off", "on"] {
            let (mean, sigma) = furnace(material, polarization, cut);
            assert!(
                (mean - 1.0).abs() < 4.0 * sigma + 2e-4,
                "{material} ({cut}), polarization {polarization}: {mean} ± {sigma}"
            );
            assert!(sigma < 0.01, "{material}: too noisy to test ({sigma})");
        }
    }
}

/// The ways out of a stone split in every stone (`render.split_exits = "on"`; by default only
/// stones of index 2 or more, which the test above covers): the way out, with weight 1, and
/// the reflection, isotropic or o/e chosen among the reflected branches alone, still return
/// exactly what the dome sends.
#[test]
fn clear_stones_with_their_ways_out_split_vanish_in_a_uniform_environment() {
    for (material, cut) in [
        ("n = 1.5", "emerald"),
        ("n_o = 1.658\nn_e = 1.486\naxis_polar_deg = 40.0", "emerald"),
    ] {
        for polarization in ["off", "on"] {
            let (mean, sigma) = furnace_with(material, polarization, cut, "split_exits = \"on\"\n");
            assert!(
                (mean - 1.0).abs() < 4.0 * sigma + 2e-4,
                "{material} ({cut}), polarization {polarization}: {mean} ± {sigma}"
            );
            assert!(sigma < 0.01, "{material}: too noisy to test ({sigma})");
        }
    }
}

/// The bounce limit must not darken a clear stone: a lossless round-brilliant diamond at the
/// scene's *default* settings (no `max_depth` given) renders, at 256 spp, the very image it
/// renders with the largest limit a scene accepts (100 000): the same seed draws the same
/// paths, so the two differ exactly where a path reached the default limit, and they do not
/// differ at all. The image is white (its mean 1 within 4σ of the pixels' spread). The control:
/// the old default of 16 changes the image and leaves pixels below 0.9 (0.36 at worst).
///
/// (An exact comparison rather than a test of each pixel against its own 4σ: a lossless
/// sample is 1 except where roulette weighted it, so a pixel's sample variance is estimated
/// from a few rare values, and over 1024 pixels one lands past 4σ for some seeds whatever
/// the limit.)
#[test]
fn the_default_bounce_cap_leaves_a_clear_diamond_white() {
    let render = |cap: &str| {
        let toml = common::furnace_toml("style = \"round-brilliant\"", "n = 2.417", "auto")
            .replace("max_depth = 1000\n", cap);
        common::render(&toml, 256)
    };
    let (scene, default) = render("");
    assert_eq!(
        scene.desc.render.max_depth,
        gemscope::scene::description::RenderDesc::default().max_depth
    );
    let (_, deepest) = render("max_depth = 100000\n");
    let differ = default.iter().zip(&deepest).filter(|(a, b)| a != b).count();
    assert_eq!(differ, 0, "the default limit cut paths in {differ} pixels");
    let (_, mean, sigma) = common::pixel_means(&default);
    assert!((mean - 1.0).abs() < 4.0 * sigma, "{mean} ± {sigma}");

    let (_, capped) = render("max_depth = 16\n");
    let (values, _, _) = common::pixel_means(&capped);
    let darkest = values.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(
        darkest < 0.9,
        "a limit of 16 left the darkest pixel at {darkest}"
    );
}

/// A lossless stone in an unpolarized dome must return unpolarized light: S1, S2 and S3 of
/// every pixel average to 0 over many seeds. (S0 alone cannot catch a wrong Mueller matrix in a
/// crystal: the branch choice follows M00, so every path returns exactly 1 whatever the rest.)
///
/// Each seed renders one sample per pixel: a pixel's first sample is a fresh uniform draw
/// under every seed, so the seeds' samples are independent and their spread measures the
/// mean's error. Several stratified samples per seed would not do: each sample of such a
/// pixel is ±0.9 in S2, o or e, chosen by the pixel's stratified branch choices, so eight
/// samples split four and four, and now and then five and three, and a seed's mean is nearly
/// fixed with rare jumps (48 seeds of 8 spp put one pixel's S2 at 0.0257 ± 0.0007, where 96
/// of 32 spp give 0.0003 ± 0.0009). The test chooses one branch at the first facet as at
/// every other; the first reflection split off (`render.split_reflection`) has its own mean
/// checked, S1 included, in `tests/split_reflection.rs`.
#[test]
fn a_clear_crystal_in_an_unpolarized_dome_returns_unpolarized_light() {
    const SEEDS: u64 = 2048;
    let toml = common::furnace_toml(
        "style = \"emerald\"",
        "n_o = 1.658\nn_e = 1.486\naxis_polar_deg = 40.0",
        "on",
    );
    let base = gemscope::scene::parse(&toml, "furnace.toml", &[]).expect("scene");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("pool");
    let n = (base.render.width * base.render.height) as usize;
    // Per pixel and component S1..S3 (luminance-weighted over the channels): Σ and Σ².
    let mut sums = vec![[[0.0f64; 2]; 3]; n];
    let mut s0 = 0.0;
    for seed in 0..SEEDS {
        let mut desc = base.clone();
        desc.render.seed = 1000 + seed;
        desc.render.split_reflection = false;
        let scene = gemscope::scene::Scene::build(&desc).expect("build");
        assert!(scene.models.polarized);
        let film = gemscope::render::render_film(&scene, 1, &pool);
        for (acc, p) in sums.iter_mut().zip(film.mean()) {
            let y = gemscope::render::views::stokes_luminance(&p);
            s0 += y[0];
            for (a, v) in acc.iter_mut().zip(&y[1..]) {
                a[0] += v;
                a[1] += v * v;
            }
        }
    }
    assert!((s0 / (SEEDS as f64 * n as f64) - 1.0).abs() < 1e-3);
    let k = SEEDS as f64;
    let mut polarized = 0.0f64;
    for (i, acc) in sums.iter().enumerate() {
        for (c, [s, s2]) in acc.iter().enumerate() {
            let mean = s / k;
            let sigma = ((s2 / k - mean * mean).max(0.0) / (k - 1.0)).sqrt();
            polarized = polarized.max(mean.abs());
            assert!(
                mean.abs() < 5.0 * sigma + 1e-6,
                "pixel {i}: S{} = {mean:.5} ± {sigma:.5}",
                c + 1
            );
        }
    }
    assert!(
        polarized > 0.0,
        "no pixel ever carried polarization: the test sees nothing"
    );
}
