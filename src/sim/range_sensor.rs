//! The range sensor on the head (a scenario's optional `[sensor]` table):
//! fans of rays from a point fixed in the head link's frame, read against
//! the true terrain with noise, dropouts and no-return readings, as a
//! scanning laser range finder gives them.
//!
//! The terrain the rays meet is the physics plant's solid: the step a block
//! below the front plane and beyond its edge (`x_f >= 0`, `z_f <= 0`), the
//! rear ground below `z = 0` up to the vertical plane through the edge.

use super::faults::Noise;
use kinematics::frames::FrontPlane;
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

/// The sensor's origin and its rays' directions, world frame, for a head
/// at `head` with head-link frame `r1` (columns: rearward, right, up).
pub fn rays(
    config: &SensorConfig,
    head: &Vector3<f64>,
    r1: &Matrix3<f64>,
) -> (Vector3<f64>, Vec<Vec<Vector3<f64>>>) {
    let forward: Vector3<f64> = -r1.column(0);
    let left: Vector3<f64> = -r1.column(1);
    let up: Vector3<f64> = r1.column(2).into_owned();
    let [a, b, c] = config.mount;
    let origin = head + forward * a + left * b + up * c;
    let fans = config
        .fan
        .iter()
        .map(|f| {
            let centre = forward * f.tilt.cos() - up * f.tilt.sin();
            let across = left * f.roll.cos() + centre.cross(&left) * f.roll.sin();
            (0..f.rays)
                .map(|i| {
                    let alpha = -f.fov / 2.0 + f.fov * i as f64 / (f.rays - 1) as f64;
                    // across: from right to left (roll 0), from below up (roll pi/2)
                    (centre * alpha.cos() + across * alpha.sin()).normalize()
                })
                .collect()
        })
        .collect();
    (origin, fans)
}

/// Distance along the unit `d` from `o` to where it enters the solid of
/// half spaces `n . p <= c`, if it does (from outside it).
fn enter_convex(o: &Vector3<f64>, d: &Vector3<f64>, halves: &[(Vector3<f64>, f64)]) -> Option<f64> {
    let (mut enter, mut exit) = (0.0_f64, f64::INFINITY);
    for (n, c) in halves {
        let (along, inside) = (n.dot(d), c - n.dot(o));
        if along.abs() < 1e-12 {
            if inside < 0.0 {
                return None;
            }
        } else if along < 0.0 {
            enter = enter.max(inside / along);
        } else {
            exit = exit.min(inside / along);
        }
    }
    (enter > 0.0 && enter <= exit).then_some(enter)
}

/// Distance from `o` along the unit `d` to the terrain of `front` (see
/// the module's documentation); `None` where the ray meets nothing.
pub fn range_to_terrain(
    front: &FrontPlane<f64>,
    o: &Vector3<f64>,
    d: &Vector3<f64>,
) -> Option<f64> {
    let x_f: Vector3<f64> = front.rotation.column(0).into_owned();
    let n_f = front.normal();
    let p = front.origin;
    let block = [(-x_f, -x_f.dot(&p)), (n_f, n_f.dot(&p))];
    let [ax, ay] = front.toward_front();
    let ahead = Vector3::new(ax, ay, 0.0);
    let ground = [(Vector3::z(), 0.0), (ahead, ahead.dot(&p))];
    [enter_convex(o, d, &block), enter_convex(o, d, &ground)]
        .into_iter()
        .flatten()
        .reduce(f64::min)
}

/// The sensor's readings: noise and dropouts on the true ranges.
pub struct RangeSensor {
    pub config: SensorConfig,
    noise: Noise,
}

impl RangeSensor {
    pub fn new(config: SensorConfig) -> Self {
        let noise = Noise::new(config.seed);
        RangeSensor { config, noise }
    }

