//! `snakecross export` and `snakecross import-urdf`: the robot in URDF and
//! MJCF, and a robot file from a URDF (`snakecross::export`).

use anyhow::{Context, Result, bail};
use kinematics::Geometry;
use snakecross::export::urdf::Extra;
use snakecross::export::urdf_import::{Given, robot_file};
use snakecross::export::{Build, Placement, mjcf, urdf};
use snakecross::sim::scenario::Scenario;
use std::path::Path;

/// Write `text` to `out`, or to standard output.
fn write(text: &str, out: Option<&Path>) -> Result<()> {
    match out {
        Some(path) => {
            std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
        }
        None => {
            print!("{text}");
            Ok(())
        }
    }
}

/// Whether `file` is a scenario (it names a `robot`) rather than a robot file.
fn is_scenario(file: &Path) -> Result<bool> {
    let text =
        std::fs::read_to_string(file).with_context(|| format!("reading {}", file.display()))?;
    let table: toml::Table = toml::from_str(&text)
        .with_context(|| format!("{}: not a TOML robot or scenario file", file.display()))?;
    Ok(table.contains_key("robot"))
}

/// `snakecross export FILE --urdf|--mjcf [--out OUT]`.
pub fn export(root: &Path, file: &Path, as_urdf: bool, out: Option<&Path>) -> Result<()> {
    let (geometry, build, at) = if is_scenario(file)? {
        let sc = Scenario::from_file(file, root)?;
        let (build, at) = (Build::of_scenario(&sc), Placement::of_scenario(&sc));
        (sc.setup.geometry, build, at)
    } else {
        let g = Geometry::from_file(file)?;
        let build = Build::nominal(&g);
        (g, build, Placement::ALONE)
    };
    let text = if as_urdf {
        let extra = Extra {
            joint_speed_limit: geometry.joint_speed_limit,
            max_connection_wheels: geometry.max_connection_wheels,
            head_adaptive_wheels: geometry.head_adaptive_wheels,
        };
        urdf::document(&build, &extra).context("writing the URDF")?
    } else {
        mjcf::document(&build, &at) + "\n"
    };
    write(&text, out)
}

/// `snakecross import-urdf FILE [--out OUT] ...`.
pub fn import_urdf(
    urdf: &Path,
    out: Option<&Path>,
    name: Option<&str>,
    given: Given,
) -> Result<()> {
    let text =
        std::fs::read_to_string(urdf).with_context(|| format!("reading {}", urdf.display()))?;
    let robot = match robot_file(&text, &urdf.display().to_string(), name, given) {
        Ok(robot) => robot,
        Err(reason) => bail!(reason),
    };
    write(&robot, out)
}
