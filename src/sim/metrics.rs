//! Judging a run from its log alone: every figure here is recomputed from the
//! logged plant pose (head position, head-link frame, joint angles) with the
//! 3-D body model, not taken from the controller's own status.

use super::log::Row;
use super::plant::min_clearance;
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

#[derive(Clone, Debug, Default)]
pub struct Metrics {
    pub cycles: usize,
    /// When the controller entered the final phase on the front plane.
    pub reached_front_at: Option<f64>,
    /// At the last cycle, every wheel is over the front plane and within 2 mm of resting on it.
    pub all_on_front_at_end: bool,
    /// Head tracking after the head adaptive motion (straddle and front-plane phases).
    pub tracking_rms: f64,
    pub tracking_max: f64,
    pub heading_rms: f64,
    pub heading_max: f64,
    pub intervals: Vec<Interval>,
    pub min_clearance: f64,
    pub min_clearance_t: f64,
    pub min_clearance_link: usize,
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
}

/// A wheel this far above the terrain does not bear load \[m\].
const OFF_THE_GROUND: f64 = 0.002;

fn body_of(g: &Geometry, row: &Row) -> Body<f64> {
    let r1 = Matrix3::from_row_slice(&row.r1);
    from_head(g, Vector3::from(row.head), r1, &row.psi)
}

fn wrap(a: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let d = a.rem_euclid(two_pi);
    if d > std::f64::consts::PI {
        d - two_pi
    } else {
        d
    }
}

/// Recompute the run's figures from its rows.
pub fn measure(g: &Geometry, front: &FrontPlane<f64>, rows: &[Row], settle_time: f64) -> Metrics {
    let mut m = Metrics {
        cycles: rows.len(),
        min_clearance: f64::INFINITY,
        all_finite: true,
        min_sigma: f64::INFINITY,
        ..Metrics::default()
    };
    let (mut se, mut sh, mut count) = (0.0, 0.0, 0usize);
    let mut interval_start: Option<usize> = None;
    for (i, row) in rows.iter().enumerate() {
        let finite = row
            .psi
            .iter()
            .chain(&row.psi_dot)
            .chain(&row.head)
            .chain(&row.r1)
            .all(|x| x.is_finite());
        m.all_finite &= finite;
        if !finite {
            continue;
        }
        let body = body_of(g, row);
        let (c, link) = min_clearance(g, front, &body, 20);
        if c < m.min_clearance {
            (m.min_clearance, m.min_clearance_t, m.min_clearance_link) = (c, row.t, link);
        }
        if c < -0.001 {
            m.penetrating_cycles += 1;
        }
        if let Some(phase) = controller::Phase::from_name(&row.phase) {
            let rests = super::run::resting_wheels(phase, row.i_fe, row.i_re, g.wheels);
            let off: Vec<usize> = (1..=g.wheels)
                .filter(|&k| {
                    rests[k - 1]
                        && kinematics::body::clearance(g, front, body.wheel(k)) > OFF_THE_GROUND
                })
                .collect();
            m.unsupported.resize(g.wheels, (0, f64::NAN, f64::NAN));
            for k in off {
                let u = &mut m.unsupported[k - 1];
                if u.0 == 0 {
                    u.1 = row.t;
                }
                (u.0, u.2) = (u.0 + 1, row.t);
            }
        }
        m.max_joint_angle = row
            .psi
            .iter()
            .fold(m.max_joint_angle, |a, q| a.max(q.abs()));
        m.max_joint_rate = row
            .psi_dot
            .iter()
            .fold(m.max_joint_rate, |a, q| a.max(q.abs()));
        m.speed_limited_cycles += row.speed_limited as usize;
        m.angle_limited_cycles += row.angle_limited as usize;
        m.joint_stop_cycles += row.joint_stop as usize;
        m.degraded_cycles += row.degraded as usize;
        m.max_skid = m.max_skid.max(row.skid);
        if row.phase == "straddle" && row.r_len > 0 {
            m.min_sigma = m.min_sigma.min(row.sigma_min);
            if row.cond_a.is_finite() {
                m.max_cond_a = m.max_cond_a.max(row.cond_a);
            } else {
                m.max_cond_a = f64::INFINITY;
            }
        }
        if row.phase == "on_front" && m.reached_front_at.is_none() {
            m.reached_front_at = Some(row.t);
        }
        if row.phase == "straddle" || row.phase == "on_front" {
            // head pose in the front plane's axes, from the logged plant pose
            let p = front.rotation.transpose() * (body.head() - front.origin);
            let e = front.rotation.transpose() * body.link_vector(1);
            let e_pos = ((p.x - row.w_hd[0]).powi(2) + (p.y - row.w_hd[1]).powi(2)).sqrt();
            let e_th = wrap(e.y.atan2(e.x) - row.w_hd[2]).abs();
            se += e_pos * e_pos;
            sh += e_th * e_th;
            count += 1;
            m.tracking_max = m.tracking_max.max(e_pos);
            m.heading_max = m.heading_max.max(e_th);
        }
        // contact error at the end of each interval between switches
        let key = |r: &Row| (r.phase.clone(), r.i_fe, r.i_re, r.front_transition);
        if row.phase == "straddle" && row.r_len > 0 {
            if interval_start.is_none() {
                interval_start = Some(i);
            }
            let last = rows.get(i + 1).is_none_or(|next| key(next) != key(row));
            if last {
                let start = &rows[interval_start.take().unwrap_or(i)];
                let k = row.i_re;
                let w = body.wheel(k);
                let e = body.link_vector(if k == g.wheels { 2 * k } else { 2 * k + 1 });
                let mut angle = body.axle(k).z.asin().abs();
                if k < g.wheels {
                    angle = angle.max(e.z.asin().abs());
                }
                m.intervals.push(Interval {
                    t_start: start.t,
                    t_end: row.t,
                    i_fe: row.i_fe,
                    i_re: row.i_re,
                    front_transition: row.front_transition,
                    distance_error: (w.z - g.wheel_radius).abs(),
                    angle_error: angle,
                    settled: row.t - start.t >= settle_time,
                });
            }
        } else {
            interval_start = None;
        }
    }
    if count > 0 {
        m.tracking_rms = (se / count as f64).sqrt();
        m.heading_rms = (sh / count as f64).sqrt();
    }
    if let Some(last) = rows.last() {
        let body = body_of(g, last);
        m.all_on_front_at_end = (1..=g.wheels).all(|k| {
            let w = body.wheel(k);
            front.x_of(w) >= 0.0 && (front.height_of(w) - g.wheel_radius).abs() < 0.002
        });
    }
    m
}

