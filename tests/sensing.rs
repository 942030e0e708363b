//! The robot measuring the terrain: the range sensor against hand-placed
//! terrains, the estimator on its scans, and the paper's conditions and the
//! step down crossed from rest with no terrain given.

mod common;

use controller::{Phase, Terrain};
use estimator::Seen;
use kinematics::frames::{FrontPlane, rot_z};
use nalgebra::{Matrix3, Vector3};
use snakecross::estimating::Estimating;
use snakecross::sensor::SensorConfig;
use snakecross::sim::range_sensor::RangeSensor;
use snakecross::sim::run::{RunOptions, RunResult, run};
use snakecross::sim::scenario::Scenario;
use snakecross::sim::sensing::{EstimateError, EstimateRow, error_of};
use snakecross::sim::sweep::{Case, Family};
use snakecross::sim::verdict::judge;
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scenario(name: &str) -> Scenario {
    let mut sc =
        Scenario::from_file(&root().join(format!("scenarios/{name}.toml")), &root()).unwrap();
    sc.output =
        std::env::temp_dir().join(format!("snakecross-sensing-{}-{name}", std::process::id()));
    sc
}

/// The head link's frame of a level head with heading `theta` (its x axis rearward).
fn level_head(theta: f64) -> Matrix3<f64> {
    rot_z(theta)
}

/// A fresh estimator for `sensor`, told a level terrain at the origin (a
/// placeholder: these tests read only the estimates), and
/// the sensor's reader.
fn told_nothing(sensor: &SensorConfig) -> (Estimating, RangeSensor) {
    let told = Terrain {
        p_front: [0.0; 3],
        theta_front: [0.0; 3],
    };
    (
        Estimating::new(sensor, told),
        RangeSensor::new(sensor.clone()),
    )
}

/// Scans of `sensor` from level heads moving toward the edge along `path`,
/// read by a fresh estimator; its estimate seen from the last head.
fn estimate_along(
    sensor: &SensorConfig,
    truth: &FrontPlane<f64>,
    path: impl Iterator<Item = (Vector3<f64>, f64)>,
) -> (Option<estimator::Estimate>, Vector3<f64>) {
    let (mut est, mut reader) = told_nothing(sensor);
    let mut last = Vector3::zeros();
    for (head, theta) in path {
        let r1 = level_head(theta);
        est.add_scan(&head, &r1, &reader.read(truth, &head, &r1));
        last = head;
    }
    est.update([last.x, last.y]);
    (est.latest().copied(), last)
}

/// The bar on an estimate: within 3 mm (height, edge) and 0.3 deg
/// (tilt, yaw) of the truth.
fn assert_within_the_bars(e: &EstimateError) {
    assert!(e.height.abs() < 0.003 && e.edge < 0.003, "{e:?}");
    assert!(
        e.tilt.to_degrees() < 0.3 && e.yaw.to_degrees().abs() < 0.3,
        "{e:?}"
    );
}

fn sensor_of(scenario: &str) -> SensorConfig {
    self::scenario(scenario).setup.sensor.unwrap()
}

/// A head 2.9 cm up, heading +x (theta = pi), from `from` to `to` metres
/// before the edge at x = 1, swinging `swing` sideways as it goes.
fn approach(from: f64, to: f64, swing: f64) -> impl Iterator<Item = (Vector3<f64>, f64)> {
    let steps = 200;
    (0..=steps).map(move |i| {
        let s = i as f64 / steps as f64;
        let x = 1.0 - (from + (to - from) * s);
        let y = swing * (std::f64::consts::TAU * 2.0 * s).sin();
        (Vector3::new(x, y, 0.029), std::f64::consts::PI)
    })
}

