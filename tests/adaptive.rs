//! Adaptive sampling (`render::adaptive`): unbiased against the uniform sampler over many
//! seeds, deterministic whatever the waves and threads, and spending its samples where the
//! pilot saw noise; and the measure of what any allocation could win
//! (`accuracy::allocation`).

use gemscope::render::adaptive::{MAX_RATE, MIN_RATE, PILOT_SPP};
use gemscope::render::{Budget, Film, progressive};
use gemscope::scene::description::Sampling;
use gemscope::scene::{Scene, SceneDesc, default_desc};

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool")
}

/// The default tourmaline, small: the stone, its caustic and the floor in 32×32 pixels.
fn desc(sampling: Sampling, seed: u64) -> SceneDesc {
    let mut d = default_desc();
    d.render.width = 32;
    d.render.height = 32;
    d.render.seed = seed;
    d.render.sampling = sampling;
    d
}

/// Renders with explicit wave sizes on a pool of `threads`.
fn film(desc: &SceneDesc, waves: &[u32], threads: usize) -> Film {
    let scene = Scene::build(desc).expect("scene");
    let pool = pool(threads);
    let mut film = Film::new(scene.width, scene.height);
    for &n in waves {
        assert!(pool.install(|| film.add_wave(&scene, n, &|| false)));
    }
    film
}

#[test]
fn adaptive_sampling_is_deterministic_whatever_the_waves_and_threads() {
    let d = desc(Sampling::Adaptive, 3);
    let a = film(&d, &[1, 1, 2, 4, 4, 4, 4], 2);
    // One wave across the end of the pilot, then another split.
    let b = film(&d, &[3, 12, 5], 1);
    assert_eq!(a.spp, 20);
    assert_eq!(b.spp, 20);
    assert_eq!(a.plan(), b.plan());
    assert_eq!(a.mean(), b.mean());
    assert_eq!(a.mean_paths(), b.mean_paths());
    // And through the one progressive loop, as the viewer and the CLI render.
    let scene = Scene::build(&d).expect("scene");
    let mut c = Film::new(32, 32);
    progressive::render(
        &scene,
        &mut c,
        Budget::Samples(20),
        progressive::WAVE_CAP,
        &pool(2),
        &|| false,
        |_| {},
    );
    assert_eq!(c.mean(), a.mean());
}

#[test]
fn the_pilot_is_the_uniform_image_and_the_rates_follow_the_noise() {
    let u = film(&desc(Sampling::Uniform, 5), &[PILOT_SPP], 2);
    let a = film(&desc(Sampling::Adaptive, 5), &[PILOT_SPP], 2);
    assert_eq!(u.mean(), a.mean(), "the pilot samples are the uniform ones");
    let plan = a.plan().expect("a plan after the pilot");
    let rates = plan.rates();
    let mean = rates.iter().map(|&r| f64::from(r)).sum::<f64>() / rates.len() as f64;
    assert!((mean - 1.0).abs() < 0.01, "mean rate {mean}");
    assert!(
        rates
            .iter()
            .all(|&r| (MIN_RATE as f32..=MAX_RATE as f32).contains(&r))
    );
    let (lo, hi) = rates
        .iter()
        .fold((f32::MAX, 0.0f32), |(l, h), &r| (l.min(r), h.max(r)));
    assert!(
        hi > 2.0 * lo,
        "rates {lo}..{hi}: the pilot saw no difference"
    );
    // Pixel counts follow the rates: the total is about the uniform film's.
    let more = film(&desc(Sampling::Adaptive, 5), &[PILOT_SPP, 24], 2);
    let total: u64 = (0..32)
        .flat_map(|y| (0..32).map(move |x| (x, y)))
        .map(|(x, y)| u64::from(more.samples_at(x, y)))
        .sum();
    let uniform_total = 32 * 32 * 32;
    assert!(
        (0.95..=1.0).contains(&(total as f64 / uniform_total as f64)),
        "{total} samples for a nominal {uniform_total}"
    );
}

/// Over many seeds, the mean of each 8×8 block of pixels (S0, each channel) is the same for
/// the adaptive and the uniform sampler within 4σ of their difference: the rates never look
/// at the samples they weight.
#[test]
fn adaptive_sampling_is_unbiased() {
    const SEEDS: u64 = 24;
    const SPP: u32 = 24;
    let blocks = |f: &Film| -> Vec<f64> {
        let mean = f.mean();
        let mut out = vec![0.0; 16 * 3];
        for (i, p) in mean.iter().enumerate() {
            let (x, y) = (i % 32, i / 32);
            for c in 0..3 {
                out[((y / 8) * 4 + x / 8) * 3 + c] += f64::from(p[c * 4]) / 64.0;
            }
        }
        out
    };
    let stats = |sampling| {
        let runs: Vec<Vec<f64>> = (0..SEEDS)
            .map(|s| {
                blocks(&film(
                    &desc(sampling, 100 + s),
                    &[PILOT_SPP, SPP - PILOT_SPP],
                    2,
                ))
            })
            .collect();
        let n = runs.len() as f64;
        (0..runs[0].len())
            .map(|k| {
                let m = runs.iter().map(|r| r[k]).sum::<f64>() / n;
                let var = runs.iter().map(|r| (r[k] - m).powi(2)).sum::<f64>() / (n - 1.0);
                (m, var / n)
            })
            .collect::<Vec<_>>()
    };
    let u = stats(Sampling::Uniform);
    let a = stats(Sampling::Adaptive);
    let mut worst = 0.0f64;
    for (k, ((mu, vu), (ma, va))) in u.iter().zip(&a).enumerate() {
        let sigma = (vu + va).sqrt().max(1e-6 * mu.abs());
        let z = (ma - mu) / sigma;
        worst = worst.max(z.abs());
        assert!(
            z.abs() < 4.0,
            "block {} channel {}: uniform {mu:.5}, adaptive {ma:.5}, z = {z:.2}",
            k / 3,
            k % 3
        );
    }
    assert!(worst > 0.0, "the two samplers gave identical blocks");
}

#[test]
fn the_allocation_bound_is_measured_and_the_optimum_bounds_it() {
    // Neyman's optimum, judged on the pass it was computed from, can never lose to equal
    // counts (Cauchy–Schwarz: E[√(v·c)]² ≤ E[v]·E[c]); every figure is finite and positive.
    let scene = Scene::build(&desc(Sampling::Adaptive, 5)).expect("scene");
    let b = gemscope::accuracy::allocation::measure(&scene, 4, &pool(2)).expect("bound");
    assert_eq!(b.spp, 4);
    assert!(b.gain >= 1.0 - 1e-12, "{b:?}");
    assert!(b.gain_equal_cost >= 1.0 - 1e-12, "{b:?}");
    for g in [b.gain, b.gain_equal_cost, b.estimated_gain, b.plan_gain] {
        assert!(g.is_finite() && g > 0.0, "{b:?}");
    }
    assert!(b.nanos_per_sample > 0.0);
}
