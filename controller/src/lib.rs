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
//! assert!(command.status.degraded);
//! assert!(command.status.sigma_min.is_some_and(|s| s < Params::condition1().dls_threshold));
//!
//! // Bad data is refused with a reason, and the controller goes on.
//! let bad = Measurement { t: 0.2, psi: [f64::NAN; 17], ..measurement };
//! assert_eq!(ctl.step(&bad).unwrap_err().to_string(), "measurement `psi` is not finite");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Phases (docs/model.md §5): approach on the rear plane (flat-plane law), head
//! adaptive motion, straddling with propagation of the connection part
//! ((26), (31), (32), transitions (12)-(18)), no wheel left on the rear plane
//! ((36)), and the flat-plane law on the front plane.
//!
//! Inside, a controller is three parts, as Pinocchio keeps its `Model`
//! apart from its `Data`: the constant model (robot, parameters, terrain
//! estimate: `model`), the per-cycle workspace sized once (`workspace`),
//! and the phase state (`phases`), each phase handler taking its own state and
//! returning the command and the next phase. The rules this project adds to
//! the paper are one module each under [`rules`], switched by
//! [`Params::rules`] and reported in [`Status::rules`]; the solves they and
//! the phases share are under [`solve`]. The joint observer (`observer`)
//! and the head feedback (`head_feedback`) are their own types.
//! docs/architecture.md draws the module graph.
//!
//! With the `serde` feature, [`Status`], [`Phase`] and [`Terrain`] serialise
//! and [`Params`] deserialises (as a scenario file's `[controller]` table).

#![warn(missing_docs)]
// No function over 100 lines of code (CI lints with -D warnings).
#![warn(clippy::too_many_lines)]

pub mod approach;
pub mod error;
mod head_feedback;
pub mod messages;
mod model;
mod observer;
pub mod params;
mod phases;
pub mod record;
pub mod rules;
pub mod solve;
mod support;
pub mod target;
pub mod terrain;
mod workspace;

pub use error::*;
use head_feedback::HeadFeedback;
use kinematics::{Geometry, RobotKinematics};
pub use messages::*;
use model::Model;
use observer::JointObserver;
pub use params::{Params, Rules, StepDown};
use phases::{Approach, Cycle, PhaseState, Step};
use rules::support_governor::MarginTrend;
pub use terrain::{MAX_FRONT_TILT_DEG, Terrain};
use workspace::Workspace;

/// The controller for robot `R` (`N` wheels, `NJ` joints, `m_c <= MC`).
#[derive(Clone)]
pub struct Controller<R, const N: usize, const NJ: usize, const MC: usize> {
    model: Model<R, N, NJ, MC>,
    workspace: Workspace<N, NJ, MC>,
    phase: PhaseState,
    observer: JointObserver<NJ>,
    feedback: HeadFeedback,
    /// The support margin's trend, for the governor's look ahead.
    trend: MarginTrend,
    /// The head position and time of the last measurement acted on: the
    /// reference of the outlier check ([`Model::check_jump`]).
    last_head: Option<([f64; 3], f64)>,
    /// The limit watchdog ([`rules::limit_watchdog`]).
    watchdog: rules::limit_watchdog::Watchdog,
    /// The departure watchdog ([`rules::departure_watchdog`]).
    departure: rules::limit_watchdog::Watchdog,
    /// Moving on after a watchdog's halt ([`rules::resume`]).
    resume: rules::resume::Resume,
}

