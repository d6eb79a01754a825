#!/usr/bin/env python3
"""Fit the RGB -> spectrum basis of src/spectrum/rgb_basis.rs; writes src/spectrum/rgb_basis/params.rs.

Python 3 standard library only. Usage (from the crate root, about 30 s):
    python3 tools/fit_rgb_basis.py [DATA_DIR] > src/spectrum/rgb_basis/params.rs
DATA_DIR defaults to the repository's assets/data (the CIE 1931 2° observer and D65 CSVs).

Model (see the module doc of src/spectrum/rgb_basis.rs): the 360-830 nm range is cut into
segments, each owned by one RGB channel (LABELS below); the boundaries t_j are
smoothed with a C2 "smootherstep" of full width WIDTH_NM. b_c(lambda) is the sum
of the (smoothed) indicator functions of the segments owned by channel c, so the
three functions are >= 0, <= 1 and sum to 1 (a partition of unity).

Constraints: with the renderer's white light (D65 scaled to Y = 1) and the
IEC 61966-2-1 XYZ->sRGB matrix, the linear-sRGB colour of D65*b_c must be the
primary e_c (relative to the colour of D65 itself, which is (1,1,1) to 1e-4).
These are 6 independent equations (the 3 columns sum to white by construction).
There are 7 boundaries; the remaining freedom is used to minimise the
RGB-vs-spectral disagreement of exp(-5 mm * alpha) over a training grid.
Penalised Nelder-Mead, then a Gauss-Newton (minimum-norm) polish that solves
the 6 equations to ~1e-15.

The numerical conventions (1 nm sums over 360..830, linear interpolation of the
5 nm D65 table, 4-digit IEC matrix) are the same as in src/spectrum/colour.rs.
"""

import itertools
import math
import os
import sys
from pathlib import Path

# The CIE tables (see assets/data/README.md), found from this script's own location.
DEFAULT_DATA_DIR = Path(__file__).resolve().parent.parent / "assets" / "data"
DATA_DIR = sys.argv[1] if len(sys.argv) > 1 else str(DEFAULT_DATA_DIR)
R, G, B = 0, 1, 2
LABELS = [R, G, B, R, G, B, G, R]
# Starting guess for the boundaries (nm); found by an exploratory LP on 5 nm boxes
# (one-hot assignment of wavelength bins to channels under the same constraints).
T0 = [396.1, 421.8, 490.8, 494.9, 563.3, 565.6, 591.4]
WIDTH_NM = 10.0
PATH_MM = 5.0
XYZ_TO_SRGB = [
    [3.2406, -1.5372, -0.4986],
    [-0.9689, 1.8758, 0.0415],
    [0.0557, -0.2040, 1.0570],
]
REPORT = [
    (0.6, 0.05, 0.5),
    (0.05, 0.5, 0.2),
    (0.1, 0.02, 0.08),
    (0.02, 0.1, 0.05),
    (0.3, 0.3, 0.3),
    (0.2, 0.05, 0.02),
    (0.0, 0.0, 0.4),
    (0.4, 0.0, 0.0),
    (0.0, 0.4, 0.0),
]
TRAIN = list(itertools.product([0.0, 0.1, 0.25, 0.5], repeat=3)) + REPORT


def load(name):
    rows = []
    with open(os.path.join(DATA_DIR, name), encoding="utf-8") as f:
        for line in f:
            line = line.strip()
            if not line or line.startswith("#") or line[0].isalpha():
                continue
            rows.append([float(x) for x in line.split(",")])
    return rows


CMF = load("cie1931_2deg_1nm.csv")
D65T = load("cie_d65_5nm.csv")
LAM = [r[0] for r in CMF]


def d65(lam):
    i, r = divmod(int(lam) - 300, 5)
    if r == 0:
        return D65T[i][1]
    return D65T[i][1] + (D65T[i + 1][1] - D65T[i][1]) * (r / 5.0)


def mat_vec(m, v):
    return [sum(m[i][j] * v[j] for j in range(3)) for i in range(3)]


Y_INT = sum(r[2] for r in CMF)
D65_Y = sum(d65(r[0]) * r[2] for r in CMF)
K_D65 = Y_INT / D65_Y
# linear-sRGB contribution of each 1 nm sample of the normalised D65 light
A_RAW = []
for r in CMF:
    w = K_D65 * d65(r[0]) / Y_INT
    A_RAW.append(mat_vec(XYZ_TO_SRGB, [w * r[1], w * r[2], w * r[3]]))
WHITE = [sum(a[k] for a in A_RAW) for k in range(3)]
A = [[a[k] / WHITE[k] for k in range(3)] for a in A_RAW]


def smootherstep(x):
    x = min(1.0, max(0.0, x))
    return x * x * x * (x * (x * 6.0 - 15.0) + 10.0)


def basis_table(ts):
    out = []
    for lam in LAM:
        b = [0.0, 0.0, 0.0]
        h_prev = 1.0
        for j, lab in enumerate(LABELS):
            h_next = smootherstep((lam - ts[j]) / WIDTH_NM + 0.5) if j < len(ts) else 0.0
            b[lab] += max(0.0, h_prev - h_next)
            h_prev = h_next
        out.append(b)
    return out


def residual(ts):
    S = basis_table(ts)
    res = []
    for c in (R, G):
        for k in range(3):
            v = sum(A[i][k] * S[i][c] for i in range(len(LAM)))
            res.append(v - (1.0 if k == c else 0.0))
    return res, S


