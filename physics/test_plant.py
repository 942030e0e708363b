"""Physical invariants of the MuJoCo plant, checked against figures derived
by hand from the robot file (not from the plant's own code paths).

    python3 -m unittest physics/test_plant.py
"""

import os
import sys
import unittest

import mujoco
import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
import mujoco_plant as mp  # noqa: E402

SNAKECROSS = os.environ.get("SNAKECROSS", "target/release/snakecross")


def lying_straight_away_from_the_step():
    """Condition 2's robot and terrain, the robot straight with its head at
    x = -1 m: nothing but the ground under it."""
    desc = mp.describe(SNAKECROSS, "scenarios/condition2.toml")
    desc["initial"]["head"] = [-1.0, 0.0]
    desc["initial"]["psi"] = [0.0] * len(desc["initial"]["psi"])
    return desc


class AtRest(unittest.TestCase):
    """The paper's robot lying straight on the rear plane, servos holding."""

    @classmethod
    def setUpClass(cls):
        cls.desc = lying_straight_away_from_the_step()
        cls.phys = mp.PhysicalDefaults()
        cls.plant = mp.Plant(cls.desc, cls.phys)
        cls.state = cls.plant.advance(np.zeros(len(cls.plant.joint_q)), 1.0)

    def test_the_wheels_carry_the_whole_weight(self):
        g = self.desc["geometry"]
        mass = sum(g["link_masses"]) + 2 * g["wheels"] * g["wheel_mass"]
        self.assertAlmostEqual(mass, 1.386, places=9)  # PHYSICAL figures: 18 x 0.065 + 18 x 0.012
        self.assertAlmostEqual(sum(self.state["loads"]) / (mass * 9.81), 1.0, delta=0.002)
        self.assertTrue(all(self.state["grounded"]))
        self.assertEqual(self.state["housing_contacts"], [])

    def test_axles_ride_one_wheel_radius_above_the_ground(self):
        m = self.plant.measurement()
        self.assertAlmostEqual(m["head_position"][2], self.desc["geometry"]["wheel_radius"], delta=0.001)

    def test_centre_of_mass_is_where_the_masses_put_it(self):
        # straight, heading +x from the head at x = -1: link j's mass at its
        # midpoint, each wheel pair at the rear end of its even link
        g = self.desc["geometry"]
        ends = -1.0 - np.concatenate([[0.0], np.cumsum(g["link_lengths"])])
        moment = sum(m * (ends[j] + ends[j + 1]) / 2 for j, m in enumerate(g["link_masses"]))
        moment += sum(2 * g["wheel_mass"] * ends[2 * k] for k in range(1, g["wheels"] + 1))
        mass = sum(g["link_masses"]) + 2 * g["wheels"] * g["wheel_mass"]
        com = self.plant.data.subtree_com[self.plant.head]
        self.assertAlmostEqual(com[0], moment / mass, delta=0.002)
        self.assertAlmostEqual(com[1], 0.0, delta=0.001)


