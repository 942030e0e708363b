//! The phase machine (docs/model.md §5): each phase's state, and what one cycle
//! of a phase hands the controller. A phase handler takes its own state and
//! the cycle, and returns either the command and the phase of the next
//! cycle, or the phase that takes over in this cycle.

use crate::approach::ApproachPath;
use crate::error::ControlError;
use crate::front_tilt::front_tilt;
use crate::head_adaptive::{HEAD_FLOOR, HeadAdaptive};
use crate::head_feedback::HeadFeedback;
use crate::messages::{Command, Measurement, Phase, Status};
use crate::model::{Model, Workspace, triangular_solve};
use crate::params::Params;
use crate::straddle::Straddling;
use crate::target::{SwingClock, floor_rate, head_trajectory};
use kinematics::frames::FrontPlane;
use kinematics::{Config, RobotKinematics};

/// One cycle: the constant model, the scratch and the measurement.
pub(crate) struct Cycle<'a, R, const N: usize, const NJ: usize, const MC: usize> {
    pub model: &'a Model<R, N, NJ, MC>,
    pub ws: &'a mut Workspace<N, NJ, MC>,
    pub feedback: &'a mut HeadFeedback,
    pub m: &'a Measurement<NJ>,
}

/// What one phase handler decided.
// A command is returned by value on the stack: boxing it would allocate each cycle.
#[allow(clippy::large_enum_variant)]
pub(crate) enum Step<const NJ: usize> {
    /// The command of this cycle, and the phase of the next one.
    Command(Command<NJ>, PhaseState),
    /// This phase ended: the next one runs in this cycle (a switch).
    Switch(PhaseState),
}

/// The phase and what it remembers from cycle to cycle.
#[derive(Clone, Copy, Debug)]
pub(crate) enum PhaseState {
    Approach(Approach),
    HeadAdaptive(HeadAdaptive),
    Straddle(Straddling),
    OnFront(OnFront),
}

impl PhaseState {
    pub fn phase(&self) -> Phase {
        match self {
            PhaseState::Approach(_) => Phase::Approach,
            PhaseState::HeadAdaptive(_) => Phase::HeadAdaptive,
            PhaseState::Straddle(_) => Phase::Straddle,
            PhaseState::OnFront(_) => Phase::OnFront,
        }
    }

    /// The support governor's step at the end of a cycle: the swing clock of
    /// target (46), where the phase has one, advances at the rate for this
    /// cycle's predicted support margin.
    pub fn govern(&mut self, p: &Params, margin: Option<f64>, sideways: Option<f64>) {
        match self {
            PhaseState::Straddle(s) => s.swing.advance_toward(p, margin, sideways),
            PhaseState::OnFront(f) => f.swing.advance_toward(p, margin, sideways),
            PhaseState::Approach(_) | PhaseState::HeadAdaptive(_) => {}
        }
    }

    /// The plane the head rests on in this phase, with its name (none in
    /// the head adaptive motion, while the head lifts).
    pub fn resting_plane<'a, R, const N: usize, const NJ: usize, const MC: usize>(
        &self,
        model: &'a Model<R, N, NJ, MC>,
    ) -> Option<(&'static str, &'a FrontPlane<f64>)> {
        match self {
            PhaseState::Approach(_) => Some(("rear", &model.rear)),
            PhaseState::Straddle(_) | PhaseState::OnFront(_) => Some(("front", &model.front)),
            PhaseState::HeadAdaptive(_) => None,
        }
    }
}

/// Approach on the rear plane: the flat-plane law, the head on the path
/// to the edge ([`ApproachPath`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Approach {
    /// The path, the time of its first cycle and the front plane it leads
    /// to (`None` before the first cycle).
    path: Option<(ApproachPath, f64, FrontPlane<f64>)>,
}

impl Approach {
    pub fn new() -> Self {
        Approach { path: None }
    }
}

impl<R: RobotKinematics<N, NJ, MC>, const N: usize, const NJ: usize, const MC: usize>
    Cycle<'_, R, N, NJ, MC>
{
    /// This phase's part of one cycle.
    pub fn step(&mut self, phase: PhaseState) -> Result<Step<NJ>, ControlError> {
        match phase {
            PhaseState::Approach(a) => self.approach(a),
            PhaseState::HeadAdaptive(h) => self.head_adaptive(h),
            PhaseState::Straddle(s) => self.straddle(s),
            PhaseState::OnFront(f) => self.on_front(f),
        }
    }

    /// One cycle of the approach: the flat-plane law toward the edge, until
    /// the head is close enough to it for the head adaptive motion.
    fn approach(&mut self, st: Approach) -> Result<Step<NJ>, ControlError> {
        let (model, m) = (self.model, self.m);
        let w_h = Model::<R, N, NJ, MC>::head_pose(&model.rear, m);
        let head = nalgebra::Vector3::from(m.head_position);
        let start = crate::approach::ham_start(
            model.params.ham_start_distance,
            &model.front,
            model.geometry(),
        );
        if model.front.edge_distance(&head) <= start {
            // Wheel n_h rests from now on.
            let w_r = self.head_adaptive_wheel(w_h)?;
            return Ok(Step::Switch(PhaseState::HeadAdaptive(HeadAdaptive::new(
                w_r,
            ))));
        }
        // a new terrain estimate whose edge moved plans the path again from here
        let (path, t0, planned) = st
            .path
            .filter(|(_, _, planned)| !edge_moved(planned, &model.front, &head))
            .unwrap_or_else(|| {
                let path = ApproachPath::new(w_h, &model.front, start, model.geometry());
                (path, m.t, model.front)
            });
        let v_p = model.params.v_p;
        let point = path.at(v_p * (m.t - t0));
        let w_hd_dot = point.per_metre.map(|r| r * v_p);
        let mut cmd = self.flat_law(model.rear, point.pose, w_hd_dot, Phase::Approach)?;
        if crate::approach::is_step_down(&model.front) {
            self.overhang_floor(w_h, w_hd_dot, &mut cmd)?;
        }
        let next = Approach {
            path: Some((path, t0, planned)),
        };
        Ok(Step::Command(cmd, PhaseState::Approach(next)))
    }
}

