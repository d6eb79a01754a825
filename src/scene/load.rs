//! Reading scene files: TOML parsing, `--set key=value` overrides, validation, and errors that
//! name the file, the line and the key.

use std::path::Path;

use super::description::{
    CameraDesc, FloorDesc, GemDesc, Instrument, LightingDesc, MaterialDesc, RenderDesc, SceneDesc,
};
use super::locate::{find_key_line, find_path_line, locate_span, quoted_name};

pub use super::error::SceneError;

/// An error of the scene with its overrides applied, which carries no span: where the user's
/// own text makes the same error, its line and key; else the first override that makes it,
/// named as the key.
fn locate_with_overrides(
    source: &str,
    overrides: &[String],
    e: toml::de::Error,
    located: impl Fn(toml::de::Error) -> SceneError,
) -> SceneError {
    if let Err(own) = toml::from_str::<SceneDesc>(source)
        && own.message() == e.message()
    {
        return located(own);
    }
    let mut root = toml::from_str::<toml::Table>(source).map(toml::Value::Table);
    for o in overrides {
        if let Ok(r) = &mut root {
            let _ = apply_override(r, o);
            override_shorthand(r, o);
            let fails = r.clone().try_into::<SceneDesc>().err();
            if fails.is_some_and(|f| f.message() == e.message()) {
                let mut err = located(e);
                err.key = o.split('=').next().map(|k| k.trim().to_string());
                return err;
            }
        }
    }
    located(e)
}

/// Reads and validates a scene file.
pub fn load_file(path: &Path, overrides: &[String]) -> Result<SceneDesc, SceneError> {
    let file = path.display().to_string();
    let source = std::fs::read_to_string(path).map_err(|e| SceneError {
        file: file.clone(),
        line: None,
        key: None,
        message: format!("cannot read the file: {e}"),
    })?;
    parse_in(&source, &file, overrides, path.parent())
}

/// Parses scene text. `file` only names the source in errors; mesh files are looked up
/// relative to the working directory.
pub fn parse(source: &str, file: &str, overrides: &[String]) -> Result<SceneDesc, SceneError> {
    parse_in(source, file, overrides, None)
}

/// Parses scene text whose mesh files (`cut.file`) are relative to `base`.
pub fn parse_in(
    source: &str,
    file: &str,
    overrides: &[String],
    base: Option<&Path>,
) -> Result<SceneDesc, SceneError> {
    let err = |line: Option<usize>, key: Option<String>, message: String| SceneError {
        file: file.to_string(),
        line,
        key,
        message,
    };
    let located = |e: toml::de::Error| {
        let message = e.message().to_string();
        let (line, key) = match e.span() {
            Some(span) => {
                let (line, key) = locate_span(source, span, &message);
                if key.is_none() {
                    // The only place without a key: a comment line.
                    return err(line, None, format!("in a comment: {message}"));
                }
                (line, key)
            }
            None => {
                let key = quoted_name(&message);
                (key.as_deref().and_then(|k| find_key_line(source, k)), key)
            }
        };
        err(line, key, message)
    };
    let table: toml::Table = toml::from_str(source).map_err(located)?;
    let mut root = toml::Value::Table(table);
    for o in overrides {
        apply_override(&mut root, o)
            .map_err(|m| err(None, o.split('=').next().map(|k| k.trim().to_string()), m))?;
        override_shorthand(&mut root, o);
    }
    if let Some((key, message)) = shorthand_conflict(&root) {
        return Err(err(find_path_line(source, &key), Some(key), message));
    }
    let desc: SceneDesc = match root.try_into() {
        Ok(d) => d,
        // The text again, where it is the user's own, so that the error carries its span; a
        // value from an override carries none, and the key is found by name instead.
        Err(_) if overrides.is_empty() => toml::from_str(source).map_err(located)?,
        Err(e) => return Err(locate_with_overrides(source, overrides, e, located)),
    };
    let mut desc = desc;
    super::formats::read_mesh_files(&mut desc, base)
        .map_err(|(key, message)| err(find_path_line(source, &key), Some(key), message))?;
    // Validate before expanding the shorthands, so an error names the key that was written.
    let problems = validate(&desc);
    if let Some((key, message)) = problems.into_iter().next() {
        let line = find_path_line(source, &key);
        return Err(err(line, Some(key), message));
    }
    for g in &mut desc.gems {
        g.material.expand();
    }
    if let Some((key, message)) = validate(&desc).into_iter().next() {
        let line = find_path_line(source, &key);
        return Err(err(line, Some(key), message));
    }
    Ok(desc)
}

