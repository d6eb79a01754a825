//! Tests of the mesh module: import and its errors, repair, convexity, and the ray queries
//! (against brute force, and for leaks at edges and vertices).

use super::*;
use crate::geometry::ConvexSolid;
use glam::DQuat;

use super::bvh::LEAF;
use crate::geometry::convex::FacetPlane;
use crate::geometry::ray::Ray;
use std::collections::HashMap;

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
    let err = TriMesh::from_triangles(pts, vec![[0, 1, 2], [0, 2, 1]], None, &flat()).unwrap_err();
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
