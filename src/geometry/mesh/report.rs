//! What loading tells the user: the clean-up summary ([`MeshReport`]) and the reasons a mesh is
//! refused ([`MeshError`]), with their messages; shared by the import and the repair.

use std::fmt;
use std::path::PathBuf;

use glam::DVec3;

/// What the clean-up found and did, for the user.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MeshReport {
    /// Vertices of the final mesh (after welding, unused ones dropped).
    pub vertices: usize,
    /// Triangles of the final mesh.
    pub triangles: usize,
    /// Input vertices merged into another one at (nearly) the same position.
    pub welded: usize,
    /// Triangles dropped because they had no area (repeated vertex or collinear).
    pub degenerate_removed: usize,
    /// Triangles whose winding was reversed to make the surface consistently outward.
    pub flipped: usize,
    /// More than half of the triangles were wound inwards: the file was inside out.
    pub inside_out: bool,
    /// The solid is convex (it can be traced exactly as facet planes).
    pub convex: bool,
}

pub(super) fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

impl fmt::Display for MeshReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}, {}, {}",
            plural(self.vertices, "vertex", "vertices"),
            plural(self.triangles, "triangle", "triangles"),
            if self.convex { "convex" } else { "not convex" }
        )?;
        let mut fixes = Vec::new();
        if self.welded > 0 {
            fixes.push(format!(
                "welded {}",
                plural(self.welded, "duplicate vertex", "duplicate vertices")
            ));
        }
        if self.degenerate_removed > 0 {
            fixes.push(format!(
                "removed {}",
                plural(
                    self.degenerate_removed,
                    "degenerate triangle",
                    "degenerate triangles"
                )
            ));
        }
        if self.inside_out {
            fixes.push(format!(
                "turned it right side out ({} flipped)",
                plural(self.flipped, "triangle", "triangles")
            ));
        } else if self.flipped > 0 {
            fixes.push(format!(
                "re-oriented {}",
                plural(self.flipped, "inverted triangle", "inverted triangles")
            ));
        }
        if !fixes.is_empty() {
            write!(f, "; {}", fixes.join(", "))?;
        }
        Ok(())
    }
}

fn edges_word(n: &usize) -> String {
    plural(*n, "edge", "edges")
}

fn boundary_word(n: &usize) -> String {
    plural(*n, "boundary edge", "boundary edges")
}

/// Why a mesh could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// Any of the errors below, in a named file.
    #[error("{}: {inner}", path.display())]
    InFile {
        path: PathBuf,
        inner: Box<MeshError>,
    },
    #[error("cannot read the OBJ text: {0}")]
    Io(#[source] std::io::Error),
    #[error("line {line}: {message}")]
    Syntax { line: usize, message: String },
    #[error("not a valid OBJ file: {0}")]
    Obj(#[source] tobj::LoadError),
    #[error("the mesh has no triangles (of non-zero area)")]
    Empty,
    #[error("vertex {} has a non-finite coordinate", index + 1)]
    NonFinite { index: usize },
    #[error("the mesh is too large: its extent or its number of triangles overflows")]
    TooLarge,
    #[error("triangle {triangle} refers to vertex {index}, but there are only {vertices}")]
    BadIndex {
        triangle: usize,
        index: usize,
        vertices: usize,
    },
    #[error("{given} vertex normals were given for {vertices} vertices")]
    NormalCount { given: usize, vertices: usize },
    #[error(
        "the mesh is not closed: {} (a hole), one at ({:.6}, {:.6}, {:.6})",
        boundary_word(.edges), .at.x, .at.y, .at.z
    )]
    Holes { edges: usize, at: DVec3 },
    #[error(
        "the mesh is not manifold: {} shared by more than two triangles, one at ({:.6}, {:.6}, {:.6})",
        edges_word(.edges), .at.x, .at.y, .at.z
    )]
    NonManifold { edges: usize, at: DVec3 },
    #[error(
        "the mesh cannot be oriented consistently (it is one-sided, like a Möbius strip), near ({:.6}, {:.6}, {:.6})",
        .at.x, .at.y, .at.z
    )]
    NonOrientable { at: DVec3 },
    #[error(
        "a closed part of the mesh encloses no volume (a flat or doubled-over surface), near ({:.6}, {:.6}, {:.6})",
        .at.x, .at.y, .at.z
    )]
    NoVolume { at: DVec3 },
}

impl MeshError {
    /// The error without the file name around it.
    pub fn root(&self) -> &MeshError {
        match self {
            MeshError::InFile { inner, .. } => inner.root(),
            e => e,
        }
    }
}
