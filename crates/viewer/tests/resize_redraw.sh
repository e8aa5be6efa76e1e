#!/usr/bin/env bash
# Run inside an X server (xvfb-run): opens the viewer with AO_VIEWER_LOG_FRAMES (a line per frame on
# stderr), waits for it to go idle, resizes its window once with xdotool and touches nothing else, waits
# for it to go idle again, and quits it. Prints "resized" after the resize; the frame lines tell what was
# rendered.
set -u
viewer="$1"
AO_VIEWER_LOG_FRAMES=1 "$viewer" --size 800x500 &
pid=$!
cpu() { awk '{ print $14 + $15 }' "/proc/$pid/stat"; }
wait_idle() {
    local last now
    last="$(cpu)"
    for _ in $(seq 120); do
        sleep 1
        kill -0 "$pid" 2>/dev/null || return 1
        now="$(cpu)"
        [ "$now" = "$last" ] && return 0
        last="$now"
    done
    return 1
}
wid=""
for _ in $(seq 300); do
    wid="$(xdotool search --name 'ao-viewer' 2>/dev/null | head -1)"
    [ -n "$wid" ] && break
    sleep 0.1
done
[ -n "$wid" ] || { echo "no window"; kill "$pid"; exit 1; }
wait_idle || { echo "not idle after start"; kill "$pid"; exit 1; }
xdotool windowsize "$wid" 1100 700
echo "resized" >&2
wait_idle || { echo "not idle after the resize"; kill "$pid"; exit 1; }
kill "$pid"
wait "$pid" 2>/dev/null
exit 0
