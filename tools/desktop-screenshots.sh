#!/usr/bin/env bash
# The screenshots of docs/desktop.md: the window at two sizes (the image renders at the size it
# is shown), the desktop's Open dialog through the XDG desktop portal and through zenity (rfd's
# fallback), and gemscope's own Open window where no dialog service answers. Needs xvfb,
# xauth, mesa-vulkan-drivers, xdotool, imagemagick, zenity, dbus, xdg-desktop-portal and
# xdg-desktop-portal-gtk. Run from the repository root after `cargo build --release`.
set -euo pipefail
bin=$PWD/target/release/gemscope
export XDG_RUNTIME_DIR
XDG_RUNTIME_DIR=$(mktemp -d)
chmod 700 "$XDG_RUNTIME_DIR"
tmp=$(mktemp -d)
export HOME="$tmp/home" GEMSCOPE_CONFIG_DIR="$tmp/config"
mkdir -p "$HOME"
display=:92
Xvfb $display -screen 0 1920x1080x24 >/dev/null 2>&1 &
xvfb=$!
trap 'kill $xvfb 2>/dev/null || true' EXIT
export DISPLAY=$display
sleep 1

window() { xdotool search --sync --name '^gemscope' | head -n 1; }
# Keys through XTEST to the focused window (winit ignores synthetic events sent to a window).
press() { xdotool windowfocus --sync "$(window)"; xdotool key "$1"; }
fresh() { rm -f "$GEMSCOPE_CONFIG_DIR/viewer.toml"; }
grab() { # out.png: the whole screen, cropped to the window
  local w geometry
  w=$(window)
  geometry=$(xdotool getwindowgeometry --shell "$w")
  eval "$geometry"
  import -window root -crop "${WIDTH}x${HEIGHT}+${X}+${Y}" +repage "$1"
}

# Two window sizes: the status line names the rendered size.
"$bin" >/dev/null 2>&1 &
viewer=$!
sleep 8
xdotool windowsize "$(window)" 1500 700
sleep 25
grab docs/desktop-wide.png
xdotool windowsize "$(window)" 760 1000
sleep 25
grab docs/desktop-tall.png
kill $viewer
wait $viewer 2>/dev/null || true

# gemscope's own Open window (no dialog service).
fresh
GEMSCOPE_NO_NATIVE_DIALOGS=1 "$bin" >/dev/null 2>&1 &
viewer=$!
sleep 8
press ctrl+o
sleep 2
xdotool type --delay 50 "scenes/pear.toml"
sleep 2
grab docs/desktop-open-own.png
kill $viewer
wait $viewer 2>/dev/null || true

# zenity's file chooser: no session bus, so no portal; rfd falls back to zenity.
fresh
env -u DBUS_SESSION_BUS_ADDRESS "$bin" >/dev/null 2>&1 &
viewer=$!
sleep 8
press ctrl+o
sleep 6
import -window root -crop 1920x1080+0+0 +repage docs/desktop-open-zenity.png
pkill -f zenity || true
kill $viewer
wait $viewer 2>/dev/null || true

# The XDG desktop portal (its GTK backend) on a session bus of its own.
fresh
cat > "$tmp/portal.sh" <<EOF
XDG_CURRENT_DESKTOP=GNOME /usr/libexec/xdg-desktop-portal-gtk >/dev/null 2>&1 &
sleep 1
XDG_CURRENT_DESKTOP=GNOME /usr/libexec/xdg-desktop-portal >/dev/null 2>&1 &
sleep 2
PATH=/nonexistent "$bin" >/dev/null 2>&1 &
sleep 8
w=\$(xdotool search --sync --name '^gemscope' | head -n 1)
xdotool windowfocus --sync "\$w"
xdotool key ctrl+o
sleep 6
import -window root -crop 1920x1080+0+0 +repage docs/desktop-open-portal.png
EOF
XDG_CURRENT_DESKTOP=GNOME dbus-run-session -- bash "$tmp/portal.sh"
pkill -f xdg-desktop-portal || true
pkill -f target/release/gemscope || true
echo "desktop screenshots written to docs/"
