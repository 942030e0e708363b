//! Plots of a run (SVG): the analogues of the paper's Figs. 11 and 12.

use super::log::Row;
use controller::Phase;
use controller::terrain::angle_error;
use kinematics::Geometry;
use kinematics::frames::FrontPlane;
use nalgebra::Vector3;
use plotters::prelude::*;
use std::path::Path;

use super::axes::{Res, tick_label};

/// One panel: measured and target series against time, with switch times marked.
struct Panel<'a> {
    title: &'a str,
    unit: &'a str,
    measured: Vec<(f64, f64)>,
    target: Vec<(f64, f64)>,
}

/// The legend's names of a panel's two series.
struct Labels {
    target: &'static str,
    measured: &'static str,
    /// The y range from the 2nd to the 98th percentile of the values, the
    /// rest drawn at its edge: a first transient then does not flatten
    /// what follows it (the estimate's error).
    robust: bool,
}

const TRACKING: Labels = Labels {
    target: "target",
    measured: "measured",
    robust: false,
};

fn switch_times(rows: &[Row]) -> Vec<f64> {
    rows.iter()
        .filter(|r| r.status.switched)
        .map(|r| r.t)
        .collect()
}

fn draw_panels(path: &Path, caption: &str, panels: &[Panel], switches: &[f64]) -> Res {
    draw_labelled(path, caption, panels, switches, &TRACKING)
}

fn draw_labelled(
    path: &Path,
    caption: &str,
    panels: &[Panel],
    switches: &[f64],
    labels: &Labels,
) -> Res {
    let root = SVGBackend::new(path, (900, 260 * panels.len() as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let (title, body) = root.split_vertically(30);
    title.titled(caption, ("sans-serif", 20))?;
    let areas = body.split_evenly((panels.len(), 1));
    for (area, p) in areas.iter().zip(panels) {
        let all = p.measured.iter().chain(&p.target);
        let (mut t0, mut t1, mut lo, mut hi) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for &(t, v) in all {
            t0 = t0.min(t);
            t1 = t1.max(t);
            lo = lo.min(v);
            hi = hi.max(v);
        }
        if !(t0.is_finite() && lo.is_finite()) {
            continue;
        }
        if labels.robust {
            let mut v: Vec<f64> = p.measured.iter().chain(&p.target).map(|q| q.1).collect();
            v.sort_by(f64::total_cmp);
            let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
            (lo, hi) = (at(0.02), at(0.98));
        }
        let pad = ((hi - lo) * 0.1).max(1e-6);
        let (y_lo, y_hi) = (lo - pad, hi + pad);
        let clip = |q: &(f64, f64)| (q.0, q.1.clamp(y_lo, y_hi));
        // headroom above the data for the legend, so it covers none of it
        let headroom = 0.4 * (hi - lo + 2.0 * pad);
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .caption(p.title, ("sans-serif", 16))
            .x_label_area_size(30)
            .y_label_area_size(70)
            .build_cartesian_2d(t0..t1.max(t0 + 1e-6), (lo - pad)..(hi + pad + headroom))?;
        let span = hi + pad + headroom - (lo - pad);
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc(p.unit)
            .x_label_formatter(&|v| tick_label(*v, t1 - t0))
            .y_label_formatter(&|v| tick_label(*v, span))
            .light_line_style(WHITE.mix(0.0))
            .draw()?;
        for &s in switches.iter().filter(|&&s| s >= t0 && s <= t1) {
            chart.draw_series(DashedLineSeries::new(
                [(s, lo - pad), (s, hi + pad)],
                4,
                4,
                BLACK.mix(0.35).stroke_width(1),
            ))?;
        }
        chart
            .draw_series(DashedLineSeries::new(
                p.target.iter().map(clip),
                6,
                4,
                RED.stroke_width(2),
            ))?
            .label(labels.target)
            .legend(|(x, y)| {
                // dashed, as the series is drawn
                EmptyElement::at((x, y))
                    + PathElement::new([(0, 0), (7, 0)], RED.stroke_width(2))
                    + PathElement::new([(12, 0), (20, 0)], RED.stroke_width(2))
            });
        chart
            .draw_series(LineSeries::new(
                p.measured.iter().map(clip),
                BLUE.stroke_width(2),
            ))?
            .label(labels.measured)
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLUE.stroke_width(2)));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .border_style(BLACK)
            .background_style(WHITE.mix(0.8))
            .draw()?;
    }
    root.present()?;
    Ok(())
}

