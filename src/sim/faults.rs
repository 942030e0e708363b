//! Faults the simulation can inject (a scenario's optional `[faults]` table):
//! measurement noise, a one-cycle measurement delay, a wrong terrain estimate,
//! a wheel that slips for a while, and servos that do not move exactly as commanded.

use kinematics::range::{Count, Range};
use serde::Deserialize;

/// The `[faults]` table; every field optional, absent means no fault.
#[derive(Clone, Debug, Default, Deserialize, serde::Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Faults {
    /// Standard deviation of the noise on the measured head position \[m\].
    #[serde(default)]
    pub head_position_noise: f64,
    /// Standard deviation of the noise on the measured head attitude \[rad\].
    #[serde(default)]
    pub head_angle_noise: f64,
    /// Standard deviation of the noise on every joint encoder \[rad\].
    #[serde(default)]
    pub joint_noise: f64,
    /// The servos' rate error: every joint moves at `1 + servo_error` times
    /// its commanded rate (0.02: 2 % fast).
    #[serde(default)]
    pub servo_error: f64,
    /// The controller sees the measurement of this many cycles ago.
    #[serde(default)]
    pub delay_cycles: usize,
    /// The controller's terrain estimate is off by this much (the plant keeps the truth).
    #[serde(default, deserialize_with = "kinematics::file::exact")]
    pub p_front_error: [f64; 3],
    #[serde(default, deserialize_with = "kinematics::file::exact")]
    pub theta_front_error: [f64; 3],
    /// A wheel slips sideways: from `slip_start` for `slip_duration` seconds,
    /// wheel `slip_wheel` (1-based; 0 = none) moves along its axle at `slip_speed`.
    #[serde(default)]
    pub slip_wheel: usize,
    #[serde(default)]
    pub slip_start: f64,
    #[serde(default)]
    pub slip_duration: f64,
    #[serde(default)]
    pub slip_speed: f64,
    /// A servo stalls: from `stall_start` for `stall_duration` seconds,
    /// joint `stall_joint` (1-based; 0 = none) holds its angle whatever it is
    /// commanded.
    #[serde(default)]
    pub stall_joint: usize,
    #[serde(default)]
    pub stall_start: f64,
    #[serde(default)]
    pub stall_duration: f64,
    /// A shove (physics plants only: the kinematic plant has no forces):
    /// from `shove_start` for `shove_duration` seconds a horizontal force
    /// of `shove_force` newtons pushes link `shove_link` (1-based; 0 = none)
    /// at its midpoint toward its left (its frame's `-y` on the ground).
    #[serde(default)]
    pub shove_link: usize,
    #[serde(default)]
    pub shove_start: f64,
    #[serde(default)]
    pub shove_duration: f64,
    #[serde(default)]
    pub shove_force: f64,
    /// Seed of the noise.
    #[serde(default)]
    pub seed: u64,
}

impl Faults {
    pub fn none(&self) -> bool {
        *self == Faults::default()
    }

