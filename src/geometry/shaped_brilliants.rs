//! Brilliant-style cuts on a non-round outline: oval, cushion and pear.
//!
//! A fancy brilliant keeps the round brilliant's tiers (table, 8 stars, 8 bezels, 16 upper
//! halves, girdle, 16 lower halves, 8 pavilion mains) but lays them on a different girdle
//! outline. Each facet of a tier is placed the way a cutter places it on the machine: at an
//! index (here, a polar angle around the stone) it is cut at the tier's angle from the girdle
//! plane, *measured across the outline* (the facet normal is the outline's outward normal at that
//! point, tilted by the angle), down to a meet point on the outline. The stone is the
//! intersection of these half-spaces, so it is convex and closed by construction
//! ([`ConvexSolid`]); meets that a hand-drawn design would adjust come out as the intersection
//! gives them.
//!
//! Outlines (unit width along y, length along x, centre at the origin):
//! - oval: an ellipse;
//! - cushion: a superellipse |x/a|^p + |y/b|^p = 1 (Lamé curve; p = 2 is the ellipse, larger p
//!   squarer corners), the usual model of a cushion's pillow outline;
//! - pear: a half circle at the round end joined to a pointed end whose sides follow
//!   y = b·cos(πu/2) (concave, so the outline stays convex; tip angle set by the length).
//!
//! The outline is sampled as a dense convex polygon (4096 vertices); facets are placed through its
//! vertices, so a facet meets the outline exactly where the design puts it.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use glam::{DVec2, DVec3};
use serde::{Deserialize, Serialize};

use super::convex::{ConvexSolid, FacetPlane};
use super::cuts::{CutError, angles_for_index, check};

/// The girdle outline of a fancy brilliant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Outline {
    Oval,
    Cushion,
    Pear,
}

impl Outline {
    pub fn default_length_to_width(self) -> f64 {
        match self {
            Outline::Oval => 1.4,
            Outline::Cushion => 1.15,
            Outline::Pear => 1.6,
        }
    }
}

/// Proportions of an oval, cushion or pear brilliant. Angles left out follow the stone's
/// refractive index ([`angles_for_index`]); the other tiers follow the crown and pavilion
/// angles the way cutters set them (stars shallower, halves steeper).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FancyBrilliant {
    /// Girdle length over width (oval 1.4, cushion 1.15, pear 1.6 when left out).
    pub length_to_width: Option<f64>,
    /// Cushion only: the superellipse exponent, 2 (oval-like) to 8 (nearly rectangular); 3.
    pub squareness: Option<f64>,
    /// Table width over girdle width; 0.55.
    pub table: Option<f64>,
    /// Bezel (crown main) angle from the girdle plane, degrees.
    pub crown_angle_deg: Option<f64>,
    /// Star angle; crown − 12°.
    pub star_angle_deg: Option<f64>,
    /// Upper-half angle; crown + 5°.
    pub upper_half_angle_deg: Option<f64>,
    /// Pavilion main angle.
    pub pavilion_angle_deg: Option<f64>,
    /// Lower-half angle; pavilion + 2.5°.
    pub lower_half_angle_deg: Option<f64>,
    /// Girdle thickness over width; 0.02.
    pub girdle: Option<f64>,
    /// Flat girdle facets around the outline (16 to 256); 64.
    pub girdle_facets: Option<u32>,
}

/// Every tier angle and proportion, with the defaults filled in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FancyAngles {
    pub length_to_width: f64,
    pub squareness: f64,
    pub table: f64,
    pub crown: f64,
    pub star: f64,
    pub upper_half: f64,
    pub pavilion: f64,
    pub lower_half: f64,
    pub girdle: f64,
    pub girdle_facets: u32,
}

