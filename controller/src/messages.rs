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
    /// `[d, a_phi, l_phi]` \[m, rad, rad\]; past `len` the values are 0.
    pub values: [f64; 3],
    /// How many values mean something: 3, or 2 at the tail.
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
        /// The phase that gave this cycle's command.
        pub phase: Phase => ["phase"],
        /// The front-end wheel `i_fe` (1-based; `n` on the front plane).
        pub i_fe: usize => ["i_fe"],
        /// The rear-end wheel `i_re` (1-based; `n + 1` with no wheel left
        /// on the rear plane, and on the front plane).
        pub i_re: usize => ["i_re"],
        /// A front-end transition (14)-(18) is under way.
        pub front_transition: bool => ["front_transition"],
        /// A switch of controlled variables happened this cycle.
        pub switched: bool => ["switched"],
        /// Head pose `w_h = [x, y, theta]` in the axes of the plane the head
        /// is on \[m, m, rad\].
        pub w_h: [f64; 3] => ["x_h_m", "y_h_m", "theta_h_rad"],
        /// Its target `w_hd` (46) \[m, m, rad\] (0 in the head adaptive motion).
        pub w_hd: [f64; 3] => ["x_hd_m", "y_hd_m", "theta_hd_rad"],
        /// `r` of (5)-(7) of the rear-end wheel while straddling (empty otherwise).
        pub r: ConnectionVariable => ["r_d_m", "r_aphi_rad", "r_lphi_rad", "r_len"],
        /// Its target `r_d`, interpolated from `r` after a switch.
        pub r_d: ConnectionVariable => ["rd_d_m", "rd_aphi_rad", "rd_lphi_rad", "rd_len"],
        /// Head adaptive motion: `r_h = [d_1, a_phi_1, l_phi_0]` \[m, rad, rad\]
        /// (0 in the other phases).
        pub r_h: [f64; 3] => ["rh_d1_m", "rh_aphi1_rad", "rh_lphi0_rad"],
        /// Its target `r_hd`, ramped to `[r_w, 0, 0]` \[m, rad, rad\].
        pub r_hd: [f64; 3] => ["rhd_d1_m", "rhd_aphi1_rad", "rhd_lphi0_rad"],
        /// Smallest singular value of the paper's task rows (`H3-tilde`, or
        /// `J_h`) \[1\]; none when there is no task, as in (36) and the
        /// flat-plane phases (an empty cell in a log, `null` in JSON).
        pub sigma_min: Option<f64> => ["sigma_min"],
        /// The damping `lambda^2` the pseudo-inverse applied \[1\]; 0 away
        /// from singularity, at most `dls_max_damping^2`.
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
        /// landing ([`crate::rules::support_governor::MarginTrend`]); otherwise `support_margin`.
        pub governed_margin: Option<f64> => ["governed_margin_m"],
        /// The front tilt: the pitch about the head of the front plane the
        /// model lays the front part on while wheel 1 is over the rear
        /// plane, which keeps wheel 1 above it (the front tilt rule) \[rad\];
        /// 0 where none is needed.
        pub front_tilt: f64 => ["front_tilt_rad"],
        /// When a watchdog stopped the robot \[s\] (the limit watchdog,
        /// [`crate::rules::limit_watchdog`], or the departure watchdog,
        /// [`crate::rules::departure_watchdog`]: `rules` says which): from
        /// then on every command is zero; none while it runs.
        pub halted: Option<f64> => ["halted_at_s"],
        /// When the robot last moved on after a watchdog had stopped it \[s\]
        /// ([`crate::rules::resume`]); none if it never has.
        pub resumed: Option<f64> => ["resumed_at_s"],
        /// Which of the rules this project adds to the paper's law acted
        /// this cycle ([`RulesActed`]; their switches are [`crate::params::Rules`]).
        pub rules: RulesActed => [
            "rule_landing_row",
            "rule_corner_floor",
            "rule_joint_guard",
            "rule_head_floor",
            "rule_overhang_floor",
            "rule_support_governor",
            "rule_front_tilt",
            "rule_rolled_edge",
            "rule_no_lift_while_hanging",
            "rule_limit_watchdog",
            "rule_departure_watchdog",
            "rule_resume",
        ],
    }
}

