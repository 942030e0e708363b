//! `sweep FAMILY`: one scenario over a family of terrains and starts, in
//! parallel, in the kinematic plant or in MuJoCo (`--plant mujoco`, its
//! runs spread over Ray: [`super::sweep_mujoco`]); writes each run's row as
//! it finishes (`sweep.csv.partial`, from which an interrupted sweep
//! resumes), then the table, the picture and the summary; exits non-zero
//! below the family's pass rate.

use anyhow::{Result, bail};
use snakecross::sim::result::split_csv;
use snakecross::sim::sweep::{Family, Outcome, header, picture, row, run_cases, summary};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The command line's choices.
pub struct Options {
    pub out: Option<PathBuf>,
    pub only: Option<usize>,
    pub jobs: Option<usize>,
    pub restart: bool,
    pub write_scenarios: bool,
    pub plant: Plant,
    /// With `--plant mujoco`: a Ray cluster's address (default: Ray on this machine).
    pub address: Option<String>,
    /// With `--plant mujoco`: keep every run's record (by default deleted once judged).
    pub keep_records: bool,
}

/// Which plant the family's runs are run in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Plant {
    /// The kinematic plant, in this process.
    Kinematic,
    /// The MuJoCo plant (physics/mujoco_plant.py), the runs spread over Ray.
    Mujoco,
}

pub fn run(root: &Path, family: &Path, options: Options) -> Result<()> {
    let family = Family::from_file(family, root)?;
    let output = options.out.unwrap_or_else(|| family.output.clone());
    if let Some(k) = options.only {
        return match options.plant {
            Plant::Kinematic => only(root, &family, &output, k),
            Plant::Mujoco => super::sweep_mujoco::only(&family, &output, k),
        };
    }
    if options.write_scenarios {
        return write_scenarios(&family, &output);
    }
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = options.jobs {
        if n == 0 {
            bail!("--jobs must be at least 1");
        }
        pool = pool.num_threads(n);
    }
    let pool = pool.build()?;
    ctrlc::set_handler(|| {
        snakecross::sim::run::STOP.store(true, std::sync::atomic::Ordering::Relaxed)
    })
    .map_err(|e| anyhow::anyhow!("installing the Ctrl-C handler: {e}"))?;
    std::fs::create_dir_all(&output)?;
    let table = Table::new(&family, options.plant);
    let partial = output.join("sweep.csv.partial");
    let mut rows = if options.restart {
        BTreeMap::new()
    } else {
        resumed_rows(&partial, &family, &table)
    };
    let jobs = match options.plant {
        Plant::Kinematic => pool.current_num_threads(),
        Plant::Mujoco => options.jobs.unwrap_or(pool.current_num_threads()),
    };
    println!(
        "family {}: {} runs of {} {} on {jobs} {}{}",
        family.file,
        family.cases.len(),
        family.scenario_file.display(),
        match options.plant {
            Plant::Kinematic => "in the kinematic plant",
            Plant::Mujoco => "in MuJoCo",
        },
        match (options.plant, &options.address) {
            (Plant::Kinematic, _) => "threads".to_string(),
            (Plant::Mujoco, None) => "Ray workers on this machine".to_string(),
            (Plant::Mujoco, Some(a)) => format!("Ray workers of the cluster at {a}"),
        },
        if rows.is_empty() {
            String::new()
        } else {
            format!(
                "; {} runs kept from {} (--restart to run them again)",
                rows.len(),
                partial.display()
            )
        }
    );
    let started = std::time::Instant::now();
    let runner = match options.plant {
        Plant::Kinematic => Runner::Kinematic(&pool),
        Plant::Mujoco => Runner::Mujoco(super::sweep_mujoco::Workers {
            output: &output,
            jobs,
            address: options.address.as_deref(),
            keep_records: options.keep_records,
        }),
    };
    let fresh = run_streaming(&runner, root, &family, &partial, &table, &rows)?;
    for (i, o) in fresh {
        rows.insert(i + 1, (table.row(i + 1, &o), o));
    }
    if rows.len() < family.cases.len() {
        eprintln!(
            "stopped after {} of {} runs; their rows are in {}: the same command goes on from there",
            rows.len(),
            family.cases.len(),
            partial.display()
        );
        return Err(super::Interrupted.into());
    }
    finish(&family, &output, &table, rows, started)
}

