//! Generated code against the run-time evaluation of the same generic model:
//! num-dual forward AD (must agree to 1e-12) and central finite differences
//! (must agree to what finite differences allow).

mod common;

use common::{Rng, random_state, scaled_error};
use generated::{N5Unequal, N7Unequal, Paper};
use kinematics::{
    Bundle, FiniteDifference, ForwardAd, HeadBundle, ModelRobot, RobotKinematics, Statics,
    all_configs,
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
    // statics, from the head and from the rear
    let (mut sg, mut sw) = (Statics::<N, NJ>::default(), Statics::<N, NJ>::default());
    let mut compare = |what: &str, sg: &Statics<N, NJ>, sw: &Statics<N, NJ>| {
        for ((name, i, j, a), (.., b)) in sg.values().into_iter().zip(sw.values()) {
            let e = scaled_error(a, b);
            worst = worst.max(e);
            assert!(
                e < if states < 1000 { 2e-6 } else { 1e-12 },
                "{what} {name}[({i}, {j})]: generated {a}, reference {b}"
            );
        }
    };
    for _ in 0..states / all_configs(&g).len().max(1) + 1 {
        let s = random_state::<NJ>(&mut rng, &g);
        robot.evaluate_statics(&s, &mut sg);
        reference.evaluate_statics(&s, &mut sw);
        compare("statics", &sg, &sw);
        robot.evaluate_statics_from_rear(&s, &mut sg);
        reference.evaluate_statics_from_rear(&s, &mut sw);
        compare("statics from the rear", &sg, &sw);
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

/// The statics against a hand derivation: a straight robot along the front
/// plane's x axis. Its centre of mass is the mass-weighted mean of the link
/// midpoints and axle centres along the line; turning joint `j` by `dq`
/// swings everything behind it about the joint's axis `u`, so
/// `d com / d psi_j = (1/M) sum_behind m_i u x (c_i - p_j)`.
#[test]
fn statics_of_a_straight_robot_match_a_hand_derivation() {
    let g = generated::n7_unequal::geometry();
    let robot = N7Unequal::new();
    let mut st = Statics::<7, 13>::default();
    let state = kinematics::State::<13> {
        w_h: [0.3, -0.1, 0.0], // heading along +x_f: the body lies along +x_f behind the head
        psi: [0.0; 13],
        p_front: [0.2, 0.1, 0.05],
        theta_front: [0.1, -0.05, 0.4],
        redundancy: kinematics::Redundancy {
            d_d: 0.2,
            d_r: 0.2,
            g1: 0.7,
            g2: 0.3,
        },
        w_r: [0.0; 3],
    };
    robot.evaluate_statics(&state, &mut st);
    let plane = kinematics::frames::FrontPlane::new(state.p_front, state.theta_front);
    let (x, y, z) = (
        plane.rotation.column(0).into_owned(),
        plane.rotation.column(1).into_owned(),
        plane.rotation.column(2).into_owned(),
    );
    let head = plane.point(0.3, -0.1, g.wheel_radius);
    let StraightLine {
        ends,
        parts,
        total,
        along,
    } = StraightLine::of(&g);
    let com = head + x * along;
    assert!((st.com - com).norm() < 1e-12, "{} vs {com}", st.com);
    for (j, &at) in ends.iter().enumerate().take(14).skip(1) {
        // yaw joints turn about the body's z (the plane's normal), pitch about its y
        let u = if j % 2 == 1 { z } else { y };
        let behind: nalgebra::Vector3<f64> = parts
            .iter()
            .filter(|(_, s)| *s > at)
            .map(|(m, s)| u.cross(&(x * (s - at))) * *m)
            .sum();
        let want = behind / total;
        let got = st.com_psi.column(j - 1).into_owned();
        assert!((got - want).norm() < 1e-12, "joint {j}: {got} vs {want}");
    }
    // moving the head along the plane moves the centre of mass with it
    assert!((st.com_w_h.column(0) - x).norm() < 1e-12);
    assert!((st.com_w_h.column(1) - y).norm() < 1e-12);
}

/// The statics from the rear against a hand derivation: a straight robot
/// whose wheel `n_h` rests at `w_r` on the rear plane lies along the
/// horizontal `e = [cos theta_r, sin theta_r, 0]` at height `r_w`, the head
/// ahead of that wheel by the links before it; the centre of mass is the
/// mass-weighted mean along that line, and moving `w_r` moves it along.
#[test]
fn statics_from_the_rear_of_a_straight_robot_match_a_hand_derivation() {
    let g = generated::n7_unequal::geometry();
    let robot = N7Unequal::new();
    let mut st = Statics::<7, 13>::default();
    let (x_r, y_r, theta_r) = (0.4, -0.2, 0.3);
    let state = kinematics::State::<13> {
        w_h: [0.0; 3],
        psi: [0.0; 13],
        p_front: [0.5, 0.0, 0.08],
        theta_front: [0.1, -0.05, 0.2],
        redundancy: kinematics::Redundancy {
            d_d: 0.2,
            d_r: 0.2,
            g1: 0.7,
            g2: 0.3,
        },
        w_r: [x_r, y_r, theta_r],
    };
    robot.evaluate_statics_from_rear(&state, &mut st);
    let e = nalgebra::Vector3::new(f64::cos(theta_r), f64::sin(theta_r), 0.0);
    let wheel = nalgebra::Vector3::new(x_r, y_r, g.wheel_radius);
    let StraightLine { ends, along, .. } = StraightLine::of(&g);
    let head = wheel - e * ends[2 * g.head_adaptive_wheels];
    assert!((st.com - (head + e * along)).norm() < 1e-12, "{}", st.com);
    for k in 1..=g.wheels {
        let want = head + e * ends[2 * k];
        let got = st.wheels.column(k - 1).into_owned();
        assert!((got - want).norm() < 1e-12, "wheel {k}: {got} vs {want}");
        // every axle horizontal, to the left of the heading -e
        let left = nalgebra::Vector3::new(e.y, -e.x, 0.0);
        assert!((st.axles.column(k - 1) - left).norm() < 1e-12, "axle {k}");
    }
    assert!((st.com_w_h.column(0) - nalgebra::Vector3::x()).norm() < 1e-12);
    assert!((st.com_w_h.column(1) - nalgebra::Vector3::y()).norm() < 1e-12);
    // turning w_r's attitude swings the centre of mass about wheel n_h
    let swing = nalgebra::Vector3::z().cross(&(e * (along - ends[2 * g.head_adaptive_wheels])));
    assert!((st.com_w_h.column(2) - swing).norm() < 1e-12);
}

/// A straight robot's masses along its centre line, measured from the head.
struct StraightLine {
    /// Distance of each joint (the rear end of link `j`) behind the head.
    ends: Vec<f64>,
    /// `(mass, distance)`: link `j` at its midpoint, pair `k` at the rear end of link `2k`.
    parts: Vec<(f64, f64)>,
    total: f64,
    /// The centre of mass's distance behind the head.
    along: f64,
}

impl StraightLine {
    fn of(g: &kinematics::Geometry) -> Self {
        let ends: Vec<f64> = std::iter::once(0.0)
            .chain(g.link_lengths.iter().scan(0.0, |s, l| {
                *s += l;
                Some(*s)
            }))
            .collect();
        let mut parts: Vec<(f64, f64)> = (0..g.link_lengths.len())
            .map(|j| (g.link_masses[j], 0.5 * (ends[j] + ends[j + 1])))
            .collect();
        parts.extend((1..=g.wheels).map(|k| (2.0 * g.wheel_mass, ends[2 * k])));
        let total: f64 = parts.iter().map(|p| p.0).sum();
        let along = parts.iter().map(|(m, s)| m * s).sum::<f64>() / total;
        StraightLine {
            ends,
            parts,
            total,
            along,
        }
    }
}
