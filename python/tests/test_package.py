"""The Python package against the command line it binds: the controller's
step against `snakecross serve`'s replies, `eval` against `snakecross eval`.

Run from anywhere after `pip install ./python` and `cargo build --release`:

    python3 -m pytest python/tests
"""

import json
import math
import os
import subprocess
import sys
import tomllib

import numpy as np
import pytest

import snakecross

REPOSITORY = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BINARY = os.path.join(REPOSITORY, "target", "release", "snakecross")
sys.path.insert(0, os.path.join(REPOSITORY, "examples", "python"))
from snake_client import SnakeController, logged_cycles  # noqa: E402


def path(*parts):
    return os.path.join(REPOSITORY, *parts)


@pytest.fixture(scope="module")
def condition1_log(tmp_path_factory):
    """The measurements of a whole condition-1 run in the kinematic plant."""
    out = tmp_path_factory.mktemp("condition1")
    subprocess.run(
        [BINARY, "run", path("scenarios", "condition1.toml"), "--out", str(out)],
        check=True,
        stdout=subprocess.DEVNULL,
    )
    return list(logged_cycles(os.path.join(out, "log.csv")))


def test_step_equals_serve_bit_for_bit_over_condition1(condition1_log):
    scenario = path("scenarios", "condition1.toml")
    package = snakecross.Controller.from_scenario(scenario)
    served = SnakeController(scenario, BINARY)
    phases = set()
    try:
        for k, (m, logged) in enumerate(condition1_log):
            reply = served.step(**m)
            psi_dot, status = package.step(m["t"], m["head_position"], m["head_axis"], np.array(m["psi"]))
            assert isinstance(psi_dot, np.ndarray) and psi_dot.shape == (17,)
            # JSON's shortest round-trip numbers read back to the same floats
            assert psi_dot.tolist() == reply["psi_dot"], f"cycle {k}"
            assert psi_dot.tolist() == logged, f"cycle {k}: the in-process run's command"
            # the status's fixed-size arrays come as tuples, JSON's as lists
            assert json.loads(json.dumps(status)) == reply["status"], f"cycle {k}"
            phases.add(status["phase"])
    finally:
        served.close()
    assert len(condition1_log) == 1600
    # the run crosses: every phase of the method was answered alike
    assert {"approach", "straddle", "head_adaptive"} <= phases, phases


def test_a_refused_measurement_raises_with_the_protocols_code():
    scenario = path("scenarios", "condition1.toml")
    package = snakecross.Controller.from_scenario(scenario)
    served = SnakeController(scenario, BINARY)
    bad = {"t": 0.0, "head_position": [0.0, 0.0, math.nan], "head_axis": [1.0, 0.0, 0.0], "psi": [0.0] * 17}
    try:
        with pytest.raises(snakecross.ControllerError) as refused:
            package.step(**bad)
        with pytest.raises(Exception) as by_serve:
            # JSON has no NaN: the line carries null, refused by its schema,
            # so compare with a value JSON can carry: an axis that is not unit
            served.step(**{**bad, "head_position": [0.0, 0.0, 0.0], "head_axis": [2.0, 0.0, 0.0]})
        with pytest.raises(snakecross.ControllerError) as same:
            package.step(**{**bad, "head_position": [0.0, 0.0, 0.0], "head_axis": [2.0, 0.0, 0.0]})
    finally:
        served.close()
    assert (refused.value.kind, refused.value.code) == ("measurement", "not_finite")
    assert "head_position" in refused.value.message
    assert (same.value.kind, same.value.code, same.value.message) == (
        by_serve.value.kind,
        by_serve.value.code,
        by_serve.value.message,
    )
    assert isinstance(refused.value, snakecross.SnakecrossError)


def test_psi_of_the_wrong_length_is_refused_not_truncated():
    package = snakecross.Controller.from_scenario(path("scenarios", "condition1.toml"))
    with pytest.raises(snakecross.ControllerError) as refused:
        package.step(0.0, [0.0, 0.0, 0.029], [1.0, 0.0, 0.0], [0.0] * 16)
    assert refused.value.code == "schema"
    assert "16 angles" in refused.value.message


