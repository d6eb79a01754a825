//! The kernel bound of issue #7: how fast the machine could render if nothing cost anything
//! but the two kernels of the segments that meet a stone, one ray–stone intersection and one
//! interface event, each timed in isolation on inputs taken from the scene itself.
//!
//! A segment inside a stone is one `exit` query and one `from_inside` event; a segment that
//! reaches a stone from outside is one `enter` hit and one `from_outside` event (the
//! integrator's calls, with the scene's model). With the counts a render made
//! ([`PathStats::stone_inner`], [`PathStats::stone_entries`]) the kernels alone take
//! `T = (n_inner (t_exit + t_inside) + n_entries (t_enter + t_outside)) / threads`, and every
//! other segment (floor, lights, sky) is counted as free; `segments / T` is the bound and the
//! renderer's segments/s over it the fraction of the bound it reaches. The time not in the
//! kernels is transport (Mueller products, absorption), the floor and its shadow rays, the
//! film and scheduling.
//!
//! The simpler per-segment figure `threads / (t_exit + t_inside)` (every segment a crystal
//! segment) is reported too; it is lower than the render's own segments/s whenever many
//! segments never touch the stone.

use std::hint::black_box;
use std::time::Instant;

use glam::DVec3;

use crate::geometry::Ray;
use crate::integrator::PathStats;
use crate::materials::{Importance, Inside};
use crate::render::film::sample_pixel;
use crate::sampling::Rng;
use crate::scene::Scene;

/// A camera ray that meets stone `gem` at the facet with outward normal `n`.
#[derive(Clone, Copy, Debug)]
pub struct OutsideCase {
    pub gem: usize,
    pub ray: Ray,
    pub n: DVec3,
}

/// A segment inside stone `gem`: the ray, what it carries, and where it leaves.
#[derive(Clone, Copy, Debug)]
pub struct InsideCase {
    pub gem: usize,
    pub ray: Ray,
    /// The facet the ray starts on (its last event's), as the renderer names it to `exit`.
    pub from: Option<usize>,
    pub state: Inside,
    pub n_out: DVec3,
}

/// Inputs for the kernels, gathered by following camera rays of the scene into its stones.
pub struct KernelCases {
    pub outside: Vec<OutsideCase>,
    pub inside: Vec<InsideCase>,
    /// One random number per case, for the branch choice.
    pub u: Vec<f64>,
}

impl KernelCases {
    /// Up to `n` cases of each kind; empty when no camera ray meets a stone.
    pub fn gather(scene: &Scene, n: usize) -> Self {
        let mut rng = Rng::new(scene.seed, 0x6b65_726e);
        let (mut outside, mut inside) = (Vec::with_capacity(n), Vec::with_capacity(n));
        let mut tries = 0;
        while (outside.len() < n || inside.len() < n) && tries < 200 * n.max(1) {
            tries += 1;
            let x = rng.next_f64() * scene.width as f64;
            let y = rng.next_f64() * scene.height as f64;
            let Some(mut ray) = scene.camera.ray(x, y) else {
                continue;
            };
            let hit = scene
                .gems
                .iter()
                .enumerate()
                .filter_map(|(g, gem)| gem.solid.enter(&ray, f64::INFINITY).map(|h| (g, h)))
                .min_by(|a, b| a.1.t.total_cmp(&b.1.t));
            let Some((g, h)) = hit else { continue };
            let gem = &scene.gems[g];
            if outside.len() < n {
                outside.push(OutsideCase {
                    gem: g,
                    ray,
                    n: h.normal,
                });
            }
            let importance = camera_importance(scene, ray.dir);
            let Some(it) = gem.material.from_outside(
                &scene.models,
                ray.dir,
                h.normal,
                rng.next_f64(),
                importance.as_ref(),
            ) else {
                continue;
            };
            let Some(mut state) = it.inside else { continue };
            ray = Ray::new(ray.at(h.t), it.dir);
            let mut from = h.facet;
            // A few internal bounces per camera ray, as paths make them.
            for _ in 0..4 {
                let Some(exit) = gem.solid.exit(&ray, from) else {
                    break;
                };
                if inside.len() < n {
                    inside.push(InsideCase {
                        gem: g,
                        ray,
                        from,
                        state,
                        n_out: exit.normal,
                    });
                }
                from = exit.facet;
                let Some(it) = gem.material.from_inside(
                    &scene.models,
                    state,
                    ray.dir,
                    exit.normal,
                    rng.next_f64(),
                ) else {
                    break;
                };
                let Some(next) = it.inside else { break };
                state = next;
                ray = Ray::new(ray.at(exit.t), it.dir);
            }
        }
        let u = (0..n).map(|_| rng.next_f64()).collect();
        Self { outside, inside, u }
    }

