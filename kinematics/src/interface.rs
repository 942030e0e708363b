//! The fixed-size interface between kinematics and the controller.
//!
//! Generated code (crate `generated`) implements [`RobotKinematics`] for one
//! robot; so does [`crate::runtime::ModelRobot`], which evaluates the same
//! model at run time with num-dual or finite differences. The controller is
//! generic over the trait, so several robots and evaluation methods can live
//! side by side.
//!
//! Sizes are const generics: `N` wheels, `NJ = 2N - 1` joints, `MC = 2 n_c_max - 1`
//! (the largest `m_c`). A configuration's quantities sit in the top-left block
//! of each matrix; every entry outside it is zero, which the linear algebra of
//! the controller relies on (a zero column of `H2` is a joint that does not
//! move, a zero row of `A1` a wheel that does not exist).

use crate::bundle::{BundleOf, HeadBundleOf, StateOf, StaticsOf};
use crate::config::{Config, Dims};
use crate::geometry::Geometry;
use crate::quantities::{BUNDLE, Entries, EntriesMut, HEAD, STATICS};
use nalgebra::{SMatrix, SVector};

/// Redundancy constants of (37)-(39).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Redundancy {
    pub d_d: f64,
    pub d_r: f64,
    pub g1: f64,
    pub g2: f64,
}

/// Run-time inputs of the kinematics: state and terrain. Only the geometry is
/// baked into generated code.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State<const NJ: usize> {
    /// Head `[x_h, y_h, theta_h]` in the front plane's x-y axes.
    pub w_h: [f64; 3],
    /// Joint angles `psi_1 .. psi_{2n-1}` (index 0 is joint 1).
    pub psi: [f64; NJ],
    pub p_front: [f64; 3],
    /// `[roll, pitch, yaw]` of the front plane (1).
    pub theta_front: [f64; 3],
    pub redundancy: Redundancy,
    /// Wheel `n_h` on the rear plane, for the head adaptive motion.
    pub w_r: [f64; 3],
}

impl<const NJ: usize> State<NJ> {
    /// The same state as the model's dynamically sized input.
    pub fn to_model(&self) -> StateOf<f64> {
        let r = self.redundancy;
        StateOf {
            w_h: self.w_h,
            psi: self.psi.to_vec(),
            p_front: self.p_front,
            theta_front: self.theta_front,
            redundancy: [r.d_d, r.d_r, r.g1, r.g2],
            w_r: self.w_r,
        }
    }
}

/// Every quantity of docs/model.md §4 for one straddle, free-tail or flat
/// configuration, in fixed-size storage. See [`BundleOf`] for each field's
/// meaning and equation.
#[derive(Clone, Debug, PartialEq)]
pub struct Bundle<const N: usize, const MC: usize> {
    config: Option<Config>,
    pub dims: Dims,
    pub r: SVector<f64, 3>,
    pub h1: SMatrix<f64, 4, 3>,
    pub h2: SMatrix<f64, 4, MC>,
    pub w_f: SVector<f64, 3>,
    pub g1: SMatrix<f64, 3, 3>,
    pub g2: SMatrix<f64, 3, N>,
    pub w_r: SVector<f64, 3>,
    pub je1: SMatrix<f64, 3, 3>,
    pub je2: SMatrix<f64, 3, N>,
    pub je3: SMatrix<f64, 3, MC>,
    pub a1: SMatrix<f64, N, 3>,
    pub b1: SMatrix<f64, N, N>,
    pub a2: SMatrix<f64, N, 3>,
    pub b2: SMatrix<f64, N, N>,
    pub eta: SVector<f64, MC>,
    pub d: SVector<f64, N>,
    pub jd1: SMatrix<f64, N, 3>,
    pub jd2: SMatrix<f64, N, MC>,
    pub c_p: SMatrix<f64, N, 3>,
    pub c_m: SMatrix<f64, N, 3>,
    pub jm1: SMatrix<f64, N, 3>,
    pub jm2: SMatrix<f64, N, MC>,
    pub d_e: f64,
    pub v: f64,
}

impl<const N: usize, const MC: usize> Default for Bundle<N, MC> {
    fn default() -> Self {
        Self::zeros()
    }
}

