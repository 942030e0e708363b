//! Judging a run from its log alone: every figure here is recomputed from the
//! logged plant pose (head position, head-link frame, joint angles) with the
//! 3-D body model, not taken from the controller's own status.

use super::clearance::min_clearance;
use super::log::Row;
use super::plant::LOAD_THRESHOLD;
use controller::Phase;
use controller::terrain::angle_error;
use kinematics::Geometry;
use kinematics::body::{Body, from_head};
use kinematics::frames::FrontPlane;
use nalgebra::{Matrix3, Vector3};

/// Contact error at the end of one interval between switches.
#[derive(Clone, Debug)]
pub struct Interval {
    pub t_start: f64,
    pub t_end: f64,
    pub i_fe: usize,
    pub i_re: usize,
    pub front_transition: bool,
    /// `|d - r_w|` \[m\] and the larger of `|a_phi|`, `|l_phi|` \[rad\] at the interval's end.
    pub distance_error: f64,
    pub angle_error: f64,
    /// Long enough for the interpolation and three time constants to pass.
    pub settled: bool,
}

/// The stretch of cycles a run ended in: its phase and front-end wheel,
/// since when, and what bound the controller there (what a run that did
/// not cross was doing when it stopped).
#[derive(Clone, Debug, PartialEq)]
pub struct LastStretch {
    pub phase: Phase,
    pub i_fe: usize,
    /// Time of the stretch's first cycle \[s\].
    pub since: f64,
    pub cycles: usize,
    pub angle_limited: usize,
    pub speed_limited: usize,
    pub degraded: usize,
}

impl LastStretch {
    fn start(row: &Row) -> LastStretch {
        LastStretch {
            phase: row.status.phase,
            i_fe: row.status.i_fe,
            since: row.t,
            cycles: 0,
            angle_limited: 0,
            speed_limited: 0,
            degraded: 0,
        }
    }

    fn add(&mut self, row: &Row) {
        let s = &row.status;
        self.cycles += 1;
        self.angle_limited += s.angle_limited as usize;
        self.speed_limited += s.speed_limited as usize;
        self.degraded += s.degraded as usize;
    }

    /// In words: where the run stayed and what bound it.
    pub fn text(&self, dt_end: f64) -> String {
        let mut bound = Vec::new();
        for (n, what) in [
            (self.angle_limited, "at a joint angle limit"),
            (self.speed_limited, "at the joint speed limit"),
            (self.degraded, "degraded (damping or a singular A-tilde)"),
        ] {
            if n > 0 {
                bound.push(format!("{what} in {n}"));
            }
        }
        let bound = if bound.is_empty() {
            "no limit bound".to_string()
        } else {
            format!("{} of them", bound.join(", "))
        };
        let wheel = if self.phase == Phase::Straddle {
            format!(" with front-end wheel {}", self.i_fe)
        } else {
            String::new()
        };
        format!(
            "it ended in the {}{wheel}, where it had been since t = {:.1} s ({} cycles, {:.1} s; {bound})",
            self.phase.name(),
            self.since,
            self.cycles,
            dt_end - self.since
        )
    }
}

