//! Branches followed both ways where the one-branch rule chooses one (`integrator::stone_event`):
//! the camera's first facet (`render.split_reflection`) and the ways out of a stone
//! (`render.split_exits`). Over many seeds, a stone rendered with the split has the mean of the
//! one-branch rule within 4σ in every block and channel (S0 of each channel, S1 and S2 of
//! green), for the birefringent, pleochroic tourmaline with polarized transport (o or e chosen
//! beside the split branch) and for a dispersive diamond whose wavelengths part at its first
//! refraction; and the stone's noise is lower at the same sample count.

mod common;

use gemscope::render::progressive::render_film;
use gemscope::scene::description::Switch;
use gemscope::scene::{DEFAULT_SCENE_TOML, SceneDesc, parse};

const SIZE: u32 = 40;
const BLOCK: u32 = 8;
const SEEDS: u64 = 12;
const SPP: u32 = 16;

/// Per seed: the block sums of S0 (three channels) and of green's S1 and S2, and each pixel's
/// luminance.
struct Runs {
    blocks: Vec<Vec<[f64; 5]>>,
    luminance: Vec<Vec<f64>>,
}

/// Which branches are split: the first facet's, the ways out.
type Splits = (bool, Switch);

fn runs(desc: &SceneDesc, (first, exits): Splits) -> Runs {
    let pool = common::pool();
    let mut r = Runs {
        blocks: Vec::new(),
        luminance: Vec::new(),
    };
    for seed in 0..SEEDS {
        let scene = common::seeded_scene(desc, SIZE, seed, |d| {
            d.render.split_reflection = first;
            d.render.split_exits = exits;
        });
        let film = render_film(&scene, SPP, &pool);
        assert_eq!(film.stats.bad_samples, 0);
        let mean = film.mean();
        let per_side = SIZE / BLOCK;
        let mut blocks = vec![[0.0; 5]; (per_side * per_side) as usize];
        for (i, px) in mean.iter().enumerate() {
            let (x, y) = (i as u32 % SIZE, i as u32 / SIZE);
            let b = &mut blocks[(y / BLOCK * per_side + x / BLOCK) as usize];
            for (k, ch) in [0, 4, 8, 5, 6].into_iter().enumerate() {
                b[k] += f64::from(px[ch]);
            }
        }
        r.blocks.push(blocks);
        r.luminance.push(
            mean.iter()
                .map(|p| {
                    0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[4]) + 0.0722 * f64::from(p[8])
                })
                .collect(),
        );
    }
    r
}

/// Seed-to-seed variance of the pixels' luminance, summed over the image.
fn noise(r: &Runs) -> f64 {
    let n = r.luminance.len() as f64;
    (0..r.luminance[0].len())
        .map(|p| {
            let m = r.luminance.iter().map(|l| l[p]).sum::<f64>() / n;
            r.luminance.iter().map(|l| (l[p] - m).powi(2)).sum::<f64>() / (n - 1.0)
        })
        .sum()
}

/// Every block and channel of the two rules' means within 4σ; returns the noise of the
/// one-branch rule over that of the split.
fn agree(name: &str, desc: &SceneDesc, one: Splits, split: Splits) -> f64 {
    let (one, split) = (runs(desc, one), runs(desc, split));
    let worst = common::assert_blocks_agree(&one.blocks, &split.blocks, ["one branch", "split"]);
    let ratio = noise(&one) / noise(&split);
    eprintln!("{name}: worst block {worst:.2}σ; luminance variance ÷{ratio:.2}");
    ratio
}

/// The default tourmaline (birefringent, pleochroic, polarized), close up.
fn tourmaline() -> SceneDesc {
    parse(
        DEFAULT_SCENE_TOML,
        "tourmaline",
        &["camera.fov_deg=10.0".into()],
    )
    .expect("tourmaline")
}

/// A dispersive diamond in the studio, close up.
fn diamond() -> SceneDesc {
    common::diamond_in_studio(&["camera.fov_deg=10.0".into()])
}

/// The one-branch rule everywhere; the first facet split; both splits.
const NONE: Splits = (false, Switch::Off);
const FIRST: Splits = (true, Switch::Off);
const BOTH: Splits = (true, Switch::On);

#[test]
fn a_split_first_reflection_keeps_the_mean_of_a_birefringent_stone() {
    let ratio = agree("tourmaline", &tourmaline(), NONE, FIRST);
    assert!(ratio > 1.08, "noise ÷{ratio:.2}");
}

#[test]
fn a_split_first_reflection_keeps_the_mean_of_a_dispersive_stone() {
    let ratio = agree("diamond", &diamond(), NONE, FIRST);
    assert!(ratio > 1.12, "noise ÷{ratio:.2}");
}

#[test]
fn split_ways_out_keep_the_mean_of_a_birefringent_stone() {
    let ratio = agree("tourmaline", &tourmaline(), FIRST, BOTH);
    assert!(ratio > 1.0, "noise ÷{ratio:.2}");
}

#[test]
fn split_ways_out_keep_the_mean_of_a_dispersive_stone() {
    let ratio = agree("diamond", &diamond(), FIRST, BOTH);
    assert!(ratio > 1.3, "noise ÷{ratio:.2}");
}
