//! Random numbers that make every sample reproducible.
//!
//! A pixel's n-th sample draws from its own stream, seeded by hashing (seed, pixel, n), so the
//! image never depends on which thread rendered what. The generator is PCG32 (M. E. O'Neill,
//! "PCG: A family of simple fast space-efficient statistically good algorithms for random
//! number generation", HMC-CS-2014-0905, 2014, the `pcg32` XSH-RR variant); the seeds are mixed
//! with SplitMix64 (Steele, Lea, Flood, "Fast splittable pseudorandom number generators",
//! OOPSLA 2014). Both are a few lines, which is why no crate is pulled in for them.

/// Point `index` of a pixel's four-dimensional Owen-scrambled Sobol' sequence, each
/// coordinate in [0, 1): Sobol' (USSR Comput. Math. Math. Phys. 7(4), 1967) with the
/// direction numbers of Joe & Kuo (SIAM J. Sci. Comput. 30(5), 2008; `new-joe-kuo-6.21201`,
/// dimensions 1–4), randomised as in B. Burley, "Practical Hash-based Owen Scrambling", JCGT
/// 9(4), 2020: the index is shuffled and every coordinate scrambled by nested uniform
/// scrambling, approximated by the Laine–Karras hash permutation with the paper's
/// constants, each from its own seed derived from `seed`.
///
/// Why this and not independent numbers: every point is still uniform (so estimates stay
/// unbiased), but a pixel's points are stratified in every coordinate and every pair of the
/// first two: its first 2ᵐ points put exactly one point in each of 2ᵐ equal intervals of any
/// coordinate (tested). Why not a rank-1 lattice (a golden-ratio recurrence per
/// coordinate, tried first): its coordinates are stratified only as well as each step's
/// continued fraction allows, and the four steps cannot all be good; on the Mitsuba
/// comparison's stone it left 10–45 % more error than this (docs/performance.md, "Tried and rejected").
/// Written here rather than taken from the `sobol_burley` crate, which implements the same
/// paper (with a later hash): that crate stops at 2¹⁶ samples per sequence and gives `f32`,
/// while a progressive render here may run past 65 536 samples per pixel; this is forty
/// lines.
///
/// Computed in the bit-reversed domain, where a nested uniform scramble `rev ∘ LK ∘ rev` is
/// the Laine–Karras permutation alone: the reversed shuffled index is `LK(rev index)`, whose
/// bit k is the index's bit 31 − k, and the reversed coordinate is the XOR of the reversed
/// direction numbers ([`SOBOL_REVERSED`]), so only the input and the four outputs are reversed
/// (5 reversals, not 10: without a bit-reverse instruction on x86-64 each is about a dozen
/// instructions). The direction numbers of the shuffled index's set bits are summed four bits
/// at a time from [`SOBOL_NIBBLES`] (8 lookups, not one step per set bit). The same bits as
/// the direct form (tested).
pub fn sobol_owen(index: u32, seed: u32) -> [f64; 4] {
    let j = laine_karras_permutation(index.reverse_bits(), seed);
    let mut x = [0u32; 4];
    for (p, table) in SOBOL_NIBBLES.iter().enumerate() {
        let t = &table[(j >> (4 * p) & 15) as usize];
        for d in 0..4 {
            x[d] ^= t[d];
        }
    }
    std::array::from_fn(|d| {
        let s = hash32(seed ^ (d as u32 + 1).wrapping_mul(0x9E37_79B9));
        f64::from(laine_karras_permutation(x[d], s).reverse_bits()) * (1.0 / 4_294_967_296.0)
    })
}

/// The stratified values of one pixel sample ([`pixel_point`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PixelPoint {
    /// Where in the pixel the camera ray passes, each coordinate in [0, 1).
    pub position: [f64; 2],
    /// The wavelengths' stratified value, in [0, 1).
    pub wavelength: f64,
    /// The first stone events' branch choices, each in [0, 1).
    pub events: [f64; 3],
}