#[test]
fn the_sensor_reads_the_true_range_where_the_geometry_says() {
    // a noiseless level fan from 5.9 cm up meets a riser 1 m ahead at its
    // centre ray, and a fan 30 deg down meets the rear plane at 0.118 m
    let mut sensor = sensor_of("condition1_sensed");
    sensor.range_noise = 0.0;
    sensor.dropout = 0.0;
    sensor.fan.truncate(1);
    sensor.fan[0].tilt = 0.0;
    sensor.fan[0].rays = 3;
    let truth = FrontPlane::new([1.0, 0.0, 0.1], [0.0, 0.0, 0.0]);
    let head = Vector3::new(0.0, 0.0, 0.029);
    let ranges =
        RangeSensor::new(sensor.clone()).read(&truth, &head, &level_head(std::f64::consts::PI));
    assert!((ranges[0][1] - 1.0).abs() < 1e-12, "{:?}", ranges[0]);
    sensor.fan[0].tilt = 30f64.to_radians();
    let ranges = RangeSensor::new(sensor).read(&truth, &head, &level_head(std::f64::consts::PI));
    let expected = 0.059 / 30f64.to_radians().sin();
    assert!((ranges[0][1] - expected).abs() < 1e-12);
}

#[test]
fn dropouts_and_no_returns_read_as_a_real_scanner_gives_them() {
    let mut sensor = sensor_of("condition1_sensed");
    sensor.dropout = 0.1;
    let truth = FrontPlane::new([1.0, 0.0, 0.1], [0.0, 0.0, 0.0]);
    let head = Vector3::new(0.0, 0.0, 0.029);
    let mut reader = RangeSensor::new(sensor.clone());
    let (mut lost, mut open, mut total) = (0, 0, 0);
    for _ in 0..50 {
        for fan in reader.read(&truth, &head, &level_head(std::f64::consts::PI)) {
            total += fan.len();
            lost += fan.iter().filter(|r| r.is_nan()).count();
            open += fan.iter().filter(|&&r| r == sensor.range_max).count();
        }
    }
    let share = lost as f64 / total as f64;
    assert!((share - 0.1).abs() < 0.01, "dropout share {share}");
    // the upright fan's rays above the step's top meet nothing within range
    assert!(open > 0);
}

#[test]
fn the_estimate_of_a_rolled_step_up_from_its_riser_and_top_is_within_the_bars() {
    // condition 1's step, its edge yawed, seen while approaching from 1 m to
    // 5 cm before it, swinging 15 cm sideways: the front plane out of sight,
    // the edge from the riser and its top (the roll comes from the top's
    // height along the edge, so from how far sideways the sensor saw it)
    let sensor = sensor_of("condition1_sensed");
    let truth_terrain = Terrain {
        p_front: [1.0, 0.0, 0.097],
        theta_front: [-0.107, 0.0, 0.2],
    };
    let truth = FrontPlane::new(truth_terrain.p_front, truth_terrain.theta_front);
    let (est, head) = estimate_along(&sensor, &truth, approach(1.0, 0.05, 0.15));
    let est = est.expect("an estimate");
    assert_eq!(est.seen, Seen::RiserTop);
    let e = error_of(&est.terrain, &truth, &head);
    assert_within_the_bars(&e);
}

#[test]
fn a_head_waiting_at_a_rolled_steps_riser_keeps_the_roll_its_approach_saw() {
    // the approach of the test above, then the head held 5 cm before the
    // edge, swinging 1 cm, for 3000 scans (more tops than the estimator
    // keeps): the waiting head reads its tops from the centimetre of edge
    // in front of it, and the roll must still come from the whole stretch
    // the approach saw
    let sensor = sensor_of("condition1_sensed");
    let truth = FrontPlane::new([1.0, 0.0, 0.097], [-0.107, 0.0, 0.2]);
    let waiting = (0..3000).map(|i| {
        let y = 0.01 * (i as f64 * 0.3).sin();
        (Vector3::new(0.95, y, 0.029), std::f64::consts::PI)
    });
    let (est, head) = estimate_along(&sensor, &truth, approach(1.0, 0.05, 0.15).chain(waiting));
    let est = est.expect("an estimate");
    assert_eq!(est.seen, Seen::RiserTop);
    let e = error_of(&est.terrain, &truth, &head);
    assert!(e.tilt.to_degrees() < 0.3, "{e:?}");
    assert!(e.height.abs() < 0.003 && e.edge < 0.003, "{e:?}");
}

