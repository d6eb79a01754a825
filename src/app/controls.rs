//! The side panel's controls.

use eframe::egui;

use crate::optics::absorption::{alpha_for_transmittance, transmittance};
use crate::render::views::ViewMode;
use crate::scene::SceneDesc;
use crate::scene::description::{
    AbsorptionSwitch, Caustics, Coherence, ColourSwitch, Compensator, CrystalSwitch, DomeModel,
    Instrument, MaterialDesc, Switch, Tone,
};
use crate::scene::library::Library;

use super::dialogs::Purpose;
use super::screen::RENDER_SCALES;
use super::{Command, ViewerState, cut_panel};

/// Sliders; true if a parameter that affects the render changed. The buttons push commands.
pub(super) fn show(
    ui: &mut egui::Ui,
    state: &mut ViewerState,
    reasons: &[String],
    commands: &mut Vec<Command>,
    undo_redo: [bool; 2],
) -> bool {
    header(ui, state, commands, undo_redo);
    ui.separator();
    let mut changed = stone(ui, state, commands);
    ui.separator();
    changed |= polarizer_and_view(ui, state, commands);
    ui.separator();
    changed |= instruments(ui, state);
    ui.separator();
    changed |= model(ui, &mut state.desc, reasons);
    ui.separator();
    changed |= light_and_render(ui, &mut state.desc);
    changed
}

/// The title, the buttons that act on the whole viewer, and the scene picker.
fn header(
    ui: &mut egui::Ui,
    state: &ViewerState,
    commands: &mut Vec<Command>,
    [can_undo, can_redo]: [bool; 2],
) {
    ui.heading("gemscope");
    ui.horizontal(|ui| {
        for (label, key, can, command) in [
            ("Undo", "Ctrl+Z", can_undo, Command::Undo),
            ("Redo", "Ctrl+Shift+Z", can_redo, Command::Redo),
        ] {
            if ui
                .add_enabled(can, egui::Button::new(label))
                .on_hover_text(key)
                .clicked()
            {
                commands.push(command);
            }
        }
        if ui
            .button("Save scene…")
            .on_hover_text("Ctrl+Shift+S: the scene as edited, as TOML")
            .clicked()
        {
            commands.push(Command::AskDialog(Purpose::SaveScene));
        }
    });
    ui.horizontal(|ui| {
        if ui.button("Export…").on_hover_text("Ctrl+S").clicked() {
            commands.push(Command::ShowExportDialog);
        }
        if ui.button("Reset view").clicked() {
            commands.push(Command::ResetView);
        }
        if ui
            .button("Open…")
            .on_hover_text("Ctrl+O, or drop a file")
            .clicked()
        {
            commands.push(Command::AskDialog(Purpose::Open));
        }
        if ui
            .button("Defaults")
            .on_hover_text("Reset to the built-in scene and settings")
            .clicked()
        {
            commands.push(Command::ResetToDefaults);
        }
    });
    ui.small("Drag: rotate the stone · wheel: zoom · double-click or R: reset · P: polarizer · space: pause · click: pin the probe");
    if !state.scene_files.is_empty() {
        let current = state
            .source
            .as_ref()
            .and_then(|p| p.file_stem())
            .map_or("built-in tourmaline".to_string(), |s| {
                s.to_string_lossy().into_owned()
            });
        egui::ComboBox::from_label("Scene")
            .selected_text(current)
            .show_ui(ui, |ui| {
                for p in &state.scene_files {
                    let name = p.file_stem().map_or_else(
                        || p.display().to_string(),
                        |s| s.to_string_lossy().into_owned(),
                    );
                    if ui.selectable_label(false, name).clicked() {
                        commands.push(Command::Open(p.clone()));
                    }
                }
            });
    }
}

