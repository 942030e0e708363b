//! Controller parameters: Table 1 of the paper plus the choices it leaves open.

use kinematics::{Geometry, Redundancy};

/// Every number the controller uses. A scenario file's `[controller]` table
/// deserialises into it (with the crate's `serde` feature; the fields marked
/// optional may be left out); see `scenarios/condition1.toml` for each
/// field's meaning. [`Params::check`] is where every value is validated.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct Params {
    /// Control cycle \[s\] (0.2 in the paper).
    pub dt: f64,
    /// `K_p` of (26): head tracking gains \[1/s\].
    pub k_p: [f64; 3],
    /// `K_c` of (31): connection part gains \[1/s\].
    pub k_c: [f64; 3],
    /// `k_v` of the redundancy term `l = k_v eta^T`.
    pub k_v: f64,
    /// `d_d` \[m\], `d_r` \[m\], `g1`, `g2` of (37)-(39).
    pub d_d: f64,
    pub d_r: f64,
    pub g1: f64,
    pub g2: f64,
    /// `n_c_min`, `n_c_max` of (12), (15).
    pub n_c_min: usize,
    pub n_c_max: usize,
    /// `eps_d` of (14) \[m\] and `eps_psi` of (18) \[rad\].
    pub eps_d: f64,
    pub eps_psi: f64,
    /// Target (46): `v_p` \[m/s\], `A` \[m\], `T` \[s\], `theta_hd` \[rad\].
    pub v_p: f64,
    pub amplitude: f64,
    pub period: f64,
    pub theta_hd: f64,
    /// Time over which a target is interpolated after a switch \[s\].
    pub interpolation_time: f64,
    /// Time over which `k_v` ramps up after a wheel joins the connection part \[s\]
    /// (0: switch on at full strength, as the paper does).
    pub lift_ramp_time: f64,
    /// Head adaptive motion: starts when the head is this close to the edge
    /// (projected, along the rear plane) \[m\]; ends when `|r_h - r_hd|` is within
    /// `ham_tolerance` (metres for `d_1`, radians for the angles) after the interpolation.
    pub ham_start_distance: f64,
    /// `k_v` of the head adaptive motion's redundancy term (0: minimal-norm joint motion).
    pub ham_k_v: f64,
    /// Speed at which the target of `d_1` moves in the head adaptive motion \[m/s\]
    /// (the interpolation lasts at least `interpolation_time`).
    pub ham_speed: f64,
    pub ham_tolerance: [f64; 2],
    /// ... for at least this long \[s\].
    #[cfg_attr(feature = "serde", serde(default))]
    pub ham_settle_time: f64,
    /// Gain of the joint-angle observer (1: use the encoders as they are).
    #[cfg_attr(feature = "serde", serde(default = "one"))]
    pub joint_filter: f64,
    /// For this long after the first measurement \[s\] the controller holds
    /// the joints still while the observer averages the measurements (0: none).
    #[cfg_attr(feature = "serde", serde(default))]
    pub observer_warm_up: f64,
    /// Gain holding the pitch joints of the flat parts at zero \[1/s\].
    pub k_hold: f64,
    /// Pitch joints of the flat parts within this of zero are left alone
    /// \[rad\] (0: always held, as the paper). Under encoder noise the hold
    /// would otherwise move joints that are at zero by the noise.
    #[cfg_attr(feature = "serde", serde(default))]
    pub hold_deadband: f64,
    /// Gain of the head height feedback (0: off, as the paper; README "Bad
    /// input and faults"): while wheel 1 is cantilevered before the edge, the
    /// chain's height error at the head, the difference between where the
    /// estimated joints put the head and the measured head height, is
    /// low-passed with this gain per cycle (the first samples averaged with a
    /// prior of zero) and raises the model's front plane until `i_fe = 2`.
    #[cfg_attr(feature = "serde", serde(default))]
    pub head_feedback: f64,
    /// Support governor (not in the paper): the sideways swing of target
    /// (46) runs at full speed while the predicted support margin is at least
    /// `margin_go` \[m\], stands still at `margin_stop` \[m\], slows
    /// linearly between and runs back below `margin_stop` (full speed back
    /// at `margin_stop - (margin_go - margin_stop)`). `margin_go <=
    /// margin_stop`: a step at `margin_stop`; both -1: never slowed, as the paper.
    /// [`crate::target::SwingClock`] says why.
    #[cfg_attr(feature = "serde", serde(default = "default_margin_go"))]
    pub margin_go: f64,
    #[cfg_attr(feature = "serde", serde(default = "default_margin_stop"))]
    pub margin_stop: f64,
    /// Below `margin_stop` the governor also shifts (46)'s line sideways,
    /// toward the inside of the support's nearest edge, at up to this many
    /// times (46)'s own sideways speed `2 pi A / T` (full speed at
    /// `margin_go - margin_stop` below `margin_stop`); 0: no shift.
    #[cfg_attr(feature = "serde", serde(default = "default_support_shift"))]
    pub support_shift: f64,
    /// While the front-end wheel is cantilevered the governor acts on the
    /// margin predicted for its landing, at most this far ahead \[s\]: the
    /// present margin plus its rate, where falling, times the time the
    /// wheel needs to reach the edge at `v_p`
    /// ([`crate::target::MarginTrend`]). 0: on the present margin.
    #[cfg_attr(feature = "serde", serde(default = "default_margin_lookahead"))]
    pub margin_lookahead: f64,
    /// Lay the front part, from the head adaptive motion until wheel 1
    /// reaches the edge, on the front plane turned about the head as far as
    /// keeps wheel 1 above the rear plane ([`crate::front_tilt`]); false:
    /// on the front plane, as the paper.
    #[cfg_attr(feature = "serde", serde(default = "default_front_tilt"))]
    pub front_tilt: bool,
    /// Damped least squares: damping starts when the smallest singular value
    /// falls below `dls_threshold` and reaches `dls_max_damping` at zero.
    pub dls_threshold: f64,
    pub dls_max_damping: f64,
    /// The values that replace these before a step down (see
    /// [`Params::for_terrain`]); `None`: the same values for every step.
    #[cfg_attr(feature = "serde", serde(default))]
    pub step_down: Option<StepDown>,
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
    pub eps_d: f64,
    pub k_v: f64,
    pub d_d: f64,
    pub d_r: f64,
    pub ham_k_v: f64,
    /// `A` of (46) \[m\]: the head swings less, since the swing bends the
    /// connection part's yaw joints toward their limits while it straddles
    /// the corner, and a step down needs no undulation to climb.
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
            front_tilt: default_front_tilt(),
            dls_threshold: 0.05,
            dls_max_damping: 0.05,
            step_down: None,
        }
    }
}

