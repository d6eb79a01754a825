//! Whether a birefringent stone's o and e waves stay one coherent wave (a retarder) or part
//! as two rays, and the exact phase between them (docs/optics.md §7).
//!
//! Both waves of a plane-parallel plate are excited by one incident plane wave, so they share
//! its tangential wave vector and differ only in the components q_o, q_e of their refractive
//! vectors along the plate's normal. Over the thickness t their phases differ by
//! δ = k₀·t·(q_e − q_o) (Born & Wolf, *Principles of Optics* 7th ed., §15.4.2; Yeh,
//! *Optical Waves in Layered Media*, §9.2). The first-order form k₀·L·(n(θ) − n_o), with
//! L the path length, is off by a few radians at calcite's Δn (docs/optics.md §7).
//!
//! Whether the two waves interfere is a property of each segment, not of the stone: a ray
//! close to the optic axis has almost no retardation and no walk-off even in a thick stone,
//! and its o and e waves overlap in one pixel, as in the conoscope.

use glam::DVec3;

use super::Material;
use crate::optics::uniaxial::{CrystalMode, Medium, Uniaxial, outgoing_wave};

/// Largest retardation |t·(q_e − q_o)| treated as coherent: 3 µm, past the fourth order of
/// the Michel-Lévy interference-colour chart, where white light's interference colours have
/// washed out to "higher-order white"; beyond it the o and e waves add as intensities.
pub const MAX_COHERENT_RETARDATION_MM: f64 = 3.0e-3;

/// How the o and e waves of a birefringent stone combine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Coherence {
    /// Separate o and e rays wherever the crystal model splits them (`coherence = "thick"`).
    Split,
    /// One wave with a retarder on every segment, whatever its retardation: a thin plate,
    /// set (`coherence = "thin"`) or found by the stone-level rule.
    Retarder,
    /// Decided per segment (`coherence = "auto"` in a stone too thick to be a thin plate): a
    /// camera ray entering the stone stays one wave when the segment's retardation is below
    /// [`MAX_COHERENT_RETARDATION_MM`] and its o/e exit separation below the pixel footprint
    /// at the stone (infinite in the conoscope, where each pixel is one direction); inside,
    /// each segment of such a wave retards by its own phase, or, past the same retardation,
    /// adds o and e as intensities.
    ///
    /// `min_cos_axis` screens without geometry: an o direction farther from the axis than
    /// its arccos retards by more than twice the limit over half the stone's smallest width
    /// ([`Material::coherence_cone`]), so its own segment is not looked up. That spares the
    /// exit query on all entries but those near the axis, and misjudges only segments that
    /// clip a corner.
    PerSegment {
        footprint_mm: f64,
        min_cos_axis: f64,
    },
}

/// The e wave that shares the tangential wave vector of an o wave travelling along unit `d`
/// at a plane interface of unit normal `normal` (either sign): its q_e − q_o (the components
/// of the refractive vectors along the normal oriented with `d`, [`outgoing_wave`]'s
/// convention) and its unit ray direction. `None` where that e wave is evanescent (total
/// reflection of e alone, when n_e < n_o) or `d` lies in the interface.
fn plate_e_wave(u: &Uniaxial, d: DVec3, normal: DVec3) -> Option<(f64, DVec3)> {
    let nu = if d.dot(normal) >= 0.0 {
        normal
    } else {
        -normal
    };
    let q_o = u.n_o * d.dot(nu);
    if !(q_o > 1e-12) {
        return None;
    }
    let tangential = u.n_o * d - q_o * nu;
    let e = outgoing_wave(&Medium::Uniaxial(*u), CrystalMode::E, tangential, nu)?;
    Some((e.index * e.k.dot(nu) - q_o, e.ray))
}

impl Material {
    /// The optical path difference, mm, between the e and o waves over a segment of length
    /// `dist` travelled by the o wave along `d`, with `normal` the facet it ends on:
    /// t·(q_e − q_o) with t = dist·|d·normal| the plate thickness along that normal (exact
    /// for a plane-parallel plate); δ = 2π·OPD/λ. Where the e wave cannot propagate, the
    /// first-order dist·(n(θ) − n_o).
    pub fn plate_path_difference(&self, d: DVec3, dist: f64, normal: DVec3) -> f64 {
        let u = self.uniaxial();
        match plate_e_wave(&u, d, normal) {
            Some((dq, _)) => dist * d.dot(normal).abs() * dq,
            None => dist * (u.n_e_of_theta(d.dot(self.axis)) - self.n_o),
        }
    }