impl FancyBrilliant {
    /// The proportions this design is cut with in a stone of index `n`.
    pub fn resolved(&self, outline: Outline, n: f64) -> FancyAngles {
        let (crown, pavilion) = angles_for_index(n);
        let crown = self.crown_angle_deg.unwrap_or(crown);
        let pavilion = self.pavilion_angle_deg.unwrap_or(pavilion);
        FancyAngles {
            length_to_width: self
                .length_to_width
                .unwrap_or(outline.default_length_to_width()),
            squareness: self.squareness.unwrap_or(3.0),
            table: self.table.unwrap_or(0.55),
            crown,
            star: self.star_angle_deg.unwrap_or(crown - 12.0),
            upper_half: self.upper_half_angle_deg.unwrap_or(crown + 5.0),
            pavilion,
            lower_half: self.lower_half_angle_deg.unwrap_or(pavilion + 2.5),
            girdle: self.girdle.unwrap_or(0.02),
            girdle_facets: self.girdle_facets.unwrap_or(64),
        }
    }

    pub fn solid(&self, outline: Outline, n: f64) -> Result<ConvexSolid, CutError> {
        if self.squareness.is_some() && outline != Outline::Cushion {
            return Err(CutError::OutOfRange {
                name: "squareness",
                value: self.squareness.unwrap_or(0.0),
                range: "the cushion only (leave it out for ovals and pears)",
            });
        }
        let a = self.resolved(outline, n);
        let min_ratio = if outline == Outline::Pear { 1.1 } else { 1.0 };
        check(
            "length_to_width",
            a.length_to_width,
            min_ratio,
            3.0,
            if outline == Outline::Pear {
                "[1.1, 3]"
            } else {
                "[1, 3]"
            },
        )?;
        check("squareness", a.squareness, 2.0, 8.0, "[2, 8]")?;
        check("table", a.table, 0.2, 0.9, "[0.2, 0.9]")?;
        check("girdle", a.girdle, 0.0, 0.2, "[0, 0.2]")?;
        for (name, v) in [
            ("crown_angle_deg", a.crown),
            ("star_angle_deg", a.star),
            ("upper_half_angle_deg", a.upper_half),
            ("pavilion_angle_deg", a.pavilion),
            ("lower_half_angle_deg", a.lower_half),
        ] {
            check(name, v, 5.0, 80.0, "[5°, 80°]")?;
        }
        if !(16..=256).contains(&a.girdle_facets) {
            return Err(CutError::OutOfRange {
                name: "girdle_facets",
                value: a.girdle_facets as f64,
                range: "16 to 256",
            });
        }
        let poly = outline_polygon(outline, a.length_to_width, a.squareness);
        Ok(ConvexSolid::new(tier_planes(&poly, &a))?)
    }
}

/// Samples of the outline, counter-clockwise, as a convex polygon.
fn outline_polygon(outline: Outline, ratio: f64, p: f64) -> Vec<DVec2> {
    const N: usize = 4096;
    let (a, b) = (0.5 * ratio, 0.5);
    match outline {
        Outline::Oval => (0..N)
            .map(|i| {
                let t = TAU * i as f64 / N as f64;
                DVec2::new(a * t.cos(), b * t.sin())
            })
            .collect(),
        Outline::Cushion => (0..N)
            .map(|i| {
                let t = TAU * i as f64 / N as f64;
                let (s, c) = t.sin_cos();
                let e = 2.0 / p;
                DVec2::new(
                    a * c.signum() * c.abs().powf(e),
                    b * s.signum() * s.abs().powf(e),
                )
            })
            .collect(),
        Outline::Pear => {
            // Round end: centre xc, radius b; the body runs from xc to the tip at +a.
            let xc = -a + b;
            let body = a - xc;
            let half = N / 2;
            let mut pts = Vec::with_capacity(N);
            // Upper body from the tip back to the top of the round end …
            for i in 0..half / 2 {
                let u = 1.0 - i as f64 / (half / 2) as f64;
                pts.push(DVec2::new(xc + u * body, b * (FRAC_PI_2 * u).cos()));
            }
            // … the round end from the top over to the bottom …
            for i in 0..half {
                let t = FRAC_PI_2 + PI * i as f64 / half as f64;
                pts.push(DVec2::new(xc + b * t.cos(), b * t.sin()));
            }
            // … and the lower body out to the tip.
            for i in 0..half / 2 {
                let u = i as f64 / (half / 2) as f64;
                pts.push(DVec2::new(xc + u * body, -b * (FRAC_PI_2 * u).cos()));
            }
            pts
        }
    }
}

