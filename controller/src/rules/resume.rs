//! Resume after a halt: once a watchdog has stopped the robot
//! (`rules::limit_watchdog`, `rules::departure_watchdog`), the controller
//! moves on again where it can. When the head has stood still (less than
//! [`AT_REST`] a cycle) for [`RESUME_WAIT`] and the support it predicts
//! holds at least `margin_go` (after the limit watchdog, with the law's
//! command no longer bound by a limit), the head's target is moved to pass through
//! the head where it stands (the approach plans its path again from there;
//! target (46) of the straddle and of the front plane is shifted by the
//! head's offset from it), the watchdogs start afresh, and the law goes on
//! from the next cycle. At most [`MAX_RESUMES`] times a run: a world that
//! keeps departing from the model keeps the robot stopped. The head
//! adaptive motion does not resume (its targets are the wheels', not the
//! head's).
//!
//! Why: a slide, a shove or a stalled servo leaves the head off its target
//! and the watchdog stops the robot; the crossing itself may be sound once
//! the disturbance has passed. Driving back to the old target would make
//! the law chase the lost distance at its speed limits; the target moved
//! through the head keeps the motion as the scheme plans it.

/// How long the head must have stood still before the robot resumes \[s\]:
/// a physics body settles on its wheels within it once the commands are zero.
pub const RESUME_WAIT: f64 = 2.0;

/// How far the head may move in one cycle and count as standing still \[m\].
pub const AT_REST: f64 = 0.001;

/// The most resumes in a run.
pub const MAX_RESUMES: u32 = 3;

/// What resuming remembers over the cycles.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Resume {
    /// Resumes so far.
    count: u32,
    /// Since when the head has stood still while the robot is stopped.
    still_since: Option<f64>,
    /// The head's position the cycle before.
    last_head: Option<[f64; 3]>,
    /// When the robot last resumed.
    resumed_at: Option<f64>,
}

impl Resume {
    /// Whether the robot, stopped, resumes in the cycle at `t` with the head
    /// at `head` and the predicted support margin `margin`: it has stood
    /// still for [`RESUME_WAIT`], the margin is at least `margin_go`, and
    /// fewer than [`MAX_RESUMES`] resumes were made. Counts the resume.
    pub fn due(&mut self, t: f64, head: [f64; 3], margin: Option<f64>, margin_go: f64) -> bool {
        let moved = self.last_head.map_or(f64::INFINITY, |last| {
            let d: f64 = (0..3).map(|i| (head[i] - last[i]).powi(2)).sum();
            d.sqrt()
        });
        self.last_head = Some(head);
        if moved >= AT_REST {
            self.still_since = None;
            return false;
        }
        let since = *self.still_since.get_or_insert(t);
        let ready = t - since >= RESUME_WAIT
            && margin.is_some_and(|m| m >= margin_go)
            && self.count < MAX_RESUMES;
        if ready {
            self.count += 1;
            self.still_since = None;
            self.last_head = None;
            self.resumed_at = Some(t);
        }
        ready
    }

    /// When the robot last resumed, if it has.
    pub fn resumed_at(&self) -> Option<f64> {
        self.resumed_at
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_robot_resumes_after_standing_still_with_support_at_most_max_times() {
        let mut r = Resume::default();
        let head = [0.1, 0.2, 0.03];
        // moving: never due
        for k in 0..30 {
            let moving = [0.1 + 0.01 * k as f64, 0.2, 0.03];
            assert!(!r.due(0.2 * k as f64, moving, Some(0.1), 0.06));
        }
        // still from 6.2 s: due 2 s later, not before, and only with support
        let t0 = 6.2;
        for k in 0..10 {
            assert!(!r.due(t0 + 0.2 * k as f64, head, Some(0.1), 0.06), "{k}");
        }
        assert!(!r.due(t0 + 2.0, head, Some(0.05), 0.06));
        assert!(r.due(t0 + 2.2, head, Some(0.1), 0.06));
        assert_eq!(r.resumed_at(), Some(t0 + 2.2));
        // twice more, then never again
        for n in 1..MAX_RESUMES {
            let start = 20.0 * n as f64;
            let mut resumed = false;
            for k in 0..=20 {
                resumed |= r.due(start + 0.2 * k as f64, head, Some(0.1), 0.06);
            }
            assert!(resumed, "resume {n}");
        }
        for k in 0..100 {
            assert!(!r.due(100.0 + 0.2 * k as f64, head, Some(0.1), 0.06));
        }
    }
}
