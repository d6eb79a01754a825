//! Parametric cut designs, each producing the facet planes of a convex solid.
//!
//! Units: designs are built at unit girdle width (emerald: width 1, length = ratio; round:
//! diameter 1) in the gem's own frame, z up through the table, x along the length; the scene
//! scales them to millimetres. Angles are measured from the girdle plane, as cutters do.
//!
//! Facets are placed by meet points (the way GemCad designs are cut): every plane is fixed by
//! points it must pass through, so adjacent facets meet exactly where the design says.

use std::f64::consts::{PI, TAU};

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::convex::{ConvexSolid, FacetPlane, SolidError};
use super::shape::Shape;
use super::shaped_brilliants::{FancyBrilliant, Outline};

mod mesh_cut;
pub use mesh_cut::{MeshCut, file_sha256};

/// Crown (bezel) and pavilion main angles, degrees from the girdle plane, that cutters use for a
/// stone of refractive index `n`.
///
/// Piecewise linear through typical faceting-chart values (quartz n = 1.54: 42°/43°; tourmaline
/// 1.62: 40°/42°; corundum 1.77: 37°/42°; 2.0: 35°/41°) ending at Tolkowsky's diamond
/// (n ≥ 2.4: 34.5°/40.75°; "Diamond Design", 1919). Whatever the chart says, the pavilion is
/// kept 2° above the critical angle asin(1/n), so that light entering the table square-on is
/// totally reflected by the pavilion instead of leaking out of it (the reason cutters steepen
/// pavilions for low-index stones), up to 50°.
pub fn angles_for_index(n: f64) -> (f64, f64) {
    const CHART: [(f64, f64, f64); 5] = [
        (1.54, 42.0, 43.0),
        (1.62, 40.0, 42.0),
        (1.77, 37.0, 42.0),
        (2.0, 35.0, 41.0),
        (2.4, 34.5, 40.75),
    ];
    let n = if n.is_finite() {
        n.clamp(1.0001, 10.0)
    } else {
        1.54
    };
    let (mut crown, mut pav) = (CHART[0].1, CHART[0].2);
    for w in CHART.windows(2) {
        let ((n0, c0, p0), (n1, c1, p1)) = (w[0], w[1]);
        if n >= n0 {
            let t = ((n - n0) / (n1 - n0)).min(1.0);
            crown = c0 + t * (c1 - c0);
            pav = p0 + t * (p1 - p0);
        }
    }
    // Below n ≈ 1.35 the pavilion would have to be steeper than 50°, and the stone (its depth
    // growing as tan θ) deeper than wide: cap it there, and the stone simply leaks light, as a
    // stone of such a low index does whatever its cut.
    let critical = (1.0 / n).asin().to_degrees();
    (crown, pav.max(critical + 2.0).min(50.0))
}

/// The cut of a stone: which design and its proportions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "style", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Cut {
    Emerald(EmeraldCut),
    RoundBrilliant(RoundBrilliant),
    /// Brilliant on an elliptical outline.
    Oval(FancyBrilliant),
    /// Brilliant on a superellipse ("pillow") outline.
    Cushion(FancyBrilliant),
    /// Brilliant on a teardrop outline, round end towards −x.
    Pear(FancyBrilliant),
    /// A rectangular plate (test pieces, polariscope plates, tongs).
    Slab(Slab),
    /// A cleavage rhombohedron (calcite), resting on a face.
    Rhombohedron(Rhombohedron),
    /// A closed triangle mesh (an imported OBJ); convex ones become exact facet planes.
    Mesh(MeshCut),
    /// Any convex design given by its facet planes `[n_x, n_y, n_z, d]` (n·x ≤ d), e.g. an
    /// imported GemCad `.asc` design.
    Facets(Facets),
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Facets {
    /// Where the design came from (informational).
    #[serde(default)]
    pub source: String,
    pub planes: Vec<[f64; 4]>,
}

impl Facets {
    pub fn solid(&self) -> Result<ConvexSolid, CutError> {
        let planes = self
            .planes
            .iter()
            .enumerate()
            .map(|(i, p)| {
                FacetPlane::new(
                    DVec3::new(p[0], p[1], p[2]),
                    p[3],
                    format!("facet {}", i + 1),
                )
            })
            .collect();
        Ok(ConvexSolid::new(planes)?)
    }
}

impl Cut {
    /// The stone's shape in its own frame, and its longest girdle dimension (to scale by the
    /// stone size). `n` is the stone's (lowest) index, which sets the angles a design leaves out.
    pub fn shape(&self, n: f64) -> Result<(Shape, f64), CutError> {
        if let Cut::Mesh(m) = self {
            let shape = m.shape()?;
            let length = girdle_length(shape.vertices().iter());
            return Ok((shape, length));
        }
        let (s, length) = self.solid(n)?;
        Ok((Shape::Convex(s), length))
    }

