//! What goes in and out of a control cycle: the measurement, the terrain,
//! the command and its status.

/// What the controller measures each cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement<const NJ: usize> {
    /// Time \[s\].
    pub t: f64,
    /// Head position (front end of link 1) in the world frame \[m\].
    pub head_position: [f64; 3],
    /// Rearward unit vector `e_1` of the head link in the world frame.
    pub head_axis: [f64; 3],
    /// Joint angles \[rad\].
    pub psi: [f64; NJ],
}

/// The terrain: front plane origin and `[roll, pitch, yaw]` (1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Terrain {
    pub p_front: [f64; 3],
    pub theta_front: [f64; 3],
}

/// Motion phase (MODEL.md §5).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// On the rear plane, flat-plane law, toward the edge.
    Approach,
    /// Head adaptive motion (A-B).
    HeadAdaptive,
    /// Straddling (C-E); `i_re = n + 1` is the phase with no wheel left on the rear plane (36).
    Straddle,
    /// Whole robot on the front plane, flat-plane law.
    OnFront,
}

impl Phase {
    pub fn name(self) -> &'static str {
        match self {
            Phase::Approach => "approach",
            Phase::HeadAdaptive => "head_adaptive",
            Phase::Straddle => "straddle",
            Phase::OnFront => "on_front",
        }
    }

    /// The phase of a [`Phase::name`].
    pub fn from_name(name: &str) -> Option<Phase> {
        [
            Phase::Approach,
            Phase::HeadAdaptive,
            Phase::Straddle,
            Phase::OnFront,
        ]
        .into_iter()
        .find(|p| p.name() == name)
    }
}

/// What happened in one cycle, for logs and for a supervisor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Status {
    pub phase: Phase,
    pub i_fe: usize,
    pub i_re: usize,
    /// A front-end transition (14)-(18) is under way.
    pub front_transition: bool,
    /// A switch of controlled variables happened this cycle.
    pub switched: bool,
    /// Head pose in the current plane's axes, and its target.
    pub w_h: [f64; 3],
    pub w_hd: [f64; 3],
    /// `r` and its (interpolated) target; `r_len` entries are meaningful.
    pub r: [f64; 3],
    pub r_d: [f64; 3],
    pub r_len: usize,
    /// Head adaptive motion: `r_h` and its target.
    pub r_h: [f64; 3],
    pub r_hd: [f64; 3],
    /// Smallest singular value of the task matrix (`H3-tilde`, or `J_h`;
    /// `f64::MAX` when there is no task, as in (36) and the flat-plane phases),
    /// and the damping the pseudo-inverse applied (0 away from singularity).
    pub sigma_min: f64,
    pub damping: f64,
    /// Condition number of `A-tilde = [A1; A2 J_e1]` (infinite when singular;
    /// 0 in the head adaptive motion, where it does not apply).
    pub cond_a: f64,
    /// The joint speed limit scaled the command down this cycle.
    pub speed_limited: bool,
    /// A joint angle limit clipped the command this cycle.
    pub angle_limited: bool,
    /// The controller holds the joints while its observer averages the
    /// first measurements (`Params::observer_warm_up`).
    pub warming_up: bool,
    /// The head feedback's estimate of the chain's height error at the head
    /// \[m\]: the model's front plane is raised by it (`Params::head_feedback`;
    /// 0 while the feedback is off).
    pub head_bias: f64,
}

impl Status {
    /// The task matrix is near singular (damping active) or A-tilde lost rank.
    pub fn degraded(&self) -> bool {
        self.damping > 0.0 || !self.cond_a.is_finite() || self.cond_a > 1e8
    }
}

/// The joint rate command of one cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command<const NJ: usize> {
    pub psi_dot: [f64; NJ],
    pub status: Status,
}
