//! Formula tests for `uniaxial`. Numbers are from gemscope docs/physics.md §3 unless noted.

use super::*;
use proptest::prelude::*;
use std::f64::consts::{FRAC_1_SQRT_2, PI};

use super::complex::{CVec3, ccross, cdot_r, cnorm, cre, csub, cv, normal_flux};
use super::interface::{Solver, interface_solved, mode_pair, roots};
use glam::DVec3;
use num_complex::Complex64;

const CAL_O: f64 = 1.65834;
const CAL_E: f64 = 1.48613;

fn rad(d: f64) -> f64 {
    d.to_radians()
}

fn c64(re: f64, im: f64) -> Complex64 {
    Complex64::new(re, im)
}

fn calcite(axis: DVec3) -> Uniaxial {
    Uniaxial::new(CAL_O, CAL_E, axis)
}

/// Signed angle of `v` from +z towards +x, degrees (the docs/physics.md §3 table convention).
fn angle_xz(v: DVec3) -> f64 {
    v.x.atan2(v.z).to_degrees()
}

fn total(r: &InterfaceResult, j: [Complex64; 2]) -> f64 {
    r.flux_fractions(j).iter().sum()
}

const S_IN: [Complex64; 2] = [Complex64::ONE, Complex64::ZERO];
const P_IN: [Complex64; 2] = [Complex64::ZERO, Complex64::ONE];

/// Isotropic Fresnel amplitudes (Born & Wolf §1.5.2, eqs. for r⊥, r∥, t⊥, t∥) for incidence from
/// n1 onto n2 at cos θᵢ; cos θₜ is complex beyond the critical angle with Im(n2 cos θₜ) ≥ 0
/// (transmitted wave decaying away from the interface). Returns (r_s, r_p, t_s, t_p, n2 cos θₜ).
fn fresnel(n1: f64, n2: f64, cos_i: f64) -> [Complex64; 5] {
    let sin2 = 1.0 - cos_i * cos_i;
    let q2 = Complex64::from(n2 * n2 - n1 * n1 * sin2).sqrt(); // n2 cos θt
    let ci = Complex64::from(cos_i);
    let n1c = n1 * ci;
    let rs = (n1c - q2) / (n1c + q2);
    let ts = 2.0 * n1c / (n1c + q2);
    // n2 cos θi − n1 cos θt with cos θt = q2/n2:
    let a = n2 * ci;
    let b = q2 * (n1 / n2);
    let rp = (a - b) / (a + b);
    let tp = 2.0 * n1c / (a + b);
    [rs, rp, ts, tp, q2]
}

/// The complex vector a·v.
fn field(v: DVec3, a: Complex64) -> CVec3 {
    [a * v.x, a * v.y, a * v.z]
}

fn cadd(a: CVec3, b: CVec3) -> CVec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// Hermitian inner product Σ aᵢ bᵢ*.
fn hdot(a: CVec3, b: CVec3) -> Complex64 {
    a[0] * b[0].conj() + a[1] * b[1].conj() + a[2] * b[2].conj()
}

fn assert_close(a: f64, b: f64, tol: f64, what: &str) {
    assert!((a - b).abs() <= tol, "{what}: {a} vs {b} (tol {tol})");
}

fn assert_cclose(a: Complex64, b: Complex64, tol: f64, what: &str) {
    assert!((a - b).norm() <= tol, "{what}: {a} vs {b} (tol {tol})");
}

// ----------------------------------------------------------------------------------- n(θ), S

#[test]
fn calcite_index_of_theta() {
    let x = calcite(DVec3::Z);
    assert_close(x.n_e_of_theta(1.0), CAL_O, 1e-15, "n(0)");
    assert_close(x.n_e_of_theta(-1.0), CAL_O, 1e-15, "n(180)");
    assert_close(x.n_e_of_theta(0.0), CAL_E, 1e-15, "n(90)");
    // 45°: 1/n² = (1/n_o² + 1/n_e²)/2.
    let n45 = (2.0 / (1.0 / (CAL_O * CAL_O) + 1.0 / (CAL_E * CAL_E))).sqrt();
    assert_close(x.n_e_of_theta(FRAC_1_SQRT_2), n45, 1e-14, "n(45)");
    assert_close(
        x.index(CrystalMode::E, DVec3::X * 3.0),
        CAL_E,
        1e-15,
        "index ⊥",
    );
    assert_close(x.index(CrystalMode::O, DVec3::X), CAL_O, 0.0, "o index");
}

#[test]
fn ray_direction_tan_relation_and_poynting() {
    let x = calcite(DVec3::Z);
    for i in 1..90 {
        let th = rad(i as f64);
        let k = DVec3::new(th.sin(), 0.0, th.cos());
        let s = x.e_ray_direction(k);
        let expect = (CAL_O / CAL_E).powi(2) * th.tan();
        assert!(
            ((s.x / s.z) / expect - 1.0).abs() < 1e-12,
            "tan θ_S at {i}°"
        );
        // Poynting vector of the e-wave from its field: E × (N × E).
        let e = x.e_polarization(k);
        let n_vec = k * x.n_e_of_theta(k.z);
        let p = e.cross(n_vec.cross(e));
        assert!((p.normalize() - s).length() < 1e-12, "Poynting at {i}°");
        assert!(e.dot(s).abs() < 1e-13);
        // |S| = n cos ρ for unit |E|.
        let rho = x.walk_off_angle(k.z);
        assert_close(p.length(), n_vec.length() * rho.cos(), 1e-13, "|S|");
        assert_close(s.angle_between(k), rho.abs(), 1e-12, "walk-off");
        assert!((x.e_wave_normal_from_ray(s) - k).length() < 1e-13);
    }
}

