//! The viewer's logic through its real widgets (egui_kittest, no GPU needed): sliders restart
//! the render with the new value, exposure does not, export writes a decodable PNG; the "Cut"
//! section switches styles and applies only cuts that build.
#![cfg(feature = "gui")]

use eframe::egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use gemscope::app::GemscopeApp;
use gemscope::scene::default_desc;

fn app() -> GemscopeApp {
    let mut d = default_desc();
    d.render.width = 24;
    d.render.height = 24;
    GemscopeApp::new_inline(d).expect("app")
}

fn harness() -> Harness<'static, GemscopeApp> {
    Harness::builder()
        .with_size(egui::vec2(1000.0, 1100.0))
        // Each image the renderer hands over asks for an immediate repaint, and so does its
        // conversion for display when it is done: on a loaded machine a scene's preview
        // ladder can keep that up for more than kittest's default four frames, which `run`
        // would take for a UI that never settles.
        .with_max_steps(32)
        .build_ui_state(|ui, app: &mut GemscopeApp| app.frame(ui), app())
}

use eframe::egui;

#[test]
fn index_slider_restarts_with_the_new_value() {
    let mut h = harness();
    h.run();
    assert_eq!(h.state().restarts, 0);
    h.get_by_role_and_label(Role::Slider, "n_o")
        .set_value_accesskit(2.1);
    h.run();
    assert_eq!(h.state().restarts, 1);
    assert_eq!(h.state().scene().gems[0].material.n_o, 2.1);
    assert_eq!(
        h.state().latest().expect("snapshot").scene.gems[0]
            .material
            .n_o,
        2.1
    );
    h.get_by_role_and_label(Role::Slider, "n_e")
        .set_value_accesskit(1.5);
    h.run();
    assert_eq!(h.state().scene().gems[0].material.n_e, 1.5);
    h.get_by_role_and_label(Role::Slider, "Max bounces")
        .set_value_accesskit(3.0);
    h.run();
    assert_eq!(h.state().restarts, 3);
    assert_eq!(h.state().scene().max_depth, 3);
    h.get_by_role_and_label(Role::Slider, "α_e G (1/mm)")
        .set_value_accesskit(1.5);
    h.run();
    assert_eq!(h.state().scene().gems[0].material.alpha_e.y, 1.5);
    h.get_by_role_and_label(Role::Slider, "α_o R (1/mm)")
        .set_value_accesskit(2.5);
    h.run();
    assert_eq!(h.state().scene().gems[0].material.alpha_o.x, 2.5);
    // The optic axis: polar 0° puts it along the table normal (the stone is not rotated).
    h.get_by_role_and_label(Role::Slider, "Axis polar (°)")
        .set_value_accesskit(0.0);
    h.run();
    assert!((h.state().scene().gems[0].material.axis - glam::DVec3::Z).length() < 1e-12);
    assert_eq!(h.state().restarts, 6);
}

#[test]
fn polarizer_angle_is_display_only_but_switching_the_filter_on_restarts() {
    let mut h = harness();
    h.run();
    h.get_by_label("Polarizer in front of the lens").click();
    h.run();
    assert_eq!(h.state().restarts, 1);
    assert_eq!(h.state().state.desc.camera.polarizer_deg, Some(0.0));
    assert!(h.state().scene().models.polarized);
    let generation = h.state().latest().expect("snapshot").generation;
    h.get_by_role_and_label(Role::Slider, "Polarizer angle (°)")
        .set_value_accesskit(90.0);
    h.run();
    assert_eq!(
        h.state().restarts,
        1,
        "turning the polarizer must not restart"
    );
    assert_eq!(h.state().state.desc.camera.polarizer_deg, Some(90.0));
    assert_eq!(h.state().latest().expect("snapshot").generation, generation);
}

#[test]
fn exposure_changes_the_display_only() {
    let mut h = harness();
    h.run();
    let generation = h.state().latest().expect("snapshot").generation;
    h.get_by_role_and_label(Role::Slider, "Exposure (EV)")
        .set_value_accesskit(2.0);
    h.run();
    assert_eq!(h.state().restarts, 0);
    assert_eq!(h.state().state.desc.render.exposure_ev, 2.0);
    assert_eq!(h.state().latest().expect("snapshot").generation, generation);
}

#[test]
fn export_writes_a_decodable_png() {
    let dir = tempfile::tempdir().expect("tmp");
    let path = dir.path().join("shot.png");
    let mut h = harness();
    h.run();
    h.get_by_label("Export…").click();
    h.run();
    h.state_mut().state.export_path = path.display().to_string();
    h.get_by_label("Save").click();
    h.run();
    let img = image::open(&path).expect("decodable png").to_rgb8();
    assert_eq!(img.dimensions(), (24, 24));
    assert!(
        h.state()
            .state
            .message
            .as_deref()
            .is_some_and(|m| m.starts_with("saved"))
    );
}