/// The first stone: its material, optic axis, size and cut.
fn stone(ui: &mut egui::Ui, state: &mut ViewerState, commands: &mut Vec<Command>) -> bool {
    let Some(gem) = state.desc.gems.first_mut() else {
        return false;
    };
    ui.label("Stone");
    let mut changed = material_presets(ui, &mut gem.material, state.library.as_ref());
    saved_materials(
        ui,
        state.library.as_ref(),
        state.library_error.as_deref(),
        &mut state.material_name,
        commands,
    );
    changed |= indices_and_absorption(ui, &mut gem.material, &mut state.colour_path_mm);
    changed |= optic_axis(ui, &mut gem.material);
    changed |= ui
        .add(slider(&mut gem.size_mm, 1.0..=40.0, "Size (mm)").logarithmic(true))
        .changed();
    changed |= cut_panel::show(ui, gem, &mut state.cut_edit);
    changed
}

/// The preset materials and the user's saved ones; true if one was picked.
fn material_presets(ui: &mut egui::Ui, m: &mut MaterialDesc, library: Option<&Library>) -> bool {
    let mut changed = false;
    egui::ComboBox::from_label("Material preset")
        .selected_text("choose…")
        .height(600.0)
        .show_ui(ui, |ui| {
            for p in crate::scene::presets::ALL {
                if ui
                    .selectable_label(false, p.name)
                    .on_hover_text(p.source)
                    .clicked()
                {
                    p.apply(m);
                    changed = true;
                }
            }
            if let Some(lib) = library
                && !lib.entries.is_empty()
            {
                ui.separator();
                for e in &lib.entries {
                    if ui
                        .selectable_label(false, format!("{} (saved)", e.name))
                        .on_hover_text(lib.path.display().to_string())
                        .clicked()
                    {
                        e.apply(m);
                        changed = true;
                    }
                }
            }
        });
    changed
}

/// "Save as" and "Save material", or why the saved materials cannot be used.
fn saved_materials(
    ui: &mut egui::Ui,
    library: Option<&Library>,
    error: Option<&str>,
    name: &mut String,
    commands: &mut Vec<Command>,
) {
    if library.is_some() {
        ui.horizontal(|ui| {
            let l = ui.label("Save as");
            ui.add(egui::TextEdit::singleline(name).desired_width(120.0))
                .labelled_by(l.id);
            if ui.button("Save material").clicked() {
                commands.push(Command::SaveMaterial { name: name.clone() });
            }
        });
    } else if let Some(e) = error {
        ui.colored_label(ui.visuals().warn_fg_color, format!("saved materials: {e}"));
    }
}

/// The refractive indices and the absorption of the o and e rays, with the colour a path of
/// `path_mm` has for each: pick a colour and α follows per channel (α = −ln c / d).
fn indices_and_absorption(ui: &mut egui::Ui, m: &mut MaterialDesc, path_mm: &mut f64) -> bool {
    let mut changed = false;
    changed |= ui
        .add(slider(&mut m.n_o, 1.0..=3.0, "n_o").max_decimals(4))
        .changed();
    changed |= ui
        .add(slider(&mut m.n_e, 1.0..=3.0, "n_e").max_decimals(4))
        .changed();
    ui.add(slider(path_mm, 0.5..=50.0, "Colour path (mm)").logarithmic(true))
        .on_hover_text("The path length the colour buttons below show and set (display only)");
    for (label, alpha) in [
        ("α_o", &mut m.alpha_o_per_mm),
        ("α_e", &mut m.alpha_e_per_mm),
    ] {
        for (i, ch) in ["R", "G", "B"].iter().enumerate() {
            changed |= ui
                .add(
                    slider(&mut alpha[i], ALPHA_RANGE, &format!("{label} {ch} (1/mm)"))
                        .logarithmic(true)
                        .smallest_positive(1e-3),
                )
                .changed();
        }
        changed |= colour_button(ui, label, alpha, *path_mm);
    }
    changed
}

/// The absorption sliders' range (1/mm).
const ALPHA_RANGE: std::ops::RangeInclusive<f64> = 0.0..=20.0;

/// The colour a path of `path_mm` has for one absorption triple, as a colour picker; true if
/// a colour was picked (α then follows it).
fn colour_button(ui: &mut egui::Ui, label: &str, alpha: &mut [f64; 3], path_mm: f64) -> bool {
    let mut c = alpha.map(|a| transmittance(a, path_mm) as f32);
    ui.horizontal(|ui| {
        let r = egui::color_picker::color_edit_button_rgb(ui, &mut c).on_hover_text(
            "The colour seen through this path (linear sRGB); pick one and α follows per channel",
        );
        ui.small(format!("{label}: colour of a {path_mm:.3} mm path"));
        if r.changed() {
            *alpha = alpha_from_colour(c, path_mm);
        }
        r.changed()
    })
    .inner
}

