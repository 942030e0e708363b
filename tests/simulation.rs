//! The paper's experiments in the kinematic simulation, judged from the log
//! alone (metrics recomputed from the logged plant pose with the body model).
//!
//! The bars are the README's: head RMS under 5 mm and 1 degree after the head
//! adaptive motion, r within 1 mm and 0.5 degree before every switch, body
//! clearance above -1 mm, no joint beyond psi_lim, finite outputs.

use controller::Params;
use kinematics::frames::FrontPlane;
use snakecross::sim::log::{END_MARK, read};
use snakecross::sim::metrics::measure;
use snakecross::sim::run::{RunOptions, run};
use snakecross::sim::scenario::Scenario;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scenario(name: &str, out: &str) -> Scenario {
    let mut sc =
        Scenario::from_file(&root().join(format!("scenarios/{name}.toml")), &root()).unwrap();
    sc.output = std::env::temp_dir().join(format!("snakecross-sim-{}-{out}", std::process::id()));
    sc
}

/// The README's bars, from the log alone (clearance above `clearance_bar`).
fn crossing_meets_the_bars(name: &str, clearance_bar: Option<f64>) {
    let sc = scenario(name, name);
    let result = run(
        &sc,
        RunOptions {
            write: true,
            progress: false,
        },
    )
    .unwrap();
    assert_eq!(result.ended, "complete");
    // the log on disk is complete, and the figures are recomputed from it
    let (rows, end) = read(&sc.output.join("log.csv"), sc.setup.geometry.joints()).unwrap();
    assert_eq!(end.as_deref(), Some(END_MARK));
    assert_eq!(rows.len(), result.rows.len());
    let front = FrontPlane::new(sc.setup.terrain.p_front, sc.setup.terrain.theta_front);
    let m = measure(&sc.setup.geometry, &front, &rows, 5.0);
    assert!(m.all_finite, "{name}: non-finite values in the log");
    assert!(
        m.reached_front_at.is_some(),
        "{name}: the controller never reached the front plane"
    );
    assert!(
        m.all_on_front_at_end,
        "{name}: not every wheel rests on the front plane at the end"
    );
    assert!(
        m.tracking_rms < 5e-3,
        "{name}: head RMS error {} m",
        m.tracking_rms
    );
    assert!(
        m.heading_rms < 1f64.to_radians(),
        "{name}: heading RMS error {} rad",
        m.heading_rms
    );
    // after every switch, r is within 1 mm and 0.5 deg of r_d before the next switch
    for i in &m.intervals {
        assert!(
            i.distance_error < 1e-3 && i.angle_error < 0.5f64.to_radians(),
            "{name}: interval {:.1}-{:.1} s ends {:.2} mm, {:.3} deg off",
            i.t_start,
            i.t_end,
            i.distance_error * 1e3,
            i.angle_error.to_degrees()
        );
    }
    // two intervals (straddle, front-end transition) for every front-end wheel
    // while a wheel still rests on the rear plane
    let expected = 2 * (sc.setup.geometry.wheels - sc.setup.geometry.max_connection_wheels + 1);
    assert!(
        m.intervals.len() >= expected,
        "{name}: {} intervals, expected {expected}",
        m.intervals.len()
    );
    if let Some(bar) = clearance_bar {
        assert!(
            m.min_clearance > bar,
            "{name}: clearance {} m at t = {}",
            m.min_clearance,
            m.min_clearance_t
        );
    }
    // statically safe: the centre of mass 10 mm inside the loaded wheels' support
    assert!(
        m.min_support_margin >= 0.010 && m.tipping_cycles == 0,
        "{name}: support margin {} m at t = {}",
        m.min_support_margin,
        m.min_support_margin_t
    );
    assert!(
        m.max_joint_angle <= sc.setup.geometry.joint_limit + 1e-9,
        "{name}: joint beyond psi_lim: {}",
        m.max_joint_angle
    );
    assert!(m.max_joint_rate <= sc.setup.geometry.joint_speed_limit + 1e-9);
    std::fs::remove_dir_all(&sc.output).ok();
}

#[test]
fn condition_1_crosses_and_meets_every_bar() {
    crossing_meets_the_bars("condition1", Some(-1e-3));
}

