//! Closed triangle meshes: OBJ import, clean-up, and watertight ray queries.
//!
//! A design that is not convex (a concave cut, a carving, a scanned rough) cannot be written as
//! an intersection of facet half-spaces, so it comes in as a Wavefront OBJ mesh. This module
//! turns such a file into a solid the tracer can trust:
//!
//! * **Import** through [`tobj`], which only parses: polygons are fan-triangulated, the models
//!   of a file are merged, and only positions matter. Vertex normals (`vn`) are **ignored by
//!   default**: gem facets are planar, and interpolated normals would fake a curvature the stone
//!   does not have (and bend the light wrongly). Smoothing is opt-in ([`ObjOptions::smooth`]),
//!   for genuinely curved pieces such as cabochons.
//! * **Clean-up** ([`TriMesh::from_triangles`]): vertices closer than 10⁻⁹ of the bounding-box
//!   diagonal are welded (a hash grid, not a quadratic search); degenerate triangles are dropped;
//!   the mesh must be closed (every edge shared by exactly two triangles) and manifold, and its
//!   orientation is made consistent by a flood fill over edge neighbours, then outward per
//!   connected component by the sign of its volume. Holes and non-manifold edges are refused
//!   with a message that says how many edges and where one of them is. Each component is taken
//!   as a solid of its own; nested shells (cavities) are not supported.
//! * **Queries** mirror [`ConvexSolid`](super::ConvexSolid): [`TriMesh::enter`] (nearest front
//!   face) and [`TriMesh::exit`] (nearest face of any side), through a bounding volume
//!   hierarchy with binned surface-area-heuristic splits (Goldsmith & Salmon, "Automatic
//!   creation of object hierarchies for ray tracing", IEEE CG&A 7(5), 1987; MacDonald & Booth,
//!   "Heuristics for ray tracing using space subdivision", The Visual Computer 6(3), 1990;
//!   binning after Wald, "On fast construction of SAH-based bounding volume hierarchies",
//!   IEEE RT 2007, as in Pharr, Jakob & Humphreys, *Physically Based Rendering*, 4th ed.,
//!   §7.3). The ray–triangle test is the watertight one of Woop, Benthin & Wald, "Watertight
//!   Ray/Triangle Intersection", JCGT 2(1), 2013: a ray through a shared edge or vertex hits
//!   at least one of the triangles there, so no ray slips through the surface of a closed
//!   mesh. A ray that only touches the surface at an edge or vertex (a graze) is followed on,
//!   so an entered ray always finds its exit.
//! * **Convex meshes** are detected ([`TriMesh::is_convex`]) and can be handed to the exact
//!   plane-based solid ([`TriMesh::to_planes`]), coplanar triangles merged into one facet.
//!
//! Volume uses the divergence theorem: V = Σ (p₀ · (p₁ × p₂)) / 6 over outward triangles.
//!
//! Why hand-written: no well-kept crate we know of gives f64 watertight ray/triangle
//! intersection together with manifold checks, orientation repair and error messages that
//! tell the user where the file is broken; the BVH crates are mostly f32, and `tobj` only
//! parses.

use std::collections::HashMap;
use std::fmt;
use std::io::Read;
use std::path::{Path, PathBuf};

use glam::DVec3;

use super::convex::FacetPlane;
use super::ray::Ray;

/// How an OBJ file is turned into a mesh.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ObjOptions {
    /// Interpolate vertex normals for shading (from the file's `vn`, or computed area-weighted
    /// where it has none). Off by default: facets are flat.
    pub smooth: bool,
}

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

fn plural(n: usize, one: &str, many: &str) -> String {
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

/// Where a ray meets the mesh: distance, triangle, and the barycentric weights of the
/// triangle's second and third vertex (the first has `1 - b1 - b2`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshHit {
    pub t: f64,
    pub tri: usize,
    pub b1: f64,
    pub b2: f64,
}

/// A closed, manifold, consistently outward triangle mesh with a BVH for ray queries.
#[derive(Clone, Debug)]
pub struct TriMesh {
    positions: Vec<DVec3>,
    tris: Vec<[usize; 3]>,
    face_normals: Vec<DVec3>,
    vertex_normals: Option<Vec<DVec3>>,
    lo: DVec3,
    hi: DVec3,
    diag: f64,
    t_eps: f64,
    convex: bool,
    bvh: Bvh,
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

/// The uses of one undirected edge: (triangle, edge slot 0..3, runs from lower to higher index).
#[derive(Clone, Copy)]
struct EdgeUses {
    count: usize,
    uses: [(usize, usize, bool); 2],
}

impl TriMesh {
    /// Builds a clean mesh from positions and triangles (indices into `positions`).
    ///
    /// `vertex_normals`, one per position, are used only when `opts.smooth` is set.
    pub fn from_triangles(
        positions: Vec<DVec3>,
        tris: Vec<[usize; 3]>,
        vertex_normals: Option<Vec<DVec3>>,
        opts: &ObjOptions,
    ) -> Result<(TriMesh, MeshReport), MeshError> {
        if let Some(index) = positions.iter().position(|p| !p.is_finite()) {
            return Err(MeshError::NonFinite { index });
        }
        if let Some(n) = &vertex_normals
            && n.len() != positions.len()
        {
            return Err(MeshError::NormalCount {
                given: n.len(),
                vertices: positions.len(),
            });
        }
        for (triangle, tri) in tris.iter().enumerate() {
            if let Some(&index) = tri.iter().find(|&&i| i >= positions.len()) {
                return Err(MeshError::BadIndex {
                    triangle,
                    index,
                    vertices: positions.len(),
                });
            }
        }
        if tris.is_empty() {
            return Err(MeshError::Empty);
        }
        if tris.len() > (u32::MAX as usize) / 2 {
            return Err(MeshError::TooLarge);
        }

        // Bounding box of the vertices in use.
        let mut used = vec![false; positions.len()];
        for tri in &tris {
            for &i in tri {
                used[i] = true;
            }
        }
        let (lo, hi) = positions.iter().zip(&used).filter(|(_, u)| **u).fold(
            (DVec3::INFINITY, DVec3::NEG_INFINITY),
            |(lo, hi), (p, _)| (lo.min(*p), hi.max(*p)),
        );
        let diag = (hi - lo).length();
        if !diag.is_finite() {
            return Err(MeshError::TooLarge);
        }
        if !(diag > 0.0) {
            return Err(MeshError::Empty);
        }

        // Weld on a hash grid whose cells are as large as the tolerance.
        let (weld_of, welded_pos) = weld(&positions, &used, lo, 1e-9 * diag);
        let welded = used.iter().filter(|&&u| u).count() - welded_pos.len();

        // Drop degenerate triangles.
        let min_cross = 2.0 * 1e-12 * diag * diag;
        let mut kept: Vec<[usize; 3]> = Vec::with_capacity(tris.len());
        for tri in &tris {
            let w = [weld_of[tri[0]], weld_of[tri[1]], weld_of[tri[2]]];
            let [a, b, c] = w.map(|i| welded_pos[i]);
            let repeated = w[0] == w[1] || w[1] == w[2] || w[0] == w[2];
            if repeated || !((b - a).cross(c - a).length() >= min_cross) {
                continue;
            }
            kept.push(w);
        }
        let degenerate_removed = tris.len() - kept.len();
        if kept.is_empty() {
            return Err(MeshError::Empty);
        }

        // Compact: keep only the welded vertices that surviving triangles use.
        let mut final_of = vec![usize::MAX; welded_pos.len()];
        let mut final_pos = Vec::new();
        for tri in kept.iter_mut() {
            for i in tri.iter_mut() {
                if final_of[*i] == usize::MAX {
                    final_of[*i] = final_pos.len();
                    final_pos.push(welded_pos[*i]);
                }
                *i = final_of[*i];
            }
        }
        drop(positions);
        let positions = final_pos;
        let mut tris = kept;

        let flipped = orient(&positions, &mut tris, 0.5 * (lo + hi))?;

        // Shading normals, only when asked for: the given ones per welded vertex.
        let vertex_normals = opts.smooth.then(|| {
            let mut given = vec![DVec3::ZERO; positions.len()];
            if let Some(normals) = &vertex_normals {
                for (n, &w) in normals.iter().zip(&weld_of) {
                    if w != usize::MAX && final_of[w] != usize::MAX && n.is_finite() {
                        given[final_of[w]] += n.normalize_or_zero();
                    }
                }
            }
            smooth_normals(&positions, &tris, given)
        });

        let mesh = TriMesh::build(positions, tris, vertex_normals, lo, hi);
        let report = MeshReport {
            vertices: mesh.positions.len(),
            triangles: mesh.tris.len(),
            welded,
            degenerate_removed,
            flipped,
            inside_out: 2 * flipped > mesh.tris.len(),
            convex: mesh.convex,
        };
        Ok((mesh, report))
    }

