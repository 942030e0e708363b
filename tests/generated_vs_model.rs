//! Generated code against the run-time evaluation of the same generic model:
//! num-dual forward AD (must agree to 1e-12) and central finite differences
//! (must agree to what finite differences allow).

mod common;

use common::{Rng, random_state, scaled_error};
use generated::{N5Unequal, N7Unequal, Paper};
use kinematics::{
    Bundle, FiniteDifference, ForwardAd, HeadBundle, ModelRobot, RobotKinematics, all_configs,
};

/// Compare every configuration of `robot` with `reference` on `states` random
/// states; return the largest scaled error seen.
fn largest_error<const N: usize, const NJ: usize, const MC: usize>(
    robot: &impl RobotKinematics<N, NJ, MC>,
    reference: &impl RobotKinematics<N, NJ, MC>,
    states: usize,
    seed: u64,
) -> f64 {
    let g = robot.geometry().clone();
    let mut rng = Rng::new(seed);
    let (mut got, mut want) = (Bundle::<N, MC>::zeros(), Bundle::<N, MC>::zeros());
    let mut worst: f64 = 0.0;
    for config in all_configs(&g) {
        for _ in 0..states {
            let s = random_state::<NJ>(&mut rng, &g);
            robot.evaluate(config, &s, &mut got).unwrap();
            reference.evaluate(config, &s, &mut want).unwrap();
            assert_eq!(got.dims, want.dims);
            for ((name, i, j, a), (.., b)) in got.values().into_iter().zip(want.values()) {
                let name = format!("{name}[({i}, {j})]");
                assert!(a.is_finite(), "{config}: {name} not finite at {s:?}");
                let e = scaled_error(a, b);
                worst = worst.max(e);
                assert!(
                    e < 1e-12 || states < 1000,
                    "{config}: {name}: generated {a}, reference {b}"
                );
                if states < 1000 {
                    assert!(
                        e < 2e-6,
                        "{config}: {name}: generated {a}, finite differences {b} at {s:?}"
                    );
                }
            }
        }
        // head adaptive motion
        let (mut hg, mut hw) = (
            HeadBundle::<N, NJ>::default(),
            HeadBundle::<N, NJ>::default(),
        );
        for _ in 0..states / all_configs(&g).len().max(1) + 1 {
            let s = random_state::<NJ>(&mut rng, &g);
            robot.evaluate_head(&s, &mut hg);
            reference.evaluate_head(&s, &mut hw);
            let n_h = g.head_adaptive_wheels;
            for ((.., a), (.., b)) in hg.values(n_h).into_iter().zip(hw.values(n_h)) {
                let e = scaled_error(a, b);
                worst = worst.max(e);
                assert!(
                    e < if states < 1000 { 2e-6 } else { 1e-12 },
                    "head: generated {a}, reference {b}"
                );
            }
        }
    }
    worst
}

#[test]
fn paper_robot_equals_num_dual_on_1000_states_per_configuration() {
    let reference = ModelRobot::new(generated::paper::geometry(), ForwardAd);
    let worst = largest_error(&Paper::new(), &reference, 1000, 1);
    println!("paper: largest scaled error against num-dual {worst:.2e}");
}

#[test]
fn second_robot_equals_num_dual_on_1000_states_per_configuration() {
    let reference = ModelRobot::new(generated::n5_unequal::geometry(), ForwardAd);
    let worst = largest_error(&N5Unequal::new(), &reference, 1000, 2);
    println!("n5_unequal: largest scaled error against num-dual {worst:.2e}");
}

#[test]
fn third_robot_equals_num_dual_on_1000_states_per_configuration() {
    let reference = ModelRobot::new(generated::n7_unequal::geometry(), ForwardAd);
    let worst = largest_error(&N7Unequal::new(), &reference, 1000, 5);
    println!("n7_unequal: largest scaled error against num-dual {worst:.2e}");
}

#[test]
fn both_robots_agree_with_central_finite_differences() {
    let fd = ModelRobot::new(generated::paper::geometry(), FiniteDifference::CENTRAL);
    let worst = largest_error(&Paper::new(), &fd, 50, 3);
    println!("paper: largest scaled error against central FD {worst:.2e}");
    let fd = ModelRobot::new(generated::n5_unequal::geometry(), FiniteDifference::CENTRAL);
    let worst = largest_error(&N5Unequal::new(), &fd, 50, 4);
    println!("n5_unequal: largest scaled error against central FD {worst:.2e}");
}

#[test]
fn generated_geometry_matches_its_robot_file() {
    let root = env!("CARGO_MANIFEST_DIR");
    for (name, source) in generated::ROBOTS {
        let from_file = kinematics::Geometry::from_file(format!("{root}/{source}")).unwrap();
        let baked = match *name {
            "paper" => generated::paper::geometry(),
            "n5_unequal" => generated::n5_unequal::geometry(),
            "n7_unequal" => generated::n7_unequal::geometry(),
            other => panic!("test does not know robot {other}"),
        };
        assert_eq!(from_file, baked, "{name}");
    }
}
