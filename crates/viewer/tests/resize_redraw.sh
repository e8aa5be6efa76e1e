#!/usr/bin/env bash
# Run inside an X server (Xvfb): opens the viewer with AO_VIEWER_LOG_FRAMES (a line per frame on
# stderr), waits for it to go idle, resizes its window once with xdotool and touches nothing else, waits
# for it to go idle again, and quits it. Prints "resized" after the resize; the frame lines tell what was
# rendered.
set -u
viewer="$1"
AO_VIEWER_LOG_FRAMES=1 "$viewer" --screenshots screenshots --size 800x500 &
pid=$!
. "$(dirname "$0")/window_lib.sh"
ready
xdotool windowsize "$wid" 1100 700
echo "resized" >&2
wait_idle || { echo "not idle after the resize"; kill "$pid"; exit 1; }
kill "$pid"
wait "$pid" 2>/dev/null
exit 0
