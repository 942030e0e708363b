//! Scenario files (TOML): the controller's part (robot, `[terrain]`,
//! `[controller]`: [`Setup`]) and the simulation's (duration, output,
//! `[initial]` pose, `[simulation]` settings, optional `[faults]`). Every
//! field is required except `output` (default `out/NAME`), `initial.psi` or
//! `initial.shape` (default: lying
//! along the approach's wave behind the head), the `[faults]` table and the
//! fields marked optional in `scenarios/condition1.toml`.

use super::faults::Faults;
use super::physical::PlantFile;
use super::plant::Plant;
use super::verdict::{Bars, BarsFile};
use crate::sensor::SensorConfig;
use crate::setup::{Kind, Setup, hint};
use controller::{Params, Terrain};
use kinematics::file::{FileError, from_toml, read_text};
use kinematics::frames::FrontPlane;
use kinematics::range::{Range, Shown, WORLD};
use nalgebra::Vector3;
use serde::Deserialize;
use std::f64::consts::TAU;
use std::path::{Path, PathBuf};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    robot: String,
    duration: f64,
    /// Where `run` writes (default `out/NAME`, NAME the file's stem).
    #[serde(default)]
    output: Option<String>,
    terrain: Terrain,
    initial: InitialFile,
    controller: Params,
    simulation: Simulation,
    #[serde(default)]
    faults: Faults,
    #[serde(default)]
    sensor: Option<SensorConfig>,
    #[serde(default)]
    bars: BarsFile,
    #[serde(default)]
    physics_bars: BarsFile,
    /// A physics plant's build of the robot (its defaults: the reference robot's).
    #[serde(default)]
    plant: PlantFile,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct InitialFile {
    #[serde(deserialize_with = "kinematics::file::exact")]
    head: [f64; 2],
    heading: f64,
    #[serde(default)]
    psi: Vec<f64>,
    #[serde(default)]
    shape: Option<Shape>,
}

/// How the robot lies at rest when its joints are not given.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(rename_all = "lowercase")]
enum Shape {
    /// Every joint at zero.
    Straight,
    /// Along the line the approach path continues behind the head: the
    /// rear part bent, the front part straight (the default).
    Wave,
}

/// The robot at the start: at rest on the rear plane, its joints resolved.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Initial {
    /// Head `[x, y]` on the rear plane \[m\].
    pub head: [f64; 2],
    /// `theta_h` \[rad\].
    pub heading: f64,
    /// Every joint angle \[rad\].
    pub psi: Vec<f64>,
}

/// The kinematic plant's settings (`[simulation]`).
#[derive(Clone, Debug, Deserialize, serde::Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Simulation {
    /// Plant integration steps per control cycle (the command held).
    pub substeps: usize,
    /// A wheel this close to the terrain can bear load \[m\].
    pub contact_tolerance: f64,
    /// Half the distance between the two wheels of an axle \[m\] (plant only).
    #[serde(default = "default_half_track")]
    pub wheel_half_track: f64,
}

fn default_half_track() -> f64 {
    super::plant::DEFAULT_HALF_TRACK
}

/// A validated scenario.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub name: String,
    /// What the controller is built from; `setup.terrain` is the true terrain.
    pub setup: Setup,
    pub duration: f64,
    pub output: PathBuf,
    pub initial: Initial,
    pub simulation: Simulation,
    /// Injected faults (none by default).
    pub faults: Faults,
    /// The bars a kinematic run of it is judged by, and a physics plant's record.
    pub bars: Bars,
    pub physics_bars: Bars,
    /// The physical figures a physics plant builds the robot with, where
    /// they differ from the defaults ([`super::physical`]); the controller
    /// never sees them.
    pub plant: PlantFile,
}

impl Scenario {
    /// Everything another plant needs to run this scenario, resolved (the
    /// robot's geometry and masses, the true terrain, the initial joint
    /// angles, the control cycle, the faults), as JSON.
    pub fn describe(&self) -> serde_json::Value {
        serde_json::json!({
            "name": self.name,
            "file": self.setup.file,
            "robot_file": self.setup.robot_file,
            "geometry": self.setup.geometry,
            "terrain": self.setup.terrain,
            "initial": self.initial,
            "dt": self.setup.params.dt,
            "duration": self.duration,
            "output": self.output,
            "simulation": self.simulation,
            "faults": self.faults,
            "sensor": self.setup.sensor,
            "plant": self.plant_resolved(),
        })
    }

    /// The build a physics plant gives the robot: every figure of
    /// [`super::physical::FIGURES`] (the scenario's `[plant]` value, else
    /// the default; the wheel track the robot file's), every link's and
    /// wheel's mass (the `[plant]`'s, else the robot file's).
    pub fn plant_resolved(&self) -> serde_json::Value {
        let g = &self.setup.geometry;
        let figures: serde_json::Map<String, serde_json::Value> = super::physical::FIGURES
            .iter()
            .map(|f| {
                let default = if f.name == "wheel_track" {
                    g.wheel_track
                } else {
                    f.default
                };
                let v = self.plant.figures.get(f.name).copied().unwrap_or(default);
                (f.name.to_string(), v.into())
            })
            .collect();
        let links = self
            .plant
            .link_masses
            .clone()
            .unwrap_or_else(|| g.link_masses.clone());
        let wheels = self
            .plant
            .wheel_masses
            .clone()
            .unwrap_or_else(|| vec![g.wheel_mass; 2 * g.wheels]);
        serde_json::json!({
            "figures": figures,
            "link_masses": links,
            "wheel_masses": wheels,
        })
    }

