//! The layer rule of docs/ARCHITECTURE.md, checked on the source: each module of the crate
//! names only the modules below it. A `crate::x` path on a code line (comments and doc links
//! are not dependencies) of a module that may not use `x` fails the test with file and line.

use std::path::Path;

/// Top to bottom; each module may use those listed for it, all of them further down.
const LAYERS: &[(&str, &[&str])] = &[
    (
        "app",
        &[
            "accuracy",
            "render",
            "integrator",
            "scene",
            "materials",
            "optics",
            "spectrum",
            "geometry",
            "sampling",
            "io",
        ],
    ),
    (
        "cli",
        &[
            "app",
            "accuracy",
            "render",
            "integrator",
            "scene",
            "materials",
            "optics",
            "spectrum",
            "geometry",
            "sampling",
            "io",
        ],
    ),
    (
        "accuracy",
        &[
            "render",
            "integrator",
            "scene",
            "materials",
            "optics",
            "spectrum",
            "geometry",
            "sampling",
            "io",
        ],
    ),
    (
        "render",
        &[
            "integrator",
            "scene",
            "materials",
            "optics",
            "spectrum",
            "geometry",
            "sampling",
            "io",
        ],
    ),
    (
        "integrator",
        &[
            "scene",
            "materials",
            "optics",
            "spectrum",
            "geometry",
            "sampling",
        ],
    ),
    (
        "scene",
        &[
            "materials",
            "optics",
            "spectrum",
            "geometry",
            "sampling",
            "io",
        ],
    ),
    ("materials", &["optics", "spectrum", "geometry", "sampling"]),
    ("optics", &[]),
    ("spectrum", &["sampling"]),
    ("geometry", &[]),
    ("sampling", &[]),
    ("io", &[]),
];

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("src is readable") {
        let path = entry.expect("entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The modules a line of code names through `crate::x` or `crate::{x, y}`.
fn named_modules(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = line;
    while let Some(i) = rest.find("crate::") {
        rest = &rest[i + "crate::".len()..];
        let names = if let Some(group) = rest.strip_prefix('{') {
            group.split('}').next().unwrap_or("")
        } else {
            rest
        };
        for name in names.split(',') {
            let name: String = name
                .trim()
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                out.push(name);
            }
        }
    }
    out
}

#[test]
fn every_module_uses_only_the_layers_below_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut broken = Vec::new();
    let mut seen = 0;
    for &(module, allowed) in LAYERS {
        let mut files = Vec::new();
        let dir = src.join(module);
        if dir.is_dir() {
            rust_files(&dir, &mut files);
        }
        let file = src.join(format!("{module}.rs"));
        if file.is_file() {
            files.push(file);
        }
        assert!(!files.is_empty(), "module {module} has no source");
        for path in files {
            let text = std::fs::read_to_string(&path).expect("readable");
            for (i, line) in text.lines().enumerate() {
                let code = line.split("//").next().unwrap_or("");
                for name in named_modules(code) {
                    seen += 1;
                    let known = LAYERS.iter().any(|(m, _)| *m == name);
                    if known && name != module && !allowed.contains(&name.as_str()) {
                        broken.push(format!(
                            "{}:{}: `{module}` uses `{name}`",
                            path.display(),
                            i + 1
                        ));
                    }
                }
            }
        }
    }
    assert!(
        seen > 100,
        "only {seen} crate paths found: is the scan broken?"
    );
    assert!(
        broken.is_empty(),
        "layer rule broken:\n{}",
        broken.join("\n")
    );
}

#[test]
fn every_top_level_module_has_a_layer() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let lib = std::fs::read_to_string(src.join("lib.rs")).expect("lib.rs");
    for line in lib.lines() {
        if let Some(name) = line.trim().strip_prefix("pub mod ") {
            let name = name.trim_end_matches(';');
            assert!(
                LAYERS.iter().any(|(m, _)| *m == name),
                "`{name}` is missing from LAYERS (and from docs/ARCHITECTURE.md's table)"
            );
        }
    }
}

#[test]
fn the_scan_sees_grouped_paths() {
    assert_eq!(
        named_modules("use crate::{render::Film, scene::Scene};"),
        ["render", "scene"]
    );
    assert_eq!(named_modules("let x = crate::io::write_atomic(p);"), ["io"]);
}
