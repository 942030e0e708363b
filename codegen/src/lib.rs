//! The kinematics generator.
//!
//! The generic model of crate `kinematics` runs on num-dual duals whose
//! scalar is [`Sym`], a tracing scalar; every operation, including those that
//! compute derivatives, is recorded into a [`graph::Graph`] and simplified as
//! it is added. [`emit`] prints the live part of the graph as straight-line
//! Rust, and [`robot`] assembles one module per robot file, with a function
//! per configuration and the `RobotKinematics` impl.

pub mod emit;
pub mod graph;
pub mod robot;
pub mod sym;

pub use emit::OpCounts;
pub use robot::{FunctionReport, GenerateError, IndexEntry, RobotModule, generate_index, generate_robot};
pub use sym::{Sym, Trace};

use std::path::{Path, PathBuf};

/// Where generated modules live, relative to the workspace root.
pub const GENERATED_DIR: &str = "generated/src";

/// Path of robot `name`'s generated module under `root`.
pub fn module_path(root: &Path, name: &str) -> PathBuf {
    root.join(GENERATED_DIR).join(format!("{name}.rs"))
}

/// The robot file a generated module names in its header.
pub fn source_of_module(code: &str) -> Option<String> {
    let first = code.lines().next()?;
    let start = first.find("from `")? + 6;
    let len = first[start..].find('`')?;
    Some(first[start..start + len].to_string())
}

/// Every generated module under `root` as (name, source robot file), sorted by name.
pub fn existing_modules(root: &Path) -> std::io::Result<Vec<(String, String)>> {
    let mut found = Vec::new();
    for entry in std::fs::read_dir(root.join(GENERATED_DIR))? {
        let path = entry?.path();
        let Some(stem) = path.file_stem().and_then(|s| s.to_str()) else {
            continue;
        };
        if path.extension().is_some_and(|e| e == "rs") && stem != "lib" {
            let code = std::fs::read_to_string(&path)?;
            if let Some(src) = source_of_module(&code) {
                found.push((stem.to_string(), src));
            }
        }
    }
    found.sort();
    Ok(found)
}

/// Index entries for the given (name, source) pairs.
pub fn index_entries(modules: &[(String, String)]) -> Vec<IndexEntry> {
    modules
        .iter()
        .map(|(name, source)| IndexEntry {
            name: name.clone(),
            type_name: robot::type_name(name),
            source: source.clone(),
        })
        .collect()
}