def errors(S, tset):
    worst, ss = 0.0, 0.0
    for c in tset:
        out = [0.0, 0.0, 0.0]
        for i in range(len(LAM)):
            b = S[i]
            t = math.exp(-PATH_MM * (b[0] * c[0] + b[1] * c[1] + b[2] * c[2]))
            for k in range(3):
                out[k] += A[i][k] * t
        for k in range(3):
            e = abs(out[k] - math.exp(-PATH_MM * c[k]))
            worst = max(worst, e)
            ss += e * e
    return worst, math.sqrt(ss / (3 * len(tset)))


def objective(ts, mu):
    if ts[0] < 360 or ts[-1] > 830 or any(b <= a for a, b in zip(ts, ts[1:])):
        return 1e9
    res, S = residual(ts)
    worst, rms = errors(S, TRAIN)
    return worst + rms + mu * math.sqrt(sum(x * x for x in res))


def nelder_mead(f, x0, step, iters):
    n = len(x0)
    pts = [list(x0)] + [[x0[j] + (step if j == i else 0.0) for j in range(n)] for i in range(n)]
    vals = [f(p) for p in pts]
    for _ in range(iters):
        order = sorted(range(n + 1), key=lambda i: vals[i])
        pts = [pts[i] for i in order]
        vals = [vals[i] for i in order]
        cen = [sum(p[i] for p in pts[:-1]) / n for i in range(n)]
        xr = [2 * cen[i] - pts[-1][i] for i in range(n)]
        fr = f(xr)
        if fr < vals[0]:
            xe = [3 * cen[i] - 2 * pts[-1][i] for i in range(n)]
            fe = f(xe)
            pts[-1], vals[-1] = (xe, fe) if fe < fr else (xr, fr)
        elif fr < vals[-2]:
            pts[-1], vals[-1] = xr, fr
        else:
            xc = [0.5 * (cen[i] + pts[-1][i]) for i in range(n)]
            fc = f(xc)
            if fc < vals[-1]:
                pts[-1], vals[-1] = xc, fc
            else:
                for j in range(1, n + 1):
                    pts[j] = [0.5 * (pts[0][i] + pts[j][i]) for i in range(n)]
                    vals[j] = f(pts[j])
    i = min(range(n + 1), key=lambda i: vals[i])
    return pts[i]


def solve(m, rhs):
    n = len(rhs)
    a = [m[i][:] + [rhs[i]] for i in range(n)]
    for i in range(n):
        p = max(range(i, n), key=lambda q: abs(a[q][i]))
        a[i], a[p] = a[p], a[i]
        for q in range(n):
            if q != i:
                f = a[q][i] / a[i][i]
                a[q] = [a[q][c] - f * a[i][c] for c in range(n + 1)]
    return [a[i][n] / a[i][i] for i in range(n)]


def polish(ts):
    ts = list(ts)
    for _ in range(30):
        res, _ = residual(ts)
        if math.sqrt(sum(x * x for x in res)) < 1e-14:
            break
        jac = []  # jac[a][k] = d res_k / d t_a
        for a in range(len(ts)):
            tp = list(ts)
            tp[a] += 1e-5
            rp, _ = residual(tp)
            jac.append([(rp[k] - res[k]) / 1e-5 for k in range(6)])
        gram = [[sum(jac[a][i] * jac[a][k] for a in range(len(ts))) for k in range(6)] for i in range(6)]
        y = solve(gram, [-x for x in res])
        ts = [ts[a] + sum(jac[a][k] * y[k] for k in range(6)) for a in range(len(ts))]
    return ts


def main():
    ts = T0
    for mu in (1.0, 10.0, 100.0):
        ts = nelder_mead(lambda t: objective(t, mu), ts, 4.0, 350)
    ts = polish(ts)
    res, S = residual(ts)
    worst_r, rms_r = errors(S, REPORT)
    worst_t, rms_t = errors(S, TRAIN)
    w = print
    w("//! Fitted parameters of the RGB basis. **Generated by `tools/fit_rgb_basis.py` — do not edit.**")
    w("//!")
    w(f"//! Fit quality at generation time (linear sRGB, {PATH_MM} mm path, D65 light, 1 nm sums):")
    w(f"//! max |spectral - exp(-d*rgb)| = {worst_r:.4f} (rms {rms_r:.4f}) over the report triples,")
    w(f"//! {worst_t:.4f} (rms {rms_t:.4f}) over the training grid {{0, 0.1, 0.25, 0.5}}^3 /mm;")
    w(f"//! primary-reproduction residual {math.sqrt(sum(x * x for x in res)):.1e}.")
    w("")
    w("/// Channel (0 = R, 1 = G, 2 = B) owning each segment, in order of increasing wavelength.")
    w(f"pub(super) const SEGMENT_CHANNEL: [usize; {len(LABELS)}] = {LABELS};")
    w("")
    w("/// Segment boundaries in nm (centres of the smoothed transitions).")
    w(f"pub(super) const BOUNDARIES_NM: [f64; {len(ts)}] = [")
    for t in ts:
        w(f"    {t!r},")
    w("];")
    w("")
    w("/// Full width in nm of each smootherstep transition.")
    w(f"pub(super) const TRANSITION_WIDTH_NM: f64 = {WIDTH_NM!r};")


if __name__ == "__main__":
    main()
