use super::crystal::{FROM_INSIDE, FROM_OUTSIDE};
use super::*;
use crate::optics::polarization::jones_to_mueller;
use crate::optics::uniaxial::{IncidentWave, Medium, interface};
use proptest::prelude::*;

const L: [f64; 4] = [600.0, 550.0, 450.0, 450.0];

fn unit(v: DVec3) -> DVec3 {
    v.normalize()
}

/// Every distinct branch an event can take, found by sweeping the random number.
fn branches(f: impl Fn(f64) -> Option<Interaction>) -> Vec<Interaction> {
    let mut out: Vec<Interaction> = Vec::new();
    for i in 0..2000 {
        if let Some(it) = f((i as f64 + 0.5) / 2000.0)
            && !out
                .iter()
                .any(|o| o.dir.distance(it.dir) < 1e-12 && o.inside == it.inside)
        {
            out.push(it);
        }
    }
    out
}

#[test]
fn solver_jones_conjugated_matches_fresnel_mueller_including_tir_phase() {
    for (deg, n1, n2) in [
        (30.0f64, 1.0, 1.5),
        (60.0, 1.0, 2.417),
        (45.0, 1.5, 1.0),
        (70.0, 2.417, 1.0),
    ] {
        let t = deg.to_radians();
        let k = DVec3::new(t.sin(), 0.0, -t.cos());
        let r = interface(
            k,
            DVec3::Z,
            IncidentWave::Isotropic(n1),
            &Medium::Isotropic(n2),
        )
        .expect("solve");
        let m = jones_to_mueller(jones_from_solver([
            r.modes[0].flux_row,
            r.modes[1].flux_row,
        ]));
        let want = fresnel::mueller_reflection(t.cos(), n2 / n1);
        assert!(
            m.max_abs_diff(&want) < 1e-9,
            "{deg}° {n1}→{n2}: {m:?} vs {want:?}"
        );
    }
}

#[test]
fn isotropic_stone_branches_conserve_energy() {
    let stone = Material::isotropic(1.5, DVec3::ZERO);
    let d = unit(DVec3::new(0.4, 0.1, -1.0));
    let bs = branches(|u| stone.from_outside(&Models::FULL, d, DVec3::Z, u, None));
    assert_eq!(bs.len(), 2);
    let sum: f64 = bs.iter().map(|b| b.mueller.0[0][0]).sum();
    assert!((sum - 1.0).abs() < 1e-12, "{sum}");
    for b in &bs {
        assert!(
            (b.mueller.0[0][0] * b.weight - 1.0).abs() < 1e-12,
            "unpolarized weight must be 1"
        );
    }
}

/// The split entry (reflection always followed) against the chosen one: the reflection is the
/// chosen reflection's physical matrix with weight 1; the refracted branches are the chosen
/// refracted ones, each with its probability among them (their 1/weight sum to one); so the
/// two estimate the same sum over branches.
fn assert_split_matches_chosen(stone: &Material, d: DVec3, importance: Option<&Importance>) {
    let m = &Models::FULL;
    let chosen = branches(|u| stone.from_outside(m, d, DVec3::Z, u, importance));
    let split: Vec<[Option<Interaction>; 2]> = (0..2000)
        .map(|i| {
            stone.from_outside_split(m, d, DVec3::Z, (i as f64 + 0.5) / 2000.0, importance, false)
        })
        .collect();
    let reflected = chosen
        .iter()
        .find(|b| b.inside.is_none())
        .expect("a reflection");
    for [r, _] in &split {
        let r = r.as_ref().expect("the reflection is always there");
        assert_eq!(r.weight, 1.0);
        assert!(r.dir.distance(reflected.dir) < 1e-12);
        assert!(r.mueller.max_abs_diff(&reflected.mueller) < 1e-12);
    }
    let refracted = branches(|u| split[((u * 2000.0) as usize).min(1999)][1]);
    let want: Vec<_> = chosen.iter().filter(|b| b.inside.is_some()).collect();
    assert_eq!(refracted.len(), want.len());
    let total: f64 = refracted.iter().map(|b| 1.0 / b.weight).sum();
    assert!((total - 1.0).abs() < 1e-12, "{total}");
    for b in &refracted {
        let w = want
            .iter()
            .find(|w| w.dir.distance(b.dir) < 1e-12)
            .expect("the same refracted branch");
        assert!(b.mueller.max_abs_diff(&w.mueller) < 1e-12);
    }
}