    /// The terrain as the controller is told it: the true one plus the
    /// `[faults]` estimate error, if any; with a `[sensor]`, only that a
    /// step lies ahead ([`Setup::told`]).
    pub fn terrain_estimate(&self) -> Terrain {
        if self.setup.sensor.is_some() {
            return self.setup.told();
        }
        let (t, f) = (&self.setup.terrain, &self.faults);
        Terrain {
            p_front: std::array::from_fn(|i| t.p_front[i] + f.p_front_error[i]),
            theta_front: std::array::from_fn(|i| t.theta_front[i] + f.theta_front_error[i]),
        }
    }

    pub fn from_file(path: &Path, root: &Path) -> Result<Scenario, FileError> {
        let (file, text) = read_text(path)?;
        Scenario::from_toml(&text, &file, root)
    }

    pub fn from_toml(text: &str, file: &str, root: &Path) -> Result<Scenario, FileError> {
        let raw: ScenarioFile =
            from_toml(text, file).map_err(|e| e.with_hint(hint(text, Kind::Scenario)))?;
        let at = |key: &str, reason: String| FileError::at_key(file, text, key, reason);
        DURATION
            .check(raw.duration)
            .map_err(|r| at("duration", r))?;
        let mut setup = Setup::new(file, text, root, raw.robot, raw.terrain, raw.controller)?;
        check_cycles(raw.duration, setup.params.dt).map_err(|(k, r)| at(k, r))?;
        if let Some(sensor) = raw.sensor {
            let i = &raw.initial;
            setup.add_sensor(text, sensor, [i.head[0], i.head[1], i.heading])?;
        }
        let told = setup.sensor.is_some().then(|| setup.told());
        let initial = raw
            .initial
            .resolve(&setup, told)
            .map_err(|(k, r)| at(k, r))?;
        initial
            .check_on_terrain(&setup)
            .map_err(|(k, r)| at(k, r))?;
        raw.simulation.check().map_err(|(k, r)| at(k, r))?;
        raw.faults
            .check(setup.geometry.wheels)
            .map_err(|(k, r)| at(k, r))?;
        raw.bars.check("bars").map_err(|(k, r)| at(&k, r))?;
        raw.physics_bars
            .check("physics_bars")
            .map_err(|(k, r)| at(&k, r))?;
        raw.plant
            .check(setup.geometry.wheels)
            .map_err(|(k, r)| at(&k, r))?;
        let name = Path::new(file)
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("scenario")
            .to_string();
        let output = raw.output.unwrap_or_else(|| format!("out/{name}"));
        let output = crate::setup::resolve(root, &output);
        Ok(Scenario {
            name,
            setup,
            duration: raw.duration,
            output,
            initial,
            simulation: raw.simulation,
            faults: raw.faults,
            bars: raw.bars.over(Bars::kinematic()),
            physics_bars: raw.physics_bars.over(Bars::physics()),
            plant: raw.plant,
        })
    }
}