/// Sample `sample` of pixel `pixel` under a render seed: its position in the pixel and its
/// wavelengths' value are the first three coordinates of one scrambled Sobol' sequence, the
/// first stone events' branch choices three of another ([`sobol_owen`] with independent
/// seeds, so each sequence has its own shuffle of the index and its own scrambles:
/// "padding", Burley 2020, §4). The first two coordinates form a (0, 2)-sequence, so a
/// pixel's first 2ᵐ positions put one in every dyadic box of area 2⁻ᵐ, whatever the shape;
/// with the third they form a (1, 3)-sequence (every dyadic box of volume 2¹⁻ᵐ holds two of
/// the first 2ᵐ points; tested). Padding keeps the branch choices from being tied to the
/// position, which one six-dimensional sequence's later coordinates would stratify far
/// worse than two short ones do.
///
/// Why the position is stratified: where a stone fills a pixel with small images of facets
/// and of the lights in them, where in the pixel a sample lands is a large part of its noise
/// (on the diamond at 400×400 a sixth of the ΔE² between seeds; docs/performance.md, "The
/// position in the pixel"). Why the wavelengths with it: a dispersive stone lights a pixel
/// by a band of wavelengths that moves with the position across the pixel, a region of the
/// (position, wavelength) cube that points stratified in the cube find in proportion, and
/// points stratified in the square and on the line apart do not (the diamond's RMS ΔE
/// between seeds −4 to −5 %, the polariscope's −7 %; "The wavelengths with the position").
pub fn pixel_point(seed: u64, pixel: u64, sample: u32) -> PixelPoint {
    let path_seed = mix64(seed ^ mix64(pixel ^ 0x5EED_1A77_1CE0_0000)) as u32;
    let [x, y, wavelength, _] = sobol_owen(sample, hash32(path_seed ^ 0x9051_7105));
    let [e0, e1, e2, _] = sobol_owen(sample, path_seed);
    PixelPoint {
        position: [x, y],
        wavelength,
        events: [e0, e1, e2],
    }
}

/// A 32-bit integer hash (C. Wellons' "lowbias32", 2018): the coordinates' scrambling seeds.
fn hash32(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7FEB_352D);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846C_A68B);
    x ^ (x >> 16)
}

/// Burley 2020, listing 1: a permutation of the 2³² values in which each bit depends only on
/// itself and the bits below it (Laine & Karras 2011), so applied to bit-reversed values it
/// permutes every dyadic interval's halves as Owen scrambling does.
fn laine_karras_permutation(mut x: u32, seed: u32) -> u32 {
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6C50_B47C);
    x ^= x.wrapping_mul(0xB82F_1E52);
    x ^= x.wrapping_mul(0xC7AF_E638);
    x ^= x.wrapping_mul(0x8D22_F6E6);
    x
}

/// Sobol' direction numbers V_k (bit 31 first) of dimensions 1–4: van der Corput, then the
/// primitive polynomials of degree s = 1, 2, 3 with coefficients a = 0, 1, 1 and initial
/// m = (1), (1, 3), (1, 3, 1) (Joe & Kuo), by the recurrence V_k = V_{k−s} ⊕ (V_{k−s} ≫ s) ⊕
/// ⨁_{j<s} a_j V_{k−j} (Bratley & Fox, ACM TOMS 14(1), 1988, eq. 2).
const SOBOL: [[u32; 32]; 4] = [
    directions(0, 0, &[]),
    directions(1, 0, &[1]),
    directions(2, 1, &[1, 3]),
    directions(3, 1, &[1, 3, 1]),
];

/// `SOBOL_REVERSED[d][k]` is `SOBOL[d][31 − k]` bit-reversed: the direction numbers in the
/// bit-reversed domain of [`sobol_owen`], indexed by the reversed index's bit.
const SOBOL_REVERSED: [[u32; 32]; 4] = {
    let mut r = [[0u32; 32]; 4];
    let mut d = 0;
    while d < 4 {
        let mut k = 0;
        while k < 32 {
            r[d][k] = SOBOL[d][31 - k].reverse_bits();
            k += 1;
        }
        d += 1;
    }
    r
};

/// `SOBOL_NIBBLES[p][v][d]`: the XOR of `SOBOL_REVERSED[d][4p + b]` over the set bits b of
/// the nibble v, so that bits 4p..4p + 3 of the reversed index contribute one lookup (2 KiB).
const SOBOL_NIBBLES: [[[u32; 4]; 16]; 8] = {
    let mut t = [[[0u32; 4]; 16]; 8];
    let mut p = 0;
    while p < 8 {
        let mut v = 0;
        while v < 16 {
            let mut d = 0;
            while d < 4 {
                let mut b = 0;
                while b < 4 {
                    if (v >> b) & 1 == 1 {
                        t[p][v][d] ^= SOBOL_REVERSED[d][4 * p + b];
                    }
                    b += 1;
                }
                d += 1;
            }
            v += 1;
        }
        p += 1;
    }
    t
};

