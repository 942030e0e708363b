//! A family of terrains and starts (`snakecross sweep FAMILY.toml`): one
//! scenario file run on every terrain of the family, changing only its
//! `[terrain]` and `[initial]`, each run judged by the project's bars.
//!
//! A family file names the scenario, how many runs to draw and from what
//! ranges (seeded), or lists its terrains, and the pass rate it must reach
//! (`families/paper_up.toml` documents every field).

use super::faults::Noise;
use super::metrics::Metrics;
use super::physical::{BuildRanges, FIGURES, PlantFile, build_seed};
use super::run::{RunOptions, run};
use super::scenario::Scenario;
use super::sensing::{EstimateError, EstimateRow};
use super::verdict::{BAR_ORDER, judge};
use kinematics::file::{FileError, from_toml, read_text};
use kinematics::frames::FrontPlane;
use kinematics::range::{Count, Range, WORLD};
use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FamilyFile {
    scenario: String,
    output: String,
    pass_rate: f64,
    #[serde(default)]
    runs: usize,
    #[serde(default)]
    seed: u64,
    #[serde(default)]
    draw: Option<Ranges>,
    #[serde(default)]
    terrain: Vec<Case>,
    /// The physics plant's build of each run, drawn per run (docs/physics.md).
    #[serde(default)]
    plant: BuildRanges,
}

/// The ranges a family draws from, uniformly (`[low, high]` each).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ranges {
    /// Height of a step up and depth of a step down \[m\].
    #[serde(deserialize_with = "kinematics::file::exact")]
    pub up: [f64; 2],
    #[serde(deserialize_with = "kinematics::file::exact")]
    pub down: [f64; 2],
    /// The share of steps down, in `[0, 1]`.
    pub down_share: f64,
    /// Roll and pitch of the front plane, yaw of its edge \[rad\].
    #[serde(deserialize_with = "kinematics::file::exact")]
    pub roll: [f64; 2],
    #[serde(deserialize_with = "kinematics::file::exact")]
    pub pitch: [f64; 2],
    #[serde(deserialize_with = "kinematics::file::exact")]
    pub edge_yaw: [f64; 2],
    /// The head's distance before the edge \[m\] and its heading off the
    /// edge's normal \[rad\] at rest.
    #[serde(deserialize_with = "kinematics::file::exact")]
    pub distance: [f64; 2],
    #[serde(deserialize_with = "kinematics::file::exact")]
    pub heading: [f64; 2],
}

/// One terrain and start of a family.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// The front plane's height at the edge \[m\]: positive a step up, negative down.
    pub height: f64,
    pub roll: f64,
    pub pitch: f64,
    pub edge_yaw: f64,
    pub distance: f64,
    pub heading: f64,
}

impl Case {
    /// The case with its units, as a person reads it.
    pub fn describe(&self) -> String {
        format!(
            "height {:+.4} m ({}), roll {:+.4} rad, pitch {:+.4} rad, edge yaw {:+.4} rad, head {:.4} m before the edge, heading {:+.4} rad off its normal",
            self.height,
            if self.height < 0.0 {
                "a step down"
            } else {
                "a step up"
            },
            self.roll,
            self.pitch,
            self.edge_yaw,
            self.distance,
            self.heading
        )
    }
}

/// A validated family: the scenario and every case to run.
pub struct Family {
    pub file: String,
    pub scenario_file: PathBuf,
    scenario_text: String,
    pub output: PathBuf,
    pub pass_rate: f64,
    pub cases: Vec<Case>,
    /// The scenario has a range sensor (its table then has the estimate's columns).
    sensed: bool,
    /// What the family's `[plant]` draws, and each run's build (its
    /// scenario's own `[plant]` where the family draws nothing).
    pub build_ranges: BuildRanges,
    pub builds: Vec<PlantFile>,
    seed: u64,
}

fn draw(r: &Ranges, noise: &mut Noise) -> Case {
    let mut u = |[a, b]: [f64; 2]| a + (b - a) * noise.uniform();
    let down = u([0.0, 1.0]) < r.down_share;
    let height = if down { -u(r.down) } else { u(r.up) };
    Case {
        height,
        roll: u(r.roll),
        pitch: u(r.pitch),
        edge_yaw: u(r.edge_yaw),
        distance: u(r.distance),
        heading: u(r.heading),
    }
}