/// α per channel for the colour `c` (linear, 0–1) of a path of `path_mm`, within the sliders'
/// range (a black channel takes the range's top).
pub fn alpha_from_colour(c: [f32; 3], path_mm: f64) -> [f64; 3] {
    c.map(|v| {
        alpha_for_transmittance(f64::from(v), path_mm)
            .clamp(*ALPHA_RANGE.start(), *ALPHA_RANGE.end())
    })
}

/// The direction of the optic axis in the stone.
fn optic_axis(ui: &mut egui::Ui, m: &mut MaterialDesc) -> bool {
    let mut changed = false;
    changed |= ui
        .add(slider(&mut m.axis_polar_deg, 0.0..=180.0, "Axis polar (°)"))
        .changed();
    changed |= ui
        .add(slider(
            &mut m.axis_azimuth_deg,
            -180.0..=180.0,
            "Axis azimuth (°)",
        ))
        .changed();
    changed
}

/// The polarizer in front of the lens, and the view of the Stokes film.
fn polarizer_and_view(
    ui: &mut egui::Ui,
    state: &mut ViewerState,
    commands: &mut Vec<Command>,
) -> bool {
    let mut changed = false;
    let d = &mut state.desc;
    ui.label("Polarizer (display only: turning it never restarts)");
    let mut on = d.camera.polarizer_deg.is_some();
    if ui
        .checkbox(&mut on, "Polarizer in front of the lens")
        .changed()
    {
        d.camera.polarizer_deg = on.then_some(state.polarizer_angle);
        // Switching the filter on may switch the auto model to polarized transport.
        changed = true;
    }
    let angle = ui.add(slider(
        &mut state.polarizer_angle,
        0.0..=180.0,
        "Polarizer angle (°)",
    ));
    if angle.changed() && d.camera.polarizer_deg.is_some() {
        d.camera.polarizer_deg = Some(state.polarizer_angle);
    }
    let views: Vec<(ViewMode, &str)> = ViewMode::ALL.iter().map(|v| (*v, v.label())).collect();
    // Display only: never restarts.
    combo(ui, "View", &mut state.view, &views);
    ui.checkbox(&mut state.denoised_view, "Denoise while the image is young")
        .on_hover_text(
            "An edge-aware filter guided by facets and the printed floor; it fades out as \
             samples accumulate. Exports and the pixel probe stay raw.",
        );
    let hold = if state.comparing {
        "Release the held image"
    } else {
        "Hold for before/after"
    };
    if ui
        .button(hold)
        .on_hover_text(
            "Keeps this image on the left of a divider you can drag; changes show on the right",
        )
        .clicked()
    {
        commands.push(Command::ToggleComparison);
    }
    if state.fit_window {
        let scales: Vec<(f32, &str)> = RENDER_SCALES.to_vec();
        changed |= combo(ui, "Render scale", &mut state.render_scale, &scales);
    }
    changed
}

