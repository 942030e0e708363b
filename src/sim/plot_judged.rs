//! Time plots of what the verdict judges (SVG): the joints against their
//! limits, the support margin and the wheel loads, and the clearance of
//! every link, each with its bar drawn.

use super::axes::{Res, tick_label};
use super::log::Row;
use kinematics::Geometry;
use kinematics::frames::FrontPlane;
use plotters::prelude::*;
use std::path::Path;

/// One series of a panel: its label (none: unlabelled), colour and points.
struct Line {
    label: Option<String>,
    colour: RGBColor,
    points: Vec<(f64, f64)>,
}

/// A horizontal line marking a bar or a limit (the legend names the
/// first mark of a label once).
struct Mark {
    label: &'static str,
    value: f64,
}

/// A panel: title, unit, its series, its marks, and the y range to show
/// (`None`: the data's).
struct Panel {
    title: String,
    unit: &'static str,
    lines: Vec<Line>,
    marks: Vec<Mark>,
    y_range: Option<(f64, f64)>,
}

/// `count` colours from blue (the head's end) to red (the tail's).
fn gradient(k: usize, count: usize) -> RGBColor {
    let u = k as f64 / (count.max(2) - 1) as f64;
    RGBColor((40.0 + 200.0 * u) as u8, 60, (230.0 - 190.0 * u) as u8)
}

fn draw(path: &Path, caption: &str, panels: &[Panel]) -> Res {
    let root = SVGBackend::new(path, (900, 280 * panels.len() as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let (title, body) = root.split_vertically(30);
    title.titled(caption, ("sans-serif", 20))?;
    for (area, p) in body.split_evenly((panels.len(), 1)).iter().zip(panels) {
        let points = p.lines.iter().flat_map(|l| l.points.iter());
        let (mut t0, mut t1) = (f64::INFINITY, f64::NEG_INFINITY);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for &(t, v) in points.filter(|(_, v)| v.is_finite()) {
            (t0, t1) = (t0.min(t), t1.max(t));
            (lo, hi) = (lo.min(v), hi.max(v));
        }
        for m in &p.marks {
            (lo, hi) = (lo.min(m.value), hi.max(m.value));
        }
        if !(t0.is_finite() && lo.is_finite()) {
            continue;
        }
        let (lo, hi) = p.y_range.unwrap_or((lo, hi));
        let pad = ((hi - lo) * 0.08).max(1e-6);
        // headroom above the data for the legend, so it covers none of it
        let (y0, y1) = (lo - pad, hi + pad + 0.35 * (hi - lo + 2.0 * pad));
        let span = y1 - y0;
        let (clip_lo, clip_hi) = (y0, hi + pad);
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .caption(&p.title, ("sans-serif", 16))
            .x_label_area_size(30)
            .y_label_area_size(70)
            .build_cartesian_2d(t0..t1.max(t0 + 1e-6), y0..y1)?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc(p.unit)
            .x_label_formatter(&|v| tick_label(*v, t1 - t0))
            .y_label_formatter(&|v| tick_label(*v, span))
            .light_line_style(WHITE.mix(0.0))
            .draw()?;
        for l in &p.lines {
            // a zoomed panel clips what lies outside it
            let inside = l
                .points
                .iter()
                .map(|&(t, v)| (t, v.clamp(clip_lo, clip_hi)));
            let series = chart.draw_series(LineSeries::new(inside, l.colour.stroke_width(1)))?;
            if let Some(label) = &l.label {
                let c = l.colour;
                series.label(label).legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2))
                });
            }
        }
        let mut named = Vec::new();
        for m in p.marks.iter().filter(|m| m.value >= y0 && m.value <= y1) {
            let series = chart.draw_series(DashedLineSeries::new(
                [(t0, m.value), (t1, m.value)],
                6,
                4,
                BLACK.stroke_width(2),
            ))?;
            if !named.contains(&m.label) {
                named.push(m.label);
                series.label(m.label).legend(|(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new([(0, 0), (7, 0)], BLACK.stroke_width(2))
                        + PathElement::new([(12, 0), (20, 0)], BLACK.stroke_width(2))
                });
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .border_style(BLACK)
            .background_style(WHITE.mix(0.85))
            .draw()?;
    }
    root.present()?;
    Ok(())
}

