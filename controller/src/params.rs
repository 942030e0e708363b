//! Controller parameters: Table 1 of the paper plus the choices it leaves open.

use kinematics::range::Range;
use kinematics::{Geometry, Redundancy};
use std::f64::consts::TAU;

/// Every number the controller uses, in the manner of rapier's
/// `IntegrationParameters`: each field says its unit, the range
/// [`Params::check`] accepts (the one validator; a scenario file's
/// `[controller]` table is checked there too) and its value in
/// [`Params::condition1`] (Table 1 of the paper, condition 1, with this
/// project's choices where the paper leaves them open). A scenario file's
/// `[controller]` table deserialises into it (feature `serde`); a field
/// with a serde default may be left out of the file, every other one must
/// be given.
///
/// The constants a rule draws its line with (the floors' horizon and
/// height, the joint guard's share of `psi_lim`) are not fields: they are
/// documented beside the rule in [`crate::rules`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct Params {
    /// Control cycle: the time a command is held \[s\]; 0.001 to 1 (and at
    /// most a tenth of a scenario's run); 0.2 (the paper's). The step-down and family scenarios use 0.05.
    pub dt: f64,
    /// `K_p` of (26): the head tracking gains on `x`, `y` and heading
    /// \[1/s\]; each in (0, 2 / dt] (a discrete loop's error grows past it); `[1, 1, 1]`.
    #[cfg_attr(feature = "serde", serde(deserialize_with = "kinematics::file::exact"))]
    pub k_p: [f64; 3],
    /// `K_c` of (31): the connection part's gains on `d`, `a_phi`, `l_phi`
    /// \[1/s\]; each in (0, 2 / dt]; `[1, 1, 1]`.
    #[cfg_attr(feature = "serde", serde(deserialize_with = "kinematics::file::exact"))]
    pub k_c: [f64; 3],
    /// `k_v` of the redundancy term `l = k_v eta^T` (37)-(39) while
    /// straddling \[1\]; 0 to 100; 3.
    pub k_v: f64,
    /// `d_d` of (37): the height a lifted wheel is driven to \[m\]; (0, 10]; 0.272.
    pub d_d: f64,
    /// `d_r` of (38): the height over which the lifting term acts \[m\];
    /// (0, 10]; 0.272.
    pub d_r: f64,
    /// `g1` of (39): the weight of the joint-limit term \[1\]; (0, 100]; 0.7.
    pub g1: f64,
    /// `g2` of (39): the weight of the lifting term \[1\]; (0, 100]; 0.3.
    pub g2: f64,
    /// `n_c_min` of (15): the fewest wheels of the connection part \[1\];
    /// 2 to `n_c_max`; 3.
    pub n_c_min: usize,
    /// `n_c_max` of (12): the most wheels of the connection part \[1\];
    /// must equal the robot file's `max_connection_wheels` (the kinematics
    /// are generated up to it); 4.
    pub n_c_max: usize,
    /// `eps_d` of (14): how far past the edge a wheel must be before it is
    /// lowered \[m\]; -1 to 1 (negative: behind the edge, before a step down);
    /// 0.06 (the paper's 0.029 passed fewer families).
    pub eps_d: f64,
    /// `eps_psi` of (18): how close to zero `c_psi_1` must be to end a
    /// front-end transition \[rad\]; (0, 0.5]; 1 degree.
    pub eps_psi: f64,
    /// `v_p` of target (46): the head's forward speed \[m/s\]; (0, 1]; 0.01.
    pub v_p: f64,
    /// `A` of target (46): the sideways swing's amplitude \[m\]; 0 to 10; 0.25.
    pub amplitude: f64,
    /// `T` of target (46): the sideways swing's period \[s\]; (0, 1e5]; 90.
    pub period: f64,
    /// `theta_hd` of target (46): the head's heading on the front plane
    /// \[rad\]; -2 pi to 2 pi; pi.
    pub theta_hd: f64,
    /// Time over which a new target is interpolated from the value at a
    /// switch \[s\]; 0 to 1e4; 2.5.
    pub interpolation_time: f64,
    /// Time over which `k_v` ramps up after a wheel joins or leaves the
    /// connection part \[s\]; 0 to 1e4; 0 (at full strength at once, as the paper).
    pub lift_ramp_time: f64,
    /// The head adaptive motion starts when the head is this close to the
    /// edge, measured along the rear plane \[m\]; -1 to 1; 0.025.
    pub ham_start_distance: f64,
    /// `k_v` of the head adaptive motion's lifting term (the joint-limit
    /// term is off there) \[1\]; 0 to 100 (0: minimal-norm joint motion); 0.5.
    pub ham_k_v: f64,
    /// Speed at which the target of `d_1` moves in the head adaptive
    /// motion \[m/s\]; (0, 1]; 0.01 (the interpolation lasts at least
    /// `interpolation_time`).
    pub ham_speed: f64,
    /// The head adaptive motion ends when `r_h` is this close to its target
    /// after the interpolation: `d_1` \[m\], in (0, 0.1], and the two angles
    /// \[rad\], in (0, 0.5]; `[0.001, 0.5 degree]`.
    #[cfg_attr(feature = "serde", serde(deserialize_with = "kinematics::file::exact"))]
    pub ham_tolerance: [f64; 2],
    /// ... and has stayed that close for this long \[s\]; 0 to 1e4; 0 (serde
    /// default 0).
    #[cfg_attr(feature = "serde", serde(default))]
    pub ham_settle_time: f64,
    /// Gain of the joint-angle observer per cycle \[1\]; in (0, 1] (1: the
    /// encoders as they are); 1 (serde default 1; 0.005 under encoder noise).
    #[cfg_attr(feature = "serde", serde(default = "one"))]
    pub joint_filter: f64,
    /// For this long after the first measurement the joints are held
    /// still while the observer averages the measurements \[s\]; 0 to 1e4
    /// (0: none); 0 (serde default 0; 5 under encoder noise).
    #[cfg_attr(feature = "serde", serde(default))]
    pub observer_warm_up: f64,
    /// Gain holding the flat parts' pitch joints at zero \[1/s\]; 0 to 2 / dt; 1.
    pub k_hold: f64,
    /// Pitch joints of the flat parts within this of zero are left alone
    /// \[rad\]; 0 to 0.5 (0: always held, as the paper); 0 (serde default 0;
    /// 0.005 under encoder noise, where the hold would otherwise move joints
    /// that are at zero by the noise).
    #[cfg_attr(feature = "serde", serde(default))]
    pub hold_deadband: f64,
    /// Gain of the head height feedback per cycle \[1\]; in \[0, 1\] (0: off,
    /// as the paper); 0 (serde default 0; 0.1 under encoder noise). While
    /// wheel 1 is cantilevered before the edge, the chain's height error at
    /// the head (where the estimated joints put the head against the
    /// measured head height) is low-passed with this gain and raises the
    /// model's front plane until `i_fe = 2` (docs/faults.md).
    #[cfg_attr(feature = "serde", serde(default))]
    pub head_feedback: f64,
    /// Support governor (`rules::support_governor`): the sideways swing of
    /// (46) runs at full speed while the predicted support margin is at
    /// least this \[m\]; -1 to 1; 0.06 (serde default). `margin_go <=
    /// margin_stop` makes the slowing a step at `margin_stop`.
    #[cfg_attr(feature = "serde", serde(default = "default_margin_go"))]
    pub margin_go: f64,
    /// Support governor: the swing stands still at this predicted margin,
    /// slows linearly from `margin_go`, and runs back below it (full speed
    /// back at `margin_stop - (margin_go - margin_stop)`) \[m\]; -1 to 1; 0.03
    /// (serde default).
    #[cfg_attr(feature = "serde", serde(default = "default_margin_stop"))]
    pub margin_stop: f64,
    /// Support governor: below `margin_stop`, (46)'s line also shifts
    /// sideways toward the inside of the support's nearest edge at up to
    /// this many times (46)'s own sideways speed `2 pi A / T` (full at
    /// `margin_go - margin_stop` below `margin_stop`) \[1\]; 0 to 100 (0: no
    /// shift); 2 (serde default).
    #[cfg_attr(feature = "serde", serde(default = "default_support_shift"))]
    pub support_shift: f64,
    /// Support governor: while the front-end wheel is cantilevered it acts
    /// on the margin predicted for the landing, at most this far ahead: the
    /// present margin plus its rate, where falling, times the time the
    /// wheel needs to reach the edge at `v_p`
    /// ([`crate::rules::support_governor::MarginTrend`]) \[s\]; 0 to 1e4 (0: on the
    /// present margin); 5 (serde default).
    #[cfg_attr(feature = "serde", serde(default = "default_margin_lookahead"))]
    pub margin_lookahead: f64,
    /// Which of the rules this project adds to the paper's law are on: a
    /// scenario file's `[controller.rules]` table; every rule on (serde
    /// default [`Rules::ALL`]).
    #[cfg_attr(feature = "serde", serde(default))]
    pub rules: Rules,
    /// Damped least squares: the damping starts where the task matrix's
    /// smallest singular value falls below this \[1\]; (0, 10]; 0.05.
    pub dls_threshold: f64,
    /// Damped least squares: the damping `lambda` reached at a singular
    /// value of zero (`lambda^2 = lambda_max^2 (1 - (sigma / threshold)^2)`
    /// below the threshold) \[1\]; 0 to 10; 0.05.
    pub dls_max_damping: f64,
    /// The values that replace some of these before a step down
    /// ([`Params::for_terrain`]); `None` (serde default): the same values
    /// for every step.
    #[cfg_attr(feature = "serde", serde(default))]
    pub step_down: Option<StepDown>,
}

