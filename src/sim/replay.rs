//! The 3-D replay every run writes: one self-contained HTML page
//! (`replay.html`) with the terrain as solids, the robot's links and wheel
//! pairs from the logged poses, the head's target path and the path it
//! took, wheels on the ground and links below the terrain marked, and the
//! switches on a timeline (play, pause, scrub, speed, orbit).
//!
//! The page is `replay/replay.html` with the run's data and three.js
//! (`replay/vendor`, its MIT licence inside the page) filled in, so it opens
//! from disk with no network; `replay/check_replay.py` opens it in headless
//! Chromium and checks that it draws without an error.

use super::clearance::link_clearance;
use super::log::{Row, write_atomic};
use super::metrics::body_of;
use anyhow::Result;
use base64::Engine;
use controller::Phase;
use kinematics::Geometry;
use kinematics::frames::FrontPlane;
use nalgebra::Vector3;
use serde_json::{Value, json};
use std::path::Path;

const TEMPLATE: &str = include_str!("../../replay/replay.html");
const THREE: &str = include_str!("../../replay/vendor/three.module.min.js");
const ORBIT: &str = include_str!("../../replay/vendor/OrbitControls.js");
const LICENCE: &str = include_str!("../../replay/vendor/LICENSE");

/// At most this many frames go into a page (about 1 MB of data); longer runs
/// are sampled evenly, every switch kept.
pub const MAX_FRAMES: usize = 2000;

/// A link is marked red where its centre line is more than this into the
/// terrain \[m\] (the kinematic clearance bar; a resting link is at 0 give
/// or take rounding).
pub const BELOW: f64 = 0.001;

/// Write the replay of `rows` into `path`.
pub fn write(
    path: &Path,
    title: &str,
    g: &Geometry,
    front: &FrontPlane<f64>,
    rows: &[Row],
) -> Result<()> {
    let data = scene(g, front, rows);
    Ok(write_atomic(path, page(title, &data).as_bytes())?)
}

/// The page for `data` (the scene JSON).
pub fn page(title: &str, data: &Value) -> String {
    let b64 = |s: &str| base64::engine::general_purpose::STANDARD.encode(s);
    let escaped = title
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;");
    TEMPLATE
        .replace("{{TITLE}}", &escaped)
        .replace("{{THREE}}", &b64(THREE))
        .replace("{{ORBIT}}", &b64(ORBIT))
        .replace("{{LICENCE}}", LICENCE)
        // JSON in a script element: `</` must not close it
        .replace("{{DATA}}", &data.to_string().replace("</", "<\\/"))
}

/// A coordinate rounded to 0.1 mm (the page's data stays small).
fn mm(x: f64) -> Value {
    json!((x * 1e4).round() / 1e4)
}

fn point(p: &Vector3<f64>) -> Value {
    json!([mm(p.x), mm(p.y), mm(p.z)])
}

/// The rows a page shows: evenly spaced, at most [`MAX_FRAMES`], plus every
/// row where a switch happened or the phase changed.
fn sampled(rows: &[Row]) -> Vec<usize> {
    let step = rows.len().div_ceil(MAX_FRAMES).max(1);
    (0..rows.len())
        .filter(|&i| {
            i % step == 0
                || i + 1 == rows.len()
                || rows[i].status.switched
                || (i > 0 && rows[i].status.phase != rows[i - 1].status.phase)
        })
        .collect()
}

/// The head's target `w_hd` in the world: on the rear plane before the
/// head reaches the front plane, on the front plane after.
pub(crate) fn target_in_world(g: &Geometry, front: &FrontPlane<f64>, r: &Row) -> Vector3<f64> {
    let [x, y, _] = r.status.w_hd;
    match r.status.phase {
        Phase::Approach | Phase::HeadAdaptive => Vector3::new(x, y, g.wheel_radius),
        Phase::Straddle | Phase::OnFront => {
            front.origin + front.rotation * Vector3::new(x, y, g.wheel_radius)
        }
    }
}

/// The scene: robot, terrain faces, frames and switch times.
pub fn scene(g: &Geometry, front: &FrontPlane<f64>, rows: &[Row]) -> Value {
    let picked = sampled(rows);
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    let frames: Vec<Value> = picked
        .iter()
        .map(|&i| {
            let r = &rows[i];
            let body = body_of(g, r);
            for p in &body.points {
                lo = lo.inf(p);
                hi = hi.sup(p);
            }
            let target = target_in_world(g, front, r);
            lo = lo.inf(&target);
            hi = hi.sup(&target);
            // every link whose centre line is more than BELOW into the terrain
            let below: Vec<usize> = (1..=2 * g.wheels)
                .filter(|&j| link_clearance(g, front, &body, j, 8) < -BELOW)
                .collect();
            let clearance = r.plant.min_clearance;
            json!({
                "t": r.t,
                "phase": r.status.phase.name(),
                "i_fe": r.status.i_fe,
                "i_re": r.status.i_re,
                "points": body.points.iter().map(point).collect::<Vec<_>>(),
                "axles": (1..=g.wheels).map(|k| point(&body.axle(k))).collect::<Vec<_>>(),
                "grounded": (0..g.wheels).map(|k| r.plant.grounded.get(k).copied().unwrap_or(false)).collect::<Vec<_>>(),
                "below": below,
                "clearance_mm": clearance.is_finite().then(|| (clearance * 1e5).round() / 1e2),
                "clearance_link": r.plant.clearance_link,
                "target": point(&target),
            })
        })
        .collect();
    let switches: Vec<f64> = rows
        .iter()
        .filter(|r| r.status.switched)
        .map(|r| r.t)
        .collect();
    json!({
        "robot": {
            "wheels": g.wheels,
            "links": 2 * g.wheels,
            "wheel_radius": g.wheel_radius,
            "half_track": g.wheel_track / 2.0,
        },
        "terrain": terrain(front, &lo, &hi),
        "frames": frames,
        "switches": switches,
    })
}

