#!/usr/bin/env python3
"""gemscope against Mitsuba 3 on one isotropic absorbing gem (issue #7).

Run through `tools/mitsuba-compare/run.sh`, which makes the virtual environment this needs
(mitsuba, numpy) and builds gemscope. Both renderers get the same scene, read from one TOML
file: the same triangle mesh (`gemscope mesh` writes the stone exactly as gemscope renders
it), index, absorption, uniform dome, camera, pixel filter and bounce limit.

Method. For each pair (gemscope model, Mitsuba variant):
  1. a reference per renderer at high spp, as two independent halves (different seeds), so
     the reference's own noise is known: rel. RMSE(mean of halves, truth) ~ RMSE(h1 - h2) / 2;
  2. renders at doubling spp, gemscope and Mitsuba interleaved (same moment, same load on
     this shared machine), each timed; Mitsuba warm (kernels compiled) and cold (warm plus
     the one-off tracing and JIT compilation of a fresh process, measured on its first
     render with an empty kernel cache);
  3. error = relative RMSE of linear RGB against the renderer's own reference and, as a
     cross-check, against the other renderer's; time to a common error level by log-log
     interpolation; the ratio Mitsuba time / gemscope time there.

Error metric: rel. RMSE = sqrt(mean over pixels and channels of (x - r)^2) / mean(r), the
definition of gemscope's `accuracy::metrics::rel_rmse` (one global normaliser).

Mitsuba's scene is written from its documented plugin parameters (mitsuba.readthedocs.io,
"Plugin reference": `perspective`, `hdrfilm`, `box`, `independent`, `constant`, `obj`,
`dielectric`, `homogeneous`, `volpath`, `volpathmis`); no Mitsuba code is copied.
"""

import argparse
import datetime
import json
import math
import os
import platform
import re
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

import drjit as dr
import mitsuba as mi

THREADS = 2


def log(msg):
    print(f"[{time.strftime('%H:%M:%S')}] {msg}", flush=True)


# ---------------------------------------------------------------------------------------
# The scene, read once, given to both renderers.


def read_scene(path):
    with open(path, "rb") as f:
        s = tomllib.load(f)
    r, cam = s["render"], s["camera"]
    if s.get("floor") is not None or s.get("lighting", {}).get("softbox"):
        sys.exit(f"{path}: the comparison needs no floor and no softboxes")
    dome = s["lighting"]["dome"]
    if dome.get("model") != "iso" or dome.get("ground") != dome.get("zenith"):
        sys.exit(f"{path}: the dome must be ISO with ground = zenith (a uniform dome)")
    if dome.get("head_shadow_deg", 10.0) != 0.0:
        sys.exit(f"{path}: head_shadow_deg must be 0 (Mitsuba's constant emitter has none)")
    if cam.get("projection", "perspective") != "perspective":
        sys.exit(f"{path}: perspective camera only")
    gems = s["gem"]
    if len(gems) != 1:
        sys.exit(f"{path}: exactly one stone")
    m = gems[0]["material"]
    if "n" not in m or "alpha_per_mm" not in m:
        sys.exit(f"{path}: the stone must be isotropic (`n`, `alpha_per_mm`)")
    return {
        "width": r["width"],
        "height": r["height"],
        "max_depth": r["max_depth"],
        "position": cam["position_mm"],
        "look_at": cam.get("look_at_mm", [0.0, 0.0, 0.0]),
        "up": cam.get("up", [0.0, 0.0, 1.0]),
        "fov": cam.get("fov_deg", 30.0),
        "n": m["n"],
        "alpha": m["alpha_per_mm"],
        "radiance": dome["zenith"],
    }


def mitsuba_scene(sc, obj, integrator="volpathmis", sampler="independent"):
    """The comparison scene as a Mitsuba 3 dictionary.

    Camera: `perspective` with `fov_axis = "y"` (gemscope's fov_deg is vertical), looking
    from `position` at `look_at` with `up`; `box` filter (gemscope draws each sample
    uniformly over the pixel's square); `independent` sampler (gemscope's samples are
    independent in every dimension but the wavelengths and the first three branch choices,
    which follow a per-pixel Owen-scrambled Sobol' sequence), or `ldsampler` (Mitsuba's
    low-discrepancy sampler, stratified in every dimension, the wavelengths included) for
    the pairs that say so. Light: `constant` emitter (uniform radiance on the sphere of
    directions) = gemscope's ISO dome with ground = zenith. Stone: the mesh with flat face
    normals, a `dielectric` interface (int_ior = n, ext_ior = 1: gemscope's outside is
    vacuum/air of index 1; Mitsuba's default ext_ior is air, 1.000277) enclosing a
    `homogeneous` medium with albedo 0 (pure absorber) and sigma_t = alpha in 1/mm, the
    scene being in mm; Beer-Lambert T = exp(-sigma_t d) (docs/physics.md section 2).
    `volpathmis` integrator (the volumetric path tracer with spectral MIS: `volpath` samples
    free flights with one randomly chosen channel's sigma_t and weights the others by the
    ratio of transmittances, which with alpha = 0.30 vs 0.03 /mm gives fireflies: on this
    scene its pixels reach 47 where volpathmis stays below 2), with max_depth equal to
    gemscope's: in both, max_depth = 1 sees only the
    directly visible light, and a path of k interface events collects the dome when k <
    max_depth (gemscope: its loop traces at most max_depth segments; Mitsuba: "longest path
    depth", 1 = directly visible emitters).
    """
    return {
        "type": "scene",
        "integrator": {"type": integrator, "max_depth": sc["max_depth"]},
        "sensor": {
            "type": "perspective",
            "fov": sc["fov"],
            "fov_axis": "y",
            "to_world": mi.ScalarTransform4f().look_at(
                origin=sc["position"], target=sc["look_at"], up=sc["up"]
            ),
            "sampler": {"type": sampler},
            "film": {
                "type": "hdrfilm",
                "width": sc["width"],
                "height": sc["height"],
                "rfilter": {"type": "box"},
                "pixel_format": "rgb",
            },
        },
        "env": {"type": "constant", "radiance": {"type": "rgb", "value": sc["radiance"]}},
        "gem": {
            "type": "obj",
            "filename": str(obj),
            "face_normals": True,
            "bsdf": {"type": "dielectric", "int_ior": sc["n"], "ext_ior": 1.0},
            "interior": {
                "type": "homogeneous",
                "albedo": 0.0,
                "sigma_t": {"type": "rgb", "value": sc["alpha"]},
                "scale": 1.0,
            },
        },
    }


