//! Running a scenario: controller and plant in a loop, logged.

use super::log::{LogWriter, Row};
use super::metrics::{Metrics, measure};
use super::plant::{Plant, min_clearance};
use super::scenario::Scenario;
use anyhow::{Context, Result};
use controller::{Controller, Measurement};
use kinematics::RobotKinematics;
use kinematics::frames::FrontPlane;
use kinematics::interface::RobotVisitor;
use nalgebra::Vector3;
use std::sync::atomic::{AtomicBool, Ordering};

/// Set by Ctrl-C: the run stops at the end of the cycle and leaves a valid, truncated log.
pub static STOP: AtomicBool = AtomicBool::new(false);

/// The outcome of a run.
pub struct RunResult {
    pub rows: Vec<Row>,
    pub metrics: Metrics,
    /// How the run ended: `complete`, `interrupted`, or the controller's error.
    pub ended: String,
}

/// Options of a run beyond the scenario file.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Write the log here (a `log.csv` in the scenario's output folder if None and `write` is set).
    pub write: bool,
    pub progress: bool,
}

struct Runner<'a> {
    scenario: &'a Scenario,
    options: RunOptions,
}

impl RobotVisitor for Runner<'_> {
    type Output = Result<RunResult>;
    fn visit<const N: usize, const NJ: usize, const MC: usize, R: RobotKinematics<N, NJ, MC>>(
        self,
        robot: &R,
    ) -> Result<RunResult> {
        let sc = self.scenario;
        let g = &sc.geometry;
        let front = FrontPlane::new(sc.p_front, sc.theta_front);
        let mut plant = Plant::from_scenario(sc);
        let f = &sc.faults;
        let mut noise = super::faults::Noise::new(f.seed);
        let mut history: std::collections::VecDeque<Measurement<NJ>> =
            std::collections::VecDeque::new();
        let mut ctl = Controller::<_, N, NJ, MC>::new(robot, sc.params, sc.terrain_estimate())?;
        let mut writer = if self.options.write {
            std::fs::create_dir_all(&sc.output)
                .with_context(|| format!("creating {}", sc.output.display()))?;
            Some(LogWriter::create(&sc.output.join("log.csv"), NJ)?)
        } else {
            None
        };
        let dt = sc.params.dt;
        let cycles = (sc.duration / dt).round() as usize;
        let mut rows = Vec::with_capacity(cycles.min(100_000));
        let mut ended = "complete".to_string();
        let mut last_phase = String::new();
        for cycle in 0..cycles {
            if STOP.load(Ordering::Relaxed) {
                ended = "interrupted".into();
                break;
            }
            let t = cycle as f64 * dt;
            let meas = plant.measurement::<NJ>(t);
            // what the controller sees: delayed and noisy
            history.push_back(meas);
            while history.len() > f.delay_cycles + 1 {
                history.pop_front();
            }
            let mut seen = history[0];
            seen.t = t;
            if !f.none() {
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
            }
            let cmd = match ctl.step(&seen) {
                Ok(c) => c,
                Err(e) => {
                    ended = format!("controller error at t = {t:.1} s: {e}");
                    break;
                }
            };
            let body = plant.body();
            let (clearance, link) = min_clearance(g, &front, &body, 20);
            let support = resting_wheels(cmd.status.phase, cmd.status.i_fe, cmd.status.i_re, N);
            let slip = f
                .slip(f.slip_wheel, t)
                .filter(|_| f.slip_wheel > 0)
                .map(|v| (f.slip_wheel, v));
            // the servos: each joint moves at (1 + servo_error) times its command
            let mut moved = cmd.psi_dot;
            for rate in moved.iter_mut() {
                *rate *= 1.0 + f.servo_error;
            }
            let report = plant.advance_with_slip(&moved, dt, sc.substeps, &support, slip);
            let st = cmd.status;
            let mut r1 = [0.0; 9];
            for (k, x) in r1.iter_mut().enumerate() {
                *x = body.frame(1)[(k / 3, k % 3)];
            }
            let row = Row {
                t,
                phase: st.phase.name().into(),
                i_fe: st.i_fe,
                i_re: st.i_re,
                front_transition: st.front_transition,
                switched: st.switched,
                w_h: st.w_h,
                w_hd: st.w_hd,
                r: st.r,
                r_d: st.r_d,
                r_len: st.r_len,
                r_h: st.r_h,
                r_hd: st.r_hd,
                psi: meas.psi.to_vec(),
                psi_dot: cmd.psi_dot.to_vec(),
                head: meas.head_position,
                r1,
                min_clearance: clearance,
                clearance_link: link,
                sigma_min: st.sigma_min,
                damping: st.damping,
                cond_a: st.cond_a,
                skid: report.skid,
                grounded: report
                    .grounded
                    .iter()
                    .map(|&x| if x { '1' } else { '0' })
                    .collect(),
                speed_limited: st.speed_limited,
                angle_limited: st.angle_limited,
                joint_stop: report.joint_stop,
                degraded: st.degraded(),
                head_bias: st.head_bias,
            };
            if let Some(w) = writer.as_mut() {
                w.write(&row)?;
            }
            if self.options.progress {
                let phase = format!("{} i_fe={} i_re={}", row.phase, row.i_fe, row.i_re);
                if phase != last_phase || cycle % 100 == 0 {
                    eprintln!("  t = {t:6.1} / {:.0} s  {phase}", sc.duration);
                    last_phase = phase;
                }
            }
            rows.push(row);
        }
        if let Some(w) = writer {
            w.finish(&ended)?;
        }
        let settle = sc.params.interpolation_time
            + 3.0 / sc.params.k_c.iter().fold(f64::INFINITY, |a, &k| a.min(k));
        let metrics = measure(g, &front, &rows, settle);
        Ok(RunResult {
            rows,
            metrics,
            ended,
        })
    }
}

/// Call `visitor` with the generated robot of scenario `sc` (checked against its robot file).
pub fn visit_robot<V: RobotVisitor>(sc: &Scenario, visitor: V) -> Result<V::Output> {
    crate::generated_robot::visit(&sc.file, &sc.robot_file, &sc.geometry, visitor)
}

/// Wheels the control scheme rests on the ground in the phase, `i_fe` and
/// `i_re` a command's status reports.
pub fn resting_wheels(phase: controller::Phase, i_fe: usize, i_re: usize, n: usize) -> Vec<bool> {
    use controller::Phase;
    (1..=n)
        .map(|k| match phase {
            Phase::Approach | Phase::OnFront => true,
            Phase::HeadAdaptive => k >= i_re,
            Phase::Straddle => k <= i_fe || k >= i_re,
        })
        .collect()
}

/// Run `scenario` on its robot's generated kinematics.
pub fn run(scenario: &Scenario, options: RunOptions) -> Result<RunResult> {
    visit_robot(scenario, Runner { scenario, options })?
}
