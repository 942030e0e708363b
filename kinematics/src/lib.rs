//! Kinematics of a wheeled snake robot straddling two non-parallel planes
//! (the method of `shared/paper.md`, conventions of `shared/MODEL.md`).
//!
//! The model is written once, generic over [`Real`] (any num-dual scalar that
//! is `Copy`): [`model`] holds the parts of the robot, [`bundle`] puts the
//! paper's quantities together, [`differentiate`] says how derivatives are
//! taken. [`interface`] is the fixed-size trait that generated code implements.

pub mod body;
pub mod bundle;
pub mod config;
pub mod differentiate;
pub mod frames;
pub mod geometry;
pub mod interface;
pub mod model;
pub mod runtime;

pub use bundle::{BundleOf, HeadBundleOf, StateOf};
pub use config::{Config, Dims, all_configs};
pub use differentiate::{Differentiator, FiniteDifference, ForwardAd};
pub use geometry::{Geometry, GeometryError};
pub use interface::{Bundle, HeadBundle, Redundancy, RobotKinematics, State, UnsupportedConfig};
pub use runtime::ModelRobot;

/// The scalar bound of the model: plain `f64`, num-dual's duals, or duals over
/// the code generator's tracing scalar.
pub trait Real: num_dual::DualNum<Primitive = f64> + Copy {}
impl<T: num_dual::DualNum<Primitive = f64> + Copy> Real for T {}
