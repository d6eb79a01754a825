//! The viewer as a desktop program, through its real widgets (egui_kittest): the image renders
//! at the size it is shown (window size, HiDPI scale, render scale); scene edits undo and redo;
//! the scene saves as TOML and reloads when its file changes; gemscope's own file windows
//! (where no desktop dialog answers) have the keyboard, take Enter and Esc, and their typing
//! never fires the single-key shortcuts; a held image splits the view.
#![cfg(feature = "gui")]

use eframe::egui;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use gemscope::app::GemscopeApp;
use gemscope::scene::default_desc;

fn app(fit: bool) -> GemscopeApp {
    let mut d = default_desc();
    d.render.width = 24;
    d.render.height = 24;
    let mut a = GemscopeApp::new_inline(d).expect("app");
    a.state.fit_window = fit;
    a
}

fn harness_with(size: egui::Vec2, ppp: f32, fit: bool) -> Harness<'static, GemscopeApp> {
    Harness::builder()
        .with_size(size)
        .with_pixels_per_point(ppp)
        .build_ui_state(|ui, app: &mut GemscopeApp| app.frame(ui), app(fit))
}

fn harness() -> Harness<'static, GemscopeApp> {
    harness_with(egui::vec2(1000.0, 1100.0), 1.0, false)
}

fn size(h: &Harness<'static, GemscopeApp>) -> [u32; 2] {
    let s = h.state().scene();
    [s.width, s.height]
}

#[test]
fn the_image_renders_at_the_size_it_is_shown() {
    let mut h = harness_with(egui::vec2(700.0, 560.0), 1.0, true);
    h.run_steps(3);
    let [w, hgt] = size(&h);
    assert_eq!(w, hgt, "the scene's aspect (square) is kept");
    assert!(
        (300..=560).contains(&w),
        "{w}×{hgt} for a 370-point-wide panel"
    );
    assert_eq!(h.state().displayed_size(), Some([w as usize, hgt as usize]));
    assert_eq!(
        h.state().state.desc.render.width,
        24,
        "the scene's own size (the export size) is not changed"
    );
    assert_eq!(
        [
            h.state().state.offline.width,
            h.state().state.offline.height
        ],
        [24, 24],
        "Render and save exports at the scene's size"
    );
    // A larger window renders more pixels once the new size has held.
    h.set_size(egui::vec2(1000.0, 860.0));
    h.run_steps(4);
    let [w2, _] = size(&h);
    assert!(w2 > w + 100, "{w} → {w2}");
    // The render scale renders half the pixels per side.
    h.state_mut().state.render_scale = 0.5;
    h.state_mut().restart();
    h.run_steps(2);
    let [w3, _] = size(&h);
    assert!(w3.abs_diff(w2 / 2) <= 1, "{w2} at scale 1, {w3} at ½");
}

#[test]
fn a_hidpi_window_renders_its_own_pixels() {
    let mut one = harness_with(egui::vec2(700.0, 560.0), 1.0, true);
    one.run_steps(3);
    let mut two = harness_with(egui::vec2(700.0, 560.0), 2.0, true);
    two.run_steps(3);
    let ([a, _], [b, _]) = (size(&one), size(&two));
    assert!(b.abs_diff(2 * a) <= 2, "{a} px at scale 1, {b} at 2");
}

fn slide(h: &mut Harness<'static, GemscopeApp>, label: &str, v: f64) {
    h.get_by_role_and_label(egui::accesskit::Role::Slider, label)
        .set_value_accesskit(v);
    // Past the settling time of an edit (kittest steps 0.25 s).
    h.run_steps(3);
}

#[test]
fn scene_edits_undo_and_redo() {
    let mut h = harness();
    h.run();
    slide(&mut h, "n_o", 2.1);
    slide(&mut h, "n_e", 1.5);
    let n = |h: &Harness<'static, GemscopeApp>| {
        let m = &h.state().state.desc.gems[0].material;
        (m.n_o, m.n_e)
    };
    assert_eq!(n(&h), (2.1, 1.5));
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run();
    assert_eq!(n(&h).1, default_desc().gems[0].material.n_e);
    assert_eq!(n(&h).0, 2.1);
    assert_eq!(
        h.state().scene().gems[0].material.n_o,
        2.1,
        "rendered as undone"
    );
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run();
    assert_eq!(n(&h).0, default_desc().gems[0].material.n_o);
    h.key_press_modifiers(
        egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
        egui::Key::Z,
    );
    h.run();
    assert_eq!(n(&h).0, 2.1);
    assert_eq!(h.state().scene().gems[0].material.n_o, 2.1);
    h.get_by_label("Redo").click();
    h.run();
    assert_eq!(n(&h), (2.1, 1.5));
    assert!(!h.state().history.can_redo());
}

