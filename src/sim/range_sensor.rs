//! The range sensor on the head, simulated: the rays of its fans
//! ([`crate::sensor`]) read against the true terrain with noise, dropouts
//! and no-return readings, as a scanning laser range finder gives them.
//!
//! The terrain the rays meet is the physics plant's solid: the step a block
//! below the front plane and beyond its edge (`x_f >= 0`, `z_f <= 0`), the
//! rear ground below `z = 0` up to the vertical plane through the edge.

use super::faults::Noise;
pub use crate::sensor::{Fan, SensorConfig, rays};
use kinematics::frames::FrontPlane;
use nalgebra::{Matrix3, Vector3};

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

/// The noiseless scan of `sc`'s sensor from the robot's initial pose on the
/// true terrain, as JSON: the head's position and frame (`R_1`, row-major)
/// and one list of ranges per fan, `range_max` for no return. What
/// `describe --scan` prints, for another plant to compare its sensor with.
pub fn initial_scan(sc: &super::scenario::Scenario) -> anyhow::Result<serde_json::Value> {
    let Some(config) = sc.setup.sensor.clone() else {
        anyhow::bail!(
            "{}: the scenario has no [sensor] to scan with",
            sc.setup.file
        );
    };
    let plant = super::plant::Plant::from_scenario(sc);
    let exact = SensorConfig {
        range_noise: 0.0,
        dropout: 0.0,
        ..config
    };
    let scan = RangeSensor::new(exact).read(&plant.front, &plant.head, &plant.r1);
    let frame: Vec<f64> = (0..9).map(|k| plant.r1[(k / 3, k % 3)]).collect();
    Ok(serde_json::json!({
        "head_position": [plant.head.x, plant.head.y, plant.head.z],
        "head_frame": frame,
        "scan": scan,
    }))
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
