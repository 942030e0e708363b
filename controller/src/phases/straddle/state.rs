//! What straddling remembers from cycle to cycle: the connection part, the
//! targets of its switches and the clock of (46)'s swing.

use crate::params::Params;
use crate::target::{Ramp, SwingClock, head_trajectory};
use crate::terrain::angle_error;
use kinematics::Config;

/// The straddling state: the connection part and the targets of its switches.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Straddling {
    pub(super) i_fe: usize,
    pub(super) i_re: usize,
    pub(super) front_transition: bool,
    /// The landing row (`rules::landing_row`): `c_psi_1` held at or below
    /// zero while the front-end wheel comes to and passes the edge.
    pub(super) landing: bool,
    /// Start of target (46): head pose and time at the end of the head adaptive motion.
    pub(in crate::phases) w_h0: [f64; 3],
    pub(super) t0: f64,
    pub(super) r_ramp: Ramp<3>,
    pub(super) psi_ramp: Ramp<1>,
    /// Last time a wheel joined or left the connection part (for the k_v ramp).
    pub(super) lift_since: f64,
    /// The clock of (46)'s sideways swing (the support governor's).
    pub(crate) swing: SwingClock,
}

impl Straddling {
    pub(super) fn config(&self, n: usize) -> Config {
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
    pub(super) fn head_target(&self, p: &Params, t: f64) -> ([f64; 3], [f64; 3]) {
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