/// The whole table, its picture and summary from every run's row; an
/// error below the family's pass rate.
fn finish(
    family: &Family,
    output: &Path,
    table: &Table,
    rows: Rows,
    started: std::time::Instant,
) -> Result<()> {
    let text: String = table.header()
        + &rows
            .values()
            .map(|(r, _)| format!("{r}\n"))
            .collect::<String>();
    let outcomes: Vec<Outcome> = rows.into_values().map(|(_, o)| o).collect();
    snakecross::sim::log::write_atomic(&output.join("sweep.csv"), text.as_bytes())?;
    std::fs::remove_file(output.join("sweep.csv.partial")).ok();
    picture(&output.join("sweep.svg"), &outcomes)
        .map_err(|e| anyhow::anyhow!("writing {}: {e}", output.join("sweep.svg").display()))?;
    let text = summary(family, &outcomes);
    std::fs::write(output.join("summary.txt"), &text)?;
    print!("{text}");
    println!(
        "{:.1} s wall; table, picture and summary in {}",
        started.elapsed().as_secs_f64(),
        output.display()
    );
    let passed = outcomes.iter().filter(|o| o.passed()).count();
    let rate = passed as f64 / outcomes.len() as f64;
    if rate < family.pass_rate {
        bail!(
            "pass rate {:.1} % is below the family's {:.1} %",
            100.0 * rate,
            100.0 * family.pass_rate
        );
    }
    Ok(())
}

type Rows = BTreeMap<usize, (String, Outcome)>;

/// The table's columns: the kinematic sweep's, and with a physics plant
/// the build each run was given (one column per figure the family draws).
pub struct Table<'a> {
    family: &'a Family,
    sensed: bool,
    builds: bool,
}

