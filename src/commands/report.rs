//! `report SCENARIO RECORD`: another plant's record of a scenario (a physics
//! run) judged like a kinematic run: the log, the summary and the plots.

use super::run::{fail_on, write_result, write_summary_and_plots};
use anyhow::Result;
use snakecross::sim::log::LogWriter;
use snakecross::sim::result::ScenarioResult;
use snakecross::sim::scenario::Scenario;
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
    let judged = snakecross::sim::record::judge(&sc, record)?;
    let (rec, metrics, verdict) = (judged.record, judged.metrics, judged.verdict);
    std::fs::create_dir_all(&sc.output)?;
    let mut log = LogWriter::create(&sc.output.join("log.csv"), sc.setup.geometry.joints())?;
    for row in &rec.rows {
        log.write(row)?;
    }
    log.finish(&rec.ended)?;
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
    summary += &verdict.text();
    write_summary_and_plots(&sc, &rec.rows, &summary, &sc.physics_bars)?;
    write_result(
        &sc,
        &ScenarioResult::of(&sc.name, "record", &metrics, &verdict),
    )?;
    fail_on(&verdict, &sc.name, report_only)
}