#[test]
fn the_estimate_of_a_pitched_step_down_is_within_the_bars_and_its_reported_sigma() {
    let sensor = sensor_of("step_down_sensed");
    let truth_terrain = Terrain {
        p_front: [1.0, 0.0, -0.06],
        theta_front: [0.05, -0.08, -0.25],
    };
    let truth = FrontPlane::new(truth_terrain.p_front, truth_terrain.theta_front);
    // the head travels until it overhangs the lower plane by 10 cm
    let (est, head) = estimate_along(&sensor, &truth, approach(1.0, -0.1, 0.05));
    let est = est.expect("an estimate");
    assert_eq!(est.seen, Seen::StepDown);
    let e = error_of(&est.terrain, &truth, &head);
    assert_within_the_bars(&e);
    // the errors are within four of the reported standard deviations
    let s = est.sigma;
    assert!(e.height.abs() < 4.0 * s.height, "{e:?} {s:?}");
    assert!(e.tilt < 4.0 * s.tilt.unwrap(), "{e:?} {s:?}");
}

#[test]
fn the_reported_edge_sigma_of_a_step_down_matches_the_scatter_of_its_estimates() {
    // 40 approaches, each with its own sensor noise and swing: the edge's
    // errors against the reported sigmas (a Monte Carlo check)
    let truth = FrontPlane::new([1.0, 0.0, -0.06], [0.05, -0.08, -0.25]);
    let (mut yaw_sq, mut yaw_sigma, mut edge_sq, mut edge_sigma) = (0.0, 0.0, 0.0, 0.0);
    let draws = 40;
    for k in 0..draws {
        let mut sensor = sensor_of("step_down_sensed");
        sensor.seed = 100 + k;
        let swing = 0.02 + 0.001 * k as f64;
        let (est, head) = estimate_along(&sensor, &truth, approach(1.0, 0.05, swing));
        let est = est.expect("an estimate");
        let e = error_of(&est.terrain, &truth, &head);
        yaw_sq += e.yaw.powi(2);
        edge_sq += e.edge.powi(2);
        yaw_sigma += est.sigma.yaw;
        edge_sigma += est.sigma.edge;
    }
    let n = draws as f64;
    for (what, scatter, reported) in [
        ("yaw", (yaw_sq / n).sqrt(), yaw_sigma / n),
        ("edge", (edge_sq / n).sqrt(), edge_sigma / n),
    ] {
        assert!(
            scatter > 0.5 * reported && scatter < 1.5 * reported,
            "{what}: scatter {scatter}, reported {reported}"
        );
    }
}

/// Every terrain given to the controller along `path`, and the last
/// estimate, has its edge's direction within `deg`.
fn edge_direction_holds_along(
    sensor: &SensorConfig,
    truth: &FrontPlane<f64>,
    path: impl Iterator<Item = (Vector3<f64>, f64)>,
    deg: f64,
) {
    let (mut est, mut reader) = told_nothing(sensor);
    let mut last = Vector3::zeros();
    for (head, theta) in path {
        let r1 = level_head(theta);
        est.add_scan(&head, &r1, &reader.read(truth, &head, &r1));
        if let Some(terrain) = est.update([head.x, head.y]) {
            let err = error_of(&terrain, truth, &head);
            assert!(err.yaw.to_degrees().abs() < deg, "given: {err:?}");
        }
        last = head;
    }
    let e = est.latest().expect("an estimate");
    let err = error_of(&e.terrain, truth, &last);
    assert!(
        err.yaw.to_degrees().abs() < deg,
        "last, {:?}: {err:?}",
        e.seen
    );
}

