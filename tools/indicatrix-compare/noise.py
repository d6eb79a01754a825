#!/usr/bin/env python3
"""RGB noise of renders against a longer render of the same renderer, as a person sees it.

usage: noise.py REFERENCE.png REF_SPP NESTED IMAGE.png SPP

Both PNGs are decoded from sRGB to linear display values; over the stone's pixels (where the
reference is brighter than 1 % of white) the noise is the RMS difference over the reference's
mean, every channel alike. The reference's own noise is taken out: NESTED = 1 when the image's
samples are the first SPP of the reference's (Indicatrix seeds a sample by its index), so
image − reference = (1 − SPP/REF_SPP)(image − the rest); 0 when the two are independent.
Prints the image's own relative RMS noise.
"""
import sys

import numpy as np
from PIL import Image


def linear(path):
    v = np.asarray(Image.open(path).convert("RGB"), dtype=np.float64) / 255.0
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)


def main():
    ref_path, ref_spp, nested, img_path, spp = sys.argv[1:6]
    ref, img = linear(ref_path), linear(img_path)
    ref_spp, spp, nested = float(ref_spp), float(spp), nested == "1"
    mask = ref.mean(axis=2) > 0.01
    diff2 = ((img - ref)[mask] ** 2).mean()
    # E[diff²] = σ²(1 − n/N) nested, σ²(1 + n/N) independent (σ² ∝ 1/spp).
    share = spp / ref_spp
    var = diff2 / (1.0 - share) if nested else diff2 / (1.0 + share)
    print(f"{np.sqrt(var) / ref[mask].mean():.5f}")


main()
