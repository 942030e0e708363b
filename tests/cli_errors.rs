//! What a new user sees when a command line is wrong: every message names
//! the file, the field and what to fix, and the exit status is 1.

use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn fails_with(args: &[&str], expected: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_snakecross"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("running snakecross");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
    for e in expected {
        assert!(stderr.contains(e), "{args:?}: expected {e:?} in: {stderr}");
    }
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
}

#[test]
fn wrong_files_are_named_with_the_field_and_the_fix() {
    let dir = std::env::temp_dir().join(format!("snakecross-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let missing_key = dir.join("missing.toml");
    std::fs::write(
        &missing_key,
        "robot = \"robots/paper.toml\"\nduration = 10.0\noutput = \"x\"\n[terrain]\np_front = [0.6, 0.1, 0.05]\n",
    )
    .unwrap();
    let missing_key = missing_key.to_str().unwrap();
    // the paper robot's name with another wheel radius: its generated code is stale for it
    let changed = dir.join("changed_paper.toml");
    std::fs::write(
        &changed,
        std::fs::read_to_string(root().join("robots/paper.toml"))
            .unwrap()
            .replace("wheel_radius = 0.029", "wheel_radius = 0.03"),
    )
    .unwrap();
    let changed = changed.to_str().unwrap();
    let cases: &[(&[&str], &[&str])] = &[
        (&["run", "nosuch.toml"], &["nosuch.toml: cannot read"]),
        (
            &["run", "robots/paper.toml"],
            &[
                "unknown field `head_adaptive_wheels`",
                "this looks like a robot file",
            ],
        ),
        (
            &["serve", "robots/paper.toml"],
            &["this looks like a robot file", "scenarios/condition1.toml"],
        ),
        (
            &["run", "README.md"],
            &["README.md: not valid TOML", "line 3, column"],
        ),
        (
            &["run", missing_key],
            &["field `terrain.theta_front`: missing field `theta_front`"],
        ),
        (
            &[
                "eval",
                "scenarios/condition1.toml",
                "states/paper_straddle.json",
            ],
            &["this looks like a scenario file", "robots/paper.toml"],
        ),
        (
            &["eval", "robots/paper.toml", "README.md"],
            &["README.md: not valid JSON"],
        ),
        (
            &["bench", "robots/paper.toml", "--states", "0"],
            &["--states must be at least 1"],
        ),
        (
            &["eval", changed, "states/paper_straddle.json"],
            &[
                "the generated code for robot `paper` differs from",
                "regenerate it with",
            ],
        ),
        (
            &["bench", changed, "--states", "1"],
            &["the generated code for robot `paper` differs from"],
        ),
    ];
    for (args, expected) in cases {
        fails_with(args, expected);
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `snakecross faults | head` ends quietly when `head` closes the pipe.
#[test]
fn a_closed_pipe_ends_the_output_quietly() {
    use std::io::Read;
    let mut child = Command::new(env!("CARGO_BIN_EXE_snakecross"))
        .arg("faults")
        .current_dir(root())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 16];
    child
        .stdout
        .as_mut()
        .unwrap()
        .read_exact(&mut first)
        .unwrap();
    drop(child.stdout.take()); // the reader goes away, as `head` does
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!stderr.contains("Broken pipe"), "{stderr}");
}

/// Issue 40 item 1 and issue 41 item 2: a run with no logged pose (here
/// shorter than one control cycle) drew its motion picture from an empty
/// range and panicked in plotters (exit 101). It now writes its outputs and
/// fails its `crossed` bar with exit 1.
#[test]
/// Issues 40.1, 40.9, 40.10: the shortest run allowed (ten cycles) never
/// leaves the approach: it writes every output, fails `crossed`, says n/a
/// for the bars with nothing to judge and names the phase it stayed in.
fn a_run_that_never_reaches_the_edge_writes_its_outputs_and_says_where_it_stayed() {
    let dir = std::env::temp_dir().join(format!("snakecross-short-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(root().join("scenarios/condition1.toml")).unwrap();
    let short: String = text
        .lines()
        .map(|l| {
            if l.starts_with("duration = ") {
                "duration = 2.0".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let scenario = dir.join("short.toml");
    std::fs::write(&scenario, short).unwrap();
    let out_dir = dir.join("out");
    let out = Command::new(env!("CARGO_BIN_EXE_snakecross"))
        .args(["run", scenario.to_str().unwrap(), "--out"])
        .arg(&out_dir)
        .current_dir(root())
        .output()
        .expect("running snakecross");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.contains("failed its bars: crossed"), "{stderr}");
    for file in ["summary.txt", "motion.svg", "replay.html"] {
        assert!(out_dir.join(file).is_file(), "{file} not written");
    }
    let summary = std::fs::read_to_string(out_dir.join("summary.txt")).unwrap();
    for expected in [
        "reached the front plane: NO; it ended in the approach, where it had been since t = 0.0 s (10 cycles",
        "n/a  head_error: no cycle after the head adaptive motion",
        "n/a  r_at_switch:",
        "straddling: n/a (the run never straddled)",
        "FAIL crossed:",
    ] {
        assert!(
            summary.contains(expected),
            "expected {expected:?} in:\n{summary}"
        );
    }
    for placeholder in ["inf", "NaN"] {
        assert!(
            !summary.contains(placeholder),
            "{placeholder} in:\n{summary}"
        );
    }
}

/// Issue 40.4: a scenario's relative paths resolve against the repository
/// the file is in, so a command works from any folder.
#[test]
fn issue_40_4_a_scenario_resolves_its_paths_against_its_repository_from_any_folder() {
    let elsewhere = std::env::temp_dir();
    let scenario = root().join("scenarios/condition1.toml");
    let out = Command::new(env!("CARGO_BIN_EXE_snakecross"))
        .arg("describe")
        .arg(&scenario)
        .current_dir(&elsewhere)
        .output()
        .expect("running snakecross");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let described: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let output = described["output"].as_str().unwrap();
    assert_eq!(
        std::path::Path::new(output),
        root().canonicalize().unwrap().join("out/condition1")
    );
}

/// Issue 40 ("Done when"): every subcommand and script of the repository
/// answers `--help` with exit 0 and refuses an unknown flag with a usage
/// error (the MuJoCo plant's own test checks it, where MuJoCo is installed).
#[test]
fn every_subcommand_and_script_answers_help_and_refuses_an_unknown_flag() {
    let run = |program: &str, args: &[&str]| {
        Command::new(program)
            .args(args)
            .current_dir(root())
            .output()
            .unwrap_or_else(|e| panic!("{program}: {e}"))
    };
    let snakecross = env!("CARGO_BIN_EXE_snakecross");
    let subcommands = [
        "describe", "report", "run", "sweep", "bench", "serve", "faults", "results", "eval",
    ];
    let mut commands: Vec<(String, Vec<String>)> = subcommands
        .iter()
        .map(|s| (snakecross.to_string(), vec![s.to_string()]))
        .collect();
    commands.push((snakecross.to_string(), vec![]));
    for script in [
        "scripts/same_behaviour.py",
        "replay/check_replay.py",
        "examples/python/snake_client.py",
    ] {
        commands.push(("python3".into(), vec![script.into()]));
    }
    for script in [
        "scripts/family_results.sh",
        "scripts/mujoco_results.sh",
        "scripts/scaling.sh",
    ] {
        commands.push(("bash".into(), vec![script.into()]));
    }
    for (program, prefix) in &commands {
        let with = |extra: &str| {
            let mut a: Vec<&str> = prefix.iter().map(String::as_str).collect();
            a.push(extra);
            run(program, &a)
        };
        let help = with("--help");
        assert_eq!(help.status.code(), Some(0), "{program} {prefix:?} --help");
        assert!(
            !help.stdout.is_empty(),
            "{program} {prefix:?} --help printed nothing"
        );
        let bogus = with("--bogus");
        assert_eq!(bogus.status.code(), Some(2), "{program} {prefix:?} --bogus");
        assert!(!String::from_utf8_lossy(&bogus.stderr).contains("panicked"));
    }
}
