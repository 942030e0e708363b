//! `snakecross sweep`: the CI family passes, and a family below its pass
//! rate makes the command fail and say so.

use controller::Phase;
use kinematics::frames::FrontPlane;
use nalgebra::Vector3;
use snakecross::sim::run::{RunOptions, run};
use snakecross::sim::sweep::{Case, Family};
use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn sweep(family: &str, out: &std::path::Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_snakecross"))
        .args(["sweep", family, "--out"])
        .arg(out)
        .current_dir(root())
        .output()
        .unwrap()
}

/// `sweep` on `family` exits zero; its standard output.
fn sweep_succeeds(family: &str, out: &std::path::Path) -> String {
    let o = sweep(family, out);
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    stdout
}

/// The nine listed runs of `families/ci.toml` pass every bar; the table has
/// one row per run and the picture is written.
#[test]
fn the_ci_family_passes_every_bar() {
    let out = std::env::temp_dir().join(format!("snakecross-sweep-ci-{}", std::process::id()));
    let stdout = sweep_succeeds("families/ci.toml", &out);
    assert!(stdout.contains("9 of 9 pass every bar"), "{stdout}");
    let table = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert_eq!(table.lines().count(), 1 + 9);
    assert!(
        table.lines().skip(1).all(|l| l.contains(",true,true,")),
        "{table}"
    );
    assert!(std::fs::metadata(out.join("sweep.svg")).unwrap().len() > 1000);
    assert!(!out.join("sweep.csv.partial").exists());
    resume_jobs_and_only_agree_with(&table, &out);
    std::fs::remove_dir_all(&out).ok();
}

/// Issue 40.11, against the CI family's full `table`: a sweep interrupted
/// after four rows (its `.partial` kept) goes on from them, on one thread,
/// to the same table byte for byte; `--only 3` writes the run's scenario
/// file, and `run` on that file gives the summary `--only` gave.
fn resume_jobs_and_only_agree_with(table: &str, out: &std::path::Path) {
    let resumed = out.join("resumed");
    std::fs::create_dir_all(&resumed).unwrap();
    let partial: Vec<&str> = table.lines().take(1 + 4).collect();
    std::fs::write(resumed.join("sweep.csv.partial"), partial.join("\n") + "\n").unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_snakecross"))
        .args(["sweep", "families/ci.toml", "--jobs", "1", "--out"])
        .arg(&resumed)
        .current_dir(root())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(stdout.contains("on 1 threads; 4 runs kept"), "{stdout}");
    assert_eq!(
        std::fs::read_to_string(resumed.join("sweep.csv")).unwrap(),
        table
    );
    let only = out.join("only");
    let o = Command::new(env!("CARGO_BIN_EXE_snakecross"))
        .args(["sweep", "families/ci.toml", "--only", "3", "--out"])
        .arg(&only)
        .current_dir(root())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stdout}");
    assert!(
        stdout.contains("m (a step up), roll"),
        "the drawn terrain with units: {stdout}"
    );
    let file = only.join("run003.toml");
    assert!(file.is_file(), "{stdout}");
    let again = out.join("again");
    let o = Command::new(env!("CARGO_BIN_EXE_snakecross"))
        .arg("run")
        .arg(&file)
        .arg("--out")
        .arg(&again)
        .current_dir(root())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read_to_string(again.join("summary.txt")).unwrap(),
        std::fs::read_to_string(only.join("run003/summary.txt")).unwrap()
    );
}

/// The listed runs of `families/ci_sensed.toml`, crossed with the range
/// sensor and no terrain given, pass every bar: runs of the sensed family
/// the estimator once failed (a rising lower plane, the lower plane scanned
/// from close over it, a low step's top taken for its riser, and two
/// whose estimate stayed short of the bars to the edge, never given).
#[test]
fn the_sensed_ci_family_passes_every_bar() {
    let out = std::env::temp_dir().join(format!("snakecross-sweep-cis-{}", std::process::id()));
    let stdout = sweep_succeeds("families/ci_sensed.toml", &out);
    assert!(stdout.contains("5 of 5 pass every bar"), "{stdout}");
    std::fs::remove_dir_all(&out).ok();
}

