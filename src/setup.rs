//! Configuration files as the controller needs them: a scenario file's
//! robot, terrain estimate and `[controller]` table (what `serve` reads),
//! and robot files. The simulation's part of a scenario is in
//! [`crate::sim::scenario`].

use controller::{Params, SetupError, Terrain};
use kinematics::Geometry;
use kinematics::file::{FileError, from_toml, read_text};
use serde::Deserialize;
use std::path::Path;

/// What a controller is built from.
#[derive(Clone, Debug)]
pub struct Setup {
    /// The scenario file, as errors name it.
    pub file: String,
    /// The robot file it names (relative to the workspace root).
    pub robot_file: String,
    pub geometry: Geometry,
    /// The terrain the controller is told (a simulation may add an error to the truth).
    pub terrain: Terrain,
    pub params: Params,
    /// The range sensor on the head, if the robot has one: it is then told
    /// only [`Setup::told`], and estimates the rest.
    pub sensor: Option<crate::sensor::SensorConfig>,
    /// The head's start `[x, y, theta]` (what a sensor's told terrain is placed by).
    pub start: Option<[f64; 3]>,
}

/// The controller's part of a scenario file; the other tables are the
/// simulator's and are not read here.
#[derive(Deserialize)]
struct SetupFile {
    robot: String,
    terrain: Terrain,
    controller: Params,
    #[serde(default)]
    sensor: Option<crate::sensor::SensorConfig>,
    initial: Option<Start>,
}

/// The start of `[initial]` (its other keys are the simulation's).
#[derive(Deserialize)]
struct Start {
    #[serde(deserialize_with = "kinematics::file::exact")]
    head: [f64; 2],
    heading: f64,
}

impl Setup {
    /// The controller's part of scenario file `path` (robot files relative to `root`).
    pub fn from_file(path: &Path, root: &Path) -> Result<Setup, FileError> {
        let (file, text) = read_text(path)?;
        let raw: SetupFile =
            from_toml(&text, &file).map_err(|e| e.with_hint(hint(&text, Kind::Scenario)))?;
        let mut setup = Setup::new(&file, &text, root, raw.robot, raw.terrain, raw.controller)?;
        if let Some(sensor) = raw.sensor {
            let start = raw.initial.ok_or_else(|| {
                FileError::at_key(&file, &text, "sensor", "a robot with a sensor needs [initial] head and heading: its told terrain lies ahead of them".into())
            })?;
            setup.add_sensor(&text, sensor, [start.head[0], start.head[1], start.heading])?;
        }
        Ok(setup)
    }

    /// Give the robot the range sensor `sensor` of its scenario (`text`, for
    /// errors), its head starting at `start` `[x, y, theta]`, checked.
    pub fn add_sensor(
        &mut self,
        text: &str,
        sensor: crate::sensor::SensorConfig,
        start: [f64; 3],
    ) -> Result<(), FileError> {
        sensor
            .check(self.params.dt)
            .map_err(|(k, r)| FileError::at_key(&self.file, text, &k, r))?;
        self.sensor = Some(sensor);
        self.start = Some(start);
        Ok(())
    }

    /// The terrain the controller is told at the start: with a sensor, a
    /// step ahead of the start ([`crate::sensor::told_terrain`]), else `terrain`.
    pub fn told(&self) -> Terrain {
        match (&self.sensor, self.start) {
            (Some(s), Some([x, y, theta])) => {
                crate::sensor::told_terrain([x, y], theta, s.step_within)
            }
            _ => self.terrain,
        }
    }

    /// Validate a scenario's controller part (`file` with `text`, for errors):
    /// the robot file loads, the controller accepts the terrain and the parameters.
    pub fn new(
        file: &str,
        text: &str,
        root: &Path,
        robot_file: String,
        terrain: Terrain,
        params: Params,
    ) -> Result<Setup, FileError> {
        let at = |key: &str, reason: String| FileError::at_key(file, text, key, reason);
        let geometry = Geometry::from_file(root.join(&robot_file))
            .map_err(|e| at("robot", format!("cannot use the robot file ({e})")))?;
        terrain.check().map_err(|e| match e {
            SetupError::TerrainNotFinite(key) => at(&format!("terrain.{key}"), e.to_string()),
            SetupError::TerrainOutOfRange { key, ref reason } => {
                at(&format!("terrain.{key}"), reason.clone())
            }
            _ => at("terrain.theta_front", e.to_string()),
        })?;
        params.check(&geometry).map_err(|e| match e {
            SetupError::Parameter { name, reason } => at(&format!("controller.{name}"), reason),
            other => at("controller", other.to_string()),
        })?;
        Ok(Setup {
            file: file.to_string(),
            robot_file,
            geometry,
            terrain,
            params,
            sensor: None,
            start: None,
        })
    }
}

/// A robot file, with a hint when it looks like a scenario file.
pub fn robot_file(path: &Path) -> Result<Geometry, FileError> {
    let (file, text) = read_text(path)?;
    Geometry::from_toml(&text, &file).map_err(|e| e.with_hint(hint(&text, Kind::Robot)))
}

/// The kinds of configuration file a command takes.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Robot,
    Scenario,
}

/// A hint when a file of one kind is given where another is expected.
pub fn hint(text: &str, expected: Kind) -> &'static str {
    let robot = text.contains("max_connection_wheels") || text.contains("wheel_radius");
    let scenario = text.contains("[controller]") || text.contains("[terrain]");
    match expected {
        Kind::Robot if scenario => {
            " (this looks like a scenario file; give the robot file it names, e.g. robots/paper.toml)"
        }
        Kind::Scenario if robot && !scenario => {
            " (this looks like a robot file; give a scenario file, e.g. scenarios/condition1.toml)"
        }
        _ => "",
    }
}

/// Call `visitor` with the generated robot of `setup` (checked against its robot file).
pub fn visit_robot<V: kinematics::interface::RobotVisitor>(
    setup: &Setup,
    visitor: V,
) -> anyhow::Result<V::Output> {
    crate::generated_robot::visit(&setup.file, &setup.robot_file, &setup.geometry, visitor)
}

/// The folder relative paths inside `file` (`robot`, `output`, a family's
/// `scenario`) resolve against: the nearest folder above the file that
/// holds a `robots/` folder (the repository the file belongs to), so a
/// command works from any folder; `.` where that is the current folder, or
/// where no folder above the file has one (a file outside a repository:
/// its paths resolve against the current folder).
pub fn project_root(file: &Path) -> std::path::PathBuf {
    let here = std::path::PathBuf::from(".");
    let Ok(abs) = file.canonicalize() else {
        return here;
    };
    let cwd = std::env::current_dir().and_then(|c| c.canonicalize()).ok();
    match abs.ancestors().skip(1).find(|d| d.join("robots").is_dir()) {
        Some(dir) if Some(dir) != cwd.as_deref() => dir.to_path_buf(),
        _ => here,
    }
}

/// `path` from a file, resolved against `root` ([`project_root`]): as
/// written where `root` is the current folder.
pub fn resolve(root: &Path, path: &str) -> std::path::PathBuf {
    if root == Path::new(".") {
        std::path::PathBuf::from(path)
    } else {
        root.join(path)
    }
}
