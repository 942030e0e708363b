//! The rules this project adds to the paper's law, one file a rule
//! (docs/deviations.md has a section each: what, why, its switch, its
//! regression test).
//!
//! A rule offers a row to a phase's task (a gradient over the task's
//! unknowns and the rate it asks, after the paper's rows, through
//! `solve::with_rules`), moves a row's right-hand side, adds to a lifting
//! term, or limits a rate; it never reads a phase's state, only what the
//! phase hands it. Each has a switch in [`crate::params::Rules`] and a flag
//! in [`crate::RulesActed`] that says it acted in a cycle. Rules build on
//! the model, the workspace and the solves; nothing below imports them.
//!
//! Which tunings are parameters and which constants: a value a user may
//! want to trade (the governor's margins, its look ahead, its shift) is a
//! field of [`crate::Params`]; a value that only states where a rule draws
//! its line, measured once and the same for every robot (the floors'
//! horizon and height, the joint guard's share of `psi_lim`), is a
//! constant beside the rule, documented there.

pub(crate) mod corner_floor;
pub mod departure_watchdog;
pub(crate) mod floor;
pub(crate) mod front_tilt;
pub(crate) mod head_floor;
pub(crate) mod joint_guard;
pub(crate) mod landing_row;
pub mod limit_watchdog;
pub(crate) mod no_lift_while_hanging;
pub(crate) mod overhang_floor;
pub mod resume;
pub(crate) mod rolled_edge;
pub mod support_governor;