class PhysicsFaults(unittest.TestCase):
    """The `[faults]` the plant applies: a shove pushes the body sideways,
    a sliding pair loses its grip, a stalled servo holds its joint; each
    only within its time, measured on the robot lying straight."""

    def setUp(self):
        self.desc = lying_straight_away_from_the_step()
        self.plant = mp.Plant(self.desc, mp.PhysicalDefaults())
        self.plant.advance(np.zeros(len(self.plant.joint_q)), 1.0)

    def faults(self, **given):
        return mp.Faults(given, self.plant, mp.PhysicalDefaults().wheel_friction)

    def test_a_shove_pushes_the_body_sideways_only_while_it_lasts(self):
        f = self.faults(shove_link=10, shove_start=1.0, shove_duration=1.0, shove_force=30.0)
        y0 = self.plant.measurement()["head_position"][1]
        f.act(0.5)
        self.plant.advance(np.zeros(len(self.plant.joint_q)), 0.5)
        self.assertAlmostEqual(self.plant.measurement()["head_position"][1], y0, places=4)
        f.act(1.0)
        self.plant.advance(np.zeros(len(self.plant.joint_q)), 1.0)
        # 30 N against 1.0 of friction on 13.6 N of weight: the robot slides
        # toward its left (+y for a robot heading +x whose links point to -x)
        moved = self.plant.measurement()["head_position"][1] - y0
        self.assertGreater(abs(moved), 0.01)
        f.act(2.0)
        self.assertFalse(self.plant.data.xfrc_applied.any())

    def test_a_sliding_pair_loses_its_grip_for_the_slip_and_gets_it_back(self):
        f = self.faults(slip_wheel=6, slip_start=1.0, slip_duration=2.0)
        geoms = [self.plant.model.geom(f"wheel6{s}").id for s in "lr"]
        f.act(1.5)
        mujoco.mj_forward(self.plant.model, self.plant.data)
        contacts = [c for c in self.plant.data.contact[: self.plant.data.ncon] if set(c.geom) & set(geoms)]
        self.assertTrue(contacts)
        # MuJoCo's least friction, mjMINMU
        self.assertTrue(all(c.friction[0] <= 1e-5 for c in contacts), [c.friction[0] for c in contacts])
        f.act(3.0)
        mujoco.mj_forward(self.plant.model, self.plant.data)
        contacts = [c for c in self.plant.data.contact[: self.plant.data.ncon] if set(c.geom) & set(geoms)]
        self.assertTrue(all(c.friction[0] == 1.0 for c in contacts))

    def test_a_stalled_servo_is_given_no_rate_while_it_stalls(self):
        f = self.faults(stall_joint=4, stall_start=1.0, stall_duration=1.0, servo_error=0.1)
        rates = np.full(len(self.plant.joint_q), 0.2)
        np.testing.assert_allclose(f.rates(rates, 0.5), 0.22)
        during = f.rates(rates, 1.5)
        self.assertEqual(during[3], 0.0)
        np.testing.assert_allclose(np.delete(during, 3), 0.22)


class DrawnBuild(unittest.TestCase):
    """Builds drawn by a family's [plant] (snakecross draws them into each
    run's scenario file): the plant builds what the file says, and a drawn
    body at rest carries its whole drawn weight on its wheels, whatever
    their shape. The plant's defaults are the ones snakecross documents."""

    @classmethod
    def setUpClass(cls):
        import subprocess
        import tempfile

        cls.tmp = tempfile.mkdtemp()
        subprocess.run(
            [SNAKECROSS, "sweep", "families/ci_physics.toml", "--write-scenarios", "--out", cls.tmp],
            check=True, capture_output=True,
        )

    def test_the_plant_defaults_are_snakecross_s(self):
        desc = mp.describe(SNAKECROSS, "scenarios/condition2.toml")
        phys, body = mp.build_of(desc)
        self.assertEqual(phys, mp.PhysicalDefaults())
        g = desc["geometry"]
        self.assertEqual(body["wheel_track"], g["wheel_track"])
        self.assertEqual(body["link_masses"], g["link_masses"])
        self.assertEqual(body["wheel_masses"], [g["wheel_mass"]] * (2 * g["wheels"]))

    def test_a_drawn_build_is_the_scenario_file_s_and_rests_its_whole_weight(self):
        import tomllib

        shapes = set()
        for k in range(1, 5):
            path = os.path.join(self.tmp, f"run{k:03}.toml")
            with open(path, "rb") as f:
                drawn = tomllib.load(f)["plant"]
            desc = mp.describe(SNAKECROSS, path)
            phys, body = mp.build_of(desc)
            for name in ["servo_stiffness", "servo_damping", "servo_torque", "wheel_friction", "contact_time"]:
                self.assertEqual(getattr(phys, name), drawn[name], (k, name))
            self.assertTrue(100.0 <= phys.servo_stiffness <= 1000.0)
            self.assertAlmostEqual(phys.servo_damping, 3.0 * (phys.servo_stiffness / 400.0) ** 0.5, places=12)
            self.assertEqual(body["link_masses"], drawn["link_masses"])
            self.assertTrue(all(0.8 * 0.065 <= m <= 1.2 * 0.065 for m in body["link_masses"]))
            shapes.add(phys.wheel_cylinder)
            # at rest away from the step: the drawn weight on the wheels
            desc["initial"]["head"] = [-1.0, 0.0]
            desc["initial"]["psi"] = [0.0] * len(desc["initial"]["psi"])
            desc["geometry"] = body
            plant = mp.Plant(desc, phys)
            state = plant.advance(np.zeros(len(plant.joint_q)), 1.0)
            mass = sum(body["link_masses"]) + sum(body["wheel_masses"])
            self.assertAlmostEqual(sum(state["loads"]) / (mass * 9.81), 1.0, delta=0.005, msg=f"run {k}")
            self.assertEqual(state["housing_contacts"], [], f"run {k}")
        self.assertEqual(shapes, {0.0, 1.0}, "the four runs have both wheel shapes")


