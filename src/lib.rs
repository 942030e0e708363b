//! The project's command-line tools, as a library so tests can call them.

pub mod eval;
