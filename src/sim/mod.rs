//! The kinematic simulation of the paper's experiments.

pub mod axes;
pub mod clearance;
pub mod faults;
pub mod log;
pub mod mcap;
pub mod metrics;
pub mod physical;
pub mod plant;
pub mod plot;
pub mod plot_judged;
pub mod pose;
pub mod range_sensor;
pub mod record;
pub mod replay;
pub mod result;
pub mod run;
pub mod scenario;
pub mod sensing;
pub mod sweep;
pub mod verdict;
