//! Line charts of accuracy data, written as SVG with `plotters` (SVG backend only: text is
//! emitted as SVG `<text>`, so no font library is involved).
//!
//! * [`error_vs_time_svg`]: log–log axes, for error against render time or sample count
//!   (a Monte Carlo error falls as a straight line of slope −½ there).
//! * [`line_chart_svg`]: linear x axis, linear or log y axis, for error against a
//!   parameter such as the birefringence Δn from 0 to 0.2.
//!
//! Both take a list of [`Series`], draw each with its own colour (a fixed palette of 12,
//! then cycling through dashed lines and markers), add a legend, an optional labelled
//! horizontal reference line (e.g. ΔE₀₀ = 1, the "just noticeable" difference), and write
//! the file atomically (render to memory, write a temporary file in the target directory,
//! rename over the target).

use std::path::Path;

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;

/// A pixel position on the drawing backend (`plotters_backend::BackendCoord`).
type BackendCoord = (i32, i32);

/// Chart size in pixels (width, height).
pub const CHART_SIZE: (u32, u32) = (1240, 640);

/// Width of the plot; the legend gets the rest, beside it, so that it never hides a curve.
const PLOT_WIDTH: u32 = 860;

/// Factor by which a logarithmic axis range extends beyond the data on both ends.
const LOG_PAD: f64 = 1.5;

/// Fraction of the data span by which a linear axis range extends on both ends.
const LIN_PAD: f64 = 0.05;

/// Suffix of the legend label of a highlighted series.
const HIGHLIGHT_SUFFIX: &str = " (auto)";

/// One line of a chart.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// `(x, y)` data points, drawn joined in the given order. Points that cannot be shown
    /// (non-finite, or non-positive on a log axis) are dropped.
    pub points: Vec<(f64, f64)>,
    /// Drawn thicker, with markers, and with " (auto)" appended to the legend label: marks
    /// the choice of the renderer's automatic mode.
    pub highlight: bool,
}

/// Why a chart was not written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// No series has a point that can be shown on the chart's axes.
    #[error("nothing to plot: no point with finite coordinates (positive on logarithmic axes)")]
    NoData,
    /// `plotters` failed to lay out or draw the chart.
    #[error("chart rendering failed: {0}")]
    Render(String),
    /// Creating, writing or renaming the file failed.
    #[error(transparent)]
    Write(#[from] crate::io::WriteError),
}

fn render_err<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError::Render(e.to_string())
}

/// Line colours: Tableau 10 (the matplotlib "tab10" cycle) followed by two darker colours
/// of Tableau's Category20b (#393b79 navy, #637939 olive), 12 in all.
const PALETTE: [RGBColor; 12] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xff, 0x7f, 0x0e),
    RGBColor(0x2c, 0xa0, 0x2c),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x94, 0x67, 0xbd),
    RGBColor(0x8c, 0x56, 0x4b),
    RGBColor(0xe3, 0x77, 0xc2),
    RGBColor(0x7f, 0x7f, 0x7f),
    RGBColor(0xbc, 0xbd, 0x22),
    RGBColor(0x17, 0xbe, 0xcf),
    RGBColor(0x39, 0x3b, 0x79),
    RGBColor(0x63, 0x79, 0x39),
];

/// How one series is drawn.
#[derive(Debug, Clone, Copy)]
struct LineLook {
    color: RGBColor,
    width: u32,
    dashed: bool,
    /// Marker radius in pixels (0: none) and whether it is filled.
    marker: u32,
    filled_marker: bool,
}

impl LineLook {
    /// Series `i`: palette colour `i mod 12`; rounds `i / 12` of 0, 1, 2, 3 (then again)
    /// are solid, dashed, solid with hollow markers, dashed with hollow markers. A
    /// highlighted series is drawn 2× thicker with filled markers.
    fn for_series(i: usize, highlight: bool) -> Self {
        let round = (i / PALETTE.len()) % 4;
        let (width, marker, filled_marker) = if highlight {
            (4, 5, true)
        } else if round >= 2 {
            (2, 4, false)
        } else {
            (2, 0, false)
        };
        Self {
            color: PALETTE[i % PALETTE.len()],
            width,
            dashed: round % 2 == 1,
            marker,
            filled_marker,
        }
    }

    /// The reference line: thin, dashed, black.
    fn reference() -> Self {
        Self {
            color: BLACK,
            width: 1,
            dashed: true,
            marker: 0,
            filled_marker: false,
        }
    }

