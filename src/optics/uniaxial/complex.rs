//! The scalar of the interface problem ([`Amp`]: `f64` or `Complex64`) and the small 3-vector
//! helpers over it; kept apart so that the physics reads as formulas, not arithmetic.

use glam::DVec3;
use num_complex::Complex64;
use std::ops::{Add, Div, Mul, Sub, SubAssign};

/// Complex 3-vector (components x, y, z).
#[cfg(test)]
pub(super) type CVec3 = [Complex64; 3];

/// The field amplitudes' number type: `Complex64` in general, `f64` when every wave of an
/// event propagates. Then all refractive vectors N are real, so are the eigenwaves' fields
/// (module doc: E_o ∝ N × c, E_e ∝ (N·c)N − n_o²c), the boundary rows and the amplitudes, and
/// the same elimination in real arithmetic costs a quarter of the products (a complex product is
/// four real ones and two sums). Entering the stone from air is always such an event; total
/// internal reflection never is (its transmitted waves are evanescent). The real and the complex
/// solution agree to rounding (tested).
pub(super) trait Amp:
    Copy
    + From<f64>
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Mul<f64, Output = Self>
    + Div<Output = Self>
    + SubAssign
{
    const ZERO: Self;
    /// |z|².
    fn norm_sqr(self) -> f64;
    fn re(self) -> f64;
    fn conj(self) -> Self;
    /// 1/z with one real division (`Complex::inv` divides twice).
    fn inv(self) -> Self;
    fn complex(self) -> Complex64;
    /// A root of [`Medium::normal_component`]; for `f64` only propagating (real) roots.
    fn root(q: Complex64) -> Self;
}

impl Amp for f64 {
    const ZERO: Self = 0.0;
    fn norm_sqr(self) -> f64 {
        self * self
    }
    fn re(self) -> f64 {
        self
    }
    fn conj(self) -> Self {
        self
    }
    fn inv(self) -> Self {
        1.0 / self
    }
    fn complex(self) -> Complex64 {
        Complex64::new(self, 0.0)
    }
    fn root(q: Complex64) -> Self {
        q.re
    }
}

impl Amp for Complex64 {
    const ZERO: Self = Complex64::ZERO;
    fn norm_sqr(self) -> f64 {
        Complex64::norm_sqr(&self)
    }
    fn re(self) -> f64 {
        self.re
    }
    fn conj(self) -> Self {
        Complex64::conj(&self)
    }
    fn inv(self) -> Self {
        Complex64::conj(&self) * (1.0 / Complex64::norm_sqr(&self))
    }
    fn complex(self) -> Complex64 {
        self
    }
    fn root(q: Complex64) -> Self {
        q
    }
}

// Small vector helpers over [`Amp`] (bilinear dot products: no conjugation unless stated).

pub(super) fn cv<A: Amp>(v: DVec3) -> [A; 3] {
    [v.x.into(), v.y.into(), v.z.into()]
}

pub(super) fn cre<A: Amp>(a: [A; 3]) -> DVec3 {
    DVec3::new(a[0].re(), a[1].re(), a[2].re())
}

pub(super) fn cdot_r<A: Amp>(a: [A; 3], b: DVec3) -> A {
    a[0] * b.x + a[1] * b.y + a[2] * b.z
}

pub(super) fn ccross<A: Amp>(a: [A; 3], b: [A; 3]) -> [A; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub(super) fn cscale<A: Amp>(a: [A; 3], s: A) -> [A; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

pub(super) fn csub<A: Amp>(a: [A; 3], b: [A; 3]) -> [A; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Hermitian norm √(Σ|aᵢ|²).
#[cfg(test)]
pub(super) fn cnorm<A: Amp>(a: [A; 3]) -> f64 {
    cnorm_sqr(a).sqrt()
}

pub(super) fn cnorm_sqr<A: Amp>(a: [A; 3]) -> f64 {
    a[0].norm_sqr() + a[1].norm_sqr() + a[2].norm_sqr()
}

pub(super) fn cnormalize<A: Amp>(a: [A; 3]) -> [A; 3] {
    let n = cnorm_sqr(a).sqrt();
    if n > 0.0 {
        let inv = 1.0 / n;
        [a[0] * inv, a[1] * inv, a[2] * inv]
    } else {
        a
    }
}

/// Normal flux Re(E × H̃*)·ν of one plane wave (units of 1/(2Z₀)) from its tangential
/// components `[E·s, E·e₂, H̃·s, H̃·e₂]`, the rows of the boundary system: with (s, e₂, ν)
/// right-handed and orthonormal, the ν component of a cross product is
/// a_s b_e₂ − a_e₂ b_s, so Re(E_s H̃*_e₂ − E_e₂ H̃*_s). Exact, and it reuses the projections the
/// system needs instead of two more complex cross products per wave. The value is unchanged
/// when all four components change sign (as the reflected columns do).
pub(super) fn normal_flux<A: Amp>(p: [A; 4]) -> f64 {
    (p[0] * p[3].conj() - p[1] * p[2].conj()).re()
}