#[test]
fn a_split_entry_follows_the_reflection_and_chooses_among_the_refractions() {
    let d = unit(DVec3::new(0.3, -0.2, -1.0));
    assert_split_matches_chosen(&Material::isotropic(1.5, DVec3::ZERO), d, None);
    let stone = calcite(DVec3::new(0.7, 0.2, 0.6));
    assert_split_matches_chosen(&stone, d, None);
    let importance = Importance {
        stokes: [1.0, 0.6, 0.3, 0.0],
        frame_x: unit(DVec3::new(1.0, 0.2, 0.3).cross(d)),
    };
    assert_split_matches_chosen(&stone, d, Some(&importance));
}

fn calcite(axis: DVec3) -> Material {
    Material {
        n_o: 1.65834,
        n_e: 1.48613,
        axis: unit(axis),
        ..Material::isotropic(1.0, DVec3::ZERO)
    }
}

#[test]
fn calcite_splits_into_three_branches_whose_physical_waves_reach_the_camera_ray() {
    let stone = calcite(DVec3::new(0.7, 0.2, 0.6));
    let d = unit(DVec3::new(0.3, -0.2, -1.0));
    let bs = branches(|u| stone.from_outside(&Models::FULL, d, DVec3::Z, u, None));
    assert_eq!(bs.len(), 3, "reflection, o and e");
    let modes: Vec<_> = bs.iter().map(|b| b.inside).collect();
    assert!(modes.iter().any(|m| matches!(
        m,
        Some(Inside::Mode {
            mode: CrystalMode::O,
            ..
        })
    )));
    assert!(modes.iter().any(|m| matches!(
        m,
        Some(Inside::Mode {
            mode: CrystalMode::E,
            ..
        })
    )));
    // Reciprocity: the physical coefficients into the camera wave sum to one (lossless).
    let sum: f64 = bs.iter().map(|b| b.mueller.0[0][0]).sum();
    assert!((sum - 1.0).abs() < 1e-9, "{sum}");
    // The o and e camera rays leave in different directions (double refraction).
    let inner: Vec<_> = bs.iter().filter(|b| b.inside.is_some()).collect();
    assert!(inner[0].dir.angle_between(inner[1].dir) > 1e-3);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]
    /// Kirchhoff's check of the time-reversal bookkeeping: with unpolarized radiance 1 arriving
    /// in every candidate wave (each crystal eigenwave then carries 1/2), the camera wave gets
    /// Σ M₀₀ = 1 in air and 1/2 in a crystal eigenwave, for any crystal, axis and ray.
    #[test]
    fn reciprocity_sums_to_one(
        no in 1.4f64..2.4, dn in -0.25f64..0.25,
        ax in -1.0f64..1.0, ay in -1.0f64..1.0, az in -1.0f64..1.0,
        dx in -0.9f64..0.9, dy in -0.9f64..0.9,
    ) {
        let axis = DVec3::new(ax, ay, az);
        prop_assume!(axis.length() > 0.1 && dn.abs() > 1e-3);
        prop_assume!(DVec3::new(dx, dy, -1.0).normalize().cross(axis.normalize()).length() > 0.05);
        let stone = Material { n_o: no, n_e: no + dn, axis: axis.normalize(), ..Material::isotropic(1.0, DVec3::ZERO) };
        let d = DVec3::new(dx, dy, -1.0).normalize();
        let bs = stone.all_outside(d, DVec3::Z);
        let sum: f64 = bs.iter().map(|b| b.mueller.0[0][0]).sum();
        prop_assert!((sum - 1.0).abs() < 1e-7, "outside: {} over {} branches", sum, bs.len());
        for b in bs.iter().filter(|b| b.inside.is_some()) {
            let Some(Inside::Mode { mode, k }) = b.inside else { panic!("crystal branch") };
            // Follow the camera ray to a facet tilted against it, and check again.
            let n_out = (b.dir + DVec3::new(0.2, -0.1, 0.0)).normalize();
            let inner = stone.all_inside(mode, k, n_out);
            let s: f64 = inner.iter().map(|x| x.mueller.0[0][0]).sum();
            prop_assert!((s - 0.5).abs() < 1e-7, "inside: {} over {} branches", s, inner.len());
            for x in &inner {
                for row in x.mueller.0 {
                    prop_assert!(row.iter().all(|v| v.is_finite()));
                }
            }
        }
    }
}