/// The polariscope or dichroscope, and the loupe.
fn instruments(ui: &mut egui::Ui, state: &mut ViewerState) -> bool {
    let mut changed = false;
    let d = &mut state.desc;
    ui.label("Instruments");
    let mut kind = match d.instrument {
        Instrument::None => 0,
        Instrument::Polariscope { .. } => 1,
        Instrument::Dichroscope => 2,
        Instrument::Conoscope { .. } => 3,
    };
    if combo(
        ui,
        "Instrument",
        &mut kind,
        &[
            (0, "none"),
            (1, "polariscope (crossed polarizers)"),
            (2, "dichroscope (0° | 90°)"),
            (3, "conoscope (optic figure)"),
        ],
    ) {
        // The polariscope and the conoscope: the analyzer crossed with the light table's
        // polarizer, and shown as such.
        if matches!(kind, 1 | 3) && d.camera.polarizer_deg.is_none() {
            let crossed = crate::scene::instruments::CROSSED_ANALYZER_DEG;
            state.polarizer_angle = crossed;
            d.camera.polarizer_deg = Some(crossed);
        }
        d.instrument = match kind {
            1 => Instrument::Polariscope { turn_deg: 0.0 },
            2 => Instrument::Dichroscope,
            3 => Instrument::Conoscope {
                cone_deg: 60.0,
                compensator: None,
            },
            _ => Instrument::None,
        };
        changed = true;
    }
    if let Instrument::Conoscope {
        cone_deg,
        compensator,
    } = &mut d.instrument
    {
        changed |= ui
            .add(slider(cone_deg, 5.0..=80.0, "Cone half-angle in air (°)"))
            .on_hover_text("Each pixel is one direction; the edge of the disc is this angle")
            .changed();
        let mut c = match compensator {
            None => 0,
            Some(Compensator::FirstOrderRed) => 1,
            Some(Compensator::QuarterWave) => 2,
        };
        if combo(
            ui,
            "Compensator",
            &mut c,
            &[
                (0, "none"),
                (1, "first-order red (550 nm)"),
                (2, "quarter-wave mica"),
            ],
        ) {
            *compensator = match c {
                1 => Some(Compensator::FirstOrderRed),
                2 => Some(Compensator::QuarterWave),
                _ => None,
            };
            changed = true;
        }
    }
    if let Instrument::Polariscope { turn_deg } = &mut d.instrument {
        changed |= ui
            .add(slider(
                turn_deg,
                -180.0..=180.0,
                "Turn on the polariscope (°)",
            ))
            .on_hover_text(
                "Or drag the image sideways; a doubly refracting stone goes dark every 90°",
            )
            .changed();
    }
    ui.checkbox(&mut state.loupe, "Loupe (follows the cursor)")
        .on_hover_text("A magnified inset; the main image pauses while it refines");
    if state.loupe {
        ui.add(slider(&mut state.loupe_zoom, 2.0..=16.0, "Loupe zoom (×)").logarithmic(true));
    }
    changed
}

/// The switches of the transport model, and the models that run.
fn model(ui: &mut egui::Ui, d: &mut SceneDesc, reasons: &[String]) -> bool {
    let mut changed = false;
    ui.label("Model");
    changed |= combo(
        ui,
        "Polarization",
        &mut d.render.polarization,
        &[
            (Switch::Auto, "auto"),
            (Switch::On, "on (Mueller)"),
            (Switch::Off, "off (scalar)"),
        ],
    );
    changed |= combo(
        ui,
        "Colour",
        &mut d.render.colour,
        &[
            (ColourSwitch::Auto, "auto"),
            (ColourSwitch::Rgb, "RGB"),
            (ColourSwitch::Spectral, "spectral"),
        ],
    );
    changed |= combo(
        ui,
        "Crystal",
        &mut d.render.crystal,
        &[
            (CrystalSwitch::Auto, "auto"),
            (CrystalSwitch::IsotropicMean, "isotropic, mean n"),
            (CrystalSwitch::OrdinaryOnly, "ordinary only (seed)"),
            (CrystalSwitch::Full, "full o/e"),
        ],
    );
    changed |= combo(
        ui,
        "Absorption",
        &mut d.render.absorption,
        &[
            (AbsorptionSwitch::Auto, "auto"),
            (AbsorptionSwitch::Isotropic, "isotropic"),
            (AbsorptionSwitch::Pleochroic, "pleochroic"),
        ],
    );
    if let Some(g) = d.gems.first_mut() {
        changed |= combo(
            ui,
            "Plate optics",
            &mut g.coherence,
            &[
                (Coherence::Auto, "auto"),
                (Coherence::Thick, "thick: o and e rays"),
                (Coherence::Thin, "thin: coherent retarder"),
            ],
        );
    }
    ui.label("Running:");
    for r in reasons {
        ui.small(r);
    }
    changed
}

