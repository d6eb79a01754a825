#!/bin/bash
# Instructions per path of a gemscope binary on the default scene, deterministic (unlike
# timings on this shared machine): cachegrind counts a 200×200 single-thread render at 3 spp
# and at 1 spp; their difference over the 80 000 paths between them cancels scene setup and
# image output. Needs valgrind (apt-get install valgrind).
#
#   tools/perf/instructions.sh [BINARY] [--set KEY=VALUE ...]
#   tools/perf/instructions.sh target/release/gemscope --set render.colour=spectral
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin=${1:-$root/target/release/gemscope}
[ $# -gt 0 ] && shift
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
count() {
    valgrind --tool=cachegrind --cache-sim=no --cachegrind-out-file=/dev/null "$bin" render \
        "$root/scenes/tourmaline.toml" --width 200 --height 200 --threads 1 --quiet \
        --out "$out/ir.png" --spp "$1" "${@:2}" 2>&1 | awk '/I *refs/ {gsub(",", "", $4); print $4}'
}
one=$(count 1 "$@")
three=$(count 3 "$@")
echo "$(( (three - one) / 80000 )) instructions per path"
