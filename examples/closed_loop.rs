//! The controller in a control loop, closed with the kinematic simulation:
//! what a robot's loop does each cycle, with the plant standing in for the
//! robot's sensors and motors.
//!
//!     cargo run --release --example closed_loop [SCENARIO]
//!
//! (default `scenarios/condition1.toml`; the robot must be the paper's). The
//! controller is built once, moved to a control thread (it is `Send`), and
//! stepped every cycle with the measurement; a refused measurement is
//! reported and the cycle skipped, as a robot would hold its joints.

use anyhow::{Context, Result, bail};
use controller::{Controller, Phase};
use snakecross::sim::plant::Plant;
use snakecross::sim::scenario::Scenario;
use std::path::{Path, PathBuf};

fn main() -> Result<()> {
    let file = std::env::args()
        .nth(1)
        .map_or_else(|| PathBuf::from("scenarios/condition1.toml"), PathBuf::from);
    let sc = Scenario::from_file(&file, Path::new("."))?;
    if sc.setup.geometry.name != "paper" {
        bail!(
            "{}: this example is written for the paper's robot",
            file.display()
        );
    }

    // Construct once: the generated robot, the parameters, the terrain estimate.
    let mut ctl = Controller::<_, 9, 17, 7>::new(
        generated::Paper::new(),
        sc.setup.params,
        sc.terrain_estimate(),
    )
    .with_context(|| format!("{}: building the controller", file.display()))?;
    let mut plant = Plant::from_scenario(&sc);
    let dt = sc.setup.params.dt;
    let cycles = (sc.duration / dt).round() as usize;

    // The loop runs on its own thread, as it would next to a robot's drivers.
    let report = std::thread::spawn(move || {
        let mut refused = 0;
        let mut degraded = 0;
        let mut phase = Phase::Approach;
        let mut reached = None;
        for cycle in 0..cycles {
            let t = cycle as f64 * dt;
            // 1. measure: head pose, joint angles, time
            let measurement = plant.measurement::<17>(t);
            // 2. command: joint rates and status
            let command = match ctl.step(&measurement) {
                Ok(c) => c,
                Err(e) => {
                    eprintln!("t = {t:.1} s: measurement refused: {e}");
                    refused += 1;
                    continue;
                }
            };
            let s = command.status;
            if s.phase != phase {
                println!("t = {t:6.1} s  {} -> {}", phase.name(), s.phase.name());
                phase = s.phase;
                if phase == Phase::OnFront {
                    reached = Some(t);
                }
            }
            degraded += s.degraded as usize;
            // 3. actuate: the plant moves its joints at the commanded rates for one cycle
            let support: Vec<bool> = (1..=9).map(|k| s.rests_wheel(k)).collect();
            plant.advance(&command.psi_dot, dt, sc.simulation.substeps, &support);
        }
        (reached, refused, degraded)
    })
    .join()
    .expect("the control thread");

    let (reached, refused, degraded) = report;
    println!("{cycles} cycles, {refused} measurements refused, {degraded} degraded cycles");
    match reached {
        Some(t) => println!("whole robot on the front plane at t = {t:.1} s"),
        None => bail!("the robot did not reach the front plane"),
    }
    Ok(())
}
