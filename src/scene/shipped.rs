//! The shipped scenes, compiled in: the scene picker and `gemscope render scenes/NAME.toml`
//! work wherever the binary is (after `cargo install`, with no `scenes/` folder beside it).
//! A file on disk at the same path wins, so an edited copy is what opens.

use std::path::{Path, PathBuf};

/// Every file of `scenes/`, by file name (`tests/scene_files.rs` keeps the list whole).
pub const SCENES: &[(&str, &str)] = &[
    (
        "brilliant-lights.toml",
        include_str!("../../scenes/brilliant-lights.toml"),
    ),
    (
        "calcite-plate.toml",
        include_str!("../../scenes/calcite-plate.toml"),
    ),
    (
        "calcite-rhomb.toml",
        include_str!("../../scenes/calcite-rhomb.toml"),
    ),
    (
        "conoscope-calcite.toml",
        include_str!("../../scenes/conoscope-calcite.toml"),
    ),
    (
        "conoscope-quartz.toml",
        include_str!("../../scenes/conoscope-quartz.toml"),
    ),
    ("diamond.toml", include_str!("../../scenes/diamond.toml")),
    (
        "polariscope.toml",
        include_str!("../../scenes/polariscope.toml"),
    ),
    (
        "sapphire-oval.toml",
        include_str!("../../scenes/sapphire-oval.toml"),
    ),
    (
        "seed-fig6-fresnel.toml",
        include_str!("../../scenes/seed-fig6-fresnel.toml"),
    ),
    (
        "seed-fig7-absorption.toml",
        include_str!("../../scenes/seed-fig7-absorption.toml"),
    ),
    (
        "seed-fig8-pleochroism.toml",
        include_str!("../../scenes/seed-fig8-pleochroism.toml"),
    ),
    (
        "tourmaline-tongs.toml",
        include_str!("../../scenes/tourmaline-tongs.toml"),
    ),
    (
        "tourmaline.toml",
        include_str!("../../scenes/tourmaline.toml"),
    ),
];

/// The compiled-in scene `path` names, when no file is there: `NAME.toml` or
/// `…/scenes/NAME.toml` for a shipped NAME. Returns its file name and text.
pub fn builtin(path: &Path) -> Option<(&'static str, &'static str)> {
    if path.exists() {
        return None;
    }
    let name = path.file_name()?.to_str()?;
    let in_scenes = path
        .parent()
        .is_none_or(|p| p.as_os_str().is_empty() || p.ends_with("scenes"));
    if !in_scenes {
        return None;
    }
    SCENES.iter().find(|(n, _)| *n == name).copied()
}

/// The scene picker's entries: each shipped scene's file where the scenes folder has it, else
/// its built-in path (`scenes/NAME.toml`, which [`builtin`] resolves).
pub fn picker_paths() -> Vec<PathBuf> {
    let dir = super::load::scenes_dir();
    SCENES
        .iter()
        .map(|(n, _)| {
            dir.as_ref()
                .map(|d| d.join(n))
                .filter(|p| p.is_file())
                .unwrap_or_else(|| Path::new("scenes").join(n))
        })
        .collect()
}
