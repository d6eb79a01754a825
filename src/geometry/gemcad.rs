//! GemCad `.asc` designs: a small parser of our own.
//!
//! Why not `indicatrix-formats` (MIT): it would pull a second geometry stack into the core for
//! what is a line-oriented format of a few record types, and we need our own error reporting
//! (file, line, token) and our own solid builder anyway. The format, as GemCad writes it (GemCad
//! user guide, "ASCII file format"; read from files, not checked against the guide):
//!
//! ```text
//! GemCad 5.0                 first line: program and version (ignored)
//! g 96 0.0                   gear teeth and index offset (a negative gear reverses the index
//!                            direction)
//! y 1 m                      symmetry (ignored: every facet is listed)
//! I 1.540000                 refractive index
//! H title / F footnote       header and footnote text (kept as text)
//! a -41.0 1.0 3 9 15 n P1 G cut to the centre
//!                            a tier: angle (deg from the table normal; negative = pavilion),
//!                            distance of the facet planes from the centre, then gear indices;
//!                            `n NAME` names the tier, `G text…` is cutting instructions to the
//!                            end of the line; index lists may wrap onto the next lines.
//! ```
//!
//! A facet's outward normal is (sin|a|·cos φ, sin|a|·sin φ, ±cos a) with φ = 2π(index −
//! offset)/gear and the sign of a choosing crown (+z) or pavilion (−z); the stone is the
//! intersection of the half-spaces n·x ≤ distance. The direction in which φ grows is a
//! convention we could not verify: a chiral design may come out mirrored.

use std::fmt;
use std::iter::Peekable;
use std::str::SplitWhitespace;

use glam::DVec3;

use super::convex::{ConvexSolid, FacetPlane, SolidError};

#[derive(Clone, Debug, PartialEq)]
pub struct Design {
    pub gear: i64,
    pub offset: f64,
    pub index_of_refraction: Option<f64>,
    pub headers: Vec<String>,
    pub tiers: Vec<Tier>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Tier {
    pub angle_deg: f64,
    pub distance: f64,
    pub indices: Vec<f64>,
    pub name: Option<String>,
    pub instructions: Option<String>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct AscError {
    pub line: usize,
    pub message: String,
}

impl fmt::Display for AscError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line > 0 {
            write!(f, "line {}: {}", self.line, self.message)
        } else {
            write!(f, "{}", self.message)
        }
    }
}

impl std::error::Error for AscError {}

fn err(line: usize, message: impl Into<String>) -> AscError {
    AscError {
        line,
        message: message.into(),
    }
}

fn number(tok: &str, line: usize, what: &str) -> Result<f64, AscError> {
    let v: f64 = tok
        .parse()
        .map_err(|_| err(line, format!("{what}: `{tok}` is not a number")))?;
    if !v.is_finite() || v.abs() > 1e9 {
        return Err(err(line, format!("{what}: {tok} is out of range")));
    }
    Ok(v)
}

/// Parses the text of an `.asc` file.
pub fn parse(text: &str) -> Result<Design, AscError> {
    let mut design = Design {
        gear: 0,
        offset: 0.0,
        index_of_refraction: None,
        headers: Vec::new(),
        tiers: Vec::new(),
    };
    let mut current: Option<Tier> = None;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let mut toks = raw.split_whitespace().peekable();
        let Some(first) = toks.peek().copied() else {
            continue;
        };
        if header_record(&mut design, first, &mut toks, raw, i)? {
            continue;
        }
        // Tier records, possibly continuing the previous line's index list.
        tier_records(&mut design.tiers, &mut current, toks, line)?;
    }
    if let Some(t) = current.take() {
        design.tiers.push(t);
    }
    if design.gear == 0 {
        return Err(err(
            0,
            "no gear line (`g TEETH OFFSET`): not a GemCad .asc design",
        ));
    }
    if design.tiers.is_empty() {
        return Err(err(
            0,
            "the design has no tiers (`a ANGLE DISTANCE INDEX…`)",
        ));
    }
    Ok(design)
}

