#!/usr/bin/env bash
# docs/time-to-clean.png: the real viewer (Xvfb) 1, 2 and 5 s after a slider change, with the
# sampler before this issue's means (uniform, caustics from the camera paths alone, one branch
# at the first facet, raw; top row) and as the viewer runs by default (adaptive, light paths,
# the first facet split, denoised while young; bottom row). Each tile is a 400×400 crop of the
# window at one screen pixel per rendered pixel. Needs xvfb, xauth, mesa-vulkan-drivers and
# imagemagick. Run from the repository root after `cargo build --release`.
set -euo pipefail
bin=target/release/gemscope
export XDG_RUNTIME_DIR
XDG_RUNTIME_DIR=$(mktemp -d)
chmod 700 "$XDG_RUNTIME_DIR"
tmp=$(mktemp -d)
export HOME="$tmp/home"
mkdir -p "$HOME"
sed 's/^\[render\]$/[render]\nsampling = "uniform"\ncaustics = "path"\nsplit_reflection = false/' scenes/tourmaline.toml > "$tmp/uniform.toml"
shot() { # out.png seconds scene [raw]; prints what was on screen
  env ${4:+SMOKE_RAW=1} SMOKE_AFTER_CHANGE=$2 SMOKE_SCREENSHOT="$1" timeout 300 \
    xvfb-run -a -s "-screen 0 1280x1024x24" "$bin" "$3" 2>/dev/null |
    sed -n 's/^smoke capture: //p' > "$1.txt"
  # The stone and the caustic under it, 1:1.
  convert "$1" -crop 400x400+530+250 +repage "$1"
}
for s in 1 2 5; do
  shot "$tmp/before-$s.png" "$s" "$tmp/uniform.toml" raw
  shot "$tmp/after-$s.png" "$s" scenes/tourmaline.toml
done
args=()
for s in 1 2 5; do
  args+=(-label "uniform, raw, $s s: $(cat "$tmp/before-$s.png.txt")" "$tmp/before-$s.png")
done
for s in 1 2 5; do
  args+=(-label "default, $s s: $(cat "$tmp/after-$s.png.txt")" "$tmp/after-$s.png")
done
montage "${args[@]}" -tile 3x2 -geometry +4+4 -font DejaVu-Sans -pointsize 14 -fill '#e0e0e0' \
  -background '#202020' docs/time-to-clean.png
echo "wrote docs/time-to-clean.png"