impl<'a> Table<'a> {
    pub fn new(family: &'a Family, plant: Plant) -> Table<'a> {
        Table {
            family,
            sensed: family.sensed(),
            builds: plant == Plant::Mujoco,
        }
    }

    fn build_columns(&self) -> usize {
        if self.builds {
            self.family.build_header().len()
        } else {
            0
        }
    }

    /// The header line, with its newline.
    pub fn header(&self) -> String {
        let mut h = header(self.sensed);
        if self.builds {
            h.pop();
            h += &format!(",{}\n", self.family.build_header().join(","));
        }
        h
    }

    /// Run `run`'s row (no newline).
    pub fn row(&self, run: usize, o: &Outcome) -> String {
        let mut r = row(run, o, self.sensed);
        if self.builds {
            r += &format!(",{}", self.family.build_cells(run).join(","));
        }
        r
    }
}

/// The rows an interrupted sweep of this family left in `partial`, by run
/// number (none if the file is missing or its header is another table's).
fn resumed_rows(partial: &Path, family: &Family, table: &Table) -> Rows {
    let Ok(text) = std::fs::read_to_string(partial) else {
        return Rows::new();
    };
    let mut lines = text.lines();
    if lines.next().map(|h| format!("{h}\n")) != Some(table.header()) {
        return Rows::new();
    }
    let sensed = table.sensed;
    lines
        .filter_map(|line| {
            let run: usize = line.split(',').next()?.parse().ok()?;
            let case = *family.cases.get(run.checked_sub(1)?)?;
            let (_, o) = Outcome::from_row(line, case, sensed, table.build_columns())?;
            // a row of another draw of the family (its terrain, or its
            // build) is not this run's
            let mine = split_csv(&table.row(run, &o));
            let theirs = split_csv(line);
            let build = 20 + 8 * usize::from(sensed);
            (mine[..7] == theirs[..7] && mine[build..] == theirs[build..])
                .then(|| (run, (line.to_string(), o)))
        })
        .collect()
}

/// Where the runs run.
enum Runner<'a> {
    Kinematic(&'a rayon::ThreadPool),
    Mujoco(super::sweep_mujoco::Workers<'a>),
}

/// Run the family's runs not in `kept`, appending each row to `partial` as
/// it finishes and showing the progress.
fn run_streaming(
    runner: &Runner,
    root: &Path,
    family: &Family,
    partial: &Path,
    table: &Table,
    kept: &Rows,
) -> Result<Vec<(usize, Outcome)>> {
    let mut file = std::fs::File::create(partial)?;
    file.write_all(table.header().as_bytes())?;
    for (r, _) in kept.values() {
        writeln!(file, "{r}")?;
    }
    let total = family.cases.len();
    let bar = indicatif::ProgressBar::new(total as u64).with_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} runs, {msg}, {elapsed} elapsed, about {eta} left",
        )
        .expect("a valid template"),
    );
    bar.set_position(kept.len() as u64);
    let passed = kept.values().filter(|(_, o)| o.passed()).count();
    let state = Mutex::new((file, passed, kept.len()));
    bar.set_message(format!("{passed} passed"));
    let written = |i: usize, o: &Outcome| {
        let mut s = state.lock().expect("no writer panicked");
        let line = table.row(i + 1, o);
        // a row that cannot be written only loses the resume of that run
        let _ = writeln!(s.0, "{line}").and_then(|()| s.0.flush());
        s.1 += o.passed() as usize;
        s.2 += 1;
        bar.set_position(s.2 as u64);
        bar.set_message(format!("{} passed", s.1));
        if !bar.is_hidden() {
            return;
        }
        // no terminal: a line every tenth of the family
        if s.2 % (total / 10).max(1) == 0 {
            eprintln!("  {} of {total} runs done, {} passed", s.2, s.1);
        }
    };
    let kept_runs = |i: usize| kept.contains_key(&(i + 1));
    let fresh = match runner {
        Runner::Kinematic(pool) => {
            pool.install(|| run_cases(family, root, &kept_runs, &written))?
        }
        Runner::Mujoco(workers) => workers.run(family, root, &kept_runs, &written)?,
    };
    bar.finish_and_clear();
    Ok(fresh)
}

/// `--only K`: run `k` of the family as `run` runs a scenario, its
/// scenario file written beside its outputs.
fn only(root: &Path, family: &Family, output: &Path, k: usize) -> Result<()> {
    let Some(case) = k.checked_sub(1).and_then(|i| family.cases.get(i)) else {
        bail!("the family has runs 1 to {}, not {k}", family.cases.len());
    };
    let mut sc = family.scenario(k - 1, case, root)?;
    sc.output = output.join(&sc.name);
    let file = write_scenario(family, output, k)?;
    println!("run {k} of family {}: {}", family.file, case.describe());
    println!("its scenario file: {}", file.display());
    super::run::run_scenario(&sc, false)
}

/// `--write-scenarios`: every run's scenario file into `output`, nothing run
/// (for another plant; each with its drawn build under `[plant]`).
pub fn write_scenarios(family: &Family, output: &Path) -> Result<()> {
    for k in 1..=family.cases.len() {
        write_scenario(family, output, k)?;
    }
    println!(
        "{} scenario files of family {} in {}",
        family.cases.len(),
        family.file,
        output.display()
    );
    Ok(())
}

/// Run `k`'s scenario file, `OUTPUT/runNNN.toml`, with a header saying
/// what it is and how to run it.
pub fn write_scenario(family: &Family, output: &Path, k: usize) -> Result<PathBuf> {
    let case = &family.cases[k - 1];
    let (_, text) = family.scenario_text(k - 1, case)?;
    std::fs::create_dir_all(output)?;
    let file = output.join(format!("run{k:03}.toml"));
    let header = format!(
        "# Run {k} of {}: {}\n# Written by `snakecross sweep {}`; run it with\n# `snakecross run {}` or `python3 physics/mujoco_plant.py {}`.\n\n",
        family.file,
        case.describe(),
        family.file,
        file.display(),
        file.display()
    );
    std::fs::write(&file, header + &text)?;
    Ok(file)
}