/// The terrain around the box `lo..hi` (plus a margin) as faces: the rear
/// plane's top up to the edge, the front plane's top beyond it, the step's
/// face along the edge, and skirts down to a base, each a convex polygon.
fn terrain(front: &FrontPlane<f64>, lo: &Vector3<f64>, hi: &Vector3<f64>) -> Value {
    let margin = 0.3;
    let (x0, x1, y0, y1) = if lo.x.is_finite() {
        (lo.x - margin, hi.x + margin, lo.y - margin, hi.y + margin)
    } else {
        (-1.0, 1.0, -1.0, 1.0)
    };
    let square = [[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
    // the edge's horizontal line: edge_distance > 0 on the rear plane's side
    let rear_side = |p: &[f64; 2]| front.edge_distance(&Vector3::new(p[0], p[1], 0.0));
    let front_height = |p: &[f64; 2]| front.height_above(p[0], p[1]);
    let rear = clip(&square, |p| rear_side(p));
    let ahead = clip(&square, |p| -rear_side(p));
    let on_edge: Vec<[f64; 2]> = rear
        .iter()
        .filter(|p| rear_side(p).abs() < 1e-9)
        .copied()
        .collect();
    let lowest = ahead
        .iter()
        .map(front_height)
        .fold(0.0f64, f64::min)
        .min(0.0);
    let base = lowest - 0.05;
    let mut faces = Vec::new();
    let lift = |poly: &[[f64; 2]], z: &dyn Fn(&[f64; 2]) -> f64| -> Vec<Value> {
        poly.iter()
            .map(|p| json!([mm(p[0]), mm(p[1]), mm(z(p))]))
            .collect()
    };
    if rear.len() >= 3 {
        faces.push(json!({"points": lift(&rear, &|_| 0.0), "colour": 0xb9b9b4}));
    }
    if ahead.len() >= 3 {
        faces.push(json!({"points": lift(&ahead, &front_height), "colour": 0xc9b48a}));
    }
    if on_edge.len() == 2 {
        let (a, b) = (on_edge[0], on_edge[1]);
        let face = vec![
            json!([mm(a[0]), mm(a[1]), 0.0]),
            json!([mm(b[0]), mm(b[1]), 0.0]),
            json!([mm(b[0]), mm(b[1]), mm(front_height(&b))]),
            json!([mm(a[0]), mm(a[1]), mm(front_height(&a))]),
        ];
        faces.push(json!({"points": face, "colour": 0x8f7f62}));
    }
    // skirts: each outer side of both tops down to the base
    for (poly, z) in [
        (&rear, &(|_: &[f64; 2]| 0.0) as &dyn Fn(&[f64; 2]) -> f64),
        (&ahead, &front_height as &dyn Fn(&[f64; 2]) -> f64),
    ] {
        for i in 0..poly.len() {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            if rear_side(&a).abs() < 1e-9 && rear_side(&b).abs() < 1e-9 {
                continue; // the edge itself: the step's face
            }
            let skirt = vec![
                json!([mm(a[0]), mm(a[1]), mm(z(&a))]),
                json!([mm(b[0]), mm(b[1]), mm(z(&b))]),
                json!([mm(b[0]), mm(b[1]), mm(base)]),
                json!([mm(a[0]), mm(a[1]), mm(base)]),
            ];
            faces.push(json!({"points": skirt, "colour": 0x9a9a94}));
        }
    }
    json!({
        "faces": faces,
        "grid_centre": [mm(0.5 * (x0 + x1)), mm(0.5 * (y0 + y1))],
        "grid_size": mm((x1 - x0).max(y1 - y0)),
    })
}

/// The part of the convex polygon `poly` where `side(p) >= 0` (Sutherland-Hodgman).
fn clip(poly: &[[f64; 2]], side: impl Fn(&[f64; 2]) -> f64) -> Vec<[f64; 2]> {
    let mut out = Vec::new();
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let (sa, sb) = (side(&a), side(&b));
        if sa >= 0.0 {
            out.push(a);
        }
        if (sa >= 0.0) != (sb >= 0.0) {
            let s = sa / (sa - sb);
            out.push([a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Clipping the unit square by x >= 0.25 keeps the part to the right,
    /// with the two crossing points on the line.
    #[test]
    fn clipping_a_square_by_a_half_plane() {
        let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let right = clip(&square, |p| p[0] - 0.25);
        assert_eq!(right.len(), 4);
        assert!(right.iter().all(|p| p[0] >= 0.25 - 1e-12));
        let area: f64 = (0..right.len())
            .map(|i| {
                let (a, b) = (right[i], right[(i + 1) % right.len()]);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum::<f64>()
            / 2.0;
        assert!((area - 0.75).abs() < 1e-12);
    }

    /// A title cannot break out of the page, nor the data out of its script.
    #[test]
    fn the_page_escapes_its_title_and_data() {
        let page = page("<b>&", &json!({"x": "</script>"}));
        assert!(page.contains("&lt;b&gt;&amp;"));
        assert!(!page.contains("{\"x\":\"</script>\"}"));
        assert!(page.contains("<\\/script>"));
        assert!(!page.contains("{{"));
    }
}
