#!/usr/bin/env python3
"""A physics plant for snakecross: the robot of a scenario in MuJoCo.

The robot has rigid links with mass, passive wheels with friction and
position servos; the terrain is solid. The controller is the project's own:
in this process through the Python package (`pip install ./python`), or
over its line protocol (`snakecross serve SCENARIO`) as a real robot or
another simulator would drive it; both answer alike bit for bit. Every cycle is recorded as
one JSON line; `snakecross report` turns the record into the same log,
summary and plots as the kinematic simulation.

    python3 physics/mujoco_plant.py scenarios/condition1.toml --out out/physics/condition1

The robot's geometry and masses, the terrain, the initial pose, the control
cycle and the faults come from the scenario (resolved by `snakecross
describe`). The figures a physics model needs beyond them (servos,
friction, contacts, the build's masses and track) come from the
scenario's `[plant]`, with the reference robot's figures as defaults
(`PhysicalDefaults`; docs/physics.md gives their sources and meaning), and
`--set NAME=VALUE` changes one for a run.
"""

import argparse
import copy
import dataclasses
import json
import math
import os
import subprocess
import sys
import time

import mujoco
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "examples", "python"))
from snake_client import ControllerError, SnakeController  # noqa: E402


@dataclasses.dataclass
class PhysicalDefaults:
    """What a physics model needs beyond the robot file, for the reference robot."""

    link_width: float = 0.05  # box of a link's mass [m] (its length is the link's)
    link_height: float = 0.044
    housing_radius: float = 0.022  # collision capsule along each link's centre line [m]
    servo_stiffness: float = 400.0  # [N m/rad]
    servo_damping: float = 3.0  # [N m s/rad], on the rate error
    servo_armature: float = 0.002  # rotor inertia [kg m^2]
    servo_torque: float = 10.0  # largest servo torque [N m]
    servo_rate: float = 6.0  # largest rate the servo follows [rad/s]
    joint_stop_margin: float = 0.05  # mechanical stop beyond psi_lim [rad]
    wheel_friction: float = 1.0  # Coulomb, wheel on terrain
    wheel_drag: float = 2e-5  # bearing drag [N m s/rad]
    housing_friction: float = 0.5
    gravity: float = 9.81  # [m/s^2]
    timestep: float = 0.001  # physics step [s]
    settle_time: float = 1.0  # the robot settles on its wheels, servos holding, before t = 0 [s]
    block_length: float = 5.0  # the step's top, beyond the edge [m]
    load_threshold: float = 0.05  # a wheel pressing harder than this is loaded [N]
    contact_time: float = 0.02  # contact softness: MuJoCo's solref time constant [s] (its default)
    contact_damping_ratio: float = 1.0  # solref damping ratio (MuJoCo's default)
    wheel_cylinder: float = 0.0  # 1: each wheel a cylinder of tread_width; 0: a sphere (point contact)
    tread_width: float = 0.01  # a cylinder wheel's width [m] (the "rounded narrow tread")


def build_of(desc):
    """The physical figures and the body of the scenario's build (its
    `[plant]` as `snakecross describe` resolves it: every figure, the
    reference robot's where the scenario gives none): a PhysicalDefaults
    and the geometry the plant builds (the controller keeps the robot
    file's)."""
    plant = desc["plant"]
    figures = dict(plant["figures"])
    body = dict(desc["geometry"])
    body["wheel_track"] = figures.pop("wheel_track")
    body["link_masses"] = plant["link_masses"]
    body["wheel_masses"] = plant["wheel_masses"]
    return PhysicalDefaults(**figures), body


# The repository this script belongs to: its snakecross binary is found
# there, whatever folder the script runs from.
REPOSITORY = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_SNAKECROSS = os.path.join(REPOSITORY, "target", "release", "snakecross")


def describe(snakecross, scenario):
    """The scenario resolved by `snakecross describe`. A scenario snakecross
    refuses ends this program with snakecross's own message and exit code."""
    if not os.path.exists(snakecross):
        sys.exit(
            f"mujoco_plant.py: no snakecross at {snakecross}: build it with "
            f"`cargo build --release` in {REPOSITORY}, or pass --snakecross PATH"
        )
    out = subprocess.run([snakecross, "describe", scenario], capture_output=True, text=True)
    if out.returncode != 0:
        sys.stderr.write(out.stderr)
        sys.exit(out.returncode)
    return json.loads(out.stdout)