fn series(
    rows: &[Row],
    keep: impl Fn(&Row) -> bool,
    value: impl Fn(&Row) -> f64,
) -> Vec<(f64, f64)> {
    rows.iter()
        .filter(|r| keep(r))
        .map(|r| (r.t, value(r)))
        .collect()
}

/// Angles made continuous (no jumps of 2 pi), the target kept next to the measurement.
fn unwrap(measured: &mut [(f64, f64)], target: &mut [(f64, f64)]) {
    let two_pi = 2.0 * std::f64::consts::PI;
    let near = |v: f64, to: f64| v - two_pi * ((v - to) / two_pi).round();
    for i in 1..measured.len() {
        measured[i].1 = near(measured[i].1, measured[i - 1].1);
    }
    for (t, m) in target.iter_mut().zip(measured.iter()) {
        t.1 = near(t.1, m.1);
    }
}

/// `w_h` against `w_hd` after the head adaptive motion (Figs. 11(c), 12(c)).
pub fn head_tracking(path: &Path, rows: &[Row]) -> Res {
    let on = |r: &Row| r.status.phase.tracks_head_on_front();
    let panels = [
        ("x_h: head position along the front plane's x", "m", 0usize),
        ("y_h: head position along the front plane's y", "m", 1),
        ("theta_h: head attitude on the front plane", "rad", 2),
    ]
    .map(|(title, unit, k)| Panel {
        title,
        unit,
        measured: series(rows, on, |r| r.status.w_h[k]),
        target: series(rows, on, |r| r.status.w_hd[k]),
    });
    let mut panels = panels;
    let Panel {
        measured, target, ..
    } = &mut panels[2];
    unwrap(measured, target);
    draw_panels(
        path,
        "Head tracking w_h (blue) against target w_hd (red), switches dashed",
        &panels,
        &switch_times(rows),
    )
}

/// The errors against time after the head adaptive motion, switches
/// marked: the head's distance from its target and its attitude error, and
/// `r - r_d` of the rear-end wheel while straddling.
pub fn errors(path: &Path, rows: &[Row]) -> Res {
    let on = |r: &Row| r.status.phase.tracks_head_on_front();
    let straddle = |r: &Row| r.status.phase == Phase::Straddle && r.status.r.len > 0;
    let lphi = |r: &Row| r.status.phase == Phase::Straddle && r.status.r.len > 2;
    let zero = |keep: &dyn Fn(&Row) -> bool| series(rows, keep, |_| 0.0);
    let head = |r: &Row| {
        let (w, d) = (r.status.w_h, r.status.w_hd);
        1e3 * (w[0] - d[0]).hypot(w[1] - d[1])
    };
    let heading = |r: &Row| angle_error(r.status.w_hd[2], r.status.w_h[2]).to_degrees();
    let r_err = |k: usize, scale: f64| {
        move |r: &Row| scale * (r.status.r.values[k] - r.status.r_d.values[k])
    };
    let panels = [
        Panel {
            title: "head position error |(x_h, y_h) - (x_hd, y_hd)|",
            unit: "mm",
            measured: series(rows, on, head),
            target: zero(&on),
        },
        Panel {
            title: "head attitude error theta_hd - theta_h",
            unit: "deg",
            measured: series(rows, on, heading),
            target: zero(&on),
        },
        Panel {
            title: "d - r_w of the rear-end wheel",
            unit: "mm",
            measured: series(rows, straddle, r_err(0, 1e3)),
            target: zero(&straddle),
        },
        Panel {
            title: "a_phi of the rear-end wheel",
            unit: "deg",
            measured: series(rows, straddle, r_err(1, 180.0 / std::f64::consts::PI)),
            target: zero(&straddle),
        },
        Panel {
            title: "l_phi of the rear-end wheel",
            unit: "deg",
            measured: series(rows, lphi, r_err(2, 180.0 / std::f64::consts::PI)),
            target: zero(&lphi),
        },
    ];
    draw_labelled(
        path,
        "Errors after the head adaptive motion (blue), switches dashed",
        &panels,
        &switch_times(rows),
        &Labels {
            target: "zero",
            measured: "error",
            robust: false,
        },
    )
}

