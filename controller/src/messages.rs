//! What goes in and out of a control cycle: the measurement, the terrain,
//! the command and its status. [`Status`] is the one record of a cycle: the
//! simulation's log and the line protocol both write it as it is (with the
//! crate's `serde` feature), so a field added here reaches both.

use crate::record::{Cells, record};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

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
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(deny_unknown_fields)
)]
pub struct Terrain {
    pub p_front: [f64; 3],
    pub theta_front: [f64; 3],
}

impl Terrain {
    /// Refuse a terrain the controller cannot work with: not finite, or a
    /// front plane tilted more than [`crate::MAX_FRONT_TILT_DEG`].
    pub fn check(&self) -> Result<(), crate::SetupError> {
        crate::model::front_plane(self).map(|_| ())
    }
}

/// Motion phase (docs/model.md §5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "snake_case")
)]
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
    /// Every phase, in the order a crossing goes through them.
    pub const ALL: [Phase; 4] = [
        Phase::Approach,
        Phase::HeadAdaptive,
        Phase::Straddle,
        Phase::OnFront,
    ];

    /// The phase's name in logs and the line protocol.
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
        Phase::ALL.into_iter().find(|p| p.name() == name)
    }

    /// Head position and attitude are tracked in the front plane's axes ((26) on the front plane).
    pub fn tracks_head_on_front(self) -> bool {
        matches!(self, Phase::Straddle | Phase::OnFront)
    }
}

/// `r = [d, a_phi, l_phi]` of (5)-(7) or its target: at the tail `l_phi` is
/// dropped and only the first `len` values mean anything.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ConnectionVariable {
    pub values: [f64; 3],
    pub len: usize,
}

impl ConnectionVariable {
    /// The meaningful values.
    pub fn as_slice(&self) -> &[f64] {
        &self.values[..self.len]
    }
}

record! {
    /// What happened in one cycle, for logs and for a supervisor. Each field
    /// names its columns in tabular logs ([`Status::COLUMNS`], SI units in the names).
    #[derive(Clone, Copy, Debug, PartialEq)]
    #[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
    pub struct Status {
        pub phase: Phase => ["phase"],
        pub i_fe: usize => ["i_fe"],
        pub i_re: usize => ["i_re"],
        /// A front-end transition (14)-(18) is under way.
        pub front_transition: bool => ["front_transition"],
        /// The landing row holds `c_psi_1` at or below zero while the
        /// front-end wheel comes to the edge (not in the paper; see the README's deviations).
        pub landing_row: bool => ["landing_row"],
        /// The corner floor is a row of the straddle task this cycle: the
        /// line between the connection wheels either side of the edge is
        /// held above the edge's corner (not in the paper; see the README's deviations).
        pub corner_floor: bool => ["corner_floor"],
        /// A switch of controlled variables happened this cycle.
        pub switched: bool => ["switched"],
        /// Head pose in the current plane's axes, and its target.
        pub w_h: [f64; 3] => ["x_h_m", "y_h_m", "theta_h_rad"],
        pub w_hd: [f64; 3] => ["x_hd_m", "y_hd_m", "theta_hd_rad"],
        /// `r` and its (interpolated) target.
        pub r: ConnectionVariable => ["r_d_m", "r_aphi_rad", "r_lphi_rad", "r_len"],
        pub r_d: ConnectionVariable => ["rd_d_m", "rd_aphi_rad", "rd_lphi_rad", "rd_len"],
        /// Head adaptive motion: `r_h` and its target.
        pub r_h: [f64; 3] => ["rh_d1_m", "rh_aphi1_rad", "rh_lphi0_rad"],
        pub r_hd: [f64; 3] => ["rhd_d1_m", "rhd_aphi1_rad", "rhd_lphi0_rad"],
        /// A floor acts this cycle (not in the paper): in the head adaptive
        /// motion the head's height over the rear plane is a row of the task;
        /// in the approach before a step down a pitch joint lifts wheel 1 or
        /// the head off the lower plane (the overhang's floor).
        pub head_floor: bool => ["head_floor"],
        /// Smallest singular value of the task matrix (`H3-tilde`, or `J_h`;
        /// none when there is no task, as in (36) and the flat-plane phases:
        /// an empty cell in a log, `null` in JSON), and the damping the
        /// pseudo-inverse applied (0 away from singularity).
        pub sigma_min: Option<f64> => ["sigma_min"],
        pub damping: f64 => ["damping"],
        /// Condition number of `A-tilde = [A1; A2 J_e1]` (infinite when singular,
        /// `null` in JSON; 0 in the head adaptive motion, where it does not apply).
        #[cfg_attr(feature = "serde", serde(with = "null_is_infinite"))]
        pub cond_a: f64 => ["cond_a"],
        /// The joint speed limit scaled the command down this cycle.
        pub speed_limited: bool => ["speed_limited"],
        /// A joint angle limit clipped the command this cycle.
        pub angle_limited: bool => ["angle_limited"],
        /// The task matrix is near singular (damping active) or A-tilde lost
        /// rank (`cond(A-tilde)` infinite or above 1e8).
        pub degraded: bool => ["degraded"],
        /// The head feedback's estimate of the chain's height error at the head
        /// \[m\]: the model's front plane is raised by it (`Params::head_feedback`;
        /// 0 while the feedback is off).
        pub head_bias: f64 => ["head_bias_m"],
        /// The controller holds the joints while its observer averages the
        /// first measurements (`Params::observer_warm_up`).
        pub warming_up: bool => ["warming_up"],
        /// The front-end wheel `i_fe` is still before the edge: the scheme
        /// holds it at the front plane's height but nothing carries it.
        pub cantilevered: bool => ["cantilevered"],
        /// How far the centre of mass lies inside the support of the wheels
        /// the scheme rests \[m\] (negative: outside, the robot would tip), by
        /// the generated statics (in the head adaptive motion, the robot
        /// held at wheel `n_h` on the rear plane).
        pub support_margin: Option<f64> => ["support_margin_m"],
        /// The least normal load on a wheel pair the scheme rests \[N\]
        /// (a rigid body on equally stiff wheels); none where undetermined.
        pub least_load: Option<f64> => ["least_load_n"],
        /// The rate of target (46)'s sideways swing against time (1: as the
        /// paper; below 1 the support governor slows it,
        /// [`crate::target::SwingClock`]); 1 where there is no swing.
        pub swing_rate: f64 => ["swing_rate"],
        /// While the front-end wheel is cantilevered: the time it needs to
        /// reach the edge at `v_p` \[s\]; none otherwise.
        pub landing_in: Option<f64> => ["landing_in_s"],
        /// The support margin the governor acts on \[m\]: while the
        /// front-end wheel is cantilevered, the margin predicted for its
        /// landing ([`crate::target::MarginTrend`]); otherwise `support_margin`.
        pub governed_margin: Option<f64> => ["governed_margin_m"],
        /// The front tilt: the pitch about the head of the front plane the
        /// model lays the front part on while wheel 1 is over the rear
        /// plane, which keeps wheel 1 above it ([`crate::front_tilt`]) \[rad\];
        /// 0 where none is needed.
        pub front_tilt: f64 => ["front_tilt_rad"],
    }
}

