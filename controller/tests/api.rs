//! The embedding contract of the controller's type: it can move to the control loop's thread.

use controller::{Command, Controller, Status};
use generated::{N7Unequal, Paper};

fn assert_send<T: Send>() {}
fn assert_send_sync<T: Send + Sync>() {}

#[test]
fn controller_and_its_outputs_are_send() {
    assert_send::<Controller<Paper, 9, 17, 7>>();
    assert_send::<Controller<&'static Paper, 9, 17, 7>>();
    assert_send::<Controller<N7Unequal, 7, 13, 7>>();
    assert_send_sync::<Command<17>>();
    assert_send_sync::<Status>();
}

/// The joint observer predicts where the joints are from the commands and the
/// time that passed: after a refused measurement the joints are taken to be
/// held, and a measurement half a cycle after a command finds them half way.
/// With exact measurements the observed controller then commands what an
/// unobserved one does.
#[test]
fn a_refused_measurement_means_the_joints_were_held() {
    use controller::{Measurement, Params, Terrain};
    let terrain = Terrain {
        p_front: [0.595, 0.146, 0.097],
        theta_front: [-0.107, 0.0, 0.0],
    };
    let raw = Params::condition1();
    let observed = Params {
        joint_filter: 0.3,
        ..raw
    };
    let mut plain = Controller::<_, 9, 17, 7>::new(Paper::new(), raw, terrain).unwrap();
    let mut filtered = Controller::<_, 9, 17, 7>::new(Paper::new(), observed, terrain).unwrap();
    let mut psi = [0.0; 17];
    for (j, q) in psi.iter_mut().enumerate().step_by(2) {
        *q = 0.2 * ((j as f64) * 0.9).sin();
    }
    let m0 = Measurement {
        t: 0.0,
        head_position: [0.2, 0.146, 0.029],
        head_axis: [-1.0, 0.0, 0.0],
        psi,
    };
    let c0 = filtered.step(&m0).unwrap();
    assert_eq!(c0.psi_dot, plain.step(&m0).unwrap().psi_dot);
    // the robot moves as commanded for one cycle ...
    let mut m1 = m0;
    m1.t = 0.2;
    for (q, r) in m1.psi.iter_mut().zip(&c0.psi_dot) {
        *q += 0.2 * r;
    }
    let c1 = filtered.step(&m1).unwrap();
    assert_eq!(c1.psi_dot, plain.step(&m1).unwrap().psi_dot);
    // ... then a measurement is refused, and the robot holds its joints
    let bad = Measurement {
        t: 0.4,
        psi: [f64::NAN; 17],
        ..m1
    };
    assert!(filtered.step(&bad).is_err());
    let mut m2 = m1;
    m2.t = 0.6;
    for (q, r) in m2.psi.iter_mut().zip(&c1.psi_dot) {
        *q += 0.2 * r; // the cycle after m1 ran c1; after the refusal nothing moved
    }
    let expected = plain.step(&m2).unwrap().psi_dot;
    let c2 = filtered.step(&m2).unwrap().psi_dot;
    for (g, e) in c2.iter().zip(&expected) {
        assert!((g - e).abs() < 1e-12, "{c2:?} vs {expected:?}");
    }
    // a measurement half a cycle later: the joints moved half a cycle's worth
    let mut m3 = m2;
    m3.t = 0.7;
    for (q, r) in m3.psi.iter_mut().zip(&c2) {
        *q += 0.1 * r;
    }
    let expected = plain.step(&m3).unwrap().psi_dot;
    let got = filtered.step(&m3).unwrap().psi_dot;
    for (g, e) in got.iter().zip(&expected) {
        assert!((g - e).abs() < 1e-12, "{got:?} vs {expected:?}");
    }
}