/// A family whose one run binds a joint limit and puts a link into the
/// terrain (an 11.8 cm step up rolled 0.115 rad and pitched 0.051 rad, its
/// edge yawed by 0.148 rad, the seven-wheel robot 1.40 m before it and
/// heading 0.31 rad off its normal: run 184 of families/n7.toml, seed 1)
/// passes 0 % of its runs: the command exits non-zero, names the missed
/// bars in the table and says the rate was below the family's.
#[test]
fn a_family_below_its_pass_rate_fails_the_command() {
    let dir = std::env::temp_dir().join(format!("snakecross-sweep-fail-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let family = dir.join("family.toml");
    std::fs::write(
        &family,
        "scenario = \"scenarios/n7_any.toml\"\noutput = \"unused\"\npass_rate = 0.5\n\
         [[terrain]]\nheight = 0.1177\nroll = 0.1148\npitch = 0.0513\nedge_yaw = 0.1480\n\
         distance = 1.395\nheading = 0.3099\n",
    )
    .unwrap();
    let o = sweep(family.to_str().unwrap(), &dir.join("out"));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        stderr.contains("pass rate 0.0 % is below the family's 50.0 %"),
        "{stderr}"
    );
    let table = std::fs::read_to_string(dir.join("out/sweep.csv")).unwrap();
    let row = table.lines().nth(1).unwrap();
    assert!(
        row.contains("clearance") && row.contains("joint_limit"),
        "{row}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// The same rising lower plane: the overhang's floor holds the head at
/// least at resting height above it while the approach carries the head
/// forward. The plane's rise under the head's own advance is part of the
/// floor's rate; without it the floor lagged `v_p` times the rise behind
/// the plane, and the head went 0.28 mm into it.
#[test]
fn the_overhang_floor_keeps_up_with_the_head_advancing_over_a_rising_lower_plane() {
    let family = Family::from_file(&root().join("families/paper_down.toml"), &root()).unwrap();
    let case = Case {
        height: -0.0313,
        roll: 0.1498,
        pitch: -0.0655,
        edge_yaw: 0.0095,
        distance: 1.400,
        heading: -0.0084,
    };
    let sc = family.scenario(0, &case, &root()).unwrap();
    let result = run(&sc, RunOptions::default()).unwrap();
    let t = sc.setup.terrain;
    let front = FrontPlane::new(t.p_front, t.theta_front);
    let r_w = sc.setup.geometry.wheel_radius;
    let over: Vec<f64> = result
        .rows
        .iter()
        .filter(|r| r.status.phase == Phase::Approach)
        .map(|r| Vector3::from(r.measurement.head_position))
        .filter(|p| front.x_of(p) >= 0.0)
        .map(|p| front.height_of(&p) - r_w)
        .collect();
    let lowest = over.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(over.len() > 100, "the head never overhung the lower plane");
    assert!(
        lowest >= 0.0,
        "the head {:.3} mm into the lower plane",
        -lowest * 1e3
    );
}

/// The seven-wheel robot's families run on the paper's robot's controller
/// table: `n7_any.toml`'s `[controller]` (with `[controller.step_down]`) is
/// `paper_any.toml`'s, value for value, so the README's "one set serves
/// both robots" cannot drift.
#[test]
fn the_seven_wheel_robot_runs_on_the_paper_robots_controller_table() {
    let table = |file: &str| -> toml::Value {
        let text = std::fs::read_to_string(root().join(file)).unwrap();
        let t: toml::Table = text.parse().unwrap();
        t["controller"].clone()
    };
    let (paper, n7) = (
        table("scenarios/paper_any.toml"),
        table("scenarios/n7_any.toml"),
    );
    assert!(paper.get("step_down").is_some());
    assert_eq!(paper, n7);
}

/// `sweep --write-scenarios` writes every run's scenario file and runs
/// nothing: each file is a scenario with the run's terrain.
#[test]
fn write_scenarios_writes_each_runs_scenario_file_and_runs_nothing() {
    let out = std::env::temp_dir().join(format!("snakecross-sweep-write-{}", std::process::id()));
    let o = Command::new(env!("CARGO_BIN_EXE_snakecross"))
        .args(["sweep", "families/ci.toml", "--write-scenarios", "--out"])
        .arg(&out)
        .current_dir(root())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let family = Family::from_file(&root().join("families/ci.toml"), &root()).unwrap();
    for (i, case) in family.cases.iter().enumerate() {
        let file = out.join(format!("run{:03}.toml", i + 1));
        let sc = snakecross::sim::scenario::Scenario::from_file(&file, &root()).unwrap();
        assert_eq!(
            sc.setup.terrain,
            family.scenario(i, case, &root()).unwrap().setup.terrain
        );
    }
    assert!(!out.join("sweep.csv").exists() && !out.join("sweep.csv.partial").exists());
    std::fs::remove_dir_all(&out).ok();
}
