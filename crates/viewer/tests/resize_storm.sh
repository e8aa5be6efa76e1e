#!/usr/bin/env bash
# Run inside an X server (Xvfb): opens the viewer, resizes its window ROUNDS x 1000 times with xdotool
# (down to 1x1 and back), waits for it to go idle after each thousand, and prints its resident memory.
# Output, one line each: "rss_kb before <kb>", "rss_kb round <n> <kb>", and "alive" if it survived.
set -u
viewer="$1"
rounds="${2:-2}"

"$viewer" --screenshots screenshots --size 800x500 &
pid=$!

. "$(dirname "$0")/window_lib.sh"
rss() { awk '/^VmRSS:/ { print $2 }' "/proc/$pid/status"; }
find_window || { echo "no window"; kill "$pid"; exit 1; }

wait_idle || { echo "not idle after start"; kill "$pid"; exit 1; }
echo "rss_kb before $(rss)"
for round in $(seq "$rounds"); do
    args=()
    for i in $(seq 1000); do
        # Sizes from 1x1 to 900x600, never the same twice in a row.
        args+=(windowsize "$wid" $(( 1 + (i * 37) % 900 )) $(( 1 + (i * 53) % 600 )))
        # A few hundred commands per xdotool call keep the storm fast.
        if [ $(( i % 250 )) -eq 0 ]; then
            xdotool "${args[@]}" 2>/dev/null
            args=()
        fi
    done
    xdotool windowsize "$wid" 800 500 2>/dev/null
    wait_idle || { echo "not idle after round $round"; break; }
    echo "rss_kb round $round $(rss)"
done
kill -0 "$pid" 2>/dev/null && echo "alive"
kill "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
exit 0