def physical_figures_help():
    """Every figure of PhysicalDefaults with its default, for --help."""
    return ", ".join(f"{f.name} ({f.default})" for f in dataclasses.fields(PhysicalDefaults)) + (
        ", wheel_track (the robot file's)"
    )


def build_mjcf(desc, phys):
    """The MuJoCo model of the scenario's build: written by the Python
    package from the one source of the robot's MJCF (`snakecross export
    --mjcf`; src/export/mjcf.rs), on the scenario's terrain at its initial
    pose."""
    try:
        import snakecross
    except ImportError:
        sys.exit(
            "mujoco_plant.py: the model is written by the snakecross Python package: "
            f"pip install {os.path.join(REPOSITORY, 'python')}"
        )
    g = desc["geometry"]
    build = {k: g[k] for k in ("wheels", "link_lengths", "link_masses", "wheel_radius", "wheel_track", "joint_limit")}
    build["name"] = desc["name"]
    build["wheel_masses"] = g.get("wheel_masses") or [g["wheel_mass"]] * (2 * g["wheels"])
    build["figures"] = dataclasses.asdict(phys)
    initial = desc["initial"]
    return snakecross.mjcf(build, desc["terrain"], initial["head"], initial["heading"])


class Plant:
    """The MuJoCo model of one scenario and what it measures."""

    def __init__(self, desc, phys):
        self.desc, self.phys = desc, phys
        self.g = desc["geometry"]
        self.model = mujoco.MjModel.from_xml_string(build_mjcf(desc, phys))
        self.data = mujoco.MjData(self.model)
        n, nj = self.g["wheels"], 2 * self.g["wheels"] - 1
        m = self.model
        self.joint_q = np.array([m.jnt_qposadr[m.joint(f"psi{j}").id] for j in range(1, nj + 1)])
        self.joint_v = [m.jnt_dofadr[m.joint(f"psi{j}").id] for j in range(1, nj + 1)]
        self.head = m.body("link1").id
        # wheel geoms: index 2(k-1) + side, k = 1..n, side 0 = left
        self.wheel_geoms = {
            m.geom(f"wheel{k}{s}").id: 2 * (k - 1) + i
            for k in range(1, n + 1)
            for i, s in enumerate("lr")
        }
        self.wheel_bodies = [
            m.body(f"wheel{k}{s}").id for k in range(1, n + 1) for s in "lr"
        ]
        self.housings = {m.geom(f"housing{j}").id: j for j in range(1, 2 * n + 1)}
        self.terrain = {m.geom("ground").id, m.geom("step").id}
        # the same maps over pairs of geoms (a contact's two, either order),
        # for whole contact lists at once: the wheel pressing on the terrain
        # (-1: none), the housing touching it (0: none)
        self.wheel_of_pair = np.full((m.ngeom, m.ngeom), -1)
        self.housing_of_pair = np.zeros((m.ngeom, m.ngeom), dtype=int)
        for ground in self.terrain:
            for geom, wheel in self.wheel_geoms.items():
                self.wheel_of_pair[ground, geom] = self.wheel_of_pair[geom, ground] = wheel
            for geom, j in self.housings.items():
                self.housing_of_pair[ground, geom] = self.housing_of_pair[geom, ground] = j
        self.target = np.array(desc["initial"]["psi"], dtype=float)
        self.rate = np.zeros(nj)
        for j, q in enumerate(self.target):
            self.data.qpos[self.joint_q[j]] = q
        mujoco.mj_forward(self.model, self.data)
        self.force = np.zeros(6)

    def shove(self, link, force):
        """Push link `link` (1-based) at its centre of mass with `force` N
        horizontally toward its left (its frame's -y on the ground); 0
        stops pushing."""
        body = self.model.body(f"link{link}").id
        self.data.xfrc_applied[:] = 0.0
        if force != 0.0:
            left = -self.data.xmat[body].reshape(3, 3)[:, 1]
            left[2] = 0.0
            self.data.xfrc_applied[body, :3] = force * left / np.linalg.norm(left)

    def wheel_friction(self, pair, mu, own):
        """Set the friction of wheel pair `pair`'s (1-based) two wheels to
        `mu`: with `own`, theirs decides their contacts with the terrain
        (MuJoCo otherwise takes the larger of the two geoms' frictions, and
        the terrain's would hold a sliding wheel)."""
        for side in "lr":
            geom = self.model.geom(f"wheel{pair}{side}").id
            self.model.geom_friction[geom, 0] = mu
            self.model.geom_priority[geom] = 1 if own else 0

    def diverged(self):
        """Why the simulated state cannot be the robot's any more, or None:
        not finite, or a body far from the terrain or moving at speeds no
        servo or fall can give it (MuJoCo's integration blew up)."""
        d = self.data
        if not (np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))):
            return "the state is not finite"
        height = float(np.max(np.abs(d.xpos[1:, 2])))
        if height > 3.0:
            return f"a body is {height:.1f} m from the ground"
        speed = float(np.max(np.abs(d.qvel)))
        if speed > 100.0:
            return f"a joint or the root moves at {speed:.0f} (m or rad)/s"
        return None

    def measurement(self):
        d = self.data
        frame = d.xmat[self.head].reshape(3, 3)
        return {
            "head_position": d.xpos[self.head].tolist(),
            "head_frame": frame.reshape(9).tolist(),
            "psi": [float(d.qpos[a]) for a in self.joint_q],
        }

    def contacts(self, housing):
        """Each wheel's normal force [N] on the terrain now (the wheels'
        order, left then right of each pair); marks housings touching the
        terrain in `housing`. The normal force is the contact's first
        constraint force: the cone is elliptic, as mj_contactForce reads it."""
        d = self.data
        n, nw = d.ncon, len(self.wheel_bodies)
        if n == 0:
            return np.zeros(nw)
        c = d.contact
        geoms, address = c.geom[:n], c.efc_address[:n]
        first, second = geoms[:, 0], geoms[:, 1]
        wheel = self.wheel_of_pair[first, second]
        pressing = (wheel >= 0) & (address >= 0)
        # summed per wheel in MuJoCo's contact order, one after the other
        loads = np.bincount(wheel[pressing], weights=d.efc_force[address[pressing]], minlength=nw)
        touching = self.housing_of_pair[first, second]
        if touching.any():
            for j in touching[(touching > 0) & (address >= 0)]:
                housing.add(int(j))
        return loads

    def lateral_speeds(self, wheels):
        """Speed of each wheel's centre along its axle [m/s]: the y component
        of its velocimeter (the sensors are the wheels' in their order)."""
        return np.abs(self.data.sensordata[3 * wheels + 1])

    def advance(self, rates, duration):
        """Hold the commanded rates for `duration`: the servo targets ramp at
        them (at most `servo_rate`, clamped at psi_lim). The plant's state over it."""
        phys, g = self.phys, self.g
        steps = max(1, round(duration / phys.timestep))
        self.rate = np.clip(np.asarray(rates, dtype=float), -phys.servo_rate, phys.servo_rate)
        lim = g["joint_limit"]
        kp, kd = phys.servo_stiffness, phys.servo_damping
        nw = 2 * g["wheels"]
        loads, samples, housing, skid = np.zeros(nw), 0, set(), 0.0
        stop = lim + phys.joint_stop_margin - 1e-3
        joint_stop = False
        # every physics step's servo target: the last plus rate * timestep,
        # clamped at psi_lim (a ramp at constant rate, so clamping the sum
        # once gives each step's clamp)
        ramp = np.empty((steps, len(self.rate)))
        ramp[:] = self.rate * phys.timestep
        ramp[0] += self.target
        targets = np.clip(np.cumsum(ramp, axis=0), -lim, lim)
        moving = np.where(np.abs(targets) < lim, self.rate, 0.0)
        controls = kp * targets + kd * moving
        self.target = targets[-1].copy()
        model, data, ctrl, step = self.model, self.data, self.data.ctrl, mujoco.mj_step
        for s, row in enumerate(controls):
            ctrl[:] = row
            step(model, data)
            if s % 5 == 4 or s == steps - 1:
                step_loads = self.contacts(housing)
                loads += step_loads
                samples += 1
                loaded = np.flatnonzero(step_loads > phys.load_threshold)
                if len(loaded):
                    skid = max(skid, float(np.max(self.lateral_speeds(loaded))))
                joint_stop |= bool(np.any(np.abs(data.qpos[self.joint_q]) >= stop))
        loads /= max(samples, 1)
        return {
            "loads": loads.tolist(),
            "grounded": [
                bool(loads[2 * k] + loads[2 * k + 1] > phys.load_threshold)
                for k in range(g["wheels"])
            ],
            "skid": skid,
            "joint_stop": bool(joint_stop),
            "housing_contacts": sorted(housing),
        }


