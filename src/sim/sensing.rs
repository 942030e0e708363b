//! The robot measuring the terrain itself (a scenario with a `[sensor]`):
//! each cycle the range sensor scans from the true head pose, the
//! estimator reads the scans from the measured one, the wheels resting on
//! the front plane add their contacts, and the controller is given the new
//! estimate ([`controller::Controller::set_terrain`]), its changes limited
//! per cycle so that no switch sees a jump.

use super::range_sensor::{RangeSensor, SensorConfig, rays};
use controller::{Measurement, Phase, Status, Terrain};
use estimator::{Config, Estimate, Ray, Seen, TerrainEstimator};
use kinematics::Geometry;
use kinematics::frames::FrontPlane;
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

/// The most an estimate in use moves per control cycle: its edge \[m\] and
/// its attitude \[rad\].
const MAX_MOVE: f64 = 0.002;
const MAX_TURN: f64 = 0.2 * std::f64::consts::PI / 180.0;

/// An estimate is given to the controller once its reported uncertainty
/// (one standard deviation) is within these: the height and the edge \[m\],
/// the attitude \[rad\].
const GIVE_HEIGHT: f64 = 0.003;
const GIVE_EDGE: f64 = 0.003;
const GIVE_ANGLE: f64 = 0.3 * std::f64::consts::PI / 180.0;

/// How far an estimate is from the truth, at the true edge's point nearest the head.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EstimateError {
    /// The estimated front plane's distance from that point, along its normal \[m\].
    pub height: f64,
    /// Between the normals \[rad\].
    pub tilt: f64,
    /// Horizontal distance from that point to the estimated edge \[m\].
    pub edge: f64,
    /// Between the edges' horizontal directions \[rad\].
    pub yaw: f64,
}

/// One cycle of the estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimateRow {
    pub t: f64,
    pub phase: Phase,
    /// The latest estimate, if any, and what it rests on.
    pub latest: Option<(Seen, EstimateError, estimator::Uncertainty)>,
    /// The terrain the controller uses and its error (the told terrain's before any estimate).
    pub in_use: Terrain,
    pub in_use_error: EstimateError,
    pub given: bool,
}

pub struct Sensing {
    sensor: RangeSensor,
    estimator: TerrainEstimator,
    scans: usize,
    /// The estimate in use, once one has been given.
    in_use: Option<Terrain>,
    pub rows: Vec<EstimateRow>,
}

/// The error of `estimate` against the true plane `truth`, seen from `head`.
pub fn error_of(estimate: &Terrain, truth: &FrontPlane<f64>, head: &Vector3<f64>) -> EstimateError {
    let est = FrontPlane::new(estimate.p_front, estimate.theta_front);
    let on_truth = nearest_on_edge(truth, head);
    let edge_dir = |f: &FrontPlane<f64>| {
        let d: Vector3<f64> = f.rotation.column(1).into_owned();
        Vector3::new(d.x, d.y, 0.0).normalize()
    };
    let (a, b) = (edge_dir(&est), edge_dir(truth));
    let across = Vector3::new(-a.y, a.x, 0.0);
    EstimateError {
        height: est.height_of(&on_truth),
        tilt: est.normal().angle(&truth.normal()),
        edge: across.dot(&(on_truth - est.origin)).abs(),
        yaw: a.cross(&b).z.atan2(a.dot(&b)),
    }
}

/// The point of `plane`'s edge nearest `p`.
fn nearest_on_edge(plane: &FrontPlane<f64>, p: &Vector3<f64>) -> Vector3<f64> {
    let e: Vector3<f64> = plane.rotation.column(1).into_owned();
    plane.origin + e * e.dot(&(p - plane.origin))
}

/// `from` moved toward `to` by at most `MAX_MOVE` (of the edge, across its
/// line) and `MAX_TURN` (of the attitude).
fn toward(from: &Terrain, to: &Terrain) -> Terrain {
    let (a, b) = (
        FrontPlane::new(from.p_front, from.theta_front),
        FrontPlane::new(to.p_front, to.theta_front),
    );
    let qa = UnitQuaternion::from_matrix(&a.rotation);
    let qb = UnitQuaternion::from_matrix(&b.rotation);
    let angle = qa.angle_to(&qb);
    let q = if angle > MAX_TURN {
        qa.slerp(&qb, MAX_TURN / angle)
    } else {
        qb
    };
    let q_old = nearest_on_edge(&a, &b.origin);
    let step = b.origin - q_old;
    let p = q_old + step * (MAX_MOVE / step.norm().max(MAX_MOVE));
    let r: Matrix3<f64> = q.to_rotation_matrix().into_inner();
    let (roll, pitch, yaw) = Rotation3::from_matrix_unchecked(r).euler_angles();
    Terrain {
        p_front: p.into(),
        theta_front: [roll, pitch, yaw],
    }
}