/// How far the edge of a new terrain estimate may lie from the one the
/// approach's path was planned to (across it, at the head \[m\], and in
/// direction \[rad\]) before the path is planned again.
const REPLAN_DISTANCE: f64 = 0.005;
const REPLAN_ANGLE: f64 = 0.5 * std::f64::consts::PI / 180.0;

/// Whether `now`'s edge moved from `planned`'s, seen from the head at `head`.
fn edge_moved(
    planned: &FrontPlane<f64>,
    now: &FrontPlane<f64>,
    head: &nalgebra::Vector3<f64>,
) -> bool {
    let (a, b) = (planned.toward_front(), now.toward_front());
    let turn = (a[0] * b[1] - a[1] * b[0]).atan2(a[0] * b[0] + a[1] * b[1]);
    (planned.edge_distance(head) - now.edge_distance(head)).abs() > REPLAN_DISTANCE
        || turn.abs() > REPLAN_ANGLE
}

impl<R: RobotKinematics<N, NJ, MC>, const N: usize, const NJ: usize, const MC: usize>
    Cycle<'_, R, N, NJ, MC>
{
    /// The front tilt for the head at `w_h` with wheel `i_fe` the
    /// front-end wheel (0 unless it is wheel 1 and `Params::front_tilt` is
    /// on), and the model's offset from the front plane it makes with the
    /// head feedback's (`HeadFeedback::offset`).
    pub(crate) fn front_offset(&self, i_fe: usize, w_h: [f64; 3]) -> (f64, Option<[f64; 3]>) {
        let p = &self.model.params;
        let tilt = if i_fe == 1 && p.front_tilt {
            front_tilt(self.model.geometry(), &self.model.front, w_h, self.m.psi[0])
        } else {
            0.0
        };
        (tilt, self.feedback.offset(i_fe, p.head_feedback, tilt))
    }

    /// Wheel `n_h`'s pose `w_r` on the rear plane, from the head at `w_h`
    /// through the planar chain: the wheel the head adaptive motion fixes.
    fn head_adaptive_wheel(&mut self, w_h: [f64; 3]) -> Result<[f64; 3], ControlError> {
        let (model, m) = (self.model, self.m);
        let n_h = model.geometry().head_adaptive_wheels;
        let s = model.state(w_h, m.psi, [0.0; 3], None);
        let b = &mut self.ws.probe;
        model
            .robot
            .evaluate(Config::Straddle { i_fe: n_h, n_c: 2 }, &s, b)?;
        Ok([b.w_f[0], b.w_f[1], b.w_f[2]])
    }

    /// The floor of the overhang: before a step down the approach carries
    /// the head past the edge at the rear plane's height until wheel
    /// `n_h - 1` reaches it, and a lower plane that rises away from the edge
    /// comes up to meet the front links. Where this cycle's command would
    /// take wheel 1, or the head, over the front plane (`x_f >= 0`) below
    /// [`HEAD_FLOOR`] above resting on it, a pitch joint lifts it instead of
    /// being held at zero: joint 4 (at wheel 2) wheel 1 and the links ahead
    /// of it, then joint 2 (at wheel 1) the head.
    ///
    /// Wheel 1's height over the front plane is `d_1` of `r_h`, with its
    /// generated gradient (the first row of `J_h`, wheel `n_h` fixed). The
    /// head's changes at `n_f . d p`: the generated `j_z` gives `d z / d psi`,
    /// and the horizontal part of `d p` the joints make is of the order of
    /// the pitch angles, so their rate is taken as `n_f,z j_z psi_dot`. The
    /// head's own advance along the path (`v` of the flat-plane law, which
    /// carries the front part with it) adds `n_f,x v_x + n_f,y v_y` to both:
    /// over a lower plane that rises away from the edge the floor would
    /// otherwise lag behind it by `v_p` times the rise over `k_c`.
    fn overhang_floor(
        &mut self,
        w_h: [f64; 3],
        w_hd_dot: [f64; 3],
        cmd: &mut Command<NJ>,
    ) -> Result<(), ControlError> {
        let (model, m) = (self.model, self.m);
        let head = nalgebra::Vector3::from(m.head_position);
        if model.front.x_of(&head) < 0.0 {
            return Ok(());
        }
        let p = &model.params;
        let floor = model.geometry().wheel_radius + HEAD_FLOOR;
        let n_h = model.geometry().head_adaptive_wheels;
        let w_r = self.head_adaptive_wheel(w_h)?;
        let s = model.state([0.0; 3], m.psi, w_r, None);
        model.robot.evaluate_head(&s, &mut self.ws.head);
        let hb = &self.ws.head;
        let n_f = model.front.normal();
        let n_z = n_f.z;
        let v = model.head_velocity(w_h, cmd.status.w_hd, w_hd_dot);
        let advance = n_f.x * v[0] + n_f.y * v[1];
        // Wheel 1 is l_1 + l_2 behind the head: on the run-in the front part
        // is straight, so along the head link's axis is near enough to tell
        // the plane under it.
        let g = model.geometry();
        let wheel_1_at =
            head + nalgebra::Vector3::from(m.head_axis) * (g.link_lengths[0] + g.link_lengths[1]);
        let wheel_1_over = model.front.x_of(&wheel_1_at) >= 0.0;
        let mut floored = false;
        // a height now, its gradient over joints 1 .. 2 n_h, the pitch joint that lifts it
        let mut lift =
            |h: f64, grad: &dyn Fn(usize) -> f64, joint: usize, psi_dot: &mut [f64; NJ]| {
                let rate: f64 = advance + (0..2 * n_h).map(|k| grad(k) * psi_dot[k]).sum::<f64>();
                let gain = grad(joint);
                if h + rate * p.dt >= floor || gain.abs() < 1e-9 {
                    return;
                }
                let wanted = floor_rate(h - floor, p.dt, p.k_c[0]);
                psi_dot[joint] = (wanted - (rate - gain * psi_dot[joint])) / gain;
                floored = true;
            };
        if wheel_1_over {
            lift(hb.r_h[0], &|k| hb.j_h[(0, k)], 3, &mut cmd.psi_dot);
        }
        let head_h = model.front.height_of(&head);
        lift(head_h, &|k| n_z * hb.j_z[k], 1, &mut cmd.psi_dot);
        cmd.status.head_floor = floored;
        Ok(())
    }
}