#[test]
fn ctrl_s_opens_export_and_reset_restores_the_view() {
    let mut h = harness();
    h.run();
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::S);
    h.run();
    assert!(h.state().state.export_dialog_shown);
    gemscope::app::orbit(&mut h.state_mut().state.desc, 40.0, 10.0);
    assert_ne!(h.state().state.desc.gems[0].rotation_deg, [0.0; 3]);
    h.get_by_label("Reset view").click();
    h.run();
    let r = h.state().state.desc.gems[0].rotation_deg;
    assert!(r.iter().all(|a| a.abs() < 1e-9), "{r:?}");
}

#[test]
fn view_modes_probe_and_keys_do_not_restart() {
    let mut h = harness();
    h.run();
    let generation = h.state().latest().expect("snapshot").generation;
    h.state_mut().state.view = gemscope::render::views::ViewMode::Dop;
    h.run();
    h.state_mut().state.view = gemscope::render::views::ViewMode::S1;
    h.run();
    h.state_mut().state.view = gemscope::render::views::ViewMode::Depth;
    h.run();
    h.state_mut().state.view = gemscope::render::views::ViewMode::ERays;
    h.run();
    assert!(
        h.state().state.denoised_view,
        "the denoised view is the default"
    );
    h.state_mut().state.denoised_view = false;
    h.run();
    assert_eq!(h.state().restarts, 0, "views are display-only");
    assert_eq!(h.state().latest().expect("snapshot").generation, generation);
    // The probe reads the film at a pixel.
    h.state_mut().state.probe = Some((12, 12));
    let text = h.state().probe_text().expect("probe");
    assert!(
        text.contains("(12, 12)")
            && text.contains("DoP")
            && text.contains("spp")
            && text.contains("segments/sample"),
        "{text}"
    );
    // P toggles the polarizer (and restarts: the auto model may change); space pauses.
    h.key_press(egui::Key::P);
    h.run();
    assert_eq!(h.state().state.desc.camera.polarizer_deg, Some(0.0));
    assert_eq!(h.state().restarts, 1);
    h.key_press(egui::Key::Space);
    h.run();
    assert!(h.state().state.paused);
    // R resets the view.
    gemscope::app::orbit(&mut h.state_mut().state.desc, 30.0, 0.0);
    h.key_press(egui::Key::R);
    h.run();
    assert!(
        h.state().state.desc.gems[0]
            .rotation_deg
            .iter()
            .all(|a| a.abs() < 1e-9)
    );
}

#[derive(Debug)]
struct Dropped(std::path::PathBuf);

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &std::path::Path {
        &self.0
    }
    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

fn drop_file(h: &mut Harness<'static, GemscopeApp>, path: &str) {
    h.input_mut()
        .dropped_files
        .push(std::sync::Arc::new(Dropped(path.into())));
    h.run_steps(2);
    finish_loading(h);
}

/// Waits for the file being opened in the background and shows the result.
fn finish_loading(h: &mut Harness<'static, GemscopeApp>) {
    let ctx = h.ctx.clone();
    h.state_mut().finish_loading(&ctx);
    h.run();
}

#[test]
fn dropping_files_loads_them_and_a_bad_one_keeps_the_scene() {
    let mut h = harness();
    h.run();
    drop_file(&mut h, "assets/designs/round-brilliant-96.asc");
    assert!(matches!(
        h.state().state.desc.gems[0].cut,
        gemscope::geometry::cuts::Cut::Facets(_)
    ));
    assert_eq!(h.state().scene().gems[0].material.n_o, 2.418);
    assert_eq!(h.state().restarts, 1);
    let dir = tempfile::tempdir().expect("tmp");
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[camera]\nposition_mm = [0.0, 0.0, 0.0]\n").expect("write");
    drop_file(&mut h, bad.to_str().expect("utf8"));
    let msg = h.state().state.message.clone().unwrap_or_default();
    assert!(
        msg.contains("cannot open") && msg.contains("bad.toml"),
        "{msg}"
    );
    assert_eq!(h.state().restarts, 1, "the previous scene stays");
    assert!(matches!(
        h.state().state.desc.gems[0].cut,
        gemscope::geometry::cuts::Cut::Facets(_)
    ));
    // Ctrl+O opens the dialog.
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::O);
    h.run();
    assert!(h.state().state.open_dialog_shown);
}