#[test]
fn dichroic_absorption_averages_transmittances_not_absorbances() {
    let stone = Material {
        n_o: 1.64,
        n_e: 1.62,
        axis: DVec3::X,
        alpha_o: glam::DVec4::splat(1.0),
        alpha_e: glam::DVec4::splat(0.1),
        dispersion: None,
        coherence: crate::materials::Coherence::Split,
    };
    let models = Models {
        crystal: CrystalModel::OrdinaryOnly,
        ..Models::FULL
    };
    // A ray across the axis (θ = 90°): e sees α_e.
    let a = stone.absorb(&models, Inside::Iso, DVec3::Y, 2.0, DVec3::Y, &L);
    let want = 0.5 * ((-2.0f64).exp() + (-0.2f64).exp());
    assert!((a.unpolarized().x - want).abs() < 1e-12);
    // Along the axis both waves are o-waves.
    let b = stone.absorb(&models, Inside::Iso, DVec3::X, 2.0, DVec3::X, &L);
    assert!((b.unpolarized().x - (-2.0f64).exp()).abs() < 1e-12);
    // At 60° from the axis, no walk-off (one direction for both waves):
    // α_e = n³(α_o cos²θ / n_o³ + α_e sin²θ / n_e³), 1/n² = cos²θ/n_o² + sin²θ/n_e²
    // (docs/physics.md §9), 2 % below α_o cos²θ + α_e sin²θ at this Δn.
    let d = DVec3::new(0.5, 3f64.sqrt() / 2.0, 0.0);
    let Absorption::Diattenuator { t_e, .. } = stone.absorb(&models, Inside::Iso, d, 1.0, d, &L)
    else {
        panic!("dichroic")
    };
    let n = 1.0 / (0.25 / 1.64f64.powi(2) + 0.75 / 1.62f64.powi(2)).sqrt();
    let alpha = n.powi(3) * (0.25 / 1.64f64.powi(3) + 0.1 * 0.75 / 1.62f64.powi(3));
    assert!((t_e.x - (-alpha).exp()).abs() < 1e-12);
    assert!((alpha / (0.25 + 0.1 * 0.75) - 0.981).abs() < 0.002);
    // Full model, e-mode with wave normal along the axis sees α_o.
    let e = stone.absorb(
        &Models::FULL,
        Inside::Mode {
            mode: CrystalMode::E,
            k: DVec3::X,
        },
        DVec3::X,
        1.0,
        DVec3::X,
        &L,
    );
    assert_eq!(e, Absorption::Scalar(glam::DVec4::splat((-1.0f64).exp())));
    let iso = Models {
        absorption: AbsorptionModel::Isotropic,
        ..Models::FULL
    };
    let Absorption::Scalar(t) = stone.absorb(&iso, Inside::Iso, DVec3::Y, 1.0, DVec3::Y, &L) else {
        panic!("scalar")
    };
    assert!((t.x - (-0.7f64).exp()).abs() < 1e-15);
}