#[test]
fn calcite_rhomb_walk_off_and_separation() {
    let a = rad(44.62);
    let x = calcite(DVec3::new(a.sin(), 0.0, a.cos()));
    let k = DVec3::Z;
    let rho = x.e_ray_direction(k).angle_between(k);
    assert_close(rho.to_degrees(), 6.241, 0.002, "walk-off");
    assert_close(x.walk_off_angle(a.cos()), rho, 1e-12, "walk-off formula");
    assert_close(rho.tan(), 0.1094, 2e-4, "separation / t");
    assert_close(10.0 * rho.tan(), 1.094, 2e-3, "10 mm rhomb");
    // The same through the interface solver: e ray at −6.241° for normal incidence.
    let r = interface(
        k,
        DVec3::Z,
        IncidentWave::Isotropic(1.0),
        &Medium::Uniaxial(x),
    )
    .unwrap();
    let e = r.mode(ModeKind::TransmittedE).unwrap();
    assert_close(angle_xz(e.ray), -6.241, 0.002, "e ray via interface");
    assert!((r.mode(ModeKind::TransmittedO).unwrap().ray - k).length() < 1e-15);
}

#[test]
fn maximum_walk_off() {
    for &(no, ne) in &[(CAL_O, CAL_E), (1.54421, 1.55331), (2.6, 1.3)] {
        let x = Uniaxial::new(no, ne, DVec3::Z);
        let at = (ne / no).atan();
        assert_close(
            x.walk_off_angle(at.cos()).abs(),
            x.max_walk_off_angle(),
            1e-14,
            "at max",
        );
        let mut best = 0.0_f64;
        for i in 0..=100_000 {
            let th = 0.5 * PI * i as f64 / 100_000.0;
            best = best.max(x.walk_off_angle(th.cos()).abs());
        }
        assert!(best <= x.max_walk_off_angle() + 1e-15);
        assert_close(best, x.max_walk_off_angle(), 1e-9, "scan");
    }
    // Sign: positive for negative crystals, negative for positive ones.
    assert!(calcite(DVec3::Z).walk_off_angle(0.5) > 0.0);
    assert!(Uniaxial::new(1.54421, 1.55331, DVec3::Z).walk_off_angle(0.5) < 0.0);
}

// ------------------------------------------------------------------------ docs/physics.md §3 table

/// Convention: interface normal z (pointing into the crystal), plane of incidence x–z, the
/// incident wave travels towards +x, the optic axis is tilted +44.62° from the inward normal
/// towards +x, and all angles are atan2(x, z) measured from the inward normal.
#[test]
fn calcite_table_axis_44_62() {
    let a = rad(44.62);
    let x = calcite(DVec3::new(a.sin(), 0.0, a.cos()));
    let to = Medium::Uniaxial(x);
    let rows = [
        (0.0, 0.0, 0.0, 1.56631, -6.241),
        (30.0, 17.548, 17.990, 1.61894, 12.641),
        (60.0, 31.482, 31.696, 1.64826, 28.674),
    ];
    for (ti, o_ang, e_ang, e_n, e_ray) in rows {
        let t = rad(ti);
        let k = DVec3::new(t.sin(), 0.0, t.cos());
        // The caller's normal may face either way: pass the outward one here.
        let r = interface(k, -DVec3::Z, IncidentWave::Isotropic(1.0), &to).unwrap();
        assert!((r.normal - DVec3::Z).length() < 1e-15);
        let o = r.mode(ModeKind::TransmittedO).unwrap();
        let e = r.mode(ModeKind::TransmittedE).unwrap();
        assert!(o.propagating && e.propagating);
        assert_close(angle_xz(o.k), o_ang, 0.002, "o refraction");
        assert_close(angle_xz(o.ray), o_ang, 0.002, "o ray");
        assert_close(angle_xz(e.k), e_ang, 0.002, "e wave normal");
        assert_close(e.index(), e_n, 2e-5, "e index");
        assert_close(
            x.index(CrystalMode::E, e.k),
            e.index(),
            1e-13,
            "e index consistency",
        );
        assert_close(angle_xz(e.ray), e_ray, 0.002, "e ray");
        // The direction-only API agrees.
        let air = Medium::Isotropic(1.0);
        let pe = refract(&air, CrystalMode::O, k, DVec3::Z, &to, CrystalMode::E).unwrap();
        let po = refract(&air, CrystalMode::O, k, DVec3::Z, &to, CrystalMode::O).unwrap();
        assert!((pe.k - e.k).length() < 1e-14 && (pe.ray - e.ray).length() < 1e-14);
        assert!((po.k - o.k).length() < 1e-14);
        assert_close(pe.index, e.index(), 1e-14, "refract index");
    }
}

// ------------------------------------------------------------------ axis normal to the surface

fn axis_normal_r(x: Uniaxial, theta_deg: f64) -> InterfaceResult {
    let t = rad(theta_deg);
    let k = DVec3::new(t.sin(), 0.0, t.cos());
    interface(
        k,
        DVec3::Z,
        IncidentWave::Isotropic(1.0),
        &Medium::Uniaxial(x),
    )
    .unwrap()
}

#[test]
fn axis_normal_no_coupling_and_closed_forms() {
    for axis in [DVec3::Z, -DVec3::Z] {
        let x = calcite(axis);
        for i in 0..=89 {
            let th = i as f64;
            let r = axis_normal_r(x, th);
            let [rs_, rp_, ro, re] = r.modes;
            let tiny = 1e-13;
            assert!(rs_.amplitude[1].norm() < tiny && rp_.amplitude[0].norm() < tiny);
            assert!(ro.amplitude[1].norm() < tiny && re.amplitude[0].norm() < tiny);
            assert_close(ro.index(), CAL_O, 1e-14, "s sees n_o");
            let (s, c) = rad(th).sin_cos();
            let ro_ = (CAL_O * CAL_O - s * s).sqrt();
            let rs = (c - ro_) / (c + ro_);
            let w = (CAL_E * CAL_E - s * s).sqrt();
            let rp = (CAL_O * CAL_E * c - w) / (CAL_O * CAL_E * c + w);
            assert_cclose(rs_.amplitude[0], rs.into(), 1e-13, "r_s");
            assert_cclose(rp_.amplitude[1], rp.into(), 1e-13, "r_p closed form");
        }
    }
}