class RangeSensor:
    """The range sensor on the head (the scenario's [sensor]): each fan's rays
    cast with mj_ray against the terrain's geoms only, with the sensor's noise,
    dropouts (None) and no-return readings (range_max). The rays' geometry
    is docs/sensing.md's: a fan's centre ray `tilt` below the head link's
    forward axis, the fan turned by `roll` about it, rays from right to left
    (roll 0) or from below up (roll pi/2)."""

    TERRAIN_GROUP = np.array([0, 0, 1, 0, 0, 0], dtype=np.uint8)

    def __init__(self, config, model, data):
        self.c, self.model, self.data = config, model, data
        self.rng = np.random.default_rng(config.get("seed", 0))
        self.geomid = np.zeros(1, dtype=np.int32)

    def directions(self, fan, frame):
        forward, left, up = -frame[:, 0], -frame[:, 1], frame[:, 2]
        centre = forward * math.cos(fan["tilt"]) - up * math.sin(fan["tilt"])
        across = left * math.cos(fan["roll"]) + np.cross(centre, left) * math.sin(fan["roll"])
        alphas = -fan["fov"] / 2 + fan["fov"] * np.arange(fan["rays"]) / (fan["rays"] - 1)
        dirs = np.outer(np.cos(alphas), centre) + np.outer(np.sin(alphas), across)
        return dirs / np.linalg.norm(dirs, axis=1, keepdims=True)

    def scan(self, head, frame):
        """One scan of every fan from the true head pose: lists of ranges."""
        c = self.c
        a, b, h = c["mount"]
        origin = head - frame[:, 0] * a - frame[:, 1] * b + frame[:, 2] * h
        fans = []
        for fan in c["fan"]:
            ranges = []
            for d in self.directions(fan, frame):
                r = mujoco.mj_ray(self.model, self.data, origin, d, self.TERRAIN_GROUP, 1, -1, self.geomid)
                lost = self.rng.random() < c["dropout"]
                noisy = r + c["range_noise"] * self.rng.standard_normal()
                if lost:
                    ranges.append(None)
                elif r < 0 or noisy >= c["range_max"]:
                    ranges.append(c["range_max"])
                else:
                    ranges.append(max(noisy, 0.0))
            fans.append(ranges)
        return fans


