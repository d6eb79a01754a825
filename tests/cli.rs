//! The command line renders the default scene to PNG and EXR, and reports bad input clearly.

use std::process::Command;

fn gemscope() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gemscope"))
}

#[test]
fn renders_the_default_scene_to_png_and_exr() {
    let dir = tempfile::tempdir().expect("tmp");
    for ext in ["png", "exr"] {
        let out = dir.path().join(format!("d.{ext}"));
        let status = gemscope()
            .args([
                "render",
                "scenes/tourmaline.toml",
                "--width",
                "32",
                "--height",
                "32",
                "--spp",
                "4",
                "--quiet",
                "--out",
            ])
            .arg(&out)
            .status()
            .expect("run");
        assert!(status.success());
        match ext {
            "png" => {
                let img = image::open(&out).expect("decode png").to_rgb8();
                assert_eq!(img.dimensions(), (32, 32));
                // Not a black frame: the floor is lit.
                assert!(img.pixels().map(|p| p.0[1] as u32).sum::<u32>() > 32 * 32 * 40);
            }
            _ => {
                let img = exr::prelude::read_first_rgba_layer_from_file(
                    &out,
                    |res, _| vec![[0f32; 3]; res.width() * res.height()],
                    |buf, pos, (r, g, b, _a): (f32, f32, f32, f32)| {
                        buf[pos.y() * 32 + pos.x()] = [r, g, b]
                    },
                )
                .expect("decode exr");
                assert_eq!(
                    (img.layer_data.size.width(), img.layer_data.size.height()),
                    (32, 32)
                );
                assert!(
                    img.layer_data
                        .channel_data
                        .pixels
                        .iter()
                        .all(|p| p.iter().all(|c| c.is_finite() && *c >= 0.0))
                );
            }
        }
    }
}

#[test]
fn png_records_the_scene_and_renders_the_same_again() {
    let dir = tempfile::tempdir().expect("tmp");
    let a = dir.path().join("a.png");
    let run = |out: &std::path::Path, scene: &str| {
        gemscope()
            .args([
                "render",
                scene,
                "--width",
                "24",
                "--height",
                "24",
                "--spp",
                "2",
                "--quiet",
                "--set",
                "gem.0.material.n=1.7",
                "--out",
            ])
            .arg(out)
            .status()
            .expect("run")
    };
    assert!(run(&a, "scenes/tourmaline.toml").success());
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(&a).expect("open"),
    ));
    let reader = decoder.read_info().expect("png");
    let scene = reader
        .info()
        .utf8_text
        .iter()
        .find(|t| t.keyword == "gemscope:scene")
        .and_then(|t| t.get_text().ok())
        .expect("scene text chunk");
    assert!(
        scene.contains("n_o = 1.7") && scene.contains("n_e = 1.7"),
        "{scene}"
    );
    let again = dir.path().join("again.toml");
    std::fs::write(&again, scene).expect("write");
    let b = dir.path().join("b.png");
    assert!(run(&b, again.to_str().expect("utf8")).success());
    assert_eq!(
        image::open(&a).expect("a").to_rgb8(),
        image::open(&b).expect("b").to_rgb8()
    );
}

#[test]
fn a_malformed_scene_names_file_line_and_key_and_writes_nothing() {
    let dir = tempfile::tempdir().expect("tmp");
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[camera]\nposition_mm = [0.0, -50.0, 40.0]\n\n[[gem]]\nsize_mm = 10.0\n[gem.material]\nn = \"high\"\n").expect("write");
    let out = dir.path().join("x.png");
    let o = gemscope()
        .args(["render"])
        .arg(&bad)
        .arg("--out")
        .arg(&out)
        .output()
        .expect("run");
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.toml:7"), "{err}");
    assert!(err.contains("gem.0.material.n"), "{err}");
    assert!(!out.exists());
    let o = gemscope()
        .args(["render", "scenes/tourmaline.toml", "--out"])
        .arg(dir.path().join("x.tif"))
        .args(["--width", "4", "--height", "4", "--spp", "1", "--quiet"])
        .output()
        .expect("run");
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("unsupported output format"));
}

