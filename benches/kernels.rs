//! Kernel benchmarks: ray–gem intersection (entering from outside and leaving from inside) for
//! the two built-in cuts, one interface event of the default scene with its full model
//! (polarized, full o/e, pleochroic), one sample of the default scene, and the kernel bound
//! derived from the first two ([`gemscope::accuracy::bound`]), and building the solid of a
//! dense design (the cost that bounds the facet limit, docs/reliability.md).

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec3;
use std::hint::black_box;

use gemscope::accuracy::bound::{self, KernelCases};
use gemscope::geometry::cuts::{EmeraldCut, RoundBrilliant};
use gemscope::geometry::{ConvexSolid, FacetPlane, Ray};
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
            sample_pixel(&scene, 400, 420, s, &mut st, true)
        })
    });
}

/// The integrator's two interface calls on cases gathered from the default scene's own camera
/// rays, and the same scene's exit queries, per call.
fn events(c: &mut Criterion) {
    let scene = Scene::build(&default_desc()).expect("scene");
    let cases = KernelCases::gather(&scene, 1024);
    let (ni, no) = (cases.inside.len(), cases.outside.len());
    c.bench_function(&format!("exit/default scene, {ni} inner segments"), |b| {
        b.iter(|| cases.run_exit(&scene))
    });
    c.bench_function(&format!("event/from_inside, full model, {ni} cases"), |b| {
        b.iter(|| cases.run_inside_events(&scene))
    });
    c.bench_function(
        &format!("event/from_outside, full model, {no} cases"),
        |b| b.iter(|| cases.run_outside_events(&scene)),
    );
}

/// The derived figure (median of timed rounds, not criterion's estimate): segments/s if a
/// segment inside the stone cost only its exit query and its interface event.
/// Builds the 9 602-facet design of `tests/data/bad-input` and its first 1 154 and 2 402
/// facets' worth of tiers, each iteration with the planes moved by a hair so that the solid
/// memo never answers.
fn solid_build(c: &mut Criterion) {
    let text = std::fs::read_to_string("tests/data/bad-input/dense-9602.asc").expect("design");
    let design = gemscope::geometry::gemcad::parse(&text).expect("parses");
    let all = design.planes();
    let mut g = c.benchmark_group("solid");
    g.sample_size(10);
    for count in [1154, 2402, all.len()] {
        let mut planes = all[..count].to_vec();
        // Close the truncated designs with the culet of the whole one.
        if let Some(last) = all.last() {
            planes.push(last.clone());
        }
        let mut k = 0u64;
        g.bench_function(format!("build/{} facets", planes.len()), |b| {
            b.iter_batched(
                || {
                    k += 1;
                    let s = 1.0 + 1e-9 * k as f64;
                    planes
                        .iter()
                        .map(|p| FacetPlane::new(p.normal, p.d * s, p.name.clone()))
                        .collect::<Vec<_>>()
                },
                |p| black_box(ConvexSolid::new(p).expect("closes")),
                criterion::BatchSize::LargeInput,
            )
        });
    }
    g.finish();
}

fn kernel_bound(_: &mut Criterion) {
    let scene = Scene::build(&default_desc()).expect("scene");
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    if let Some(b) = bound::measure(&scene, threads, 0.5) {
        println!(
            "kernel bound: exit {:.0} ns + inside event {:.0} ns (enter {:.0} ns, outside event \
             {:.0} ns) per call; threads / (t_intersect + t_event) = {:.2} Msegments/s on {} \
             threads. `gemscope bench <scene> --bound` weighs the kernels by a render's own \
             counts and reports the renderer's fraction of the bound.",
            b.exit_ns,
            b.inside_event_ns,
            b.enter_ns,
            b.outside_event_ns,
            b.crystal_segments_per_s / 1e6,
            threads
        );
    }
}

criterion_group!(
    benches,
    intersection,
    events,
    path,
    solid_build,
    kernel_bound
);
criterion_main!(benches);
