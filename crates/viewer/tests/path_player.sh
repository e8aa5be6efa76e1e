#!/usr/bin/env bash
# Run inside an X server (Xvfb, 1200x800) in an empty folder: the Camera path section driven by the mouse
# and keys alone. Two keys (the start, then after an orbit), Play, Pause (the viewer must go idle: a path
# that kept playing renders every frame), a file name typed into the section's field, Save, and a
# screenshot (F12) after the pause.
set -u
viewer="$1"
"$viewer" --screenshots screenshots --size 1200x800 &
pid=$!
. "$(dirname "$0")/window_lib.sh"
ready
click() { xdotool mousemove --window "$wid" "$1" "$2"; sleep 0.3; xdotool click 1; }
focus_at 400 400
# Scroll the panel to its end: the Camera path section's buttons then sit at y 406 (Add, Remove, Play or
# Pause at x 846, 953, 1025), and with two keys its file field at y 454 (Save at x 970).
xdotool mousemove --window "$wid" 990 500
for _ in $(seq 60); do xdotool click 5; done
settle "scrolling"
click 846 406
settle "adding the first key"
xdotool mousemove --window "$wid" 400 400 mousedown 1
settle "the press"
for i in 1 2 3 4 5; do xdotool mousemove --window "$wid" $(( 400 + 20 * i )) 400; settle "an orbit step"; done
xdotool mouseup 1
settle "the orbit"
click 846 406
settle "adding the second key"
click 1025 406
sleep 1
wait_busy || { echo "Play did not start the path"; kill "$pid"; exit 1; }
sleep 2
click 1025 406
settle "Pause"
# The file name typed one key at a time, each drawn before the next (a slow frame took the select-all and
# the first keys together with the click that focused the field).
xdotool mousemove --window "$wid" 860 454
settle "hovering the field"
xdotool click --repeat 2 --delay 80 1
settle "focusing the field"
xdotool key ctrl+a
settle "selecting all"
name="$PWD/played.toml"
for (( i = 0; i < ${#name}; i++ )); do
    xdotool type "${name:i:1}"
    settle "a keystroke"
done
click 970 454
settle "Save"
xdotool mousemove --window "$wid" 400 400
settle "moving away"
xdotool key F12
settle "F12"
kill "$pid"
wait "$pid" 2>/dev/null
exit 0