def test_a_scenario_that_is_refused_names_the_file_and_key(tmp_path):
    text = open(path("scenarios", "condition1.toml")).read().replace("dt = 0.2 ", "dt = -0.2 ", 1)
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace('robot = "robots/paper.toml"', f'robot = "{path("robots", "paper.toml")}"'))
    with pytest.raises(snakecross.SnakecrossError) as refused:
        snakecross.Controller.from_scenario(str(bad))
    message = str(refused.value)
    assert "bad.toml" in message and "controller.dt" in message, message


def states_of(robot_file, seed):
    """States of every configuration kind of a robot: straddles, a free tail
    and the flat one, at random joint angles within the limits."""
    g = tomllib.load(open(robot_file, "rb"))
    n, lim = g["wheels"], g["joint_limit"]
    rng = np.random.default_rng(seed)
    configs = [(i_fe, i_re) for i_fe in range(1, n) for i_re in range(i_fe + 1, n + 1)
               if i_re - i_fe + 1 <= g["max_connection_wheels"]]
    # the free tail with the most connection wheels the robot has code for, and flat
    configs += [(n - g["max_connection_wheels"] + 1, n + 1), (n, n + 1)]
    for i_fe, i_re in configs:
        yield {
            "w_h": [float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), float(rng.uniform(-3, 3))],
            "psi": [float(x) for x in rng.uniform(-0.8 * lim, 0.8 * lim, 2 * n - 1)],
            "p_front": [float(rng.uniform(0.3, 0.8)), float(rng.uniform(-0.2, 0.2)), float(rng.uniform(0.0, 0.1))],
            "theta_front": [float(rng.uniform(-0.2, 0.2)), float(rng.uniform(-0.1, 0.1)), float(rng.uniform(-0.3, 0.3))],
            "i_fe": i_fe,
            "i_re": i_re,
            "d_d": 0.272,
            "d_r": 0.272,
            "g1": 0.7,
            "g2": 0.3,
            "w_r": [0.2, 0.0, float(rng.uniform(-3, 3))],
            "n_h": g["head_adaptive_wheels"],
        }


@pytest.mark.parametrize("name,robot", [(n, r) for n, r in snakecross.robots()])
def test_eval_equals_the_command_line_for_every_robot_file(name, robot, tmp_path):
    robot_file = path(robot)
    checked = 0
    for k, state in enumerate(states_of(robot_file, seed=len(name))):
        state_file = tmp_path / f"state{k}.json"
        state_file.write_text(json.dumps(state))
        cli = json.loads(
            subprocess.run([BINARY, "eval", robot_file, str(state_file)], check=True, capture_output=True, text=True).stdout
        )
        package = snakecross.eval(robot_file, state)
        assert set(package) == set(cli)
        assert package["config"] == cli["config"]
        for symbol, value in package.items():
            if symbol == "config":
                continue
            if value is None or isinstance(value, float):
                assert value == cli[symbol], (symbol, state)
                continue
            expected = np.array(cli[symbol], dtype=float)
            if value.size == 0:
                assert expected.size == 0, symbol
                continue
            assert value.shape == expected.shape, symbol
            # bit for bit: the same generated code, no rounding on either path
            assert np.array_equal(value, expected), (symbol, state)
            checked += 1
    assert checked > 100


def test_eval_of_the_documented_state_gives_its_documented_shapes():
    state = json.load(open(path("states", "paper_straddle.json")))
    q = snakecross.eval(path("robots", "paper.toml"), state)
    # a straddle with i_fe 2, i_re 5: n_c 4 wheels, m_c = 2 n_c - 1 = 7 joints
    assert q["config"]["n_c"] == 4 and q["config"]["m_c"] == 7
    assert q["J"].shape == (3, 10)  # J = dr/dq_c (9): 3 rows, 3 + m_c columns
    assert q["D"].shape == (1, 10)


def test_eval_refuses_a_bad_state_naming_the_key():
    state = json.load(open(path("states", "paper_straddle.json")))
    state["i_fe"] = 12
    with pytest.raises(snakecross.SnakecrossError) as refused:
        snakecross.eval(path("robots", "paper.toml"), state)
    assert "i_fe" in str(refused.value)