#[derive(Clone, Debug, Default)]
pub struct Metrics {
    pub cycles: usize,
    /// The stretch of one phase and front-end wheel the run ended in.
    pub last_stretch: Option<LastStretch>,
    /// Time of the last logged cycle \[s\].
    pub t_end: f64,
    /// When a watchdog stopped the robot \[s\], if one did, and whether it
    /// was the departure watchdog (the head off its target; else the limits).
    pub halted_at: Option<f64>,
    pub halted_by_departure: bool,
    /// When the controller entered the final phase on the front plane.
    pub reached_front_at: Option<f64>,
    /// At the last cycle, every wheel is over the front plane and within 2 mm of resting on it.
    pub all_on_front_at_end: bool,
    /// Cycles of head tracking after the head adaptive motion (straddle and
    /// front-plane phases); 0: the tracking figures below judge nothing.
    pub tracking_cycles: usize,
    /// Head tracking after the head adaptive motion (straddle and front-plane phases).
    pub tracking_rms: f64,
    pub tracking_max: f64,
    pub heading_rms: f64,
    pub heading_max: f64,
    pub intervals: Vec<Interval>,
    pub min_clearance: f64,
    pub min_clearance_t: f64,
    pub min_clearance_link: usize,
    /// The plane that smallest clearance is against.
    pub min_clearance_plane: &'static str,
    /// Cycles with the clearance below -1 mm.
    pub penetrating_cycles: usize,
    pub max_joint_angle: f64,
    pub speed_limited_cycles: usize,
    pub angle_limited_cycles: usize,
    pub joint_stop_cycles: usize,
    pub degraded_cycles: usize,
    pub max_skid: f64,
    pub all_finite: bool,
    /// Largest joint rate commanded \[rad/s\].
    pub max_joint_rate: f64,
    pub min_sigma: f64,
    pub max_cond_a: f64,
    /// Wheels the control scheme rests on the ground while more than 2 mm
    /// above it (their support is assumed, not real: e.g. wheel 1
    /// cantilevered over a step face after the head adaptive motion).
    /// Per wheel (index 0 is wheel 1): cycles, first and last time.
    pub unsupported: Vec<(usize, f64, f64)>,
    /// Statics: the smallest support margin (the centre of mass's distance
    /// inside the support polygon of the loaded wheels; negative: outside,
    /// the robot tips) and when; cycles with a negative margin.
    pub min_support_margin: f64,
    pub min_support_margin_t: f64,
    pub tipping_cycles: usize,
    /// Cycles in which the plant tipped the robot over an edge of its support, and the first.
    pub tipped_cycles: usize,
    pub first_tip_t: f64,
    /// The least normal load on a wheel pair the scheme rests \[N\], when,
    /// and which pair (NaN where the plant does not report loads).
    pub least_rested_load: f64,
    pub least_rested_load_t: f64,
    pub least_rested_load_wheel: usize,
    /// Cycles with a link housing on the terrain, the first time, and the links.
    pub housing_cycles: usize,
    pub housing_first_t: f64,
    pub housing_links: Vec<usize>,
}

/// A wheel this far above the terrain does not bear load \[m\].
const OFF_THE_GROUND: f64 = 0.002;

/// The robot's body at a row's logged plant pose.
pub fn body_of(g: &Geometry, row: &Row) -> Body<f64> {
    let m = &row.measurement;
    let r1 = Matrix3::from_row_slice(&m.head_frame);
    from_head(g, Vector3::from(m.head_position), r1, &m.psi)
}

/// How long after a switch the contact error counts as settled: the
/// interpolation and three time constants of the slowest `K_c` gain \[s\].
pub fn settle_time(p: &controller::Params) -> f64 {
    p.interpolation_time + 3.0 / p.k_c.iter().fold(f64::INFINITY, |a, &k| a.min(k))
}

