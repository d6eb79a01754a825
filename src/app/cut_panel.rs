//! The "Cut" section: a style picker and the proportions of the first stone's cut.
//!
//! The sliders edit the cut structs' own fields, in the ranges their generators accept; angles a
//! design leaves out (`None`) follow the stone's index and are shown resolved by the structs' own
//! functions ([`RoundBrilliant::angles`], [`EmeraldCut::tiers`], [`FancyBrilliant::resolved`]).
//! An edit is applied to the scene only if the cut still builds; otherwise it is kept here (the
//! sliders show it, so it can be moved back) with the reason, and the render goes on with the
//! last cut that built.

use eframe::egui;

use super::controls::slider;
use crate::geometry::cuts::{Cut, EmeraldCut, Facets, MeshCut, Rhombohedron, RoundBrilliant, Slab};
use crate::geometry::shaped_brilliants::{FancyBrilliant, Outline};
use crate::scene::description::GemDesc;

/// What the "Cut" section remembers between frames.
#[derive(Debug, Default)]
pub struct CutEdit {
    /// An edited cut that does not build, with the scene's cut it was edited from (a different
    /// scene cut means the scene was replaced, and the edit is dropped).
    pending: Option<(Cut, Cut)>,
    /// The last cut checked, the index it was checked at, and why it does not build.
    checked: Option<(Cut, f64, Option<String>)>,
}

impl CutEdit {
    /// The edited cut that is not applied because it does not build.
    pub fn pending(&self) -> Option<&Cut> {
        self.pending.as_ref().map(|(c, _)| c)
    }

    /// Why the cut the sliders show does not build, if it does not.
    pub fn error(&self) -> Option<&str> {
        self.checked.as_ref().and_then(|(_, _, e)| e.as_deref())
    }

    /// The cut the sliders show for `gem`: the pending edit, or the scene's cut.
    pub fn shown(&mut self, gem: &GemDesc) -> Cut {
        if self
            .pending
            .as_ref()
            .is_some_and(|(_, base)| *base != gem.cut)
        {
            self.pending = None;
        }
        match &self.pending {
            Some((c, _)) => c.clone(),
            None => gem.cut.clone(),
        }
    }

    /// Offers `cut` (as edited) for the first stone: it replaces the scene's cut if it builds
    /// at the stone's index, and is kept as pending otherwise. True if the scene's cut changed
    /// (the render must restart).
    pub fn submit(&mut self, gem: &mut GemDesc, cut: Cut) -> bool {
        let n = gem.material.lowest_index();
        let fresh = self
            .checked
            .as_ref()
            .is_some_and(|(c, m, _)| *c == cut && m.to_bits() == n.to_bits());
        if !fresh {
            // What the scene build does with it (a mesh need not be convex).
            let error = cut.shape(n).err().map(|e| e.to_string());
            self.checked = Some((cut.clone(), n, error));
        }
        if self.error().is_some() {
            self.pending = (cut != gem.cut).then(|| (cut, gem.cut.clone()));
            false
        } else {
            self.pending = None;
            if cut == gem.cut {
                false
            } else {
                gem.cut = cut;
                true
            }
        }
    }
}

/// The styles the picker offers, in its order.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Style {
    Emerald,
    Round,
    Oval,
    Cushion,
    Pear,
    Slab,
    Rhomb,
    Imported,
}

const STYLES: [(Style, &str); 7] = [
    (Style::Emerald, "Emerald (step)"),
    (Style::Round, "Round brilliant"),
    (Style::Oval, "Oval"),
    (Style::Cushion, "Cushion"),
    (Style::Pear, "Pear"),
    (Style::Slab, "Slab"),
    (Style::Rhomb, "Calcite rhomb"),
];

fn style_of(cut: &Cut) -> Style {
    match cut {
        Cut::Emerald(_) => Style::Emerald,
        Cut::RoundBrilliant(_) => Style::Round,
        Cut::Oval(_) => Style::Oval,
        Cut::Cushion(_) => Style::Cushion,
        Cut::Pear(_) => Style::Pear,
        Cut::Slab(_) => Style::Slab,
        Cut::Rhombohedron(_) => Style::Rhomb,
        Cut::Facets(_) | Cut::Mesh(_) => Style::Imported,
    }
}

/// A style's default design (an imported one has none).
fn default_cut(style: Style) -> Option<Cut> {
    Some(match style {
        Style::Emerald => Cut::Emerald(EmeraldCut::default()),
        Style::Round => Cut::RoundBrilliant(RoundBrilliant::default()),
        Style::Oval => Cut::Oval(FancyBrilliant::default()),
        Style::Cushion => Cut::Cushion(FancyBrilliant::default()),
        Style::Pear => Cut::Pear(FancyBrilliant::default()),
        Style::Slab => Cut::Slab(Slab::default()),
        Style::Rhomb => Cut::Rhombohedron(Rhombohedron::default()),
        Style::Imported => return None,
    })
}

