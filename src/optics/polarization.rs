//! Stokes vectors, Mueller matrices and Jones calculus with explicit, derived reference frames.
//!
//! # Conventions (used by every function in this crate)
//!
//! * **Time dependence.** Complex amplitudes are phasors for the real field
//!   `E(r, t) = Re[(Ex·x + Ey·y)·exp(i(ωt − k·r))]`, i.e. the `exp(+iωt)` convention of Collett,
//!   *Field Guide to Polarization* (SPIE FG05, 2005) and Goldstein, *Polarized Light* (2nd ed.,
//!   2003, ch. 3–4). A component with the larger phase *leads*. Mitsuba 3 uses the same
//!   convention (its `fresnel_polarized` takes `cos θt = −i·√(sin²θt − 1)` under total internal
//!   reflection, which is the decaying root only for `exp(+iωt)`).
//! * **Frames.** A Stokes vector is only meaningful together with a reference frame. Frames are
//!   never stored: for a propagation direction `k` (unit, along the flow of light) the frame is
//!   `(x, y, k)` with `x ⟂ k`, `y = k × x`, right-handed. [`frame_basis`] gives the canonical `x`
//!   (Duff et al. 2017); any other `x` is allowed and [`rotate_stokes_basis`] converts between them.
//! * **Stokes parameters** (Collett, *Field Guide*, "Stokes parameters"; Goldstein ch. 4):
//!   `S0 = |Ex|² + |Ey|²`, `S1 = |Ex|² − |Ey|²`, `S2 = 2·Re(Ex·Ey*)`, `S3 = −2·Im(Ex·Ey*)`
//!   (= `2·E0x·E0y·sin(δy − δx)`).
//! * **Handedness.** `S3 > 0` is **right**-circular light: for `Ex = 1, Ey = i` the real field at a
//!   fixed point is `(cos ωt, −sin ωt)`, which turns from `x` towards `−y`, i.e. **clockwise for an
//!   observer looking back towards the source** (looking into the beam, `k` pointing at the
//!   observer, `x` to the right, `y` up). This is the optics naming of Collett and of Born & Wolf
//!   (7th ed., §1.4.2) and agrees with Mitsuba 3, whose polarization guide uses a right-handed frame
//!   with `z` along propagation, "looks into the beam from the sensor side" and calls `s3 = +1`
//!   right-circular. The unit test `s3_positive_is_clockwise_seen_from_the_receiver` checks this
//!   statement against the formulas.
//! * **Angles** (polarizer axes, retarder fast axes, angle of polarization) are measured in the
//!   `(x, y)` plane from `x` towards `y`: counter-clockwise for the observer looking at the source.
//! * **Retarders:** the fast axis leads: Jones matrix `diag(e^{+iδ/2}, e^{−iδ/2})` with the fast
//!   axis along `x` (Collett, *Field Guide*, "Linear retarder").
//! * **Jones → Mueller:** `M = A (J ⊗ J*) A⁻¹` with
//!   `A = [[1,0,0,1],[1,0,0,−1],[0,1,1,0],[0,i,−i,0]]` acting on
//!   `(Ex Ex*, Ex Ey*, Ey Ex*, Ey Ey*)` (Goldstein, *Polarized Light*, 2nd ed., the chapter
//!   relating the Jones and Mueller calculi). `A A† = 2·I`, so `A⁻¹ = A†/2`.
//!
//! Equation numbers for Collett and Goldstein could not be checked against the printed books
//! while writing this module; the formulas are stated in full so that they can be checked
//! independently, and every one of them is cross-checked by a test (closed-form Mueller matrix
//! versus `jones_to_mueller` of the Jones matrix).

use glam::DVec3;
use num_complex::Complex64;
use std::ops::Mul;

/// A Stokes vector `[S0, S1, S2, S3]` in a frame that the caller keeps track of (see module doc).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Stokes(pub [f64; 4]);

/// A 4×4 Mueller matrix, row-major: `out[i] = Σ_j m[i][j]·in[j]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mueller(pub [[f64; 4]; 4]);

/// A 2×2 Jones matrix, row-major, acting on `[Ex, Ey]`.
pub type Jones = [[Complex64; 2]; 2];

/// A Jones vector `[Ex, Ey]` (see module doc for the phasor convention).
pub type JonesVector = [Complex64; 2];

