//! The project's command-line tools, as a library so tests can call them:
//! `eval` (generated kinematics as JSON), the simulation and the line protocol.

// No function over 100 lines of code (CI lints with -D warnings).
#![warn(clippy::too_many_lines)]
pub mod binding;
pub mod estimating;
pub mod eval;
pub mod export;
pub mod generated_robot;
pub mod protocol;
pub mod sensor;
pub mod setup;
pub mod sim;