#[test]
fn edited_state_survives_a_restart_and_defaults_reset_it() {
    let mut h = harness();
    h.run();
    h.get_by_role_and_label(Role::Slider, "n_o")
        .set_value_accesskit(1.9);
    h.run();
    h.state_mut().state.view = gemscope::render::views::ViewMode::Dop;
    let saved = h.state().persisted();
    // A new viewer restores the scene and display settings.
    let desc = gemscope::app::restore_scene(&saved).expect("restorable");
    assert_eq!(desc.gems[0].material.n_o, 1.9);
    let mut again = GemscopeApp::new_inline(desc).expect("app");
    again.restore_display(&saved);
    assert_eq!(again.state.view, gemscope::render::views::ViewMode::Dop);
    // A corrupted saved state is ignored, not fatal.
    let mut broken = saved.clone();
    broken.scene_toml = "[camera]\nposition_mm = 3".into();
    assert!(gemscope::app::restore_scene(&broken).is_none());
    // "Defaults" brings back the built-in scene.
    h.get_by_label("Defaults").click();
    h.run();
    assert_eq!(h.state().state.desc.gems[0].material.n_o, 1.64);
    assert_eq!(
        h.state().state.view,
        gemscope::render::views::ViewMode::Colour
    );
}

// ---- The "Cut" section ----------------------------------------------------------------------

use gemscope::geometry::cuts::Cut;

/// Picks a style in the "Cut style" combo box, as a user would.
fn pick_cut_style(h: &mut Harness<'static, GemscopeApp>, style: &str) {
    h.get_by_role_and_label(Role::ComboBox, "Cut style").click();
    h.run();
    h.get_by_label(style).click();
    h.run();
}

/// Clicks the "from index" box of the slider labelled `slider` (the one just under it).
fn click_from_index_of(h: &mut Harness<'static, GemscopeApp>, slider: &str) {
    let y = h
        .get_by_role_and_label(Role::Slider, slider)
        .rect()
        .center()
        .y;
    h.get_all_by_label("from index")
        .find(|b| (1.0..30.0).contains(&(b.rect().center().y - y)))
        .unwrap_or_else(|| panic!("no from-index box under {slider}"))
        .click();
    h.run();
}

/// Clicks the widget labelled `label` on the row at height `y`.
fn click_on_row(h: &mut Harness<'static, GemscopeApp>, label: &str, y: f32) {
    h.get_all_by_label(label)
        .find(|n| (n.rect().center().y - y).abs() < 4.0)
        .unwrap_or_else(|| panic!("no {label} on the row"))
        .click();
    h.run();
}

fn generation(h: &Harness<'static, GemscopeApp>) -> u64 {
    h.state().latest().expect("snapshot").generation
}

#[test]
fn cut_style_combo_switches_the_first_gem_to_an_oval_of_the_same_size() {
    let mut h = harness();
    h.run();
    let before = generation(&h);
    let size = h.state().state.desc.gems[0].size_mm;
    pick_cut_style(&mut h, "Oval");
    let gem = &h.state().state.desc.gems[0];
    let Cut::Oval(oval) = &gem.cut else {
        panic!("not an oval: {:?}", gem.cut)
    };
    assert_eq!(*oval, Default::default(), "the style's default design");
    assert_eq!(gem.size_mm, size, "switching keeps the stone's size");
    assert_eq!(h.state().restarts, 1);
    assert!(generation(&h) > before, "the render restarted");
    // The render now shows the oval.
    let snap = h.state().latest().expect("snapshot");
    assert!(matches!(snap.scene.desc.gems[0].cut, Cut::Oval(_)));
    // The oval's own sliders are there (and the emerald's tiers are gone).
    h.get_by_role_and_label(Role::Slider, "Upper-half angle (°)");
    h.get_by_role_and_label(Role::Slider, "Length / width");
    assert!(
        h.query_by_role_and_label(Role::Slider, "Crown tier 1 (°)")
            .is_none()
    );
    assert!(
        h.query_by_role_and_label(Role::Slider, "Squareness")
            .is_none()
    );
    pick_cut_style(&mut h, "Cushion");
    assert!(matches!(h.state().state.desc.gems[0].cut, Cut::Cushion(_)));
    h.get_by_role_and_label(Role::Slider, "Squareness");
    assert_eq!(h.state().restarts, 2);
}

