//! Tests of `accuracy::metrics`: CIEDE2000 against Sharma, Wu & Dalal, S-CIELAB, the noise estimates.

use super::*;

/// Table 1 of Sharma, Wu & Dalal (2005), all 34 pairs: `[L₁, a₁, b₁, L₂, a₂, b₂, ΔE₀₀]`.
const SHARMA_TABLE_1: [[f64; 7]; 34] = [
    [50.0000, 2.6772, -79.7751, 50.0000, 0.0000, -82.7485, 2.0425],
    [50.0000, 3.1571, -77.2803, 50.0000, 0.0000, -82.7485, 2.8615],
    [50.0000, 2.8361, -74.0200, 50.0000, 0.0000, -82.7485, 3.4412],
    [
        50.0000, -1.3802, -84.2814, 50.0000, 0.0000, -82.7485, 1.0000,
    ],
    [
        50.0000, -1.1848, -84.8006, 50.0000, 0.0000, -82.7485, 1.0000,
    ],
    [
        50.0000, -0.9009, -85.5211, 50.0000, 0.0000, -82.7485, 1.0000,
    ],
    [50.0000, 0.0000, 0.0000, 50.0000, -1.0000, 2.0000, 2.3669],
    [50.0000, -1.0000, 2.0000, 50.0000, 0.0000, 0.0000, 2.3669],
    [50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0009, 7.1792],
    [50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0010, 7.1792],
    [50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0011, 7.2195],
    [50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0012, 7.2195],
    [50.0000, -0.0010, 2.4900, 50.0000, 0.0009, -2.4900, 4.8045],
    [50.0000, -0.0010, 2.4900, 50.0000, 0.0010, -2.4900, 4.8045],
    [50.0000, -0.0010, 2.4900, 50.0000, 0.0011, -2.4900, 4.7461],
    [50.0000, 2.5000, 0.0000, 50.0000, 0.0000, -2.5000, 4.3065],
    [50.0000, 2.5000, 0.0000, 73.0000, 25.0000, -18.0000, 27.1492],
    [50.0000, 2.5000, 0.0000, 61.0000, -5.0000, 29.0000, 22.8977],
    [50.0000, 2.5000, 0.0000, 56.0000, -27.0000, -3.0000, 31.9030],
    [50.0000, 2.5000, 0.0000, 58.0000, 24.0000, 15.0000, 19.4535],
    [50.0000, 2.5000, 0.0000, 50.0000, 3.1736, 0.5854, 1.0000],
    [50.0000, 2.5000, 0.0000, 50.0000, 3.2972, 0.0000, 1.0000],
    [50.0000, 2.5000, 0.0000, 50.0000, 1.8634, 0.5757, 1.0000],
    [50.0000, 2.5000, 0.0000, 50.0000, 3.2592, 0.3350, 1.0000],
    [
        60.2574, -34.0099, 36.2677, 60.4626, -34.1751, 39.4387, 1.2644,
    ],
    [
        63.0109, -31.0961, -5.8663, 62.8187, -29.7946, -4.0864, 1.2630,
    ],
    [61.2901, 3.7196, -5.3901, 61.4292, 2.2480, -4.9620, 1.8731],
    [35.0831, -44.1164, 3.7933, 35.0232, -40.0716, 1.5901, 1.8645],
    [
        22.7233, 20.0904, -46.6940, 23.0331, 14.9730, -42.5619, 2.0373,
    ],
    [36.4612, 47.8580, 18.3852, 36.2715, 50.5065, 21.2231, 1.4146],
    [90.8027, -2.0831, 1.4410, 91.1528, -1.6435, 0.0447, 1.4441],
    [90.9257, -0.5406, -0.9208, 88.6381, -0.8985, -0.7239, 1.5381],
    [6.7747, -0.2908, -2.4247, 5.8714, -0.0985, -2.2286, 0.6377],
    [2.0776, 0.0795, -1.1350, 0.9033, -0.0636, -0.5514, 0.9082],
];

fn pair(row: &[f64; 7]) -> ([f64; 3], [f64; 3]) {
    ([row[0], row[1], row[2]], [row[3], row[4], row[5]])
}

#[test]
fn ciede2000_matches_all_34_sharma_pairs() {
    for (i, row) in SHARMA_TABLE_1.iter().enumerate() {
        let (p, q) = pair(row);
        let de = ciede2000(p, q);
        assert!(
            (de - row[6]).abs() < 1e-4,
            "Sharma pair {}: ΔE00 = {de:.6}, published {:.4}",
            i + 1,
            row[6]
        );
    }
}