    fn build(
        positions: Vec<DVec3>,
        tris: Vec<[usize; 3]>,
        vertex_normals: Option<Vec<DVec3>>,
        lo: DVec3,
        hi: DVec3,
    ) -> TriMesh {
        let face_normals = tris
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| positions[i]);
                (b - a).cross(c - a).normalize_or_zero()
            })
            .collect();
        let diag = (hi - lo).length();
        let bvh = Bvh::build(&positions, &tris);
        let mut mesh = TriMesh {
            positions,
            tris,
            face_normals,
            vertex_normals,
            lo,
            hi,
            diag,
            t_eps: 1e-9 * diag,
            convex: false,
            bvh,
        };
        mesh.convex = mesh.check_convex();
        mesh
    }

    pub fn triangle_count(&self) -> usize {
        self.tris.len()
    }

    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    pub fn positions(&self) -> &[DVec3] {
        &self.positions
    }

    /// Vertex indices of every triangle, counter-clockwise seen from outside.
    pub fn triangles(&self) -> &[[usize; 3]] {
        &self.tris
    }

    pub fn triangle(&self, tri: usize) -> [DVec3; 3] {
        self.tris[tri].map(|i| self.positions[i])
    }

    /// Axis-aligned bounds (min, max).
    pub fn bounds(&self) -> (DVec3, DVec3) {
        (self.lo, self.hi)
    }

    /// The smallest distance a query counts as a hit: 10⁻⁹ of the bounding-box diagonal, so a
    /// ray started on the surface does not find the point it starts from.
    pub fn t_eps(&self) -> f64 {
        self.t_eps
    }

    /// Whether shading normals are interpolated.
    pub fn is_smooth(&self) -> bool {
        self.vertex_normals.is_some()
    }

    /// Divergence theorem over the outward triangles.
    pub fn volume(&self) -> f64 {
        let c = 0.5 * (self.lo + self.hi);
        self.tris
            .iter()
            .map(|t| {
                let [a, b, d] = t.map(|i| self.positions[i] - c);
                a.dot(b.cross(d))
            })
            .sum::<f64>()
            / 6.0
    }

    pub fn surface_area(&self) -> f64 {
        (0..self.tris.len())
            .map(|t| {
                let [a, b, c] = self.triangle(t);
                0.5 * (b - a).cross(c - a).length()
            })
            .sum()
    }

    /// A sphere around every vertex (centred on the bounding box).
    pub fn bounding_sphere(&self) -> (DVec3, f64) {
        let c = 0.5 * (self.lo + self.hi);
        let r = self
            .positions
            .iter()
            .map(|p| p.distance(c))
            .fold(0.0, f64::max);
        (c, r * (1.0 + 1e-9))
    }

    /// Geometric outward unit normal of a triangle.
    pub fn normal(&self, tri: usize) -> DVec3 {
        self.face_normals[tri]
    }

    /// The normal to shade with at barycentrics (`b1`, `b2`) of a hit: the interpolated vertex
    /// normal for a smooth mesh, otherwise exactly the geometric normal.
    pub fn shading_normal(&self, tri: usize, b1: f64, b2: f64) -> DVec3 {
        let Some(normals) = &self.vertex_normals else {
            return self.face_normals[tri];
        };
        let [i0, i1, i2] = self.tris[tri];
        let n = (1.0 - b1 - b2) * normals[i0] + b1 * normals[i1] + b2 * normals[i2];
        let n = n.normalize_or_zero();
        if n == DVec3::ZERO {
            self.face_normals[tri]
        } else {
            n
        }
    }

    /// Every vertex lies on the inner side of every triangle's plane (within 10⁻⁹ of the
    /// bounding-box diagonal).
    pub fn is_convex(&self) -> bool {
        self.convex
    }

    fn check_convex(&self) -> bool {
        let tol = 1e-9 * self.diag;
        (0..self.tris.len()).all(|t| {
            let n = self.face_normals[t];
            let [a, b, c] = self.triangle(t);
            let d = (n.dot(a) + n.dot(b) + n.dot(c)) / 3.0;
            self.bvh.max_vertex_height(self, n, d + tol)
        })
    }

    /// The facet planes of a convex mesh, coplanar triangles merged (normals that agree within
    /// 10⁻⁹ and distances within 10⁻⁹ of the diagonal), named "f0", "f1", …; `None` when the
    /// mesh is not convex.
    pub fn to_planes(&self) -> Option<Vec<FacetPlane>> {
        if !self.convex {
            return None;
        }
        const TOL_N: f64 = 1e-9;
        let tol_d = 1e-9 * self.diag;
        struct Group {
            normal: DVec3,
            d: f64,
            weighted_normal: DVec3,
            tris: Vec<usize>,
        }
        let key = |n: DVec3| -> [i64; 3] {
            let c = (n / TOL_N).floor();
            [c.x as i64, c.y as i64, c.z as i64]
        };
        let mut groups: Vec<Group> = Vec::new();
        let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
        for t in 0..self.tris.len() {
            let n = self.face_normals[t];
            let [a, b, c] = self.triangle(t);
            let d = n.dot(a + b + c) / 3.0;
            let area2 = (b - a).cross(c - a).length();
            let k = key(n);
            let mut found = None;
            'search: for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        if let Some(list) = grid.get(&[k[0] + dx, k[1] + dy, k[2] + dz])
                            && let Some(&g) = list.iter().find(|&&g| {
                                (groups[g].normal - n).abs().max_element() <= TOL_N
                                    && (groups[g].d - d).abs() <= tol_d
                            })
                        {
                            found = Some(g);
                            break 'search;
                        }
                    }
                }
            }
            match found {
                Some(g) => {
                    groups[g].weighted_normal += area2 * n;
                    groups[g].tris.push(t);
                }
                None => {
                    grid.entry(k).or_default().push(groups.len());
                    groups.push(Group {
                        normal: n,
                        d,
                        weighted_normal: area2 * n,
                        tris: vec![t],
                    });
                }
            }
        }
        Some(
            groups
                .iter()
                .enumerate()
                .map(|(i, g)| {
                    let n = g.weighted_normal.normalize_or(g.normal);
                    // The area-weighted mean height of the facet's triangles along n.
                    let (mut sum, mut weight) = (0.0, 0.0);
                    for &t in &g.tris {
                        let [a, b, c] = self.triangle(t);
                        let w = (b - a).cross(c - a).length();
                        sum += w * n.dot(a + b + c) / 3.0;
                        weight += w;
                    }
                    let d = if weight > 0.0 { sum / weight } else { g.d };
                    FacetPlane::new(n, d, format!("f{i}"))
                })
                .collect(),
        )
    }

    /// The nearest **front** face (`dir · n < 0`) with `t_eps < t < t_max`: where a ray from
    /// outside enters the solid.
    ///
    /// A ray that only touches the surface at an edge or a vertex (a graze: it is outside again
    /// right after) does not enter there; the query goes on to where it really enters, if
    /// anywhere. So a ray reported entering always has an [`exit`](Self::exit).
    pub fn enter(&self, ray: &Ray, t_max: f64) -> Option<MeshHit> {
        let mut hit = self.nearest(ray, self.t_eps, t_max, true)?;
        for _ in 0..GRAZE_STEPS {
            match self.beyond(ray, &hit) {
                Beyond::Nothing => return Some(hit),
                // Touched and left: nothing further along at all.
                Beyond::Hit(None) => return None,
                // Still outside after the touch: the next face is the next candidate.
                Beyond::Hit(Some(next)) if self.is_front(next.tri, ray.dir) => {
                    if !(next.t < t_max) {
                        return None;
                    }
                    hit = next;
                }
                Beyond::Hit(Some(_)) => return Some(hit),
            }
        }
        Some(hit)
    }

    /// The nearest face of either side with `t > t_eps`: from inside (or from a point on the
    /// surface heading in) that is where the ray leaves, on a back face.
    ///
    /// A ray from inside that only touches the surface at an edge or a vertex and stays inside
    /// (at a reflex edge) does not leave there; the query goes on to where it really leaves.
    pub fn exit(&self, ray: &Ray) -> Option<MeshHit> {
        let mut hit = self.nearest(ray, self.t_eps, f64::INFINITY, false)?;
        for _ in 0..GRAZE_STEPS {
            match self.beyond(ray, &hit) {
                // Still inside after the touch: the next (back) face is where it leaves.
                Beyond::Hit(Some(next)) if !self.is_front(next.tri, ray.dir) => hit = next,
                _ => return Some(hit),
            }
        }
        Some(hit)
    }

    fn is_front(&self, tri: usize, dir: DVec3) -> bool {
        self.face_normals[tri].dot(dir) < 0.0
    }

    /// For a hit on or next to an edge of its triangle (where the ray may only touch the
    /// surface), the next surface hit along the ray, with `t` counted from the ray's origin.
    /// A hit inside its triangle crosses the surface for sure: `Nothing` to check.
    fn beyond(&self, ray: &Ray, hit: &MeshHit) -> Beyond {
        let b0 = 1.0 - hit.b1 - hit.b2;
        if b0.min(hit.b1).min(hit.b2) >= NEAR_EDGE {
            return Beyond::Nothing;
        }
        let from = Ray::new(ray.at(hit.t), ray.dir);
        Beyond::Hit(
            self.nearest(&from, self.t_eps, f64::INFINITY, false)
                .map(|h| MeshHit {
                    t: hit.t + h.t,
                    ..h
                }),
        )
    }

    fn nearest(&self, ray: &Ray, t_min: f64, t_max: f64, front_only: bool) -> Option<MeshHit> {
        let tx = RayTx::new(ray)?;
        let nodes = &self.bvh.nodes;
        let mut best = t_max;
        let mut hit = None;
        let mut stack = [(0u32, 0.0f64); STACK];
        let mut sp = 0;
        let mut node = 0usize;
        slab(&tx, &nodes[0], t_min, best)?;
        loop {
            let nd = &nodes[node];
            if nd.count > 0 {
                let (s, n) = (nd.start as usize, nd.count as usize);
                for &ti in &self.bvh.order[s..s + n] {
                    let ti = ti as usize;
                    if front_only && !self.is_front(ti, tx.dir) {
                        continue;
                    }
                    if let Some((t, b1, b2)) = self.hit_triangle(&tx, ti)
                        && t > t_min
                        && t < best
                    {
                        best = t;
                        hit = Some(MeshHit { t, tri: ti, b1, b2 });
                    }
                }
            } else {
                let l = nd.start as usize;
                let tl = slab(&tx, &nodes[l], t_min, best);
                let tr = slab(&tx, &nodes[l + 1], t_min, best);
                match (tl, tr) {
                    (Some(a), Some(b)) => {
                        let (near, far, t_far) = if a <= b { (l, l + 1, b) } else { (l + 1, l, a) };
                        stack[sp] = (far as u32, t_far);
                        sp += 1;
                        node = near;
                        continue;
                    }
                    (Some(_), None) => {
                        node = l;
                        continue;
                    }
                    (None, Some(_)) => {
                        node = l + 1;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            // Next node from the stack that can still hold something nearer.
            let mut next = None;
            while sp > 0 {
                sp -= 1;
                let (n, t_entry) = stack[sp];
                if t_entry <= best {
                    next = Some(n as usize);
                    break;
                }
            }
            match next {
                Some(n) => node = n,
                None => break,
            }
        }
        hit
    }

    /// Woop, Benthin & Wald 2013 (JCGT 2(1)): shear the triangle into the ray's frame, whose
    /// axes are permuted so that the ray runs along the largest component of its direction,
    /// and evaluate the three 2-D edge functions there. An edge shared by two triangles gets
    /// the same function (up to sign) in both, computed from the same rounded numbers, so a
    /// ray through the edge is inside at least one of them: watertight. A zero edge function
    /// counts as inside; differing signs are a miss; a zero determinant (the ray lies in the
    /// triangle's plane) is a miss. The paper recomputes zero edge functions in double
    /// precision; this code is in double precision throughout.
    fn hit_triangle(&self, tx: &RayTx, tri: usize) -> Option<(f64, f64, f64)> {
        let [i0, i1, i2] = self.tris[tri];
        let a = self.positions[i0] - tx.org;
        let b = self.positions[i1] - tx.org;
        let c = self.positions[i2] - tx.org;
        let (kx, ky, kz) = (tx.kx, tx.ky, tx.kz);
        let ax = a[kx] - tx.sx * a[kz];
        let ay = a[ky] - tx.sy * a[kz];
        let bx = b[kx] - tx.sx * b[kz];
        let by = b[ky] - tx.sy * b[kz];
        let cx = c[kx] - tx.sx * c[kz];
        let cy = c[ky] - tx.sy * c[kz];
        let u = cx * by - cy * bx;
        let v = ax * cy - ay * cx;
        let w = bx * ay - by * ax;
        if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
            return None;
        }
        let det = u + v + w;
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let az = tx.sz * a[kz];
        let bz = tx.sz * b[kz];
        let cz = tx.sz * c[kz];
        let t = (u * az + v * bz + w * cz) / det;
        Some((t, v / det, w / det))
    }

    #[cfg(test)]
    fn nearest_brute(
        &self,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        front_only: bool,
    ) -> Option<MeshHit> {
        let tx = RayTx::new(ray)?;
        let mut best: Option<MeshHit> = None;
        for ti in 0..self.tris.len() {
            if front_only && !(self.face_normals[ti].dot(tx.dir) < 0.0) {
                continue;
            }
            if let Some((t, b1, b2)) = self.hit_triangle(&tx, ti)
                && t > t_min
                && t < t_max
                && best.is_none_or(|h| t < h.t)
            {
                best = Some(MeshHit { t, tri: ti, b1, b2 });
            }
        }
        best
    }
}

/// Welds vertices closer than `eps` on a hash grid of cells `eps` wide, so a partner is in the
/// vertex's own cell or one of its 26 neighbours. Returns each used input vertex's welded index
/// (`usize::MAX` for unused ones) and the welded positions.
fn weld(positions: &[DVec3], used: &[bool], lo: DVec3, eps: f64) -> (Vec<usize>, Vec<DVec3>) {
    let cell = |p: DVec3| -> [i64; 3] {
        let c = ((p - lo) / eps).floor();
        [c.x as i64, c.y as i64, c.z as i64]
    };
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    let mut weld_of = vec![usize::MAX; positions.len()];
    let mut welded_pos: Vec<DVec3> = Vec::new();
    for (i, &p) in positions.iter().enumerate() {
        if !used[i] {
            continue;
        }
        let c = cell(p);
        let mut found = None;
        'search: for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz])
                        && let Some(&w) = list
                            .iter()
                            .find(|&&w| welded_pos[w].distance_squared(p) <= eps * eps)
                    {
                        found = Some(w);
                        break 'search;
                    }
                }
            }
        }
        weld_of[i] = match found {
            Some(w) => w,
            None => {
                welded_pos.push(p);
                grid.entry(c).or_default().push(welded_pos.len() - 1);
                welded_pos.len() - 1
            }
        };
    }
    (weld_of, welded_pos)
}