/// Reads line `i` (0-based) into `design` if it is a whole-line record (gear, index, header or
/// footnote, symmetry, the first line's program name); whether it was one. `first` is the
/// line's first token, which `toks` has not yet consumed.
fn header_record(
    design: &mut Design,
    first: &str,
    toks: &mut Peekable<SplitWhitespace<'_>>,
    raw: &str,
    i: usize,
) -> Result<bool, AscError> {
    let line = i + 1;
    match first {
        "g" => {
            toks.next();
            let gear = toks
                .next()
                .ok_or_else(|| err(line, "gear line without a tooth count"))?;
            let gear = number(gear, line, "gear")?;
            if gear == 0.0 || gear.fract() != 0.0 || gear.abs() > 10_000.0 {
                return Err(err(
                    line,
                    format!("gear {gear} must be a non-zero whole number"),
                ));
            }
            design.gear = gear as i64;
            if let Some(o) = toks.next() {
                design.offset = number(o, line, "gear offset")?;
            }
            Ok(true)
        }
        "I" => {
            toks.next();
            let n = toks
                .next()
                .ok_or_else(|| err(line, "index line without a value"))?;
            let n = number(n, line, "refractive index")?;
            if !(1.0..=5.0).contains(&n) {
                return Err(err(line, format!("refractive index {n} is outside 1–5")));
            }
            design.index_of_refraction = Some(n);
            Ok(true)
        }
        "H" | "F" => {
            design.headers.push(raw.trim()[1..].trim().to_string());
            Ok(true)
        }
        "y" => Ok(true),
        t if i == 0 && t.eq_ignore_ascii_case("gemcad") => Ok(true),
        _ => Ok(false),
    }
}

/// Reads the tokens of line `line` as tier records: `a` starts a tier (finishing `current`
/// into `tiers`), `n` names it, `G` takes the rest of the line as instructions, anything else
/// is a gear index of the current tier.
fn tier_records<'a>(
    tiers: &mut Vec<Tier>,
    current: &mut Option<Tier>,
    mut toks: impl Iterator<Item = &'a str>,
    line: usize,
) -> Result<(), AscError> {
    while let Some(tok) = toks.next() {
        match tok {
            "a" => {
                if let Some(t) = current.take() {
                    tiers.push(t);
                }
                *current = Some(tier_start(&mut toks, line)?);
            }
            "n" => {
                let t = current
                    .as_mut()
                    .ok_or_else(|| err(line, "a name before any tier"))?;
                t.name = toks.next().map(str::to_string);
            }
            "G" => {
                let t = current
                    .as_mut()
                    .ok_or_else(|| err(line, "instructions before any tier"))?;
                let rest: Vec<&str> = toks.by_ref().collect();
                t.instructions = Some(rest.join(" "));
            }
            other => {
                let t = current
                    .as_mut()
                    .ok_or_else(|| err(line, format!("unexpected `{other}` before any tier")))?;
                t.indices.push(number(other, line, "gear index")?);
            }
        }
    }
    Ok(())
}

/// The tier that an `a` token starts: its angle and distance, the next two tokens.
fn tier_start<'a>(toks: &mut impl Iterator<Item = &'a str>, line: usize) -> Result<Tier, AscError> {
    let a = toks
        .next()
        .ok_or_else(|| err(line, "tier without an angle"))?;
    let d = toks
        .next()
        .ok_or_else(|| err(line, "tier without a distance"))?;
    let angle_deg = number(a, line, "tier angle")?;
    if angle_deg.abs() > 90.0 + 1e-9 {
        return Err(err(line, format!("tier angle {angle_deg}° is beyond ±90°")));
    }
    Ok(Tier {
        angle_deg,
        distance: number(d, line, "tier distance")?,
        indices: Vec::new(),
        name: None,
        instructions: None,
    })
}

/// How far [`Design::cuttable`] moved the facets.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rounding {
    /// Facets whose index was not a whole tooth.
    pub moved_facets: usize,
    /// The largest index change, in teeth, and as an azimuth.
    pub teeth: f64,
    pub azimuth_deg: f64,
    /// The largest angle change.
    pub angle_deg: f64,
    /// Facets that fell onto a tooth their tier already had.
    pub merged_facets: usize,
}

