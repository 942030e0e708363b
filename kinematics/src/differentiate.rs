//! Ways to get a stage's values and Jacobian: forward-mode AD with num-dual's
//! duals over any scalar (f64 at run time, the tracer when generating), and
//! finite differences over `f64`.

use crate::Real;
use crate::model::StageFn;
use nalgebra::{Const, DMatrix, U1};
use num_dual::DualSVec;

/// Values and Jacobian `d values / d x` of a stage at `(x, p)`.
pub trait Differentiator<S: Real> {
    fn jacobian<F: StageFn>(&self, f: &F, x: &[S], p: &[S]) -> (Vec<S>, DMatrix<S>);
}

/// Forward-mode automatic differentiation with `DualSVec<S, K>`.
///
/// `K` is the smallest of a few fixed lane counts that holds the stage's
/// inputs (duals must be `Copy`, so the lane count is a compile-time constant);
/// unused lanes stay zero.
#[derive(Clone, Copy, Debug, Default)]
pub struct ForwardAd;

/// The lane counts [`ForwardAd`] chooses from.
pub const AD_LANES: [usize; 10] = [4, 8, 12, 16, 24, 32, 48, 64, 96, 132];

fn jacobian_lanes<S: Real, F: StageFn, const K: usize>(
    f: &F,
    x: &[S],
    p: &[S],
) -> (Vec<S>, DMatrix<S>) {
    let xd: Vec<DualSVec<S, K>> = x
        .iter()
        .enumerate()
        .map(|(i, &v)| DualSVec::<S, K>::from_re(v).derivative(i))
        .collect();
    let pd: Vec<DualSVec<S, K>> = p.iter().map(|&v| DualSVec::<S, K>::from_re(v)).collect();
    let y = f.eval(&xd, &pd);
    let values = y.iter().map(|d| d.re).collect();
    let mut jac = DMatrix::from_element(y.len(), x.len(), S::zero());
    for (r, d) in y.iter().enumerate() {
        let e = d.eps.unwrap_generic(Const::<K>, U1);
        for col in 0..x.len() {
            jac[(r, col)] = e[col];
        }
    }
    (values, jac)
}

impl<S: Real> Differentiator<S> for ForwardAd {
    fn jacobian<F: StageFn>(&self, f: &F, x: &[S], p: &[S]) -> (Vec<S>, DMatrix<S>) {
        match x.len() {
            0..=4 => jacobian_lanes::<S, F, 4>(f, x, p),
            5..=8 => jacobian_lanes::<S, F, 8>(f, x, p),
            9..=12 => jacobian_lanes::<S, F, 12>(f, x, p),
            13..=16 => jacobian_lanes::<S, F, 16>(f, x, p),
            17..=24 => jacobian_lanes::<S, F, 24>(f, x, p),
            25..=32 => jacobian_lanes::<S, F, 32>(f, x, p),
            33..=48 => jacobian_lanes::<S, F, 48>(f, x, p),
            49..=64 => jacobian_lanes::<S, F, 64>(f, x, p),
            65..=96 => jacobian_lanes::<S, F, 96>(f, x, p),
            97..=132 => jacobian_lanes::<S, F, 132>(f, x, p),
            n => panic!("ForwardAd: {n} inputs exceed the largest lane count 132"),
        }
    }
}

/// Finite differences over the `f64` model: forward (`f(x+h) - f(x)`) or
/// central (`f(x+h) - f(x-h)`), with the step scaled to each input.
#[derive(Clone, Copy, Debug)]
pub struct FiniteDifference {
    pub central: bool,
}

impl FiniteDifference {
    pub const FORWARD: FiniteDifference = FiniteDifference { central: false };
    pub const CENTRAL: FiniteDifference = FiniteDifference { central: true };

    /// Step for input value `v`: `eps^(1/2)` forward, `eps^(1/3)` central, times `max(1, |v|)`.
    pub fn step(&self, v: f64) -> f64 {
        let base = if self.central {
            f64::EPSILON.cbrt()
        } else {
            f64::EPSILON.sqrt()
        };
        base * v.abs().max(1.0)
    }
}

impl Differentiator<f64> for FiniteDifference {
    fn jacobian<F: StageFn>(&self, f: &F, x: &[f64], p: &[f64]) -> (Vec<f64>, DMatrix<f64>) {
        let y0 = f.eval(x, p);
        let mut jac = DMatrix::zeros(y0.len(), x.len());
        let mut xp = x.to_vec();
        for col in 0..x.len() {
            let h = self.step(x[col]);
            xp[col] = x[col] + h;
            let hi = f.eval(&xp, p);
            let (lo, span) = if self.central {
                xp[col] = x[col] - h;
                (f.eval(&xp, p), 2.0 * h)
            } else {
                (y0.clone(), h)
            };
            xp[col] = x[col];
            for r in 0..y0.len() {
                jac[(r, col)] = (hi[r] - lo[r]) / span;
            }
        }
        (y0, jac)
    }
}