/// Recompute the run's figures from its rows.
pub fn measure(g: &Geometry, front: &FrontPlane<f64>, rows: &[Row], settle_time: f64) -> Metrics {
    let mut m = Metrics {
        cycles: rows.len(),
        min_clearance: f64::INFINITY,
        all_finite: true,
        min_sigma: f64::INFINITY,
        min_support_margin: f64::INFINITY,
        min_support_margin_t: f64::NAN,
        least_rested_load: f64::NAN,
        least_rested_load_t: f64::NAN,
        housing_first_t: f64::NAN,
        first_tip_t: f64::NAN,
        ..Metrics::default()
    };
    let mut tracking = Tracking::default();
    let mut interval_start: Option<usize> = None;
    for (i, row) in rows.iter().enumerate() {
        let finite = row
            .measurement
            .psi
            .iter()
            .chain(&row.command)
            .chain(&row.measurement.head_position)
            .chain(&row.measurement.head_frame)
            .all(|x| x.is_finite());
        m.all_finite &= finite;
        if !finite {
            continue;
        }
        let body = body_of(g, row);
        m.clearance(g, front, &body, row.t);
        m.unsupported_wheels(g, front, &body, row);
        m.limits(row);
        m.statics(g, front, &body, row);
        let s = &row.status;
        let stretch = m
            .last_stretch
            .get_or_insert_with(|| LastStretch::start(row));
        if (stretch.phase, stretch.i_fe) != (s.phase, s.i_fe) {
            *stretch = LastStretch::start(row);
        }
        stretch.add(row);
        m.t_end = row.t;
        if m.halted_at.is_none() && s.halted.is_some() {
            m.halted_at = s.halted;
            m.halted_by_departure = s.rules.departure_watchdog;
        }
        if s.phase == Phase::OnFront && m.reached_front_at.is_none() {
            m.reached_front_at = Some(row.t);
        }
        if s.phase.tracks_head_on_front() {
            // the target is in the axes of the front plane the controller used
            let used = row
                .terrain_in_use
                .map(|t| FrontPlane::new(t.p_front, t.theta_front));
            tracking.add(used.as_ref().unwrap_or(front), &body, s.w_hd);
        }
        // contact error at the end of each interval between switches
        let key = |r: &Row| {
            let s = &r.status;
            (s.phase, s.i_fe, s.i_re, s.front_transition)
        };
        if s.phase == Phase::Straddle && s.r.len > 0 {
            let start = *interval_start.get_or_insert(i);
            if rows.get(i + 1).is_none_or(|next| key(next) != key(row)) {
                interval_start = None;
                m.intervals
                    .push(Interval::at_end(g, &body, &rows[start], row, settle_time));
            }
        } else {
            interval_start = None;
        }
    }
    (m.tracking_rms, m.tracking_max, m.heading_rms, m.heading_max) = tracking.figures();
    m.tracking_cycles = tracking.count;
    if let Some(last) = rows.last() {
        let body = body_of(g, last);
        m.all_on_front_at_end = (1..=g.wheels).all(|k| {
            let w = body.wheel(k);
            front.x_of(w) >= 0.0 && (front.height_of(w) - g.wheel_radius).abs() < 0.002
        });
    }
    m
}

/// Head tracking error after the head adaptive motion, accumulated.
#[derive(Default)]
struct Tracking {
    position_sq: f64,
    heading_sq: f64,
    count: usize,
    position_max: f64,
    heading_max: f64,
}

impl Tracking {
    /// The head pose in the front plane's axes, from the logged plant pose, against `w_hd`.
    fn add(&mut self, front: &FrontPlane<f64>, body: &Body<f64>, w_hd: [f64; 3]) {
        let p = front.rotation.transpose() * (body.head() - front.origin);
        let e = front.rotation.transpose() * body.link_vector(1);
        let e_pos = ((p.x - w_hd[0]).powi(2) + (p.y - w_hd[1]).powi(2)).sqrt();
        let e_th = angle_error(e.y.atan2(e.x), w_hd[2]).abs();
        self.position_sq += e_pos * e_pos;
        self.heading_sq += e_th * e_th;
        self.count += 1;
        self.position_max = self.position_max.max(e_pos);
        self.heading_max = self.heading_max.max(e_th);
    }

    /// Position RMS and maximum, heading RMS and maximum.
    fn figures(&self) -> (f64, f64, f64, f64) {
        let rms = |sq: f64| {
            if self.count > 0 {
                (sq / self.count as f64).sqrt()
            } else {
                0.0
            }
        };
        (
            rms(self.position_sq),
            self.position_max,
            rms(self.heading_sq),
            self.heading_max,
        )
    }
}

impl Interval {
    /// The contact error of the rear-end wheel at `end`, the last row of an
    /// interval that began at `start`.
    fn at_end(
        g: &Geometry,
        body: &Body<f64>,
        start: &Row,
        end: &Row,
        settle_time: f64,
    ) -> Interval {
        let s = &end.status;
        let k = s.i_re;
        let w = body.wheel(k);
        let e = body.link_vector(if k == g.wheels { 2 * k } else { 2 * k + 1 });
        let mut angle = body.axle(k).z.asin().abs();
        if k < g.wheels {
            angle = angle.max(e.z.asin().abs());
        }
        Interval {
            t_start: start.t,
            t_end: end.t,
            i_fe: s.i_fe,
            i_re: s.i_re,
            front_transition: s.front_transition,
            distance_error: (w.z - g.wheel_radius).abs(),
            angle_error: angle,
            settled: end.t - start.t >= settle_time,
        }
    }
}

