#!/usr/bin/env bash
# Remake results/mujoco/: each scenario of the physics table run in MuJoCo
# (physics/mujoco_plant.py, every physical figure at its default) and judged
# by `snakecross report`; its result.json is kept as results/mujoco/NAME.json.
# Then `cargo run --release -- results` writes RESULTS.md. About 5 minutes
# on two cores.
set -euo pipefail
# no arguments: --help prints the lines above, anything else is refused
case "${1-}" in
    "") ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "$0: takes no arguments (its settings are environment variables; --help)" >&2; exit 2 ;;
esac
cd "$(dirname "$0")/.."
cargo build --release
python3 -m pip install --quiet --disable-pip-version-check -r physics/requirements.txt
mkdir -p results/mujoco out/physics
SCENARIOS=${SCENARIOS:-"condition1 condition2 condition1_edge condition2_edge oblique n7_step step_down step_down_edge condition1_sensed condition2_sensed step_down_sensed"}
for name in $SCENARIOS; do
    out="out/physics/$name"
    # a failed bar is a result, not an error of this script
    python3 physics/mujoco_plant.py "scenarios/$name.toml" --out "$out" --report-only > "$out.log" 2>&1 \
        || { echo "$name: the plant failed (see $out.log)"; exit 1; }
    cp "$out/result.json" "results/mujoco/$name.json"
    if grep -q '"passed": true' "results/mujoco/$name.json"; then echo "$name: PASS"; else echo "$name: FAIL"; fi
done
