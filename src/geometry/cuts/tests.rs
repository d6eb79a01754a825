//! Tests of `geometry::cuts`: every generated cut is a closed convex solid with the proportions asked for.

use super::*;

fn count(solid: &ConvexSolid, prefix: &str) -> usize {
    (0..solid.facet_count())
        .filter(|&i| solid.facet_name(i).starts_with(prefix))
        .count()
}

fn angle_from_girdle_plane_deg(n: DVec3) -> f64 {
    n.z.abs().acos().to_degrees()
}

#[test]
fn round_brilliant_has_57_facets_and_the_asked_angles() {
    let rb = RoundBrilliant::default();
    let s = rb.solid(2.417).expect("solid");
    assert_eq!(count(&s, "table"), 1);
    assert_eq!(count(&s, "star"), 8);
    assert_eq!(count(&s, "bezel"), 8);
    assert_eq!(count(&s, "upper half"), 16);
    assert_eq!(count(&s, "lower half"), 16);
    assert_eq!(count(&s, "pavilion main"), 8);
    assert_eq!(count(&s, "girdle"), 32);
    for i in 0..s.facet_count() {
        let a = angle_from_girdle_plane_deg(s.normal(i));
        match s.facet_name(i) {
            "bezel" => assert!((a - 34.5).abs() < 1e-9),
            "pavilion main" => assert!((a - 40.75).abs() < 1e-9),
            "table" => assert!(a.abs() < 1e-9),
            "girdle" => assert!((a - 90.0).abs() < 1e-9),
            // Stars are shallower than bezels, halves steeper than their neighbours.
            "star" => assert!(a > 10.0 && a < 34.5, "star {a}"),
            "upper half" => assert!(a > 34.5 && a < 60.0, "upper half {a}"),
            "lower half" => assert!(a > 40.75 && a < 60.0, "lower half {a}"),
            other => panic!("unexpected facet {other}"),
        }
    }
    // Total depth (table to culet) of a Tolkowsky brilliant ≈ 59 % (crown 16.2 %, girdle 2 %,
    // pavilion 43.1 %); this construction: crown = (1 − 0.53)/2·tan 34.5°.
    let (lo, hi) = z_extent(&s);
    let crown = 0.01 + 0.235 * 34.5f64.to_radians().tan();
    let pavilion = 0.01 + 0.5 * 40.75f64.to_radians().tan();
    assert!((hi - crown).abs() < 1e-9, "crown height {hi}");
    assert!((-lo - pavilion).abs() < 1e-9, "pavilion depth {lo}");
}

#[test]
fn emerald_cut_tiers_have_the_asked_angles_and_close() {
    let e = EmeraldCut::default();
    let s = e.solid(1.62).expect("solid");
    let (crown_tiers, pavilion_tiers) = e.tiers(1.62);
    assert_eq!(crown_tiers, [44.0, 34.0, 24.0]);
    assert_eq!(pavilion_tiers, [58.0, 50.0, 42.0]);
    assert_eq!(count(&s, "table"), 1);
    assert_eq!(count(&s, "girdle"), 8);
    assert_eq!(count(&s, "crown"), 24);
    assert!(count(&s, "pavilion") >= 20, "{}", count(&s, "pavilion"));
    for i in 0..s.facet_count() {
        let a = angle_from_girdle_plane_deg(s.normal(i));
        let name = s.facet_name(i);
        let expected: &[f64] = if name.starts_with("crown") {
            &crown_tiers
        } else if name.starts_with("pavilion") {
            &pavilion_tiers
        } else if name.starts_with("girdle") {
            &[90.0]
        } else {
            &[0.0]
        };
        assert!(expected.iter().any(|x| (x - a).abs() < 1e-9), "{name}: {a}");
    }
    let (lo, hi) = z_extent(&s);
    let crown: f64 = 0.015
        + crown_tiers
            .iter()
            .map(|a| 0.21 / 3.0 * a.to_radians().tan())
            .sum::<f64>();
    assert!((hi - crown).abs() < 1e-9, "crown height {hi} vs {crown}");
    // The keel: the side tiers, each an equal share of the half width.
    let pavilion: f64 = 0.015
        + pavilion_tiers
            .iter()
            .map(|a| 0.5 / 3.0 * a.to_radians().tan())
            .sum::<f64>();
    assert!(
        (lo + pavilion).abs() < 1e-9,
        "pavilion depth {lo} vs {pavilion}"
    );
    // Length and width of the girdle outline.
    let xs = s
        .facet_polygons()
        .iter()
        .flatten()
        .map(|v| v.x.abs())
        .fold(0.0, f64::max);
    let ys = s
        .facet_polygons()
        .iter()
        .flatten()
        .map(|v| v.y.abs())
        .fold(0.0, f64::max);
    assert!((xs - 0.75).abs() < 1e-9 && (ys - 0.5).abs() < 1e-9);
}

/// One of every generator, at its defaults.
pub(crate) fn every_cut() -> Vec<Cut> {
    vec![
        Cut::Emerald(EmeraldCut::default()),
        Cut::RoundBrilliant(RoundBrilliant::default()),
        Cut::Oval(FancyBrilliant::default()),
        Cut::Cushion(FancyBrilliant::default()),
        Cut::Pear(FancyBrilliant::default()),
        Cut::Slab(Slab::default()),
        Cut::Rhombohedron(Rhombohedron::default()),
    ]
}