impl Sensing {
    pub fn new(config: &SensorConfig, dt: f64) -> Self {
        let est = Config {
            range_max: config.range_max,
            range_noise: config.range_noise.max(1e-4),
            tolerance: 3.0 * config.range_noise + 0.002,
            seed: config.seed ^ 0x5EED,
            ..Config::default()
        };
        Sensing {
            estimator: TerrainEstimator::new(est, config.fan.len(), config.max_rays()),
            scans: config.scans_per_cycle(dt),
            sensor: RangeSensor::new(config.clone()),
            in_use: None,
            rows: Vec::new(),
        }
    }

    /// One cycle: scans from the true head (`head`, frame `r1`) read from
    /// the measured pose `seen`, contacts of the wheels `status` rests on
    /// the front plane, and the terrain to give the controller, if it changed.
    #[allow(clippy::too_many_arguments)]
    pub fn cycle<const NJ: usize>(
        &mut self,
        g: &Geometry,
        truth: &FrontPlane<f64>,
        head: &Vector3<f64>,
        r1: &Matrix3<f64>,
        seen: &Measurement<NJ>,
        status: &Status,
        told: &Terrain,
    ) -> Option<Terrain> {
        // the head frame as measured: the true one turned onto the measured axis
        let e1: Vector3<f64> = r1.column(0).into_owned();
        let turn = Rotation3::rotation_between(&e1, &Vector3::from(seen.head_axis))
            .unwrap_or_else(Rotation3::identity);
        let r1_seen = turn * r1;
        let head_seen = Vector3::from(seen.head_position);
        let (origin, fans) = rays(&self.sensor.config, &head_seen, &r1_seen);
        for _ in 0..self.scans {
            let ranges = self.sensor.read(truth, head, r1);
            add_scans(&mut self.estimator, &origin, &fans, &ranges);
        }
        let in_use = self.in_use.unwrap_or(*told);
        self.add_contacts(g, &r1_seen, seen, status, &in_use);
        // p_front stays where the estimate in use has it along the edge
        let near = self
            .in_use
            .map_or([head_seen.x, head_seen.y], |t| [t.p_front[0], t.p_front[1]]);
        let latest = self.estimator.estimate(near);
        let mut given = None;
        if let Some(e) = latest.filter(good_enough) {
            let next = match self.in_use {
                Some(old) => toward(&old, &e.terrain),
                None => e.terrain,
            };
            if next.check().is_ok() {
                self.in_use = Some(next);
                given = Some(next);
            }
        }
        let now = self.in_use.unwrap_or(*told);
        self.rows.push(EstimateRow {
            t: seen.t,
            phase: status.phase,
            latest: latest.map(|e| (e.seen, error_of(&e.terrain, truth, head), e.sigma)),
            in_use: now,
            in_use_error: error_of(&now, truth, head),
            given: given.is_some(),
        });
        given
    }

    fn add_contacts<const NJ: usize>(
        &mut self,
        g: &Geometry,
        r1: &Matrix3<f64>,
        seen: &Measurement<NJ>,
        status: &Status,
        in_use: &Terrain,
    ) {
        let on_front = |k: usize| match status.phase {
            Phase::OnFront => true,
            Phase::Straddle => k <= status.i_fe && status.rests_wheel(k),
            Phase::Approach | Phase::HeadAdaptive => false,
        };
        if !(1..=g.wheels).any(on_front) {
            return;
        }
        let body =
            kinematics::body::from_head(g, Vector3::from(seen.head_position), *r1, &seen.psi);
        let n = FrontPlane::new(in_use.p_front, in_use.theta_front).normal();
        for k in (1..=g.wheels).filter(|&k| on_front(k)) {
            self.estimator
                .add_contact((body.wheel(k) - n * g.wheel_radius).into());
        }
    }
}

