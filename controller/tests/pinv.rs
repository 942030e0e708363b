//! The damped pseudo-inverse and the condition number against nalgebra's SVD.

use controller::pinv::{DampedPinv, R, condition_from_gram};
use nalgebra::{DMatrix, Matrix3, SMatrix, SVector};

fn rng(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

#[test]
fn equals_the_moore_penrose_inverse_away_from_singularity() {
    let mut seed = 1;
    for rows in 1..=R {
        for _ in 0..200 {
            let mut h = SMatrix::<f64, R, 7>::zeros();
            for i in 0..rows {
                for j in 0..7 {
                    h[(i, j)] = rng(&mut seed);
                }
            }
            let d = DMatrix::from_fn(rows, 7, |i, j| h[(i, j)]);
            let svd = d.clone().svd(true, true);
            let smin = svd.singular_values.min();
            let p = DampedPinv::<7>::new(h, rows, 1e-6, 0.05).unwrap();
            assert!(
                (p.sigma_min - smin).abs() < 1e-9 * (1.0 + smin),
                "sigma_min {} vs {smin}",
                p.sigma_min
            );
            assert!((p.sigma_max - svd.singular_values.max()).abs() < 1e-9);
            if smin < 1e-3 {
                continue;
            }
            let pinv = svd.pseudo_inverse(1e-12).unwrap();
            let mut y = SVector::<f64, R>::zeros();
            for i in 0..rows {
                y[i] = rng(&mut seed);
            }
            let want = &pinv * DMatrix::from_fn(rows, 1, |i, _| y[i]);
            let got = p.solve(&y);
            for j in 0..7 {
                assert!(
                    (got[j] - want[j]).abs() < 1e-8 * (1.0 + want[j].abs()),
                    "{got} vs {want}"
                );
            }
            // the null-space projection is orthogonal to the rows of H
            let l = SVector::<f64, 7>::from_fn(|_, _| rng(&mut seed));
            let n = p.null_space(&l);
            let hn = h * n;
            assert!(hn.norm() < 1e-9 * (1.0 + l.norm()), "H N l = {hn}");
        }
    }
}

#[test]
fn stays_bounded_at_singularity() {
    // two equal rows: rank 1 of 2
    let mut h = SMatrix::<f64, R, 7>::zeros();
    for j in 0..7 {
        h[(0, j)] = (j as f64 * 0.3).sin();
        h[(1, j)] = h[(0, j)];
    }
    let p = DampedPinv::<7>::new(h, 2, 0.02, 0.05).unwrap();
    assert!(p.sigma_min < 1e-8 && p.damping > 0.0);
    let mut y = SVector::<f64, R>::zeros();
    (y[0], y[1]) = (1.0, -1.0);
    let x = p.solve(&y);
    assert!(x.iter().all(|v| v.is_finite()));
    // |H^+| <= 1 / (2 lambda) for the damped inverse
    assert!(
        x.norm() <= y.norm() / (2.0 * p.damping.sqrt()) + 1e-12,
        "{}",
        x.norm()
    );
}

#[test]
fn refuses_non_finite_input() {
    let mut h = SMatrix::<f64, R, 7>::zeros();
    h[(0, 0)] = f64::NAN;
    assert!(DampedPinv::<7>::new(h, 1, 0.02, 0.05).is_err());
}

#[test]
fn condition_number_matches_the_svd() {
    let mut seed = 7;
    for _ in 0..2000 {
        let m = DMatrix::from_fn(6, 3, |_, _| rng(&mut seed));
        let svd = m.clone().svd(false, false);
        let want = svd.singular_values.max() / svd.singular_values.min();
        let g = m.transpose() * &m;
        let got = condition_from_gram(&Matrix3::from_fn(|i, j| g[(i, j)]));
        assert!((got - want).abs() < 1e-6 * want, "{got} vs {want}");
    }
    // rank-deficient and diagonal cases
    assert_eq!(
        condition_from_gram(&Matrix3::from_diagonal_element(2.0)),
        1.0
    );
    let rank2 = Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0);
    assert_eq!(condition_from_gram(&rank2), f64::INFINITY);
}