/// Checks that every edge is shared by exactly two triangles, makes the winding consistent by
/// a flood fill over edge neighbours (a neighbour that runs the shared edge the same way gets
/// flipped), then turns each connected component outward (positive signed volume about
/// `center`). Returns how many triangles end up reversed.
fn orient(positions: &[DVec3], tris: &mut [[usize; 3]], center: DVec3) -> Result<usize, MeshError> {
    // Edge map: each undirected edge with the triangles that use it.
    let mut edges: HashMap<(usize, usize), EdgeUses> = HashMap::with_capacity(tris.len() * 2);
    for (t, tri) in tris.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            let key = (a.min(b), a.max(b));
            let e = edges.entry(key).or_insert(EdgeUses {
                count: 0,
                uses: [(usize::MAX, 0, false); 2],
            });
            if e.count < 2 {
                e.uses[e.count] = (t, k, a < b);
            }
            e.count += 1;
        }
    }
    let report_edges = |pred: &dyn Fn(usize) -> bool| -> Option<(usize, DVec3)> {
        let mut n = 0;
        let mut first: Option<(usize, usize)> = None;
        for (&key, e) in &edges {
            if pred(e.count) {
                n += 1;
                if first.is_none_or(|f| key < f) {
                    first = Some(key);
                }
            }
        }
        first.map(|(a, _)| (n, positions[a]))
    };
    if let Some((edges, at)) = report_edges(&|c| c > 2) {
        return Err(MeshError::NonManifold { edges, at });
    }
    if let Some((edges, at)) = report_edges(&|c| c == 1) {
        return Err(MeshError::Holes { edges, at });
    }

    // Neighbour across each edge slot, and whether it runs the edge the same way.
    let mut adj = vec![[(usize::MAX, false); 3]; tris.len()];
    for e in edges.values() {
        let [(t0, k0, f0), (t1, k1, f1)] = e.uses;
        adj[t0][k0] = (t1, f0 == f1);
        adj[t1][k1] = (t0, f0 == f1);
    }
    drop(edges);

    // Flood fill: a neighbour that runs the shared edge the same way needs the opposite
    // flip state.
    let mut comp = vec![usize::MAX; tris.len()];
    let mut flip = vec![false; tris.len()];
    let mut n_comp = 0;
    let mut stack = Vec::new();
    for seed in 0..tris.len() {
        if comp[seed] != usize::MAX {
            continue;
        }
        comp[seed] = n_comp;
        stack.push(seed);
        while let Some(t) = stack.pop() {
            for (k, &(u, same)) in adj[t].iter().enumerate() {
                let want = flip[t] ^ same;
                if comp[u] == usize::MAX {
                    comp[u] = n_comp;
                    flip[u] = want;
                    stack.push(u);
                } else if flip[u] != want {
                    return Err(MeshError::NonOrientable {
                        at: positions[tris[t][k]],
                    });
                }
            }
        }
        n_comp += 1;
    }
    for (t, tri) in tris.iter_mut().enumerate() {
        if flip[t] {
            tri.swap(1, 2);
        }
    }

    // Outward: each component's signed volume must be positive.
    let mut volume = vec![0.0; n_comp];
    let mut area = vec![0.0; n_comp];
    for (t, tri) in tris.iter().enumerate() {
        let [a, b, c] = tri.map(|i| positions[i] - center);
        volume[comp[t]] += a.dot(b.cross(c)) / 6.0;
        area[comp[t]] += 0.5 * (b - a).cross(c - a).length();
    }
    for c in 0..n_comp {
        if !(volume[c].abs() > 1e-12 * area[c].powf(1.5)) {
            let t = comp.iter().position(|&k| k == c).unwrap_or(0);
            return Err(MeshError::NoVolume {
                at: positions[tris[t][0]],
            });
        }
    }
    for (t, tri) in tris.iter_mut().enumerate() {
        if volume[comp[t]] < 0.0 {
            tri.swap(1, 2);
            flip[t] = !flip[t];
        }
    }
    Ok(flip.iter().filter(|&&f| f).count())
}