/// The switches of the rules this project adds to the paper's law (in the
/// manner of MuJoCo's disable flags: one flag a rule, every rule on by
/// default; `false` leaves the paper's law as it is at that point). Each
/// rule is one file of `controller/src/rules/` and one section of
/// `docs/deviations.md`; [`crate::RulesActed`] says which acted in a cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Deserialize),
    serde(default, deny_unknown_fields)
)]
pub struct Rules {
    /// `c_psi_1` held at or below zero while the front-end wheel comes to
    /// the edge (`rules::landing_row`).
    pub landing_row: bool,
    /// The connection part's centre line kept `r_w` above the terrain and
    /// the edge's corner (`rules::corner_floor`).
    pub corner_floor: bool,
    /// No joint driven past 0.9 `psi_lim`, in the head adaptive motion and
    /// while straddling (`rules::joint_guard`).
    pub joint_guard: bool,
    /// The head kept 1 mm above resting on the rear plane in the head
    /// adaptive motion (`rules::head_floor`).
    pub head_floor: bool,
    /// Before a step down, wheel 1 and the head kept above the lower plane
    /// they overhang (`rules::overhang_floor`).
    pub overhang_floor: bool,
    /// The sideways swing of (46) slowed, and its line shifted, while the
    /// predicted support margin is small; in the head adaptive motion the
    /// centre of mass moved inward (`rules::support_governor`).
    pub support_governor: bool,
    /// The model's front plane turned about the head so that wheel 1 stays
    /// above the rear plane until it reaches the edge (`rules::front_tilt`).
    pub front_tilt: bool,
    /// On an edge whose step changes sign along it: the swing of (46) to
    /// `-y_f` first, the corner floor over the extension below the rear
    /// plane, the head floor's `d_1` no lower than its ramp
    /// (`rules::rolled_edge`).
    pub rolled_edge: bool,
    /// No rear-end transition while the front-end wheel hangs before the
    /// edge with three or more connection wheels (`rules::no_lift_while_hanging`).
    pub no_lift_while_hanging: bool,
    /// The robot stopped once the joint limits have bound the command
    /// without a break for 5 s (`rules::limit_watchdog`).
    pub limit_watchdog: bool,
    /// The robot stopped once the head has been more than 0.1 m from its
    /// target for 2 s (`rules::departure_watchdog`).
    pub departure_watchdog: bool,
    /// After a watchdog's halt, the robot moves on once it has stood still
    /// for 2 s with the predicted support margin at least `margin_go`, its
    /// head's target moved through the head; at most three times a run
    /// (`rules::resume`).
    pub resume: bool,
}