#[test]
fn bench_prints_machine_readable_figures() {
    let o = gemscope()
        .args([
            "bench",
            "scenes/tourmaline.toml",
            "--width",
            "32",
            "--height",
            "32",
            "--spp",
            "2",
            "--json",
        ])
        .output()
        .expect("run");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
    assert!(v["paths_per_s"].as_f64().expect("paths_per_s") > 0.0);
    assert!(
        v["segments_per_s"].as_f64().expect("segments") >= v["paths_per_s"].as_f64().expect("p")
    );
    assert_eq!(v["width"], 32);
}

#[test]
fn renders_a_gemcad_design() {
    let dir = tempfile::tempdir().expect("tmp");
    let out = dir.path().join("asc.png");
    let o = gemscope()
        .args([
            "render",
            "assets/designs/round-brilliant-96.asc",
            "--width",
            "24",
            "--height",
            "24",
            "--spp",
            "2",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .output()
        .expect("run");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        image::open(&out).expect("png").to_rgb8().dimensions(),
        (24, 24)
    );
    // An open design is refused with the reason.
    let bad = dir.path().join("open.asc");
    std::fs::write(&bad, "g 96 0\na 45 1 0 24 48 72\na 0 0.5 0\n").expect("write");
    let o = gemscope()
        .args(["render"])
        .arg(&bad)
        .args(["--out"])
        .arg(dir.path().join("x.png"))
        .output()
        .expect("run");
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("not a closed stone"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn png16_writes_sixteen_bits_per_channel_with_the_same_picture() {
    let dir = tempfile::tempdir().expect("tmp");
    let render = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let status = gemscope()
            .args([
                "render",
                "scenes/tourmaline.toml",
                "--width",
                "24",
                "--height",
                "24",
            ])
            .args(["--spp", "2", "--quiet"])
            .args(extra)
            .arg("--out")
            .arg(&out)
            .status()
            .expect("run");
        assert!(status.success());
        image::open(&out).expect("decode png")
    };
    let eight = render("a.png", &[]);
    let sixteen = render("b.png", &["--png16"]);
    assert_eq!(eight.color(), image::ColorType::Rgb8);
    assert_eq!(sixteen.color(), image::ColorType::Rgb16);
    // Same pixels (same seed and samples), only finer levels.
    let (a, b) = (eight.to_rgb8(), sixteen.to_rgb16());
    for (p, q) in a.pixels().zip(b.pixels()) {
        for k in 0..3 {
            assert!((f64::from(q.0[k]) / 257.0 - f64::from(p.0[k])).abs() <= 1.0);
        }
    }
}

#[test]
fn sequence_writes_numbered_frames_and_renders_instruments() {
    let dir = tempfile::tempdir().expect("tmp");
    let out = dir.path().join("frames");
    let status = gemscope()
        .args([
            "sequence", "default", "--width", "12", "--height", "12", "--frames", "3", "--spp",
            "1", "--rock", "--out",
        ])
        .arg(&out)
        .status()
        .expect("run");
    assert!(status.success());
    for k in 0..3 {
        let img = image::open(out.join(format!("frame_{k:04}.png"))).expect("frame");
        assert_eq!(img.width(), 12);
    }
    // A polariscope from the scene file: the crossed analyzer is applied to the saved image,
    // so the background (the light table) is black.
    let scene = dir.path().join("p.toml");
    let text = format!(
        "{}\n[instrument]\nkind = \"polariscope\"\n",
        std::fs::read_to_string("scenes/tourmaline.toml").expect("scene")
    );
    std::fs::write(&scene, text).expect("write");
    let png = dir.path().join("p.png");
    let status = gemscope()
        .args([
            "render", "--width", "16", "--height", "16", "--spp", "1", "--quiet",
        ])
        .arg(&scene)
        .arg("--out")
        .arg(&png)
        .status()
        .expect("run");
    assert!(status.success());
    let img = image::open(&png).expect("png").to_rgb8();
    assert_eq!(img.get_pixel(0, 0).0, [0, 0, 0]);
}

#[test]
fn compare_reports_the_error_of_one_render_against_another() {
    let dir = tempfile::tempdir().expect("tmp");
    let render = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let o = gemscope()
            .args(["render", "default", "--spp", "2", "--width", "24"])
            .args(["--height", "16", "--quiet"])
            .args(extra)
            .arg("--out")
            .arg(&out)
            .output()
            .expect("run");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        out
    };
    let a = render("a.exr", &[]);
    let b = render("b.exr", &["--set", "render.seed=7"]);
    let compare = |x: &std::path::Path, y: &std::path::Path, extra: &[&str]| {
        gemscope()
            .arg("compare")
            .arg(x)
            .arg(y)
            .args(extra)
            .output()
            .expect("run")
    };
    let json = |o: std::process::Output| -> serde_json::Value {
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).expect("json")
    };
    // An image against itself: every error exactly 0.
    let v = json(compare(&a, &a, &["--json"]));
    assert_eq!(v["rms_delta_e"], 0.0);
    assert_eq!(v["rel_rmse"], 0.0);
    assert_eq!(v["mean_delta_e"], 0.0);
    assert_eq!(v["stokes_rmse"], serde_json::json!([0.0, 0.0, 0.0]));
    assert_eq!(
        (v["width"].as_u64(), v["height"].as_u64()),
        (Some(24), Some(16))
    );
    // Another seed: noise differs.
    let map = dir.path().join("m.png");
    let mut args = vec!["--json", "--map"];
    args.push(map.to_str().expect("utf8"));
    let v = json(compare(&a, &b, &args));
    assert!(v["rms_delta_e"].as_f64().expect("rms") > 0.0, "{v}");
    assert!(v["rel_rmse"].as_f64().expect("rel") > 0.0, "{v}");
    assert_eq!(v["stokes_rmse"].as_array().map(Vec::len), Some(3));
    let img = image::open(&map).expect("map");
    assert_eq!((img.width(), img.height()), (24, 16));
    assert_eq!(img.color(), image::ColorType::Rgb8);
    // The human report: one line per metric.
    let o = compare(&a, &b, &[]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    for want in [
        "RMS S-CIELAB ΔE2000",
        "mean ΔE2000",
        "relative RMSE",
        "Stokes RMSE",
    ] {
        assert!(text.contains(want), "{text}");
    }
    // PNG against PNG (no Stokes data), and against itself.
    let pa = render("a.png", &[]);
    let pb = render("b.png", &["--set", "render.seed=7"]);
    let v = json(compare(&pa, &pb, &["--json"]));
    assert!(v["rms_delta_e"].as_f64().expect("rms") > 0.0, "{v}");
    assert!(v["stokes_rmse"].is_null(), "{v}");
    let v = json(compare(&pa, &pa, &["--json"]));
    assert_eq!(
        (v["rms_delta_e"].as_f64(), v["rel_rmse"].as_f64()),
        (Some(0.0), Some(0.0))
    );
    // Failures name the file.
    let small = {
        let out = dir.path().join("small.exr");
        let o = gemscope()
            .args(["render", "default", "--spp", "1", "--width", "12"])
            .args(["--height", "8", "--quiet", "--out"])
            .arg(&out)
            .output()
            .expect("run");
        assert!(o.status.success());
        out
    };
    let err = |o: std::process::Output| {
        assert!(!o.status.success());
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let e = err(compare(&small, &a, &[]));
    assert!(
        e.contains("small.exr") && e.contains("12×8") && e.contains("24×16"),
        "{e}"
    );
    let e = err(compare(&dir.path().join("missing.exr"), &a, &[]));
    assert!(e.contains("missing.exr"), "{e}");
    let e = err(compare(&a, &dir.path().join("ref.tif"), &[]));
    assert!(e.contains("ref.tif") && e.contains("unsupported"), "{e}");
    let e = err(compare(&a, &b, &["--map", "m.jpg"]));
    assert!(e.contains("m.jpg"), "{e}");
}

/// `compare --regions SCENE` says where the error is: the regions' shares of the mean square
/// add up to the whole; a scene that cannot be read is named.
#[test]
fn compare_splits_the_error_over_the_regions_of_a_scene() {
    let dir = tempfile::tempdir().expect("tmp");
    let render = |name: &str, seed: &str| {
        let out = dir.path().join(name);
        let o = gemscope()
            .args(["render", "default", "--spp", "2", "--width", "24"])
            .args(["--height", "16", "--quiet", "--seed", seed, "--out"])
            .arg(&out)
            .output()
            .expect("run");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        out
    };
    let (a, b) = (render("a.exr", "1"), render("b.exr", "2"));
    let compare = |extra: &[&str]| {
        gemscope()
            .arg("compare")
            .arg(&a)
            .arg(&b)
            .args(extra)
            .output()
            .expect("run")
    };
    let o = compare(&["--json", "--regions", "default"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
    let regions = v["regions"].as_array().expect("regions");
    let share: f64 = regions
        .iter()
        .map(|r| r["share"].as_f64().expect("share"))
        .sum();
    assert!((share - 1.0).abs() < 1e-9, "{v}");
    assert_eq!(regions[0]["region"], "stone", "{v}");
    let o = compare(&["--regions", "default"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("region Stone"));
    let o = compare(&["--regions", "missing.toml"]);
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("missing.toml"), "{e}");
}

/// `render` and `bench` say what model `auto` resolved to, and why, as the viewer does.
#[test]
fn render_and_bench_print_the_resolved_model() {
    let dir = tempfile::tempdir().expect("tmp");
    let o = gemscope()
        .args([
            "render", "default", "--width", "8", "--height", "8", "--spp", "1", "--out",
        ])
        .arg(dir.path().join("m.png"))
        .output()
        .expect("run");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.success() && err.contains("model: polarization: on"),
        "{err}"
    );
    let o = gemscope()
        .args([
            "bench", "default", "--width", "8", "--height", "8", "--spp", "1", "--json",
        ])
        .output()
        .expect("run");
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
    let model = json["model"].as_array().expect("model list");
    assert!(model.iter().any(|m| {
        m.as_str()
            .is_some_and(|s| s.starts_with("crystal: full o/e"))
    }));
}

/// `design` writes what a cutter can index: whole teeth of the 96 gear and angles to 0.01°;
/// the design still closes a stone, and says how far the rounding moved its facets.
#[test]
fn a_written_design_is_cuttable() {
    let dir = tempfile::tempdir().expect("tmp");
    for scene in ["scenes/tourmaline.toml", "scenes/sapphire-oval.toml"] {
        let out = dir.path().join("d.asc");
        let o = gemscope()
            .args(["design", scene, "-o"])
            .arg(&out)
            .output()
            .expect("run");
        let said = String::from_utf8_lossy(&o.stdout);
        assert!(
            o.status.success(),
            "{said}{}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(said.contains("angles rounded to 0.01°"), "{said}");
        let text = std::fs::read_to_string(&out).expect("design");
        for line in text.lines().filter(|l| l.starts_with("a ")) {
            let mut words = line.split_whitespace().skip(1);
            let angle: f64 = words.next().expect("angle").parse().expect("angle");
            assert!(
                ((angle * 100.0).round() - angle * 100.0).abs() < 1e-9,
                "{scene}: {line}"
            );
            let _distance = words.next();
            for w in words.take_while(|w| *w != "n" && *w != "G") {
                let index: f64 = w.parse().expect("index");
                assert!(
                    index.fract() == 0.0 && (0.0..96.0).contains(&index),
                    "{scene}: index {w} in {line}"
                );
            }
        }
        let design = gemscope::geometry::gemcad::parse(&text).expect("parses");
        assert!(
            design.solid().is_ok(),
            "{scene}: the cuttable design closes"
        );
    }
}

/// A mistyped command gets a suggestion instead of "cannot read the file"; `-o` is `--out`;
/// `design --help` lists only what `design` uses.
#[test]
fn commands_suggest_and_list_only_their_own_options() {
    let o = gemscope().arg("rendr").output().expect("run");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("did you mean `gemscope render`"),
        "{err}"
    );
    let o = gemscope().args(["design", "--help"]).output().expect("run");
    let help = String::from_utf8_lossy(&o.stdout);
    assert!(help.contains("-o, --out"), "{help}");
    for unused in ["--width", "--seed", "--threads"] {
        assert!(
            !help.contains(unused),
            "design --help offers {unused}:\n{help}"
        );
    }
    let o = gemscope().arg("--help").output().expect("run");
    assert!(String::from_utf8_lossy(&o.stdout).contains("Examples:"));
}

/// gemscope opens its own images: a PNG's text chunk and an EXR's header attribute carry the
/// scene, which renders the same pixels again; an image from another program is refused with
/// what it lacks.
#[test]
fn its_own_png_and_exr_open_as_their_scene() {
    let dir = tempfile::tempdir().expect("tmp");
    let render = |scene: &std::path::Path, out: &std::path::Path, extra: &[&str]| {
        let o = gemscope()
            .arg("render")
            .arg(scene)
            .args(["--width", "24", "--height", "24", "--spp", "2", "--quiet"])
            .args(extra)
            .arg("-o")
            .arg(out)
            .output()
            .expect("run");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    let tourmaline = std::path::Path::new("scenes/tourmaline.toml");
    let n = ["--set", "gem.0.material.n=1.7"];
    let (a_png, a_exr) = (dir.path().join("a.png"), dir.path().join("a.exr"));
    render(tourmaline, &a_png, &n);
    render(tourmaline, &a_exr, &n);
    let (from_png, from_exr) = (dir.path().join("b.png"), dir.path().join("c.png"));
    render(&a_png, &from_png, &[]);
    render(&a_exr, &from_exr, &[]);
    let pixels = |p: &std::path::Path| image::open(p).expect("png").to_rgb8();
    assert_eq!(pixels(&a_png), pixels(&from_png));
    assert_eq!(pixels(&a_png), pixels(&from_exr));
    let foreign = dir.path().join("foreign.png");
    image::RgbImage::new(2, 2).save(&foreign).expect("save");
    let o = gemscope()
        .args(["render"])
        .arg(&foreign)
        .args(["-o"])
        .arg(dir.path().join("x.png"))
        .output()
        .expect("run");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("carries no gemscope scene"),
        "{err}"
    );
}

/// Two shards of a sequence write the frames of one run, pixel for pixel (docs/batch.md).
#[test]
fn two_shards_of_a_sequence_equal_one_run() {
    let dir = tempfile::tempdir().expect("tmp");
    let run = |out: &std::path::Path, shard: Option<&str>| {
        let mut c = gemscope();
        c.args(["sequence", "default", "--frames", "5", "--spp", "2"])
            .args(["--width", "12", "--height", "12", "-o"])
            .arg(out);
        if let Some(s) = shard {
            c.args(["--shard", s]);
        }
        let o = c.output().expect("run");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    let (whole, sharded) = (dir.path().join("whole"), dir.path().join("sharded"));
    run(&whole, None);
    run(&sharded, Some("1/2"));
    let first: Vec<_> = std::fs::read_dir(&sharded).expect("dir").collect();
    assert_eq!(first.len(), 2, "shard 1/2 of 5 frames is frames 0 and 1");
    run(&sharded, Some("2/2"));
    for k in 0..5 {
        let name = format!("frame_{k:04}.png");
        let a = image::open(whole.join(&name)).expect("whole").to_rgb8();
        let b = image::open(sharded.join(&name)).expect("shard").to_rgb8();
        assert_eq!(a, b, "{name}");
    }
    let o = gemscope()
        .args([
            "sequence", "default", "--frames", "3", "--shard", "4/4", "-o",
        ])
        .arg(dir.path().join("x"))
        .output()
        .expect("run");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("shard 4/4"), "{err}");
}