/// Unit shading normals per vertex: the `given` sum where there is one (turned to the outer
/// side), otherwise the area-weighted mean of the faces around the vertex.
fn smooth_normals(positions: &[DVec3], tris: &[[usize; 3]], given: Vec<DVec3>) -> Vec<DVec3> {
    let mut geo = vec![DVec3::ZERO; positions.len()];
    for tri in tris {
        let [a, b, c] = tri.map(|i| positions[i]);
        let n = (b - a).cross(c - a);
        for &i in tri {
            geo[i] += n;
        }
    }
    given
        .iter()
        .zip(&geo)
        .map(|(&n, &g)| {
            let n = n.normalize_or_zero();
            if n == DVec3::ZERO {
                g.normalize_or_zero()
            } else if n.dot(g) < 0.0 {
                -n
            } else {
                n
            }
        })
        .collect()
}

/// Barycentric distance from an edge below which a hit may be a graze and is checked, and how
/// many touches in a row one query follows.
const NEAR_EDGE: f64 = 1e-6;
const GRAZE_STEPS: usize = 8;

enum Beyond {
    /// The hit is well inside its triangle.
    Nothing,
    /// The next hit after a hit at an edge.
    Hit(Option<MeshHit>),
}

/// A ray prepared for box and triangle tests.
struct RayTx {
    org: DVec3,
    dir: DVec3,
    inv: DVec3,
    /// The ray does not move along this axis (zero, or too small to invert).
    parallel: [bool; 3],
    kx: usize,
    ky: usize,
    kz: usize,
    sx: f64,
    sy: f64,
    sz: f64,
}

impl RayTx {
    fn new(ray: &Ray) -> Option<Self> {
        let (org, dir) = (ray.origin, ray.dir);
        if !org.is_finite() || !dir.is_finite() || dir == DVec3::ZERO {
            return None;
        }
        let abs = dir.abs();
        let kz = if abs.x >= abs.y && abs.x >= abs.z {
            0
        } else if abs.y >= abs.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        // Keep the winding of the projected triangle: swap when looking down −kz.
        if dir[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        let inv = DVec3::ONE / dir;
        Some(Self {
            org,
            dir,
            inv,
            parallel: [!inv.x.is_finite(), !inv.y.is_finite(), !inv.z.is_finite()],
            kx,
            ky,
            kz,
            sx: dir[kx] / dir[kz],
            sy: dir[ky] / dir[kz],
            sz: 1.0 / dir[kz],
        })
    }
}

/// Relative widening of a slab interval: 2γ₃ (pbrt-v4 §6.8, conservative ray–bounds
/// intersections), which covers the rounding of `(bound − origin) · (1/dir)`, so a box test
/// never misses a ray that touches the box.
const SLAB_SLACK: f64 = 2.0 * (3.0 * f64::EPSILON * 0.5) / (1.0 - 3.0 * f64::EPSILON * 0.5);

/// The entry distance of the ray into a node's box, clipped to `[t0, t1]`, or `None` when it
/// misses. An axis the ray does not move along only asks whether the origin is in the slab, so
/// no `0 · ∞` (NaN) arises.
fn slab(tx: &RayTx, node: &Node, t0: f64, t1: f64) -> Option<f64> {
    let mut tn = t0;
    let mut tf = t1;
    for a in 0..3 {
        let (lo, hi, o) = (node.lo[a], node.hi[a], tx.org[a]);
        if tx.parallel[a] {
            if o < lo || o > hi {
                return None;
            }
            continue;
        }
        let ta = (lo - o) * tx.inv[a];
        let tb = (hi - o) * tx.inv[a];
        let (n, f) = if ta <= tb { (ta, tb) } else { (tb, ta) };
        tn = tn.max(n - n.abs() * SLAB_SLACK);
        tf = tf.min(f + f.abs() * SLAB_SLACK);
        if tn > tf {
            return None;
        }
    }
    Some(tn)
}

/// Leaf size limit, SAH bins, depth after which splits fall back to the median (which bounds
/// the depth, and so the traversal stack), and the traversal stack size.
const LEAF: usize = 4;
const BINS: usize = 16;
const SAH_DEPTH: usize = 60;
const STACK: usize = 128;

/// A BVH node: a leaf holds `count > 0` triangles `order[start..start + count]`; an interior
/// node (`count == 0`) has its children at `start` and `start + 1`.
#[derive(Clone, Copy, Debug)]
struct Node {
    lo: DVec3,
    hi: DVec3,
    start: u32,
    count: u32,
}

impl Node {
    const EMPTY: Node = Node {
        lo: DVec3::INFINITY,
        hi: DVec3::NEG_INFINITY,
        start: 0,
        count: 0,
    };
}

#[derive(Clone, Debug)]
struct Bvh {
    nodes: Vec<Node>,
    order: Vec<u32>,
}

fn half_area(lo: DVec3, hi: DVec3) -> f64 {
    let e = (hi - lo).max(DVec3::ZERO);
    e.x * e.y + e.y * e.z + e.z * e.x
}

impl Bvh {
    /// Top-down build with binned SAH splits on all three axes (pbrt-v4 §7.3.2). The tree's
    /// depth is at most `SAH_DEPTH + 32`, below the traversal stack size.
    fn build(positions: &[DVec3], tris: &[[usize; 3]]) -> Bvh {
        let boxes: Vec<(DVec3, DVec3)> = tris
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| positions[i]);
                (a.min(b).min(c), a.max(b).max(c))
            })
            .collect();
        let centroid: Vec<DVec3> = boxes.iter().map(|(l, h)| 0.5 * (*l + *h)).collect();
        let mut order: Vec<u32> = (0..tris.len() as u32).collect();
        let mut nodes = vec![Node::EMPTY];
        let mut work = vec![(0usize, 0usize, tris.len(), 0usize)];
        while let Some((ni, begin, end, depth)) = work.pop() {
            let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
            let (mut clo, mut chi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
            for &i in &order[begin..end] {
                let i = i as usize;
                lo = lo.min(boxes[i].0);
                hi = hi.max(boxes[i].1);
                clo = clo.min(centroid[i]);
                chi = chi.max(centroid[i]);
            }
            nodes[ni].lo = lo;
            nodes[ni].hi = hi;
            let count = end - begin;
            if count <= LEAF {
                nodes[ni].start = begin as u32;
                nodes[ni].count = count as u32;
                continue;
            }
            let slice = &mut order[begin..end];
            let m = if depth < SAH_DEPTH {
                sah_split(slice, &boxes, &centroid, clo, chi)
            } else {
                None
            };
            let m = m.unwrap_or_else(|| {
                let axis = (chi - clo).max_position();
                let half = slice.len() / 2;
                slice.select_nth_unstable_by(half, |&a, &b| {
                    centroid[a as usize][axis].total_cmp(&centroid[b as usize][axis])
                });
                half
            });
            let left = nodes.len();
            nodes.push(Node::EMPTY);
            nodes.push(Node::EMPTY);
            nodes[ni].start = left as u32;
            nodes[ni].count = 0;
            work.push((left, begin, begin + m, depth + 1));
            work.push((left + 1, begin + m, end, depth + 1));
        }
        Bvh { nodes, order }
    }

    /// False when some vertex is strictly above the plane `n · x = limit`.
    fn max_vertex_height(&self, mesh: &TriMesh, n: DVec3, limit: f64) -> bool {
        let mut stack = [0u32; STACK];
        let mut sp = 1;
        while sp > 0 {
            sp -= 1;
            let nd = &self.nodes[stack[sp] as usize];
            let c = 0.5 * (nd.lo + nd.hi);
            let e = 0.5 * (nd.hi - nd.lo);
            if n.dot(c) + n.abs().dot(e) <= limit {
                continue;
            }
            if nd.count > 0 {
                let (s, k) = (nd.start as usize, nd.count as usize);
                for &t in &self.order[s..s + k] {
                    if mesh.tris[t as usize]
                        .iter()
                        .any(|&i| n.dot(mesh.positions[i]) > limit)
                    {
                        return false;
                    }
                }
            } else {
                stack[sp] = nd.start;
                stack[sp + 1] = nd.start + 1;
                sp += 2;
            }
        }
        true
    }
}