impl Rules {
    /// Every rule on: the default.
    pub const ALL: Rules = Rules {
        landing_row: true,
        corner_floor: true,
        joint_guard: true,
        head_floor: true,
        overhang_floor: true,
        support_governor: true,
        front_tilt: true,
        rolled_edge: true,
        no_lift_while_hanging: true,
        limit_watchdog: true,
        departure_watchdog: true,
        resume: true,
    };

    /// Every rule off: the paper's law alone.
    pub const NONE: Rules = Rules {
        landing_row: false,
        corner_floor: false,
        joint_guard: false,
        head_floor: false,
        overhang_floor: false,
        support_governor: false,
        front_tilt: false,
        rolled_edge: false,
        no_lift_while_hanging: false,
        limit_watchdog: false,
        departure_watchdog: false,
        resume: false,
    };
}

impl Default for Rules {
    fn default() -> Self {
        Rules::ALL
    }
}

/// What differs before a step down: a scenario file's
/// `[controller.step_down]` table. A wheel must be well past the edge
/// before it is lowered (`eps_d < 0`) so the link behind it can pass over
/// the rear plane's corner, and the lifted wheels are held lower and more
/// firmly (`d_d`, `d_r`, `k_v`): the lower plane is under them, not ahead.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct StepDown {
    /// Replaces [`Params::eps_d`] \[m\]; -1 to 1; -0.14 in
    /// `scenarios/paper_any.toml` (the wheel lowered 14 cm past the edge).
    pub eps_d: f64,
    /// Replaces [`Params::k_v`] \[1\]; 0 to 100; 6 in `scenarios/paper_any.toml`.
    pub k_v: f64,
    /// Replaces [`Params::d_d`] \[m\]; (0, 10]; 0.1 in `scenarios/paper_any.toml`.
    pub d_d: f64,
    /// Replaces [`Params::d_r`] \[m\]; (0, 10]; 0.1 in `scenarios/paper_any.toml`.
    pub d_r: f64,
    /// Replaces [`Params::ham_k_v`] \[1\]; 0 to 100; 1 in `scenarios/paper_any.toml`.
    pub ham_k_v: f64,
    /// Replaces [`Params::amplitude`], `A` of (46) \[m\]; 0 to 10; 0.1 in
    /// `scenarios/paper_any.toml`: the head swings less, since the swing
    /// bends the connection part's yaw joints toward their limits while it
    /// straddles the corner, and a step down needs no undulation to climb.
    pub amplitude: f64,
}