#[test]
fn a_low_steps_top_seen_along_the_upright_fan_is_not_its_riser() {
    // a 3.7 cm step is below the sensor: the upright fan's rays meet its top
    // in a line along the fan, not across the edge (family run 19)
    let sensor = sensor_of("condition1_sensed");
    let truth = FrontPlane::new([1.0, 0.0, 0.037], [-0.02, -0.07, -0.06]);
    edge_direction_holds_along(&sensor, &truth, approach(1.0, 0.05, 0.05), 3.0);
}

#[test]
fn a_step_up_too_low_for_a_riser_between_its_planes_is_found_by_its_foot() {
    // 2.6 cm high: no riser point lies a tolerance (1.7 cm) above the rear
    // plane and below the front one; the edge is where the rear plane ends
    // at the riser's foot
    let sensor = sensor_of("condition1_sensed");
    let truth = FrontPlane::new([1.0, 0.0, 0.026], [0.03, -0.04, 0.15]);
    let (est, head) = estimate_along(&sensor, &truth, approach(1.0, 0.1, 0.1));
    let est = est.expect("an estimate");
    assert_eq!(est.seen, Seen::StepUp);
    let e = error_of(&est.terrain, &truth, &head);
    assert_within_the_bars(&e);
}

#[test]
fn a_step_down_whose_lower_plane_rises_sideways_is_no_step_up() {
    // rolled and pitched, the lower plane rises above the rear plane's
    // height beyond the edge: its points there are no riser (as in family run 64)
    let sensor = sensor_of("step_down_sensed");
    let truth = FrontPlane::new([1.0, 0.0, -0.042], [0.11, -0.12, -0.31]);
    edge_direction_holds_along(&sensor, &truth, approach(0.77, -0.1, 0.05), 3.0);
}

#[test]
fn nothing_is_estimated_from_the_rear_plane_alone() {
    // a step 3 m ahead is beyond the sensor's range: no estimate, not a guess
    let sensor = sensor_of("condition1_sensed");
    let truth = FrontPlane::new([4.0, 0.0, 0.1], [0.0, 0.0, 0.0]);
    let (est, _) = estimate_along(&sensor, &truth, approach(4.0, 3.5, 0.05));
    assert!(est.is_none());
}

/// A scenario run from rest with no terrain given: every bar holds, and at
/// the head adaptive motion's start the estimate in use is within 3 mm and
/// 0.3 deg of the truth.
fn crosses_measuring_the_terrain(name: &str) {
    let sc = scenario(name);
    let result = run(&sc, RunOptions::default()).unwrap();
    let verdict = judge(
        &result.metrics,
        &result.ended,
        &sc.bars,
        sc.setup.geometry.joint_limit,
    );
    assert!(verdict.passed(), "{name}: {}", verdict.text());
    let start = result
        .estimates
        .iter()
        .find(|r| r.phase == Phase::HeadAdaptive)
        .expect("the head adaptive motion starts");
    let e = start.in_use_error;
    assert!(e.height.abs() < 0.003 && e.edge < 0.003, "{name}: {e:?}");
    assert!(
        e.tilt.to_degrees() < 0.3 && e.yaw.to_degrees().abs() < 0.3,
        "{name}: {e:?}"
    );
    // the controller was told nothing more than a step ahead
    let told = sc.terrain_estimate();
    assert_eq!(told.p_front[2], 0.0);
    assert!(result.estimates.iter().any(|r| r.given));
}

#[test]
fn condition_1_crosses_from_rest_measuring_the_terrain() {
    crosses_measuring_the_terrain("condition1_sensed");
}

#[test]
fn condition_2_crosses_from_rest_measuring_the_terrain() {
    crosses_measuring_the_terrain("condition2_sensed");
}

#[test]
fn the_step_down_is_crossed_from_rest_measuring_the_terrain() {
    crosses_measuring_the_terrain("step_down_sensed");
}

