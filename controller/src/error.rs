//! Why a controller cannot be built, or a cycle gives no command.

use kinematics::UnsupportedConfig;

/// Why a controller cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SetupError {
    /// A terrain value (`p_front` or `theta_front`, named) is NaN or infinite.
    #[error("terrain `{0}` is not finite")]
    TerrainNotFinite(&'static str),
    /// A terrain value is finite but out of its range: the origin beyond
    /// the world's scale ([`kinematics::range::WORLD`]), an angle beyond a
    /// full turn.
    #[error("terrain `{key}` {reason}")]
    TerrainOutOfRange {
        /// `p_front` or `theta_front`.
        key: &'static str,
        /// The range and the value found.
        reason: String,
    },
    #[error(
        "the front plane is too steep to cross: its normal is {tilt_deg:.1} degrees from vertical (at most {max_deg:.0})"
    )]
    /// The front plane's normal is further from vertical than the
    /// controller accepts ([`crate::MAX_FRONT_TILT_DEG`]).
    TooSteep {
        /// The front plane's tilt \[deg\].
        tilt_deg: f64,
        /// The largest tilt accepted \[deg\].
        max_deg: f64,
    },
    /// A [`crate::Params`] field is out of its range ([`crate::Params::check`]).
    #[error("parameter `{name}` {reason}")]
    Parameter {
        /// The field, as a scenario file's `[controller]` key names it.
        name: &'static str,
        /// What is wrong with its value.
        reason: String,
    },
    #[error(
        "the robot's kinematics are for n = {wheels}, n_c_max = {max_connection_wheels}, not the controller's sizes N = {n}, NJ = {nj}, MC = {mc}"
    )]
    /// The controller's const sizes are not the robot's.
    Sizes {
        /// The robot's number of wheels `n`.
        wheels: usize,
        /// The robot's `n_c_max`.
        max_connection_wheels: usize,
        /// The controller's `N` (wheels).
        n: usize,
        /// The controller's `NJ` (joints, `2 N - 1`).
        nj: usize,
        /// The controller's `MC` (at least `2 n_c_max - 1`).
        mc: usize,
    },
}

impl SetupError {
    /// A short machine-readable name of the reason (for line protocols and logs).
    pub fn code(&self) -> &'static str {
        match self {
            SetupError::TerrainNotFinite(_) => "terrain_not_finite",
            SetupError::TerrainOutOfRange { .. } => "terrain_out_of_range",
            SetupError::TooSteep { .. } => "terrain_too_steep",
            SetupError::Parameter { .. } => "parameter",
            SetupError::Sizes { .. } => "robot_sizes",
        }
    }
}

/// How far a measured joint may be beyond `psi_lim` before the measurement is refused \[rad\].
pub const JOINT_TOLERANCE: f64 = 0.05;

/// The largest measurement time accepted \[s\]: a clock counting seconds
/// since 1970 is within it (about 1.8e9 s in 2026) with sub-microsecond
/// resolution left.
pub const MAX_TIME: f64 = 1e12;

/// The longest gap between two measurements accepted \[s\]: past it the
/// robot and its world may have changed beyond what the controller knows;
/// a new controller is the way to go on.
pub const MAX_TIME_GAP: f64 = 60.0;

/// How far the head may be from the plane it should rest on before the measurement is refused \[m\].
pub const HEAD_PLANE_TOLERANCE: f64 = 0.05;

/// How far beyond what its joints can move it in the elapsed time the head
/// may be from its last accepted position before a measurement is refused
/// as an outlier \[m\]: room for localisation noise and a slipping wheel
/// (the scenarios' noise is a few millimetres), far below any jump that
/// would end a phase.
pub const HEAD_JUMP_TOLERANCE: f64 = 0.1;

/// Why a cycle produced no command.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum ControlError {
    /// A measurement value (named) is NaN or infinite.
    #[error("measurement `{0}` is not finite")]
    NotFinite(&'static str),
    /// The head axis `e_1` is not of unit length (its norm given).
    #[error("the head axis is not a unit vector (norm {0})")]
    HeadAxis(f64),
    #[error("joint {joint} measures {angle:.3} rad, beyond the joint limit {limit:.3} rad")]
    /// A joint measures further beyond `psi_lim` than [`JOINT_TOLERANCE`].
    JointBeyondLimit {
        /// The joint, 1-based.
        joint: usize,
        /// Its measured angle \[rad\].
        angle: f64,
        /// The robot's `psi_lim` \[rad\].
        limit: f64,
    },
    #[error(
        "the head is {} m from the {plane} plane it should rest on (tolerance {tolerance} m)",
        kinematics::range::Rounded(*.distance)
    )]
    /// The head is further than [`HEAD_PLANE_TOLERANCE`] from the plane the
    /// phase rests it on.
    HeadOffPlane {
        /// `"rear"` or `"front"`.
        plane: &'static str,
        /// The head's distance from resting on it \[m\].
        distance: f64,
        /// The tolerance \[m\].
        tolerance: f64,
    },
    /// The head is further from its last accepted position than the robot
    /// can move it in the time between (the plausibility check of
    /// [`HEAD_JUMP_TOLERANCE`] and [`crate::Controller::step`]): one outlier
    /// of the head's localisation must not switch the phase for good.
    #[error(
        "the head moved {} m since the last accepted measurement, {} s before; the robot can move it at most {} m in that time",
        kinematics::range::Rounded(*.distance),
        kinematics::range::Rounded(*.elapsed),
        kinematics::range::Rounded(*.allowed)
    )]
    HeadJumped {
        /// How far the head is from its last accepted position \[m\].
        distance: f64,
        /// The time since that measurement \[s\].
        elapsed: f64,
        /// The most the robot can move it in that time \[m\].
        allowed: f64,
    },
    /// The generated kinematics have no entry for this configuration.
    #[error(transparent)]
    Unsupported(#[from] UnsupportedConfig),
    #[error("time {t} s is before the previous measurement's {previous} s")]
    /// The measurement's time is before the previous one's.
    TimeWentBack {
        /// This measurement's time \[s\].
        t: f64,
        /// The previous measurement's time \[s\].
        previous: f64,
    },
    /// The measurement's time is beyond [`MAX_TIME`], or more than
    /// [`MAX_TIME_GAP`] after the previous one's: an outlier of the clock,
    /// which would otherwise end the session (every later time would be
    /// "before" it).
    #[error(
        "time {} s is an outlier: at most {} s in magnitude and {} s after the previous measurement's ({} s)",
        kinematics::range::Shown(*.t),
        kinematics::range::Shown(MAX_TIME),
        MAX_TIME_GAP,
        kinematics::range::Shown(*.previous)
    )]
    TimeJumped {
        /// This measurement's time \[s\].
        t: f64,
        /// The previous measurement's time \[s\] (`-inf` before the first).
        previous: f64,
    },
    /// A computation (named) gave a non-finite value; no command is given.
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
            ControlError::HeadJumped { .. } => "head_jumped",
            ControlError::Unsupported(_) => "unsupported_configuration",
            ControlError::TimeWentBack { .. } => "time_went_back",
            ControlError::TimeJumped { .. } => "time_jumped",
            ControlError::Numerical(_) => "numerical",
        }
    }
}
