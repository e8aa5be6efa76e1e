#!/usr/bin/env bash
# Run inside an X server (Xvfb) in an empty folder holding scene.glb and a broken.glb, with
# AO_VIEWER_CONFIG_DIR set: opens the viewer, then only keys. Ctrl+O, type the broken file's name, Enter
# (refused: the built-in scene stays); Ctrl+O, Escape (cancelled); Ctrl+O, type scene.glb, Enter (opened);
# Ctrl+S, type a preset name, Enter (saved); Ctrl+Shift+S, type a screenshot name, Enter (saved).
set -u
viewer="$1"
"$viewer" --screenshots screenshots --size 1100x700 &
pid=$!
. "$(dirname "$0")/window_lib.sh"
ready
focus_at 300 300
dialog() { # keys to open it, then the name to type
    xdotool key "$1"; sleep 0.5
    wait_idle || { echo "not idle after $1"; kill "$pid"; exit 1; }
    xdotool key ctrl+a; sleep 0.2
    xdotool type --delay 30 "$2"; sleep 0.3
    xdotool key Return; sleep 0.5
    wait_idle || { echo "not idle after typing $2"; kill "$pid"; exit 1; }
    echo "dialog $1: $2"
}
dialog ctrl+o broken.glb
xdotool key Escape; sleep 0.5; wait_idle
xdotool key ctrl+o; sleep 0.5; wait_idle
xdotool key Escape; sleep 0.5; wait_idle
dialog ctrl+o scene.glb
dialog ctrl+s mine
dialog ctrl+shift+s view-after.png
kill "$pid"
wait "$pid" 2>/dev/null
exit 0