impl Stokes {
    /// Unpolarized light of intensity `i`: `[i, 0, 0, 0]`.
    pub fn unpolarized(i: f64) -> Self {
        Stokes([i, 0.0, 0.0, 0.0])
    }

    /// Fully linearly polarized light of intensity `i`, E along `cos(angle)·x + sin(angle)·y`:
    /// `[i, i cos 2a, i sin 2a, 0]`.
    pub fn linear(i: f64, angle: f64) -> Self {
        let (s, c) = (2.0 * angle).sin_cos();
        Stokes([i, i * c, i * s, 0.0])
    }

    /// Fully circularly polarized light of intensity `i`; `right = true` gives `S3 = +i`
    /// (clockwise seen by an observer looking towards the source, see module doc).
    pub fn circular(i: f64, right: bool) -> Self {
        Stokes([i, 0.0, 0.0, if right { i } else { -i }])
    }

    /// Intensity `S0`.
    pub fn intensity(&self) -> f64 {
        self.0[0]
    }

    /// Degree of polarization `√(S1² + S2² + S3²)/S0`.
    ///
    /// Domain: physical vectors have `S0 ≥ √(S1²+S2²+S3²)`, giving a value in `[0, 1]`.
    /// Edge cases: returns `0` when `S0 ≤ 0` (no light, nothing to be polarized); it is not clamped
    /// to 1 so that an unphysical vector remains visible to the caller.
    pub fn degree_of_polarization(&self) -> f64 {
        let [s0, s1, s2, s3] = self.0;
        if s0 > 0.0 {
            (s1 * s1 + s2 * s2 + s3 * s3).sqrt() / s0
        } else {
            0.0
        }
    }

    /// Degree of linear polarization `√(S1² + S2²)/S0` (`0` when `S0 ≤ 0`).
    pub fn degree_of_linear_polarization(&self) -> f64 {
        let [s0, s1, s2, _] = self.0;
        if s0 > 0.0 { s1.hypot(s2) / s0 } else { 0.0 }
    }

    /// Angle of the major axis of the polarization ellipse, `ψ = ½·atan2(S2, S1)`, in
    /// `(−π/2, π/2]`, measured from `x` towards `y` (Collett, *Field Guide*, "polarization
    /// ellipse"). Edge case: when `S1 = S2 = 0` (circular or unpolarized) the angle is undefined and
    /// `0` is returned.
    pub fn angle_of_polarization(&self) -> f64 {
        let [_, s1, s2, _] = self.0;
        if s1 == 0.0 && s2 == 0.0 {
            0.0
        } else {
            0.5 * s2.atan2(s1)
        }
    }
}

impl Mueller {
    /// The identity matrix.
    pub const IDENTITY: Mueller = Mueller([
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]);

    /// The identity matrix (same as [`Mueller::IDENTITY`]).
    pub fn identity() -> Self {
        Self::IDENTITY
    }

    /// Every element multiplied by `f` (e.g. a non-polarizing attenuation).
    pub fn scaled(&self, f: f64) -> Self {
        let mut m = self.0;
        for row in &mut m {
            for v in row.iter_mut() {
                *v *= f;
            }
        }
        Mueller(m)
    }

    /// `self ← self ·` the rotator with cos 2θ = `c`, sin 2θ = `s` ([`rotator`],
    /// [`stokes_basis_rotation`]): a rotator mixes only columns 1 and 2, so this is 16 products
    /// instead of the general product's 64 (equal to it up to the sign of zeros, tested).
    pub fn rotate_columns(&mut self, c: f64, s: f64) {
        for row in &mut self.0 {
            let (a, b) = (row[1], row[2]);
            row[1] = a * c - b * s;
            row[2] = a * s + b * c;
        }
    }

    /// `self · rhs` for a `self` whose columns 1–3 are zero (what a depolarizer leaves): the
    /// outer product of its first column and `rhs`'s first row (16 products instead of 64;
    /// equal to the general product up to the sign of zeros for finite `rhs`, tested).
    pub fn first_column_times(&self, rhs: &Mueller) -> Mueller {
        let mut out = [[0.0; 4]; 4];
        for (o, row) in out.iter_mut().zip(&self.0) {
            for (v, r) in o.iter_mut().zip(rhs.0[0]) {
                *v = row[0] * r;
            }
        }
        Mueller(out)
    }