impl Metrics {
    fn clearance(&mut self, g: &Geometry, front: &FrontPlane<f64>, body: &Body<f64>, t: f64) {
        let (c, link) = min_clearance(g, front, body, 20);
        if c < self.min_clearance {
            (
                self.min_clearance,
                self.min_clearance_t,
                self.min_clearance_link,
            ) = (c, t, link);
            self.min_clearance_plane = super::clearance::clearance_plane(g, front, body, link, 20);
        }
        if c < -0.001 {
            self.penetrating_cycles += 1;
        }
    }

    /// Wheels the scheme rests that are more than 2 mm off the ground.
    fn unsupported_wheels(
        &mut self,
        g: &Geometry,
        front: &FrontPlane<f64>,
        body: &Body<f64>,
        row: &Row,
    ) {
        self.unsupported.resize(g.wheels, (0, f64::NAN, f64::NAN));
        for k in 1..=g.wheels {
            let off = kinematics::body::clearance(g, front, body.wheel(k)) > OFF_THE_GROUND;
            if row.status.rests_wheel(k) && off {
                let u = &mut self.unsupported[k - 1];
                if u.0 == 0 {
                    u.1 = row.t;
                }
                (u.0, u.2) = (u.0 + 1, row.t);
            }
        }
    }

    /// Support margin of the loaded wheels (those the plant loads, or, where
    /// it does not report loads, the pairs it grounds), loads on the rested
    /// wheels, housings on the terrain.
    fn statics(&mut self, g: &Geometry, front: &FrontPlane<f64>, body: &Body<f64>, row: &Row) {
        let p = &row.plant;
        let known = p.loads.iter().all(|l| !l.is_nan());
        let mut contacts = Vec::new();
        for k in 1..=g.wheels {
            let both = kinematics::statics::wheel_contacts(g, front, body, k);
            for (side, c) in both.into_iter().enumerate() {
                let loaded = if known {
                    p.loads[2 * (k - 1) + side] > LOAD_THRESHOLD
                } else {
                    p.grounded.get(k - 1).copied().unwrap_or(false)
                };
                if loaded {
                    contacts.push(c);
                }
            }
        }
        let com = kinematics::statics::centre_of_mass(g, body);
        let margin = kinematics::statics::support_margin(&com, &contacts);
        if margin < self.min_support_margin {
            (self.min_support_margin, self.min_support_margin_t) = (margin, row.t);
        }
        self.tipping_cycles += (margin < 0.0) as usize;
        if p.tipped {
            if self.tipped_cycles == 0 {
                self.first_tip_t = row.t;
            }
            self.tipped_cycles += 1;
        }
        if known {
            for k in (1..=g.wheels).filter(|&k| row.status.rests_wheel(k)) {
                let load = p.loads[2 * (k - 1)] + p.loads[2 * (k - 1) + 1];
                if self.least_rested_load.is_nan() || load < self.least_rested_load {
                    (self.least_rested_load, self.least_rested_load_t) = (load, row.t);
                    self.least_rested_load_wheel = k;
                }
            }
        }
        if p.housing.iter().any(|&h| h) {
            if self.housing_cycles == 0 {
                self.housing_first_t = row.t;
            }
            self.housing_cycles += 1;
            for (j, _) in p.housing.iter().enumerate().filter(|(_, h)| **h) {
                if !self.housing_links.contains(&(j + 1)) {
                    self.housing_links.push(j + 1);
                }
            }
        }
    }

    /// Limits, degradation, skid, joint extremes and the task's conditioning.
    fn limits(&mut self, row: &Row) {
        let s = &row.status;
        let largest = |a: f64, q: &f64| a.max(q.abs());
        let psi = &row.measurement.psi;
        self.max_joint_angle = psi.iter().fold(self.max_joint_angle, largest);
        self.max_joint_rate = row.command.iter().fold(self.max_joint_rate, largest);
        self.speed_limited_cycles += s.speed_limited as usize;
        self.angle_limited_cycles += s.angle_limited as usize;
        self.joint_stop_cycles += row.plant.joint_stop as usize;
        self.degraded_cycles += s.degraded as usize;
        self.max_skid = self.max_skid.max(row.plant.skid);
        if s.phase == Phase::Straddle && s.r.len > 0 {
            if let Some(sigma) = s.sigma_min {
                self.min_sigma = self.min_sigma.min(sigma);
            }
            self.max_cond_a = if s.cond_a.is_finite() {
                self.max_cond_a.max(s.cond_a)
            } else {
                f64::INFINITY
            };
        }
    }
}

