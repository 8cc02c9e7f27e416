#!/usr/bin/env bash
# Rebuilds docs/reports/refit-example.html and docs/images/history-example.png (docs/refit.md):
# simulated robot 5 calibrated; its top camera then bent down by 1 degree, as a fall does, and the
# robot swept again; the second session re-fitted against the first. Run from a built checkout
# (bash .ci/build); about three minutes on two cores.
set -euo pipefail
cd "$(dirname "$0")/../.."
cli=build/app/hmanager-cli
export HMANAGER_RESOURCES="$PWD/resources"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

plans="pitch-sweep offset radial-sweep validation"
for plan in $plans; do
    "$cli" simulate --random-truth 5 --plan "$plan" --out "$work/robot5/$plan" --quiet
done
# The fall: the top camera's true mount tilt grows by 1 degree (0.0174533 rad).
awk '/<camera name="top"/ { top = 1 }
     top && /<mount / { match($0, /tilt_rad="[^"]*"/)
                        t = substr($0, RSTART + 10, RLENGTH - 11) + 0.017453292519943295
                        $0 = substr($0, 1, RSTART - 1) sprintf("tilt_rad=\"%.17g\"", t) substr($0, RSTART + RLENGTH)
                        top = 0 }
     { print }' "$work/robot5/pitch-sweep/truth.xml" > "$work/bent-truth.xml"
for plan in $plans; do
    "$cli" simulate --truth "$work/bent-truth.xml" --seed 2 --plan "$plan" \
        --out "$work/robot5-after-fall/$plan" --quiet
done

"$cli" refit "$work/robot5" --out "$work/refits" --quiet
"$cli" refit "$work/robot5-after-fall" --out "$work/refits" \
    --against "$work/refits/robot5/config.xml" --quiet
cp "$work/refits/robot5-after-fall/report.html" docs/reports/refit-example.html
"$cli" history "$work/refits" --plot docs/images/history-example.png