class Cantilever(unittest.TestCase):
    """Lifting the front of a straight robot by its pitch joints moves the
    load onto the wheels behind: the first loaded pair carries what hangs."""

    def test_a_raised_front_hangs_from_the_first_grounded_wheel(self):
        desc = lying_straight_away_from_the_step()
        plant = mp.Plant(desc, mp.PhysicalDefaults())
        plant.advance(np.zeros(len(plant.joint_q)), 0.5)
        rates = np.zeros(len(plant.joint_q))
        # pitch joint 6, at wheel 3, to -0.2 rad: R_7 = R_6 Ry(psi_6) tilts the
        # rear part's links up, so the lighter front (links 1-6) rises off the ground
        rates[5] = -0.2
        plant.advance(rates, 1.0)
        state = plant.advance(np.zeros(len(plant.joint_q)), 2.0)
        loads = np.array(state["loads"]).reshape(-1, 2).sum(axis=1)
        self.assertLess(loads[0] + loads[1], 0.05)
        self.assertGreater(loads[2], 2 * max(loads[3:]))
        self.assertAlmostEqual(sum(loads) / (1.386 * 9.81), 1.0, delta=0.002)
        # wheel 1 hangs 2 x 0.181 m ahead of wheel 3: raised by about 0.362 sin(0.2)
        head_z = plant.measurement()["head_position"][2]
        self.assertGreater(head_z, 0.029 + 0.06)



