//! The verdict on a run: each bar the scenario states, passed or failed.
//!
//! The bars are the README's: for the kinematic simulation (`run`, `sweep`)
//! clearance at least -1 mm, head RMS under 5 mm and 1 deg after the head
//! adaptive motion, `r` within 1 mm and 0.5 deg before every switch; for a
//! physics plant's record (`report`) clearance at least -2 mm, head RMS at
//! most 5 mm and max at most 20 mm, no link housing on the terrain; for both
//! the robot on the front plane, whole, at the end, no joint limit bound, and
//! the centre of mass at least 10 mm inside the support of the loaded wheels,
//! never tipped. A scenario file's optional `[bars]` (kinematic) and
//! `[physics_bars]` tables change any of them.

use super::metrics::Metrics;
use serde::Deserialize;

/// The bars a run is judged by (SI units; `f64::INFINITY` where one does not apply).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Bars {
    /// Smallest clearance allowed \[m\] (negative: penetration).
    pub clearance: f64,
    /// Largest head RMS and max error after the head adaptive motion \[m\].
    pub head_rms: f64,
    pub head_max: f64,
    /// Largest heading RMS error \[rad\].
    pub heading_rms: f64,
    /// `r` before every switch: largest distance \[m\] and angle \[rad\] error.
    pub r_distance: f64,
    pub r_angle: f64,
    /// Smallest support margin \[m\].
    pub support_margin: f64,
    /// Least normal load on a wheel pair the scheme rests \[N\]: a wheel
    /// the scheme relies on to push must press on the ground
    /// (`-f64::INFINITY`: no bar, as for a plant that reports no loads).
    pub rested_load: f64,
    /// Link housings may not touch the terrain.
    pub no_housing: bool,
}

impl Bars {
    /// The kinematic simulation's bars.
    pub fn kinematic() -> Bars {
        Bars {
            clearance: -1e-3,
            head_rms: 5e-3,
            head_max: f64::INFINITY,
            heading_rms: 1f64.to_radians(),
            r_distance: 1e-3,
            r_angle: 0.5f64.to_radians(),
            support_margin: 0.010,
            rested_load: f64::NEG_INFINITY,
            no_housing: true,
        }
    }

    /// A physics plant's bars.
    pub fn physics() -> Bars {
        Bars {
            clearance: -2e-3,
            head_rms: 5e-3,
            head_max: 20e-3,
            heading_rms: f64::INFINITY,
            r_distance: f64::INFINITY,
            r_angle: f64::INFINITY,
            support_margin: 0.010,
            rested_load: RESTED_LOAD,
            no_housing: true,
        }
    }
}

/// The physics bar on the least load of a rested wheel pair \[N\]: a quarter
/// of what each of the paper's nine pairs carries on level ground (its 2.1 kg
/// over nine pairs, about 2.3 N), so that a pair the scheme counts on to
/// push and to hold the support can.
pub const RESTED_LOAD: f64 = 0.5;

/// A scenario file's `[bars]` or `[physics_bars]`: any bar changed, in the
/// units of the summary (mm, deg).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BarsFile {
    pub clearance_mm: Option<f64>,
    pub head_rms_mm: Option<f64>,
    pub head_max_mm: Option<f64>,
    pub heading_rms_deg: Option<f64>,
    pub r_distance_mm: Option<f64>,
    pub r_angle_deg: Option<f64>,
    pub support_margin_mm: Option<f64>,
    pub rested_load_n: Option<f64>,
    pub no_housing: Option<bool>,
}