/// Every joint angle against `±psi_lim`, and the largest joint rate against
/// the speed limit (the `joint_limit` bar).
pub fn joints(path: &Path, g: &Geometry, rows: &[Row]) -> Res {
    let nj = g.joints();
    let angles = |odd: bool| {
        (0..nj)
            .filter(|j| (j % 2 == 0) == odd)
            .map(|j| Line {
                label: (j < 2).then(|| if odd { "yaw joints" } else { "pitch joints" }.to_string()),
                colour: gradient(j, nj),
                points: rows.iter().map(|r| (r.t, r.measurement.psi[j])).collect(),
            })
            .collect::<Vec<_>>()
    };
    let limit = |value| Mark {
        label: "joint limit",
        value,
    };
    let panels = [
        Panel {
            title: "yaw joints (1, 3, 5, ...; blue at the head, red at the tail)".into(),
            unit: "rad",
            lines: angles(true),
            marks: vec![limit(g.joint_limit), limit(-g.joint_limit)],
            y_range: None,
        },
        Panel {
            title: "pitch joints (2, 4, 6, ...)".into(),
            unit: "rad",
            lines: angles(false),
            marks: vec![limit(g.joint_limit), limit(-g.joint_limit)],
            y_range: None,
        },
        Panel {
            title: "largest commanded joint rate".into(),
            unit: "rad/s",
            lines: vec![Line {
                label: Some("largest |rate|".into()),
                colour: BLUE,
                points: rows
                    .iter()
                    .map(|r| (r.t, r.command.iter().fold(0.0, |a: f64, q| a.max(q.abs()))))
                    .collect(),
            }],
            marks: vec![Mark {
                label: "speed limit",
                value: g.joint_speed_limit,
            }],
            y_range: None,
        },
    ];
    draw(path, "joints against their limits", &panels)
}

/// The support margin against its bar, and each wheel pair's load.
pub fn support(path: &Path, g: &Geometry, rows: &[Row], bar: f64) -> Res {
    let margin = rows
        .iter()
        .filter_map(|r| r.status.support_margin.map(|m| (r.t, m * 1e3)))
        .filter(|(_, m)| m.is_finite())
        .collect();
    let pairs = (0..g.wheels)
        .map(|k| Line {
            label: [0, g.wheels - 1]
                .contains(&k)
                .then(|| format!("pair {}", k + 1)),
            colour: gradient(k, g.wheels),
            points: rows
                .iter()
                .filter_map(|r| {
                    let load = r.plant.loads.get(2 * k)? + r.plant.loads.get(2 * k + 1)?;
                    load.is_finite().then_some((r.t, load))
                })
                .collect(),
        })
        .collect();
    let panels = [
        Panel {
            title: "support margin of the centre of mass (predicted by the controller)".into(),
            unit: "mm",
            lines: vec![Line {
                label: Some("margin".into()),
                colour: BLUE,
                points: margin,
            }],
            marks: vec![Mark {
                label: "support bar",
                value: bar * 1e3,
            }],
            y_range: None,
        },
        Panel {
            title: "normal load on each wheel pair (blue: pair 1 at the head)".into(),
            unit: "N",
            lines: pairs,
            marks: vec![],
            y_range: None,
        },
    ];
    draw(path, "support and wheel loads", &panels)
}

/// Every link's clearance over the terrain against the clearance bar: the
/// whole range, and close to the ground where the bar is.
pub fn clearance(
    path: &Path,
    g: &Geometry,
    front: &FrontPlane<f64>,
    rows: &[Row],
    bar: f64,
) -> Res {
    let links = 2 * g.wheels;
    let per_link: Vec<Vec<(f64, f64)>> = {
        let mut out = vec![Vec::with_capacity(rows.len()); links];
        for r in rows {
            let body = super::metrics::body_of(g, r);
            for (j, series) in out.iter_mut().enumerate() {
                let c = super::clearance::link_clearance(g, front, &body, j + 1, 8);
                series.push((r.t, c * 1e3));
            }
        }
        out
    };
    let lines = || {
        per_link
            .iter()
            .enumerate()
            .map(|(j, points)| Line {
                label: [0, links - 1]
                    .contains(&j)
                    .then(|| format!("link {}", j + 1)),
                colour: gradient(j, links),
                points: points.clone(),
            })
            .collect()
    };
    let mark = || {
        vec![Mark {
            label: "clearance bar",
            value: bar * 1e3,
        }]
    };
    let panels = [
        Panel {
            title:
                "clearance of each link's centre line over the terrain (blue: link 1 at the head)"
                    .into(),
            unit: "mm",
            lines: lines(),
            marks: mark(),
            y_range: None,
        },
        Panel {
            title: "the same, close to the ground".into(),
            unit: "mm",
            lines: lines(),
            marks: mark(),
            y_range: Some(((bar * 1e3 - 2.0).min(-3.0), 10.0)),
        },
    ];
    draw(path, "clearance per link", &panels)
}
