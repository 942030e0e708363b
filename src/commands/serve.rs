//! `serve SCENARIO`: the line protocol on standard input and output.

use anyhow::{Context, Result};
use snakecross::setup::Setup;
use std::path::Path;

pub fn run(root: &Path, scenario: &Path) -> Result<()> {
    let setup = Setup::from_file(scenario, root)?;
    eprintln!(
        "serving the controller of {} (robot {}): one JSON measurement per line on stdin, \
         one JSON reply per line on stdout; end of input ends it",
        setup.file, setup.geometry.name
    );
    let served = snakecross::protocol::serve_setup(
        &setup,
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