# ---------------------------------------------------------------------------------------
# Renderers.


class Gemscope:
    def __init__(self, exe, scene, work, sets):
        self.exe, self.scene, self.work, self.sets = exe, scene, work, sets

    def render(self, spp, seed, tag):
        out = self.work / f"gemscope-{tag}.exr"
        cmd = [str(self.exe), "render", str(self.scene), "--spp", str(spp), "--seed", str(seed)]
        cmd += ["--threads", str(THREADS), "--out", str(out)]
        for s in self.sets:
            cmd += ["--set", s]
        t0 = time.perf_counter()
        p = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if p.returncode != 0:
            sys.exit(f"gemscope failed: {' '.join(cmd)}\n{p.stderr}")
        m = re.search(r"spp, ([0-9.]+) s,", p.stderr)
        if not m:
            sys.exit(f"cannot read gemscope's render time from: {p.stderr}")
        img = np.array(mi.Bitmap(str(out)), dtype=np.float64)[:, :, :3]
        return img, float(m.group(1)), wall


class Mitsuba:
    """One Mitsuba variant, in this process. Passes of at most `max_pass` spp (memory: the
    LLVM backend keeps one lane per sample), accumulated."""

    def __init__(self, variant, sc, obj, integrator, max_pass=64, sampler="independent"):
        t0 = time.perf_counter()
        mi.set_variant(variant)
        dr.set_thread_count(THREADS)
        self.scene = mi.load_dict(mitsuba_scene(sc, obj, integrator, sampler))
        self.integrator, self.sampler = integrator, sampler
        self.load_s = time.perf_counter() - t0
        self.variant, self.max_pass = variant, max_pass
        # The first render of the process traces the kernel and compiles it with LLVM (the
        # kernel cache under $HOME/.drjit is empty: run.sh gives this process a fresh home);
        # the same call again runs the compiled kernel. The difference is the one-off JIT
        # cost; later calls (other spp, other seeds) reuse the kernel, as the warm and cold
        # columns of the sweep show.
        _, first = self._pass(1, 1)
        _, again = self._pass(1, 1)
        self.first_s, self.jit_s = first, max(first - again, 0.0)

    def _pass(self, spp, seed):
        t0 = time.perf_counter()
        img = mi.render(self.scene, spp=spp, seed=seed)
        arr = np.array(img, dtype=np.float64)
        return arr, time.perf_counter() - t0

    def render(self, spp, seed, repeat=True):
        """(image, cold seconds, warm seconds): cold is the first call for these passes in
        this process, warm the identical call again with kernels compiled (`repeat`; else
        warm = cold)."""
        passes = [self.max_pass] * (spp // self.max_pass) + (
            [spp % self.max_pass] if spp % self.max_pass else []
        )
        acc, cold, warm = 0.0, 0.0, 0.0
        for i, n in enumerate(passes):
            s = seed * 1000 + i
            a, tc = self._pass(n, s)
            _, tw = self._pass(n, s) if repeat else (None, tc)
            acc = acc + a * n
            cold += tc
            warm += tw
        return acc / spp, cold, warm


def rel_rmse(x, ref):
    return float(np.sqrt(np.mean((x - ref) ** 2)) / np.mean(ref))


def time_at(rows, err_key, time_key, target):
    """Log-log interpolation of time against error at `target` (None if not bracketed)."""
    pts = sorted((r[err_key], r[time_key]) for r in rows if r[err_key] > 0 and r[time_key] > 0)
    for (e0, t0), (e1, t1) in zip(pts, pts[1:]):
        if e0 <= target <= e1:
            if e1 == e0:
                return t0
            f = (math.log(target) - math.log(e0)) / (math.log(e1) - math.log(e0))
            return math.exp(math.log(t0) + f * (math.log(t1) - math.log(t0)))
    return None