impl Ranges {
    /// Each draw range `[low, high]` with `low <= high`, both within what a
    /// terrain of the project can be (a step of at most a metre, a plane
    /// tilted at most 45 degrees).
    fn check(&self) -> Result<(), (&'static str, String)> {
        let tilt = std::f64::consts::FRAC_PI_4;
        let turn = std::f64::consts::PI;
        for (key, [a, b], range) in [
            ("draw.up", self.up, Range::closed(0.0, 1.0, "m")),
            ("draw.down", self.down, Range::closed(0.0, 1.0, "m")),
            ("draw.roll", self.roll, Range::closed(-tilt, tilt, "rad")),
            ("draw.pitch", self.pitch, Range::closed(-tilt, tilt, "rad")),
            (
                "draw.edge_yaw",
                self.edge_yaw,
                Range::closed(-turn, turn, "rad"),
            ),
            (
                "draw.distance",
                self.distance,
                Range::closed(0.0, WORLD, "m"),
            ),
            (
                "draw.heading",
                self.heading,
                Range::closed(-turn, turn, "rad"),
            ),
        ] {
            range.check_each(&[a, b]).map_err(|r| (key, r))?;
            if a > b {
                return Err((
                    key,
                    format!("must be [low, high] with low <= high, found [{a}, {b}]"),
                ));
            }
        }
        Range::closed(0.0, 1.0, "")
            .check(self.down_share)
            .map_err(|r| ("draw.down_share", r))?;
        Ok(())
    }
}

/// The most runs a family may have: each run's record is kept in memory
/// until the table is written.
pub const MAX_RUNS: usize = 100_000;

impl Family {
    pub fn from_file(path: &Path, root: &Path) -> Result<Family, FileError> {
        let (file, text) = read_text(path)?;
        let raw: FamilyFile = from_toml(&text, &file)?;
        let at = |key: &str, reason: String| FileError::at_key(&file, &text, key, reason);
        Range::closed(0.0, 1.0, "")
            .check(raw.pass_rate)
            .map_err(|r| at("pass_rate", r))?;
        Count::new(0, MAX_RUNS)
            .check(raw.runs)
            .map_err(|r| at("runs", r))?;
        Count::new(0, MAX_RUNS)
            .check(raw.terrain.len())
            .map_err(|r| at("terrain", format!("[[terrain]] tables: {r}")))?;
        let mut cases = raw.terrain.clone();
        match (&raw.draw, raw.runs) {
            (Some(r), n) if n > 0 => {
                r.check().map_err(|(k, m)| at(k, m))?;
                let mut noise = Noise::new(raw.seed);
                cases.extend((0..n).map(|_| draw(r, &mut noise)));
            }
            (None, n) if n > 0 => {
                return Err(at(
                    "runs",
                    "runs are drawn from a `[draw]` table: add one".into(),
                ));
            }
            _ => {}
        }
        if cases.is_empty() {
            return Err(at(
                "runs",
                "the family has no run: give `runs` and `[draw]`, or `[[terrain]]` tables".into(),
            ));
        }
        let scenario_file = crate::setup::resolve(root, &raw.scenario);
        let (_, scenario_text) = read_text(&scenario_file)?;
        let mut family = Family {
            file: file.clone(),
            scenario_file,
            scenario_text,
            output: crate::setup::resolve(root, &raw.output),
            pass_rate: raw.pass_rate,
            cases,
            sensed: false,
            build_ranges: raw.plant.clone(),
            builds: Vec::new(),
            seed: raw.seed,
        };
        raw.plant.check().map_err(|(k, m)| at(&k, m))?;
        // every case must make a valid scenario before anything runs; a
        // refusal names the family's key that made the case
        let listed = raw.terrain.len();
        for (i, c) in family.cases.iter().enumerate() {
            let sc = family.scenario(i, c, root).map_err(|e| {
                let key = if i < listed {
                    format!("terrain[{}]", i + 1)
                } else {
                    "draw".to_string()
                };
                let what = if i < listed {
                    "this terrain"
                } else {
                    "a drawn terrain"
                };
                at(
                    &key,
                    format!(
                        "run {} ({what}: {}) makes a scenario {} refuses: {}",
                        i + 1,
                        c.describe(),
                        family.scenario_file.display(),
                        e.key
                            .as_deref()
                            .map_or(e.reason.clone(), |k| format!("`{k}` {}", e.reason))
                    ),
                )
            })?;
            family.sensed = sc.setup.sensor.is_some();
            let g = &sc.setup.geometry;
            let build = raw.plant.draw(
                build_seed(raw.seed, i + 1),
                &sc.plant,
                &g.link_masses,
                g.wheel_mass,
            );
            build
                .check(g.wheels)
                .map_err(|(k, m)| at("plant", format!("run {}'s build: `{k}` {m}", i + 1)))?;
            family.builds.push(build);
        }
        Ok(family)
    }

