#!/usr/bin/env bash
# Takes the screenshots of the user guide (docs/guide.md) from the real program:
# docs/images/guide-*.png (the calibration wizard's pages: guide-wizard-*.png) and
# docs/images/gui-simulated-robot.png (the README's picture).
#
#   bash docs/make-guide-screenshots.sh        # from anywhere, after the build (bash .ci/build)
#
# Needs no display (Qt's offscreen platform). It starts the simulated robot of random truth 7 on
# a free port, prepares in a temporary folder what the pictures need (a colour image set of the
# same robot and the colour table seeded from it; a pitch sweep and an offset set and the
# configuration fitted from them, which the simulated robot reports as loaded), then runs
# `hmanager --screenshot` once per picture. For the wizard's results and push pages it also
# records one full calibration set, as .ci/demo's headless run does: a second simulated robot 7,
# fresh on its own penalty mark, calibrated by `hmanager-cli calibrate` (about three and a half
# minutes, in the background while the other pictures are taken); the wizard then re-fits that
# set. Settings, recent robots, autosaves and the wizard's own frames of these runs stay in the
# temporary folder, so the pictures do not depend on your own window layout.
# HM_BUILD_DIR overrides the build folder (default build/); HM_GUIDE_KEEP=1 keeps the temporary
# folder and prints where it is.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bin="${HM_BUILD_DIR:-$root/build}/app"
images="$root/docs/images"
# Side by side pictures at 1700x950; one camera large at 1500x860, which keeps those PNGs (a
# noisy camera image scaled up compresses badly) near 600 KB. The wizard at 1400x1000: the
# results page's tabs all fit in one row, and Fig. 4's panels (a) and (b) above the fold.
size=1700x950
large=1500x860
wizard=1400x1000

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

# Processes started here, ended on exit: the simulated robots, and the background calibration
# while it runs.
pids=()
calibration=""
cleanup() {
    local pid
    for pid in $calibration "${pids[@]}"; do
        kill "$pid" 2>/dev/null || true
        wait "$pid" 2>/dev/null || true
    done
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

# start_sim LOG ARGS...: a simulated robot 7 on a free loopback port; sets sim_port.
start_sim() {
    local log=$1 pid
    shift
    "$bin/hm-robot-sim" --random-truth 7 --port 0 "$@" > "$log" 2>&1 &
    pid=$!
    pids+=("$pid")
    sim_port=""
    for _ in $(seq 100); do
        sim_port=$(sed -n 's/.*listening on 127\.0\.0\.1:\([0-9]*\).*/\1/p' "$log")
        [ -n "$sim_port" ] && return 0
        kill -0 "$pid" 2>/dev/null || { cat "$log" >&2; exit 1; }
        sleep 0.1
    done
    echo "make-guide-screenshots: hm-robot-sim did not start" >&2
    cat "$log" >&2
    exit 1
}

# The full calibration set for the wizard's results and push pages, exactly as .ci/demo's
# headless run takes it: a fresh robot 7 (it starts on its own penalty mark), calibrated over
# the link from there, the radial sweep after putting it down before an L corner.
mkdir -p "$work/robot-calibrate"
start_sim "$work/robot-sim-calibrate.log" --config-dir "$work/robot-calibrate"
"$bin/hmanager-cli" calibrate --robot "127.0.0.1:$sim_port" --placement own-penalty-mark \
    --radial-placement=-1340,40,135 --pitch-step 2 --out "$work/config.xml" \
    --save-set "$work/calibration" --quiet > "$work/calibrate.log" 2>&1 &
calibration=$!
echo "make-guide-screenshots: calibrating a second robot 7 in the background (about 3.5 minutes)"

# The robot of the pictures. One render per still head pose (--noise-variants 1): the frames a
# screenshot waits for are the same picture. (The sensor noise still differs from run to run.)
start_sim "$work/robot-sim.log" --config-dir "$work/robot" --noise-variants 1
port=$sim_port
robot="127.0.0.1:$port"

# shot NAME ARGS...: one screenshot of the window (with --calibrate: of the wizard) into
# docs/images/NAME.png (a --size in ARGS wins over the default, being the later one).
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

# The calibration wizard (Robot > Calibrate…), on the own penalty mark where the calibration set
# above was taken, with its radial-sweep spot and pitch step. Setup: the station and the advice.
# shellcheck disable=SC2054
penalty_mark=(--placement=-1200,0,0 --radial-placement=-1340,40,135 --pitch-step 2)
shot guide-wizard-setup --robot "$robot" "${penalty_mark[@]}" --calibrate --wizard-page setup --size "$wizard"
# Capture and fit: saved during the pitch sweep, once both cameras have a live frame (the frames go to
# the temporary data folder; the capture is cancelled as the program quits).
shot guide-wizard-run --robot "$robot" "${penalty_mark[@]}" --calibrate --wizard-page run --size "$wizard"

echo "make-guide-screenshots: waiting for the calibration"
status=0
wait "$calibration" || status=$?
calibration=""
if [ "$status" != 0 ]; then
    cat "$work/calibrate.log" >&2
    echo "make-guide-screenshots: the calibration failed" >&2
    exit 1
fi
# Results and push: the wizard re-fits the saved set (lens from the radial sweep, then profile,
# placement and offset), so the lens tabs are there too. The results page opens on its first
# tab, the bottom camera's Fig. 4; no option picks another tab.
shot guide-wizard-results --open "$work/calibration" --calibrate --wizard-page results --size "$wizard"
shot guide-wizard-push --open "$work/calibration" --calibrate --wizard-page push --size "$wizard"

cp "$images/guide-segmentation.png" "$images/gui-simulated-robot.png"
echo "  docs/images/gui-simulated-robot.png (a copy of guide-segmentation.png)"
