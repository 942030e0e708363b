#!/usr/bin/env bash
# Remake results/families/: each family sweep of RESULTS.md, run with the
# seed in its file (NAME-s1), its sweep.csv kept as
# results/families/NAME-s1/sweep.csv. Then `cargo run --release -- results`
# writes RESULTS.md. Minutes per family on two cores (paper_sensed about 20).
set -euo pipefail
# no arguments: --help prints the lines above, anything else is refused
case "${1-}" in
    "") ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "$0: takes no arguments (its settings are environment variables; --help)" >&2; exit 2 ;;
esac
cd "$(dirname "$0")/.."
cargo build --release
FAMILIES=${FAMILIES:-"paper n7 paper_sensed"}
for name in $FAMILIES; do
    seed=$(sed -n 's/^seed *= *\([0-9]*\).*/\1/p' "families/$name.toml")
    out="out/families/$name"
    # a family below its pass rate is a result, not an error of this script
    target/release/snakecross sweep "families/$name.toml" --out "$out" || true
    mkdir -p "results/families/$name-s$seed"
    cp "$out/sweep.csv" "results/families/$name-s$seed/sweep.csv"
    echo "$name seed $seed: $(head -1 "$out/summary.txt")"
done
