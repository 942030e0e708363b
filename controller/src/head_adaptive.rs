//! The head adaptive motion (A-B, §3.2): joints `1 .. 2 n_h` drive `r_h`
//! to `[r_w, 0, 0]` with wheel `n_h` fixed on the rear plane.

use crate::pinv::DampedPinv;
use crate::target::Ramp;
use crate::*;
use nalgebra::{SMatrix, SVector};

impl<R: RobotKinematics<N, NJ, MC>, const N: usize, const NJ: usize, const MC: usize>
    Controller<R, N, NJ, MC>
{
    pub(crate) fn head_adaptive(
        &mut self,
        m: &Measurement<NJ>,
    ) -> Result<Command<NJ>, ControlError> {
        let PhaseState::HeadAdaptive {
            w_r,
            mut ramp,
            started,
            mut close_since,
        } = self.phase
        else {
            unreachable!()
        };
        let g = &self.geometry;
        let n_h = g.head_adaptive_wheels;
        // V of the head adaptive motion: the lifting term (38) only (g1 = 0); the
        // joint-limit term would straighten the undulating front part and swing the head.
        let mut s = self.state([0.0; 3], m.psi, w_r);
        s.redundancy.g1 = 0.0;
        self.robot.evaluate_head(&s, &mut self.head);
        let r_h: [f64; 3] = self.head.r_h.into();
        let r_final = [g.wheel_radius, 0.0, 0.0];
        if !started {
            ramp = Ramp::new(
                r_h,
                r_final,
                m.t,
                self.params.interpolation_time.max(self.ham_time(&r_h)),
            );
            self.phase = PhaseState::HeadAdaptive {
                w_r,
                ramp,
                started: true,
                close_since,
            };
        }
        let (r_hd, r_hd_dot) = ramp.at(m.t, self.params.dt);
        let close = (r_h[0] - r_final[0]).abs() <= self.params.ham_tolerance[0]
            && r_h[1].abs() <= self.params.ham_tolerance[1]
            && r_h[2].abs() <= self.params.ham_tolerance[1];
        // The motion ends once r_h has stayed within the tolerance for
        // `ham_settle_time` after the interpolation (a single noisy sample
        // inside it is not enough).
        if !(started && ramp.done(m.t) && close) {
            close_since = f64::NAN;
        } else if close_since.is_nan() {
            close_since = m.t;
        }
        if let PhaseState::HeadAdaptive { close_since: c, .. } = &mut self.phase {
            *c = close_since;
        }
        if !close_since.is_nan() && m.t - close_since >= self.params.ham_settle_time {
            let w_h = Self::head_pose(&self.front, m);
            let straddle = Straddling {
                i_fe: 1,
                i_re: n_h,
                front_transition: false,
                w_h0: w_h,
                t0: m.t,
                r_ramp: Ramp::new([0.0; 3], [0.0; 3], m.t, 0.0),
                psi_ramp: Ramp::new([0.0], [0.0], m.t, 0.0),
                lift_since: m.t,
            };
            self.phase = PhaseState::Straddle(straddle);
            self.restart_r_ramp(m, w_h)?;
            let mut cmd = self.straddle(m)?;
            cmd.status.switched = true;
            return Ok(cmd);
        }
        let k = self.params.k_c;
        let y = SVector::<f64, 5>::from([
            r_hd_dot[0] + k[0] * (r_hd[0] - r_h[0]),
            r_hd_dot[1] + k[1] * (r_hd[1] - r_h[1]),
            r_hd_dot[2] + k[2] * (r_hd[2] - r_h[2]),
            0.0,
            0.0,
        ]);
        let mut j_h = SMatrix::<f64, 5, NJ>::zeros();
        j_h.fixed_rows_mut::<3>(0).copy_from(&self.head.j_h);
        let pinv = DampedPinv::<NJ>::new(
            j_h,
            3,
            self.params.dls_threshold,
            self.params.dls_max_damping,
        )
        .map_err(|_| ControlError::Numerical("J_h"))?;
        let l = self.head.eta * self.params.ham_k_v;
        let rates = pinv.solve(&y) + pinv.null_space(&l);
        let mut psi_dot = [0.0; NJ];
        psi_dot[..2 * n_h].copy_from_slice(&rates.as_slice()[..2 * n_h]);
        let mut status = self.blank_status(Phase::HeadAdaptive);
        status.r_h = r_h;
        status.r_hd = r_hd;
        status.i_fe = 1;
        status.i_re = n_h;
        status.sigma_min = pinv.sigma_min;
        status.damping = pinv.damping;
        status.w_h = Self::head_pose(&self.rear, m);
        status.w_hd = status.w_h;
        Ok(Command { psi_dot, status })
    }

    /// Interpolation time of the head adaptive motion: `d_1` moves at `ham_speed`.
    fn ham_time(&self, r_h: &[f64; 3]) -> f64 {
        (r_h[0] - self.geometry.wheel_radius).abs() / self.params.ham_speed
    }
}
