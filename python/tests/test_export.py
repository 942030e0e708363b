"""The robot in URDF and MJCF (`snakecross export`, `snakecross
import-urdf`): the URDF read by an independent parser, MuJoCo's own URDF
compiler, places every wheel where the generated kinematics (`eval`) do,
over random joint angles; its masses put the centre of mass where the
statics do; a URDF read back gives the robot file; the MJCF of a scenario
is the model the MuJoCo plant simulates."""

import os
import subprocess
import sys
import tomllib

import mujoco
import numpy as np
import pytest

import snakecross

REPOSITORY = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BINARY = os.path.join(REPOSITORY, "target", "release", "snakecross")


def path(*parts):
    return os.path.join(REPOSITORY, *parts)


def export(file, *flags):
    return subprocess.run([BINARY, "export", file, *flags], check=True, capture_output=True, text=True).stdout


ROBOTS = [(n, r) for n, r in snakecross.robots()]


@pytest.mark.parametrize("name,robot", ROBOTS)
def test_the_urdf_places_the_wheels_and_the_centre_of_mass_where_eval_does(name, robot):
    robot_file = path(robot)
    g = tomllib.load(open(robot_file, "rb"))
    n, lim, r_w = g["wheels"], g["joint_limit"], g["wheel_radius"]
    # MuJoCo would fuse the root link, fixed to the world, into the world
    # body and drop its mass: its compiler is told to keep it
    urdf = export(robot_file, "--urdf").replace(
        "</robot>", '<mujoco><compiler fusestatic="false"/></mujoco></robot>'
    )
    model = mujoco.MjModel.from_xml_string(urdf)
    data = mujoco.MjData(model)
    joints = [model.joint(f"psi{j}").qposadr[0] for j in range(1, 2 * n)]
    wheels = [(model.body(f"wheel{k}l").id, model.body(f"wheel{k}r").id) for k in range(1, n + 1)]
    root = model.body("link1").id
    rng = np.random.default_rng(len(name))
    # the head at the origin on the level plane, heading 0: its link frame
    # is the URDF root's, one wheel radius up
    up = np.array([0.0, 0.0, r_w])
    worst = 0.0
    for _ in range(20):
        psi = rng.uniform(-lim, lim, 2 * n - 1)
        data.qpos[joints] = psi
        mujoco.mj_forward(model, data)
        state = {
            "w_h": [0.0, 0.0, 0.0],
            "psi": [float(x) for x in psi],
            "p_front": [0.0, 0.0, 0.0],
            "theta_front": [0.0, 0.0, 0.0],
            "i_fe": n,
            "i_re": n + 1,
            "d_d": 0.2,
            "d_r": 0.2,
            "g1": 0.7,
            "g2": 0.3,
            "w_r": [0.0, 0.0, 0.0],
            "n_h": g["head_adaptive_wheels"],
        }
        q = snakecross.eval(robot_file, state)
        for k, (left, right) in enumerate(wheels):
            l, r = data.xpos[left], data.xpos[right]
            centre = q["wheel_centres"][:, k] - up
            worst = max(worst, np.max(np.abs((l + r) / 2 - centre)))
            # the axle: left to right is minus the model's axle direction
            axle = (l - r) / np.linalg.norm(l - r)
            worst = max(worst, np.max(np.abs(axle - q["axles"][:, k])))
        worst = max(worst, np.max(np.abs(data.subtree_com[root] - (q["com"] - up))))
    print(f"{name}: largest difference {worst:.1e} m")
    assert worst < 1e-9, worst


@pytest.mark.parametrize("name,robot", ROBOTS)
def test_a_urdf_read_back_gives_the_robot_file(name, robot, tmp_path):
    urdf = tmp_path / f"{name}.urdf"
    urdf.write_text(export(path(robot), "--urdf"))
    back = subprocess.run([BINARY, "import-urdf", str(urdf)], check=True, capture_output=True, text=True).stdout
    imported, original = tomllib.loads(back), tomllib.load(open(path(robot), "rb"))
    n = original["wheels"]
    # the robot file's defaults, spelled out as the import writes them
    lengths = original.get("link_lengths") or [original["link_length"]] * (2 * n)
    assert imported.pop("link_lengths") == lengths
    masses = original.get("link_masses") or [
        original.get("link_mass", 0.065 / 0.0905 * l) for l in lengths
    ]
    assert imported.pop("link_masses") == pytest.approx(masses, rel=1e-15)
    assert imported.pop("wheel_mass") == original.get("wheel_mass", 0.012)
    assert imported.pop("wheel_track") == original.get("wheel_track", 0.08)
    for key in ("link_length", "link_lengths", "link_mass", "link_masses", "wheel_mass", "wheel_track"):
        original.pop(key, None)
    assert imported == original


def test_the_mjcf_of_a_scenario_is_the_model_the_plant_simulates():
    sys.path.insert(0, path("physics"))
    import mujoco_plant as mp

    scenario = path("scenarios", "condition2.toml")
    desc = mp.describe(BINARY, scenario)
    phys, body = mp.build_of(desc)
    plant = mp.build_mjcf(dict(desc, geometry=body), phys)
    assert export(scenario, "--mjcf") == plant + "\n"
