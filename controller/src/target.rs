//! Targets: the head trajectory (46) and linear interpolation after switches.

use crate::params::Params;

/// A target moving linearly from `start` to `end` over `duration`, then held
/// ("we use the linearly interpolated value ... as the target value at each time").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ramp<const K: usize> {
    pub start: [f64; K],
    pub end: [f64; K],
    pub t_start: f64,
    pub duration: f64,
}

impl<const K: usize> Ramp<K> {
    pub fn new(start: [f64; K], end: [f64; K], t_start: f64, duration: f64) -> Self {
        Ramp {
            start,
            end,
            t_start,
            duration,
        }
    }

    /// Value at `t`.
    pub fn value(&self, t: f64) -> [f64; K] {
        let s = if self.duration > 0.0 {
            ((t - self.t_start) / self.duration).clamp(0.0, 1.0)
        } else {
            1.0
        };
        std::array::from_fn(|i| self.start[i] + s * (self.end[i] - self.start[i]))
    }

    /// Value at `t` and the rate to feed forward over the control cycle
    /// `[t, t + dt]`: the mean slope over that cycle, `(value(t + dt) -
    /// value(t)) / dt`. A command is held for the whole cycle, so this lands
    /// on the end exactly; the instantaneous slope would carry on for a full
    /// cycle past the end whenever the end falls inside one (a 2 s ramp of a
    /// pitch joint overshot by 0.05 rad that way).
    pub fn at(&self, t: f64, dt: f64) -> ([f64; K], [f64; K]) {
        let v = self.value(t);
        let next = self.value(t + dt);
        (v, std::array::from_fn(|i| (next[i] - v[i]) / dt))
    }

    /// Has the ramp reached its end at `t`?
    pub fn done(&self, t: f64) -> bool {
        t >= self.t_start + self.duration
    }
}

/// The head trajectory (46) on the front plane from `w_h0` at `t0`:
/// `x = x0 + v_p (t - t0)`, `y = y0 + A sin(2 pi (t - t0) / T)`, `theta = theta_hd`.
/// (The paper writes `sin(2 pi t / T)`; measuring from `t0` starts the target at
/// the head's pose instead of with a jump.)
pub fn head_trajectory(p: &Params, w_h0: [f64; 3], t0: f64, t: f64) -> ([f64; 3], [f64; 3]) {
    let tau = t - t0;
    let w = 2.0 * std::f64::consts::PI / p.period;
    (
        [
            w_h0[0] + p.v_p * tau,
            w_h0[1] + p.amplitude * (w * tau).sin(),
            p.theta_hd,
        ],
        [p.v_p, p.amplitude * w * (w * tau).cos(), 0.0],
    )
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