const fn directions(s: usize, a: u32, m: &[u32]) -> [u32; 32] {
    let mut v = [0u32; 32];
    let mut k = 0;
    while k < 32 {
        v[k] = if s == 0 {
            1 << (31 - k)
        } else if k < s {
            m[k] << (31 - k)
        } else {
            let mut x = v[k - s] ^ (v[k - s] >> s);
            let mut j = 1;
            while j < s {
                if (a >> (s - 1 - j)) & 1 != 0 {
                    x ^= v[k - j];
                }
                j += 1;
            }
            x
        };
        k += 1;
    }
    v
}

#[derive(Clone, Debug)]
pub struct Rng {
    state: u64,
    inc: u64,
}

const MULT: u64 = 6_364_136_223_846_793_005;

/// SplitMix64's finaliser: a bijective 64-bit mix.
pub fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Rng {
    pub fn new(seed: u64, stream: u64) -> Self {
        let mut r = Self {
            state: 0,
            inc: (stream << 1) | 1,
        };
        r.next_u32();
        r.state = r.state.wrapping_add(seed);
        r.next_u32();
        r
    }

    /// The stream for sample `sample` of pixel `pixel` under a render seed.
    pub fn for_sample(seed: u64, pixel: u64, sample: u64) -> Self {
        let key = mix64(seed ^ mix64(pixel.wrapping_mul(0x2545_F491_4F6C_DD1D) ^ mix64(sample)));
        Self::new(key, mix64(key))
    }

    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(MULT).wrapping_add(self.inc);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }

    /// Uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        let hi = (self.next_u32() as u64) << 21;
        let lo = (self.next_u32() as u64) >> 11;
        (hi | lo) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Burley's nested uniform scramble (listing 1's permutation between two reversals).
    fn nested_uniform_scramble(x: u32, seed: u32) -> u32 {
        laine_karras_permutation(x.reverse_bits(), seed).reverse_bits()
    }

    /// Burley's listing 2 as written: shuffle the index, sum the direction numbers of its set
    /// bits, scramble each coordinate (10 bit reversals).
    fn sobol_owen_direct(index: u32, seed: u32) -> [f64; 4] {
        let i = nested_uniform_scramble(index, seed);
        std::array::from_fn(|d| {
            let x = (0..32)
                .filter(|k| (i >> k) & 1 == 1)
                .fold(0, |x, k| x ^ SOBOL[d][k]);
            let s = hash32(seed ^ (d as u32 + 1).wrapping_mul(0x9E37_79B9));
            f64::from(nested_uniform_scramble(x, s)) * (1.0 / 4_294_967_296.0)
        })
    }

    #[test]
    fn reversed_domain_sobol_is_the_direct_form() {
        let mut rng = Rng::new(5, 9);
        for _ in 0..20_000 {
            let (index, seed) = (rng.next_u32(), rng.next_u32());
            assert_eq!(
                sobol_owen(index, seed),
                sobol_owen_direct(index, seed),
                "{index} {seed}"
            );
        }
        for index in 0..1024 {
            assert_eq!(sobol_owen(index, 7), sobol_owen_direct(index, 7));
        }
    }

    /// The first 2ᵐ points of a pixel, for m up to 10 and several seeds: each coordinate puts
    /// exactly one point in each of 2ᵐ equal intervals, the first two coordinates form a
    /// (0, m, 2)-net (one point in every dyadic box of area 2⁻ᵐ), and later blocks of 2ᵐ do the
    /// same, so any power-of-two prefix of a progressive render is stratified.
    #[test]
    fn owen_scrambled_sobol_is_stratified() {
        for seed in [0u32, 1, 0xDEAD_BEEF, 123_456_789] {
            for m in 0..=10u32 {
                let n = 1u32 << m;
                for block in 0..3u32 {
                    let pts: Vec<[f64; 4]> =
                        (0..n).map(|i| sobol_owen(block * n + i, seed)).collect();
                    let what = format!("seed {seed}, m {m}, block {block}");
                    for d in 0..4 {
                        let line: Vec<[f64; 1]> = pts.iter().map(|p| [p[d]]).collect();
                        assert_net(&line, 0, &format!("{what}, dim {d}"));
                    }
                    let square: Vec<[f64; 2]> = pts.iter().map(|p| [p[0], p[1]]).collect();
                    assert_net(&square, 0, &what);
                }
            }
        }
    }

    /// A pixel's first 2ᵐ positions put one in every cell of a 2ʲ × 2ᵐ⁻ʲ grid of the pixel,
    /// for several seeds and pixels.
    #[test]
    fn a_pixels_positions_are_stratified() {
        for (seed, pixel) in [(0u64, 0u64), (3, 12_345), (u64::MAX, 640_000)] {
            for m in 0..=8u32 {
                let pts: Vec<[f64; 2]> = (0..1u32 << m)
                    .map(|i| pixel_point(seed, pixel, i).position)
                    .collect();
                assert_net(&pts, 0, &format!("seed {seed}, pixel {pixel}, m {m}"));
            }
        }
    }

    /// A pixel's first 2ᵐ (position, wavelength) points form a (1, 3)-net: every dyadic box
    /// of volume 2¹⁻ᵐ of the cube holds exactly two, for several seeds and pixels.
    #[test]
    fn a_pixels_positions_and_wavelengths_are_stratified_together() {
        for (seed, pixel) in [(0u64, 0u64), (3, 12_345), (u64::MAX, 640_000)] {
            for m in 1..=8u32 {
                let pts: Vec<[f64; 3]> = (0..1u32 << m)
                    .map(|i| {
                        let p = pixel_point(seed, pixel, i);
                        [p.position[0], p.position[1], p.wavelength]
                    })
                    .collect();
                assert_net(&pts, 1, &format!("seed {seed}, pixel {pixel}, m {m}"));
            }
        }
    }

    /// Asserts that `pts`, 2ᵐ points of the unit cube, put exactly 2ᵗ in every dyadic box of
    /// volume 2ᵗ⁻ᵐ: a (t, m, D)-net in base 2 (H. Niederreiter, *Random Number Generation
    /// and Quasi-Monte Carlo Methods*, SIAM 1992, §4.1).
    fn assert_net<const D: usize>(pts: &[[f64; D]], t: u32, what: &str) {
        let m = pts.len().trailing_zeros();
        assert_eq!(pts.len(), 1 << m, "{what}: not a power of two");
        let Some(k) = m.checked_sub(t) else { return };
        for splits in compositions(k, D) {
            let mut count = vec![0usize; 1 << k];
            for p in pts {
                let cell = (0..D).fold(0usize, |c, d| {
                    c << splits[d] | (p[d] * f64::from(1u32 << splits[d])) as usize
                });
                count[cell] += 1;
            }
            assert!(
                count.iter().all(|&c| c == 1 << t),
                "{what}: boxes of 2^{splits:?} per axis"
            );
        }
    }

    /// Every way of writing `total` as `parts` ordered non-negative terms.
    fn compositions(total: u32, parts: usize) -> Vec<Vec<u32>> {
        if parts == 1 {
            return vec![vec![total]];
        }
        (0..=total)
            .flat_map(|first| {
                compositions(total - first, parts - 1)
                    .into_iter()
                    .map(move |mut rest| {
                        rest.insert(0, first);
                        rest
                    })
            })
            .collect()
    }

    /// The position and wavelength of a sample are independent of its branch choices: over
    /// 20 000 pixels the covariance of each with each is that of independent uniforms
    /// (standard error 5.9·10⁻⁴; 5σ), for a first and a later sample; and the branch choices
    /// are still a stratified sequence of their own: a pixel's first 16 put one in each
    /// sixteenth of every coordinate.
    #[test]
    fn a_samples_position_is_independent_of_its_branch_choices() {
        for sample in [0u32, 5] {
            let mut cov = [[0.0; 3]; 3];
            let m = 20_000u64;
            for pixel in 0..m {
                let p = pixel_point(7, pixel, sample);
                let [x, y] = p.position;
                for (a, u) in [x, y, p.wavelength].iter().enumerate() {
                    for (b, v) in p.events.iter().enumerate() {
                        cov[a][b] += (u - 0.5) * (v - 0.5) / m as f64;
                    }
                }
            }
            for c in cov.iter().flatten() {
                assert!(c.abs() < 0.003, "sample {sample}: covariance {c}");
            }
        }
        for d in 0..3 {
            let line: Vec<[f64; 1]> = (0..16).map(|i| [pixel_point(7, 42, i).events[d]]).collect();
            assert_net(&line, 0, &format!("branch choice {d}"));
        }
    }

    /// What the stratified position buys, in closed form: the fraction of a pixel on one side
    /// of a straight edge (a facet's outline across it) estimated from 16 positions. Over 2 000
    /// pixels with random edges the RMS error is below half that of 16 independent positions
    /// (measured 0.39×, a sixth of the variance: a stratified estimate's error on an edge falls
    /// as N^(−3/4), independent points' as N^(−1/2); independent positions here give 1 ± 0.03).
    #[test]
    fn stratified_positions_measure_an_edge_better_than_independent_ones() {
        let mut rng = Rng::new(11, 3);
        let (mut e_strat, mut e_indep) = (0.0, 0.0);
        let pixels = 2_000u64;
        for pixel in 0..pixels {
            // The edge x cos θ + y sin θ = c through the pixel's centre ± 0.3.
            let theta = rng.next_f64() * std::f64::consts::TAU;
            let (nx, ny) = (theta.cos(), theta.sin());
            let c = 0.5 * (nx + ny) + 0.6 * (rng.next_f64() - 0.5);
            let exact = covered_area(nx, ny, c);
            let inside = |x: f64, y: f64| f64::from(u8::from(x * nx + y * ny < c));
            let strat: f64 = (0..16)
                .map(|i| {
                    let [x, y] = pixel_point(1, pixel, i).position;
                    inside(x, y)
                })
                .sum::<f64>()
                / 16.0;
            let indep: f64 = (0..16)
                .map(|_| inside(rng.next_f64(), rng.next_f64()))
                .sum::<f64>()
                / 16.0;
            e_strat += (strat - exact).powi(2);
            e_indep += (indep - exact).powi(2);
        }
        let ratio = (e_strat / e_indep).sqrt();
        assert!(ratio < 0.5, "RMS error ratio {ratio}");
    }

    /// The area of {x cos θ + y sin θ < c} within the unit square, by the shoelace formula on
    /// the square clipped to the half-plane (Sutherland–Hodgman).
    fn covered_area(nx: f64, ny: f64, c: f64) -> f64 {
        let square = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
        let f = |(x, y): (f64, f64)| c - (x * nx + y * ny);
        let mut poly = Vec::new();
        for i in 0..4 {
            let (a, b) = (square[i], square[(i + 1) % 4]);
            let (fa, fb) = (f(a), f(b));
            if fa >= 0.0 {
                poly.push(a);
            }
            if (fa >= 0.0) != (fb >= 0.0) {
                let t = fa / (fa - fb);
                poly.push((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
            }
        }
        let n = poly.len();
        (0..n)
            .map(|i| {
                let (p, q) = (poly[i], poly[(i + 1) % n]);
                p.0 * q.1 - q.0 * p.1
            })
            .sum::<f64>()
            .abs()
            / 2.0
    }

    /// Each point is uniform over pixels (seeds): a fixed index has the moments of U(0, 1) in
    /// every coordinate, and the coordinates are uncorrelated.
    #[test]
    fn owen_scrambled_sobol_points_are_uniform() {
        for index in [0u32, 1, 7, 1000] {
            let m = 20_000u32;
            let (mut s1, mut s2, mut s01) = ([0.0; 4], [0.0; 4], 0.0);
            for seed in 0..m {
                let p = sobol_owen(index, mix64(u64::from(seed)) as u32);
                for d in 0..4 {
                    s1[d] += p[d];
                    s2[d] += p[d] * p[d];
                }
                s01 += (p[0] - 0.5) * (p[1] - 0.5);
            }
            let m = f64::from(m);
            for d in 0..4 {
                let mean = s1[d] / m;
                let var = s2[d] / m - mean * mean;
                // Standard errors 0.002 (mean) and 0.0006 (variance).
                assert!(
                    (mean - 0.5).abs() < 0.01,
                    "index {index}, dim {d}: mean {mean}"
                );
                assert!(
                    (var - 1.0 / 12.0).abs() < 0.003,
                    "index {index}, dim {d}: var {var}"
                );
            }
            assert!(
                (s01 / m).abs() < 0.003,
                "index {index}: covariance {}",
                s01 / m
            );
        }
    }

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: Vec<u32> = (0..8)
            .map(|_| 0)
            .scan(Rng::for_sample(1, 2, 3), |r, _: i32| Some(r.next_u32()))
            .collect();
        let b: Vec<u32> = (0..8)
            .map(|_| 0)
            .scan(Rng::for_sample(1, 2, 3), |r, _: i32| Some(r.next_u32()))
            .collect();
        let c: Vec<u32> = (0..8)
            .map(|_| 0)
            .scan(Rng::for_sample(1, 2, 4), |r, _: i32| Some(r.next_u32()))
            .collect();
        assert_eq!(a, b);
        assert_ne!(a, c);
    }

    #[test]
    fn uniform_mean_and_variance() {
        // 200k draws: mean 1/2 (σ ≈ 6.5e-4), variance 1/12 (σ ≈ 1.7e-4); 5σ bounds.
        let mut r = Rng::for_sample(0, 0, 0);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| r.next_f64()).collect();
        assert!(xs.iter().all(|x| (0.0..1.0).contains(x)));
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!((mean - 0.5).abs() < 3.3e-3, "{mean}");
        assert!((var - 1.0 / 12.0).abs() < 8.5e-4, "{var}");
    }
}