/// The collapsing "Cut" section for the first stone; true if its cut changed and the render
/// must restart.
pub fn show(ui: &mut egui::Ui, gem: &mut GemDesc, edit: &mut CutEdit) -> bool {
    egui::CollapsingHeader::new("Cut")
        .default_open(true)
        // Unindented: the sliders line up with the stone's above, and the rows with a "from
        // index" box keep room for their slider.
        .show_unindented(ui, |ui| {
            let n = gem.material.lowest_index();
            if edit.pending.is_none() && matches!(gem.cut, Cut::Facets(_) | Cut::Mesh(_)) {
                // No sliders: the design (possibly a large mesh) is neither copied nor checked
                // each frame; only the picker can replace it.
                edit.checked = None;
                let picked = pick_style(ui, &gem.cut);
                match &gem.cut {
                    Cut::Facets(c) => imported(ui, c),
                    Cut::Mesh(m) => imported_mesh(ui, m),
                    _ => {}
                }
                critical_angle_line(ui, &gem.cut, n);
                return picked.is_some_and(|c| edit.submit(gem, c));
            }
            let mut cut = edit.shown(gem);
            if let Some(c) = pick_style(ui, &cut) {
                cut = c;
            }
            match &mut cut {
                Cut::Emerald(c) => emerald(ui, c, n),
                Cut::RoundBrilliant(c) => round(ui, c, n),
                Cut::Oval(c) => shaped_brilliant(ui, c, Outline::Oval, n),
                Cut::Cushion(c) => shaped_brilliant(ui, c, Outline::Cushion, n),
                Cut::Pear(c) => shaped_brilliant(ui, c, Outline::Pear, n),
                Cut::Slab(c) => slab(ui, c),
                Cut::Rhombohedron(c) => rhomb(ui, c),
                Cut::Facets(c) => imported(ui, c),
                Cut::Mesh(m) => imported_mesh(ui, m),
            }
            critical_angle_line(ui, &cut, n);
            let changed = edit.submit(gem, cut);
            if let Some(e) = edit.error() {
                ui.colored_label(
                    ui.visuals().error_fg_color,
                    format!("not applied: {e} (the render keeps the last cut that built)"),
                );
            }
            changed
        })
        .body_returned
        .unwrap_or(false)
}

/// The "Cut style" picker: the default design of the style picked, if one was.
fn pick_style(ui: &mut egui::Ui, cut: &Cut) -> Option<Cut> {
    let mut style = style_of(cut);
    let mut options = STYLES.to_vec();
    if style == Style::Imported {
        options.push((Style::Imported, "imported design"));
    }
    if super::controls::combo(ui, "Cut style", &mut style, &options) {
        default_cut(style)
    } else {
        None
    }
}

fn imported(ui: &mut egui::Ui, c: &Facets) {
    let source = if c.source.is_empty() {
        String::new()
    } else {
        format!(", {}", c.source)
    };
    ui.label(format!(
        "imported design ({} facets{source})",
        c.planes.len()
    ));
    replace_warning(ui);
}

fn imported_mesh(ui: &mut egui::Ui, m: &MeshCut) {
    let file = if m.file.is_empty() {
        String::new()
    } else {
        format!(", {}", m.file)
    };
    ui.label(format!(
        "imported mesh ({} triangles{file})",
        m.triangles.len()
    ));
    replace_warning(ui);
}

fn replace_warning(ui: &mut egui::Ui) {
    ui.colored_label(
        ui.visuals().warn_fg_color,
        "picking a style replaces the imported design (open the file again to get it back)",
    );
}

/// The critical angle of the stone and, where the cut has a pavilion, whether its main angle
/// clears it.
fn critical_angle_line(ui: &mut egui::Ui, cut: &Cut, n: f64) {
    let pavilion = match cut {
        Cut::Emerald(c) => c.tiers(n).1.into_iter().reduce(f64::min),
        Cut::RoundBrilliant(c) => Some(c.angles(n).1),
        Cut::Oval(c) => Some(c.resolved(Outline::Oval, n).pavilion),
        Cut::Cushion(c) => Some(c.resolved(Outline::Cushion, n).pavilion),
        Cut::Pear(c) => Some(c.resolved(Outline::Pear, n).pavilion),
        Cut::Slab(_) | Cut::Rhombohedron(_) | Cut::Facets(_) | Cut::Mesh(_) => None,
    };
    ui.horizontal_wrapped(|ui| {
        if !(n > 1.0) {
            ui.small(format!("no critical angle (n = {n:.3})"));
            return;
        }
        let critical = (1.0 / n).asin().to_degrees();
        ui.small(format!("critical angle {critical:.1}° (n = {n:.3})"));
        if pavilion.is_some_and(|p| p < critical) {
            ui.colored_label(
                ui.visuals().warn_fg_color,
                "pavilion below the critical angle: light leaks through the back",
            );
        }
    });
}