#[test]
fn the_line_protocol_estimates_the_terrain_from_scans_as_the_simulation_does() {
    // the same scans, through the protocol and in process: the reply's
    // terrain is the in-process estimate in use, bit for bit, and it is the
    // measured step's, not the told one
    let sc = scenario("condition1_sensed");
    let sensor = sc.setup.sensor.clone().unwrap();
    let truth = FrontPlane::new(sc.setup.terrain.p_front, sc.setup.terrain.theta_front);
    let mut reader = RangeSensor::new(sensor.clone());
    let mut in_process = Estimating::new(&sensor, sc.setup.told());
    let r1 = level_head(sc.initial.heading);
    let mut input = String::new();
    for k in 0..150 {
        let head = Vector3::new(
            sc.initial.head[0] + 0.005 * k as f64,
            sc.initial.head[1] + 0.1 * (k as f64 / 20.0).sin(),
            sc.setup.geometry.wheel_radius,
        );
        let ranges = reader.read(&truth, &head, &r1);
        in_process.add_scan(&head, &r1, &ranges);
        in_process.update([head.x, head.y]);
        let scans: Vec<Vec<Vec<Option<f64>>>> = vec![
            ranges
                .iter()
                .map(|fan| fan.iter().map(|r| (!r.is_nan()).then_some(*r)).collect())
                .collect(),
        ];
        let line = serde_json::json!({
            "t": 0.2 * k as f64,
            "head_position": head.as_slice(),
            "head_axis": r1.column(0).as_slice(),
            "psi": sc.initial.psi,
            "head_frame": r1.transpose().as_slice(),
            "scans": scans,
        });
        input += &format!("{line}\n");
    }
    let mut output = Vec::new();
    snakecross::protocol::serve_setup(&sc.setup, input.as_bytes(), &mut output).unwrap();
    let last: serde_json::Value =
        serde_json::from_str(String::from_utf8(output).unwrap().lines().last().unwrap()).unwrap();
    let replied: Terrain =
        serde_json::from_value(last["terrain"].clone()).expect("a terrain in the reply");
    assert_eq!(replied, in_process.in_use());
    assert_ne!(replied, sc.setup.told());
    let e = error_of(&replied, &truth, &Vector3::new(0.5, 0.146, 0.0));
    assert!(e.height.abs() < 0.003 && e.edge < 0.003, "{e:?}");
}

#[test]
fn the_edge_point_given_stays_beside_the_head_on_a_rolled_edge() {
    // family run 36: 11 cm up, rolled 0.10; the edge's height falls to zero
    // 1.1 m to one side. The point of the edge the terrain is given at must
    // stay where the head crosses, or the step is taken for a step down.
    let sensor = sensor_of("condition1_sensed");
    let truth = FrontPlane::new([1.0, 0.0, 0.11], [0.10, 0.0, 0.02]);
    let (mut est, mut reader) = told_nothing(&sensor);
    let mut given = 0;
    for (head, theta) in approach(1.0, 0.05, 0.1) {
        let r1 = level_head(theta);
        est.add_scan(&head, &r1, &reader.read(&truth, &head, &r1));
        if let Some(t) = est.update([head.x, head.y]) {
            given += 1;
            let along = (t.p_front[1] - head.y).abs();
            assert!(
                along < 0.3,
                "p_front {:?} from the head {head:?}",
                t.p_front
            );
            // a point of the true front plane 11 cm up, not one near z = 0
            let [x, y, z] = t.p_front;
            assert!(
                (z - truth.height_above(x, y)).abs() < 0.01 && z > 0.08,
                "{z}"
            );
        }
    }
    assert!(given > 10, "{given} given");
}