/// The two keys a material shorthand stands for.
const SHORTHANDS: [(&str, [&str; 2]); 2] = [
    ("n", ["n_o", "n_e"]),
    ("alpha_per_mm", ["alpha_o_per_mm", "alpha_e_per_mm"]),
];

/// An override of a shorthand (`--set gem.0.material.n=1.7`) says what both keys it stands for
/// become, so it replaces them where the file gives them. (The other way round, `n_o` over a
/// file's `n`, says nothing about `n_e` and stays an error.)
fn override_shorthand(root: &mut toml::Value, assignment: &str) {
    let Some((path, _)) = assignment.split_once('=') else {
        return;
    };
    let path: Vec<&str> = path.trim().split('.').collect();
    let [gem, i, material, key] = path[..] else {
        return;
    };
    let Some((_, long)) = SHORTHANDS.iter().find(|(s, _)| *s == key) else {
        return;
    };
    if gem != "gem" || material != "material" {
        return;
    }
    let table = i.parse::<usize>().ok().and_then(|i| {
        root.get_mut("gem")?
            .get_mut(i)?
            .get_mut("material")?
            .as_table_mut()
    });
    if let Some(t) = table {
        for l in long {
            t.remove(*l);
        }
    }
}

/// A material that gives a shorthand (`n`, `alpha_per_mm`) and one of the keys it stands for
/// (`n_o`/`n_e`, `alpha_o_per_mm`/`alpha_e_per_mm`): one of them would silently win.
fn shorthand_conflict(root: &toml::Value) -> Option<(String, String)> {
    let gems = root.get("gem")?.as_array()?;
    for (i, g) in gems.iter().enumerate() {
        let Some(m) = g.get("material").and_then(toml::Value::as_table) else {
            continue;
        };
        for (short, long) in SHORTHANDS {
            if let Some(both) = long.iter().find(|l| m.contains_key(**l))
                && m.contains_key(short)
            {
                return Some((
                    format!("gem.{i}.material.{both}"),
                    format!(
                        "`{short}` sets {} and {} at once; give either `{short}` or them, not both",
                        long[0], long[1]
                    ),
                ));
            }
        }
    }
    None
}

/// `a.b.c=value`: sets a key, creating tables as needed; a numeric segment indexes an array
/// (`gem.0.material.n=1.7`). The value is read as TOML (numbers, arrays, booleans) and
/// otherwise taken as a string.
pub fn apply_override(root: &mut toml::Value, assignment: &str) -> Result<(), String> {
    let (path, raw) = assignment
        .split_once('=')
        .ok_or_else(|| format!("`{assignment}` is not of the form key=value"))?;
    let path: Vec<&str> = path.trim().split('.').collect();
    if path.iter().any(|s| s.is_empty()) {
        return Err(format!("`{assignment}`: empty key segment"));
    }
    let value: toml::Value = toml::from_str::<toml::Table>(&format!("v = {}", raw.trim()))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(raw.trim().to_string()));
    let mut cur: &mut toml::Value = root;
    for (depth, seg) in path.iter().enumerate() {
        let last = depth + 1 == path.len();
        cur = match cur {
            toml::Value::Table(t) => {
                if last {
                    t.insert(seg.to_string(), value);
                    return Ok(());
                }
                t.entry(seg.to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            }
            toml::Value::Array(a) => {
                let i: usize = seg.parse().map_err(|_| {
                    format!(
                        "`{}` is a list: index it by number",
                        path[..depth].join(".")
                    )
                })?;
                let len = a.len();
                let slot = a.get_mut(i).ok_or_else(|| {
                    format!(
                        "`{}` has {len} entries, no index {i}",
                        path[..depth].join(".")
                    )
                })?;
                if last {
                    *slot = value;
                    return Ok(());
                }
                slot
            }
            _ => {
                return Err(format!(
                    "`{}` is a value, not a table",
                    path[..depth].join(".")
                ));
            }
        };
    }
    Ok(())
}

