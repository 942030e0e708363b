//! `sweep FAMILY --plant mujoco`: the family's runs in the MuJoCo plant,
//! spread over Ray by `physics/sweep.py`; each finished run's record is
//! judged here, on the physics bars, as `report` judges it.
//!
//! Every run's scenario file (its terrain, start and drawn build) goes to
//! `OUT/scenarios/runNNN.toml`; the worker script runs the ones not done
//! yet and prints one JSON line per finished run (`{"run": K, "record":
//! PATH}` or `{"run": K, "error": MESSAGE}`); its own output goes to
//! `OUT/ray.log`. On a cluster, every node must see the output folder and
//! the repository at the same paths (a shared file system).

use anyhow::{Context, Result, bail};
use snakecross::sim::sweep::{Family, Outcome, physics_outcome};
use std::io::BufRead;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The worker script, in the repository this binary was built from.
const SWEEP_SCRIPT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/physics/sweep.py");
const PLANT_SCRIPT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/physics/mujoco_plant.py");

/// The Python interpreter: `SNAKECROSS_PYTHON`, else `python3`.
fn python() -> String {
    std::env::var("SNAKECROSS_PYTHON").unwrap_or_else(|_| "python3".into())
}

/// How the physics runs are spread.
pub struct Workers<'a> {
    pub output: &'a Path,
    pub jobs: usize,
    pub address: Option<&'a str>,
    pub keep_records: bool,
}

/// One line of the worker script.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Finished {
    run: usize,
    #[serde(default)]
    record: Option<PathBuf>,
    #[serde(default)]
    error: Option<String>,
}

impl Workers<'_> {
    /// Run the family's runs `skip` does not name (by index), calling
    /// `done` with each outcome as it is judged; the outcomes with their
    /// indices. Stops taking runs on Ctrl-C (the workers get it too).
    pub fn run(
        &self,
        family: &Family,
        root: &Path,
        skip: &dyn Fn(usize) -> bool,
        done: &dyn Fn(usize, &Outcome),
    ) -> Result<Vec<(usize, Outcome)>> {
        let scenarios = self.output.join("scenarios");
        let todo: Vec<usize> = (0..family.cases.len()).filter(|&i| !skip(i)).collect();
        if todo.is_empty() {
            return Ok(Vec::new());
        }
        for &i in &todo {
            super::sweep::write_scenario(family, &scenarios, i + 1)?;
        }
        let runs = self.output.join("runs");
        let log_path = self.output.join("ray.log");
        let log = std::fs::File::create(&log_path)
            .with_context(|| format!("creating {}", log_path.display()))?;
        let list: Vec<String> = todo.iter().map(|i| (i + 1).to_string()).collect();
        let mut command = Command::new(python());
        command
            .arg(SWEEP_SCRIPT)
            .arg("--scenarios")
            .arg(&scenarios)
            .arg("--out")
            .arg(&runs)
            .arg("--runs")
            .arg(list.join(","))
            .arg("--jobs")
            .arg(self.jobs.to_string())
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(log);
        if let Some(a) = self.address {
            command.arg("--address").arg(a);
        }
        let mut child = command.spawn().with_context(|| {
            format!(
                "starting {} {SWEEP_SCRIPT} (pip install -r physics/requirements.txt; SNAKECROSS_PYTHON names another interpreter)",
                python()
            )
        })?;
        let stdout = child.stdout.take().expect("stdout is piped");
        // Ctrl-C reaches the workers with the terminal's process group; a
        // stop signalled to this process alone is passed on to them
        let pid = nix::unistd::Pid::from_raw(child.id() as i32);
        let finished = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let watcher = {
            let finished = finished.clone();
            std::thread::spawn(move || {
                use std::sync::atomic::Ordering::Relaxed;
                while !finished.load(Relaxed) {
                    if snakecross::sim::run::STOP.load(Relaxed) {
                        let _ = nix::sys::signal::kill(pid, nix::sys::signal::Signal::SIGINT);
                        return;
                    }
                    std::thread::sleep(std::time::Duration::from_millis(100));
                }
            })
        };
        let mut fresh = Vec::new();
        for line in std::io::BufReader::new(stdout).lines() {
            let line = line.context("reading the worker script's output")?;
            let Ok(f) = serde_json::from_str::<Finished>(&line) else {
                continue;
            };
            let Some(i) = f.run.checked_sub(1).filter(|i| todo.contains(i)) else {
                continue;
            };
            let outcome = match (f.record, f.error) {
                (Some(record), None) => {
                    // a record that cannot be judged is that run's failure,
                    // not the sweep's: the workers go on
                    let o = physics_outcome(family, root, i, &record).unwrap_or_else(|e| {
                        Outcome::plant_failed(family.cases[i], &format!("its record: {e:#}"))
                    });
                    if !self.keep_records {
                        std::fs::remove_file(&record).ok();
                    }
                    o
                }
                (_, error) => Outcome::plant_failed(
                    family.cases[i],
                    &error.unwrap_or_else(|| "no record".into()),
                ),
            };
            done(i, &outcome);
            fresh.push((i, outcome));
        }
        let status = child.wait()?;
        finished.store(true, std::sync::atomic::Ordering::Relaxed);
        let _ = watcher.join();
        let stopped = snakecross::sim::run::STOP.load(std::sync::atomic::Ordering::Relaxed);
        if !status.success() && !stopped && fresh.len() < todo.len() {
            bail!(
                "physics/sweep.py ended ({status}) after {} of {} runs: see {}",
                fresh.len(),
                todo.len(),
                log_path.display()
            );
        }
        Ok(fresh)
    }
}

/// `--only K --plant mujoco`: run `k` in the MuJoCo plant with its log,
/// plots, summary and replay in `OUT/runNNN` (its scenario file beside it).
pub fn only(family: &Family, output: &Path, k: usize) -> Result<()> {
    let Some(case) = k.checked_sub(1).and_then(|i| family.cases.get(i)) else {
        bail!("the family has runs 1 to {}, not {k}", family.cases.len());
    };
    let file = super::sweep::write_scenario(family, output, k)?;
    println!("run {k} of family {}: {}", family.file, case.describe());
    println!(
        "its scenario file (its build under [plant]): {}",
        file.display()
    );
    let out = output.join(format!("run{k:03}"));
    let status = Command::new(python())
        .arg(PLANT_SCRIPT)
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .arg("--snakecross")
        .arg(std::env::current_exe()?)
        .status()
        .with_context(|| format!("starting {} {PLANT_SCRIPT}", python()))?;
    if !status.success() {
        bail!(
            "run {k} in MuJoCo: {status} (its outputs in {})",
            out.display()
        );
    }
    Ok(())
}