/// A value at fault: its key and why.
type Refusal = (&'static str, String);

/// The simulated time a scenario may ask for \[s\].
const DURATION: Range = Range::above(0.0, 1e5, "s");

/// The most control cycles a run may take: the log's size is bounded by it
/// (a row of the paper's robot is about 1.5 kB, so at most about 150 MB).
pub const MAX_CYCLES: f64 = 1e5;

/// Refuse a control cycle `dt` that does not fit a run of `duration`: more
/// than a tenth of it (too few cycles to judge anything by), or so short that
/// the run takes more than [`MAX_CYCLES`].
fn check_cycles(duration: f64, dt: f64) -> Result<(), Refusal> {
    if dt > duration / 10.0 {
        return Err((
            "controller.dt",
            format!(
                "must be at most a tenth of the run (duration {} s / 10 = {} s), found {} s",
                Shown(duration),
                Shown(duration / 10.0),
                Shown(dt)
            ),
        ));
    }
    let cycles = duration / dt;
    if cycles > MAX_CYCLES {
        return Err((
            "duration",
            format!(
                "a run of {} s at dt = {} s takes {} cycles; at most {} (the log's size bound): shorten the run or lengthen the cycle",
                Shown(duration),
                Shown(dt),
                cycles.ceil(),
                MAX_CYCLES
            ),
        ));
    }
    Ok(())
}

impl InitialFile {
    /// The initial joint angles: given, along the approach's wave (to the
    /// edge of the terrain the controller is told), or straight.
    fn resolve(self, setup: &Setup, told: Option<Terrain>) -> Result<Initial, Refusal> {
        let g = &setup.geometry;
        Range::closed(-WORLD, WORLD, "m")
            .check_each(&self.head)
            .map_err(|r| ("initial.head", r))?;
        Range::closed(-TAU, TAU, "rad")
            .check(self.heading)
            .map_err(|r| ("initial.heading", r))?;
        let psi = match (self.psi.is_empty(), self.shape) {
            (false, Some(_)) => {
                return Err(("initial.shape", "give `psi` or `shape`, not both".into()));
            }
            (false, None) => self.psi,
            (true, Some(Shape::Straight)) => vec![0.0; g.joints()],
            (true, Some(Shape::Wave) | None) => {
                let t = told.unwrap_or(setup.terrain);
                let front = kinematics::frames::FrontPlane::new(t.p_front, t.theta_front);
                let head = [self.head[0], self.head[1], self.heading];
                let stop =
                    controller::approach::ham_start(setup.params.ham_start_distance, &front, g);
                let path = controller::approach::ApproachPath::new(head, &front, stop, g);
                super::pose::lying_along(g, &path)
            }
        };
        if psi.len() != g.joints() {
            return Err((
                "initial.psi",
                format!(
                    "expected {} joint angles (2n - 1), found {}",
                    g.joints(),
                    psi.len()
                ),
            ));
        }
        if let Some(q) = psi
            .iter()
            .find(|q| !q.is_finite() || q.abs() > g.joint_limit)
        {
            return Err((
                "initial.psi",
                format!("{q} is beyond the joint limit {}", g.joint_limit),
            ));
        }
        Ok(Initial {
            head: self.head,
            heading: self.heading,
            psi,
        })
    }
}

/// How far a link of the robot at rest may lie inside the terrain \[m\]:
/// a resting robot's centre line is exactly `r_w` above its plane.
const REST_TOLERANCE: f64 = 1e-3;

impl Initial {
    /// Refuse a start the robot cannot be in: a link inside the terrain (the
    /// step's block, or below the rear plane), or a wheel the head adaptive
    /// motion keeps on the rear plane (`n_h..n`) beyond the edge.
    fn check_on_terrain(&self, setup: &Setup) -> Result<(), Refusal> {
        let g = &setup.geometry;
        let t = &setup.terrain;
        let front = kinematics::frames::FrontPlane::new(t.p_front, t.theta_front);
        let head = nalgebra::Vector3::new(self.head[0], self.head[1], g.wheel_radius);
        let r1 = kinematics::frames::rot_z(self.heading);
        let body = kinematics::body::from_head(g, head, r1, &self.psi);
        let (clearance, link) = super::clearance::min_clearance(g, &front, &body, 8);
        if clearance < -REST_TOLERANCE {
            let side = match super::clearance::clearance_plane(g, &front, &body, link, 8) {
                "the front plane" => "the step beyond the edge",
                _ => "the rear plane",
            };
            return Err((
                "initial.head",
                format!(
                    "at rest there, link {link} lies {:.1} mm inside {side}: the robot must start on the rear plane, before the edge",
                    -clearance * 1e3
                ),
            ));
        }
        for k in g.head_adaptive_wheels..=g.wheels {
            if front.x_of(body.wheel(k)) >= 0.0 {
                return Err((
                    "initial.head",
                    format!(
                        "at rest there, wheel {k} is beyond the edge (x_f = {:.3} m): wheels {}..{} must start on the rear plane",
                        front.x_of(body.wheel(k)),
                        g.head_adaptive_wheels,
                        g.wheels
                    ),
                ));
            }
        }
        Ok(())
    }
}

impl Simulation {
    fn check(&self) -> Result<(), Refusal> {
        if self.substeps == 0 || self.substeps > 1000 {
            return Err((
                "simulation.substeps",
                format!("must be from 1 to 1000, found {}", self.substeps),
            ));
        }
        for (key, v, range) in [
            (
                "simulation.contact_tolerance",
                self.contact_tolerance,
                Range::above(0.0, 0.1, "m"),
            ),
            (
                "simulation.wheel_half_track",
                self.wheel_half_track,
                Range::above(0.0, 1.0, "m"),
            ),
        ] {
            range.check(v).map_err(|r| (key, r))?;
        }
        Ok(())
    }
}

impl Plant {
    /// The robot at the scenario's initial pose on its terrain (the true one).
    pub fn from_scenario(sc: &Scenario) -> Plant {
        let g = &sc.setup.geometry;
        Plant {
            geometry: g.clone(),
            front: FrontPlane::new(sc.setup.terrain.p_front, sc.setup.terrain.theta_front),
            head: Vector3::new(sc.initial.head[0], sc.initial.head[1], g.wheel_radius),
            r1: kinematics::frames::rot_z(sc.initial.heading),
            psi: sc.initial.psi.clone(),
            contact_tolerance: sc.simulation.contact_tolerance,
            wheel_half_track: sc.simulation.wheel_half_track,
        }
    }
}