impl<const N: usize, const MC: usize> Bundle<N, MC> {
    pub fn zeros() -> Self {
        Bundle {
            config: None,
            dims: Config::Flat.dims(N),
            r: SVector::zeros(),
            h1: SMatrix::zeros(),
            h2: SMatrix::zeros(),
            w_f: SVector::zeros(),
            g1: SMatrix::zeros(),
            g2: SMatrix::zeros(),
            w_r: SVector::zeros(),
            je1: SMatrix::zeros(),
            je2: SMatrix::zeros(),
            je3: SMatrix::zeros(),
            a1: SMatrix::zeros(),
            b1: SMatrix::zeros(),
            a2: SMatrix::zeros(),
            b2: SMatrix::zeros(),
            eta: SVector::zeros(),
            d: SVector::zeros(),
            jd1: SMatrix::zeros(),
            jd2: SMatrix::zeros(),
            c_p: SMatrix::zeros(),
            c_m: SMatrix::zeros(),
            jm1: SMatrix::zeros(),
            jm2: SMatrix::zeros(),
            d_e: 0.0,
            v: 0.0,
        }
    }

    /// The configuration whose quantities the bundle holds.
    pub fn config(&self) -> Option<Config> {
        self.config
    }

    /// Prepare to hold `config`: when it differs from the last one, clear every
    /// entry, so that entries this configuration never writes (its structural
    /// zeros and the padding) are zero. Called by generated code first.
    #[inline]
    pub fn begin(&mut self, config: Config) {
        if self.config != Some(config) {
            *self = Self::zeros();
            self.config = Some(config);
            self.dims = config.dims(N);
        }
    }

    /// `J = dr/dq_c` (9): the first `r_len` rows of `[H1 H2]`, as a 3 × (3 + MC) block.
    pub fn jacobian_row(&self, row: usize) -> impl Iterator<Item = f64> + '_ {
        (0..3)
            .map(move |c| self.h1[(row, c)])
            .chain((0..self.dims.m_c).map(move |c| self.h2[(row, c)]))
    }

    /// Copy a model bundle (run-time AD or finite differences) into fixed
    /// storage: each quantity of [`crate::quantities::BUNDLE`] within its shape.
    pub fn fill_from(&mut self, m: &BundleOf<f64>) {
        self.begin(m.config);
        let dims = self.dims;
        for ((q, dst), src) in BUNDLE.iter().zip(self.entries_mut()).zip(m.entries()) {
            copy_entries((q.shape)(dims), dst, src);
        }
    }
}

/// Copy the `(rows, columns)` entries of `src` into `dst`.
fn copy_entries(shape: (usize, usize), dst: &mut dyn EntriesMut, src: &dyn Entries<f64>) {
    for i in 0..shape.0 {
        for j in 0..shape.1 {
            dst.set_entry(i, j, src.entry(i, j));
        }
    }
}

/// The head adaptive motion's quantities in fixed-size storage (see [`HeadBundleOf`]).
#[derive(Clone, Debug, PartialEq)]
pub struct HeadBundle<const N: usize, const NJ: usize> {
    pub r_h: SVector<f64, 3>,
    /// `dr_h/dpsi`, columns `0..2 n_h` (joints `1..=2 n_h`); the rest are zero.
    pub j_h: SMatrix<f64, 3, NJ>,
    pub d: SVector<f64, N>,
    pub v: f64,
    pub eta: SVector<f64, NJ>,
    /// The head's height above the rear plane and `d z / d psi` (columns `0..2 n_h`).
    pub z: f64,
    pub j_z: SVector<f64, NJ>,
}

impl<const N: usize, const NJ: usize> Default for HeadBundle<N, NJ> {
    fn default() -> Self {
        HeadBundle {
            r_h: SVector::zeros(),
            j_h: SMatrix::zeros(),
            d: SVector::zeros(),
            v: 0.0,
            eta: SVector::zeros(),
            z: 0.0,
            j_z: SVector::zeros(),
        }
    }
}

impl<const N: usize, const NJ: usize> HeadBundle<N, NJ> {
    pub fn fill_from(&mut self, m: &HeadBundleOf<f64>) {
        *self = Self::default();
        for ((q, dst), src) in HEAD.iter().zip(self.entries_mut()).zip(m.entries()) {
            copy_entries((q.shape)(m.n_h), dst, src);
        }
    }
}

/// The statics in fixed-size storage (see [`StaticsOf`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Statics<const N: usize, const NJ: usize> {
    pub com: SVector<f64, 3>,
    pub com_w_h: SMatrix<f64, 3, 3>,
    pub com_psi: SMatrix<f64, 3, NJ>,
    pub wheels: SMatrix<f64, 3, N>,
    pub axles: SMatrix<f64, 3, N>,
}

