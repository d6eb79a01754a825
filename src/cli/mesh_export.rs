//! `gemscope mesh`: the first stone of a scene, as the renderer sees it (after `size_mm`,
//! `rotation_deg`, `position_mm` and `camera.rock_deg`, in scene millimetres), written as a
//! triangulated Wavefront OBJ, so another renderer can be given exactly the same solid.
//!
//! A convex stone's facets are convex polygons: each is fan-triangulated from its first corner,
//! keeping the outward winding of [`ConvexSolid::facet_polygons`]. Corners that adjacent facets
//! share (computed once per facet by clipping, so equal only to rounding) are welded within
//! 10⁻⁹ of the stone's bounding-sphere radius, which makes the file a closed, manifold mesh.
//! Flat faces, no normals, no texture coordinates. OBJ syntax: `v x y z`, `f i j k` with
//! 1-based indices (Wavefront "Object Files (.obj)", Advanced Visualizer manual, appendix B1).

use std::fmt::Write as _;

use glam::DVec3;

use crate::geometry::{ConvexSolid, Shape};

/// What was written.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjStats {
    /// Flat facets (convex stone) or triangles (any other mesh).
    pub facets: usize,
    pub vertices: usize,
    pub triangles: usize,
    /// Enclosed volume, mm³ (divergence theorem over the written triangles).
    pub volume_mm3: f64,
}

/// The shape as OBJ text, with its counts. `header` lines are written as `#` comments.
pub fn shape_to_obj(shape: &Shape, header: &[String]) -> (String, ObjStats) {
    let (positions, tris, facets) = match shape {
        Shape::Convex(s) => convex_triangles(s),
        Shape::Mesh(m) => (
            m.positions().to_vec(),
            m.triangles().to_vec(),
            m.triangle_count(),
        ),
    };
    let mut text = String::new();
    for h in header {
        for line in h.lines() {
            let _ = writeln!(text, "# {line}");
        }
    }
    for p in &positions {
        // `{}` prints the shortest decimal that reads back as the same f64.
        let _ = writeln!(text, "v {} {} {}", p.x, p.y, p.z);
    }
    for t in &tris {
        let _ = writeln!(text, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    let volume_mm3 = tris
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| positions[i]);
            a.dot(b.cross(c))
        })
        .sum::<f64>()
        / 6.0;
    let stats = ObjStats {
        facets,
        vertices: positions.len(),
        triangles: tris.len(),
        volume_mm3,
    };
    (text, stats)
}

/// `gemscope mesh SCENE --out stone.obj`: writes the first stone and says what it wrote.
pub(super) fn mesh_cmd(args: &super::StoneArgs, out: &std::path::Path) -> anyhow::Result<()> {
    let scene = super::scene_from_args(&super::SceneArgs {
        scene: args.scene.clone(),
        set: args.set.clone(),
        ..Default::default()
    })?;
    let gem = scene
        .gems
        .first()
        .ok_or_else(|| anyhow::anyhow!("{}: the scene has no stone", args.scene.display()))?;
    let header = vec![
        format!(
            "gemscope {} mesh: the first stone of {}, in scene mm",
            env!("CARGO_PKG_VERSION"),
            args.scene.display()
        ),
        "flat facets, fan-triangulated, outward winding, no normals".to_string(),
    ];
    let (text, stats) = shape_to_obj(&gem.solid, &header);
    crate::io::write_atomic(out, text.as_bytes())?;
    println!(
        "wrote {} ({} facets, {} vertices, {} triangles, volume {} mm³)",
        out.display(),
        stats.facets,
        stats.vertices,
        stats.triangles,
        stats.volume_mm3
    );
    Ok(())
}

/// Welded corners and the fan triangles of every facet polygon (outward winding).
fn convex_triangles(s: &ConvexSolid) -> (Vec<DVec3>, Vec<[usize; 3]>, usize) {
    let (_, radius) = s.bounding_sphere();
    let tol = 1e-9 * radius.max(f64::MIN_POSITIVE);
    let mut positions: Vec<DVec3> = Vec::new();
    let mut index_of = |p: DVec3| -> usize {
        // A few hundred corners at most: a linear search is fast enough and exact about the
        // tolerance (no grid-cell boundary cases).
        match positions.iter().position(|q| q.distance(p) <= tol) {
            Some(i) => i,
            None => {
                positions.push(p);
                positions.len() - 1
            }
        }
    };
    let mut tris = Vec::new();
    let mut facets = 0;
    for poly in s.facet_polygons() {
        let idx: Vec<usize> = poly.iter().map(|p| index_of(*p)).collect();
        // Drop corners that welded onto their neighbour (a facet with a vanishing edge).
        let mut ring: Vec<usize> = Vec::with_capacity(idx.len());
        for i in idx {
            if ring.last() != Some(&i) {
                ring.push(i);
            }
        }
        while ring.len() > 1 && ring.first() == ring.last() {
            ring.pop();
        }
        if ring.len() < 3 {
            continue;
        }
        facets += 1;
        for k in 1..ring.len() - 1 {
            tris.push([ring[0], ring[k], ring[k + 1]]);
        }
    }
    (positions, tris, facets)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::cuts::Cut;

    #[test]
    fn a_round_brilliant_becomes_a_closed_mesh_of_the_same_volume() {
        let cut: Cut = toml::from_str("style = \"round-brilliant\"").expect("cut");
        let (solid, _) = cut.solid(1.76).expect("solid");
        let (text, stats) = shape_to_obj(&Shape::Convex(solid.clone()), &["test".into()]);
        assert_eq!(stats.facets, solid.facet_count());
        assert!(
            (stats.volume_mm3 - solid.volume()).abs() <= 1e-12 * solid.volume(),
            "{} vs {}",
            stats.volume_mm3,
            solid.volume()
        );
        // Closed: every edge is used once in each direction.
        let mut edges = std::collections::HashMap::new();
        for line in text.lines().filter(|l| l.starts_with("f ")) {
            let f: Vec<usize> = line[2..]
                .split_whitespace()
                .map(|s| s.parse().expect("index"))
                .collect();
            for k in 0..3 {
                *edges.entry((f[k], f[(k + 1) % 3])).or_insert(0) += 1;
            }
        }
        for (&(a, b), &n) in &edges {
            assert_eq!(n, 1, "edge {a}-{b} used {n} times");
            assert_eq!(edges.get(&(b, a)), Some(&1), "edge {a}-{b} has no twin");
        }
        // Euler: V − E + F = 2 for a closed genus-0 surface.
        let (v, e, f) = (stats.vertices, edges.len() / 2, stats.triangles);
        assert_eq!(v as i64 - e as i64 + f as i64, 2);
    }
}