/// The lighting, the bounce limit, the rock and the exposure.
fn light_and_render(ui: &mut egui::Ui, d: &mut SceneDesc) -> bool {
    let mut changed = false;
    ui.label("Light and render");
    changed |= ui
        .add(slider(
            &mut d.lighting.rotation_deg,
            -180.0..=180.0,
            "Light rotation (°)",
        ))
        .changed();
    changed |= ui
        .add(slider(&mut d.render.max_depth, 1..=100_000, "Max bounces").logarithmic(true))
        .changed();
    changed |= combo(
        ui,
        "Caustics",
        &mut d.render.caustics,
        &[
            (Caustics::Light, "also traced from the softboxes"),
            (Caustics::Path, "camera paths only"),
        ],
    );
    changed |= ui
        .add(slider(
            &mut d.render.wavelength_paths,
            1..=4,
            "Wavelengths past dispersion",
        ))
        .on_hover_text(
            "How many of a path's four wavelengths go on past a dispersive refraction, \
             each as its own path: 4 makes a diamond's fire clean sooner, 1 is the cheapest \
             per sample",
        )
        .changed();
    changed |= ui
        .checkbox(
            &mut d.render.split_reflection,
            "Follow the first reflection too",
        )
        .on_hover_text(
            "Where the camera first sees a facet, follow both its reflection and its \
             refraction: the softboxes' reflections on the table are clean after a few \
             samples",
        )
        .changed();
    changed |= combo(
        ui,
        "Ways out of a stone",
        &mut d.render.split_exits,
        &[
            (Switch::Auto, "auto (index ≥ 2)"),
            (Switch::On, "followed beside the reflection"),
            (Switch::Off, "one chosen by Fresnel"),
        ],
    );
    changed |= combo(
        ui,
        "Dome",
        &mut d.lighting.dome.model,
        &[
            (DomeModel::Gradient, "studio gradient"),
            (DomeModel::Iso, "ISO (uniform)"),
            (DomeModel::Cos, "COS (cosine from the zenith)"),
        ],
    );
    changed |= ui
        .add(slider(
            &mut d.lighting.dome.head_shadow_deg,
            0.0..=45.0,
            "Head shadow (°)",
        ))
        .changed();
    changed |= ui
        .add(slider(&mut d.camera.rock_deg, -30.0..=30.0, "Rock (°)"))
        .changed();
    // Exposure and the display transform are display-only: they never restart the render.
    ui.add(slider(
        &mut d.render.exposure_ev,
        -8.0..=8.0,
        "Exposure (EV)",
    ));
    combo(
        ui,
        "Highlights",
        &mut d.render.tone,
        &[
            (Tone::Clip, "clip each channel"),
            (Tone::Compress, "compress (hue kept, to white)"),
        ],
    );
    changed
}

/// A slider over the range a control allows: edits stay inside it, and a value already
/// outside it or finer than its decimals (from a file) is shown as it is, never silently
/// rewritten by being drawn (egui's default clamps and rounds on every frame).
pub(super) fn slider<'a, T: egui::emath::Numeric>(
    value: &'a mut T,
    range: std::ops::RangeInclusive<T>,
    label: &str,
) -> egui::Slider<'a> {
    egui::Slider::new(value, range)
        .text(label)
        .clamping(egui::SliderClamping::Edits)
}

pub(super) fn combo<T: PartialEq + Copy>(
    ui: &mut egui::Ui,
    label: &str,
    value: &mut T,
    options: &[(T, &str)],
) -> bool {
    let mut changed = false;
    let current = options
        .iter()
        .find(|(v, _)| v == value)
        .map_or("?", |(_, n)| n);
    egui::ComboBox::from_label(label)
        .selected_text(current)
        .show_ui(ui, |ui| {
            for (v, name) in options {
                if ui.selectable_label(v == value, *name).clicked() && v != value {
                    *value = *v;
                    changed = true;
                }
            }
        });
    changed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_picked_colour_sets_alpha_per_channel() {
        let a = alpha_from_colour([1.0, 0.5, 0.0], 5.0);
        assert_eq!(a[0], 0.0);
        assert!((a[1] - 2f64.ln() / 5.0).abs() < 1e-7, "{a:?}");
        assert_eq!(a[2], 20.0, "black is the top of the range");
        let back = a.map(|x| transmittance(x, 5.0));
        assert!((back[1] - 0.5).abs() < 1e-7);
    }
}
