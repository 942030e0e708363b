#!/usr/bin/env python3
"""Scenarios in MuJoCo over an ensemble of plausible builds of the robot.

    python3 physics/ensemble.py scenarios/condition1.toml scenarios/step_down.toml --builds 10
    python3 physics/ensemble.py --family families/paper.toml --runs 20

Each scenario runs once per build seed (1..N, or --first-seed on) in
physics/mujoco_plant.py with `--build-seed`: the servos, friction, contact
softness, masses, track and wheel shape drawn from the plant's ENSEMBLE
ranges, the controller's model at the nominal figures. Each run's record,
plots, summary, result.json and build.json go to OUT/NAME/bSEED; a run whose
result.json is there already is kept (an interrupted ensemble goes on from
where it stopped). OUT/ensemble.csv has one row a run: its verdict, its
figures and the drawn build; the summary gives the pass rate of each
scenario, on every physics bar and on the bars without the rested-load one.

With --family, the scenarios are the family's runs (`snakecross sweep
FAMILY --write-scenarios`: its terrains and starts, drawn or listed), the
first --runs of them, each on its own build: run k's build seed is
1000 k + b for b = 1..--builds (one build a run by default).
"""

import argparse
import concurrent.futures
import csv
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import mujoco_plant as mp  # noqa: E402

FIGURES = ["head_rms_mm", "head_max_mm", "clearance_mm", "support_margin_mm", "least_rested_load_n"]
BUILD = [
    "servo_stiffness",
    "servo_torque",
    "wheel_friction",
    "housing_friction",
    "contact_time",
    "wheel_cylinder",
    "wheel_track",
]


def run_one(scenario, seed, out, snakecross):
    """One scenario on build `seed` into `out`; its result and build."""
    result = os.path.join(out, "result.json")
    if not os.path.exists(result):
        os.makedirs(out, exist_ok=True)
        with open(os.path.join(out, "plant.log"), "w") as log:
            done = subprocess.run(
                [sys.executable, os.path.join(HERE, "mujoco_plant.py"), scenario, "--build-seed", str(seed),
                 "--out", out, "--report-only", "--quiet", "--snakecross", snakecross],
                stdout=log, stderr=subprocess.STDOUT,
            )
        if done.returncode != 0 or not os.path.exists(result):
            return {"error": f"the plant failed (exit {done.returncode}): see {out}/plant.log"}
    with open(result) as f:
        r = json.load(f)
    with open(os.path.join(out, "build.json")) as f:
        r["build"] = json.load(f)
    return r


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scenarios", nargs="*", help="scenario files")
    ap.add_argument("--family", help="a family file: its runs are the scenarios")
    ap.add_argument("--runs", type=int, help="with --family: its first RUNS runs (default all)")
    ap.add_argument("--builds", type=int, help="builds a scenario (default 10; with --family 1)")
    ap.add_argument("--first-seed", type=int, default=1, help="the first build seed (default 1)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count(), help="runs at once (default: one a core)")
    ap.add_argument("--out", default=os.path.join("out", "ensemble"), help="output folder (default out/ensemble)")
    ap.add_argument("--snakecross", default=mp.DEFAULT_SNAKECROSS, help="the snakecross binary")
    args = ap.parse_args()
    if bool(args.family) == bool(args.scenarios):
        ap.error("give scenario files or --family, not both")
    builds = args.builds or (1 if args.family else 10)
    if builds < 1 or args.jobs < 1 or (args.runs is not None and args.runs < 1):
        sys.exit("--builds, --runs and --jobs must be at least 1")
    if args.family:
        where = os.path.join(args.out, "scenarios")
        done = subprocess.run([args.snakecross, "sweep", args.family, "--write-scenarios", "--out", where])
        if done.returncode != 0:
            sys.exit(done.returncode)
        files = sorted(f for f in os.listdir(where) if f.startswith("run") and f.endswith(".toml"))
        args.scenarios = [os.path.join(where, f) for f in files[: args.runs]]
        runs = [(sc, 1000 * int(os.path.basename(sc)[3:6]) + b) for sc in args.scenarios for b in range(1, builds + 1)]
    else:
        seeds = range(args.first_seed, args.first_seed + builds)
        runs = [(sc, seed) for sc in args.scenarios for seed in seeds]
    name = lambda sc: os.path.splitext(os.path.basename(sc))[0]  # noqa: E731
    results = {}
    with concurrent.futures.ProcessPoolExecutor(max_workers=args.jobs) as pool:
        futures = {
            pool.submit(run_one, sc, seed, os.path.join(args.out, name(sc), f"b{seed}"), args.snakecross): (sc, seed)
            for sc, seed in runs
        }
        for k, f in enumerate(concurrent.futures.as_completed(futures), 1):
            sc, seed = futures[f]
            r = f.result()
            results[(sc, seed)] = r
            verdict = r.get("error") or ("PASS" if r["passed"] else "FAIL " + " ".join(r["failed"]))
            print(f"[{k}/{len(runs)}] {name(sc)} build {seed}: {verdict}", file=sys.stderr, flush=True)
    os.makedirs(args.out, exist_ok=True)
    table = os.path.join(args.out, "ensemble.csv")
    with open(table, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["scenario", "build_seed", "passed", "passed_without_rested_load", "failed", *FIGURES, *BUILD])
        for sc, seed in runs:
            r = results[(sc, seed)]
            if "error" in r:
                w.writerow([name(sc), seed, "error", "error", r["error"]])
                continue
            others = [b for b in r["failed"] if b != "rested_load"]
            w.writerow([name(sc), seed, r["passed"], not others, " ".join(r["failed"]),
                        *[r.get(k) for k in FIGURES], *[r["build"].get(k) for k in BUILD]])
    def rates(label, mine):
        mine = [r for r in mine if "error" not in r]
        every = sum(r["passed"] for r in mine)
        without = sum(all(b == "rested_load" for b in r["failed"]) for r in mine)
        print(f"{label}: {every} of {len(mine)} pass every physics bar, {without} every bar but the rested load")

    if args.family:
        rates(f"family {args.family}, {len(runs)} runs, a build each", list(results.values()))
    else:
        for sc in args.scenarios:
            rates(f"{name(sc)} on {builds} builds", [results[(s, seed)] for s, seed in runs if s == sc])
    print(f"table in {table}")


if __name__ == "__main__":
    main()
