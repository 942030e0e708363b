//! `run SCENARIO`: simulate and report.

use anyhow::Result;
use snakecross::sim::run::{RunOptions, run as simulate};
use snakecross::sim::scenario::Scenario;
use std::path::{Path, PathBuf};

pub fn run(root: &Path, scenario: &Path, out: Option<PathBuf>) -> Result<()> {
    let mut sc = Scenario::from_file(scenario, root)?;
    if let Some(o) = out {
        sc.output = o;
    }
    println!(
        "scenario {} ({}), robot {}, {} s simulated",
        sc.name, sc.file, sc.geometry.name, sc.duration
    );
    let started = std::time::Instant::now();
    let result = simulate(
        &sc,
        RunOptions {
            write: true,
            progress: true,
        },
    )?;
    let summary = result.metrics.summary(&sc.geometry);
    println!(
        "run {} after {} cycles ({:.1} s wall)",
        result.ended,
        result.rows.len(),
        started.elapsed().as_secs_f64()
    );
    print!("{summary}");
    std::fs::write(sc.output.join("summary.txt"), &summary)?;
    let front = kinematics::frames::FrontPlane::new(sc.p_front, sc.theta_front);
    snakecross::sim::plot::all(&sc.output, &sc.geometry, &front, &result.rows)
        .map_err(|e| anyhow::anyhow!("plotting: {e}"))?;
    println!("outputs in {}", sc.output.display());
    Ok(())
}
