//! `generate [ROBOT.toml...]`: regenerate the kinematics of the robot files in `robots/`.

use anyhow::{Result, bail};
use codegen::Mode;
use std::path::Path;
use std::time::Instant;

/// Bring `root/generated/src` up to date with every robot file in
/// `root/robots` (the files named, if any, must be among them). Prints,
/// per robot, the time taken and, with `verbose`, per-function sizes.
pub fn run(root: &Path, files: &[String], verbose: bool) -> Result<()> {
    let robots = codegen::robot_files(root)?;
    for file in files {
        let named = Path::new(file);
        snakecross::setup::robot_file(&root.join(named))?;
        let inside = named.parent() == Some(Path::new(codegen::ROBOTS_DIR))
            && robots.iter().any(|r| Path::new(r) == named);
        if !inside {
            bail!(
                "{file}: robot files live in {}/ (every robot file there is generated); move it there",
                codegen::ROBOTS_DIR
            );
        }
    }
    let start = Instant::now();
    let update = codegen::update_tree(root, Mode::Write)?;
    let elapsed = start.elapsed().as_secs_f64();
    for module in &update.modules {
        let total = module.total_counts();
        println!(
            "{}: {} functions, {} lines; operations: {} traced, {} after simplification, {} live",
            module.name,
            module.functions.len(),
            module.code.lines().count(),
            total.traced,
            total.simplified,
            total.live
        );
        if verbose {
            print_functions(module);
        }
    }
    println!(
        "{} robot(s) generated in {elapsed:.2} s; {} file(s) changed in {}",
        robots.len(),
        update.changed.len(),
        codegen::GENERATED_DIR
    );
    for path in &update.changed {
        println!("  {}", path.display());
    }
    Ok(())
}

fn print_functions(module: &codegen::RobotModule) {
    println!(
        "  {:<22} {:>8} {:>10} {:>8} {:>6} {:>6}",
        "function", "traced", "simplified", "live", "lets", "lines"
    );
    for f in &module.functions {
        println!(
            "  {:<22} {:>8} {:>10} {:>8} {:>6} {:>6}",
            f.name, f.counts.traced, f.counts.simplified, f.counts.live, f.counts.lets, f.lines
        );
    }
}
