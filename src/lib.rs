//! The project's command-line tools, as a library so tests can call them:
//! `eval` (generated kinematics as JSON) and the simulation.

pub mod eval;
pub mod sim;