    /// The convex solid at unit width, and its longest girdle dimension (see [`Cut::shape`]);
    /// an error for a non-convex mesh.
    pub fn solid(&self, n: f64) -> Result<(ConvexSolid, f64), CutError> {
        let shaped_brilliant =
            |c: &FancyBrilliant, o: Outline| -> Result<(ConvexSolid, f64), CutError> {
                Ok((c.solid(o, n)?, c.resolved(o, n).length_to_width))
            };
        match self {
            Cut::Emerald(c) => Ok((c.solid(n)?, c.length_to_width)),
            Cut::RoundBrilliant(c) => Ok((c.solid(n)?, 1.0)),
            Cut::Oval(c) => shaped_brilliant(c, Outline::Oval),
            Cut::Cushion(c) => shaped_brilliant(c, Outline::Cushion),
            Cut::Pear(c) => shaped_brilliant(c, Outline::Pear),
            Cut::Mesh(m) => match m.shape()? {
                Shape::Convex(s) => {
                    let length = girdle_length(s.facet_polygons().iter().flatten());
                    Ok((s, length))
                }
                Shape::Mesh(_) => Err(CutError::Mesh("the mesh is not convex".into())),
            },
            Cut::Slab(c) => Ok((c.solid()?, c.length_to_width.max(1.0))),
            // Sized by its face-to-face thickness, the dimension the double image scales with.
            Cut::Rhombohedron(c) => Ok((c.solid()?, c.thickness[0])),
            Cut::Facets(c) => {
                let s = c.solid()?;
                let length = girdle_length(s.facet_polygons().iter().flatten());
                Ok((s, length))
            }
        }
    }
}

/// The longest girdle dimension of a stone centred on the origin: twice its largest horizontal
/// reach along x or y (what `size_mm` scales for imported designs and meshes).
fn girdle_length<'a>(vertices: impl Iterator<Item = &'a DVec3>) -> f64 {
    2.0 * vertices
        .map(|v| v.x.abs().max(v.y.abs()))
        .fold(0.0, f64::max)
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum CutError {
    #[error("{name} = {value} is outside {range}")]
    OutOfRange {
        name: &'static str,
        value: f64,
        range: &'static str,
    },
    #[error("the proportions do not close a solid: {0}")]
    Solid(#[from] SolidError),
    #[error("{0}")]
    Mesh(String),
}

pub(super) fn check(
    name: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    range: &'static str,
) -> Result<(), CutError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        Err(CutError::OutOfRange { name, value, range })
    }
}

/// A rectangular plate centred on the origin: width 1 along y, length along x, thickness
/// along z (all relative to the width).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Slab {
    pub length_to_width: f64,
    pub thickness: f64,
}

impl Default for Slab {
    fn default() -> Self {
        Self {
            length_to_width: 1.0,
            thickness: 0.1,
        }
    }
}

impl Slab {
    pub fn solid(&self) -> Result<ConvexSolid, CutError> {
        check(
            "length_to_width",
            self.length_to_width,
            1e-3,
            1e3,
            "[0.001, 1000]",
        )?;
        check("thickness", self.thickness, 1e-6, 1e3, "[1e-6, 1000]")?;
        let (l, w, t) = (0.5 * self.length_to_width, 0.5, 0.5 * self.thickness);
        Ok(ConvexSolid::new(vec![
            FacetPlane::new(DVec3::X, l, "end"),
            FacetPlane::new(DVec3::NEG_X, l, "end"),
            FacetPlane::new(DVec3::Y, w, "side"),
            FacetPlane::new(DVec3::NEG_Y, w, "side"),
            FacetPlane::new(DVec3::Z, t, "top"),
            FacetPlane::new(DVec3::NEG_Z, t, "bottom"),
        ])?)
    }
}

/// A rhombohedron bounded by three pairs of parallel faces, lying on one of them: the shape a
/// calcite crystal cleaves into. The three face normals sit at `axis_to_face_deg` from the
/// crystal's c (optic) axis, 120° apart around it (a rhombohedron's three-fold symmetry), so the
/// axis, in this frame, is at polar angle `axis_to_face_deg` from the top face's normal (z),
/// azimuth 0: set the material's axis to match. For calcite {10-11} cleavage the angle is 44.62°
/// (Hecht, *Optics*, 5th ed., §8.4.1), which makes the faces meet at 74.95° and 105.05°.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Rhombohedron {
    pub axis_to_face_deg: f64,
    /// Separation of each face pair (top/bottom first), relative; equal for a perfect rhomb.
    pub thickness: [f64; 3],
}