impl Design {
    /// The facet planes, in the design's own units.
    pub fn planes(&self) -> Vec<FacetPlane> {
        let gear = self.gear.unsigned_abs() as f64;
        let sense = self.gear.signum() as f64;
        let mut planes = Vec::new();
        for (k, t) in self.tiers.iter().enumerate() {
            let a = t.angle_deg.to_radians();
            // The sign says pavilion; `-0` is a flat bottom facet (a culet table, a plate).
            let z = if t.angle_deg.is_sign_negative() {
                -a.cos()
            } else {
                a.cos()
            };
            let name = t.name.clone().unwrap_or_else(|| format!("tier {}", k + 1));
            for &idx in &t.indices {
                let phi = sense * std::f64::consts::TAU * (idx - self.offset) / gear;
                let n = DVec3::new(a.sin().abs() * phi.cos(), a.sin().abs() * phi.sin(), z);
                // A stray negative distance puts the plane on the far side of the centre: keep
                // it as written (the half-space is still n·x ≤ d).
                planes.push(FacetPlane::new(n, t.distance, name.clone()));
            }
        }
        planes
    }

    /// The stone, or why the facets do not close one.
    pub fn solid(&self) -> Result<ConvexSolid, SolidError> {
        ConvexSolid::new(self.planes())
    }

    /// A design that cuts `solid`: one tier per group of facets with the same angle, distance
    /// and name, each facet at its azimuth on a `gear`-tooth index gear (fractional indices
    /// where a facet falls between teeth, which [`parse`] reads back exactly). The angle is the
    /// facet's inclination to the girdle plane, negative below it (pavilion), as in GemCad.
    pub fn from_solid(
        solid: &ConvexSolid,
        gear: i64,
        n: Option<f64>,
        headers: Vec<String>,
    ) -> Self {
        let teeth = gear.unsigned_abs().max(1) as f64;
        let mut tiers: Vec<Tier> = Vec::new();
        for p in solid.planes() {
            let mut angle = p.normal.z.abs().clamp(0.0, 1.0).acos().to_degrees();
            if p.normal.z < 0.0 {
                // −0 for a flat bottom: the sign alone marks the pavilion side.
                angle = -angle;
            }
            let horizontal = p.normal.x.hypot(p.normal.y);
            let index = if horizontal < 1e-12 {
                0.0
            } else {
                let phi = p
                    .normal
                    .y
                    .atan2(p.normal.x)
                    .rem_euclid(std::f64::consts::TAU);
                let i = phi / std::f64::consts::TAU * teeth;
                // Snap to a tooth when within rounding of it.
                if (i - i.round()).abs() < 1e-9 {
                    i.round().rem_euclid(teeth)
                } else {
                    i
                }
            };
            let name = Some(p.name.replace(char::is_whitespace, "-"));
            match tiers.iter_mut().find(|t| {
                (t.angle_deg - angle).abs() < 1e-9
                    && (t.distance - p.d).abs() < 1e-12
                    && t.name == name
            }) {
                Some(t) => t.indices.push(index),
                None => tiers.push(Tier {
                    angle_deg: angle,
                    distance: p.d,
                    indices: vec![index],
                    name,
                    instructions: None,
                }),
            }
        }
        Design {
            gear,
            offset: 0.0,
            index_of_refraction: n,
            headers,
            tiers,
        }
    }

