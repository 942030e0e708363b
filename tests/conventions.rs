//! docs/model.md's conventions pinned with hand-derived cases, checked on the
//! generated code against independent computations (the 3-D body model, or
//! numbers worked out by hand).

mod common;

use common::{Rng, random_state};
use generated::{N5Unequal, Paper};
use kinematics::body::{Body, from_head_on_plane, from_wheel};
use kinematics::frames::{FrontPlane, post_pitch, rot_z};
use kinematics::{Bundle, Config, Geometry, Redundancy, RobotKinematics, State, all_configs};
use nalgebra::Vector3;
use std::f64::consts::PI;

fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(2.0 * PI);
    d.min(2.0 * PI - d)
}

fn flat_terrain<const NJ: usize>(w_h: [f64; 3], psi: [f64; NJ]) -> State<NJ> {
    State {
        w_h,
        psi,
        p_front: [0.0; 3],
        theta_front: [0.0; 3],
        redundancy: Redundancy {
            d_d: 0.2,
            d_r: 0.2,
            g1: 0.7,
            g2: 0.3,
        },
        w_r: [0.0; 3],
    }
}

/// A straight robot lying on the rear plane heading +x: theta = pi, every
/// wheel at d = r_w with a_phi = l_phi = 0, wheels spaced by two links.
fn straight_robot_case<const N: usize, const NJ: usize, const MC: usize>(
    robot: &impl RobotKinematics<N, NJ, MC>,
) {
    let g = robot.geometry().clone();
    let (x_h, y_h) = (0.4, -0.25);
    // The "front plane" is the rear plane itself, so every part rests on it.
    let s = flat_terrain([x_h, y_h, PI], [0.0; NJ]);
    let mut b = Bundle::<N, MC>::zeros();
    for config in all_configs(&g) {
        robot.evaluate(config, &s, &mut b).unwrap();
        let d = b.dims;
        let i_fe = config.i_fe(g.wheels);
        let x_of = |k: usize| x_h - (1..=2 * k).map(|j| g.link(j)).sum::<f64>();
        assert!(
            (b.w_f[0] - x_of(i_fe)).abs() < 1e-12 && (b.w_f[1] - y_h).abs() < 1e-12,
            "{config}"
        );
        assert!(
            angle_diff(b.w_f[2], PI) < 1e-12,
            "{config}: theta_f = {}",
            b.w_f[2]
        );
        for i in 0..d.n_c {
            assert!(
                (b.d[i] - g.wheel_radius).abs() < 1e-12,
                "{config}: d_{} = {}",
                i + 1,
                b.d[i]
            );
        }
        if d.r_len > 0 {
            assert!((b.r[0] - g.wheel_radius).abs() < 1e-12, "{config}: d_nc");
            for k in 1..d.r_len {
                assert!(
                    b.r[k].abs() < 1e-12,
                    "{config}: r[{k}] = {} (a_phi, l_phi must be 0)",
                    b.r[k]
                );
            }
            let i_re = config.i_re(g.wheels);
            assert!(
                (b.w_r[0] - x_of(i_re)).abs() < 1e-12 && (b.w_r[1] - y_h).abs() < 1e-12,
                "{config}"
            );
            assert!(
                angle_diff(b.w_r[2], PI) < 1e-12,
                "{config}: theta_r = {}",
                b.w_r[2]
            );
        }
    }
    // the same from the body model
    let plane = FrontPlane::new([0.0; 3], [0.0; 3]);
    let body = from_head_on_plane(&g, &plane, [x_h, y_h, PI], &[0.0; NJ]);
    for j in 1..=2 * g.wheels {
        assert!((body.link_vector(j) - Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-15);
    }
    for k in 1..=g.wheels {
        assert!((body.wheel(k).z - g.wheel_radius).abs() < 1e-15);
        assert!(body.axle(k).z.abs() < 1e-15);
    }
}

#[test]
fn straight_robot_on_the_rear_plane_heading_plus_x() {
    straight_robot_case(&Paper::new());
    straight_robot_case(&N5Unequal::new());
}

/// B1 and B2 are lower triangular with diagonal +l_2k (docs/model.md §4).
fn triangular_case<const N: usize, const NJ: usize, const MC: usize>(
    robot: &impl RobotKinematics<N, NJ, MC>,
) {
    let g = robot.geometry().clone();
    let mut rng = Rng::new(11);
    let mut b = Bundle::<N, MC>::zeros();
    for config in all_configs(&g) {
        for _ in 0..50 {
            let s = random_state::<NJ>(&mut rng, &g);
            robot.evaluate(config, &s, &mut b).unwrap();
            let d = b.dims;
            let i_re = config.i_re(g.wheels);
            for i in 0..d.n_f {
                assert!(
                    (b.b1[(i, i)] - g.link(2 * (i + 1))).abs() < 1e-12,
                    "{config}: B1[{i},{i}]"
                );
                for j in i + 1..d.n_f {
                    assert!(
                        b.b1[(i, j)].abs() < 1e-12,
                        "{config}: B1[{i},{j}] above the diagonal"
                    );
                }
            }
            for i in 0..d.n_r {
                assert!(
                    (b.b2[(i, i)] - g.link(2 * (i_re + i + 1))).abs() < 1e-12,
                    "{config}: B2[{i},{i}]"
                );
                for j in i + 1..d.n_r {
                    assert!(
                        b.b2[(i, j)].abs() < 1e-12,
                        "{config}: B2[{i},{j}] above the diagonal"
                    );
                }
            }
        }
    }
}

#[test]
fn b1_and_b2_are_lower_triangular_with_link_lengths_on_the_diagonal() {
    triangular_case(&Paper::new());
    triangular_case(&N5Unequal::new());
}

fn assert_same_body(a: &Body<f64>, b: &Body<f64>, what: &str) {
    for (i, (p, q)) in a.points.iter().zip(&b.points).enumerate() {
        assert!(
            (p - q).norm() < 1e-12,
            "{what}: point {i} differs: {p} vs {q}"
        );
    }
    for (j, (r, s)) in a.frames.iter().zip(&b.frames).enumerate() {
        assert!(
            (r - s).norm() < 1e-12,
            "{what}: frame of link {} differs",
            j + 1
        );
    }
}

#[test]
fn a_pose_built_from_the_head_equals_the_same_pose_built_from_a_rear_wheel() {
    for g in [
        generated::paper::geometry(),
        generated::n5_unequal::geometry(),
    ] {
        let mut rng = Rng::new(5);
        for _ in 0..100 {
            let psi: Vec<f64> = (0..g.joints()).map(|_| rng.uniform(-1.2, 1.2)).collect();
            let plane = FrontPlane::new(
                [
                    rng.uniform(-1.0, 1.0),
                    rng.uniform(-1.0, 1.0),
                    rng.uniform(-0.2, 0.2),
                ],
                [
                    rng.uniform(-0.4, 0.4),
                    rng.uniform(-0.4, 0.4),
                    rng.uniform(-3.0, 3.0),
                ],
            );
            let w_h = [
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
                rng.uniform(-3.0, 3.0),
            ];
            let from_head = from_head_on_plane(&g, &plane, w_h, &psi);
            for k in 1..=g.wheels {
                let frame = if k == g.wheels {
                    *from_head.frame(2 * k)
                } else {
                    *from_head.frame(2 * k + 1)
                };
                let rebuilt = from_wheel(&g, k, *from_head.wheel(k), frame, &psi);
                assert_same_body(&from_head, &rebuilt, &format!("{} from wheel {k}", g.name));
            }
        }
    }
}

/// State with the pitch joints of the front-plane part at zero (as the
/// controller holds them), so the body model's 3-D chain and the generated
/// planar front part describe the same robot.
fn front_flat_state<const NJ: usize>(rng: &mut Rng, g: &Geometry, config: Config) -> State<NJ> {
    let mut s = random_state::<NJ>(rng, g);
    for k in 1..config.i_fe(g.wheels) {
        s.psi[2 * k - 1] = 0.0;
    }
    s
}

/// Generated w_f, w_r, r, d and the connection part's polyline (`c_p`, `c_m`)
/// agree with the body built in 3-D from the head on the front plane.
fn body_agreement_case<const N: usize, const NJ: usize, const MC: usize>(
    robot: &impl RobotKinematics<N, NJ, MC>,
) {
    let g = robot.geometry().clone();
    let mut rng = Rng::new(21);
    let mut b = Bundle::<N, MC>::zeros();
    for config in all_configs(&g)
        .into_iter()
        .filter(|c| matches!(c, Config::Straddle { .. }))
    {
        for _ in 0..50 {
            let s = front_flat_state::<NJ>(&mut rng, &g, config);
            robot.evaluate(config, &s, &mut b).unwrap();
            let plane = FrontPlane::new(s.p_front, s.theta_front);
            let body = from_head_on_plane(&g, &plane, s.w_h, &s.psi);
            let (i_fe, i_re) = (config.i_fe(g.wheels), config.i_re(g.wheels));
            // w_f: wheel i_fe in the front plane's x-y axes
            let local = plane.rotation.transpose() * (body.wheel(i_fe) - plane.origin);
            assert!(
                (local.x - b.w_f[0]).abs() < 1e-12 && (local.y - b.w_f[1]).abs() < 1e-12,
                "{config}: w_f"
            );
            assert!(
                (local.z - g.wheel_radius).abs() < 1e-12,
                "{config}: wheel i_fe on the front plane"
            );
            let rear = body.wheel(i_re);
            assert!(
                (rear.x - b.w_r[0]).abs() < 1e-12 && (rear.y - b.w_r[1]).abs() < 1e-12,
                "{config}: w_r"
            );
            assert!((rear.z - b.r[0]).abs() < 1e-12, "{config}: d_nc");
            let e = body.link_vector(if i_re == g.wheels {
                2 * i_re
            } else {
                2 * i_re + 1
            });
            assert!(
                angle_diff(e.y.atan2(e.x), b.w_r[2]) < 1e-12,
                "{config}: theta_r"
            );
            assert!(
                (body.axle(i_re).z.asin() - b.r[1]).abs() < 1e-12,
                "{config}: a_phi"
            );
            if b.dims.r_len == 3 {
                assert!((e.z.asin() - b.r[2]).abs() < 1e-12, "{config}: l_phi");
            }
            for i in 0..b.dims.n_c {
                assert!(
                    (body.wheel(i_fe + i).z - b.d[i]).abs() < 1e-12,
                    "{config}: d_{}",
                    i + 1
                );
                // the polyline of the corner floor: wheel centres and the
                // yaw joint behind each (point 2k + 1 of the body)
                for c in 0..3 {
                    let wheel = body.wheel(i_fe + i)[c];
                    assert!((wheel - b.c_p[(i, c)]).abs() < 1e-12, "{config}: c_p");
                    if i + 1 < b.dims.n_c {
                        let joint = body.points[2 * (i_fe + i) + 1][c];
                        assert!((joint - b.c_m[(i, c)]).abs() < 1e-12, "{config}: c_m");
                    }
                }
            }
        }
    }
}

#[test]
fn generated_connection_part_agrees_with_the_body_model() {
    body_agreement_case(&Paper::new());
    body_agreement_case(&N5Unequal::new());
}

/// Lateral velocity `x_dot sin(theta) - y_dot cos(theta)` of the rear-end
/// wheel for a motion `q_dot` of `q_c = [w_f, psi_c]`, by central differences
/// of the body model built from wheel i_fe resting on the front plane.
fn lateral_velocity<const NJ: usize>(
    g: &Geometry,
    config: Config,
    s: &State<NJ>,
    q_dot: &[f64],
) -> f64 {
    let n = g.wheels;
    let (i_fe, i_re) = (config.i_fe(n), config.i_re(n));
    let plane = FrontPlane::new(s.p_front, s.theta_front);
    let joints: Vec<usize> = config.connection_joints(n).collect();
    let pose = |t: f64| {
        let mut w_f = [0.0; 3];
        let mut psi = s.psi;
        for k in 0..3 {
            w_f[k] = s_w_f(g, config, s)[k] + t * q_dot[k];
        }
        for (c, &j) in joints.iter().enumerate() {
            psi[j - 1] += t * q_dot[3 + c];
        }
        let p = plane.point(w_f[0], w_f[1], g.wheel_radius);
        let frame = post_pitch(&(plane.rotation * rot_z(w_f[2])), psi[2 * i_fe - 1]);
        let body = from_wheel(g, i_fe, p, frame, &psi);
        let e = body.link_vector(if i_re == n { 2 * n } else { 2 * i_re + 1 });
        (*body.wheel(i_re), e.y.atan2(e.x))
    };
    let h = 1e-6;
    let ((p1, _), (p2, _), (_, th)) = (pose(h), pose(-h), pose(0.0));
    let v = (p1 - p2) / (2.0 * h);
    v.x * th.sin() - v.y * th.cos()
}

/// w_f of the state, from the generated code (the chain's start).
fn s_w_f<const NJ: usize>(g: &Geometry, config: Config, s: &State<NJ>) -> [f64; 3] {
    let m = kinematics::bundle::bundle(g, config, &s.to_model(), &kinematics::ForwardAd);
    m.w_f
}

fn d_row<const N: usize, const MC: usize>(b: &Bundle<N, MC>) -> Vec<f64> {
    let row = b.dims.r_len;
    (0..3)
        .map(|c| b.h1[(row, c)])
        .chain((0..b.dims.m_c).map(|c| b.h2[(row, c)]))
        .collect()
}

fn rolling_case<const N: usize, const NJ: usize, const MC: usize>(
    robot: &impl RobotKinematics<N, NJ, MC>,
) {
    let g = robot.geometry().clone();
    let mut rng = Rng::new(31);
    let mut b = Bundle::<N, MC>::zeros();
    for config in all_configs(&g)
        .into_iter()
        .filter(|c| matches!(c, Config::Straddle { .. }))
    {
        for _ in 0..20 {
            let s = random_state::<NJ>(&mut rng, &g);
            robot.evaluate(config, &s, &mut b).unwrap();
            let d = d_row(&b);
            let u: Vec<f64> = (0..d.len()).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let v: Vec<f64> = (0..d.len()).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let dot = |a: &[f64]| a.iter().zip(&d).map(|(x, y)| x * y).sum::<f64>();
            // D q_dot is the lateral (skidding) velocity of the rear-end wheel
            let (lu, lv) = (
                lateral_velocity(&g, config, &s, &u),
                lateral_velocity(&g, config, &s, &v),
            );
            assert!(
                (dot(&u) - lu).abs() < 1e-8 * (1.0 + lu.abs()),
                "{config}: D u = {}, lateral {lu}",
                dot(&u)
            );
            // a motion that rolls the wheel without skidding is annihilated by D
            let alpha = -lu / lv;
            let rolling: Vec<f64> = u.iter().zip(&v).map(|(a, b)| a + alpha * b).collect();
            let norm = rolling.iter().map(|x| x * x).sum::<f64>().sqrt();
            let rolling: Vec<f64> = rolling.iter().map(|x| x / norm).collect();
            let lr = lateral_velocity(&g, config, &s, &rolling);
            assert!(
                lr.abs() < 1e-8,
                "{config}: constructed motion skids by {lr}"
            );
            assert!(
                dot(&rolling).abs() < 1e-8,
                "{config}: D (rolling) = {}",
                dot(&rolling)
            );
        }
    }
}

#[test]
fn d_annihilates_a_motion_that_rolls_the_rear_end_wheel_without_skidding() {
    rolling_case(&Paper::new());
    rolling_case(&N5Unequal::new());
}
