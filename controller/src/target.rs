//! Targets: the head trajectory (46), linear interpolation after switches,
//! and the rate at which a floor's row approaches its bound.

use crate::params::Params;
use kinematics::frames::FrontPlane;

/// A target moving linearly from `start` to `end` over `duration`, then held
/// ("we use the linearly interpolated value ... as the target value at each time").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ramp<const K: usize> {
    pub start: [f64; K],
    pub end: [f64; K],
    pub t_start: f64,
    pub duration: f64,
}

impl<const K: usize> Ramp<K> {
    pub fn new(start: [f64; K], end: [f64; K], t_start: f64, duration: f64) -> Self {
        Ramp {
            start,
            end,
            t_start,
            duration,
        }
    }

    /// Value at `t`.
    pub fn value(&self, t: f64) -> [f64; K] {
        let s = if self.duration > 0.0 {
            ((t - self.t_start) / self.duration).clamp(0.0, 1.0)
        } else {
            1.0
        };
        std::array::from_fn(|i| self.start[i] + s * (self.end[i] - self.start[i]))
    }

    /// Value at `t` and the rate to feed forward over the control cycle
    /// `[t, t + dt]`: the mean slope over that cycle, `(value(t + dt) -
    /// value(t)) / dt`. A command is held for the whole cycle, so this lands
    /// on the end exactly; the instantaneous slope would carry on for a full
    /// cycle past the end whenever the end falls inside one (a 2 s ramp of a
    /// pitch joint overshot by 0.05 rad that way).
    pub fn at(&self, t: f64, dt: f64) -> ([f64; K], [f64; K]) {
        let v = self.value(t);
        let next = self.value(t + dt);
        (v, std::array::from_fn(|i| (next[i] - v[i]) / dt))
    }

    /// Has the ramp reached its end at `t`?
    pub fn done(&self, t: f64) -> bool {
        t >= self.t_start + self.duration
    }
}

/// The clock of the sideways swing of target (46): the time `tau_y` its
/// sinusoid has run, which the support governor slows while the predicted
/// support margin is small (not in the paper, which runs it with `t`).
///
/// While wheel 1 hangs before the edge after the head adaptive motion, the
/// front part (head to wheel `n_h`, a third of the paper's robot) swings
/// from the rear-end wheel; following (46) sideways moves the centre of
/// mass across the narrow support of the straight rear part. The governor
/// lets the head go on toward the edge and delays the swing until the
/// support is wide again (wheel 1 lands): the head runs the same path, later.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwingClock {
    /// `tau_y` \[s\].
    pub tau: f64,
    /// `d tau_y / dt` over the present cycle, in `[-1, 1]`.
    pub rate: f64,
    /// The sideways shift of (46)'s line \[m\] the governor has made, and
    /// its rate over the present cycle \[m/s\].
    pub offset: f64,
    pub offset_rate: f64,
    /// The side (46)'s sinusoid swings to first, `+1` (the paper's `+y_f`)
    /// or `-1` ([`swing_side`]).
    pub side: f64,
}

impl SwingClock {
    pub fn new() -> Self {
        SwingClock {
            tau: 0.0,
            rate: 1.0,
            offset: 0.0,
            offset_rate: 0.0,
            side: 1.0,
        }
    }

    /// A clock whose sinusoid swings to `side` first.
    pub fn toward(side: f64) -> Self {
        SwingClock {
            side,
            ..Self::new()
        }
    }

    /// The governor's rate for a predicted support margin (none: 1): 1 at or
    /// above `margin_go`, 0 at `margin_stop`, linear between and on below
    /// `margin_stop` down to -1: there the swing runs back toward where the
    /// margin was larger (the head still advances, and the front overhang
    /// it carries still narrows the margin).
    pub fn rate_for(p: &Params, margin: Option<f64>) -> f64 {
        match margin {
            None => 1.0,
            Some(m) if p.margin_go <= p.margin_stop => f64::from(u8::from(m > p.margin_stop)),
            Some(m) => ((m - p.margin_stop) / (p.margin_go - p.margin_stop)).clamp(-1.0, 1.0),
        }
    }