#[test]
fn ciede2000_is_symmetric_and_zero_on_identity() {
    for row in &SHARMA_TABLE_1 {
        let (p, q) = pair(row);
        assert!((ciede2000(p, q) - ciede2000(q, p)).abs() < 1e-12);
        assert_eq!(ciede2000(p, p), 0.0);
        assert_eq!(ciede2000(q, q), 0.0);
    }
    // Achromatic colours (a = b = 0, where h' = 0 by convention) must not give NaN.
    assert_eq!(ciede2000([50.0, 0.0, 0.0], [50.0, 0.0, 0.0]), 0.0);
    assert!(ciede2000([0.0, 0.0, 0.0], [100.0, 0.0, 0.0]).is_finite());
}

#[test]
fn ciede2000_opposite_hues_take_the_paper_branch() {
    // Exactly opposite hues (|Δh'| = 180° exactly, pairs 10 and 14) in both orders.
    for idx in [9, 13] {
        let (p, q) = pair(&SHARMA_TABLE_1[idx]);
        assert!((ciede2000(p, q) - SHARMA_TABLE_1[idx][6]).abs() < 1e-4);
        assert!((ciede2000(q, p) - SHARMA_TABLE_1[idx][6]).abs() < 1e-4);
    }
}

#[test]
fn lab_of_white_and_black() {
    let w = d65_white();
    let lab = xyz_to_lab(w, w);
    for (got, want) in lab.iter().zip([100.0, 0.0, 0.0]) {
        assert!((got - want).abs() < 1e-9, "{lab:?}");
    }
    let lab = xyz_to_lab([0.0; 3], w);
    for got in lab {
        assert!(got.abs() < 1e-12, "{lab:?}");
    }
    let lab = srgb8_to_lab([255, 255, 255]);
    assert!((lab[0] - 100.0).abs() < 1e-9 && lab[1].abs() < 1e-9 && lab[2].abs() < 1e-9);
}

#[test]
fn lab_companding_is_continuous_at_the_junction() {
    let t0 = LAB_DELTA.powi(3);
    let below = t0 / (3.0 * LAB_DELTA * LAB_DELTA) + 4.0 / 29.0;
    assert!((below - LAB_DELTA).abs() < 1e-15);
    assert!((lab_f(t0 * (1.0 + 1e-12)) - lab_f(t0)).abs() < 1e-12);
    // Y/Yn = 0.001 is on the linear segment: L* = 116·(841/108·0.001 + 4/29) − 16.
    let lab = xyz_to_lab([0.0, 0.001, 0.0], [1.0, 1.0, 1.0]);
    assert!((lab[0] - 903.296_296 * 0.001).abs() < 1e-6, "{lab:?}");
}

#[test]
fn srgb8_red_to_lab() {
    // With the crate's four-decimal IEC 61966-2-1 matrix, sRGB red decodes to
    // XYZ = (0.4124, 0.2126, 0.0193) and the white is (0.9505, 1.0000, 1.0890), so
    // L* = 116·0.2126^(1/3) − 16 = 53.2329 etc. (checked independently in Python). The
    // often quoted (53.2408, 80.0925, 67.2032) uses the longer matrix (Y_red = 0.212673)
    // and differs from this crate's value by 0.008 in L*.
    let lab = srgb8_to_lab([255, 0, 0]);
    let want = [53.232_882, 80.105_327, 67.222_782];
    for (g, w) in lab.iter().zip(want) {
        assert!((g - w).abs() < 2e-3, "{lab:?}");
    }
}

#[test]
fn mean_delta_e_of_images() {
    let a = [10u8, 200, 30, 255, 255, 255, 0, 0, 0];
    assert_eq!(mean_delta_e2000(&a, &a), Ok(0.0));
    let b = [12u8, 190, 35, 255, 255, 255, 0, 0, 0];
    let want = ciede2000(srgb8_to_lab([10, 200, 30]), srgb8_to_lab([12, 190, 35])) / 3.0;
    let got = mean_delta_e2000(&a, &b).unwrap();
    assert!(want > 0.5 && (got - want).abs() < 1e-12, "{got} vs {want}");
    assert_eq!(
        mean_delta_e2000(&a, &b[..6]),
        Err(MetricError::LengthMismatch {
            test: 9,
            reference: 6
        })
    );
    assert_eq!(
        mean_delta_e2000(&a[..4], &b[..4]),
        Err(MetricError::NotRgb8(4))
    );
    assert_eq!(mean_delta_e2000(&[], &[]), Err(MetricError::Empty));
}

