//! The robot measuring the terrain itself (a scenario with a `[sensor]`):
//! each cycle the range sensor scans from the true head pose, the
//! estimate ([`crate::estimating`]) reads the scans from the measured one
//! with the contacts of the wheels resting on the front plane, and the
//! estimate's error against the true terrain is kept for the log.

use super::range_sensor::RangeSensor;
use crate::estimating::{Estimating, nearest_on_edge};
use crate::sensor::SensorConfig;
use controller::{Measurement, Phase, Status, Terrain};
use estimator::Seen;
use kinematics::Geometry;
use kinematics::frames::FrontPlane;
use nalgebra::{Matrix3, Rotation3, Vector3};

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
    estimating: Estimating,
    scans: usize,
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

impl Sensing {
    pub fn new(config: &SensorConfig, dt: f64, told: Terrain) -> Self {
        Sensing {
            estimating: Estimating::new(config, told),
            scans: config.scans_per_cycle(dt),
            sensor: RangeSensor::new(config.clone()),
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
    ) -> Option<Terrain> {
        // the head frame as measured: the true one turned onto the measured axis
        let e1: Vector3<f64> = r1.column(0).into_owned();
        let turn = Rotation3::rotation_between(&e1, &Vector3::from(seen.head_axis))
            .unwrap_or_else(Rotation3::identity);
        let r1_seen = turn * r1;
        let head_seen = Vector3::from(seen.head_position);
        for _ in 0..self.scans {
            let ranges = self.sensor.read(truth, head, r1);
            self.estimating.add_scan(&head_seen, &r1_seen, &ranges);
        }
        self.estimating
            .add_contacts(g, &head_seen, &r1_seen, &seen.psi, status);
        let given = self.estimating.update([head_seen.x, head_seen.y]);
        let now = self.estimating.in_use();
        self.rows.push(EstimateRow {
            t: seen.t,
            phase: status.phase,
            latest: self
                .estimating
                .latest()
                .map(|e| (e.seen, error_of(&e.terrain, truth, head), e.sigma)),
            in_use: now,
            in_use_error: error_of(&now, truth, head),
            given: given.is_some(),
        });
        given
    }
}

fn seen_name(s: Seen) -> &'static str {
    match s {
        Seen::StepUp => "step_up",
        Seen::StepDown => "step_down",
        Seen::RiserTop => "riser_top",
    }
}

/// The estimate rows of a plant's record, from the terrain the controller
/// replied it used each cycle (the latest estimate itself is not recorded).
pub fn rows_of(sc: &super::scenario::Scenario, rows: &[super::log::Row]) -> Vec<EstimateRow> {
    let t = &sc.setup.terrain;
    let truth = FrontPlane::new(t.p_front, t.theta_front);
    let told = sc.terrain_estimate();
    rows.iter()
        .map(|r| {
            let in_use = r.terrain_in_use.unwrap_or(told);
            let head = Vector3::from(r.measurement.head_position);
            EstimateRow {
                t: r.t,
                phase: r.status.phase,
                latest: None,
                in_use,
                in_use_error: error_of(&in_use, &truth, &head),
                given: in_use != told,
            }
        })
        .collect()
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
    match first {
        Some(r) => {
            let seen = r
                .latest
                .map_or(String::new(), |l| format!(" ({})", seen_name(l.0)));
            s += &format!("  first given at t = {:.1} s{seen}\n", r.t);
        }
        None => s += "  never given: the controller kept what it was told\n",
    }
    let ham = rows.iter().position(|r| r.phase == Phase::HeadAdaptive);
    s += &line("at the head adaptive motion's start", ham.map(|i| &rows[i]));
    let ham_end = ham.and_then(|i| rows[i..].iter().find(|r| r.phase != Phase::HeadAdaptive));
    s += &line("at its end", ham_end);
    s += &line("at the end of the run", rows.last());
    s
}
