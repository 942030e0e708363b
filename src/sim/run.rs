//! Running a scenario: controller and plant in a loop, logged.

use super::clearance::min_clearance;
use super::faults::{Faults, Noise};
use super::log::{LogWriter, PlantState, Row, Sensed};
use super::metrics::{Metrics, measure, settle_time};
use super::plant::Plant;
use super::scenario::Scenario;
use anyhow::{Context, Result};
use controller::{Command, Controller, Measurement};
use kinematics::RobotKinematics;
use kinematics::frames::FrontPlane;
use kinematics::interface::RobotVisitor;
use nalgebra::Vector3;
use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, Ordering};

/// Set by Ctrl-C: the run stops at the end of the cycle and leaves a valid, truncated log.
pub static STOP: AtomicBool = AtomicBool::new(false);

/// The outcome of a run.
pub struct RunResult {
    pub rows: Vec<Row>,
    pub metrics: Metrics,
    /// How the run ended: `complete`, `interrupted`, or the controller's error.
    pub ended: String,
    /// The terrain estimate of each cycle (with a `[sensor]` only).
    pub estimates: Vec<super::sensing::EstimateRow>,
}

/// Options of a run beyond the scenario file.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Write the log (`log.csv` in the scenario's output folder).
    pub write: bool,
    pub progress: bool,
}

struct Runner<'a> {
    scenario: &'a Scenario,
    options: RunOptions,
}

/// What the controller sees of the plant's measurements: delayed by
/// `delay_cycles` and noisy, as the scenario's `[faults]` say.
struct Sensors<const NJ: usize> {
    history: VecDeque<Measurement<NJ>>,
    noise: Noise,
}

impl<const NJ: usize> Sensors<NJ> {
    fn new(f: &Faults) -> Self {
        Sensors {
            history: VecDeque::new(),
            noise: Noise::new(f.seed),
        }
    }

    fn seen(&mut self, f: &Faults, meas: Measurement<NJ>, t: f64) -> Measurement<NJ> {
        self.history.push_back(meas);
        while self.history.len() > f.delay_cycles + 1 {
            self.history.pop_front();
        }
        let mut seen = self.history[0];
        seen.t = t;
        if f.none() {
            return seen;
        }
        let noise = &mut self.noise;
        for x in seen.head_position.iter_mut() {
            *x += f.head_position_noise * noise.gaussian();
        }
        let e = Vector3::from(seen.head_axis)
            + Vector3::new(noise.gaussian(), noise.gaussian(), noise.gaussian())
                * f.head_angle_noise;
        seen.head_axis = e.normalize().into();
        for q in seen.psi.iter_mut() {
            *q += f.joint_noise * noise.gaussian();
        }
        seen
    }
}

impl Runner<'_> {
    /// Move the plant one cycle under `cmd` (the servos' error and a
    /// slipping wheel from the faults); the row of the cycle.
    fn advance<const N: usize, const NJ: usize>(
        &self,
        plant: &mut Plant,
        front: &FrontPlane<f64>,
        meas: &Measurement<NJ>,
        cmd: &Command<NJ>,
    ) -> Row {
        let sc = self.scenario;
        let f = &sc.faults;
        let t = meas.t;
        let body = plant.body();
        let (clearance, link) = min_clearance(&sc.setup.geometry, front, &body, 20);
        let support: Vec<bool> = (1..=N).map(|k| cmd.status.rests_wheel(k)).collect();
        let slip = f
            .slip(f.slip_wheel, t)
            .filter(|_| f.slip_wheel > 0)
            .map(|v| (f.slip_wheel, v));
        // the servos: each joint moves at (1 + servo_error) times its
        // command, a stalled one not at all
        let mut moved = cmd.psi_dot.map(|rate| rate * (1.0 + f.servo_error));
        for (j, rate) in moved.iter_mut().enumerate() {
            if f.stalled(j + 1, t) {
                *rate = 0.0;
            }
        }
        let dt = sc.setup.params.dt;
        let report = plant.advance_with_slip(&moved, dt, sc.simulation.substeps, &support, slip);
        let r1 = body.frame(1);
        Row {
            terrain_in_use: None,
            t,
            status: cmd.status,
            measurement: Sensed {
                head_position: meas.head_position,
                head_frame: std::array::from_fn(|k| r1[(k / 3, k % 3)]),
                psi: meas.psi.to_vec(),
            },
            command: cmd.psi_dot.to_vec(),
            plant: PlantState {
                min_clearance: clearance,
                clearance_link: link,
                skid: report.skid,
                grounded: report.grounded,
                joint_stop: report.joint_stop,
                loads: report.loads,
                housing: Vec::new(),
                tipped: report.tipped,
            },
        }
    }
}

