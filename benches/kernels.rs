//! Kernel benchmarks: ray–gem intersection (entering from outside and leaving from inside) for
//! the two built-in cuts, and one sample of the default scene.

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec3;
use std::hint::black_box;

use gemscope::geometry::Ray;
use gemscope::geometry::cuts::{EmeraldCut, RoundBrilliant};
use gemscope::integrator::PathStats;
use gemscope::render::film::sample_pixel;
use gemscope::sampling::Rng;
use gemscope::scene::{Scene, default_desc};

fn rays(n: usize) -> Vec<Ray> {
    let mut rng = Rng::new(1, 2);
    (0..n)
        .map(|_| {
            let target = DVec3::new(
                rng.next_f64() - 0.5,
                rng.next_f64() - 0.5,
                rng.next_f64() * 0.4 - 0.3,
            );
            let z = 2.0 * rng.next_f64() - 1.0;
            let phi = std::f64::consts::TAU * rng.next_f64();
            let r = (1.0 - z * z).sqrt();
            let d = DVec3::new(r * phi.cos(), r * phi.sin(), z);
            Ray::new(target - d * 3.0, d)
        })
        .collect()
}

fn intersection(c: &mut Criterion) {
    let rays = rays(1024);
    for (name, solid) in [
        (
            "emerald",
            EmeraldCut::default().solid(1.62).expect("emerald"),
        ),
        (
            "round-brilliant",
            RoundBrilliant::default().solid(2.417).expect("round"),
        ),
    ] {
        c.bench_function(
            &format!("enter/{name} ({} planes), 1024 rays", solid.facet_count()),
            |b| {
                b.iter(|| {
                    let mut hits = 0;
                    for r in &rays {
                        hits += solid.enter(black_box(r), f64::INFINITY).is_some() as u32;
                    }
                    hits
                })
            },
        );
        let (center, _) = solid.bounding_sphere();
        let inside: Vec<Ray> = rays.iter().map(|r| Ray::new(center, r.dir)).collect();
        c.bench_function(&format!("exit/{name}, 1024 rays"), |b| {
            b.iter(|| {
                inside
                    .iter()
                    .map(|r| solid.exit(black_box(r)).map_or(0.0, |h| h.t))
                    .sum::<f64>()
            })
        });
    }
}

fn path(c: &mut Criterion) {
    let scene = Scene::build(&default_desc()).expect("scene");
    let mut s = 0u32;
    c.bench_function("sample/default scene centre pixel", |b| {
        b.iter(|| {
            s = s.wrapping_add(1);
            let mut st = PathStats::default();
            sample_pixel(&scene, 400, 420, s, &mut st)
        })
    });
}

criterion_group!(benches, intersection, path);
criterion_main!(benches);
