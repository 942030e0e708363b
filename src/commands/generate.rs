//! `generate ROBOT.toml...`: regenerate the kinematics of robot files.

use anyhow::{Context, Result};
use kinematics::Geometry;
use std::path::Path;
use std::time::Instant;

/// Generate `files` into `root/generated/src`, then rebuild the index of every
/// generated robot. Prints, per robot, the time taken and per-function sizes.
pub fn run(root: &Path, files: &[String], verbose: bool) -> Result<()> {
    for file in files {
        let geometry = Geometry::from_file(root.join(file))?;
        let start = Instant::now();
        let module = codegen::generate_robot(&geometry, file)?;
        let elapsed = start.elapsed();
        let path = codegen::module_path(root, &module.name);
        std::fs::write(&path, &module.code)
            .with_context(|| format!("writing {}", path.display()))?;
        let total = module.total_counts();
        println!(
            "{file}: {} functions, {} lines, generated in {:.2} s -> {}",
            module.functions.len(),
            module.code.lines().count(),
            elapsed.as_secs_f64(),
            path.display()
        );
        println!(
            "  operations: {} traced, {} after simplification, {} live",
            total.traced, total.simplified, total.live
        );
        if verbose {
            println!(
                "  {:<22} {:>8} {:>10} {:>8} {:>6} {:>6}",
                "function", "traced", "simplified", "live", "lets", "lines"
            );
            for f in &module.functions {
                println!(
                    "  {:<22} {:>8} {:>10} {:>8} {:>6} {:>6}",
                    f.name,
                    f.counts.traced,
                    f.counts.simplified,
                    f.counts.live,
                    f.counts.lets,
                    f.lines
                );
            }
        }
    }
    let modules = codegen::existing_modules(root)?;
    let index = codegen::generate_index(&codegen::index_entries(&modules));
    std::fs::write(root.join(codegen::GENERATED_DIR).join("lib.rs"), index)?;
    println!(
        "index: {} robot(s) in {}/lib.rs",
        modules.len(),
        codegen::GENERATED_DIR
    );
    Ok(())
}
