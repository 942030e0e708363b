//! The controller of the paper (§3.2-§5), generic over generated robot
//! kinematics ([`RobotKinematics`]).
//!
//! Construct a [`Controller`] once; each control cycle call
//! [`Controller::step`] with the measurement and get the joint rates and a
//! [`Status`]. After construction nothing allocates; bad input is a
//! [`ControlError`], never a panic or a non-finite command. A controller is
//! `Send` (when its robot type is): build it on one thread, run it on the
//! loop's. A new terrain estimate is given with [`Controller::set_terrain`].
//!
//! ```
//! use controller::{Controller, Measurement, Params, Phase, Terrain};
//! use generated::Paper; // the paper's robot: N = 9 wheels, NJ = 17 joints, MC = 7
//!
//! // Table 1, condition 1: a step 9.7 cm high whose top is rolled by -0.107 rad.
//! let terrain = Terrain { p_front: [0.595, 0.146, 0.097], theta_front: [-0.107, 0.0, 0.0] };
//! let mut ctl = Controller::<_, 9, 17, 7>::new(Paper::new(), Params::condition1(), terrain)?;
//!
//! // Each cycle: the head pose (position and rearward axis e_1 of link 1, world
//! // frame), the joint angles and the time. Here: straight on the rear plane,
//! // head 1.5 cm from the edge, heading +x (the wheel axles are r_w = 29 mm above the ground).
//! let measurement = Measurement {
//!     t: 0.0,
//!     head_position: [0.58, 0.146, 0.029],
//!     head_axis: [-1.0, 0.0, 0.0],
//!     psi: [0.0; 17],
//! };
//! let command = ctl.step(&measurement)?;
//! assert_eq!(command.status.phase, Phase::HeadAdaptive); // close to the edge: the head lifts
//! assert!(command.psi_dot.iter().all(|rate| rate.is_finite()));
//! // A straight body is singular for the head task (J_h loses rank): the
//! // pseudo-inverse damps it, and the status says so.
//! assert!(command.status.degraded() && command.status.sigma_min < Params::condition1().dls_threshold);
//!
//! // Bad data is refused with a reason, and the controller goes on.
//! let bad = Measurement { t: 0.2, psi: [f64::NAN; 17], ..measurement };
//! assert_eq!(ctl.step(&bad).unwrap_err().to_string(), "measurement `psi` is not finite");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Phases (MODEL.md §5): approach on the rear plane (flat-plane law), head
//! adaptive motion, straddling with propagation of the connection part
//! ((26), (31), (32), transitions (12)-(18)), no wheel left on the rear plane
//! ((36)), and the flat-plane law on the front plane.

pub mod error;
mod head_adaptive;
mod head_feedback;
pub mod messages;
pub mod params;
pub mod pinv;
mod straddle;
pub mod target;

pub use error::*;
use kinematics::frames::FrontPlane;
use kinematics::{Bundle, Config, Geometry, HeadBundle, RobotKinematics, State};
pub use messages::*;
use nalgebra::{SMatrix, SVector, Vector3};
pub use params::Params;
use pinv::condition_from_gram;
use target::{Ramp, angle_error, head_trajectory};

#[derive(Clone, Copy, Debug)]
struct Straddling {
    i_fe: usize,
    i_re: usize,
    front_transition: bool,
    /// Start of target (46): head pose and time at the end of the head adaptive motion.
    w_h0: [f64; 3],
    t0: f64,
    r_ramp: Ramp<3>,
    psi_ramp: Ramp<1>,
    /// Last time a wheel joined or left the connection part (for the k_v ramp).
    lift_since: f64,
}

#[derive(Clone, Copy, Debug)]
enum PhaseState {
    Approach {
        w_h0: [f64; 3],
        t0: f64,
        started: bool,
    },
    HeadAdaptive {
        w_r: [f64; 3],
        ramp: Ramp<3>,
        started: bool,
        /// Since when `r_h` has been within the end tolerance (NaN: not now).
        close_since: f64,
    },
    Straddle(Straddling),
    OnFront {
        w_h0: [f64; 3],
        t0: f64,
    },
}