    /// The design as a cutter can index it: every facet on a whole tooth of the gear and
    /// every angle to 0.01° (a faceting machine's resolution), with how far that moved the
    /// facets. Tiers whose angle, distance and name agree after rounding are merged, and a
    /// tooth a tier lists twice is kept once.
    pub fn cuttable(&self) -> (Design, Rounding) {
        let mut r = Rounding::default();
        let teeth = self.gear.unsigned_abs().max(1) as f64;
        let mut tiers: Vec<Tier> = Vec::new();
        for t in &self.tiers {
            let angle = (t.angle_deg * 100.0).round() / 100.0;
            // Keep the pavilion's sign on a flat bottom (−0).
            let angle = if t.angle_deg.is_sign_negative() {
                -angle.abs()
            } else {
                angle
            };
            r.angle_deg = r.angle_deg.max((angle - t.angle_deg).abs());
            let mut indices = Vec::new();
            for &i in &t.indices {
                let whole = i.round().rem_euclid(teeth);
                let moved = (i - i.round()).abs();
                if moved > 1e-9 {
                    r.moved_facets += 1;
                    r.teeth = r.teeth.max(moved);
                }
                indices.push(whole);
            }
            match tiers.iter_mut().find(|u| {
                u.angle_deg.to_bits() == angle.to_bits()
                    && u.distance == t.distance
                    && u.name == t.name
            }) {
                Some(u) => u.indices.extend(indices),
                None => tiers.push(Tier {
                    angle_deg: angle,
                    indices,
                    ..t.clone()
                }),
            }
        }
        for t in &mut tiers {
            let before = t.indices.len();
            t.indices.sort_by(f64::total_cmp);
            t.indices.dedup();
            r.merged_facets += before - t.indices.len();
        }
        r.azimuth_deg = r.teeth * 360.0 / teeth;
        (
            Design {
                tiers,
                ..self.clone()
            },
            r,
        )
    }

