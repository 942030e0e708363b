//! The README's fault table is what `snakecross faults` prints, so it can
//! never silently drift from the code that produces it (as the generated
//! kinematics cannot drift from their generator).

use std::path::PathBuf;
use std::process::Command;

#[test]
fn the_readme_fault_table_is_what_the_faults_command_prints() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let out = Command::new(env!("CARGO_BIN_EXE_snakecross"))
        .arg("faults")
        .current_dir(&root)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let printed = String::from_utf8(out.stdout).unwrap();
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let start = readme
        .find("| fault | size | condition |")
        .expect("the README has the fault table");
    let end = readme[start..]
        .find("Noise rows:")
        .and_then(|k| readme[start + k..].find('\n').map(|e| start + k + e))
        .expect("the fault table ends with its noise-rows line");
    assert!(
        readme[start..end].trim() == printed.trim(),
        "README.md's fault table is stale: paste the output of \
         `cargo run --release -- faults` over it"
    );
}
