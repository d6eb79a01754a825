//! Refractive-index models n(λ) and the built-in material presets.
//!
//! # Conventions
//!
//! * The public API takes the vacuum wavelength **in nm**; every formula is evaluated with
//!   `λ_µm = λ_nm / 1000`, the unit in which all coefficients below are published.
//! * Indices are relative to air for N-BK7 (Schott's convention) and to vacuum for the crystal fits
//!   as published; the difference (≈ 3·10⁻⁴) is below the accuracy of a renderer and is ignored.
//! * Forms (docs/physics.md §5; the leading `1` is part of both):
//!   - **F1** (Malitson's form): `n² = 1 + Σᵢ Bᵢ λ² / (λ² − Cᵢ²)`, `Cᵢ` in µm.
//!   - **F2** (Ghosh's form):   `n² = 1 + C₁ + Σᵢ Bᵢ λ² / (λ² − Cᵢ)`, `Cᵢ` in µm².
//!   - **Cauchy**, two terms:   `n = A + B / λ²`, `B` in µm².
//! * Gem "dispersion" is the B–G value `n(430.8 nm) − n(686.7 nm)` (Fraunhofer G and B lines, GIA
//!   usage); the reference index is `n_D = n(589.3 nm)`.
//!
//! # Sources of the presets (docs/physics.md §5 and §6)
//!
//! | preset | form | source |
//! |---|---|---|
//! | calcite o/e, quartz o/e | F2 | G. Ghosh, Opt. Commun. 163, 95 (1999) |
//! | sapphire o/e | F1 | I. H. Malitson, M. J. Dodge, JOSA 62, 1405 (1972) |
//! | diamond | F1 | F. Peter, Z. Phys. 15, 358 (1923) (data 226–644 nm: 686.7 nm is a slight extrapolation) |
//! | cubic zirconia | F1 | D. L. Wood, K. Nassau, Appl. Opt. 21, 2978 (1982) |
//! | N-BK7 | F2 (C₁ = 0) | Schott optical glass catalogue |
//! | tourmaline o/e | Cauchy | illustrative, see [`tourmaline_o`] |

/// Wavelength of the sodium D line used as the reference index n_D, in nm.
pub const LAMBDA_D_NM: f64 = 589.3;
/// Fraunhofer B line (gem dispersion, red end), in nm.
pub const LAMBDA_B_NM: f64 = 686.7;
/// Fraunhofer G line (gem dispersion, blue end), in nm.
pub const LAMBDA_G_NM: f64 = 430.8;

/// A refractive-index model. See the module doc for the exact forms and units.
#[derive(Clone, Debug, PartialEq)]
pub enum IndexModel {
    /// Wavelength-independent index.
    Constant(f64),
    /// `n² = 1 + Σ b[i] λ²/(λ² − c[i]²)`, λ and `c` in µm. `b` and `c` must have equal lengths.
    SellmeierF1 {
        /// Dimensionless oscillator strengths Bᵢ.
        b: Vec<f64>,
        /// Resonance wavelengths Cᵢ in µm (squared in the formula).
        c: Vec<f64>,
    },
    /// `n² = 1 + c1 + Σ B λ²/(λ² − C)` over `terms = [(B, C), …]`, λ in µm, `C` in µm².
    SellmeierF2 {
        /// Constant term C₁.
        c1: f64,
        /// `(Bᵢ, Cᵢ)` pairs, `Cᵢ` in µm².
        terms: Vec<(f64, f64)>,
    },
    /// `n = a + b/λ²`, λ in µm, `b` in µm².
    Cauchy {
        /// Constant term A.
        a: f64,
        /// Coefficient B in µm².
        b: f64,
    },
}