impl BarsFile {
    /// `defaults` with this file's changes.
    pub fn over(&self, defaults: Bars) -> Bars {
        let mm = |v: Option<f64>, d: f64| v.map_or(d, |x| x * 1e-3);
        let deg = |v: Option<f64>, d: f64| v.map_or(d, f64::to_radians);
        Bars {
            clearance: mm(self.clearance_mm, defaults.clearance),
            head_rms: mm(self.head_rms_mm, defaults.head_rms),
            head_max: mm(self.head_max_mm, defaults.head_max),
            heading_rms: deg(self.heading_rms_deg, defaults.heading_rms),
            r_distance: mm(self.r_distance_mm, defaults.r_distance),
            r_angle: deg(self.r_angle_deg, defaults.r_angle),
            support_margin: mm(self.support_margin_mm, defaults.support_margin),
            rested_load: self.rested_load_n.unwrap_or(defaults.rested_load),
            no_housing: self.no_housing.unwrap_or(defaults.no_housing),
        }
    }

    /// Refuse a bar that is not a number (infinite is allowed: no bar).
    pub fn check(&self, table: &'static str) -> Result<(), (String, String)> {
        for (key, v) in [
            ("clearance_mm", self.clearance_mm),
            ("head_rms_mm", self.head_rms_mm),
            ("head_max_mm", self.head_max_mm),
            ("heading_rms_deg", self.heading_rms_deg),
            ("r_distance_mm", self.r_distance_mm),
            ("r_angle_deg", self.r_angle_deg),
            ("support_margin_mm", self.support_margin_mm),
            ("rested_load_n", self.rested_load_n),
        ] {
            if v.is_some_and(f64::is_nan) {
                return Err((
                    format!("{table}.{key}"),
                    "must be a number, found nan".into(),
                ));
            }
        }
        Ok(())
    }
}

/// The bars' names in the order [`judge`] checks them.
pub const BAR_ORDER: [&str; 10] = [
    "crossed",
    "clearance",
    "head_error",
    "heading_error",
    "r_at_switch",
    "joint_limit",
    "support",
    "rested_load",
    "housing",
    "finite",
];

/// What a bar said of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    Pass,
    Fail,
    /// Nothing to judge: the bar is none for this plant, or the run never
    /// reached what it measures (no cycle after the head adaptive motion, no
    /// switch). Neither a pass nor a failure; the detail says why.
    NotApplicable,
}

/// One bar's result: its name, its outcome, and what was measured against what.
#[derive(Clone, Debug, PartialEq)]
pub struct Check {
    pub bar: &'static str,
    pub outcome: Outcome,
    pub detail: String,
}

/// Every bar's result.
#[derive(Clone, Debug, PartialEq)]
pub struct Verdict {
    pub checks: Vec<Check>,
}

impl Verdict {
    /// No bar failed (a bar with nothing to judge neither passes nor fails).
    pub fn passed(&self) -> bool {
        self.checks.iter().all(|c| c.outcome != Outcome::Fail)
    }

    /// The names of the bars that failed.
    pub fn failed(&self) -> Vec<&'static str> {
        self.checks
            .iter()
            .filter(|c| c.outcome == Outcome::Fail)
            .map(|c| c.bar)
            .collect()
    }

    /// One line per bar and the overall verdict, for the summary.
    pub fn text(&self) -> String {
        let mut s = String::from("verdict:\n");
        for c in &self.checks {
            let mark = match c.outcome {
                Outcome::Pass => "PASS",
                Outcome::Fail => "FAIL",
                Outcome::NotApplicable => "n/a ",
            };
            s += &format!("  {mark} {}: {}\n", c.bar, c.detail);
        }
        if self.passed() {
            let na: Vec<&str> = self
                .checks
                .iter()
                .filter(|c| c.outcome == Outcome::NotApplicable)
                .map(|c| c.bar)
                .collect();
            if na.is_empty() {
                s += "PASS: every bar holds\n";
            } else {
                s += &format!("PASS: every bar holds (n/a: {})\n", na.join(", "));
            }
        } else {
            s += &format!("FAIL: {}\n", self.failed().join(", "));
        }
        s
    }
}

/// `x` against a bar `limit`: "none" where the bar does not apply.
fn limit_text(limit: f64, scale: f64, unit: &str) -> String {
    if limit.is_finite() {
        format!("{:.2} {unit}", limit * scale)
    } else {
        "none".into()
    }
}

