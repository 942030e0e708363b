//! Robot geometry files (docs/model.md §1): what the generator bakes into the code.
//!
//! A file is TOML; every field is required except that exactly one of
//! `link_length` (all links equal) and `link_lengths` (one per link, head first)
//! must be given. Unknown fields are refused, so a misspelt key cannot be
//! silently ignored.

use crate::file::{FileError, from_toml, read_text};
use crate::range::Range;
use serde::Deserialize;
use std::fmt;
use std::path::Path;

/// A robot geometry, validated.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Geometry {
    /// Identifier, also the name of the generated module (`[a-z][a-z0-9_]*`).
    pub name: String,
    /// Number of wheel pairs `n` (2n links, 2n-1 joints).
    pub wheels: usize,
    /// `l_1 .. l_2n`, head link first \[m\].
    pub link_lengths: Vec<f64>,
    /// `r_w` \[m\].
    pub wheel_radius: f64,
    /// `psi_lim` \[rad\].
    pub joint_limit: f64,
    /// Largest `|psi_dot|` the controller may command \[rad/s\].
    pub joint_speed_limit: f64,
    /// Largest `n_c` generated for (`n_c_max`).
    pub max_connection_wheels: usize,
    /// `n_h`, wheels of the head adaptive motion.
    pub head_adaptive_wheels: usize,
    /// Mass of each link with its housing and joint, head first \[kg\]
    /// (default: 0.065 kg per 0.0905 m of length, the paper robot's link).
    pub link_masses: Vec<f64>,
    /// Mass of one wheel \[kg\]; a pair is two (default 0.012).
    pub wheel_mass: f64,
    /// Distance between the two wheels of a pair \[m\] (default 0.080).
    pub wheel_track: f64,
}

/// The paper robot's link: 0.065 kg for 0.0905 m; other links scale with length.
pub const LINK_MASS_PER_LENGTH: f64 = 0.065 / 0.0905;
/// One wheel of the paper robot \[kg\].
pub const DEFAULT_WHEEL_MASS: f64 = 0.012;
/// The paper robot's track, wheel centre to wheel centre \[m\].
pub const DEFAULT_WHEEL_TRACK: f64 = 0.080;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGeometry {
    name: String,
    wheels: i64,
    link_length: Option<f64>,
    link_lengths: Option<Vec<f64>>,
    wheel_radius: f64,
    joint_limit: f64,
    joint_speed_limit: f64,
    max_connection_wheels: i64,
    head_adaptive_wheels: i64,
    link_mass: Option<f64>,
    link_masses: Option<Vec<f64>>,
    wheel_mass: Option<f64>,
    wheel_track: Option<f64>,
}

impl Geometry {
    /// Read and validate a robot file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Geometry, FileError> {
        let (file, text) = read_text(path.as_ref())?;
        Geometry::from_toml(&text, &file)
    }

    /// Parse and validate robot-file text; `file` names it in errors.
    pub fn from_toml(text: &str, file: &str) -> Result<Geometry, FileError> {
        let raw: RawGeometry = from_toml(text, file)?;
        let err = |key: &str, reason: String| FileError::at_key(file, text, key, reason);
        check_name(&raw.name).map_err(|r| err("name", r))?;
        // three at least: the head adaptive motion lifts wheels 1..n_h - 1
        // and keeps n_h..n down, with 2 <= n_h <= n - 1
        if !(3..=64).contains(&raw.wheels) {
            return Err(err(
                "wheels",
                format!("must be an integer from 3 to 64, found {}", raw.wheels),
            ));
        }
        let n = raw.wheels as usize;
        let keys = ["link_length", "link_lengths"];
        let (key, links) = per_link(raw.link_length, raw.link_lengths, 2 * n, keys, None, LENGTH);
        let links = links.map_err(|r| err(key, r))?;
        let radius = Range::above(0.0, 1.0, "m");
        radius
            .check(raw.wheel_radius)
            .map_err(|r| err("wheel_radius", r))?;
        let limit = Range::open(0.0, std::f64::consts::PI, "rad");
        limit
            .check(raw.joint_limit)
            .map_err(|r| err("joint_limit", r))?;
        let speed = Range::above(0.0, 100.0, "rad/s");
        speed
            .check(raw.joint_speed_limit)
            .map_err(|r| err("joint_speed_limit", r))?;
        if !(2..=raw.wheels).contains(&raw.max_connection_wheels) {
            return Err(err(
                "max_connection_wheels",
                format!(
                    "must be from 2 to wheels = {n}, found {}",
                    raw.max_connection_wheels
                ),
            ));
        }
        if !(2..raw.wheels).contains(&raw.head_adaptive_wheels) {
            return Err(err(
                "head_adaptive_wheels",
                format!(
                    "must be from 2 to wheels - 1 = {}, found {}",
                    n - 1,
                    raw.head_adaptive_wheels
                ),
            ));
        }
        let scaled = links.iter().map(|l| l * LINK_MASS_PER_LENGTH).collect();
        let keys = ["link_mass", "link_masses"];
        let (key, masses) = per_link(
            raw.link_mass,
            raw.link_masses,
            2 * n,
            keys,
            Some(scaled),
            MASS,
        );
        let link_masses = masses.map_err(|r| err(key, r))?;
        let wheel_mass = raw.wheel_mass.unwrap_or(DEFAULT_WHEEL_MASS);
        MASS.check(wheel_mass).map_err(|r| err("wheel_mass", r))?;
        let wheel_track = raw.wheel_track.unwrap_or(DEFAULT_WHEEL_TRACK);
        Range::above(0.0, 2.0, "m")
            .check(wheel_track)
            .map_err(|r| err("wheel_track", r))?;
        Ok(Geometry {
            name: raw.name,
            wheels: n,
            link_masses,
            wheel_mass,
            wheel_track,
            link_lengths: links,
            wheel_radius: raw.wheel_radius,
            joint_limit: raw.joint_limit,
            joint_speed_limit: raw.joint_speed_limit,
            max_connection_wheels: raw.max_connection_wheels as usize,
            head_adaptive_wheels: raw.head_adaptive_wheels as usize,
        })
    }

    /// Number of joints `2n - 1`.
    pub fn joints(&self) -> usize {
        2 * self.wheels - 1
    }

    /// Length of link `j` (1-based, as in the paper).
    pub fn link(&self, j: usize) -> f64 {
        self.link_lengths[j - 1]
    }

    /// Capacity for `m_c` in fixed-size bundles: `2 n_c_max - 1`.
    pub fn max_connection_joints(&self) -> usize {
        2 * self.max_connection_wheels - 1
    }
}

