//! The quantities of a bundle, listed once: each one's field, the symbol
//! the `eval` command prints, its layout and its shape in a configuration.
//! The fixed-size storage ([`Bundle`], [`HeadBundle`]) and the model's own
//! output ([`BundleOf`], [`HeadBundleOf`]) both give their entries in this
//! order, so that the generator's stores, [`Bundle::fill_from`], `eval`, the
//! benchmark and the tests all walk the same list.

use crate::bundle::{BundleOf, HeadBundleOf, StaticsOf};
use crate::config::Dims;
use crate::interface::{Bundle, HeadBundle, Statics};
use nalgebra::{DMatrix, SMatrix};

/// How a quantity is stored and printed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// A column of values (`out.r[i]`), printed as a list.
    Vector,
    /// A row of values stored as a vector (`out.eta[j]`), printed as a 1 × n matrix.
    Row,
    /// A matrix (`out.h1[(i, j)]`), printed as a list of rows.
    Matrix,
    /// One value (`out.d_e`).
    Scalar,
}

/// One quantity of a bundle; `A` is what its shape depends on (the
/// configuration's [`Dims`], or `n_h` for the head adaptive motion).
#[derive(Clone, Copy, Debug)]
pub struct Quantity<A> {
    /// Field name in both representations.
    pub field: &'static str,
    /// docs/model.md's symbol, as `eval` prints it.
    pub symbol: &'static str,
    pub layout: Layout,
    /// `(rows, columns)` it has in a configuration: 0 when it does not exist there.
    pub shape: fn(A) -> (usize, usize),
}

/// The entries of a quantity in any representation, by row and column of
/// its shape (a vector's index is `i + j`, one of them being 0).
pub trait Entries<S> {
    fn entry(&self, i: usize, j: usize) -> S;
}

/// Writing the entries of a fixed-size quantity.
pub trait EntriesMut {
    fn set_entry(&mut self, i: usize, j: usize, value: f64);
}

impl<S: crate::Real> Entries<S> for S {
    fn entry(&self, _: usize, _: usize) -> S {
        *self
    }
}

impl<S: Copy> Entries<S> for Vec<S> {
    fn entry(&self, i: usize, j: usize) -> S {
        self[i + j]
    }
}

impl<S: Copy> Entries<S> for [S; 3] {
    fn entry(&self, i: usize, j: usize) -> S {
        self[i + j]
    }
}

impl<S: nalgebra::Scalar + Copy> Entries<S> for DMatrix<S> {
    fn entry(&self, i: usize, j: usize) -> S {
        self[(i, j)]
    }
}

impl<const R: usize, const C: usize> Entries<f64> for SMatrix<f64, R, C> {
    fn entry(&self, i: usize, j: usize) -> f64 {
        if C == 1 {
            self[(i + j, 0)]
        } else {
            self[(i, j)]
        }
    }
}

impl<const R: usize, const C: usize> EntriesMut for SMatrix<f64, R, C> {
    fn set_entry(&mut self, i: usize, j: usize, value: f64) {
        if C == 1 {
            self[(i + j, 0)] = value
        } else {
            self[(i, j)] = value
        }
    }
}

impl EntriesMut for f64 {
    fn set_entry(&mut self, _: usize, _: usize, value: f64) {
        *self = value
    }
}

/// Rows of `H = [J; D]`: `r_len + 1` where a wheel is on the rear plane.
fn task_rows(d: Dims) -> usize {
    if d.r_len > 0 { d.r_len + 1 } else { 0 }
}

/// Rows of `w_r` and `J_e`: 3 where a wheel is on the rear plane.
fn rear_rows(d: Dims) -> usize {
    if d.r_len > 0 { 3 } else { 0 }
}

/// Declares the list and both representations' entry accessors from one
/// table: `field symbol layout shape;`.
macro_rules! quantities {
    (
        $list:ident, $count:ident, $arg:ty, $Fixed:ident [$($fg:tt)*] [$($fa:tt)*], $Model:ident;
        $($field:ident $symbol:literal $layout:ident $shape:expr;)*
    ) => {
        pub const $list: [Quantity<$arg>; $count] = [$(Quantity {
            field: stringify!($field),
            symbol: $symbol,
            layout: Layout::$layout,
            shape: $shape,
        }),*];

        impl<$($fg)*> $Fixed<$($fa)*> {
            /// Every quantity's storage, in the order of the list.
            pub fn entries(&self) -> [&dyn Entries<f64>; $count] {
                [$(&self.$field),*]
            }

            /// Every quantity's storage, writable, in the order of the list.
            pub fn entries_mut(&mut self) -> [&mut dyn EntriesMut; $count] {
                [$(&mut self.$field),*]
            }
        }

        impl<S: crate::Real + nalgebra::Scalar> $Model<S> {
            /// Every quantity, in the order of the list.
            pub fn entries(&self) -> [&dyn Entries<S>; $count] {
                [$(&self.$field),*]
            }
        }
    };
}

