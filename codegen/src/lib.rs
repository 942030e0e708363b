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
pub use robot::{
    FunctionReport, GenerateError, IndexEntry, RobotModule, generate_index, generate_robot,
};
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

/// A file the generator would write, with its content.
pub struct Output {
    pub path: PathBuf,
    pub code: String,
}

/// Errors of whole-tree generation: a robot file, or the generator, refused.
#[derive(Debug, thiserror::Error)]
pub enum TreeError {
    #[error(transparent)]
    Geometry(#[from] kinematics::GeometryError),
    #[error(transparent)]
    Generate(#[from] GenerateError),
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

/// Generate the modules of robot files `sources` (paths relative to `root`).
pub fn generate_files(root: &Path, sources: &[String]) -> Result<Vec<RobotModule>, TreeError> {
    sources
        .iter()
        .map(|src| {
            let g = kinematics::Geometry::from_file(root.join(src))?;
            Ok(generate_robot(&g, src)?)
        })
        .collect()
}

/// Everything under `root/generated/src` as the generator would write it now:
/// every module regenerated from the robot file its header names, and the index.
pub fn expected_tree(root: &Path) -> Result<Vec<Output>, TreeError> {
    let modules = existing_modules(root)?;
    let sources: Vec<String> = modules.iter().map(|(_, s)| s.clone()).collect();
    let mut out: Vec<Output> = generate_files(root, &sources)?
        .into_iter()
        .map(|m| Output {
            path: module_path(root, &m.name),
            code: m.code,
        })
        .collect();
    out.push(Output {
        path: root.join(GENERATED_DIR).join("lib.rs"),
        code: generate_index(&index_entries(&modules)),
    });
    Ok(out)
}

/// Generated files under `root` that differ from what the generator writes now.
pub fn stale_files(root: &Path) -> Result<Vec<PathBuf>, TreeError> {
    Ok(expected_tree(root)?
        .into_iter()
        .filter(|o| std::fs::read_to_string(&o.path).ok().as_deref() != Some(o.code.as_str()))
        .map(|o| o.path)
        .collect())
}