fn plain(ui: &mut egui::Ui, label: &str, value: &mut f64, lo: f64, hi: f64) {
    ui.add(slider(value, lo..=hi, label).max_decimals(3));
}

/// A fraction shown in percent.
fn percent(ui: &mut egui::Ui, label: &str, fraction: &mut f64, lo: f64, hi: f64) {
    let mut pct = *fraction * 100.0;
    if ui
        .add(slider(&mut pct, 100.0 * lo..=100.0 * hi, label).max_decimals(2))
        .changed()
    {
        *fraction = pct / 100.0;
    }
}

/// A proportion a design may leave out (then `resolved`, a fixed default): editing it sets it.
fn optional(
    ui: &mut egui::Ui,
    label: &str,
    value: &mut Option<f64>,
    resolved: f64,
    lo: f64,
    hi: f64,
) {
    let mut v = value.unwrap_or(resolved);
    if ui
        .add(slider(&mut v, lo..=hi, label).max_decimals(3))
        .changed()
    {
        *value = Some(v);
    }
}

/// [`optional`] for a fraction shown in percent.
fn optional_percent(
    ui: &mut egui::Ui,
    label: &str,
    value: &mut Option<f64>,
    resolved: f64,
    lo: f64,
    hi: f64,
) {
    let mut pct = value.unwrap_or(resolved) * 100.0;
    if ui
        .add(slider(&mut pct, 100.0 * lo..=100.0 * hi, label).max_decimals(2))
        .changed()
    {
        *value = Some(pct / 100.0);
    }
}

/// An angle that, left out, follows the stone's index: the slider, and under its label a "from
/// index" box (ticked: `None`, the slider shows the `resolved` angle and is disabled); unticking
/// stores the resolved angle.
fn index_angle(
    ui: &mut egui::Ui,
    label: &str,
    value: &mut Option<f64>,
    resolved: f64,
    lo: f64,
    hi: f64,
) {
    let mut v = value.unwrap_or(resolved);
    if ui
        .add_enabled(
            value.is_some(),
            slider(&mut v, lo..=hi, label).max_decimals(2),
        )
        .changed()
        && value.is_some()
    {
        *value = Some(v);
    }
    ui.horizontal(|ui| {
        // Under the slider's label: past the rail and the number.
        let s = ui.spacing();
        ui.add_space(s.slider_width + s.interact_size.x + s.item_spacing.x);
        let mut from_index = value.is_none();
        if ui
            .checkbox(&mut from_index, "from index")
            .on_hover_text(format!(
                "Ticked: the {} follows the stone's refractive index",
                label.trim_end_matches(" (°)").to_lowercase()
            ))
            .changed()
        {
            *value = (!from_index).then_some(resolved);
        }
    });
}

fn girdle_facets(ui: &mut egui::Ui, value: &mut u32, step: u32) {
    ui.add(slider(value, 16..=256, "Girdle facets").step_by(step as f64));
}

fn emerald(ui: &mut egui::Ui, c: &mut EmeraldCut, n: f64) {
    plain(ui, "Length / width", &mut c.length_to_width, 1.0, 4.0);
    percent(ui, "Corner (% of width)", &mut c.corner, 0.0, 0.45);
    percent(ui, "Table (% of width)", &mut c.table, 0.1, 0.95);
    percent(ui, "Girdle (% of width)", &mut c.girdle, 0.0, 0.3);
    let (crown, pavilion) = c.tiers(n);
    let (index_crown, index_pavilion) = EmeraldCut::default().tiers(n);
    tiers(ui, "Crown", &mut c.crown_angles_deg, crown, &index_crown);
    tiers(
        ui,
        "Pavilion",
        &mut c.pavilion_angles_deg,
        pavilion,
        &index_pavilion,
    );
}