    /// [`SwingClock::advance`], and below `margin_stop` shift (46)'s line
    /// sideways, toward the support's inside: `sideways` is the inward
    /// normal of the support's nearest edge along the front plane's y axis.
    /// At most (46)'s own sideways speed `2 pi A / T`.
    pub fn advance_toward(&mut self, p: &Params, margin: Option<f64>, sideways: Option<f64>) {
        self.advance(p, margin);
        self.offset_rate = match (margin, sideways) {
            (Some(m), Some(s)) if p.margin_go > p.margin_stop && m < p.margin_stop => {
                let depth = ((p.margin_stop - m) / (p.margin_go - p.margin_stop)).clamp(0.0, 1.0);
                let speed = 2.0 * std::f64::consts::PI * p.amplitude / p.period;
                p.support_shift * speed * depth * s
            }
            _ => 0.0,
        };
        self.offset += self.offset_rate * p.dt;
    }

    /// Advance over one cycle at the rate for `margin` (never back past the start).
    pub fn advance(&mut self, p: &Params, margin: Option<f64>) {
        self.rate = Self::rate_for(p, margin);
        if self.tau + self.rate * p.dt < 0.0 {
            self.rate = -self.tau / p.dt;
        }
        self.tau += self.rate * p.dt;
    }
}

/// The time constant of [`MarginTrend`]'s rate \[s\]: long against a
/// control cycle and the joint noise's effect on the margin, short against
/// the ten seconds or so a cantilevered front takes to narrow it.
pub const MARGIN_RATE_TIME: f64 = 1.0;

/// The support margin's trend, for the governor's look ahead: while the
/// front-end wheel hangs before the edge the margin falls as the head
/// carries it further out, and is smallest just before the wheel lands.
/// Governed on the present margin, the swing slows only once that margin
/// is already small, and turning it back then whips the rear-plane part
/// (32) drags along; the margin predicted for the landing slows it while
/// there is still room.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MarginTrend {
    last: Option<f64>,
    /// `d margin / dt`, low-passed over [`MARGIN_RATE_TIME`] \[m/s\].
    pub rate: f64,
}

impl MarginTrend {
    /// Take this cycle's margin (`restart`: the support changed this
    /// cycle, a switch, so the margin's jump is no trend) and return the
    /// margin the governor acts on: with the front-end wheel `landing_in`
    /// seconds from the edge, the present one plus the rate, where
    /// falling, times that time up to `margin_lookahead`.
    pub fn governed(
        &mut self,
        p: &Params,
        margin: Option<f64>,
        landing_in: Option<f64>,
        restart: bool,
    ) -> Option<f64> {
        match (margin, self.last) {
            (Some(now), Some(last)) if !restart => {
                let share = (p.dt / MARGIN_RATE_TIME).min(1.0);
                self.rate += share * ((now - last) / p.dt - self.rate);
            }
            _ => self.rate = 0.0,
        }
        self.last = margin;
        let ahead = landing_in.map_or(0.0, |t| t.clamp(0.0, p.margin_lookahead));
        margin.map(|m| m + self.rate.min(0.0) * ahead)
    }
}

impl Default for SwingClock {
    fn default() -> Self {
        Self::new()
    }
}

/// The head trajectory (46) on the front plane from `w_h0` at `t0`:
/// `x = x0 + v_p (t - t0)`, `y = y0 + A sin(2 pi tau_y / T)`, `theta = theta_hd`,
/// with `tau_y` from the swing clock (`t - t0` when the governor never slows it).
/// (The paper writes `sin(2 pi t / T)`; measuring from `t0` starts the target at
/// the head's pose instead of with a jump.)
pub fn head_trajectory(
    p: &Params,
    w_h0: [f64; 3],
    t0: f64,
    t: f64,
    swing: &SwingClock,
) -> ([f64; 3], [f64; 3]) {
    let tau = t - t0;
    let w = 2.0 * std::f64::consts::PI / p.period;
    let phase = w * swing.tau;
    (
        [
            w_h0[0] + p.v_p * tau,
            w_h0[1] + swing.side * p.amplitude * phase.sin() + swing.offset,
            p.theta_hd,
        ],
        [
            p.v_p,
            swing.side * p.amplitude * w * phase.cos() * swing.rate + swing.offset_rate,
            0.0,
        ],
    )
}