/// The outline vertex hit by the ray from the centre at polar angle `phi`, and the outward
/// normal there (perpendicular to the chord through its neighbours; at the pear's tip, by
/// symmetry, the axis).
fn at_polar(poly: &[DVec2], phi: f64) -> (DVec2, DVec2) {
    let dir = DVec2::from_angle(phi);
    let n = poly.len();
    let i = (0..n)
        .max_by(|&i, &j| {
            let ci = poly[i].normalize_or_zero().dot(dir);
            let cj = poly[j].normalize_or_zero().dot(dir);
            ci.total_cmp(&cj)
        })
        .unwrap_or(0);
    let chord = poly[(i + 1) % n] - poly[(i + n - 1) % n];
    let normal = DVec2::new(chord.y, -chord.x).normalize_or(dir);
    (poly[i], normal)
}

/// A facet at `angle_deg` from the girdle plane, tilted outward along the horizontal normal `m`,
/// through `point` (up = crown, down = pavilion).
fn tier_facet(m: DVec2, angle_deg: f64, point: DVec3, up: bool, name: &str) -> FacetPlane {
    let (s, c) = angle_deg.to_radians().sin_cos();
    let n = DVec3::new(m.x * s, m.y * s, if up { c } else { -c });
    FacetPlane::through(n, point, name)
}

fn tier_planes(poly: &[DVec2], a: &FancyAngles) -> Vec<FacetPlane> {
    let g = 0.5 * a.girdle;
    let mut planes = Vec::new();
    // Girdle: flat facets evenly spaced in the direction of their normals, each touching the
    // outline at its supporting vertex.
    for k in 0..a.girdle_facets {
        let m = DVec2::from_angle(TAU * k as f64 / a.girdle_facets as f64);
        let d = poly
            .iter()
            .map(|p| p.dot(m))
            .fold(f64::NEG_INFINITY, f64::max);
        planes.push(FacetPlane::new(m.extend(0.0), d, "girdle"));
    }
    let z_table = g + (1.0 - a.table) * 0.5 * a.crown.to_radians().tan();
    let polar = |k: u32, of: u32, offset: f64| TAU * (k as f64 + offset) / of as f64;
    for k in 0..8 {
        let (p, m) = at_polar(poly, polar(k, 8, 0.0));
        planes.push(tier_facet(m, a.crown, p.extend(g), true, "bezel"));
        planes.push(tier_facet(
            m,
            a.pavilion,
            p.extend(-g),
            false,
            "pavilion main",
        ));
        // Star: from the table edge (where a bezel at this index would meet the table) down.
        let (p, m) = at_polar(poly, polar(k, 8, 0.5));
        let inset = (z_table - g) / a.crown.to_radians().tan();
        planes.push(tier_facet(
            m,
            a.star,
            (p - m * inset).extend(z_table),
            true,
            "star",
        ));
    }
    for k in 0..16 {
        let (p, m) = at_polar(poly, polar(k, 16, 0.5));
        planes.push(tier_facet(m, a.upper_half, p.extend(g), true, "upper half"));
        planes.push(tier_facet(
            m,
            a.lower_half,
            p.extend(-g),
            false,
            "lower half",
        ));
    }
    planes.push(FacetPlane::new(DVec3::Z, z_table, "table"));
    planes
}

#[cfg(test)]
mod tests {
    use super::*;

    fn count(s: &ConvexSolid, name: &str) -> usize {
        (0..s.facet_count())
            .filter(|&i| s.facet_name(i) == name)
            .count()
    }

