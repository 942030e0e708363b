//! Inputs that must be refused before anything runs (issues 40 and 41):
//! each test takes a file of the repository, breaks one value the way a
//! user or a hostile input did, and checks the refusal names the file, the
//! key and the allowed range, exits 1 and never panics.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn snakecross(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_snakecross"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("running snakecross")
}

/// A scratch folder of this test process.
fn scratch(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("snakecross-refused-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `file` of the repository with each `(line start, new line)` replacing the
/// line that starts so (the replacement must happen), written to scratch.
fn mutated(file: &str, changes: &[(&str, &str)], name: &str) -> PathBuf {
    let text = std::fs::read_to_string(root().join(file)).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for (start, new) in changes {
        let i = lines
            .iter()
            .position(|l| l.starts_with(start))
            .unwrap_or_else(|| panic!("{file} has no line starting {start:?}"));
        lines[i] = new.to_string();
    }
    let path = scratch(name).join(Path::new(file).file_name().unwrap());
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    path
}

/// `args` (with `{}` for `path`) fail with exit 1, no panic, and every one of
/// `expected` in the message.
fn refused(args: &[&str], path: &Path, expected: &[&str]) {
    let p = path.to_str().unwrap();
    let args: Vec<&str> = args
        .iter()
        .map(|a| if *a == "{}" { p } else { a })
        .collect();
    let out = snakecross(&args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    assert!(
        stderr.contains(p),
        "{args:?}: the file is not named: {stderr}"
    );
    for e in expected {
        assert!(stderr.contains(e), "{args:?}: expected {e:?} in: {stderr}");
    }
}

fn scenario_refused(file: &str, changes: &[(&str, &str)], name: &str, expected: &[&str]) {
    refused(&["describe", "{}"], &mutated(file, changes, name), expected);
}

#[test]
fn issue_40_1_a_cycle_longer_than_the_run_is_refused() {
    scenario_refused(
        "scenarios/condition1.toml",
        &[("dt = ", "dt = 1000")],
        "dt1000",
        &[
            "field `controller.dt`",
            "must be in [0.001, 1] s, found 1000",
        ],
    );
    scenario_refused(
        "scenarios/condition1.toml",
        &[("duration = ", "duration = 1.0")],
        "short",
        &["field `controller.dt`", "at most a tenth of the run"],
    );
}

#[test]
fn issue_40_2_a_cycle_below_a_millisecond_and_an_unbounded_log_are_refused() {
    scenario_refused(
        "scenarios/condition1.toml",
        &[("dt = ", "dt = 1e-9")],
        "dt1e-9",
        &["field `controller.dt`", "found 1e-9"],
    );
    scenario_refused(
        "scenarios/condition1.toml",
        &[("dt = ", "dt = 0.001")],
        "longlog",
        &["field `duration`", "320000 cycles", "the log's size bound"],
    );
}

#[test]
fn issue_40_3_a_fault_on_a_wheel_the_robot_does_not_have_is_refused() {
    let text = std::fs::read_to_string(root().join("scenarios/condition1.toml")).unwrap();
    let path = scratch("slip").join("slip.toml");
    std::fs::write(
        &path,
        format!("{text}\n[faults]\nslip_wheel = 99\nslip_start = 10.0\nslip_duration = 5.0\nslip_speed = 0.01\n"),
    )
    .unwrap();
    refused(
        &["describe", "{}"],
        &path,
        &["field `faults.slip_wheel`", "must be from 0 to 9, found 99"],
    );
}

#[test]
fn a_stall_or_a_shove_on_a_part_the_robot_does_not_have_is_refused() {
    let text = std::fs::read_to_string(root().join("scenarios/condition1.toml")).unwrap();
    for (name, faults, expected) in [
        (
            "stall",
            "stall_joint = 18\nstall_start = 10.0\nstall_duration = 1.0\n",
            [
                "field `faults.stall_joint`",
                "must be from 0 to 17, found 18",
            ],
        ),
        (
            "shove",
            "shove_link = 19\nshove_start = 10.0\nshove_duration = 1.0\nshove_force = 2.0\n",
            [
                "field `faults.shove_link`",
                "must be from 0 to 18, found 19",
            ],
        ),
        (
            "force",
            "shove_force = 2.0\n",
            ["field `faults.shove_link`", "no link is shoved"],
        ),
    ] {
        let path = scratch(name).join(format!("{name}.toml"));
        std::fs::write(&path, format!("{text}\n[faults]\n{faults}")).unwrap();
        refused(&["describe", "{}"], &path, &expected);
    }
}

#[test]
fn the_kinematic_plant_refuses_a_shove_naming_the_key() {
    let text = std::fs::read_to_string(root().join("scenarios/condition1.toml")).unwrap();
    let path = scratch("shoved").join("shoved.toml");
    let faults = "shove_link = 10\nshove_start = 10.0\nshove_duration = 1.0\nshove_force = 2.0\n";
    std::fs::write(&path, format!("{text}\n[faults]\n{faults}")).unwrap();
    refused(
        &["run", "{}"],
        &path,
        &["faults.shove_link", "physics plant"],
    );
}

#[test]
fn issue_41_2_counts_that_bound_an_allocation_are_refused_before_allocating() {
    let file = "scenarios/condition1_sensed.toml";
    scenario_refused(
        file,
        &[("rays = 181", "rays = 9223372036854775808")],
        "rays63",
        &["field `sensor.fan[1].rays`", "must be from 2 to 4096"],
    );
    scenario_refused(
        file,
        &[("rays = 181", "rays = 1000000")],
        "rays1e6",
        &["field `sensor.fan[1].rays`", "found 1000000"],
    );
    scenario_refused(
        file,
        &[("rate = ", "rate = 1e308")],
        "rate",
        &[
            "field `sensor.rate`",
            "must be in (0, 1000] Hz, found 1e308",
        ],
    );
    let family = mutated(
        "families/paper_up.toml",
        &[("runs = ", "runs = 2147483648")],
        "runs",
    );
    refused(
        &["sweep", "{}", "--out", "/nonexistent/never-written"],
        &family,
        &["field `runs`", "must be from 0 to 100000, found 2147483648"],
    );
}

#[test]
fn issue_41_3_a_robot_path_naming_a_fifo_is_refused_not_waited_on() {
    let dir = scratch("fifo");
    let fifo = dir.join("robot.toml");
    let _ = std::fs::remove_file(&fifo);
    nix::unistd::mkfifo(&fifo, nix::sys::stat::Mode::S_IRWXU).unwrap();
    let text = std::fs::read_to_string(root().join("scenarios/condition1.toml"))
        .unwrap()
        .replace(
            "robot = \"robots/paper.toml\"",
            &format!("robot = \"{}\"", fifo.display()),
        );
    let scenario = dir.join("fifo.toml");
    std::fs::write(&scenario, text).unwrap();
    refused(
        &["describe", "{}"],
        &scenario,
        &["field `robot`", "not a regular file"],
    );
}

#[test]
fn issue_41_4_fixed_length_arrays_are_refused_at_any_other_length() {
    let file = "scenarios/condition1.toml";
    scenario_refused(
        file,
        &[("k_p = ", "k_p = [1.0, 1.0, 1.0, \"junk\", { a = 1 }]")],
        "kp",
        &[
            "field `controller.k_p`",
            "invalid length 5, expected an array of 3 numbers",
        ],
    );
    scenario_refused(
        file,
        &[("head = ", "head = [-0.405, 0.146, 7.0]")],
        "head3",
        &[
            "field `initial.head`",
            "invalid length 3, expected an array of 2 numbers",
        ],
    );
    scenario_refused(
        file,
        &[("p_front = ", "p_front = [0.595, 0.146]")],
        "pfront2",
        &[
            "field `terrain.p_front`",
            "invalid length 2, expected an array of 3 numbers",
        ],
    );
    scenario_refused(
        "scenarios/condition1_sensed.toml",
        &[("mount = ", "mount = [0.0, 0.0, 0.03, 0.0]")],
        "mount4",
        &["field `sensor.mount`", "invalid length 4"],
    );
    let family = mutated(
        "families/paper_up.toml",
        &[("up = ", "up = [0.05, 0.12, 0.2]")],
        "up3",
    );
    refused(
        &["sweep", "{}", "--out", "/nonexistent/never-written"],
        &family,
        &[
            "field `draw.up`",
            "invalid length 3, expected an array of 2 numbers",
        ],
    );
}

#[test]
fn issue_41_5_absurd_finite_values_are_refused_with_their_range() {
    let file = "scenarios/condition1.toml";
    scenario_refused(
        file,
        &[("k_p = ", "k_p = [1.0, 1.7e308, 1.0]")],
        "kp308",
        &[
            "field `controller.k_p`",
            "entry 2 must be in (0, 10]",
            "found 1.7e308",
        ],
    );
    scenario_refused(
        file,
        &[("g2 = ", "g2 = 1e308")],
        "g2",
        &["field `controller.g2`", "must be in (0, 100], found 1e308"],
    );
    scenario_refused(
        file,
        &[("p_front = ", "p_front = [0.595, 0.146, 1e308]")],
        "terrain308",
        &[
            "field `terrain.p_front`",
            "entry 3 must be in [-1000, 1000] m",
        ],
    );
    scenario_refused(
        "scenarios/condition1_sensed.toml",
        &[("mount = ", "mount = [0.0, 0.0, 1.7e308]")],
        "mount308",
        &["field `sensor.mount`", "entry 3 must be in [-1, 1] m"],
    );
    // a state file: d_r = 1e155 made V and eta null; a joint at 9.2e18 rad
    let state = std::fs::read_to_string(root().join("states/paper_straddle.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&state).unwrap();
    for (key, value, expected) in [
        (
            "d_r",
            serde_json::json!(1e155),
            "must be in (0, 10] m, found 1e155",
        ),
        (
            "psi",
            serde_json::Value::from(vec![9.2e18; 17]),
            "entry 1 must be in",
        ),
    ] {
        let mut broken = v.clone();
        broken[key] = value;
        let path = scratch(&format!("state-{key}")).join("state.json");
        std::fs::write(&path, serde_json::to_string_pretty(&broken).unwrap()).unwrap();
        let out = snakecross(&["eval", "robots/paper.toml", path.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{key}: {stderr}");
        assert!(stderr.contains(&format!("field `{key}`")), "{stderr}");
        assert!(
            stderr.contains(expected),
            "{key}: expected {expected:?} in {stderr}"
        );
        assert!(!String::from_utf8_lossy(&out.stdout).contains("null"));
    }
}

#[test]
fn issue_41_9_a_family_refusal_names_the_family_file_and_its_key() {
    // a listed terrain that makes a scenario the scenario file refuses
    let family = mutated(
        "families/ci.toml",
        &[("height = 0.0498", "height = 2000.0")],
        "family-key",
    );
    refused(
        &["sweep", "{}", "--out", "/nonexistent/never-written"],
        &family,
        &["field `terrain[1]`", "run 1", "`terrain.p_front`"],
    );
}

#[test]
fn issue_41_9_text_that_is_not_utf8_is_refused_at_its_line() {
    let path = scratch("utf8").join("bad.toml");
    let mut bytes = std::fs::read(root().join("scenarios/condition1.toml")).unwrap();
    let at = bytes.iter().position(|&b| b == b'\n').unwrap() + 1;
    bytes.insert(at, 0xff);
    std::fs::write(&path, bytes).unwrap();
    refused(
        &["describe", "{}"],
        &path,
        &["not UTF-8", "line 2, column 1"],
    );
}

/// Issue 40.5: a robot file outside `robots/` is told the command the
/// generator accepts (it takes robot files in `robots/` only).
#[test]
fn issue_40_5_a_robot_outside_robots_is_told_a_command_the_generator_takes() {
    let dir = scratch("outside");
    let robot = dir.join("other.toml");
    let text = std::fs::read_to_string(root().join("robots/paper.toml"))
        .unwrap()
        .replace("name = \"paper\"", "name = \"other\"");
    std::fs::write(&robot, text).unwrap();
    let out = snakecross(&[
        "eval",
        robot.to_str().unwrap(),
        "states/paper_straddle.json",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let expected = format!(
        "cp {} robots/ && cargo run --release -p codegen -- robots/other.toml",
        robot.display()
    );
    assert!(
        stderr.contains(&expected),
        "expected {expected:?} in {stderr}"
    );
}
