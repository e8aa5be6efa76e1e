#!/usr/bin/env bash
# Run inside an X server (Xvfb): opens the viewer, resizes its window ROUNDS x 500 times with xdotool
# (down to 1x1 and back, in batches of 25 with a pause to draw), waits for it to go idle after each
# round, and prints its resident memory and how many frames it has drawn so far. glibc's threshold for serving large blocks from their own mappings
# is fixed (it otherwise rises after the first large free and leaves freed frame-sized buffers resident:
# docs/reliability.md). Output, one line each: "rss_kb before <kb> frames <n>", "rss_kb round <r> <kb>
# frames <n>", and "alive" if it survived.
set -u
viewer="$1"
rounds="${2:-2}"

log="$(mktemp)"
trap 'rm -f "$log"' EXIT
MALLOC_MMAP_THRESHOLD_=131072 AO_VIEWER_LOG_FRAMES=1 "$viewer" --size 800x500 2> "$log" &
pid=$!

. "$(dirname "$0")/window_lib.sh"
rss() { awk '/^VmRSS:/ { print $2 }' "/proc/$pid/status"; }
frames() { grep -c '^frame ' "$log"; }
find_window || { echo "no window"; kill "$pid"; exit 1; }

wait_idle || { echo "not idle after start"; kill "$pid"; exit 1; }
echo "rss_kb before $(rss) frames $(frames)"
for round in $(seq "$rounds"); do
    args=()
    for i in $(seq 500); do
        # Sizes from 1x1 to 900x600, never the same twice in a row.
        args+=(windowsize "$wid" $(( 1 + (i * 37) % 900 )) $(( 1 + (i * 53) % 600 )))
        # Batches of 25, each given a moment to draw a frame at the size it ends on: the viewer draws
        # when the events stop, so a storm without pauses drew three frames a thousand resizes.
        if [ $(( i % 25 )) -eq 0 ]; then
            xdotool "${args[@]}" 2>/dev/null
            args=()
            sleep 0.3
        fi
    done
    xdotool windowsize "$wid" 800 500 2>/dev/null
    wait_idle || { echo "not idle after round $round"; break; }
    echo "rss_kb round $round $(rss) frames $(frames)"
done
kill -0 "$pid" 2>/dev/null && echo "alive"
kill "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
exit 0
