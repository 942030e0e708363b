//! Property tests: whatever it is given, the controller neither panics nor
//! outputs NaN or infinity, and its commands stay within the joint speed and
//! angle limits. 10,000 random measurements a run, in every phase, including
//! joint angles at and beyond the limits, a straight (singular) body,
//! non-finite values, and random terrains.

use controller::{Controller, Measurement, Params, Phase, Terrain};
use generated::Paper;
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use snakecross::sim::log::Row;
use snakecross::sim::run::{RunOptions, run};
use snakecross::sim::scenario::Scenario;
use std::path::PathBuf;
use std::sync::OnceLock;

type Ctl = Controller<Paper, 9, 17, 7>;

/// Controllers in each phase, reached by replaying condition 1, and the row each was left at.
fn controllers() -> &'static Vec<(Ctl, Row)> {
    static CELL: OnceLock<Vec<(Ctl, Row)>> = OnceLock::new();
    CELL.get_or_init(|| {
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
        let sc = Scenario::from_file(&root.join("scenarios/condition1.toml"), &root).unwrap();
        let rows = run(&sc, RunOptions::default()).unwrap().rows;
        let terrain = Terrain {
            p_front: sc.setup.terrain.p_front,
            theta_front: sc.setup.terrain.theta_front,
        };
        let mut out = Vec::new();
        // condition 1 starts the head adaptive motion at once: the approach
        // is a fresh controller with the head 0.2 m further from the edge
        let mut start = rows[0].clone();
        start.measurement.head_position[0] -= 0.2;
        out.push((
            Ctl::new(Paper::new(), sc.setup.params, terrain).unwrap(),
            start,
        ));
        for phase in [Phase::HeadAdaptive, Phase::Straddle, Phase::OnFront] {
            let stop = rows
                .iter()
                .rposition(|r| r.status.phase == phase)
                .unwrap()
                .min(rows.iter().position(|r| r.status.phase == phase).unwrap() + 30);
            let mut ctl = Ctl::new(Paper::new(), sc.setup.params, terrain).unwrap();
            for r in &rows[..stop] {
                ctl.step(&measurement(r)).unwrap();
            }
            out.push((ctl, rows[stop].clone()));
        }
        out
    })
}

fn measurement(row: &Row) -> Measurement<17> {
    row.as_measurement()
}

const LIM: f64 = std::f64::consts::FRAC_PI_2;

fn angle() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => -LIM..LIM,
        1 => Just(LIM),
        1 => Just(-LIM),
        1 => LIM..LIM + 0.3,
        1 => Just(0.0),
    ]
}

fn weird() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(1e300),
        Just(-1e300),
        Just(f64::MIN_POSITIVE),
    ]
}

/// A measurement near the one the controller expects, perturbed; sometimes
/// a straight body, sometimes non-finite or absurd values.
fn perturbed(base: Measurement<17>) -> impl Strategy<Value = Measurement<17>> {
    (
        proptest::array::uniform17(angle()),
        any::<bool>(),
        proptest::array::uniform3(-0.02f64..0.02),
        proptest::array::uniform3(-0.3f64..0.3),
        0.0f64..5.0,
        proptest::option::weighted(0.05, (0usize..24, weird())),
    )
        .prop_map(move |(psi, straight, dp, de, dt, bad)| {
            let mut m = base;
            for (q, p) in m.psi.iter_mut().zip(psi) {
                *q = if straight {
                    0.0
                } else {
                    (*q + 0.3 * p.signum() * p.abs().min(1.0)).clamp(-LIM - 0.3, LIM + 0.3)
                };
            }
            for k in 0..3 {
                m.head_position[k] += dp[k];
                m.head_axis[k] += de[k];
            }
            let n = m.head_axis.iter().map(|x| x * x).sum::<f64>().sqrt();
            m.head_axis.iter_mut().for_each(|x| *x /= n);
            m.t += dt;
            if let Some((i, v)) = bad {
                match i {
                    0..=16 => m.psi[i] = v,
                    17..=19 => m.head_position[i - 17] = v,
                    20..=22 => m.head_axis[i - 20] = v,
                    _ => m.t = v,
                }
            }
            m
        })
}

/// Check one step; true when the measurement was acted on (not refused).
fn check_command(ctl: &Ctl, m: &Measurement<17>) -> bool {
    let mut ctl = ctl.clone();
    match ctl.step(m) {
        Ok(cmd) => {
            let g = ctl.geometry();
            for (j, (&rate, &q)) in cmd.psi_dot.iter().zip(&m.psi).enumerate() {
                assert!(rate.is_finite(), "joint {}: rate {rate}", j + 1);
                assert!(
                    rate.abs() <= g.joint_speed_limit * (1.0 + 1e-12),
                    "joint {}: rate {rate} beyond the speed limit",
                    j + 1
                );
                if q.abs() <= g.joint_limit {
                    let next = q + rate * ctl.params().dt;
                    assert!(
                        next.abs() <= g.joint_limit * (1.0 + 1e-12),
                        "joint {}: {q} + {rate} dt passes the limit",
                        j + 1
                    );
                }
            }
            let s = cmd.status;
            for x in s
                .w_h
                .iter()
                .chain(&s.w_hd)
                .chain(&s.r.values)
                .chain(&s.r_d.values)
                .chain(&s.r_h)
                .chain(&s.r_hd)
            {
                assert!(x.is_finite(), "status has {x}: {s:?}");
            }
            true
        }
        Err(e) => {
            // a typed error that says what was wrong
            assert!(!e.to_string().is_empty());
            false
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2500, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn approach_phase_commands_stay_finite_and_bounded(m in perturbed(measurement(&controllers()[0].1))) {
        check_command(&controllers()[0].0, &m);
    }

    #[test]
    fn head_adaptive_commands_stay_finite_and_bounded(m in perturbed(measurement(&controllers()[1].1))) {
        check_command(&controllers()[1].0, &m);
    }

    #[test]
    fn straddle_commands_stay_finite_and_bounded(m in perturbed(measurement(&controllers()[2].1))) {
        check_command(&controllers()[2].0, &m);
    }

    #[test]
    fn front_plane_commands_stay_finite_and_bounded(m in perturbed(measurement(&controllers()[3].1))) {
        check_command(&controllers()[3].0, &m);
    }

    #[test]
    fn any_terrain_is_accepted_or_refused_without_panic(
        p in proptest::array::uniform3(prop_oneof![4 => -2.0f64..2.0, 1 => weird()]),
        th in proptest::array::uniform3(prop_oneof![4 => -1.6f64..1.6, 1 => weird()]),
    ) {
        let terrain = Terrain { p_front: p, theta_front: th };
        match Ctl::new(Paper::new(), Params::condition1(), terrain) {
            Ok(mut ctl) => {
                let m = measurement(&controllers()[0].1);
                if let Ok(cmd) = ctl.step(&m) {
                    prop_assert!(cmd.psi_dot.iter().all(|x| x.is_finite()));
                }
            }
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}

/// The perturbed measurements are mostly ones a controller must act on, not refuse.
#[test]
fn most_perturbed_measurements_are_accepted() {
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let strategy = perturbed(measurement(&controllers()[2].1));
    let mut accepted = 0;
    for _ in 0..1000 {
        let m = strategy.new_tree(&mut runner).unwrap().current();
        accepted += check_command(&controllers()[2].0, &m) as usize;
    }
    assert!(accepted > 300, "only {accepted} of 1000 accepted");
    eprintln!("{accepted} of 1000 perturbed straddling measurements accepted");
}