impl Metrics {
    /// Worst contact error over the intervals long enough to settle.
    pub fn worst_settled_contact(&self) -> (f64, f64) {
        self.intervals
            .iter()
            .filter(|i| i.settled)
            .fold((0.0, 0.0), |(d, a), i| {
                (d.max(i.distance_error), a.max(i.angle_error))
            })
    }

    /// A short human-readable summary.
    pub fn summary(&self, g: &Geometry) -> String {
        let mut s = String::new();
        let (d, a) = self.worst_settled_contact();
        match self.reached_front_at {
            Some(t) => {
                s += &format!(
                    "reached the front plane: yes, controller on the front plane at t = {t:.1} s\n"
                )
            }
            None => s += "reached the front plane: NO\n",
        }
        s += &format!(
            "whole robot resting on the front plane at the end: {}\n",
            if self.all_on_front_at_end {
                "yes"
            } else {
                "NO"
            }
        );
        s += &format!(
            "head tracking after the head adaptive motion: RMS {:.2} mm, max {:.2} mm; heading RMS {:.3} deg, max {:.3} deg\n",
            self.tracking_rms * 1e3,
            self.tracking_max * 1e3,
            self.heading_rms.to_degrees(),
            self.heading_max.to_degrees()
        );
        let settled = self.intervals.iter().filter(|i| i.settled).count();
        s += &format!(
            "largest contact error after a switch had settled ({settled} of {} intervals): {:.2} mm, {:.3} deg\n",
            self.intervals.len(),
            d * 1e3,
            a.to_degrees()
        );
        s += &format!(
            "smallest clearance: {:.2} mm at t = {:.1} s (link {}); {} cycles below -1 mm\n",
            self.min_clearance * 1e3,
            self.min_clearance_t,
            self.min_clearance_link,
            self.penetrating_cycles
        );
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
        s += &format!(
            "straddling: smallest singular value of H3-tilde {:.4}, largest cond(A-tilde) {:.3e}; largest skid {:.2e} m/s\n",
            self.min_sigma, self.max_cond_a, self.max_skid
        );
        s
    }
}
