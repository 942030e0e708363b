#!/usr/bin/env bash
# Growth of the generated kinematics with the robot: for n = 5, 9, 17, 33
# wheels (links of 0.0905 m, n_c_max = 4, n_h = 3), generator time, generated
# size, compile time of the generated crate holding only that robot, the
# bundle of a straddling configuration with n_c = 4, and one control step on
# condition 1's terrain. Works in a scratch copy of the committed tree.
#   bash scripts/scaling.sh            (about 5 minutes on 2 cores)
set -euo pipefail
# no arguments: --help prints the lines above, anything else is refused
case "${1-}" in
    "") ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "$0: takes no arguments (its settings are environment variables; --help)" >&2; exit 2 ;;
esac
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
git -C "$root" archive HEAD | tar -x -C "$work"
cd "$work"
export CARGO_TARGET_DIR="$work/target"
echo "| wheels n | functions | lines | generation | compile (generated crate) | bundle n_c=4 | control step |"
echo "| --- | --- | --- | --- | --- | --- | --- |"
for n in 5 9 17 33; do
    robot="robots/scale_n$n.toml"
    cat > "$robot" <<TOML
name = "scale_n$n"
wheels = $n
link_length = 0.0905
wheel_radius = 0.029
joint_limit = 1.5707963267948966
joint_speed_limit = 1.5
max_connection_wheels = 4
head_adaptive_wheels = 3
TOML
    scenario="scenarios/scale_n$n.toml"
    sed -e "s|^robot = .*|robot = \"$robot\"|" -e 's|^duration = .*|duration = 20.0|' scenarios/condition1.toml > "$scenario"
    # only this robot's code in the generated crate
    rm -f generated/src/*.rs
    printf 'use kinematics::interface::RobotVisitor;\npub const ROBOTS: &[(&str, &str)] = &[];\npub fn visit<V: RobotVisitor>(_name: &str, _visitor: V) -> Option<V::Output> { None }\n' > generated/src/lib.rs
    cargo build --release -q --bin snakecross 2>/dev/null
    gen=$("$CARGO_TARGET_DIR/release/snakecross" generate "$robot")
    gen=${gen%%$'\n'*}
    functions=$(echo "$gen" | sed -E 's/.*: ([0-9]+) functions.*/\1/')
    lines=$(echo "$gen" | sed -E 's/.*functions, ([0-9]+) lines.*/\1/')
    seconds=$(echo "$gen" | sed -E 's/.*generated in ([0-9.]+) s.*/\1/')
    start=$(date +%s%N)
    cargo build --release -q -p generated
    compile=$(( ($(date +%s%N) - start) / 1000000000 ))
    cargo build --release -q --bin snakecross
    out=$("$CARGO_TARGET_DIR/release/snakecross" bench "$robot" --states 50 --scenario "$scenario")
    bundle=$(echo "$out" | grep -m1 '^| straddle n_c=4' | awk -F'|' '{print $3}' | tr -d ' ')
    step=$(echo "$out" | grep 'control step' | sed -E 's/.*: ([0-9.]+) us.*/\1/')
    printf '| %s | %s | %s | %s s | %s s | %s ns | %s us |\n' "$n" "$functions" "$lines" "$seconds" "$compile" "$bundle" "$step"
done