#[test]
fn round_brilliant_pavilion_follows_the_index_until_unticked_then_the_slider_sets_it() {
    let mut h = harness();
    h.run();
    pick_cut_style(&mut h, "Round brilliant");
    assert!(matches!(
        h.state().state.desc.gems[0].cut,
        Cut::RoundBrilliant(_)
    ));
    let restarts = h.state().restarts;
    let n = h.state().state.desc.gems[0].material.lowest_index();
    let index_pavilion = gemscope::geometry::cuts::angles_for_index(n).1;
    // While "from index" is ticked the slider is disabled: setting it changes nothing.
    h.get_by_role_and_label(Role::Slider, "Pavilion angle (°)")
        .set_value_accesskit(45.0);
    h.run();
    let pavilion = |h: &Harness<'static, GemscopeApp>| match &h.state().state.desc.gems[0].cut {
        Cut::RoundBrilliant(rb) => rb.pavilion_angle_deg,
        other => panic!("{other:?}"),
    };
    assert_eq!(pavilion(&h), None);
    assert_eq!(h.state().restarts, restarts);
    // Unticking stores the angle the index gave.
    click_from_index_of(&mut h, "Pavilion angle (°)");
    assert_eq!(pavilion(&h), Some(index_pavilion));
    let restarts = h.state().restarts;
    let before = generation(&h);
    h.get_by_role_and_label(Role::Slider, "Pavilion angle (°)")
        .set_value_accesskit(45.0);
    h.run();
    assert_eq!(pavilion(&h), Some(45.0));
    assert_eq!(h.state().restarts, restarts + 1);
    assert!(generation(&h) > before);
    assert!(
        h.query_by_label_contains("pavilion below the critical angle")
            .is_none()
    );
    // Below the critical angle (asin(1/1.62) = 38.1°) the line under the sliders warns.
    h.get_by_role_and_label(Role::Slider, "Pavilion angle (°)")
        .set_value_accesskit(30.0);
    h.run();
    assert_eq!(pavilion(&h), Some(30.0));
    h.get_by_label_contains("critical angle 38.1°");
    h.get_by_label_contains("pavilion below the critical angle: light leaks through the back");
    // Ticking it again gives the angle back to the index.
    click_from_index_of(&mut h, "Pavilion angle (°)");
    assert_eq!(pavilion(&h), None);
}

#[test]
fn a_cut_that_does_not_close_shows_why_and_the_last_good_scene_stays() {
    let mut h = harness();
    h.run();
    pick_cut_style(&mut h, "Round brilliant");
    // Short stars are fine on their own …
    h.get_by_role_and_label(Role::Slider, "Star length (%)")
        .set_value_accesskit(5.0);
    h.run();
    let good = h.state().state.desc.gems[0].cut.clone();
    let Cut::RoundBrilliant(rb) = &good else {
        panic!("{good:?}")
    };
    assert_eq!(rb.star_length, 0.05);
    let restarts = h.state().restarts;
    let before = generation(&h);
    let good_scene = std::sync::Arc::clone(h.state().scene());
    // … but with a 90 % table the stars cannot meet the bezels: no solid.
    h.get_by_role_and_label(Role::Slider, "Table (% of width)")
        .set_value_accesskit(90.0);
    h.run();
    h.run();
    h.get_by_label_contains("do not close a solid");
    assert_eq!(h.state().restarts, restarts, "no restart with a broken cut");
    assert_eq!(generation(&h), before);
    assert!(std::sync::Arc::ptr_eq(h.state().scene(), &good_scene));
    assert_eq!(
        h.state().state.desc.gems[0].cut,
        good,
        "the scene keeps the cut that built"
    );
    assert!(h.state().state.message.is_none());
    // The slider keeps the user's value, so it can be moved back.
    let Some(Cut::RoundBrilliant(pending)) = h.state().state.cut_edit.pending() else {
        panic!("no pending edit")
    };
    assert_eq!(pending.table, 0.9);
    assert!(h.state().state.cut_edit.error().is_some());
    // Other parameters still render (with the last good cut).
    h.get_by_role_and_label(Role::Slider, "n_o")
        .set_value_accesskit(1.7);
    h.run();
    assert_eq!(h.state().restarts, restarts + 1);
    assert!(
        h.state().state.message.is_none(),
        "{:?}",
        h.state().state.message
    );
    assert_eq!(h.state().scene().gems[0].material.n_o, 1.7);
    // Moving the table back to where it built clears the error; the scene already has that
    // cut, so nothing restarts. Longer stars then take a wide table again.
    h.get_by_role_and_label(Role::Slider, "Table (% of width)")
        .set_value_accesskit(53.0);
    h.run();
    h.run();
    assert!(h.query_by_label_contains("do not close a solid").is_none());
    assert!(h.state().state.cut_edit.pending().is_none());
    assert_eq!(h.state().state.desc.gems[0].cut, good);
    assert_eq!(h.state().restarts, restarts + 1);
    h.get_by_role_and_label(Role::Slider, "Star length (%)")
        .set_value_accesskit(50.0);
    h.run();
    h.get_by_role_and_label(Role::Slider, "Table (% of width)")
        .set_value_accesskit(90.0);
    h.run();
    let Cut::RoundBrilliant(rb) = &h.state().state.desc.gems[0].cut else {
        panic!()
    };
    assert_eq!((rb.table, rb.star_length), (0.9, 0.5));
    assert_eq!(h.state().restarts, restarts + 3);
}

