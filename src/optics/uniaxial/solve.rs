//! The linear solves of the interface problem: general 4×4 elimination with partial pivoting, and
//! the closed-form eliminations when one medium is isotropic: pure algebra, kept apart from the
//! physics that builds the system.

use super::complex::Amp;

/// Relative pivot size below which the 4×4 interface system is reported as singular.
const PIVOT_EPS: f64 = 1e-13;

/// Gaussian elimination with partial pivoting for M x = b, two right-hand sides.
pub(super) fn solve4<A: Amp>(mut m: [[A; 4]; 4], mut b: [[A; 4]; 2]) -> Option<[[A; 4]; 2]> {
    // Squared moduli throughout: |z|² orders pivots like |z| and avoids `hypot` (a hot spot).
    let scale2 = m
        .iter()
        .flatten()
        .map(|z| z.norm_sqr())
        .fold(0.0_f64, f64::max);
    if !scale2.is_finite() || scale2 <= 0.0 {
        return None;
    }
    for col in 0..4 {
        let piv = (col..4)
            .max_by(|&i, &j| m[i][col].norm_sqr().total_cmp(&m[j][col].norm_sqr()))
            .unwrap_or(col);
        let p2 = m[piv][col].norm_sqr();
        if p2.is_nan() || p2 <= PIVOT_EPS * PIVOT_EPS * scale2 {
            return None;
        }
        m.swap(col, piv);
        for rhs in b.iter_mut() {
            rhs.swap(col, piv);
        }
        for r in col + 1..4 {
            let f = m[r][col] / m[col][col];
            let pivot_row = m[col];
            for (dst, v) in m[r].iter_mut().zip(pivot_row).skip(col) {
                *dst -= f * v;
            }
            for rhs in b.iter_mut() {
                let v = rhs[col];
                rhs[r] -= f * v;
            }
        }
    }
    for rhs in b.iter_mut() {
        for r in (0..4).rev() {
            let mut acc = rhs[r];
            for c in r + 1..4 {
                acc -= m[r][c] * rhs[c];
            }
            rhs[r] = acc / m[r][r];
        }
    }
    Some(b)
}

/// [`solve4`] for a system one of whose media is isotropic, with its two columns `[js, jp]`
/// (the s and the p wave of [`mode_pair`]) eliminated in closed form.
///
/// An isotropic s wave (E = s) has no E·e₂ and no H̃·s component, and a p wave
/// (E = N × s / n, H̃ = −n s) no E·s and no H̃·e₂ one (module doc: the boundary rows are E·s,
/// E·e₂, H̃·s, H̃·e₂). So the s unknown enters only rows 0 and 3 and the p unknown only rows 1
/// and 2; a cross-multiplied difference of each pair of rows removes it, which leaves a 2×2
/// system for the crystal's two waves ([`solve2`]); the isotropic amplitudes follow from the
/// row with the larger coefficient ([`back_substitute`]). Only the first `columns`
/// right-hand sides are solved (the others stay zero, as they are for a crystal eigenwave's
/// single column). Those zeros are exact in exact arithmetic only, so the coefficients that
/// are zero up to rounding are dropped: the answers agree with [`solve4`]'s to rounding
/// (tested). It takes about 650 instructions per call where the general elimination took
/// about 1 650 (a full-model path lost 1 000 of its 15 500); the interface problem was the
/// largest single cost of a full-model render (docs/performance.md, "Throughput per model").
pub(super) fn solve_isotropic_block<A: Amp>(
    m: &[[A; 4]; 4],
    b: &[[A; 4]; 2],
    columns: usize,
    [js, jp]: [usize; 2],
) -> Option<[[A; 4]; 2]> {
    let [ja, jb] = match js {
        0 => [2, 3],
        _ => [0, 1],
    };
    // The one row left of the pair (r0, r1) that isotropic unknown j enters, with j removed.
    let pair = |j: usize, r0: usize, r1: usize| {
        let (c0, c1) = (m[r0][j], m[r1][j]);
        // c1·row r0 − c0·row r1 has no column-j term.
        let row = |k: usize| c1 * m[r0][k] - c0 * m[r1][k];
        let rhs = |c: usize| c1 * b[c][r0] - c0 * b[c][r1];
        ([row(ja), row(jb)], [rhs(0), rhs(1)])
    };
    let (row_s, rhs_s) = pair(js, 0, 3);
    let (row_p, rhs_p) = pair(jp, 1, 2);
    let crystal = solve2([row_s, row_p], [rhs_s, rhs_p], columns)?;
    let mut x = [[A::ZERO; 4]; 2];
    for (c, out) in x.iter_mut().enumerate().take(columns) {
        let [xa, xb] = crystal[c];
        out[ja] = xa;
        out[jb] = xb;
        let rest = |r: usize| b[c][r] - m[r][ja] * xa - m[r][jb] * xb;
        out[js] = back_substitute([m[0][js], m[3][js]], |i| rest([0, 3][i]));
        out[jp] = back_substitute([m[1][jp], m[2][jp]], |i| rest([1, 2][i]));
    }
    Some(x)
}

/// The 2×2 system `rows · [xa, xb] = rhs[c]` (c < `columns`) by partial pivoting on the first
/// column, with [`solve4`]'s singularity test; reciprocals taken once (a complex division is
/// two real ones).
pub(super) fn solve2<A: Amp>(
    [row_s, row_p]: [[A; 2]; 2],
    [rhs_s, rhs_p]: [[A; 2]; 2],
    columns: usize,
) -> Option<[[A; 2]; 2]> {
    let scale2 = [row_s[0], row_s[1], row_p[0], row_p[1]]
        .iter()
        .map(|z| z.norm_sqr())
        .fold(0.0_f64, f64::max);
    if !scale2.is_finite() || scale2 <= 0.0 {
        return None;
    }
    let (top, bottom, rhs_top, rhs_bottom) = if row_s[0].norm_sqr() >= row_p[0].norm_sqr() {
        (row_s, row_p, rhs_s, rhs_p)
    } else {
        (row_p, row_s, rhs_p, rhs_s)
    };
    let tiny = |z: A| {
        let z2 = z.norm_sqr();
        z2.is_nan() || z2 <= PIVOT_EPS * PIVOT_EPS * scale2
    };
    if tiny(top[0]) {
        return None;
    }
    let inv_top = top[0].inv();
    let f = bottom[0] * inv_top;
    let d = bottom[1] - f * top[1];
    if tiny(d) {
        return None;
    }
    let inv_d = d.inv();
    let mut x = [[A::ZERO; 2]; 2];
    for (c, out) in x.iter_mut().enumerate().take(columns) {
        let xb = (rhs_bottom[c] - f * rhs_top[c]) * inv_d;
        out[0] = (rhs_top[c] - top[1] * xb) * inv_top;
        out[1] = xb;
    }
    Some(x)
}

/// An isotropic unknown from whichever of its two rows has the larger coefficient:
/// `coefficients[i] · x = rest(i)`.
pub(super) fn back_substitute<A: Amp>(coefficients: [A; 2], rest: impl Fn(usize) -> A) -> A {
    let i = usize::from(coefficients[0].norm_sqr() < coefficients[1].norm_sqr());
    rest(i) * coefficients[i].inv()
}
