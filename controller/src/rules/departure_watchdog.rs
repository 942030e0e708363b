//! The departure watchdog: when the head has been further than
//! [`DEPARTURE`] from its target `w_hd` (46) in every cycle for
//! [`DEPARTURE_PATIENCE`], the world no longer moves as the model says it
//! does, and the controller stops the robot: from then on it commands no
//! joint motion, `Status::halted` says since when and
//! `RulesActed::departure_watchdog` that this is why.
//!
//! Why: the law steers the head by the model's kinematics; it has no term
//! for a body that slid, tipped or hangs from other wheels than the
//! scheme's. Then the head leaves its target and the law keeps asking for
//! the motion that would bring it back through a body that no longer
//! answers so: in MuJoCo the seven-wheel robot's front dropped onto the
//! step when its rear part rested on fewer wheels than the scheme's, and
//! the law drove on against the joint limits for 40 s with the head 1 to
//! 2 m off. Where the limits do not bind, the limit watchdog does not
//! see this; the head's distance from its target does.
//!
//! It watches every phase but the head adaptive motion (whose target is
//! the rear wheel's, not the head's) once the controller has warmed up.

/// The head's distance from its target beyond which the world has left
/// the model \[m\]: five times the physics bar on the head's largest error
/// (20 mm), far above any error of a crossing that holds (the kinematic
/// families' largest is under 3 mm, MuJoCo's passing runs' under 20 mm).
pub const DEPARTURE: f64 = 0.1;

/// How long the head may stay beyond [`DEPARTURE`] before the robot is
/// stopped \[s\]: longer than a switch's transient, far shorter than the
/// minutes a lost crossing drove for.
pub const DEPARTURE_PATIENCE: f64 = 2.0;

/// Whether the head at `w_h` is beyond [`DEPARTURE`] of its target `w_hd`
/// (both in the plane's axes).
pub fn departed(w_h: [f64; 3], w_hd: [f64; 3]) -> bool {
    (w_h[0] - w_hd[0]).hypot(w_h[1] - w_hd[1]) > DEPARTURE
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rules::limit_watchdog::Watchdog;

    #[test]
    fn a_head_off_its_target_for_the_patience_stops_the_robot() {
        assert!(!departed([1.0, 0.0, 0.0], [1.05, 0.08, 2.0]));
        assert!(departed([1.0, 0.0, 0.0], [1.07, 0.08, 0.0]));
        let mut w = Watchdog::default();
        for k in 0..20 {
            assert_eq!(w.watch(0.1 * k as f64, true, DEPARTURE_PATIENCE), None);
        }
        assert_eq!(w.watch(2.0, true, DEPARTURE_PATIENCE), Some(2.0));
    }
}
