//! `gemscope mesh` writes the first stone, as rendered, as a closed OBJ that gemscope itself
//! reads back (`style = "mesh"`) as the same solid.

use std::path::Path;
use std::process::Command;

mod common;
use common::sphere_obj;

fn gemscope() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gemscope"))
}

/// Runs `gemscope mesh scene --out obj` and returns (facets, volume) from what it prints.
fn export(scene: &Path, obj: &Path) -> (usize, f64) {
    let out = gemscope()
        .arg("mesh")
        .arg(scene)
        .arg("--out")
        .arg(obj)
        .output()
        .expect("run");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let number_before = |word: &str| -> f64 {
        let i = stdout.find(word).expect(word);
        stdout[..i]
            .split_whitespace()
            .last()
            .expect("number")
            .trim_start_matches('(')
            .parse()
            .expect("parse")
    };
    let after_volume = stdout.split("volume ").nth(1).expect("volume");
    let volume: f64 = after_volume
        .split_whitespace()
        .next()
        .expect("v")
        .parse()
        .expect("parse");
    (number_before(" facets") as usize, volume)
}

fn vertices(obj: &Path) -> Vec<[f64; 3]> {
    std::fs::read_to_string(obj)
        .expect("read")
        .lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(|l| {
            let v: Vec<f64> = l
                .split_whitespace()
                .map(|s| s.parse().expect("coordinate"))
                .collect();
            [v[0], v[1], v[2]]
        })
        .collect()
}

const CAMERA: &str = "[camera]\nposition_mm = [0.0, -30.0, 20.0]\n";

#[test]
fn an_exported_stone_reimports_as_the_same_solid() {
    let dir = tempfile::tempdir().expect("tmp");
    let a = dir.path().join("a.toml");
    std::fs::write(
        &a,
        format!(
            "{CAMERA}[[gem]]\nsize_mm = 7.0\nposition_mm = [1.0, -2.0, 3.0]\n\
             rotation_deg = [10.0, 20.0, 30.0]\n[gem.cut]\nstyle = \"round-brilliant\"\n\
             [gem.material]\nn = 1.76\n"
        ),
    )
    .expect("write");
    let a_obj = dir.path().join("a.obj");
    let (facets_a, volume_a) = export(&a, &a_obj);
    assert_eq!(facets_a, 89, "57 facets and a girdle of 32");
    assert!(volume_a > 0.0);
    // The mesh style centres the file on its bounding box and scales its longest horizontal
    // dimension (2·max(|x|, |y|) about that centre) to size_mm: undo both.
    let va = vertices(&a_obj);
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for v in &va {
        for k in 0..3 {
            lo[k] = lo[k].min(v[k]);
            hi[k] = hi[k].max(v[k]);
        }
    }
    let c: Vec<f64> = (0..3).map(|k| 0.5 * (lo[k] + hi[k])).collect();
    let length = 2.0
        * va.iter()
            .map(|v| (v[0] - c[0]).abs().max((v[1] - c[1]).abs()))
            .fold(0.0, f64::max);
    let b = dir.path().join("b.toml");
    std::fs::write(
        &b,
        format!(
            "{CAMERA}[[gem]]\nsize_mm = {length:?}\nposition_mm = [{:?}, {:?}, {:?}]\n\
             [gem.cut]\nstyle = \"mesh\"\nfile = \"a.obj\"\n[gem.material]\nn = 1.76\n",
            c[0], c[1], c[2]
        ),
    )
    .expect("write");
    let b_obj = dir.path().join("b.obj");
    let (facets_b, volume_b) = export(&b, &b_obj);
    assert_eq!(
        facets_b, facets_a,
        "a convex mesh becomes the same facet planes"
    );
    assert!(
        (volume_b - volume_a).abs() <= 1e-9 * volume_a,
        "{volume_b} vs {volume_a}"
    );
    let vb = vertices(&b_obj);
    assert_eq!(vb.len(), va.len());
    for p in &vb {
        let near = va
            .iter()
            .map(|q| (0..3).map(|k| (p[k] - q[k]).powi(2)).sum::<f64>().sqrt())
            .fold(f64::INFINITY, f64::min);
        assert!(
            near <= 1e-9 * length,
            "{p:?} is {near} mm from every corner"
        );
    }
}

#[test]
fn a_scene_without_a_stone_is_refused() {
    let dir = tempfile::tempdir().expect("tmp");
    let a = dir.path().join("empty.toml");
    std::fs::write(&a, CAMERA).expect("write");
    let out = gemscope()
        .arg("mesh")
        .arg(&a)
        .arg("--out")
        .arg(dir.path().join("x.obj"))
        .output()
        .expect("run");
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("no stone"));
    assert!(!dir.path().join("x.obj").exists());
}

fn png_scene(png: &Path) -> String {
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(png).expect("open"),
    ));
    let reader = decoder.read_info().expect("png");
    reader
        .info()
        .utf8_text
        .iter()
        .find(|t| t.keyword == "gemscope:scene")
        .and_then(|t| t.get_text().ok())
        .expect("scene text chunk")
}

/// An image of a mesh from a file carries the file's path and SHA-256, not the mesh: the
/// scene it carries renders the same stone while the file is unchanged, and is refused, naming
/// the key, once the file changes.
#[test]
fn an_image_refers_to_its_mesh_file_by_path_and_hash() {
    let dir = tempfile::tempdir().expect("tmp");
    let obj = dir.path().join("ball.obj");
    std::fs::write(&obj, sphere_obj(48, 96)).expect("write");
    let obj_bytes = std::fs::metadata(&obj).expect("obj").len();
    let render = |scene: &Path, png: &Path| {
        gemscope()
            .arg("render")
            .arg(scene)
            .args([
                "--width", "16", "--height", "16", "--spp", "1", "--quiet", "--out",
            ])
            .arg(png)
            .output()
            .expect("run")
    };
    let a = dir.path().join("a.png");
    let o = render(&obj, &a);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let png_bytes = std::fs::metadata(&a).expect("png").len();
    assert!(
        png_bytes * 20 < obj_bytes,
        "{png_bytes}-byte image of a {obj_bytes}-byte mesh"
    );
    let scene = png_scene(&a);
    assert!(
        scene.contains("sha256 = ") && !scene.contains("vertices"),
        "{scene}"
    );
    let toml = dir.path().join("again.toml");
    std::fs::write(&toml, &scene).expect("write");
    let b = dir.path().join("b.png");
    let o = render(&toml, &b);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        image::open(&a).expect("a").to_rgb8(),
        image::open(&b).expect("b").to_rgb8()
    );
    // The same file, one vertex moved.
    let moved = sphere_obj(48, 96).replacen("v 0 0 1\n", "v 0 0 1.01\n", 1);
    std::fs::write(&obj, moved).expect("write");
    let c = dir.path().join("c.png");
    let o = render(&toml, &c);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && !c.exists(), "{err}");
    assert!(
        err.contains("gem.0.cut.sha256") && err.contains("has changed"),
        "{err}"
    );
}