/// The pitch hold leaves joints inside the deadband alone and is continuous
/// at its edge; with no deadband it is the plain `-k_hold psi`.
#[test]
fn pitch_hold_with_and_without_deadband() {
    let plain = controller::Params::condition1();
    assert_eq!(plain.hold_rate(0.01), -plain.k_hold * 0.01);
    let p = controller::Params {
        hold_deadband: 0.005,
        k_hold: 2.0,
        ..plain
    };
    assert_eq!(p.hold_rate(0.004), 0.0);
    assert_eq!(p.hold_rate(-0.005), 0.0);
    assert!((p.hold_rate(0.0051) - -2.0 * 0.0001).abs() < 1e-15);
    assert!((p.hold_rate(-0.02) - 2.0 * 0.015).abs() < 1e-15);
}

/// During the observer's warm-up the joints are held and the status says so;
/// after it the controller commands motion.
#[test]
fn the_observer_warm_up_holds_the_joints() {
    use controller::{Measurement, Params, Terrain};
    let terrain = Terrain {
        p_front: [0.595, 0.146, 0.097],
        theta_front: [-0.107, 0.0, 0.0],
    };
    let params = Params {
        joint_filter: 0.1,
        observer_warm_up: 1.0,
        ..Params::condition1()
    };
    let mut ctl = Controller::<_, 9, 17, 7>::new(Paper::new(), params, terrain).unwrap();
    let mut psi = [0.0; 17];
    for (j, q) in psi.iter_mut().enumerate().step_by(2) {
        *q = 0.2 * ((j as f64) * 0.9).sin();
    }
    for k in 0..10 {
        let m = Measurement {
            t: 0.2 * k as f64,
            head_position: [0.2, 0.146, 0.029],
            head_axis: [-1.0, 0.0, 0.0],
            psi,
        };
        let c = ctl.step(&m).unwrap();
        if m.t < 1.0 - 1e-9 {
            assert!(c.status.warming_up, "t = {}", m.t);
            assert!(c.psi_dot.iter().all(|&r| r == 0.0));
        } else {
            assert!(!c.status.warming_up, "t = {}", m.t);
            assert!(c.psi_dot.iter().any(|&r| r != 0.0));
            break;
        }
    }
}

/// Before a step down (the front plane's origin below the rear plane) the
/// controller runs on `step_down`'s six values, before a step up on its
/// own; a new terrain estimate switches them; without `step_down` nothing
/// changes.
#[test]
fn the_step_down_values_apply_before_a_step_down_only() {
    use controller::{Params, SetupError, StepDown, Terrain};
    let down = StepDown {
        eps_d: -0.14,
        k_v: 6.0,
        d_d: 0.1,
        d_r: 0.12,
        ham_k_v: 1.0,
        amplitude: 0.1,
    };
    let given = Params {
        dt: 0.05,
        step_down: Some(down),
        ..Params::condition1()
    };
    let up = Terrain {
        p_front: [0.595, 0.146, 0.097],
        theta_front: [-0.107, 0.0, 0.0],
    };
    let below = Terrain {
        p_front: [0.595, 0.146, -0.06],
        theta_front: [0.0, 0.05, 0.0],
    };
    let mut ctl = Controller::new(Paper::new(), given, up).unwrap();
    assert_eq!(*ctl.params(), given);
    ctl.set_terrain(below).unwrap();
    let p = *ctl.params();
    assert_eq!(
        (p.eps_d, p.k_v, p.d_d, p.d_r, p.ham_k_v, p.amplitude),
        (-0.14, 6.0, 0.1, 0.12, 1.0, 0.1)
    );
    assert_eq!(
        (p.dt, p.k_p, p.interpolation_time),
        (0.05, given.k_p, given.interpolation_time)
    );
    ctl.set_terrain(up).unwrap();
    assert_eq!(*ctl.params(), given);
    let plain = Params::condition1();
    let ctl = Controller::new(Paper::new(), plain, below).unwrap();
    assert_eq!(*ctl.params(), plain);
    // its values are checked as the others are, by name
    let bad = Params {
        step_down: Some(StepDown { d_r: 0.0, ..down }),
        ..given
    };
    match Controller::new(Paper::new(), bad, below) {
        Err(SetupError::Parameter { name, .. }) => assert_eq!(name, "step_down.d_r"),
        other => panic!("expected step_down.d_r refused, got {:?}", other.err()),
    }
}