impl Status {
    /// The status of a cycle in `phase` before the phase fills it in.
    pub fn new(phase: Phase) -> Status {
        Status {
            phase,
            i_fe: 0,
            i_re: 0,
            front_transition: false,
            landing_row: false,
            corner_floor: false,
            switched: false,
            w_h: [0.0; 3],
            w_hd: [0.0; 3],
            r: ConnectionVariable::default(),
            r_d: ConnectionVariable::default(),
            r_h: [0.0; 3],
            r_hd: [0.0; 3],
            head_floor: false,
            sigma_min: None,
            damping: 0.0,
            cond_a: 0.0,
            speed_limited: false,
            angle_limited: false,
            degraded: false,
            head_bias: 0.0,
            warming_up: false,
            cantilevered: false,
            support_margin: None,
            least_load: None,
            swing_rate: 1.0,
            landing_in: None,
            governed_margin: None,
            front_tilt: 0.0,
        }
    }

    /// Does the control scheme rest wheel `k` (1-based) on the ground in
    /// this cycle? Every wheel in the flat-plane phases; wheels `n_h..n` in
    /// the head adaptive motion; while straddling the front-plane part's
    /// wheels `1..=i_fe` (but the front-end wheel while it is cantilevered
    /// before the edge) and the rear-plane part's `i_re..` (the connection
    /// part's inner wheels are lifted).
    pub fn rests_wheel(&self, k: usize) -> bool {
        match self.phase {
            Phase::Approach | Phase::OnFront => true,
            Phase::HeadAdaptive => k >= self.i_re,
            Phase::Straddle => {
                (k < self.i_fe || (k == self.i_fe && !self.cantilevered)) || k >= self.i_re
            }
        }
    }

    /// Whether the task matrix is near singular or A-tilde lost rank (what
    /// [`Status::degraded`] records).
    pub(crate) fn is_degraded(&self) -> bool {
        self.damping > 0.0 || !self.cond_a.is_finite() || self.cond_a > 1e8
    }
}

/// JSON has no infinity: a singular A-tilde's condition number is `null`.
#[cfg(feature = "serde")]
mod null_is_infinite {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        if x.is_finite() {
            s.serialize_f64(*x)
        } else {
            s.serialize_none()
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
    }
}

#[cfg(feature = "serde")]
impl Serialize for ConnectionVariable {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.as_slice().serialize(s)
    }
}

#[cfg(feature = "serde")]
impl<'de> Deserialize<'de> for ConnectionVariable {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Vec::<f64>::deserialize(d)?;
        if v.len() > 3 {
            return Err(serde::de::Error::invalid_length(
                v.len(),
                &"at most 3 numbers",
            ));
        }
        let mut values = [0.0; 3];
        values[..v.len()].copy_from_slice(&v);
        Ok(ConnectionVariable {
            values,
            len: v.len(),
        })
    }
}

/// The joint rate command of one cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command<const NJ: usize> {
    pub psi_dot: [f64; NJ],
    pub status: Status,
}
