//! Shared by the tests that render a scene and measure the film.
#![allow(dead_code)]

use gemscope::render::{denoise, render_film};
use gemscope::scene::{Scene, parse};

/// Parses and builds a scene (panicking with the located error), renders `spp` samples per
/// pixel on two threads, and checks that no sample was NaN.
pub fn render(toml: &str, spp: u32) -> (Scene, Vec<[f32; 12]>) {
    render_view(toml, spp, false)
}

/// [`render`], and with `denoised` the denoised view the viewer shows after as many samples
/// (`render::denoise`) instead of the raw mean.
pub fn render_view(toml: &str, spp: u32, denoised: bool) -> (Scene, Vec<[f32; 12]>) {
    let desc = parse(toml, "test.toml", &[]).unwrap_or_else(|e| panic!("{e}"));
    let scene = Scene::build(&desc).expect("build");
    let pool = pool();
    let film = render_film(&scene, spp, &pool);
    assert_eq!(film.stats.bad_samples, 0, "NaN samples");
    let mean = film.mean();
    if denoised {
        let view = pool.install(|| denoise::Denoiser::default().view(&scene, &film, &mean));
        return (scene, view);
    }
    (scene, mean)
}

/// The default studio with a clear dispersive diamond cut as the tourmaline is (its fire on
/// the paper), and `extra` overrides.
pub fn diamond_in_studio(extra: &[String]) -> gemscope::scene::SceneDesc {
    let mut over: Vec<String> = [
        "gem.0.material.n_o=2.41726",
        "gem.0.material.n_e=2.41726",
        "gem.0.material.alpha_o_per_mm=[0.0, 0.0, 0.0]",
        "gem.0.material.alpha_e_per_mm=[0.0, 0.0, 0.0]",
        "gem.0.material.dispersion=\"diamond\"",
    ]
    .map(String::from)
    .to_vec();
    over.extend_from_slice(extra);
    parse(gemscope::scene::DEFAULT_SCENE_TOML, "diamond", &over).expect("diamond")
}

/// The two render threads every test film is rendered on.
pub fn pool() -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("pool")
}

/// Per `block`×`block` block of a `size`×`size` film and linear-sRGB channel, S0 summed over
/// the block's pixels: the unit the seed-to-seed agreement tests compare.
pub fn block_sums(image: &[[f32; 12]], size: u32, block: u32) -> Vec<[f64; 3]> {
    let per_side = size / block;
    let mut out = vec![[0.0; 3]; (per_side * per_side) as usize];
    for (i, px) in image.iter().enumerate() {
        let (x, y) = (i as u32 % size, i as u32 / size);
        let b = &mut out[(y / block * per_side + x / block) as usize];
        for c in 0..3 {
            b[c] += f64::from(px[c * 4]);
        }
    }
    out
}

/// `desc` as the seed-agreement tests render it: `size`×`size`, uniform sampling, caustics
/// from the camera paths alone, sampling seed `seed`, and then `set`, the change under test.
pub fn seeded_scene(
    desc: &gemscope::scene::SceneDesc,
    size: u32,
    seed: u64,
    set: impl FnOnce(&mut gemscope::scene::SceneDesc),
) -> Scene {
    let mut d = desc.clone();
    d.render.width = size;
    d.render.height = size;
    d.render.sampling = gemscope::scene::description::Sampling::Uniform;
    d.render.caustics = gemscope::scene::description::Caustics::Path;
    d.render.seed = seed;
    set(&mut d);
    Scene::build(&d).expect("scene")
}

/// Over seeds (`a[seed][block][channel]`, the same for `b`), every block and channel of two
/// estimators' means within 4σ of each other; `name` labels the two in a failure. Returns the
/// largest |z|.
pub fn assert_blocks_agree<const N: usize>(
    a: &[Vec<[f64; N]>],
    b: &[Vec<[f64; N]>],
    name: [&str; 2],
) -> f64 {
    let mut worst = 0.0f64;
    for block in 0..a[0].len() {
        for c in 0..N {
            let seeds = |r: &[Vec<[f64; N]>]| r.iter().map(|s| s[block][c]).collect::<Vec<_>>();
            let (ma, sa) = mean_and_sigma(&seeds(a));
            let (mb, sb) = mean_and_sigma(&seeds(b));
            let z = (ma - mb) / (sa * sa + sb * sb).sqrt().max(1e-9 * ma.abs().max(1e-9));
            worst = worst.max(z.abs());
            assert!(
                z.abs() < 4.0,
                "block {block} channel {c}: {} {ma:.4} ± {sa:.4}, {} {mb:.4} ± {sb:.4} ({z:.1}σ)",
                name[0],
                name[1]
            );
        }
    }
    worst
}

/// Mean and standard error of the mean of independent values (pixels).
pub fn mean_and_sigma(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

/// A white furnace: a stone (`cut`: the lines of its `[gem.cut]` table) of `material` in a
/// uniform white environment, 32×32, deep bounce limit, no head shadow.
pub fn furnace_toml(cut: &str, material: &str, polarization: &str) -> String {
    format!(
        r#"
[render]
width = 32
height = 32
max_depth = 1000
polarization = "{polarization}"
[camera]
position_mm = [0.0, -30.0, 20.0]
look_at_mm = [0.0, 0.0, 0.0]
fov_deg = 25.0
[[gem]]
size_mm = 10.0
rotation_deg = [10.0, 20.0, 30.0]
[gem.cut]
{cut}
[gem.material]
{material}
[lighting.dome]
model = "iso"
zenith = [1.0, 1.0, 1.0]
ground = [1.0, 1.0, 1.0]
head_shadow_deg = 0.0
"#
    )
}

/// One value per pixel (the mean of its three channels, which in a grey furnace follow the
/// same paths and are not independent samples), with its mean and standard error.
pub fn pixel_means(stokes: &[[f32; 12]]) -> (Vec<f64>, f64, f64) {
    let v: Vec<f64> = stokes
        .iter()
        .map(|p| (f64::from(p[0]) + f64::from(p[4]) + f64::from(p[8])) / 3.0)
        .collect();
    let (mean, sigma) = mean_and_sigma(&v);
    (v, mean, sigma)
}

/// A UV sphere of `rings` × `segments` quads (two triangles each, fans at the poles) as OBJ.
pub fn sphere_obj(rings: usize, segments: usize) -> String {
    let mut s = String::from("v 0 0 1\n");
    for r in 1..rings {
        let t = std::f64::consts::PI * r as f64 / rings as f64;
        for k in 0..segments {
            let p = std::f64::consts::TAU * k as f64 / segments as f64;
            s += &format!(
                "v {} {} {}\n",
                t.sin() * p.cos(),
                t.sin() * p.sin(),
                t.cos()
            );
        }
    }
    s += "v 0 0 -1\n";
    let ring = |r: usize, k: usize| 2 + (r - 1) * segments + k % segments;
    let bottom = 2 + (rings - 1) * segments;
    for k in 0..segments {
        s += &format!("f 1 {} {}\n", ring(1, k), ring(1, k + 1));
        s += &format!(
            "f {bottom} {} {}\n",
            ring(rings - 1, k + 1),
            ring(rings - 1, k)
        );
        for r in 1..rings - 1 {
            let (a, b) = (ring(r, k), ring(r, k + 1));
            let (c, d) = (ring(r + 1, k + 1), ring(r + 1, k));
            s += &format!("f {a} {d} {c}\nf {a} {c} {b}\n");
        }
    }
    s
}