impl<const N: usize, const NJ: usize> Default for Statics<N, NJ> {
    fn default() -> Self {
        Statics {
            com: SVector::zeros(),
            com_w_h: SMatrix::zeros(),
            com_psi: SMatrix::zeros(),
            wheels: SMatrix::zeros(),
            axles: SMatrix::zeros(),
        }
    }
}

impl<const N: usize, const NJ: usize> Statics<N, NJ> {
    pub fn fill_from(&mut self, m: &StaticsOf<f64>) {
        for ((q, dst), src) in STATICS.iter().zip(self.entries_mut()).zip(m.entries()) {
            copy_entries((q.shape)(N), dst, src);
        }
    }
}

/// A configuration this robot's kinematics were not generated for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "configuration {config} was not generated for this robot (n = {wheels}, n_c_max = {max_connection_wheels})"
)]
pub struct UnsupportedConfig {
    pub config: Config,
    pub wheels: usize,
    pub max_connection_wheels: usize,
}

/// Kinematics of one robot: every configuration's quantities in one call each.
///
/// Implementations must be allocation-free and branch-free on the state.
pub trait RobotKinematics<const N: usize, const NJ: usize, const MC: usize> {
    /// The geometry this implementation is for.
    fn geometry(&self) -> &Geometry;

    /// Fill `out` with every quantity of `config` at `state`.
    fn evaluate(
        &self,
        config: Config,
        state: &State<NJ>,
        out: &mut Bundle<N, MC>,
    ) -> Result<(), UnsupportedConfig>;

    /// Fill `out` with the head adaptive motion's quantities for the
    /// geometry's `n_h` (wheel `n_h` at `state.w_r`).
    fn evaluate_head(&self, state: &State<NJ>, out: &mut HeadBundle<N, NJ>);

    /// Fill `out` with the statics at `state`: the head at `state.w_h` on
    /// the plane `state.p_front`, `state.theta_front`, the joints at `state.psi`.
    fn evaluate_statics(&self, state: &State<NJ>, out: &mut Statics<N, NJ>);

    /// Fill `out` with the statics as the head adaptive motion holds the
    /// robot: wheel `n_h` (the geometry's) at `state.w_r` on the rear plane,
    /// the joints at `state.psi`; `out.com_w_h` is `d com / d w_r`.
    fn evaluate_statics_from_rear(&self, state: &State<NJ>, out: &mut Statics<N, NJ>);
}

/// Check that a geometry fits the const sizes `N`, `NJ`, `MC`.
pub fn sizes_match<const N: usize, const NJ: usize, const MC: usize>(g: &Geometry) -> bool {
    g.wheels == N && g.joints() == NJ && g.max_connection_joints() == MC
}

/// Something to do with a robot whose sizes are only known to the compiler:
/// the generated crate's `visit(name, visitor)` calls `visit` with the robot
/// of that name, so command-line tools can pick a generated robot at run time.
///
/// The robot is a generated type: plain data, so a visitor may keep a clone
/// of it (a binding boxes a controller that owns one).
pub trait RobotVisitor {
    type Output;
    fn visit<
        const N: usize,
        const NJ: usize,
        const MC: usize,
        R: RobotKinematics<N, NJ, MC> + Clone + Send + Sync + 'static,
    >(
        self,
        robot: &R,
    ) -> Self::Output;
}

/// A borrowed robot is a robot: a controller can run on kinematics it does not own.
impl<R: RobotKinematics<N, NJ, MC> + ?Sized, const N: usize, const NJ: usize, const MC: usize>
    RobotKinematics<N, NJ, MC> for &R
{
    fn geometry(&self) -> &Geometry {
        (**self).geometry()
    }
    fn evaluate(
        &self,
        config: Config,
        state: &State<NJ>,
        out: &mut Bundle<N, MC>,
    ) -> Result<(), UnsupportedConfig> {
        (**self).evaluate(config, state, out)
    }
    fn evaluate_head(&self, state: &State<NJ>, out: &mut HeadBundle<N, NJ>) {
        (**self).evaluate_head(state, out)
    }
    fn evaluate_statics(&self, state: &State<NJ>, out: &mut Statics<N, NJ>) {
        (**self).evaluate_statics(state, out)
    }
    fn evaluate_statics_from_rear(&self, state: &State<NJ>, out: &mut Statics<N, NJ>) {
        (**self).evaluate_statics_from_rear(state, out)
    }
}
