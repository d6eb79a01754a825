//! Tests of `geometry::convex`: exact facet solids, their rays and the two plane loops.

use super::outline::{clip, square_in_plane};
use super::*;

fn cube() -> ConvexSolid {
    let axes = [
        DVec3::X,
        DVec3::NEG_X,
        DVec3::Y,
        DVec3::NEG_Y,
        DVec3::Z,
        DVec3::NEG_Z,
    ];
    ConvexSolid::new(
        axes.iter()
            .map(|&n| FacetPlane::new(n, 1.0, "face"))
            .collect(),
    )
    .expect("cube")
}

/// A small deterministic generator for test rays (SplitMix64; Steele, Lea & Flood,
/// OOPSLA 2014), shared by the geometry tests.
pub(crate) struct Mix(pub(crate) u64);
impl Mix {
    pub(crate) fn f(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    pub(crate) fn dir(&mut self) -> DVec3 {
        let z = 2.0 * self.f() - 1.0;
        let phi = std::f64::consts::TAU * self.f();
        let r = (1.0 - z * z).sqrt();
        DVec3::new(r * phi.cos(), r * phi.sin(), z)
    }
}

#[test]
fn cube_volume_area_and_facets() {
    let c = cube();
    assert_eq!(c.facet_count(), 6);
    assert!((c.volume() - 8.0).abs() < 1e-9);
    assert!((c.surface_area() - 24.0).abs() < 1e-9);
    for poly in c.facet_polygons() {
        assert_eq!(poly.len(), 4);
    }
}

#[test]
fn known_ray_hits_known_facet_at_known_distance() {
    let c = cube();
    let hit = c
        .enter(
            &Ray::new(DVec3::new(-5.0, 0.3, 0.2), DVec3::X),
            f64::INFINITY,
        )
        .expect("hit");
    assert!((hit.t - 4.0).abs() < 1e-12);
    assert_eq!(c.normal(hit.facet), DVec3::NEG_X);
    let inside = Ray::new(DVec3::new(-1.0, 0.3, 0.2), DVec3::X);
    let out = c.exit(&inside).expect("exit");
    assert!((out.t - 2.0).abs() < 1e-12);
    assert_eq!(c.normal(out.facet), DVec3::X);
    // Oblique: from (0,0,5) along (0.5,0.5,-4) enters the top face at (0.5, 0.5, 1).
    let d = DVec3::new(0.5, 0.5, -4.0).normalize();
    let hit = c
        .enter(&Ray::new(DVec3::new(0.0, 0.0, 5.0), d), f64::INFINITY)
        .expect("hit");
    assert_eq!(c.normal(hit.facet), DVec3::Z);
    assert!((hit.t - DVec3::new(0.5, 0.5, -4.0).length()).abs() < 1e-12);
    // Exactly through a vertex: entering and leaving coincide, so it grazes (a miss).
    let corner = DVec3::new(1.0, 1.0, -4.0).normalize();
    assert!(
        c.enter(&Ray::new(DVec3::new(0.0, 0.0, 5.0), corner), f64::INFINITY)
            .is_none()
    );
    assert!(
        c.enter(&Ray::new(DVec3::new(0.0, 0.0, 5.0), DVec3::Z), 1e9)
            .is_none()
    );
    assert!(
        c.enter(&Ray::new(DVec3::new(-5.0, 0.0, 0.0), DVec3::X), 3.9)
            .is_none()
    );
}

#[test]
fn rays_at_edges_and_vertices_never_leak() {
    let c = cube();
    let mut rng = Mix(7);
    // Aim at points on edges and vertices from random outside directions.
    let mut targets = vec![];
    for sx in [-1.0, 1.0] {
        for sy in [-1.0, 1.0] {
            for sz in [-1.0, 1.0] {
                targets.push(DVec3::new(sx, sy, sz));
                targets.push(DVec3::new(sx * 0.37, sy, sz));
                targets.push(DVec3::new(sx, sy * 0.37, sz));
                targets.push(DVec3::new(sx, sy, sz * 0.37));
            }
        }
    }
    let mut hits = 0;
    for target in targets {
        for _ in 0..200 {
            let d = rng.dir();
            let origin = target - d * 10.0;
            let ray = Ray::new(origin, d);
            if let Some(h) = c.enter(&ray, f64::INFINITY) {
                hits += 1;
                let p = ray.at(h.t);
                assert!(c.contains(p, 1e-9), "entry point off the surface");
                let exit = c.exit(&Ray::new(p, d)).expect("an entered ray must exit");
                let q = p + d * exit.t;
                assert!(c.contains(q, 1e-9));
                // Past the exit the ray is outside and cannot enter again.
                assert!(c.enter(&Ray::new(q, d), f64::INFINITY).is_none());
                // The midpoint of the chord is inside.
                assert!(c.contains(p + d * (0.5 * exit.t), 1e-9));
            } else {
                // A miss must not cross the interior: sample the line densely.
                for k in 0..=400 {
                    let x = origin + d * (k as f64 * 0.05);
                    assert!(!c.contains(x, -1e-9), "missed ray passed through the solid");
                }
            }
        }
    }
    assert!(hits > 100, "too few rays hit to exercise the test: {hits}");
}

#[test]
fn random_rays_from_inside_exit_exactly_once() {
    let c = cube()
        .transformed(
            2.5,
            DQuat::from_euler(glam::EulerRot::XYZ, 0.3, 0.7, 1.1),
            DVec3::ONE,
        )
        .expect("transformed");
    let mut rng = Mix(11);
    for _ in 0..5000 {
        let local = DVec3::new(rng.f(), rng.f(), rng.f()) * 2.0 - DVec3::ONE;
        let p = DQuat::from_euler(glam::EulerRot::XYZ, 0.3, 0.7, 1.1) * (local * 2.5) + DVec3::ONE;
        let d = rng.dir();
        let exit = c.exit(&Ray::new(p, d)).expect("exit");
        assert!(exit.t >= 0.0);
        let q = p + d * exit.t;
        assert!(c.contains(q, 1e-9));
        assert!(
            (c.normal(exit.facet).dot(q) - c.planes()[exit.facet].d).abs() < 1e-9,
            "exit point not on its facet"
        );
        assert!(c.enter(&Ray::new(q, d), f64::INFINITY).is_none());
    }
}

#[test]
fn open_and_empty_sets_are_refused() {
    let open = [DVec3::X, DVec3::NEG_X, DVec3::Y, DVec3::NEG_Y, DVec3::Z];
    let err = ConvexSolid::new(open.iter().map(|&n| FacetPlane::new(n, 1.0, "f")).collect())
        .expect_err("open");
    assert!(matches!(err, SolidError::Unbounded(v) if v.z < -0.5));
    let mut planes: Vec<_> = [DVec3::X, DVec3::NEG_X, DVec3::Y, DVec3::NEG_Y, DVec3::Z]
        .iter()
        .map(|&n| FacetPlane::new(n, 1.0, "f"))
        .collect();
    planes.push(FacetPlane::new(DVec3::NEG_Z, -2.0, "f")); // z >= 2 and z <= 1
    assert!(matches!(ConvexSolid::new(planes), Err(SolidError::Empty)));
    assert_eq!(
        ConvexSolid::new(vec![FacetPlane::new(DVec3::X, 1.0, "f")]).expect_err("few"),
        SolidError::TooFewPlanes(1)
    );
    let mut bad: Vec<_> = cube().planes();
    bad[2].normal = DVec3::ZERO;
    assert!(matches!(
        ConvexSolid::new(bad),
        Err(SolidError::BadPlane { index: 2, .. })
    ));
}

/// `count` random tangent planes of the unit sphere and the axis-aligned cube around it,
/// whose planes rays along the axes meet edge-on (denom = 0).
fn sphere_and_cube(rng: &mut Mix, count: usize) -> ConvexSolid {
    let mut planes: Vec<FacetPlane> = (0..count)
        .map(|_| FacetPlane::new(rng.dir(), 1.0, "f"))
        .collect();
    planes.extend(cube().planes());
    ConvexSolid::new(planes).expect("solid")
}

#[test]
fn lane_wise_and_culled_loops_give_the_full_answers_bit_for_bit() {
    let mut rng = Mix(23);
    // 61 planes: not a multiple of the lane count.
    let solids = [sphere_and_cube(&mut rng, 61), cube()];
    for c in &solids {
        let (center, radius) = c.bounding_sphere();
        for k in 0..20_000 {
            let d = if k % 10 == 0 {
                [DVec3::X, DVec3::NEG_Y, DVec3::Z][k % 3]
            } else {
                rng.dir()
            };
            let target = center + (DVec3::new(rng.f(), rng.f(), rng.f()) - 0.5) * radius;
            let outside = Ray::new(target - d * 3.0 * radius, d);
            let t_max = if k % 7 == 0 { radius } else { f64::INFINITY };
            assert_eq!(
                c.enter_lanes(&outside, t_max),
                c.enter_scalar(&outside, t_max)
            );
            let inside = Ray::new(center + (target - center) * 0.5, d);
            assert_eq!(c.exit(&inside), c.exit_all(&inside));
        }
    }
}

/// Directions on the edges and corners of the cube-map cells, where a ray's cell is decided
/// by rounding, and tiny perturbations of them: the culled exit is the full loop's.
#[test]
fn exits_along_the_cells_edges_match_the_full_loop() {
    let mut rng = Mix(41);
    let c = sphere_and_cube(&mut rng, 80);
    let (share, _) = c.facing().mean_shares(c.facet_count());
    assert!(share < 0.7, "cells keep {share:.2} of the planes");
    let edges: Vec<f64> = (0..=facing::CELLS)
        .map(|k| 2.0 * k as f64 / facing::CELLS as f64 - 1.0)
        .collect();
    let (center, _) = c.bounding_sphere();
    let mut tested = 0;
    for axis in 0..3 {
        for sign in [1.0, -1.0] {
            for &u in &edges {
                for &v in &edges {
                    for wobble in [0.0, 1e-15, -1e-15, 1e-12] {
                        let mut d = DVec3::ZERO;
                        d[axis] = sign;
                        d[(axis + 1) % 3] = u + wobble;
                        d[(axis + 2) % 3] = v - wobble;
                        for _ in 0..20 {
                            let o = center + (DVec3::new(rng.f(), rng.f(), rng.f()) - 0.5) * 0.8;
                            let ray = Ray::new(o, d.normalize());
                            assert_eq!(c.exit(&ray), c.exit_all(&ray), "{d:?}");
                            tested += 1;
                        }
                    }
                }
            }
        }
    }
    assert_eq!(tested, 6 * (facing::CELLS + 1).pow(2) * 4 * 20);
    // The same directions from points on the facets, listed per facet.
    c.facing().wait_listed();
    for f in 0..c.facet_count() {
        let poly = &c.facet_polygons()[f];
        for &v in poly {
            for axis in 0..3 {
                for &u in &edges {
                    let mut d = DVec3::ZERO;
                    d[axis] = -1.0;
                    d[(axis + 1) % 3] = u;
                    let ray = Ray::new(v, d.normalize());
                    assert_eq!(c.exit_from(&ray, Some(f)), c.exit_all(&ray), "{f} {d:?}");
                }
            }
        }
    }
    assert_eq!(facing::cell_of(DVec3::ZERO), None);
    assert_eq!(facing::cell_of(DVec3::new(f64::NAN, 1.0, 0.0)), None);
}

/// The intersection loops visit the facets largest first, but facets keep their given
/// order and every hit names the facet it lies on.
#[test]
fn facets_keep_their_order_whatever_order_the_loops_use() {
    // A 4 × 2 × 1 box, its faces given smallest first (areas 2, 4, 8).
    let faces = [
        (DVec3::X, 2.0, "right"),
        (DVec3::NEG_X, 2.0, "left"),
        (DVec3::Y, 1.0, "back"),
        (DVec3::NEG_Y, 1.0, "front"),
        (DVec3::Z, 0.5, "top"),
        (DVec3::NEG_Z, 0.5, "bottom"),
    ];
    let planes = faces
        .iter()
        .map(|&(n, d, name)| FacetPlane::new(n, d, name))
        .collect();
    let c = ConvexSolid::new(planes).expect("box");
    assert_ne!(c.facet_of, (0..6).collect::<Vec<_>>(), "the loops reorder");
    for (i, (n, d, name)) in faces.iter().enumerate() {
        assert_eq!(c.facet_name(i), *name);
        assert_eq!(c.normal(i), *n);
        assert_eq!(c.planes()[i].d, *d);
    }
    assert!((c.volume() - 8.0).abs() < 1e-12, "{}", c.volume());
    for (i, (n, d, _)) in faces.iter().enumerate() {
        let hit = c.enter(&Ray::new(*n * (d + 3.0) + 0.01, -*n), f64::INFINITY);
        assert_eq!(hit.map(|h| h.facet), Some(i));
        let out = c.exit(&Ray::new(DVec3::ZERO, *n));
        assert_eq!(out.map(|h| h.facet), Some(i));
    }
}

#[test]
fn redundant_planes_are_dropped() {
    let mut planes = cube().planes();
    planes.push(FacetPlane::new(
        DVec3::new(1.0, 1.0, 1.0).normalize(),
        5.0,
        "far",
    ));
    let c = ConvexSolid::new(planes).expect("solid");
    assert_eq!(c.facet_count(), 6);
}

/// Random planes tangent to spheres of random radius: facets of every size, many of them
/// redundant, with normals in no order a design would give.
fn random_planes(count: usize, seed: u64) -> Vec<FacetPlane> {
    let mut rng = Mix(seed);
    (0..count)
        .map(|k| FacetPlane::new(rng.dir(), 1.0 + 0.3 * rng.f(), format!("f{k}")))
        .collect()
}

#[test]
fn nearest_first_clipping_gives_the_outlines_of_clipping_in_order() {
    for seed in 1..4 {
        let planes = random_planes(300, seed);
        let fast = facet_polygons(&planes, 10.0);
        for (i, p) in planes.iter().enumerate() {
            let mut slow = square_in_plane(p, 10.0);
            for (j, q) in planes.iter().enumerate() {
                if i != j && !slow.is_empty() {
                    slow = clip(&slow, q);
                }
            }
            assert!(
                (polygon_area(&fast[i]) - polygon_area(&slow)).abs() < 1e-9,
                "facet {i}: {} vs {}",
                polygon_area(&fast[i]),
                polygon_area(&slow)
            );
            // Every vertex of one outline lies on the other (within rounding).
            for v in &fast[i] {
                let nearest = slow.iter().map(|w| w.distance(*v)).fold(f64::MAX, f64::min);
                assert!(nearest < 1e-9, "facet {i}: vertex {v} is {nearest} off");
            }
        }
    }
}

#[test]
fn more_facets_than_the_limit_are_refused_before_building() {
    let err = ConvexSolid::new(random_planes(MAX_FACETS + 1, 7)).expect_err("too many");
    assert_eq!(
        err,
        SolidError::TooManyPlanes {
            count: MAX_FACETS + 1
        }
    );
    assert!(err.to_string().contains("10000"), "{err}");
}

#[test]
fn a_transformed_solid_equals_the_solid_of_its_transformed_planes() {
    let solid = ConvexSolid::new(random_planes(200, 11)).expect("solid");
    let (scale, rot, shift) = (
        2.5,
        DQuat::from_euler(glam::EulerRot::XYZ, 0.3, -1.1, 2.0),
        DVec3::new(1.0, -2.0, 0.5),
    );
    let fast = solid.transformed(scale, rot, shift).expect("moved");
    let planes = solid
        .planes()
        .into_iter()
        .map(|p| {
            let n = rot * p.normal;
            FacetPlane::new(n, p.d * scale + n.dot(shift), p.name)
        })
        .collect();
    let slow = ConvexSolid::new(planes).expect("rebuilt");
    assert_eq!(fast.facet_count(), slow.facet_count());
    assert!((fast.volume() - slow.volume()).abs() < 1e-9 * slow.volume());
    let mut rng = Mix(5);
    for _ in 0..2000 {
        let o = shift + rng.dir() * 6.0;
        let ray = Ray::new(o, (shift - o + rng.dir()).normalize());
        let (a, b) = (fast.enter(&ray, f64::MAX), slow.enter(&ray, f64::MAX));
        assert_eq!(a.map(|h| h.facet), b.map(|h| h.facet));
        if let (Some(a), Some(b)) = (a, b) {
            assert!((a.t - b.t).abs() < 1e-9, "{} vs {}", a.t, b.t);
        }
    }
    assert!(solid.transformed(0.0, rot, shift).is_err());
}

#[test]
fn a_facet_listed_twice_is_kept_once() {
    let solid = ConvexSolid::new(random_planes(300, 3)).expect("solid");
    let mut planes = solid.planes();
    planes.extend(solid.planes().into_iter().step_by(3));
    // And once more, one ulp further out.
    planes.extend(solid.planes().into_iter().step_by(5).map(|mut p| {
        p.d = f64::from_bits(p.d.to_bits() + 1);
        p
    }));
    let twice = ConvexSolid::new(planes).expect("solid");
    assert_eq!(twice.facet_count(), solid.facet_count());
    assert!((twice.volume() - solid.volume()).abs() < 1e-12 * solid.volume());
}

/// A diamond's round brilliant (89 facets, girdle facets included).
fn brilliant() -> ConvexSolid {
    crate::geometry::cuts::RoundBrilliant::default()
        .solid(2.417)
        .expect("brilliant")
}

/// Rays from points of a facet (its vertices, points on its edges, inside it) in random
/// directions into the solid, some of them grazing it: the facet's own list gives the full
/// loop's exit bit for bit, on a round brilliant and on solids of random tangent planes.
#[test]
fn exits_from_a_facet_match_the_full_loop() {
    let mut rng = Mix(59);
    let mut solids = vec![brilliant(), cube()];
    for seed in [3, 4] {
        let mut planes = random_planes(60, seed);
        planes.extend(cube().planes());
        solids.push(ConvexSolid::new(planes).expect("solid"));
    }
    for c in &solids {
        let (listed, per_facet) = c.facing().wait_listed().mean_shares(c.facet_count());
        let per_facet = per_facet.expect("small solids are listed per facet");
        assert!(per_facet < listed, "{per_facet:.2} against {listed:.2}");
        for f in 0..c.facet_count() {
            let poly = &c.facet_polygons()[f];
            let n = c.normal(f);
            for k in 0..300 {
                let (a, b) = (poly[k % poly.len()], poly[(k + 1) % poly.len()]);
                let p = match k % 3 {
                    0 => a,
                    1 => a.lerp(b, rng.f()),
                    _ => {
                        let w: Vec<f64> = poly.iter().map(|_| rng.f()).collect();
                        let sum: f64 = w.iter().sum();
                        poly.iter().zip(&w).map(|(&v, &w)| v * (w / sum)).sum()
                    }
                };
                let mut d = rng.dir();
                if d.dot(n) > 0.0 {
                    d -= 2.0 * d.dot(n) * n;
                }
                if k % 10 == 0 {
                    // Grazing: nearly in the facet's plane.
                    d = (d - d.dot(n) * n * 0.999_999).normalize();
                }
                let ray = Ray::new(p, d);
                assert_eq!(c.exit_from(&ray, Some(f)), c.exit_all(&ray), "facet {f}");
            }
        }
    }
}

/// A hint that names the wrong facet, or a solid too large for per-facet lists, falls back
/// to the cell lists: the answer is still the full loop's.
#[test]
fn a_wrong_or_unlisted_start_facet_changes_no_exit() {
    let mut rng = Mix(61);
    let c = brilliant();
    c.facing().wait_listed();
    let big = sphere_and_cube(&mut rng, facing::MAX_LISTED_FACETS + 40);
    assert!(big.facing().mean_shares(big.facet_count()).1.is_none());
    for s in [&c, &big] {
        let (center, radius) = s.bounding_sphere();
        for k in 0..5_000 {
            let o = center + (DVec3::new(rng.f(), rng.f(), rng.f()) - 0.5) * radius * 0.5;
            let ray = Ray::new(o, rng.dir());
            let hint = Some(k % s.facet_count());
            assert_eq!(s.exit_from(&ray, hint), s.exit_all(&ray));
        }
    }
}

/// Rays along the extreme directions a facet list must admit: from each vertex of a start
/// facet to just inside each vertex of every other facet, which lie on the boundary of the
/// pair's cone of directions (random rays rarely come near it).
#[test]
fn exits_toward_other_facets_corners_match_the_full_loop() {
    for c in [brilliant(), sphere_and_cube(&mut Mix(67), 40)] {
        assert_corner_exits(&c);
    }
}

/// Rays from every vertex of every facet towards (just inside) every vertex of every other
/// facet, the extreme directions of each pair's cone: the facet's list gives the full loop's
/// exit.
fn assert_corner_exits(c: &ConvexSolid) {
    c.facing().wait_listed();
    let polys = c.facet_polygons();
    for (f, from) in polys.iter().enumerate() {
        let n = c.normal(f);
        for (j, to) in polys.iter().enumerate() {
            let centre = to.iter().copied().sum::<DVec3>() / to.len() as f64;
            for &p in from {
                for &q in to {
                    let d = (q.lerp(centre, 1e-6) - p).normalize_or_zero();
                    if j == f || !(d.dot(n) < 0.0) {
                        continue;
                    }
                    let ray = Ray::new(p, d);
                    assert_eq!(c.exit_from(&ray, Some(f)), c.exit_all(&ray), "{f} → {j}");
                }
            }
        }
    }
}

/// A stone moved, turned and scaled keeps the lists of its cut (they hold slots and
/// directions only, and a direction is turned into their frame), and its exits stay the
/// full loop's along the extreme directions, whether the lists were built on the cut or,
/// taken back into the cut's frame, on the turned stone.
#[test]
fn a_turned_stone_keeps_its_lists_and_its_exits() {
    let rot = DQuat::from_euler(glam::EulerRot::XYZ, 0.7, -0.4, 2.3);
    let shift = DVec3::new(1.0, 2.0, -0.5);
    let cut = brilliant();
    let lists: *const Facing = cut.facing();
    let turned = cut.transformed(3.0, rot, shift).expect("moved");
    assert!(
        std::ptr::eq(turned.facing(), lists),
        "the turned stone rebuilt its lists"
    );
    let twice = turned.transformed(0.5, rot.inverse() * rot.inverse(), -shift);
    let twice = twice.expect("moved");
    assert!(std::ptr::eq(twice.facing(), lists));
    assert_corner_exits(&turned);
    assert_corner_exits(&twice);
    // A cut whose lists are first built on a turned copy (no other solid has its planes).
    let cut = sphere_and_cube(&mut Mix(71), 40);
    let turned = cut.transformed(0.2, rot, shift).expect("moved");
    assert_corner_exits(&turned);
    assert_corner_exits(&cut);
}

/// The per-facet lists come from a thread of their own: a stone dropped while they are
/// built stops the build, and the next stone of the same cut starts it again and gets them;
/// until then its exits are the full loop's from the cell lists. Asked for now, they are
/// there at once.
#[test]
fn lists_dropped_while_built_are_built_for_the_next_stone() {
    let cut = |k: f64| {
        let planes = random_planes(70, 11)
            .into_iter()
            .map(|p| FacetPlane::new(p.normal, p.d * (1.0 + k * 1e-3), p.name))
            .collect();
        ConvexSolid::new(planes).expect("solid")
    };
    for k in 0..6 {
        let first = cut(f64::from(k));
        let ray = Ray::new(first.bounding_sphere().0, DVec3::X);
        assert_eq!(first.exit_from(&ray, Some(0)), first.exit_all(&ray));
        drop(first);
        let again = cut(f64::from(k));
        let (_, per_facet) = again
            .facing()
            .wait_listed()
            .mean_shares(again.facet_count());
        assert!(per_facet.is_some());
    }
    // An offline render has them before its first sample.
    let offline = cut(10.0);
    offline.list_exits_now();
    let (_, per_facet) = offline.facing().mean_shares(offline.facet_count());
    assert!(per_facet.is_some());
}

/// On the round brilliant a cell's list keeps 56 % of the planes and a start facet's 12 %,
/// the squares each facet pair's projected hull reaches (circular cones alone keep 16.5 %).
#[test]
fn a_brilliants_facet_lists_keep_an_eighth_of_its_planes() {
    let c = brilliant();
    let (cells, per_facet) = c.facing().wait_listed().mean_shares(c.facet_count());
    let per_facet = per_facet.expect("the brilliant is listed per facet");
    assert!(
        cells < 0.58 && per_facet < 0.13,
        "{cells:.3}, {per_facet:.3}"
    );
}