/// `r_h` against `r_hd` during the head adaptive motion (Figs. 11(b), 12(b)).
pub fn head_adaptive(path: &Path, rows: &[Row]) -> Res {
    let on = |r: &Row| r.status.phase == Phase::HeadAdaptive;
    let panels = [
        ("d_1: wheel 1 above the front plane", "m", 0usize),
        ("a_phi_1: axle of wheel 1 to the front plane", "rad", 1),
        ("l_phi_0: head link to the front plane", "rad", 2),
    ]
    .map(|(title, unit, k)| Panel {
        title,
        unit,
        measured: series(rows, on, |r| r.status.r_h[k]),
        target: series(rows, on, |r| r.status.r_hd[k]),
    });
    draw_panels(
        path,
        "Head adaptive motion r_h (blue) against target r_hd (red)",
        &panels,
        &[],
    )
}

/// `r` against `r_d` while straddling (Figs. 11(d), 12(d)).
pub fn connection(path: &Path, rows: &[Row]) -> Res {
    let on = |r: &Row| r.status.phase == Phase::Straddle && r.status.r.len > 0;
    let lphi = |r: &Row| r.status.phase == Phase::Straddle && r.status.r.len > 2;
    let mut panels = vec![
        Panel {
            title: "d_nc: rear-end wheel above the rear plane",
            unit: "m",
            measured: series(rows, on, |r| r.status.r.values[0]),
            target: series(rows, on, |r| r.status.r_d.values[0]),
        },
        Panel {
            title: "a_phi_nc: rear-end axle to the rear plane",
            unit: "rad",
            measured: series(rows, on, |r| r.status.r.values[1]),
            target: series(rows, on, |r| r.status.r_d.values[1]),
        },
    ];
    panels.push(Panel {
        title: "l_phi_nc: link behind the rear-end wheel to the rear plane",
        unit: "rad",
        measured: series(rows, lphi, |r| r.status.r.values[2]),
        target: series(rows, lphi, |r| r.status.r_d.values[2]),
    });
    draw_panels(
        path,
        "Connection part r (blue) against target r_d (red), switches dashed",
        &panels,
        &switch_times(rows),
    )
}

/// The robot's centre line at `count` evenly spaced rows.
fn snapshots(g: &Geometry, rows: &[Row], count: usize) -> Vec<(f64, Vec<Vector3<f64>>)> {
    (0..count)
        .filter_map(|i| rows.get(i * (rows.len().saturating_sub(1)) / (count - 1).max(1)))
        .map(|r| (r.t, super::metrics::body_of(g, r).points))
        .collect()
}

/// Axis ranges around `[lo, hi]` (per axis) drawn at one scale on a plot
/// area of `w` by `h` pixels, with `pad` metres around: true scale.
fn true_scale(
    lo: (f64, f64),
    hi: (f64, f64),
    pad: f64,
    w: f64,
    h: f64,
) -> ((f64, f64), (f64, f64)) {
    let (dx, dy) = (hi.0 - lo.0 + 2.0 * pad, hi.1 - lo.1 + 2.0 * pad);
    let scale = (dx / w).max(dy / h);
    let (cx, cy) = (0.5 * (lo.0 + hi.0), 0.5 * (lo.1 + hi.1));
    let (hw, hh) = (0.5 * scale * w, 0.5 * scale * h);
    ((cx - hw, cx + hw), (cy - hh, cy + hh))
}

/// The pixel size of a chart's plotting area in `area` (`w` by `h`), with
/// the margins and label areas the views use.
const VIEW_MARGIN: u32 = 12;
const VIEW_X_LABELS: u32 = 45;
const VIEW_Y_LABELS: u32 = 65;

fn plot_area(w: u32, h: u32) -> (f64, f64) {
    (
        f64::from(w - 2 * VIEW_MARGIN - VIEW_Y_LABELS),
        f64::from(h - 2 * VIEW_MARGIN - VIEW_X_LABELS),
    )
}

/// The centre line at several times (Figs. 11(a), 12(a)), at true scale:
/// a top view (x, y) with the edge, and a side view along the edge's
/// normal (distance from the edge, z) over the terrain's profile.
pub fn motion(
    path: &Path,
    g: &Geometry,
    front: &FrontPlane<f64>,
    rows: &[Row],
    snapshots: usize,
) -> Res {
    let view = View::new(front, self::snapshots(g, rows, snapshots));
    let (w, top_h, side_h) = (1100, 560, 330);
    let root = SVGBackend::new(path, (w, top_h + side_h + 40)).into_drawing_area();
    root.fill(&WHITE)?;
    let (title, body) = root.split_vertically(40);
    title.titled(
        "Centre line at several times, at true scale: from above, and from the side along the edge's normal",
        ("sans-serif", 18),
    )?;
    let (top, side) = body.split_vertically(top_h);
    view.draw_top(&top, front, plot_area(w, top_h))?;
    view.draw_side(&side, g, front, plot_area(w, side_h))?;
    root.present()?;
    Ok(())
}