#[test]
fn the_own_open_window_has_the_keyboard_enter_opens_and_typing_fires_no_shortcut() {
    let mut h = harness();
    h.run();
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::O);
    h.run_steps(2);
    assert!(h.state().state.open_dialog_shown);
    let restarts = h.state().restarts;
    // "p" would switch the polarizer on and "r" reset the view, were they shortcuts here.
    h.get_by_role(egui::accesskit::Role::TextInput)
        .type_text("scenes/polariscope.toml");
    h.run();
    h.key_press(egui::Key::P);
    h.key_press(egui::Key::R);
    h.run();
    assert_eq!(
        h.state().state.open_path,
        "scenes/polariscope.toml",
        "the field had the keyboard"
    );
    assert!(h.state().state.desc.camera.polarizer_deg.is_none());
    assert_eq!(h.state().restarts, restarts);
    h.key_press(egui::Key::Enter);
    h.step();
    assert!(!h.state().state.open_dialog_shown);
    let ctx = h.ctx.clone();
    h.state_mut().finish_loading(&ctx);
    h.run();
    assert!(
        h.state()
            .state
            .source
            .as_ref()
            .is_some_and(|p| p.ends_with("polariscope.toml")),
        "{:?}",
        h.state().state.message
    );
    // Esc closes the window without opening anything.
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::O);
    h.run_steps(2);
    assert!(h.state().state.open_dialog_shown);
    h.key_press(egui::Key::Escape);
    h.run_steps(2);
    assert!(!h.state().state.open_dialog_shown);
    assert!(h.state().loading.is_none());
}

#[test]
fn save_scene_writes_toml_that_opens_as_the_edited_scene_and_reloads_when_changed() {
    let dir = tempfile::tempdir().expect("tmp");
    let path = dir.path().join("edited.toml");
    let mut h = harness();
    h.run();
    slide(&mut h, "n_o", 2.2);
    h.key_press_modifiers(
        egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
        egui::Key::S,
    );
    h.run_steps(2);
    assert!(h.state().state.save_scene_dialog_shown);
    h.state_mut().state.save_scene_path = path.display().to_string();
    h.run();
    h.get_by_label("Save").click();
    h.run_steps(2);
    assert!(path.exists(), "{:?}", h.state().state.message);
    let back = gemscope::scene::load_desc(&path, &[]).expect("the saved scene loads");
    assert_eq!(back.gems[0].material.n_o, 2.2);
    assert_eq!(
        back,
        h.state().state.desc,
        "the saved scene is the edited one"
    );
    assert_eq!(h.state().state.source.as_deref(), Some(path.as_path()));
    // An edit of the file beside the viewer reloads it (the file is looked at every second).
    let text = std::fs::read_to_string(&path).expect("read");
    let edited = text.replace("n_o = 2.2", "n_o = 1.95");
    assert_ne!(edited, text, "{text}");
    std::thread::sleep(std::time::Duration::from_millis(20));
    std::fs::write(&path, edited).expect("write");
    std::thread::sleep(gemscope::app::watch::EVERY + std::time::Duration::from_millis(100));
    h.step();
    let ctx = h.ctx.clone();
    h.state_mut().finish_loading(&ctx);
    h.run_steps(2);
    assert_eq!(
        h.state().state.desc.gems[0].material.n_o,
        1.95,
        "{:?}",
        h.state().state.message
    );
    assert_eq!(h.state().scene().gems[0].material.n_o, 1.95);
    // The reload is one undo step.
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run();
    assert_eq!(h.state().state.desc.gems[0].material.n_o, 2.2);
}

#[test]
fn a_held_image_is_compared_with_the_current_one() {
    let mut h = harness();
    h.run();
    h.get_by_label("Hold for before/after").click();
    h.run();
    assert!(h.state().state.comparing);
    let restarts = h.state().restarts;
    slide(&mut h, "n_o", 2.4);
    assert_eq!(h.state().scene().gems[0].material.n_o, 2.4);
    assert!(
        h.state().restarts > restarts,
        "the current image keeps rendering"
    );
    assert!(
        h.state().state.comparing,
        "the held image survives the restart"
    );
    h.get_by_label("Release the held image").click();
    h.run();
    assert!(!h.state().state.comparing);
}

#[test]
fn the_viewer_opens_its_own_png_as_its_scene() {
    let dir = tempfile::tempdir().expect("tmp");
    let png = dir.path().join("saved.png");
    let mut h = harness();
    h.run();
    slide(&mut h, "n_o", 2.3);
    h.state_mut().state.export_path = png.display().to_string();
    h.state_mut().export().expect("export");
    slide(&mut h, "n_o", 1.7);
    h.state_mut()
        .push(gemscope::app::Command::Open(png.clone()));
    h.step();
    let ctx = h.ctx.clone();
    h.state_mut().finish_loading(&ctx);
    h.run();
    assert_eq!(
        h.state().state.desc.gems[0].material.n_o,
        2.3,
        "{:?}",
        h.state().state.message
    );
    assert_eq!(h.state().scene().gems[0].material.n_o, 2.3);
}

#[test]
fn the_export_window_takes_enter_to_save_and_esc_to_close() {
    let dir = tempfile::tempdir().expect("tmp");
    let png = dir.path().join("shot.png");
    let mut h = harness();
    h.run();
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::S);
    h.run_steps(2);
    assert!(h.state().state.export_dialog_shown);
    h.key_press(egui::Key::Escape);
    h.run_steps(2);
    assert!(!h.state().state.export_dialog_shown);
    h.state_mut().state.export_path = png.display().to_string();
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::S);
    h.run_steps(2);
    h.key_press(egui::Key::Enter);
    h.run_steps(2);
    assert!(!h.state().state.export_dialog_shown);
    assert!(png.exists(), "{:?}", h.state().state.message);
}
