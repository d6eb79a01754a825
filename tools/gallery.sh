#!/bin/sh
# Renders every image of docs/gallery.md (480×360; 128 spp, more where 128 leaves an image
# grainier than RMS S-CIELAB ΔE 1 by tools/gallery-check.sh). Run from the repository root
# after `cargo build --release`; about twenty minutes on two cores.
set -e
g=target/release/gemscope
out=docs/gallery
mkdir -p "$out"
# Samples per pixel of a scene's images: the check gave 1.62 for the calcite rhomb and 1.19
# for the diamond at 128 spp, every other scene 0.07–0.73; error falls as 1/√spp.
spp() {
    case "$1" in
    calcite-rhomb) echo 512 ;;
    diamond) echo 256 ;;
    *) echo 128 ;;
    esac
}
for s in scenes/*.toml; do
    name=$(basename "$s" .toml)
    "$g" render "$s" --out "$out/$name.png" --spp "$(spp "$name")" --width 480 --height 360 --quiet
done
for scene in calcite-plate calcite-rhomb; do
    for p in 0 90; do
        "$g" render "scenes/$scene.toml" --out "$out/$scene-pol$p.png" --spp "$(spp "$scene")" \
            --width 480 --height 360 --quiet --set camera.polarizer_deg=$p
    done
done
# The optic figures: a tilted axis, and the compensator on a negative and a positive crystal.
"$g" render scenes/conoscope-calcite.toml --out "$out/conoscope-calcite-tilted.png" --spp 128 \
    --width 480 --height 360 --quiet --set gem.0.material.axis_polar_deg=6
for scene in conoscope-calcite conoscope-quartz; do
    "$g" render "scenes/$scene.toml" --out "$out/$scene-red.png" --spp 128 --width 480 \
        --height 360 --quiet --set instrument.compensator=first-order-red
done
"$g" render assets/meshes/star-prism.obj --out "$out/star-prism-mesh.png" --spp 128 --width 480 \
    --height 360 --quiet
