//! The limit watchdog: when a joint limit (the angle limit clipping the
//! command, or the speed limit scaling it down) has bound the command in
//! every cycle for [`LIMIT_PATIENCE`], the controller stops the robot: from
//! then on it commands no joint motion, and `Status::halted` says since
//! when.
//!
//! Why: the paper's law has no notion of the world departing from its
//! model. A body that slid, tipped or lost a wheel's support leaves the law
//! asking for motions the joints cannot make, and it went on asking: a run
//! of the sensed family stuck in its approach drove at the joint speed
//! limit for 109 s on end, a MuJoCo run for two minutes after a collapse.
//! Stopping is the safe reaction; the robot goes on once it stands still
//! with its support re-established (`rules::resume`).

/// How long the limits may bind the command without a break before the
/// robot is stopped \[s\]: far longer than a switch's or a swing's
/// transient (the crossings that pass bind them a few cycles at a time),
/// far shorter than the minutes a lost crossing drove for.
pub const LIMIT_PATIENCE: f64 = 5.0;

/// The watchdog's state over the cycles.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Watchdog {
    /// The first cycle of the present stretch in which the limits bound.
    bound_since: Option<f64>,
    /// When the robot was stopped.
    halted_at: Option<f64>,
}

impl Watchdog {
    /// Watch the cycle at `t` in which the watched condition holds
    /// (`bound`) or not: the time the robot was stopped, once the condition
    /// has held for `patience` without a break. The limit watchdog's
    /// condition is the limits binding, with [`LIMIT_PATIENCE`]; the
    /// departure watchdog's the head off its target.
    pub fn watch(&mut self, t: f64, bound: bool, patience: f64) -> Option<f64> {
        if self.halted_at.is_none() {
            if bound {
                let since = *self.bound_since.get_or_insert(t);
                if t - since >= patience {
                    self.halted_at = Some(t);
                }
            } else {
                self.bound_since = None;
            }
        }
        self.halted_at
    }

    /// When the robot was stopped, if it was.
    pub fn halted_at(&self) -> Option<f64> {
        self.halted_at
    }

    /// Start afresh, as if never stopped (`rules::resume`).
    pub fn restart(&mut self) {
        *self = Watchdog::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_limits_bound_without_a_break_for_the_patience_stop_the_robot_for_good() {
        let mut w = Watchdog::default();
        // bound for 4.9 s, a free cycle, then bound again: the stretch restarts
        for k in 0..50 {
            assert_eq!(w.watch(0.1 * k as f64, true, LIMIT_PATIENCE), None);
        }
        assert_eq!(w.watch(5.0, false, LIMIT_PATIENCE), None);
        for k in 0..50 {
            assert_eq!(w.watch(5.1 + 0.1 * k as f64, true, LIMIT_PATIENCE), None);
        }
        let halted = w.watch(10.1, true, LIMIT_PATIENCE);
        assert_eq!(halted, Some(10.1));
        // and it stays stopped, limits or not
        assert_eq!(w.watch(11.0, false, LIMIT_PATIENCE), halted);
    }
}