    /// One scan of every fan from the true head pose: the ranges read.
    pub fn read(
        &mut self,
        front: &FrontPlane<f64>,
        head: &Vector3<f64>,
        r1: &Matrix3<f64>,
    ) -> Vec<Vec<f64>> {
        let (origin, fans) = rays(&self.config, head, r1);
        let c = &self.config;
        fans.iter()
            .map(|fan| {
                fan.iter()
                    .map(|d| {
                        let truth = range_to_terrain(front, &origin, d);
                        let lost = self.noise.uniform() < c.dropout;
                        let noisy = truth.map(|r| r + c.range_noise * self.noise.gaussian());
                        match noisy {
                            _ if lost => f64::NAN,
                            Some(r) if r < c.range_max => r.max(0.0),
                            _ => c.range_max,
                        }
                    })
                    .collect()
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step_up() -> FrontPlane<f64> {
        FrontPlane::new([1.0, 0.0, 0.1], [0.0, 0.0, 0.0])
    }

    #[test]
    fn a_ray_down_meets_the_rear_plane_where_the_geometry_says() {
        // from 0.06 m up, 30 degrees down: 0.12 m along the ray
        let o = Vector3::new(0.0, 0.0, 0.06);
        let d = Vector3::new(30f64.to_radians().cos(), 0.0, -0.5);
        let r = range_to_terrain(&step_up(), &o, &d).unwrap();
        assert!((r - 0.12).abs() < 1e-12);
    }

    #[test]
    fn a_level_ray_meets_the_riser_of_a_step_up_and_passes_over_a_step_down() {
        let o = Vector3::new(0.0, 0.0, 0.06);
        let r = range_to_terrain(&step_up(), &o, &Vector3::x()).unwrap();
        assert!((r - 1.0).abs() < 1e-12);
        let down = FrontPlane::new([1.0, 0.0, -0.1], [0.0, 0.0, 0.0]);
        assert!(range_to_terrain(&down, &o, &Vector3::x()).is_none());
        // a ray down past the end of the rear plane meets the lower plane:
        // through (1, 0, 0) at 45 degrees down from z = 0.06 it lands at x = 1.16
        let d = Vector3::new(1.0, 0.0, -1.0).normalize();
        let o = Vector3::new(0.94 + 0.01, 0.0, 0.06);
        let r = range_to_terrain(&down, &o, &d).unwrap();
        let hit = o + d * r;
        assert!((hit.z + 0.1).abs() < 1e-12 && (hit.x - 1.11).abs() < 1e-12);
    }

    #[test]
    fn a_ray_onto_a_rolled_front_plane_lands_on_it() {
        let front = FrontPlane::new([0.5, 0.1, 0.08], [-0.1, 0.05, 0.3]);
        let o = Vector3::new(0.4, 0.2, 0.3);
        let d = Vector3::new(0.6, -0.1, -0.5).normalize();
        let r = range_to_terrain(&front, &o, &d).unwrap();
        let hit = o + d * r;
        assert!(front.height_of(&hit).abs() < 1e-12);
        assert!(front.x_of(&hit) > 0.0);
    }

    #[test]
    fn the_fans_point_as_configured() {
        let config = SensorConfig {
            mount: [0.01, 0.0, 0.03],
            rate: 10.0,
            range_max: 2.0,
            range_noise: 0.0,
            dropout: 0.0,
            seed: 0,
            step_within: 3.0,
            fan: vec![
                Fan {
                    tilt: 0.2,
                    roll: 0.0,
                    fov: 1.0,
                    rays: 3,
                },
                Fan {
                    tilt: 0.2,
                    roll: std::f64::consts::FRAC_PI_2,
                    fov: 1.0,
                    rays: 3,
                },
            ],
        };
        // heading +x: rearward axis -x, right -y, up z
        let r1 = Matrix3::from_columns(&[-Vector3::x(), -Vector3::y(), Vector3::z()]);
        let (o, fans) = rays(&config, &Vector3::new(0.0, 0.0, 0.029), &r1);
        assert!((o - Vector3::new(0.01, 0.0, 0.059)).norm() < 1e-12);
        let centre = Vector3::new(0.2f64.cos(), 0.0, -0.2f64.sin());
        for fan in &fans {
            assert!((fan[1] - centre).norm() < 1e-12);
        }
        // across: right to left; upright: from below up
        assert!(fans[0][0].y < 0.0 && fans[0][2].y > 0.0);
        assert!((fans[0][0].z - fans[0][2].z).abs() < 1e-12);
        assert!(fans[1][0].z < fans[1][2].z && fans[1][0].y.abs() < 1e-12);
        assert!((fans[1][2].z - (0.5 - 0.2f64).sin()).abs() < 1e-12);
    }
}
