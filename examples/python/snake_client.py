#!/usr/bin/env python3
"""Drive the snakecross controller from Python over its line protocol.

A simulator (MuJoCo, PyBullet, a ROS bridge) keeps one `SnakeController` and
calls `step` once per control cycle with what its sensors measure; the reply
holds the joint rates to apply for the next cycle and the controller status.
Only the standard library is used.

Demo: replay the measurements of a logged run and check that every command
equals the logged one exactly, then report the round-trip time per cycle:

    cargo run --release                        # writes out/condition1/log.csv
    cargo build --release
    python3 examples/python/snake_client.py out/condition1/log.csv --repeat 10

`--one-cpu` runs this script and the server on CPU 0 (Linux): in a virtual
machine that removes the cost of waking an idle CPU for every line.
"""

import argparse
import csv
import json
import os
import subprocess
import sys
import time


class ControllerError(Exception):
    """The controller refused a line; `kind`, `code`, `message` say why."""

    def __init__(self, error):
        super().__init__(f"{error['kind']}/{error['code']}: {error['message']}")
        self.kind, self.code, self.message = error["kind"], error["code"], error["message"]


class SnakeController:
    """One `snakecross serve SCENARIO` process: the scenario gives the robot,
    the terrain estimate and the controller parameters."""

    def __init__(self, scenario, server="target/release/snakecross"):
        self.proc = subprocess.Popen(
            [server, "serve", scenario],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            text=True,
            bufsize=1,
        )

    def step(self, t, head_position, head_axis, psi, terrain=None, head_frame=None, scans=None):
        """One cycle. head_position [m] and head_axis (unit, rearward along the
        head link) in the world frame; psi: every joint angle [rad]; terrain:
        optionally a new estimate {"p_front": [..], "theta_front": [..]}; for a
        scenario with a [sensor]: head_frame (R_1 row-major) and scans (each
        scan a list of fans' ranges, None for a dropout).
        Returns the reply: {"line", "t", "psi_dot": [...], "status": {...}},
        with "terrain" (the one in use) where the controller estimates it."""
        m = {"t": t, "head_position": head_position, "head_axis": head_axis, "psi": psi}
        if terrain is not None:
            m["terrain"] = terrain
        if scans is not None:
            m["head_frame"] = head_frame
            m["scans"] = scans
        self.proc.stdin.write(json.dumps(m) + "\n")
        self.proc.stdin.flush()
        reply = json.loads(self.proc.stdout.readline())
        if "error" in reply:
            raise ControllerError(reply["error"])
        return reply

    def close(self):
        self.proc.stdin.close()
        self.proc.wait()


def logged_cycles(path):
    """(measurement, logged psi_dot) per row of a `snakecross run` log."""
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    header, rows = rows[0], rows[1:]
    col = {name: i for i, name in enumerate(header)}
    joints = sum(1 for name in header if name.startswith("psi_") and not name.startswith("psi_dot"))
    for r in rows:
        num = lambda name: float(r[col[name]])
        yield (
            {
                "t": num("t_s"),
                "head_position": [num("head_x_m"), num("head_y_m"), num("head_z_m")],
                "head_axis": [num("R1_00"), num("R1_10"), num("R1_20")],
                "psi": [num(f"psi_{j}_rad") for j in range(1, joints + 1)],
            },
            [num(f"psi_dot_{j}_rad_s") for j in range(1, joints + 1)],
        )


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("log", help="log.csv of a run, e.g. out/condition1/log.csv")
    p.add_argument("--scenario", default="scenarios/condition1.toml", help="the scenario the log was run with")
    p.add_argument("--server", default="target/release/snakecross", help="the snakecross binary")
    p.add_argument("--repeat", type=int, default=1, help="replay the log this many times (a new server each time)")
    p.add_argument("--one-cpu", action="store_true", help="run this script and the server on CPU 0")
    a = p.parse_args()
    if a.one_cpu:
        os.sched_setaffinity(0, {0})  # the server, started after this, inherits it
    cycles = list(logged_cycles(a.log))
    elapsed, lines = 0.0, 0
    for _ in range(a.repeat):
        ctl = SnakeController(a.scenario, a.server)
        ctl.step(**cycles[0][0])  # the first line also waits for the server to start: not timed
        start = time.perf_counter()
        for k, (m, logged) in enumerate(cycles[1:], start=1):
            reply = ctl.step(**m)
            if reply["psi_dot"] != logged:
                sys.exit(f"cycle {k} (t = {m['t']} s): command {reply['psi_dot']} differs from the log's {logged}")
        elapsed += time.perf_counter() - start
        lines += len(cycles) - 1
        ctl.close()
    phase = reply["status"]["phase"]
    print(f"{lines} lines replayed; every command equals the log's exactly; last phase {phase}")
    print(f"{elapsed / lines * 1e6:.1f} us per cycle, round trip from Python (encode, pipe, controller, pipe, decode)")


if __name__ == "__main__":
    main()
