#!/usr/bin/env bash
# gemscope against Mitsuba 3 on one isotropic absorbing gem (issue #7), in one command:
#   tools/mitsuba-compare/run.sh [extra arguments for compare.py, e.g. --max-spp 64]
# Makes a virtual environment under target/ (gitignored) with pinned Mitsuba, Dr.Jit and
# NumPy, installs libLLVM 19 with apt-get when it is missing and we may (Dr.Jit's LLVM
# backend loads it at run time), builds gemscope, writes the mesh, renders both, measures,
# and writes docs/mitsuba-comparison.md. About 10 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/../.."

MITSUBA_VERSION=3.9.1
DRJIT_VERSION=1.5.0
NUMPY_VERSION=2.4.6
WORK=target/mitsuba-compare
VENV=$WORK/venv

python3 -c 'import sys; sys.exit(0 if sys.version_info >= (3, 11) else 1)' ||
    { echo "needs Python >= 3.11 (tomllib)" >&2; exit 1; }
if [ ! -x "$VENV/bin/python" ]; then
    python3 -m venv "$VENV"
fi
"$VENV/bin/pip" install --quiet --disable-pip-version-check \
    "mitsuba==$MITSUBA_VERSION" "drjit==$DRJIT_VERSION" "numpy==$NUMPY_VERSION"

find_llvm() {
    for f in /usr/lib/x86_64-linux-gnu/libLLVM-19.so /usr/lib/x86_64-linux-gnu/libLLVM.so.19.1 \
             /usr/lib/llvm-19/lib/libLLVM-19.so /usr/lib/llvm-19/lib/libLLVM.so; do
        [ -e "$f" ] && { echo "$f"; return 0; }
    done
    return 1
}
if ! LLVM=$(find_llvm); then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        apt-get install -y libllvm19 >/dev/null 2>&1 ||
            { apt-get update >/dev/null && apt-get install -y libllvm19 >/dev/null; } || true
    elif command -v sudo >/dev/null && command -v apt-get >/dev/null; then
        sudo apt-get install -y libllvm19 >/dev/null || true
    fi
    LLVM=$(find_llvm) || { echo "libLLVM 19 not found: install libllvm19 (Debian/Ubuntu) or set DRJIT_LIBLLVM_PATH" >&2; LLVM=""; }
fi
if [ -n "$LLVM" ] && [ -z "${DRJIT_LIBLLVM_PATH:-}" ]; then
    export DRJIT_LIBLLVM_PATH="$LLVM"
fi

cargo build --release --locked
GEMSCOPE=target/release/gemscope
# The mesh both renderers import (committed; rewritten here so it always matches the cut code).
"$GEMSCOPE" mesh tools/mitsuba-compare/brilliant.toml --out tools/mitsuba-compare/gem.obj

# A fresh home for Dr.Jit's kernel cache (~/.drjit), so that "cold" really compiles.
rm -rf "$WORK/home"
mkdir -p "$WORK/home" "$WORK/renders"
HOME="$PWD/$WORK/home" "$VENV/bin/python" tools/mitsuba-compare/compare.py \
    --gemscope "$GEMSCOPE" \
    --scene tools/mitsuba-compare/compare.toml \
    --work "$WORK/renders" \
    --out docs/mitsuba-comparison.md \
    --command "tools/mitsuba-compare/run.sh${*:+ $*}" \
    --pairs rgb,rgb-ld,rgb-volpath,scalar-rgb,spectral,spectral-ld,spectral-polarized,spectral-polarized-ld \
    "$@"