/// What the motion picture draws: the snapshots, and their extent along
/// the edge's normal and along the edge (none logged: the edge itself).
struct View {
    bodies: Vec<(f64, Vec<Vector3<f64>>)>,
    /// The edge's normal toward the front plane, horizontal.
    normal: [f64; 2],
    origin: Vector3<f64>,
}

type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

impl View {
    fn new(front: &FrontPlane<f64>, bodies: Vec<(f64, Vec<Vector3<f64>>)>) -> View {
        View {
            bodies,
            normal: front.toward_front(),
            origin: front.origin,
        }
    }

    /// Distance along the edge's normal from the edge.
    fn along(&self, p: &Vector3<f64>) -> f64 {
        let [nx, ny] = self.normal;
        (p.x - self.origin.x) * nx + (p.y - self.origin.y) * ny
    }

    /// Distance along the edge.
    fn across(&self, p: &Vector3<f64>) -> f64 {
        let [nx, ny] = self.normal;
        -(p.x - self.origin.x) * ny + (p.y - self.origin.y) * nx
    }

    /// The smallest and largest `f` over every snapshot's points, `at`
    /// both where there is none.
    fn bound(&self, f: impl Fn(&Vector3<f64>) -> f64, at: f64) -> (f64, f64) {
        let (a, b) = self
            .bodies
            .iter()
            .flat_map(|(_, b)| b.iter())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(f(p)), b.max(f(p)))
            });
        if a.is_finite() { (a, b) } else { (at, at) }
    }

    fn colour(&self, i: usize) -> HSLColor {
        let n = self.bodies.len().max(2) as f64;
        HSLColor(0.66 * (1.0 - i as f64 / (n - 1.0)), 0.8, 0.45)
    }

    /// The top view: x, y with the edge dashed.
    fn draw_top(&self, area: &Area<'_>, front: &FrontPlane<f64>, (pw, ph): (f64, f64)) -> Res {
        let o = front.origin;
        let (x_lo, x_hi) = self.bound(|p| p.x, o.x);
        let (y_lo, y_hi) = self.bound(|p| p.y, o.y);
        let ((x0, x1), (y0, y1)) = true_scale((x_lo, y_lo), (x_hi, y_hi), 0.1, pw, ph);
        let mut chart = ChartBuilder::on(area)
            .margin(VIEW_MARGIN)
            .x_label_area_size(VIEW_X_LABELS)
            .y_label_area_size(VIEW_Y_LABELS)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .x_desc("x [m]")
            .y_desc("y [m]")
            .x_label_formatter(&|v| tick_label(*v, x1 - x0))
            .y_label_formatter(&|v| tick_label(*v, y1 - y0))
            .light_line_style(BLACK.mix(0.05))
            .draw()?;
        let [nx, ny] = self.normal;
        let reach = (x1 - x0) + (y1 - y0);
        chart
            .draw_series(DashedLineSeries::new(
                [
                    (o.x - ny * reach, o.y + nx * reach),
                    (o.x + ny * reach, o.y - nx * reach),
                ],
                8,
                5,
                BLACK.stroke_width(2),
            ))?
            .label("the edge (front plane beyond it)")
            .legend(|(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new([(0, 0), (7, 0)], BLACK.stroke_width(2))
                    + PathElement::new([(12, 0), (20, 0)], BLACK.stroke_width(2))
            });
        for (i, (t, b)) in self.bodies.iter().enumerate() {
            let c = self.colour(i);
            chart
                .draw_series(LineSeries::new(
                    b.iter().map(|p| (p.x, p.y)),
                    c.stroke_width(3),
                ))?
                .label(format!("t = {t:.0} s"))
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(3)));
            chart.draw_series(
                b.iter()
                    .step_by(2)
                    .skip(1)
                    .map(|p| Circle::new((p.x, p.y), 3, c.filled())),
            )?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .border_style(BLACK)
            .background_style(WHITE.mix(0.85))
            .draw()?;
        Ok(())
    }

    /// The side view: distance along the edge's normal and z, over the
    /// terrain's profile under the robot's middle.
    fn draw_side(
        &self,
        area: &Area<'_>,
        g: &Geometry,
        front: &FrontPlane<f64>,
        (pw, ph): (f64, f64),
    ) -> Res {
        let o = front.origin;
        let (s_lo, s_hi) = self.bound(|p| self.along(p), 0.0);
        let (z_lo, z_hi) = self.bound(|p| p.z, 0.0);
        let z_lo = z_lo.min(o.z).min(0.0) - g.wheel_radius;
        let z_hi = z_hi.max(o.z).max(0.0);
        let ((s0, s1), (z0, z1)) = true_scale((s_lo, z_lo), (s_hi, z_hi), 0.05, pw, ph);
        let mut chart = ChartBuilder::on(area)
            .margin(VIEW_MARGIN)
            .x_label_area_size(VIEW_X_LABELS)
            .y_label_area_size(VIEW_Y_LABELS)
            .build_cartesian_2d(s0..s1, z0..z1)?;
        chart
            .configure_mesh()
            .x_desc("distance along the edge's normal from the edge [m] (front plane: > 0)")
            .y_desc("z [m]")
            .x_label_formatter(&|v| tick_label(*v, s1 - s0))
            .y_label_formatter(&|v| tick_label(*v, z1 - z0))
            .light_line_style(BLACK.mix(0.05))
            .draw()?;
        let (c_lo, c_hi) = self.bound(|p| self.across(p), 0.0);
        let lateral = 0.5 * (c_lo + c_hi);
        let [nx, ny] = self.normal;
        let ground = |s: f64| {
            let (x, y) = (o.x + nx * s - ny * lateral, o.y + ny * s + nx * lateral);
            if s >= 0.0 {
                front.height_above(x, y)
            } else {
                0.0
            }
        };
        let profile = [(s0, 0.0), (0.0, 0.0), (0.0, ground(0.0)), (s1, ground(s1))];
        let grey = BLACK.mix(0.6);
        chart
            .draw_series(LineSeries::new(profile, grey.stroke_width(2)))?
            .label("terrain under the robot's middle")
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], grey.stroke_width(2)));
        for (i, (_, b)) in self.bodies.iter().enumerate() {
            let c = self.colour(i);
            chart.draw_series(LineSeries::new(
                b.iter().map(|p| (self.along(p), p.z)),
                c.stroke_width(3),
            ))?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .border_style(BLACK)
            .background_style(WHITE.mix(0.85))
            .draw()?;
        Ok(())
    }
}

