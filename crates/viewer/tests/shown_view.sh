#!/usr/bin/env bash
# Run inside an X server (Xvfb) in an empty folder (screenshots go to ./screenshots): opens the viewer,
# then only keys and the mouse: Tab hides the panel, O the overlay, T traces a reference, R shows it; 3 the
# filtered AO, R the reference again, a drag orbits (the reference goes stale); 1 the lit view; F frames all.
# After each step it captures the window (xwd, cap-N.xwd) and presses F12 (ao-000N.png), so the test can
# compare what was on screen with what F12 saved and with what was chosen.
set -u
viewer="$1"
"$viewer" --screenshots screenshots --size 900x560 &
pid=$!
. "$(dirname "$0")/window_lib.sh"
ready
focus_at 450 280
step() { # keys..., then capture N
    local n="$1"; shift
    for k in "$@"; do xdotool key "$k"; sleep 0.3; done
    wait_idle || { echo "not idle after $*"; kill "$pid"; exit 1; }
    xwd -id "$wid" -silent > "cap-$n.xwd"
    xdotool key F12
    sleep 0.3
    wait_idle || { echo "not idle after F12"; kill "$pid"; exit 1; }
    echo "step $n: $*"
}
# Tab first, and the view re-laid out at its new size, before T: a reference traced for the old size would
# be stale at once.
xdotool key Tab o
sleep 0.5
wait_idle || { echo "not idle after Tab"; kill "$pid"; exit 1; }
xdotool key t
wait_busy
sleep 1
wait_idle || { echo "the reference did not finish"; kill "$pid"; exit 1; }
step 1 r
xdotool key 3 r
sleep 0.5
xdotool mousedown 1; sleep 0.2
for x in 470 490 510 530; do xdotool mousemove --window "$wid" "$x" 290; sleep 0.1; done
xdotool mouseup 1
step 2
step 3 1
step 4 f
kill "$pid"
wait "$pid" 2>/dev/null
exit 0
