#!/usr/bin/env python3
"""Generate src/spectrum/cie_tables.rs from the CIE CSV files in assets/data.

Python 3 standard library only. The numeric fields are copied verbatim (as
text) from the CSV files, so no value is re-rounded; the header comment lines
(provenance) are copied into the generated module doc.

Usage (from the crate root):
    python3 tools/gen_cie_tables.py [DATA_DIR] > src/spectrum/cie_tables.rs
DATA_DIR defaults to the repository's assets/data (found from this script's own
location, so the working directory does not matter for it; see
assets/data/README.md). The output is already in rustfmt's
layout, so `cargo fmt` leaves it unchanged (the generated file can be
diffed against a fresh run).
"""

import os
import sys
from pathlib import Path

DEFAULT_DATA_DIR = Path(__file__).resolve().parent.parent / "assets" / "data"
DATA_DIR = sys.argv[1] if len(sys.argv) > 1 else str(DEFAULT_DATA_DIR)
CMF_FILE = "cie1931_2deg_1nm.csv"
D65_FILE = "cie_d65_5nm.csv"


def read_csv(path, ncols):
    provenance, header, rows = [], None, []
    with open(path, encoding="utf-8") as f:
        for raw in f:
            line = raw.strip()
            if not line:
                continue
            if line.startswith("#"):
                provenance.append(line.lstrip("#").strip())
                continue
            fields = [x.strip() for x in line.split(",")]
            if header is None:
                header = fields
                continue
            if len(fields) != ncols:
                raise SystemExit(f"{path}: bad row {line!r}")
            for x in fields:
                float(x)  # validate: every field must parse as a number
            rows.append(fields)
    return provenance, header, rows


def check_grid(path, rows, start, step, end):
    lams = [float(r[0]) for r in rows]
    expect = [start + i * step for i in range(len(lams))]
    if lams != expect or lams[-1] != end:
        raise SystemExit(f"{path}: wavelengths are not {start}:{step}:{end} nm")


def lit(x):
    """A Rust f64 literal with the CSV's own digits."""
    if any(c in x for c in ".eE"):
        return x
    return x + ".0"


def aligned(items):
    """Table rows with trailing `// <lambda> nm` comments aligned as rustfmt aligns them."""
    width = max(len(code) for code, _ in items)
    return [f"    {code.ljust(width)} // {lam} nm" for code, lam in items]


def main():
    cmf_path = os.path.join(DATA_DIR, CMF_FILE)
    d65_path = os.path.join(DATA_DIR, D65_FILE)
    cmf_prov, cmf_head, cmf = read_csv(cmf_path, 4)
    d65_prov, d65_head, d65 = read_csv(d65_path, 2)
    check_grid(cmf_path, cmf, 360.0, 1.0, 830.0)
    check_grid(d65_path, d65, 300.0, 5.0, 830.0)

    out = []
    w = out.append
    w("//! CIE 1931 2° standard-observer colour-matching functions and CIE standard")
    w("//! illuminant D65, embedded as `f64` tables.")
    w("//!")
    w("//! **Generated file — do not edit.** Produced by `tools/gen_cie_tables.py` from")
    w(f"//! `assets/data/{CMF_FILE}` and `assets/data/{D65_FILE}`;")
    w("//! every number is the CSV's text copied verbatim.")
    w("//!")
    w("//! Standards: CIE 15:2004 *Colorimetry*, 3rd ed.; ISO 11664-1 (CIE 1931")
    w("//! observer) and ISO 11664-2 (D65). See also docs/physics.md §7.")
    w("//!")
    w(f"//! Provenance, copied from the header of `{CMF_FILE}`:")
    w("//!")
    for p in cmf_prov:
        w(f"//! > {p}")
    w("//!")
    w(f"//! Provenance, copied from the header of `{D65_FILE}`:")
    w("//!")
    for p in d65_prov:
        w(f"//! > {p}")
    w("")
    w("/// First wavelength of [`CIE1931_2DEG`] in nm.")
    w(f"pub const CMF_LAMBDA_MIN: f64 = {lit(cmf[0][0])};")
    w("/// Last wavelength of [`CIE1931_2DEG`] in nm.")
    w(f"pub const CMF_LAMBDA_MAX: f64 = {lit(cmf[-1][0])};")
    w("/// Wavelength step of [`CIE1931_2DEG`] in nm.")
    w("pub const CMF_STEP: f64 = 1.0;")
    w("/// Number of rows of [`CIE1931_2DEG`].")
    w(f"pub const CMF_LEN: usize = {len(cmf)};")
    w("")
    w(f"/// CIE 1931 2° colour-matching functions `[x̄, ȳ, z̄]` at 1 nm steps,")
    w("/// row `i` is `CMF_LAMBDA_MIN + i` nm (columns of the CSV: "
      + ", ".join(f"`{h}`" for h in cmf_head[1:]) + ").")
    w("pub const CIE1931_2DEG: [[f64; 3]; CMF_LEN] = [")
    for line in aligned([(f"[{lit(r[1])}, {lit(r[2])}, {lit(r[3])}],", r[0]) for r in cmf]):
        w(line)
    w("];")
    w("")
    w("/// First wavelength of [`D65`] in nm.")
    w(f"pub const D65_LAMBDA_MIN: f64 = {lit(d65[0][0])};")
    w("/// Last wavelength of [`D65`] in nm.")
    w(f"pub const D65_LAMBDA_MAX: f64 = {lit(d65[-1][0])};")
    w("/// Wavelength step of [`D65`] in nm.")
    w("pub const D65_STEP: f64 = 5.0;")
    w("/// Number of entries of [`D65`].")
    w(f"pub const D65_LEN: usize = {len(d65)};")
    w("")
    w("/// CIE standard illuminant D65, relative spectral power (S(560 nm) = 100),")
    w(f"/// 5 nm steps; entry `i` is `D65_LAMBDA_MIN + 5 i` nm (CSV column `{d65_head[1]}`).")
    w("pub const D65: [f64; D65_LEN] = [")
    for line in aligned([(f"{lit(r[1])},", r[0]) for r in d65]):
        w(line)
    w("];")
    sys.stdout.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
