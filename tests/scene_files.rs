//! Scene files: every shipped scene loads and renders; malformed ones give located errors.

use gemscope::render::render_film;
use gemscope::scene::{Scene, SceneError, default_desc, load_file, parse};

fn err(source: &str) -> SceneError {
    parse(source, "t.toml", &[]).expect_err("must be refused")
}

const CAMERA: &str = "[camera]\nposition_mm = [0.0, -50.0, 40.0]\n";

#[test]
fn every_shipped_scene_loads_and_renders_without_nan() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("pool");
    let mut count = 0;
    for entry in std::fs::read_dir("scenes").expect("scenes/") {
        let path = entry.expect("entry").path();
        if path.extension().is_some_and(|e| e == "toml") {
            let desc = load_file(&path, &["render.width=8".into(), "render.height=8".into()])
                .unwrap_or_else(|e| panic!("{e}"));
            let scene = Scene::build(&desc).expect("build");
            let film = render_film(&scene, 1, &pool);
            assert_eq!(film.stats.bad_samples, 0, "{}", path.display());
            count += 1;
        }
    }
    assert!(count >= 10, "{count} scenes");
    // The compiled-in default is the same file.
    assert_eq!(
        default_desc(),
        load_file("scenes/tourmaline.toml".as_ref(), &[]).expect("load")
    );
}

#[test]
fn unknown_key_is_named_with_its_line() {
    let e = err(&format!(
        "{CAMERA}[[gem]]\n[gem.material]\nn = 1.6\nalfa = 2.0\n"
    ));
    assert_eq!(e.line, Some(6), "{e}");
    assert!(e.message.contains("alfa"), "{e}");
    assert!(e.to_string().starts_with("t.toml:6"), "{e}");
}

#[test]
fn wrong_type_names_the_key() {
    let e = err(&format!("{CAMERA}[[gem]]\n[gem.material]\nn = \"high\"\n"));
    assert_eq!(e.line, Some(5), "{e}");
    assert_eq!(e.key.as_deref(), Some("gem.0.material.n"), "{e}");
}

#[test]
fn out_of_range_value_names_key_and_line() {
    let e = err(&format!(
        "{CAMERA}[[gem]]\nsize_mm = 5.0\n[gem.material]\nn = 0.5\n"
    ));
    assert_eq!(e.key.as_deref(), Some("gem.0.material.n"), "{e}");
    assert_eq!(e.line, Some(6), "{e}");
    let e = err(&format!("{CAMERA}[[gem]]\n[[gem]]\nsize_mm = -1.0\n"));
    assert_eq!(e.key.as_deref(), Some("gem.1.size_mm"), "{e}");
    assert_eq!(e.line, Some(5), "{e}");
    let e = err("[camera]\nposition_mm = [0.0, 0.0, 0.0]\n");
    assert_eq!(e.key.as_deref(), Some("camera.look_at_mm"), "{e}");
}

#[test]
fn syntax_errors_and_missing_sections_are_located() {
    let e = err("[camera\nposition_mm = [0.0, 0.0, 1.0]\n");
    assert_eq!(e.line, Some(1), "{e}");
    let e = err("[render]\nwidth = 10\n");
    assert!(e.message.contains("camera"), "{e}");
    let e = err(&format!(
        "{CAMERA}[[gem]]\n[gem.cut]\nstyle = \"pear-shaped-blob\"\n"
    ));
    assert!(e.message.contains("pear-shaped-blob"), "{e}");
    assert!(e.line.is_some(), "{e}");
    let e = err(&format!(
        "{CAMERA}[[gem]]\n[gem.cut]\nstyle = \"emerald\"\ntable = 3.0\n"
    ));
    assert_eq!(e.key.as_deref(), Some("gem.0.cut"), "{e}");
    assert!(e.message.contains("table"), "{e}");
    assert!(
        load_file("no/such/file.toml".as_ref(), &[])
            .expect_err("missing")
            .message
            .contains("cannot read")
    );
}

#[test]
fn overrides_set_keys_and_report_bad_paths() {
    let src = gemscope::scene::DEFAULT_SCENE_TOML;
    let d = parse(
        src,
        "d",
        &["gem.0.material.n=1.9".into(), "render.width=20".into()],
    )
    .expect("ok");
    assert_eq!((d.gems[0].material.n_o, d.gems[0].material.n_e), (1.9, 1.9));
    assert_eq!(d.render.width, 20);
    let e = parse(src, "d", &["gem.5.material.n=1.9".into()]).expect_err("index");
    assert!(e.message.contains("no index 5"), "{e}");
    let e = parse(src, "d", &["render.width".into()]).expect_err("no =");
    assert!(e.message.contains("key=value"), "{e}");
    let e = parse(src, "d", &["gem.0.material.n=abc".into()]).expect_err("type");
    assert!(e.message.contains("invalid type"), "{e}");
}

/// Every design and mesh we ship opens as a scene (as the viewer and `render` open them) and
/// renders without a NaN.
#[test]
fn every_shipped_design_and_mesh_opens_and_renders() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("pool");
    let mut count = 0;
    for dir in ["assets/designs", "assets/meshes"] {
        for entry in std::fs::read_dir(dir).expect(dir) {
            let path = entry.expect("entry").path();
            let desc = gemscope::scene::load_desc(
                &path,
                &["render.width=8".into(), "render.height=8".into()],
            )
            .unwrap_or_else(|e| panic!("{}: {e:#}", path.display()));
            let scene = Scene::build(&desc).expect("build");
            let film = render_film(&scene, 1, &pool);
            assert_eq!(film.stats.bad_samples, 0, "{}", path.display());
            count += 1;
        }
    }
    assert!(count >= 7, "{count} files");
}

/// Every shipped scene is compiled in, so `scenes/NAME.toml` opens where no such file is
/// (after `cargo install`); a file on disk wins.
#[test]
fn the_shipped_scenes_are_compiled_in() {
    use gemscope::scene::shipped::{SCENES, builtin};
    let mut on_disk: Vec<String> = std::fs::read_dir("scenes")
        .expect("scenes")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    on_disk.sort();
    let compiled: Vec<String> = SCENES.iter().map(|(n, _)| n.to_string()).collect();
    assert_eq!(compiled, on_disk);
    for (name, text) in SCENES {
        let file = std::fs::read_to_string(format!("scenes/{name}")).expect("read");
        assert_eq!(*text, file, "{name}");
    }
    let elsewhere = std::path::Path::new("/nowhere/scenes/diamond.toml");
    assert!(builtin(elsewhere).is_some());
    let d = gemscope::scene::load_desc(elsewhere, &[]).expect("built-in diamond");
    assert!((d.gems[0].material.n_o - 2.41726).abs() < 1e-9);
    assert!(
        builtin(std::path::Path::new("scenes/diamond.toml")).is_none(),
        "the file wins"
    );
    assert!(builtin(std::path::Path::new("/nowhere/other/diamond.toml")).is_none());
}
