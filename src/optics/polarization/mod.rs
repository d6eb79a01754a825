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
mod tests;
