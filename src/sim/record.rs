//! Records of another plant (one JSON object per cycle, as
//! `physics/mujoco_plant.py` writes them) read into log rows, so that a
//! physics run is judged by the same metrics, summary and plots as the
//! kinematic simulation.

use super::clearance::min_clearance;
use super::log::{PlantState, Row, Sensed};
use super::scenario::Scenario;
use anyhow::{Context, Result, bail};
use controller::{Phase, Status};
use kinematics::frames::FrontPlane;
use serde::Deserialize;
use std::path::Path;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Cycle {
    t: f64,
    measurement: Measured,
    command: Vec<f64>,
    /// `None` where the controller refused the measurement (the joints held).
    status: Option<Status>,
    #[serde(default)]
    error: Option<serde_json::Value>,
    plant: PlantRecord,
    /// The terrain the controller used, where it estimated it (a `[sensor]`).
    #[serde(default)]
    terrain: Option<controller::Terrain>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Measured {
    head_position: [f64; 3],
    head_frame: [f64; 9],
    psi: Vec<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PlantRecord {
    loads: Vec<f64>,
    grounded: Vec<bool>,
    skid: f64,
    joint_stop: bool,
    /// Links (1-based) whose housing touched the terrain.
    housing_contacts: Vec<usize>,
}

/// A plant's record as log rows, how it ended, and the cycles whose
/// measurement the controller refused (with the reply's error).
pub struct Record {
    pub rows: Vec<Row>,
    pub ended: String,
    pub refused: Vec<(f64, String)>,
}

/// Read the record at `path` of scenario `sc`'s robot.
pub fn read(sc: &Scenario, path: &Path) -> Result<Record> {
    let g = &sc.setup.geometry;
    let t = &sc.setup.terrain;
    let front = FrontPlane::new(t.p_front, t.theta_front);
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut record = Record {
        rows: Vec::new(),
        ended: "incomplete (no end line)".into(),
        refused: Vec::new(),
    };
    let mut last = Status::new(Phase::Approach);
    for (i, line) in text.lines().enumerate() {
        let at = || format!("{}: line {}", path.display(), i + 1);
        if let Ok(end) = serde_json::from_str::<serde_json::Value>(line)
            && let Some(how) = end.get("end").and_then(|e| e.as_str())
        {
            record.ended = how.to_string();
            continue;
        }
        let c: Cycle = serde_json::from_str(line).with_context(at)?;
        if c.measurement.psi.len() != g.joints() || c.plant.loads.len() != 2 * g.wheels {
            bail!("{}: not a record of robot `{}`", at(), g.name);
        }
        let status = match c.status {
            Some(s) => s,
            None => {
                record
                    .refused
                    .push((c.t, c.error.map(|e| e.to_string()).unwrap_or_default()));
                Status {
                    switched: false,
                    ..last
                }
            }
        };
        last = status;
        let mut row = Row {
            terrain_in_use: c.terrain,
            t: c.t,
            status,
            measurement: Sensed {
                head_position: c.measurement.head_position,
                head_frame: c.measurement.head_frame,
                psi: c.measurement.psi,
            },
            command: c.command,
            plant: PlantState {
                min_clearance: 0.0,
                clearance_link: 0,
                skid: c.plant.skid,
                grounded: c.plant.grounded,
                joint_stop: c.plant.joint_stop,
                loads: c.plant.loads,
                housing: (1..=2 * g.wheels)
                    .map(|j| c.plant.housing_contacts.contains(&j))
                    .collect(),
                // a physics plant tips by itself: its support margin says when
                tipped: false,
            },
        };
        let body = super::metrics::body_of(g, &row);
        (row.plant.min_clearance, row.plant.clearance_link) = min_clearance(g, &front, &body, 20);
        record.rows.push(row);
    }
    Ok(record)
}

/// A record judged as `report` judges it: its metrics (from the logged
/// pose with the body model) and its verdict on the scenario's physics bars.
pub struct Judged {
    pub record: Record,
    pub metrics: super::metrics::Metrics,
    pub verdict: super::verdict::Verdict,
}

/// Read and judge the record at `path` of scenario `sc`.
pub fn judge(sc: &Scenario, path: &Path) -> Result<Judged> {
    let record = read(sc, path)?;
    let t = &sc.setup.terrain;
    let front = FrontPlane::new(t.p_front, t.theta_front);
    let settle = super::metrics::settle_time(&sc.setup.params);
    let metrics = super::metrics::measure(&sc.setup.geometry, &front, &record.rows, settle);
    let verdict = super::verdict::judge(
        &metrics,
        &record.ended,
        &sc.physics_bars,
        sc.setup.geometry.joint_limit,
    );
    Ok(Judged {
        record,
        metrics,
        verdict,
    })
}
