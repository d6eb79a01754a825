//! The viewer's saved state: one small file in the configuration directory, written whole
//! (atomically), meshes by reference, restored on the next start; a broken one is reported,
//! never fatal.
#![cfg(feature = "gui")]

use gemscope::app::{GemscopeApp, persist, restore_scene, window_title};
use gemscope::geometry::cuts::Cut;
use gemscope::scene::load_desc;

mod common;

#[test]
fn the_state_is_small_whole_and_restores_a_mesh_by_reference() {
    let dir = tempfile::tempdir().expect("tmp");
    let obj = dir.path().join("ball.obj");
    std::fs::write(&obj, common::sphere_obj(48, 96)).expect("write");
    let obj_bytes = std::fs::metadata(&obj).expect("obj").len();
    let mut desc = load_desc(&obj, &[]).expect("mesh scene");
    desc.render.width = 16;
    desc.render.height = 16;
    let mut app = GemscopeApp::new_inline(desc.clone()).expect("app");
    let state = dir.path().join("config").join(persist::FILE);
    app.state_file = Some(state.clone());
    app.state.polarizer_angle = 30.0;
    app.save_state();
    app.flush_state();
    let bytes = std::fs::read(&state).expect("written");
    assert!(
        (bytes.len() as u64) * 20 < obj_bytes,
        "{} bytes of state for a {obj_bytes}-byte mesh",
        bytes.len()
    );
    // Written whole: nothing but the file itself in its folder.
    let names: Vec<_> = std::fs::read_dir(state.parent().expect("dir"))
        .expect("dir")
        .map(|e| e.expect("entry").file_name())
        .collect();
    assert_eq!(names, [persist::FILE]);
    let saved = persist::read(&state).expect("parses").expect("present");
    assert_eq!(saved.polarizer_angle, 30.0);
    let back = restore_scene(&saved).expect("restorable");
    let (Cut::Mesh(a), Cut::Mesh(b)) = (&desc.gems[0].cut, &back.gems[0].cut) else {
        panic!("not a mesh");
    };
    assert!(!a.vertices.is_empty());
    assert_eq!((&a.vertices, &a.triangles), (&b.vertices, &b.triangles));
    // A half-written file (as a kill during an in-place write would leave) is an error that
    // names the file and line, and no state is restored from it.
    std::fs::write(&state, &bytes[..bytes.len() / 2]).expect("truncate");
    let e = persist::read(&state).expect_err("broken");
    assert!(e.contains(persist::FILE) && e.contains(':'), "{e}");
    // No state file yet is no state.
    assert_eq!(persist::read(&dir.path().join("none.toml")), Ok(None));
}

#[test]
fn unchanged_state_is_not_written_again() {
    let dir = tempfile::tempdir().expect("tmp");
    let mut d = gemscope::scene::default_desc();
    d.render.width = 8;
    d.render.height = 8;
    let mut app = GemscopeApp::new_inline(d).expect("app");
    let state = dir.path().join(persist::FILE);
    app.state_file = Some(state.clone());
    app.save_state();
    app.flush_state();
    std::fs::remove_file(&state).expect("written once");
    app.save_state();
    app.flush_state();
    assert!(!state.exists(), "written again without a change");
    app.state.loupe = true;
    app.save_state();
    app.flush_state();
    assert!(state.exists());
}

#[test]
fn the_title_names_the_opened_file() {
    assert_eq!(window_title(None), "gemscope");
    assert_eq!(
        window_title(Some(std::path::Path::new("scenes/diamond.toml"))),
        "gemscope — scenes/diamond.toml"
    );
}