class Faults:
    """The scenario's `[faults]` that act on the plant, as the kinematic
    plant applies them (src/sim/run.rs): the servos' rate error, a servo
    that stalls (holds its angle whatever it is commanded), a wheel pair
    that slides (in physics: its friction gone for the slip's time; the
    kinematic plant's `slip_speed` has no analogue), a shove on a link, and
    the measurement's delay. Each acts from its start for its duration,
    tested at the start of a control cycle."""

    def __init__(self, faults, plant, wheel_friction):
        self.f, self.plant, self.mu = faults, plant, wheel_friction
        self.seen = []

    def during(self, name, t):
        start, duration = self.f.get(f"{name}_start", 0.0), self.f.get(f"{name}_duration", 0.0)
        return start <= t < start + duration

    def rates(self, rates, t):
        """The rates the servos follow for commanded `rates` at time `t`."""
        out = np.asarray(rates, dtype=float) * (1.0 + self.f.get("servo_error", 0.0))
        j = self.f.get("stall_joint", 0)
        if j > 0 and self.during("stall", t):
            out[j - 1] = 0.0
        return out

    def act(self, t):
        """Set the slip and the shove for the cycle starting at `t`."""
        k = self.f.get("slip_wheel", 0)
        if k > 0:
            sliding = self.during("slip", t)
            self.plant.wheel_friction(k, 0.0 if sliding else self.mu, own=sliding)
        link = self.f.get("shove_link", 0)
        if link > 0:
            self.plant.shove(link, self.f["shove_force"] if self.during("shove", t) else 0.0)

    def delayed(self, seen):
        """The measurement the controller gets: `delay_cycles` cycles old
        (the first one until there are that many)."""
        self.seen.append(seen)
        delay = self.f.get("delay_cycles", 0)
        if len(self.seen) > delay + 1:
            self.seen.pop(0)
        return self.seen[0]


