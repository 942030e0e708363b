//! The terrain as the controller takes it, and the plane geometry every
//! part of it shares: the front plane a terrain gives and whether the
//! controller can cross it, the step-down test, headings and angle
//! differences, and the model's plane moved by an offset of the head.
//! The bottom of the crate: it imports nothing of the controller but its
//! error type.

use crate::error::SetupError;
use kinematics::frames::FrontPlane;
use kinematics::range::{Range, WORLD};
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// Largest tilt of the front plane the controller accepts \[deg\].
pub const MAX_FRONT_TILT_DEG: f64 = 45.0;

/// The terrain: front plane origin and `[roll, pitch, yaw]` (1).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(deny_unknown_fields)
)]
pub struct Terrain {
    /// `p_front`: the front plane's origin, a point of the edge, in the
    /// world frame \[m\].
    #[cfg_attr(feature = "serde", serde(deserialize_with = "kinematics::file::exact"))]
    pub p_front: [f64; 3],
    /// `theta_front`: the front plane's roll, pitch and yaw \[rad\] (its
    /// `x` axis is the edge's normal toward the front plane).
    #[cfg_attr(feature = "serde", serde(deserialize_with = "kinematics::file::exact"))]
    pub theta_front: [f64; 3],
}

impl Terrain {
    /// Refuse a terrain the controller cannot work with: not finite, beyond
    /// the world's scale, or a front plane tilted more than [`MAX_FRONT_TILT_DEG`].
    pub fn check(&self) -> Result<(), SetupError> {
        front_plane(self).map(|_| ())
    }
}

/// The front plane of `terrain`, if it is one the robot can cross.
pub(crate) fn front_plane(terrain: &Terrain) -> Result<FrontPlane<f64>, SetupError> {
    if !terrain.p_front.iter().all(|x| x.is_finite()) {
        return Err(SetupError::TerrainNotFinite("p_front"));
    }
    if !terrain.theta_front.iter().all(|x| x.is_finite()) {
        return Err(SetupError::TerrainNotFinite("theta_front"));
    }
    let world = Range::closed(-WORLD, WORLD, "m");
    let turn = Range::closed(-TAU, TAU, "rad");
    for (key, values, range) in [
        ("p_front", &terrain.p_front, world),
        ("theta_front", &terrain.theta_front, turn),
    ] {
        range
            .check_each(values)
            .map_err(|reason| SetupError::TerrainOutOfRange { key, reason })?;
    }
    let front = FrontPlane::new(terrain.p_front, terrain.theta_front);
    let tilt_deg = front.normal().z.clamp(-1.0, 1.0).acos().to_degrees();
    if tilt_deg > MAX_FRONT_TILT_DEG {
        return Err(SetupError::TooSteep {
            tilt_deg,
            max_deg: MAX_FRONT_TILT_DEG,
        });
    }
    Ok(front)
}

/// Whether the terrain is a step down: the front plane's origin, a point of
/// the edge, lies below the rear plane. The one rule the controller tells
/// steps down by (the head adaptive motion's start, the step-down values of
/// [`crate::Params::for_terrain`], the corner floor's priority).
pub fn is_step_down(front: &FrontPlane<f64>) -> bool {
    front.origin.z < 0.0
}

/// The heading `theta` of a robot moving along `f` (the head's `x` axis points
/// backward: the robot moves along `-[cos theta, sin theta]`).
pub fn heading_of(f: [f64; 2]) -> f64 {
    (-f[1]).atan2(-f[0])
}

/// `a - b` for angles, in `(-pi, pi]`.
pub fn angle_error(a: f64, b: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let d = (a - b).rem_euclid(two_pi);
    if d > std::f64::consts::PI {
        d - two_pi
    } else {
        d
    }
}

/// The front plane moved so that a head at `w_h = [x, y, theta]` on it,
/// `r_w` above it, sits `offset = [height, pitch, roll]` from `front`:
/// raised along `n_f` by the height, turned about the head by the pitch (of
/// its axis to the plane) and the roll (about its axis). Returns
/// `(p_front, theta_front)` of the moved plane.
pub(crate) fn offset_plane(
    front: &FrontPlane<f64>,
    w_h: [f64; 3],
    wheel_radius: f64,
    offset: [f64; 3],
) -> ([f64; 3], [f64; 3]) {
    let head = front.point(w_h[0], w_h[1], wheel_radius);
    let axis = front.rotation * Vector3::new(w_h[2].cos(), w_h[2].sin(), 0.0);
    let n = front.normal();
    // turning about axis x n by phi tilts `axis` to `sin(phi)` along n
    let lateral = Unit::new_normalize(axis.cross(&n));
    let along = Unit::new_normalize(axis);
    // roll first: it leaves the axis where it is
    let turn = Rotation3::from_axis_angle(&lateral, offset[1])
        * Rotation3::from_axis_angle(&along, offset[2]);
    let rotation: Matrix3<f64> = turn.matrix() * front.rotation;
    let origin = head + turn * (front.origin - head) + n * offset[0];
    let (roll, pitch, yaw) = Rotation3::from_matrix_unchecked(rotation).euler_angles();
    (origin.into(), [roll, pitch, yaw])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The moved plane puts the model's head where the offset says, measured
    /// on the original plane: its height less `r_w`, and its axis' angle to it.
    #[test]
    fn offset_plane_places_the_head_at_the_offset() {
        let front = FrontPlane::new([0.595, 0.146, 0.097], [-0.107, 0.03, 0.2]);
        let (r_w, w_h) = (0.029, [-0.03, 0.02, 2.9]);
        let offset = [0.004, -0.03, 0.01];
        let (p, theta) = offset_plane(&front, w_h, r_w, offset);
        let moved = FrontPlane::new(p, theta);
        // the model's head on the moved plane
        let head = moved.point(w_h[0], w_h[1], r_w);
        let axis = moved.rotation * Vector3::new(w_h[2].cos(), w_h[2].sin(), 0.0);
        let height = front.height_of(&head) - r_w;
        let pitch = front.normal().dot(&axis).asin();
        assert!((height - offset[0]).abs() < 1e-12, "{height}");
        assert!((pitch - offset[1]).abs() < 1e-12, "{pitch}");
        // the head's in-plane position is the same point, shifted along n_f only
        let on_plane = front.point(w_h[0], w_h[1], r_w) + front.normal() * offset[0];
        assert!((head - on_plane).norm() < 1e-12);
        // no offset: the plane itself
        let (p0, theta0) = offset_plane(&front, w_h, r_w, [0.0; 3]);
        let same = FrontPlane::new(p0, theta0);
        assert!((same.rotation - front.rotation).norm() < 1e-12);
        assert!((same.origin - front.origin).norm() < 1e-12);
    }
}