    pub fn is_empty(&self) -> bool {
        self.inside.is_empty()
    }

    /// One `exit` query per inside case (the intersection kernel).
    pub fn run_exit(&self, scene: &Scene) -> f64 {
        self.inside
            .iter()
            .map(|c| {
                scene.gems[c.gem]
                    .solid
                    .exit(black_box(&c.ray), c.from)
                    .map_or(0.0, |h| h.t)
            })
            .sum()
    }

    /// One `enter` query per outside case.
    pub fn run_enter(&self, scene: &Scene) -> f64 {
        self.outside
            .iter()
            .map(|c| {
                scene.gems[c.gem]
                    .solid
                    .enter(black_box(&c.ray), f64::INFINITY)
                    .map_or(0.0, |h| h.t)
            })
            .sum()
    }

    /// One `from_inside` event per inside case (the interface kernel).
    pub fn run_inside_events(&self, scene: &Scene) -> f64 {
        self.inside
            .iter()
            .zip(self.u.iter().cycle())
            .map(|(c, &u)| {
                scene.gems[c.gem]
                    .material
                    .from_inside(&scene.models, c.state, black_box(c.ray.dir), c.n_out, u)
                    .map_or(0.0, |it| it.weight)
            })
            .sum()
    }

    /// One `from_outside` event per outside case, with the camera's importance as the
    /// integrator passes it for the first event of a polarized path.
    pub fn run_outside_events(&self, scene: &Scene) -> f64 {
        self.outside
            .iter()
            .zip(self.u.iter().cycle())
            .map(|(c, &u)| {
                let importance = camera_importance(scene, c.ray.dir);
                scene.gems[c.gem]
                    .material
                    .from_outside(
                        &scene.models,
                        black_box(c.ray.dir),
                        c.n,
                        u,
                        importance.as_ref(),
                    )
                    .map_or(0.0, |it| it.weight)
            })
            .sum()
    }
}

/// The importance a polarized camera path carries to its first event: the camera measures
/// S0 in its own frame.
fn camera_importance(scene: &Scene, dir: DVec3) -> Option<Importance> {
    scene.models.polarized.then(|| Importance {
        stokes: [1.0, 0.0, 0.0, 0.0],
        frame_x: scene.camera.frame_x(dir),
    })
}

/// Kernel times (ns per call, one thread) and the derived bounds.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct KernelBound {
    pub exit_ns: f64,
    pub enter_ns: f64,
    pub inside_event_ns: f64,
    pub outside_event_ns: f64,
    pub threads: usize,
    /// threads / (t_exit + t_inside_event): every segment a segment inside a stone.
    pub crystal_segments_per_s: f64,
    /// segments / T for the render's own kernel counts (module doc); `None` before one.
    pub segments_per_s: Option<f64>,
}

impl KernelBound {
    /// The bound for the kernel counts of a render (module doc).
    pub fn with_counts(mut self, stats: &PathStats) -> Self {
        let kernel_ns = stats.stone_inner as f64 * (self.exit_ns + self.inside_event_ns)
            + stats.stone_entries as f64 * (self.enter_ns + self.outside_event_ns);
        self.segments_per_s = (kernel_ns > 0.0)
            .then(|| stats.segments as f64 * self.threads as f64 * 1e9 / kernel_ns);
        self
    }
}

/// Median time per call of `f` over `cases` calls, in ns, over rounds filling about
/// `seconds`: the median resists the other processes on a shared machine.
fn time_ns(cases: usize, seconds: f64, mut f: impl FnMut() -> f64) -> f64 {
    let mut sink = 0.0;
    let start = Instant::now();
    let mut rounds = Vec::new();
    while start.elapsed().as_secs_f64() < seconds || rounds.len() < 5 {
        let t = Instant::now();
        sink += f();
        rounds.push(t.elapsed().as_secs_f64() * 1e9 / cases.max(1) as f64);
    }
    black_box(sink);
    rounds.sort_by(f64::total_cmp);
    rounds[rounds.len() / 2]
}