/// Partitions `slice` at the cheapest of the bin boundaries on any axis and returns the size
/// of the left part, or `None` when no split separates anything.
fn sah_split(
    slice: &mut [u32],
    boxes: &[(DVec3, DVec3)],
    centroid: &[DVec3],
    clo: DVec3,
    chi: DVec3,
) -> Option<usize> {
    let ext = chi - clo;
    let bin_of = |i: u32, axis: usize| -> usize {
        let x = (centroid[i as usize][axis] - clo[axis]) * (BINS as f64 / ext[axis]);
        (x as usize).min(BINS - 1)
    };
    let mut best: Option<(f64, usize, usize)> = None;
    for axis in 0..3 {
        if !(ext[axis] > 0.0) {
            continue;
        }
        let mut count = [0usize; BINS];
        let mut blo = [DVec3::INFINITY; BINS];
        let mut bhi = [DVec3::NEG_INFINITY; BINS];
        for &i in slice.iter() {
            let b = bin_of(i, axis);
            count[b] += 1;
            blo[b] = blo[b].min(boxes[i as usize].0);
            bhi[b] = bhi[b].max(boxes[i as usize].1);
        }
        // Right-to-left sweep first, then combine with the left-to-right one.
        let mut right_cost = [0.0; BINS];
        let (mut rlo, mut rhi, mut rn) = (DVec3::INFINITY, DVec3::NEG_INFINITY, 0usize);
        for b in (1..BINS).rev() {
            rlo = rlo.min(blo[b]);
            rhi = rhi.max(bhi[b]);
            rn += count[b];
            right_cost[b] = if rn > 0 {
                rn as f64 * half_area(rlo, rhi)
            } else {
                f64::NAN
            };
        }
        let (mut llo, mut lhi, mut ln) = (DVec3::INFINITY, DVec3::NEG_INFINITY, 0usize);
        for split in 1..BINS {
            llo = llo.min(blo[split - 1]);
            lhi = lhi.max(bhi[split - 1]);
            ln += count[split - 1];
            if ln == 0 || ln == slice.len() {
                continue;
            }
            let cost = ln as f64 * half_area(llo, lhi) + right_cost[split];
            if best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, axis, split));
            }
        }
    }
    let (_, axis, split) = best?;
    let mut m = 0;
    for k in 0..slice.len() {
        if bin_of(slice[k], axis) < split {
            slice.swap(k, m);
            m += 1;
        }
    }
    (m > 0 && m < slice.len()).then_some(m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::ConvexSolid;
    use glam::DQuat;

    use crate::geometry::convex::tests::Mix;

    impl Mix {
        fn in_box(&mut self, lo: DVec3, hi: DVec3) -> DVec3 {
            lo + (hi - lo) * DVec3::new(self.f(), self.f(), self.f())
        }
        fn below(&mut self, n: usize) -> usize {
            ((self.f() * n as f64) as usize).min(n - 1)
        }
    }

    fn obj(verts: &[[f64; 3]], faces: &[Vec<usize>]) -> String {
        let mut s = String::from("# test mesh\n");
        for v in verts {
            s += &format!("v {} {} {}\n", v[0], v[1], v[2]);
        }
        for f in faces {
            s += "f";
            for i in f {
                s += &format!(" {i}");
            }
            s += "\n";
        }
        s
    }

    const CUBE_V: [[f64; 3]; 8] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 1.0],
        [1.0, 1.0, 1.0],
        [0.0, 1.0, 1.0],
    ];

    /// The unit cube's quads, counter-clockwise seen from outside (1-based).
    fn cube_faces() -> Vec<Vec<usize>> {
        vec![
            vec![1, 4, 3, 2], // z = 0
            vec![5, 6, 7, 8], // z = 1
            vec![1, 2, 6, 5], // y = 0
            vec![3, 4, 8, 7], // y = 1
            vec![1, 5, 8, 4], // x = 0
            vec![2, 3, 7, 6], // x = 1
        ]
    }

    fn cube_text() -> String {
        obj(&CUBE_V, &cube_faces())
    }

    fn flat() -> ObjOptions {
        ObjOptions::default()
    }

    /// An L-shaped prism: [0,2]×[0,1]×[0,1] ∪ [0,1]×[0,2]×[0,1]. The hexagonal caps start at
    /// the reflex corner, so tobj's fan triangulation of them is valid.
    fn l_prism_text() -> String {
        let xy = [
            [1.0, 1.0],
            [1.0, 2.0],
            [0.0, 2.0],
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
        ];
        let mut verts = Vec::new();
        for z in [0.0, 1.0] {
            for p in xy {
                verts.push([p[0], p[1], z]);
            }
        }
        let mut faces = vec![vec![1, 6, 5, 4, 3, 2], vec![7, 8, 9, 10, 11, 12]];
        for i in 0..6 {
            let j = (i + 1) % 6;
            faces.push(vec![i + 1, j + 1, j + 7, i + 7]);
        }
        obj(&verts, &faces)
    }

    fn in_l(p: DVec3) -> bool {
        let in_z = p.z > 0.0 && p.z < 1.0;
        let a = p.x > 0.0 && p.x < 2.0 && p.y > 0.0 && p.y < 1.0;
        let b = p.x > 0.0 && p.x < 1.0 && p.y > 0.0 && p.y < 2.0;
        in_z && (a || b)
    }

    fn on_l_surface(p: DVec3, tol: f64) -> bool {
        let near = |q: DVec3| {
            // Distance to the closed L: max of distances to the two boxes' complements.
            let box_dist = |lo: DVec3, hi: DVec3| (lo - q).max(q - hi).max_element();
            box_dist(DVec3::ZERO, DVec3::new(2.0, 1.0, 1.0))
                .min(box_dist(DVec3::ZERO, DVec3::new(1.0, 2.0, 1.0)))
        };
        near(p).abs() <= tol
    }

    /// Icosahedron subdivided `levels` times, vertices at radius `r(unit direction)`.
    fn icosphere(levels: usize, r: impl Fn(DVec3) -> f64) -> (Vec<DVec3>, Vec<[usize; 3]>) {
        let t = (1.0 + 5f64.sqrt()) / 2.0;
        let mut v: Vec<DVec3> = [
            [-1.0, t, 0.0],
            [1.0, t, 0.0],
            [-1.0, -t, 0.0],
            [1.0, -t, 0.0],
            [0.0, -1.0, t],
            [0.0, 1.0, t],
            [0.0, -1.0, -t],
            [0.0, 1.0, -t],
            [t, 0.0, -1.0],
            [t, 0.0, 1.0],
            [-t, 0.0, -1.0],
            [-t, 0.0, 1.0],
        ]
        .iter()
        .map(|p| DVec3::from_array(*p).normalize())
        .collect();
        let mut f: Vec<[usize; 3]> = vec![
            [0, 11, 5],
            [0, 5, 1],
            [0, 1, 7],
            [0, 7, 10],
            [0, 10, 11],
            [1, 5, 9],
            [5, 11, 4],
            [11, 10, 2],
            [10, 7, 6],
            [7, 1, 8],
            [3, 9, 4],
            [3, 4, 2],
            [3, 2, 6],
            [3, 6, 8],
            [3, 8, 9],
            [4, 9, 5],
            [2, 4, 11],
            [6, 2, 10],
            [8, 6, 7],
            [9, 8, 1],
        ];
        for _ in 0..levels {
            let mut mid: HashMap<(usize, usize), usize> = HashMap::new();
            let mut next = Vec::new();
            for tri in &f {
                let mut m = [0; 3];
                for k in 0..3 {
                    let (a, b) = (tri[k], tri[(k + 1) % 3]);
                    m[k] = *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                        v.push((v[a] + v[b]).normalize());
                        v.len() - 1
                    });
                }
                next.push([tri[0], m[0], m[2]]);
                next.push([tri[1], m[1], m[0]]);
                next.push([tri[2], m[2], m[1]]);
                next.push(m);
            }
            f = next;
        }
        let v = v.into_iter().map(|d| d * r(d)).collect();
        (v, f)
    }

    fn approx(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn cube_obj_loads_with_exact_volume_area_and_six_planes() {
        let (mesh, report) = parse_obj_str(&cube_text(), &flat()).unwrap();
        assert_eq!(mesh.triangle_count(), 12);
        assert_eq!(report.triangles, 12);
        assert_eq!(report.vertices, 8);
        assert_eq!(report.welded, 0);
        assert_eq!(report.flipped, 0, "the fixture is wound outward");
        assert!(!report.inside_out);
        assert!(report.convex && mesh.is_convex());
        assert!(approx(mesh.volume(), 1.0, 1e-12), "{}", mesh.volume());
        assert!(approx(mesh.surface_area(), 6.0, 1e-12));
        let (c, r) = mesh.bounding_sphere();
        assert!(c.distance(DVec3::splat(0.5)) < 1e-15);
        assert!(approx(r, 0.75f64.sqrt(), 1e-9));
        for t in 0..12 {
            let n = mesh.normal(t);
            let [a, b, cc] = mesh.triangle(t);
            let centroid = (a + b + cc) / 3.0;
            // Outward: from the centre towards the face.
            assert!(n.dot(centroid - DVec3::splat(0.5)) > 0.49);
            assert!(approx(n.length(), 1.0, 1e-15));
        }
        let planes = mesh.to_planes().unwrap();
        assert_eq!(planes.len(), 6);
        let names: Vec<&str> = planes.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["f0", "f1", "f2", "f3", "f4", "f5"]);
        for p in &planes {
            assert!(approx(p.normal.abs().max_element(), 1.0, 1e-15));
        }
        let solid = ConvexSolid::new(planes).unwrap();
        assert!(approx(solid.volume(), 1.0, 1e-9));
        assert_eq!(solid.facet_count(), 6);
    }

    #[test]
    fn cube_with_missing_face_reports_the_hole() {
        let mut faces = cube_faces();
        faces.remove(1);
        let err = parse_obj_str(&obj(&CUBE_V, &faces), &flat()).unwrap_err();
        let MeshError::Holes { edges, at } = err else {
            panic!("expected Holes, got {err:?}");
        };
        assert_eq!(edges, 4);
        assert!(CUBE_V.iter().any(|c| DVec3::from_array(*c) == at), "{at}");
        assert!(at.z == 1.0, "the hole is in the top face: {at}");
        let msg = err_text(&obj(&CUBE_V, &faces));
        assert!(
            msg.starts_with("the mesh is not closed: 4 boundary edges (a hole), one at ("),
            "{msg}"
        );
    }

    fn err_text(text: &str) -> String {
        parse_obj_str(text, &flat()).unwrap_err().to_string()
    }

    #[test]
    fn inside_out_cube_is_turned_outward() {
        let faces: Vec<Vec<usize>> = cube_faces()
            .into_iter()
            .map(|f| f.into_iter().rev().collect())
            .collect();
        let (mesh, report) = parse_obj_str(&obj(&CUBE_V, &faces), &flat()).unwrap();
        assert!(report.inside_out);
        assert_eq!(report.flipped, 12);
        assert!(approx(mesh.volume(), 1.0, 1e-12));
        assert!(report.to_string().contains("right side out"), "{report}");
        let hit = mesh
            .enter(
                &Ray::new(DVec3::new(-1.0, 0.3, 0.4), DVec3::X),
                f64::INFINITY,
            )
            .unwrap();
        assert_eq!(mesh.normal(hit.tri), DVec3::NEG_X);
    }

    #[test]
    fn one_reversed_face_is_repaired() {
        let mut faces = cube_faces();
        faces[3].reverse();
        let (mesh, report) = parse_obj_str(&obj(&CUBE_V, &faces), &flat()).unwrap();
        assert_eq!(report.flipped, 2);
        assert!(!report.inside_out);
        assert!(approx(mesh.volume(), 1.0, 1e-12));
        assert!(mesh.is_convex());
        for t in 0..12 {
            let [a, b, c] = mesh.triangle(t);
            assert!(mesh.normal(t).dot((a + b + c) / 3.0 - DVec3::splat(0.5)) > 0.49);
        }
    }

    #[test]
    fn duplicated_vertices_are_welded() {
        // Each face with its own 4 vertices; the copies moved by far less than the tolerance
        // (1e-9 of the diagonal, 1.7e-9 here), across grid cells.
        let mut verts = Vec::new();
        let mut faces = Vec::new();
        for (k, f) in cube_faces().iter().enumerate() {
            let mut face = Vec::new();
            for &i in f {
                let mut v = CUBE_V[i - 1];
                v[k % 3] += [0.0, 3e-10, -4e-10][k % 3];
                verts.push(v);
                face.push(verts.len());
            }
            faces.push(face);
        }
        assert_eq!(verts.len(), 24);
        let (mesh, report) = parse_obj_str(&obj(&verts, &faces), &flat()).unwrap();
        assert_eq!(report.vertices, 8);
        assert_eq!(mesh.vertex_count(), 8);
        assert_eq!(report.welded, 16);
        assert!(approx(mesh.volume(), 1.0, 1e-8));
        assert!(mesh.is_convex());
        assert!(report.to_string().contains("welded 16 duplicate vertices"));
        // A copy 1e-6 away is a different vertex: the cube then has gaps.
        verts[0][0] += 1e-6;
        let err = parse_obj_str(&obj(&verts, &faces), &flat()).unwrap_err();
        assert!(matches!(err, MeshError::Holes { .. }), "{err}");
    }

    #[test]
    fn vertex_normals_are_ignored_unless_smooth() {
        // Normals pointing away from the centre: a sphere's, wrong for a cube's flat faces.
        let mut text = String::new();
        for v in CUBE_V {
            text += &format!("v {} {} {}\n", v[0], v[1], v[2]);
        }
        for v in CUBE_V {
            let n = DVec3::from_array(v) - DVec3::splat(0.5);
            text += &format!("vn {} {} {}\n", n.x, n.y, n.z);
        }
        for f in cube_faces() {
            text += "f";
            for i in f {
                text += &format!(" {i}//{i}");
            }
            text += "\n";
        }
        let (flat_mesh, _) = parse_obj_str(&text, &flat()).unwrap();
        assert!(!flat_mesh.is_smooth());
        let (smooth, _) = parse_obj_str(&text, &ObjOptions { smooth: true }).unwrap();
        assert!(smooth.is_smooth());
        for t in 0..12 {
            for (b1, b2) in [(0.0, 0.0), (0.2, 0.3), (0.5, 0.5), (1.0 / 3.0, 1.0 / 3.0)] {
                assert_eq!(flat_mesh.shading_normal(t, b1, b2), flat_mesh.normal(t));
                let s = smooth.shading_normal(t, b1, b2);
                assert!(approx(s.length(), 1.0, 1e-12));
                assert!(
                    s.distance(smooth.normal(t)) > 0.1,
                    "{s} vs {}",
                    smooth.normal(t)
                );
            }
        }
        // At a corner the shading normal is the file's (normalised) corner normal.
        let t = 0;
        let corner = smooth.triangle(t)[0];
        let n = smooth.shading_normal(t, 0.0, 0.0);
        assert!(n.distance((corner - DVec3::splat(0.5)).normalize()) < 1e-12);
        // Smooth without file normals: computed ones, still not the flat normal.
        let (computed, _) = parse_obj_str(&cube_text(), &ObjOptions { smooth: true }).unwrap();
        let s = computed.shading_normal(0, 0.0, 0.0);
        assert!(s.distance(computed.normal(0)) > 0.1);
        assert!(s.dot(computed.normal(0)) > 0.0);
    }

    #[test]
    fn degenerate_triangles_are_removed_and_counted() {
        let mut verts = CUBE_V.to_vec();
        verts.push([0.5, 0.0, 0.0]); // on the edge 1–2
        let mut faces = cube_faces();
        faces.push(vec![1, 2, 9]); // collinear: zero area
        faces.push(vec![3, 7, 3]); // repeated vertex
        let (mesh, report) = parse_obj_str(&obj(&verts, &faces), &flat()).unwrap();
        assert_eq!(report.degenerate_removed, 2);
        assert_eq!(report.triangles, 12);
        assert_eq!(report.vertices, 8, "the unused vertex is dropped");
        assert!(approx(mesh.volume(), 1.0, 1e-12));
        assert!(
            report
                .to_string()
                .contains("removed 2 degenerate triangles"),
            "{report}"
        );
    }

    #[test]
    fn three_triangles_on_an_edge_are_non_manifold() {
        let mut verts = CUBE_V.to_vec();
        verts.push([0.5, -1.0, -1.0]);
        let mut faces = cube_faces();
        faces.push(vec![1, 2, 9]); // a fin on the edge 1–2
        let err = parse_obj_str(&obj(&verts, &faces), &flat()).unwrap_err();
        let MeshError::NonManifold { edges, at } = err else {
            panic!("expected NonManifold, got {err:?}");
        };
        assert_eq!(edges, 1);
        assert!(at == DVec3::ZERO || at == DVec3::X, "{at}");
        assert!(err.to_string().contains("1 edge shared by more than two"));
    }

    #[test]
    fn non_orientable_and_flat_meshes_are_refused() {
        // The 6-vertex real projective plane: closed, every edge twice, one-sided.
        let rp2: Vec<[usize; 3]> = [
            [1, 2, 3],
            [1, 3, 4],
            [1, 4, 5],
            [1, 5, 6],
            [1, 6, 2],
            [2, 3, 5],
            [3, 4, 6],
            [4, 5, 2],
            [5, 6, 3],
            [6, 2, 4],
        ]
        .iter()
        .map(|t| t.map(|i| i - 1))
        .collect();
        let pts = vec![
            DVec3::new(1.0, 0.1, 0.2),
            DVec3::new(-0.9, 0.2, -0.1),
            DVec3::new(0.1, 1.1, 0.3),
            DVec3::new(0.2, -1.0, 0.1),
            DVec3::new(-0.1, 0.3, 1.2),
            DVec3::new(0.3, -0.2, -0.9),
        ];
        let err = TriMesh::from_triangles(pts, rp2, None, &flat()).unwrap_err();
        assert!(matches!(err, MeshError::NonOrientable { .. }), "{err}");
        // Two triangles back to back: closed and orientable, but no volume.
        let pts = vec![DVec3::ZERO, DVec3::X, DVec3::Y];
        let err =
            TriMesh::from_triangles(pts, vec![[0, 1, 2], [0, 2, 1]], None, &flat()).unwrap_err();
        assert!(matches!(err, MeshError::NoVolume { .. }), "{err}");
        // Bad input to from_triangles.
        let err =
            TriMesh::from_triangles(vec![DVec3::ZERO], vec![[0, 0, 3]], None, &flat()).unwrap_err();
        assert!(matches!(err, MeshError::BadIndex { index: 3, .. }), "{err}");
        let err = TriMesh::from_triangles(
            vec![DVec3::ZERO, DVec3::X, DVec3::new(f64::NAN, 0.0, 0.0)],
            vec![[0, 1, 2]],
            None,
            &flat(),
        )
        .unwrap_err();
        assert!(matches!(err, MeshError::NonFinite { index: 2 }), "{err}");
        let err = TriMesh::from_triangles(
            vec![DVec3::ZERO, DVec3::X, DVec3::Y],
            vec![[0, 1, 2]],
            Some(vec![DVec3::Z]),
            &flat(),
        )
        .unwrap_err();
        assert!(matches!(err, MeshError::NormalCount { .. }), "{err}");
    }

    fn bumpy_sphere() -> TriMesh {
        let (v, f) = icosphere(3, |d| {
            1.0 + 0.3 * (3.0 * d.x).sin() * (2.0 * d.y + 0.5).sin() * (2.0 * d.z).cos()
        });
        let (mesh, report) = TriMesh::from_triangles(v, f, None, &flat()).unwrap();
        assert_eq!(report.triangles, 1280);
        assert!(!report.convex);
        mesh
    }

    fn check_against_brute_force(mesh: &TriMesh, lo: DVec3, hi: DVec3, seed: u64) -> usize {
        let mut rng = Mix(seed);
        let mut hits = 0;
        for i in 0..10_000 {
            let ray = Ray::new(rng.in_box(lo, hi), rng.dir());
            let t_max = if i % 3 == 0 {
                rng.f() * 4.0
            } else {
                f64::INFINITY
            };
            for front in [true, false] {
                let (tmin, tmax) = (mesh.t_eps(), if front { t_max } else { f64::INFINITY });
                let fast = mesh.nearest(&ray, tmin, tmax, front);
                let slow = mesh.nearest_brute(&ray, tmin, tmax, front);
                match (fast, slow) {
                    (None, None) => {}
                    (Some(a), Some(b)) => {
                        hits += 1;
                        assert!(
                            approx(a.t, b.t, 1e-12 * (1.0 + b.t)),
                            "ray {i}: bvh t {} vs brute {}",
                            a.t,
                            b.t
                        );
                        if a.tri != b.tri {
                            // A tie on a shared edge: the same point.
                            assert!(ray.at(a.t).distance(ray.at(b.t)) < 1e-12);
                        }
                    }
                    (a, b) => panic!("ray {i} ({ray:?}): bvh {a:?} vs brute force {b:?}"),
                }
            }
        }
        hits
    }

    #[test]
    fn bvh_matches_brute_force_on_nonconvex_meshes() {
        let (l, report) = parse_obj_str(&l_prism_text(), &flat()).unwrap();
        assert!(!report.convex && !l.is_convex());
        assert!(l.to_planes().is_none());
        assert_eq!(report.flipped, 0);
        assert_eq!(l.triangle_count(), 20);
        assert!(approx(l.volume(), 3.0, 1e-12));
        assert!(approx(l.surface_area(), 14.0, 1e-12));
        let hits = check_against_brute_force(&l, DVec3::splat(-1.0), DVec3::new(3.0, 3.0, 2.0), 3);
        assert!(hits > 2000, "{hits}");
        let bumpy = bumpy_sphere();
        let hits = check_against_brute_force(&bumpy, DVec3::splat(-1.5), DVec3::splat(1.5), 5);
        assert!(hits > 2000, "{hits}");
    }

    /// Alternates exit/enter from an inside point until the ray escapes; returns the hits as
    /// (distance from `p`, is an exit).
    fn walk(mesh: &TriMesh, p: DVec3, d: DVec3) -> Vec<(f64, bool)> {
        let mut events = Vec::new();
        let mut origin = p;
        let mut t_total = 0.0;
        for _ in 0..32 {
            let ex = mesh
                .exit(&Ray::new(origin, d))
                .unwrap_or_else(|| panic!("leak: no exit from {origin} along {d} (start {p})"));
            assert!(ex.t.is_finite() && ex.b1.is_finite() && ex.b2.is_finite());
            origin += d * ex.t;
            t_total += ex.t;
            events.push((t_total, true));
            match mesh.enter(&Ray::new(origin, d), f64::INFINITY) {
                None => return events,
                Some(en) => {
                    assert!(mesh.normal(en.tri).dot(d) < 0.0);
                    origin += d * en.t;
                    t_total += en.t;
                    events.push((t_total, false));
                }
            }
        }
        panic!("no escape after 32 crossings from {p} along {d}");
    }

    fn feature_points(mesh: &TriMesh) -> Vec<DVec3> {
        let mut pts = mesh.positions().to_vec();
        for t in 0..mesh.triangle_count() {
            let [a, b, c] = mesh.triangle(t);
            pts.extend([0.5 * (a + b), 0.5 * (b + c), 0.5 * (c + a)]);
        }
        pts
    }

    #[test]
    fn rays_from_inside_never_leak() {
        let (l, _) = parse_obj_str(&l_prism_text(), &flat()).unwrap();
        let targets = feature_points(&l);
        let mut rng = Mix(17);
        let mut n = 0;
        let mut re_entries = 0;
        while n < 20_000 {
            let p = rng.in_box(DVec3::ZERO, DVec3::new(2.0, 2.0, 1.0));
            if !in_l(p) {
                continue;
            }
            n += 1;
            // A random direction: every segment between hits is inside or outside as it must.
            let d = rng.dir();
            let events = walk(&l, p, d);
            assert_eq!(events.len() % 2, 1);
            re_entries += events.len() / 2;
            let mut t_prev = 0.0;
            for (k, &(t, is_exit)) in events.iter().enumerate() {
                assert_eq!(is_exit, k % 2 == 0);
                let q = p + d * t;
                assert!(on_l_surface(q, 1e-12), "hit {q} is off the surface");
                let mid = p + d * (0.5 * (t_prev + t));
                assert_eq!(
                    in_l(mid),
                    is_exit,
                    "segment before hit {k} from {p} along {d}"
                );
                t_prev = t;
            }
            assert!(!in_l(p + d * (t_prev + 1e-6)));
            // Aimed exactly at a vertex or an edge midpoint.
            let target = targets[rng.below(targets.len())];
            let d = (target - p).normalize();
            let events = walk(&l, p, d);
            assert_eq!(events.len() % 2, 1);
            // Through the target the ray either leaves or (at the reflex edge) only touches
            // the surface and goes on inside; either way every stretch is on the right side.
            let mut t_prev = 0.0;
            for (k, &(t, is_exit)) in events.iter().enumerate() {
                assert!(on_l_surface(p + d * t, 1e-12));
                assert!(t > t_prev);
                let mid = p + d * (0.5 * (t_prev + t));
                assert_eq!(
                    in_l(mid),
                    is_exit,
                    "aimed at {target}: stretch before hit {k}"
                );
                t_prev = t;
            }
            assert!(!in_l(p + d * (t_prev + 1e-6)));
        }
        assert!(
            re_entries > 100,
            "the L must make some rays re-enter: {re_entries}"
        );

        // A convex icosphere: every ray leaves once, and an aimed ray leaves at its target.
        let (v, f) = icosphere(2, |_| 1.0);
        let (ball, report) = TriMesh::from_triangles(v, f, None, &flat()).unwrap();
        assert_eq!(
            report.flipped, 0,
            "the icosahedron fixture is wound outward"
        );
        assert!(report.convex);
        let targets = feature_points(&ball);
        for _ in 0..20_000 {
            let p = loop {
                let q = rng.in_box(DVec3::splat(-0.9), DVec3::splat(0.9));
                if q.length() < 0.9 {
                    break q;
                }
            };
            let d = rng.dir();
            let events = walk(&ball, p, d);
            assert_eq!(events.len(), 1);
            let r = (p + d * events[0].0).length();
            assert!(r > 0.95 && r <= 1.0 + 1e-12, "{r}");
            let target = targets[rng.below(targets.len())];
            let d = (target - p).normalize();
            let ex = ball.exit(&Ray::new(p, d)).unwrap();
            assert!(ball.normal(ex.tri).dot(d) > 0.0);
            assert!(
                (p + d * ex.t).distance(target) < 1e-12,
                "aimed at {target}, left at {}",
                p + d * ex.t
            );
            assert_eq!(walk(&ball, p, d).len(), 1);
        }
    }

    #[test]
    fn axis_parallel_rays_at_edges_and_vertices_hit_without_nan() {
        let (cube, _) = parse_obj_str(&cube_text(), &flat()).unwrap();
        let mut count = 0;
        for axis in 0..3 {
            for sign in [1.0, -1.0] {
                let mut dir = DVec3::ZERO;
                dir[axis] = sign;
                for u in [0.0, 0.5, 1.0] {
                    for v in [0.0, 0.5, 1.0] {
                        let mut o = DVec3::ZERO;
                        o[(axis + 1) % 3] = u;
                        o[(axis + 2) % 3] = v;
                        o[axis] = if sign > 0.0 { -1.0 } else { 2.0 };
                        let ray = Ray::new(o, dir);
                        let hit = cube
                            .enter(&ray, f64::INFINITY)
                            .unwrap_or_else(|| panic!("{ray:?} missed"));
                        assert!(hit.b1.is_finite() && hit.b2.is_finite());
                        assert!(approx(hit.t, 1.0, 1e-12), "{ray:?}: {hit:?}");
                        assert_eq!(cube.normal(hit.tri), -dir);
                        let p = ray.at(hit.t);
                        let out = cube.exit(&Ray::new(p, dir)).unwrap();
                        assert!(approx(out.t, 1.0, 1e-12), "{ray:?}: {out:?}");
                        assert_eq!(cube.normal(out.tri), dir);
                        assert!(cube.enter(&Ray::new(p + dir * out.t, dir), 1e9).is_none());
                        count += 1;
                    }
                }
                // From the centre through a face centre: on the quad's diagonal.
                let out = cube.exit(&Ray::new(DVec3::splat(0.5), dir)).unwrap();
                assert!(approx(out.t, 0.5, 1e-12));
                // Just outside the slab of the box: a miss, not a NaN-driven hit.
                let mut o = DVec3::splat(0.5);
                o[axis] = if sign > 0.0 { -1.0 } else { 2.0 };
                o[(axis + 1) % 3] = 1.0 + 1e-9;
                assert!(cube.enter(&Ray::new(o, dir), f64::INFINITY).is_none());
            }
        }
        assert_eq!(count, 54);
    }

    #[test]
    fn malformed_obj_is_an_error_not_a_panic() {
        let tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
        let cases = [
            String::new(),
            "garbage\nmore garbage 1 2 3\n".to_string(),
            "f 1 2 3\n".to_string(),
            format!("{tri}f 1 2 4\n"),
            format!("{tri}f 0 1 2\n"),
            format!("{tri}f -4 1 2\n"),
            format!("{tri}f 1 2 x\n"),
            format!("{tri}f 1 2 99999999999999999999999\n"),
            format!("{tri}f 1/1 2/1 3/1\n"),
            format!("{tri}vn 0 0 1\nf 1//0 2//1 3//1\n"),
            format!("{tri}vn 0 0 1\nf 1//2 2//1 3//1\n"),
            format!("{tri}f 1/2/3/4 2 3\n"),
            format!("{tri}f 1 2 3\n"),
            "v 0 0\nf 1 1 1\n".to_string(),
            "v a b c\n".to_string(),
            format!("{tri}v nan 0 0\nf 1 2 4\nf 1 4 3\n"),
            format!("{tri}v 1e400 0 0\nf 1 2 4\n"),
            format!("{tri}f\nf 1\nf 1 2\n"),
            "o\ng\nusemtl nothing\nmtllib missing.mtl\n".to_string(),
        ];
        for text in &cases {
            for smooth in [false, true] {
                let r = parse_obj_str(text, &ObjOptions { smooth });
                assert!(r.is_err(), "{text:?} was accepted");
                assert!(!r.unwrap_err().to_string().is_empty());
            }
        }
        let err = parse_obj_str(&format!("{tri}f 1 2 4\n"), &flat()).unwrap_err();
        assert!(
            matches!(err, MeshError::Syntax { line: 4, .. }),
            "{err:?}: {err}"
        );
        let err = parse_obj_str(&format!("{tri}v nan 0 0\nf 1 2 4\n"), &flat()).unwrap_err();
        assert!(matches!(err, MeshError::Syntax { line: 4, .. }), "{err}");
        assert!(parse_obj(&[0xff, 0xfe, 0x00, 0x80][..], &flat()).is_err());
    }

    #[test]
    fn convex_solid_round_trips_through_planes() {
        // A dodecahedron (planes along the icosahedron's vertices), turned and moved.
        let (ico, _) = icosphere(0, |_| 1.0);
        let solid = ConvexSolid::new(ico.iter().map(|&n| FacetPlane::new(n, 1.0, "p")).collect())
            .unwrap()
            .transformed(
                1.7,
                DQuat::from_euler(glam::EulerRot::XYZ, 0.3, -0.8, 1.9),
                DVec3::new(0.4, -2.0, 5.0),
            )
            .unwrap();
        let mut positions = Vec::new();
        let mut tris = Vec::new();
        for t in solid.triangles() {
            let i = positions.len();
            positions.extend(t);
            tris.push([i, i + 1, i + 2]);
        }
        let (mesh, report) = TriMesh::from_triangles(positions, tris, None, &flat()).unwrap();
        assert!(report.convex, "{report}");
        assert_eq!(report.vertices, 20);
        assert!(approx(
            mesh.volume(),
            solid.volume(),
            1e-12 * solid.volume()
        ));
        assert!(approx(
            mesh.surface_area(),
            solid.surface_area(),
            1e-12 * solid.surface_area()
        ));
        let planes = mesh.to_planes().unwrap();
        assert_eq!(planes.len(), 12);
        let back = ConvexSolid::new(planes.clone()).unwrap();
        assert!(approx(back.volume(), solid.volume(), 1e-9 * solid.volume()));
        for p in &planes {
            assert!(
                solid
                    .planes()
                    .iter()
                    .any(|q| q.normal.distance(p.normal) < 1e-12 && approx(q.d, p.d, 1e-12)),
                "{p:?}"
            );
        }
    }

    #[test]
    fn load_obj_reads_a_file_and_names_it_in_errors() {
        let dir = tempfile::tempdir().unwrap();
        let good = dir.path().join("cube.obj");
        std::fs::write(&good, cube_text()).unwrap();
        let (mesh, _) = load_obj(&good, &flat()).unwrap();
        assert_eq!(mesh.triangle_count(), 12);
        let missing = dir.path().join("missing-stone.obj");
        let err = load_obj(&missing, &flat()).unwrap_err();
        assert!(err.to_string().contains("missing-stone.obj"), "{err}");
        assert!(matches!(err.root(), MeshError::Io(_)));
        let mut faces = cube_faces();
        faces.pop();
        let open = dir.path().join("open.obj");
        std::fs::write(&open, obj(&CUBE_V, &faces)).unwrap();
        let err = load_obj(&open, &flat()).unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains("open.obj: the mesh is not closed: 4 boundary edges"),
            "{msg}"
        );
        assert!(matches!(err.root(), MeshError::Holes { edges: 4, .. }));
    }

    #[test]
    fn multiple_objects_are_merged() {
        let mut text = String::from("o first\n");
        text += &cube_text();
        text += "o second\n";
        for v in CUBE_V {
            text += &format!("v {} {} {}\n", v[0] + 3.0, v[1], v[2]);
        }
        for f in cube_faces() {
            text += "f";
            for i in f {
                text += &format!(" {}", i + 8);
            }
            text += "\n";
        }
        let (mesh, report) = parse_obj_str(&text, &flat()).unwrap();
        assert_eq!(report.triangles, 24);
        assert_eq!(report.vertices, 16);
        assert!(approx(mesh.volume(), 2.0, 1e-12));
        assert!(
            !report.convex,
            "two separate cubes are not one convex solid"
        );
        // From inside the first cube along +x: out, into the second, out again.
        let d = DVec3::X;
        let p = DVec3::new(0.5, 0.5, 0.5);
        let events = walk(&mesh, p, d);
        assert_eq!(events.len(), 3);
        assert!(approx(events[1].0, 2.5, 1e-12) && approx(events[2].0, 3.5, 1e-12));
    }

    #[test]
    fn bvh_leaves_hold_at_most_four_and_cover_every_triangle() {
        let mesh = bumpy_sphere();
        let bvh = &mesh.bvh;
        let mut seen = vec![0; mesh.triangle_count()];
        let mut stack = vec![(0usize, 0usize)];
        let mut max_depth = 0;
        while let Some((n, depth)) = stack.pop() {
            max_depth = max_depth.max(depth);
            let nd = bvh.nodes[n];
            if nd.count > 0 {
                assert!(nd.count as usize <= LEAF);
                for &t in &bvh.order[nd.start as usize..(nd.start + nd.count) as usize] {
                    seen[t as usize] += 1;
                    let [a, b, c] = mesh.triangle(t as usize);
                    for p in [a, b, c] {
                        assert!(p.cmpge(nd.lo).all() && p.cmple(nd.hi).all());
                    }
                }
            } else {
                for child in [nd.start as usize, nd.start as usize + 1] {
                    let cn = bvh.nodes[child];
                    assert!(cn.lo.cmpge(nd.lo).all() && cn.hi.cmple(nd.hi).all());
                    stack.push((child, depth + 1));
                }
            }
        }
        assert!(seen.iter().all(|&s| s == 1));
        assert!(max_depth < 20, "{max_depth}");
    }

    #[test]
    fn report_display_is_one_line() {
        let report = MeshReport {
            vertices: 8,
            triangles: 12,
            welded: 16,
            degenerate_removed: 1,
            flipped: 2,
            inside_out: false,
            convex: true,
        };
        assert_eq!(
            report.to_string(),
            "8 vertices, 12 triangles, convex; welded 16 duplicate vertices, \
             removed 1 degenerate triangle, re-oriented 2 inverted triangles"
        );
        let clean = MeshReport {
            vertices: 8,
            triangles: 12,
            ..Default::default()
        };
        assert_eq!(clean.to_string(), "8 vertices, 12 triangles, not convex");
    }
}
