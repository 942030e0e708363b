//! A run stopped with Ctrl-C leaves a valid, truncated log with a clear final
//! line; a run killed outright leaves only the `.partial` file, never a
//! `log.csv` that looks complete.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

fn long_scenario(tag: &str) -> (PathBuf, PathBuf) {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::temp_dir().join(format!("snakecross-int-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(root.join("scenarios/condition1.toml"))
        .unwrap()
        // the longest run the log bound allows at dt = 0.2 s (100,000 cycles)
        .replace("duration = 320.0", "duration = 19000.0");
    let file = dir.join("long.toml");
    std::fs::write(&file, text).unwrap();
    (file, dir.join("out"))
}

fn start(file: &Path, out: &Path) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_snakecross"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "run",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

fn wait_for_log(out: &Path) {
    for _ in 0..200 {
        if out.join("log.csv.partial").exists() {
            std::thread::sleep(Duration::from_millis(200));
            return;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    panic!("the run never started its log");
}

#[test]
fn ctrl_c_leaves_a_valid_truncated_log() {
    let (file, out) = long_scenario("int");
    let mut child = start(&file, &out);
    wait_for_log(&out);
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let exit = child.wait().unwrap();
    // issue 40.14: an interrupted run is no pass: it exits 130 (as a shell
    // reports an interrupted command), its outputs written
    assert_eq!(
        exit.code(),
        Some(130),
        "the interrupted run should end with 130: {exit:?}"
    );
    let text = std::fs::read_to_string(out.join("log.csv")).unwrap();
    assert_eq!(text.lines().last(), Some("# end: interrupted"));
    assert!(text.lines().count() > 10);
    assert!(!out.join("log.csv.partial").exists());
    assert!(out.join("summary.txt").exists() && out.join("motion.svg").exists());
    std::fs::remove_dir_all(file.parent().unwrap()).ok();
}

#[test]
fn a_killed_run_leaves_no_complete_looking_log() {
    let (file, out) = long_scenario("kill");
    let mut child = start(&file, &out);
    wait_for_log(&out);
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!out.join("log.csv").exists());
    assert!(out.join("log.csv.partial").exists());
    std::fs::remove_dir_all(file.parent().unwrap()).ok();
}