    /// The seed run `k`'s build is drawn with ([`build_seed`]).
    pub fn build_seed(&self, k: usize) -> u64 {
        build_seed(self.seed, k)
    }

    /// The build columns' names for the table of a physics plant: the
    /// build seed, each figure the family's `[plant]` sets (with the
    /// damping where it follows a drawn stiffness, and the wheel's shape),
    /// the body's mass where the masses are drawn.
    pub fn build_header(&self) -> Vec<String> {
        let r = &self.build_ranges;
        let mut names = vec!["build_seed".to_string()];
        for f in &FIGURES {
            let derived = (f.name == "servo_damping" && r.figures.contains_key("servo_stiffness"))
                || (f.name == "wheel_cylinder" && r.wheel_cylinder_share.is_some());
            if r.figures.contains_key(f.name) || derived {
                names.push(f.name.to_string());
            }
        }
        if r.mass_scale.is_some() {
            names.push("mass_kg".into());
        }
        names
    }

    /// Run `k`'s cells under [`Family::build_header`].
    pub fn build_cells(&self, k: usize) -> Vec<String> {
        let b = &self.builds[k - 1];
        self.build_header()
            .iter()
            .map(|name| match name.as_str() {
                "build_seed" => self.build_seed(k).to_string(),
                "mass_kg" => {
                    let links: f64 = b.link_masses.iter().flatten().sum();
                    let wheels: f64 = b.wheel_masses.iter().flatten().sum();
                    format!("{:.4}", links + wheels)
                }
                figure => b
                    .figures
                    .get(figure)
                    .map_or(String::new(), |v| format!("{v:.6}")),
            })
            .collect()
    }

    /// The family's scenario with the terrain and start of `case`: the head
    /// at the origin, the edge `distance` ahead along its normal.
    pub fn scenario(&self, index: usize, case: &Case, root: &Path) -> Result<Scenario, FileError> {
        let (label, text) = self.scenario_text(index, case)?;
        let mut sc = Scenario::from_toml(&text, &label, root)?;
        sc.name = format!("run{:03}", index + 1);
        Ok(sc)
    }

    /// Whether the family's scenario has a range sensor (its table then has
    /// the estimate's columns).
    pub fn sensed(&self) -> bool {
        self.sensed
    }

    /// The scenario file of run `index + 1` (`case`), as TOML, and the label
    /// its errors carry: what `sweep --only` writes for `run` or another plant.
    pub fn scenario_text(&self, index: usize, case: &Case) -> Result<(String, String), FileError> {
        let theta = [case.roll, case.pitch, case.edge_yaw];
        let normal = FrontPlane::new([0.0; 3], theta).toward_front();
        let p_front = [
            case.distance * normal[0],
            case.distance * normal[1],
            case.height,
        ];
        let heading = controller::terrain::heading_of(normal) + case.heading;
        let label = format!("{} (run {})", self.scenario_file.display(), index + 1);
        let mut table: toml::Table = from_toml(&self.scenario_text, &label)?;
        let mut terrain = toml::Table::new();
        terrain.insert("p_front".into(), floats(&p_front));
        terrain.insert("theta_front".into(), floats(&theta));
        table.insert("terrain".into(), terrain.into());
        let mut initial = match table.remove("initial") {
            Some(toml::Value::Table(t)) => t,
            _ => toml::Table::new(),
        };
        initial.remove("psi");
        initial.insert("head".into(), floats(&[0.0, 0.0]));
        initial.insert("heading".into(), toml::Value::Float(heading));
        table.insert("initial".into(), initial.into());
        // the run's build, where the family draws one (before it is drawn,
        // while the family is being read, the scenario's own)
        if let Some(build) = self.builds.get(index)
            && !self.build_ranges.is_empty()
        {
            let plant = toml::Value::try_from(build).expect("a build serialises");
            table.insert("plant".into(), plant);
        }
        let text = toml::to_string(&table).expect("a TOML table serialises");
        Ok((label, text))
    }
}