impl Default for Rhombohedron {
    fn default() -> Self {
        Self {
            axis_to_face_deg: 44.62,
            thickness: [1.0, 1.0, 1.0],
        }
    }
}

impl Rhombohedron {
    /// The c axis in the stone frame.
    pub fn axis(&self) -> DVec3 {
        let t = self.axis_to_face_deg.to_radians();
        DVec3::new(t.sin(), 0.0, t.cos())
    }

    /// The three face normals (top face first).
    pub fn face_normals(&self) -> [DVec3; 3] {
        let c = self.axis();
        // Rodrigues' rotation of the top normal about c by ±120°.
        let turn = |v: DVec3, phi: f64| {
            v * phi.cos() + c.cross(v) * phi.sin() + c * c.dot(v) * (1.0 - phi.cos())
        };
        let third = TAU / 3.0;
        [DVec3::Z, turn(DVec3::Z, third), turn(DVec3::Z, -third)]
    }

    pub fn solid(&self) -> Result<ConvexSolid, CutError> {
        // Below ~20° or above ~70° the rhomb degenerates into a needle or a sheet.
        check(
            "axis_to_face_deg",
            self.axis_to_face_deg,
            20.0,
            70.0,
            "[20°, 70°]",
        )?;
        for t in self.thickness {
            check("thickness", t, 0.01, 100.0, "[0.01, 100]")?;
        }
        let mut planes = Vec::new();
        for (k, (n, t)) in self
            .face_normals()
            .into_iter()
            .zip(self.thickness)
            .enumerate()
        {
            let name = ["top", "face 2", "face 3"][k];
            planes.push(FacetPlane::new(n, 0.5 * t, name));
            planes.push(FacetPlane::new(-n, 0.5 * t, format!("{name} opposite")));
        }
        Ok(ConvexSolid::new(planes)?)
    }
}

/// Step (emerald) cut: an octagonal outline (rectangle with chamfered corners), concentric step
/// tiers on crown and pavilion, a keel along the length.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EmeraldCut {
    /// Girdle length over width.
    pub length_to_width: f64,
    /// Corner chamfer, as a fraction of the width, measured along each side.
    pub corner: f64,
    /// Table width over girdle width.
    pub table: f64,
    /// Crown tier angles from the girdle up to the table, degrees (steep to shallow). Left out:
    /// three tiers at crown + 4°, crown − 6°, crown − 16° for the stone's index.
    pub crown_angles_deg: Option<Vec<f64>>,
    /// Pavilion tier angles from the girdle down to the keel, degrees (steep to shallow). Left
    /// out: pavilion + 16°, + 8°, + 0° for the stone's index.
    pub pavilion_angles_deg: Option<Vec<f64>>,
    /// Girdle thickness over width.
    pub girdle: f64,
}

impl Default for EmeraldCut {
    fn default() -> Self {
        Self {
            length_to_width: 1.5,
            corner: 0.18,
            table: 0.58,
            crown_angles_deg: None,
            pavilion_angles_deg: None,
            girdle: 0.03,
        }
    }
}

impl EmeraldCut {
    /// The tier angles this design is cut with in a stone of index `n`: (crown, pavilion).
    pub fn tiers(&self, n: f64) -> (Vec<f64>, Vec<f64>) {
        let (c, p) = angles_for_index(n);
        (
            self.crown_angles_deg
                .clone()
                .unwrap_or_else(|| vec![c + 4.0, c - 6.0, c - 16.0]),
            self.pavilion_angles_deg
                .clone()
                .unwrap_or_else(|| vec![p + 16.0, p + 8.0, p]),
        )
    }

