#!/bin/sh
# How far each gallery scene's image is from converged: renders it twice at the gallery's size
# and sample count (seeds 0 and 1) and prints RMS S-CIELAB ΔE between the two over √2, which
# is each image's own ΔE from the converged image where the error is noise (the renderer is
# unbiased). Run from the repository root after `cargo build --release`: `tools/gallery-check.sh
# [SPP]`, about twice the time of tools/gallery.sh.
set -e
g=target/release/gemscope
spp=${1:-128}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for s in scenes/*.toml; do
    name=$(basename "$s" .toml)
    for seed in 0 1; do
        "$g" render "$s" --out "$tmp/$seed.exr" --spp "$spp" --width 480 --height 360 --quiet \
            --seed $seed
    done
    de=$("$g" compare "$tmp/0.exr" "$tmp/1.exr" | awk '/RMS S-CIELAB/ {print $4}')
    echo "$name $(echo "$de" | awk '{printf "%.2f", $1 / sqrt(2)}')"
done
