#!/usr/bin/env bash
# Run inside an X server (Xvfb, 1200x800) in an empty folder, with the viewer's frames made slow
# (AO_VIEWER_SLOW_FRAME_MS): sliders of every kind dragged 40 px at a hand's speed, a move every 0.1 s
# (several moves land in one frame), and released with the pointer going on at once to the 3-D view, as a
# hand does, while a frame is being drawn. F12 after the press, half way, at the end (the button still held) and after the release; the
# screenshots' recipes tell what each slider held then. Rows (y) and their directions (+1 right, -1 left):
#   render scale (plain, linear) 109 -1; radius r (logarithmic, σ following) 192 +1; bias β 240 -1;
#   σ 264 +1; contrast k 288 -1; samples (whole numbers, logarithmic from 0) 312 +1; filter width (odd) 722 -1.
set -u
viewer="$1"
AO_VIEWER_SLOW_FRAME_MS=250 "$viewer" --screenshots screenshots --size 1200x800 &
pid=$!
. "$(dirname "$0")/window_lib.sh"
ready
shot() { xdotool key F12; settle "F12"; }
focus_at 300 400
x0=870
for row in "109 -1" "192 1" "240 -1" "264 1" "288 -1" "312 1" "722 -1"; do
    set -- $row
    y=$1 dir=$2
    xdotool mousemove --window "$wid" "$x0" "$y"
    settle "hovering"
    xdotool mousedown 1
    settle "the press"
    shot
    for i in 1 2 3 4; do
        xdotool mousemove --window "$wid" $(( x0 + dir * 10 * i )) "$y"
        sleep 0.1
        [ "$i" = 2 ] && { settle "half way"; shot; }
    done
    settle "the drag"
    shot
    # The release comes while a frame is being drawn, as on a slow adapter: a pixel's move starts one,
    # and the move back, the release and the pointer's way out to the 3-D view all arrive during it.
    end=$(( x0 + dir * 40 ))
    xdotool mousemove --window "$wid" $(( end + dir )) "$y"
    sleep 0.05
    xdotool mousemove --window "$wid" "$end" "$y" mouseup 1 mousemove --window "$wid" 300 400
    settle "the release"
    shot
done
# Last (shot 29): the radius typed as 4 leaves ε where it was, outside the range its slider centres on
# (which follows r²); a press on the middle of ε's rail (x 878, y 336), where its handle must be, and a
# release without a move leave ε as it was, give or take the slider's rounding to a round number.
xdotool mousemove --window "$wid" 980 192
settle "hovering the radius"
xdotool click --repeat 2 --delay 80 1
sleep 0.3
xdotool key ctrl+a
settle "selecting"
xdotool type 4
settle "typing"
xdotool key Return
settle "typing 4"
xdotool mousemove --window "$wid" 878 336
settle "hovering ε"
xdotool mousedown 1
settle "pressing ε"
xdotool mouseup 1
settle "releasing ε"
shot
kill "$pid"
wait "$pid" 2>/dev/null
exit 0
