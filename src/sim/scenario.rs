//! Scenario files (TOML): terrain, initial pose, controller parameters and
//! simulation settings. Every field is required except `initial.psi`
//! (default: all joints at zero, a straight robot) and the `[faults]` table.

use controller::Params;
use kinematics::{Geometry, GeometryError, Redundancy};
use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    robot: String,
    duration: f64,
    output: String,
    terrain: RawTerrain,
    initial: RawInitial,
    controller: RawController,
    simulation: RawSimulation,
    #[serde(default)]
    faults: super::faults::Faults,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTerrain {
    p_front: [f64; 3],
    theta_front: [f64; 3],
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawInitial {
    head: [f64; 2],
    heading: f64,
    #[serde(default)]
    psi: Vec<f64>,
    #[serde(default)]
    wave_phase: Option<f64>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawController {
    dt: f64,
    k_p: [f64; 3],
    k_c: [f64; 3],
    k_v: f64,
    d_d: f64,
    d_r: f64,
    g1: f64,
    g2: f64,
    n_c_min: usize,
    n_c_max: usize,
    eps_d: f64,
    eps_psi: f64,
    v_p: f64,
    amplitude: f64,
    period: f64,
    theta_hd: f64,
    interpolation_time: f64,
    lift_ramp_time: f64,
    ham_start_distance: f64,
    ham_k_v: f64,
    ham_speed: f64,
    ham_tolerance: [f64; 2],
    #[serde(default)]
    ham_settle_time: f64,
    k_hold: f64,
    #[serde(default)]
    hold_deadband: f64,
    #[serde(default)]
    observer_warm_up: f64,
    #[serde(default = "one")]
    joint_filter: f64,
    #[serde(default)]
    head_feedback: f64,
    dls_threshold: f64,
    dls_max_damping: f64,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSimulation {
    substeps: usize,
    contact_tolerance: f64,
    #[serde(default = "default_half_track")]
    wheel_half_track: f64,
}

fn default_half_track() -> f64 {
    super::plant::DEFAULT_HALF_TRACK
}

fn one() -> f64 {
    1.0
}

/// A validated scenario.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub name: String,
    pub file: String,
    pub robot_file: String,
    pub geometry: Geometry,
    pub duration: f64,
    pub output: PathBuf,
    pub p_front: [f64; 3],
    pub theta_front: [f64; 3],
    pub head: [f64; 2],
    pub heading: f64,
    pub psi: Vec<f64>,
    pub params: Params,
    pub substeps: usize,
    pub contact_tolerance: f64,
    /// Half the distance between the two wheels of an axle \[m\] (plant only).
    pub wheel_half_track: f64,
    /// Injected faults (none by default).
    pub faults: super::faults::Faults,
}

/// The table holding byte `at`: its `[name]` if `at` is on or under a table
/// header, "" at the top level.
fn table_at(text: &str, at: usize) -> String {
    let line_end = text[at.min(text.len())..]
        .find('\n')
        .map_or(text.len(), |i| at + i);
    text[..line_end]
        .lines()
        .rev()
        .find_map(|l| {
            l.trim()
                .strip_prefix('[')
                .and_then(|l| l.strip_suffix(']'))
                .map(str::to_string)
        })
        .unwrap_or_default()
}

/// The `section.key` of the TOML line holding byte `at`.
fn field_path(text: &str, at: usize) -> Option<String> {
    let before = text.get(..at)?;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let line = text[line_start..].lines().next()?;
    let key = line.split('=').next()?.trim().to_string();
    let section = before[..line_start].lines().rev().find_map(|l| {
        l.trim()
            .strip_prefix('[')
            .and_then(|l| l.strip_suffix(']'))
            .map(str::to_string)
    });
    if !line.contains('=') {
        return line
            .trim()
            .strip_prefix('[')
            .and_then(|l| l.strip_suffix(']'))
            .map(str::to_string);
    }
    Some(match section {
        Some(s) => format!("{s}.{key}"),
        None => key,
    })
}

impl Scenario {
    /// The terrain as the controller is told it: the true one plus the
    /// `[faults]` estimate error, if any.
    pub fn terrain_estimate(&self) -> controller::Terrain {
        let f = &self.faults;
        controller::Terrain {
            p_front: std::array::from_fn(|i| self.p_front[i] + f.p_front_error[i]),
            theta_front: std::array::from_fn(|i| self.theta_front[i] + f.theta_front_error[i]),
        }
    }

    pub fn from_file(path: &Path, root: &Path) -> Result<Scenario, GeometryError> {
        let (file, text) = kinematics::geometry::read_text(path)?;
        Scenario::from_toml(&text, &file, root)
    }

    pub fn from_toml(text: &str, file: &str, root: &Path) -> Result<Scenario, GeometryError> {
        let err = |field: &str, reason: String| GeometryError {
            file: file.to_string(),
            field: field.to_string(),
            reason,
        };
        let raw: RawScenario = toml::from_str(text).map_err(|e| {
            let msg = e.message().to_string();
            let from_span = e
                .span()
                .and_then(|s| field_path(text, s.start))
                .filter(|p| kinematics::geometry::is_field_name(p));
            let named = kinematics::geometry::field_of_message(&msg);
            // a missing key is reported with the span of the table that lacks it
            let from_span = if msg.starts_with("missing field") {
                e.span().map(|s| table_at(text, s.start))
            } else {
                from_span
            };
            let field = match (named, from_span) {
                // serde names the key; the span says which table it is in
                (Some(k), Some(p)) if p.is_empty() => k,
                (Some(k), Some(p)) if p.ends_with(&k) || !p.contains('.') => {
                    if p.contains('.') || p == k {
                        p
                    } else {
                        format!("{p}.{k}")
                    }
                }
                (Some(k), Some(p)) => format!("{}.{k}", p.split('.').next().unwrap_or_default()),
                (Some(k), None) => k,
                (None, Some(p)) => p,
                (None, None) => "(syntax)".into(),
            };
            let location = e
                .span()
                .map(|s| format!(" ({})", kinematics::geometry::line_column(text, s.start)))
                .unwrap_or_default();
            let what = if field == "(syntax)" {
                "not valid TOML: "
            } else {
                ""
            };
            err(
                &field,
                format!(
                    "{what}{msg}{location}{}",
                    kinematics::geometry::kind_hint(text, "scenario")
                ),
            )
        })?;
        let geometry = Geometry::from_file(root.join(&raw.robot)).map_err(|e| {
            err(
                "robot",
                format!(
                    "{} (robot file {}: field `{}`: {})",
                    "cannot use the robot file", e.file, e.field, e.reason
                ),
            )
        })?;
        let c = &raw.controller;
        let positive = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(err(
                    field,
                    format!("must be finite and positive, found {v}"),
                ))
            }
        };
        let non_negative = |field: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(err(
                    field,
                    format!("must be finite and not negative, found {v}"),
                ))
            }
        };
        let finite = |field: &str, v: &[f64]| {
            if v.iter().all(|x| x.is_finite()) {
                Ok(())
            } else {
                Err(err(field, format!("must be finite, found {v:?}")))
            }
        };
        positive("duration", raw.duration)?;
        finite("terrain.p_front", &raw.terrain.p_front)?;
        finite("terrain.theta_front", &raw.terrain.theta_front)?;
        let [roll, pitch, _] = raw.terrain.theta_front;
        if roll.abs() >= 1.0 || pitch.abs() >= 1.0 {
            return Err(err(
                "terrain.theta_front",
                format!(
                    "roll and pitch must be below 1 rad (a nearly vertical front plane cannot be crossed), found {roll}, {pitch}"
                ),
            ));
        }
        finite("initial.head", &raw.initial.head)?;
        finite("initial.heading", &[raw.initial.heading])?;
        let psi = match (raw.initial.psi.is_empty(), raw.initial.wave_phase) {
            (false, Some(_)) => {
                return Err(err(
                    "initial.psi",
                    "give `psi` or `wave_phase`, not both".into(),
                ));
            }
            (false, None) => raw.initial.psi.clone(),
            (true, None) => vec![0.0; geometry.joints()],
            (true, Some(phase)) => {
                finite("initial.wave_phase", &[phase])?;
                super::pose::along_path(
                    &geometry,
                    super::pose::wave(c.amplitude, c.v_p * c.period, phase),
                )
            }
        };
        if psi.len() != geometry.joints() {
            return Err(err(
                "initial.psi",
                format!(
                    "expected {} joint angles (2n - 1), found {}",
                    geometry.joints(),
                    psi.len()
                ),
            ));
        }
        if let Some(q) = psi
            .iter()
            .find(|q| !q.is_finite() || q.abs() > geometry.joint_limit)
        {
            return Err(err(
                "initial.psi",
                format!("{q} is beyond the joint limit {}", geometry.joint_limit),
            ));
        }
        positive("controller.dt", c.dt)?;
        for (name, v) in [("controller.k_p", c.k_p), ("controller.k_c", c.k_c)] {
            for x in v {
                positive(name, x)?;
            }
        }
        non_negative("controller.k_v", c.k_v)?;
        for (name, v) in [
            ("controller.d_d", c.d_d),
            ("controller.d_r", c.d_r),
            ("controller.g1", c.g1),
            ("controller.g2", c.g2),
        ] {
            positive(name, v)?;
        }
        if c.n_c_max != geometry.max_connection_wheels {
            return Err(err(
                "controller.n_c_max",
                format!(
                    "must equal the robot file's max_connection_wheels = {} (the kinematics were generated up to it), found {}",
                    geometry.max_connection_wheels, c.n_c_max
                ),
            ));
        }
        if c.n_c_min < 2 || c.n_c_min > c.n_c_max {
            return Err(err(
                "controller.n_c_min",
                format!(
                    "must be from 2 to n_c_max = {}, found {}",
                    c.n_c_max, c.n_c_min
                ),
            ));
        }
        finite("controller.eps_d", &[c.eps_d])?;
        positive("controller.eps_psi", c.eps_psi)?;
        positive("controller.v_p", c.v_p)?;
        non_negative("controller.amplitude", c.amplitude)?;
        positive("controller.period", c.period)?;
        finite("controller.theta_hd", &[c.theta_hd])?;
        non_negative("controller.interpolation_time", c.interpolation_time)?;
        non_negative("controller.lift_ramp_time", c.lift_ramp_time)?;
        finite("controller.ham_start_distance", &[c.ham_start_distance])?;
        non_negative("controller.ham_k_v", c.ham_k_v)?;
        positive("controller.ham_speed", c.ham_speed)?;
        positive("controller.ham_tolerance", c.ham_tolerance[0])?;
        positive("controller.ham_tolerance", c.ham_tolerance[1])?;
        non_negative("controller.k_hold", c.k_hold)?;
        non_negative("controller.hold_deadband", c.hold_deadband)?;
        non_negative("controller.observer_warm_up", c.observer_warm_up)?;
        positive("controller.dls_threshold", c.dls_threshold)?;
        non_negative("controller.dls_max_damping", c.dls_max_damping)?;
        if raw.simulation.substeps == 0 || raw.simulation.substeps > 1000 {
            return Err(err(
                "simulation.substeps",
                format!("must be from 1 to 1000, found {}", raw.simulation.substeps),
            ));
        }
        positive(
            "simulation.contact_tolerance",
            raw.simulation.contact_tolerance,
        )?;
        positive(
            "simulation.wheel_half_track",
            raw.simulation.wheel_half_track,
        )?;
        let f = &raw.faults;
        non_negative("faults.head_position_noise", f.head_position_noise)?;
        non_negative("faults.head_angle_noise", f.head_angle_noise)?;
        non_negative("faults.joint_noise", f.joint_noise)?;
        finite("faults.p_front_error", &f.p_front_error)?;
        finite("faults.theta_front_error", &f.theta_front_error)?;
        finite("faults.slip_start", &[f.slip_start])?;
        non_negative("faults.slip_duration", f.slip_duration)?;
        finite("faults.slip_speed", &[f.slip_speed])?;
        if !(f.servo_error.is_finite() && f.servo_error.abs() < 1.0) {
            return Err(err(
                "faults.servo_error",
                format!("must be finite and within (-1, 1), found {}", f.servo_error),
            ));
        }
        let params = Params {
            dt: c.dt,
            k_p: c.k_p,
            k_c: c.k_c,
            k_v: c.k_v,
            redundancy: Redundancy {
                d_d: c.d_d,
                d_r: c.d_r,
                g1: c.g1,
                g2: c.g2,
            },
            n_c_min: c.n_c_min,
            n_c_max: c.n_c_max,
            eps_d: c.eps_d,
            eps_psi: c.eps_psi,
            v_p: c.v_p,
            amplitude: c.amplitude,
            period: c.period,
            theta_hd: c.theta_hd,
            approach_phase: raw.initial.wave_phase.unwrap_or(0.0),
            interpolation_time: c.interpolation_time,
            lift_ramp_time: c.lift_ramp_time,
            ham_start_distance: c.ham_start_distance,
            ham_k_v: c.ham_k_v,
            ham_speed: c.ham_speed,
            ham_tolerance: c.ham_tolerance,
            ham_settle_time: c.ham_settle_time,
            k_hold: c.k_hold,
            hold_deadband: c.hold_deadband,
            observer_warm_up: c.observer_warm_up,
            joint_filter: c.joint_filter,
            head_feedback: c.head_feedback,
            dls_threshold: c.dls_threshold,
            dls_max_damping: c.dls_max_damping,
        };
        // the controller's own parameter checks, named as the file's fields
        params.check().map_err(|e| match e {
            controller::SetupError::Parameter { name, reason } => {
                err(&format!("controller.{name}"), reason)
            }
            other => err("controller", other.to_string()),
        })?;
        let name = Path::new(file)
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("scenario")
            .to_string();
        Ok(Scenario {
            name,
            file: file.to_string(),
            robot_file: raw.robot.clone(),
            geometry,
            duration: raw.duration,
            output: PathBuf::from(raw.output),
            p_front: raw.terrain.p_front,
            theta_front: raw.terrain.theta_front,
            head: raw.initial.head,
            heading: raw.initial.heading,
            psi,
            params,
            substeps: raw.simulation.substeps,
            contact_tolerance: raw.simulation.contact_tolerance,
            wheel_half_track: raw.simulation.wheel_half_track,
            faults: raw.faults.clone(),
        })
    }
}
