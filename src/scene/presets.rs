//! Material presets: indices from the dispersion models of [`crate::optics::dispersion`]
//! evaluated at the sodium D line (589.3 nm), and RGB absorption coefficients.
//!
//! The absorption triples are illustrative, not measurements (docs/physics.md §6): they are
//! chosen to reproduce the documented colour pairs (GIA Gem Reference Guide) — green
//! tourmaline o → e: dark green → yellow-green; pink: dark red → light pink — with the o-ray
//! (E ⊥ c) absorbed far more than the e-ray.

use super::description::{Dispersion, MaterialDesc};
use crate::optics::dispersion::{self, IndexModel, LAMBDA_D_NM};

pub struct Preset {
    pub name: &'static str,
    pub source: &'static str,
    pub n_o: fn() -> IndexModel,
    pub n_e: fn() -> IndexModel,
    pub alpha_o_per_mm: [f64; 3],
    pub alpha_e_per_mm: [f64; 3],
    pub dispersion: Dispersion,
}

impl Preset {
    /// Sets the indices and absorption of `m` (the optic axis stays where it is).
    pub fn apply(&self, m: &mut MaterialDesc) {
        m.n = None;
        m.alpha_per_mm = None;
        m.n_o = round5((self.n_o)().n(LAMBDA_D_NM));
        m.n_e = round5((self.n_e)().n(LAMBDA_D_NM));
        m.alpha_o_per_mm = self.alpha_o_per_mm;
        m.alpha_e_per_mm = self.alpha_e_per_mm;
        m.dispersion = self.dispersion;
    }
}

fn round5(x: f64) -> f64 {
    (x * 1e5).round() / 1e5
}

pub const ALL: &[Preset] = &[
    Preset {
        name: "Tourmaline, green",
        source: "n: Cauchy fit, GIA mid-range (n_o 1.640, n_e 1.620); absorption illustrative",
        n_o: dispersion::tourmaline_o,
        n_e: dispersion::tourmaline_e,
        alpha_o_per_mm: [0.90, 0.25, 0.80],
        alpha_e_per_mm: [0.25, 0.05, 0.35],
        dispersion: Dispersion::Tourmaline,
    },
    Preset {
        name: "Tourmaline, pink",
        source: "n: Cauchy fit, GIA mid-range; absorption illustrative (Mn³⁺ band near 520 nm)",
        n_o: dispersion::tourmaline_o,
        n_e: dispersion::tourmaline_e,
        alpha_o_per_mm: [0.20, 0.95, 0.55],
        alpha_e_per_mm: [0.03, 0.25, 0.12],
        dispersion: Dispersion::Tourmaline,
    },
    Preset {
        name: "Calcite",
        source: "Ghosh, Opt. Commun. 163:95 (1999); clear",
        n_o: dispersion::calcite_o,
        n_e: dispersion::calcite_e,
        alpha_o_per_mm: [0.0; 3],
        alpha_e_per_mm: [0.0; 3],
        dispersion: Dispersion::Calcite,
    },
    Preset {
        name: "Quartz",
        source: "Ghosh, Opt. Commun. 163:95 (1999); clear",
        n_o: dispersion::quartz_o,
        n_e: dispersion::quartz_e,
        alpha_o_per_mm: [0.0; 3],
        alpha_e_per_mm: [0.0; 3],
        dispersion: Dispersion::Quartz,
    },
    Preset {
        name: "Sapphire, blue",
        source: "Malitson & Dodge, JOSA 62:1405 (1972); absorption illustrative",
        n_o: dispersion::sapphire_o,
        n_e: dispersion::sapphire_e,
        alpha_o_per_mm: [0.45, 0.25, 0.04],
        alpha_e_per_mm: [0.35, 0.20, 0.05],
        dispersion: Dispersion::Sapphire,
    },
    Preset {
        name: "Diamond",
        source: "F. Peter, Z. Phys. 15:358 (1923); clear",
        n_o: dispersion::diamond,
        n_e: dispersion::diamond,
        alpha_o_per_mm: [0.0; 3],
        alpha_e_per_mm: [0.0; 3],
        dispersion: Dispersion::Diamond,
    },
    Preset {
        name: "Cubic zirconia",
        source: "Wood & Nassau, Appl. Opt. 21:2978 (1982); clear",
        n_o: dispersion::cubic_zirconia,
        n_e: dispersion::cubic_zirconia,
        alpha_o_per_mm: [0.0; 3],
        alpha_e_per_mm: [0.0; 3],
        dispersion: Dispersion::CubicZirconia,
    },
    Preset {
        name: "N-BK7 glass",
        source: "Schott catalogue; clear",
        n_o: dispersion::n_bk7,
        n_e: dispersion::n_bk7,
        alpha_o_per_mm: [0.0; 3],
        alpha_e_per_mm: [0.0; 3],
        dispersion: Dispersion::Bk7,
    },
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_carry_the_tabulated_indices() {
        let mut m = MaterialDesc::default();
        ALL[2].apply(&mut m);
        assert_eq!((m.n_o, m.n_e), (1.65834, 1.48613));
        ALL[5].apply(&mut m);
        assert_eq!((m.n_o, m.n_e), (2.41726, 2.41726));
    }

    #[test]
    fn tourmaline_o_ray_is_absorbed_more_and_colours_match_the_documented_pairs() {
        for p in &ALL[..2] {
            for c in 0..3 {
                assert!(p.alpha_o_per_mm[c] > p.alpha_e_per_mm[c], "{}", p.name);
            }
        }
        // Green: both rays transmit green best; pink: red best.
        let t = |a: [f64; 3]| a.map(|x| (-5.0 * x).exp());
        let (go, ge) = (t(ALL[0].alpha_o_per_mm), t(ALL[0].alpha_e_per_mm));
        assert!(go[1] > go[0] && go[1] > go[2] && ge[1] > ge[0] && ge[1] > ge[2]);
        assert!(
            ge[0] > ge[2],
            "the e-ray of green tourmaline is yellow-green"
        );
        let (po, pe) = (t(ALL[1].alpha_o_per_mm), t(ALL[1].alpha_e_per_mm));
        assert!(po[0] > po[1] && po[0] > po[2] && pe[0] > pe[1] && pe[0] > pe[2]);
    }
}