/// A step cut's tier angles: "from index" for the whole list, one slider per tier, and "+" /
/// "−" to add (a copy of the last) or remove (the last) tier, 1 to 8 tiers.
fn tiers(
    ui: &mut egui::Ui,
    name: &str,
    value: &mut Option<Vec<f64>>,
    resolved: Vec<f64>,
    from_index: &[f64],
) {
    ui.horizontal(|ui| {
        ui.label(format!("{name} tiers"));
        let mut follow = value.is_none();
        if ui
            .checkbox(&mut follow, "from index")
            .on_hover_text("Ticked: the tiers follow the stone's refractive index")
            .changed()
        {
            *value = (!follow).then(|| resolved.clone());
        }
        let len = value.as_ref().map_or(0, Vec::len);
        let editable = value.is_some();
        if ui
            .add_enabled(editable && len < 8, egui::Button::new("+"))
            .on_hover_text(format!("Add a {} tier", name.to_lowercase()))
            .clicked()
            && let Some(t) = value
        {
            let last = t.last().or(from_index.last()).copied().unwrap_or(45.0);
            t.push(last);
        }
        if ui
            .add_enabled(editable && len > 1, egui::Button::new("−"))
            .on_hover_text(format!("Remove the last {} tier", name.to_lowercase()))
            .clicked()
            && let Some(t) = value
        {
            t.pop();
        }
    });
    let shown = value.clone().unwrap_or(resolved);
    for (i, mut a) in shown.into_iter().enumerate() {
        let label = format!("{name} tier {} (°)", i + 1);
        let enabled = value.is_some();
        if ui
            .add_enabled(enabled, slider(&mut a, 5.0..=85.0, &label).max_decimals(2))
            .changed()
            && let Some(t) = value
            && let Some(slot) = t.get_mut(i)
        {
            *slot = a;
        }
    }
}

fn round(ui: &mut egui::Ui, c: &mut RoundBrilliant, n: f64) {
    let (crown, pavilion) = c.angles(n);
    percent(ui, "Table (% of width)", &mut c.table, 0.2, 0.9);
    index_angle(
        ui,
        "Crown angle (°)",
        &mut c.crown_angle_deg,
        crown,
        10.0,
        60.0,
    );
    index_angle(
        ui,
        "Pavilion angle (°)",
        &mut c.pavilion_angle_deg,
        pavilion,
        20.0,
        70.0,
    );
    percent(ui, "Girdle (% of width)", &mut c.girdle, 0.0, 0.2);
    percent(ui, "Star length (%)", &mut c.star_length, 0.05, 0.95);
    percent(
        ui,
        "Lower-half length (%)",
        &mut c.lower_half_length,
        0.3,
        0.95,
    );
    girdle_facets(ui, &mut c.girdle_facets, 16);
}

fn shaped_brilliant(ui: &mut egui::Ui, c: &mut FancyBrilliant, outline: Outline, n: f64) {
    let a = c.resolved(outline, n);
    let min_ratio = if outline == Outline::Pear { 1.1 } else { 1.0 };
    optional(
        ui,
        "Length / width",
        &mut c.length_to_width,
        a.length_to_width,
        min_ratio,
        3.0,
    );
    if outline == Outline::Cushion {
        optional(ui, "Squareness", &mut c.squareness, a.squareness, 2.0, 8.0);
    }
    optional_percent(ui, "Table (% of width)", &mut c.table, a.table, 0.2, 0.9);
    for (label, value, resolved) in [
        ("Crown angle (°)", &mut c.crown_angle_deg, a.crown),
        ("Star angle (°)", &mut c.star_angle_deg, a.star),
        (
            "Upper-half angle (°)",
            &mut c.upper_half_angle_deg,
            a.upper_half,
        ),
        ("Pavilion angle (°)", &mut c.pavilion_angle_deg, a.pavilion),
        (
            "Lower-half angle (°)",
            &mut c.lower_half_angle_deg,
            a.lower_half,
        ),
    ] {
        index_angle(ui, label, value, resolved, 5.0, 80.0);
    }
    optional_percent(ui, "Girdle (% of width)", &mut c.girdle, a.girdle, 0.0, 0.2);
    let mut gf = a.girdle_facets;
    let before = gf;
    girdle_facets(ui, &mut gf, 1);
    if gf != before {
        c.girdle_facets = Some(gf);
    }
}

fn slab(ui: &mut egui::Ui, c: &mut Slab) {
    ui.add(
        slider(&mut c.length_to_width, 1e-3..=1e3, "Length / width")
            .logarithmic(true)
            .max_decimals(3),
    );
    let mut pct = c.thickness * 100.0;
    if ui
        .add(
            slider(&mut pct, 1e-4..=1e5, "Thickness (% of width)")
                .logarithmic(true)
                .max_decimals(4),
        )
        .changed()
    {
        c.thickness = pct / 100.0;
    }
}

fn rhomb(ui: &mut egui::Ui, c: &mut Rhombohedron) {
    plain(ui, "Axis to face (°)", &mut c.axis_to_face_deg, 20.0, 70.0);
    for (i, label) in [
        "Thickness, top pair (relative)",
        "Thickness, pair 2 (relative)",
        "Thickness, pair 3 (relative)",
    ]
    .into_iter()
    .enumerate()
    {
        ui.add(
            slider(&mut c.thickness[i], 0.01..=100.0, label)
                .logarithmic(true)
                .max_decimals(3),
        );
    }
}