/// Number of quantities in a [`Bundle`].
pub const BUNDLE_COUNT: usize = 24;
/// Number of quantities in a [`HeadBundle`].
pub const HEAD_COUNT: usize = 7;
/// Number of quantities in a [`Statics`].
pub const STATICS_COUNT: usize = 5;

quantities! {
    BUNDLE, BUNDLE_COUNT, Dims,
    Bundle [const N: usize, const MC: usize] [N, MC], BundleOf;
    r "r" Vector |d| (d.r_len, 1);
    h1 "H1" Matrix |d| (task_rows(d), 3);
    h2 "H2" Matrix |d| (task_rows(d), d.m_c);
    w_f "w_f" Vector |_| (3, 1);
    g1 "G1" Matrix |_| (3, 3);
    g2 "G2" Matrix |d| (3, d.n_f);
    w_r "w_r" Vector |d| (rear_rows(d), 1);
    je1 "Je1" Matrix |d| (rear_rows(d), 3);
    je2 "Je2" Matrix |d| (rear_rows(d), d.n_f);
    je3 "Je3" Matrix |d| (rear_rows(d), d.m_c);
    a1 "A1" Matrix |d| (d.n_f, 3);
    b1 "B1" Matrix |d| (d.n_f, d.n_f);
    a2 "A2" Matrix |d| (d.n_r, 3);
    b2 "B2" Matrix |d| (d.n_r, d.n_r);
    eta "eta" Row |d| (1, d.m_c);
    d "d" Vector |d| (d.n_c, 1);
    jd1 "Jd1" Matrix |d| (d.n_c, 3);
    jd2 "Jd2" Matrix |d| (d.n_c, d.m_c);
    c_p "c_p" Matrix |d| (d.n_c, 3);
    c_m "c_m" Matrix |d| (d.n_c.saturating_sub(1), 3);
    jm1 "Jm1" Matrix |d| (d.n_c.saturating_sub(1), 3);
    jm2 "Jm2" Matrix |d| (d.n_c.saturating_sub(1), d.m_c);
    d_e "d_e" Scalar |d| (usize::from(d.m_c > 0), 1);
    v "V" Scalar |d| (usize::from(d.m_c > 0), 1);
}

quantities! {
    HEAD, HEAD_COUNT, usize,
    HeadBundle [const N: usize, const NJ: usize] [N, NJ], HeadBundleOf;
    r_h "r_h" Vector |_| (3, 1);
    j_h "J_h" Matrix |n_h| (3, 2 * n_h);
    d "d_h" Vector |n_h| (n_h, 1);
    v "V_h" Scalar |_| (1, 1);
    eta "eta_h" Row |n_h| (1, 2 * n_h);
    z "z_head" Scalar |_| (1, 1);
    j_z "J_z" Row |n_h| (1, 2 * n_h);
}

quantities! {
    STATICS, STATICS_COUNT, usize,
    Statics [const N: usize, const NJ: usize] [N, NJ], StaticsOf;
    com "com" Vector |_| (3, 1);
    com_w_h "dcom_dw_h" Matrix |_| (3, 3);
    com_psi "dcom_dpsi" Matrix |n| (3, 2 * n - 1);
    wheels "wheel_centres" Matrix |n| (3, n);
    axles "axles" Matrix |n| (3, n);
}

/// One entry of a quantity: its field, row, column and value.
pub type Value = (&'static str, usize, usize, f64);

fn values_of<A: Copy>(list: &[Quantity<A>], entries: &[&dyn Entries<f64>], arg: A) -> Vec<Value> {
    let mut out = Vec::new();
    for (q, values) in list.iter().zip(entries) {
        let (rows, cols) = (q.shape)(arg);
        for i in 0..rows {
            for j in 0..cols {
                out.push((q.field, i, j, values.entry(i, j)));
            }
        }
    }
    out
}

impl<const N: usize, const MC: usize> Bundle<N, MC> {
    /// Every entry of every quantity within its shape in the bundle's
    /// configuration, in the order of [`BUNDLE`].
    pub fn values(&self) -> Vec<Value> {
        values_of(&BUNDLE, &self.entries(), self.dims)
    }
}

impl<const N: usize, const NJ: usize> Statics<N, NJ> {
    /// Every entry of every quantity, in the order of [`STATICS`].
    pub fn values(&self) -> Vec<Value> {
        values_of(&STATICS, &self.entries(), N)
    }
}

impl<const N: usize, const NJ: usize> HeadBundle<N, NJ> {
    /// Every entry of every quantity for `n_h`, in the order of [`HEAD`].
    pub fn values(&self, n_h: usize) -> Vec<Value> {
        values_of(&HEAD, &self.entries(), n_h)
    }
}
