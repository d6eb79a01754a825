//! Tests of `optics::polarization`: identities of the Stokes/Mueller/Jones calculus and the frame conventions.

/// The dense form of [`jones_to_mueller`], `A (J ⊗ J*) A⁻¹` with full 4×4 products.
fn jones_to_mueller_dense(j: Jones) -> Mueller {
    let one = Complex64::new(1.0, 0.0);
    let zero = Complex64::new(0.0, 0.0);
    let im = Complex64::new(0.0, 1.0);
    let a: [[Complex64; 4]; 4] = [
        [one, zero, zero, one],
        [one, zero, zero, -one],
        [zero, one, one, zero],
        [zero, im, -im, zero],
    ];
    // A⁻¹ = A† / 2.
    let mut a_inv = [[zero; 4]; 4];
    for (r, row) in a_inv.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = a[c][r].conj() * 0.5;
        }
    }
    let mut kron = [[zero; 4]; 4];
    for i in 0..2 {
        for jj in 0..2 {
            for k in 0..2 {
                for l in 0..2 {
                    kron[2 * i + jj][2 * k + l] = j[i][k] * j[jj][l].conj();
                }
            }
        }
    }
    let mul = |x: &[[Complex64; 4]; 4], y: &[[Complex64; 4]; 4]| {
        let mut out = [[zero; 4]; 4];
        for (r, row) in out.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                *v = (0..4).map(|k| x[r][k] * y[k][c]).sum();
            }
        }
        out
    };
    let m = mul(&mul(&a, &kron), &a_inv);
    let mut out = [[0.0; 4]; 4];
    for (r, row) in out.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = m[r][c].re;
        }
    }
    Mueller(out)
}

/// Uniform numbers in [−1, 1) from a xorshift64 stream.
fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

/// Whether two matrices are equal element by element (`==`: up to the sign of zeros).
fn same(a: &Mueller, b: &Mueller) -> bool {
    a.0.iter()
        .flatten()
        .zip(b.0.iter().flatten())
        .all(|(x, y)| x == y)
}

/// The sparse form, and the real form for real matrices, give the dense product's bits.
#[test]
fn sparse_jones_to_mueller_is_bit_identical_to_the_dense_product() {
    let mut f = uniform(0x2545_F491_4F6C_DD1D);
    for n in 0..20_000 {
        // Every other matrix real, which takes the real form.
        let j: Jones = std::array::from_fn(|_| {
            std::array::from_fn(|_| Complex64::new(f(), if n % 2 == 0 { f() } else { 0.0 }))
        });
        let (a, b) = (jones_to_mueller(j), jones_to_mueller_dense(j));
        assert!(same(&a, &b), "{a:?} {b:?}");
    }
}

/// The structured products equal the general one element by element (`==`: up to the
/// sign of zeros), for random matrices and random changes of frame.
#[test]
fn structured_products_equal_the_general_product() {
    let mut f = uniform(0x9E37_79B9_7F4A_7C15);
    for _ in 0..20_000 {
        let m = Mueller(std::array::from_fn(|_| std::array::from_fn(|_| f())));
        let rhs = Mueller(std::array::from_fn(|_| std::array::from_fn(|_| f())));
        let dir = DVec3::new(f(), f(), f());
        let (a, b) = (DVec3::new(f(), f(), f()), DVec3::new(f(), f(), f()));
        let (c, s) = stokes_basis_rotation(dir, a, b);
        let r = rotate_stokes_basis(dir, a, b);
        let mut rotated = m;
        rotated.rotate_columns(c, s);
        assert!(same(&rotated, &(m * r)), "{m:?} {r:?}");
        let mut depolarized = m;
        for row in &mut depolarized.0 {
            row[1..].fill(0.0);
        }
        assert!(same(
            &depolarized.first_column_times(&rhs),
            &(depolarized * rhs)
        ));
    }
    // The identity cases of the rotation are (1, 0).
    let x = DVec3::X;
    assert_eq!(stokes_basis_rotation(DVec3::ZERO, x, x), (1.0, 0.0));
    assert_eq!(stokes_basis_rotation(DVec3::Z, DVec3::Z, x), (1.0, 0.0));
}

use super::*;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

fn c(re: f64, im: f64) -> Complex64 {
    Complex64::new(re, im)
}

fn assert_stokes(a: Stokes, b: Stokes, tol: f64) {
    for i in 0..4 {
        assert!(
            (a.0[i] - b.0[i]).abs() <= tol,
            "component {i}: {:?} vs {:?}",
            a,
            b
        );
    }
}

