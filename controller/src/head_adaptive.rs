//! The head adaptive motion (A-B, §3.2): joints `1 .. 2 n_h` drive `r_h`
//! to `[r_w, 0, 0]` with wheel `n_h` fixed on the rear plane.

use crate::error::ControlError;
use crate::messages::{Command, Phase, Status};
use crate::model::Model;
use crate::phase::{Cycle, PhaseState, Step};
use crate::pinv::{DampedPinv, R as ROWS};
use crate::target::{JOINT_GUARD, Ramp, floor_rate, guard_rate};
use kinematics::RobotKinematics;
use nalgebra::{SMatrix, SVector};

/// How far above resting on the rear plane the head is kept in the head
/// adaptive motion \[m\] (the head floor row of `head_adaptive_command`):
/// a millimetre, the head pose's noise.
pub(crate) const HEAD_FLOOR: f64 = 0.001;

/// The share of the joint speed limit the support's null-space term of the
/// head adaptive motion may take from any joint.
const SUPPORT_RATE_SHARE: f64 = 0.25;

/// The head adaptive motion's state.
#[derive(Clone, Copy, Debug)]
pub(crate) struct HeadAdaptive {
    /// Wheel `n_h` on the rear plane, fixed through the motion.
    w_r: [f64; 3],
    /// The interpolated target of `r_h`, from its value at the first cycle
    /// (`None` before it).
    ramp: Option<Ramp<3>>,
    /// Since when `r_h` has been within the end tolerance (NaN: not now).
    close_since: f64,
}

impl HeadAdaptive {
    pub fn new(w_r: [f64; 3]) -> Self {
        HeadAdaptive {
            w_r,
            ramp: None,
            close_since: f64::NAN,
        }
    }
}

