//! `report SCENARIO RECORD`: another plant's record of a scenario (a physics
//! run) judged like a kinematic run: the log, the summary and the plots.

use super::run::{fail_on, write_result, write_summary_and_plots};
use anyhow::Result;
use kinematics::frames::FrontPlane;
use snakecross::sim::log::LogWriter;
use snakecross::sim::metrics::{measure, settle_time};
use snakecross::sim::result::ScenarioResult;
use snakecross::sim::scenario::Scenario;
use snakecross::sim::verdict::judge;
use std::path::{Path, PathBuf};

pub fn run(
    root: &Path,
    scenario: &Path,
    record: &Path,
    out: Option<PathBuf>,
    report_only: bool,
) -> Result<()> {
    let mut sc = Scenario::from_file(scenario, root)?;
    // beside the record unless told: the scenario's `output` holds the
    // kinematic run's summary, judged on other bars
    sc.output = out.unwrap_or_else(|| match record.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    });
    let rec = snakecross::sim::record::read(&sc, record)?;
    std::fs::create_dir_all(&sc.output)?;
    let mut log = LogWriter::create(&sc.output.join("log.csv"), sc.setup.geometry.joints())?;
    for row in &rec.rows {
        log.write(row)?;
    }
    log.finish(&rec.ended)?;
    let t = &sc.setup.terrain;
    let front = FrontPlane::new(t.p_front, t.theta_front);
    let settle = settle_time(&sc.setup.params);
    let metrics = measure(&sc.setup.geometry, &front, &rec.rows, settle);
    println!(
        "record of {} ({}): {} cycles, {}",
        sc.name,
        record.display(),
        rec.rows.len(),
        rec.ended
    );
    let mut summary = String::new();
    if rec.ended != "complete" {
        summary += &format!("the plant's run ended early: {}\n", rec.ended);
    }
    summary += &metrics.summary(&sc.setup.geometry);
    if !rec.refused.is_empty() {
        let (t, why) = &rec.refused[0];
        summary += &format!(
            "measurements refused by the controller (joints held): {} cycles, first at t = {t:.1} s: {why}\n",
            rec.refused.len()
        );
    }
    if sc.setup.sensor.is_some() {
        use snakecross::sim::{plot, sensing};
        let estimates = sensing::rows_of(&sc, &rec.rows);
        summary += &sensing::summary(&estimates);
        sensing::write_csv(&sc.output.join("estimate.csv"), &estimates)?;
        plot::estimate(&sc.output.join("estimate.svg"), &estimates)
            .map_err(|e| anyhow::anyhow!("plotting: {e}"))?;
    }
    let verdict = judge(
        &metrics,
        &rec.ended,
        &sc.physics_bars,
        sc.setup.geometry.joint_limit,
    );
    summary += &verdict.text();
    write_summary_and_plots(&sc, &rec.rows, &summary, &sc.physics_bars)?;
    write_result(
        &sc,
        &ScenarioResult::of(&sc.name, "record", &metrics, &verdict),
    )?;
    fail_on(&verdict, &sc.name, report_only)
}
