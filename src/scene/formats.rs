//! Opening every input format as a scene description: a scene file (`.toml`), a GemCad design
//! (`.asc`) or an OBJ mesh (`.obj`), each of the last two shown in the built-in studio, or an
//! image gemscope wrote (`.png`, `.exr`), which carries the scene it was rendered from. The
//! viewer and the command line open files only through [`load_desc`], so both accept the same
//! files and report the same errors.

use std::path::{Path, PathBuf};

use super::description::{MaterialDesc, SceneDesc};
use super::load::{SceneError, load_file, parse};
use super::{DEFAULT_SCENE_TOML, default_desc};
use crate::geometry::cuts::{Cut, Facets, MeshCut, file_sha256};

/// An error about the whole of file `path` (no line or key to point at).
fn file_error(path: &Path, message: impl std::fmt::Display) -> SceneError {
    SceneError {
        file: path.display().to_string(),
        line: None,
        key: None,
        message: message.to_string(),
    }
}

fn has_extension(path: &Path, ext: &str) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case(ext))
}

/// Loads a scene file, a design or a mesh (or the built-in scene for `default`), with
/// `--set` overrides applied.
pub fn load_desc(path: &Path, overrides: &[String]) -> Result<SceneDesc, SceneError> {
    if has_extension(path, "asc") {
        return scene_for_design(path, overrides);
    }
    if has_extension(path, "obj") {
        return scene_for_mesh(path, overrides);
    }
    if has_extension(path, "png") || has_extension(path, "exr") {
        // A gemscope image: the scene it was rendered from.
        let text = super::embedded::read_embedded_scene(path).map_err(|e| file_error(path, e))?;
        return parse(&text, &format!("{} (its scene)", path.display()), overrides);
    }
    if path.as_os_str() == "default" {
        return parse(
            DEFAULT_SCENE_TOML,
            "scenes/tourmaline.toml (built in)",
            overrides,
        );
    }
    if let Some((name, text)) = super::shipped::builtin(path) {
        return parse(text, &format!("scenes/{name} (built in)"), overrides);
    }
    load_file(path, overrides)
}

/// A GemCad design shown in the default studio: a clear stone of the design's index, table up,
/// resting just above the paper.
pub fn scene_for_design(path: &Path, overrides: &[String]) -> Result<SceneDesc, SceneError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| file_error(path, format!("cannot read the file: {e}")))?;
    let design = crate::geometry::gemcad::parse(&text).map_err(|e| file_error(path, e))?;
    let planes: Vec<[f64; 4]> = design
        .planes()
        .iter()
        .map(|p| [p.normal.x, p.normal.y, p.normal.z, p.d])
        .collect();
    let cut = Cut::Facets(Facets {
        source: path.display().to_string(),
        planes,
    });
    // Built here for the message; every later build of these planes is remembered.
    cut.solid(1.0)
        .map_err(|e| file_error(path, format!("the design is not a closed stone: {e}")))?;
    stone_scene(
        path,
        cut,
        design.index_of_refraction.unwrap_or(1.54),
        overrides,
    )
}

/// An OBJ mesh shown like a design: a clear stone (n = 1.54) resting just above the paper.
/// The mesh is checked and repaired on loading; a broken one is refused with what is wrong.
pub fn scene_for_mesh(path: &Path, overrides: &[String]) -> Result<SceneDesc, SceneError> {
    let (mesh, report) =
        crate::geometry::mesh::load_obj(path, &crate::geometry::ObjOptions::default())
            .map_err(|e| file_error(path, e))?;
    log::info!("{}: {report}", path.display());
    let cut = Cut::Mesh(MeshCut {
        file: String::new(),
        sha256: String::new(),
        smooth: false,
        vertices: mesh.positions().iter().map(|p| p.to_array()).collect(),
        triangles: mesh.triangles().to_vec(),
    });
    // Inline while the overrides are applied (a reference would be read again), then tied to
    // its file so that images and saved states refer to it.
    let mut desc = stone_scene(path, cut, 1.54, overrides)?;
    let hash =
        file_sha256(path).map_err(|e| file_error(path, format!("cannot read the file: {e}")))?;
    if let Some(Cut::Mesh(m)) = desc.gems.first_mut().map(|g| &mut g.cut) {
        m.file = absolute(path);
        m.sha256 = hash;
    }
    Ok(desc)
}

/// Reads the mesh files a scene refers to (`cut.file` without inline vertices), relative to
/// `base`; a file whose SHA-256 differs from the scene's `cut.sha256` is refused. Errors are
/// (key, message).
pub(super) fn read_mesh_files(
    desc: &mut SceneDesc,
    base: Option<&Path>,
) -> Result<(), (String, String)> {
    for (i, g) in desc.gems.iter_mut().enumerate() {
        let Cut::Mesh(m) = &mut g.cut else { continue };
        if !m.vertices.is_empty() || m.file.is_empty() {
            continue;
        }
        let key = format!("gem.{i}.cut.file");
        let path = base.map_or_else(|| PathBuf::from(&m.file), |b| b.join(&m.file));
        let hash = file_sha256(&path)
            .map_err(|e| (key.clone(), format!("cannot read {}: {e}", path.display())))?;
        if !m.sha256.is_empty() && !m.sha256.eq_ignore_ascii_case(&hash) {
            let short = |h: &str| h.chars().take(12).collect::<String>();
            return Err((
                format!("gem.{i}.cut.sha256"),
                format!(
                    "{} has changed since this scene was written (SHA-256 {}… now, {}… then)",
                    path.display(),
                    short(&hash),
                    short(&m.sha256)
                ),
            ));
        }
        let opts = crate::geometry::ObjOptions { smooth: m.smooth };
        let (mesh, _) = crate::geometry::mesh::load_obj(&path, &opts)
            .map_err(|e| (key.clone(), e.to_string()))?;
        m.vertices = mesh.positions().iter().map(|p| p.to_array()).collect();
        m.triangles = mesh.triangles().to_vec();
        m.file = absolute(&path);
        m.sha256 = hash;
    }
    Ok(())
}

fn absolute(path: &Path) -> String {
    std::path::absolute(path)
        .unwrap_or_else(|_| path.to_path_buf())
        .display()
        .to_string()
}

/// The built-in studio with its stone replaced by `cut`, a clear stone of index `n`, table up,
/// resting 0.2 mm above the paper; `overrides` applied on top.
fn stone_scene(
    path: &Path,
    cut: Cut,
    n: f64,
    overrides: &[String],
) -> Result<SceneDesc, SceneError> {
    let mut desc = default_desc();
    let gem = desc
        .gems
        .first_mut()
        .ok_or_else(|| file_error(path, "the built-in scene has no stone"))?;
    gem.material = MaterialDesc {
        n: None,
        n_o: n,
        n_e: n,
        ..Default::default()
    };
    gem.cut = cut;
    let (unit, length) = gem.cut.shape(n).map_err(|e| file_error(path, e))?;
    let lowest = unit
        .vertices()
        .iter()
        .map(|v| v.z)
        .fold(f64::INFINITY, f64::min);
    gem.position_mm[2] = -lowest * gem.size_mm / length + 0.2;
    // Re-apply overrides on top (through the TOML path, so keys are checked as usual).
    let toml = toml::to_string(&desc).map_err(|e| file_error(path, e))?;
    parse(&toml, &path.display().to_string(), overrides)
}