    fn line_style(&self) -> ShapeStyle {
        ShapeStyle {
            color: self.color.to_rgba(),
            filled: false,
            stroke_width: self.width,
        }
    }

    fn marker_style(&self) -> ShapeStyle {
        ShapeStyle {
            color: self.color.to_rgba(),
            filled: self.filled_marker,
            stroke_width: 1.max(self.width / 2),
        }
    }

    /// The legend sample at backend point `(x, y)`: a 24-pixel line of three 8-pixel pieces
    /// (gapped when dashed), with the marker at its middle when the series has one (else a
    /// transparent, zero-radius one, so that every glyph has the same element type).
    fn legend_glyph<'a, DB: DrawingBackend + 'a>(
        &self,
        (x, y): BackendCoord,
    ) -> impl IntoDynElement<'a, DB, BackendCoord> + use<'a, DB> {
        let line = self.line_style();
        let gap = if self.dashed { 3 } else { 0 };
        let piece = |i: i32| PathElement::new(vec![(8 * i, 0), (8 * i + 8 - gap, 0)], line);
        let marker = if self.marker > 0 {
            Circle::new((12, 0), self.marker, self.marker_style())
        } else {
            Circle::new((12, 0), 0, TRANSPARENT)
        };
        EmptyElement::at((x, y)) + piece(0) + piece(1) + piece(2) + marker
    }
}

/// Tick label: plain decimals with up to 4 significant digits on `[10⁻³, 10⁴)`, else
/// scientific (`1e-5`, `2.5e6`).
fn tick_label(v: &f64) -> String {
    let v = *v;
    let a = v.abs();
    if a == 0.0 {
        return "0".to_string();
    }
    if !(1e-3..1e4).contains(&a) {
        let s = format!("{v:.3e}");
        // Trim the mantissa's trailing zeros: "2.500e-5" → "2.5e-5", "1.000e6" → "1e6".
        return match s.split_once('e') {
            Some((m, e)) => {
                let m = m.trim_end_matches('0').trim_end_matches('.');
                format!("{m}e{e}")
            }
            None => s,
        };
    }
    let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A series' points that can be drawn on the given axes: finite, and positive where the
/// axis is logarithmic.
fn drawable_points(points: &[(f64, f64)], log_x: bool, log_y: bool) -> Vec<(f64, f64)> {
    let ok = |v: f64, log: bool| v.is_finite() && (!log || v > 0.0);
    points
        .iter()
        .copied()
        .filter(|&(x, y)| ok(x, log_x) && ok(y, log_y))
        .collect()
}

/// Axis range `(lo, hi)` with `lo < hi` around data values `[min, max]`: on a log axis
/// `[min/1.5, max·1.5]`; on a linear axis widened by 5 % of the span on each side (±0.5·|v|,
/// or ±1 for 0, when all values coincide).
fn axis_range(min: f64, max: f64, log: bool) -> (f64, f64) {
    if log {
        (min / LOG_PAD, max * LOG_PAD)
    } else {
        let span = max - min;
        let pad = if span > 0.0 {
            LIN_PAD * span
        } else if min != 0.0 {
            0.5 * min.abs()
        } else {
            1.0
        };
        (min - pad, max + pad)
    }
}

/// One series, ready to draw.
struct Line {
    /// Legend label (with the highlight suffix).
    label: String,
    /// The drawable points.
    points: Vec<(f64, f64)>,
    look: LineLook,
}

/// The chart's own description, ready to draw.
struct Chart<'s> {
    title: &'s str,
    x_label: &'s str,
    y_label: &'s str,
    /// The series, in the caller's order.
    lines: Vec<Line>,
    hline: Option<(f64, &'s str)>,
    x_range: (f64, f64),
}

/// Validate and lay out the series and the reference line for the given axis kinds.
fn prepare<'s>(
    title: &'s str,
    x_label: &'s str,
    y_label: &'s str,
    series: &[Series],
    hline: Option<(f64, &'s str)>,
    log_x: bool,
    log_y: bool,
) -> Result<(Chart<'s>, (f64, f64)), PlotError> {
    let lines: Vec<Line> = series
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let mut label = s.label.clone();
            if s.highlight {
                label.push_str(HIGHLIGHT_SUFFIX);
            }
            Line {
                label,
                points: drawable_points(&s.points, log_x, log_y),
                look: LineLook::for_series(i, s.highlight),
            }
        })
        .collect();
    let all = || lines.iter().flat_map(|l| l.points.iter().copied());
    if all().next().is_none() {
        return Err(PlotError::NoData);
    }
    let fold = |vals: &mut dyn Iterator<Item = f64>| {
        vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        })
    };
    let (x_min, x_max) = fold(&mut all().map(|p| p.0));
    // The reference line's level is part of the y range when it can be shown.
    let hline = hline.filter(|&(y, _)| y.is_finite() && (!log_y || y > 0.0));
    let (y_min, y_max) = fold(&mut all().map(|p| p.1).chain(hline.map(|h| h.0)));
    let x_range = axis_range(x_min, x_max, log_x);
    let y_range = axis_range(y_min, y_max, log_y);
    let chart = Chart {
        title,
        x_label,
        y_label,
        lines,
        hline,
        x_range,
    };
    Ok((chart, y_range))
}