class Sensors:
    """What the controller sees: the scenario's measurement noise on the truth."""

    def __init__(self, faults):
        self.f = faults
        self.rng = np.random.default_rng(faults.get("seed", 0))

    def seen(self, m):
        f, rng = self.f, self.rng
        out = dict(m)
        out["head_position"] = (
            np.array(m["head_position"]) + f["head_position_noise"] * rng.standard_normal(3)
        ).tolist()
        frame = np.array(m["head_frame"]).reshape(3, 3)
        e1 = frame[:, 0] + f["head_angle_noise"] * rng.standard_normal(3)
        e1 /= np.linalg.norm(e1)
        frame = frame.copy()
        frame[:, 0] = e1
        out["head_frame"] = frame.reshape(9).tolist()
        out["psi"] = (np.array(m["psi"]) + f["joint_noise"] * rng.standard_normal(len(m["psi"]))).tolist()
        return out


def scans_per_cycle(rate, dt):
    """Scans of every fan a control cycle carries (docs/sensing.md, "The scan
    format"): rate * dt rounded with halves up, as Rust's f64::round does
    for a positive number (Python's round() takes halves to even), at least one."""
    x = rate * dt
    return max(1, math.floor(x) + (1 if x - math.floor(x) >= 0.5 else 0))


def seen_frame(seen):
    """The seen head frame, row-major, its columns made orthonormal again
    (the noise turns only its first column, e_1)."""
    frame = np.array(seen["head_frame"]).reshape(3, 3)
    e1 = frame[:, 0] / np.linalg.norm(frame[:, 0])
    e3 = frame[:, 2] - e1 * np.dot(e1, frame[:, 2])
    e3 /= np.linalg.norm(e3)
    return np.column_stack([e1, np.cross(e3, e1), e3]).reshape(9).tolist()


class PackageController:
    """The controller in this process, from the Python package (`pip install
    ./python`): the same session `snakecross serve` runs, so its replies
    equal the line protocol's bit for bit, without the pipe and the JSON."""

    def __init__(self, scenario):
        import snakecross

        self.package = snakecross
        self.controller = snakecross.Controller.from_scenario(scenario)

    def step(self, t, head_position, head_axis, psi, head_frame=None, scans=None):
        try:
            psi_dot, status = self.controller.step(
                t, head_position, head_axis, psi, head_frame=head_frame, scans=scans
            )
        except self.package.ControllerError as e:
            raise ControllerError({"kind": e.kind, "code": e.code, "message": e.message}) from None
        reply = {"psi_dot": psi_dot.tolist(), "status": status}
        if self.controller.sensed:
            reply["terrain"] = self.controller.terrain
        return reply

    def close(self):
        pass


def package_available():
    try:
        import snakecross  # noqa: F401
    except ImportError:
        return False
    return True


def controller_for(args):
    """The scenario's controller over the transport `--controller` names."""
    transport = args.controller
    if transport == "auto":
        transport = "package" if package_available() else "serve"
    if transport == "package":
        if not package_available():
            sys.exit("mujoco_plant.py: --controller package needs the Python package: pip install ./python")
        return PackageController(args.scenario)
    return SnakeController(args.scenario, args.snakecross)