/// Every plot of a run into `dir`, each drawn under a temporary name and
/// renamed when complete.
pub fn all(
    dir: &Path,
    g: &Geometry,
    front: &FrontPlane<f64>,
    rows: &[Row],
    bars: &super::verdict::Bars,
) -> Res {
    let atomic = |name: &str, draw: &dyn Fn(&Path) -> Res| -> Res {
        let tmp = dir.join(format!("{name}.partial"));
        draw(&tmp)?;
        std::fs::rename(&tmp, dir.join(name))?;
        Ok(())
    };
    atomic("head_tracking.svg", &|p| head_tracking(p, rows))?;
    atomic("head_adaptive.svg", &|p| head_adaptive(p, rows))?;
    atomic("connection.svg", &|p| connection(p, rows))?;
    atomic("errors.svg", &|p| errors(p, rows))?;
    atomic("motion.svg", &|p| motion(p, g, front, rows, 7))?;
    atomic("joints.svg", &|p| super::plot_judged::joints(p, g, rows))?;
    atomic("support.svg", &|p| {
        super::plot_judged::support(p, g, rows, bars.support_margin)
    })?;
    atomic("clearance.svg", &|p| {
        super::plot_judged::clearance(p, g, front, rows, bars.clearance)
    })?;
    Ok(())
}

/// One row of the fault table's picture: its label and the smallest
/// clearance of each condition \[m\] (the worst over its noise sequences).
pub struct FaultBar {
    pub label: String,
    pub clearance: [f64; 2],
}