#[test]
fn thin_quartz_plate_is_a_retarder_with_the_textbook_phase() {
    // 30 µm of quartz, axis in the plate, light along the normal: δ = 2π·d·Δn/λ.
    let stone = Material {
        n_o: 1.54421,
        n_e: 1.55331,
        axis: DVec3::X,
        coherence: crate::materials::Coherence::Retarder,
        ..Material::isotropic(1.0, DVec3::ZERO)
    };
    let lambda = [589.3; 4];
    let a = stone.absorb(
        &Models::FULL,
        Inside::Iso,
        DVec3::NEG_Z,
        0.03,
        DVec3::Z,
        &lambda,
    );
    let Absorption::Retarder { delta, t_o, .. } = a else {
        panic!("retarder expected: {a:?}")
    };
    let want = std::f64::consts::TAU * 30_000.0 * 0.0091 / 589.3;
    assert!((delta.x - want).abs() < 1e-9, "{} vs {want}", delta.x);
    assert_eq!(t_o, glam::DVec4::ONE);
    // Between crossed polarizers at 45°: T = sin²(2φ)·sin²(δ/2) = 0.98674 (docs/physics.md §4).
    use crate::optics::polarization::{Stokes, linear_polarizer};
    let m = linear_polarizer(3.0 * std::f64::consts::FRAC_PI_4)
        * a.mueller(0)
        * linear_polarizer(std::f64::consts::FRAC_PI_4);
    let out = m * Stokes::unpolarized(2.0);
    assert!((out.0[0] - 0.98674).abs() < 2e-5, "{}", out.0[0]);
}

/// Decided per segment, a wave whose segment retards by more than the coherence limit adds
/// o and e as intensities: between crossed polarizers at 45° it passes the phase average ½,
/// whatever the thickness; below the limit it is the retarder.
#[test]
fn a_segment_past_the_coherence_limit_adds_o_and_e_as_intensities() {
    use crate::optics::polarization::{Stokes, linear_polarizer};
    let stone = Material {
        n_o: 1.54421,
        n_e: 1.55331,
        axis: DVec3::X,
        coherence: crate::materials::Coherence::PerSegment {
            footprint_mm: 0.01,
            min_cos_axis: 0.0,
        },
        ..Material::isotropic(1.0, DVec3::ZERO)
    };
    let crossed = |a: &Absorption| {
        let m = linear_polarizer(3.0 * std::f64::consts::FRAC_PI_4)
            * a.mueller(0)
            * linear_polarizer(std::f64::consts::FRAC_PI_4);
        (m * Stokes::unpolarized(2.0)).0[0]
    };
    let lambda = [589.3; 4];
    for (mm, dephased) in [(0.03, false), (0.5, true), (5.0, true)] {
        let a = stone.absorb(
            &Models::FULL,
            Inside::Iso,
            DVec3::NEG_Z,
            mm,
            DVec3::Z,
            &lambda,
        );
        assert_eq!(
            matches!(a, Absorption::Dephased { .. }),
            dephased,
            "{mm} mm: {a:?}"
        );
        if dephased {
            assert!((crossed(&a) - 0.5).abs() < 1e-12);
        }
    }
}

#[test]
fn importance_weighted_branch_choice_stays_unbiased() {
    let stone = calcite(DVec3::new(0.7, 0.2, 0.6));
    let d = unit(DVec3::new(0.3, -0.2, -1.0));
    // A camera side that prefers light polarized along some axis ⟂ the ray.
    let frame_x = unit(DVec3::X - d * DVec3::X.dot(d));
    let imp = Importance {
        stokes: [1.0, 0.8, -0.4, 0.1],
        frame_x,
    };
    let w = imp.stokes;
    // The exact sum over branches of w·M_b·e0 (any probabilities) …
    let exact: f64 = stone
        .all_outside(d, DVec3::Z)
        .iter()
        .map(|b| (0..4).map(|i| w[i] * b.mueller.0[i][0]).sum::<f64>())
        .sum();
    // … against the estimator's expectation over u with importance-based probabilities. The
    // frames of the branches differ from frame_x; for e0 input only the camera-side frame
    // matters, and all branches share out_frame, so compare in that frame.
    let n = 20_000;
    let mut est = 0.0;
    let mut probs = std::collections::HashMap::new();
    for k in 0..n {
        let u = (k as f64 + 0.5) / n as f64;
        let it = stone
            .from_outside(&Models::FULL, d, DVec3::Z, u, Some(&imp))
            .expect("event");
        est += it.weight * (0..4).map(|i| w[i] * it.mueller.0[i][0]).sum::<f64>() / n as f64;
        *probs
            .entry(format!(
                "{:?}",
                it.inside.map(|s| matches!(
                    s,
                    Inside::Mode {
                        mode: CrystalMode::O,
                        ..
                    }
                ))
            ))
            .or_insert(0.0) += 1.0 / n as f64;
    }
    assert!(
        (est - exact).abs() < 2e-3 * exact.abs().max(1e-3),
        "{est} vs {exact}"
    );
    // Every branch keeps a probability, and the importance moved them off the unpolarized ones.
    assert_eq!(probs.len(), 3, "{probs:?}");
    let unpolarized_o = stone
        .all_outside(d, DVec3::Z)
        .iter()
        .find(|b| {
            matches!(
                b.inside,
                Some(Inside::Mode {
                    mode: CrystalMode::O,
                    ..
                })
            )
        })
        .map(|b| 1.0 / b.weight)
        .expect("o branch");
    let o = probs["Some(true)"];
    assert!(
        (o - unpolarized_o).abs() > 0.01,
        "o: {o} vs unpolarized {unpolarized_o}"
    );
}

