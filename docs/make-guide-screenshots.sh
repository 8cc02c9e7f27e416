#!/usr/bin/env bash
# Takes the screenshots of the user guide (docs/guide.md) from the real program:
# docs/images/guide-*.png and docs/images/gui-simulated-robot.png (the README's picture).
#
#   bash docs/make-guide-screenshots.sh        # from anywhere, after the build (bash .ci/build)
#
# Needs no display (Qt's offscreen platform). It starts the simulated robot of random truth 7 on
# a free port, prepares in a temporary folder what the pictures need (a colour image set of the
# same robot and the colour table seeded from it; a pitch sweep and an offset set and the
# configuration fitted from them, which the simulated robot reports as loaded), then runs
# `hmanager --screenshot` once per picture. Settings, recent robots and autosaves of these runs
# stay in the temporary folder, so the pictures do not depend on your own window layout.
# HM_BUILD_DIR overrides the build folder (default build/); HM_GUIDE_KEEP=1 keeps the temporary
# folder and prints where it is.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bin="${HM_BUILD_DIR:-$root/build}/app"
images="$root/docs/images"
# Side by side pictures at 1700x950; one camera large at 1500x860, which keeps those PNGs (a
# noisy camera image scaled up compresses badly) near 600 KB.
size=1700x950
large=1500x860

for b in hmanager hmanager-cli hm-robot-sim; do
    if [ ! -x "$bin/$b" ]; then
        echo "make-guide-screenshots: $bin/$b is missing: build first (bash .ci/build)" >&2
        exit 1
    fi
done

export QT_QPA_PLATFORM=offscreen
export HMANAGER_RESOURCES="$root/resources"
work="$(mktemp -d "${TMPDIR:-/tmp}/hm-guide.XXXXXX")"
export XDG_CONFIG_HOME="$work/config" XDG_DATA_HOME="$work/data" XDG_RUNTIME_DIR="$work/runtime"
mkdir -p "$XDG_CONFIG_HOME" "$XDG_DATA_HOME" "$XDG_RUNTIME_DIR" "$work/robot"
chmod 700 "$XDG_RUNTIME_DIR"

sim=""
cleanup() {
    if [ -n "$sim" ]; then
        kill "$sim" 2>/dev/null || true
        wait "$sim" 2>/dev/null || true
    fi
    if [ "${HM_GUIDE_KEEP:-0}" = 1 ]; then
        echo "make-guide-screenshots: the temporary files are in $work"
    else
        rm -rf "$work"
    fi
}
trap cleanup EXIT

cli() {
    "$bin/hmanager-cli" "$@" > "$work/cli.log" 2>&1 || { cat "$work/cli.log" >&2; exit 1; }
}

echo "make-guide-screenshots: preparing the colour table and the configuration of robot 7"
# The colour set of the robot the pictures show, and the table seeded from it (field and line;
# goal, ball and team colours are left to clicks, as they are for a user).
cli simulate --random-truth 7 --plan colour --out "$work/colour" --quiet
cli lut seed "$work/colour" --out "$work/seeded.hmlut"
# A calibration of the same robot (pitch profile and top/bottom offset through the nominal lens),
# so that the field-model overlay can be shown through it and the robot reports it as loaded.
for plan in pitch-sweep offset; do
    cli simulate --random-truth 7 --plan "$plan" --placement=-500,0,0 --out "$work/$plan" --quiet
done
cli fit extrinsic "$work/pitch-sweep" "$work/offset" --out "$work/robot/config.xml"

# One render per still head pose (--noise-variants 1): the frames a screenshot waits for are the
# same picture. (The sensor noise still differs from run to run.)
"$bin/hm-robot-sim" --random-truth 7 --port 0 --config-dir "$work/robot" --noise-variants 1 \
    > "$work/robot-sim.log" 2>&1 &
sim=$!
port=""
for _ in $(seq 100); do
    port=$(sed -n 's/.*listening on 127\.0\.0\.1:\([0-9]*\).*/\1/p' "$work/robot-sim.log")
    [ -n "$port" ] && break
    kill -0 "$sim" 2>/dev/null || { cat "$work/robot-sim.log" >&2; exit 1; }
    sleep 0.1
done
[ -n "$port" ] || { echo "make-guide-screenshots: hm-robot-sim did not start" >&2; cat "$work/robot-sim.log" >&2; exit 1; }
robot="127.0.0.1:$port"

# shot NAME ARGS...: one screenshot of the window into docs/images/NAME.png (a --size in ARGS
# wins over the default, being the later one).
shot() {
    local name=$1
    shift
    if ! "$bin/hmanager" --screenshot "$images/$name.png" --size "$size" "$@" > "$work/$name.log" 2>&1; then
        cat "$work/$name.log" >&2
        echo "make-guide-screenshots: $name failed" >&2
        exit 1
    fi
    echo "  docs/images/$name.png"
}

echo "make-guide-screenshots: taking the screenshots (simulated robot on $robot)"
# Behind the own goal area's left corner, facing the opponent goal: the top camera sees the far
# goal, the centre circle and the side line, the bottom camera the goal area's corner.
# shellcheck disable=SC2054 # the commas belong to the option values
near_corner=(--placement=-2800,800,0 --head 8,8)

# Just connected: a new, empty colour table, so the segmentation shows the plain images.
shot guide-connected --robot "$robot" "${near_corner[@]}"
# The seeded table: field green, line white; the goal stays in its own colour (unknown).
shot guide-segmentation --robot "$robot" "${near_corner[@]}" --lut "$work/seeded.hmlut" \
    --overlays segmentation --dock table
# Landmarks: the bottom camera large, the robot in its own goal area facing the left side line:
# two field-border lines and the L-corners of the field corner and the goal area accepted, the T
# where the goal area's side line meets the goal line rejected.
shot guide-landmarks --robot "$robot" --placement=-2700,400,90 --head 0,-15 --lut "$work/seeded.hmlut" \
    --overlays landmarks --layout bottom --size "$large"
# The top camera large at the field corner: the wall above the carpet speckles as line after
# the seed; every speckle is a rejected ball candidate.
shot guide-landmarks-speckle --robot "$robot" --placement=-2300,1300,135 --head 0,20 \
    --lut "$work/seeded.hmlut" --overlays landmarks --layout top --size "$large"
# Detected lines and the field model, through the nominal camera and through the configuration.
shot guide-field-nominal --robot "$robot" "${near_corner[@]}" --lut "$work/seeded.hmlut" --overlays lines,field
shot guide-field-calibrated --robot "$robot" "${near_corner[@]}" --lut "$work/seeded.hmlut" \
    --config "$work/robot/config.xml" --overlays lines,field
# One camera large: line crossings and the centre circle's X junctions.
shot guide-top-camera --robot "$robot" --placement=-2000,-1000,30 --head 0,12 --lut "$work/seeded.hmlut" \
    --overlays lines --layout top --size "$large"
# The landmark profile editor (at the full height, where its limits table shows three rows).
shot guide-profiles --robot "$robot" --placement=-2700,400,90 --head 0,-15 --lut "$work/seeded.hmlut" \
    --overlays landmarks --dock profiles
# A saved image set (the colour set above) with its frame list; row 11 is frames/0010.png.
shot guide-imageset --open "$work/colour" --frame 11 --lut "$work/seeded.hmlut" --dock frames

cp "$images/guide-segmentation.png" "$images/gui-simulated-robot.png"
echo "  docs/images/gui-simulated-robot.png (a copy of guide-segmentation.png)"