fn test_dirs() -> Vec<DVec3> {
    let mut v = vec![
        DVec3::X,
        DVec3::Y,
        DVec3::Z,
        -DVec3::X,
        -DVec3::Y,
        -DVec3::Z,
        DVec3::new(0.0, 0.0, -1.0 + 1e-12).normalize(),
        DVec3::new(1e-9, -1e-9, -1.0).normalize(),
        DVec3::new(1.0, 2.0, 0.0).normalize(),
    ];
    for i in 0..40 {
        let t = i as f64 * 0.61;
        v.push(DVec3::new(t.sin() * 1.3, (2.1 * t).cos(), (0.7 * t).sin() - 0.2).normalize());
    }
    v
}

#[test]
fn frame_basis_is_orthonormal_right_handed_and_deterministic() {
    for d in test_dirs() {
        let x = frame_basis(d);
        let y = d.cross(x);
        assert!((x.length() - 1.0).abs() < 1e-12, "{d:?}");
        assert!(x.dot(d).abs() < 1e-12, "{d:?}");
        assert!((y.length() - 1.0).abs() < 1e-12);
        assert!((x.cross(y) - d).length() < 1e-12);
        assert_eq!(x, frame_basis(d));
        // Non-unit input gives the same frame.
        assert!((frame_basis(3.0 * d) - x).length() < 1e-12);
    }
    assert_eq!(frame_basis(DVec3::Z), DVec3::X);
    assert_eq!(frame_basis(DVec3::ZERO), DVec3::X);
}

#[test]
fn s3_positive_is_clockwise_seen_from_the_receiver() {
    // Right-circular per the module doc: Ex = 1, Ey = i.
    let e = [c(1.0, 0.0), c(0.0, 1.0)];
    let s = stokes_from_jones(e);
    assert_stokes(s, Stokes([2.0, 0.0, 0.0, 2.0]), 1e-15);
    // Real field E(t) = Re(E·exp(iωt)) at ωt = 0 and a small positive ωt, in the (x, y) frame
    // with k pointing at the observer. Counter-clockwise for that observer means
    // (E(0) × E(t))·k > 0; right-circular must give a negative value.
    let real_field = |wt: f64| {
        let ph = Complex64::from_polar(1.0, wt);
        DVec3::new((e[0] * ph).re, (e[1] * ph).re, 0.0)
    };
    let turn = real_field(0.0).cross(real_field(0.1)).z;
    assert!(turn < -0.09, "turn {turn}");
    // And Stokes::circular(…, true) agrees.
    assert_stokes(Stokes::circular(2.0, true), s, 0.0);
}

#[test]
fn stokes_of_linear_jones_vectors() {
    for k in 0..12 {
        let a = k as f64 * 0.3 - 1.0;
        let e = [c(a.cos(), 0.0), c(a.sin(), 0.0)];
        let s = stokes_from_jones(e);
        assert_stokes(s, Stokes::linear(1.0, a), 1e-14);
        let psi = s.angle_of_polarization();
        // angle modulo π
        let d = (psi - a).rem_euclid(PI);
        assert!(d < 1e-12 || (PI - d) < 1e-12, "{psi} vs {a}");
        assert!((s.degree_of_polarization() - 1.0).abs() < 1e-14);
    }
}

#[test]
fn malus_law() {
    let input = Stokes::linear(1.0, 0.0);
    for k in 0..=36 {
        let th = k as f64 * PI / 36.0;
        let out = linear_polarizer(th) * input;
        let expected = th.cos().powi(2);
        assert!((out.0[0] - expected).abs() < 1e-14, "{th}: {}", out.0[0]);
        // Output is polarized along the polarizer axis.
        if expected > 1e-6 {
            assert_stokes(out, Stokes::linear(expected, th), 1e-14);
        }
    }
    // Unpolarized light through two polarizers: ½ cos²θ.
    let th = 0.7;
    let out = linear_polarizer(th) * linear_polarizer(0.0) * Stokes::unpolarized(1.0);
    assert!((out.0[0] - 0.5 * th.cos().powi(2)).abs() < 1e-15);
}

#[test]
fn polarizer_and_retarder_match_their_jones_matrices() {
    for i in 0..25 {
        let th = -1.7 + i as f64 * 0.29;
        let m = jones_to_mueller(jones_linear_polarizer(th));
        assert!(
            m.max_abs_diff(&linear_polarizer(th)) < 1e-12,
            "polarizer {th}"
        );
        for k in 0..9 {
            let delta = -2.0 + k as f64 * 0.77;
            let m = jones_to_mueller(jones_linear_retarder(th, delta));
            let r = linear_retarder(th, delta);
            assert!(m.max_abs_diff(&r) < 1e-12, "retarder {th} {delta}");
            // And the closed form equals rotator(−θ)·R0·rotator(θ).
            let composed = rotator(-th) * linear_retarder(0.0, delta) * rotator(th);
            assert!(composed.max_abs_diff(&r) < 1e-12);
        }
    }
    // Rotator, diattenuator.
    for i in 0..10 {
        let th = i as f64 * 0.4 - 2.0;
        assert!(jones_to_mueller(jones_rotator(th)).max_abs_diff(&rotator(th)) < 1e-12);
    }
    let (tx, ty) = (0.81, 0.09);
    let j = [[c(0.9, 0.0), c(0.0, 0.0)], [c(0.0, 0.0), c(0.3, 0.0)]];
    assert!(jones_to_mueller(j).max_abs_diff(&diattenuator(tx, ty)) < 1e-12);
}