def efficiency(rows, err_key, time_key, min_spp):
    """Median of error^2 x time over the renders of at least `min_spp` (constant for an
    unbiased Monte Carlo estimator once fixed costs are small: variance ~ 1/time)."""
    v = sorted(r[err_key] ** 2 * r[time_key] for r in rows if r["spp"] >= min_spp)
    return v[len(v) // 2] if v else None


def save_png(img, path):
    mi.util.write_bitmap(str(path), mi.Bitmap(np.ascontiguousarray(img, dtype=np.float32)))


# ---------------------------------------------------------------------------------------


def references(name, g, m, ref_spp):
    """Each renderer's reference as four quarters, interleaved (gemscope, Mitsuba, gemscope,
    ...): the halves (quarters 1+2, 3+4) give the reference's noise, and each adjacent pair
    of quarters one measurement of the time per sample ratio under the same load."""
    log(f"{name}: references ({ref_spp} spp each, as four interleaved quarters)")
    q = ref_spp // 4
    gs, ms, gt, mt = [], [], [], []
    for k in range(4):
        img, t, _ = g.render(q, 9001 + k, f"{name}-ref-{k}")
        gs.append(img)
        gt.append(t)
        img, t, _ = m.render(q, 9001 + k, repeat=False)
        ms.append(img)
        mt.append(t)
    g1, g2 = 0.5 * (gs[0] + gs[1]), 0.5 * (gs[2] + gs[3])
    m1, m2 = 0.5 * (ms[0] + ms[1]), 0.5 * (ms[2] + ms[3])
    ratios = sorted(b / a for a, b in zip(gt, mt))
    return g1, g2, sum(gt), m1, m2, sum(mt), 0.5 * (ratios[1] + ratios[2])


def compare(pair, g, m, sc, args, work, cached):
    name = pair["name"]
    ref_name = pair.get("refs_of", name)
    if ref_name not in cached:
        cached[ref_name] = references(ref_name, g, m, pair.get("ref_spp", args.ref_spp))
    g1, g2, gts, m1, m2, mts, time_ratio = cached[ref_name]
    gref, mref = 0.5 * (g1 + g2), 0.5 * (m1 + m2)
    save_png(gref, work / f"{name}-gemscope-ref.png")
    save_png(mref, work / f"{name}-mitsuba-ref.png")
    # gemscope | Mitsuba | 4 x (Mitsuba - gemscope) + 0.5, for looking at them side by side.
    diff = np.clip(4.0 * (mref - gref) + 0.5, 0.0, 1.0)
    save_png(np.concatenate([gref, mref, diff], axis=1), work / f"{name}-side-by-side.png")
    np.save(work / f"{name}-gemscope-ref.npy", gref)
    np.save(work / f"{name}-mitsuba-ref.npy", mref)
    refs = {
        "gemscope_ref_noise": rel_rmse(g1, g2) / 2,
        "mitsuba_ref_noise": rel_rmse(m1, m2) / 2,
        "refs_of": ref_name,
        "ref_spp": int(pair.get("ref_spp", args.ref_spp)),
        "gemscope_ref_s": gts,
        "ref_time_ratio": time_ratio,
        "mitsuba_ref_s": mts,
        "cross_rel_rmse": rel_rmse(mref, gref),
        "gemscope_mean": gref.mean(axis=(0, 1)).tolist(),
        "mitsuba_mean": mref.mean(axis=(0, 1)).tolist(),
        "mean_rel_diff": float(mref.mean() / gref.mean() - 1.0),
    }
    # Where the stone is (the reference differs from the plain dome): the cross-check there.
    # Taken from the first comparison's reference (RGB: its background is exactly the dome's
    # radiance, while spectral renders are noisy there too) and kept for the others.
    stone = cached.setdefault(
        "stone", np.any(np.abs(gref - np.asarray(sc["radiance"])) > 1e-3, axis=2))
    refs["stone_pixels"] = int(stone.sum())
    refs["cross_rel_rmse_stone"] = rel_rmse(mref[stone], gref[stone])
    refs["mean_rel_diff_stone"] = float(mref[stone].mean() / gref[stone].mean() - 1.0)
    refs["channel_rel_diff_stone"] = (mref[stone].mean(axis=0) / gref[stone].mean(axis=0) - 1.0).tolist()
    log(f"{name}: references agree to {refs['cross_rel_rmse']:.4f} rel. RMSE "
        f"(noise {refs['gemscope_ref_noise']:.4f} / {refs['mitsuba_ref_noise']:.4f}), "
        f"mean {refs['mean_rel_diff']:+.4f}")
    rows_g, rows_m = [], []
    # Mitsuba's ldsampler takes only square powers of two (it rounds 8 up to 16, 32 to 64),
    # so its pairs sweep 1, 4, 16, 64, 256; the others every power of two up to max_spp.
    if pair.get("sampler") == "ldsampler":
        sweep = [4 ** k for k in range(5)]
    else:
        sweep = [2 ** k for k in range(20) if 2 ** k <= pair.get("max_spp", args.max_spp)]
    for spp in sweep:
        seed = 100 + spp
        # `rounds` interleaved repetitions of the same renders (same seeds, same images);
        # the time is the fastest round, the least disturbed by the other work on this
        # shared machine. Mitsuba's first call of each spp is kept apart (`1st call`); its
        # warm time is the fastest of the later ones.
        gts, gws, mws = [], [], []
        for k in range(args.rounds):
            gi, gt, gw = g.render(spp, seed, f"{name}-{spp}")
            mimg, tcall, _ = m.render(spp, seed, repeat=False)
            gts.append(gt)
            gws.append(gw)
            if k == 0:
                mc = tcall
            if k > 0 or args.rounds == 1:
                mws.append(tcall)
        gt, gw, mw = min(gts), min(gws), min(mws)
        # Error against the own reference with that reference's noise taken out in quadrature
        # (independent noise adds in variance), so that it estimates the error against truth.
        eg, em = rel_rmse(gi, gref), rel_rmse(mimg, mref)
        rows_g.append({"spp": spp, "time": gt, "wall": gw, "err_raw": eg,
                       "err_own": math.sqrt(max(eg ** 2 - refs["gemscope_ref_noise"] ** 2, 0.0)),
                       "err_other": rel_rmse(gi, mref)})
        rows_m.append({"spp": spp, "time": mw, "cold": mw + m.jit_s, "first_call": mc,
                       "err_raw": em,
                       "err_own": math.sqrt(max(em ** 2 - refs["mitsuba_ref_noise"] ** 2, 0.0)),
                       "err_other": rel_rmse(mimg, gref)})
        log(f"{name} {spp:5} spp: gemscope {gt:7.3f} s err {rows_g[-1]['err_own']:.4f} | "
            f"mitsuba warm {mw:7.3f} s 1st call {mc:7.3f} s err {rows_m[-1]['err_own']:.4f}")
    # Common error level: the smallest error both sweeps reach (the larger of the two final
    # errors). Each renderer's time there is interpolated (log-log) between its renders of
    # at least 8 spp, where fixed costs no longer dominate; when the level lies above that
    # range (the other renderer converges much more slowly), it comes from the renderer's
    # fitted efficiency instead, t = c / error^2 with c = median of error^2 x time over the
    # renders of >= 16 spp (Monte Carlo error ~ 1/sqrt(time)), and is marked "fit".
    target = max(rows_g[-1]["err_own"], rows_m[-1]["err_own"])
    eff_g = efficiency(rows_g, "err_own", "time", 16)
    eff_m = efficiency(rows_m, "err_own", "time", 16)
    eff_mc = efficiency(rows_m, "err_own", "cold", 16)
    fitted = []

    def at(rows, key, c, who):
        t = time_at([r for r in rows if r["spp"] >= 8], "err_own", key, target)
        if t is None and c:
            fitted.append(who)
            t = c / target ** 2
        return t

    tg = at(rows_g, "time", eff_g, "gemscope")
    tm = at(rows_m, "time", eff_m, "Mitsuba")
    tmc = at(rows_m, "cold", eff_mc, "Mitsuba cold")
    # Third estimate, from the long reference renders (halves interleaved): time per sample
    # there, times the one-sample variance sigma^2 = median over the sweep of err^2 x spp.
    def sigma2(rows):
        v = sorted(r["err_own"] ** 2 * r["spp"] for r in rows if r["spp"] >= 16)
        return v[len(v) // 2] if v else None
    ref_spp = refs["ref_spp"]
    # (Time per sample ratio: the median over the four interleaved pairs of quarters.)
    ref_eff_g = sigma2(rows_g) if sigma2(rows_g) else None
    ref_eff_m = sigma2(rows_m) * refs["ref_time_ratio"] if sigma2(rows_m) else None
    if ref_name != name:
        ref_eff_m = None  # the references were rendered by another variant
    return {
        "name": name, "label": pair["label"], "variant": m.variant, "integrator": m.integrator,
        "sampler": m.sampler, "sets": pair["sets"],
        "mitsuba_load_s": m.load_s, "mitsuba_jit_s": m.jit_s,
        "mitsuba_first_s": m.first_s, "refs": refs, "gemscope": rows_g, "mitsuba": rows_m,
        "target_err": target, "t_gemscope": tg, "t_mitsuba_warm": tm, "t_mitsuba_cold": tmc,
        "ratio_warm": (tm / tg) if tg and tm else None,
        "ratio_cold": (tmc / tg) if tg and tmc else None,
        "eff_gemscope": eff_g, "eff_mitsuba": eff_m,
        "eff_ratio": (eff_m / eff_g) if eff_g and eff_m else None,
        "ref_eff_ratio": (ref_eff_m / ref_eff_g) if ref_eff_g and ref_eff_m else None,
        "rounds": args.rounds, "fitted": fitted,
        "sigma2_gemscope": sigma2(rows_g), "sigma2_mitsuba": sigma2(rows_m),
    }


def grey_check(sc, obj, args, work, gemscope, scene_path, spp):
    """Spectral references with a grey absorption (every channel the mean of the scene's):
    both renderers then absorb the same at every wavelength (gemscope's basis and Mitsuba's
    RGB upsampling both turn a grey triple into a flat spectrum), so what is left between
    them is the spectral transport itself, without the choice of RGB-to-spectrum upsampling."""
    grey = [sum(sc["alpha"]) / 3.0] * 3
    sc = dict(sc, alpha=grey)
    alpha = "[" + ",".join(repr(a) for a in grey) + "]"
    out = {"alpha": grey, "spp": spp}
    for mode, variant, integrator, pol in [
        ("unpolarized", "llvm_ad_spectral", "volpathmis", "off"),
    ]:
        g = Gemscope(gemscope, scene_path, work,
                     ["render.colour=spectral", f"render.polarization={pol}",
                      f"gem.0.material.alpha_per_mm={alpha}"])
        m = Mitsuba(variant, sc, obj, integrator)
        g1, g2, _, m1, m2, _, _ = references(f"grey-{mode}", g, m, spp)
        gref, mref = 0.5 * (g1 + g2), 0.5 * (m1 + m2)
        stone = args.stone
        out[mode] = {
            "variant": variant, "integrator": integrator,
            "cross": rel_rmse(mref, gref), "cross_stone": rel_rmse(mref[stone], gref[stone]),
            "noise_g": rel_rmse(g1, g2) / 2, "noise_m": rel_rmse(m1, m2) / 2,
            "channel_stone": (mref[stone].mean(axis=0) / gref[stone].mean(axis=0) - 1).tolist(),
            "mean_stone": float(mref[stone].mean() / gref[stone].mean() - 1),
            "background": (mref[~stone].mean(axis=0) / gref[~stone].mean(axis=0) - 1).tolist(),
        }
        diff = np.clip(4.0 * (mref - gref) + 0.5, 0.0, 1.0)
        save_png(np.concatenate([gref, mref, diff], axis=1), work / f"grey-{mode}-side-by-side.png")
        log(f"grey {mode}: stone mean {out[mode]['mean_stone']:+.4f}, channels "
            f"{out[mode]['channel_stone']}, cross {out[mode]['cross_stone']:.4f}")
    return out


def fmt(v, spec=".3f"):
    return "—" if v is None else format(v, spec)


def report(results, meta, path):
    L = []
    L.append("# gemscope against Mitsuba 3")
    L.append("")
    L.append("Generated by `tools/mitsuba-compare/run.sh` (issue #7): do not edit by hand, rerun "
             "it. Numbers from one run on a shared, noisy machine; the two renderers were run "
             "interleaved (one gemscope render, then the Mitsuba render of the same spp, "
             f"{results[0]['rounds']} rounds, fastest round kept), so the ratios are more "
             "trustworthy than the absolute times.")
    L.append("")
    L.append(f"- command: `{meta['command']}`")
    L.append(f"- date: {meta['date']}")
    L.append(f"- machine: {meta['machine']}")
    L.append(f"- threads: {THREADS} for both (gemscope `--threads {THREADS}`, Dr.Jit "
             f"`set_thread_count({THREADS})`)")
    L.append(f"- versions: {meta['gemscope_version']} (commit {meta['commit']}); Mitsuba "
             f"{mi.__version__}, Dr.Jit {dr.__version__}, LLVM from `{meta['llvm']}`; "
             f"Python {platform.python_version()}")
    L.append("")
    L.append("## Scene")
    L.append("")
    sc = meta["scene"]
    L.append(f"[`tools/mitsuba-compare/compare.toml`](../tools/mitsuba-compare/compare.toml): "
             f"the round brilliant of `brilliant.toml` as a mesh "
             f"([`gem.obj`](../tools/mitsuba-compare/gem.obj), {meta['mesh']}), "
             f"n = {sc['n']} isotropic, absorption α = {sc['alpha']} /mm (linear-sRGB channels), "
             f"no floor, a uniform dome of radiance {sc['radiance']} (gemscope ISO dome with "
             f"ground = zenith and no head shadow; Mitsuba `constant`), perspective camera at "
             f"{sc['position']} looking at {sc['look_at']}, vertical fov {sc['fov']}° (Mitsuba "
             f"`fov_axis = \"y\"`), {sc['width']}×{sc['height']}, box pixel filter, "
             f"independent samples (except gemscope's wavelengths and first three branch "
             f"choices, a per-pixel Owen-scrambled Sobol' sequence, and Mitsuba's `ldsampler` "
             f"where stated), max_depth {sc['max_depth']} in both (the same count: 1 = only the light "
             f"seen directly; a path of k interface events reaches the dome if k < max_depth).")
    L.append("")
    L.append("Mitsuba gets the stone exactly as gemscope renders it (`gemscope mesh compare.toml "
             "--out gem-world.obj`, scene mm, flat face normals), a `dielectric` interface "
             "(int_ior = n, ext_ior = 1) around a `homogeneous` medium of albedo 0 and σ_t = α, "
             "rendered by `volpathmis` (its volumetric path tracer with spectral MIS), or by "
             "`volpath` where stated (the polarized variant, which volpathmis refuses, and one "
             "extra RGB table). Mitsuba realises Beer–Lambert absorption by sampling a "
             "free-flight distance and ending the path at an absorption (the medium's albedo is "
             "0), gemscope multiplies by e^(−α·d) along each segment: both are unbiased, the "
             "second has less variance.")
    L.append("")
    L.append("Error = relative RMSE of linear RGB, sqrt(mean (x − r)²) / mean(r) over all pixels "
             "and channels (gemscope's `rel_rmse`), against the renderer's own reference (two "
             "independent halves) and, as a cross-check, against the other's. Times "
             "are render times (gemscope: its printed render time, without process start, scene "
             "load and EXR writing; wall time of the whole process also listed; Mitsuba: "
             "`mi.render` and the copy to NumPy). Mitsuba *warm* = the same call repeated with "
             "its kernels compiled; *cold* = warm plus the one-off tracing and LLVM compilation "
             "of a fresh process (measured per variant on its first render, with an empty "
             "kernel cache). Scene loading in Mitsuba is listed separately.")
    L.append("")
    for r in results:
        refs = r["refs"]
        L.append(f"## {r['label']}")
        L.append("")
        L.append(f"gemscope `{' '.join('--set ' + s for s in r['sets'])}` against Mitsuba "
                 f"`{r['variant']}`, integrator `{r['integrator']}`, sampler "
                 f"`{r.get('sampler', 'independent')}`. Mitsuba's scene load "
                 f"{r['mitsuba_load_s']:.2f} s; its first render (1 spp, empty kernel cache) "
                 f"{r['mitsuba_first_s']:.2f} s, of which {r['mitsuba_jit_s']:.2f} s is the "
                 f"one-off tracing and JIT compilation (first call minus the same call again).")
        L.append("")
        L.append("References: gemscope mean RGB "
                 f"({', '.join(f'{v:.4f}' for v in refs['gemscope_mean'])}), Mitsuba "
                 f"({', '.join(f'{v:.4f}' for v in refs['mitsuba_mean'])}): mean differs by "
                 f"{100 * refs['mean_rel_diff']:+.2f} % over the image, "
                 f"{100 * refs['mean_rel_diff_stone']:+.2f} % over the {refs['stone_pixels']} stone "
                 f"pixels (per channel {', '.join(f'{100 * v:+.2f} %' for v in refs['channel_rel_diff_stone'])}); "
                 f"per-pixel rel. RMSE between the two references {refs['cross_rel_rmse']:.4f} "
                 f"(stone pixels only: {refs['cross_rel_rmse_stone']:.4f}), against their own "
                 f"noise {refs['gemscope_ref_noise']:.4f} (gemscope) and "
                 f"{refs['mitsuba_ref_noise']:.4f} (Mitsuba). Reference render times: gemscope "
                 f"{refs['gemscope_ref_s']:.1f} s, Mitsuba {refs['mitsuba_ref_s']:.1f} s "
                 f"({refs['ref_spp']} spp each"
                 + (f", shared with the {refs['refs_of']} comparison: Mitsuba's is rendered by "
                    f"that comparison's variant and sampler, an unbiased reference all the same"
                    if refs['refs_of'] != r['name'] else "") + ").")
        L.append("")
        L.append("| spp | gemscope s | (wall s) | error | (raw) | vs Mitsuba ref | Mitsuba warm s | cold s | 1st call s | error | (raw) | vs gemscope ref |")
        L.append("| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
        for a, b in zip(r["gemscope"], r["mitsuba"]):
            L.append(f"| {a['spp']} | {a['time']:.3f} | {a['wall']:.3f} | {a['err_own']:.4f} | "
                     f"{a['err_raw']:.4f} | {a['err_other']:.4f} | {b['time']:.3f} | "
                     f"{b['cold']:.3f} | {b['first_call']:.3f} | {b['err_own']:.4f} | "
                     f"{b['err_raw']:.4f} | "
                     f"{b['err_other']:.4f} |")
        L.append("")
        L.append("*error*: against the renderer's own reference with that reference's noise "
                 "removed in quadrature, sqrt(raw² − noise²); *raw*: as measured. Mitsuba *warm*: "
                 "the render with its kernel compiled; *cold* = warm + the one-off JIT time above "
                 "(what a fresh process pays for its first image); *1st call*: the first call at "
                 "that spp, as measured (it reuses the kernel: spp and seed do not recompile).")
        L.append("")
        how = ("log–log interpolation between the renders of ≥ 8 spp" + (
            f"; from the fitted efficiency for {', '.join(r['fitted'])}, whose renders of ≥ 8 "
            "spp are all below this error" if r["fitted"] else ""))
        L.append(f"At the common error {r['target_err']:.4f} ({how}): gemscope "
                 f"{fmt(r['t_gemscope'])} s, Mitsuba {fmt(r['t_mitsuba_warm'])} s warm, "
                 f"{fmt(r['t_mitsuba_cold'])} s cold: **Mitsuba / gemscope = "
                 f"{fmt(r['ratio_warm'], '.2f')} (warm), {fmt(r['ratio_cold'], '.2f')} (cold)**. "
                 f"From error² × time over the renders of ≥ 16 spp (the efficiency of each "
                 f"estimator): Mitsuba / gemscope = {fmt(r['eff_ratio'], '.2f')}; from the "
                 f"one-sample variances of the sweep (σ² = median of error² × spp over ≥ 16 spp: "
                 f"{r['sigma2_gemscope']:.4g} and {r['sigma2_mitsuba']:.4g}, a ratio of "
                 f"{r['sigma2_mitsuba'] / r['sigma2_gemscope']:.2f}) and the time per sample of "
                 f"the long reference renders (Mitsuba / gemscope = {refs['ref_time_ratio']:.3f}, "
                 f"median of four interleaved pairs): {fmt(r['ref_eff_ratio'], '.2f')}.")
        L.append("")
        L.append(f"![gemscope reference]({meta['png_dir']}/{r['name']}-gemscope-ref.png) "
                 f"![Mitsuba reference]({meta['png_dir']}/{r['name']}-mitsuba-ref.png)"
                 if meta.get("png_dir_in_docs") else
                 f"(Reference images, not committed: `{meta['work']}/{r['name']}-gemscope-ref.png` "
                 f"and `…-mitsuba-ref.png`.)")
        L.append("")
    grey = meta.get("grey")
    if grey:
        u = grey["unpolarized"]
        L.append("## Spectral colour: grey absorption")
        L.append("")
        L.append("The spectral references differ in colour where light crossed the stone (above). "
                 "Both renderers take α per linear-sRGB channel and must turn it into α(λ): "
                 "gemscope through its smooth RGB basis (`spectrum::rgb_basis`), Mitsuba through "
                 "its own RGB-to-spectrum upsampling; T = e^(−α(λ)·d) is far from linear in α, "
                 "so different spectra with the same RGB give different colours after a long "
                 "path. With a grey absorption α = "
                 f"{grey['alpha'][0]:.3f} /mm in every channel (a flat spectrum in both), "
                 f"spectral, unpolarized, {grey['spp']} spp each (`{u['variant']}`, "
                 f"`{u['integrator']}`): the stone's mean differs by "
                 f"{100 * u['mean_stone']:+.2f} % (per channel "
                 f"{', '.join(f'{100 * v:+.2f} %' for v in u['channel_stone'])}), per-pixel rel. "
                 f"RMSE over the stone {u['cross_stone']:.4f} (whole image {u['cross']:.4f}, noise "
                 f"{u['noise_g']:.4f} and {u['noise_m']:.4f}); the dome seen directly (the "
                 f"background, a white D65 radiance 1 in both) differs by "
                 f"{', '.join(f'{100 * v:+.2f} %' for v in u['background'])} (R, G, B).")
        L.append("")
    L.append("## Verdict")
    L.append("")
    L.append("Issue #7 asks that gemscope reach the same error in at most a third of Mitsuba's "
             "time, i.e. Mitsuba / gemscope ≥ 3. Of the three estimates, the last (one-sample "
             "variances × the time per sample of the long reference renders, timed in "
             "interleaved quarters) is the least sensitive to the load of a shared machine: it "
             "times long renders of both at the same moments. The first compares the renders "
             "that reach the common error, which can differ in length several times over (a "
             "short gemscope render against a long Mitsuba one, say), and a loaded machine "
             "slows long renders more than short ones; the second mixes both. A target is "
             "called met only when all three clear it.")
    L.append("")
    for r in results:
        est = [v for v in (r["ratio_warm"], r["eff_ratio"], r["ref_eff_ratio"]) if v]
        verdict = ("met" if est and min(est) >= 3.0 else
                   "not met" if not est or max(est) < 3.0 else
                   "not shown: the estimates straddle 3")
        L.append(f"- {r['label']}: Mitsuba / gemscope = {fmt(r['ratio_warm'], '.2f')} at the "
                 f"common error with Mitsuba's kernels warm ({fmt(r['ratio_cold'], '.2f')} cold), "
                 f"{fmt(r['eff_ratio'], '.2f')} and {fmt(r['ref_eff_ratio'], '.2f')} from the "
                 f"two efficiency estimates: **{verdict}**.")
    L.append("")
    path.write_text("\n".join(L) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gemscope", required=True, type=Path)
    ap.add_argument("--scene", required=True, type=Path)
    ap.add_argument("--work", required=True, type=Path)
    ap.add_argument("--out", required=True, type=Path)
    ap.add_argument("--ref-spp", type=int, default=2048)
    ap.add_argument("--max-spp", type=int, default=128)
    ap.add_argument("--rounds", type=int, default=3, help="interleaved timing rounds per spp")
    ap.add_argument("--grey-spp", type=int, default=512,
                    help="spp of the grey-absorption spectral check (0: skip it)")
    ap.add_argument("--command", default="tools/mitsuba-compare/run.sh")
    ap.add_argument("--pairs", default="rgb,spectral-polarized")
    args = ap.parse_args()
    work = args.work
    work.mkdir(parents=True, exist_ok=True)
    sc = read_scene(args.scene)
    obj = work / "gem-world.obj"
    p = subprocess.run([str(args.gemscope), "mesh", str(args.scene), "--out", str(obj)],
                       capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(p.stderr)
    mesh = re.search(r"\((.*)\)", p.stdout).group(1)
    log(f"mesh: {mesh}")
    pairs = {
        "rgb": {"name": "rgb", "label": "RGB, unpolarized: gemscope against Mitsuba llvm_ad_rgb",
                "variant": "llvm_ad_rgb",
                "sets": ["render.colour=rgb", "render.polarization=off"]},
        "scalar-rgb": {"name": "scalar-rgb",
                       "label": "RGB, unpolarized: gemscope against Mitsuba scalar_rgb",
                       "variant": "scalar_rgb",
                       "sets": ["render.colour=rgb", "render.polarization=off"],
                       "refs_of": "rgb", "max_spp": 32},
        "rgb-volpath": {"name": "rgb-volpath",
                        "label": "RGB, unpolarized: gemscope against Mitsuba llvm_ad_rgb with `volpath`",
                        "variant": "llvm_ad_rgb", "integrator": "volpath",
                        "sets": ["render.colour=rgb", "render.polarization=off"],
                        "refs_of": "rgb", "max_spp": 64},
        "spectral": {"name": "spectral",
                     "label": "Spectral, unpolarized: gemscope against Mitsuba llvm_ad_spectral",
                     "variant": "llvm_ad_spectral",
                     "sets": ["render.colour=spectral", "render.polarization=off"],
                     "ref_spp": 1024},
        # Mitsuba's volpathmis refuses polarized variants ("does not support polarized
        # mode"): volpath is the only volumetric path tracer there.
        "spectral-polarized": {"name": "spectral-polarized",
                               "label": "Spectral, polarized: gemscope against Mitsuba llvm_ad_spectral_polarized",
                               "variant": "llvm_ad_spectral_polarized", "integrator": "volpath",
                               "sets": ["render.colour=spectral", "render.polarization=on"],
                               "ref_spp": 1024},
        # gemscope stratifies each pixel's wavelengths and first branch choices (an
        # Owen-scrambled Sobol' sequence per pixel), so every model is also run against
        # Mitsuba's own stratified sampler: low-discrepancy in every dimension. Same
        # references (both unbiased).
        "rgb-ld": {"name": "rgb-ld",
                   "label": "RGB, unpolarized: gemscope against Mitsuba llvm_ad_rgb with `ldsampler`",
                   "variant": "llvm_ad_rgb", "sampler": "ldsampler",
                   "sets": ["render.colour=rgb", "render.polarization=off"],
                   "refs_of": "rgb"},
        "spectral-ld": {"name": "spectral-ld",
                        "label": "Spectral, unpolarized: gemscope against Mitsuba llvm_ad_spectral with `ldsampler`",
                        "variant": "llvm_ad_spectral", "sampler": "ldsampler",
                        "sets": ["render.colour=spectral", "render.polarization=off"],
                        "refs_of": "spectral", "ref_spp": 1024},
        "spectral-polarized-ld": {"name": "spectral-polarized-ld",
                                  "label": "Spectral, polarized: gemscope against Mitsuba llvm_ad_spectral_polarized with `ldsampler`",
                                  "variant": "llvm_ad_spectral_polarized", "integrator": "volpath",
                                  "sampler": "ldsampler",
                                  "sets": ["render.colour=spectral", "render.polarization=on"],
                                  "refs_of": "spectral-polarized", "ref_spp": 1024},
    }
    results, cached = [], {}
    for key in args.pairs.split(","):
        pair = pairs[key]
        g = Gemscope(args.gemscope, args.scene, work, pair["sets"])
        m = Mitsuba(pair["variant"], sc, obj, pair.get("integrator", "volpathmis"),
                    sampler=pair.get("sampler", "independent"))
        results.append(compare(pair, g, m, sc, args, work, cached))
        (work / "results.json").write_text(json.dumps(results, indent=1))
    grey = None
    if args.grey_spp > 0:
        args.stone = cached["stone"]
        grey = grey_check(sc, obj, args, work, args.gemscope, args.scene, args.grey_spp)
        (work / "grey.json").write_text(json.dumps(grey, indent=1))
    version = subprocess.run([str(args.gemscope), "--version"], capture_output=True,
                             text=True).stdout.strip()
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                           capture_output=True, text=True).stdout.strip()
    cpu = "unknown CPU"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    meta = {
        "command": args.command,
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "machine": f"{cpu}, {os.cpu_count()} cores visible, {platform.system()} "
                   f"{platform.release()}",
        "gemscope_version": version,
        "commit": commit + (" + uncommitted changes" if dirty else ""),
        "llvm": os.environ.get("DRJIT_LIBLLVM_PATH", "Dr.Jit's default search"),
        "scene": sc, "mesh": mesh, "grey": grey,
        "work": os.path.relpath(work), "png_dir": "", "png_dir_in_docs": False,
    }
    report(results, meta, args.out)
    log(f"wrote {args.out}")


if __name__ == "__main__":
    main()