/// Times the kernels on the current thread, about `seconds` each; `None` when no camera ray
/// meets a stone.
pub fn measure(scene: &Scene, threads: usize, seconds: f64) -> Option<KernelBound> {
    let cases = KernelCases::gather(scene, 2048);
    if cases.is_empty() {
        return None;
    }
    let (ni, no) = (cases.inside.len(), cases.outside.len());
    let exit_ns = time_ns(ni, seconds, || cases.run_exit(scene));
    let enter_ns = time_ns(no, seconds, || cases.run_enter(scene));
    let inside_event_ns = time_ns(ni, seconds, || cases.run_inside_events(scene));
    let outside_event_ns = time_ns(no, seconds, || cases.run_outside_events(scene));
    Some(KernelBound {
        exit_ns,
        enter_ns,
        inside_event_ns,
        outside_event_ns,
        threads,
        crystal_segments_per_s: threads as f64 * 1e9 / (exit_ns + inside_event_ns),
        segments_per_s: None,
    })
}

/// One 1-spp pass timed sample by sample on one thread, split into the samples whose path
/// met a stone (an `enter` hit followed by an interface event, from the camera ray or any
/// later one; a shadow ray the stone blocks does not count) and all the others. The samples
/// of the first class are the only ones a change of the stone's optics (indices,
/// absorption, optic axis) alters: so their time alone bounds from below what a first pass
/// after such a slider change could cost even if every other sample were reused.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct PassSplit {
    pub stone_samples: u64,
    pub other_samples: u64,
    /// Mean time per sample, the clock's own cost taken off.
    pub stone_ns_per_sample: f64,
    pub other_ns_per_sample: f64,
}

impl PassSplit {
    /// The stone samples' share of the pass's time.
    pub fn stone_share(&self) -> f64 {
        let stone = self.stone_samples as f64 * self.stone_ns_per_sample;
        stone / (stone + self.other_samples as f64 * self.other_ns_per_sample)
    }

    /// A pass of the stone samples alone on `threads` threads, in ms, if they divided
    /// perfectly.
    pub fn stone_only_pass_ms(&self, threads: usize) -> f64 {
        self.stone_samples as f64 * self.stone_ns_per_sample / threads.max(1) as f64 / 1e6
    }
}

/// Times sample 0 of every pixel (the first pass's samples) on the current thread.
pub fn split_pass(scene: &Scene) -> PassSplit {
    // What the clock reports for an empty interval, which every timed sample includes.
    let clock_ns = {
        let n = 10_000u32;
        let empty: u128 = (0..n)
            .map(|_| black_box(Instant::now()).elapsed().as_nanos())
            .sum();
        empty as f64 / f64::from(n)
    };
    let mut stats = PathStats::default();
    let (mut n, mut ns) = ([0u64; 2], [0u128; 2]);
    for y in 0..scene.height {
        for x in 0..scene.width {
            let before = stats.stone_entries;
            let t = Instant::now();
            black_box(sample_pixel(scene, x, y, 0, &mut stats, true));
            let dt = t.elapsed().as_nanos();
            let class = usize::from(stats.stone_entries == before);
            n[class] += 1;
            ns[class] += dt;
        }
    }
    let mean = |c: usize| (ns[c] as f64 / n[c].max(1) as f64 - clock_ns).max(0.0);
    PassSplit {
        stone_samples: n[0],
        other_samples: n[1],
        stone_ns_per_sample: mean(0),
        other_ns_per_sample: mean(1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene;

    fn scene(set: &[&str]) -> Scene {
        let mut overrides = vec![
            "render.width=40".to_string(),
            "render.height=40".to_string(),
        ];
        overrides.extend(set.iter().map(|s| s.to_string()));
        let desc = scene::parse(scene::DEFAULT_SCENE_TOML, "default", &overrides)
            .expect("valid overrides");
        Scene::build(&desc).expect("the default scene builds")
    }

    /// Every pixel's sample lands in one class; the default stone fills part of the frame
    /// (and floor paths bounce into it), a stone shrunk to 10 µm is met by no sample.
    #[test]
    fn the_split_counts_the_samples_that_meet_the_stone() {
        let s = split_pass(&scene(&[]));
        assert_eq!(s.stone_samples + s.other_samples, 1600);
        assert!(
            s.stone_samples > 200 && s.other_samples > 200,
            "{} stone, {} other",
            s.stone_samples,
            s.other_samples
        );
        assert!(s.stone_share() > 0.0 && s.stone_share() < 1.0);
        let tiny = split_pass(&scene(&["gem.0.size_mm=0.01"]));
        assert_eq!((tiny.stone_samples, tiny.other_samples), (0, 1600));
        assert_eq!(tiny.stone_only_pass_ms(2), 0.0);
    }
}