impl Params {
    /// These parameters with the noise counter-measures on, at the values
    /// measured for the paper's robot under 1 mm / 0.5 deg head pose and
    /// 0.5 deg encoder noise (README "Bad input and faults"): joint-angle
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
    /// ([`crate::approach::is_step_down`]) those of `step_down`, if given;
    /// otherwise these.
    pub fn for_terrain(&self, front: &kinematics::frames::FrontPlane<f64>) -> Params {
        match self.step_down {
            Some(d) if crate::approach::is_step_down(front) => Params {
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
    /// file's `[controller]` table is checked here too).
    pub fn check(&self, geometry: &Geometry) -> Result<(), crate::SetupError> {
        let bad =
            |name: &'static str, reason: String| Err(crate::SetupError::Parameter { name, reason });
        let positive = [
            ("dt", self.dt),
            ("d_d", self.d_d),
            ("d_r", self.d_r),
            ("g1", self.g1),
            ("g2", self.g2),
            ("eps_psi", self.eps_psi),
            ("v_p", self.v_p),
            ("period", self.period),
            ("ham_speed", self.ham_speed),
            ("dls_threshold", self.dls_threshold),
        ]
        .into_iter()
        .chain(self.k_p.map(|k| ("k_p", k)))
        .chain(self.k_c.map(|k| ("k_c", k)))
        .chain(self.ham_tolerance.map(|k| ("ham_tolerance", k)));
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return bad(name, format!("must be finite and positive, found {v}"));
            }
        }
        let non_negative = [
            ("k_v", self.k_v),
            ("amplitude", self.amplitude),
            ("interpolation_time", self.interpolation_time),
            ("lift_ramp_time", self.lift_ramp_time),
            ("ham_k_v", self.ham_k_v),
            ("ham_settle_time", self.ham_settle_time),
            ("k_hold", self.k_hold),
            ("hold_deadband", self.hold_deadband),
            ("observer_warm_up", self.observer_warm_up),
            ("dls_max_damping", self.dls_max_damping),
            ("support_shift", self.support_shift),
            ("margin_lookahead", self.margin_lookahead),
        ];
        for (name, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return bad(name, format!("must be finite and not negative, found {v}"));
            }
        }
        for (name, v) in [
            ("margin_go", self.margin_go),
            ("margin_stop", self.margin_stop),
            ("eps_d", self.eps_d),
            ("theta_hd", self.theta_hd),
            ("ham_start_distance", self.ham_start_distance),
        ] {
            if !v.is_finite() {
                return bad(name, format!("must be finite, found {v}"));
            }
        }
        if let Some(d) = self.step_down {
            // the same rules as the values they replace
            for (name, v, rule) in [
                ("step_down.d_d", d.d_d, "positive"),
                ("step_down.d_r", d.d_r, "positive"),
                ("step_down.k_v", d.k_v, "not negative"),
                ("step_down.ham_k_v", d.ham_k_v, "not negative"),
                ("step_down.amplitude", d.amplitude, "not negative"),
                ("step_down.eps_d", d.eps_d, ""),
            ] {
                let holds = match rule {
                    "positive" => v > 0.0,
                    "not negative" => v >= 0.0,
                    _ => true,
                };
                if !(v.is_finite() && holds) {
                    let and = if rule.is_empty() {
                        String::new()
                    } else {
                        format!(" and {rule}")
                    };
                    return bad(name, format!("must be finite{and}, found {v}"));
                }
            }
        }
        if !(self.joint_filter > 0.0 && self.joint_filter <= 1.0) {
            return bad(
                "joint_filter",
                format!("must be in (0, 1], found {}", self.joint_filter),
            );
        }
        if !(0.0..=1.0).contains(&self.head_feedback) {
            return bad(
                "head_feedback",
                format!("must be in [0, 1], found {}", self.head_feedback),
            );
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

fn default_front_tilt() -> bool {
    true
}

/// The governor's sideways shift: twice (46)'s sideways speed at most.
fn default_support_shift() -> f64 {
    2.0
}

#[cfg(feature = "serde")]
fn one() -> f64 {
    1.0
}