fn floats(v: &[f64]) -> toml::Value {
    toml::Value::Array(v.iter().map(|&x| toml::Value::Float(x)).collect())
}

/// One run's outcome: its case, the figures the table shows and the bars it missed.
#[derive(Clone, Debug)]
pub struct Outcome {
    pub case: Case,
    pub ended: String,
    pub metrics: Metrics,
    pub failed: Vec<&'static str>,
    /// With a range sensor: the error of the terrain in use at the head
    /// adaptive motion's start, and the largest of each of its parts once
    /// an estimate was given.
    pub estimate: Option<(Option<EstimateError>, EstimateError)>,
}

impl Outcome {
    pub fn passed(&self) -> bool {
        self.failed.is_empty()
    }

    /// A run whose plant failed before it recorded anything judged: it
    /// did not cross, and its ending says why.
    pub fn plant_failed(case: Case, why: &str) -> Outcome {
        Outcome {
            case,
            ended: format!("the plant failed: {why}"),
            metrics: Metrics::default(),
            failed: vec!["crossed"],
            estimate: None,
        }
    }
}

/// Run every case, in parallel on every core; outcomes in the family's order.
pub fn run_family(family: &Family, root: &Path) -> anyhow::Result<Vec<Outcome>> {
    let mut out = vec![None; family.cases.len()];
    for (i, o) in run_cases(family, root, &|_| false, &|_, _| {})? {
        out[i] = Some(o);
    }
    out.into_iter()
        .enumerate()
        .map(|(i, o)| o.ok_or_else(|| anyhow::anyhow!("run {} was stopped", i + 1)))
        .collect()
}

/// Run the cases `skip` does not name (by index), in parallel on the
/// present rayon pool, calling `done` with each outcome as it finishes (in
/// the order they finish). A case not started when
/// [`super::run::STOP`] is set (Ctrl-C) is left out. Returns the outcomes
/// run, with their indices.
pub fn run_cases(
    family: &Family,
    root: &Path,
    skip: &(dyn Fn(usize) -> bool + Sync),
    done: &(dyn Fn(usize, &Outcome) + Sync),
) -> anyhow::Result<Vec<(usize, Outcome)>> {
    use rayon::prelude::*;
    use std::sync::atomic::Ordering;
    let results: anyhow::Result<Vec<Option<(usize, Outcome)>>> = family
        .cases
        .par_iter()
        .enumerate()
        .map(|(i, case)| {
            if skip(i) || super::run::STOP.load(Ordering::Relaxed) {
                return Ok(None);
            }
            let outcome = run_case(family, root, i, case)?;
            done(i, &outcome);
            Ok(Some((i, outcome)))
        })
        .collect();
    Ok(results?.into_iter().flatten().collect())
}

/// Run case `i` of `family` and judge it.
fn run_case(family: &Family, root: &Path, i: usize, case: &Case) -> anyhow::Result<Outcome> {
    let sc = family.scenario(i, case, root)?;
    let result = run(
        &sc,
        RunOptions {
            write: false,
            progress: false,
        },
    )?;
    let failed = judge(
        &result.metrics,
        &result.ended,
        &sc.bars,
        sc.setup.geometry.joint_limit,
    )
    .failed();
    let estimate = (!result.estimates.is_empty()).then(|| estimate_figures(&result.estimates));
    Ok(Outcome {
        case: *case,
        ended: result.ended,
        metrics: result.metrics,
        failed,
        estimate,
    })
}

/// The outcome of case `i` of `family` from a physics plant's record at
/// `record`: judged on the scenario's physics bars, as `report` judges it.
pub fn physics_outcome(
    family: &Family,
    root: &Path,
    i: usize,
    record: &Path,
) -> anyhow::Result<Outcome> {
    let sc = family.scenario(i, &family.cases[i], root)?;
    let judged = super::record::judge(&sc, record)?;
    let estimate = sc.setup.sensor.is_some().then(|| {
        let rows = super::sensing::rows_of(&sc, &judged.record.rows);
        estimate_figures(&rows)
    });
    Ok(Outcome {
        case: family.cases[i],
        ended: judged.record.ended,
        metrics: judged.metrics,
        failed: judged.verdict.failed(),
        estimate,
    })
}