#[test]
fn submitting_an_out_of_range_cut_is_refused_with_its_key() {
    // What the sliders call on every frame, driven directly with a value no slider can reach.
    let mut app = app();
    let gem = &mut app.state.desc.gems[0];
    let good = gem.cut.clone();
    let bad = Cut::Emerald(gemscope::geometry::cuts::EmeraldCut {
        table: 2.0,
        ..Default::default()
    });
    let mut edit = gemscope::app::CutEdit::default();
    assert!(!edit.submit(gem, bad.clone()));
    assert_eq!(gem.cut, good);
    assert_eq!(edit.pending(), Some(&bad));
    assert!(
        edit.error().is_some_and(|e| e.contains("table")),
        "{:?}",
        edit.error()
    );
    // The scene's own cut is accepted again (nothing to restart) and the edit is dropped.
    assert!(!edit.submit(gem, good.clone()));
    assert!(edit.pending().is_none() && edit.error().is_none());
    let oval = Cut::Oval(Default::default());
    assert!(edit.submit(gem, oval.clone()));
    assert_eq!(gem.cut, oval);
}

#[test]
fn emerald_tiers_are_added_and_removed_once_unticked() {
    let mut h = harness();
    h.run();
    // The built-in scene is an emerald cut with three explicit tiers each way.
    let tiers = |h: &Harness<'static, GemscopeApp>| match &h.state().state.desc.gems[0].cut {
        Cut::Emerald(e) => (e.crown_angles_deg.clone(), e.pavilion_angles_deg.clone()),
        other => panic!("{other:?}"),
    };
    assert_eq!(tiers(&h).0.map(|t| t.len()), Some(3));
    let y = h.get_by_label("Crown tiers").rect().center().y;
    click_on_row(&mut h, "+", y);
    assert_eq!(tiers(&h).0.map(|t| t.len()), Some(4));
    h.get_by_role_and_label(Role::Slider, "Crown tier 4 (°)")
        .set_value_accesskit(20.0);
    h.run();
    assert_eq!(tiers(&h).0.and_then(|t| t.get(3).copied()), Some(20.0));
    assert_eq!(h.state().restarts, 2);
    click_on_row(&mut h, "−", y);
    assert_eq!(tiers(&h).0.map(|t| t.len()), Some(3));
    assert_eq!(h.state().restarts, 3);
    // Ticking "from index" hands the tiers to the index; the sliders show them, disabled.
    click_on_row(&mut h, "from index", y);
    assert_eq!(tiers(&h).0, None);
    h.get_by_role_and_label(Role::Slider, "Crown tier 3 (°)");
    assert!(
        h.query_by_role_and_label(Role::Slider, "Crown tier 4 (°)")
            .is_none()
    );
    assert_eq!(tiers(&h).1.map(|t| t.len()), Some(3), "pavilion untouched");
}

#[test]
fn an_imported_design_is_described_and_can_be_replaced() {
    let mut h = harness();
    h.run();
    drop_file(&mut h, "assets/designs/round-brilliant-96.asc");
    let Cut::Facets(f) = &h.state().state.desc.gems[0].cut else {
        panic!("not imported")
    };
    let text = format!("imported design ({} facets, ", f.planes.len());
    h.get_by_label_contains(&text);
    h.get_by_label_contains("replaces the imported design");
    h.get_by_role_and_label(Role::Slider, "Size (mm)");
    assert!(
        h.query_by_role_and_label(Role::Slider, "Table (% of width)")
            .is_none()
    );
    let restarts = h.state().restarts;
    pick_cut_style(&mut h, "Slab");
    assert!(matches!(h.state().state.desc.gems[0].cut, Cut::Slab(_)));
    assert_eq!(h.state().restarts, restarts + 1);
    h.get_by_role_and_label(Role::Slider, "Thickness (% of width)")
        .set_value_accesskit(20.0);
    h.run();
    let Cut::Slab(s) = &h.state().state.desc.gems[0].cut else {
        panic!()
    };
    assert!((s.thickness - 0.2).abs() < 1e-12, "{}", s.thickness);
    pick_cut_style(&mut h, "Calcite rhomb");
    h.get_by_role_and_label(Role::Slider, "Axis to face (°)")
        .set_value_accesskit(40.0);
    h.run();
    let Cut::Rhombohedron(r) = &h.state().state.desc.gems[0].cut else {
        panic!()
    };
    assert_eq!(r.axis_to_face_deg, 40.0);
}

// ---- Instruments --------------------------------------------------------------------------

use gemscope::scene::description::Instrument;

fn pick(h: &mut Harness<'static, GemscopeApp>, combo: &str, item: &str) {
    h.get_by_role_and_label(Role::ComboBox, combo).click();
    h.run();
    h.get_by_label(item).click();
    // A scene picked may still be loading (the status line's spinner keeps repainting).
    h.run_steps(4);
}

#[test]
fn the_caustics_switch_restarts_with_or_without_light_paths() {
    use gemscope::scene::description::Caustics;
    let mut h = harness();
    h.run();
    assert!(h.state().scene().traced_lights.iter().all(|&t| t));
    // The switch sits low in the panel: bring it into view before opening it.
    h.get_by_role_and_label(Role::ComboBox, "Caustics")
        .scroll_to_me();
    h.run();
    pick(&mut h, "Caustics", "camera paths only");
    assert_eq!(h.state().state.desc.render.caustics, Caustics::Path);
    assert_eq!(h.state().restarts, 1);
    assert!(!h.state().scene().traced_lights.contains(&true));
    pick(&mut h, "Caustics", "also traced from the softboxes");
    assert_eq!(h.state().restarts, 2);
    assert!(h.state().scene().traced_lights.iter().all(|&t| t));
}

