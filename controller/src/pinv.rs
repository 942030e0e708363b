//! A pseudo-inverse that stays bounded near singularity.
//!
//! Damped least squares with damping that switches on only near singularity
//! (Nakamura & Hanafusa; Chiaverini): `H^+ = H^T (H H^T + lambda^2 I)^-1` with
//! `lambda^2 = lambda_max^2 (1 - (sigma_min / eps)^2)` when `sigma_min < eps`,
//! else 0. Away from singularity it is the exact Moore-Penrose inverse the
//! paper's (31) calls for (so (34)-(35) hold); near it, `|H^+| <= 1 / (2 lambda)`
//! bounds the joint rates. It works on the Gram matrix `H H^T` (at most 5 × 5
//! here, whatever the number of joints), whose eigenvalues are the squared
//! singular values; everything is fixed-size and allocation-free.

use nalgebra::{SMatrix, SVector, SymmetricEigen};

/// Rows of a task matrix: at most `r` (3), `c_psi_1` and `D`.
pub const R: usize = 5;

/// The factorisation of one task matrix `H` (R × C, `rows` active rows).
pub struct DampedPinv<const C: usize> {
    h: SMatrix<f64, R, C>,
    /// `(H H^T + lambda^2 I)^-1`, on the active rows.
    inner: SMatrix<f64, R, R>,
    /// Smallest and largest singular value over the active rows.
    pub sigma_min: f64,
    pub sigma_max: f64,
    /// Damping `lambda^2` applied (0 away from singularity).
    pub damping: f64,
}

/// The eigen-decomposition did not converge (non-finite input).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NotFinite;

impl<const C: usize> DampedPinv<C> {
    /// Factor `h`, of which only the first `rows` rows are used (the rest must be zero).
    pub fn new(
        h: SMatrix<f64, R, C>,
        rows: usize,
        threshold: f64,
        max_damping: f64,
    ) -> Result<Self, NotFinite> {
        let gram = h * h.transpose();
        if !gram.iter().all(|x| x.is_finite()) {
            return Err(NotFinite);
        }
        let eig = SymmetricEigen::try_new(gram, 1e-14, 200).ok_or(NotFinite)?;
        // The zero rows give exactly zero eigenvalues; the active ones are the `rows` largest.
        let mut ev: SVector<f64, R> = eig.eigenvalues.map(|x| x.max(0.0));
        let mut sorted: [f64; R] = ev.into();
        sorted.sort_unstable_by(|a, b| b.total_cmp(a));
        // with no task rows nothing is singular: report the largest finite value
        let (sigma_max, sigma_min) = if rows == 0 {
            (0.0, f64::MAX)
        } else {
            (sorted[0].sqrt(), sorted[rows - 1].sqrt())
        };
        let damping = if rows > 0 && sigma_min < threshold {
            max_damping * max_damping * (1.0 - (sigma_min / threshold).powi(2))
        } else {
            0.0
        };
        let tiny = 1e-300;
        for x in ev.iter_mut() {
            let d = *x + damping;
            *x = if d > tiny { 1.0 / d } else { 0.0 };
        }
        let q = eig.eigenvectors;
        let inner = q * SMatrix::from_diagonal(&ev) * q.transpose();
        Ok(DampedPinv {
            h,
            inner,
            sigma_min,
            sigma_max,
            damping,
        })
    }

    /// `H^+ y`.
    pub fn solve(&self, y: &SVector<f64, R>) -> SVector<f64, C> {
        self.h.transpose() * (self.inner * y)
    }

    /// `(I - H^+ H) l`: the part of `l` the task does not see.
    pub fn null_space(&self, l: &SVector<f64, C>) -> SVector<f64, C> {
        l - self.solve(&(self.h * l))
    }
}

/// Condition number from a Gram matrix `M^T M` (3 × 3): `sqrt(lambda_max / lambda_min)`,
/// infinite when `M` is rank-deficient.
pub fn condition_from_gram(g: &nalgebra::Matrix3<f64>) -> f64 {
    match SymmetricEigen::try_new(*g, 1e-14, 200) {
        Some(e) => {
            let max = e.eigenvalues.max().max(0.0);
            let min = e.eigenvalues.min().max(0.0);
            if min > 0.0 {
                (max / min).sqrt()
            } else {
                f64::INFINITY
            }
        }
        None => f64::INFINITY,
    }
}
