//! `faults`: both paper conditions under each injected fault and size; prints
//! the README's fault table.

use anyhow::Result;
use snakecross::sim::faults::Faults;
use snakecross::sim::run::{RunOptions, run};
use snakecross::sim::scenario::Scenario;
use std::path::Path;

/// The faults of the table: a name, a size, the fault, and the gain of the
/// controller's joint-angle observer (1: off).
pub fn cases() -> Vec<(&'static str, String, Faults, f64)> {
    let deg = std::f64::consts::PI / 180.0;
    let mut v = vec![("none", "-".to_string(), Faults::default(), 1.0)];
    for (p, a, j, filter) in [
        (0.001, 0.5, 0.5, 1.0),
        (0.001, 0.5, 0.5, 0.03),
        (0.002, 1.0, 1.0, 1.0),
        (0.002, 1.0, 1.0, 0.03),
    ] {
        let name = if filter < 1.0 {
            "noise, joint observer 0.03"
        } else {
            "noise: head pose, encoders"
        };
        let faults = Faults {
            head_position_noise: p,
            head_angle_noise: a * deg,
            joint_noise: j * deg,
            seed: 1,
            ..Faults::default()
        };
        v.push((
            name,
            format!("{} mm, {a} deg; {j} deg", p * 1e3),
            faults,
            filter,
        ));
    }
    let delay = Faults {
        delay_cycles: 1,
        ..Faults::default()
    };
    v.push(("measurement delay", "1 cycle".into(), delay, 1.0));
    for (d, a) in [(0.003, 0.2), (0.005, 0.5)] {
        v.push((
            "terrain estimate off",
            format!("p_front {} mm, theta_front {a} deg", d * 1e3),
            Faults {
                p_front_error: [d, -d, d],
                theta_front_error: [a * deg, -a * deg, a * deg],
                ..Faults::default()
            },
            1.0,
        ));
    }
    for (wheel, speed) in [(6, 0.005), (8, 0.01)] {
        v.push((
            "wheel slips sideways",
            format!("wheel {wheel}, {} mm/s for 5 s at t = 50 s", speed * 1e3),
            Faults {
                slip_wheel: wheel,
                slip_start: 50.0,
                slip_duration: 5.0,
                slip_speed: speed,
                ..Faults::default()
            },
            1.0,
        ));
    }
    v
}

pub fn run_table(root: &Path) -> Result<()> {
    println!(
        "| fault | size | condition | crosses | head RMS | worst r at a switch | smallest clearance | finite |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- |");
    for (name, size, faults, filter) in cases() {
        for cond in ["condition1", "condition2"] {
            let mut sc = Scenario::from_file(&root.join(format!("scenarios/{cond}.toml")), root)?;
            sc.faults = faults.clone();
            sc.params.joint_filter = filter;
            let r = run(&sc, RunOptions::default())?;
            let m = &r.metrics;
            let (d, a) = m.intervals.iter().fold((0.0f64, 0.0f64), |(d, a), i| {
                (d.max(i.distance_error), a.max(i.angle_error))
            });
            println!(
                "| {name} | {size} | {cond} | {} | {:.2} mm | {:.2} mm, {:.2} deg | {:.2} mm | {} |",
                if m.reached_front_at.is_some() && m.all_on_front_at_end {
                    "yes"
                } else {
                    "**no**"
                },
                m.tracking_rms * 1e3,
                d * 1e3,
                a.to_degrees(),
                m.min_clearance * 1e3,
                if m.all_finite && r.ended == "complete" {
                    "yes"
                } else {
                    "**no**"
                },
            );
        }
    }
    Ok(())
}
