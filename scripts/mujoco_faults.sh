#!/usr/bin/env bash
# Remake results/mujoco_faults/: both paper conditions in MuJoCo
# (physics/mujoco_plant.py, every physical figure at its default) under
# each fault only a physics plant has: a shove on the body, a wheel pair
# that slides (its friction gone), a servo that stalls; each during the
# straddle, at t = 140 s (condition 1's connection part then holds wheels
# 1-4, the front hanging). Each scenario is the condition's file with a
# [faults] table appended (written to out/physics_faults/); its
# result.json is kept as results/mujoco_faults/CONDITION-FAULT.json. Then
# `cargo run --release -- results` writes RESULTS.md. About 3 minutes on
# two cores.
set -euo pipefail
case "${1-}" in
    "") ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "$0: takes no arguments (--help)" >&2; exit 2 ;;
esac
cd "$(dirname "$0")/.."
cargo build --release
mkdir -p results/mujoco_faults out/physics_faults
declare -A FAULTS=(
    [shove]="shove_link = 10
shove_start = 140.0
shove_duration = 1.0
shove_force = 5.0"
    [slide]="slip_wheel = 6
slip_start = 140.0
slip_duration = 2.0"
    [stall]="stall_joint = 4
stall_start = 140.0
stall_duration = 1.0"
)
run_one() {
    local condition=$1 fault=$2
    local name="$condition-$fault"
    local scenario="out/physics_faults/$name.toml"
    { cat "scenarios/$condition.toml"; printf '\n[faults]\n%s\n' "${FAULTS[$fault]}"; } > "$scenario"
    local out="out/physics_faults/$name"
    python3 physics/mujoco_plant.py "$scenario" --out "$out" --report-only > "$out.log" 2>&1 \
        || { echo "$name: the plant failed (see $out.log)"; return 1; }
    cp "$out/result.json" "results/mujoco_faults/$name.json"
    if grep -q '"passed": true' "$out/result.json"; then echo "$name: PASS"; else echo "$name: FAIL"; fi
}
pids=()
for condition in condition1 condition2; do
    for fault in shove slide stall; do
        run_one "$condition" "$fault" &
        pids+=($!)
        # two at a time: one a core
        if (( ${#pids[@]} == 2 )); then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
    done
done
for pid in "${pids[@]}"; do wait "$pid"; done