#[test]
fn rel_rmse_basics() {
    let r: Vec<[f32; 3]> = (0..50).map(|i| [0.1 * i as f32, 0.5, 2.0]).collect();
    assert_eq!(rel_rmse(&r, &r), Ok(0.0));
    // Uniformly 10 % brighter, on a uniform image (values exact in f32: 0.625·1.1 = 0.6875).
    let r = vec![[0.625f32; 3]; 40];
    let t = vec![[0.6875f32; 3]; 40];
    assert!((rel_rmse(&t, &r).unwrap() - 0.1).abs() < 1e-9);
    // An offset of 10 % of the mean on a non-uniform image (mean 1.25, offset 0.125).
    let r = vec![[0.5f32, 2.0, 1.25]; 7];
    let t = vec![[0.625f32, 2.125, 1.375]; 7];
    assert!((rel_rmse(&t, &r).unwrap() - 0.1).abs() < 1e-9);
    // All-black reference: the absolute RMSE.
    let z = vec![[0.0f32; 3]; 4];
    let t = vec![[0.5f32; 3]; 4];
    assert!((rel_rmse(&t, &z).unwrap() - 0.5).abs() < 1e-12);
    assert!(rel_rmse(&z, &z).unwrap() == 0.0);
    assert_eq!(
        rel_rmse(&t, &z[..3]),
        Err(MetricError::LengthMismatch {
            test: 4,
            reference: 3
        })
    );
    assert_eq!(rel_rmse(&[], &[]), Err(MetricError::Empty));
}

#[test]
fn stokes_rmse_components() {
    let mut r = [0.0f32; 12];
    for k in 0..3 {
        r[4 * k] = 1.0;
    }
    let reference = vec![r; 10];
    let mut t = r;
    for k in 0..3 {
        t[4 * k + 1] = 0.125; // S1 off by 1/8 of S0 in every channel
        t[4 * k + 3] = if k == 0 { 0.25 } else { 0.0 }; // S3 off in R only
    }
    let test = vec![t; 10];
    let e = stokes_rmse(&test, &reference).unwrap();
    assert!((e[0] - 0.125).abs() < 1e-12, "{e:?}");
    assert_eq!(e[1], 0.0);
    assert!((e[2] - 0.25 / 3f64.sqrt()).abs() < 1e-12, "{e:?}");
    assert_eq!(stokes_rmse(&reference, &reference), Ok([0.0; 3]));
    assert!(stokes_rmse(&test, &reference[..9]).is_err());
}

/// SplitMix64 (Steele, Lea & Flood, "Fast splittable pseudorandom number generators",
/// OOPSLA 2014): a deterministic test-noise source.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Approximately standard normal: Irwin–Hall, the sum of 12 uniforms minus 6
    /// (mean 0, variance 12·(1/12) = 1).
    fn gaussian(&mut self) -> f64 {
        (0..12).map(|_| self.uniform()).sum::<f64>() - 6.0
    }
}

#[test]
fn noise_from_halves_estimates_the_true_error() {
    let mut rng = SplitMix64(0x5EED);
    let n = 100_000;
    let mut truth = Vec::with_capacity(n);
    let (mut a, mut b) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for i in 0..n {
        let t = [
            0.05 + (i % 317) as f64 / 317.0,
            0.5,
            2.0 - (i % 101) as f64 / 101.0,
        ];
        // Heteroscedastic, Monte-Carlo-like: σ ∝ √T.
        let sa = t.map(|v| v + 0.2 * v.sqrt() * rng.gaussian());
        let sb = t.map(|v| v + 0.2 * v.sqrt() * rng.gaussian());
        truth.push(t.map(|v| v as f32));
        a.push(sa.map(|v| v as f32));
        b.push(sb.map(|v| v as f32));
    }
    let avg: Vec<[f32; 3]> = a
        .iter()
        .zip(&b)
        .map(|(x, y)| [0, 1, 2].map(|k| 0.5 * (x[k] + y[k])))
        .collect();
    let true_err = rel_rmse(&avg, &truth).unwrap();
    let est = noise_from_halves(&a, &b).unwrap();
    assert!(true_err > 0.05, "{true_err}");
    assert!(
        (est / true_err - 1.0).abs() < 0.05,
        "estimate {est} vs true {true_err}"
    );
    // Symmetric in the halves, and equal to rel_rmse(a, b)/2 up to the normaliser's noise.
    assert_eq!(est, noise_from_halves(&b, &a).unwrap());
    assert!((est / (0.5 * rel_rmse(&a, &b).unwrap()) - 1.0).abs() < 0.01);
    assert!(noise_from_halves(&a, &b[1..]).is_err());
}

