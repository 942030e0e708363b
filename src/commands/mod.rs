pub mod bench;
pub mod export;
pub mod faults;
pub mod report;
pub mod results;
pub mod run;
pub mod serve;
pub mod sweep;
pub mod sweep_mujoco;

/// A command stopped by Ctrl-C after writing what it had: the program
/// exits 130, as a shell reports an interrupted command.
#[derive(Debug, thiserror::Error)]
#[error("interrupted: the outputs hold the cycles run, judged as far as they go")]
pub struct Interrupted;