impl IndexModel {
    /// Refractive index at the vacuum wavelength `lambda_nm` (nm).
    ///
    /// Domain: `lambda_nm > 0` and finite, away from the resonances of the model (each fit is
    /// meant for the visible range it was made on). Edge cases: returns `NaN` for a non-positive
    /// or non-finite wavelength (except [`IndexModel::Constant`], which ignores λ), for
    /// `SellmeierF1` with `b` and `c` of different lengths, and where `n² ≤ 0` (inside an
    /// absorption band, where a real index is meaningless). Never panics.
    pub fn n(&self, lambda_nm: f64) -> f64 {
        if let IndexModel::Constant(n) = self {
            return *n;
        }
        if !(lambda_nm.is_finite() && lambda_nm > 0.0) {
            return f64::NAN;
        }
        let l = lambda_nm * 1e-3;
        let l2 = l * l;
        let n2 = match self {
            IndexModel::Constant(n) => return *n,
            IndexModel::SellmeierF1 { b, c } => {
                if b.len() != c.len() {
                    return f64::NAN;
                }
                1.0 + b
                    .iter()
                    .zip(c)
                    .map(|(bi, ci)| bi * l2 / (l2 - ci * ci))
                    .sum::<f64>()
            }
            IndexModel::SellmeierF2 { c1, terms } => {
                1.0 + c1
                    + terms
                        .iter()
                        .map(|(bi, ci)| bi * l2 / (l2 - ci))
                        .sum::<f64>()
            }
            IndexModel::Cauchy { a, b } => return a + b / l2,
        };
        if n2 > 0.0 { n2.sqrt() } else { f64::NAN }
    }

    /// Gem (B–G) dispersion `n(430.8 nm) − n(686.7 nm)`.
    pub fn dispersion_bg(&self) -> f64 {
        self.n(LAMBDA_G_NM) - self.n(LAMBDA_B_NM)
    }

    /// Two-term Cauchy model through `n(589.3 nm) = n_d` with B–G dispersion
    /// `n(430.8) − n(686.7) = dispersion_bg`:
    /// `b = dispersion_bg / (1/λ_G² − 1/λ_B²)`, `a = n_d − b/λ_D²` (λ in µm).
    ///
    /// Both conditions hold exactly (up to rounding) by construction. Domain: finite inputs;
    /// a negative dispersion gives anomalous (increasing with λ) dispersion. Non-finite inputs
    /// give a model that evaluates to `NaN`/`inf`.
    pub fn cauchy_from_nd_and_dispersion(n_d: f64, dispersion_bg: f64) -> IndexModel {
        let inv2 = |nm: f64| {
            let um = nm * 1e-3;
            1.0 / (um * um)
        };
        let b = dispersion_bg / (inv2(LAMBDA_G_NM) - inv2(LAMBDA_B_NM));
        let a = n_d - b * inv2(LAMBDA_D_NM);
        IndexModel::Cauchy { a, b }
    }
}

/// Birefringence `n_e(λ) − n_o(λ)` of a uniaxial crystal (negative for calcite, sapphire,
/// tourmaline; positive for quartz).
pub fn birefringence(o: &IndexModel, e: &IndexModel, lambda_nm: f64) -> f64 {
    e.n(lambda_nm) - o.n(lambda_nm)
}

/// Calcite, ordinary ray. Ghosh, Opt. Commun. 163, 95 (1999), form F2:
/// C₁ 0.73358749; (B 0.96464345, C 1.94325203e-2); (B 1.82831454, C 120). n_D = 1.65834.
pub fn calcite_o() -> IndexModel {
    IndexModel::SellmeierF2 {
        c1: 0.73358749,
        terms: vec![(0.96464345, 1.94325203e-2), (1.82831454, 120.0)],
    }
}

/// Calcite, extraordinary ray (principal index n_e). Ghosh 1999, form F2:
/// C₁ 0.35859695; (B 0.82427830, C 1.06689543e-2); (B 0.14429128, C 120). n_D = 1.48613.
pub fn calcite_e() -> IndexModel {
    IndexModel::SellmeierF2 {
        c1: 0.35859695,
        terms: vec![(0.82427830, 1.06689543e-2), (0.14429128, 120.0)],
    }
}

