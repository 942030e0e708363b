//! The range sensor on the head as the robot and its controller know it
//! (a scenario's optional `[sensor]` table): its mounting, its fans of
//! rays, its rate, range and noise, and what a robot that has one is told
//! of the terrain. Simulating its readings is [`crate::sim::range_sensor`]'s.

use controller::Terrain;
use nalgebra::{Matrix3, Vector3};
use serde::Deserialize;

/// One fan of rays: a scan line.
#[derive(Clone, Debug, Deserialize, serde::Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Fan {
    /// The centre ray's angle below the head link's forward axis \[rad\].
    pub tilt: f64,
    /// The scan plane's turn about the centre ray \[rad\]: 0 sweeps across
    /// (left to right), pi/2 sweeps upright (from below the centre ray up).
    pub roll: f64,
    /// Field of view, centred on the centre ray \[rad\].
    pub fov: f64,
    /// Rays of the fan, evenly spread over `fov` (the angular resolution is `fov / (rays - 1)`).
    pub rays: usize,
}

/// The `[sensor]` table.
#[derive(Clone, Debug, Deserialize, serde::Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SensorConfig {
    /// The sensor's origin from the head, along the head link's forward,
    /// left and up axes \[m\].
    pub mount: [f64; 3],
    /// Scans of every fan per second \[Hz\]; the scans of one control cycle
    /// are taken at that cycle's pose.
    pub rate: f64,
    /// Readings beyond this are no return and read as `range_max` \[m\].
    pub range_max: f64,
    /// Standard deviation of a range reading \[m\].
    pub range_noise: f64,
    /// Share of readings lost (read as NaN).
    pub dropout: f64,
    /// Seed of the noise and the dropouts.
    #[serde(default)]
    pub seed: u64,
    /// What the robot is told: a step lies ahead, within this distance along
    /// its initial heading \[m\]. Everything else it measures.
    pub step_within: f64,
    pub fan: Vec<Fan>,
}

impl SensorConfig {
    /// Refuse a sensor that cannot be simulated: the key at fault and why.
    pub fn check(&self) -> Result<(), (String, String)> {
        let positive = [
            ("sensor.rate", self.rate),
            ("sensor.range_max", self.range_max),
            ("sensor.step_within", self.step_within),
        ];
        for (key, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err((key.into(), format!("must be positive and finite, is {v}")));
            }
        }
        if !(self.range_noise.is_finite() && self.range_noise >= 0.0) {
            return Err((
                "sensor.range_noise".into(),
                "must be finite and not negative".into(),
            ));
        }
        if !(0.0..1.0).contains(&self.dropout) {
            return Err(("sensor.dropout".into(), "must be in [0, 1)".into()));
        }
        if !self.mount.iter().all(|x| x.is_finite()) {
            return Err(("sensor.mount".into(), "must be finite".into()));
        }
        if self.fan.is_empty() {
            return Err(("sensor.fan".into(), "needs at least one fan".into()));
        }
        for (i, f) in self.fan.iter().enumerate() {
            if f.rays < 2 {
                return Err((format!("sensor.fan[{i}].rays"), "needs at least 2".into()));
            }
            let finite = [f.tilt, f.roll, f.fov].iter().all(|x| x.is_finite());
            if !finite || f.fov <= 0.0 || f.fov >= std::f64::consts::PI {
                return Err((
                    format!("sensor.fan[{i}]"),
                    "tilt, roll finite and fov in (0, pi)".into(),
                ));
            }
        }
        Ok(())
    }

    pub fn max_rays(&self) -> usize {
        self.fan.iter().map(|f| f.rays).max().unwrap_or(0)
    }

    /// Scans of every fan in a control cycle of `dt`.
    pub fn scans_per_cycle(&self, dt: f64) -> usize {
        ((self.rate * dt).round() as usize).max(1)
    }
}

/// The sensor's origin, world frame, for a head at `head` with head-link
/// frame `r1` (columns: rearward, right, up).
pub fn origin(config: &SensorConfig, head: &Vector3<f64>, r1: &Matrix3<f64>) -> Vector3<f64> {
    let [a, b, c] = config.mount;
    head - r1.column(0) * a - r1.column(1) * b + r1.column(2) * c
}

/// The unit direction, world frame, of ray `i` of `fan` for a head-link
/// frame `r1`: from right to left (roll 0), from below up (roll pi/2).
pub fn direction(fan: &Fan, i: usize, r1: &Matrix3<f64>) -> Vector3<f64> {
    let forward: Vector3<f64> = -r1.column(0);
    let left: Vector3<f64> = -r1.column(1);
    let up: Vector3<f64> = r1.column(2).into_owned();
    let centre = forward * fan.tilt.cos() - up * fan.tilt.sin();
    let across = left * fan.roll.cos() + centre.cross(&left) * fan.roll.sin();
    let alpha = -fan.fov / 2.0 + fan.fov * i as f64 / (fan.rays - 1) as f64;
    (centre * alpha.cos() + across * alpha.sin()).normalize()
}

/// The sensor's origin and every fan's ray directions (world frame).
pub fn rays(
    config: &SensorConfig,
    head: &Vector3<f64>,
    r1: &Matrix3<f64>,
) -> (Vector3<f64>, Vec<Vec<Vector3<f64>>>) {
    let fans = config
        .fan
        .iter()
        .map(|f| (0..f.rays).map(|i| direction(f, i, r1)).collect())
        .collect();
    (origin(config, head, r1), fans)
}

/// What a robot with a range sensor is told: a level step (height zero)
/// whose edge lies `within` ahead of the head at `head`, across its
/// initial `heading`. The estimate replaces it once the scans show the step.
pub fn told_terrain(head: [f64; 2], heading: f64, within: f64) -> Terrain {
    // the head's x axis points backward: the robot moves along -[cos, sin]
    let (s, c) = heading.sin_cos();
    Terrain {
        p_front: [head[0] - within * c, head[1] - within * s, 0.0],
        theta_front: [0.0, 0.0, (-s).atan2(-c)],
    }
}