impl<R: RobotKinematics<N, NJ, MC>, const N: usize, const NJ: usize, const MC: usize>
    Cycle<'_, R, N, NJ, MC>
{
    /// One cycle of the head adaptive motion: drive `r_h` along its
    /// target; once it has settled at `[r_w, 0, 0]`, straddling takes over.
    pub(crate) fn head_adaptive(&mut self, mut st: HeadAdaptive) -> Result<Step<NJ>, ControlError> {
        let (model, m) = (self.model, self.m);
        let p = &model.params;
        let g = model.geometry();
        // V of the head adaptive motion: the lifting term (38) only (g1 = 0); the
        // joint-limit term would straighten the undulating front part and swing the head.
        // r_h against the front plane turned about the head by the front
        // tilt, which keeps wheel 1 above the rear plane (crate::front_tilt)
        let w_h = Model::<R, N, NJ, MC>::head_pose(&model.front, m);
        let (tilt, offset) = self.front_offset(1, w_h);
        let mut s = model.state(w_h, m.psi, st.w_r, offset);
        s.redundancy.g1 = 0.0;
        model.robot.evaluate_head(&s, &mut self.ws.head);
        let r_h: [f64; 3] = self.ws.head.r_h.into();
        let r_final = [g.wheel_radius, 0.0, 0.0];
        let started = st.ramp.is_some();
        let ramp = *st.ramp.get_or_insert_with(|| {
            // d_1 moves at ham_speed, over at least the interpolation time
            let time = (r_h[0] - g.wheel_radius).abs() / p.ham_speed;
            Ramp::new(r_h, r_final, m.t, p.interpolation_time.max(time))
        });
        let close = (r_h[0] - r_final[0]).abs() <= p.ham_tolerance[0]
            && r_h[1].abs() <= p.ham_tolerance[1]
            && r_h[2].abs() <= p.ham_tolerance[1];
        // The motion ends once r_h has stayed within the tolerance for
        // `ham_settle_time` after the interpolation (a single noisy sample
        // inside it is not enough).
        if !(started && ramp.done(m.t) && close) {
            st.close_since = f64::NAN;
        } else if st.close_since.is_nan() {
            st.close_since = m.t;
        }
        if !st.close_since.is_nan() && m.t - st.close_since >= p.ham_settle_time {
            let straddle = self.enter_straddle(w_h, g.head_adaptive_wheels)?;
            return Ok(Step::Switch(PhaseState::Straddle(straddle)));
        }
        let mut cmd = self.head_adaptive_command(&ramp, r_h, st.w_r)?;
        cmd.status.front_tilt = tilt;
        Ok(Step::Command(cmd, PhaseState::HeadAdaptive(st)))
    }

    /// `psi_dot = J_h^+ (r_hd_dot + K_c (r_hd - r_h)) + (I - J_h^+ J_h) k_v eta^T`
    /// on joints `1 .. 2 n_h`, `self.ws.head` holding this cycle's evaluation.
    fn head_adaptive_command(
        &mut self,
        ramp: &Ramp<3>,
        r_h: [f64; 3],
        st_w_r: [f64; 3],
    ) -> Result<Command<NJ>, ControlError> {
        let (model, m) = (self.model, self.m);
        let p = &model.params;
        let n_h = model.geometry().head_adaptive_wheels;
        let (r_hd, r_hd_dot) = ramp.at(m.t, p.dt);
        let k = p.k_c;
        let mut y = SVector::<f64, ROWS>::zeros();
        for i in 0..3 {
            y[i] = r_hd_dot[i] + k[i] * (r_hd[i] - r_h[i]);
        }
        let mut j_h = SMatrix::<f64, ROWS, NJ>::zeros();
        j_h.fixed_rows_mut::<3>(0).copy_from(&self.ws.head.j_h);
        let mut l = self.ws.head.eta * p.ham_k_v;
        let solve = |j_h: SMatrix<f64, ROWS, NJ>,
                     rows: usize,
                     y: &SVector<f64, ROWS>,
                     l: &SVector<f64, NJ>| {
            DampedPinv::<NJ>::new(j_h, rows, p.dls_threshold, p.dls_max_damping)
                .map_err(|_| ControlError::Numerical("J_h"))
                .map(|pinv| (pinv.solve(y) + pinv.null_space(l), pinv))
        };
        let (mut rates, mut pinv) = solve(j_h, 3, &y, &l)?;
        // The support: the head adaptive motion rests the robot on wheels
        // n_h.. alone, a narrow support when the rear part is straight, and
        // turning the front part to r_h's target can carry the centre of
        // mass over its edge. Below `margin_stop` the null space also moves the
        // centre of mass toward the inside of the support's nearest edge.
        let support = model.support_from_rear(self.ws, m.psi, st_w_r);
        if let Some(boost) = self.support_in_null_space(&pinv, &rates, support.0, support.2) {
            l += boost;
            (rates, pinv) = solve(j_h, 3, &y, &l)?;
        }
        // The head floor: J_h holds wheel 1 and the head link's angle to the
        // front plane, not the head's height over the rear plane, and the
        // motion that lifts wheel 2 (the null-space term) turns the front
        // part, which over a tilted front plane can lower the head into the
        // rear plane. Where this cycle's motion would take the head, while
        // it is over the rear plane, below the floor, its height becomes a
        // fourth row (before a step down the head is past the edge).
        let head = &self.ws.head;
        let floor = model.geometry().wheel_radius + HEAD_FLOOR;
        let z_next = head.z + head.j_z.dot(&rates) * p.dt;
        let over_rear = model
            .front
            .edge_distance(&nalgebra::Vector3::from(m.head_position))
            > 0.0;
        let floored = over_rear && z_next < floor;
        let mut rows = 3;
        if floored {
            // d_1 is the height over the front plane, nearly the floor's own
            // row: where d_1 is ahead of its ramp, its feedback would lower
            // the head against the floor
            y[0] = y[0].max(r_hd_dot[0]);
            j_h.set_row(rows, &head.j_z.transpose());
            y[rows] = floor_rate(head.z - floor, p.dt, k[0]);
            rows += 1;
            (rates, pinv) = solve(j_h, rows, &y, &l)?;
        }
        // The joint guard: lowering the front onto a deep step down while the
        // lifting term raises wheel 2 can fold the front part, and the uniform
        // scaling that keeps every joint within psi_lim then stops the whole
        // motion for good. Where this cycle's motion would take a joint past
        // JOINT_GUARD psi_lim within the corner floor's horizon, the joint
        // that would pass it most becomes a row, coming to that angle no
        // faster than it would reach it in that time; the other joints go on.
        let guard = JOINT_GUARD * model.geometry().joint_limit;
        let horizon = crate::straddle::FLOOR_HORIZON.max(p.dt);
        let guarded = (0..2 * n_h)
            .map(|q| (q, (m.psi[q] + rates[q] * horizon).abs() - guard))
            .filter(|&(_, over)| over > 0.0)
            .max_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((q, _)) = guarded
            && rows < ROWS
            && rows < 2 * n_h
        {
            let mut row = SMatrix::<f64, 1, NJ>::zeros();
            row[q] = 1.0;
            j_h.set_row(rows, &row);
            // the angle's rate from its margin's, inside the guard on its side
            y[rows] = guard_rate(m.psi[q], guard, horizon, k[0]);
            rows += 1;
            (rates, pinv) = solve(j_h, rows, &y, &l)?;
        }
        let mut psi_dot = [0.0; NJ];
        psi_dot[..2 * n_h].copy_from_slice(&rates.as_slice()[..2 * n_h]);
        let mut status = Status::new(Phase::HeadAdaptive);
        status.r_h = r_h;
        status.r_hd = r_hd;
        status.head_floor = floored;
        status.i_fe = 1;
        status.i_re = n_h;
        (status.support_margin, status.least_load) = (Some(support.0), support.1);
        status.sigma_min = Some(pinv.sigma_min);
        status.damping = pinv.damping;
        status.w_h = Model::<R, N, NJ, MC>::head_pose(&model.rear, m);
        status.w_hd = status.w_h;
        Ok(Command { psi_dot, status })
    }

    /// The null-space term that moves the centre of mass toward the inside
    /// of the support's nearest edge (`inward`, with `margin` from
    /// [`Model::support_from_rear`], whose statics `self.ws` holds) at
    /// `depth * support_shift * 2 pi A / T` (`depth` 0 at `margin_stop`, 1 at
    /// `margin_go - margin_stop` below it, as the straddle's governor shifts
    /// its line), as far as the task's null space `pinv` lets it and beyond
    /// what `rates` already do; `None` with a wide support or no null space
    /// to do it with.
    fn support_in_null_space(
        &self,
        pinv: &DampedPinv<NJ>,
        rates: &SVector<f64, NJ>,
        margin: f64,
        inward: Option<nalgebra::Vector2<f64>>,
    ) -> Option<SVector<f64, NJ>> {
        let model = self.model;
        let p = &model.params;
        if p.margin_go <= p.margin_stop || p.support_shift <= 0.0 {
            return None;
        }
        let n_h = model.geometry().head_adaptive_wheels;
        let inward = inward?;
        let depth = ((p.margin_stop - margin) / (p.margin_go - p.margin_stop)).clamp(0.0, 1.0);
        if depth <= 0.0 {
            return None;
        }
        let speed = p.support_shift * 2.0 * std::f64::consts::PI * p.amplitude / p.period;
        // a = n^T d com_xy / d psi over joints 1 .. 2 n_h
        let com_psi = &self.ws.statics.com_psi;
        let a = SVector::<f64, NJ>::from_fn(|q, _| {
            if q < 2 * n_h {
                inward.x * com_psi[(0, q)] + inward.y * com_psi[(1, q)]
            } else {
                0.0
            }
        });
        let u = pinv.null_space(&a);
        let reach = a.dot(&u);
        let wanted = depth * speed - a.dot(rates);
        if reach <= f64::EPSILON || wanted <= 0.0 {
            return None;
        }
        // no joint faster than a share of its limit for it: where the null
        // space barely reaches the centre of mass, it moves what it can
        let cap = SUPPORT_RATE_SHARE * model.geometry().joint_speed_limit;
        let scale = (wanted / reach).min(cap / u.amax().max(f64::EPSILON));
        Some(a * scale)
    }
}
