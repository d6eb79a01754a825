//! A pixel's n-th sample depends only on (pixel, n, seed): the image is bit-identical whatever
//! the thread count or the way samples are split into waves (viewer and CLI agree).

use gemscope::render::Film;
use gemscope::render::render_film;
use gemscope::scene::{Scene, default_desc};

fn scene(seed: u64) -> Scene {
    let mut d = default_desc();
    d.render.width = 48;
    d.render.height = 40;
    d.render.seed = seed;
    Scene::build(&d).expect("scene")
}

fn pool(n: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .expect("pool")
}

#[test]
fn same_seed_same_bits_with_one_and_two_threads() {
    let s = scene(3);
    let a = render_film(&s, 5, &pool(1)).mean();
    let b = render_film(&s, 5, &pool(2)).mean();
    assert!(
        a.iter()
            .zip(&b)
            .all(|(x, y)| x.map(f32::to_bits) == y.map(f32::to_bits))
    );
    // One wave of five samples equals the viewer's schedule of 1 + 1 + 2 + 1.
    let mut one = Film::new(s.width, s.height);
    pool(2).install(|| one.add_wave(&s, 5, &|| false));
    assert!(
        one.mean()
            .iter()
            .zip(&a)
            .all(|(x, y)| x.map(f32::to_bits) == y.map(f32::to_bits))
    );
    // And a different seed changes the picture.
    let c = render_film(&scene(4), 5, &pool(2)).mean();
    assert!(a.iter().zip(&c).any(|(x, y)| x != y));
}