impl<R: RobotKinematics<N, NJ, MC>, const N: usize, const NJ: usize, const MC: usize>
    Controller<R, N, NJ, MC>
{
    /// A controller starting in the approach phase on the rear plane.
    pub fn new(robot: R, params: Params, terrain: Terrain) -> Result<Self, SetupError> {
        let geometry = robot.geometry();
        if !kinematics::interface::sizes_match::<N, NJ, MC>(geometry) {
            return Err(SetupError::Sizes {
                wheels: geometry.wheels,
                max_connection_wheels: geometry.max_connection_wheels,
                n: N,
                nj: NJ,
                mc: MC,
            });
        }
        let model = Model::new(robot, params, terrain)?;
        params.check(model.geometry())?;
        Ok(Controller {
            model,
            workspace: Workspace::new(),
            phase: PhaseState::Approach(Approach::new()),
            observer: JointObserver::new(),
            feedback: HeadFeedback::default(),
            trend: MarginTrend::default(),
            last_head: None,
            watchdog: Default::default(),
            departure: Default::default(),
            resume: Default::default(),
        })
    }

    /// A new terrain estimate (front plane origin and attitude (1)), used from
    /// the next cycle on. A terrain the controller would refuse at
    /// construction is refused here too, and the old estimate is kept.
    pub fn set_terrain(&mut self, terrain: Terrain) -> Result<(), SetupError> {
        self.model.front = terrain::front_plane(&terrain)?;
        self.model.params = self.model.given.for_terrain(&self.model.front);
        self.model.terrain = terrain;
        Ok(())
    }

    /// The terrain estimate in use.
    pub fn terrain(&self) -> &Terrain {
        &self.model.terrain
    }

    /// The parameters in use on the present terrain ([`Params::for_terrain`]).
    pub fn params(&self) -> &Params {
        &self.model.params
    }

    /// The robot's geometry, as its generated kinematics were made for.
    pub fn geometry(&self) -> &Geometry {
        self.model.geometry()
    }

    /// The phase the next cycle starts in.
    pub fn phase(&self) -> Phase {
        self.phase.phase()
    }

    /// One control cycle: the joint rates to hold until the next one.
    ///
    /// A measurement the robot cannot have produced (not finite, time going
    /// back, a joint beyond its limit, the head off its plane or further
    /// from its last accepted position than the joints can move it) is
    /// refused (`Err`) before anything changes: the controller is left
    /// exactly as it was. A cycle that fails later (a numerical failure)
    /// gives no command either; the controller then takes it that the joints
    /// stopped (the joint-angle observer predicts no motion after the last
    /// command's cycle until the next command).
    pub fn step(&mut self, m: &Measurement<NJ>) -> Result<Command<NJ>, ControlError> {
        self.check_measurement(m)?;
        self.observer.predict(m.t, self.model.params.dt);
        let result = self.try_step(m);
        match result {
            Ok(_) => self.last_head = Some((m.head_position, m.t)),
            Err(_) => self.observer.commanded([0.0; NJ]),
        }
        result
    }

    /// Refuse a measurement the robot cannot have produced; changes nothing.
    fn check_measurement(&self, m: &Measurement<NJ>) -> Result<(), ControlError> {
        Model::<R, N, NJ, MC>::check(m, self.observer.last_t())?;
        let plane = self.phase.resting_plane(&self.model);
        self.model.check_ranges(m, plane)?;
        self.model.check_jump(m, self.last_head)
    }

    fn try_step(&mut self, m: &Measurement<NJ>) -> Result<Command<NJ>, ControlError> {
        let p = self.model.params;
        let m = &self.observer.filter(m, p.joint_filter, p.observer_warm_up);
        let (mut cmd, predicted) = if self.observer.warming_up(m.t, p.observer_warm_up) {
            // the joints are held while the observer averages its first measurements
            let mut status = Status::new(self.phase());
            status.warming_up = true;
            let cmd = Command {
                psi_dot: [0.0; NJ],
                status,
            };
            (cmd, None)
        } else {
            let (mut cmd, predicted) = self.run_phases(m)?;
            self.model.apply_limits(m, &mut cmd);
            if !cmd.psi_dot.iter().all(|x| x.is_finite()) {
                return Err(ControlError::Numerical("joint rate command"));
            }
            (cmd, predicted)
        };
        cmd.status.degraded = cmd.status.is_degraded();
        // the support the phase predicted (the head adaptive motion, from
        // wheel n_h), or that of the wheels the status rests
        let inward = match predicted {
            Some(s) => {
                (cmd.status.support_margin, cmd.status.least_load) = (Some(s.margin), s.least_load);
                s.inward
            }
            None => {
                let inward;
                (cmd.status.support_margin, cmd.status.least_load, inward) =
                    self.model.support(&mut self.workspace, m, &cmd.status);
                inward
            }
        };
        if !cmd.status.warming_up {
            let sideways = inward.map(|n| {
                let y = self.model.front.rotation.column(1);
                n.x * y.x + n.y * y.y
            });
            cmd.status.governed_margin = self.trend.governed(
                &p,
                cmd.status.support_margin,
                cmd.status.landing_in,
                cmd.status.switched,
            );
            let margin = cmd
                .status
                .governed_margin
                .filter(|_| p.rules.support_governor);
            cmd.status.rules.support_governor |= self.phase.govern(&p, margin, sideways);
        }
        if !cmd.status.warming_up {
            self.watch(&p, m, &mut cmd);
        }
        self.observer.commanded(cmd.psi_dot);
        Ok(cmd)
    }

    /// The watchdogs: the limits binding without a break, the head off its
    /// target. Once one has stopped the robot, every command is zero, until
    /// the robot resumes ([`rules::resume`]).
    fn watch(&mut self, p: &Params, m: &Measurement<NJ>, cmd: &mut Command<NJ>) {
        let t = m.t;
        cmd.status.resumed = self.resume.resumed_at();
        use rules::departure_watchdog::{DEPARTURE_PATIENCE, departed};
        use rules::limit_watchdog::LIMIT_PATIENCE;
        let s = &cmd.status;
        let bound = s.angle_limited || s.speed_limited;
        let off = s.phase != Phase::HeadAdaptive && departed(s.w_h, s.w_hd);
        let limits =
            p.rules.limit_watchdog && self.watchdog.watch(t, bound, LIMIT_PATIENCE).is_some();
        let departure = p.rules.departure_watchdog
            && self.departure.watch(t, off, DEPARTURE_PATIENCE).is_some();
        // the watchdog that stopped the robot first says why
        let by_limits = match (limits, departure) {
            (false, false) => return,
            (true, true) => self.watchdog.halted_at() <= self.departure.halted_at(),
            (limits, _) => limits,
        };
        let stopped_by = if by_limits {
            &self.watchdog
        } else {
            &self.departure
        };
        // the command given is zero: no limit bound it
        cmd.psi_dot = [0.0; NJ];
        (cmd.status.speed_limited, cmd.status.angle_limited) = (false, false);
        cmd.status.halted = stopped_by.halted_at();
        cmd.status.rules.limit_watchdog = by_limits;
        cmd.status.rules.departure_watchdog = !by_limits;
        // resume: the target through the head, the watchdogs afresh; the
        // law moves on from the next cycle
        let s = &cmd.status;
        let offset = [s.w_h[0] - s.w_hd[0], s.w_h[1] - s.w_hd[1]];
        // (not after the limits stopped it while the law's command is
        // still bound by them: it would be stopped again the moment it
        // moved; a departure's command is bound by the far target, which
        // the resume moves)
        if p.rules.resume
            && s.phase != Phase::HeadAdaptive
            && !(by_limits && bound)
            && self
                .resume
                .due(t, m.head_position, s.support_margin, p.margin_go)
            && self.phase.rebase(offset)
        {
            self.watchdog.restart();
            self.departure.restart();
            cmd.status.rules.resume = true;
            cmd.status.resumed = self.resume.resumed_at();
        }
    }

    /// The phases' part of the cycle: the present phase's handler, and the
    /// next one's in the same cycle when it switches (a crossing has four
    /// phases, so at most three switches a cycle). The phase state changes
    /// only when the cycle gives a command.
    fn run_phases(
        &mut self,
        m: &Measurement<NJ>,
    ) -> Result<(Command<NJ>, Option<phases::Support>), ControlError> {
        let mut cx = Cycle {
            model: &self.model,
            ws: &mut self.workspace,
            feedback: &mut self.feedback,
            m,
        };
        let mut phase = self.phase;
        let mut switched = false;
        for _ in Phase::ALL {
            match cx.step(phase)? {
                Step::Command(mut cmd, next, predicted) => {
                    cmd.status.switched |= switched;
                    self.phase = next;
                    return Ok((cmd, predicted));
                }
                Step::Switch(next) => {
                    phase = next;
                    switched = true;
                }
            }
        }
        Err(ControlError::Numerical("phase machine"))
    }
}
