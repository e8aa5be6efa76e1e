#!/usr/bin/env bash
# Run inside an X server (Xvfb, 1200x800) in an empty folder: the tuning controls driven by keys and mouse
# alone, a screenshot (F12) after each step; the screenshots' recipes tell what each step did.
#  1  the start (perspective);
#  2  numpad 5: orthographic;
#  3  numpad 5 again, then "0.1" typed into the radius field (double-click, select all, type, Enter);
#  4  a plain 40-pixel drag on the radius slider from its handle;
#  5  back to 0.1 typed, then the same drag with shift held (fine);
#  6  "Keyboard and mouse" opened at the end of the panel (scrolled there), 7 closed again.
set -u
viewer="$1"
"$viewer" --screenshots screenshots --size 1200x800 &
pid=$!
. "$(dirname "$0")/window_lib.sh"
ready
shot() { xdotool key F12; settle "F12"; }
# The radius row of the Obscurance section: its number at x 980, its slider's rail from 783 to 952.
radius_y=192
type_radius() {
    xdotool mousemove --window "$wid" 980 "$radius_y"
    settle "hovering the number"
    xdotool click --repeat 2 --delay 80 1
    sleep 0.3
    xdotool key ctrl+a
    # One key at a time, each drawn before the next: a value clamped and written back per keystroke
    # shows here.
    local i
    for (( i = 0; i < ${#1}; i++ )); do
        xdotool type "${1:i:1}"
        settle "a keystroke"
    done
    xdotool key Return
    settle "typing $1"
}
drag_radius() { # $1: shift or none; from the handle (the middle of the rail at 0.1 on its log scale) 40 px right
    xdotool mousemove --window "$wid" 700 400
    settle "moving away"
    local x0
    x0=$(cat handle_x)
    # Shift is held a moment before the press, as a hand does (and the viewer sees it first).
    [ "$1" = shift ] && { xdotool keydown shift; settle "shift down"; }
    xdotool mousemove --window "$wid" "$x0" "$radius_y" mousedown 1
    # Each step drawn before the next, so the press has a frame of its own (a slow frame took the press
    # and every move together).
    settle "the press"
    for i in 1 2 3 4; do xdotool mousemove --window "$wid" $(( x0 + 10 * i )) "$radius_y"; settle "a step"; done
    xdotool mouseup 1
    settle "the drag"
    [ "$1" = shift ] && xdotool keyup shift
    settle "shift up"
}
focus_at 400 400
shot
xdotool key KP_5
settle "numpad 5"
shot
xdotool key KP_5
settle "numpad 5 again"
type_radius 0.1
shot
echo 822 > handle_x
drag_radius none
shot
type_radius 0.1
drag_radius shift
shot
# Scroll the panel to its end, where the help section's header then sits at y 788; open it (6) and close
# it again (7).
xdotool mousemove --window "$wid" 990 500
for _ in $(seq 60); do xdotool click 5; done
settle "scrolling"
xdotool mousemove --window "$wid" 860 788
settle "hovering the header"
xdotool click 1
settle "opening the help"
shot
xdotool click 1
settle "closing the help"
shot
kill "$pid"
wait "$pid" 2>/dev/null
exit 0