/// The slider for the wavelengths that go on past a dispersive refraction restarts the
/// render with the scene's new setting.
#[test]
fn the_wavelength_paths_slider_restarts_the_render() {
    let mut h = harness();
    h.run();
    assert_eq!(h.state().scene().wavelength_paths, 4);
    let slider = h.get_by_role_and_label(Role::Slider, "Wavelengths past dispersion");
    slider.scroll_to_me();
    h.run();
    h.get_by_role_and_label(Role::Slider, "Wavelengths past dispersion")
        .set_value_accesskit(1.0);
    h.run();
    assert_eq!(h.state().state.desc.render.wavelength_paths, 1);
    assert_eq!(h.state().restarts, 1);
    assert_eq!(h.state().scene().wavelength_paths, 1);
}

/// The checkbox for the first facet's reflection restarts the render with the scene's new
/// setting.
#[test]
fn the_first_reflection_checkbox_restarts_the_render() {
    let mut h = harness();
    h.run();
    assert!(h.state().scene().split_reflection);
    h.get_by_label("Follow the first reflection too")
        .scroll_to_me();
    h.run();
    h.get_by_label("Follow the first reflection too").click();
    h.run();
    assert!(!h.state().state.desc.render.split_reflection);
    assert_eq!(h.state().restarts, 1);
    assert!(!h.state().scene().split_reflection);
}

#[test]
fn instrument_controls_drive_the_scene() {
    let mut h = harness();
    h.run();
    pick(&mut h, "Instrument", "polariscope (crossed polarizers)");
    assert_eq!(
        h.state().state.desc.instrument,
        Instrument::Polariscope { turn_deg: 0.0 }
    );
    // The analyzer is crossed with the light table, and the viewer shows it so.
    assert_eq!(h.state().state.desc.camera.polarizer_deg, Some(90.0));
    assert_eq!(h.state().restarts, 1);
    let down = h.state().scene().camera.forward();
    assert!(
        (down.z + 1.0).abs() < 1e-12,
        "looks straight down: {down:?}"
    );
    h.get_by_role_and_label(Role::Slider, "Turn on the polariscope (°)")
        .set_value_accesskit(45.0);
    h.run();
    assert_eq!(
        h.state().state.desc.instrument,
        Instrument::Polariscope { turn_deg: 45.0 }
    );
    assert_eq!(h.state().restarts, 2);
    pick(&mut h, "Instrument", "dichroscope (0° | 90°)");
    assert_eq!(h.state().state.desc.instrument, Instrument::Dichroscope);
    assert!(h.state().scene().models.polarized);
    // Two windows side by side.
    assert_eq!(h.state().displayed_size(), Some([48, 24]));
    pick(&mut h, "Instrument", "none");
    assert_eq!(h.state().state.desc.instrument, Instrument::None);
}

/// The conoscope from the menu: crossed analyzer shown, each pixel a direction, the cone
/// slider and the compensator menu restart with what they set.
#[test]
fn conoscope_controls_drive_the_scene() {
    use gemscope::scene::description::{Compensator, Projection};
    let mut h = harness();
    h.run();
    pick(&mut h, "Instrument", "conoscope (optic figure)");
    assert!(matches!(
        h.state().state.desc.instrument,
        Instrument::Conoscope {
            compensator: None,
            ..
        }
    ));
    assert_eq!(h.state().state.desc.camera.polarizer_deg, Some(90.0));
    let restarts = h.state().restarts;
    let effective = h.state().state.desc.effective().into_owned();
    assert_eq!(effective.camera.projection, Projection::Conoscopic);
    h.get_by_role_and_label(Role::Slider, "Cone half-angle in air (°)")
        .set_value_accesskit(30.0);
    h.run();
    assert!(matches!(
        h.state().state.desc.instrument,
        Instrument::Conoscope { cone_deg, .. } if cone_deg == 30.0
    ));
    assert_eq!(h.state().restarts, restarts + 1);
    pick(&mut h, "Compensator", "first-order red (550 nm)");
    assert!(matches!(
        h.state().state.desc.instrument,
        Instrument::Conoscope {
            compensator: Some(Compensator::FirstOrderRed),
            ..
        }
    ));
    assert_eq!(h.state().restarts, restarts + 2);
    assert!(h.state().scene().models.polarized && h.state().scene().models.spectral);
}