#[test]
fn axis_normal_rs_rp_table() {
    let x = calcite(DVec3::Z);
    // docs/physics.md prints 5 decimals. Rp(45°) computes to 0.0203949 (rounds to 0.02039, printed
    // 0.02040 after double rounding), hence half a unit of the last digit plus 1e-6.
    let tol = 6e-6;
    for (th, rs, rp) in [
        (0.0, 0.06133, 0.06133),
        (30.0, 0.08540, 0.04324),
        (45.0, 0.12906, 0.02040),
        (60.0, 0.22810, 0.00010),
    ] {
        let r = axis_normal_r(x, th);
        assert_close(r.modes[0].flux_fraction(S_IN), rs, tol, "Rs");
        assert_close(r.modes[1].flux_fraction(P_IN), rp, tol, "Rp");
    }
}

#[test]
fn axis_normal_brewster() {
    let (o2, e2) = (CAL_O * CAL_O, CAL_E * CAL_E);
    let closed = (e2 * (o2 - 1.0) / (o2 * e2 - 1.0))
        .sqrt()
        .asin()
        .to_degrees();
    assert_close(closed, 60.79, 0.005, "closed-form Brewster");
    assert_close(CAL_O.atan().to_degrees(), 58.91, 0.005, "isotropic model");
    let x = calcite(DVec3::Z);
    let rp = |th: f64| axis_normal_r(x, th).modes[1].flux_fraction(P_IN);
    // Golden-section search for the minimum of Rp.
    let (mut a, mut b) = (50.0, 70.0);
    let g = (5.0_f64.sqrt() - 1.0) / 2.0;
    for _ in 0..200 {
        let c = b - g * (b - a);
        let d = a + g * (b - a);
        if rp(c) < rp(d) { b = d } else { a = c }
    }
    let th = 0.5 * (a + b);
    assert_close(th, closed, 1e-5, "numerical Brewster");
    assert!(rp(closed) < 1e-20, "Rp at Brewster = {}", rp(closed));
    assert!(axis_normal_r(x, closed).modes[0].flux_fraction(S_IN) > 0.1);
}

// ------------------------------------------------------------------------ energy conservation

fn unit() -> impl Strategy<Value = DVec3> {
    (-1.0f64..1.0, 0.0f64..(2.0 * PI)).prop_map(|(u, phi)| {
        let r = (1.0 - u * u).sqrt();
        DVec3::new(r * phi.cos(), r * phi.sin(), u)
    })
}

fn jones() -> impl Strategy<Value = [Complex64; 2]> {
    (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0)
        .prop_map(|(a, b, c, d)| [c64(a, b), c64(c, d)])
        .prop_filter("non-zero", |j| j[0].norm() + j[1].norm() > 1e-3)
}

fn mode() -> impl Strategy<Value = CrystalMode> {
    prop_oneof![Just(CrystalMode::O), Just(CrystalMode::E)]
}

/// Stokes vector with degree of polarisation ≤ 1.
fn stokes() -> impl Strategy<Value = [f64; 4]> {
    (unit(), 0.0f64..1.0).prop_map(|(v, p)| [1.0, p * v.x, p * v.y, p * v.z])
}

/// Common checks: fractions non-negative, sums 1 for s, p, a complex superposition and a
/// partially polarised Stokes vector; cross-check Jones vs Stokes forms.
fn check_energy(r: &InterfaceResult, j: [Complex64; 2], st: [f64; 4]) -> Result<(), TestCaseError> {
    let tol = 1e-9;
    let cols: &[[Complex64; 2]] = if r.columns == 2 {
        &[S_IN, P_IN]
    } else {
        &[S_IN]
    };
    for &c in cols {
        let f = r.flux_fractions(c);
        prop_assert!(f.iter().all(|&v| v >= 0.0));
        prop_assert!((f.iter().sum::<f64>() - 1.0).abs() < tol, "sum {:?}", f);
    }
    if r.columns == 2 {
        prop_assert!(
            (total(r, j) - 1.0).abs() < tol,
            "superposition {}",
            total(r, j)
        );
        let fs: f64 = r.flux_fractions_stokes(st).iter().sum();
        prop_assert!((fs - 1.0).abs() < tol, "stokes {}", fs);
        // Stokes of the Jones vector gives the same per-mode fractions.
        let (a, b) = (j[0], j[1]);
        let sj = [
            a.norm_sqr() + b.norm_sqr(),
            a.norm_sqr() - b.norm_sqr(),
            2.0 * (a.conj() * b).re,
            2.0 * (a.conj() * b).im,
        ];
        for m in &r.modes {
            prop_assert!((m.flux_fraction(j) - m.flux_fraction_stokes(sj)).abs() < 1e-12);
        }
    }
    Ok(())
}

fn cfg() -> ProptestConfig {
    ProptestConfig {
        cases: 10_000,
        max_global_rejects: 100_000,
        ..ProptestConfig::default()
    }
}

/// Amplitudes of the structured and the general solve agree to `tol` (relative to 1 + |z|).
fn same_solution(a: &InterfaceResult, b: &InterfaceResult, tol: f64) -> Result<(), TestCaseError> {
    for (ma, mb) in a.modes.iter().zip(&b.modes) {
        prop_assert_eq!(ma.kind, mb.kind);
        prop_assert_eq!(ma.propagating, mb.propagating);
        for c in 0..2 {
            for (za, zb) in [
                (ma.amplitude[c], mb.amplitude[c]),
                (ma.flux_row[c], mb.flux_row[c]),
            ] {
                prop_assert!(
                    (za - zb).norm() <= tol * (1.0 + zb.norm()),
                    "{:?} column {}: {} vs {}",
                    ma.kind,
                    c,
                    za,
                    zb
                );
            }
        }
    }
    Ok(())
}