/// The error of the terrain in use at the head adaptive motion's start, and
/// the largest of each part of it once an estimate was given.
fn estimate_figures(rows: &[EstimateRow]) -> (Option<EstimateError>, EstimateError) {
    let at_start = rows
        .iter()
        .find(|r| r.phase == controller::Phase::HeadAdaptive)
        .map(|r| r.in_use_error);
    let given = rows.iter().skip_while(|r| !r.given);
    let worst = given.fold(EstimateError::default(), |w, r| {
        let e = r.in_use_error;
        EstimateError {
            height: w.height.max(e.height.abs()),
            tilt: w.tilt.max(e.tilt),
            edge: w.edge.max(e.edge),
            yaw: w.yaw.max(e.yaw.abs()),
        }
    });
    (at_start, worst)
}

/// An estimate error's four parts for the table: mm, deg, mm, deg.
fn error_columns(e: Option<EstimateError>) -> String {
    e.map_or(",,,".into(), |e| {
        format!(
            "{:.3},{:.4},{:.3},{:.4}",
            e.height * 1e3,
            e.tilt.to_degrees(),
            e.edge * 1e3,
            e.yaw.to_degrees()
        )
    })
}

/// The table's header and one row per run (CSV); a family with a range
/// sensor has the estimate's columns too.
pub fn table(outcomes: &[Outcome]) -> String {
    let sensed = outcomes.iter().any(|o| o.estimate.is_some());
    let mut s = header(sensed);
    for (i, o) in outcomes.iter().enumerate() {
        s += &row(i + 1, o, sensed);
        s.push('\n');
    }
    s
}

/// The table's header line, with its newline.
pub fn header(sensed: bool) -> String {
    let mut s = String::from(
        "run,height_m,roll_rad,pitch_rad,edge_yaw_rad,distance_m,heading_rad,passed,crossed,on_front_s,head_rms_mm,clearance_mm,clearance_link,clearance_t_s,support_margin_mm,support_margin_t_s,speed_limited_cycles,angle_limited_cycles,failed,ended",
    );
    if sensed {
        s += ",est_ham_height_mm,est_ham_tilt_deg,est_ham_edge_mm,est_ham_yaw_deg,est_max_height_mm,est_max_tilt_deg,est_max_edge_mm,est_max_yaw_deg";
    }
    s.push('\n');
    s
}

/// Run `run`'s row of the table (no newline).
pub fn row(run: usize, o: &Outcome, sensed: bool) -> String {
    let (c, m) = (&o.case, &o.metrics);
    let on_front = m
        .reached_front_at
        .map_or(String::new(), |t| format!("{t:.1}"));
    let mut s = format!(
        "{},{:.4},{:.4},{:.4},{:.4},{:.3},{:.4},{},{},{},{:.3},{:.3},{},{:.1},{:.2},{:.1},{},{},{},\"{}\"",
        run,
        c.height,
        c.roll,
        c.pitch,
        c.edge_yaw,
        c.distance,
        c.heading,
        o.passed(),
        !o.failed.contains(&"crossed"),
        on_front,
        m.tracking_rms * 1e3,
        m.min_clearance * 1e3,
        m.min_clearance_link,
        m.min_clearance_t,
        m.min_support_margin * 1e3,
        m.min_support_margin_t,
        m.speed_limited_cycles,
        m.angle_limited_cycles,
        o.failed.join(" "),
        o.ended.replace('"', "'"),
    );
    if sensed {
        let (at_start, worst) = o.estimate.unwrap_or_default();
        s += &format!(
            ",{},{}",
            error_columns(at_start),
            error_columns(Some(worst))
        );
    }
    s
}

