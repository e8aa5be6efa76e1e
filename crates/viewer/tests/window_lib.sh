# Shared by the window test scripts, sourced after the viewer was started in the background as $pid.

cpu() { awk '{ print $14 + $15 }' "/proc/$pid/stat"; }

# Idle: no CPU time used over one second (the viewer renders only when something changed).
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

# Busy: CPU time used over a tenth of a second, within 10 s (work that was asked for has started).
wait_busy() {
    local last now
    last="$(cpu)"
    for _ in $(seq 100); do
        sleep 0.1
        kill -0 "$pid" 2>/dev/null || return 1
        now="$(cpu)"
        [ "$now" != "$last" ] && return 0
    done
    return 1
}

# A short pause, then idle again, or the script ends saying after what ($1).
settle() { sleep 0.3; wait_idle || { echo "not idle after $1"; kill "$pid"; exit 1; }; }

# Sets $wid to the viewer's window, waiting up to 30 s for it; fails when it never appears.
find_window() {
    wid=""
    for _ in $(seq 300); do
        wid="$(xdotool search --name 'ao-viewer' 2>/dev/null | head -1)"
        [ -n "$wid" ] && return 0
        sleep 0.1
    done
    return 1
}

# After starting the viewer as $pid: its window found ($wid) and idle, or the script ends with the reason.
ready() {
    find_window || { echo "no window"; kill "$pid"; exit 1; }
    wait_idle || { echo "not idle after start"; kill "$pid"; exit 1; }
}

# Puts the pointer at (x, y) in the window and gives it the keyboard (plain `xdotool key` then reaches it;
# winit ignores events sent to a window with --window).
focus_at() {
    xdotool mousemove --window "$wid" "$1" "$2"
    xdotool windowfocus --sync "$wid"
}