/// The side (46)'s sinusoid swings to first for a head at `w_h0` (`Sigma_f`
/// coordinates) when straddling starts: `+1`, the paper's, unless the head
/// is behind the edge and on its way there (46) would take it over a part of
/// the front plane's extension that lies below the rear plane, and the
/// other side less so.
///
/// From the head adaptive motion on the head rests on the front plane, and
/// behind the edge that is its extension: above the rear plane before a step
/// up (the head is lifted over the riser), but on a rolled edge the step
/// changes along it, and a swing of `A` along the edge can carry the head to
/// where the extension is below the rear plane, into it (a step up at
/// `p_front` that is a step down where the head crosses). The path is
/// (46) with the clock running at `t - t0` up to `x_f = 0`.
pub fn swing_side(p: &Params, front: &FrontPlane<f64>, w_h0: [f64; 3]) -> f64 {
    const SAMPLES: usize = 32;
    if p.v_p <= 0.0 || w_h0[0] >= 0.0 {
        return 1.0;
    }
    let w = 2.0 * std::f64::consts::PI / p.period;
    let to_edge = -w_h0[0] / p.v_p;
    let lowest = |side: f64| {
        (0..=SAMPLES)
            .map(|k| {
                let tau = to_edge * k as f64 / SAMPLES as f64;
                let y = w_h0[1] + side * p.amplitude * (w * tau).sin();
                front.point(w_h0[0] + p.v_p * tau, y, 0.0).z
            })
            .fold(f64::INFINITY, f64::min)
    };
    let paper = lowest(1.0);
    if paper < 0.0 && lowest(-1.0) > paper {
        -1.0
    } else {
        1.0
    }
}

/// The share of `psi_lim` the joint guards hold a joint at (the head
/// adaptive motion's and the straddle's).
pub(crate) const JOINT_GUARD: f64 = 0.9;

/// The rate a joint guard's row asks of joint angle `q`: its margin inside
/// `guard` (on its own side) comes down no faster than [`floor_rate`] allows.
pub(crate) fn guard_rate(q: f64, guard: f64, horizon: f64, gain: f64) -> f64 {
    -q.signum() * floor_rate(guard - q.abs(), horizon, gain)
}

/// The rate a floor's row asks of `margin`, a height above its floor (or an
/// angle inside its bound): above it, to come down to the floor no faster
/// than it would reach it in `horizon`; below it, back up at `gain`.
pub(crate) fn floor_rate(margin: f64, horizon: f64, gain: f64) -> f64 {
    if margin >= 0.0 {
        -margin / horizon
    } else {
        -gain * margin
    }
}

