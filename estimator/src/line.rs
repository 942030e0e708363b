//! A line in the horizontal plane fitted to points: RANSAC (two points at a
//! time), then total least squares over its inliers.

use crate::rng::SplitMix64;
use nalgebra::{Matrix2, SymmetricEigen, Vector2};

/// The line through `point` along the unit `direction`, with its fit's statistics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    pub point: Vector2<f64>,
    pub direction: Vector2<f64>,
    /// Standard deviation of the inliers along the line \[m\].
    pub spread: f64,
    /// Root mean square distance of the inliers from the line \[m\].
    pub rms: f64,
    pub inliers: usize,
}

impl Line {
    /// Signed distance of `p` from the line (positive to the left of `direction`).
    pub fn distance(&self, p: &Vector2<f64>) -> f64 {
        let d = p - self.point;
        self.direction.x * d.y - self.direction.y * d.x
    }
}

fn fit(points: impl Iterator<Item = Vector2<f64>> + Clone) -> Option<Line> {
    let (mut centroid, mut count) = (Vector2::zeros(), 0);
    for p in points.clone() {
        centroid += p;
        count += 1;
    }
    if count < 2 {
        return None;
    }
    centroid /= count as f64;
    let mut scatter = Matrix2::zeros();
    for p in points {
        let d = p - centroid;
        scatter += d * d.transpose();
    }
    scatter /= count as f64;
    let eigen = SymmetricEigen::new(scatter);
    let (big, small) = if eigen.eigenvalues[0] >= eigen.eigenvalues[1] {
        (0, 1)
    } else {
        (1, 0)
    };
    let direction: Vector2<f64> = eigen.eigenvectors.column(big).into_owned();
    direction.iter().all(|x| x.is_finite()).then(|| Line {
        point: centroid,
        direction: direction.normalize(),
        spread: eigen.eigenvalues[big].max(0.0).sqrt(),
        rms: eigen.eigenvalues[small].max(0.0).sqrt(),
        inliers: count,
    })
}

/// The line most of `points` lie within `tolerance` of, refined by least
/// squares; `None` with fewer than `min_inliers` inliers or spread less
/// than `min_spread` along it. Point `i` is an inlier of a line only where
/// `may_lie_on(line, i)`.
pub fn ransac(
    points: &[Vector2<f64>],
    tolerance: f64,
    iterations: usize,
    min_inliers: usize,
    min_spread: f64,
    rng: &mut SplitMix64,
    may_lie_on: impl Fn(&Line, usize) -> bool,
) -> Option<Line> {
    if points.len() < min_inliers.max(2) {
        return None;
    }
    let mut best: Option<(usize, Line)> = None;
    for _ in 0..iterations {
        let (a, b) = (
            points[rng.below(points.len())],
            points[rng.below(points.len())],
        );
        let d = b - a;
        if d.norm() < 1e-6 {
            continue;
        }
        let line = Line {
            point: a,
            direction: d.normalize(),
            spread: 0.0,
            rms: 0.0,
            inliers: 0,
        };
        let count = points
            .iter()
            .enumerate()
            .filter(|&(i, p)| line.distance(p).abs() <= tolerance && may_lie_on(&line, i))
            .count();
        if best.is_none_or(|(n, _)| count > n) {
            best = Some((count, line));
        }
    }
    let (_, mut line) = best?;
    for _ in 0..2 {
        let inliers = points
            .iter()
            .enumerate()
            .filter(|&(i, p)| line.distance(p).abs() <= tolerance && may_lie_on(&line, i))
            .map(|(_, p)| *p);
        line = fit(inliers)?;
    }
    (line.inliers >= min_inliers && line.spread >= min_spread).then_some(line)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ransac_recovers_a_line_from_points_with_outliers() {
        // y = 0.3 - 0.2 x, with a fifth of the points far off it
        let mut rng = SplitMix64::new(11);
        let mut pts: Vec<_> = (0..80)
            .map(|i| {
                let x = -0.2 + 0.005 * i as f64;
                Vector2::new(x, 0.3 - 0.2 * x)
            })
            .collect();
        for _ in 0..20 {
            pts.push(Vector2::new(
                rng.below(400) as f64 * 1e-3,
                rng.below(400) as f64 * 1e-3,
            ));
        }
        let line = ransac(&pts, 0.002, 100, 40, 0.05, &mut rng, |_, _| true).unwrap();
        let along = Vector2::new(1.0, -0.2).normalize();
        assert!(line.direction.dot(&along).abs() > 1.0 - 1e-12);
        assert!(line.distance(&Vector2::new(0.0, 0.3)).abs() < 1e-12);
        assert!(line.inliers >= 80);
    }

    #[test]
    fn a_short_cluster_is_no_line() {
        let pts: Vec<_> = (0..50)
            .map(|i| Vector2::new(1e-4 * i as f64, 0.0))
            .collect();
        assert!(
            ransac(
                &pts,
                0.002,
                50,
                10,
                0.02,
                &mut SplitMix64::new(2),
                |_, _| true
            )
            .is_none()
        );
    }
}