/// The controller for robot `R` (`N` wheels, `NJ` joints, `m_c <= MC`).
#[derive(Clone)]
pub struct Controller<R, const N: usize, const NJ: usize, const MC: usize> {
    robot: R,
    geometry: Geometry,
    params: Params,
    terrain: Terrain,
    front: FrontPlane<f64>,
    rear: FrontPlane<f64>,
    phase: PhaseState,
    bundle: Bundle<N, MC>,
    /// Scratch evaluations (finite differences of the head feedback).
    probe: Bundle<N, MC>,
    head: HeadBundle<N, NJ>,
    /// The chain's error at the head while `i_fe = 1` (see `Params::head_feedback`).
    head_bias: head_feedback::HeadBias,
    /// Joint-angle observer: estimate and last command (see `Params::joint_filter`).
    psi_estimate: Option<[f64; NJ]>,
    /// Measurements the estimate is made of, and the first one's time (NaN before it).
    psi_samples: u32,
    first_t: f64,
    last_rates: [f64; NJ],
    /// Time of the last measurement acted on (`-inf` before the first).
    last_t: f64,
}

impl<R: RobotKinematics<N, NJ, MC>, const N: usize, const NJ: usize, const MC: usize>
    Controller<R, N, NJ, MC>
{
    /// A controller starting in the approach phase on the rear plane.
    pub fn new(robot: R, params: Params, terrain: Terrain) -> Result<Self, SetupError> {
        let geometry = robot.geometry().clone();
        if !kinematics::interface::sizes_match::<N, NJ, MC>(&geometry) {
            return Err(SetupError::Sizes {
                wheels: geometry.wheels,
                max_connection_wheels: geometry.max_connection_wheels,
                n: N,
                nj: NJ,
                mc: MC,
            });
        }
        let front = Self::front_plane(&terrain)?;
        params.check()?;
        Ok(Controller {
            robot,
            geometry,
            params,
            terrain,
            front,
            rear: FrontPlane::new([0.0; 3], [0.0; 3]),
            phase: PhaseState::Approach {
                w_h0: [0.0; 3],
                t0: 0.0,
                started: false,
            },
            bundle: Bundle::zeros(),
            probe: Bundle::zeros(),
            head: HeadBundle::default(),
            head_bias: Default::default(),
            psi_estimate: None,
            psi_samples: 0,
            first_t: f64::NAN,
            last_rates: [0.0; NJ],
            last_t: f64::NEG_INFINITY,
        })
    }

    /// The front plane of `terrain`, if it is one the robot can cross.
    fn front_plane(terrain: &Terrain) -> Result<FrontPlane<f64>, SetupError> {
        if !terrain.p_front.iter().all(|x| x.is_finite()) {
            return Err(SetupError::TerrainNotFinite("p_front"));
        }
        if !terrain.theta_front.iter().all(|x| x.is_finite()) {
            return Err(SetupError::TerrainNotFinite("theta_front"));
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

    /// A new terrain estimate (front plane origin and attitude (1)), used from
    /// the next cycle on. A terrain the controller would refuse at
    /// construction is refused here too, and the old estimate is kept.
    pub fn set_terrain(&mut self, terrain: Terrain) -> Result<(), SetupError> {
        self.front = Self::front_plane(&terrain)?;
        self.terrain = terrain;
        Ok(())
    }

    /// The terrain estimate in use.
    pub fn terrain(&self) -> &Terrain {
        &self.terrain
    }

    pub fn params(&self) -> &Params {
        &self.params
    }

    pub fn geometry(&self) -> &Geometry {
        &self.geometry
    }

    pub fn phase(&self) -> Phase {
        match self.phase {
            PhaseState::Approach { .. } => Phase::Approach,
            PhaseState::HeadAdaptive { .. } => Phase::HeadAdaptive,
            PhaseState::Straddle(_) => Phase::Straddle,
            PhaseState::OnFront { .. } => Phase::OnFront,
        }
    }

    /// Head pose `[x, y, theta]` in a plane's x-y axes.
    fn head_pose(plane: &FrontPlane<f64>, m: &Measurement<NJ>) -> [f64; 3] {
        let p = Vector3::from(m.head_position) - plane.origin;
        let e = Vector3::from(m.head_axis);
        let (x, y) = (plane.rotation.column(0), plane.rotation.column(1));
        [x.dot(&p), y.dot(&p), y.dot(&e).atan2(x.dot(&e))]
    }

    fn state(&self, w_h: [f64; 3], psi: [f64; NJ], w_r: [f64; 3]) -> State<NJ> {
        State {
            w_r,
            ..self.state_at(w_h, psi, self.head_offset())
        }
    }

    /// The state with the model's head at `offset` from the front plane (`None`: on it).
    fn state_at(&self, w_h: [f64; 3], psi: [f64; NJ], offset: Option<[f64; 3]>) -> State<NJ> {
        let (p_front, theta_front) = self.model_front(w_h, offset);
        State {
            w_h,
            psi,
            p_front,
            theta_front,
            redundancy: self.params.redundancy,
            w_r: [0.0; 3],
        }
    }

    fn blank_status(&self, phase: Phase) -> Status {
        Status {
            phase,
            i_fe: 0,
            i_re: 0,
            front_transition: false,
            switched: false,
            w_h: [0.0; 3],
            w_hd: [0.0; 3],
            r: [0.0; 3],
            r_d: [0.0; 3],
            r_len: 0,
            r_h: [0.0; 3],
            r_hd: [0.0; 3],
            sigma_min: f64::MAX,
            damping: 0.0,
            cond_a: 0.0,
            speed_limited: false,
            angle_limited: false,
            warming_up: false,
            head_bias: 0.0,
        }
    }

    /// Refuse measurements a robot in this phase cannot produce.
    fn check_ranges(&self, m: &Measurement<NJ>) -> Result<(), ControlError> {
        let lim = self.geometry.joint_limit;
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
        let (plane, p) = match self.phase {
            PhaseState::Approach { .. } => ("rear", &self.rear),
            PhaseState::Straddle(_) | PhaseState::OnFront { .. } => ("front", &self.front),
            PhaseState::HeadAdaptive { .. } => return Ok(()),
        };
        let distance =
            (p.height_of(&Vector3::from(m.head_position)) - self.geometry.wheel_radius).abs();
        if distance > HEAD_PLANE_TOLERANCE {
            return Err(ControlError::HeadOffPlane {
                plane,
                distance,
                tolerance: HEAD_PLANE_TOLERANCE,
            });
        }
        Ok(())
    }

    fn check(&self, m: &Measurement<NJ>) -> Result<(), ControlError> {
        if !m.t.is_finite() {
            return Err(ControlError::NotFinite("t"));
        }
        if m.t < self.last_t {
            return Err(ControlError::TimeWentBack {
                t: m.t,
                previous: self.last_t,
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

    /// One control cycle: the joint rates to hold until the next one.
    ///
    /// A refused measurement (`Err`) gives no command; the controller then
    /// takes it that the joints stopped (the joint-angle observer predicts
    /// no motion after the last command's cycle until the next command) and
    /// is otherwise left as it was.
    pub fn step(&mut self, m: &Measurement<NJ>) -> Result<Command<NJ>, ControlError> {
        if m.t.is_finite() && m.t >= self.last_t {
            self.predict_joints(m.t);
        }
        let result = self.try_step(m);
        if result.is_err() {
            self.last_rates = [0.0; NJ];
        }
        result
    }

    /// Carry the joint estimate forward to `t`: the last command ran for one
    /// cycle at most, then the joints stopped.
    fn predict_joints(&mut self, t: f64) {
        let moved = (t - self.last_t).clamp(0.0, self.params.dt);
        if let Some(estimate) = self.psi_estimate.as_mut() {
            for (q, rate) in estimate.iter_mut().zip(&self.last_rates) {
                *q += moved * rate;
            }
        }
        if t - self.last_t >= self.params.dt {
            self.last_rates = [0.0; NJ];
        }
        self.last_t = t;
    }

    fn try_step(&mut self, m: &Measurement<NJ>) -> Result<Command<NJ>, ControlError> {
        self.check(m)?;
        self.check_ranges(m)?;
        let m = &self.filtered(m);
        if self.warming_up(m.t) {
            // the joints are held while the observer averages its first measurements
            self.last_rates = [0.0; NJ];
            let mut status = self.blank_status(self.phase());
            status.warming_up = true;
            return Ok(Command {
                psi_dot: [0.0; NJ],
                status,
            });
        }
        let mut cmd = match self.phase {
            PhaseState::Approach { .. } => self.approach(m)?,
            PhaseState::HeadAdaptive { .. } => self.head_adaptive(m)?,
            PhaseState::Straddle(_) => self.straddle(m)?,
            PhaseState::OnFront { .. } => self.on_front(m)?,
        };
        self.apply_limits(m, &mut cmd);
        if !cmd.psi_dot.iter().all(|x| x.is_finite()) {
            return Err(ControlError::Numerical("joint rate command"));
        }
        self.last_rates = cmd.psi_dot;
        Ok(cmd)
    }

    /// The measurement with its joint angles through the observer
    /// `psi^ = psi^_prev + dt psi_dot_prev + alpha (psi - psi^_prev - dt psi_dot_prev)`
    /// (the prediction `psi^_prev + dt psi_dot_prev` made by `predict_joints`):
    /// the joints move as commanded, so the prediction is exact but for the
    /// encoders' noise, which the gain `alpha` (`joint_filter`; 1 = off) attenuates.
    fn filtered(&mut self, m: &Measurement<NJ>) -> Measurement<NJ> {
        let alpha = self.params.joint_filter;
        let mut out = *m;
        if self.first_t.is_nan() {
            self.first_t = m.t;
        }
        if let Some(predicted) = self.psi_estimate.filter(|_| alpha < 1.0) {
            // while warming up (joints held) the estimate is the mean of the
            // measurements so far; after it, the gain is alpha
            let gain = if self.warming_up(m.t) {
                (1.0 / (f64::from(self.psi_samples) + 1.0)).max(alpha)
            } else {
                alpha
            };
            for ((q, &p), &measured) in out.psi.iter_mut().zip(&predicted).zip(&m.psi) {
                *q = p + gain * (measured - p);
            }
        }
        self.psi_samples = self.psi_samples.saturating_add(1);
        self.psi_estimate = Some(out.psi);
        out
    }

    /// The first `observer_warm_up` seconds after the first measurement.
    fn warming_up(&self, t: f64) -> bool {
        t - self.first_t < self.params.observer_warm_up
    }

    /// Speed limit and joint angle limits, both by scaling the whole command
    /// uniformly: a slower motion along the same direction keeps every wheel
    /// constraint, where clipping one joint would make the wheels skid. A joint
    /// already at its limit and commanded further stops the motion (the event
    /// is flagged); the redundancy term (37) keeps the connection joints away.
    fn apply_limits(&self, m: &Measurement<NJ>, cmd: &mut Command<NJ>) {
        let limit = self.geometry.joint_speed_limit;
        let lim = self.geometry.joint_limit;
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

    /// Velocity command `w_hd_dot + K_p (w_hd - w_h)` of (26).
    fn head_velocity(&self, w_h: [f64; 3], w_hd: [f64; 3], w_hd_dot: [f64; 3]) -> SVector<f64, 3> {
        let k = self.params.k_p;
        SVector::from([
            w_hd_dot[0] + k[0] * (w_hd[0] - w_h[0]),
            w_hd_dot[1] + k[1] * (w_hd[1] - w_h[1]),
            w_hd_dot[2] + k[2] * angle_error(w_hd[2], w_h[2]),
        ])
    }

    /// `B^-1 A v` for the first `rows` rows of lower-triangular `B` ((26), (32)).
    fn triangular_solve(
        a: &SMatrix<f64, N, 3>,
        b: &SMatrix<f64, N, N>,
        v: &SVector<f64, 3>,
        rows: usize,
    ) -> SVector<f64, N> {
        let y = a * v;
        Self::forward_substitute(b, &y, rows)
    }

    fn forward_substitute(
        b: &SMatrix<f64, N, N>,
        y: &SVector<f64, N>,
        rows: usize,
    ) -> SVector<f64, N> {
        let mut x = SVector::<f64, N>::zeros();
        for i in 0..rows {
            let mut s = y[i];
            for j in 0..i {
                s -= b[(i, j)] * x[j];
            }
            x[i] = s / b[(i, i)];
        }
        x
    }

    /// Flat-plane law (26) with every wheel on `plane`; pitch joints held at 0.
    fn flat_law(
        &mut self,
        plane: FrontPlane<f64>,
        m: &Measurement<NJ>,
        w_hd: [f64; 3],
        w_hd_dot: [f64; 3],
        phase: Phase,
    ) -> Result<Command<NJ>, ControlError> {
        let w_h = Self::head_pose(&plane, m);
        let s = self.state(w_h, m.psi, [0.0; 3]);
        self.robot.evaluate(Config::Flat, &s, &mut self.bundle)?;
        let v = self.head_velocity(w_h, w_hd, w_hd_dot);
        let psi_f = Self::triangular_solve(&self.bundle.a1, &self.bundle.b1, &v, N);
        let mut psi_dot = [0.0; NJ];
        for k in 0..N {
            psi_dot[2 * k] = psi_f[k];
        }
        for k in 1..N {
            psi_dot[2 * k - 1] = self.params.hold_rate(m.psi[2 * k - 1]);
        }
        let mut status = self.blank_status(phase);
        status.w_h = w_h;
        status.w_hd = w_hd;
        status.i_fe = N;
        status.i_re = N + 1;
        status.cond_a = condition_from_gram(&(self.bundle.a1.transpose() * self.bundle.a1));
        Ok(Command { psi_dot, status })
    }

    fn approach(&mut self, m: &Measurement<NJ>) -> Result<Command<NJ>, ControlError> {
        let w_h = Self::head_pose(&self.rear, m);
        if let PhaseState::Approach { started: false, .. } = self.phase {
            self.phase = PhaseState::Approach {
                w_h0: w_h,
                t0: m.t,
                started: true,
            };
        }
        let head = Vector3::from(m.head_position);
        if self.front.edge_distance(&head) <= self.params.ham_start_distance {
            // Wheel n_h rests from now on: its pose from the head through the planar chain.
            let n_h = self.geometry.head_adaptive_wheels;
            let s = self.state(w_h, m.psi, [0.0; 3]);
            let mut b = Bundle::<N, MC>::zeros();
            self.robot
                .evaluate(Config::Straddle { i_fe: n_h, n_c: 2 }, &s, &mut b)?;
            let w_r = [b.w_f[0], b.w_f[1], b.w_f[2]];
            self.head_bias = Default::default();
            self.phase = PhaseState::HeadAdaptive {
                w_r,
                ramp: Ramp::new([0.0; 3], [0.0; 3], m.t, 0.0),
                started: false,
                close_since: f64::NAN,
            };
            let mut cmd = self.head_adaptive(m)?;
            cmd.status.switched = true;
            return Ok(cmd);
        }
        let PhaseState::Approach { w_h0, t0, .. } = self.phase else {
            unreachable!()
        };
        // the wave (46) continued along the initial heading: forward f, left (-f_y, f_x)
        let p = &self.params;
        let (fx, fy) = (-w_h0[2].cos(), -w_h0[2].sin());
        let tau = m.t - t0;
        let w = 2.0 * std::f64::consts::PI / p.period;
        let phase = p.approach_phase;
        let lat = p.amplitude * ((phase + w * tau).sin() - phase.sin());
        let lat_dot = p.amplitude * w * (phase + w * tau).cos();
        let fwd = p.v_p * tau;
        let w_hd = [
            w_h0[0] + fx * fwd - fy * lat,
            w_h0[1] + fy * fwd + fx * lat,
            w_h0[2],
        ];
        let w_hd_dot = [fx * p.v_p - fy * lat_dot, fy * p.v_p + fx * lat_dot, 0.0];
        self.flat_law(self.rear, m, w_hd, w_hd_dot, Phase::Approach)
    }

    fn on_front(&mut self, m: &Measurement<NJ>) -> Result<Command<NJ>, ControlError> {
        let PhaseState::OnFront { w_h0, t0 } = self.phase else {
            unreachable!()
        };
        let (w_hd, w_hd_dot) = head_trajectory(&self.params, w_h0, t0, m.t);
        self.flat_law(self.front, m, w_hd, w_hd_dot, Phase::OnFront)
    }
}