    pub fn solid(&self, n: f64) -> Result<ConvexSolid, CutError> {
        let (crown_tiers, pavilion_tiers) = self.tiers(n);
        check("length_to_width", self.length_to_width, 1.0, 4.0, "[1, 4]")?;
        check("corner", self.corner, 0.0, 0.45, "[0, 0.45]")?;
        check("table", self.table, 0.1, 0.95, "[0.1, 0.95]")?;
        check("girdle", self.girdle, 0.0, 0.3, "[0, 0.3]")?;
        for (name, tiers) in [
            ("crown_angles_deg", &crown_tiers),
            ("pavilion_angles_deg", &pavilion_tiers),
        ] {
            if tiers.is_empty() || tiers.len() > 8 {
                return Err(CutError::OutOfRange {
                    name,
                    value: tiers.len() as f64,
                    range: "1 to 8 tiers",
                });
            }
            for &a in tiers {
                check(name, a, 5.0, 85.0, "[5°, 85°]")?;
            }
        }
        let half_w = 0.5;
        let half_l = 0.5 * self.length_to_width;
        let c = self.corner;
        let s2 = std::f64::consts::FRAC_1_SQRT_2;
        // Outline sides: horizontal outward normal and distance from the centre.
        let sides: Vec<(DVec3, f64, &str)> = vec![
            (DVec3::X, half_l, "end"),
            (DVec3::NEG_X, half_l, "end"),
            (DVec3::Y, half_w, "side"),
            (DVec3::NEG_Y, half_w, "side"),
            (
                DVec3::new(s2, s2, 0.0),
                (half_l + half_w - c) * s2,
                "corner",
            ),
            (
                DVec3::new(-s2, s2, 0.0),
                (half_l + half_w - c) * s2,
                "corner",
            ),
            (
                DVec3::new(s2, -s2, 0.0),
                (half_l + half_w - c) * s2,
                "corner",
            ),
            (
                DVec3::new(-s2, -s2, 0.0),
                (half_l + half_w - c) * s2,
                "corner",
            ),
        ];
        let mut planes = Vec::new();
        let g = 0.5 * self.girdle;
        for (m, s, name) in &sides {
            planes.push(FacetPlane::new(*m, *s, format!("girdle {name}")));
        }
        // Crown: equal horizontal step widths from the girdle to the table outline.
        let inset_total = (1.0 - self.table) * half_w;
        let step = inset_total / crown_tiers.len() as f64;
        let mut z = g;
        for (k, a) in crown_tiers.iter().enumerate() {
            let t = a.to_radians();
            let inset = step * k as f64;
            for (m, s, name) in &sides {
                let n = *m * t.sin() + DVec3::Z * t.cos();
                planes.push(FacetPlane::new(
                    n,
                    t.sin() * (s - inset) + t.cos() * z,
                    format!("crown {} {name}", k + 1),
                ));
            }
            z += step * t.tan();
        }
        planes.push(FacetPlane::new(DVec3::Z, z, "table"));
        // Pavilion: each tier covers an equal share of the half width; the last runs to the keel.
        let step = half_w / pavilion_tiers.len() as f64;
        let mut z = -g;
        for (k, a) in pavilion_tiers.iter().enumerate() {
            let t = a.to_radians();
            let inset = step * k as f64;
            for (m, s, name) in &sides {
                let n = *m * t.sin() - DVec3::Z * t.cos();
                planes.push(FacetPlane::new(
                    n,
                    t.sin() * (s - inset) - t.cos() * z,
                    format!("pavilion {} {name}", k + 1),
                ));
            }
            z -= step * t.tan();
        }
        Ok(ConvexSolid::new(planes)?)
    }
}

/// The standard round brilliant: table, 8 stars, 8 bezels, 16 upper halves, girdle, 16 lower
/// halves, 8 pavilion mains (57 facets plus a polygonal girdle).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RoundBrilliant {
    /// Table diameter over girdle diameter.
    pub table: f64,
    /// Bezel angle; left out, it follows the stone's index ([`angles_for_index`]).
    pub crown_angle_deg: Option<f64>,
    /// Pavilion main angle; left out, it follows the stone's index.
    pub pavilion_angle_deg: Option<f64>,
    /// Girdle thickness over diameter.
    pub girdle: f64,
    /// Star facet length: fraction of the way from the table edge to the girdle.
    pub star_length: f64,
    /// Lower-half length: fraction of the way from the girdle to the culet.
    pub lower_half_length: f64,
    /// Number of flat girdle facets (a multiple of 16).
    pub girdle_facets: u32,
}

impl Default for RoundBrilliant {
    /// Tolkowsky, "Diamond Design" (1919): table 53 % (his crown 34.5° and pavilion 40.75° are
    /// what [`angles_for_index`] gives a diamond); star and lower-half lengths as in today's
    /// common practice (GIA cut grading study, 2004).
    fn default() -> Self {
        Self {
            table: 0.53,
            crown_angle_deg: None,
            pavilion_angle_deg: None,
            girdle: 0.02,
            star_length: 0.5,
            lower_half_length: 0.77,
            girdle_facets: 32,
        }
    }
}

impl RoundBrilliant {
    /// (crown, pavilion) angles in a stone of index `n`.
    pub fn angles(&self, n: f64) -> (f64, f64) {
        let (c, p) = angles_for_index(n);
        (
            self.crown_angle_deg.unwrap_or(c),
            self.pavilion_angle_deg.unwrap_or(p),
        )
    }