/// Checks ranges that the types cannot express. Returns (key path, message) pairs, in the
/// order the checks are made: render, camera, each gem, floor, background, the camera's filter
/// and crop, instrument, dome and softboxes.
pub fn validate(desc: &SceneDesc) -> Vec<(String, String)> {
    let mut p = Problems::default();
    render(&mut p, &desc.render);
    camera_view(&mut p, &desc.camera);
    for (i, g) in desc.gems.iter().enumerate() {
        gem(&mut p, i, g);
    }
    if let Some(f) = &desc.floor {
        floor(&mut p, f);
    }
    p.need(
        desc.lighting
            .background
            .is_none_or(|b| b.iter().all(|v| (0.0..=MAX_RADIANCE).contains(v))),
        "lighting.background".into(),
        RADIANCE_RANGE,
    );
    camera_filter_and_crop(&mut p, &desc.camera);
    if let Instrument::Polariscope { turn_deg } = desc.instrument {
        p.need(
            turn_deg.is_finite(),
            "instrument.turn_deg".into(),
            "must be finite",
        );
    }
    if let Instrument::Conoscope { cone_deg, .. } = desc.instrument {
        p.need(
            (1.0..=85.0).contains(&cone_deg),
            "instrument.cone_deg".into(),
            "must be between 1° and 85°",
        );
    }
    lighting(&mut p, &desc.lighting);
    p.0
}

/// The largest radiance of a light, the dome or the background: 10⁹ times paper white, far
/// beyond any scene, and sums of it over millions of samples stay finite in the EXR's 32-bit
/// floats (whose largest value is 3.4·10³⁸).
pub const MAX_RADIANCE: f64 = 1e9;
const RADIANCE_RANGE: &str = "each channel must be 0 to 1e9";
/// The smallest stone: 10 µm.
pub const MIN_SIZE_MM: f64 = 0.01;

/// The problems found so far, in the order they were found.
#[derive(Default)]
struct Problems(Vec<(String, String)>);

impl Problems {
    /// Records `msg` for `key` unless `ok`.
    fn need(&mut self, ok: bool, key: String, msg: &str) {
        if !ok {
            self.0.push((key, msg.to_string()));
        }
    }
}