#[test]
fn the_calcite_rhomb_has_its_cleavage_angles_and_axis() {
    let r = Rhombohedron::default();
    let s = r.solid().expect("rhomb");
    assert_eq!(s.facet_count(), 6);
    let [a, b, c] = r.face_normals();
    // Interfacial angles of calcite cleavage: 74.95° and 105.05° (±0.05° from the axis
    // angle's rounding).
    for (p, q) in [(a, b), (b, c), (c, a)] {
        let dihedral = 180.0 - p.dot(q).acos().to_degrees();
        assert!((dihedral - 105.05).abs() < 0.05, "{dihedral}");
        let other = 180.0 - p.dot(-q).acos().to_degrees();
        assert!((other - 74.95).abs() < 0.05, "{other}");
    }
    // The axis makes the same angle with every face: the three-fold axis.
    for n in [a, b, c] {
        assert!((r.axis().dot(n).acos().to_degrees() - 44.62).abs() < 1e-9);
    }
    // Every face is a rhombus of equal edges.
    for poly in s.facet_polygons() {
        assert_eq!(poly.len(), 4);
        let e: Vec<f64> = (0..4)
            .map(|i| poly[i].distance(poly[(i + 1) % 4]))
            .collect();
        assert!(e.iter().all(|x| (x - e[0]).abs() < 1e-9), "{e:?}");
    }
    // Volume of a rhombohedron with unit face separations: 1 / |det(normals)|.
    let det = a.dot(b.cross(c)).abs();
    assert!(
        (s.volume() - 1.0 / det).abs() < 1e-9,
        "{} vs {}",
        s.volume(),
        1.0 / det
    );
}

#[test]
fn every_cut_mesh_has_the_volume_and_area_of_its_planes() {
    for cut in every_cut() {
        for n in [1.45, 1.62, 1.77, 2.417] {
            let (s, _) = cut.solid(n).expect("closes");
            let tris = s.triangles();
            let tet: f64 = tris.iter().map(|[a, b, c]| a.dot(b.cross(*c)) / 6.0).sum();
            let area: f64 = tris
                .iter()
                .map(|[a, b, c]| 0.5 * (*b - *a).cross(*c - *a).length())
                .sum();
            assert!(
                (tet - s.volume()).abs() < 1e-6 * s.volume(),
                "{cut:?}: {tet} vs {}",
                s.volume()
            );
            assert!(
                (area - s.surface_area()).abs() < 1e-6 * s.surface_area(),
                "{cut:?}: {area} vs {}",
                s.surface_area()
            );
            assert!(tet > 0.0, "triangles must wind outward");
            // Closed and convex: every vertex lies inside every facet's half-space.
            for [a, b, c] in &tris {
                for v in [a, b, c] {
                    assert!(s.contains(*v, 1e-9), "{cut:?}: vertex {v} outside");
                }
            }
        }
    }
}

#[test]
fn angles_follow_the_index_and_keep_the_pavilion_above_critical() {
    // Tolkowsky's diamond.
    assert_eq!(angles_for_index(2.42), (34.5, 40.75));
    let mut last_pavilion = f64::INFINITY;
    for i in 0..=100 {
        let n = 1.36 + 1.1 * i as f64 / 100.0;
        let (crown, pav) = angles_for_index(n);
        let critical = (1.0 / n).asin().to_degrees();
        assert!(pav >= critical + 2.0 - 1e-12, "n = {n}: pavilion {pav}");
        assert!(pav <= last_pavilion + 1e-12, "pavilions steepen as n falls");
        assert!((30.0..=45.0).contains(&crown), "n = {n}: crown {crown}");
        last_pavilion = pav;
    }
    // Quartz: the chart's 43°; fluorite (n = 1.43) is steepened to clear its 44.4° critical angle.
    assert_eq!(angles_for_index(1.54).1, 43.0);
    assert!(angles_for_index(1.43).1 > 46.3);
    // An almost invisible stone: capped so the stone stays shallower than wide.
    assert_eq!(angles_for_index(1.0001).1, 50.0);
    // An explicit angle wins over the index default.
    let rb = RoundBrilliant {
        pavilion_angle_deg: Some(41.0),
        ..RoundBrilliant::default()
    };
    assert_eq!(rb.angles(1.5).1, 41.0);
}

#[test]
fn bad_proportions_are_refused_with_their_name() {
    let e = EmeraldCut {
        table: 2.0,
        ..EmeraldCut::default()
    };
    assert!(matches!(
        e.solid(1.6),
        Err(CutError::OutOfRange { name: "table", .. })
    ));
    let r = RoundBrilliant {
        pavilion_angle_deg: Some(f64::NAN),
        ..RoundBrilliant::default()
    };
    assert!(matches!(
        r.solid(2.417),
        Err(CutError::OutOfRange {
            name: "pavilion_angle_deg",
            ..
        })
    ));
    let r = RoundBrilliant {
        girdle_facets: 20,
        ..RoundBrilliant::default()
    };
    assert!(r.solid(2.417).is_err());
}

fn z_extent(s: &ConvexSolid) -> (f64, f64) {
    let zs: Vec<f64> = s.facet_polygons().iter().flatten().map(|v| v.z).collect();
    let lo = zs.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = zs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (lo, hi)
}