#[test]
fn a_lower_plane_rising_through_the_rear_planes_height_keeps_its_tilt() {
    // family run 13: 7 cm down, the lower plane pitched to rise 12 cm per
    // metre away from the edge, so 58 cm beyond it at the rear plane's
    // height. The head creeps 1 mm per scan over the edge and 36 cm past it,
    // as the approach carries it, reading the band where that plane passes
    // z = 0 again and again: the band is the front plane's, not cut out of it.
    let sensor = sensor_of("step_down_sensed");
    let truth = FrontPlane::new([1.0, 0.0, -0.070], [0.0, -0.12, -0.26]);
    let (mut est, mut reader) = told_nothing(&sensor);
    let steps = 1100;
    let mut last = Vector3::zeros();
    for i in 0..=steps {
        let x = 0.26 + 1.1 * i as f64 / steps as f64;
        let head = Vector3::new(x, 0.0, 0.029);
        let r1 = level_head(std::f64::consts::PI);
        est.add_scan(&head, &r1, &reader.read(&truth, &head, &r1));
        est.update([head.x, head.y]);
        last = head;
    }
    let e = est.latest().expect("an estimate");
    assert_eq!(e.seen, Seen::StepDown);
    let err = error_of(&e.terrain, &truth, &last);
    assert!(
        err.height.abs() < 0.001 && err.tilt.to_degrees() < 0.1,
        "{err:?}"
    );
}

/// A family run of `families/paper_sensed.toml` on `case`'s terrain and
/// start, its outputs in a temporary folder named for `tag`.
fn family_run(case: &Case, tag: &str) -> RunResult {
    let family = Family::from_file(&root().join("families/paper_sensed.toml"), &root()).unwrap();
    let mut sc = family.scenario(0, case, &root()).unwrap();
    sc.output = std::env::temp_dir().join(format!("snakecross-{tag}-{}", std::process::id()));
    run(&sc, RunOptions::default()).unwrap()
}

/// The first estimate given to the controller in `result`.
fn first_given(result: &RunResult) -> &EstimateRow {
    result
        .estimates
        .iter()
        .find(|r| r.given)
        .expect("an estimate given")
}

/// The error of the terrain in use at the head adaptive motion's start.
fn error_at_head_adaptive_start(result: &RunResult) -> EstimateError {
    result
        .estimates
        .iter()
        .find(|r| r.phase == Phase::HeadAdaptive)
        .expect("a head adaptive motion")
        .in_use_error
}

/// The largest yaw error of the terrain given to the controller over a
/// family run on `case`'s terrain and start.
fn worst_yaw_given(case: Case) -> f64 {
    family_run(&case, &format!("sensing-{}", case.height))
        .estimates
        .iter()
        .filter(|r| r.given)
        .map(|r| r.in_use_error.yaw.abs())
        .fold(0.0, f64::max)
}

#[test]
fn an_edge_across_the_rear_planes_readings_is_not_given() {
    // family run 24: a fit that mixed surfaces put a step down's edge 73 deg
    // off, across the rear plane, with a sigma of 0.09 deg
    let case = Case {
        height: -0.0424,
        roll: 0.0425,
        pitch: 0.1166,
        edge_yaw: -0.0620,
        distance: 1.278,
        heading: -0.1127,
    };
    let worst = worst_yaw_given(case).to_degrees();
    assert!(worst < 1.0, "{worst} deg");
}

#[test]
fn a_lower_plane_rising_out_of_the_rear_planes_band_has_no_riser_foot() {
    // family run 10: rolled and pitched, the lower plane of a step down
    // climbs out of the tolerance of z = 0 beyond the edge; where its points
    // leave that band is no step up's edge (it was taken for one, 45 deg off)
    let case = Case {
        height: -0.0413,
        roll: -0.1298,
        pitch: -0.1254,
        edge_yaw: 0.2407,
        distance: 1.428,
        heading: 0.2861,
    };
    let worst = worst_yaw_given(case).to_degrees();
    assert!(worst < 1.0, "{worst} deg");
}