#[test]
fn condition_2_crosses_and_meets_every_bar() {
    crossing_meets_the_bars("condition2", Some(-1e-3));
}

/// The seven-wheel robot crosses its step with the support governor and
/// meets every bar, its centre of mass 10 mm inside the support throughout.
#[test]
fn the_seven_wheel_robot_crosses_its_step_and_meets_every_bar() {
    crossing_meets_the_bars("n7_step", Some(-1e-3));
}

/// Without the support governor the seven-wheel robot does not keep its
/// centre of mass over its wheels: while wheel 1 is still before the edge its
/// front (links 1-6 and wheel pairs 1-3) hangs from wheel 3, and following
/// (46) sideways tips it over wheel 3 until the head link lands on the step.
/// The plant must say so, and the summary does.
#[test]
fn without_the_support_governor_the_seven_wheel_robot_tips_and_the_plant_reports_it() {
    let mut sc = scenario("n7_step", "n7_step_ungoverned");
    sc.setup.params.margin_go = -1.0;
    sc.setup.params.margin_stop = -1.0;
    let result = run(&sc, RunOptions::default()).unwrap();
    let m = &result.metrics;
    assert!(m.tipped_cycles > 0, "the kinematic plant did not tip it");
    assert!(
        (20.0..30.0).contains(&m.first_tip_t),
        "tipped at {}",
        m.first_tip_t
    );
    assert!(m.summary(&sc.setup.geometry).contains("TIPPED"));
    // the rows say which cycles
    assert!(result.rows.iter().any(|r| r.plant.tipped));
}

#[test]
fn an_oblique_rolled_edge_is_crossed_and_meets_every_bar() {
    crossing_meets_the_bars("oblique", Some(-1e-3));
}

#[test]
fn a_step_down_is_descended_and_meets_every_bar() {
    crossing_meets_the_bars("step_down", Some(-1e-3));
}

#[test]
fn the_log_is_recomputable_the_controller_agrees_with_the_body_model() {
    // r logged by the controller (from generated code) equals r recomputed from
    // the logged pose with the body model, at every straddling cycle
    let sc = scenario("condition1", "c1b");
    let result = run(
        &sc,
        RunOptions {
            write: false,
            progress: false,
        },
    )
    .unwrap();
    let g = &sc.setup.geometry;
    let mut checked = 0;
    for row in result
        .rows
        .iter()
        .filter(|r| r.status.phase == controller::Phase::Straddle && r.status.r.len > 0)
    {
        let body = kinematics::body::from_head(
            g,
            nalgebra::Vector3::from(row.measurement.head_position),
            nalgebra::Matrix3::from_row_slice(&row.measurement.head_frame),
            &row.measurement.psi,
        );
        // The controller measures r through w_f, assuming the front-plane part
        // lies flat on the front plane (its wheels at r_w, its pitch joints at
        // zero). Where that premise holds, its r is the true r.
        let w = body.wheel(row.status.i_re);
        let front = FrontPlane::new(sc.setup.terrain.p_front, sc.setup.terrain.theta_front);
        let tilt = body
            .frame(2 * row.status.i_fe)
            .column(2)
            .dot(&front.normal())
            .clamp(-1.0, 1.0)
            .acos();
        let flat = (front.height_of(body.wheel(row.status.i_fe)) - g.wheel_radius).abs() < 1e-4
            && tilt < 1e-4;
        if flat {
            assert!(
                (w.z - row.status.r.values[0]).abs() < 2e-4,
                "t = {}: d {} vs {}",
                row.t,
                w.z,
                row.status.r.values[0]
            );
            assert!(
                (body.axle(row.status.i_re).z.asin() - row.status.r.values[1]).abs() < 5e-4,
                "t = {}: a_phi",
                row.t
            );
            checked += 1;
        }
    }
    assert!(checked > 20, "only {checked} cycles checked");
}