class ScanFormat(unittest.TestCase):
    """docs/sensing.md's scan format, implemented once in Rust and once
    here: the same scene cast by both gives the same ranges, ray by ray,
    and both round the scans a cycle the same way."""

    def test_the_plant_reads_what_snakecross_casts_from_the_initial_pose(self):
        import json
        import subprocess

        for name in ["condition1_sensed", "step_down_sensed"]:
            scenario = f"scenarios/{name}.toml"
            desc = mp.describe(SNAKECROSS, scenario)
            rust = json.loads(
                subprocess.run(
                    [SNAKECROSS, "describe", scenario, "--scan"], check=True, capture_output=True, text=True
                ).stdout
            )
            plant = mp.Plant(desc, mp.PhysicalDefaults())
            config = dict(desc["sensor"], range_noise=0.0, dropout=0.0)
            sensor = mp.RangeSensor(config, plant.model, plant.data)
            head = np.array(rust["head_position"])
            frame = np.array(rust["head_frame"]).reshape(3, 3)
            ours = sensor.scan(head, frame)
            self.assertEqual([len(f) for f in ours], [len(f) for f in rust["scan"]])
            for k, (a, b) in enumerate(zip(ours, rust["scan"])):
                hits = [(x, y) for x, y in zip(a, b) if x < config["range_max"] or y < config["range_max"]]
                self.assertGreater(len(hits), len(a) // 4, f"{name} fan {k}: too few hits to compare")
                worst = max(abs(x - y) for x, y in hits)
                self.assertLess(worst, 1e-6, f"{name} fan {k}: ranges differ by {worst} m")

    def test_scans_a_cycle_round_halves_up_as_the_rust_code_does(self):
        # Rust's f64::round takes halves away from zero; Python's round() to even
        for rate, dt, scans in [(10, 0.05, 1), (10, 0.25, 3), (10, 0.45, 5), (10, 0.2, 2), (1, 0.2, 1)]:
            self.assertEqual(mp.scans_per_cycle(rate, dt), scans, (rate, dt))



class ShortCrossing(unittest.TestCase):
    """The first 150 s of condition 2 in physics, through `snakecross serve`
    and `snakecross report`: from rest 1 m before the edge the robot travels
    to the step, lifts its head onto it and carries wheel 1 onto it, and it
    stays statically safe throughout (no housing on the terrain, the centre
    of mass at least 10 mm inside the support of the loaded wheels)."""

    def test_condition2_from_rest_lands_wheel_1_statically_safe(self):
        import subprocess
        import tempfile

        with tempfile.TemporaryDirectory() as out:
            subprocess.run(
                [sys.executable, "physics/mujoco_plant.py", "scenarios/condition2.toml",
                 "--duration", "150", "--out", out, "--snakecross", SNAKECROSS,
                 "--report-only"],  # 150 s does not cross: the verdict fails by design
                check=True, capture_output=True, text=True,
            )
            with open(os.path.join(out, "summary.txt")) as f:
                summary = f.read()
            with open(os.path.join(out, "log.csv")) as f:
                log = f.read()
            # issue 40.8: `report` without --out writes beside the record,
            # never over the scenario's kinematic outputs (out/condition2)
            kinematic = os.path.join("out", "condition2", "summary.txt")
            before = os.stat(kinematic).st_mtime_ns if os.path.exists(kinematic) else None
            os.remove(os.path.join(out, "summary.txt"))
            subprocess.run(
                [SNAKECROSS, "report", "scenarios/condition2.toml", os.path.join(out, "physics.jsonl"),
                 "--report-only"],
                check=True, capture_output=True, text=True,
            )
            self.assertTrue(os.path.exists(os.path.join(out, "summary.txt")))
            after = os.stat(kinematic).st_mtime_ns if os.path.exists(kinematic) else None
            self.assertEqual(before, after, "report wrote over the kinematic run's summary")
        self.assertNotIn("link housings on the terrain", summary)
        self.assertIn("PASS housing", summary)
        self.assertIn("PASS support", summary)
        margin = float(summary.split("smallest support margin: ")[1].split(" mm")[0])
        self.assertGreaterEqual(margin, 10.0, summary)
        # by 150 s wheel 1 rests on the step: the front-end wheel is a later one
        rows = [line.split(",") for line in log.splitlines()[1:] if not line.startswith("#")]
        header = log.splitlines()[0].split(",")
        i_fe = header.index("i_fe")
        self.assertGreaterEqual(int(rows[-1][i_fe]), 2, summary)


class RangeSensorOnTheHead(unittest.TestCase):
    """The range sensor's rays cast in MuJoCo meet the terrain where the
    scenario's geometry puts it (derived by hand, not by the plant)."""

    @classmethod
    def setUpClass(cls):
        cls.desc = mp.describe(SNAKECROSS, "scenarios/condition1_sensed.toml")
        cls.plant = mp.Plant(cls.desc, mp.PhysicalDefaults())
        cls.config = dict(cls.desc["sensor"], range_noise=0.0, dropout=0.0)
        cls.sensor = mp.RangeSensor(cls.config, cls.plant.model, cls.plant.data)

    def test_a_level_ray_meets_the_riser_and_a_ray_down_the_ground(self):
        # heading +x, level: the riser of condition 1 (roll only) is the
        # plane x = p_front.x; the ground is z = 0
        frame = np.column_stack([[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]])
        head = np.array([0.0, 0.146, 0.029])
        p_front = self.desc["terrain"]["p_front"]
        mount_up = self.config["mount"][2]
        level = dict(tilt=0.0, roll=0.0, fov=0.2, rays=3)
        down = dict(tilt=0.3, roll=0.0, fov=0.2, rays=3)
        sensor = mp.RangeSensor(dict(self.config, fan=[level, down]), self.plant.model, self.plant.data)
        ranges = sensor.scan(head, frame)
        self.assertAlmostEqual(ranges[0][1], p_front[0] - head[0], delta=1e-9)
        self.assertAlmostEqual(ranges[1][1], (head[2] + mount_up) / np.sin(0.3), delta=1e-9)

    def test_readings_beyond_the_range_read_as_range_max_and_dropouts_as_none(self):
        frame = np.column_stack([[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]])
        up = dict(tilt=-0.5, roll=0.0, fov=0.2, rays=3)  # above the step: nothing to meet
        config = dict(self.config, fan=[up], dropout=0.5)
        sensor = mp.RangeSensor(config, self.plant.model, self.plant.data)
        head = np.array([0.0, 0.146, 0.029])
        readings = [r for _ in range(200) for r in sensor.scan(head, frame)[0]]
        lost = sum(r is None for r in readings) / len(readings)
        self.assertAlmostEqual(lost, 0.5, delta=0.07)
        self.assertTrue(all(r is None or r == config["range_max"] for r in readings))

class CommandLine(unittest.TestCase):
    """Issues 40.4 and 40.12: the plant's command line from any folder."""

    SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "mujoco_plant.py")

    def plant(self, *args, cwd):
        import subprocess

        return subprocess.run([sys.executable, self.SCRIPT, *args], capture_output=True, text=True, cwd=cwd)

    def test_issue_40_4_a_refused_scenario_shows_snakecross_message_and_code_from_any_folder(self):
        import tempfile

        with tempfile.TemporaryDirectory() as elsewhere:
            missing = self.plant(os.path.join(elsewhere, "nosuch.toml"), cwd=elsewhere)
            self.assertEqual(missing.returncode, 1, missing.stderr)
            self.assertIn("nosuch.toml: cannot read", missing.stderr)
            self.assertNotIn("Traceback", missing.stderr)
            broken = os.path.join(elsewhere, "broken.toml")
            with open(broken, "w") as f:
                f.write("robot = [\n")
            refused = self.plant(broken, cwd=elsewhere)
            self.assertEqual(refused.returncode, 1, refused.stderr)
            self.assertIn("broken.toml", refused.stderr)
            self.assertIn("not valid TOML", refused.stderr)
            self.assertNotIn("Traceback", refused.stderr)

    def test_issue_40_4_a_repository_scenario_runs_from_any_folder(self):
        import tempfile

        scenario = os.path.join(mp.REPOSITORY, "scenarios", "condition1.toml")
        with tempfile.TemporaryDirectory() as elsewhere:
            shown = self.plant(scenario, "--duration", "1", "--no-report", "--quiet",
                               "--out", "run", cwd=elsewhere)
            self.assertEqual(shown.returncode, 0, shown.stderr)
            self.assertTrue(os.path.exists(os.path.join(elsewhere, "run", "physics.jsonl")))

    def test_issue_40_12_help_lists_every_physical_figure_and_every_option(self):
        shown = self.plant("--help", cwd=os.getcwd())
        self.assertEqual(shown.returncode, 0)
        text = " ".join(shown.stdout.split())
        for field in mp.dataclasses.fields(mp.PhysicalDefaults):
            self.assertIn(f"{field.name} ({field.default})", text)
        for option in ["--snakecross", "--quiet", "--set", "--report-only"]:
            self.assertIn(option, text)
        unknown = self.plant("scenarios/condition1.toml", "--bogus", cwd=os.getcwd())
        self.assertEqual(unknown.returncode, 2)
        import subprocess

        for script in ["sweep.py", "benchmark.py"]:
            path = os.path.join(os.path.dirname(self.SCRIPT), script)
            for args, code in [(["--help"], 0), (["--bogus"], 2)]:
                done = subprocess.run([sys.executable, path, *args], capture_output=True, text=True)
                self.assertEqual(done.returncode, code, (script, args, done.stderr))



if __name__ == "__main__":
    unittest.main()