/// The fault table as a picture: per fault and size, the smallest
/// clearance of conditions 1 and 2 as horizontal bars, the kinematic bar
/// (-1 mm) dashed.
pub fn fault_table(path: &Path, bars: &[FaultBar]) -> Res {
    let n = bars.len();
    let root = SVGBackend::new(path, (1100, 80 + 26 * n as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let lowest = bars.iter().flat_map(|b| b.clearance).fold(-0.002, f64::min) * 1e3;
    let mut chart = ChartBuilder::on(&root)
        .margin(10)
        .caption(
            "Smallest clearance under each fault (condition 1 blue, condition 2 orange; bar -1 mm dashed)",
            ("sans-serif", 16),
        )
        .x_label_area_size(30)
        .y_label_area_size(430)
        .build_cartesian_2d((lowest * 1.05)..0.5, -0.5..(n as f64 - 0.5))?;
    let label_of = |y: &f64| {
        let i = y.round();
        if (y - i).abs() < 1e-9 && i >= 0.0 && (i as usize) < n {
            bars[n - 1 - i as usize].label.clone()
        } else {
            String::new()
        }
    };
    chart
        .configure_mesh()
        .x_desc("smallest clearance [mm]")
        .y_labels(n)
        .y_label_formatter(&label_of)
        .disable_y_mesh()
        .draw()?;
    let colours = [BLUE, RGBColor(230, 140, 0)];
    for (i, b) in bars.iter().enumerate() {
        let y = (n - 1 - i) as f64;
        for (k, c) in b.clearance.iter().enumerate() {
            let (y0, y1) = if k == 0 { (y, y + 0.38) } else { (y - 0.38, y) };
            chart.draw_series(std::iter::once(Rectangle::new(
                [(c * 1e3, y0), (0.0, y1)],
                colours[k].mix(0.8).filled(),
            )))?;
        }
    }
    chart.draw_series(DashedLineSeries::new(
        [(-1.0, -0.5), (-1.0, n as f64 - 0.5)],
        5,
        4,
        RED.stroke_width(1),
    ))?;
    root.present()?;
    Ok(())
}

const ESTIMATE: Labels = Labels {
    target: "reported 1 sigma (latest)",
    measured: "error of the estimate in use",
    robust: true,
};

/// The terrain estimate against time: the error of the terrain the
/// controller uses (the told one's until an estimate is given) beside the
/// uncertainty the estimator reports; phase switches marked.
pub fn estimate(path: &Path, rows: &[super::sensing::EstimateRow]) -> Res {
    type Pick = fn(&super::sensing::EstimateError) -> f64;
    type Sigma = fn(&estimator::Uncertainty) -> Option<f64>;
    let panel =
        |title: &'static str, unit: &'static str, scale: f64, err: Pick, sigma: Sigma| Panel {
            title,
            unit,
            measured: rows
                .iter()
                .filter(|r| r.latest.is_some() || r.given)
                .map(|r| (r.t, err(&r.in_use_error) * scale))
                .collect(),
            target: rows
                .iter()
                .filter_map(|r| r.latest.and_then(|l| sigma(&l.2)).map(|s| (r.t, s * scale)))
                .collect(),
        };
    let deg = 180.0 / std::f64::consts::PI;
    let panels = [
        panel(
            "front plane height at the edge",
            "mm",
            1e3,
            |e| e.height,
            |u| Some(u.height),
        ),
        panel("edge position", "mm", 1e3, |e| e.edge, |u| Some(u.edge)),
        panel("front plane tilt", "deg", deg, |e| e.tilt, |u| u.tilt),
        panel("edge direction", "deg", deg, |e| e.yaw, |u| Some(u.yaw)),
    ];
    let switches: Vec<f64> = rows
        .windows(2)
        .filter(|w| w[0].phase != w[1].phase)
        .map(|w| w[1].t)
        .collect();
    draw_labelled(
        path,
        "terrain estimate from the head's range sensor",
        &panels,
        &switches,
        &ESTIMATE,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 41.2: a run whose controller refused its first cycle logs no
    /// row; its plots are still drawn (the motion picture centred on the
    /// edge), not a panic in plotters.
    #[test]
    fn a_log_without_rows_still_draws_every_plot() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let g = Geometry::from_file(root.join("robots/paper.toml")).unwrap();
        let front = FrontPlane::new([0.595, 0.146, 0.097], [0.1, 0.0, 0.0]);
        let dir =
            std::env::temp_dir().join(format!("snakecross-plot-empty-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        all(
            &dir,
            &g,
            &front,
            &[],
            &crate::sim::verdict::Bars::kinematic(),
        )
        .unwrap();
        assert!(dir.join("motion.svg").is_file());
        std::fs::remove_dir_all(&dir).ok();
    }
}