/// The whole robot on the front plane: the flat-plane law, the head on (46).
#[derive(Clone, Copy, Debug)]
pub(crate) struct OnFront {
    /// Start of target (46): head pose and time at the end of the head adaptive motion.
    pub w_h0: [f64; 3],
    pub t0: f64,
    /// The clock of (46)'s sideways swing, carried on from straddling.
    pub swing: SwingClock,
}

impl<R: RobotKinematics<N, NJ, MC>, const N: usize, const NJ: usize, const MC: usize>
    Cycle<'_, R, N, NJ, MC>
{
    /// One cycle on the front plane: the flat-plane law, the head on (46).
    fn on_front(&mut self, st: OnFront) -> Result<Step<NJ>, ControlError> {
        let p = &self.model.params;
        let (w_hd, w_hd_dot) = head_trajectory(p, st.w_h0, st.t0, self.m.t, &st.swing);
        let mut cmd = self.flat_law(self.model.front, w_hd, w_hd_dot, Phase::OnFront)?;
        cmd.status.swing_rate = st.swing.rate;
        Ok(Step::Command(cmd, PhaseState::OnFront(st)))
    }

    /// Flat-plane law (26) with every wheel on `plane`; pitch joints held at 0.
    fn flat_law(
        &mut self,
        plane: FrontPlane<f64>,
        w_hd: [f64; 3],
        w_hd_dot: [f64; 3],
        phase: Phase,
    ) -> Result<Command<NJ>, ControlError> {
        let (model, m) = (self.model, self.m);
        let w_h = Model::<R, N, NJ, MC>::head_pose(&plane, m);
        let s = model.state(w_h, m.psi, [0.0; 3], None);
        let b = &mut self.ws.bundle;
        model.robot.evaluate(Config::Flat, &s, b)?;
        let v = model.head_velocity(w_h, w_hd, w_hd_dot);
        let psi_f = triangular_solve(&b.a1, &b.b1, &v, N);
        let mut psi_dot = [0.0; NJ];
        for k in 0..N {
            psi_dot[2 * k] = psi_f[k];
        }
        for k in 1..N {
            psi_dot[2 * k - 1] = model.params.hold_rate(m.psi[2 * k - 1]);
        }
        let mut status = Status::new(phase);
        status.w_h = w_h;
        status.w_hd = w_hd;
        status.i_fe = N;
        status.i_re = N + 1;
        status.cond_a = crate::pinv::condition_from_gram(&(b.a1.transpose() * b.a1));
        Ok(Command { psi_dot, status })
    }
}
