//! Initial poses: a robot lying on the rear plane along the path its head
//! would have followed.

use kinematics::Geometry;

/// Joint angles of a robot lying on a plane with its head link along its
/// direction of travel and its yaw joints on the path `y(x)` behind the head,
/// in the head's frame (`x` forward, `y` to the left, head at the origin,
/// `y(0) = 0`, `x < 0` behind). Pitch joints are zero.
pub fn along_path(g: &Geometry, path: impl Fn(f64) -> f64) -> Vec<f64> {
    let n = g.wheels;
    // work in the path frame: head at the origin, travel toward +x
    let point = |x: f64| (x, path(x));
    let mut psi = vec![0.0; g.joints()];
    // joint 1 lies one head link behind the head, along the head's heading
    let mut q = (-g.link(1), 0.0);
    let mut prev_angle = std::f64::consts::PI; // rearward attitude of link 1 in the path frame
    let chord = |from: (f64, f64), len: f64| {
        // the point of the path behind `from` at distance `len` (bisection on x)
        let (mut lo, mut hi) = (from.0 - len, from.0);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            let p = point(mid);
            let d = ((p.0 - from.0).powi(2) + (p.1 - from.1).powi(2)).sqrt();
            if d > len { lo = mid } else { hi = mid }
        }
        point(0.5 * (lo + hi))
    };
    for k in 1..=n {
        // links 2k and 2k+1 (or the tail link 2n) run straight to the next yaw joint
        let len = if k < n {
            g.link(2 * k) + g.link(2 * k + 1)
        } else {
            g.link(2 * n)
        };
        let next = chord(q, len);
        let angle = (next.1 - q.1).atan2(next.0 - q.0);
        let mut d = angle - prev_angle;
        d = (d + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
            - std::f64::consts::PI;
        psi[2 * k - 2] = d;
        prev_angle = angle;
        q = next;
    }
    psi
}

/// The path of target (46) behind a head at phase `phase`: `y = A (sin(phase + 2 pi x / (v_p T)) - sin(phase))`.
pub fn wave(amplitude: f64, wavelength: f64, phase: f64) -> impl Fn(f64) -> f64 {
    move |x| amplitude * ((phase + 2.0 * std::f64::consts::PI * x / wavelength).sin() - phase.sin())
}
