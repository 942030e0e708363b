"""`snakecross sweep FAMILY --plant mujoco` end to end on the CI family
(families/ci_physics.toml: four runs, each on its own drawn build, Ray on
this machine): the table, its build columns, the verdicts, and a resume.

    python3 -m unittest physics/test_sweep.py      (needs cargo build --release)
"""

import csv
import os
import subprocess
import tempfile
import tomllib
import unittest

SNAKECROSS = os.environ.get("SNAKECROSS", "target/release/snakecross")
FAMILY = "families/ci_physics.toml"


def sweep(out, *more):
    return subprocess.run([SNAKECROSS, "sweep", FAMILY, "--plant", "mujoco", "--out", out, *more],
                          capture_output=True, text=True)


class PhysicsSweep(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.out = tempfile.mkdtemp()
        cls.done = sweep(cls.out)
        with open(os.path.join(cls.out, "sweep.csv"), newline="") as f:
            cls.rows = list(csv.DictReader(f))

    def test_every_run_crosses_with_every_physics_bar_but_the_rested_load(self):
        # the family's pass rate is 0: the rested-load bar (0.5 N on every
        # rested pair) fails in every MuJoCo run today (issue 36 item 4);
        # every other physics bar must hold on every drawn build
        self.assertEqual(self.done.returncode, 0, self.done.stderr)
        self.assertEqual(len(self.rows), 4)
        for r in self.rows:
            self.assertEqual(r["crossed"], "true", r)
            self.assertTrue(set(r["failed"].split()) <= {"rested_load"}, r)
            self.assertEqual(r["ended"], "complete", r)
            self.assertLess(float(r["head_rms_mm"]), 5.0, r)
            self.assertGreater(float(r["support_margin_mm"]), 10.0, r)
        self.assertIn("4 runs of scenarios/paper_any.toml", self.done.stdout)

    def test_the_table_has_each_run_s_drawn_build(self):
        for r in self.rows:
            k = int(r["run"])
            with open(os.path.join(self.out, "scenarios", f"run{k:03}.toml"), "rb") as f:
                build = tomllib.load(f)["plant"]
            for name in ["servo_stiffness", "servo_damping", "servo_torque", "wheel_friction",
                         "housing_friction", "contact_time", "wheel_cylinder", "wheel_track"]:
                self.assertAlmostEqual(float(r[name]), build[name], places=6, msg=(k, name))
            mass = sum(build["link_masses"]) + sum(build["wheel_masses"])
            self.assertAlmostEqual(float(r["mass_kg"]), mass, places=4)
        # each run its own build: no two alike
        self.assertEqual(len({r["servo_stiffness"] for r in self.rows}), 4)
        # records are deleted once judged unless --keep-records
        self.assertFalse(any(f.endswith(".jsonl") for _, _, fs in os.walk(os.path.join(self.out, "runs")) for f in fs))

    def test_a_sweep_resumes_from_its_partial_rows(self):
        out = tempfile.mkdtemp()
        with open(os.path.join(self.out, "sweep.csv")) as f:
            lines = f.read().splitlines()
        # three runs' rows as an interrupted sweep leaves them
        with open(os.path.join(out, "sweep.csv.partial"), "w") as f:
            f.write("\n".join(lines[:4]) + "\n")
        again = sweep(out)
        self.assertEqual(again.returncode, 0, again.stderr)
        self.assertIn("3 runs kept", again.stdout)
        with open(os.path.join(out, "sweep.csv")) as f:
            self.assertEqual(f.read().splitlines(), lines)
        self.assertEqual(sorted(os.listdir(os.path.join(out, "scenarios"))), ["run004.toml"])


if __name__ == "__main__":
    unittest.main()
