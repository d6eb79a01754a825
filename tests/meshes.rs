//! OBJ meshes through the whole renderer: a non-convex stone renders through the BVH without
//! leaking energy, a convex one becomes exact planes, vertex normals are ignored unless
//! smoothing is asked for, and a mesh with a hole is refused with where the hole is.

mod common;

use gemscope::geometry::Shape;
use gemscope::scene::load_desc;
use gemscope::scene::{Scene, parse};

/// A path that loses its way inside a leaky mesh (no exit found) ends dark, one that slips
/// through an edge skips its Fresnel weights: either breaks the white furnace.
#[test]
fn a_non_convex_mesh_vanishes_in_a_uniform_environment() {
    for (n, pol) in [
        ("n = 1.5", "off"),
        ("n = 2.4", "on"),
        ("n_o = 1.658\nn_e = 1.486\naxis_polar_deg = 40.0", "on"),
    ] {
        let cut = "style = \"mesh\"\nfile = \"assets/meshes/star-prism.obj\"";
        let toml = common::furnace_toml(cut, n, pol);
        let (scene, stokes) = common::render(&toml, 128);
        assert!(
            matches!(scene.gems[0].solid, Shape::Mesh(_)),
            "not convex: BVH"
        );
        let (v, mean, sigma) = common::pixel_means(&stokes);
        assert!(
            (mean - 1.0).abs() < 4.0 * sigma + 2e-4,
            "{n}: {mean} ± {sigma}"
        );
        assert!(sigma < 0.01, "too noisy to test: {sigma}");
        // Every pixel, not only the mean: a leak shows as dark pixels where the stone is.
        let darkest = v.iter().copied().fold(f64::INFINITY, f64::min);
        assert!(darkest > 0.65, "{n}: a pixel fell to {darkest}");
    }
}

#[test]
fn a_convex_mesh_becomes_planes_and_renders_flat_unless_smoothed() {
    let flat = load_desc("assets/meshes/octahedron.obj".as_ref(), &[]).expect("loads");
    let scene = Scene::build(&flat).expect("builds");
    let Shape::Convex(solid) = &scene.gems[0].solid else {
        panic!("a convex flat mesh must become planes");
    };
    assert_eq!(solid.facet_count(), 8);
    let smooth = load_desc(
        "assets/meshes/octahedron.obj".as_ref(),
        &["gem.0.cut.smooth=true".into()],
    )
    .expect("loads");
    let scene_smooth = Scene::build(&smooth).expect("builds");
    assert!(matches!(scene_smooth.gems[0].solid, Shape::Mesh(_)));
    // The same rays see different normals: flat facets against interpolated ones.
    let render = |d: &gemscope::scene::SceneDesc| {
        let mut d = d.clone();
        d.render.width = 24;
        d.render.height = 24;
        let toml = toml::to_string(&d).expect("toml");
        common::render(&toml, 4).1
    };
    let (a, b) = (render(&flat), render(&smooth));
    let diff: f64 = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x[0] - y[0]).abs() as f64)
        .sum::<f64>()
        / a.len() as f64;
    assert!(diff > 1e-3, "smoothing changed nothing: {diff}");
}

#[test]
fn a_mesh_with_a_hole_is_refused_with_where_it_is() {
    let dir = tempfile::tempdir().expect("tmp");
    let path = dir.path().join("open-cube.obj");
    // A unit cube without its top face.
    std::fs::write(
        &path,
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
         f 1 4 3 2\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n",
    )
    .expect("write");
    let err = load_desc(&path, &[]).expect_err("must be refused");
    let msg = format!("{err:#}");
    assert!(msg.contains("open-cube.obj"), "{msg}");
    assert!(msg.contains("4 boundary edges"), "{msg}");
    // From a scene file, the error names the scene file and the key.
    let scene = dir.path().join("scene.toml");
    std::fs::write(
        &scene,
        "[camera]\nposition_mm = [0.0, -30.0, 20.0]\nlook_at_mm = [0.0, 0.0, 0.0]\n\
         [[gem]]\n[gem.cut]\nstyle = \"mesh\"\nfile = \"open-cube.obj\"\n",
    )
    .expect("write");
    let err = format!("{:#}", load_desc(&scene, &[]).expect_err("refused"));
    assert!(err.contains("scene.toml:7: key `gem.0.cut.file`"), "{err}");
    assert!(err.contains("boundary edges"), "{err}");
    // Inline data with the same hole, through the scene parser.
    let inline = "[camera]\nposition_mm = [0.0, -30.0, 20.0]\nlook_at_mm = [0.0, 0.0, 0.0]\n[[gem]]\n[gem.cut]\nstyle = \"mesh\"\nvertices = [[0.0,0.0,0.0],[1.0,0.0,0.0],[0.0,1.0,0.0],[0.0,0.0,1.0]]\ntriangles = [[0,2,1],[0,1,3],[1,2,3]]\n";
    let err = parse(inline, "inline.toml", &[])
        .expect_err("refused")
        .to_string();
    assert!(
        err.contains("gem.0.cut") && err.contains("boundary edges"),
        "{err}"
    );
}
