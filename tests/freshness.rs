//! The checked-in generated code is exactly what the generator writes now
//! (rust-analyzer's habit): editing a generated file, or changing the
//! generator or a robot file without regenerating, fails here.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn checked_in_generated_code_is_what_the_generator_writes() {
    let stale = codegen::stale_files(&root()).unwrap();
    assert!(
        stale.is_empty(),
        "generated code is out of date: {stale:?}\nregenerate with: cargo run --release -- generate robots/*.toml"
    );
}

/// A scratch copy of `robots/` and `generated/src/`.
struct Scratch(PathBuf);

impl Scratch {
    fn new(tag: &str) -> Scratch {
        let dir =
            std::env::temp_dir().join(format!("snakecross-fresh-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        for sub in ["robots", codegen::GENERATED_DIR] {
            std::fs::create_dir_all(dir.join(sub)).unwrap();
            for e in std::fs::read_dir(root().join(sub)).unwrap() {
                let p = e.unwrap().path();
                std::fs::copy(&p, dir.join(sub).join(p.file_name().unwrap())).unwrap();
            }
        }
        Scratch(dir)
    }
    fn path(&self) -> &Path {
        &self.0
    }
    fn edit(&self, file: &str, from: &str, to: &str) {
        let p = self.0.join(file);
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(text.contains(from), "{file} has no {from:?}");
        std::fs::write(&p, text.replacen(from, to, 1)).unwrap();
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[test]
fn a_hand_edit_of_generated_code_is_detected() {
    let s = Scratch::new("edit");
    assert!(codegen::stale_files(s.path()).unwrap().is_empty());
    s.edit("generated/src/paper.rs", "out.begin(", "out.begin( ");
    let stale = codegen::stale_files(s.path()).unwrap();
    assert_eq!(stale, vec![s.path().join("generated/src/paper.rs")]);
}

#[test]
fn a_changed_robot_file_without_regeneration_is_detected() {
    let s = Scratch::new("robot");
    s.edit("robots/n5_unequal.toml", "0.11,", "0.111,");
    let stale = codegen::stale_files(s.path()).unwrap();
    assert_eq!(stale, vec![s.path().join("generated/src/n5_unequal.rs")]);
}

#[test]
fn a_removed_module_makes_the_index_stale() {
    let s = Scratch::new("index");
    std::fs::remove_file(s.path().join("generated/src/n5_unequal.rs")).unwrap();
    let stale = codegen::stale_files(s.path()).unwrap();
    assert_eq!(stale, vec![s.path().join("generated/src/lib.rs")]);
}
