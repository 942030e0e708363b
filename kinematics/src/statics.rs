//! Statics of the robot on its wheels: the centre of mass, the wheels'
//! contact points, and how far the centre of mass lies inside the support
//! of the loaded wheels (the support margin).
//!
//! Each link's mass sits at its midpoint (a uniform box along its centre
//! line), each wheel's at its centre, `wheel_track / 2` either side of the
//! axle's midpoint along the axle.

use crate::Real;
use crate::body::Body;
use crate::frames::FrontPlane;
use crate::geometry::Geometry;
use nalgebra::{Vector2, Vector3};

/// The robot's centre of mass.
pub fn centre_of_mass<T: Real>(g: &Geometry, body: &Body<T>) -> Vector3<T> {
    let mut weighted = Vector3::zeros();
    let half = crate::frames::c::<T>(0.5);
    for (j, &m) in g.link_masses.iter().enumerate() {
        let mid = (body.points[j] + body.points[j + 1]) * half;
        weighted += mid * crate::frames::c::<T>(m);
    }
    // a pair's two wheels balance about the axle's midpoint
    let pair = crate::frames::c::<T>(2.0 * g.wheel_mass);
    for k in 1..=g.wheels {
        weighted += body.wheel(k) * pair;
    }
    weighted / crate::frames::c::<T>(g.total_mass())
}

/// The unit normal of the terrain under `p`, and whether that is the front plane.
pub fn surface_normal(front: &FrontPlane<f64>, p: &Vector3<f64>) -> Vector3<f64> {
    if front.x_of(p) >= 0.0 {
        front.normal()
    } else {
        Vector3::z()
    }
}

/// The contact points of wheel pair `k`'s two wheels, left then right:
/// each wheel's centre less `r_w` along the terrain's normal under it.
pub fn wheel_contacts(
    g: &Geometry,
    front: &FrontPlane<f64>,
    body: &Body<f64>,
    k: usize,
) -> [Vector3<f64>; 2] {
    let centre = body.wheel(k);
    let half = body.axle(k) * (g.wheel_track / 2.0);
    [centre + half, centre - half].map(|w| w - surface_normal(front, &w) * g.wheel_radius)
}

/// How far the centre of mass's vertical projection lies inside the convex
/// hull of `contacts` projected on the horizontal plane \[m\]: positive
/// inside, negative outside (the robot tips), `-inf` with no contact.
pub fn support_margin(com: &Vector3<f64>, contacts: &[Vector3<f64>]) -> f64 {
    let points: Vec<Vector2<f64>> = contacts.iter().map(|p| p.xy()).collect();
    let hull = convex_hull(points);
    let c = com.xy();
    match hull.len() {
        0 => f64::NEG_INFINITY,
        1 => -(c - hull[0]).norm(),
        2 => -segment_distance(&c, &hull[0], &hull[1]),
        _ => {
            // counter-clockwise hull: inside is left of every edge
            let mut inside = f64::INFINITY;
            let mut outside: f64 = 0.0;
            for (i, a) in hull.iter().enumerate() {
                let b = hull[(i + 1) % hull.len()];
                let edge = b - a;
                let left = edge.perp(&(c - a)) / edge.norm();
                inside = inside.min(left);
                if left < 0.0 {
                    outside = outside.max(segment_distance(&c, a, &b));
                }
            }
            if inside >= 0.0 { inside } else { -outside }
        }
    }
}

fn segment_distance(p: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    let ab = b - a;
    let s = if ab.norm_squared() > 0.0 {
        ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * s)).norm()
}

/// The convex hull, counter-clockwise (Andrew's monotone chain); collinear
/// and repeated points dropped.
pub fn convex_hull(mut points: Vec<Vector2<f64>>) -> Vec<Vector2<f64>> {
    points.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    points.dedup();
    if points.len() < 3 {
        return points;
    }
    let cross = |o: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>| (a - o).perp(&(b - o));
    let mut hull: Vec<Vector2<f64>> = Vec::with_capacity(2 * points.len());
    for pass in 0..2 {
        let start = hull.len();
        let ordered: Box<dyn Iterator<Item = &Vector2<f64>>> = if pass == 0 {
            Box::new(points.iter())
        } else {
            Box::new(points.iter().rev())
        };
        for p in ordered {
            while hull.len() >= start + 2
                && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(*p);
        }
        hull.pop();
    }
    hull
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> Vector3<f64> {
        Vector3::new(x, y, 0.0)
    }

    #[test]
    fn margin_is_the_distance_to_the_nearest_edge_inside_and_to_the_hull_outside() {
        let square = [
            v(0.0, 0.0),
            v(1.0, 0.0),
            v(1.0, 1.0),
            v(0.0, 1.0),
            v(0.5, 0.5),
        ];
        assert!((support_margin(&v(0.5, 0.3), &square) - 0.3).abs() < 1e-15);
        assert!((support_margin(&v(0.5, 0.5), &square) - 0.5).abs() < 1e-15);
        // outside beyond an edge, and beyond a corner
        assert!((support_margin(&v(0.5, -0.2), &square) + 0.2).abs() < 1e-15);
        assert!((support_margin(&v(1.3, 1.4), &square) + 0.5).abs() < 1e-15);
        // a line of support: on it is the edge of tipping, beside it is outside
        let line = [v(0.0, 0.0), v(1.0, 0.0)];
        assert_eq!(support_margin(&v(0.5, 0.0), &line), 0.0);
        assert!((support_margin(&v(0.5, 0.1), &line) + 0.1).abs() < 1e-15);
        assert_eq!(support_margin(&v(0.0, 0.0), &[]), f64::NEG_INFINITY);
    }
}
