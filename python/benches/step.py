#!/usr/bin/env python3
"""One control step through Python: the package in process against the line
protocol's pipe, on the measurements of a whole condition-1 run.

    cargo run --release -- run scenarios/condition1.toml --out out/condition1
    python3 python/benches/step.py out/condition1/log.csv --repeat 20

The same step in Rust alone is criterion's `protocol/control step`
(`cargo bench --bench protocol -- "control step"`), measured on the same
measurements; BENCHMARKS.md puts the two side by side.
"""

import argparse
import os
import sys
import time

import numpy as np

import snakecross

REPOSITORY = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPOSITORY, "examples", "python"))
from snake_client import SnakeController, logged_cycles  # noqa: E402


def per_step(make, cycles, repeat):
    """The best mean time of one step over `repeat` replays of `cycles` [s]."""
    best = float("inf")
    for _ in range(repeat):
        ctl = make()
        ctl.step(**cycles[0])  # the first line also starts a server: not timed
        start = time.perf_counter()
        for m in cycles[1:]:
            ctl.step(**m)
        best = min(best, (time.perf_counter() - start) / (len(cycles) - 1))
        getattr(ctl, "close", lambda: None)()
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("log", help="log.csv of a run of --scenario")
    ap.add_argument("--scenario", default=os.path.join(REPOSITORY, "scenarios", "condition1.toml"))
    ap.add_argument("--server", default=os.path.join(REPOSITORY, "target", "release", "snakecross"))
    ap.add_argument("--repeat", type=int, default=10)
    a = ap.parse_args()
    cycles = [m for m, _ in logged_cycles(a.log)]
    arrays = [{**m, "psi": np.array(m["psi"])} for m in cycles]
    package = per_step(lambda: snakecross.Controller.from_scenario(a.scenario), arrays, a.repeat)
    pipe = per_step(lambda: SnakeController(a.scenario, a.server), cycles, a.repeat)
    print(f"{len(cycles)} measurements of {os.path.basename(a.scenario)}, best of {a.repeat} replays:")
    print(f"| transport | per step [us] |")
    print("| --- | --- |")
    print(f"| Python package, in process (numpy in and out, status a dict) | {package * 1e6:.1f} |")
    print(f"| line protocol through pipes (JSON both ways) | {pipe * 1e6:.1f} |")


if __name__ == "__main__":
    main()
