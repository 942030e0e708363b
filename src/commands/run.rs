//! `run SCENARIO`: simulate and report.

use anyhow::Result;
use snakecross::sim::log::Row;
use snakecross::sim::result::ScenarioResult;
use snakecross::sim::run::{RunOptions, run as simulate};
use snakecross::sim::scenario::Scenario;
use snakecross::sim::verdict::{Verdict, judge};
use std::path::{Path, PathBuf};

pub fn run(root: &Path, scenario: &Path, out: Option<PathBuf>, report_only: bool) -> Result<()> {
    let mut sc = Scenario::from_file(scenario, root)?;
    if let Some(o) = out {
        sc.output = o;
    }
    run_scenario(&sc, report_only)
}

/// Simulate `sc` with its log, plots and summary, as `run` does; an error
/// if a bar fails (unless `report_only`).
pub fn run_scenario(sc: &Scenario, report_only: bool) -> Result<()> {
    println!(
        "scenario {} ({}), robot {}, {} s simulated",
        sc.name, sc.setup.file, sc.setup.geometry.name, sc.duration
    );
    // Ctrl-C stops the run at the end of a cycle; the log is closed with `# end: interrupted`
    ctrlc::set_handler(|| {
        snakecross::sim::run::STOP.store(true, std::sync::atomic::Ordering::Relaxed)
    })
    .map_err(|e| anyhow::anyhow!("installing the Ctrl-C handler: {e}"))?;
    let started = std::time::Instant::now();
    let result = simulate(
        sc,
        RunOptions {
            write: true,
            progress: true,
        },
    )?;
    println!(
        "run {} after {} cycles ({:.1} s wall)",
        result.ended,
        result.rows.len(),
        started.elapsed().as_secs_f64()
    );
    let verdict = judge(
        &result.metrics,
        &result.ended,
        &sc.bars,
        sc.setup.geometry.joint_limit,
    );
    let mut summary = result.metrics.summary(&sc.setup.geometry);
    if !result.estimates.is_empty() {
        use snakecross::sim::{plot, sensing};
        summary += &sensing::summary(&result.estimates);
        sensing::write_csv(&sc.output.join("estimate.csv"), &result.estimates)?;
        plot::estimate(&sc.output.join("estimate.svg"), &result.estimates)
            .map_err(|e| anyhow::anyhow!("plotting: {e}"))?;
    }
    summary += &verdict.text();
    write_summary_and_plots(sc, &result.rows, &summary, &sc.bars)?;
    write_result(
        sc,
        &ScenarioResult::of(&sc.name, "kinematic", &result.metrics, &verdict),
    )?;
    // an interrupted run ends with its outputs written and exit 130: its
    // verdict judges only the cycles run, so it is neither a pass nor a
    // failure of the bars
    if result.ended == "interrupted" {
        return Err(super::Interrupted.into());
    }
    fail_on(&verdict, &sc.name, report_only)
}

/// Write a run's headline figures beside its summary (`result.json`, what
/// `snakecross results` reads).
pub fn write_result(sc: &Scenario, result: &ScenarioResult) -> Result<()> {
    let text = serde_json::to_string_pretty(result)? + "\n";
    snakecross::sim::log::write_atomic(&sc.output.join("result.json"), text.as_bytes())?;
    Ok(())
}

/// The command's error when a bar failed (none with `report_only`).
pub fn fail_on(verdict: &Verdict, name: &str, report_only: bool) -> Result<()> {
    if verdict.passed() || report_only {
        return Ok(());
    }
    anyhow::bail!(
        "{name} failed its bars: {} (the summary says by how much; --report-only exits 0)",
        verdict.failed().join(", ")
    )
}

/// Print the summary, and write it and the plots into the scenario's output folder.
pub fn write_summary_and_plots(
    sc: &Scenario,
    rows: &[Row],
    summary: &str,
    bars: &snakecross::sim::verdict::Bars,
) -> Result<()> {
    print!("{summary}");
    snakecross::sim::log::write_atomic(&sc.output.join("summary.txt"), summary.as_bytes())?;
    let t = &sc.setup.terrain;
    let front = kinematics::frames::FrontPlane::new(t.p_front, t.theta_front);
    snakecross::sim::plot::all(&sc.output, &sc.setup.geometry, &front, rows, bars)
        .map_err(|e| anyhow::anyhow!("plotting: {e}"))?;
    let title = format!("snakecross: {}", sc.output.display());
    snakecross::sim::replay::write(
        &sc.output.join("replay.html"),
        &title,
        &sc.setup.geometry,
        &front,
        rows,
    )?;
    snakecross::sim::mcap::write(&sc.output.join("run.mcap"), sc, rows)?;
    println!("outputs in {}", sc.output.display());
    Ok(())
}