    /// Refuse faults that cannot be injected into a robot of `wheels`
    /// wheels: the key at fault and why. A noise or an error larger than
    /// the robot itself is no fault a controller can be judged under.
    pub fn check(&self, wheels: usize) -> Result<(), (&'static str, String)> {
        let noise = Range::closed(0.0, 1.0, "m");
        let angle = Range::closed(0.0, 1.0, "rad");
        let time = Range::closed(0.0, 1e5, "s");
        for (key, values, range) in [
            (
                "faults.head_position_noise",
                &[self.head_position_noise][..],
                noise,
            ),
            (
                "faults.head_angle_noise",
                &[self.head_angle_noise][..],
                angle,
            ),
            ("faults.joint_noise", &[self.joint_noise][..], angle),
            ("faults.slip_start", &[self.slip_start][..], time),
            ("faults.slip_duration", &[self.slip_duration][..], time),
            ("faults.stall_start", &[self.stall_start][..], time),
            ("faults.stall_duration", &[self.stall_duration][..], time),
            ("faults.shove_start", &[self.shove_start][..], time),
            ("faults.shove_duration", &[self.shove_duration][..], time),
            (
                "faults.shove_force",
                &[self.shove_force][..],
                Range::closed(-100.0, 100.0, "N"),
            ),
            (
                "faults.slip_speed",
                &[self.slip_speed][..],
                Range::closed(-1.0, 1.0, "m/s"),
            ),
            (
                "faults.p_front_error",
                &self.p_front_error[..],
                Range::closed(-1.0, 1.0, "m"),
            ),
            (
                "faults.theta_front_error",
                &self.theta_front_error[..],
                Range::closed(-0.5, 0.5, "rad"),
            ),
            (
                "faults.servo_error",
                &[self.servo_error][..],
                Range::open(-1.0, 1.0, ""),
            ),
        ] {
            range.check_each(values).map_err(|r| (key, r))?;
        }
        Count::new(0, 100)
            .check(self.delay_cycles)
            .map_err(|r| ("faults.delay_cycles", r))?;
        Count::new(0, wheels).check(self.slip_wheel).map_err(|r| {
            (
                "faults.slip_wheel",
                format!("{r} (a wheel of the robot's {wheels}, counted from 1; 0 for none)"),
            )
        })?;
        if self.slip_wheel == 0 && (self.slip_speed != 0.0 || self.slip_duration != 0.0) {
            return Err((
                "faults.slip_wheel",
                "a slip's speed or duration is given but no wheel slips (slip_wheel = 0)".into(),
            ));
        }
        let joints = 2 * wheels - 1;
        Count::new(0, joints).check(self.stall_joint).map_err(|r| {
            (
                "faults.stall_joint",
                format!("{r} (a joint of the robot's {joints}, counted from 1; 0 for none)"),
            )
        })?;
        if self.stall_joint == 0 && self.stall_duration != 0.0 {
            return Err((
                "faults.stall_joint",
                "a stall's duration is given but no servo stalls (stall_joint = 0)".into(),
            ));
        }
        Count::new(0, 2 * wheels)
            .check(self.shove_link)
            .map_err(|r| {
                (
                    "faults.shove_link",
                    format!(
                        "{r} (a link of the robot's {}, counted from 1; 0 for none)",
                        2 * wheels
                    ),
                )
            })?;
        if self.shove_link == 0 && (self.shove_force != 0.0 || self.shove_duration != 0.0) {
            return Err((
                "faults.shove_link",
                "a shove's force or duration is given but no link is shoved (shove_link = 0)"
                    .into(),
            ));
        }
        Ok(())
    }

    /// Whether the servo of joint `j` (1-based) is stalled at time `t`.
    pub fn stalled(&self, j: usize, t: f64) -> bool {
        self.stall_joint == j && t >= self.stall_start && t < self.stall_start + self.stall_duration
    }

    /// Is wheel `k` slipping at time `t`? Its lateral speed if so.
    pub fn slip(&self, k: usize, t: f64) -> Option<f64> {
        (self.slip_wheel == k && t >= self.slip_start && t < self.slip_start + self.slip_duration)
            .then_some(self.slip_speed)
    }
}

/// Deterministic Gaussian noise (SplitMix64 and Box-Muller).
pub struct Noise {
    state: u64,
    spare: Option<f64>,
}

impl Noise {
    pub fn new(seed: u64) -> Noise {
        Noise {
            state: seed ^ 0x9E37_79B9_7F4A_7C15,
            spare: None,
        }
    }

    /// A source whose SplitMix64 state starts at `state` itself.
    pub fn from_state(state: u64) -> Noise {
        Noise { state, spare: None }
    }

    /// A uniform sample in `[0, 1)`.
    pub fn uniform(&mut self) -> f64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A standard normal sample.
    pub fn gaussian(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let u1 = self.uniform().max(f64::MIN_POSITIVE);
        let u2 = self.uniform();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (2.0 * std::f64::consts::PI * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}
