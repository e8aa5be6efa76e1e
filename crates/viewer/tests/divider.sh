#!/usr/bin/env bash
# Run inside an X server (Xvfb) in an empty folder: opens the viewer split (lit | raw AO), hides the
# panel (Tab) and the overlay (O), saves a screenshot (F12), then drags the split's divider from its handle
# to the right at once (no pause before moving), saves again; pins (P, the wipe), drags the wipe's
# divider to the left the same way and saves again. The screenshots' recipes tell where the dividers went
# and whether the camera moved.
set -u
viewer="$1"
"$viewer" --screenshots screenshots --size 900x560 --split ao-raw &
pid=$!
. "$(dirname "$0")/window_lib.sh"
ready
focus_at 700 100
xdotool key Tab o
sleep 0.5
wait_idle
shot() { xdotool key F12; sleep 0.3; wait_idle || { echo "not idle after F12"; kill "$pid"; exit 1; }; }
drag() { # from x, to x, at the divider's handle (the middle of the height)
    xdotool mousemove --window "$wid" "$1" 280 mousedown 1
    local step=$(( ($2 - $1) / 4 ))
    for i in 1 2 3 4; do xdotool mousemove --window "$wid" $(( $1 + i * step )) 280; sleep 0.05; done
    xdotool mouseup 1
    sleep 0.3
    wait_idle || { echo "not idle after the drag"; kill "$pid"; exit 1; }
}
shot
drag 450 650
shot
xdotool key p
sleep 0.3
wait_idle
drag 450 250
shot
kill "$pid"
wait "$pid" 2>/dev/null
exit 0
