//! The user's own materials: named optical constants saved from the viewer, kept as TOML in
//! the platform's configuration directory (`dirs::config_dir()/gemscope/materials.toml`, or
//! `$GEMSCOPE_CONFIG_DIR`), next to the built-in [`super::presets`]. A broken file is
//! reported with its path and line and never overwritten: the viewer then saves nothing.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::description::MaterialDesc;

const FILE: &str = "materials.toml";

/// One saved material.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Entry {
    pub name: String,
    pub optics: MaterialDesc,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    #[serde(default, rename = "material")]
    materials: Vec<Entry>,
}

/// The saved materials and where they live.
#[derive(Clone, Debug, PartialEq)]
pub struct Library {
    pub path: PathBuf,
    pub entries: Vec<Entry>,
}

/// `$GEMSCOPE_CONFIG_DIR`, else the platform's configuration directory plus `gemscope`.
pub fn config_dir() -> Option<PathBuf> {
    match std::env::var_os("GEMSCOPE_CONFIG_DIR") {
        Some(d) if !d.is_empty() => Some(PathBuf::from(d)),
        _ => dirs::config_dir().map(|d| d.join("gemscope")),
    }
}

/// "FILE:LINE: message" for an error in a configuration file's TOML `text`.
pub fn toml_error(path: &Path, text: &str, e: &toml::de::Error) -> String {
    let line = e
        .span()
        .map(|s| text[..s.start.min(text.len())].lines().count().max(1));
    match line {
        Some(l) => format!("{}:{l}: {}", path.display(), e.message()),
        None => format!("{}: {}", path.display(), e.message()),
    }
}

impl Library {
    /// Reads `dir/materials.toml`; a missing file is an empty library.
    pub fn load(dir: &Path) -> Result<Self, String> {
        let path = dir.join(FILE);
        let entries = match std::fs::read_to_string(&path) {
            Ok(text) => {
                toml::from_str::<File>(&text)
                    .map_err(|e| toml_error(&path, &text, &e))?
                    .materials
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
            Err(e) => return Err(format!("{}: {e}", path.display())),
        };
        Ok(Self { path, entries })
    }

    /// Adds or replaces (by name) a material and writes the file atomically.
    pub fn save(&mut self, name: &str, optics: &MaterialDesc) -> Result<(), String> {
        let name = name.trim();
        if name.is_empty() {
            return Err("a material needs a name".into());
        }
        let entry = Entry {
            name: name.to_string(),
            optics: optics.clone(),
        };
        match self.entries.iter_mut().find(|e| e.name == name) {
            Some(e) => *e = entry,
            None => self.entries.push(entry),
        }
        let text = toml::to_string(&File {
            materials: self.entries.clone(),
        })
        .map_err(|e| e.to_string())?;
        if let Some(dir) = self.path.parent() {
            std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        }
        crate::io::write_atomic(&self.path, text.as_bytes())
            .map_err(|e| format!("{}: {e}", self.path.display()))
    }
}

impl Entry {
    /// Puts the saved optics on a stone, keeping where its optic axis points (as the
    /// built-in presets do): a material is what the stone is, not how it lies.
    pub fn apply(&self, m: &mut MaterialDesc) {
        let (polar, azimuth) = (m.axis_polar_deg, m.axis_azimuth_deg);
        *m = self.optics.clone();
        m.axis_polar_deg = polar;
        m.axis_azimuth_deg = azimuth;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saved_materials_come_back_and_replace_by_name() {
        let dir = tempfile::tempdir().expect("tmp");
        let mut lib = Library::load(dir.path()).expect("empty");
        assert!(lib.entries.is_empty());
        let mut m = MaterialDesc {
            n_o: 1.7,
            n_e: 1.69,
            ..MaterialDesc::default()
        };
        lib.save("my spinel", &m).expect("save");
        m.n_o = 1.72;
        lib.save("my spinel", &m).expect("replace");
        lib.save("other", &MaterialDesc::default()).expect("save");
        let back = Library::load(dir.path()).expect("load");
        assert_eq!(back.entries.len(), 2);
        assert_eq!(back.entries[0].name, "my spinel");
        assert_eq!(back.entries[0].optics.n_o, 1.72);
        assert!(lib.save("  ", &m).is_err());
        // Applying keeps the stone's own axis.
        let mut stone = MaterialDesc {
            axis_polar_deg: 33.0,
            ..MaterialDesc::default()
        };
        back.entries[0].apply(&mut stone);
        assert_eq!((stone.n_o, stone.axis_polar_deg), (1.72, 33.0));
    }

    #[test]
    fn a_broken_file_names_its_path_and_line_and_is_left_alone() {
        let dir = tempfile::tempdir().expect("tmp");
        let path = dir.path().join(FILE);
        let text = "[[material]]\nname = \"x\"\n[material.optics]\nn_o = \"high\"\n";
        std::fs::write(&path, text).expect("write");
        let err = Library::load(dir.path()).expect_err("refused");
        assert!(err.contains("materials.toml:4"), "{err}");
        assert_eq!(std::fs::read_to_string(&path).expect("read"), text);
    }
}
