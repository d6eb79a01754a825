//! Bad input gets a clear error that names the flag or the file, line and key, and exits
//! non-zero without writing anything: the reproducers in `tests/data/bad-input` and the
//! command-line flags that once panicked, hung or wrote Inf/NaN.

use std::process::Command;

fn gemscope() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gemscope"))
}

/// Runs `gemscope render … --out <tmp>/x.exr` and returns its stderr, asserting that it failed
/// and wrote nothing.
fn refused(args: &[&str]) -> String {
    let dir = tempfile::tempdir().expect("tmp");
    let out = dir.path().join("x.exr");
    let o = gemscope()
        .arg("render")
        .args(args)
        .args(["--width", "8", "--height", "8", "--quiet", "--out"])
        .arg(&out)
        .output()
        .expect("run");
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(!o.status.success(), "{args:?} succeeded: {err}");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    assert!(
        std::fs::read_dir(dir.path()).expect("dir").next().is_none(),
        "{args:?} wrote a file"
    );
    err
}

#[test]
fn numeric_flags_have_ranges() {
    let e = refused(&["default", "--time", "1e300"]);
    assert!(e.contains("--time must be"), "{e}");
    let e = refused(&["default", "--threads", "100000"]);
    assert!(e.contains("--threads must be 1 to"), "{e}");
    let e = refused(&["default", "--spp", "0"]);
    assert!(e.contains("--spp"), "{e}");
}

#[test]
fn radiance_must_stay_finite_in_the_exr() {
    let e = refused(&[
        "default",
        "--set",
        "lighting.softbox.0.radiance=[1e100,1e100,1e100]",
    ]);
    assert!(
        e.contains("lighting.softbox.0.radiance") && e.contains("1e9"),
        "{e}"
    );
}

#[test]
fn the_reproducers_are_refused_with_their_key() {
    for (file, key, says) in [
        ("tiny-stone.toml", "gem.0.size_mm", "0.01 mm"),
        ("crop-far-away.toml", "camera.crop.x0", "within"),
        ("index-twice.toml", "gem.0.material.n_o", "`n`"),
        ("long-value.toml", "render.exposure_ev", "(5000 characters)"),
    ] {
        let path = format!("tests/data/bad-input/{file}");
        let e = refused(&[path.as_str()]);
        assert!(e.contains(key) && e.contains(says), "{file}: {e}");
        assert!(e.contains(file), "{file}: the error names the file: {e}");
        assert!(e.len() < 600, "{file}: {} bytes of error", e.len());
        assert_eq!(e.matches(key).count(), 1, "{file}: printed once: {e}");
    }
}

/// On a shipped scene that sets `n`, overriding `n_o` used to change nothing.
#[test]
fn an_override_of_a_shorthand_key_is_an_error_naming_both() {
    let e = refused(&["scenes/diamond.toml", "--set", "gem.0.material.n_o=1.0"]);
    assert!(e.contains("gem.0.material.n_o") && e.contains("`n`"), "{e}");
}

/// The output path is checked before the render: a wrong extension or a missing folder fails
/// at once (the sample count would take hours if the render ran first).
#[test]
fn the_output_path_is_checked_before_rendering() {
    let dir = tempfile::tempdir().expect("tmp");
    for (out, says) in [
        (dir.path().join("x.jpg"), "unsupported output format"),
        (
            dir.path().join("no-such-folder").join("x.png"),
            "cannot write",
        ),
    ] {
        let o = gemscope()
            .args(["render", "default", "--spp", "16777216", "--quiet", "--out"])
            .arg(&out)
            .output()
            .expect("run");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success() && err.contains(says),
            "{}: {err}",
            out.display()
        );
    }
    assert!(std::fs::read_dir(dir.path()).expect("dir").next().is_none());
}