impl Metrics {
    /// Worst contact error over the intervals long enough to settle.
    pub fn worst_settled_contact(&self) -> (f64, f64) {
        self.worst_contact(|i| i.settled)
    }

    /// The largest distance and angle contact errors at the end of the
    /// intervals `keep` selects (0 where it selects none).
    pub fn worst_contact(&self, keep: impl Fn(&Interval) -> bool) -> (f64, f64) {
        self.intervals
            .iter()
            .filter(|i| keep(i))
            .fold((0.0, 0.0), |(d, a), i| {
                (d.max(i.distance_error), a.max(i.angle_error))
            })
    }

    /// The statics lines of the summary.
    fn statics_summary(&self) -> String {
        let margin = if self.min_support_margin.is_finite() {
            format!("{:.1} mm", self.min_support_margin * 1e3)
        } else if self.min_support_margin == f64::NEG_INFINITY {
            "none: fewer than two wheel pairs carried load".into()
        } else {
            "n/a (no cycle's support was computed)".into()
        };
        let when = if self.min_support_margin_t.is_finite() {
            format!(" at t = {:.1} s", self.min_support_margin_t)
        } else {
            String::new()
        };
        let mut s = format!(
            "smallest support margin: {margin}{when}{}\n",
            if self.tipping_cycles > 0 {
                format!(
                    "; the centre of mass left the support of the loaded wheels in {} cycles (the robot tips)",
                    self.tipping_cycles
                )
            } else {
                String::new()
            }
        );
        if self.tipped_cycles > 0 {
            s += &format!(
                "the robot TIPPED over the edge of its support in {} cycles, first at t = {:.1} s\n",
                self.tipped_cycles, self.first_tip_t
            );
        }
        if self.least_rested_load.is_nan() {
            s += "least load on a wheel pair the scheme rests: not reported by this plant\n";
        } else {
            s += &format!(
                "least load on a wheel pair the scheme rests: {:.2} N (wheel {} at t = {:.1} s)\n",
                self.least_rested_load, self.least_rested_load_wheel, self.least_rested_load_t
            );
        }
        if self.housing_cycles > 0 {
            let mut links = self.housing_links.clone();
            links.sort();
            s += &format!(
                "link housings on the terrain: {} cycles from t = {:.1} s (links {:?})\n",
                self.housing_cycles, self.housing_first_t, links
            );
        }
        s
    }

