#!/usr/bin/env python3
"""Issue #7's targets in one sitting: the full (spectral), auto and cheapest models of the
default scene, rounds alternated between one or more gemscope binaries.

    tools/perf/targets.py [ROUNDS] [BINARY ...]

Defaults: 6 rounds, target/release/gemscope (build it first with `cargo build --release`).
With two binaries (say an old commit's and this one's) each round runs both, so their ratios
come from the same minutes of this noisy machine. Each run is `gemscope bench
scenes/tourmaline.toml --spp 2 --json` on 2 threads; the last binary's full-model runs add
`--bound` (the kernel bound) and all its runs `--split` (one pass timed sample by sample:
the samples whose path met a stone against the others). Prints, per binary and model, the
8×8 preview and the first 800×800 1-spp pass (ms; of a fresh process, and after a restart
where the binary reports it), paths/s and segments/s, the split where measured, then the
cheapest/full ratio per round and the old/new ratios. Python standard library only.
"""
import json
import statistics as st
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCENE = str(ROOT / "scenes" / "tourmaline.toml")
MODELS = {
    "full": ["--set", "render.colour=spectral"],
    "auto": [],
    "cheap": [
        "--set", "render.polarization=off",
        "--set", "render.crystal=isotropic-mean",
        "--set", "render.absorption=isotropic",
        "--set", "render.colour=rgb",
    ],
}


def bench(binary, extra, bound, split):
    cmd = [binary, "bench", SCENE, "--spp", "2", "--threads", "2", "--json"] + extra
    if bound:
        cmd.append("--bound")
    if split:
        cmd.append("--split")
    out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    return json.loads(out[out.index("{"):])


def span(xs, fmt="{:.0f}"):
    return f"{fmt.format(min(xs))}–{fmt.format(max(xs))} (median {fmt.format(st.median(xs))})"


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 6
    bins = sys.argv[2:] or [str(ROOT / "target" / "release" / "gemscope")]
    res = {}
    for _ in range(rounds):
        for b in bins:
            for model, extra in MODELS.items():
                bound = model == "full" and b == bins[-1]
                split = b == bins[-1]
                res.setdefault((b, model), []).append(bench(b, extra, bound, split))
    for b in bins:
        print(b)
        for model in MODELS:
            js = res[(b, model)]
            restart = [j["restart_pass_ms"] for j in js if "restart_pass_ms" in j]
            print(
                f"  {model:5} preview {span([j['preview_ms'] for j in js], '{:.1f}')} ms, "
                f"first pass {span([j['first_pass_ms'] for j in js])} ms, "
                + (f"after a restart {span(restart)} ms, " if restart else "")
                + f"{st.median([j['paths_per_s'] for j in js]) / 1e6:.2f} M paths/s, "
                f"{st.median([j['segments_per_s'] for j in js]) / 1e6:.2f} M segments/s"
            )
            sp = [j["split"] for j in js if "split" in j]
            if sp:
                n = sp[0]["stone_samples"] + sp[0]["other_samples"]
                cost = [(s["stone_samples"] * s["stone_ns_per_sample"], s["other_samples"] * s["other_ns_per_sample"]) for s in sp]
                alone = [a / j["threads"] / 1e6 for (a, _), j in zip(cost, js)]
                print(
                    f"        split: {100 * sp[0]['stone_samples'] / n:.1f} % of the samples met a stone, "
                    f"{span([s['stone_ns_per_sample'] for s in sp])} ns each; the others "
                    f"{span([s['other_ns_per_sample'] for s in sp])} ns; the stone's share of the pass "
                    f"{span([100 * a / (a + o) for a, o in cost])} %; its samples alone on the threads {span(alone)} ms"
                )
        r = [c["paths_per_s"] / f["paths_per_s"] for f, c in zip(res[(b, "full")], res[(b, "cheap")])]
        print(f"  cheapest/full paths/s per round {[round(x, 2) for x in r]}, median {st.median(r):.2f}")
    fractions = [j["fraction_of_bound"] for j in res[(bins[-1], "full")] if j.get("fraction_of_bound")]
    if fractions:
        print(f"fraction of the kernel bound (full model, {bins[-1]}): {span(fractions, '{:.3f}')}")
    if len(bins) > 1:
        for model in MODELS:
            a, n = res[(bins[0], model)], res[(bins[-1], model)]
            fp = [x["first_pass_ms"] / y["first_pass_ms"] for x, y in zip(a, n)]
            tp = [y["paths_per_s"] / x["paths_per_s"] for x, y in zip(a, n)]
            print(f"{model}: first pass first/last {span(fp, '{:.2f}')}; paths/s last/first {span(tp, '{:.2f}')}")


if __name__ == "__main__":
    main()