/// A bar's outcome: `held` judged, or nothing to judge (`None`).
fn outcome(held: Option<bool>) -> Outcome {
    match held {
        Some(true) => Outcome::Pass,
        Some(false) => Outcome::Fail,
        None => Outcome::NotApplicable,
    }
}

/// Judge a run's figures (`ended`: how its log ended) by `bars`.
pub fn judge(m: &Metrics, ended: &str, bars: &Bars, joint_limit: f64) -> Verdict {
    let mut checks = Vec::new();
    let mut check = |bar: &'static str, held: Option<bool>, detail: String| {
        checks.push(Check {
            bar,
            outcome: outcome(held),
            detail,
        })
    };
    let crossed = ended == "complete" && m.reached_front_at.is_some() && m.all_on_front_at_end;
    let yes = |b: bool| if b { "yes" } else { "no" };
    check(
        "crossed",
        Some(crossed),
        format!(
            "reached the front plane {}, whole robot on it at the end {}, run {}",
            yes(m.reached_front_at.is_some()),
            yes(m.all_on_front_at_end),
            ended
        ),
    );
    let (held, detail) = if m.min_clearance.is_finite() {
        (
            Some(m.min_clearance >= bars.clearance),
            format!(
                "{:.2} mm, bar {}",
                m.min_clearance * 1e3,
                limit_text(bars.clearance, 1e3, "mm")
            ),
        )
    } else {
        (None, "no cycle with a finite pose was logged".into())
    };
    check("clearance", held, detail);
    tracking_checks(m, bars, &mut check);
    let (held, detail) = if m.cycles == 0 {
        (None, "no cycle was logged".to_string())
    } else {
        (
            Some(
                m.angle_limited_cycles == 0
                    && m.joint_stop_cycles == 0
                    && m.max_joint_angle <= joint_limit + 1e-9,
            ),
            format!(
                "largest joint {:.3} rad (limit {joint_limit:.3}), angle limit bound {} cycles, hard stop {} cycles",
                m.max_joint_angle, m.angle_limited_cycles, m.joint_stop_cycles
            ),
        )
    };
    check("joint_limit", held, detail);
    support_checks(m, bars, &mut check);
    if bars.no_housing {
        check(
            "housing",
            Some(m.housing_cycles == 0),
            format!(
                "{} cycles with a link housing on the terrain",
                m.housing_cycles
            ),
        );
    }
    check(
        "finite",
        Some(m.all_finite),
        format!("every logged value finite: {}", yes(m.all_finite)),
    );
    Verdict { checks }
}

type CheckFn<'a> = dyn FnMut(&'static str, Option<bool>, String) + 'a;

/// The support bars: the margin of the centre of mass inside the loaded
/// wheels' support (no loaded pair at all fails it), and the least load
/// on a pair the scheme rests.
fn support_checks(m: &Metrics, bars: &Bars, check: &mut CheckFn<'_>) {
    let tipped = m.tipped_cycles.max(m.tipping_cycles);
    let (held, detail) = if m.min_support_margin == f64::NEG_INFINITY {
        (
            Some(false),
            format!(
                "fewer than two wheel pairs carried load in some cycle; tipped {tipped} cycles"
            ),
        )
    } else if m.min_support_margin.is_finite() {
        (
            Some(m.min_support_margin >= bars.support_margin && tipped == 0),
            format!(
                "smallest margin {:.1} mm (bar {}), tipped {tipped} cycles",
                m.min_support_margin * 1e3,
                limit_text(bars.support_margin, 1e3, "mm"),
            ),
        )
    } else {
        (None, "no cycle's support was computed".into())
    };
    check("support", held, detail);
    let (held, detail) = if bars.rested_load == f64::NEG_INFINITY {
        (None, "no bar for this plant".to_string())
    } else if m.least_rested_load.is_nan() {
        (None, "this plant reports no wheel loads".into())
    } else {
        (
            Some(m.least_rested_load >= bars.rested_load),
            format!(
                "least load on a pair the scheme rests {:.2} N (wheel {} at t = {:.1} s), bar {:.2} N",
                m.least_rested_load,
                m.least_rested_load_wheel,
                m.least_rested_load_t,
                bars.rested_load
            ),
        )
    };
    check("rested_load", held, detail);
}

