//! The display transform on a rendered image: the default tourmaline two stops over, where
//! the clip flattens the hue of bright facets (two channels over 1 become equal). `compress`
//! leaves every pixel below its knee as the clip shows it, gives the ones above the
//! shoulder's luminance with their channels in their own order, and is recorded in the PNG's
//! scene.

use std::process::Command;

use gemscope::render::output::{Display, colour, to_srgb8};
use gemscope::render::progressive::render_film;
use gemscope::render::tone::{KNEE, shoulder};
use gemscope::scene::description::Tone;
use gemscope::scene::{Scene, default_desc};
use gemscope::spectrum::colour::luminance;

#[test]
fn compress_keeps_what_is_below_the_knee_and_the_hue_of_highlights() {
    let mut d = default_desc();
    d.render.width = 64;
    d.render.height = 64;
    d.render.exposure_ev = 2.0;
    let scene = Scene::build(&d).expect("scene");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("pool");
    let film = render_film(&scene, 8, &pool);
    let linear = colour(&film.mean(), None);
    let shown = |tone| {
        Display {
            exposure_ev: 2.0,
            tone,
        }
        .map(&linear)
    };
    let (clip, comp) = (shown(Tone::Clip), shown(Tone::Compress));
    let (clip8, comp8) = (to_srgb8(&clip, 0.0), to_srgb8(&comp, 0.0));
    let (mut below, mut above, mut hue_changed_by_clip) = (0, 0, 0);
    for (i, v) in linear.iter().enumerate() {
        let v = v.map(|c| 4.0 * c.max(0.0));
        let y = luminance(v.map(f64::from)) as f32;
        if y <= KNEE && v.iter().all(|c| *c <= 1.0) {
            below += 1;
            assert_eq!(
                clip8[3 * i..3 * i + 3],
                comp8[3 * i..3 * i + 3],
                "pixel {i}"
            );
            continue;
        }
        let yc = luminance(comp[i].map(f64::from)) as f32;
        assert!(
            (yc - shoulder(y)).abs() < 1e-4 * y.max(1.0),
            "pixel {i}: {yc} ≠ f({y})"
        );
        // The hue stays: the channels keep their order (the mix toward grey keeps it too).
        let order = |c: [f32; 3]| {
            let mut k = [0, 1, 2];
            k.sort_by(|&i, &j| c[i].total_cmp(&c[j]));
            k
        };
        let distinct = |c: [f32; 3]| {
            (c[0] - c[1])
                .abs()
                .min((c[1] - c[2]).abs())
                .min((c[0] - c[2]).abs())
                > 1e-3 * y
        };
        if distinct(v) {
            above += 1;
            assert_eq!(
                order(comp[i]),
                order(v),
                "pixel {i}: {:?} from {v:?}",
                comp[i]
            );
            // The clip keeps the order only loosely: channels over 1 become equal.
            hue_changed_by_clip += usize::from(v.iter().filter(|c| **c > 1.0).count() >= 2);
        }
    }
    assert!(below > 500, "{below} pixels below the knee");
    assert!(above > 100, "{above} pixels above the knee");
    assert!(
        hue_changed_by_clip > 20,
        "{hue_changed_by_clip} pixels whose hue the clip flattens"
    );
}

#[test]
fn the_png_records_its_display_transform() {
    let dir = tempfile::tempdir().expect("tmp");
    let out = dir.path().join("compressed.png");
    let run = Command::new(env!("CARGO_BIN_EXE_gemscope"))
        .args([
            "render", "default", "--width", "24", "--height", "24", "--spp", "1",
        ])
        .args(["--set", "render.tone=\"compress\"", "--quiet", "--out"])
        .arg(&out)
        .output()
        .expect("run");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let scene = gemscope::scene::embedded::read_embedded_scene(&out).expect("scene");
    assert!(scene.contains("tone = \"compress\""), "{scene}");
}