impl RobotVisitor for Runner<'_> {
    type Output = Result<RunResult>;
    fn visit<const N: usize, const NJ: usize, const MC: usize, R: RobotKinematics<N, NJ, MC>>(
        self,
        robot: &R,
    ) -> Result<RunResult> {
        let sc = self.scenario;
        let (g, terrain) = (&sc.setup.geometry, &sc.setup.terrain);
        let front = FrontPlane::new(terrain.p_front, terrain.theta_front);
        let mut plant = Plant::from_scenario(sc);
        let mut sensors = Sensors::<NJ>::new(&sc.faults);
        let params = sc.setup.params;
        let told = sc.terrain_estimate();
        let mut ctl = Controller::<_, N, NJ, MC>::new(robot, params, told)?;
        let mut sensing = sc
            .setup
            .sensor
            .as_ref()
            .map(|s| super::sensing::Sensing::new(s, params.dt, told));
        let mut status = controller::Status::new(ctl.phase());
        let mut writer = if self.options.write {
            std::fs::create_dir_all(&sc.output)
                .with_context(|| format!("creating {}", sc.output.display()))?;
            Some(LogWriter::create(&sc.output.join("log.csv"), NJ)?)
        } else {
            None
        };
        let cycles = (sc.duration / params.dt).round() as usize;
        let mut rows = Vec::with_capacity(cycles.min(100_000));
        let mut ended = "complete".to_string();
        let mut progress = Progress::default();
        for cycle in 0..cycles {
            if STOP.load(Ordering::Relaxed) {
                ended = "interrupted".into();
                break;
            }
            let t = super::log::on_grid(cycle as f64 * params.dt);
            let meas = plant.measurement::<NJ>(t);
            let seen = sensors.seen(&sc.faults, meas, t);
            if let Some(sensing) = sensing.as_mut() {
                let body = plant.body();
                let r1 = *body.frame(1);
                if let Some(estimate) = sensing.cycle(g, &front, body.head(), &r1, &seen, &status) {
                    // a refused estimate leaves the one in use
                    let _ = ctl.set_terrain(estimate);
                }
            }
            let cmd = match ctl.step(&seen) {
                Ok(c) => c,
                Err(e) => {
                    ended = format!("controller error at t = {t:.1} s: {e}");
                    break;
                }
            };
            status = cmd.status;
            let mut row = self.advance::<N, NJ>(&mut plant, &front, &meas, &cmd);
            if sensing.is_some() {
                row.terrain_in_use = Some(*ctl.terrain());
            }
            if let Some(w) = writer.as_mut() {
                w.write(&row)?;
            }
            if self.options.progress {
                progress.report(&row, cycle, sc.duration);
            }
            rows.push(row);
        }
        if let Some(w) = writer {
            w.finish(&ended)?;
        }
        let metrics = measure(g, &front, &rows, settle_time(&params));
        Ok(RunResult {
            rows,
            metrics,
            ended,
            estimates: sensing.map(|s| s.rows).unwrap_or_default(),
        })
    }
}

/// A line on stderr at every change of the connection part and every 100 cycles.
#[derive(Default)]
struct Progress {
    last: String,
}

impl Progress {
    fn report(&mut self, row: &Row, cycle: usize, duration: f64) {
        let s = &row.status;
        let phase = format!("{} i_fe={} i_re={}", s.phase.name(), s.i_fe, s.i_re);
        if phase != self.last || cycle.is_multiple_of(100) {
            eprintln!("  t = {:6.1} / {duration:.0} s  {phase}", row.t);
            self.last = phase;
        }
    }
}

/// Call `visitor` with the generated robot of scenario `sc` (checked against its robot file).
pub fn visit_robot<V: RobotVisitor>(sc: &Scenario, visitor: V) -> Result<V::Output> {
    crate::setup::visit_robot(&sc.setup, visitor)
}

/// Run `scenario` on its robot's generated kinematics.
/// Refused: a scenario with a shove (`faults.shove_link`), a force the
/// kinematic plant cannot apply.
pub fn run(scenario: &Scenario, options: RunOptions) -> Result<RunResult> {
    if scenario.faults.shove_link > 0 {
        anyhow::bail!(
            "{}: faults.shove_link: the kinematic plant moves the robot as its joints and \
             wheels say and has no forces to shove it with; run this scenario in a physics \
             plant (python3 physics/mujoco_plant.py {})",
            scenario.setup.file,
            scenario.setup.file
        );
    }
    visit_robot(scenario, Runner { scenario, options })?
}