    /// A short human-readable summary.
    pub fn summary(&self, g: &Geometry) -> String {
        let mut s = String::new();
        match self.reached_front_at {
            Some(t) => {
                s += &format!(
                    "reached the front plane: yes, controller on the front plane at t = {t:.1} s\n"
                )
            }
            None => {
                s += "reached the front plane: NO";
                match (self.halted_at, self.halted_by_departure) {
                    (Some(t), false) => {
                        s += &format!(
                            "; the limit watchdog stopped the robot at t = {t:.1} s (the joint limits had bound every command for {:.0} s)",
                            controller::rules::limit_watchdog::LIMIT_PATIENCE
                        )
                    }
                    (Some(t), true) => {
                        use controller::rules::departure_watchdog::{
                            DEPARTURE, DEPARTURE_PATIENCE,
                        };
                        s += &format!(
                            "; the departure watchdog stopped the robot at t = {t:.1} s (the head had been more than {:.0} mm from its target for {:.0} s: the world no longer moved as the model)",
                            DEPARTURE * 1e3,
                            DEPARTURE_PATIENCE
                        )
                    }
                    (None, _) => {}
                }
                match &self.last_stretch {
                    Some(stretch) => s += &format!("; {}\n", stretch.text(self.t_end)),
                    None => s += "; no cycle was logged\n",
                }
            }
        }
        s += &format!(
            "whole robot resting on the front plane at the end: {}\n",
            if self.all_on_front_at_end {
                "yes"
            } else {
                "NO"
            }
        );
        if self.tracking_cycles > 0 {
            s += &format!(
                "head tracking after the head adaptive motion: RMS {:.2} mm, max {:.2} mm; heading RMS {:.3} deg, max {:.3} deg\n",
                self.tracking_rms * 1e3,
                self.tracking_max * 1e3,
                self.heading_rms.to_degrees(),
                self.heading_max.to_degrees()
            );
        } else {
            s += "head tracking after the head adaptive motion: n/a (the run never left it)\n";
        }
        s += &self.contact_summary();
        if self.min_clearance.is_finite() {
            s += &format!(
                "smallest clearance: {:.2} mm at t = {:.1} s (link {}, against {}); {} cycles below -1 mm\n",
                self.min_clearance * 1e3,
                self.min_clearance_t,
                self.min_clearance_link,
                self.min_clearance_plane,
                self.penetrating_cycles
            );
        } else {
            s += "smallest clearance: n/a (no cycle with a finite pose was logged)\n";
        }
        let off: Vec<String> = self
            .unsupported
            .iter()
            .enumerate()
            .filter(|(_, u)| u.0 > 0)
            .map(|(k, u)| format!("wheel {} {} cycles ({:.1}-{:.1} s)", k + 1, u.0, u.1, u.2))
            .collect();
        if off.is_empty() {
            s += "every wheel the scheme rests is on the ground\n";
        } else {
            s += &format!(
                "rested by the scheme but more than 2 mm off the ground: {}\n",
                off.join(", ")
            );
        }
        s += &self.statics_summary();
        s += &self.limits_summary(g);

        s
    }

    /// The summary's lines on the contact error at the end of each interval.
    fn contact_summary(&self) -> String {
        let mut s = String::new();
        let (d, a) = self.worst_settled_contact();
        let settled = self.intervals.iter().filter(|i| i.settled).count();
        if self.intervals.is_empty() {
            s += "largest contact error after a switch had settled: n/a (no interval between switches was completed)\n";
        } else {
            s += &format!(
                "largest contact error after a switch had settled ({settled} of {} intervals): {:.2} mm, {:.3} deg\n",
                self.intervals.len(),
                d * 1e3,
                a.to_degrees()
            );
        }
        // the intervals too short to settle (the next switch came first) are reported too, flagged
        let (ud, ua) = self.worst_contact(|i| !i.settled);
        if settled < self.intervals.len() {
            s += &format!(
                "  at the end of the {} intervals too short to settle (the next switch came first): up to {:.2} mm, {:.3} deg\n",
                self.intervals.len() - settled,
                ud * 1e3,
                ua.to_degrees()
            );
        }
        s
    }

    /// The summary's lines on the joints' limits and the straddle's solve.
    fn limits_summary(&self, g: &Geometry) -> String {
        let mut s = String::new();
        s += &format!(
            "largest joint angle {:.3} rad (limit {:.3}); largest joint rate {:.3} rad/s (limit {:.3})\n",
            self.max_joint_angle, g.joint_limit, self.max_joint_rate, g.joint_speed_limit
        );
        s += &format!(
            "limits bound: speed {} cycles, joint angle {} cycles, hard stop {} cycles; degraded (damping or singular A-tilde) {} cycles\n",
            self.speed_limited_cycles,
            self.angle_limited_cycles,
            self.joint_stop_cycles,
            self.degraded_cycles
        );
        if self.min_sigma.is_finite() {
            s += &format!(
                "straddling: smallest singular value of H3-tilde {:.4}, largest cond(A-tilde) {}; largest skid {:.2e} m/s\n",
                self.min_sigma,
                if self.max_cond_a.is_finite() {
                    format!("{:.3e}", self.max_cond_a)
                } else {
                    "not finite (A-tilde singular)".into()
                },
                self.max_skid
            );
        } else {
            s += &format!(
                "straddling: n/a (the run never straddled); largest skid {:.2e} m/s\n",
                self.max_skid
            );
        }
        if self.min_sigma.is_finite() {
            s += "  (cond(A-tilde) measures how well the wheels on the planes fix the head's motion in (26), (32): \
              near 1 well, large when the body is nearly straight; above 1e8 the status flags it degraded)\n";
        }
        s
    }
}