/// The tracking bars: the head after the head adaptive motion, and `r`
/// before every switch.
fn tracking_checks(m: &Metrics, bars: &Bars, check: &mut CheckFn<'_>) {
    let tracked = m.tracking_cycles > 0;
    let none = "no cycle after the head adaptive motion: nothing tracked".to_string();
    let (held, detail) = if tracked {
        (
            Some(m.tracking_rms < bars.head_rms && m.tracking_max <= bars.head_max),
            format!(
                "RMS {:.2} mm (bar {}), max {:.2} mm (bar {})",
                m.tracking_rms * 1e3,
                limit_text(bars.head_rms, 1e3, "mm"),
                m.tracking_max * 1e3,
                limit_text(bars.head_max, 1e3, "mm")
            ),
        )
    } else {
        (None, none.clone())
    };
    check("head_error", held, detail);
    let rms = format!("RMS {:.3} deg", m.heading_rms.to_degrees());
    let (held, detail) = match (tracked, bars.heading_rms.is_finite()) {
        (false, _) => (None, none),
        (true, false) => (None, format!("{rms}, no bar for this plant")),
        (true, true) => (
            Some(m.heading_rms < bars.heading_rms),
            format!(
                "{rms}, bar {}",
                limit_text(bars.heading_rms, 180.0 / std::f64::consts::PI, "deg")
            ),
        ),
    };
    check("heading_error", held, detail);
    let (held, detail) = if bars.r_distance.is_infinite() && bars.r_angle.is_infinite() {
        (None, "no bar for this plant".to_string())
    } else if m.intervals.is_empty() {
        (
            None,
            "no interval between switches was completed".to_string(),
        )
    } else {
        let (d, a) = m.worst_contact(|_| true);
        (
            Some(d < bars.r_distance && a < bars.r_angle),
            format!(
                "worst of {} intervals {:.2} mm, {:.3} deg (bars {}, {})",
                m.intervals.len(),
                d * 1e3,
                a.to_degrees(),
                limit_text(bars.r_distance, 1e3, "mm"),
                limit_text(bars.r_angle, 180.0 / std::f64::consts::PI, "deg")
            ),
        )
    };
    check("r_at_switch", held, detail);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn crossing() -> Metrics {
        Metrics {
            reached_front_at: Some(200.0),
            all_on_front_at_end: true,
            tracking_rms: 0.4e-3,
            tracking_max: 1.5e-3,
            heading_rms: 0.001,
            min_clearance: -0.3e-3,
            max_joint_angle: 1.1,
            min_support_margin: 0.015,
            least_rested_load: 1.0,
            all_finite: true,
            cycles: 1000,
            tracking_cycles: 500,
            ..Metrics::default()
        }
    }

    /// A crossing within every bar passes; each figure moved past its bar
    /// fails that bar alone, and the text says which.
    #[test]
    fn each_bar_fails_on_its_own_figure() {
        let bars = Bars::kinematic();
        let good = judge(&crossing(), "complete", &bars, 1.57);
        assert!(good.passed(), "{}", good.text());
        assert!(
            good.text()
                .ends_with("PASS: every bar holds (n/a: r_at_switch, rested_load)\n"),
            "{}",
            good.text()
        );
        type Spoil = fn(&mut Metrics);
        let cases: [(&str, Spoil); 5] = [
            ("clearance", |m| m.min_clearance = -1.2e-3),
            ("head_error", |m| m.tracking_rms = 5e-3),
            ("support", |m| m.min_support_margin = 0.009),
            ("joint_limit", |m| m.angle_limited_cycles = 1),
            ("crossed", |m| m.all_on_front_at_end = false),
        ];
        for (bar, spoil) in cases {
            let mut m = crossing();
            spoil(&mut m);
            let v = judge(&m, "complete", &bars, 1.57);
            assert_eq!(v.failed(), vec![bar], "{}", v.text());
            assert!(v.text().contains(&format!("FAIL {bar}:")));
        }
        // an interrupted run has not crossed
        let v = judge(&crossing(), "interrupted", &bars, 1.57);
        assert_eq!(v.failed(), vec!["crossed"]);
        // every bar is named in BAR_ORDER, in the order judged
        let names: Vec<&str> = good.checks.iter().map(|c| c.bar).collect();
        assert_eq!(names, BAR_ORDER);
    }

    /// The physics bars: -2 mm and a 20 mm max hold where the kinematic ones
    /// fail; a file's table changes a bar in the summary's units.
    #[test]
    fn physics_bars_and_a_files_changes() {
        let mut m = crossing();
        m.min_clearance = -1.5e-3;
        m.tracking_max = 15e-3;
        assert!(judge(&m, "complete", &Bars::physics(), 1.57).passed());
        assert_eq!(
            judge(&m, "complete", &Bars::kinematic(), 1.57).failed(),
            vec!["clearance"]
        );
        let file = BarsFile {
            clearance_mm: Some(-2.0),
            support_margin_mm: Some(20.0),
            ..BarsFile::default()
        };
        let bars = file.over(Bars::kinematic());
        assert_eq!(bars.clearance, -2e-3);
        assert_eq!(bars.support_margin, 0.020);
        assert_eq!(bars.head_rms, Bars::kinematic().head_rms);
        assert_eq!(judge(&m, "complete", &bars, 1.57).failed(), vec!["support"]);
    }

    /// Issue 40.9: a bar with nothing to judge says n/a, not PASS: a run
    /// that never left the head adaptive motion, a bar that is none for the
    /// plant; and no support at all fails, in words, not as -inf.
    #[test]
    fn issue_40_9_a_bar_with_nothing_to_judge_is_not_a_pass() {
        let stuck = Metrics {
            tracking_cycles: 0,
            tracking_rms: 0.0,
            intervals: Vec::new(),
            ..crossing()
        };
        let v = judge(&stuck, "complete", &Bars::kinematic(), 1.57);
        let of = |v: &Verdict, bar: &str| v.checks.iter().find(|c| c.bar == bar).unwrap().clone();
        for bar in ["head_error", "heading_error", "r_at_switch"] {
            let c = of(&v, bar);
            assert_eq!(c.outcome, Outcome::NotApplicable, "{}", v.text());
            assert!(v.text().contains(&format!("n/a  {bar}: ")), "{}", v.text());
        }
        assert!(!v.text().contains("PASS head_error"));
        // a physics record: no heading bar, so a tipped run's heading is not a PASS
        let tipped = Metrics {
            heading_rms: 13.969f64.to_radians(),
            ..crossing()
        };
        let v = judge(&tipped, "complete", &Bars::physics(), 1.57);
        assert_eq!(of(&v, "heading_error").outcome, Outcome::NotApplicable);
        assert!(
            of(&v, "heading_error")
                .detail
                .contains("no bar for this plant")
        );
        // the wheel-load bar is judged on a physics record
        let unloaded = Metrics {
            least_rested_load: 0.0,
            least_rested_load_wheel: 9,
            ..crossing()
        };
        let v = judge(&unloaded, "complete", &Bars::physics(), 1.57);
        assert_eq!(v.failed(), vec!["rested_load"], "{}", v.text());
        // no loaded pair at all
        let fallen = Metrics {
            min_support_margin: f64::NEG_INFINITY,
            ..crossing()
        };
        let v = judge(&fallen, "complete", &Bars::kinematic(), 1.57);
        assert_eq!(v.failed(), vec!["support"]);
        assert!(!v.text().contains("inf"), "{}", v.text());
    }
}