#[test]
fn bad_scenario_files_name_the_file_the_field_and_the_reason() {
    let good = std::fs::read_to_string(root().join("scenarios/condition1.toml")).unwrap();
    let cases = [
        (
            good.replace("dt = 0.2 ", "dt = -0.2 "),
            "controller.dt",
            "must be in [0.001, 1] s, found -0.2",
        ),
        (
            good.replace("k_v = 3.0 ", "k_vv = 3.0 "),
            "controller.k_vv",
            "unknown field",
        ),
        (
            good.replace("n_c_max = 4 ", "n_c_max = 5 "),
            "controller.n_c_max",
            "max_connection_wheels",
        ),
        (
            good.replace(
                "theta_front = [-0.107, 0.0, 0.0]",
                "theta_front = [-1.4, 0.0, 0.0]",
            ),
            "terrain.theta_front",
            "vertical",
        ),
        (
            good.replace(
                "robot = \"robots/paper.toml\"",
                "robot = \"robots/nope.toml\"",
            ),
            "robot",
            "cannot read",
        ),
        (
            good.replace("substeps = 10 ", ""),
            "simulation.substeps",
            "missing field",
        ),
        (
            format!("{good}\n[faults]\nservo_error = 1.5\n"),
            "faults.servo_error",
            "must be in (-1, 1), found 1.5",
        ),
        (
            format!("{good}\n[faults]\njoint_noise = -0.01\n"),
            "faults.joint_noise",
            "must be in [0, 1] rad, found -0.01",
        ),
        (
            good.replace("# head_feedback = 0.0 ", "head_feedback = 1.5 "),
            "controller.head_feedback",
            "[0, 1]",
        ),
        (
            good.replace("# joint_filter = 1.0 ", "joint_filter = 0.0 "),
            "controller.joint_filter",
            "(0, 1]",
        ),
    ];
    for (text, field, reason) in cases {
        let e = Scenario::from_toml(&text, "scenarios/bad.toml", &root()).unwrap_err();
        assert_eq!(e.file, "scenarios/bad.toml");
        assert_eq!(e.key.as_deref(), Some(field), "{e}");
        assert!(e.to_string().contains(reason), "{e}");
    }
    let _ = Path::new("");
}

#[test]
fn a_slipping_wheel_is_injected_and_the_crossing_survives_it() {
    let mut sc = scenario("condition1", "slip");
    sc.faults.slip_wheel = 8;
    sc.faults.slip_start = 150.0;
    sc.faults.slip_duration = 5.0;
    sc.faults.slip_speed = 0.005;
    let slipped = run(
        &sc,
        RunOptions {
            write: false,
            progress: false,
        },
    )
    .unwrap();
    let clean = run(
        &scenario("condition1", "clean"),
        RunOptions {
            write: false,
            progress: false,
        },
    )
    .unwrap();
    // the fault really acts: during the slip window at least half the
    // injected speed shows up as skid of a loaded wheel (the body around the
    // slipping wheel gives way a little), several times the clean run's
    let skid = |r: &snakecross::sim::run::RunResult| {
        r.rows
            .iter()
            .filter(|x| x.t >= 150.0 && x.t < 155.0)
            .map(|x| x.plant.skid)
            .fold(0.0, f64::max)
    };
    assert!(
        skid(&slipped) > 0.5 * sc.faults.slip_speed && skid(&slipped) > 3.0 * skid(&clean),
        "{} vs {}",
        skid(&slipped),
        skid(&clean)
    );
    assert!(slipped.metrics.reached_front_at.is_some() && slipped.metrics.all_on_front_at_end);
    assert!(slipped.metrics.all_finite);
}

/// Smallest clearance of each of `sequences` noise sequences (the README's
/// noise: 1 mm / 0.5 deg on the head pose, 0.5 deg on every encoder) under
/// the noise counter-measures, with the head height feedback `head_feedback`;
/// every run must cross with finite commands.
fn noisy_clearances(name: &str, sequences: u64, head_feedback: f64) -> Vec<f64> {
    (1..=sequences)
        .map(|seed| {
            let mut sc = scenario(name, "noise");
            sc.faults.head_position_noise = 0.001;
            sc.faults.head_angle_noise = 0.5f64.to_radians();
            sc.faults.joint_noise = 0.5f64.to_radians();
            sc.faults.seed = seed;
            sc.setup.params = Params {
                head_feedback,
                ..sc.setup.params.with_noise_counter_measures()
            };
            let r = run(
                &sc,
                RunOptions {
                    write: false,
                    progress: false,
                },
            )
            .unwrap();
            assert_eq!(r.ended, "complete", "{name}, seed {seed}");
            assert!(r.metrics.all_finite, "{name}, seed {seed}");
            assert!(
                r.metrics.reached_front_at.is_some() && r.metrics.all_on_front_at_end,
                "{name}, seed {seed}: did not cross"
            );
            r.metrics.min_clearance
        })
        .collect()
}