/// α-quartz, ordinary ray. Ghosh 1999, form F2:
/// C₁ 0.28604141; (B 1.07044083, C 1.00585997e-2); (B 1.10202242, C 100). n_D = 1.54421.
pub fn quartz_o() -> IndexModel {
    IndexModel::SellmeierF2 {
        c1: 0.28604141,
        terms: vec![(1.07044083, 1.00585997e-2), (1.10202242, 100.0)],
    }
}

/// α-quartz, extraordinary ray. Ghosh 1999, form F2:
/// C₁ 0.28851804; (B 1.09509924, C 1.02101864e-2); (B 1.15662475, C 100). n_D = 1.55331.
pub fn quartz_e() -> IndexModel {
    IndexModel::SellmeierF2 {
        c1: 0.28851804,
        terms: vec![(1.09509924, 1.02101864e-2), (1.15662475, 100.0)],
    }
}

/// Sapphire (Al₂O₃), ordinary ray. Malitson & Dodge, JOSA 62, 1405 (1972), form F1:
/// B 1.4313493, 0.65054713, 5.3414021; C 0.0726631, 0.1193242, 18.028251 µm. n_D = 1.76808.
pub fn sapphire_o() -> IndexModel {
    IndexModel::SellmeierF1 {
        b: vec![1.4313493, 0.65054713, 5.3414021],
        c: vec![0.0726631, 0.1193242, 18.028251],
    }
}

/// Sapphire, extraordinary ray. Malitson & Dodge 1972, form F1:
/// B 1.5039759, 0.55069141, 6.5927379; C 0.0740288, 0.1216529, 20.072248 µm. n_D = 1.76000.
pub fn sapphire_e() -> IndexModel {
    IndexModel::SellmeierF1 {
        b: vec![1.5039759, 0.55069141, 6.5927379],
        c: vec![0.0740288, 0.1216529, 20.072248],
    }
}

/// Diamond. F. Peter, Z. Phys. 15, 358 (1923), form F1: B 0.3306, 4.3356; C 0.1750, 0.1060 µm.
/// n_D = 2.41726, B–G dispersion 0.0444. Peter's data span 226–644 nm, so the red end of the
/// B–G interval (686.7 nm) is a short extrapolation.
pub fn diamond() -> IndexModel {
    IndexModel::SellmeierF1 {
        b: vec![0.3306, 4.3356],
        c: vec![0.1750, 0.1060],
    }
}

/// Cubic zirconia (yttria-stabilized ZrO₂). Wood & Nassau, Appl. Opt. 21, 2978 (1982), form F1:
/// B 1.347091, 2.117788, 9.452943; C 0.062543, 0.166739, 24.320570 µm.
/// n_D = 2.15846, B–G dispersion 0.0604.
pub fn cubic_zirconia() -> IndexModel {
    IndexModel::SellmeierF1 {
        b: vec![1.347091, 2.117788, 9.452943],
        c: vec![0.062543, 0.166739, 24.320570],
    }
}

/// Schott N-BK7 (index relative to air). Schott catalogue, form F2 with C₁ = 0:
/// (B 1.03961212, C 0.00600069867); (B 0.231792344, C 0.0200179144);
/// (B 1.01046945, C 103.560653). n_D = 1.51673.
pub fn n_bk7() -> IndexModel {
    IndexModel::SellmeierF2 {
        c1: 0.0,
        terms: vec![
            (1.03961212, 0.00600069867),
            (0.231792344, 0.0200179144),
            (1.01046945, 103.560653),
        ],
    }
}

/// Ordinary index n_o of tourmaline (elbaite) used by the built-in tourmaline presets.
pub const TOURMALINE_N_O: f64 = 1.640;
/// Extraordinary index n_e of tourmaline (elbaite) used by the built-in presets.
pub const TOURMALINE_N_E: f64 = 1.620;
/// B–G dispersion of tourmaline used by the built-in presets (both rays).
pub const TOURMALINE_DISPERSION_BG: f64 = 0.017;

