#!/usr/bin/env python3
"""How fast a physics run is, against real time and against MuJoCo alone.

    python3 physics/benchmark.py                       # scenarios/paper_any.toml, 400 s
    python3 physics/benchmark.py scenarios/condition1.toml --repeat 3

Runs the scenario in physics/mujoco_plant.py with the controller in this
process (the Python package) and over the line protocol (`snakecross
serve`), and times MuJoCo's own steps for the same simulated time with the
robot holding still (no controller, no recording: what no plant on this
model can beat). Prints simulated seconds per wall second for each, the
best of --repeat runs, and checks that the two transports wrote the same
record byte for byte. One core: the plant is single-threaded.
"""

import argparse
import filecmp
import os
import sys
import tempfile
import time

import mujoco
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import mujoco_plant as mp  # noqa: E402


def physics_run(scenario, out, controller, duration):
    args = mp.build_parser().parse_args(
        [scenario, "--out", out, "--quiet", "--no-report", "--controller", controller]
        + (["--duration", str(duration)] if duration else [])
    )
    start = time.perf_counter()
    mp.run(args)
    return time.perf_counter() - start


def mujoco_alone(scenario, duration):
    desc = mp.describe(mp.DEFAULT_SNAKECROSS, scenario)
    phys = mp.PhysicalDefaults()
    plant = mp.Plant(desc, phys)
    plant.advance(np.zeros(len(plant.joint_q)), phys.settle_time)
    steps = round((duration or desc["duration"]) / phys.timestep)
    start = time.perf_counter()
    mujoco.mj_step(plant.model, plant.data, nstep=steps)
    return time.perf_counter() - start


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scenario", nargs="?", default=os.path.join(mp.REPOSITORY, "scenarios", "paper_any.toml"))
    ap.add_argument("--duration", type=float, help="simulated time [s] (default: the scenario's)")
    ap.add_argument("--repeat", type=int, default=1, help="runs of each, the best one counted")
    a = ap.parse_args()
    simulated = a.duration or mp.describe(mp.DEFAULT_SNAKECROSS, a.scenario)["duration"]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for transport in ["package", "serve"]:
            out = os.path.join(tmp, transport)
            wall = min(physics_run(a.scenario, out, transport, a.duration) for _ in range(a.repeat))
            rows.append((f"physics run, controller via {transport}", wall))
        same = filecmp.cmp(os.path.join(tmp, "package", "physics.jsonl"),
                           os.path.join(tmp, "serve", "physics.jsonl"), shallow=False)
    wall = min(mujoco_alone(a.scenario, a.duration) for _ in range(a.repeat))
    rows.append(("MuJoCo's steps alone, robot holding", wall))
    print(f"{os.path.basename(a.scenario)}, {simulated:g} s simulated, best of {a.repeat}:")
    print("| what | wall [s] | x real time |")
    print("| --- | --- | --- |")
    for name, wall in rows:
        print(f"| {name} | {wall:.1f} | {simulated / wall:.1f} |")
    print(f"records of the two transports identical: {same}")
    if not same:
        sys.exit(1)


if __name__ == "__main__":
    main()