#[test]
fn scielab_keeps_flat_images_and_forgives_fine_chroma_noise() {
    let (w, h) = (48, 48);
    let flat: Vec<u8> = (0..w * h).flat_map(|_| [120u8, 140, 90]).collect();
    // A flat image is unchanged by the filters: its ΔE against itself is 0 and against a
    // uniformly different flat image equals the plain per-pixel ΔE.
    let same = scielab_delta_e2000(&flat, &flat, w, h, 39.5).unwrap();
    assert!(same.mean.abs() < 1e-9, "{same:?}");
    let other: Vec<u8> = (0..w * h).flat_map(|_| [130u8, 140, 90]).collect();
    let plain = mean_delta_e2000(&flat, &other).unwrap();
    let spatial = scielab_delta_e2000(&flat, &other, w, h, 39.5).unwrap();
    assert!(
        (spatial.mean - plain).abs() < 0.02 * plain,
        "{} vs {plain}",
        spatial.mean
    );
    // Pixel-scale red/green checkerboard noise of zero mean: large per pixel, far smaller
    // once filtered as the eye sees it.
    let checker: Vec<u8> = (0..w * h)
        .flat_map(|i| {
            if (i % w + i / w) % 2 == 0 {
                [140u8, 130, 90]
            } else {
                [100u8, 150, 90]
            }
        })
        .collect();
    let plain = mean_delta_e2000(&flat, &checker).unwrap();
    let spatial = scielab_delta_e2000(&flat, &checker, w, h, 39.5).unwrap();
    assert!(spatial.mean < 0.5 * plain, "{} vs {plain}", spatial.mean);
    assert!(scielab_delta_e2000(&flat, &checker[3..], w, h, 39.5).is_err());
}

#[test]
fn opponent_matrix_inverts() {
    let inv = invert3(XYZ_TO_OPP);
    for i in 0..3 {
        for j in 0..3 {
            let v: f64 = (0..3).map(|k| XYZ_TO_OPP[i][k] * inv[k][j]).sum();
            assert!((v - f64::from(u8::from(i == j))).abs() < 1e-12);
        }
    }
}

#[test]
fn linearised_delta_e_adds_in_squares_and_matches_small_differences() {
    let (w, h) = (32, 32);
    let base: Vec<[f32; 3]> = (0..w * h)
        .map(|i| [0.2 + 0.3 * (i % w) as f32 / w as f32, 0.3, 0.15])
        .collect();
    let field = DeltaEField::new(&base, w, h, 39.5, 0.0).unwrap();
    // A uniform small shift: its linearised ΔE agrees with the S-CIELAB ΔE of the images.
    let shifted: Vec<[f32; 3]> = base.iter().map(|p| [p[0] * 1.02, p[1], p[2]]).collect();
    let lin = field.mean_square(&shifted, &base).unwrap().sqrt();
    let direct = |x: &[[f32; 3]]| -> Vec<u8> {
        x.iter()
            .flat_map(|p| {
                p.map(|c| {
                    (crate::spectrum::colour::srgb_encode(f64::from(c)) * 255.0).round() as u8
                })
            })
            .collect()
    };
    let spatial = scielab_delta_e2000(&direct(&shifted), &direct(&base), w, h, 39.5)
        .unwrap()
        .rms;
    assert!(
        (lin - spatial).abs() < 0.25 * spatial + 0.1,
        "{lin} vs {spatial}"
    );
    // Squares add: q(b + n) = q(b) + q(n) + 2⟨b, n⟩, and for independent zero-mean n the
    // cross term averages away; with n ⟂ b exactly (checkerboard against a constant) the
    // identity holds pixel by pixel.
    let noise: Vec<[f32; 3]> = (0..w * h)
        .map(|i| {
            let s = if (i % w + i / w) % 2 == 0 {
                0.01
            } else {
                -0.01
            };
            [0.0, s, 0.0]
        })
        .collect();
    let add = |x: &[[f32; 3]], d: &[[f32; 3]]| -> Vec<[f32; 3]> {
        x.iter()
            .zip(d)
            .map(|(p, q)| [p[0] + q[0], p[1] + q[1], p[2] + q[2]])
            .collect()
    };
    let q_b = field.mean_square(&shifted, &base).unwrap();
    let noisy = add(&base, &noise);
    let q_n = field.mean_square(&noisy, &base).unwrap();
    let both = add(&shifted, &noise);
    let q_bn = field.mean_square(&both, &base).unwrap();
    assert!(
        (q_bn - (q_b + q_n)).abs() < 0.05 * (q_b + q_n),
        "{q_bn} vs {q_b} + {q_n}"
    );
    // Clipped reference pixels do not count.
    let bright = vec![[4.0f32, 4.0, 4.0]; w * h];
    let f2 = DeltaEField::new(&bright, w, h, 39.5, 0.0).unwrap();
    let brighter = vec![[8.0f32, 8.0, 8.0]; w * h];
    assert_eq!(f2.mean_square(&brighter, &bright).unwrap(), 0.0);
}
