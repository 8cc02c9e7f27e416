#!/usr/bin/env bash
# The calibration wizard against hmanager-cli calibrate, measured in one run: each calibrates a
# freshly started hm-robot-sim (same truth, same station, radial spot and pitch step), one after
# the other, ROUNDS times, and the wall times are printed. The wizard runs in the real window on
# the offscreen platform (hmanager --calibrate --wizard-page results --screenshot, which returns
# once its capture and fits are done). Usage: bench_wizard_vs_cli.sh [ROUNDS] (default 1).
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="$root/build"
rounds="${1:-1}"
export HMANAGER_RESOURCES="$root/resources" QT_QPA_PLATFORM=offscreen
work="$(mktemp -d)"
sim=""
trap '[ -n "$sim" ] && kill "$sim" 2>/dev/null; rm -rf "$work"' EXIT
export XDG_CONFIG_HOME="$work/config" XDG_DATA_HOME="$work/data"

start_sim() {
    "$build/app/hm-robot-sim" --random-truth 7 --port 0 > "$work/sim.log" 2>&1 &
    sim=$!
    port=""
    for _ in $(seq 100); do
        port=$(sed -n 's/.*listening on 127\.0\.0\.1:\([0-9]*\).*/\1/p' "$work/sim.log")
        [ -n "$port" ] && return
        sleep 0.1
    done
    echo "hm-robot-sim did not start" >&2
    exit 1
}
stop_sim() { kill "$sim" 2>/dev/null || true; wait "$sim" 2>/dev/null || true; sim=""; }
seconds() { date +%s.%N; }

for r in $(seq "$rounds"); do
    start_sim
    t0=$(seconds)
    "$build/app/hmanager-cli" calibrate --robot "127.0.0.1:$port" --placement=-1200,0,0 \
        --radial-placement=-1340,40,135 --pitch-step 2 --out "$work/cli-$r.xml" \
        --save-set "$work/cli-$r" --quiet
    t1=$(seconds)
    stop_sim
    start_sim
    t2=$(seconds)
    "$build/app/hmanager" --robot "127.0.0.1:$port" --placement=-1200,0,0 --calibrate \
        --radial-placement=-1340,40,135 --pitch-step 2 --wizard-page results \
        --screenshot "$work/wizard-$r.png" > /dev/null
    t3=$(seconds)
    stop_sim
    awk -v r="$r" -v t0="$t0" -v t1="$t1" -v t2="$t2" -v t3="$t3" \
        'BEGIN { c = t1 - t0; w = t3 - t2; printf "round %d: calibrate %.1f s, wizard %.1f s, wizard / calibrate %.2f\n", r, c, w, w / c }'
done