    /// Largest absolute element-wise difference to `other` (handy for comparisons in tests).
    pub fn max_abs_diff(&self, other: &Mueller) -> f64 {
        let mut d: f64 = 0.0;
        for i in 0..4 {
            for j in 0..4 {
                d = d.max((self.0[i][j] - other.0[i][j]).abs());
            }
        }
        d
    }
}

impl Default for Mueller {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Mul for Mueller {
    type Output = Mueller;
    /// Matrix product: `(a * b) * s == a * (b * s)`, i.e. `b` acts first.
    fn mul(self, rhs: Mueller) -> Mueller {
        let mut out = [[0.0; 4]; 4];
        for (i, row) in out.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = (0..4).map(|k| self.0[i][k] * rhs.0[k][j]).sum();
            }
        }
        Mueller(out)
    }
}

impl Mul<Stokes> for Mueller {
    type Output = Stokes;
    fn mul(self, rhs: Stokes) -> Stokes {
        let mut out = [0.0; 4];
        for (i, v) in out.iter_mut().enumerate() {
            *v = (0..4).map(|k| self.0[i][k] * rhs.0[k]).sum();
        }
        Stokes(out)
    }
}

/// Canonical frame vector `x ⟂ dir` for a propagation direction `dir`.
///
/// Construction: Duff, Burgess, Christensen, Hery, Kensler, Liani, Villemin, "Building an
/// Orthonormal Basis, Revisited", JCGT 6(1), 2017, Listing 3 (the branch-free variant of Frisvad's
/// method). With `s = copysign(1, d.z)`, `a = −1/(s + d.z)`, `b = d.x·d.y·a`:
/// `x = (1 + s·d.x²·a, s·b, −s·d.x)`; the second vector of that listing equals `dir × x`, so
/// `(x, dir × x, dir)` is right-handed and orthonormal.
///
/// Domain: any non-zero finite `dir` (it is normalized first). Edge cases: the construction is
/// continuous except across `d.z = 0` with `d.z` changing sign (the frame then jumps, which is
/// harmless because Stokes vectors are always converted with [`rotate_stokes_basis`]). A zero or
/// non-finite `dir` has no orthogonal plane; `DVec3::X` is returned.
pub fn frame_basis(dir: DVec3) -> DVec3 {
    let Some(d) = dir.try_normalize() else {
        return DVec3::X;
    };
    let s = 1.0f64.copysign(d.z);
    let a = -1.0 / (s + d.z);
    let b = d.x * d.y * a;
    DVec3::new(1.0 + s * d.x * d.x * a, s * b, -s * d.x)
}