record! {
    /// Which rules acted in one cycle: one flag a rule of
    /// `controller/src/rules/` (docs/deviations.md), named as its switch in
    /// [`crate::params::Rules`]. A rule acts where it changed the command
    /// from what the paper's law alone would give at that point. A rule a
    /// record does not name did not act (records of older versions read).
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    #[cfg_attr(feature = "serde", derive(Serialize, Deserialize), serde(default))]
    pub struct RulesActed {
        /// The landing row is a row of the straddle task.
        pub landing_row: bool => ["landing_row"],
        /// The corner floor is a row of the straddle task, or set the
        /// rate of `c_psi_1`'s.
        pub corner_floor: bool => ["corner_floor"],
        /// A joint guard's row is in the task (head adaptive motion or straddle).
        pub joint_guard: bool => ["joint_guard"],
        /// The head floor's row is in the head adaptive motion's task.
        pub head_floor: bool => ["head_floor"],
        /// The overhang floor set a pitch joint's rate in the approach.
        pub overhang_floor: bool => ["overhang_floor"],
        /// The support governor slowed or reversed the swing of (46), shifted
        /// its line, or moved the centre of mass in the head adaptive motion.
        pub support_governor: bool => ["support_governor"],
        /// The front tilt is not zero.
        pub front_tilt: bool => ["front_tilt"],
        /// A rolled-edge rule changed the task or the swing's side.
        pub rolled_edge: bool => ["rolled_edge"],
        /// A rear-end transition was held back while the front hangs.
        pub no_lift_while_hanging: bool => ["no_lift_while_hanging"],
        /// The limit watchdog has stopped the robot (every cycle from then on).
        pub limit_watchdog: bool => ["limit_watchdog"],
        /// The departure watchdog has stopped the robot: its head left its
        /// target (every cycle from then on).
        pub departure_watchdog: bool => ["departure_watchdog"],
        /// The robot moved on after a halt this cycle (`rules::resume`).
        pub resume: bool => ["resume"],
    }
}

impl Cells for RulesActed {
    fn write(&self, out: &mut Vec<String>) {
        self.write_cells(out);
    }
    fn read(&mut self, cells: &mut dyn Iterator<Item = &str>) -> Option<()> {
        self.read_cells(cells)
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
            switched: false,
            w_h: [0.0; 3],
            w_hd: [0.0; 3],
            r: ConnectionVariable::default(),
            r_d: ConnectionVariable::default(),
            r_h: [0.0; 3],
            r_hd: [0.0; 3],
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
            halted: None,
            resumed: None,
            rules: RulesActed::default(),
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
    /// The joint rates to hold until the next cycle, joints 1 to `NJ`
    /// \[rad/s\]; always finite, within the speed limit, and none takes a
    /// joint past `psi_lim` within the cycle.
    pub psi_dot: [f64; NJ],
    /// What the controller did this cycle.
    pub status: Status,
}

impl Cells for Phase {
    fn write(&self, out: &mut Vec<String>) {
        out.push(self.name().to_string());
    }
    fn read(&mut self, cells: &mut dyn Iterator<Item = &str>) -> Option<()> {
        *self = Phase::from_name(cells.next()?)?;
        Some(())
    }
}

/// All three values, then how many mean something.
impl Cells for ConnectionVariable {
    fn write(&self, out: &mut Vec<String>) {
        self.values.write(out);
        self.len.write(out);
    }
    fn read(&mut self, cells: &mut dyn Iterator<Item = &str>) -> Option<()> {
        self.values.read(cells)?;
        self.len.read(cells)
    }
}
