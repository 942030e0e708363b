//! A run's headline figures, as one row of RESULTS.md: written by `run` and
//! `report` beside the summary (`result.json`), read back by `results`.

use super::metrics::Metrics;
use super::verdict::Verdict;
use serde::{Deserialize, Serialize};

/// The figures of one run of a scenario in one plant (SI units but where
/// the name says otherwise).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScenarioResult {
    /// The scenario's name (its file's stem).
    pub scenario: String,
    /// `kinematic`, or the physics plant that recorded it (`mujoco`).
    pub plant: String,
    /// Every bar held.
    pub passed: bool,
    /// The bars that failed.
    pub failed: Vec<String>,
    /// When the final phase on the front plane began \[s\].
    pub on_front_s: Option<f64>,
    /// Head RMS and max tracking error after the head adaptive motion \[mm\].
    pub head_rms_mm: f64,
    pub head_max_mm: f64,
    /// Heading RMS error \[deg\].
    pub heading_rms_deg: f64,
    /// The worst `r` at the end of an interval between switches \[mm\], \[deg\].
    pub worst_r_mm: f64,
    pub worst_r_deg: f64,
    /// Smallest clearance of the centre line \[mm\].
    pub clearance_mm: f64,
    /// Smallest support margin \[mm\].
    pub support_margin_mm: f64,
    /// Least normal load on a rested wheel pair \[N\] (none where the plant
    /// gave no loads).
    pub least_rested_load_n: Option<f64>,
    /// Largest joint angle \[rad\].
    pub largest_joint_rad: f64,
    /// Cycles with a link housing on the terrain.
    pub housing_cycles: usize,
}

impl ScenarioResult {
    /// The row of a run judged `verdict`.
    pub fn of(scenario: &str, plant: &str, m: &Metrics, verdict: &Verdict) -> ScenarioResult {
        let worst_r = m.worst_contact(|_| true);
        ScenarioResult {
            scenario: scenario.to_string(),
            plant: plant.to_string(),
            passed: verdict.passed(),
            failed: verdict.failed().iter().map(|s| s.to_string()).collect(),
            on_front_s: m.reached_front_at,
            head_rms_mm: m.tracking_rms * 1e3,
            head_max_mm: m.tracking_max * 1e3,
            heading_rms_deg: m.heading_rms.to_degrees(),
            worst_r_mm: worst_r.0 * 1e3,
            worst_r_deg: worst_r.1.to_degrees(),
            clearance_mm: m.min_clearance * 1e3,
            support_margin_mm: m.min_support_margin * 1e3,
            least_rested_load_n: m
                .least_rested_load
                .is_finite()
                .then_some(m.least_rested_load),
            largest_joint_rad: m.max_joint_angle,
            housing_cycles: m.housing_cycles,
        }
    }

    /// The header of [`ScenarioResult::row`]'s table.
    pub const HEADER: &'static str = "| scenario | verdict | on the front plane | head RMS / max | heading RMS | worst r at a switch | smallest clearance | smallest support margin | least load on a rested pair | largest joint |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";

    /// One Markdown table row.
    pub fn row(&self) -> String {
        let verdict = if self.passed {
            "PASS".to_string()
        } else {
            format!("**FAIL** ({})", self.failed.join(", "))
        };
        let on_front = self
            .on_front_s
            .map_or("**no**".to_string(), |t| format!("{t:.0} s"));
        let load = self
            .least_rested_load_n
            .map_or("n/a".to_string(), |l| format!("{l:.2} N"));
        format!(
            "| `{}` | {verdict} | {on_front} | {:.2} / {:.2} mm | {:.2} deg | {:.2} mm, {:.2} deg | {:.2} mm | {:.1} mm | {load} | {:.2} rad |\n",
            self.scenario,
            self.head_rms_mm,
            self.head_max_mm,
            self.heading_rms_deg,
            self.worst_r_mm,
            self.worst_r_deg,
            self.clearance_mm,
            self.support_margin_mm,
            self.largest_joint_rad,
        )
    }
}

/// One family sweep's table (`sweep.csv`) summed up.
#[derive(Clone, Debug, PartialEq)]
pub struct FamilyResult {
    /// The folder's name under `results/families/`: the family and seed.
    pub name: String,
    /// Runs, and those that passed every bar and crossed.
    pub runs: usize,
    pub passed: usize,
    pub crossed: usize,
    /// Worst clearance \[mm\] and its run; smallest support margin \[mm\]
    /// and its run; largest head RMS \[mm\].
    pub worst_clearance: (f64, usize),
    pub smallest_margin: (f64, usize),
    pub largest_head_rms: f64,
    /// How many runs missed each bar, in the order first seen.
    pub missed: Vec<(String, usize)>,
}