impl Outcome {
    /// The outcome a table row records, for the run of `case`: the figures
    /// the summary and the picture use, as the row rounds them (a resumed
    /// sweep's earlier runs). `None` for a row this table did not write.
    pub fn from_row(
        line: &str,
        case: Case,
        sensed: bool,
        extra: usize,
    ) -> Option<(usize, Outcome)> {
        let cells = super::result::split_csv(line);
        if cells.len() != 20 + if sensed { 8 } else { 0 } + extra {
            return None;
        }
        let number = |i: usize| cells[i].parse::<f64>().ok();
        let count = |i: usize| cells[i].parse::<usize>().ok();
        let failed = cells[18]
            .split_whitespace()
            .map(|b| BAR_ORDER.iter().find(|x| **x == b).copied())
            .collect::<Option<Vec<_>>>()?;
        let metrics = Metrics {
            reached_front_at: number(9),
            tracking_rms: number(10)? * 1e-3,
            min_clearance: number(11)? * 1e-3,
            min_clearance_link: count(12)?,
            min_clearance_t: number(13)?,
            min_support_margin: number(14)? * 1e-3,
            min_support_margin_t: number(15)?,
            speed_limited_cycles: count(16)?,
            angle_limited_cycles: count(17)?,
            ..Metrics::default()
        };
        let estimate = sensed.then(|| {
            let part = |k: usize| {
                Some(EstimateError {
                    height: number(k)? * 1e-3,
                    tilt: number(k + 1)?.to_radians(),
                    edge: number(k + 2)? * 1e-3,
                    yaw: number(k + 3)?.to_radians(),
                })
            };
            (part(20), part(24).unwrap_or_default())
        });
        let ended = cells[19].clone();
        Some((
            count(0)?,
            Outcome {
                case,
                ended,
                metrics,
                failed,
                estimate,
            },
        ))
    }
}

/// What the command prints: the pass rate, how many miss each bar, the worst cases.
pub fn summary(family: &Family, outcomes: &[Outcome]) -> String {
    let n = outcomes.len();
    let passed = outcomes.iter().filter(|o| o.passed()).count();
    let mut s = format!(
        "family {} ({} runs of {}): {passed} of {n} pass every bar, {:.1} % (required {:.1} %)\n",
        family.file,
        n,
        family.scenario_file.display(),
        100.0 * passed as f64 / n as f64,
        100.0 * family.pass_rate
    );
    for bar in BAR_ORDER {
        let k = outcomes.iter().filter(|o| o.failed.contains(&bar)).count();
        if k > 0 {
            s += &format!("  missed {bar}: {k} runs\n");
        }
    }
    let worst = |f: fn(&Metrics) -> f64| {
        outcomes
            .iter()
            .enumerate()
            .min_by(|a, b| f(&a.1.metrics).total_cmp(&f(&b.1.metrics)))
            .map(|(i, o)| (i + 1, f(&o.metrics)))
    };
    if let Some((i, c)) = worst(|m| m.min_clearance) {
        s += &format!("  worst clearance: {:.2} mm (run {i})\n", c * 1e3);
    }
    if let Some((i, c)) = worst(|m| m.min_support_margin) {
        s += &format!("  smallest support margin: {:.1} mm (run {i})\n", c * 1e3);
    }
    if let Some((i, c)) = worst(|m| -m.tracking_rms) {
        s += &format!("  largest head RMS: {:.2} mm (run {i})\n", -c * 1e3);
    }
    s
}