def run(args):
    desc = describe(args.snakecross, args.scenario)
    # the plant's body and figures: the scenario's [plant] build (the
    # controller keeps the robot file's), then --set
    phys, body = build_of(desc)
    body_desc = copy.deepcopy(desc)
    body_desc["geometry"] = body
    for item in args.set:
        name, _, value = item.partition("=")
        try:
            number = float(value)
        except ValueError:
            sys.exit(f"--set {item}: give NAME=VALUE with a number, e.g. --set servo_stiffness=200")
        if name == "wheel_track":
            body["wheel_track"] = number
            continue
        if not hasattr(phys, name):
            sys.exit(f"--set {item}: no physical figure `{name}`; the figures: {physical_figures_help()}")
        setattr(phys, name, number)
    duration = args.duration if args.duration is not None else desc["duration"]
    out = args.out or os.path.join("out", "physics", desc["name"])
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "build.json"), "w") as f:
        build = {**dataclasses.asdict(phys), "wheel_track": body["wheel_track"],
                 "link_masses": body["link_masses"], "wheel_masses": body["wheel_masses"]}
        json.dump(build, f, indent=2)
    plant = Plant(body_desc, phys)
    if args.mjcf:
        with open(os.path.join(out, "model.xml"), "w") as f:
            f.write(build_mjcf(body_desc, phys))
    plant.advance(np.zeros(len(plant.joint_q)), phys.settle_time)
    controller = controller_for(args)
    sensors = Sensors(desc["faults"])
    faults = Faults(desc["faults"], plant, phys.wheel_friction)
    dt = desc["dt"]
    sensor = desc.get("sensor")
    ranging = RangeSensor(sensor, plant.model, plant.data) if sensor else None
    per_cycle = scans_per_cycle(sensor["rate"], dt) if sensor else 0
    cycles = round(duration / dt)
    started = time.time()
    record_path = os.path.join(out, "physics.jsonl")
    ended = "complete"
    done = 0
    with open(record_path + ".partial", "w") as record:
        for cycle in range(cycles):
            done = cycle + 1
            t = round(cycle * dt, 9)
            truth = plant.measurement()
            seen = sensors.seen(faults.delayed(truth))
            e1 = [seen["head_frame"][0], seen["head_frame"][3], seen["head_frame"][6]]
            error = None
            extra = {}
            if ranging is not None:
                head = np.array(truth["head_position"])
                frame = np.array(truth["head_frame"]).reshape(3, 3)
                # the scans from the true pose, read by the controller from the seen one
                extra = {
                    "head_frame": seen_frame(seen),
                    "scans": [ranging.scan(head, frame) for _ in range(per_cycle)],
                }
            try:
                reply = controller.step(t, seen["head_position"], e1, seen["psi"], **extra)
                rates, status = reply["psi_dot"], reply["status"]
            except ControllerError as refused:
                # a refused measurement: the joints are held for the cycle
                rates, status = [0.0] * len(plant.joint_q), None
                error = {"kind": refused.kind, "code": refused.code, "message": refused.message}
            faults.act(t)
            state = plant.advance(faults.rates(rates, t), dt)
            row = {"t": t, "measurement": truth, "command": rates, "status": status, "plant": state}
            if error is None and "terrain" in reply:
                row["terrain"] = reply["terrain"]
            if error is not None:
                row["error"] = error
            record.write(json.dumps(row) + "\n")
            diverged = plant.diverged()
            if diverged:
                ended = f"diverged at t = {t:.1f} s: {diverged}"
                break
            if not args.quiet and cycle % 100 == 0:
                phase = status["phase"] if status else error["code"]
                print(f"  t = {t:6.1f} / {duration:.0f} s  {phase}", file=sys.stderr)
        record.write(json.dumps({"end": ended}) + "\n")
    os.replace(record_path + ".partial", record_path)
    controller.close()
    print(
        f"{done} cycles in {time.time() - started:.1f} s wall ({ended}); record in {record_path}",
        file=sys.stderr,
    )
    return out, record_path


def build_parser():
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        epilog="Relative paths inside a scenario (robot, output) resolve against the repository "
        "the scenario file is in (the nearest folder above it holding robots/), as snakecross "
        "resolves them; this command's own --out against the folder it runs in.",
    )
    ap.add_argument("scenario", help="scenario file, e.g. scenarios/condition1.toml")
    ap.add_argument("--out", help="output folder (default out/physics/NAME)")
    ap.add_argument("--duration", type=float, help="simulated time [s] (default: the scenario's)")
    ap.add_argument(
        "--snakecross",
        default=DEFAULT_SNAKECROSS,
        help="the snakecross binary that describes the scenario, serves its controller and "
        "judges the record (default: this repository's target/release/snakecross)",
    )
    ap.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="change a physical figure from its default (repeatable); the figures and their "
        "defaults (SI units): " + physical_figures_help(),
    )
    ap.add_argument(
        "--controller",
        choices=["auto", "package", "serve"],
        default="auto",
        help="how the controller is reached: `package` in this process (the Python package, "
        "pip install ./python, built from the same crates), `serve` over the line protocol "
        "(a `snakecross serve` process); the replies are equal bit for bit. Default `auto`: the "
        "package where it is installed",
    )
    ap.add_argument("--mjcf", action="store_true", help="also write the model as model.xml")
    ap.add_argument(
        "--quiet",
        action="store_true",
        help="print no progress line (by default one every 100 control cycles, to standard error)",
    )
    ap.add_argument("--no-report", action="store_true", help="only write the record")
    ap.add_argument("--report-only", action="store_true",
                    help="exit 0 even when a physics bar fails (the verdict is still printed)")
    return ap


def main():
    args = build_parser().parse_args()
    out, record = run(args)
    if not args.no_report:
        report = [args.snakecross, "report", args.scenario, record, "--out", out]
        if args.report_only:
            report.append("--report-only")
        # the report's verdict is this command's: non-zero when a physics bar fails
        sys.exit(subprocess.run(report).returncode)


if __name__ == "__main__":
    main()
