//! Why a controller cannot be built, or a cycle gives no command.

use kinematics::UnsupportedConfig;

/// Why a controller cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SetupError {
    #[error("terrain `{0}` is not finite")]
    TerrainNotFinite(&'static str),
    #[error(
        "the front plane is too steep to cross: its normal is {tilt_deg:.1} degrees from vertical (at most {max_deg:.0})"
    )]
    TooSteep { tilt_deg: f64, max_deg: f64 },
    #[error("parameter `{name}` {reason}")]
    Parameter { name: &'static str, reason: String },
    #[error(
        "the robot's kinematics are for n = {wheels}, n_c_max = {max_connection_wheels}, not the controller's sizes N = {n}, NJ = {nj}, MC = {mc}"
    )]
    Sizes {
        wheels: usize,
        max_connection_wheels: usize,
        n: usize,
        nj: usize,
        mc: usize,
    },
}

impl SetupError {
    /// A short machine-readable name of the reason (for line protocols and logs).
    pub fn code(&self) -> &'static str {
        match self {
            SetupError::TerrainNotFinite(_) => "terrain_not_finite",
            SetupError::TooSteep { .. } => "terrain_too_steep",
            SetupError::Parameter { .. } => "parameter",
            SetupError::Sizes { .. } => "robot_sizes",
        }
    }
}

/// Largest tilt of the front plane the controller accepts \[deg\].
pub const MAX_FRONT_TILT_DEG: f64 = 45.0;

/// How far a measured joint may be beyond `psi_lim` before the measurement is refused \[rad\].
pub const JOINT_TOLERANCE: f64 = 0.05;

/// How far the head may be from the plane it should rest on before the measurement is refused \[m\].
pub const HEAD_PLANE_TOLERANCE: f64 = 0.05;

/// Why a cycle produced no command.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum ControlError {
    #[error("measurement `{0}` is not finite")]
    NotFinite(&'static str),
    #[error("the head axis is not a unit vector (norm {0})")]
    HeadAxis(f64),
    #[error("joint {joint} measures {angle:.3} rad, beyond the joint limit {limit:.3} rad")]
    JointBeyondLimit {
        joint: usize,
        angle: f64,
        limit: f64,
    },
    #[error(
        "the head is {distance:.3} m from the {plane} plane it should rest on (tolerance {tolerance} m)"
    )]
    HeadOffPlane {
        plane: &'static str,
        distance: f64,
        tolerance: f64,
    },
    #[error(transparent)]
    Unsupported(#[from] UnsupportedConfig),
    #[error("time {t} s is before the previous measurement's {previous} s")]
    TimeWentBack { t: f64, previous: f64 },
    #[error("numerical failure in {0}")]
    Numerical(&'static str),
}

impl ControlError {
    /// A short machine-readable name of the reason (for line protocols and logs).
    pub fn code(&self) -> &'static str {
        match self {
            ControlError::NotFinite(_) => "not_finite",
            ControlError::HeadAxis(_) => "head_axis_not_unit",
            ControlError::JointBeyondLimit { .. } => "joint_beyond_limit",
            ControlError::HeadOffPlane { .. } => "head_off_plane",
            ControlError::Unsupported(_) => "unsupported_configuration",
            ControlError::TimeWentBack { .. } => "time_went_back",
            ControlError::Numerical(_) => "numerical",
        }
    }
}
