//! Straddling the two planes (C-E): the control law (26), (29)-(32) and
//! the propagation of the connection part (12)-(18), (36).

use crate::error::ControlError;
use crate::messages::{Command, ConnectionVariable, Phase, Status};
use crate::model::{Model, triangular_solve};
use crate::phase::{Cycle, OnFront, PhaseState, Step};
use crate::pinv::{DampedPinv, R as ROWS, condition_from_gram};
use crate::target::{
    JOINT_GUARD, Ramp, SwingClock, angle_error, floor_rate, guard_rate, head_trajectory,
};
use kinematics::{Config, RobotKinematics};
use nalgebra::{Matrix3, RowVector3, SMatrix, SVector};

/// Per-cycle task quantities of the straddle law (at most `ROWS` rows: r,
/// c_psi_1, D and the corner floor).
type Task<const C: usize> = SMatrix<f64, ROWS, C>;

/// The straddling state: the connection part and the targets of its switches.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Straddling {
    i_fe: usize,
    i_re: usize,
    front_transition: bool,
    /// The landing row: `c_psi_1` held at or below zero while the front-end
    /// wheel comes to and passes the edge (see [`LANDING_ROW_BEFORE`]).
    landing: bool,
    /// Start of target (46): head pose and time at the end of the head adaptive motion.
    w_h0: [f64; 3],
    t0: f64,
    r_ramp: Ramp<3>,
    psi_ramp: Ramp<1>,
    /// Last time a wheel joined or left the connection part (for the k_v ramp).
    lift_since: f64,
    /// The clock of (46)'s sideways swing (the support governor's).
    pub swing: SwingClock,
}

/// Is the front-end wheel `i_fe` still before the edge (`x_f < 0` in the
/// front plane's axes), held at the front plane's height by the chain but
/// carried by nothing?
/// How far past the edge, in wheel radii, the front-end wheel must be before
/// the front is taken as carried again and another wheel may be lifted: a
/// wheel on the edge's corner has only just landed, and lifting the next
/// one in the same cycle restarts the connection's targets while the
/// landing still moves the front (under encoder noise the head link dips
/// into the front plane).
const LANDED_PAST_EDGE: f64 = 0.5;

/// How far before the edge, in wheel radii, the front-end wheel takes the
/// landing row: from there until the front-end transition the first
/// connection joint `c_psi_1` (pitch joint `2 i_fe`) is driven to at most
/// zero and held. A positive `c_psi_1` tilts the link behind the front-end
/// wheel down toward the rear; once that wheel is past the edge, the part
/// of the link over the front plane (its first `w_f[0]`) is then below the
/// plane's surface by `w_f[0] tan c_psi_1`: the edge's corner goes through
/// the link. The paper's `V_2` lifts the next wheel only through the
/// redundancy, which one spare joint cannot do on a high step.
const LANDING_ROW_BEFORE: f64 = 1.5;

/// The least share of a corner-floor row's gradient outside the span of
/// the task's other rows: below it the row would make `H3-tilde` singular.
const INDEPENDENT: f64 = 0.2;

/// The corner floor's horizon \[s\] (at least one cycle): a point becomes a
/// row once this cycle's motion would take it below its floor within this
/// time, and it may then come down to the floor no faster than it would
/// reach it in this time (a velocity damper). With one cycle the row comes
/// too late where a front-end transition lowers a wheel past the edge
/// quickly: the link behind it is in the corner before the row acts.
pub(crate) const FLOOR_HORIZON: f64 = 0.15;

fn cantilevered<const N: usize, const MC: usize>(b: &kinematics::Bundle<N, MC>) -> bool {
    b.w_f[0] < 0.0
}

/// What one test of the propagation rules (12)-(18) did.
enum Propagation {
    /// No rule applies: the connection part stays as it is this cycle.
    Kept,
    /// A transition started or ended.
    Switched,
    /// The last front-end transition ended: the whole robot is on the front plane.
    OnFront,
}

impl Straddling {
    fn config(&self, n: usize) -> Config {
        if self.i_re <= n {
            Config::Straddle {
                i_fe: self.i_fe,
                n_c: self.i_re - self.i_fe + 1,
            }
        } else {
            Config::FreeTail { i_fe: self.i_fe }
        }
    }

    /// Target (46) with its heading interpolated from the value at the end
    /// of the head adaptive motion, where `w_h` became a controlled variable.
    fn head_target(&self, p: &crate::Params, t: f64) -> ([f64; 3], [f64; 3]) {
        let (mut w_hd, mut w_hd_dot) = head_trajectory(p, self.w_h0, self.t0, t, &self.swing);
        let heading = Ramp::new(
            [self.w_h0[2]],
            [self.w_h0[2] + angle_error(p.theta_hd, self.w_h0[2])],
            self.t0,
            p.interpolation_time,
        );
        let (th, th_dot) = heading.at(t, p.dt);
        (w_hd[2], w_hd_dot[2]) = (th[0], th_dot[0]);
        (w_hd, w_hd_dot)
    }
}