/// Draw `chart` into `svg` on the coordinate system `(x_spec, y_spec)`.
fn draw<XS, YS>(
    svg: &mut String,
    chart: &Chart<'_>,
    x_spec: XS,
    y_spec: YS,
) -> Result<(), PlotError>
where
    XS: AsRangedCoord<Value = f64>,
    YS: AsRangedCoord<Value = f64>,
    XS::CoordDescType: ValueFormatter<f64>,
    YS::CoordDescType: ValueFormatter<f64>,
{
    let root = SVGBackend::with_string(svg, CHART_SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(render_err)?;
    let (plot_area, legend_area) = root.split_horizontally(PLOT_WIDTH);
    let mut ctx = ChartBuilder::on(&plot_area)
        .caption(chart.title, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(x_spec, y_spec)
        .map_err(render_err)?;
    ctx.configure_mesh()
        .x_desc(chart.x_label)
        .y_desc(chart.y_label)
        .x_label_formatter(&tick_label)
        .y_label_formatter(&tick_label)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(render_err)?;

    let mut legend: Vec<(&str, LineLook)> = Vec::new();
    for Line {
        label,
        points: pts,
        look,
    } in &chart.lines
    {
        let look = *look;
        let line = look.line_style();
        if look.dashed {
            ctx.draw_series(DashedLineSeries::new(pts.iter().copied(), 10, 6, line))
        } else {
            ctx.draw_series(LineSeries::new(pts.iter().copied(), line))
        }
        .map_err(render_err)?;
        legend.push((label.as_str(), look));
        // A lone point draws no line: give it a marker so that it shows.
        let radius = if look.marker > 0 {
            look.marker
        } else if pts.len() == 1 {
            4
        } else {
            0
        };
        if radius > 0 {
            let style = look.marker_style();
            ctx.draw_series(pts.iter().map(|&p| Circle::new(p, radius, style)))
                .map_err(render_err)?;
        }
    }

    if let Some((y, label)) = chart.hline {
        let look = LineLook::reference();
        let (x0, x1) = chart.x_range;
        ctx.draw_series(DashedLineSeries::new(
            [(x0, y), (x1, y)],
            8,
            5,
            look.line_style(),
        ))
        .map_err(render_err)?;
        legend.push((label, look));
    }

    // The legend, beside the plot: one row per series, spaced to fit the height.
    let rows = legend.len().max(1) as i32;
    let step = ((CHART_SIZE.1 as i32 - 60) / rows).clamp(10, 20);
    let font_px = (step - 4).clamp(9, 13);
    for (i, (label, look)) in legend.iter().enumerate() {
        let y = 40 + step * i as i32;
        legend_area
            .draw(&look.legend_glyph((8, y)).into_dyn())
            .map_err(render_err)?;
        legend_area
            .draw(&Text::new(
                label.to_string(),
                (44, y - font_px / 2 - 1),
                ("sans-serif", font_px),
            ))
            .map_err(render_err)?;
    }
    root.present().map_err(render_err)?;
    Ok(())
}

/// Render `chart` to an SVG string with log or linear axes.
fn render_svg(
    chart: &Chart<'_>,
    y_range: (f64, f64),
    log_x: bool,
    log_y: bool,
) -> Result<String, PlotError> {
    let mut svg = String::new();
    let (x0, x1) = chart.x_range;
    let (y0, y1) = y_range;
    match (log_x, log_y) {
        (true, true) => draw(&mut svg, chart, (x0..x1).log_scale(), (y0..y1).log_scale()),
        (true, false) => draw(&mut svg, chart, (x0..x1).log_scale(), y0..y1),
        (false, true) => draw(&mut svg, chart, x0..x1, (y0..y1).log_scale()),
        (false, false) => draw(&mut svg, chart, x0..x1, y0..y1),
    }?;
    Ok(svg)
}

fn chart_svg(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    hline: Option<(f64, &str)>,
    log_x: bool,
    log_y: bool,
) -> Result<(), PlotError> {
    let (chart, y_range) = prepare(title, x_label, y_label, series, hline, log_x, log_y)?;
    let svg = render_svg(&chart, y_range, log_x, log_y)?;
    Ok(crate::io::write_atomic(path, svg.as_bytes())?)
}

/// Write a log–log line chart (e.g. error against render time) of `series` to `path` as a
/// 1240×640 SVG (plot on the left, legend beside it).
///
/// Both axes are logarithmic, spanning the drawable data padded by a factor 1.5 at each
/// end (`[min/1.5, max·1.5]`); points with a non-finite or non-positive coordinate are
/// dropped. Each series gets its own colour and a legend entry; highlighted ones are drawn
/// thicker with markers and labelled "… (auto)". `hline = Some((y, label))` adds a dashed
/// horizontal reference line at `y` with `label` in the legend (included in the y range;
/// ignored when `y` is not positive and finite).
///
/// The file is replaced atomically. Errors: [`PlotError::NoData`] when no series has a
/// drawable point, else rendering or I/O failures.
pub fn error_vs_time_svg(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    hline: Option<(f64, &str)>,
) -> Result<(), PlotError> {
    chart_svg(path, title, x_label, y_label, series, hline, true, true)
}

/// Write a line chart with a **linear** x axis (e.g. error against birefringence Δn from
/// 0 to 0.2) and a logarithmic (`log_y`) or linear y axis to `path` as a 900×600 SVG.
///
/// The x range is the data's, widened by 5 % of its span at each end; the y range likewise,
/// or padded by a factor 1.5 when `log_y`. Non-finite points, and points with `y ≤ 0` when
/// `log_y`, are dropped. Series styles, legend, `hline` and the atomic write are as in
/// [`error_vs_time_svg`].
pub fn line_chart_svg(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    log_y: bool,
    hline: Option<(f64, &str)>,
) -> Result<(), PlotError> {
    chart_svg(path, title, x_label, y_label, series, hline, false, log_y)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series(label: &str, points: Vec<(f64, f64)>, highlight: bool) -> Series {
        Series {
            label: label.to_string(),
            points,
            highlight,
        }
    }

    fn mc_curve(scale: f64) -> Vec<(f64, f64)> {
        (0..8)
            .map(|i| {
                let t = 0.1 * 2f64.powi(i);
                (t, scale / t.sqrt())
            })
            .collect()
    }

    #[test]
    fn error_vs_time_writes_svg_with_labels() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("error_vs_time.svg");
        let s = [
            series("unpolarised", mc_curve(1.0), false),
            series("stokes", mc_curve(2.0), true),
            series("spectral-hero", mc_curve(0.5), false),
        ];
        error_vs_time_svg(
            &path,
            "Error vs time",
            "time [s]",
            "mean dE2000",
            &s,
            Some((1.0, "dE2000 = 1")),
        )
        .unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(svg.starts_with("<svg"), "{}", &svg[..svg.len().min(80)]);
        for label in [
            "unpolarised",
            "stokes (auto)",
            "spectral-hero",
            "dE2000 = 1",
        ] {
            assert!(svg.contains(label), "missing {label}");
        }
        assert!(svg.contains("Error vs time") && svg.contains("time [s]"));
        // Only the chart is left in the directory: the temporary file was renamed.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        // Writing again replaces the file.
        error_vs_time_svg(&path, "Again", "t", "e", &s[..1], None).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(svg.contains("Again") && !svg.contains("spectral-hero"));
    }

    #[test]
    fn line_chart_writes_svg_with_linear_x() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("birefringence.svg");
        let pts: Vec<(f64, f64)> = (0..=20)
            .map(|i| (0.01 * i as f64, 0.2 + 10.0 * (0.01 * i as f64)))
            .collect();
        let s = [
            series("scalar", pts.clone(), false),
            series(
                "jones",
                pts.iter().map(|&(x, y)| (x, 0.5 * y)).collect(),
                true,
            ),
        ];
        for log_y in [false, true] {
            line_chart_svg(
                &path,
                "Error vs Δn",
                "Δn",
                "dE2000",
                &s,
                log_y,
                Some((1.0, "JND")),
            )
            .unwrap();
            let svg = std::fs::read_to_string(&path).unwrap();
            assert!(svg.starts_with("<svg"));
            for label in ["scalar", "jones (auto)", "JND"] {
                assert!(svg.contains(label), "missing {label}");
            }
        }
    }

    #[test]
    fn empty_series_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("empty.svg");
        assert!(matches!(
            error_vs_time_svg(&path, "t", "x", "y", &[], None),
            Err(PlotError::NoData)
        ));
        let only_bad = [series(
            "bad",
            vec![(f64::NAN, 1.0), (0.0, 1.0), (1.0, -1.0)],
            false,
        )];
        assert!(matches!(
            error_vs_time_svg(&path, "t", "x", "y", &only_bad, Some((1.0, "ref"))),
            Err(PlotError::NoData)
        ));
        assert!(matches!(
            line_chart_svg(
                &path,
                "t",
                "x",
                "y",
                &[series("e", vec![], false)],
                false,
                None
            ),
            Err(PlotError::NoData)
        ));
        assert!(!path.exists());
    }

    #[test]
    fn nan_and_non_positive_points_are_dropped() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("nan.svg");
        let s = [
            series(
                "noisy",
                vec![
                    (1.0, 0.5),
                    (f64::NAN, 0.3),
                    (2.0, f64::NAN),
                    (4.0, f64::INFINITY),
                    (8.0, 0.0),
                    (-1.0, 0.2),
                    (16.0, 0.1),
                ],
                false,
            ),
            series("single", vec![(3.0, 0.2)], false),
            series("all-nan", vec![(f64::NAN, f64::NAN)], false),
        ];
        error_vs_time_svg(&path, "t", "x", "y", &s, Some((f64::NAN, "nan-ref"))).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("noisy") && svg.contains("single"));
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
        // Linear axes keep zero and negative values but still drop non-finite ones.
        line_chart_svg(&path, "t", "x", "y", &s, false, None).unwrap();
        assert_eq!(
            drawable_points(&s[0].points, false, false),
            vec![(1.0, 0.5), (8.0, 0.0), (-1.0, 0.2), (16.0, 0.1)]
        );
        assert_eq!(
            drawable_points(&s[0].points, true, true),
            vec![(1.0, 0.5), (16.0, 0.1)]
        );
    }

    #[test]
    fn many_series_cycle_styles() {
        let a = LineLook::for_series(0, false);
        let b = LineLook::for_series(12, false);
        let c = LineLook::for_series(24, false);
        assert_eq!(a.color, b.color);
        assert!(!a.dashed && b.dashed && !c.dashed && c.marker > 0 && a.marker == 0);
        let colours: std::collections::HashSet<_> = (0..12)
            .map(|i| LineLook::for_series(i, false).color)
            .collect();
        assert_eq!(colours.len(), 12);
        let h = LineLook::for_series(3, true);
        assert!(h.width > a.width && h.marker > 0 && h.filled_marker);

        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("many.svg");
        let s: Vec<Series> = (0..30)
            .map(|i| series(&format!("s{i}"), mc_curve(1.0 + i as f64), i == 7))
            .collect();
        error_vs_time_svg(&path, "many", "x", "y", &s, None).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(svg.contains("s29") && svg.contains("s7 (auto)"));
    }

    #[test]
    fn tick_labels_are_compact() {
        assert_eq!(tick_label(&0.0), "0");
        assert_eq!(tick_label(&1.0), "1");
        assert_eq!(tick_label(&0.05), "0.05");
        assert_eq!(tick_label(&0.001), "0.001");
        assert_eq!(tick_label(&200.0), "200");
        assert_eq!(tick_label(&1e-5), "1e-5");
        assert_eq!(tick_label(&2.5e6), "2.5e6");
        assert_eq!(tick_label(&0.15), "0.15");
    }

    #[test]
    fn axis_ranges_are_padded() {
        assert_eq!(axis_range(1.0, 10.0, true), (1.0 / 1.5, 15.0));
        let (lo, hi) = axis_range(0.0, 0.2, false);
        assert!((lo + 0.01).abs() < 1e-15 && (hi - 0.21).abs() < 1e-15);
        assert_eq!(axis_range(2.0, 2.0, false), (1.0, 3.0));
        assert_eq!(axis_range(0.0, 0.0, false), (-1.0, 1.0));
    }
}
