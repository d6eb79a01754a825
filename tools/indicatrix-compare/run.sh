#!/usr/bin/env bash
# gemscope against Indicatrix on the dispersive diamond of diamond-iso.toml: the seconds each
# takes to 2 % RGB noise over the stone (noise.py), at 256×256 on 2 threads, measured in one
# run. Needs the peer's render CLI (`cargo install indicatrix-worker --features worker`) and
# its scene (README.md: its own example `write_pgo_scene`, edited to this scene's values).
#
# usage: tools/indicatrix-compare/run.sh INDICATRIX_WORKER SCENE.json OUT_DIR [SPP] [REF_SPP]
set -euo pipefail
ix=$1 scene=$2 out=$3 spp=${4:-64} ref=${5:-512}
here=$(cd "$(dirname "$0")" && pwd)
gs=${GEMSCOPE:-$here/../../target/release/gemscope}
mkdir -p "$out"
secs() { local t0 t1; t0=$(date +%s.%N); "$@" >/dev/null 2>&1; t1=$(date +%s.%N); calc "$t1 - $t0"; }
calc() { python3 -c "print($1)"; }
ixr() { "$ix" render --scene "$scene" --width 256 --height 256 --threads 2 --only-cpu --samples "$1" --out "$2"; }
gsr() { # spp out seed [--set KEY=VALUE …]
    local spp=$1 png=$2 seed=$3; shift 3
    "$gs" render "$here/diamond-iso.toml" --threads 2 --spp "$spp" -o "$png" --seed "$seed" \
        --set 'render.sampling="uniform"' "$@"
}
ixr "$ref" "$out/ix-ref.png"
gsr "$ref" "$out/gs-ref.png" 1
printf '%-34s %8s %8s %10s\n' renderer seconds noise "s to 2 %"
row() { # name seconds image nested reference
    local n; n=$(python3 "$here/noise.py" "$5" "$ref" "$4" "$3" "$spp")
    printf '%-34s %8.2f %8.4f %10.2f\n' "$1" "$2" "$n" "$(calc "$2 * ($n / 0.02) ** 2")"
}
t=$(secs ixr "$spp" "$out/ix.png"); row "indicatrix 0.9" "$t" "$out/ix.png" 1 "$out/ix-ref.png"
for k in 1 4; do
    t=$(secs gsr "$spp" "$out/gs$k.png" 2 --set "render.wavelength_paths=$k")
    row "gemscope, wavelength_paths = $k" "$t" "$out/gs$k.png" 0 "$out/gs-ref.png"
done
# gemscope's auto model keeps the polarization here (the stone's reflections change its
# colour by several per cent); the unpolarized row is that choice's price.
t=$(secs gsr "$spp" "$out/gs4u.png" 2 --set 'render.polarization="off"')
row "gemscope, 4, unpolarized" "$t" "$out/gs4u.png" 0 "$out/gs-ref.png"