/// Tourmaline (elbaite), ordinary ray: Cauchy fit to n_D = 1.640 and B–G dispersion 0.017.
///
/// **Illustrative, not measured as a curve.** No published Sellmeier fit for tourmaline is known
/// to us (docs/physics.md §6). The values are mid-range figures for elbaite from the GIA Gem Reference
/// Guide (n_o 1.635–1.650, n_e 1.615–1.632, birefringence ≈ 0.020, dispersion ≈ 0.017; also the
/// Handbook of Mineralogy); the same dispersion is assumed for both rays.
pub fn tourmaline_o() -> IndexModel {
    IndexModel::cauchy_from_nd_and_dispersion(TOURMALINE_N_O, TOURMALINE_DISPERSION_BG)
}

/// Tourmaline (elbaite), extraordinary ray: Cauchy fit to n_D = 1.620 and dispersion 0.017.
/// Illustrative values; see [`tourmaline_o`].
pub fn tourmaline_e() -> IndexModel {
    IndexModel::cauchy_from_nd_and_dispersion(TOURMALINE_N_E, TOURMALINE_DISPERSION_BG)
}

/// Name and source of every preset, in the order of the functions above (for UIs and reports).
pub const PRESET_SOURCES: &[(&str, &str)] = &[
    ("calcite o", "G. Ghosh, Opt. Commun. 163, 95 (1999)"),
    ("calcite e", "G. Ghosh, Opt. Commun. 163, 95 (1999)"),
    ("quartz o", "G. Ghosh, Opt. Commun. 163, 95 (1999)"),
    ("quartz e", "G. Ghosh, Opt. Commun. 163, 95 (1999)"),
    (
        "sapphire o",
        "I. H. Malitson, M. J. Dodge, JOSA 62, 1405 (1972)",
    ),
    (
        "sapphire e",
        "I. H. Malitson, M. J. Dodge, JOSA 62, 1405 (1972)",
    ),
    ("diamond", "F. Peter, Z. Phys. 15, 358 (1923)"),
    (
        "cubic zirconia",
        "D. L. Wood, K. Nassau, Appl. Opt. 21, 2978 (1982)",
    ),
    ("N-BK7", "Schott optical glass catalogue"),
    (
        "tourmaline o",
        "illustrative Cauchy fit to GIA Gem Reference Guide mid-range values (no published Sellmeier fit known)",
    ),
    (
        "tourmaline e",
        "illustrative Cauchy fit to GIA Gem Reference Guide mid-range values (no published Sellmeier fit known)",
    ),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_reproduce_n_d() {
        // docs/physics.md §5 lists n(589.3) to 5 decimals: match to the last digit (±5e-6).
        let cases: [(&str, IndexModel, f64); 11] = [
            ("calcite o", calcite_o(), 1.65834),
            ("calcite e", calcite_e(), 1.48613),
            ("quartz o", quartz_o(), 1.54421),
            ("quartz e", quartz_e(), 1.55331),
            ("sapphire o", sapphire_o(), 1.76808),
            ("sapphire e", sapphire_e(), 1.76000),
            ("diamond", diamond(), 2.41726),
            ("cubic zirconia", cubic_zirconia(), 2.15846),
            ("N-BK7", n_bk7(), 1.51673),
            ("tourmaline o", tourmaline_o(), 1.640),
            ("tourmaline e", tourmaline_e(), 1.620),
        ];
        for (name, m, nd) in &cases {
            let n = m.n(LAMBDA_D_NM);
            assert!((n - nd).abs() <= 5e-6, "{name}: {n} vs {nd}");
        }
        assert_eq!(cases.len(), PRESET_SOURCES.len());
        for ((name, _, _), (src_name, _)) in cases.iter().zip(PRESET_SOURCES) {
            assert_eq!(name, src_name);
        }
    }

    #[test]
    fn gem_dispersion() {
        let d = diamond().dispersion_bg();
        assert!((d - 0.0444).abs() < 5e-4, "diamond {d}");
        let d = cubic_zirconia().dispersion_bg();
        assert!((d - 0.0604).abs() < 5e-4, "CZ {d}");
        for m in [tourmaline_o(), tourmaline_e()] {
            assert!((m.dispersion_bg() - 0.017).abs() < 1e-12);
        }
        // Normal dispersion in the visible for every preset.
        for m in [
            calcite_o(),
            calcite_e(),
            quartz_o(),
            sapphire_e(),
            n_bk7(),
            diamond(),
        ] {
            assert!(m.n(400.0) > m.n(550.0) && m.n(550.0) > m.n(700.0));
        }
    }

    #[test]
    fn birefringence_at_589() {
        let cases = [
            ("calcite", calcite_o(), calcite_e(), -0.17221),
            ("quartz", quartz_o(), quartz_e(), 0.00910),
            ("sapphire", sapphire_o(), sapphire_e(), -0.00807),
        ];
        for (name, o, e, dn) in &cases {
            let b = birefringence(o, e, LAMBDA_D_NM);
            assert!((b - dn).abs() < 2e-5, "{name}: {b} vs {dn}");
        }
        let b = birefringence(&tourmaline_o(), &tourmaline_e(), LAMBDA_D_NM);
        assert!((b + 0.020).abs() < 1e-12);
    }

    #[test]
    fn cauchy_fit_round_trips() {
        for &(nd, disp) in &[(1.54, 0.013), (2.417, 0.044), (1.7, -0.005), (1.0, 0.0)] {
            let m = IndexModel::cauchy_from_nd_and_dispersion(nd, disp);
            assert!((m.n(LAMBDA_D_NM) - nd).abs() < 1e-13);
            assert!((m.dispersion_bg() - disp).abs() < 1e-13);
            // Refitting the fitted model gives the same coefficients.
            let again =
                IndexModel::cauchy_from_nd_and_dispersion(m.n(LAMBDA_D_NM), m.dispersion_bg());
            match (&m, &again) {
                (IndexModel::Cauchy { a, b }, IndexModel::Cauchy { a: a2, b: b2 }) => {
                    assert!((a - a2).abs() < 1e-12 && (b - b2).abs() < 1e-12);
                }
                _ => panic!("cauchy_from_nd_and_dispersion must return a Cauchy model"),
            }
        }
        // Explicit form n = A + B/λ², λ in µm.
        let m = IndexModel::Cauchy { a: 1.5, b: 0.004 };
        assert!((m.n(500.0) - (1.5 + 0.004 / 0.25)).abs() < 1e-15);
    }

    #[test]
    fn forms_are_evaluated_as_documented() {
        // F1 with C in µm (squared), F2 with C in µm²; both keep the leading 1.
        let f1 = IndexModel::SellmeierF1 {
            b: vec![1.0],
            c: vec![0.1],
        };
        let l2: f64 = 0.5 * 0.5;
        assert!((f1.n(500.0) - (1.0 + l2 / (l2 - 0.01)).sqrt()).abs() < 1e-15);
        let f2 = IndexModel::SellmeierF2 {
            c1: 0.2,
            terms: vec![(1.0, 0.1)],
        };
        assert!((f2.n(500.0) - (1.2 + l2 / (l2 - 0.1)).sqrt()).abs() < 1e-15);
        assert_eq!(IndexModel::Constant(1.33).n(123.0), 1.33);
        assert_eq!(IndexModel::Constant(1.33).dispersion_bg(), 0.0);
    }

    #[test]
    fn invalid_inputs_give_nan_not_panics() {
        assert!(diamond().n(0.0).is_nan());
        assert!(diamond().n(-500.0).is_nan());
        assert!(diamond().n(f64::NAN).is_nan());
        assert!(quartz_o().n(f64::INFINITY).is_nan());
        let bad = IndexModel::SellmeierF1 {
            b: vec![1.0, 2.0],
            c: vec![0.1],
        };
        assert!(bad.n(500.0).is_nan());
        // Inside the resonance of a single-term model n² < 0.
        let f1 = IndexModel::SellmeierF1 {
            b: vec![1.0],
            c: vec![0.5],
        };
        assert!(f1.n(450.0).is_nan());
    }
}