/// Straddling's part of a cycle.
impl<R: RobotKinematics<N, NJ, MC>, const N: usize, const NJ: usize, const MC: usize>
    Cycle<'_, R, N, NJ, MC>
{
    /// Straddling from the end of the head adaptive motion: `i_fe = 1`,
    /// `i_re = n_h`, the head at `w_h` on the front plane.
    pub fn enter_straddle(
        &mut self,
        w_h: [f64; 3],
        n_h: usize,
    ) -> Result<Straddling, ControlError> {
        let t = self.m.t;
        let mut st = Straddling {
            i_fe: 1,
            i_re: n_h,
            front_transition: false,
            landing: false,
            w_h0: w_h,
            t0: t,
            r_ramp: Ramp::new([0.0; 3], [0.0; 3], t, 0.0),
            psi_ramp: Ramp::new([0.0], [0.0], t, 0.0),
            lift_since: t,
            swing: SwingClock::toward(crate::target::swing_side(
                &self.model.params,
                &self.model.front,
                w_h,
            )),
        };
        self.restart_r_ramp(&mut st, w_h)?;
        Ok(st)
    }

    /// Evaluate this configuration into `self.ws.bundle` (at the head
    /// feedback's offset, while it runs).
    fn evaluate_straddle(&mut self, st: &Straddling, w_h: [f64; 3]) -> Result<(), ControlError> {
        let offset = self.front_offset(st.i_fe, w_h).1;
        let s = self.model.state(w_h, self.m.psi, [0.0; 3], offset);
        self.model
            .robot
            .evaluate(st.config(N), &s, &mut self.ws.bundle)?;
        Ok(())
    }

    /// Restart the interpolation of `r` from its present value (after a switch).
    fn restart_r_ramp(&mut self, st: &mut Straddling, w_h: [f64; 3]) -> Result<(), ControlError> {
        self.evaluate_straddle(st, w_h)?;
        let b = &self.ws.bundle;
        let r: [f64; 3] = b.r.into();
        let mut end = [self.model.geometry().wheel_radius, 0.0, 0.0];
        let k = b.dims.r_len;
        end[k..].copy_from_slice(&r[k..]);
        st.r_ramp = Ramp::new(r, end, self.m.t, self.model.params.interpolation_time);
        Ok(())
    }

    /// One straddling cycle: propagate the connection part, then the law.
    pub(crate) fn straddle(&mut self, mut st: Straddling) -> Result<Step<NJ>, ControlError> {
        let w_h = Model::<R, N, NJ, MC>::head_pose(&self.model.front, self.m);
        let mut switched = false;
        // Propagation of the connection part (12)-(18); at most a few switches a cycle.
        for _ in 0..4 {
            match self.propagate(&mut st, w_h)? {
                Propagation::Kept => break,
                Propagation::Switched => switched = true,
                Propagation::OnFront => {
                    let on_front = OnFront {
                        w_h0: st.w_h0,
                        t0: st.t0,
                        swing: st.swing,
                    };
                    return Ok(Step::Switch(PhaseState::OnFront(on_front)));
                }
            }
        }
        let config = st.config(N);
        if st.i_fe == 1 {
            let tilt = self.front_offset(1, w_h).0;
            self.feedback
                .update(self.model, self.ws, self.m, config, w_h, tilt)?;
        }
        let mut cmd = self.straddle_law(&st, w_h)?;
        cmd.status.switched = switched;
        Ok(Step::Command(cmd, PhaseState::Straddle(st)))
    }

    /// Evaluate the present configuration and apply the first propagation
    /// rule that holds: the rear-end transition (12)-(13), the start of a
    /// front-end transition (14)-(17) or its end (18).
    fn propagate(
        &mut self,
        st: &mut Straddling,
        w_h: [f64; 3],
    ) -> Result<Propagation, ControlError> {
        self.evaluate_straddle(st, w_h)?;
        let (p, t) = (&self.model.params, self.m.t);
        let n_c = st.i_re - st.i_fe + 1;
        let c_psi_1 = self.m.psi[2 * st.i_fe - 1];
        // While the front-end wheel is still before the edge nothing carries
        // it, and the front hangs from the connection part's rear-end wheel:
        // no more wheels are lifted until it has landed past the edge (with
        // n_c = 3 the landing clears the edge's corner; n_c = 4 would hang
        // the front six links and both lifted wheels from wheel i_re).
        let landed = LANDED_PAST_EDGE * self.model.geometry().wheel_radius;
        let hanging = self.ws.bundle.w_f[0] < landed && n_c >= 3;
        if !st.front_transition && st.i_re <= N && n_c < p.n_c_max && !hanging {
            // rear-end transition (12)-(13)
            st.i_re += 1;
            st.lift_since = t;
            self.restart_r_ramp(st, w_h)?;
            return Ok(Propagation::Switched);
        }
        if !st.front_transition && self.ws.bundle.d_e < p.eps_d && (st.i_re > N || n_c > p.n_c_min)
        {
            // front-end transition starts (14)-(15): add c_psi_1 (16)-(17)
            st.front_transition = true;
            st.psi_ramp = Ramp::new([c_psi_1], [0.0], t, p.interpolation_time);
            return Ok(Propagation::Switched);
        }
        let near_edge = -LANDING_ROW_BEFORE * self.model.geometry().wheel_radius;
        if !st.front_transition && !st.landing && self.ws.bundle.w_f[0] >= near_edge {
            // the landing row: c_psi_1 to at most zero (not a switch of r)
            // over the interpolation time, or quicker if the wheel reaches
            // the edge sooner at the head's forward speed
            st.landing = true;
            let to_edge = (-self.ws.bundle.w_f[0]).max(0.0) / p.v_p.max(1e-6);
            let duration = to_edge.clamp(p.dt, p.interpolation_time.max(p.dt));
            st.psi_ramp = Ramp::new([c_psi_1], [c_psi_1.min(0.0)], t, duration);
            return Ok(Propagation::Kept);
        }
        if st.front_transition && st.psi_ramp.done(t) && c_psi_1.abs() < p.eps_psi {
            // front-end transition ends (18)
            st.i_fe += 1;
            st.front_transition = false;
            st.landing = false;
            st.lift_since = t;
            if st.i_fe == N {
                return Ok(Propagation::OnFront);
            }
            self.restart_r_ramp(st, w_h)?;
            return Ok(Propagation::Switched);
        }
        Ok(Propagation::Kept)
    }

    /// (26), (31), (32) for the configuration in `self.ws.bundle`.
    fn straddle_law(
        &mut self,
        st: &Straddling,
        w_h: [f64; 3],
    ) -> Result<Command<NJ>, ControlError> {
        let (model, m) = (self.model, self.m);
        let b = &self.ws.bundle;
        let d = b.dims;
        let p = &model.params;
        let (w_hd, w_hd_dot) = st.head_target(p, m.t);
        let v = model.head_velocity(w_h, w_hd, w_hd_dot);
        // (26)
        let psi_f = triangular_solve(&b.a1, &b.b1, &v, d.n_f);
        let ramp = if p.lift_ramp_time > 0.0 {
            ((m.t - st.lift_since) / p.lift_ramp_time).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let l = b.eta * (p.k_v * ramp);
        // (31), again with the corner floor's row when it adds one
        let solve = |task: &StraddleTask<MC>| prioritized_solve(task, &l, p);
        let mut task = self.task(st, &v, &psi_f);
        let (mut psi_c, mut pinv, mut damping) = solve(&task)?;
        let floored = self.corner_floor(&v, &psi_f, &psi_c, &pinv, &mut task, solve);
        if floored {
            (psi_c, pinv, damping) = solve(&task)?;
        }
        // (32)
        let rear_rates = |psi_c: &SVector<f64, MC>| {
            let w_r_dot = b.je1 * v + b.je2 * psi_f + b.je3 * psi_c;
            triangular_solve(&b.a2, &b.b2, &w_r_dot, d.n_r)
        };
        let mut psi_r = rear_rates(&psi_c);
        if self.joint_guard(st, &v, &psi_f, &psi_c, &psi_r, &mut task) {
            (psi_c, pinv, damping) = solve(&task)?;
            psi_r = rear_rates(&psi_c);
        }
        let psi_dot = self.joint_rates(st, &psi_f, &psi_c, &psi_r);
        let b = &self.ws.bundle;
        let mut status = Status::new(Phase::Straddle);
        status.i_fe = st.i_fe;
        status.i_re = st.i_re;
        status.front_transition = st.front_transition;
        status.landing_row = st.landing && !st.front_transition;
        status.corner_floor = floored;
        status.w_h = w_h;
        status.w_hd = w_hd;
        status.r = ConnectionVariable {
            values: b.r.into(),
            len: d.r_len,
        };
        status.r_d = ConnectionVariable {
            values: task.r_d,
            len: d.r_len,
        };
        status.sigma_min = Some(pinv.sigma_min);
        status.damping = damping;
        status.swing_rate = st.swing.rate;
        status.cantilevered = cantilevered(b);
        status.landing_in = status.cantilevered.then(|| -b.w_f[0] / p.v_p);
        let (tilt, offset) = self.front_offset(st.i_fe, w_h);
        status.front_tilt = tilt;
        status.head_bias = offset.map_or(0.0, |o| o[0]);
        let a2je1 = b.a2 * b.je1;
        let gram: Matrix3<f64> = b.a1.transpose() * b.a1 + a2je1.transpose() * a2je1;
        status.cond_a = condition_from_gram(&gram);
        Ok(Command { psi_dot, status })
    }

    /// (29)-(30): `H1~ = H1 G1`, `H2~ = H1 G2`, `H3~ = H2`, with rows
    /// `[r; c_psi_1; D]`, and the right-hand side of (31).
    fn task(
        &self,
        st: &Straddling,
        v: &SVector<f64, 3>,
        psi_f: &SVector<f64, N>,
    ) -> StraddleTask<MC> {
        let (b, m, p) = (&self.ws.bundle, self.m, &self.model.params);
        let d = b.dims;
        let (r_d, r_d_dot) = st.r_ramp.at(m.t, p.dt);
        let mut h1 = Task::<3>::zeros();
        let mut h2 = Task::<N>::zeros();
        let mut h3 = Task::<MC>::zeros();
        let mut y = SVector::<f64, ROWS>::zeros();
        let mut rows = 0;
        let hg1 = b.h1 * b.g1;
        let hg2 = b.h1 * b.g2;
        let copy_row =
            |src: usize, dst: usize, h1: &mut Task<3>, h2: &mut Task<N>, h3: &mut Task<MC>| {
                h1.set_row(dst, &hg1.row(src));
                h2.set_row(dst, &hg2.row(src));
                h3.set_row(dst, &b.h2.row(src));
            };
        for i in 0..d.r_len {
            copy_row(i, rows, &mut h1, &mut h2, &mut h3);
            y[rows] = r_d_dot[i] + p.k_c[i] * (r_d[i] - b.r[i]);
            rows += 1;
        }
        let mut psi_row = None;
        let c_psi_1_row = |row: usize, h3: &mut Task<MC>, y: &mut SVector<f64, ROWS>| {
            // c_psi_1 is the first connection joint: H-hat's row [0 0 0 1 0 ..] (17)
            h3[(row, 0)] = 1.0;
            let (cd, cd_dot) = st.psi_ramp.at(m.t, p.dt);
            y[row] = cd_dot[0] + p.k_c[0] * (cd[0] - m.psi[2 * st.i_fe - 1]);
            Some(row)
        };
        if st.front_transition {
            psi_row = c_psi_1_row(rows, &mut h3, &mut y);
            rows += 1;
        }
        if d.r_len > 0 {
            copy_row(d.r_len, rows, &mut h1, &mut h2, &mut h3);
            y[rows] = 0.0;
            rows += 1;
        }
        // the paper's rows come first; the landing row (and the corner floor's,
        // added after) only where they leave it room
        let primary = rows;
        if st.landing && !st.front_transition {
            psi_row = c_psi_1_row(rows, &mut h3, &mut y);
            rows += 1;
        }
        StraddleTask {
            h3,
            rows,
            primary,
            rhs: y - h1 * v - h2 * psi_f,
            r_d,
            psi_row,
        }
    }

    /// Every joint's rate: the front-plane part's yaw joints from (26), the
    /// connection part's from (31), the rear-plane part's yaw joints from
    /// (32), the flat parts' pitch joints held at zero.
    fn joint_rates(
        &self,
        st: &Straddling,
        psi_f: &SVector<f64, N>,
        psi_c: &SVector<f64, MC>,
        psi_r: &SVector<f64, N>,
    ) -> [f64; NJ] {
        let (d, m, p) = (self.ws.bundle.dims, self.m, &self.model.params);
        let mut psi_dot = [0.0; NJ];
        for k in 0..d.n_f {
            psi_dot[2 * k] = psi_f[k]; // yaw joint 2k+1
        }
        for k in 1..d.n_f {
            psi_dot[2 * k - 1] = p.hold_rate(m.psi[2 * k - 1]); // pitch joint 2k
        }
        let first_c = 2 * st.i_fe; // 1-based joint number
        for c in 0..d.m_c {
            psi_dot[first_c - 1 + c] = psi_c[c];
        }
        if st.i_re <= N {
            for k in 0..d.n_r {
                let yaw = 2 * (st.i_re + k) + 1;
                psi_dot[yaw - 1] = psi_r[k];
                if k > 0 {
                    psi_dot[yaw - 2] = p.hold_rate(m.psi[yaw - 2]);
                }
            }
        }
        psi_dot
    }
}

impl<R: RobotKinematics<N, NJ, MC>, const N: usize, const NJ: usize, const MC: usize>
    Cycle<'_, R, N, NJ, MC>
{
    /// The corner floor: the connection part's centre line must pass at
    /// least `r_w` above the terrain: every point between its resting ends
    /// above the plane under it (the front plane where `x_f >= 0`, as the
    /// terrain is built), and its crossing of the edge above the higher of
    /// the two planes there (the edge's corner). The paper keeps the lifted
    /// wheels up only through `V_2` in the null space; when a wheel is
    /// lowered onto a step down (the front-end transition's `c_psi_1 -> 0`)
    /// the minimal-norm motion that holds `r` lowers the wheel behind it as
    /// well, and the link between them goes through the corner. Where this
    /// cycle's motion would take the lowest of these below its floor within
    /// [`FLOOR_HORIZON`], its height becomes a row of the task, coming down
    /// to the floor no faster than it would reach it in that time (or, for
    /// a height `c_psi_1` alone moves, the rate asked of `c_psi_1`'s row).
    ///
    /// The centre line is the polyline of the generated wheel centres `c_p`
    /// and yaw joints `c_m`. Between points `a` (the front plane's side) and
    /// `b` (the rear plane's), at `x_a >= 0 > x_b`, it crosses the edge at
    /// `s = -x_b / (x_a - x_b)` from `b`, at height `z_c = (1 - s) z_b + s z_a`;
    /// the gradient is the same combination of the points' rows of `J_d`
    /// and `J_m` (`s` held). Returns whether the row was added.
    fn corner_floor(
        &self,
        v: &SVector<f64, 3>,
        psi_f: &SVector<f64, N>,
        psi_c: &SVector<f64, MC>,
        pinv: &DampedPinv<MC>,
        task: &mut StraddleTask<MC>,
        solve: impl Fn(&StraddleTask<MC>) -> Result<Solved<MC>, ControlError>,
    ) -> bool {
        let (model, b) = (self.model, &self.ws.bundle);
        let dims = b.dims;
        if dims.n_c < 2 {
            return false;
        }
        // polyline point i: wheel i / 2 for even i, the joint behind it for odd i
        let point = |i: usize| -> nalgebra::Vector3<f64> {
            let m = if i.is_multiple_of(2) { &b.c_p } else { &b.c_m };
            nalgebra::Vector3::new(m[(i / 2, 0)], m[(i / 2, 1)], m[(i / 2, 2)])
        };
        let front = &model.front;
        let r_w = model.geometry().wheel_radius;
        let horizon = FLOOR_HORIZON.max(model.params.dt);
        // w_f's rate from the head's and the front part's (28)
        let w_f_dot = b.g1 * v + b.g2 * psi_f;
        // a point's (or the crossing's) height, its floor and gradient
        let candidate = |z: f64, floor: f64, g_wf: RowVector3<f64>, g_psi: SMatrix<f64, 1, MC>| {
            let rate = (g_wf * w_f_dot)[0] + (g_psi * psi_c)[0];
            FloorRow {
                gap: z + rate * horizon - floor,
                z,
                floor,
                g_wf,
                g_psi,
                dependent: false,
                over_lower: false,
            }
        };
        let gradient = |i: usize| {
            let k = i / 2;
            if i.is_multiple_of(2) {
                (b.jd1.row(k).into_owned(), b.jd2.row(k).into_owned())
            } else {
                (b.jm1.row(k).into_owned(), b.jm2.row(k).into_owned())
            }
        };
        let last = 2 * dims.n_c - 2;
        let mut worst: Option<FloorRow<MC>> = None;
        // over a step up the landing row keeps the link behind a landing
        // wheel off the corner itself, and gives way to nothing, but over a
        // point behind the edge where the front plane's extension lies below
        // the rear plane (a rolled edge whose step changes sign along it):
        // c_psi_1 -> 0 would lower that point onto the extension, into the
        // rear plane
        let step_down = crate::approach::is_step_down(front);
        let mut consider = |c: FloorRow<MC>| {
            // only a height this cycle would take below its floor can be the row
            if c.gap >= 0.0 {
                return;
            }
            // a height the task's rows already fix (the joint behind the
            // front-end wheel moves with c_psi_1 alone) cannot be a row of its own
            let free = pinv.exact_null_space(&c.g_psi.transpose()).norm();
            let c = FloorRow {
                dependent: free < INDEPENDENT * c.g_psi.norm(),
                ..c
            };
            if c.dependent && (task.psi_row.is_none() || !(step_down || c.over_lower)) {
                return;
            }
            if worst.as_ref().is_none_or(|w| c.gap < w.gap) {
                worst = Some(c);
            }
        };
        for i in 0..last {
            let (pa, pb) = (point(i), point(i + 1));
            let (xa, xb) = (front.x_of(&pa), front.x_of(&pb));
            if xa >= 0.0 && xb < 0.0 {
                // the crossing of the edge
                let s = -xb / (xa - xb);
                let crossing = pb + (pa - pb) * s;
                let beside = front.height_above(crossing.x, crossing.y);
                let corner = beside.max(0.0);
                let ((wa, ca), (wb, cb)) = (gradient(i), gradient(i + 1));
                let g_wf = wb * (1.0 - s) + wa * s;
                consider(FloorRow {
                    over_lower: beside < 0.0,
                    ..candidate(crossing.z, corner + r_w, g_wf, cb * (1.0 - s) + ca * s)
                });
            }
        }
        // every point between the resting ends, over the plane it is over
        let top = if dims.r_len > 0 { last - 1 } else { last };
        for i in 1..=top {
            let p = point(i);
            let beside = front.height_above(p.x, p.y);
            let behind = front.x_of(&p) < 0.0;
            let plane = if behind { 0.0 } else { beside };
            let (w, c) = gradient(i);
            consider(FloorRow {
                over_lower: behind && beside < 0.0,
                ..candidate(p.z, plane + r_w, w, c)
            });
        }
        let Some(FloorRow {
            gap: _,
            z,
            floor,
            g_wf,
            g_psi,
            dependent,
            ..
        }) = worst
        else {
            return false;
        };
        let target = floor_rate(z - floor, horizon, model.params.k_c[0]);
        // in a front-end transition a height c_psi_1 fixes is met through
        // c_psi_1's rate (the clearance is the bar, the ramp a means to it):
        // the rows stay as they are, so H3-tilde keeps its conditioning,
        // where the floor's row (a lever arm of a link's length) in c_psi_1's
        // place brings the damping on and leaves r unmet. The landing row
        // acts after the paper's rows, so its rate reaches the height only
        // through their null space; there the row takes c_psi_1's place.
        if let (Some(row), true) = (task.psi_row.filter(|&r| r < task.primary), dependent) {
            let rate = (g_wf * w_f_dot)[0] + (g_psi * psi_c)[0];
            if let Some(rhs) = c_psi_1_rhs_for_rate(task, row, &g_psi, psi_c, target - rate, &solve)
            {
                task.rhs[row] = rhs;
                return true;
            }
        }
        // a height c_psi_1 fixes but does not move takes that row's place;
        // another is added only while (31) keeps a solution (no more rows
        // than connection joints): else the floor gives way to r and D
        let row = match task.psi_row {
            Some(row) if dependent => row,
            _ if task.rows < ROWS && task.rows < dims.m_c => {
                task.rows += 1;
                task.rows - 1
            }
            _ => return false,
        };
        task.h3.set_row(row, &g_psi);
        task.rhs[row] = target - (g_wf * w_f_dot)[0];
        true
    }
}

impl<R: RobotKinematics<N, NJ, MC>, const N: usize, const NJ: usize, const MC: usize>
    Cycle<'_, R, N, NJ, MC>
{
    /// The straddle's joint guard: the joints whose rates follow from
    /// `psi_c` (the connection part's, and the rear-plane part's yaw joints
    /// of (32), which `w_r`'s motion drags along) have no term of their own
    /// that keeps them off `psi_lim`, and one at its limit and commanded
    /// further stops the whole motion for good (the uniform scaling of
    /// `Model::apply_limits`). Where this cycle's motion would take one
    /// past [`JOINT_GUARD`] `psi_lim` within [`FLOOR_HORIZON`], the one that
    /// would pass it most becomes a row after the paper's, coming to that
    /// angle no faster than it would reach it in that time, while (31)
    /// keeps a solution (no more rows than connection joints). A rear yaw
    /// joint's rate is `psi_r`'s of (32) for this `psi_c`, `T_k (J_e1 v +
    /// J_e2 psi_f) + T_k J_e3 psi_c` with `T` the triangular solve of (32).
    /// Returns whether the row was added.
    fn joint_guard(
        &self,
        st: &Straddling,
        v: &SVector<f64, 3>,
        psi_f: &SVector<f64, N>,
        psi_c: &SVector<f64, MC>,
        psi_r: &SVector<f64, N>,
        task: &mut StraddleTask<MC>,
    ) -> bool {
        let (b, m, p) = (&self.ws.bundle, self.m, &self.model.params);
        let d = b.dims;
        if task.rows >= ROWS || task.rows >= d.m_c {
            return false;
        }
        let guard = JOINT_GUARD * self.model.geometry().joint_limit;
        let horizon = FLOOR_HORIZON.max(p.dt);
        let past = |q: f64, rate: f64| (q + rate * horizon).abs() - guard;
        // the joint that would pass the guard most: (joint index, how far
        // past, its connection joint or rear-plane part's yaw joint)
        let mut worst: Option<(usize, f64, Guarded)> = None;
        let mut consider = |j: usize, rate: f64, which: Guarded| {
            let over = past(m.psi[j], rate);
            if over > 0.0 && worst.as_ref().is_none_or(|w| over > w.1) {
                worst = Some((j, over, which));
            }
        };
        let first_c = 2 * st.i_fe - 1; // 0-based index of the first connection joint
        for c in 0..d.m_c {
            consider(first_c + c, psi_c[c], Guarded::Connection(c));
        }
        if st.i_re <= N {
            for k in 0..d.n_r {
                consider(2 * (st.i_re + k), psi_r[k], Guarded::Rear(k));
            }
        }
        let Some((j, _, which)) = worst else {
            return false;
        };
        // its gradient in psi_c and the part of its rate outside psi_c
        let mut g = SMatrix::<f64, 1, MC>::zeros();
        let rest = match which {
            Guarded::Connection(c) => {
                g[c] = 1.0;
                0.0
            }
            Guarded::Rear(k) => {
                for c in 0..d.m_c {
                    let col = triangular_solve(&b.a2, &b.b2, &b.je3.column(c).into_owned(), d.n_r);
                    g[c] = col[k];
                }
                triangular_solve(&b.a2, &b.b2, &(b.je1 * v + b.je2 * psi_f), d.n_r)[k]
            }
        };
        let row = task.rows;
        task.h3.set_row(row, &g);
        task.rhs[row] = guard_rate(m.psi[j], guard, horizon, p.k_c[0]) - rest;
        task.rows += 1;
        true
    }
}

/// A joint the straddle's guard may hold: the `c`-th connection joint, or
/// the `k`-th yaw joint of the rear-plane part.
#[derive(Clone, Copy)]
enum Guarded {
    Connection(usize),
    Rear(usize),
}

/// The least rate of a floored height per unit rate of `c_psi_1` \[m/rad\]
/// for the floor to act through `c_psi_1`'s rate: a link's lever arm is
/// 0.09 m; below a centimetre the height hangs on `r` and `D`, not on it.
const RESPONSE_MIN: f64 = 0.01;

/// The right-hand side of `c_psi_1`'s row (`row`) that changes a floored
/// height's rate by `change`, the other rows' held: `psi_c` is affine in
/// the right-hand side of (31), so one probe solve gives the height's rate
/// per unit of the row's. `None` where the height barely moves with it
/// ([`RESPONSE_MIN`]).
fn c_psi_1_rhs_for_rate<const MC: usize>(
    task: &StraddleTask<MC>,
    row: usize,
    g_psi: &SMatrix<f64, 1, MC>,
    psi_c: &SVector<f64, MC>,
    change: f64,
    solve: impl Fn(&StraddleTask<MC>) -> Result<Solved<MC>, ControlError>,
) -> Option<f64> {
    let mut probe = *task;
    probe.rhs[row] += 1.0;
    let (psi_probe, _, _) = solve(&probe).ok()?;
    let response = (g_psi * (psi_probe - psi_c))[0];
    (response.abs() >= RESPONSE_MIN).then(|| task.rhs[row] + change / response)
}

/// `psi_c` of (31), the factorisation of its paper rows and the damping used.
type Solved<const MC: usize> = (SVector<f64, MC>, DampedPinv<MC>, f64);

/// A candidate row of the corner floor: its height `z` now, its `floor`,
/// by how much this cycle's motion would leave it below (`gap < 0`), and
/// its gradient in `w_f` and `psi_c`.
struct FloorRow<const MC: usize> {
    gap: f64,
    z: f64,
    floor: f64,
    g_wf: RowVector3<f64>,
    g_psi: SMatrix<f64, 1, MC>,
    /// Within the span of the task's other rows (see [`INDEPENDENT`]).
    dependent: bool,
    /// Over the rear plane where the front plane's extension lies below it.
    over_lower: bool,
}

/// The straddle law's task: `H3~` with its active rows, the right-hand side
/// `y - H1~ v - H2~ psi_f` of (31), and the interpolated `r_d`.
#[derive(Clone, Copy)]
struct StraddleTask<const MC: usize> {
    h3: Task<MC>,
    rows: usize,
    /// Rows `0..primary` are the paper's (31): `r`, `c_psi_1` in a
    /// front-end transition, `D`; the rest (the landing row, the corner
    /// floor) act in their null space.
    primary: usize,
    rhs: SVector<f64, ROWS>,
    r_d: [f64; 3],
    /// The row of `c_psi_1` (landing row or front-end transition), if any.
    psi_row: Option<usize>,
}

/// (31) in two priorities: the paper's rows `0..task.primary` by the damped
/// pseudo-inverse, the rows after them where that leaves room (Nakamura's
/// task priority: `psi_c = H_1^+ y_1 + (H_2 N_1)^+ (y_2 - H_2 H_1^+ y_1)`,
/// `N_1 = I - H_1^+ H_1`), and `l` in what both leave free. A row the
/// project adds (to keep a wheel's link off the corner, say) then never
/// takes from `r` or `D`: near a singular configuration one damping shared
/// by every row let `r` drift. `N_1` is the exact projector even while the
/// paper's rows are damped ([`DampedPinv::exact_null_space`]): the damped
/// `I - H_1^+ H_1` passes part of what is projected along their weakest
/// direction. Returns `psi_c`, the paper's rows'
/// factorisation and the larger damping of the two.
fn prioritized_solve<const MC: usize>(
    task: &StraddleTask<MC>,
    l: &SVector<f64, MC>,
    p: &crate::Params,
) -> Result<Solved<MC>, ControlError> {
    let factor = |h: Task<MC>, rows: usize| {
        DampedPinv::<MC>::new(h, rows, p.dls_threshold, p.dls_max_damping)
            .map_err(|_| ControlError::Numerical("H3-tilde"))
    };
    let mut first = task.h3;
    let mut y1 = task.rhs;
    for i in task.primary..ROWS {
        first.set_row(i, &SMatrix::<f64, 1, MC>::zeros());
        y1[i] = 0.0;
    }
    let pinv1 = factor(first, task.primary)?;
    let psi_1 = pinv1.solve(&y1);
    let l_1 = pinv1.exact_null_space(l);
    let extra = task.rows - task.primary;
    if extra == 0 {
        let damping = pinv1.damping;
        return Ok((psi_1 + l_1, pinv1, damping));
    }
    // the further rows within N_1, and what they still ask of it
    let mut second = Task::<MC>::zeros();
    let mut y2 = SVector::<f64, ROWS>::zeros();
    for k in 0..extra {
        let row = task.h3.row(task.primary + k).transpose();
        second.set_row(k, &pinv1.exact_null_space(&row).transpose());
        y2[k] = task.rhs[task.primary + k] - row.dot(&psi_1);
    }
    let pinv2 = factor(second, extra)?;
    let mut moved_l = SVector::<f64, ROWS>::zeros();
    for k in 0..extra {
        moved_l[k] = second.row(k).transpose().dot(&l_1);
    }
    let psi_c = psi_1 + pinv2.solve(&y2) + l_1 - pinv2.solve(&moved_l);
    let damping = pinv1.damping.max(pinv2.damping);
    Ok((psi_c, pinv1, damping))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn task(rows: &[[f64; 3]], rhs: &[f64], primary: usize) -> StraddleTask<3> {
        let mut h3 = Task::<3>::zeros();
        let mut y = SVector::<f64, ROWS>::zeros();
        for (i, (r, v)) in rows.iter().zip(rhs).enumerate() {
            h3.set_row(i, &SMatrix::<f64, 1, 3>::from_row_slice(r));
            y[i] = *v;
        }
        StraddleTask {
            h3,
            rows: rows.len(),
            primary,
            rhs: y,
            r_d: [0.0; 3],
            psi_row: None,
        }
    }

    /// A height with gradient `g = [0.5, 0.09, 0]` under the rows `x = 1`
    /// (r), `y = c` (c_psi_1) and `z = 0` (D): with x held, its rate moves
    /// by 0.09 per unit of c, so raising it by 0.018 asks c for 0.2 more,
    /// and the solve with that right-hand side gives the height that rate.
    #[test]
    fn the_floor_through_c_psi_1_asks_its_row_for_the_rate_that_meets_it() {
        let p = crate::Params::condition1();
        let l = SVector::<f64, 3>::new(0.0, 0.0, 0.3);
        let solve = |t: &StraddleTask<3>| prioritized_solve(t, &l, &p);
        let rows = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let t = task(&rows, &[1.0, -0.4, 0.0], 3);
        let (psi, _, _) = solve(&t).unwrap();
        let g = SMatrix::<f64, 1, 3>::new(0.5, 0.09, 0.0);
        let rhs = c_psi_1_rhs_for_rate(&t, 1, &g, &psi, 0.018, solve).unwrap();
        assert!((rhs - (-0.2)).abs() < 1e-12, "{rhs}");
        let mut met = t;
        met.rhs[1] = rhs;
        let (psi_met, _, _) = solve(&met).unwrap();
        let rate = |q: &SVector<f64, 3>| (g * q)[0];
        assert!((rate(&psi_met) - rate(&psi) - 0.018).abs() < 1e-12);
        assert!((psi_met[0] - 1.0).abs() < 1e-12 && psi_met[2].abs() < 1e-12);
    }

    /// A height that hangs on r alone (its gradient along x) is not met
    /// through c_psi_1: it would ask c_psi_1 for rates without bound.
    #[test]
    fn a_height_c_psi_1_barely_moves_is_not_floored_through_it() {
        let p = crate::Params::condition1();
        let l = SVector::<f64, 3>::zeros();
        let solve = |t: &StraddleTask<3>| prioritized_solve(t, &l, &p);
        let rows = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let t = task(&rows, &[1.0, -0.4, 0.0], 3);
        let (psi, _, _) = solve(&t).unwrap();
        let g = SMatrix::<f64, 1, 3>::new(0.09, RESPONSE_MIN / 2.0, 0.0);
        assert_eq!(c_psi_1_rhs_for_rate(&t, 1, &g, &psi, 0.018, solve), None);
    }

    /// A further row that contradicts the paper's leaves them met exactly
    /// and is met as far as their null space allows: with `x + y = 1`
    /// first and `x = 3` after it, `x + y = 1` holds and `x - y` is free, so
    /// `x = 3, y = -2`; `z` only from the lifting term.
    #[test]
    fn the_papers_rows_hold_whatever_the_further_rows_ask() {
        let p = crate::Params::condition1();
        let t = task(&[[1.0, 1.0, 0.0], [1.0, 0.0, 0.0]], &[1.0, 3.0], 1);
        let l = SVector::<f64, 3>::new(0.0, 0.0, 0.5);
        let (psi, pinv, damping) = prioritized_solve(&t, &l, &p).unwrap();
        assert!(
            (psi - SVector::<f64, 3>::new(3.0, -2.0, 0.5)).norm() < 1e-12,
            "{psi}"
        );
        assert_eq!(damping, 0.0);
        assert!((pinv.sigma_min - 2f64.sqrt()).abs() < 1e-12);
    }

    /// Near a singular configuration, where the paper's rows are solved
    /// damped, the further rows and the lifting term still take nothing
    /// from them: the paper's rows get the rates their damped solve alone
    /// gives. (Through the damped `I - H^+ H` a further row asking 5 moved
    /// them by a share of it along their weakest direction.)
    #[test]
    fn the_papers_rows_keep_their_damped_rates_whatever_the_further_rows_ask() {
        let p = crate::Params::condition1();
        let rows = [[1.0, 0.0, 0.0], [1.0, 0.02, 0.0], [0.3, 1.0, 1.0]];
        let t = task(&rows, &[0.1, -0.1, 5.0], 2);
        let l = SVector::<f64, 3>::new(0.5, 3.0, -2.0);
        let (psi, pinv, damping) = prioritized_solve(&t, &l, &p).unwrap();
        assert!(damping > 0.0 && pinv.sigma_min < p.dls_threshold);
        let alone = task(&rows[..2], &[0.1, -0.1], 2);
        let (psi_alone, _, _) = prioritized_solve(&alone, &SVector::zeros(), &p).unwrap();
        for row in &rows[..2] {
            let h = SVector::<f64, 3>::from_row_slice(row);
            assert!(
                (h.dot(&psi) - h.dot(&psi_alone)).abs() < 1e-9,
                "{} vs {}",
                h.dot(&psi),
                h.dot(&psi_alone)
            );
        }
    }

    /// Where the further row lies in the span of the paper's rows, it can
    /// take nothing from them: `x = 1` first and `2 x = 5` after leaves
    /// `x = 1`, and the lifting term moves only the free joints.
    #[test]
    fn a_further_row_in_the_span_of_the_papers_changes_nothing() {
        let p = crate::Params::condition1();
        let t = task(&[[1.0, 0.0, 0.0], [2.0, 0.0, 0.0]], &[1.0, 5.0], 1);
        let l = SVector::<f64, 3>::new(7.0, 0.25, -0.5);
        let (psi, _, _) = prioritized_solve(&t, &l, &p).unwrap();
        assert!((psi[0] - 1.0).abs() < 1e-9, "{psi}");
        assert!(
            (psi[1] - 0.25).abs() < 1e-9 && (psi[2] + 0.5).abs() < 1e-9,
            "{psi}"
        );
    }
}