#[test]
fn jones_to_mueller_agrees_with_stokes_of_jones_vectors() {
    // M·S(e) == S(J·e) for a general complex J.
    let j = [[c(0.3, -0.2), c(0.5, 0.7)], [c(-0.4, 0.1), c(0.9, 0.25)]];
    let m = jones_to_mueller(j);
    for k in 0..10 {
        let t = k as f64 * 0.7;
        let e = [c(t.cos(), 0.3 * t.sin()), c(0.2 * t, -(1.3 * t).cos())];
        let lhs = m * stokes_from_jones(e);
        let rhs = stokes_from_jones(jones_apply(j, e));
        assert_stokes(lhs, rhs, 1e-12);
    }
    // Homomorphism: M(J1 J2) = M(J1) M(J2).
    let j2 = jones_linear_retarder(0.3, 1.1);
    let lhs = jones_to_mueller(jones_mul(j, j2));
    let rhs = jones_to_mueller(j) * jones_to_mueller(j2);
    assert!(lhs.max_abs_diff(&rhs) < 1e-12);
}

#[test]
fn frame_rotation_keeps_s0_and_turns_s1_s2_by_two_psi() {
    let s = Stokes([1.0, 0.3, -0.5, 0.4]);
    for k in 0..20 {
        let psi = -2.0 + 0.23 * k as f64;
        let out = rotator(psi) * s;
        assert_eq!(out.0[0], s.0[0]);
        assert!((out.0[3] - s.0[3]).abs() < 1e-15);
        // (S1 + i S2) is multiplied by exp(−2iψ).
        let before = c(s.0[1], s.0[2]);
        let after = c(out.0[1], out.0[2]);
        let expected = before * Complex64::from_polar(1.0, -2.0 * psi);
        assert!((after - expected).norm() < 1e-14);
        // The angle of polarization decreases by ψ (mod π).
        let d = (s.angle_of_polarization() - psi - out.angle_of_polarization()).rem_euclid(PI);
        assert!(d < 1e-12 || PI - d < 1e-12);
        // Inverse.
        let back = rotator(-psi) * out;
        assert_stokes(back, s, 1e-14);
    }
}

#[test]
fn rotate_stokes_basis_follows_the_physical_field() {
    // A field linearly polarized along a fixed world vector e must be described correctly in
    // any frame: its angle from the frame's x axis is the angle of polarization.
    for d in test_dirs() {
        let x0 = frame_basis(d);
        let y0 = d.cross(x0);
        let e = (0.8 * x0 - 0.6 * y0).normalize();
        let s_a = Stokes::linear(1.0, e.dot(y0).atan2(e.dot(x0)));
        for k in 0..6 {
            let phi = 0.9 * k as f64 - 2.0;
            let xb = phi.cos() * x0 + phi.sin() * y0;
            let yb = d.cross(xb);
            let expected = Stokes::linear(1.0, e.dot(yb).atan2(e.dot(xb)));
            let got = rotate_stokes_basis(d, x0, xb) * s_a;
            assert_stokes(got, expected, 1e-12);
        }
    }
}

#[test]
fn rotate_stokes_basis_composes() {
    for (n, d) in test_dirs().into_iter().enumerate() {
        let x = frame_basis(d);
        let y = d.cross(x);
        let t = n as f64;
        let a = (t * 0.37).cos() * x + (t * 0.37).sin() * y;
        let b = 2.0 * ((t * 1.1 + 0.5).cos() * x + (t * 1.1 + 0.5).sin() * y);
        // c has a component along d: it must be ignored.
        let c = (t * 2.3 - 1.0).cos() * x + (t * 2.3 - 1.0).sin() * y + 0.3 * d;
        let ab = rotate_stokes_basis(d, a, b);
        let bc = rotate_stokes_basis(d, b, c);
        let ac = rotate_stokes_basis(d, a, c);
        assert!((bc * ab).max_abs_diff(&ac) < 1e-12, "{d:?}");
        assert!((rotate_stokes_basis(d, b, a) * ab).max_abs_diff(&Mueller::IDENTITY) < 1e-12);
        assert!(rotate_stokes_basis(d, a, a).max_abs_diff(&Mueller::IDENTITY) < 1e-15);
    }
    // Degenerate target parallel to dir: identity.
    assert_eq!(
        rotate_stokes_basis(DVec3::Z, DVec3::X, DVec3::Z),
        Mueller::IDENTITY
    );
}

