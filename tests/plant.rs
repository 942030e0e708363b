//! The kinematic plant against cases with known answers.

use kinematics::frames::{FrontPlane, rot_z};
use nalgebra::Vector3;
use snakecross::sim::plant::Plant;

fn paper_plant(psi: Vec<f64>) -> Plant {
    let g = generated::paper::geometry();
    Plant {
        front: FrontPlane::new([0.595, 0.146, 0.097], [-0.107, 0.0, 0.0]),
        head: Vector3::new(0.0, 0.0, g.wheel_radius),
        r1: rot_z(std::f64::consts::PI),
        psi,
        contact_tolerance: 0.002,
        wheel_half_track: snakecross::sim::plant::DEFAULT_HALF_TRACK,
        geometry: g,
    }
}

#[test]
fn moving_only_the_front_joints_leaves_the_rest_of_the_body_where_it_is() {
    let mut psi = vec![0.0; 17];
    for (j, q) in psi.iter_mut().enumerate() {
        if j % 2 == 0 {
            *q = 0.3 * ((j as f64) * 0.7).sin();
        }
    }
    let mut plant = paper_plant(psi);
    let before = plant.body();
    let mut rates = vec![0.0; 17];
    rates[3] = -0.2; // pitch joint 4 (at wheel 2), negative: lifts wheel 1 and the head
    rates[0] = -0.1; // yaw joint 1 swings the head
    let mut support = vec![true; 9];
    support[0] = false;
    let report = plant.advance(&rates, 0.2, 50, &support);
    let after = plant.body();
    // wheel 1 is lifted by joint 2: not grounded; wheels 2..9 stay
    assert!(!report.grounded[0], "{:?}", report.grounded);
    for k in 2..=9 {
        assert!(
            report.grounded[k - 1],
            "wheel {k} should stay grounded: {:?}",
            report.grounded
        );
        let moved = (after.wheel(k) - before.wheel(k)).norm();
        assert!(moved < 1e-6, "wheel {k} moved {moved}");
    }
    assert!(report.skid < 1e-9);
    // the front turned about wheel 2's axle by the 0.04 rad joint 4 moved
    let a = before.axle(2);
    let turn = nalgebra::Rotation3::new(a * -0.04);
    let expected = before.wheel(2) + turn * (before.wheel(1) - before.wheel(2));
    assert!(
        (after.wheel(1) - expected).norm() < 1e-6,
        "wheel 1 at {}, expected {expected}",
        after.wheel(1)
    );
    assert!(after.wheel(1).z > before.wheel(1).z + 0.005);
}

#[test]
fn a_robot_heading_plus_x_keeps_its_heading_when_still() {
    // R_1 = Rz(pi) is half a turn from the identity: re-orthonormalising it
    // must not flip the robot around
    let mut plant = paper_plant(vec![0.0; 17]);
    plant.r1[(0, 1)] += 1e-9; // rounding noise
    let before = plant.body();
    let report = plant.advance(&[0.0; 17], 0.2, 10, &[true; 9]);
    let after = plant.body();
    assert!(report.grounded.iter().all(|&g| g));
    for k in 1..=9 {
        assert!(
            (after.wheel(k) - before.wheel(k)).norm() < 1e-8,
            "wheel {k} moved"
        );
    }
    assert!((plant.r1 - rot_z(std::f64::consts::PI)).norm() < 1e-8);
}

/// A pose whose centre of mass is outside the support of the wheels on the
/// ground tips. The front twelve links rise at 0.6 rad from wheel 6, the
/// rear six lie on the ground: the centre of mass is far ahead of wheel 6,
/// the first wheel on the ground. The plant turns the robot forward over
/// wheel 6 until another point reaches the ground, reports it, and then the
/// wheels on the ground hold the weight.
#[test]
fn a_pose_with_its_centre_of_mass_outside_the_support_tips() {
    let mut psi = vec![0.0; 17];
    psi[11] = -0.6; // pitch joint 12 straightens the rear part below the raised front
    let mut plant = paper_plant(psi);
    let g = plant.geometry.clone();
    let rise = 12.0 * 0.0905 * 0.6f64.sin();
    plant.r1 = rot_z(std::f64::consts::PI) * kinematics::frames::rot_y(0.6);
    plant.head = Vector3::new(0.0, 0.0, g.wheel_radius + rise);
    let body = plant.body();
    for k in 6..=9 {
        assert!(
            (body.wheel(k).z - g.wheel_radius).abs() < 1e-9,
            "wheel {k} off the ground"
        );
    }
    let com = kinematics::statics::centre_of_mass(&g, &body);
    let on_ground: Vec<Vector3<f64>> = (6..=9)
        .flat_map(|k| kinematics::statics::wheel_contacts(&g, &plant.front, &body, k))
        .collect();
    let margin = kinematics::statics::support_margin(&com, &on_ground);
    assert!(margin < -0.1, "the pose should not stand: margin {margin}");
    let report = plant.advance(&[0.0; 17], 0.2, 10, &[true; 9]);
    assert!(report.tipped);
    let after = plant.body();
    // it fell forward: the head came down, and the wheels on the ground hold the weight
    assert!(
        after.head().z < 0.5 * body.head().z,
        "{} -> {}",
        body.head().z,
        after.head().z
    );
    let total: f64 = report.loads.iter().sum();
    assert!((total - g.total_mass() * 9.81).abs() < 1e-6, "{total}");
}
