//! Straddling the two planes (C-E): the control law (26), (29)-(32) and
//! the propagation of the connection part (12)-(18), (36).

use crate::pinv::{DampedPinv, condition_from_gram};
use crate::target::{Ramp, angle_error, head_trajectory};
use crate::*;
use kinematics::Config;
use nalgebra::{Matrix3, SMatrix, SVector};

/// Per-cycle task quantities of the straddle law (at most 5 rows: r, c_psi_1, D).
type Task<const C: usize> = SMatrix<f64, 5, C>;

impl<R: RobotKinematics<N, NJ, MC>, const N: usize, const NJ: usize, const MC: usize>
    Controller<R, N, NJ, MC>
{
    fn config(&self, st: &Straddling) -> Config {
        if st.i_re <= N {
            Config::Straddle {
                i_fe: st.i_fe,
                n_c: st.i_re - st.i_fe + 1,
            }
        } else {
            Config::FreeTail { i_fe: st.i_fe }
        }
    }

    /// Restart the interpolation of `r` from its present value (after a switch).
    pub(crate) fn restart_r_ramp(
        &mut self,
        m: &Measurement<NJ>,
        w_h: [f64; 3],
    ) -> Result<(), ControlError> {
        let PhaseState::Straddle(mut st) = self.phase else {
            return Ok(());
        };
        let config = self.config(&st);
        let s = self.state(w_h, m.psi, [0.0; 3]);
        self.robot.evaluate(config, &s, &mut self.bundle)?;
        let r: [f64; 3] = self.bundle.r.into();
        let mut end = [self.geometry.wheel_radius, 0.0, 0.0];
        let k = self.bundle.dims.r_len;
        end[k..].copy_from_slice(&r[k..]);
        st.r_ramp = Ramp::new(r, end, m.t, self.params.interpolation_time);
        self.phase = PhaseState::Straddle(st);
        Ok(())
    }

    pub(crate) fn straddle(&mut self, m: &Measurement<NJ>) -> Result<Command<NJ>, ControlError> {
        let w_h = Self::head_pose(&self.front, m);
        let mut switched = false;
        // Propagation of the connection part (12)-(18); at most a few switches a cycle.
        for _ in 0..4 {
            let PhaseState::Straddle(mut st) = self.phase else {
                unreachable!()
            };
            let config = self.config(&st);
            let s = self.state(w_h, m.psi, [0.0; 3]);
            self.robot.evaluate(config, &s, &mut self.bundle)?;
            let n_c = st.i_re - st.i_fe + 1;
            let c_psi_1 = m.psi[2 * st.i_fe - 1];
            if !st.front_transition && st.i_re <= N && n_c < self.params.n_c_max {
                // rear-end transition (12)-(13)
                st.i_re += 1;
                st.lift_since = m.t;
                self.phase = PhaseState::Straddle(st);
                self.restart_r_ramp(m, w_h)?;
                switched = true;
                continue;
            }
            if !st.front_transition
                && self.bundle.d_e < self.params.eps_d
                && (st.i_re > N || n_c > self.params.n_c_min)
            {
                // front-end transition starts (14)-(15): add c_psi_1 (16)-(17)
                st.front_transition = true;
                st.psi_ramp = Ramp::new([c_psi_1], [0.0], m.t, self.params.interpolation_time);
                self.phase = PhaseState::Straddle(st);
                switched = true;
                continue;
            }
            if st.front_transition && st.psi_ramp.done(m.t) && c_psi_1.abs() < self.params.eps_psi {
                // front-end transition ends (18)
                st.i_fe += 1;
                st.front_transition = false;
                st.lift_since = m.t;
                if st.i_fe == N {
                    self.phase = PhaseState::OnFront {
                        w_h0: st.w_h0,
                        t0: st.t0,
                    };
                    let mut cmd = self.on_front(m)?;
                    cmd.status.switched = true;
                    return Ok(cmd);
                }
                self.phase = PhaseState::Straddle(st);
                self.restart_r_ramp(m, w_h)?;
                switched = true;
                continue;
            }
            break;
        }
        let PhaseState::Straddle(st) = self.phase else {
            unreachable!()
        };
        self.update_head_bias(m, self.config(&st), w_h)?;
        let mut cmd = self.straddle_law(m, &st, w_h)?;
        cmd.status.switched = switched;
        Ok(cmd)
    }

    /// (26), (31), (32) for the configuration in `self.bundle`.
    fn straddle_law(
        &self,
        m: &Measurement<NJ>,
        st: &Straddling,
        w_h: [f64; 3],
    ) -> Result<Command<NJ>, ControlError> {
        let b = &self.bundle;
        let d = b.dims;
        let p = &self.params;
        let (mut w_hd, mut w_hd_dot) = head_trajectory(p, st.w_h0, st.t0, m.t);
        // w_h became a controlled variable at the end of the head adaptive
        // motion: its heading target is interpolated from the value there.
        let heading = Ramp::new(
            [st.w_h0[2]],
            [st.w_h0[2] + angle_error(p.theta_hd, st.w_h0[2])],
            st.t0,
            p.interpolation_time,
        );
        let (th, th_dot) = heading.at(m.t, p.dt);
        (w_hd[2], w_hd_dot[2]) = (th[0], th_dot[0]);
        let v = self.head_velocity(w_h, w_hd, w_hd_dot);
        // (26)
        let psi_f = Self::triangular_solve(&b.a1, &b.b1, &v, d.n_f);
        // (29)-(30): H1~ = H1 G1, H2~ = H1 G2, H3~ = H2, with rows [r; c_psi_1; D]
        let (r_d, r_d_dot) = st.r_ramp.at(m.t, p.dt);
        let mut h1 = Task::<3>::zeros();
        let mut h2 = Task::<N>::zeros();
        let mut h3 = Task::<MC>::zeros();
        let mut y = SVector::<f64, 5>::zeros();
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
        if st.front_transition {
            // c_psi_1 is the first connection joint: H-hat's row [0 0 0 1 0 ..] (17)
            h3[(rows, 0)] = 1.0;
            let (cd, cd_dot) = st.psi_ramp.at(m.t, p.dt);
            y[rows] = cd_dot[0] + p.k_c[0] * (cd[0] - m.psi[2 * st.i_fe - 1]);
            rows += 1;
        }
        if d.r_len > 0 {
            copy_row(d.r_len, rows, &mut h1, &mut h2, &mut h3);
            y[rows] = 0.0;
            rows += 1;
        }
        let rhs = y - h1 * v - h2 * psi_f;
        let pinv = DampedPinv::<MC>::new(h3, rows, p.dls_threshold, p.dls_max_damping)
            .map_err(|_| ControlError::Numerical("H3-tilde"))?;
        let ramp = if p.lift_ramp_time > 0.0 {
            ((m.t - st.lift_since) / p.lift_ramp_time).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let l = b.eta * (p.k_v * ramp);
        // (31)
        let psi_c = pinv.solve(&rhs) + pinv.null_space(&l);
        // (32)
        let w_r_dot = b.je1 * v + b.je2 * psi_f + b.je3 * psi_c;
        let psi_r = Self::triangular_solve(&b.a2, &b.b2, &w_r_dot, d.n_r);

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
        let mut status = self.blank_status(Phase::Straddle);
        status.i_fe = st.i_fe;
        status.i_re = st.i_re;
        status.front_transition = st.front_transition;
        status.w_h = w_h;
        status.w_hd = w_hd;
        status.r = b.r.into();
        status.r_d = r_d;
        status.r_len = d.r_len;
        status.sigma_min = pinv.sigma_min;
        status.damping = pinv.damping;
        status.head_bias = self.head_offset().map_or(0.0, |o| o[0]);
        let a2je1 = b.a2 * b.je1;
        let gram: Matrix3<f64> = b.a1.transpose() * b.a1 + a2je1.transpose() * a2je1;
        status.cond_a = condition_from_gram(&gram);
        Ok(Command { psi_dot, status })
    }
}