#[test]
fn loupe_renders_a_magnified_window_where_the_cursor_is() {
    let mut h = harness();
    h.run();
    h.get_by_label("Loupe (follows the cursor)").click();
    h.run();
    assert!(h.state().state.loupe);
    h.get_by_role_and_label(Role::Slider, "Loupe zoom (×)")
        .set_value_accesskit(8.0);
    h.run();
    assert_eq!(h.state().state.loupe_zoom, 8.0);
    assert_eq!(
        h.state().restarts,
        0,
        "the loupe never restarts the main render"
    );
    assert!(h.state().loupe_latest().is_none(), "no cursor, no loupe");
    // Hover the middle of the image (the central panel, right of the 330 px controls).
    h.hover_at(egui::pos2(665.0, 520.0));
    h.run();
    let snap = h.state().loupe_latest().expect("the loupe rendered");
    assert_eq!(snap.width, gemscope::app::LOUPE_SIZE);
    let crop = snap.scene.desc.camera.crop.expect("a crop window");
    assert_eq!(crop.zoom, 8.0);
    assert_eq!((crop.full_width, crop.full_height), (24, 24));
    let (x, y) = h
        .state()
        .state
        .probe
        .expect("the probe follows the cursor too");
    let centre = (crop.x0 + 80.0 / 8.0, crop.y0 + 80.0 / 8.0);
    assert_eq!(centre, (x as f64 + 0.5, y as f64 + 0.5));
    assert_eq!(h.state().restarts, 0);
}

// ---- Offline export -------------------------------------------------------------------------