    fn extent(s: &ConvexSolid, f: impl Fn(DVec3) -> f64) -> f64 {
        s.facet_polygons()
            .iter()
            .flatten()
            .map(|&v| f(v))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    #[test]
    fn every_fancy_outline_keeps_every_tier_at_its_angle() {
        for outline in [Outline::Oval, Outline::Cushion, Outline::Pear] {
            let design = FancyBrilliant::default();
            let s = design.solid(outline, 1.77).expect("closes");
            let a = design.resolved(outline, 1.77);
            for (name, n) in [
                ("table", 1),
                ("star", 8),
                ("bezel", 8),
                ("upper half", 16),
                ("lower half", 16),
                ("pavilion main", 8),
            ] {
                assert_eq!(count(&s, name), n, "{outline:?} {name}");
            }
            assert!(
                count(&s, "girdle") >= 32,
                "{outline:?}: {}",
                count(&s, "girdle")
            );
            for i in 0..s.facet_count() {
                let angle = s.normal(i).z.abs().acos().to_degrees();
                let want = match s.facet_name(i) {
                    "table" => 0.0,
                    "girdle" => 90.0,
                    "star" => a.star,
                    "bezel" => a.crown,
                    "upper half" => a.upper_half,
                    "lower half" => a.lower_half,
                    "pavilion main" => a.pavilion,
                    other => panic!("unexpected facet {other}"),
                };
                assert!(
                    (angle - want).abs() < 1e-9,
                    "{outline:?} {}: {angle} vs {want}",
                    s.facet_name(i)
                );
            }
            // Length and width of the girdle as asked.
            let len = extent(&s, |v| v.x) + extent(&s, |v| -v.x);
            let wid = extent(&s, |v| v.y) + extent(&s, |v| -v.y);
            assert!((wid - 1.0).abs() < 1e-6, "{outline:?} width {wid}");
            assert!(
                (len - a.length_to_width).abs() < 1e-6,
                "{outline:?} length {len}"
            );
            // The table is the asked fraction of the width (stars may trim its corners only).
            let table = s
                .facet_polygons()
                .iter()
                .zip(0..)
                .filter(|(_, i)| s.facet_name(*i) == "table")
                .flat_map(|(p, _)| p.iter().map(|v| v.y))
                .fold(0.0, f64::max);
            assert!(
                (2.0 * table - a.table).abs() < 0.02,
                "{outline:?} table {table}"
            );
        }
    }

    #[test]
    fn the_pear_is_round_at_one_end_and_pointed_at_the_other() {
        let s = FancyBrilliant::default()
            .solid(Outline::Pear, 1.77)
            .expect("pear");
        // Round end: full half width right at the centre of the end circle (x = −0.3) …
        assert!(s.contains(DVec3::new(-0.3, 0.495, 0.0), 0.0));
        assert!(!s.contains(DVec3::new(-0.3, 0.505, 0.0), 0.0));
        // … and the sides close in to a point at +0.8 (y = 0.5·cos(πu/2) along the body).
        // The 64 flat girdle facets circumscribe the curve: a little slack outside it.
        for (x, y) in [
            (0.25, 0.5 * (FRAC_PI_2 * 0.5).cos()),
            (0.75, 0.5 * (FRAC_PI_2 * 1.05 / 1.1).cos()),
        ] {
            let (mut lo, mut hi) = (0.0, 0.6);
            for _ in 0..50 {
                let mid = 0.5 * (lo + hi);
                if s.contains(DVec3::new(x, mid, 0.0), 0.0) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            assert!(
                lo >= y - 1e-9 && lo < y + 0.01,
                "half width at {x}: {lo} vs {y}"
            );
        }
        assert!((extent(&s, |v| v.x) - 0.8).abs() < 1e-9);
    }

    #[test]
    fn out_of_range_proportions_name_their_key() {
        let bad = FancyBrilliant {
            squareness: Some(3.0),
            ..FancyBrilliant::default()
        };
        assert!(matches!(
            bad.solid(Outline::Oval, 1.6),
            Err(CutError::OutOfRange {
                name: "squareness",
                ..
            })
        ));
        let bad = FancyBrilliant {
            length_to_width: Some(1.0),
            ..FancyBrilliant::default()
        };
        assert!(matches!(
            bad.solid(Outline::Pear, 1.6),
            Err(CutError::OutOfRange {
                name: "length_to_width",
                ..
            })
        ));
        let bad = FancyBrilliant {
            lower_half_angle_deg: Some(f64::NAN),
            ..FancyBrilliant::default()
        };
        assert!(bad.solid(Outline::Cushion, 1.6).is_err());
    }
}