/// `check(fast, reference)` on both events of one geometry, isotropic (index `n_iso`) →
/// crystal and crystal (mode `m`) → isotropic, solved by [`Solver::Structured`] and by
/// `reference`. Near-singular systems may be rejected by one solve and not the other; they
/// occur only at grazing incidence.
fn both_sides(
    (k, normal, x, m, n_iso): (DVec3, DVec3, Uniaxial, CrystalMode, f64),
    reference: Solver,
    check: impl Fn(&InterfaceResult, &InterfaceResult) -> Result<(), TestCaseError>,
) -> Result<(), TestCaseError> {
    let (iso, crystal) = (Medium::Isotropic(n_iso), Medium::Uniaxial(x));
    let cases = [
        (IncidentWave::Isotropic(n_iso), crystal),
        (IncidentWave::Crystal(x, m), iso),
    ];
    for (incident, to) in cases {
        let fast = interface_solved(k, normal, incident, &to, Solver::Structured);
        match (fast, interface_solved(k, normal, incident, &to, reference)) {
            (Some(a), Some(b)) => check(&a, &b)?,
            (None, None) => {}
            (a, b) => {
                let grazing = x
                    .ray_direction(m, k)
                    .dot(normal)
                    .abs()
                    .min(k.dot(normal).abs());
                prop_assert!(grazing < 1e-6, "{:?} vs {:?}", a.is_some(), b.is_some());
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(cfg())]

    /// The closed-form elimination of the isotropic side gives the general elimination's
    /// answer, from either side, at any angle (total internal reflection and evanescent waves
    /// included), to rounding.
    #[test]
    fn structured_solve_equals_the_general_one(
        n_iso in 1.0f64..2.6, no in 1.3f64..2.6, ne in 1.3f64..2.6,
        axis in unit(), normal in unit(), k in unit(), m in mode(),
    ) {
        let x = Uniaxial::new(no, ne, axis);
        both_sides((k, normal, x, m, n_iso), Solver::General, |a, b| same_solution(a, b, 1e-10))?;
    }

    /// The real-arithmetic events (every wave propagating) and the total-internal-reflection
    /// shortcut give the complex solve's amplitudes, flux rows and outgoing directions, from
    /// either side; `tir` biases half the cases beyond the critical angle of the isotropic
    /// medium, which a uniform direction would reach less often.
    #[test]
    fn real_and_tir_events_equal_the_complex_solve(
        n_iso in 1.0f64..2.6, no in 1.3f64..2.6, ne in 1.3f64..2.6,
        axis in unit(), normal in unit(), k in unit(), m in mode(), tir in proptest::bool::ANY,
    ) {
        let x = Uniaxial::new(no, ne, axis);
        let n_iso = if tir { n_iso.min(no.min(ne)) * 0.6 } else { n_iso };
        both_sides((k, normal, x, m, n_iso), Solver::StructuredComplex, |a, b| {
            same_solution(a, b, 1e-12)?;
            prop_assert!((a.normal - b.normal).length() < 1e-15);
            prop_assert!((a.s - b.s).length() < 1e-15);
            for (ma, mb) in a.modes.iter().zip(&b.modes) {
                prop_assert!((ma.k - mb.k).length() < 1e-12, "{:?}", ma.kind);
                prop_assert!((ma.ray - mb.ray).length() < 1e-12, "{:?}", ma.kind);
                prop_assert!((ma.index() - mb.index()).abs() < 1e-12);
                prop_assert!((ma.e_field() - mb.e_field()).length() < 1e-12);
            }
            Ok(())
        })?;
    }

    #[test]
    fn energy_isotropic_to_crystal(
        n1 in 1.0f64..2.6, no in 1.3f64..2.6, ne in 1.3f64..2.6,
        axis in unit(), normal in unit(), k in unit(), j in jones(), st in stokes(),
    ) {
        prop_assume!(k.dot(normal).abs() > 0.02);
        let x = Uniaxial::new(no, ne, axis);
        let r = interface(k, normal, IncidentWave::Isotropic(n1), &Medium::Uniaxial(x));
        prop_assert!(r.is_some());
        check_energy(&r.unwrap(), j, st)?;
    }

    #[test]
    fn energy_crystal_to_isotropic(
        n2 in 1.0f64..2.6, no in 1.3f64..2.6, ne in 1.3f64..2.6,
        axis in unit(), normal in unit(), k in unit(), m in mode(),
    ) {
        let x = Uniaxial::new(no, ne, axis);
        prop_assume!(x.ray_direction(m, k).dot(normal).abs() > 0.02);
        let r = interface(k, normal, IncidentWave::Crystal(x, m), &Medium::Isotropic(n2));
        prop_assert!(r.is_some());
        let r = r.unwrap();
        check_energy(&r, S_IN, [1.0, 0.0, 0.0, 0.0])?;
        // Outgoing rays leave the interface on the correct sides.
        for md in r.modes.iter().filter(|m| m.propagating) {
            let side = if md.kind.is_reflected() { -1.0 } else { 1.0 };
            prop_assert!(md.ray.dot(r.normal) * side >= 0.0);
        }
    }

    #[test]
    fn energy_crystal_to_crystal(
        no in 1.3f64..2.6, ne in 1.3f64..2.6, no2 in 1.3f64..2.6, ne2 in 1.3f64..2.6,
        axis in unit(), axis2 in unit(), normal in unit(), k in unit(), m in mode(),
    ) {
        let x = Uniaxial::new(no, ne, axis);
        prop_assume!(x.ray_direction(m, k).dot(normal).abs() > 0.02);
        let to = Medium::Uniaxial(Uniaxial::new(no2, ne2, axis2));
        let r = interface(k, normal, IncidentWave::Crystal(x, m), &to);
        prop_assert!(r.is_some());
        check_energy(&r.unwrap(), S_IN, [1.0, 0.0, 0.0, 0.0])?;
    }

    /// Internal reflection with total internal reflection of both transmitted modes (crystal →
    /// air beyond the critical angle): all power goes into the reflected o and e waves.
    #[test]
    fn energy_total_internal_reflection(
        no in 1.3f64..2.6, ne in 1.3f64..2.6, axis in unit(), normal in unit(), k in unit(),
        m in mode(),
    ) {
        let x = Uniaxial::new(no, ne, axis);
        let n = x.index(m, k);
        let tang = (n * n * (1.0 - k.dot(normal).powi(2))).sqrt();
        prop_assume!(tang > 1.02 && x.ray_direction(m, k).dot(normal).abs() > 0.02);
        let r = interface(k, normal, IncidentWave::Crystal(x, m), &Medium::Isotropic(1.0));
        prop_assert!(r.is_some());
        let r = r.unwrap();
        check_energy(&r, S_IN, [1.0, 0.0, 0.0, 0.0])?;
        prop_assert!(r.transmitted().iter().all(|t| !t.propagating));
        let refl: f64 = r.reflected().iter().map(|m| m.flux_fraction(S_IN)).sum();
        prop_assert!((refl - 1.0).abs() < 1e-9);
    }

    /// With n_o = n_e the crystal is an isotropic medium of index n (any axis): amplitudes,
    /// reflected flux per polarisation and transmitted fields equal the Fresnel ones.
    #[test]
    fn isotropic_limit_from_outside(
        n1 in 1.0f64..2.6, n in 1.3f64..2.6, axis in unit(), normal in unit(), k in unit(),
    ) {
        let cos_i = k.dot(normal).abs();
        prop_assume!(cos_i > 0.02);
        let x = Uniaxial::new(n, n, axis);
        let r = interface(k, normal, IncidentWave::Isotropic(n1), &Medium::Uniaxial(x)).unwrap();
        let [rs, rp, ts, tp, q2] = fresnel(n1, n, cos_i);
        let tol = 1e-9;
        let [rsm, rpm, t0, t1] = r.modes;
        prop_assert!((rsm.amplitude[0] - rs).norm() < tol && rsm.amplitude[1].norm() < tol);
        prop_assert!((rpm.amplitude[1] - rp).norm() < tol && rpm.amplitude[0].norm() < tol);
        prop_assert!((rsm.flux_fraction(S_IN) - rs.norm_sqr()).abs() < tol);
        prop_assert!((rpm.flux_fraction(P_IN) - rp.norm_sqr()).abs() < tol);
        prop_assert!(rsm.flux_fraction(P_IN) < tol && rpm.flux_fraction(S_IN) < tol);
        let big_t = |t: Complex64| q2.re / (n1 * cos_i) * t.norm_sqr();
        let tr = |c: [Complex64; 2]| t0.flux_fraction(c) + t1.flux_fraction(c);
        prop_assert!((tr(S_IN) - big_t(ts)).abs() < tol);
        prop_assert!((tr(P_IN) - big_t(tp)).abs() < tol);
        // Transmitted field vectors: Σ a_m E_m = t_s s and t_p p_t, p_t = k_t × s (propagating
        // case; e_field is real and only indicative for evanescent waves).
        if !t0.propagating {
            return Ok(());
        }
        let kt = t0.k;
        let pt = kt.cross(r.s);
        for (col, t, e) in [(0, ts, r.s), (1, tp, pt)] {
            let f = cadd(field(t0.e_field(), t0.amplitude[col]), field(t1.e_field(), t1.amplitude[col]));
            let diff = csub(f, field(e, t));
            prop_assert!(cnorm(diff) < tol, "col {} diff {:?}", col, diff);
        }
        prop_assert!((t0.k - t1.k).length() < 1e-12);
    }

    /// n_o = n_e from the crystal side, including total internal reflection (complex r).
    #[test]
    fn isotropic_limit_from_inside(
        n in 1.3f64..2.6, n2 in 1.0f64..2.6, axis in unit(), normal in unit(), k in unit(),
        m in mode(),
    ) {
        let cos_i = k.dot(normal).abs();
        prop_assume!(cos_i > 0.02);
        let x = Uniaxial::new(n, n, axis);
        let r = interface(k, normal, IncidentWave::Crystal(x, m), &Medium::Isotropic(n2)).unwrap();
        let [rs, rp, ts, tp, _] = fresnel(n, n2, cos_i);
        let ein = r.incident_fields[0];
        let (a, b) = (ein.dot(r.s), ein.dot(k.cross(r.s)));
        prop_assert!((a * a + b * b - 1.0).abs() < 1e-12);
        let tol = 1e-9;
        // Reflected field: a r_s s + b r_p p_r, with p_r = k_r × s.
        let [r0, r1, t0, t1] = r.modes;
        let kr = r0.k;
        prop_assert!((r0.k - r1.k).length() < 1e-12);
        let pr = kr.cross(r.s);
        let f = cadd(field(r0.e_field(), r0.amplitude[0]), field(r1.e_field(), r1.amplitude[0]));
        let want = cadd(field(r.s, a * rs), field(pr, b * rp));
        prop_assert!(cnorm(csub(f, want)) < tol, "reflected field");
        let refl = r0.flux_fraction(S_IN) + r1.flux_fraction(S_IN);
        prop_assert!((refl - (a * a * rs.norm_sqr() + b * b * rp.norm_sqr())).abs() < tol);
        prop_assert!((t0.amplitude[0] - a * ts).norm() < tol);
        prop_assert!((t1.amplitude[0] - b * tp).norm() < tol);
    }

    /// Eigen-polarisations for one wave normal.
    #[test]
    fn eigenmode_orthogonality(no in 1.3f64..2.6, ne in 1.3f64..2.6, axis in unit(), k in unit()) {
        prop_assume!(k.cross(axis).length() > 1e-3);
        let x = Uniaxial::new(no, ne, axis);
        let (eo, ee) = (x.o_polarization(k), x.e_polarization(k));
        let (d_o, d_e) = (x.displacement(CrystalMode::O, k), x.displacement(CrystalMode::E, k));
        let se = x.e_ray_direction(k);
        let tol = 1e-13;
        prop_assert!(eo.dot(k).abs() < tol && d_o.dot(k).abs() < tol && d_e.dot(k).abs() < tol);
        prop_assert!(d_o.dot(d_e).abs() < tol && eo.dot(ee).abs() < tol);
        prop_assert!(ee.dot(se).abs() < tol, "E_e ⊥ S_e");
        prop_assert!(ee.dot(k.cross(axis)).abs() < tol && se.dot(k.cross(axis)).abs() < tol);
        prop_assert!(eo.cross(ee).dot(k) > 0.0, "(E_o, E_e, k) right-handed");
        // Both satisfy the wave equation (N·E)N − (N·N)E + εE = 0.
        for (mode, e) in [(CrystalMode::O, eo), (CrystalMode::E, ee)] {
            let nv = k * x.index(mode, k);
            let res = nv * nv.dot(e) - e * nv.length_squared() + x.permittivity(e);
            prop_assert!(res.length() < 1e-12, "{:?} residual {}", mode, res.length());
        }
        // The complex-vector form used by the solver agrees with the public one.
        let nv: CVec3 = cv(k * x.index(CrystalMode::E, k));
        let fe = cre(x.mode_field(CrystalMode::E, nv, DVec3::X, false));
        prop_assert!((fe - ee).length() < 1e-12);
    }

    /// Evanescent eigenwaves carry no normal flux (computed, not assumed).
    #[test]
    fn evanescent_modes_carry_no_flux(
        no in 1.3f64..2.6, ne in 1.3f64..2.6, axis in unit(), normal in unit(), tdir in unit(),
        extra in 0.01f64..2.0,
    ) {
        let t = tdir - tdir.dot(normal) * normal;
        prop_assume!(t.length() > 0.1);
        let t = t.normalize() * (no.max(ne) + extra);
        let x = Uniaxial::new(no, ne, axis);
        let s = t.cross(normal).normalize();
        let medium = Medium::Uniaxial(x);
        for md in mode_pair::<Complex64>(&medium, roots(&medium, t, normal), t, normal, s) {
            prop_assert!(!md.propagating);
            prop_assert!(flux_3d(md.n_vec, md.field, normal).abs() < 1e-12);
            prop_assert!(normal_flux(tangential(md.n_vec, md.field, s, normal)).abs() < 1e-12);
        }
    }

    /// The flux from the tangential components is the 3-D Poynting flux, for propagating
    /// eigenwaves of either medium on either side.
    #[test]
    fn tangential_flux_is_the_poynting_flux(
        no in 1.3f64..2.6, ne in 1.3f64..2.6, axis in unit(), normal in unit(), tdir in unit(),
        frac in 0.0f64..0.95, side in prop_oneof![Just(1.0), Just(-1.0)],
    ) {
        let t = tdir - tdir.dot(normal) * normal;
        prop_assume!(t.length() > 1e-3);
        let t = t.normalize() * no.min(ne) * frac;
        let s = t.cross(normal).normalize();
        let d = normal * side;
        let x = Uniaxial::new(no, ne, axis);
        for medium in [Medium::Uniaxial(x), Medium::Isotropic(no)] {
            for md in mode_pair::<Complex64>(&medium, roots(&medium, t, d), t, d, s) {
                prop_assert!(md.propagating);
                let f3 = flux_3d(md.n_vec, md.field, normal);
                let ft = normal_flux(tangential(md.n_vec, md.field, s, normal));
                prop_assert!((f3 - ft).abs() < 1e-12 * (1.0 + f3.abs()), "{} vs {}", f3, ft);
                prop_assert!(f3 * side > 0.0, "energy flows along d");
            }
        }
    }
}

/// Re(E × (N × E)*)·d, the Poynting flux in three dimensions: the reference for
/// [`normal_flux`].
fn flux_3d(n_vec: CVec3, e: CVec3, d: DVec3) -> f64 {
    let h = ccross(n_vec, e);
    let hc = [h[0].conj(), h[1].conj(), h[2].conj()];
    cdot_r(ccross(e, hc), d).re
}

/// `[E·s, E·e₂, H̃·s, H̃·e₂]` with e₂ = ν × s, as the boundary system's rows.
fn tangential(n_vec: CVec3, e: CVec3, s: DVec3, nu: DVec3) -> [Complex64; 4] {
    let e2 = nu.cross(s);
    let h = ccross(n_vec, e);
    [cdot_r(e, s), cdot_r(e, e2), cdot_r(h, s), cdot_r(h, e2)]
}

// ------------------------------------------------------------- polarisations at the interface

#[test]
fn rhomb_transmitted_modes_orthogonal_and_exit_parallel() {
    let a = rad(44.62);
    let x = calcite(DVec3::new(a.sin(), 0.0, a.cos()));
    let r = interface(
        DVec3::Z,
        DVec3::Z,
        IncidentWave::Isotropic(1.0),
        &Medium::Uniaxial(x),
    )
    .unwrap();
    let o = r.mode(ModeKind::TransmittedO).unwrap();
    let e = r.mode(ModeKind::TransmittedE).unwrap();
    let (d_o, d_e) = (x.permittivity(o.e_field()), x.permittivity(e.e_field()));
    assert!(d_o.dot(d_e).abs() < 1e-14 && o.e_field().dot(e.e_field()).abs() < 1e-14);
    assert!(d_o.dot(o.k).abs() < 1e-14 && d_e.dot(e.k).abs() < 1e-14);
    assert!(o.e_field().dot(o.k).abs() < 1e-14 && e.e_field().dot(e.ray).abs() < 1e-14);
    assert_close(
        o.e_field().dot(x.o_polarization(o.k)).abs(),
        1.0,
        1e-14,
        "E_o",
    );
    assert_close(
        e.e_field().dot(x.e_polarization(e.k)).abs(),
        1.0,
        1e-14,
        "E_e",
    );
    // Exit through the parallel back face: both beams leave along +z, orthogonally polarised.
    let mut exit = Vec::new();
    for m in [CrystalMode::O, CrystalMode::E] {
        let rr = interface(
            DVec3::Z,
            DVec3::Z,
            IncidentWave::Crystal(x, m),
            &Medium::Isotropic(1.0),
        )
        .unwrap();
        let [_, _, t0, t1] = rr.modes;
        assert!((t0.k - DVec3::Z).length() < 1e-15 && (t1.ray - DVec3::Z).length() < 1e-15);
        exit.push(cadd(
            field(t0.e_field(), t0.amplitude[0]),
            field(t1.e_field(), t1.amplitude[0]),
        ));
    }
    assert!(cnorm(exit[0]) > 0.5 && cnorm(exit[1]) > 0.5);
    assert!(
        hdot(exit[0], exit[1]).norm() < 1e-14,
        "exit beams orthogonally polarised"
    );
}

#[test]
fn interface_fields_are_eigenmodes_for_oblique_incidence() {
    let x = Uniaxial::new(CAL_O, CAL_E, DVec3::new(0.3, -0.5, 0.8));
    let k = DVec3::new(0.4, 0.2, 0.9).normalize();
    let r = interface(
        k,
        DVec3::Z,
        IncidentWave::Isotropic(1.2),
        &Medium::Uniaxial(x),
    )
    .unwrap();
    for md in r.transmitted() {
        let mode = md.kind.crystal_mode();
        let e = md.e_field();
        let nv = md.k * md.index();
        let res = nv * nv.dot(e) - e * nv.length_squared() + x.permittivity(e);
        assert!(res.length() < 1e-12);
        assert!(x.permittivity(e).dot(md.k).abs() < 1e-13, "D ⊥ k");
        assert!((md.ray - x.ray_direction(mode, md.k)).length() < 1e-15);
    }
    // o and e transmitted with different wave normals: D_o ⊥ D_e only holds for a common k
    // (or when c lies in the plane of incidence); here they differ slightly.
    let [_, _, o, e] = r.modes;
    assert!(
        x.permittivity(o.e_field())
            .normalize()
            .dot(x.permittivity(e.e_field()).normalize())
            .abs()
            < 0.05
    );
}

// ---------------------------------------------------------------- degenerate and edge cases

#[test]
fn near_axis_is_robust() {
    let base = rad(30.0);
    for &delta in &[
        0.0, 1e-13, 1e-10, 1e-8, 0.9e-7, 1e-7, 1.1e-7, 1e-6, 1e-4, 1e-2,
    ] {
        let c = DVec3::new((base + delta).sin(), 0.0, (base + delta).cos());
        for (no, ne) in [(CAL_O, CAL_E), (1.6, 1.6), (1.5, 2.2)] {
            let x = Uniaxial::new(no, ne, c);
            // Transmitted o (and e, since n(0) = n_o) wave normal along the axis at delta = 0.
            let n1 = 1.7_f64.max(no + 0.1);
            let sin_i = no * base.sin() / n1;
            let k = DVec3::new(sin_i, 0.0, (1.0 - sin_i * sin_i).sqrt());
            let r = interface(
                k,
                DVec3::Z,
                IncidentWave::Isotropic(n1),
                &Medium::Uniaxial(x),
            )
            .unwrap();
            for j in [S_IN, P_IN, [c64(0.3, 0.4), c64(-0.7, 0.2)]] {
                assert!(
                    (total(&r, j) - 1.0).abs() < 1e-9,
                    "δ={delta} sum {}",
                    total(&r, j)
                );
            }
            assert!(
                r.modes
                    .iter()
                    .all(|m| m.e_field().is_finite() && m.k.is_finite())
            );
            // From inside, wave normal exactly/nearly along the axis.
            let kin = DVec3::new(base.sin(), 0.0, base.cos());
            for m in [CrystalMode::O, CrystalMode::E] {
                let rr = interface(
                    kin,
                    DVec3::Z,
                    IncidentWave::Crystal(x, m),
                    &Medium::Isotropic(1.0),
                )
                .unwrap();
                assert!((total(&rr, S_IN) - 1.0).abs() < 1e-9, "inside δ={delta}");
                assert!(rr.incident_fields[0].is_finite());
            }
        }
    }
    // Normal incidence along the axis (T = 0 and k ∥ c), and n_o = n_e there.
    for x in [
        calcite(DVec3::Z),
        Uniaxial::new(1.5, 1.5, DVec3::Z),
        Uniaxial::new(1.5, 1.5, DVec3::X),
    ] {
        let r = interface(
            DVec3::Z,
            DVec3::Z,
            IncidentWave::Isotropic(1.0),
            &Medium::Uniaxial(x),
        )
        .unwrap();
        for j in [S_IN, P_IN] {
            assert!((total(&r, j) - 1.0).abs() < 1e-12);
        }
        let rr = interface(
            DVec3::Z,
            DVec3::Z,
            IncidentWave::Crystal(x, CrystalMode::E),
            &Medium::Isotropic(1.0),
        )
        .unwrap();
        assert!((total(&rr, S_IN) - 1.0).abs() < 1e-12);
    }
    // Invalid geometry returns None instead of NaN.
    let x = calcite(DVec3::Z);
    assert!(
        interface(
            DVec3::X,
            DVec3::Z,
            IncidentWave::Isotropic(1.0),
            &Medium::Uniaxial(x)
        )
        .is_none()
    );
    assert!(
        interface(
            DVec3::ZERO,
            DVec3::Z,
            IncidentWave::Isotropic(1.0),
            &Medium::Uniaxial(x)
        )
        .is_none()
    );
    assert!(
        interface(
            DVec3::Z,
            DVec3::ZERO,
            IncidentWave::Isotropic(1.0),
            &Medium::Uniaxial(x)
        )
        .is_none()
    );
}

/// A transmitted (or reflected) e-wave whose wave normal points back towards the interface
/// while its energy leaves it: the root must be chosen by S·n. Searched on a grid.
#[test]
fn backward_wave_normal_root_chosen_by_energy() {
    // Axis tilted against the tangential wave vector: for 1.644 < |T| < 2.055 both roots of the
    // e quadratic have q < 0.
    let x = Uniaxial::new(2.6, 1.3, DVec3::new(-rad(45.0).sin(), 0.0, rad(45.0).cos()));
    let to = Medium::Uniaxial(x);
    let mut found = 0;
    for i in 0..2000 {
        let sin_i = 0.5 + 0.5 * i as f64 / 2000.0;
        let k = DVec3::new(sin_i, 0.0, (1.0 - sin_i * sin_i).sqrt());
        let Some(r) = interface(k, DVec3::Z, IncidentWave::Isotropic(2.6), &to) else {
            continue;
        };
        let e = r.mode(ModeKind::TransmittedE).unwrap();
        if e.propagating && e.k.z < 0.0 {
            found += 1;
            assert!(e.ray.z > 0.0, "energy enters the crystal");
            for j in [S_IN, P_IN] {
                assert!((total(&r, j) - 1.0).abs() < 1e-9);
            }
            // The other root of the e quadratic (energy towards −z) also has k·z < 0: a rule
            // "pick the root with k·n > 0" would have had no valid choice at all.
            let t = DVec3::new(2.6 * sin_i, 0.0, 0.0);
            let other = outgoing_wave(&to, CrystalMode::E, t, -DVec3::Z).unwrap();
            assert!(other.k.z < 0.0 && other.ray.z < 0.0);
        }
    }
    assert!(found > 10, "no backward-normal e-wave found ({found})");
}

#[test]
fn internal_reflection_converts_modes() {
    // Calcite → air at 60° inside (beyond both critical angles), oblique axis.
    let x = calcite(DVec3::new(0.5, 0.6, 0.3));
    let k = DVec3::new(rad(60.0).sin(), 0.0, rad(60.0).cos());
    for m in [CrystalMode::O, CrystalMode::E] {
        let r = interface(
            k,
            DVec3::Z,
            IncidentWave::Crystal(x, m),
            &Medium::Isotropic(1.0),
        )
        .unwrap();
        let [ro, re, t0, t1] = r.modes;
        assert_eq!(
            (ro.kind, re.kind),
            (ModeKind::ReflectedO, ModeKind::ReflectedE)
        );
        assert!(!t0.propagating && !t1.propagating);
        let (fo, fe) = (ro.flux_fraction(S_IN), re.flux_fraction(S_IN));
        assert!(
            fo > 1e-4 && fe > 1e-4,
            "both reflected modes present: {fo} {fe}"
        );
        assert_close(fo + fe, 1.0, 1e-12, "TIR sum");
        assert!(ro.ray.z < 0.0 && re.ray.z < 0.0);
        // Directions from the direction-only API agree.
        let d = reflect(&Medium::Uniaxial(x), m, k, DVec3::Z, CrystalMode::E).unwrap();
        assert!((d.k - re.k).length() < 1e-14 && (d.ray - re.ray).length() < 1e-14);
    }
}

#[test]
fn isotropic_interface_tir_retardance() {
    // docs/physics.md §1: n = 1.5 at 45°, Δ = 36.870°; Fresnel rhomb n = 1.51 at 54.62°: 45°.
    for (n, th, want) in [(1.5, 45.0, 36.870), (1.51, 54.62, 45.0)] {
        let t = rad(th);
        let k = DVec3::new(t.sin(), 0.0, t.cos());
        let r = interface(
            k,
            DVec3::Z,
            IncidentWave::Isotropic(n),
            &Medium::Isotropic(1.0),
        )
        .unwrap();
        let (rs, rp) = (r.modes[0].amplitude[0], r.modes[1].amplitude[1]);
        assert_close(rs.norm(), 1.0, 1e-12, "|rs|");
        assert_close(rp.norm(), 1.0, 1e-12, "|rp|");
        // With p = k × s for every wave (r_s = r_p = 1 at the critical angle), the docs/physics.md
        // "s − p retardance" is Δ = arg(r_s) − arg(r_p) = arg(r_s/r_p), positive here.
        let delta = (rs / rp).arg().to_degrees();
        assert_close(delta, want, 0.01, "retardance");
    }
}

#[test]
fn isotropic_table_section1() {
    // docs/physics.md §1 table, n = 1.5 and diamond 2.417, air → glass through the general solver.
    let rows = [
        (0.0, 0.040000, 0.040000, 0.171969, 0.171969),
        (30.0, 0.057796, 0.025249, 0.215189, 0.131731),
        (45.0, 0.092013, 0.008466, 0.282453, 0.079780),
        (60.0, 0.176571, 0.001802, 0.406054, 0.016469),
        (75.0, 0.399356, 0.106765, 0.625371, 0.035629),
        (89.0, 0.939472, 0.868898, 0.968773, 0.830719),
    ];
    for (th, rs1, rp1, rs2, rp2) in rows {
        let t = rad(th);
        let k = DVec3::new(t.sin(), 0.0, t.cos());
        for (n, rs, rp) in [(1.5, rs1, rp1), (2.417, rs2, rp2)] {
            let r = interface(
                k,
                DVec3::Z,
                IncidentWave::Isotropic(1.0),
                &Medium::Isotropic(n),
            )
            .unwrap();
            assert_close(r.modes[0].flux_fraction(S_IN), rs, 6e-7, "Rs");
            assert_close(r.modes[1].flux_fraction(P_IN), rp, 6e-7, "Rp");
        }
    }
}