#[test]
fn export_at_resolution_runs_beside_the_ui_and_a_sequence_can_be_cancelled() {
    let dir = tempfile::tempdir().expect("tmp");
    let mut h = harness();
    h.run();
    h.get_by_label("Export…").click();
    h.run();
    for (label, v) in [
        ("Width (px)", 40.0),
        ("Height (px)", 30.0),
        ("Samples per pixel", 2.0),
    ] {
        h.get_by_role_and_label(Role::SpinButton, label)
            .set_value_accesskit(v);
        h.run();
    }
    let o = &h.state().state.offline;
    assert_eq!((o.width, o.height, o.spp), (40, 30, 2));
    let path = dir.path().join("big.png");
    h.state_mut().state.export_path = path.display().to_string();
    h.get_by_label("Render and save").click();
    h.run();
    // So small an export may be done by the next frame on a busy machine; the long sequence
    // below shows the job running beside the UI.
    for _ in 0..600 {
        if h.state().job.is_none() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
        h.run();
    }
    let msg = h.state().state.message.clone().unwrap_or_default();
    assert!(msg.starts_with("saved"), "{msg}");
    let img = image::open(&path).expect("decodes");
    assert_eq!((img.width(), img.height()), (40, 30));
    assert_eq!(h.state().restarts, 0, "exporting never restarts the view");
    // A long sequence, cancelled: it says so, and no frame is half written.
    h.state_mut().state.offline.spp = 100_000;
    h.state_mut().state.offline.dir = dir.path().join("frames").display().to_string();
    h.get_by_label("Render sequence").click();
    h.run();
    assert!(h.state().job.is_some(), "the export runs in the background");
    h.get_by_label("Cancel export").click();
    for _ in 0..600 {
        h.run();
        if h.state().job.is_none() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let msg = h.state().state.message.clone().unwrap_or_default();
    assert!(msg.contains("cancelled"), "{msg}");
    let frames = std::fs::read_dir(dir.path().join("frames"))
        .expect("dir")
        .count();
    assert_eq!(frames, 0);
}

// ---- Presets: the scene picker and saved materials -----------------------------------------

#[test]
fn scene_picker_opens_a_shipped_scene() {
    let mut h = harness();
    h.run();
    assert!(
        h.state().state.scene_files.len() >= 9,
        "{:?}",
        h.state().state.scene_files
    );
    pick(&mut h, "Scene", "diamond");
    finish_loading(&mut h);
    let src = h.state().state.source.clone().expect("opened");
    assert!(src.ends_with("scenes/diamond.toml"), "{}", src.display());
    assert!((h.state().state.desc.gems[0].material.n_o - 2.417).abs() < 0.01);
}

#[test]
fn a_material_saved_from_the_viewer_comes_back_from_the_library() {
    let dir = tempfile::tempdir().expect("tmp");
    let mut h = harness();
    h.state_mut().use_library(dir.path());
    h.run();
    h.get_by_role_and_label(Role::Slider, "n_o")
        .set_value_accesskit(1.9);
    h.run();
    h.get_by_role_and_label(Role::TextInput, "Save as").focus();
    h.run();
    h.get_by_role_and_label(Role::TextInput, "Save as")
        .type_text("my stone");
    h.run();
    h.get_by_label("Save material").click();
    h.run();
    assert_eq!(h.state().state.material_name, "my stone");
    let text = std::fs::read_to_string(dir.path().join("materials.toml")).expect("saved");
    assert!(text.contains("my stone") && text.contains("1.9"), "{text}");
    // Another stone, then the saved one from the preset list.
    h.get_by_role_and_label(Role::Slider, "n_o")
        .set_value_accesskit(1.5);
    h.run();
    pick(&mut h, "Material preset", "my stone (saved)");
    assert_eq!(h.state().scene().gems[0].material.n_o, 1.9);
    // A second viewer reads it back.
    let mut other = app();
    other.use_library(dir.path());
    assert_eq!(
        other.state.library.expect("lib").entries[0].name,
        "my stone"
    );
}

#[test]
fn frame_time_percentiles_use_the_nearest_rank() {
    use gemscope::app::percentile;
    let v: Vec<f64> = (1..=100).map(f64::from).collect();
    assert_eq!(percentile(v.iter().copied(), 99.0), Some(99.0));
    assert_eq!(percentile(v.iter().copied(), 50.0), Some(50.0));
    assert_eq!(percentile(v.iter().copied(), 100.0), Some(100.0));
    assert_eq!(percentile([f64::NAN, 3.0], 0.0), Some(3.0));
    assert_eq!(percentile([], 99.0), None);
}

/// A file opens on its own thread: until it is ready the current scene keeps rendering and the
/// status line says what is being opened, with Cancel; a cancelled load changes nothing. The
/// slow file is a named pipe, whose reader waits until the test writes the scene into it.
#[test]
fn files_open_in_the_background_and_can_be_cancelled() {
    let dir = tempfile::tempdir().expect("tmp");
    let pipe = dir.path().join("slow.toml");
    let made = std::process::Command::new("mkfifo")
        .arg(&pipe)
        .status()
        .expect("mkfifo");
    assert!(made.success());
    let pipe_source = std::path::PathBuf::from("scenes/diamond.toml");
    let scene = std::fs::read_to_string(&pipe_source).expect("scene");
    let feed = |pipe: std::path::PathBuf, scene: String| {
        std::thread::spawn(move || std::fs::write(pipe, scene).expect("feed"))
    };
    let mut h = harness();
    h.run();
    // Opened and fed: the new scene replaces the old one only once it is built.
    h.state_mut().open(&pipe);
    h.run_steps(2);
    assert_eq!(h.state().restarts, 0, "the current scene keeps rendering");
    h.get_by_label_contains("slow.toml: reading");
    feed(pipe.clone(), scene.clone()).join().expect("fed");
    finish_loading(&mut h);
    // Drawing the controls leaves the file's values as they are (n = 2.41726 has more
    // decimals than its slider shows; the 1 000-bounce cap is beyond the slider's old range).
    h.run();
    let mut want = gemscope::scene::load_desc(&pipe_source, &[]).expect("scene");
    gemscope::scene::instruments::explicit_analyzer(&mut want);
    assert_eq!(h.state().state.desc, want);
    assert_eq!(h.state().restarts, 1);
    assert!((h.state().scene().gems[0].material.n_o - 2.417).abs() < 0.01);
    // Opened, cancelled from the status line, then fed: nothing changes.
    h.state_mut().open(&pipe);
    h.run_steps(2);
    h.get_by_label("Cancel").click();
    h.run_steps(2);
    let other = scene.replace("2.417", "1.9");
    feed(pipe.clone(), other).join().expect("fed");
    finish_loading(&mut h);
    assert_eq!(h.state().restarts, 1);
    assert!((h.state().scene().gems[0].material.n_o - 2.417).abs() < 0.01);
    let msg = h.state().state.message.clone().unwrap_or_default();
    assert!(msg.contains("cancelled"), "{msg}");
}

/// With the polarizer off and an isotropic stone, the polarization views show the stone's
/// polarization, not zero: `auto` transports polarized light for every scene with a stone and
/// says why in the model list the viewer shows.
#[test]
fn polarization_views_of_an_isotropic_stone_are_not_zero() {
    let mut d = default_desc();
    d.render.width = 24;
    d.render.height = 24;
    d.camera.polarizer_deg = None;
    let m = &mut d.gems[0].material;
    m.n_e = m.n_o;
    m.alpha_e_per_mm = m.alpha_o_per_mm;
    let mut h = Harness::builder()
        .with_size(egui::vec2(1000.0, 1100.0))
        .build_ui_state(
            |ui, app: &mut GemscopeApp| app.frame(ui),
            GemscopeApp::new_inline(d).expect("app"),
        );
    h.state_mut().state.view = gemscope::render::views::ViewMode::S1;
    h.run();
    let reasons = h.state().scene().model_reasons.join("\n");
    assert!(reasons.contains("polarization: on (a stone"), "{reasons}");
    let snap = h.state().latest().expect("snapshot");
    let s1: f64 = snap.stokes.iter().map(|p| f64::from(p[1]).abs()).sum();
    assert!(s1 > 0.0, "S1 is zero everywhere");
}