impl Params {
    /// Table 1, condition 1, with this project's choices where the paper
    /// leaves them open or where the families of terrains measured better
    /// (`eps_d`): `scenarios/condition1.toml`'s `[controller]` table.
    pub fn condition1() -> Params {
        Params {
            dt: 0.2,
            k_p: [1.0; 3],
            k_c: [1.0; 3],
            k_v: 3.0,
            d_d: 0.272,
            d_r: 0.272,
            g1: 0.7,
            g2: 0.3,
            n_c_min: 3,
            n_c_max: 4,
            eps_d: 0.06,
            eps_psi: std::f64::consts::PI / 180.0,
            v_p: 0.01,
            amplitude: 0.25,
            period: 90.0,
            theta_hd: std::f64::consts::PI,
            interpolation_time: 2.5,
            lift_ramp_time: 0.0,
            ham_start_distance: 0.025,
            ham_k_v: 0.5,
            ham_speed: 0.01,
            ham_tolerance: [0.001, 0.5f64.to_radians()],
            ham_settle_time: 0.0,
            joint_filter: 1.0,
            observer_warm_up: 0.0,
            k_hold: 1.0,
            hold_deadband: 0.0,
            head_feedback: 0.0,
            margin_go: default_margin_go(),
            margin_stop: default_margin_stop(),
            support_shift: default_support_shift(),
            margin_lookahead: default_margin_lookahead(),
            rules: Rules::ALL,
            dls_threshold: 0.05,
            dls_max_damping: 0.05,
            step_down: None,
        }
    }
}

impl Params {
    /// These parameters with the noise counter-measures on, at the values
    /// measured for the paper's robot under 1 mm / 0.5 deg head pose and
    /// 0.5 deg encoder noise (docs/faults.md): joint-angle
    /// observer 0.005, 5 s warm-up, pitch-hold deadband 0.005 rad, head
    /// height feedback 0.1.
    pub fn with_noise_counter_measures(self) -> Params {
        Params {
            joint_filter: 0.005,
            observer_warm_up: 5.0,
            hold_deadband: 0.005,
            head_feedback: 0.1,
            ..self
        }
    }