/// The pass/fail picture over the family's axes (SVG): the step's height
/// against the edge's yaw, the front plane's pitch against its roll, the
/// start distance against the heading; a pass is a green dot, a miss a red
/// cross labelled with its run number.
pub fn picture(path: &Path, outcomes: &[Outcome]) -> Result<(), Box<dyn std::error::Error>> {
    use plotters::prelude::*;
    type Axis = fn(&Case) -> f64;
    let panels: [(&str, &str, Axis, Axis); 3] = [
        (
            "edge yaw [rad]",
            "step height [m] (negative: down)",
            |c| c.edge_yaw,
            |c| c.height,
        ),
        (
            "front plane roll [rad]",
            "front plane pitch [rad]",
            |c| c.roll,
            |c| c.pitch,
        ),
        (
            "heading off the edge normal [rad]",
            "start before the edge [m]",
            |c| c.heading,
            |c| c.distance,
        ),
    ];
    let passed = outcomes.iter().filter(|o| o.passed()).count();
    let root = SVGBackend::new(path, (1500, 520)).into_drawing_area();
    root.fill(&WHITE)?;
    let (title, body) = root.split_vertically(40);
    title.titled(
        &format!(
            "{passed} of {} runs pass every bar (green dot: pass, red cross: a bar missed, with its run number)",
            outcomes.len()
        ),
        ("sans-serif", 20),
    )?;
    for (area, (xl, yl, fx, fy)) in body.split_evenly((1, 3)).iter().zip(panels) {
        let range = |f: Axis| {
            let (lo, hi) = outcomes
                .iter()
                .map(|o| f(&o.case))
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v), b.max(v))
                });
            let pad = ((hi - lo) * 0.05).max(1e-3);
            (lo - pad)..(hi + pad)
        };
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(range(fx), range(fy))?;
        chart.configure_mesh().x_desc(xl).y_desc(yl).draw()?;
        chart.draw_series(
            outcomes
                .iter()
                .filter(|o| o.passed())
                .map(|o| Circle::new((fx(&o.case), fy(&o.case)), 3, GREEN.filled())),
        )?;
        chart.draw_series(
            outcomes
                .iter()
                .filter(|o| !o.passed())
                .map(|o| Cross::new((fx(&o.case), fy(&o.case)), 5, RED.stroke_width(2))),
        )?;
        // each miss labelled with its run number, for `sweep --only`
        chart.draw_series(
            outcomes
                .iter()
                .enumerate()
                .filter(|(_, o)| !o.passed())
                .map(|(i, o)| {
                    Text::new(
                        format!("{}", i + 1),
                        (fx(&o.case), fy(&o.case)),
                        ("sans-serif", 11).into_font().color(&RED),
                    )
                }),
        )?;
    }
    root.present()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The drawn cases stay within their ranges, and the share of steps down is about right.
    #[test]
    fn draws_stay_in_their_ranges() {
        let r = Ranges {
            up: [0.03, 0.12],
            down: [0.03, 0.08],
            down_share: 0.3,
            roll: [-0.15, 0.15],
            pitch: [-0.1, 0.05],
            edge_yaw: [-0.35, 0.35],
            distance: [0.5, 1.5],
            heading: [-0.5, 0.5],
        };
        let mut noise = Noise::new(7);
        let cases: Vec<Case> = (0..2000).map(|_| draw(&r, &mut noise)).collect();
        let within = |v: f64, [a, b]: [f64; 2]| a <= v && v <= b;
        for c in &cases {
            assert!(within(c.height, r.up) || within(-c.height, r.down), "{c:?}");
            assert!(within(c.roll, r.roll) && within(c.pitch, r.pitch));
            assert!(within(c.edge_yaw, r.edge_yaw) && within(c.distance, r.distance));
            assert!(within(c.heading, r.heading));
        }
        let down = cases.iter().filter(|c| c.height < 0.0).count() as f64 / 2000.0;
        assert!((down - 0.3).abs() < 0.04, "{down}");
    }

    /// A case's scenario puts the head at the origin, the edge `distance`
    /// ahead along its normal, the heading `heading` off that normal, and
    /// keeps the family scenario's robot and controller.
    #[test]
    fn a_case_places_the_edge_and_the_head_as_given() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let family = Family {
            file: "test".into(),
            scenario_file: root.join("scenarios/condition1.toml"),
            scenario_text: std::fs::read_to_string(root.join("scenarios/condition1.toml")).unwrap(),
            output: PathBuf::from("unused"),
            pass_rate: 1.0,
            cases: vec![],
            sensed: false,
            build_ranges: BuildRanges::default(),
            builds: vec![],
            seed: 0,
        };
        let case = Case {
            height: -0.05,
            roll: 0.1,
            pitch: -0.08,
            edge_yaw: 0.3,
            distance: 0.8,
            heading: -0.4,
        };
        let sc = family.scenario(4, &case, root).unwrap();
        assert_eq!(sc.name, "run005");
        let t = sc.setup.terrain;
        let front = FrontPlane::new(t.p_front, t.theta_front);
        assert_eq!(t.theta_front, [0.1, -0.08, 0.3]);
        assert!((t.p_front[2] + 0.05).abs() < 1e-12);
        let head = nalgebra::Vector3::new(sc.initial.head[0], sc.initial.head[1], 0.0);
        assert_eq!(sc.initial.head, [0.0, 0.0]);
        assert!((front.edge_distance(&head) - 0.8).abs() < 1e-12);
        let normal = front.toward_front();
        // the robot moves along -[cos theta, sin theta]: 0.4 rad off the normal
        let (c, s) = (sc.initial.heading.cos(), sc.initial.heading.sin());
        let cos_off = -(c * normal[0] + s * normal[1]);
        assert!((cos_off - 0.4f64.cos()).abs() < 1e-12);
        let original = Scenario::from_file(&root.join("scenarios/condition1.toml"), root).unwrap();
        assert_eq!(sc.setup.params, original.setup.params);
        assert_eq!(sc.setup.geometry.name, original.setup.geometry.name);
    }
}