/// `a - b` for angles, in `(-pi, pi]`.
pub fn angle_error(a: f64, b: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let d = (a - b).rem_euclid(two_pi);
    if d > std::f64::consts::PI {
        d - two_pi
    } else {
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (46) swings to `+y_f` first, but where the head is behind the edge
    /// of a front plane rolled so its extension falls below the rear plane
    /// toward `+y_f` within the swing's reach before the head reaches the
    /// edge. By hand: `R_f = R_x(-0.14)`, the extension at `(x_f, y_f)` is
    /// `0.01 + sin(-0.14) y_f` above the rear plane; a head 5 cm behind the
    /// edge reaches it in 5 s, swung to `0.25 sin(2 pi 5 / 90) = 0.085` m:
    /// 1.9 mm below the rear plane, and 21.9 mm above on the other side.
    #[test]
    fn the_swing_starts_away_from_where_the_extension_lies_below_the_rear_plane() {
        let p = Params::condition1();
        assert_eq!((p.v_p, p.amplitude, p.period), (0.01, 0.25, 90.0));
        let head = [-0.05, 0.0, std::f64::consts::PI];
        let rolled = |roll| FrontPlane::new([1.0, 0.0, 0.01], [roll, 0.0, 0.0]);
        assert_eq!(swing_side(&p, &rolled(-0.14), head), -1.0);
        assert_eq!(swing_side(&p, &rolled(0.14), head), 1.0);
        // past the edge, or over a level edge, the paper's side
        assert_eq!(swing_side(&p, &rolled(-0.14), [0.01, 0.0, 0.0]), 1.0);
        assert_eq!(swing_side(&p, &rolled(0.0), head), 1.0);
        // a smaller swing stays above the rear plane: 0.01 - 0.14 * 0.034
        let small = Params {
            amplitude: 0.1,
            ..p
        };
        assert_eq!(swing_side(&small, &rolled(-0.14), head), 1.0);
    }

    /// The governor's rate by hand: 1 from `margin_go`, 0 at `margin_stop`,
    /// the straight line between and on below it down to -1 (the swing runs
    /// back); none (no support predicted, as in the head adaptive motion)
    /// leaves the swing alone.
    #[test]
    fn the_swing_rate_falls_linearly_from_margin_go_to_margin_stop() {
        let p = Params {
            margin_go: 0.03,
            margin_stop: 0.01,
            ..Params::condition1()
        };
        let rate = |m| SwingClock::rate_for(&p, m);
        assert_eq!(rate(None), 1.0);
        assert_eq!(rate(Some(-0.5)), -1.0);
        assert_eq!(rate(Some(-0.01)), -1.0);
        assert!((rate(Some(0.005)) + 0.25).abs() < 1e-12);
        assert_eq!(rate(Some(0.01)), 0.0);
        assert!((rate(Some(0.015)) - 0.25).abs() < 1e-12);
        assert!((rate(Some(0.025)) - 0.75).abs() < 1e-12);
        assert_eq!(rate(Some(0.03)), 1.0);
        assert_eq!(rate(Some(0.2)), 1.0);
        // off, as the paper
        let off = Params {
            margin_go: -1.0,
            margin_stop: -1.0,
            ..p
        };
        assert_eq!(SwingClock::rate_for(&off, Some(-0.2)), 1.0);
    }

    /// The clock runs with time at rate 1, stands still at 0, runs back
    /// below but never past its start, and (46)'s sideways rate is the
    /// sinusoid's slope times the clock's rate.
    #[test]
    fn the_swing_clock_advances_at_its_rate_and_scales_the_sideways_rate() {
        let p = Params::condition1();
        let mut clock = SwingClock::new();
        for _ in 0..10 {
            clock.advance(&p, Some(1.0));
        }
        assert!((clock.tau - 10.0 * p.dt).abs() < 1e-12);
        let (w, w_dot) = head_trajectory(&p, [0.0; 3], 0.0, 2.0, &clock);
        let omega = 2.0 * std::f64::consts::PI / p.period;
        assert!((w[1] - p.amplitude * (omega * 2.0).sin()).abs() < 1e-12);
        let before = clock.tau;
        clock.advance(&p, Some(p.margin_stop));
        assert_eq!(clock.tau, before);
        let (w2, w2_dot) = head_trajectory(&p, [0.0; 3], 0.0, 2.2, &clock);
        assert_eq!(w2[1], w[1]);
        assert_eq!(w2_dot[1], 0.0);
        assert!((w_dot[1] - p.amplitude * omega * (omega * 2.0).cos()).abs() < 1e-12);
        // x goes on with time
        assert!((w2[0] - p.v_p * 2.2).abs() < 1e-12 && w2_dot[0] == p.v_p);
        // far below margin_stop it runs back at full speed, and stops at its start
        clock.advance(&p, Some(-1.0));
        assert!((clock.tau - (before - p.dt)).abs() < 1e-12 && clock.rate == -1.0);
        for _ in 0..20 {
            clock.advance(&p, Some(-1.0));
        }
        assert_eq!(clock.tau, 0.0);
        assert_eq!(clock.rate, 0.0);
    }

    /// The trend by hand: a margin falling 2 mm/s gives a rate that nears
    /// -2 mm/s as `1 - (1 - dt / MARGIN_RATE_TIME)^k`, and the governed
    /// margin is the present one plus that rate times the time to the
    /// landing, at most `margin_lookahead` ahead; with no wheel hanging, a
    /// rising margin or a switch, the present one.
    #[test]
    fn the_governed_margin_looks_ahead_to_the_landing_while_the_margin_falls() {
        let p = Params::condition1();
        let share = p.dt / MARGIN_RATE_TIME;
        let margin = |k: usize| 0.05 - 0.002 * p.dt * k as f64;
        let mut trend = MarginTrend::default();
        assert_eq!(
            trend.governed(&p, Some(margin(0)), Some(3.0), false),
            Some(margin(0))
        );
        for k in 1..=10 {
            let governed = trend
                .governed(&p, Some(margin(k)), Some(3.0), false)
                .unwrap();
            let rate = -0.002 * (1.0 - (1.0 - share).powi(k as i32));
            assert!((trend.rate - rate).abs() < 1e-12, "{k}: {}", trend.rate);
            assert!((governed - (margin(k) + 3.0 * rate)).abs() < 1e-12);
        }
        let far = trend
            .governed(&p, Some(margin(11)), Some(60.0), false)
            .unwrap();
        assert!((far - (margin(11) + p.margin_lookahead * trend.rate)).abs() < 1e-12);
        assert_eq!(
            trend.governed(&p, Some(margin(12)), None, false),
            Some(margin(12))
        );
        assert_eq!(trend.governed(&p, Some(0.01), Some(3.0), true), Some(0.01));
        assert_eq!(trend.rate, 0.0);
        assert_eq!(trend.governed(&p, Some(0.02), Some(3.0), false), Some(0.02));
        assert!(trend.rate > 0.0);
        assert_eq!(trend.governed(&p, None, Some(3.0), false), None);
        let off = Params {
            margin_lookahead: 0.0,
            ..p
        };
        trend.governed(&off, Some(0.05), Some(3.0), false);
        assert_eq!(trend.governed(&off, Some(0.0), Some(3.0), false), Some(0.0));
    }

    /// Below `margin_stop` the line of (46) shifts along the inward normal's
    /// y component, at `support_shift` times (46)'s sideways speed when the
    /// margin is `margin_go - margin_stop` below `margin_stop`, half that
    /// half-way; above `margin_stop`, or with no support known, not at all.
    #[test]
    fn the_governor_shifts_the_line_toward_the_support() {
        let p = Params::condition1();
        let speed = 2.0 * std::f64::consts::PI * p.amplitude / p.period;
        let span = p.margin_go - p.margin_stop;
        let mut clock = SwingClock::new();
        clock.advance_toward(&p, Some(p.margin_stop - span), Some(-0.5));
        assert!((clock.offset_rate + 0.5 * p.support_shift * speed).abs() < 1e-15);
        assert!((clock.offset - clock.offset_rate * p.dt).abs() < 1e-15);
        clock.advance_toward(&p, Some(p.margin_stop - 0.5 * span), Some(1.0));
        assert!((clock.offset_rate - 0.5 * p.support_shift * speed).abs() < 1e-15);
        let kept = clock.offset;
        for margin in [Some(p.margin_stop), Some(1.0), None] {
            clock.advance_toward(&p, margin, Some(1.0));
            assert_eq!((clock.offset_rate, clock.offset), (0.0, kept));
        }
        // (46) carries the shift and its rate
        clock.advance_toward(&p, Some(p.margin_stop - span), Some(1.0));
        let (w, w_dot) = head_trajectory(&p, [0.0; 3], 0.0, 3.0, &clock);
        let omega = 2.0 * std::f64::consts::PI / p.period;
        assert!((w[1] - (p.amplitude * (omega * clock.tau).sin() + clock.offset)).abs() < 1e-15);
        assert!(
            (w_dot[1]
                - (p.amplitude * omega * (omega * clock.tau).cos() * clock.rate
                    + clock.offset_rate))
                .abs()
                < 1e-15
        );
    }
}