#[test]
fn an_estimate_short_of_the_bars_is_given_once_its_edge_is_near() {
    // family run 38: the front plane is rolled so that, where the robot meets
    // it, the step is one down; its edge's yaw sigma stays near 0.45 deg to
    // the end (the bar is 0.3 deg), so on the bars alone nothing was given
    // and the robot drove over the edge without a head adaptive motion
    let case = Case {
        height: 0.0495,
        roll: 0.1062,
        pitch: 0.0780,
        edge_yaw: -0.2516,
        distance: 0.966,
        heading: -0.2579,
    };
    let result = family_run(&case, "near");
    let first = first_given(&result);
    let (_, _, sigma) = first.latest.expect("the estimate given");
    let bar = 0.3f64.to_radians();
    assert!(sigma.yaw > bar && sigma.yaw <= 3.0 * bar, "{sigma:?}");
    let err = first.in_use_error;
    assert!(err.yaw.abs() < 3.0 * bar && err.edge < 0.009, "{err:?}");
    assert!(
        result
            .rows
            .iter()
            .any(|r| r.status.phase == Phase::HeadAdaptive),
        "no head adaptive motion"
    );
}

#[test]
fn a_first_estimate_far_off_gives_way_to_the_good_ones_before_the_head_adaptive_motion() {
    // family run 117: 5 cm down, the lower plane pitched to rise 12.5 cm per
    // metre away from the edge. From 1.25 m away its far part, above the
    // rear plane, reads as a riser's top: that first estimate, given at 15 s,
    // is 86 mm and 18 deg off. The good step-down estimates meet the bars
    // only now and then; the one in use must still reach them.
    let case = Case {
        height: -0.0505,
        roll: 0.0460,
        pitch: -0.1254,
        edge_yaw: 0.0240,
        distance: 1.256,
        heading: -0.0913,
    };
    let result = family_run(&case, "far");
    let first = first_given(&result);
    assert!(
        first.in_use_error.height.abs() > 0.03,
        "{:?}",
        first.in_use_error
    );
    let err = error_at_head_adaptive_start(&result);
    let bar = 0.3f64.to_radians();
    assert!(
        err.height.abs() < 0.003 && err.edge < 0.003 && err.tilt < bar && err.yaw.abs() < bar,
        "{err:?}"
    );
}

#[test]
fn a_risers_top_gives_way_to_the_front_plane_seen_under_the_head() {
    // family run 179: 3.9 cm down, rolled -0.127 and pitched 0.088, met 16
    // deg off the edge's normal. Where the robot first sees the edge the
    // lower plane has risen above the rear plane: a riser and its top are
    // given, the front plane's tilt across the edge taken as zero (5.1 deg
    // off). The front plane, seen later, meets that riser below the rear
    // plane at `p_front` (0.65 m along the edge, where the first estimate
    // was given): no step there, and nothing was given until the head
    // adaptive motion. Under the head it is the step up the robot meets.
    // The drawn case itself: rounded to the table's four decimals, the
    // front plane is not seen to make a step under the head either before
    // the head adaptive motion (docs/sensing.md).
    let family = Family::from_file(&root().join("families/paper_sensed.toml"), &root()).unwrap();
    let result = family_run(&family.cases[178], "top");
    let first = first_given(&result);
    assert!(
        matches!(first.latest, Some((Seen::RiserTop, _, _))),
        "{:?}",
        first.latest
    );
    let bar = 0.3f64.to_radians();
    assert!(
        first.in_use_error.tilt > 10.0 * bar,
        "{:?}",
        first.in_use_error
    );
    let err = error_at_head_adaptive_start(&result);
    assert!(err.tilt < bar && err.height.abs() < 0.003, "{err:?}");
}

