//! The joint-angle observer (not in the paper): the joints move as
//! commanded, so where they are is predicted from the last command and the
//! time that passed, and the encoders only correct the prediction.

use crate::messages::Measurement;

/// `psi^ = psi^_prev + dt psi_dot_prev + alpha (psi - psi^_prev - dt psi_dot_prev)`
/// with gain `alpha` (`Params::joint_filter`; 1: the encoders as they are),
/// and the clock of the measurements acted on.
#[derive(Clone, Copy, Debug)]
pub(crate) struct JointObserver<const NJ: usize> {
    estimate: Option<[f64; NJ]>,
    /// Measurements the estimate is made of, and the first one's time (NaN before it).
    samples: u32,
    first_t: f64,
    /// The last command, running until one cycle after it was given.
    last_rates: [f64; NJ],
    /// Time of the last measurement acted on (`-inf` before the first).
    last_t: f64,
}

impl<const NJ: usize> JointObserver<NJ> {
    pub fn new() -> Self {
        JointObserver {
            estimate: None,
            samples: 0,
            first_t: f64::NAN,
            last_rates: [0.0; NJ],
            last_t: f64::NEG_INFINITY,
        }
    }

    /// Time of the last measurement acted on.
    pub fn last_t(&self) -> f64 {
        self.last_t
    }

    /// Carry the estimate forward to `t`: the last command ran for one cycle
    /// `dt` at most, then the joints stopped.
    pub fn predict(&mut self, t: f64, dt: f64) {
        let moved = (t - self.last_t).clamp(0.0, dt);
        if let Some(estimate) = self.estimate.as_mut() {
            for (q, rate) in estimate.iter_mut().zip(&self.last_rates) {
                *q += moved * rate;
            }
        }
        if t - self.last_t >= dt {
            self.last_rates = [0.0; NJ];
        }
        self.last_t = t;
    }

    /// The measurement with its joint angles through the observer of gain
    /// `alpha` (the prediction made by [`JointObserver::predict`]); while
    /// warming up (joints held) the estimate is the mean of the measurements so far.
    pub fn filter(&mut self, m: &Measurement<NJ>, alpha: f64, warm_up: f64) -> Measurement<NJ> {
        let mut out = *m;
        if self.first_t.is_nan() {
            self.first_t = m.t;
        }
        if let Some(predicted) = self.estimate.filter(|_| alpha < 1.0) {
            let gain = if self.warming_up(m.t, warm_up) {
                (1.0 / (f64::from(self.samples) + 1.0)).max(alpha)
            } else {
                alpha
            };
            for ((q, &p), &measured) in out.psi.iter_mut().zip(&predicted).zip(&m.psi) {
                *q = p + gain * (measured - p);
            }
        }
        self.samples = self.samples.saturating_add(1);
        self.estimate = Some(out.psi);
        out
    }

    /// The first `warm_up` seconds after the first measurement.
    pub fn warming_up(&self, t: f64, warm_up: f64) -> bool {
        t - self.first_t < warm_up
    }

    /// The command given this cycle (zero when the joints are held or the
    /// measurement was refused).
    pub fn commanded(&mut self, rates: [f64; NJ]) {
        self.last_rates = rates;
    }
}
