//! Clean-up of a triangle soup into a closed, consistently outward solid: weld, drop degenerate
//! triangles, check that it is closed and manifold, orient, shading normals. Runs once per
//! load, before the BVH is built; the ray queries never need it.

use std::collections::HashMap;

use glam::DVec3;

use super::bvh::Bvh;
use super::{MeshError, MeshReport, ObjOptions, TriMesh};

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
        check_input(&positions, &tris, vertex_normals.as_deref())?;
        let (used, lo, hi) = used_bounds(&positions, &tris)?;
        let diag = (hi - lo).length();

        // Weld on a hash grid whose cells are as large as the tolerance.
        let (weld_of, welded_pos) = weld(&positions, &used, lo, 1e-9 * diag);
        let welded = used.iter().filter(|&&u| u).count() - welded_pos.len();

        let mut kept = drop_degenerate(&tris, &weld_of, &welded_pos, diag);
        let degenerate_removed = tris.len() - kept.len();
        if kept.is_empty() {
            return Err(MeshError::Empty);
        }

        let (final_of, final_pos) = compact(&mut kept, &welded_pos);
        drop(positions);
        let positions = final_pos;
        let mut tris = kept;

        let flipped = orient(&positions, &mut tris, 0.5 * (lo + hi))?;

        // Shading normals, only when asked for: the given ones per welded vertex.
        let vertex_normals = opts.smooth.then(|| {
            let given = given_normals(
                positions.len(),
                vertex_normals.as_deref(),
                &weld_of,
                &final_of,
            );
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
}

/// Rejects input that cannot be a mesh: a non-finite position, a normal count other than the
/// vertex count, an index past the vertices, no triangles, more triangles than the BVH indexes.
fn check_input(
    positions: &[DVec3],
    tris: &[[usize; 3]],
    vertex_normals: Option<&[DVec3]>,
) -> Result<(), MeshError> {
    if let Some(index) = positions.iter().position(|p| !p.is_finite()) {
        return Err(MeshError::NonFinite { index });
    }
    if let Some(n) = vertex_normals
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
    Ok(())
}

/// Which vertices the triangles use, and their bounding box; an error when the box is
/// infinite or has no extent.
fn used_bounds(
    positions: &[DVec3],
    tris: &[[usize; 3]],
) -> Result<(Vec<bool>, DVec3, DVec3), MeshError> {
    let mut used = vec![false; positions.len()];
    for tri in tris {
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
    Ok((used, lo, hi))
}

/// The triangles on welded vertices, without those that repeat a vertex or whose area is
/// below 10⁻¹² of the squared diagonal `diag`.
fn drop_degenerate(
    tris: &[[usize; 3]],
    weld_of: &[usize],
    welded_pos: &[DVec3],
    diag: f64,
) -> Vec<[usize; 3]> {
    let min_cross = 2.0 * 1e-12 * diag * diag;
    let mut kept: Vec<[usize; 3]> = Vec::with_capacity(tris.len());
    for tri in tris {
        let w = [weld_of[tri[0]], weld_of[tri[1]], weld_of[tri[2]]];
        let [a, b, c] = w.map(|i| welded_pos[i]);
        let repeated = w[0] == w[1] || w[1] == w[2] || w[0] == w[2];
        if repeated || !((b - a).cross(c - a).length() >= min_cross) {
            continue;
        }
        kept.push(w);
    }
    kept
}

/// Keeps only the welded vertices that `tris` use, renumbering `tris` in order of first use.
/// Returns each welded vertex's new index (`usize::MAX` for dropped ones) and the positions.
fn compact(tris: &mut [[usize; 3]], welded_pos: &[DVec3]) -> (Vec<usize>, Vec<DVec3>) {
    let mut final_of = vec![usize::MAX; welded_pos.len()];
    let mut final_pos = Vec::new();
    for tri in tris.iter_mut() {
        for i in tri.iter_mut() {
            if final_of[*i] == usize::MAX {
                final_of[*i] = final_pos.len();
                final_pos.push(welded_pos[*i]);
            }
            *i = final_of[*i];
        }
    }
    (final_of, final_pos)
}

/// The sum of the given unit normals at each of the `vertices` final vertices (zero where none
/// was given), through the input → welded (`weld_of`) → final (`final_of`) renumbering.
fn given_normals(
    vertices: usize,
    vertex_normals: Option<&[DVec3]>,
    weld_of: &[usize],
    final_of: &[usize],
) -> Vec<DVec3> {
    let mut given = vec![DVec3::ZERO; vertices];
    if let Some(normals) = vertex_normals {
        for (n, &w) in normals.iter().zip(weld_of) {
            if w != usize::MAX && final_of[w] != usize::MAX && n.is_finite() {
                given[final_of[w]] += n.normalize_or_zero();
            }
        }
    }
    given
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
    let edges = edge_uses(tris);
    check_closed_manifold(&edges, positions)?;
    let adj = neighbours(&edges, tris.len());
    drop(edges);

    let (comp, mut flip, n_comp) = winding(positions, tris, &adj)?;
    for (t, tri) in tris.iter_mut().enumerate() {
        if flip[t] {
            tri.swap(1, 2);
        }
    }
    turn_outward(positions, tris, center, &comp, n_comp, &mut flip)?;
    Ok(flip.iter().filter(|&&f| f).count())
}

/// Edge map: each undirected edge with the triangles that use it.
fn edge_uses(tris: &[[usize; 3]]) -> HashMap<(usize, usize), EdgeUses> {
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
    edges
}

/// An error for edges used by more than two triangles, then for edges used by one: how many,
/// and where the lowest-numbered one starts.
fn check_closed_manifold(
    edges: &HashMap<(usize, usize), EdgeUses>,
    positions: &[DVec3],
) -> Result<(), MeshError> {
    let report_edges = |pred: &dyn Fn(usize) -> bool| -> Option<(usize, DVec3)> {
        let mut n = 0;
        let mut first: Option<(usize, usize)> = None;
        for (&key, e) in edges {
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
    Ok(())
}

/// Neighbour across each edge slot of the `triangles`, and whether it runs the edge the same
/// way. Every edge must have two uses ([`check_closed_manifold`]).
fn neighbours(
    edges: &HashMap<(usize, usize), EdgeUses>,
    triangles: usize,
) -> Vec<[(usize, bool); 3]> {
    let mut adj = vec![[(usize::MAX, false); 3]; triangles];
    for e in edges.values() {
        let [(t0, k0, f0), (t1, k1, f1)] = e.uses;
        adj[t0][k0] = (t1, f0 == f1);
        adj[t1][k1] = (t0, f0 == f1);
    }
    adj
}

/// Flood fill: a neighbour that runs the shared edge the same way needs the opposite flip
/// state. Returns each triangle's connected component, whether it must be flipped to agree
/// with the first triangle of its component, and the number of components; an error where
/// no flip agrees with every neighbour.
fn winding(
    positions: &[DVec3],
    tris: &[[usize; 3]],
    adj: &[[(usize, bool); 3]],
) -> Result<(Vec<usize>, Vec<bool>, usize), MeshError> {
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
    Ok((comp, flip, n_comp))
}

/// Outward: each component's signed volume about `center` must be positive. Reverses the
/// triangles of each component whose volume is negative (toggling their `flip`); an error for
/// a component with no volume.
fn turn_outward(
    positions: &[DVec3],
    tris: &mut [[usize; 3]],
    center: DVec3,
    comp: &[usize],
    n_comp: usize,
    flip: &mut [bool],
) -> Result<(), MeshError> {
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
    Ok(())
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