    pub fn solid(&self, n: f64) -> Result<ConvexSolid, CutError> {
        let (crown_deg, pavilion_deg) = self.angles(n);
        check("table", self.table, 0.2, 0.9, "[0.2, 0.9]")?;
        check("crown_angle_deg", crown_deg, 10.0, 60.0, "[10°, 60°]")?;
        check("pavilion_angle_deg", pavilion_deg, 20.0, 70.0, "[20°, 70°]")?;
        check("girdle", self.girdle, 0.0, 0.2, "[0, 0.2]")?;
        check("star_length", self.star_length, 0.05, 0.95, "[0.05, 0.95]")?;
        check(
            "lower_half_length",
            self.lower_half_length,
            0.3,
            0.95,
            "[0.3, 0.95]",
        )?;
        let gf = self.girdle_facets;
        if gf < 16 || !gf.is_multiple_of(16) || gf > 256 {
            return Err(CutError::OutOfRange {
                name: "girdle_facets",
                value: gf as f64,
                range: "a multiple of 16 from 16 to 256",
            });
        }
        let r = 0.5;
        let g = 0.5 * self.girdle;
        let at =
            |phi: f64, radius: f64, z: f64| DVec3::new(radius * phi.cos(), radius * phi.sin(), z);
        let mut planes = Vec::new();
        for k in 0..gf {
            let phi = TAU * k as f64 / gf as f64;
            planes.push(FacetPlane::new(at(phi, 1.0, 0.0), r, "girdle"));
        }
        let crown = crown_deg.to_radians();
        let pav = pavilion_deg.to_radians();
        let r_table = self.table * r;
        let z_table = g + (r - r_table) * crown.tan();
        let eighth = PI / 4.0;
        let half_eighth = PI / 8.0;
        for k in 0..8 {
            let phi_b = eighth * k as f64; // bezel / pavilion-main azimuth
            let phi_s = phi_b + half_eighth; // star / half-facet azimuth
            let tilt = |phi: f64, theta: f64, up: bool| {
                let z = if up { theta.cos() } else { -theta.cos() };
                at(phi, theta.sin(), z)
            };
            // Bezel through the girdle top at its own azimuth.
            let bezel = FacetPlane::through(tilt(phi_b, crown, true), at(phi_b, r, g), "bezel");
            // Ridge between two bezels at the star azimuth: height at radius rho.
            let ridge_z =
                |rho: f64| (bezel.d - crown.sin() * rho * half_eighth.cos()) / crown.cos();
            // Star: through the table edge midpoint and the ridge point at star_length.
            let t_edge = r_table * half_eighth.cos();
            let rho_q = t_edge + self.star_length * (r - t_edge);
            let q = at(phi_s, rho_q, ridge_z(rho_q));
            let star_normal = {
                let slope = (z_table - q.z) / (rho_q - t_edge);
                tilt(phi_s, slope.atan(), true)
            };
            planes.push(FacetPlane::through(star_normal, q, "star"));
            // Upper halves: through the star point and the girdle top at both azimuths.
            for side in [-1.0, 1.0] {
                let gb = at(phi_s + side * half_eighth, r, g);
                let gs = at(phi_s, r, g);
                planes.push(plane_through_outward(q, gs, gb, "upper half"));
            }
            planes.push(bezel);
            // Pavilion main through the girdle bottom at its azimuth.
            let main =
                FacetPlane::through(tilt(phi_b, pav, false), at(phi_b, r, -g), "pavilion main");
            // Lower halves: through the girdle bottom at both azimuths and a point on the ridge
            // between two mains, lower_half_length of the way to the culet.
            let rho_l = (1.0 - self.lower_half_length) * r;
            let l = at(
                phi_s,
                rho_l,
                (pav.sin() * rho_l * half_eighth.cos() - main.d) / pav.cos(),
            );
            for side in [-1.0, 1.0] {
                let gb = at(phi_s + side * half_eighth, r, -g);
                let gs = at(phi_s, r, -g);
                planes.push(plane_through_outward(l, gs, gb, "lower half"));
            }
            planes.push(main);
        }
        planes.push(FacetPlane::new(DVec3::Z, z_table, "table"));
        Ok(ConvexSolid::new(planes)?)
    }
}

/// The plane through three points, with its normal pointing away from the origin (the stone's
/// centre is inside every facet half-space).
fn plane_through_outward(a: DVec3, b: DVec3, c: DVec3, name: &str) -> FacetPlane {
    let mut n = (b - a).cross(c - a).normalize();
    if n.dot(a) < 0.0 {
        n = -n;
    }
    FacetPlane::through(n, a, name)
}

#[cfg(test)]
pub(crate) mod tests;