    /// The cosine of the widest angle from the axis at which an o direction may still be
    /// coherent over a segment of `length` mm: where the first-order retardation
    /// length·|n(θ) − n_o|, which grows with θ, reaches twice [`MAX_COHERENT_RETARDATION_MM`]
    /// (found by bisection once per stone); 0 when even θ = 90° stays below.
    pub fn coherence_cone(&self, length: f64) -> f64 {
        let u = self.uniaxial();
        let retardation = |c: f64| length * (u.n_e_of_theta(c) - self.n_o).abs();
        let limit = 2.0 * MAX_COHERENT_RETARDATION_MM;
        if retardation(0.0) < limit {
            return 0.0;
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if retardation(mid) < limit {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        lo
    }

    /// The per-segment rule of [`Coherence::PerSegment`] for a camera ray that enters the
    /// stone from air along `d_air`, refracts at the facet of outward normal `entry_normal`
    /// into the o direction `d_o`, and would leave after `length` mm through the facet of
    /// outward normal `exit_normal`: the o/e separation at the exit, across the camera ray,
    /// below `footprint_mm`, and the retardation below [`MAX_COHERENT_RETARDATION_MM`].
    pub fn segment_is_coherent(
        &self,
        d_air: DVec3,
        d_o: DVec3,
        entry_normal: DVec3,
        length: f64,
        exit_normal: DVec3,
        footprint_mm: f64,
    ) -> bool {
        if self.plate_path_difference(d_o, length, exit_normal).abs() >= MAX_COHERENT_RETARDATION_MM
        {
            return false;
        }
        let Some((_, e_ray)) = plate_e_wave(&self.uniaxial(), d_o, entry_normal) else {
            return false;
        };
        // Both rays start at the entry point; each goes on to the exit facet's plane.
        let (along_o, along_e) = (d_o.dot(exit_normal), e_ray.dot(exit_normal));
        if !(along_e > 1e-9) {
            return false;
        }
        let gap = e_ray * (length * along_o / along_e) - d_o * length;
        let across = gap - d_air * gap.dot(d_air);
        across.length() < footprint_mm
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec4;

    fn calcite(axis: DVec3) -> Material {
        Material {
            n_o: 1.65836,
            n_e: 1.48641,
            axis,
            alpha_o: DVec4::ZERO,
            alpha_e: DVec4::ZERO,
            dispersion: None,
            coherence: Coherence::Retarder,
        }
    }

    /// The o direction inside a plate of normal z for light at `deg` in air, in the x–z plane.
    fn o_direction(n_o: f64, deg: f64) -> DVec3 {
        let s = deg.to_radians().sin() / n_o;
        DVec3::new(s, 0.0, -(1.0 - s * s).sqrt())
    }

    /// 15 µm of calcite, axis in the plate and in the plane of incidence, light at 60°:
    /// q_o = √(n_o² − sin²60°), q_e = n_e·√(1 − sin²60°/n_o²), δ = k₀·t·(q_e − q_o) = −23.453
    /// rad at 589.3 nm (the first-order form gives −24.46).
    #[test]
    fn the_plate_phase_is_k0_t_times_the_normal_components_difference() {
        let m = calcite(DVec3::X);
        let d = o_direction(m.n_o, 60.0);
        let length = 0.015 / d.z.abs();
        let delta = std::f64::consts::TAU * m.plate_path_difference(d, length, DVec3::Z) / 589.3e-6;
        assert!((delta - -23.453).abs() < 5e-4, "{delta}");
    }

    /// c-cut calcite (axis along the normal), 1 mm: |δ| = 2π at 5.123° in air.
    #[test]
    fn the_first_dark_ring_of_a_c_cut_plate_is_at_one_wave() {
        let m = calcite(DVec3::Z);
        let d = o_direction(m.n_o, 5.123);
        let opd = m.plate_path_difference(d, 1.0 / d.z.abs(), DVec3::NEG_Z);
        assert!((opd.abs() / 589.3e-6 - 1.0).abs() < 1e-3, "{opd}");
    }

    /// Along the axis nothing separates and nothing retards: coherent at any thickness; far
    /// from it, a 5 mm calcite segment is neither thin nor sub-pixel. The cheap screen agrees.
    #[test]
    fn the_segment_rule_is_coherent_near_the_axis_only() {
        let m0 = calcite(DVec3::Z);
        let cone = m0.coherence_cone(2.5);
        assert!(o_direction(m0.n_o, 2.0).z.abs() > cone);
        assert!(o_direction(m0.n_o, 30.0).z.abs() < cone);
        // Where 2.5 mm retard by 6 µm: near the axis n_o − n(θ) ≈ n_o(n_o²/n_e² − 1)·sin²θ/2
        // = 0.2029·sin²θ = 2.4e-3, sin²θ ≈ 0.0118.
        let s2 = 1.0 - cone * cone;
        assert!((s2 - 0.01183).abs() < 3e-4, "{s2}");
        let m = calcite(DVec3::Z);
        let down = DVec3::NEG_Z;
        assert!(m.segment_is_coherent(down, down, DVec3::Z, 5.0, DVec3::NEG_Z, 0.01));
        let d = o_direction(m.n_o, 2.0);
        let d_air = DVec3::new(2f64.to_radians().sin(), 0.0, -2f64.to_radians().cos());
        let l = 5.0 / d.z.abs();
        assert!(m.segment_is_coherent(d_air, d, DVec3::Z, l, DVec3::NEG_Z, 0.1));
        // Its o/e separation, ~26 µm, is larger than a 10 µm pixel.
        assert!(!m.segment_is_coherent(d_air, d, DVec3::Z, l, DVec3::NEG_Z, 0.01));
        let d = o_direction(m.n_o, 30.0);
        let l = 5.0 / d.z.abs();
        assert!(!m.segment_is_coherent(d, d, DVec3::Z, l, DVec3::NEG_Z, 1e9));
    }
}
