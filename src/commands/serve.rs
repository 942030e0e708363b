//! `serve SCENARIO`: the line protocol on standard input and output.

use anyhow::{Context, Result};
use snakecross::sim::scenario::Scenario;
use std::path::Path;

pub fn run(root: &Path, scenario: &Path) -> Result<()> {
    let sc = Scenario::from_file(scenario, root)?;
    eprintln!(
        "serving the controller of {} (robot {}): one JSON measurement per line on stdin, \
         one JSON reply per line on stdout; end of input ends it",
        sc.file, sc.geometry.name
    );
    let served = snakecross::protocol::serve_scenario(
        &sc,
        std::io::stdin().lock(),
        std::io::stdout().lock(),
    )
    .context("serving the line protocol")?;
    eprintln!(
        "served {} lines, {} answered with an error",
        served.lines, served.errors
    );
    Ok(())
}
