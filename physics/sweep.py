#!/usr/bin/env python3
"""A family's runs in the MuJoCo plant, spread over Ray: the workers of
`snakecross sweep FAMILY --plant mujoco`, which starts this script, reads
its output and judges each record.

    python3 physics/sweep.py --scenarios OUT/scenarios --out OUT/runs --runs 1,2,3 --jobs 2

Each run is `OUT/scenarios/runNNN.toml` (its terrain, start and drawn build
under [plant], written by snakecross); its record goes to
`OUT/runs/runNNN/physics.jsonl`. One JSON line per finished run on standard
output, in the order they finish: {"run": K, "record": PATH} or {"run": K,
"error": MESSAGE}. Everything else (Ray's own messages) goes to standard
error.

Ray runs on this machine (--jobs workers, one core each) unless --address
names a cluster (`ray start --head` on one node, `ray start --address` on the
others); every node then needs the repository and the output folder at the
same paths and physics/requirements.txt and the Python package installed.
"""

import argparse
import json
import os
import sys

import ray

HERE = os.path.dirname(os.path.abspath(__file__))


@ray.remote(num_cpus=1)
def run_one(scenario, out):
    """One physics run; its record's path. The controller runs in the
    worker's process through the Python package."""
    sys.path.insert(0, HERE)
    import mujoco_plant as mp

    import time

    args = mp.build_parser().parse_args([scenario, "--out", out, "--quiet", "--no-report"])
    started = time.perf_counter()
    _, record = mp.run(args)
    return os.path.abspath(record), time.perf_counter() - started


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenarios", required=True, help="the folder of the runs' scenario files (runNNN.toml)")
    ap.add_argument("--out", required=True, help="the folder the runs' records go to (runNNN/)")
    ap.add_argument("--runs", required=True, help="the run numbers to run, comma-separated")
    ap.add_argument("--jobs", type=int, default=os.cpu_count(), help="workers on this machine (default: one a core)")
    ap.add_argument("--address", help="a Ray cluster's address (default: Ray on this machine)")
    a = ap.parse_args()
    runs = [int(k) for k in a.runs.split(",") if k]
    if a.jobs < 1:
        sys.exit("--jobs must be at least 1")
    if a.address:
        ray.init(address=a.address, log_to_driver=False)
    else:
        # "local": a Ray instance of its own, never one another sweep started
        ray.init(address="local", num_cpus=a.jobs, include_dashboard=False, log_to_driver=False)
    pending = {}
    for k in runs:
        scenario = os.path.abspath(os.path.join(a.scenarios, f"run{k:03}.toml"))
        pending[run_one.remote(scenario, os.path.abspath(os.path.join(a.out, f"run{k:03}")))] = k
    try:
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            k = pending.pop(done[0])
            try:
                record, wall = ray.get(done[0])
                line = {"run": k, "record": record}
                print(f"run {k}: {wall:.1f} s wall", file=sys.stderr, flush=True)
            except Exception as e:  # a worker's failure is that run's, not the sweep's
                line = {"run": k, "error": str(e).strip().splitlines()[-1]}
            print(json.dumps(line), flush=True)
    except KeyboardInterrupt:
        for ref in pending:
            ray.cancel(ref, force=True)
        sys.exit(130)
    finally:
        ray.shutdown()


if __name__ == "__main__":
    main()