/// Any u64 is a seed: TOML integers stop at 2⁶³ − 1, so larger seeds are strings (decimal or
/// 0x hex), in files, in `--set`, from `--seed`, and they survive being written back as TOML;
/// a negative or too large one is refused naming the seed.
#[test]
fn seeds_cover_the_whole_u64_range() {
    let dir = tempfile::tempdir().expect("tmp");
    for args in [
        ["--seed", "18446744073709551615"],
        ["--set", "render.seed=9223372036854775808"],
        ["--set", "render.seed=0xFFFFFFFFFFFFFFFF"],
    ] {
        let out = dir.path().join("s.png");
        let o = gemscope()
            .args([
                "render", "default", "--width", "8", "--height", "8", "--spp", "1",
            ])
            .args(["--quiet", "--out"])
            .arg(&out)
            .args(args)
            .output()
            .expect("run");
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let mut desc = gemscope::scene::default_desc();
    desc.render.seed = u64::MAX;
    let text = toml::to_string(&desc).expect("toml");
    assert!(text.contains("seed = \"18446744073709551615\""), "{text}");
    let back = gemscope::scene::parse(&text, "round-trip.toml", &[]).expect("parse");
    assert_eq!(back.render.seed, u64::MAX);
    desc.render.seed = 7;
    assert!(toml::to_string(&desc).expect("toml").contains("seed = 7"));
    let e = refused(&["default", "--set", "render.seed=-3"]);
    assert!(e.contains("seed -3 is negative"), "{e}");
    let e = refused(&["default", "--set", "render.seed=18446744073709551616"]);
    assert!(e.contains("is not a u64"), "{e}");
}

/// A bad value given by `--set` is named by its key (the merged scene carries no line), and
/// one in the file keeps its line and key though other keys are overridden.
#[test]
fn an_override_with_a_bad_value_is_named_by_its_key() {
    let e = refused(&["default", "--set", "render.exposure_ev=abc"]);
    assert!(
        e.contains("key `render.exposure_ev`") && e.contains("\"abc\""),
        "{e}"
    );
    let e = refused(&[
        "tests/data/bad-input/long-value.toml",
        "--set",
        "render.seed=3",
    ]);
    assert!(
        e.contains("long-value.toml:3: key `render.exposure_ev`"),
        "{e}"
    );
}

/// SIGINT during a render: the process ends with the interrupt's status 130 and leaves
/// nothing in the output folder (no image, no hidden `.part`).
#[cfg(unix)]
#[test]
fn an_interrupted_render_leaves_nothing_behind() {
    let dir = tempfile::tempdir().expect("tmp");
    let mut child = gemscope()
        .args([
            "render", "default", "--width", "64", "--height", "64", "--time", "30",
        ])
        .args(["--quiet", "--out"])
        .arg(dir.path().join("x.png"))
        .spawn()
        .expect("spawn");
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(killed.success());
    let status = child.wait().expect("wait");
    assert_eq!(status.code(), Some(130), "{status:?}");
    let left: Vec<_> = std::fs::read_dir(dir.path()).expect("dir").collect();
    assert!(left.is_empty(), "{left:?}");
}

/// A 9 602-facet design (38 KB) used to take minutes to load (the solid's outlines cost the
/// cube of the facet count); it now loads and renders, and a design past the facet limit is
/// refused before any work.
#[test]
fn a_dense_design_loads_and_one_past_the_facet_limit_is_refused() {
    let dir = tempfile::tempdir().expect("tmp");
    let dense = "tests/data/bad-input/dense-9602.asc";
    let out = dir.path().join("dense.png");
    let o = gemscope()
        .args([
            "render", dense, "--width", "8", "--height", "8", "--spp", "1",
        ])
        .args(["--quiet", "--out"])
        .arg(&out)
        .output()
        .expect("run");
    assert!(
        o.status.success() && out.exists(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let text = std::fs::read_to_string(dense).expect("design");
    let tiers: String = text
        .lines()
        .filter(|l| l.starts_with("a "))
        .take(12)
        .collect::<Vec<_>>()
        .join("\n");
    let over = dir.path().join("over.asc");
    std::fs::write(&over, format!("{text}{tiers}\n")).expect("write");
    let e = refused(&[over.to_str().expect("utf-8")]);
    assert!(e.contains("10000") && e.contains("over.asc"), "{e}");
}