    /// Writes the design back as `.asc` text (what [`parse`] reads).
    pub fn to_asc(&self) -> String {
        let mut s = String::from("GemCad 5.0\n");
        s.push_str(&format!("g {} {}\n", self.gear, self.offset));
        if let Some(n) = self.index_of_refraction {
            s.push_str(&format!("I {n}\n"));
        }
        for h in &self.headers {
            s.push_str(&format!("H {h}\n"));
        }
        for t in &self.tiers {
            s.push_str(&format!("a {} {}", t.angle_deg, t.distance));
            for i in &t.indices {
                s.push_str(&format!(" {i}"));
            }
            if let Some(n) = &t.name {
                s.push_str(&format!(" n {n}"));
            }
            if let Some(g) = &t.instructions {
                s.push_str(&format!(" G {g}"));
            }
            s.push('\n');
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn every_generated_cut_round_trips_through_asc() {
        use crate::geometry::cuts::tests::every_cut;
        for cut in every_cut() {
            let (solid, _) = cut.solid(1.62).expect("cut");
            let design = Design::from_solid(&solid, 96, Some(1.62), vec!["test".into()]);
            let text = design.to_asc();
            let back = parse(&text).expect("parses its own output");
            let again = back.solid().expect("closes");
            assert_eq!(again.facet_count(), solid.facet_count(), "{cut:?}");
            assert!(
                (again.volume() - solid.volume()).abs() < 1e-12 * solid.volume(),
                "{cut:?}: {} vs {}",
                again.volume(),
                solid.volume()
            );
            // Tiers group the facets, so the order changes; every plane must come back.
            let back_planes = again.planes();
            for b in solid.planes() {
                assert!(
                    back_planes
                        .iter()
                        .any(|a| a.normal.distance(b.normal) < 1e-12 && (a.d - b.d).abs() < 1e-12),
                    "{cut:?}: plane {b:?} lost"
                );
            }
        }
    }

    /// A standard round brilliant on a 96 gear, written as GemCad does (index lists wrapped).
    const BRILLIANT: &str = "GemCad 5.0
g 96 0.0
y 8 m
I 2.418
H Round brilliant, test design
a -90.0 1.0 0 6 12 18 24 30 36 42 48 54 60 66 72 78 84 90 n G
a -40.75 0.867 0 12 24 36 48 60 72 84 n P1 G cut to a point
a -42.0 0.869 3 9 15 21 27 33 39 45
 51 57 63 69 75 81 87 93 n P2
a 34.5 0.905 0 12 24 36 48 60 72 84 n C1
a 40.0 0.98 3 9 15 21 27 33 39 45 51 57 63 69 75 81 87 93 n C2
a 20.0 0.62 6 18 30 42 54 66 78 90 n C3
a 0.0 0.55 0 n T
";

    #[test]
    fn reads_a_design_with_wrapped_lists_and_builds_the_stone() {
        let d = parse(BRILLIANT).expect("parse");
        assert_eq!(d.gear, 96);
        assert_eq!(d.index_of_refraction, Some(2.418));
        assert_eq!(d.tiers.len(), 7);
        assert_eq!(
            d.tiers[2].indices.len(),
            16,
            "the wrapped list continues on the next line"
        );
        assert_eq!(d.tiers[1].instructions.as_deref(), Some("cut to a point"));
        assert_eq!(
            d.tiers[0].name.as_deref(),
            Some("G"),
            "a tier may be named G"
        );
        assert_eq!(d.tiers[2].name.as_deref(), Some("P2"));
        let planes = d.planes();
        assert_eq!(planes.len(), 16 + 8 + 16 + 8 + 16 + 8 + 1);
        // Pavilion facet at index 0: 40.75° from the table normal, pointing down along +x.
        let p1 = &planes[16];
        let a = 40.75f64.to_radians();
        assert!((p1.normal - DVec3::new(a.sin(), 0.0, -a.cos())).length() < 1e-12);
        // Index 24 of 96 is a quarter turn.
        let p = &planes[16 + 2];
        assert!((p.normal - DVec3::new(0.0, a.sin(), -a.cos())).length() < 1e-12);
        let s = d.solid().expect("closed stone");
        assert!(s.volume() > 0.5 && s.volume() < 4.0, "{}", s.volume());
    }

    #[test]
    fn round_trips_its_own_output() {
        let d = parse(BRILLIANT).expect("parse");
        let again = parse(&d.to_asc()).expect("reparse");
        assert_eq!(again.tiers, d.tiers);
        assert_eq!((again.gear, again.offset), (d.gear, d.offset));
    }

    #[test]
    fn accepts_the_oddities_of_real_files() {
        // Fractional indices, a negative gear (reversed direction), repeated names, a stray
        // negative distance on a redundant facet.
        let text = "g -64 0.5\na 90 1 0.5 16.5 32.5 48.5 n G\na -45 0.7 0.5 16.5 32.5 48.5 n P\na 45 0.7 0.5 16.5 32.5 48.5 n P\na 0 -0.2 0 n X\n";
        let d = parse(text).expect("parse");
        assert_eq!(d.gear, -64);
        // Index 16.5 with offset 0.5 on a reversed 64 gear: φ = −90°.
        let p = &d.planes()[1];
        assert!((p.normal - DVec3::new(0.0, -1.0, 0.0)).length() < 1e-12);
        // z ≤ −0.2 cuts the crown away entirely: still a closed (smaller) solid.
        assert!(d.solid().is_ok());
    }

    #[test]
    fn malformed_designs_give_their_error() {
        let cases: &[(&str, &str)] = &[
            ("", "no gear line"),
            ("a 45 1 0 8 16\n", "no gear line"),
            ("g 96 0\n", "no tiers"),
            ("g 0 0\na 0 1 0\n", "non-zero whole number"),
            ("g 96.5 0\na 0 1 0\n", "non-zero whole number"),
            ("g 96 0\na 45 banana 0\n", "tier distance"),
            ("g 96 0\na 45 1 0 x7\n", "gear index"),
            ("g 96 0\na 120 1 0\n", "beyond ±90°"),
            ("g 96 0\na 45 1e300 0\n", "out of range"),
            ("g 96 0\nI 9.0\na 45 1 0\n", "outside 1–5"),
            ("g 96 0\n7 8 9\n", "before any tier"),
            ("g 96 0\na\n", "without an angle"),
        ];
        for (text, want) in cases {
            let e = parse(text).expect_err(text);
            assert!(e.message.contains(want), "{text:?}: {e}");
        }
        // Parsed but not a closed stone: only crown facets.
        let open = parse("g 96 0\na 45 1 0 24 48 72\na 0 0.5 0\n").expect("parse");
        assert!(matches!(open.solid(), Err(SolidError::Unbounded(_))));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]
        /// Arbitrary text never panics the parser or the solid builder.
        #[test]
        fn never_panics_on_garbage(text in "[ga0-9 .\\-\\nInGHy]{0,200}") {
            if let Ok(d) = parse(&text) {
                let _ = d.solid();
            }
        }
    }
}
