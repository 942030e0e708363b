//! Command line: generate kinematics, evaluate them, run the paper's experiments.

// No function over 100 lines of code (CI lints with -D warnings).
#![warn(clippy::too_many_lines)]
mod commands;

use anyhow::Result;
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "snakecross",
    version,
    about = "Snake robot crossing two non-parallel planes, on generated exact kinematics",
    after_help = "With no command: runs the paper's condition 1 in simulation \
                  (`run scenarios/condition1.toml`), writes out/condition1/ and judges it."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Print a scenario resolved for another plant (robot, masses, terrain,
    /// initial joint angles, control cycle, faults) as JSON.
    Describe {
        /// Scenario file
        scenario: PathBuf,
        /// Print instead the noiseless scan of the scenario's `[sensor]` from
        /// the robot's initial pose on the true terrain (docs/sensing.md,
        /// "The scan format"): what another plant's sensor must read there
        #[arg(long)]
        scan: bool,
    },
    /// Judge another plant's record of a scenario (e.g. physics/mujoco_plant.py's):
    /// write the log, plots and summary as `run` does.
    Report {
        /// Scenario file the record is of
        scenario: PathBuf,
        /// The record: one JSON object per cycle
        record: PathBuf,
        /// Output folder (default: the record's folder, so the scenario's
        /// kinematic run is never overwritten)
        #[arg(long)]
        out: Option<PathBuf>,
        /// Exit 0 even when a bar fails (the verdict is still printed)
        #[arg(long)]
        report_only: bool,
    },
    /// Run a scenario file: simulate, write the log, plots and summary, and
    /// judge it by its bars (exit 1 if one fails).
    Run {
        /// Scenario file, e.g. scenarios/condition2.toml
        scenario: PathBuf,
        /// Output folder (default: the scenario's `output`)
        #[arg(long)]
        out: Option<PathBuf>,
        /// Exit 0 even when a bar fails (the verdict is still printed)
        #[arg(long)]
        report_only: bool,
    },
    /// Run one scenario over a family of terrains and starts (drawn, seeded,
    /// or listed; e.g. families/paper_up.toml) on every core: write a table and a
    /// pass/fail picture, exit non-zero below the family's pass rate.
    Sweep {
        /// Family file
        family: PathBuf,
        /// Output folder (default: the family's `output`)
        #[arg(long)]
        out: Option<PathBuf>,
        /// Run only this run of the family (1-based): write its scenario file
        /// (OUT/runNNN.toml, for `run` or another plant) and its log, plots and
        /// summary into OUT/runNNN as `run` does
        #[arg(long)]
        only: Option<usize>,
        /// Worker threads (default: one a core)
        #[arg(long)]
        jobs: Option<usize>,
        /// Start again from the first run, discarding the rows an interrupted
        /// sweep left in OUT/sweep.csv.partial (by default they are kept and
        /// only the missing runs are run)
        #[arg(long)]
        restart: bool,
        /// Write every run's scenario file (OUT/runNNN.toml) and run nothing:
        /// the family for another plant (each with its drawn build under [plant])
        #[arg(long, conflicts_with = "only")]
        write_scenarios: bool,
        /// The plant the runs run in: `mujoco` runs each in
        /// physics/mujoco_plant.py, on its build drawn from the family's
        /// [plant], spread over Ray, judged on the physics bars
        #[arg(long, value_enum, default_value_t = commands::sweep::Plant::Kinematic)]
        plant: commands::sweep::Plant,
        /// With --plant mujoco: the address of a Ray cluster to spread the
        /// runs over (default: Ray on this machine, --jobs workers)
        #[arg(long)]
        address: Option<String>,
        /// With --plant mujoco: keep each run's record (OUT/runs/runNNN;
        /// by default deleted once judged: a record is about 25 MB)
        #[arg(long)]
        keep_records: bool,
    },
    /// Time a robot's generated kinematics against run-time num-dual and finite differences.
    Bench {
        /// Robot file (its kinematics must have been generated)
        robot: PathBuf,
        /// Number of random states to time and compare over
        #[arg(long, default_value_t = 200)]
        states: usize,
        /// Also time one control step on this scenario's run (its robot must be ROBOT)
        #[arg(long)]
        scenario: Option<PathBuf>,
    },
    /// Serve a scenario's controller over a line protocol: JSON measurements on
    /// stdin, JSON commands on stdout, one per line (docs/protocol.md).
    Serve {
        /// Scenario file giving the robot, terrain and controller parameters
        scenario: PathBuf,
    },
    /// Run both paper conditions under each injected fault; print the fault table.
    Faults,
    /// Write RESULTS.md: every scenario in the kinematic plant and the fault
    /// table, computed now; the MuJoCo runs and family sweeps recorded in results/.
    Results {
        /// Only check that RESULTS.md is what the code gives now (exit 1 if not)
        #[arg(long)]
        check: bool,
    },
    /// Write a robot as URDF or MJCF: a robot file alone, or a scenario's
    /// robot (its `[plant]` build; in MJCF on its terrain at its initial
    /// pose, the model physics/mujoco_plant.py simulates).
    Export {
        /// Robot file (robots/NAME.toml) or scenario file
        file: PathBuf,
        /// Write URDF (links, yaw and pitch joints, wheels; docs/files.md)
        #[arg(long, required_unless_present = "mjcf", conflicts_with = "mjcf")]
        urdf: bool,
        /// Write MJCF, MuJoCo's model
        #[arg(long)]
        mjcf: bool,
        /// Write to this file instead of standard output
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Write a robot file from a URDF of an alternating yaw-pitch wheeled
    /// chain (refused, naming the link or joint, if it is not one); then
    /// `cargo run --release -p codegen` generates its kinematics.
    ImportUrdf {
        /// URDF file
        urdf: PathBuf,
        /// Write the robot file here (e.g. robots/myrobot.toml) instead of standard output
        #[arg(long)]
        out: Option<PathBuf>,
        /// The robot file's name (default: the URDF robot's)
        #[arg(long)]
        name: Option<String>,
        /// n_c_max, where the URDF has no <snakecross> element (snakecross export writes one)
        #[arg(long)]
        max_connection_wheels: Option<usize>,
        /// n_h, where the URDF has no <snakecross> element
        #[arg(long)]
        head_adaptive_wheels: Option<usize>,
        /// |psi_dot| limit [rad/s] (default: the <snakecross> element's, else the joints' velocity limit)
        #[arg(long)]
        joint_speed_limit: Option<f64>,
    },
    /// Print every quantity of one configuration as JSON, from the generated code.
    Eval {
        /// Robot file (its kinematics must have been generated)
        robot: PathBuf,
        /// State file (JSON; see docs/generator.md, "eval")
        state: PathBuf,
    },
}

/// The folder the relative paths inside `file` resolve against
/// (`setup::project_root`: the repository the file is in).
fn root_of(file: &std::path::Path) -> PathBuf {
    snakecross::setup::project_root(file)
}

/// The folder of the commands that read the repository's own files.
fn workspace_root() -> PathBuf {
    PathBuf::from(".")
}

/// Let a closed pipe end the program quietly, as `cat | head` does, instead
/// of failing on the next print (`snakecross faults | head`). `serve`
/// keeps SIGPIPE ignored: it ends its session cleanly on a closed pipe.
fn die_quietly_on_closed_pipe() {
    use nix::sys::signal::{SigHandler, Signal, signal};
    // SAFETY: called once at start-up, before any other thread exists; the
    // default action installs no handler code.
    let _ = unsafe { signal(Signal::SIGPIPE, SigHandler::SigDfl) };
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if !matches!(cli.command, Some(Command::Serve { .. })) {
        die_quietly_on_closed_pipe();
    }
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.is::<commands::Interrupted>() => {
            eprintln!("{e}");
            ExitCode::from(130)
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Some(Command::Export {
            file,
            urdf,
            mjcf: _,
            out,
        }) => commands::export::export(&root_of(&file), &file, urdf, out.as_deref()),
        Some(Command::ImportUrdf {
            urdf,
            out,
            name,
            max_connection_wheels,
            head_adaptive_wheels,
            joint_speed_limit,
        }) => commands::export::import_urdf(
            &urdf,
            out.as_deref(),
            name.as_deref(),
            snakecross::export::urdf_import::Given {
                max_connection_wheels,
                head_adaptive_wheels,
                joint_speed_limit,
            },
        ),
        Some(Command::Eval { robot, state }) => {
            let v = snakecross::eval::eval(&robot, &state)?;
            println!("{}", serde_json::to_string_pretty(&v)?);
            Ok(())
        }
        Some(Command::Bench {
            robot,
            states,
            scenario,
        }) => commands::bench::run(&workspace_root(), &robot, states, scenario.as_deref()),
        Some(Command::Serve { scenario }) => commands::serve::run(&root_of(&scenario), &scenario),
        Some(Command::Describe { scenario, scan }) => {
            let sc =
                snakecross::sim::scenario::Scenario::from_file(&scenario, &root_of(&scenario))?;
            let v = if scan {
                snakecross::sim::range_sensor::initial_scan(&sc)?
            } else {
                sc.describe()
            };
            println!("{}", serde_json::to_string_pretty(&v)?);
            Ok(())
        }
        Some(Command::Report {
            scenario,
            record,
            out,
            report_only,
        }) => commands::report::run(&root_of(&scenario), &scenario, &record, out, report_only),
        Some(Command::Faults) => commands::faults::run_table(&workspace_root()),
        Some(Command::Results { check }) => commands::results::run(&workspace_root(), check),
        Some(Command::Sweep {
            family,
            out,
            only,
            jobs,
            restart,
            write_scenarios,
            plant,
            address,
            keep_records,
        }) => commands::sweep::run(
            &root_of(&family),
            &family,
            commands::sweep::Options {
                out,
                only,
                jobs,
                restart,
                write_scenarios,
                plant,
                address,
                keep_records,
            },
        ),
        Some(Command::Run {
            scenario,
            out,
            report_only,
        }) => commands::run::run(&root_of(&scenario), &scenario, out, report_only),
        None => commands::run::run(
            &workspace_root(),
            std::path::Path::new("scenarios/condition1.toml"),
            None,
            false,
        ),
    }
}
