//! Planes fitted to points: a robust first guess by RANSAC (three points at
//! a time, the plane most points agree with), then weighted total least
//! squares over its inliers (the centroid and the smallest principal axis
//! of the scatter), with the fit's uncertainty from its residuals.

use crate::rng::SplitMix64;
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// A point of a fit with its weight (the inverse of its variance, relative
/// to a scan point's) and where it was seen from: the sensor's origin for
/// a scan point, the point itself for a contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weighted {
    pub p: Vector3<f64>,
    pub w: f64,
    pub from: Vector3<f64>,
}

impl Weighted {
    /// A point of weight `w` that was not seen from anywhere (a contact).
    pub fn at(p: Vector3<f64>, w: f64) -> Self {
        Weighted { p, w, from: p }
    }
}

/// A plane `normal . (x - point) = 0` with the statistics of its fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    pub point: Vector3<f64>,
    /// Unit normal.
    pub normal: Vector3<f64>,
    /// The in-plane principal axes of the inliers, largest spread first,
    /// and the spreads (standard deviations) along them \[m\].
    pub axes: [Vector3<f64>; 2],
    pub spread: [f64; 2],
    /// Root mean square distance of the inliers from the plane \[m\].
    pub rms: f64,
    /// Sum of the inliers' weights (their count for unit weights).
    pub weight: f64,
    pub inliers: usize,
}

impl Plane {
    /// Signed distance of `p` along the normal.
    pub fn distance(&self, p: &Vector3<f64>) -> f64 {
        self.normal.dot(&(p - self.point))
    }

    /// Standard deviation of the normal's direction \[rad\], about the
    /// in-plane axis along which the points spread least: the residual
    /// over the lever arm of the points.
    pub fn tilt_sigma(&self, noise: f64) -> f64 {
        self.residual_sigma(noise) / (self.spread[1] * self.weight.sqrt()).max(1e-12)
    }

    /// Standard deviation of the normal's turn about `axis` \[rad\] (the
    /// yaw of a riser about the vertical): the lever is the points' spread
    /// along the in-plane direction across `axis`.
    pub fn turn_sigma(&self, noise: f64, axis: &Vector3<f64>) -> f64 {
        let Some(across) = self.normal.cross(axis).try_normalize(1e-9) else {
            return self.tilt_sigma(noise);
        };
        let lever: f64 = self
            .axes
            .iter()
            .zip(self.spread)
            .map(|(a, s)| (a.dot(&across) * s).powi(2))
            .sum::<f64>()
            .sqrt();
        self.residual_sigma(noise) / (lever * self.weight.sqrt()).max(1e-12)
    }

    /// Standard deviation of the plane's position along its normal at `q` \[m\].
    pub fn offset_sigma(&self, noise: f64, q: &Vector3<f64>) -> f64 {
        let s = self.residual_sigma(noise);
        let n = self.weight.max(1e-12);
        let mut var = s * s / n;
        for (axis, spread) in self.axes.iter().zip(self.spread) {
            let arm = axis.dot(&(q - self.point));
            let angle = s / (spread * n.sqrt()).max(1e-12);
            var += (arm * angle).powi(2);
        }
        var.sqrt()
    }

    /// The per-point noise: the fit's residual, or the sensor's where the
    /// residual happens to be smaller (few points).
    fn residual_sigma(&self, noise: f64) -> f64 {
        self.rms.max(noise)
    }
}

/// Weighted total least squares over `points` (`None` for fewer than three
/// or a degenerate set).
pub fn fit(points: impl Iterator<Item = Weighted> + Clone) -> Option<Plane> {
    let (mut sum_w, mut centroid, mut count) = (0.0, Vector3::zeros(), 0);
    for q in points.clone() {
        sum_w += q.w;
        centroid += q.p * q.w;
        count += 1;
    }
    if count < 3 || sum_w <= 0.0 {
        return None;
    }
    centroid /= sum_w;
    let mut scatter = Matrix3::zeros();
    for q in points {
        let d = q.p - centroid;
        scatter += d * d.transpose() * q.w;
    }
    scatter /= sum_w;
    let eigen = SymmetricEigen::new(scatter);
    let mut order = [0, 1, 2];
    order.sort_by(|&a, &b| eigen.eigenvalues[b].total_cmp(&eigen.eigenvalues[a]));
    let axis = |k: usize| eigen.eigenvectors.column(order[k]).into_owned();
    let value = |k: usize| eigen.eigenvalues[order[k]].max(0.0);
    let mut normal: Vector3<f64> = axis(2);
    if !normal.iter().all(|x| x.is_finite()) || normal.norm() < 0.5 {
        return None;
    }
    normal = normal.normalize();
    Some(Plane {
        point: centroid,
        normal,
        axes: [axis(0), axis(1)],
        spread: [value(0).sqrt(), value(1).sqrt()],
        rms: value(2).sqrt(),
        weight: sum_w,
        inliers: count,
    })
}

/// What a RANSAC search looks for.
#[derive(Clone, Copy, Debug)]
pub struct Search {
    /// Largest distance of an inlier from the plane \[m\].
    pub tolerance: f64,
    pub iterations: usize,
    /// Fewest inliers of an accepted plane.
    pub min_inliers: usize,
    /// Least in-plane spread (second principal axis) of an accepted plane's
    /// inliers \[m\]: points along one line do not fix a plane.
    pub min_spread: f64,
}