/// One scan of every fan into `estimator`: the rays from `origin` along
/// each fan's directions, with the ranges read along them.
pub fn add_scans(
    estimator: &mut TerrainEstimator,
    origin: &Vector3<f64>,
    fans: &[Vec<Vector3<f64>>],
    ranges: &[Vec<f64>],
) {
    for (f, (dirs, ranges)) in fans.iter().zip(ranges).enumerate() {
        let scan: Vec<Ray> = dirs
            .iter()
            .zip(ranges)
            .map(|(d, &range)| Ray {
                origin: (*origin).into(),
                direction: (*d).into(),
                range,
            })
            .collect();
        estimator.add_scan(f, &scan);
    }
}

/// Whether an estimate's reported uncertainty is small enough to be given.
fn good_enough(e: &Estimate) -> bool {
    let s = &e.sigma;
    s.height <= GIVE_HEIGHT
        && s.edge <= GIVE_EDGE
        && s.yaw <= GIVE_ANGLE
        && s.tilt.is_none_or(|t| t <= GIVE_ANGLE)
}

fn seen_name(s: Seen) -> &'static str {
    match s {
        Seen::StepUp => "step_up",
        Seen::StepDown => "step_down",
        Seen::RiserTop => "riser_top",
    }
}

/// `estimate.csv`: one row per cycle, the latest estimate's error and
/// reported uncertainty and the error of the terrain in use (mm and degrees).
pub fn write_csv(path: &std::path::Path, rows: &[EstimateRow]) -> std::io::Result<()> {
    use std::fmt::Write;
    let mut s = String::from(
        "t_s,phase,seen,height_err_mm,tilt_err_deg,edge_err_mm,yaw_err_deg,\
         sigma_height_mm,sigma_tilt_deg,sigma_edge_mm,sigma_yaw_deg,given,\
         in_use_height_err_mm,in_use_tilt_err_deg,in_use_edge_err_mm,in_use_yaw_err_deg\n",
    );
    let mm = |x: f64| format!("{:.3}", x * 1e3);
    let deg = |x: f64| format!("{:.4}", x.to_degrees());
    for r in rows {
        let latest = match r.latest {
            Some((seen, e, u)) => format!(
                "{},{},{},{},{},{},{},{},{}",
                seen_name(seen),
                mm(e.height),
                deg(e.tilt),
                mm(e.edge),
                deg(e.yaw),
                mm(u.height),
                u.tilt.map(deg).unwrap_or_default(),
                mm(u.edge),
                deg(u.yaw)
            ),
            None => ",,,,,,,,".into(),
        };
        let e = r.in_use_error;
        let _ = writeln!(
            s,
            "{},{},{latest},{},{},{},{},{}",
            super::log::on_grid(r.t),
            r.phase.name(),
            u8::from(r.given),
            mm(e.height),
            deg(e.tilt),
            mm(e.edge),
            deg(e.yaw)
        );
    }
    super::log::write_atomic(path, s.as_bytes())
}

/// The estimate's part of a run's summary: when it was first given, and
/// its error at the head adaptive motion's start and end and at the end.
pub fn summary(rows: &[EstimateRow]) -> String {
    let line = |what: &str, r: Option<&EstimateRow>| match r {
        Some(r) => {
            let e = r.in_use_error;
            format!(
                "  {what} (t = {:.1} s): height {:+.2} mm, tilt {:.3} deg, edge {:.2} mm, yaw {:+.3} deg\n",
                r.t,
                e.height * 1e3,
                e.tilt.to_degrees(),
                e.edge * 1e3,
                e.yaw.to_degrees()
            )
        }
        None => format!("  {what}: not reached\n"),
    };
    let first = rows.iter().find(|r| r.given);
    let mut s = String::from("terrain estimate (range sensor), error of the estimate in use:\n");
    match first.and_then(|r| r.latest.map(|l| (r.t, l.0))) {
        Some((t, seen)) => s += &format!("  first given at t = {t:.1} s ({})\n", seen_name(seen)),
        None => s += "  never given: the controller kept what it was told\n",
    }
    let ham = rows.iter().position(|r| r.phase == Phase::HeadAdaptive);
    s += &line("at the head adaptive motion's start", ham.map(|i| &rows[i]));
    let ham_end = ham.and_then(|i| rows[i..].iter().find(|r| r.phase != Phase::HeadAdaptive));
    s += &line("at its end", ham_end);
    s += &line("at the end of the run", rows.last());
    s
}
