//! Kinematics of a wheeled snake robot straddling two non-parallel planes
//! (the method of the paper *Motion control of a snake robot moving between two
//! non-parallel planes*; conventions in the repository's `docs/model.md`).
//!
//! The model is written once, generic over [`Real`] (any num-dual scalar that
//! is `Copy`): [`model`] holds the parts of the robot, [`bundle`] puts the
//! paper's quantities together, [`differentiate`] says how derivatives are
//! taken. [`interface`] is the fixed-size trait that generated code implements.

// No function over 100 lines of code (CI lints with -D warnings).
#![warn(clippy::too_many_lines)]
pub mod body;
pub mod bundle;
pub mod config;
pub mod differentiate;
pub mod file;
pub mod frames;
pub mod geometry;
pub mod interface;
pub mod model;
pub mod quantities;
pub mod range;
pub mod runtime;
pub mod statics;

pub use bundle::{BundleOf, HeadBundleOf, StateOf, StaticsOf};
pub use config::{Config, Dims, all_configs};
pub use differentiate::{Differentiator, FiniteDifference, ForwardAd};
pub use file::FileError;
pub use geometry::Geometry;
pub use interface::{
    Bundle, HeadBundle, Redundancy, RobotKinematics, State, Statics, UnsupportedConfig,
};
pub use runtime::ModelRobot;

/// The scalar bound of the model: plain `f64`, num-dual's vector duals, or
/// duals over the code generator's tracing scalar.
pub trait Real: num_dual::DualNum<Primitive = f64> + Copy {
    /// `atan2(y, x)`, the attitude of a vector in a plane. Its derivative is
    /// `(x dy - y dx) / (x^2 + y^2)`, finite wherever the vector is not zero
    /// (num-dual's own `atan2` goes through `atan(y / x)`, which is not finite
    /// at `x = 0`: a link pointing exactly along the plane's y axis).
    fn angle(y: Self, x: Self) -> Self;
}

impl Real for f64 {
    fn angle(y: f64, x: f64) -> f64 {
        y.atan2(x)
    }
}

impl<T: Real, const K: usize> Real for num_dual::DualSVec<T, K> {
    fn angle(y: Self, x: Self) -> Self {
        let re = T::angle(y.re, x.re);
        let r2 = x.re * x.re + y.re * y.re;
        let eps = (y.eps * x.re - x.eps * y.re) / r2;
        num_dual::DualSVec::new(re, eps)
    }
}
