"""snakecross for Python: the controller and the generated exact kinematics
of a wheeled snake robot crossing from one plane onto another, from the
project's Rust crates (built with PyO3 and maturin).

    import snakecross
    ctl = snakecross.Controller.from_scenario("scenarios/condition1.toml")
    psi_dot, status = ctl.step(t, head_position, head_axis, psi)

- `Controller.from_scenario(path)`: the controller of a scenario, the one
  `snakecross serve` runs; `step` answers a measurement with the joint
  rates (a numpy array) and the status (a dict), exactly as a line of the
  protocol (docs/protocol.md) would be answered.
- `eval(robot, state)`: every quantity of a configuration (docs/model.md),
  numpy arrays keyed by symbol, as `snakecross eval` prints them.
- `describe(scenario)`: the scenario resolved, as `snakecross describe`.
- `robots()`: the robots with generated code in this build.
- `mjcf(build, terrain, head, heading)`: the MuJoCo model of a build of
  the robot, the one `physics/mujoco_plant.py` simulates.
- `SnakecrossError`: a file or value refused; `ControllerError`, a refused
  measurement, with the protocol's `kind`, `code` and `message`.

The method is the paper *Motion control of a snake robot moving between
two non-parallel planes*; docs/model.md pins its conventions.
"""

from ._native import (  # noqa: F401
    Controller,
    ControllerError,
    SnakecrossError,
    describe,
    eval,
    mjcf,
    robots,
)

__all__ = ["Controller", "ControllerError", "SnakecrossError", "describe", "eval", "mjcf", "robots"]