#[test]
fn quarter_wave_plate_makes_circular_light() {
    let qwp = linear_retarder(FRAC_PI_4, FRAC_PI_2);
    let out = qwp * Stokes::linear(1.0, 0.0);
    assert!((out.0[3] / out.0[0] - 1.0).abs() < 1e-14, "{out:?}");
    // Fast axis at −45° gives the other hand.
    let out = linear_retarder(-FRAC_PI_4, FRAC_PI_2) * Stokes::linear(1.0, 0.0);
    assert!((out.0[3] / out.0[0] + 1.0).abs() < 1e-14);
    // Jones check of the same physics: fast axis at 45° leads.
    let e = jones_apply(
        jones_linear_retarder(FRAC_PI_4, FRAC_PI_2),
        [c(1.0, 0.0), c(0.0, 0.0)],
    );
    let s = stokes_from_jones(e);
    assert!((s.0[3] / s.0[0] - 1.0).abs() < 1e-14);
    // A half-wave plate at 22.5° turns horizontal into 45° linear.
    let out = linear_retarder(PI / 8.0, PI) * Stokes::linear(1.0, 0.0);
    assert_stokes(out, Stokes::linear(1.0, FRAC_PI_4), 1e-14);
}

#[test]
fn degree_of_polarization_of_combinations() {
    let u = Stokes::unpolarized(1.0);
    assert_eq!(u.degree_of_polarization(), 0.0);
    let p = linear_polarizer(0.4) * u;
    assert!((p.degree_of_polarization() - 1.0).abs() < 1e-14);
    assert!((p.0[0] - 0.5).abs() < 1e-15);
    assert_eq!((depolarizer() * p).degree_of_polarization(), 0.0);
    assert_eq!((depolarizer() * p).0[0], p.0[0]);
    // Diattenuator on unpolarized light: DoP = (tx − ty)/(tx + ty).
    let d = diattenuator(1.0, 0.25) * u;
    assert!((d.degree_of_polarization() - 0.6).abs() < 1e-15);
    assert!((d.0[0] - 0.625).abs() < 1e-15);
    // Incoherent sum of orthogonal states is unpolarized.
    let h = Stokes::linear(1.0, 0.0).0;
    let v = Stokes::linear(1.0, FRAC_PI_2).0;
    let sum = Stokes([h[0] + v[0], h[1] + v[1], h[2] + v[2], h[3] + v[3]]);
    assert!(sum.degree_of_polarization() < 1e-15);
    // Partial: 1 part circular + 3 parts unpolarized -> 0.25.
    let mix = Stokes([4.0, 0.0, 0.0, 1.0]);
    assert!((mix.degree_of_polarization() - 0.25).abs() < 1e-15);
    assert_eq!(mix.degree_of_linear_polarization(), 0.0);
    // Retarders keep DoP.
    let r = linear_retarder(0.3, 1.2) * Stokes([1.0, 0.2, 0.3, -0.1]);
    assert!(
        (r.degree_of_polarization() - Stokes([1.0, 0.2, 0.3, -0.1]).degree_of_polarization()).abs()
            < 1e-14
    );
    // No light: defined as 0.
    assert_eq!(Stokes([0.0, 0.0, 0.0, 0.0]).degree_of_polarization(), 0.0);
}

#[test]
fn crossed_polarizers_block_and_third_at_45_passes_an_eighth() {
    let u = Stokes::unpolarized(1.0);
    let crossed = linear_polarizer(FRAC_PI_2) * linear_polarizer(0.0) * u;
    assert!(crossed.0[0].abs() < 1e-16);
    let three =
        linear_polarizer(FRAC_PI_2) * linear_polarizer(FRAC_PI_4) * linear_polarizer(0.0) * u;
    assert!((three.0[0] - 0.125).abs() < 1e-15);
}

#[test]
fn mueller_identity_and_associativity() {
    let a = linear_retarder(0.2, 0.9);
    let b = linear_polarizer(1.1);
    let s = Stokes([1.0, -0.2, 0.4, 0.5]);
    assert_eq!(Mueller::identity() * s, s);
    assert_eq!(a * Mueller::IDENTITY, a);
    assert_stokes((a * b) * s, a * (b * s), 1e-15);
    assert_stokes(a.scaled(0.5) * s, Stokes((a * s).0.map(|v| 0.5 * v)), 1e-15);
}