/// A line the controller refuses changes nothing (issue 41, item 1): the
/// same valid lines, with a refused line before each (its time gone back,
/// carrying the scans of another step and a terrain of its own), get
/// replies equal to those without, field for field. Before the fix the
/// refused lines' scans and terrain were applied before the refusal.
#[test]
fn a_refused_protocol_line_changes_nothing() {
    let sc = scenario("condition1_sensed");
    let sensor = sc.setup.sensor.clone().unwrap();
    let truth = FrontPlane::new(sc.setup.terrain.p_front, sc.setup.terrain.theta_front);
    let other = FrontPlane::new([0.3, 0.0, 0.04], [0.1, 0.05, 0.3]);
    let mut reader = RangeSensor::new(sensor.clone());
    let r1 = level_head(sc.initial.heading);
    let scans_of = |reader: &mut RangeSensor, plane: &FrontPlane<f64>, head: &Vector3<f64>| {
        let ranges = reader.read(plane, head, &r1);
        vec![
            ranges
                .iter()
                .map(|fan| fan.iter().map(|r| (!r.is_nan()).then_some(*r)).collect())
                .collect::<Vec<Vec<Option<f64>>>>(),
        ]
    };
    let (mut valid, mut interleaved) = (String::new(), String::new());
    for k in 0..150 {
        let head = Vector3::new(
            sc.initial.head[0] + 0.005 * k as f64,
            sc.initial.head[1] + 0.1 * (k as f64 / 20.0).sin(),
            sc.setup.geometry.wheel_radius,
        );
        let line = |t: f64, scans: &Vec<Vec<Vec<Option<f64>>>>| {
            serde_json::json!({
                "t": t,
                "head_position": head.as_slice(),
                "head_axis": r1.column(0).as_slice(),
                "psi": sc.initial.psi,
                "head_frame": r1.transpose().as_slice(),
                "scans": scans,
            })
        };
        let good = line(0.2 * k as f64, &scans_of(&mut reader, &truth, &head));
        valid += &format!("{good}\n");
        if k > 0 {
            // three kinds of refused line, each with other scans and terrain:
            // time going back; at this line's own time, a reflected head
            // frame (issue 41.7), and a head 1e308 m away (an outlier)
            let t = 0.2 * k as f64;
            let mut refused = match k % 3 {
                0 => line(-1.0, &scans_of(&mut reader, &other, &head)),
                1 => {
                    let mut l = line(t, &scans_of(&mut reader, &other, &head));
                    l["head_frame"] = serde_json::json!((-r1.transpose()).as_slice());
                    l
                }
                _ => {
                    let mut l = line(t, &scans_of(&mut reader, &other, &head));
                    l["head_position"] = serde_json::json!([1e308, head.y, head.z]);
                    l
                }
            };
            refused["terrain"] = serde_json::json!({
                "p_front": [0.3, 0.0, 0.04],
                "theta_front": [0.1, 0.05, 0.3],
            });
            interleaved += &format!("{refused}\n");
        }
        interleaved += &format!("{good}\n");
    }
    // each valid line is made once and sent in both inputs: the same scans
    let serve = |input: &str| {
        let mut output = Vec::new();
        snakecross::protocol::serve_setup(&sc.setup, input.as_bytes(), &mut output).unwrap();
        common::replies_without_line_numbers(&output)
    };
    let alone = serve(&valid);
    let with_refused = serve(&interleaved);
    assert_eq!(with_refused.len(), 2 * alone.len() - 1);
    let mut refusals = 0;
    for (k, reply) in with_refused.iter().enumerate() {
        if k % 2 == 1 {
            let code = ["time_went_back", "bad_head_frame", "head_jumped"][(k / 2 + 1) % 3];
            assert_eq!(reply["error"]["code"], code, "{reply}");
            let message = reply["error"]["message"].as_str().unwrap();
            assert!(message.len() < 300, "a short message: {message}");
            refusals += 1;
        } else {
            assert_eq!(reply, &alone[k / 2], "valid line {}", k / 2 + 1);
        }
    }
    assert_eq!(refusals, alone.len() - 1);
    // the valid lines did give the measured step: the check has teeth
    let last: Terrain = serde_json::from_value(alone.last().unwrap()["terrain"].clone()).unwrap();
    assert_ne!(last, sc.setup.told());
}