    /// Rate holding a flat part's pitch joint at zero: `-k_hold psi`, but
    /// none within `hold_deadband` of zero.
    pub fn hold_rate(&self, psi: f64) -> f64 {
        if psi.abs() <= self.hold_deadband {
            0.0
        } else {
            -self.k_hold * (psi - self.hold_deadband * psi.signum())
        }
    }

    /// The values in use on the terrain of `front`: before a step down
    /// ([`crate::terrain::is_step_down`]) those of `step_down`, if given;
    /// otherwise these.
    pub fn for_terrain(&self, front: &kinematics::frames::FrontPlane<f64>) -> Params {
        match self.step_down {
            Some(d) if crate::terrain::is_step_down(front) => Params {
                eps_d: d.eps_d,
                k_v: d.k_v,
                d_d: d.d_d,
                d_r: d.d_r,
                ham_k_v: d.ham_k_v,
                amplitude: d.amplitude,
                ..*self
            },
            _ => *self,
        }
    }

    /// `d_d`, `d_r`, `g1`, `g2` as the kinematics take them.
    pub fn redundancy(&self) -> Redundancy {
        Redundancy {
            d_d: self.d_d,
            d_r: self.d_r,
            g1: self.g1,
            g2: self.g2,
        }
    }

    /// Refuse parameters the controller cannot run with on a robot of
    /// `geometry`: the only validator of controller values (a scenario
    /// file's `[controller]` table is checked here too). Each value must
    /// lie in its range of [`Params::ranges`].
    pub fn check(&self, geometry: &Geometry) -> Result<(), crate::error::SetupError> {
        let bad = |name: &'static str, reason: String| {
            Err(crate::error::SetupError::Parameter { name, reason })
        };
        for (name, values, range) in self.ranges() {
            if let Err(reason) = range.check_each(values) {
                return bad(name, reason);
            }
        }
        if let Some(d) = self.step_down {
            d.check()?;
        }
        if self.n_c_max != geometry.max_connection_wheels {
            return bad(
                "n_c_max",
                format!(
                    "must equal the robot file's max_connection_wheels = {} (the kinematics were generated up to it), found {}",
                    geometry.max_connection_wheels, self.n_c_max
                ),
            );
        }
        if self.n_c_min < 2 || self.n_c_min > self.n_c_max {
            return bad(
                "n_c_min",
                format!(
                    "must be from 2 to n_c_max = {}, found {}",
                    self.n_c_max, self.n_c_min
                ),
            );
        }
        Ok(())
    }
}

// The ranges of the controller's settings. They bound what makes sense
// physically for a robot of metres, not the values tuned for the paper's.

/// A height or length the law drives to or acts over \[m\].
const HEIGHT: Range = Range::above(0.0, 10.0, "m");
/// A distance along the ground that may lie on either side of the edge \[m\].
const OFFSET: Range = Range::closed(-1.0, 1.0, "m");
/// A sideways amplitude \[m\].
const AMPLITUDE: Range = Range::closed(0.0, 10.0, "m");
/// A weight of the redundancy terms (37)-(39) \[1\].
const WEIGHT: Range = Range::closed(0.0, 100.0, "");
/// A duration a law ramps, waits or looks ahead over \[s\].
const DURATION: Range = Range::closed(0.0, 1e4, "s");
/// A speed of the head or of a target \[m/s\].
const SPEED: Range = Range::above(0.0, 1.0, "m/s");
/// A per-cycle gain \[1\].
const SHARE: Range = Range::closed(0.0, 1.0, "");