fn same_frame(a: Frame, b: Frame) -> bool {
    match (a, b) {
        (Frame::Mode, Frame::Mode) => true,
        // x and −x give the same Stokes basis (a rotation by π): at exactly normal incidence
        // the solver's fallback s does not flip with the incident direction.
        (Frame::Basis(x), Frame::Basis(y)) => x.distance(y) < 1e-9 || x.distance(-y) < 1e-9,
        _ => false,
    }
}

fn same_interaction(a: &Interaction, b: &Interaction) -> Result<(), String> {
    let scale = b.mueller.0[0][0].abs().max(1e-3);
    let diff = a.mueller.max_abs_diff(&b.mueller) / scale;
    if diff > 1e-9
        || a.dir.distance(b.dir) > 1e-12
        || a.inside != b.inside
        || a.weight != b.weight
        || !same_frame(a.in_frame, b.in_frame)
        || !same_frame(a.out_frame, b.out_frame)
    {
        return Err(format!("relative Mueller diff {diff:e}\n{a:?}\n{b:?}"));
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(600))]
    /// The branches read off the time-reversed solution by reciprocity equal the ones from an
    /// explicit solve of the physical problem (Mueller matrices, frames, directions), for
    /// positive and negative crystals, any axis, from outside and from inside, with and
    /// without total internal reflection of one mode.
    #[test]
    fn reciprocal_branches_match_explicit_solves(
        no in 1.4f64..2.4, dn in -0.25f64..0.25,
        ax in -1.0f64..1.0, ay in -1.0f64..1.0, az in -1.0f64..1.0,
        dx in -0.95f64..0.95, dy in -0.95f64..0.95,
        tx in -0.6f64..0.6, ty in -0.6f64..0.6,
    ) {
        let axis = DVec3::new(ax, ay, az);
        prop_assume!(axis.length() > 0.1 && dn.abs() > 1e-3);
        let stone = Material { n_o: no, n_e: no + dn, axis: axis.normalize(), ..Material::isotropic(1.0, DVec3::ZERO) };
        let d = DVec3::new(dx, dy, -1.0).normalize();
        let Some((rev, probs)) = stone.reversed_outside(d, DVec3::Z, None) else { return Ok(()) };
        for b in (0..3).filter(|&b| probs[b] > 0.0) {
            let fast = stone.outside_branch(&rev, FROM_OUTSIDE[b], 0.5).expect("fast");
            let Some(slow) = stone.outside_branch_solved(&rev, DVec3::Z, FROM_OUTSIDE[b], 0.5) else { continue };
            same_interaction(&fast, &slow).map_err(|e| TestCaseError::fail(format!("outside b={b}: {e}")))?;
            let Some(Inside::Mode { mode, k }) = fast.inside else { continue };
            let n_out = (fast.dir + DVec3::new(tx, ty, 0.0)).normalize();
            let Some((rin, pin)) = stone.reversed_inside(mode, k, n_out) else { continue };
            for bi in (0..3).filter(|&bi| pin[bi] > 0.0) {
                let fast = stone.inside_branch(&rin, FROM_INSIDE[bi], 0.5).expect("fast");
                let Some(slow) = stone.inside_branch_solved(&rin, mode, n_out, FROM_INSIDE[bi], 0.5) else { continue };
                same_interaction(&fast, &slow).map_err(|e| TestCaseError::fail(format!("inside b={bi}: {e}")))?;
            }
        }
    }
}