/// Mueller matrix of a rotation of the *reference frame* by `theta` about the propagation
/// direction (from `x` towards `y`, counter-clockwise for an observer looking at the source):
///
/// ```text
/// [1    0        0      0]
/// [0  cos 2θ   sin 2θ   0]
/// [0 −sin 2θ   cos 2θ   0]
/// [0    0        0      1]
/// ```
///
/// (Collett, *Field Guide*, "Rotated polarization elements"; Goldstein ch. 5). The light itself
/// is unchanged: light polarized at angle `α` in the old frame is at `α − θ` in the new one, so
/// `(S1, S2)` turn by `−2θ`, `S0` and `S3` are invariant. `rotator(θ)·rotator(−θ) = I`.
pub fn rotator(theta: f64) -> Mueller {
    let (s, c) = (2.0 * theta).sin_cos();
    Mueller([
        [1.0, 0.0, 0.0, 0.0],
        [0.0, c, s, 0.0],
        [0.0, -s, c, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ])
}

/// Mueller matrix converting a Stokes vector for direction `dir` from the frame whose first axis
/// is `current_x` into the frame whose first axis is `target_x` (both second axes are
/// `dir × first axis`).
///
/// Formula: `θ = atan2((dir × current_x)·target_x, current_x·target_x)` is the angle from
/// `current_x` to `target_x` about `dir`; the result is [`rotator`]`(θ)`. With s and c those
/// two products, cos 2θ = (c² − s²)/(c² + s²) and sin 2θ = 2sc/(c² + s²) (double-angle
/// formulas), which is how it is evaluated: `atan2` and `sin_cos` were 4 % of a full-model
/// render, and the algebra is exact to rounding (tested against [`rotator`]).
///
/// Domain: `current_x`, `target_x` should be ⟂ `dir` (components along `dir` are ignored, lengths
/// do not matter). Edge cases: if `dir` is zero or non-finite, or either vector is zero or
/// parallel to `dir`, the angle is undefined and the identity is returned. Composition holds exactly up to rounding:
/// `rotate(b→c)·rotate(a→b) = rotate(a→c)`.
pub fn rotate_stokes_basis(dir: DVec3, current_x: DVec3, target_x: DVec3) -> Mueller {
    let (c, s) = stokes_basis_rotation(dir, current_x, target_x);
    Mueller([
        [1.0, 0.0, 0.0, 0.0],
        [0.0, c, s, 0.0],
        [0.0, -s, c, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ])
}

/// `(cos 2θ, sin 2θ)` of [`rotate_stokes_basis`]`(dir, current_x, target_x)`, `(1, 0)` where it
/// returns the identity: for [`Mueller::rotate_columns`]. Inlined: as a call it cost the
/// full-model path 81 instructions more than the rotation saves (measured).
#[inline]
pub fn stokes_basis_rotation(dir: DVec3, current_x: DVec3, target_x: DVec3) -> (f64, f64) {
    let Some(d) = dir.try_normalize() else {
        return (1.0, 0.0);
    };
    let y = d.cross(current_x);
    let sin_t = y.dot(target_x);
    let cos_t = current_x.dot(target_x) - current_x.dot(d) * target_x.dot(d);
    let r2 = sin_t * sin_t + cos_t * cos_t;
    if !(r2 > 0.0) || !r2.is_finite() {
        return (1.0, 0.0);
    }
    (
        (cos_t * cos_t - sin_t * sin_t) / r2,
        2.0 * sin_t * cos_t / r2,
    )
}

/// Ideal linear polarizer with its transmission axis at `angle` from `x`:
/// `½·[[1, C, S, 0], [C, C², CS, 0], [S, CS, S², 0], [0, 0, 0, 0]]`, `C = cos 2θ`, `S = sin 2θ`
/// (Collett, *Field Guide*, "Linear polarizer"; Hecht 5th ed. §8.12).
/// Jones equivalent: [`jones_linear_polarizer`]. Domain: any finite angle (period π).
pub fn linear_polarizer(angle: f64) -> Mueller {
    let (s, c) = (2.0 * angle).sin_cos();
    Mueller([
        [0.5, 0.5 * c, 0.5 * s, 0.0],
        [0.5 * c, 0.5 * c * c, 0.5 * c * s, 0.0],
        [0.5 * s, 0.5 * c * s, 0.5 * s * s, 0.0],
        [0.0, 0.0, 0.0, 0.0],
    ])
}

/// Ideal linear retarder, fast axis at `fast_axis_angle` from `x`, retardance `delta` (radians,
/// phase lead of the fast over the slow wave):
///
/// ```text
/// [1        0               0            0   ]
/// [0   C² + S² cos δ    CS(1 − cos δ)   −S sin δ]
/// [0   CS(1 − cos δ)    S² + C² cos δ    C sin δ]
/// [0      S sin δ         −C sin δ        cos δ ]
/// ```
///
/// with `C = cos 2θ`, `S = sin 2θ`; this is `rotator(−θ)·R₀(δ)·rotator(θ)` with the fast-axis-`x`
/// matrix `R₀ = [[1,0,0,0],[0,1,0,0],[0,0,cos δ, sin δ],[0,0,−sin δ, cos δ]]` (Collett, *Field
/// Guide*, "Linear retarder"). Jones equivalent: [`jones_linear_retarder`].
/// Example: `δ = π/2`, fast axis at 45°, horizontal input gives `S3 = +S0` (right-circular).
pub fn linear_retarder(fast_axis_angle: f64, delta: f64) -> Mueller {
    let (s, c) = (2.0 * fast_axis_angle).sin_cos();
    let (sd, cd) = delta.sin_cos();
    Mueller([
        [1.0, 0.0, 0.0, 0.0],
        [0.0, c * c + s * s * cd, c * s * (1.0 - cd), -s * sd],
        [0.0, c * s * (1.0 - cd), s * s + c * c * cd, c * sd],
        [0.0, s * sd, -c * sd, cd],
    ])
}

/// Ideal depolarizer `diag(1, 0, 0, 0)`: keeps the intensity, removes all polarization.
pub fn depolarizer() -> Mueller {
    Mueller([
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0],
    ])
}

/// Linear diattenuator aligned with the frame: **intensity** transmittances `t_x` for light
/// polarized along `x` and `t_y` along `y`:
/// `½·[[tx+ty, tx−ty, 0, 0], [tx−ty, tx+ty, 0, 0], [0, 0, 2√(tx ty), 0], [0, 0, 0, 2√(tx ty)]]`,
/// Jones `diag(√tx, √ty)` (no phase; Collett, *Field Guide*, "Diattenuator"; Goldstein ch. 5).
///
/// Domain: `t_x, t_y ∈ [0, 1]` for a passive element. Negative values are treated as `0`
/// (an amplitude transmittance cannot be imaginary for this real element).
pub fn diattenuator(t_x: f64, t_y: f64) -> Mueller {
    let tx = t_x.max(0.0);
    let ty = t_y.max(0.0);
    let a = 0.5 * (tx + ty);
    let b = 0.5 * (tx - ty);
    let c = (tx * ty).sqrt();
    Mueller([
        [a, b, 0.0, 0.0],
        [b, a, 0.0, 0.0],
        [0.0, 0.0, c, 0.0],
        [0.0, 0.0, 0.0, c],
    ])
}

/// Stokes vector of a Jones vector `[Ex, Ey]` with the formulas of the module doc
/// (Collett, *Field Guide*, "Stokes parameters" in terms of the complex amplitudes).
/// Always fully polarized (`DoP = 1` unless the field is zero).
pub fn stokes_from_jones(e: JonesVector) -> Stokes {
    let [ex, ey] = e;
    let xy = ex * ey.conj();
    Stokes([
        ex.norm_sqr() + ey.norm_sqr(),
        ex.norm_sqr() - ey.norm_sqr(),
        2.0 * xy.re,
        -2.0 * xy.im,
    ])
}

/// Mueller matrix of a (non-depolarizing) Jones matrix, `M = A (J ⊗ J*) A⁻¹` (see module doc for
/// `A` and the ordering; Goldstein, *Polarized Light*, 2nd ed., Jones–Mueller relation).
///
/// `(J ⊗ J*)[2i+j][2k+l] = J[i][k]·conj(J[j][l])`. The result is real for every `J`; the
/// imaginary parts (rounding only) are dropped. Domain: any finite `J`.
pub fn jones_to_mueller(j: Jones) -> Mueller {
    if j.iter().flatten().all(|z| z.im == 0.0) {
        return jones_to_mueller_real(j.map(|row| row.map(|z| z.re)));
    }
    // The same product with the sparsity of A written out: every row of A has two entries
    // from {±1, ±i}, so A·K combines two rows of K and ·A⁻¹ two of its columns. The terms are
    // added in the order of the dense product and the dropped ones are exact zeros, so the
    // result is bit-for-bit that of the dense form (kept as the test reference), at an eighth
    // of the complex multiplications: this runs twice per crystal event.
    let i = Complex64::new(0.0, 1.0);
    let mut kron = [[Complex64::new(0.0, 0.0); 4]; 4];
    for a in 0..2 {
        for b in 0..2 {
            for k in 0..2 {
                for l in 0..2 {
                    kron[2 * a + b][2 * k + l] = j[a][k] * j[b][l].conj();
                }
            }
        }
    }
    let k = kron;
    // T = A·K: rows S0 = c00 + c11, S1 = c00 − c11, S2 = c01 + c10, S3 = i(c01 − c10).
    let t: [[Complex64; 4]; 4] = [
        std::array::from_fn(|c| k[0][c] + k[3][c]),
        std::array::from_fn(|c| k[0][c] - k[3][c]),
        std::array::from_fn(|c| k[1][c] + k[2][c]),
        std::array::from_fn(|c| i * k[1][c] + (-i) * k[2][c]),
    ];
    // M = T·A⁻¹ with A⁻¹ = A†/2, real part.
    let mut out = [[0.0; 4]; 4];
    for (row, tr) in out.iter_mut().zip(&t) {
        row[0] = (tr[0] * 0.5 + tr[3] * 0.5).re;
        row[1] = (tr[0] * 0.5 + tr[3] * -0.5).re;
        row[2] = (tr[1] * 0.5 + tr[2] * 0.5).re;
        row[3] = (tr[1] * Complex64::new(0.0, -0.5) + tr[2] * Complex64::new(0.0, 0.5)).re;
    }
    Mueller(out)
}

/// [`jones_to_mueller`] of a real Jones matrix (an interface event whose waves all propagate
/// has real amplitudes): the same sums in real arithmetic, with the terms that vanish for real
/// `J` left out (row S3 of `A·K` is imaginary, so M is block-diagonal: the 3×3 block and M₃₃).
/// The result equals the complex form's bit for bit, up to the sign of zeros (tested).
fn jones_to_mueller_real(j: [[f64; 2]; 2]) -> Mueller {
    let mut k = [[0.0; 4]; 4];
    for a in 0..2 {
        for b in 0..2 {
            for c in 0..2 {
                for d in 0..2 {
                    k[2 * a + b][2 * c + d] = j[a][c] * j[b][d];
                }
            }
        }
    }
    let row = |t: [f64; 4]| {
        [
            t[0] * 0.5 + t[3] * 0.5,
            t[0] * 0.5 + t[3] * -0.5,
            t[1] * 0.5 + t[2] * 0.5,
            0.0,
        ]
    };
    let t = |f: fn(f64, f64) -> f64, r: usize, s: usize| -> [f64; 4] {
        [
            f(k[r][0], k[s][0]),
            f(k[r][1], k[s][1]),
            f(k[r][2], k[s][2]),
            f(k[r][3], k[s][3]),
        ]
    };
    let y = t(|a, b| a - b, 1, 2);
    Mueller([
        row(t(|a, b| a + b, 0, 3)),
        row(t(|a, b| a - b, 0, 3)),
        row(t(|a, b| a + b, 1, 2)),
        [0.0, 0.0, 0.0, y[1] * 0.5 - y[2] * 0.5],
    ])
}

/// Product of two Jones matrices `a·b` (`b` acts first).
pub fn jones_mul(a: Jones, b: Jones) -> Jones {
    let mut out = [[Complex64::new(0.0, 0.0); 2]; 2];
    for (i, row) in out.iter_mut().enumerate() {
        for (k, v) in row.iter_mut().enumerate() {
            *v = a[i][0] * b[0][k] + a[i][1] * b[1][k];
        }
    }
    out
}

/// Apply a Jones matrix to a Jones vector.
pub fn jones_apply(j: Jones, e: JonesVector) -> JonesVector {
    [
        j[0][0] * e[0] + j[0][1] * e[1],
        j[1][0] * e[0] + j[1][1] * e[1],
    ]
}

/// Jones matrix of a rotation of the reference frame by `theta` (components of a fixed field in
/// the rotated frame): `[[cos θ, sin θ], [−sin θ, cos θ]]`; its Mueller matrix is [`rotator`].
pub fn jones_rotator(theta: f64) -> Jones {
    let (s, c) = theta.sin_cos();
    [
        [Complex64::new(c, 0.0), Complex64::new(s, 0.0)],
        [Complex64::new(-s, 0.0), Complex64::new(c, 0.0)],
    ]
}

/// Jones matrix of an ideal linear polarizer at `angle`: `R(−θ)·diag(1, 0)·R(θ)`
/// `= [[cos²θ, cos θ sin θ], [cos θ sin θ, sin²θ]]`.
pub fn jones_linear_polarizer(angle: f64) -> Jones {
    let p = [
        [Complex64::new(1.0, 0.0), Complex64::new(0.0, 0.0)],
        [Complex64::new(0.0, 0.0), Complex64::new(0.0, 0.0)],
    ];
    jones_mul(jones_rotator(-angle), jones_mul(p, jones_rotator(angle)))
}

/// Jones matrix of an ideal linear retarder: `R(−θ)·diag(e^{iδ/2}, e^{−iδ/2})·R(θ)` (fast axis at
/// `θ` leads by `δ`; Collett, *Field Guide*, "Linear retarder", `exp(+iωt)` convention).
pub fn jones_linear_retarder(fast_axis_angle: f64, delta: f64) -> Jones {
    let r = [
        [
            Complex64::from_polar(1.0, 0.5 * delta),
            Complex64::new(0.0, 0.0),
        ],
        [
            Complex64::new(0.0, 0.0),
            Complex64::from_polar(1.0, -0.5 * delta),
        ],
    ];
    jones_mul(
        jones_rotator(-fast_axis_angle),
        jones_mul(r, jones_rotator(fast_axis_angle)),
    )
}

#[cfg(test)]
mod tests {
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
            (r.degree_of_polarization() - Stokes([1.0, 0.2, 0.3, -0.1]).degree_of_polarization())
                .abs()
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
}
