//! Time to a clean image (`accuracy::clean`): the measurement converges, reports its
//! checkpoints in order, and the reference cache reads back what it wrote.

use std::time::Duration;

use gemscope::accuracy::clean::{Thresholds, converge};
use gemscope::accuracy::reference::{cached_halves, render_halves};
use gemscope::scene::description::Tone;
use gemscope::scene::{Scene, default_desc};

fn pool() -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("pool")
}

#[test]
fn a_small_render_converges_and_its_error_falls() {
    let mut desc = default_desc();
    desc.render.width = 24;
    desc.render.height = 20;
    let scene = Scene::build(&desc).expect("scene");
    let pool = pool();
    let reference = render_halves(&desc, 256, &pool).expect("reference");
    let c = converge(
        &scene,
        &reference,
        Thresholds::default(),
        Duration::from_secs(20),
        (false, Tone::Clip),
        &pool,
    )
    .expect("converges");
    let first = c.checkpoints.first().expect("a checkpoint");
    let last = c.checkpoints.last().expect("a checkpoint");
    assert!(c.delta_e_s.is_some(), "never below ΔE 1: {last:?}");
    assert!(
        c.checkpoints
            .windows(2)
            .all(|w| w[0].spp < w[1].spp && w[0].seconds <= w[1].seconds)
    );
    assert!(
        first.rms_delta_e > 2.0 * last.rms_delta_e,
        "{first:?} → {last:?}"
    );
    // The first checkpoint below the threshold is the one reported.
    let at = c
        .checkpoints
        .iter()
        .find(|p| p.rms_delta_e < 1.0)
        .expect("below 1");
    assert_eq!(Some(at.seconds), c.delta_e_s);
    assert_eq!(Some(at.spp), c.delta_e_spp);
    // Seen through the compress transform the image converges too, its error measured
    // against the reference shown the same way.
    let c = converge(
        &scene,
        &reference,
        Thresholds::default(),
        Duration::from_secs(20),
        (true, Tone::Compress),
        &pool,
    )
    .expect("converges");
    let last = c.checkpoints.last().expect("a checkpoint");
    assert!(
        c.delta_e_s.is_some(),
        "never below ΔE 1 through compress: {last:?}"
    );
    assert!(reference.noise_rms_delta_e_compress.is_finite());
}

#[test]
fn a_cached_reference_reads_back_exactly() {
    let mut desc = default_desc();
    desc.render.width = 12;
    desc.render.height = 10;
    let dir = tempfile::tempdir().expect("tmp");
    let pool = pool();
    let (a, cached_a) = cached_halves(&desc, 8, &pool, dir.path()).expect("render");
    let (b, cached_b) = cached_halves(&desc, 8, &pool, dir.path()).expect("read");
    assert!(!cached_a && cached_b);
    assert_eq!(a.stokes, b.stokes);
    assert_eq!(a.noise_rms_delta_e, b.noise_rms_delta_e);
    assert_eq!(a.noise_rms_delta_e_compress, b.noise_rms_delta_e_compress);
    assert_eq!((a.width, a.height, a.spp), (b.width, b.height, b.spp));
    // Another sample count is another reference.
    let (_, cached_c) = cached_halves(&desc, 4, &pool, dir.path()).expect("render");
    assert!(!cached_c);
}