fn worst(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::INFINITY, f64::min)
}

/// Under the README's noise (1 mm / 0.5 deg on the head pose, 0.5 deg on the
/// encoders), eight noise sequences each, every counter-measure on (observer
/// 0.005, pitch-hold deadband, 5 s warm-up, head height feedback 0.1): both
/// paper conditions started at the edge cross within the clean runs' -1 mm,
/// and the head height feedback is what keeps them there (without it both
/// go deeper; docs/faults.md has the figures).
#[test]
fn under_measurement_noise_both_conditions_cross_without_penetration() {
    for name in ["condition1_edge", "condition2_edge"] {
        let with = noisy_clearances(name, 8, 0.1);
        let without = noisy_clearances(name, 8, 0.0);
        assert!(worst(&with) > -0.001, "{name}: {with:?}");
        assert!(
            worst(&with) > worst(&without),
            "{name}: with {with:?}, without {without:?}"
        );
    }
}

/// The same noise on both conditions from rest 1 m before the edge: they
/// cross within -1 mm.
#[test]
fn under_measurement_noise_both_conditions_cross_from_rest() {
    for name in ["condition1", "condition2"] {
        let clearances = noisy_clearances(name, 8, 0.1);
        assert!(worst(&clearances) > -0.001, "{name}: {clearances:?}");
    }
}

/// `Params::condition1()` is condition1.toml's `[controller]` table, so the
/// Rust API and the scenario file cannot drift apart.
#[test]
fn params_condition1_is_the_scenario_files_controller_table() {
    let sc = scenario("condition1", "params");
    assert_eq!(sc.setup.params, Params::condition1());
}

/// A start the robot cannot be in is refused before anything runs, naming
/// the key and what is wrong: condition 1 with the head 10.5 cm past the
/// edge puts the head link 96.6 mm into the step (its top is 9.7 cm up).
#[test]
fn a_start_inside_the_step_is_refused_before_the_run() {
    let text = std::fs::read_to_string(root().join("scenarios/condition1.toml"))
        .unwrap()
        .replace("head = [-0.405, 0.146]", "head = [0.70, 0.146]");
    let err = Scenario::from_toml(&text, "inside.toml", &root()).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.starts_with("inside.toml: field `initial.head`"),
        "{msg}"
    );
    assert!(msg.contains("link 1 lies 96.6 mm inside the step"), "{msg}");
    // the same robot 1 m before the edge is the scenario itself
    assert!(Scenario::from_file(&root().join("scenarios/condition1.toml"), &root()).is_ok());
}

/// A stalled servo (`[faults]` `stall_joint`): joint 4 holds its angle
/// from 140 s for 1 s whatever it is commanded, and moves again after; the
/// other joints move on meanwhile.
#[test]
fn a_stalled_servo_holds_its_joint_for_the_stall_and_only_then() {
    let mut sc = scenario("condition1", "stall");
    sc.faults.stall_joint = 4;
    sc.faults.stall_start = 140.0;
    sc.faults.stall_duration = 1.0;
    let result = run(&sc, RunOptions::default()).unwrap();
    let psi = |t: f64, j: usize| {
        let row = result.rows.iter().find(|r| (r.t - t).abs() < 1e-9).unwrap();
        row.measurement.psi[j - 1]
    };
    let stalled = |j: usize| (psi(140.0, j) - psi(141.0, j)).abs();
    assert_eq!(stalled(4), 0.0);
    assert!(stalled(3) > 1e-4, "the other joints stood still too");
    // commanded through the stall: it moves once the stall ends
    assert!((psi(141.0, 4) - psi(143.0, 4)).abs() > 1e-5);
}
