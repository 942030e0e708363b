//! The controller's constant model: the robot's kinematics, parameters and
//! the terrain estimate, kept apart from the per-cycle workspace
//! (`crate::workspace`) as Pinocchio keeps `Model` apart from `Data`. The
//! model changes only through [`crate::Controller::set_terrain`].

use crate::error::{ControlError, HEAD_PLANE_TOLERANCE, JOINT_TOLERANCE, SetupError};
use crate::messages::{Command, Measurement};
use crate::params::Params;
use crate::terrain::{Terrain, angle_error, front_plane, offset_plane};
use kinematics::frames::FrontPlane;
use kinematics::{Bundle, Config, Geometry, RobotKinematics, State};
use nalgebra::{SVector, Vector3};

/// What the controller knows that does not change from cycle to cycle.
#[derive(Clone)]
pub(crate) struct Model<R, const N: usize, const NJ: usize, const MC: usize> {
    pub robot: R,
    /// The parameters as configured, and those in use on `terrain`
    /// ([`Params::for_terrain`]).
    pub given: Params,
    pub params: Params,
    pub terrain: Terrain,
    pub front: FrontPlane<f64>,
    pub rear: FrontPlane<f64>,
}

impl<R: RobotKinematics<N, NJ, MC>, const N: usize, const NJ: usize, const MC: usize>
    Model<R, N, NJ, MC>
{
    pub fn new(robot: R, params: Params, terrain: Terrain) -> Result<Self, SetupError> {
        let front = front_plane(&terrain)?;
        Ok(Model {
            robot,
            given: params,
            params: params.for_terrain(&front),
            front,
            terrain,
            rear: FrontPlane::new([0.0; 3], [0.0; 3]),
        })
    }

    pub fn geometry(&self) -> &Geometry {
        self.robot.geometry()
    }

    /// Head pose `[x, y, theta]` in a plane's x-y axes.
    pub fn head_pose(plane: &FrontPlane<f64>, m: &Measurement<NJ>) -> [f64; 3] {
        let p = Vector3::from(m.head_position) - plane.origin;
        let e = Vector3::from(m.head_axis);
        let (x, y) = (plane.rotation.column(0), plane.rotation.column(1));
        [x.dot(&p), y.dot(&p), y.dot(&e).atan2(x.dot(&e))]
    }

    /// Velocity command `w_hd_dot + K_p (w_hd - w_h)` of (26).
    pub fn head_velocity(
        &self,
        w_h: [f64; 3],
        w_hd: [f64; 3],
        w_hd_dot: [f64; 3],
    ) -> SVector<f64, 3> {
        let k = self.params.k_p;
        SVector::from([
            w_hd_dot[0] + k[0] * (w_hd[0] - w_h[0]),
            w_hd_dot[1] + k[1] * (w_hd[1] - w_h[1]),
            w_hd_dot[2] + k[2] * angle_error(w_hd[2], w_h[2]),
        ])
    }

    /// The state of the kinematics with wheel `n_h` at `w_r` and the model's
    /// head on the front plane (`offset` `None`) or at `offset = [height,
    /// pitch, roll]` from it (the head feedback).
    pub fn state(
        &self,
        w_h: [f64; 3],
        psi: [f64; NJ],
        w_r: [f64; 3],
        offset: Option<[f64; 3]>,
    ) -> State<NJ> {
        let (p_front, theta_front) = match offset {
            None => (self.terrain.p_front, self.terrain.theta_front),
            Some(o) => offset_plane(&self.front, w_h, self.geometry().wheel_radius, o),
        };
        State {
            w_h,
            psi,
            p_front,
            theta_front,
            redundancy: self.params.redundancy(),
            w_r,
        }
    }

    /// Wheel `n_h`'s pose `w_r` on the rear plane, from the head at `w_h`
    /// through the planar chain (evaluated into `probe`): the wheel the
    /// head adaptive motion fixes.
    pub fn head_adaptive_wheel(
        &self,
        probe: &mut Bundle<N, MC>,
        w_h: [f64; 3],
        psi: [f64; NJ],
    ) -> Result<[f64; 3], ControlError> {
        let n_h = self.geometry().head_adaptive_wheels;
        let s = self.state(w_h, psi, [0.0; 3], None);
        self.robot
            .evaluate(Config::Straddle { i_fe: n_h, n_c: 2 }, &s, probe)?;
        Ok([probe.w_f[0], probe.w_f[1], probe.w_f[2]])
    }

    // Checks and limits on what goes in and out of a cycle.

    /// Refuse a measurement no robot can produce.
    pub fn check(m: &Measurement<NJ>, last_t: f64) -> Result<(), ControlError> {
        if !m.t.is_finite() {
            return Err(ControlError::NotFinite("t"));
        }
        if m.t < last_t {
            return Err(ControlError::TimeWentBack {
                t: m.t,
                previous: last_t,
            });
        }
        let gap = if last_t.is_finite() {
            m.t - last_t
        } else {
            0.0
        };
        if m.t.abs() > crate::error::MAX_TIME || gap > crate::error::MAX_TIME_GAP {
            return Err(ControlError::TimeJumped {
                t: m.t,
                previous: last_t,
            });
        }
        if !m.head_position.iter().all(|x| x.is_finite()) {
            return Err(ControlError::NotFinite("head_position"));
        }
        if !m.head_axis.iter().all(|x| x.is_finite()) {
            return Err(ControlError::NotFinite("head_axis"));
        }
        if !m.psi.iter().all(|x| x.is_finite()) {
            return Err(ControlError::NotFinite("psi"));
        }
        let norm = Vector3::from(m.head_axis).norm();
        if (norm - 1.0).abs() > 1e-6 {
            return Err(ControlError::HeadAxis(norm));
        }
        Ok(())
    }

    /// The fastest the head can move \[m/s\]: every joint at the speed limit,
    /// each turning the head about itself at its distance along the chain
    /// (`psi_dot_max sum_k (l_1 + ... + l_k)`, k over the joints).
    pub fn max_head_speed(&self) -> f64 {
        let g = self.geometry();
        let mut along = 0.0;
        let mut sum = 0.0;
        for k in 1..=g.joints() {
            along += g.link(k);
            sum += along;
        }
        g.joint_speed_limit * sum
    }

    /// Refuse a head position further from `last` (position and time of the
    /// last accepted measurement) than the robot can move it by `m.t`,
    /// with [`crate::error::HEAD_JUMP_TOLERANCE`] to spare.
    pub fn check_jump(
        &self,
        m: &Measurement<NJ>,
        last: Option<([f64; 3], f64)>,
    ) -> Result<(), ControlError> {
        let Some((p0, t0)) = last else {
            return Ok(());
        };
        let d = Vector3::from(m.head_position) - Vector3::from(p0);
        let elapsed = m.t - t0;
        let allowed = crate::error::HEAD_JUMP_TOLERANCE + self.max_head_speed() * elapsed;
        if d.norm() > allowed {
            return Err(ControlError::HeadJumped {
                distance: d.norm(),
                elapsed,
                allowed,
            });
        }
        Ok(())
    }

    /// Refuse a measurement the robot cannot produce while its head
    /// should rest on `plane` (`None`: on neither, as in the head adaptive motion).
    pub fn check_ranges(
        &self,
        m: &Measurement<NJ>,
        plane: Option<(&'static str, &FrontPlane<f64>)>,
    ) -> Result<(), ControlError> {
        let g = self.geometry();
        let lim = g.joint_limit;
        if let Some((j, &q)) = m
            .psi
            .iter()
            .enumerate()
            .find(|(_, q)| q.abs() > lim + JOINT_TOLERANCE)
        {
            return Err(ControlError::JointBeyondLimit {
                joint: j + 1,
                angle: q,
                limit: lim,
            });
        }
        let Some((plane, p)) = plane else {
            return Ok(());
        };
        let distance = (p.height_of(&Vector3::from(m.head_position)) - g.wheel_radius).abs();
        if distance > HEAD_PLANE_TOLERANCE {
            return Err(ControlError::HeadOffPlane {
                plane,
                distance,
                tolerance: HEAD_PLANE_TOLERANCE,
            });
        }
        Ok(())
    }

    /// Speed limit and joint angle limits, both by scaling the whole command
    /// uniformly: a slower motion along the same direction keeps every wheel
    /// constraint, where clipping one joint would make the wheels skid. A joint
    /// already at its limit and commanded further stops the motion (the event
    /// is flagged); the redundancy term (37) keeps the connection joints away.
    pub fn apply_limits(&self, m: &Measurement<NJ>, cmd: &mut Command<NJ>) {
        let g = self.geometry();
        let limit = g.joint_speed_limit;
        let lim = g.joint_limit;
        let dt = self.params.dt;
        let mut scale: f64 = 1.0;
        for (&rate, &q) in cmd.psi_dot.iter().zip(&m.psi) {
            if rate.abs() > limit {
                scale = scale.min(limit / rate.abs());
                cmd.status.speed_limited = true;
            }
            // room left before the limit within one cycle
            let room = if rate > 0.0 { lim - q } else { lim + q }.max(0.0);
            if rate.abs() * dt > room {
                scale = scale.min(room / (rate.abs() * dt));
                cmd.status.angle_limited = true;
            }
        }
        if scale < 1.0 {
            cmd.psi_dot.iter_mut().for_each(|x| *x *= scale);
        }
    }
}
