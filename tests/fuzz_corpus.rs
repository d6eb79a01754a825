//! Replays the fuzz corpus (`tests/data/fuzz`: shipped scenes, GemCad designs and a mesh,
//! each truncated, with a line duplicated, dropped or swapped, a number replaced by an extreme
//! or non-finite value, or bytes overwritten). Each file must load with a clear error or
//! load, build and render a few samples with no NaN: never panic.

use gemscope::render::render_film;
use gemscope::scene::{Scene, load_desc};

#[test]
fn every_corrupted_file_is_refused_or_renders_cleanly() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("pool");
    let overrides = ["render.width=8".to_string(), "render.height=8".to_string()];
    let mut files: Vec<_> = std::fs::read_dir("tests/data/fuzz")
        .expect("corpus")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e != "md"))
        .collect();
    files.sort();
    assert!(files.len() >= 60, "{} files", files.len());
    let (mut refused, mut rendered) = (0, 0);
    for path in &files {
        // The pool and the overrides are only read: a panic leaves nothing half-updated.
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let desc = load_desc(path, &overrides).map_err(|e| e.to_string())?;
            let scene = Scene::build(&desc)?;
            let film = render_film(&scene, 1, &pool);
            Ok::<u64, String>(film.stats.bad_samples)
        }));
        match outcome {
            Err(_) => panic!("{} panicked", path.display()),
            Ok(Err(e)) => {
                assert!(!e.is_empty(), "{}: empty error", path.display());
                refused += 1;
            }
            Ok(Ok(bad)) => {
                assert_eq!(bad, 0, "{}: NaN samples", path.display());
                rendered += 1;
            }
        }
    }
    assert!(
        refused > 0 && rendered > 0,
        "{refused} refused, {rendered} rendered"
    );
}