impl FamilyResult {
    /// Sum up a `sweep.csv` (as `snakecross sweep` writes it).
    pub fn from_csv(name: &str, text: &str) -> Result<FamilyResult, String> {
        let mut lines = text.lines();
        let header = split_csv(lines.next().ok_or("an empty table")?);
        let col = |key: &str| {
            header
                .iter()
                .position(|h| h == key)
                .ok_or(format!("no column {key}"))
        };
        let (run, passed, crossed) = (col("run")?, col("passed")?, col("crossed")?);
        let (clearance, margin, rms, failed) = (
            col("clearance_mm")?,
            col("support_margin_mm")?,
            col("head_rms_mm")?,
            col("failed")?,
        );
        let mut r = FamilyResult {
            name: name.to_string(),
            runs: 0,
            passed: 0,
            crossed: 0,
            worst_clearance: (f64::INFINITY, 0),
            smallest_margin: (f64::INFINITY, 0),
            largest_head_rms: 0.0,
            missed: Vec::new(),
        };
        for (k, line) in lines.enumerate() {
            let cells = split_csv(line);
            let cell = |i: usize| cells.get(i).map(String::as_str).unwrap_or("");
            let number = |i: usize| {
                cell(i)
                    .parse::<f64>()
                    .map_err(|_| format!("row {}: {:?} is not a number", k + 2, cell(i)))
            };
            let index: usize = cell(run)
                .parse()
                .map_err(|_| format!("row {}: bad run", k + 2))?;
            r.runs += 1;
            r.passed += (cell(passed) == "true") as usize;
            r.crossed += (cell(crossed) == "true") as usize;
            let c = number(clearance)?;
            if c < r.worst_clearance.0 {
                r.worst_clearance = (c, index);
            }
            let m = number(margin)?;
            if m < r.smallest_margin.0 {
                r.smallest_margin = (m, index);
            }
            r.largest_head_rms = r.largest_head_rms.max(number(rms)?);
            for bar in cell(failed).split_whitespace() {
                match r.missed.iter_mut().find(|(b, _)| b == bar) {
                    Some((_, n)) => *n += 1,
                    None => r.missed.push((bar.to_string(), 1)),
                }
            }
        }
        Ok(r)
    }

    /// The header of [`FamilyResult::row`]'s table.
    pub const HEADER: &'static str = "| family, seed | runs | pass every bar | crossed | worst clearance | smallest support margin | largest head RMS | bars missed (runs) |\n| --- | --- | --- | --- | --- | --- | --- | --- |\n";

    /// One Markdown table row.
    pub fn row(&self) -> String {
        let missed = if self.missed.is_empty() {
            "none".to_string()
        } else {
            self.missed
                .iter()
                .map(|(b, n)| format!("{b} {n}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        // a margin of -inf: no wheel pair bore the robot (it had tipped)
        let margin = match self.smallest_margin {
            (m, run) if m.is_finite() => format!("{m:.1} mm (run {run})"),
            (_, run) => format!("none: no pair loaded (run {run})"),
        };
        format!(
            "| `{}` | {} | {} ({:.1} %) | {} | {:.2} mm (run {}) | {margin} | {:.2} mm | {missed} |\n",
            self.name,
            self.runs,
            self.passed,
            100.0 * self.passed as f64 / self.runs.max(1) as f64,
            self.crossed,
            self.worst_clearance.0,
            self.worst_clearance.1,
            self.largest_head_rms,
        )
    }
}

/// The cells of one CSV line; a quoted cell may hold commas.
pub fn split_csv(line: &str) -> Vec<String> {
    let mut cells = vec![String::new()];
    let mut quoted = false;
    for c in line.chars() {
        match c {
            '"' => quoted = !quoted,
            ',' if !quoted => cells.push(String::new()),
            _ => cells.last_mut().expect("one cell").push(c),
        }
    }
    cells
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sweep_table_sums_up_by_hand() {
        let csv = "run,passed,crossed,clearance_mm,support_margin_mm,head_rms_mm,failed,ended\n\
                   1,true,true,-0.5,40.0,0.1,,\"complete\"\n\
                   2,false,true,-1.5,12.0,0.3,clearance,\"complete\"\n\
                   3,false,false,-9.0,-3.0,0.2,crossed clearance support,\"error: a, b\"\n";
        let r = FamilyResult::from_csv("f-s1", csv).unwrap();
        assert_eq!((r.runs, r.passed, r.crossed), (3, 1, 2));
        assert_eq!(r.worst_clearance, (-9.0, 3));
        assert_eq!(r.smallest_margin, (-3.0, 3));
        assert_eq!(r.largest_head_rms, 0.3);
        assert_eq!(
            r.missed,
            vec![
                ("clearance".to_string(), 2),
                ("crossed".to_string(), 1),
                ("support".to_string(), 1)
            ]
        );
        assert_eq!(split_csv("a,\"b,c\",d"), vec!["a", "b,c", "d"]);
    }
}