/// The plane most of `points` lie on among those whose normal `accept`s,
/// refined by least squares over its inliers (twice: the refined plane's
/// inliers are taken again). `None` where no acceptable plane has
/// `min_inliers` inliers spread over `min_spread`.
pub fn ransac(
    points: &[Weighted],
    search: &Search,
    rng: &mut SplitMix64,
    accept: impl Fn(&Vector3<f64>) -> bool,
) -> Option<Plane> {
    if points.len() < search.min_inliers.max(3) {
        return None;
    }
    let mut best: Option<(usize, Vector3<f64>, Vector3<f64>)> = None;
    for _ in 0..search.iterations {
        let [a, b, c] = [0; 3].map(|_| points[rng.below(points.len())].p);
        let cross = (b - a).cross(&(c - a));
        let norm = cross.norm();
        if norm < 1e-9 {
            continue;
        }
        let normal = cross / norm;
        if !accept(&normal) {
            continue;
        }
        let count = points
            .iter()
            .filter(|q| normal.dot(&(q.p - a)).abs() <= search.tolerance)
            .count();
        if best.is_none_or(|(n, _, _)| count > n) {
            best = Some((count, a, normal));
        }
    }
    let (count, point, normal) = best?;
    if count < search.min_inliers {
        return None;
    }
    let mut plane = Plane {
        point,
        normal,
        axes: [Vector3::zeros(); 2],
        spread: [0.0; 2],
        rms: 0.0,
        weight: 0.0,
        inliers: count,
    };
    for _ in 0..2 {
        let tol = search.tolerance;
        let inliers = points
            .iter()
            .filter(|q| plane.distance(&q.p).abs() <= tol)
            .copied();
        plane = fit(inliers)?;
    }
    (plane.inliers >= search.min_inliers
        && plane.spread[1] >= search.min_spread
        && accept(&plane.normal))
    .then_some(plane)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(f: impl Fn(f64, f64) -> f64) -> Vec<Weighted> {
        let mut v = Vec::new();
        for i in 0..20 {
            for j in 0..15 {
                let (x, y) = (0.02 * i as f64, -0.15 + 0.02 * j as f64);
                v.push(Weighted::at(Vector3::new(x, y, f(x, y)), 1.0));
            }
        }
        v
    }

    #[test]
    fn a_fit_to_exact_points_recovers_their_plane() {
        // z = 0.1 - 0.2 x + 0.05 y: normal (0.2, -0.05, 1) / |.|
        let pts = grid(|x, y| 0.1 - 0.2 * x + 0.05 * y);
        let p = fit(pts.iter().copied()).unwrap();
        let n = Vector3::new(0.2, -0.05, 1.0).normalize();
        assert!((p.normal.dot(&n).abs() - 1.0).abs() < 1e-12);
        assert!(p.rms < 1e-12);
        assert!(pts.iter().all(|q| p.distance(&q.p).abs() < 1e-12));
    }

    #[test]
    fn ransac_finds_the_plane_most_points_lie_on_despite_outliers() {
        let mut pts = grid(|x, _| 0.08 + 0.1 * x);
        // a third as many points on another plane, and scattered outliers
        pts.extend(grid(|_, _| 0.0).into_iter().take(100));
        let mut rng = SplitMix64::new(7);
        for _ in 0..60 {
            let p = Vector3::new(0.4, 0.0, 0.0).map(|_| rng.below(1000) as f64 * 1e-3);
            pts.push(Weighted::at(p, 1.0));
        }
        let search = Search {
            tolerance: 0.003,
            iterations: 200,
            min_inliers: 50,
            min_spread: 0.02,
        };
        let plane = ransac(&pts, &search, &mut rng, |n| n.z.abs() > 0.7).unwrap();
        let n = Vector3::new(-0.1, 0.0, 1.0).normalize();
        assert!(plane.normal.dot(&n).abs() > 1.0 - 1e-9);
        assert!((plane.distance(&Vector3::new(0.0, 0.0, 0.08))).abs() < 1e-9);
        assert!(plane.inliers >= 300);
    }

    #[test]
    fn points_along_one_line_are_no_plane() {
        let pts: Vec<_> = (0..100)
            .map(|i| Weighted::at(Vector3::new(0.01 * i as f64, 0.0, 0.05), 1.0))
            .collect();
        let search = Search {
            tolerance: 0.003,
            iterations: 100,
            min_inliers: 20,
            min_spread: 0.01,
        };
        assert!(ransac(&pts, &search, &mut SplitMix64::new(1), |_| true).is_none());
    }

    #[test]
    fn the_reported_tilt_sigma_matches_the_scatter_of_noisy_fits() {
        // 300 points 0.38 x 0.28 m with 5 mm noise: the normal's scatter over
        // many draws against the reported sigma (a Monte Carlo check)
        let mut rng = SplitMix64::new(3);
        let mut gauss = || {
            let u = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
            let v = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
            (-2.0 * (1.0 - u).ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
        };
        let (mut sum_sq, mut reported) = (0.0, 0.0);
        let draws = 300;
        for _ in 0..draws {
            let pts: Vec<_> = grid(|_, _| 0.0)
                .into_iter()
                .map(|mut q| {
                    q.p.z += 0.005 * gauss();
                    q
                })
                .collect();
            let p = fit(pts.iter().copied()).unwrap();
            let n = if p.normal.z < 0.0 {
                -p.normal
            } else {
                p.normal
            };
            sum_sq += n.x * n.x + n.y * n.y;
            reported += p.tilt_sigma(0.0);
        }
        // the tilt has two components; the reported sigma is the worse one's
        let per_axis = (sum_sq / draws as f64 / 2.0).sqrt();
        let reported = reported / draws as f64;
        assert!(
            per_axis < reported * 1.1 && per_axis > reported * 0.5,
            "{per_axis} {reported}"
        );
    }
}