impl Params {
    /// Each setting's allowed range, with its name as a file writes it.
    /// A tracking gain `k` of the discrete loop `e <- (1 - k dt) e` must
    /// keep `k dt <= 2` (beyond, the error grows every cycle), so the gains'
    /// range is `(0, 2 / dt]`.
    #[rustfmt::skip] // a table: one setting a line
    pub fn ranges(&self) -> [(&'static str, &[f64], Range); 33] {
        use std::slice::from_ref as one;
        let cycle = Range::closed(1e-3, 1.0, "s");
        let dt = if cycle.contains(self.dt) { self.dt } else { 1.0 };
        let gain = Range::above(0.0, 2.0 / dt, "1/s (at most 2 / dt)");
        [
            ("dt", one(&self.dt), cycle),
            ("k_p", &self.k_p, gain),
            ("k_c", &self.k_c, gain),
            ("k_v", one(&self.k_v), WEIGHT),
            ("d_d", one(&self.d_d), HEIGHT),
            ("d_r", one(&self.d_r), HEIGHT),
            ("g1", one(&self.g1), Range::above(0.0, 100.0, "")),
            ("g2", one(&self.g2), Range::above(0.0, 100.0, "")),
            ("eps_d", one(&self.eps_d), OFFSET),
            ("eps_psi", one(&self.eps_psi), Range::above(0.0, 0.5, "rad")),
            ("v_p", one(&self.v_p), SPEED),
            ("amplitude", one(&self.amplitude), AMPLITUDE),
            ("period", one(&self.period), Range::above(0.0, 1e5, "s")),
            ("theta_hd", one(&self.theta_hd), Range::closed(-TAU, TAU, "rad")),
            ("interpolation_time", one(&self.interpolation_time), DURATION),
            ("lift_ramp_time", one(&self.lift_ramp_time), DURATION),
            ("ham_start_distance", one(&self.ham_start_distance), OFFSET),
            ("ham_k_v", one(&self.ham_k_v), WEIGHT),
            ("ham_speed", one(&self.ham_speed), SPEED),
            ("ham_tolerance", &self.ham_tolerance[..1], Range::above(0.0, 0.1, "m")),
            ("ham_tolerance", &self.ham_tolerance[1..], Range::above(0.0, 0.5, "rad")),
            ("ham_settle_time", one(&self.ham_settle_time), DURATION),
            ("joint_filter", one(&self.joint_filter), Range::above(0.0, 1.0, "")),
            ("observer_warm_up", one(&self.observer_warm_up), DURATION),
            ("k_hold", one(&self.k_hold), Range::closed(0.0, 2.0 / dt, "1/s (at most 2 / dt)")),
            ("hold_deadband", one(&self.hold_deadband), Range::closed(0.0, 0.5, "rad")),
            ("head_feedback", one(&self.head_feedback), SHARE),
            ("margin_go", one(&self.margin_go), OFFSET),
            ("margin_stop", one(&self.margin_stop), OFFSET),
            ("support_shift", one(&self.support_shift), Range::closed(0.0, 100.0, "")),
            ("margin_lookahead", one(&self.margin_lookahead), DURATION),
            ("dls_threshold", one(&self.dls_threshold), Range::above(0.0, 10.0, "")),
            ("dls_max_damping", one(&self.dls_max_damping), Range::closed(0.0, 10.0, "")),
        ]
    }
}

impl StepDown {
    /// Refuse values the controller cannot run with: the same ranges as
    /// the [`Params`] fields they replace.
    pub fn check(&self) -> Result<(), crate::error::SetupError> {
        let d = self;
        for (name, v, range) in [
            ("step_down.d_d", d.d_d, HEIGHT),
            ("step_down.d_r", d.d_r, HEIGHT),
            ("step_down.k_v", d.k_v, WEIGHT),
            ("step_down.ham_k_v", d.ham_k_v, WEIGHT),
            ("step_down.amplitude", d.amplitude, AMPLITUDE),
            ("step_down.eps_d", d.eps_d, OFFSET),
        ] {
            range
                .check(v)
                .map_err(|reason| crate::error::SetupError::Parameter { name, reason })?;
        }
        Ok(())
    }
}

/// The support governor's defaults \[m\]: the swing stands still 30 mm
/// inside the support's edge, three times the 10 mm the runs are judged on
/// (the margin goes on falling while the head advances to the edge), runs
/// back below that (at full speed at 0 mm) and at full speed from 60 mm.
fn default_margin_go() -> f64 {
    0.06
}

fn default_margin_stop() -> f64 {
    0.03
}

/// The governor's look ahead: the time the front-end wheel takes over its
/// last 5 cm to the edge at Table 1's `v_p` of 1 cm/s.
fn default_margin_lookahead() -> f64 {
    5.0
}

/// The governor's sideways shift: twice (46)'s sideways speed at most.
fn default_support_shift() -> f64 {
    2.0
}

#[cfg(feature = "serde")]
fn one() -> f64 {
    1.0
}