fn finite3(v: &[f64; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn render(p: &mut Problems, r: &RenderDesc) {
    p.need(
        (1..=16384).contains(&r.width),
        "render.width".into(),
        "must be 1 to 16384 pixels",
    );
    p.need(
        (1..=16384).contains(&r.height),
        "render.height".into(),
        "must be 1 to 16384 pixels",
    );
    p.need(
        (1..=1 << 24).contains(&r.spp),
        "render.spp".into(),
        "must be 1 to 16777216",
    );
    p.need(
        r.rgb_wavelengths_nm
            .iter()
            .all(|l| (360.0..=830.0).contains(l)),
        "render.rgb_wavelengths_nm".into(),
        "each must be within 360–830 nm",
    );
    p.need(
        (1..=100_000).contains(&r.max_depth),
        "render.max_depth".into(),
        "must be 1 to 100000",
    );
    p.need(
        (1..=4).contains(&r.wavelength_paths),
        "render.wavelength_paths".into(),
        "must be 1 to 4",
    );
    p.need(
        r.exposure_ev.is_finite() && r.exposure_ev.abs() <= 30.0,
        "render.exposure_ev".into(),
        "must be within ±30 stops",
    );
}

/// Where the camera is and what it sees.
fn camera_view(p: &mut Problems, c: &CameraDesc) {
    p.need(
        finite3(&c.position_mm),
        "camera.position_mm".into(),
        "must be finite",
    );
    p.need(
        finite3(&c.look_at_mm),
        "camera.look_at_mm".into(),
        "must be finite",
    );
    let fwd = glam::DVec3::from(c.look_at_mm) - glam::DVec3::from(c.position_mm);
    p.need(
        fwd.length() > 1e-9,
        "camera.look_at_mm".into(),
        "must differ from camera.position_mm",
    );
    let up = glam::DVec3::from(c.up);
    p.need(
        finite3(&c.up)
            && up.length() > 1e-9
            && fwd
                .normalize_or_zero()
                .cross(up.normalize_or_zero())
                .length()
                > 1e-6,
        "camera.up".into(),
        "must be a non-zero vector not parallel to the view direction",
    );
    p.need(
        c.fov_deg > 0.5 && c.fov_deg < 170.0,
        "camera.fov_deg".into(),
        "must be between 0.5° and 170°",
    );
    p.need(
        c.view_width_mm > 0.0 && c.view_width_mm.is_finite(),
        "camera.view_width_mm".into(),
        "must be positive",
    );
    p.need(
        c.cone_deg >= 1.0 && c.cone_deg <= 85.0,
        "camera.cone_deg".into(),
        "must be between 1° and 85°",
    );
}

/// One gem's size, placement, material and cut.
fn gem(p: &mut Problems, i: usize, g: &GemDesc) {
    let k = |s: &str| format!("gem.{i}.{s}");
    p.need(
        g.size_mm.is_finite() && (MIN_SIZE_MM..=1e5).contains(&g.size_mm),
        k("size_mm"),
        "must be 0.01 mm to 100 m (below 10 µm the facets' plane tests lose their precision)",
    );
    p.need(finite3(&g.position_mm), k("position_mm"), "must be finite");
    p.need(
        finite3(&g.rotation_deg),
        k("rotation_deg"),
        "must be finite",
    );
    let m = &g.material;
    material(p, i, m);
    if let Err(e) = g.cut.shape(m.lowest_index()) {
        p.need(false, k("cut"), &e.to_string());
    }
}

fn material(p: &mut Problems, i: usize, m: &MaterialDesc) {
    let k = |s: &str| format!("gem.{i}.{s}");
    p.need(
        m.n.is_none_or(|n| (1.0..=5.0).contains(&n)),
        k("material.n"),
        "must be between 1 and 5",
    );
    p.need(
        m.alpha_per_mm
            .is_none_or(|a| a.iter().all(|x| x.is_finite() && *x >= 0.0 && *x <= 1e6)),
        k("material.alpha_per_mm"),
        "each coefficient must be between 0 and 1e6 per mm",
    );
    p.need(
        (1.0..=5.0).contains(&m.n_o),
        k("material.n_o"),
        "must be between 1 and 5",
    );
    p.need(
        (1.0..=5.0).contains(&m.n_e),
        k("material.n_e"),
        "must be between 1 and 5",
    );
    let alpha_ok = |a: &[f64; 3]| a.iter().all(|x| x.is_finite() && *x >= 0.0 && *x <= 1e6);
    p.need(
        alpha_ok(&m.alpha_o_per_mm),
        k("material.alpha_o_per_mm"),
        "each coefficient must be between 0 and 1e6 per mm",
    );
    p.need(
        alpha_ok(&m.alpha_e_per_mm),
        k("material.alpha_e_per_mm"),
        "each coefficient must be between 0 and 1e6 per mm",
    );
    p.need(
        m.dispersion_bg.is_finite() && m.dispersion_bg >= 0.0 && m.dispersion_bg <= 0.5,
        k("material.dispersion_bg"),
        "must be between 0 and 0.5",
    );
    p.need(
        m.axis_polar_deg.is_finite(),
        k("material.axis_polar_deg"),
        "must be finite",
    );
    p.need(
        m.axis_azimuth_deg.is_finite(),
        k("material.axis_azimuth_deg"),
        "must be finite",
    );
}

fn floor(p: &mut Problems, f: &FloorDesc) {
    p.need(f.z_mm.is_finite(), "floor.z_mm".into(), "must be finite");
    let unit = |v: &[f64; 3]| v.iter().all(|x| (0.0..=1.0).contains(x));
    p.need(
        unit(&f.albedo),
        "floor.albedo".into(),
        "each channel must be in [0, 1]",
    );
    p.need(
        unit(&f.line_albedo),
        "floor.line_albedo".into(),
        "each channel must be in [0, 1]",
    );
    p.need(
        f.grid_mm >= 0.0 && f.grid_mm.is_finite(),
        "floor.grid_mm".into(),
        "must be 0 (no grid) or positive",
    );
    p.need(
        f.line_width_mm >= 0.0 && f.line_width_mm.is_finite(),
        "floor.line_width_mm".into(),
        "must be non-negative",
    );
    p.need(
        f.text_height_mm > 0.0 && f.text_height_mm.is_finite(),
        "floor.text_height_mm".into(),
        "must be positive",
    );
    p.need(
        f.text_center_mm.iter().all(|v| v.is_finite()),
        "floor.text_center_mm".into(),
        "must be finite",
    );
    if let Some(c) = f
        .text
        .chars()
        .find(|c| !(c.is_ascii_graphic() || *c == ' ' || *c == '\n'))
    {
        p.need(
            false,
            "floor.text".into(),
            &format!("can print ASCII letters, digits and punctuation only, not {c:?}"),
        );
    }
}

/// The camera's polarizer, rock and crop window (checked after the scene's contents).
fn camera_filter_and_crop(p: &mut Problems, c: &CameraDesc) {
    p.need(
        c.polarizer_deg.is_none_or(f64::is_finite),
        "camera.polarizer_deg".into(),
        "must be finite",
    );
    p.need(
        c.rock_deg.is_finite() && c.rock_deg.abs() <= 90.0,
        "camera.rock_deg".into(),
        "must be within ±90°",
    );
    if let Some(k) = &c.crop {
        p.need(
            (1..=16384).contains(&k.full_width) && (1..=16384).contains(&k.full_height),
            "camera.crop.full_width".into(),
            "full_width and full_height must be 1 to 16384 pixels",
        );
        p.need(
            k.zoom.is_finite() && (1e-3..=1e4).contains(&k.zoom),
            "camera.crop.zoom".into(),
            "must be between 0.001 and 10000",
        );
        let within = |v: f64, full: u32| v.is_finite() && v.abs() <= 2.0 * f64::from(full);
        p.need(
            within(k.x0, k.full_width) && within(k.y0, k.full_height),
            "camera.crop.x0".into(),
            "x0 and y0 must lie within twice the full image's size of its corner",
        );
    }
}

/// The dome and the softboxes (the background is checked before the camera's filter).
fn lighting(p: &mut Problems, l: &LightingDesc) {
    p.need(
        l.dome.head_shadow_deg.is_finite() && (0.0..=90.0).contains(&l.dome.head_shadow_deg),
        "lighting.dome.head_shadow_deg".into(),
        "must be between 0° and 90°",
    );
    p.need(
        l.rotation_deg.is_finite(),
        "lighting.rotation_deg".into(),
        "must be finite",
    );
    let radiance = |v: &[f64; 3]| v.iter().all(|x| (0.0..=MAX_RADIANCE).contains(x));
    p.need(
        radiance(&l.dome.zenith),
        "lighting.dome.zenith".into(),
        RADIANCE_RANGE,
    );
    p.need(
        radiance(&l.dome.horizon),
        "lighting.dome.horizon".into(),
        RADIANCE_RANGE,
    );
    p.need(
        radiance(&l.dome.ground),
        "lighting.dome.ground".into(),
        RADIANCE_RANGE,
    );
    for (i, s) in l.softbox.iter().enumerate() {
        let k = |s: &str| format!("lighting.softbox.{i}.{s}");
        p.need(
            s.distance_mm > 0.0 && s.distance_mm.is_finite(),
            k("distance_mm"),
            "must be positive",
        );
        p.need(
            s.width_mm > 0.0 && s.width_mm.is_finite(),
            k("width_mm"),
            "must be positive",
        );
        p.need(
            s.height_mm > 0.0 && s.height_mm.is_finite(),
            k("height_mm"),
            "must be positive",
        );
        p.need(
            s.elevation_deg.is_finite() && s.azimuth_deg.is_finite(),
            k("elevation_deg"),
            "must be finite",
        );
        p.need(radiance(&s.radiance), k("radiance"), RADIANCE_RANGE);
        p.need(
            s.polarizer_deg.is_none_or(f64::is_finite),
            k("polarizer_deg"),
            "must be finite",
        );
    }
}

/// Where the shipped scenes are: `$GEMSCOPE_SCENES`, else `scenes/` in the working
/// directory, else the repository the executable was built in (`target/<profile>/` sits two
/// levels below it), else the source tree it was compiled from.
pub fn scenes_dir() -> Option<std::path::PathBuf> {
    use std::path::PathBuf;
    let mut candidates: Vec<PathBuf> = Vec::new();
    if let Some(d) = std::env::var_os("GEMSCOPE_SCENES") {
        candidates.push(PathBuf::from(d));
    }
    candidates.push(PathBuf::from("scenes"));
    if let Ok(exe) = std::env::current_exe()
        && let Some(repo) = exe
            .parent()
            .and_then(|p| p.parent())
            .and_then(|p| p.parent())
    {
        candidates.push(repo.join("scenes"));
    }
    candidates.push(PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes"
    )));
    candidates.into_iter().find(|d| d.is_dir())
}
