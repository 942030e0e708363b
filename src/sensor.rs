//! The range sensor on the head as the robot and its controller know it
//! (a scenario's optional `[sensor]` table): its mounting, its fans of
//! rays, its rate, range and noise, and what a robot that has one is told
//! of the terrain. Simulating its readings is [`crate::sim::range_sensor`]'s.

use controller::Terrain;
use kinematics::range::{Count, Range, Shown, WORLD};
use nalgebra::{Matrix3, Vector3};
use serde::Deserialize;
use std::f64::consts::PI;

/// One fan of rays: a scan line.
#[derive(Clone, Debug, Deserialize, serde::Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Fan {
    /// The centre ray's angle below the head link's forward axis \[rad\].
    pub tilt: f64,
    /// The scan plane's turn about the centre ray \[rad\]: 0 sweeps across,
    /// its rays from right to left; pi/2 sweeps upright, its rays from below
    /// the centre ray up (docs/sensing.md, "The scan format").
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
    #[serde(deserialize_with = "kinematics::file::exact")]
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
    /// Refuse a sensor that cannot be simulated at a control cycle of
    /// `dt`: the key at fault and why. The counts bound what a cycle casts
    /// (at most [`MAX_RAYS_PER_CYCLE`] rays), checked before anything is
    /// allocated for them.
    pub fn check(&self, dt: f64) -> Result<(), (String, String)> {
        let reals = [
            (
                "sensor.rate",
                &[self.rate][..],
                Range::above(0.0, 1000.0, "Hz"),
            ),
            (
                "sensor.range_max",
                &[self.range_max][..],
                Range::above(0.0, 100.0, "m"),
            ),
            (
                "sensor.range_noise",
                &[self.range_noise][..],
                Range::closed(0.0, 1.0, "m"),
            ),
            (
                "sensor.dropout",
                &[self.dropout][..],
                Range::below(0.0, 1.0, ""),
            ),
            (
                "sensor.mount",
                &self.mount[..],
                Range::closed(-1.0, 1.0, "m"),
            ),
            (
                "sensor.step_within",
                &[self.step_within][..],
                Range::above(0.0, WORLD, "m"),
            ),
        ];
        for (key, values, range) in reals {
            range.check_each(values).map_err(|r| (key.into(), r))?;
        }
        Count::new(1, 16)
            .check(self.fan.len())
            .map_err(|r| ("sensor.fan".into(), format!("fans: {r}")))?;
        let turn = Range::closed(-PI, PI, "rad");
        for (i, f) in self.fan.iter().enumerate() {
            let key = |k: &str| format!("sensor.fan[{}].{k}", i + 1);
            Count::new(2, 4096)
                .check(f.rays)
                .map_err(|r| (key("rays"), r))?;
            turn.check(f.tilt).map_err(|r| (key("tilt"), r))?;
            turn.check(f.roll).map_err(|r| (key("roll"), r))?;
            Range::open(0.0, PI, "rad")
                .check(f.fov)
                .map_err(|r| (key("fov"), r))?;
        }
        let rays: usize = self.fan.iter().map(|f| f.rays).sum();
        let per_cycle = self.scans_per_cycle(dt) as f64 * rays as f64;
        if per_cycle > MAX_RAYS_PER_CYCLE as f64 {
            return Err((
                "sensor.rate".into(),
                format!(
                    "{} scans a cycle (rate {} Hz x dt {} s) of {rays} rays is {per_cycle} rays a cycle; at most {MAX_RAYS_PER_CYCLE}",
                    self.scans_per_cycle(dt),
                    Shown(self.rate),
                    Shown(dt)
                ),
            ));
        }
        Ok(())
    }

    pub fn max_rays(&self) -> usize {
        self.fan.iter().map(|f| f.rays).max().unwrap_or(0)
    }

    /// Scans of every fan in a control cycle of `dt`: `rate dt` rounded
    /// half away from zero, at least one (docs/sensing.md, "The scan
    /// format"; the Python plant rounds the same way).
    pub fn scans_per_cycle(&self, dt: f64) -> usize {
        // rate and dt are checked (at most 1000 Hz x 1 s): the cast is exact
        ((self.rate * dt).round() as usize).max(1)
    }
}

/// The most rays a sensor may cast in one control cycle (all fans, all scans).
pub const MAX_RAYS_PER_CYCLE: usize = 100_000;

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
