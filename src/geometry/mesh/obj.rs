//! OBJ import: reading the text, the checks `tobj` does not make (finite coordinates, face
//! indices in range, with line numbers) and merging its models; separate from the clean-up,
//! which every triangle source goes through ([`TriMesh::from_triangles`]).

use std::io::Read;
use std::path::Path;

use glam::DVec3;

use super::TriMesh;
use super::report::{MeshError, MeshReport, plural};

/// How an OBJ file is turned into a mesh.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ObjOptions {
    /// Interpolate vertex normals for shading (from the file's `vn`, or computed area-weighted
    /// where it has none). Off by default: facets are flat.
    pub smooth: bool,
}

/// Loads an OBJ file (all its objects merged into one mesh) and cleans it up.
pub fn load_obj(path: &Path, opts: &ObjOptions) -> Result<(TriMesh, MeshReport), MeshError> {
    let in_file = |e: MeshError| MeshError::InFile {
        path: path.to_path_buf(),
        inner: Box::new(e),
    };
    let text = std::fs::read_to_string(path).map_err(|e| in_file(MeshError::Io(e)))?;
    parse_obj_str(&text, opts).map_err(in_file)
}

/// Parses OBJ text from a reader (it must be UTF-8).
pub fn parse_obj<R: Read>(
    mut reader: R,
    opts: &ObjOptions,
) -> Result<(TriMesh, MeshReport), MeshError> {
    let mut text = String::new();
    reader.read_to_string(&mut text).map_err(MeshError::Io)?;
    parse_obj_str(&text, opts)
}

fn to_f64<T: Into<f64>>(x: T) -> f64 {
    x.into()
}

/// Parses OBJ text.
pub fn parse_obj_str(text: &str, opts: &ObjOptions) -> Result<(TriMesh, MeshReport), MeshError> {
    // tobj does not check every face index before doing arithmetic on it, and accepts "nan"
    // and "inf" as coordinates; check both here, which also gives the user a line number.
    precheck(text)?;
    // The update fills the fields that tobj's optional features add (unused here).
    #[allow(clippy::needless_update)]
    let load = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let mut bytes = text.as_bytes();
    let (models, _materials) =
        tobj::load_obj_buf(&mut bytes, &load, |_| Err(tobj::LoadError::OpenFileFailed))
            .map_err(MeshError::Obj)?;
    let mut positions: Vec<DVec3> = Vec::new();
    let mut tris: Vec<[usize; 3]> = Vec::new();
    let mut normals: Option<Vec<DVec3>> = None;
    for model in models {
        let mesh = model.mesh;
        if mesh.positions.len() % 3 != 0 || mesh.indices.len() % 3 != 0 {
            return Err(MeshError::Obj(tobj::LoadError::InvalidPolygon));
        }
        let base = positions.len();
        positions.extend(
            mesh.positions
                .chunks_exact(3)
                .map(|c| DVec3::new(to_f64(c[0]), to_f64(c[1]), to_f64(c[2]))),
        );
        tris.extend(mesh.indices.chunks_exact(3).map(|c| {
            [
                base + c[0] as usize,
                base + c[1] as usize,
                base + c[2] as usize,
            ]
        }));
        if opts.smooth
            && !mesh.normals.is_empty()
            && mesh.normal_indices.len() == mesh.indices.len()
        {
            let acc = normals.get_or_insert_with(Vec::new);
            acc.resize(positions.len(), DVec3::ZERO);
            for (&pi, &ni) in mesh.indices.iter().zip(&mesh.normal_indices) {
                let ni = ni as usize;
                if let (Some(c), Some(slot)) = (
                    mesh.normals.get(3 * ni..3 * ni + 3),
                    acc.get_mut(base + pi as usize),
                ) {
                    let n = DVec3::new(to_f64(c[0]), to_f64(c[1]), to_f64(c[2]));
                    if n.is_finite() {
                        *slot += n.normalize_or_zero();
                    }
                }
            }
        }
    }
    if let Some(acc) = normals.as_mut() {
        acc.resize(positions.len(), DVec3::ZERO);
    }
    TriMesh::from_triangles(positions, tris, normals, opts)
}

/// Every vertex coordinate that parses must be finite, and every `f`/`l` index must be a
/// non-zero integer that refers to an element defined above it.
fn precheck(text: &str) -> Result<(), MeshError> {
    const KINDS: [&str; 3] = ["vertex", "texture coordinate", "normal"];
    let mut counts = [0usize; 3];
    for (i, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                counts[0] += 1;
                if words
                    .take(3)
                    .any(|w| w.parse::<f64>().is_ok_and(|x| !x.is_finite()))
                {
                    return Err(MeshError::Syntax {
                        line: i + 1,
                        message: "a vertex coordinate is not a finite number".into(),
                    });
                }
            }
            Some("vt") => counts[1] += 1,
            Some("vn") => counts[2] += 1,
            Some("f") | Some("l") => {
                for word in words {
                    let parts: Vec<&str> = word.split('/').collect();
                    if parts.len() > 3 {
                        return Err(MeshError::Syntax {
                            line: i + 1,
                            message: format!("bad face vertex {word:?}"),
                        });
                    }
                    for (slot, part) in parts.iter().enumerate() {
                        if part.is_empty() {
                            continue;
                        }
                        let count = counts[slot];
                        let ok = match part.parse::<isize>() {
                            Ok(x) if x > 0 => x.unsigned_abs() <= count,
                            Ok(x) if x < 0 => x.unsigned_abs() <= count,
                            _ => false,
                        };
                        if !ok {
                            return Err(MeshError::Syntax {
                                line: i + 1,
                                message: format!(
                                    "face refers to {} {part:?}, but {} defined above it",
                                    KINDS[slot],
                                    plural(count, "is", "are")
                                ),
                            });
                        }
                    }
                }
            }
            _ => {}
        }
    }
    Ok(())
}