/// A robot's name is the name of its generated module: `[a-z][a-z0-9_]*`.
fn check_name(name: &str) -> Result<(), String> {
    let valid = name.chars().next().is_some_and(|c| c.is_ascii_lowercase())
        && name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
    if valid {
        Ok(())
    } else {
        Err(format!(
            "{name:?} is not a module name: use lowercase letters, digits and `_`, starting with a letter"
        ))
    }
}

/// Values per link from at most one of `one` (every link alike, key
/// `keys[0]`) and `each` (one per link, head first, key `keys[1]`), all
/// finite and positive; `default` where neither is given (`None`: one is
/// required). Returns the key at fault with the reason, or the values.
fn per_link(
    one: Option<f64>,
    each: Option<Vec<f64>>,
    links: usize,
    keys: [&'static str; 2],
    default: Option<Vec<f64>>,
    range: Range,
) -> (&'static str, Result<Vec<f64>, String>) {
    let positive = |v: f64| range.check(v).map(|_| ());
    let [key_one, key_each] = keys;
    match (one, each) {
        (Some(_), Some(_)) => (
            key_one,
            Err(format!("give either `{key_one}` or `{key_each}`, not both")),
        ),
        (None, None) => match default {
            Some(values) => (key_each, Ok(values)),
            None => (
                key_each,
                Err(format!(
                    "missing: give `{key_each}` ({links} values) or `{key_one}`"
                )),
            ),
        },
        (Some(v), None) => (key_one, positive(v).map(|()| vec![v; links])),
        (None, Some(vs)) if vs.len() != links => (
            key_each,
            Err(format!(
                "expected {links} values (one per link, 2n = {links}), found {}",
                vs.len()
            )),
        ),
        (None, Some(vs)) => {
            let bad = vs
                .iter()
                .enumerate()
                .find_map(|(i, &v)| positive(v).err().map(|r| format!("link {}: {r}", i + 1)));
            (key_each, bad.map_or(Ok(vs), Err))
        }
    }
}

/// Gravity \[m/s^2\], along -z of the world (the rear plane is z = 0).
pub const GRAVITY: f64 = 9.81;

impl Geometry {
    /// Total mass of the robot \[kg\].
    pub fn total_mass(&self) -> f64 {
        self.link_masses.iter().sum::<f64>() + 2.0 * self.wheel_mass * self.wheels as f64
    }

    /// The robot's weight \[N\].
    pub fn weight(&self) -> f64 {
        self.total_mass() * GRAVITY
    }
}

/// A link's length \[m\].
const LENGTH: Range = Range::above(0.0, 10.0, "m");
/// A link's or a wheel's mass \[kg\].
const MASS: Range = Range::above(0.0, 1000.0, "kg");

impl fmt::Display for Geometry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: n = {}, r_w = {}, psi_lim = {}, n_c_max = {}, n_h = {}",
            self.name,
            self.wheels,
            self.wheel_radius,
            self.joint_limit,
            self.max_connection_wheels,
            self.head_adaptive_wheels
        )
    }
}
