//! `bench ROBOT.toml`: time a robot's kinematics the way a user's control loop
//! would call them, generated against run-time num-dual and finite
//! differences, with the accuracy of each (like Pinocchio's timings tool).
//!
//! Wall-clock loops (median of repeats) for a quick look at one's own robot;
//! the figures in BENCHMARKS.md come from the criterion benchmarks.

use anyhow::{Result, anyhow};
use kinematics::interface::RobotVisitor;
use kinematics::{
    Bundle, Config, FiniteDifference, ForwardAd, Geometry, ModelRobot, Redundancy, RobotKinematics,
    State, all_configs,
};
use std::hint::black_box;
use std::time::Instant;

/// A deterministic spread of states: joints within ±0.8 rad, a tilted front plane.
fn states<const NJ: usize>(count: usize) -> Vec<State<NJ>> {
    let mut seed = 0x5eed_u64;
    let mut u = move |lo: f64, hi: f64| {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
    };
    (0..count)
        .map(|_| State {
            w_h: [u(-0.5, 0.5), u(-0.5, 0.5), u(2.6, 3.6)],
            psi: std::array::from_fn(|_| u(-0.8, 0.8)),
            p_front: [u(0.4, 0.8), u(-0.2, 0.2), u(0.0, 0.15)],
            theta_front: [u(-0.15, 0.15), u(-0.15, 0.15), u(-0.3, 0.3)],
            redundancy: Redundancy {
                d_d: 0.25,
                d_r: 0.25,
                g1: 0.7,
                g2: 0.3,
            },
            w_r: [u(-0.5, 0.5), u(-0.5, 0.5), u(2.6, 3.6)],
        })
        .collect()
}

/// Median time per call \[ns\] of `f` over `states`, 5 repeats.
fn time<S>(states: &[S], mut f: impl FnMut(&S)) -> f64 {
    let reps = (200_000 / states.len().max(1)).clamp(1, 200);
    let mut runs: Vec<f64> = (0..5)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..reps {
                for s in states {
                    f(black_box(s));
                }
            }
            start.elapsed().as_secs_f64() * 1e9 / (reps * states.len()) as f64
        })
        .collect();
    runs.sort_by(f64::total_cmp);
    runs[2]
}

struct Timings {
    states: usize,
    geometry: Geometry,
    scenario: Option<snakecross::sim::scenario::Scenario>,
}

/// Median time of one control step \[ns\]: the scenario is simulated, the
/// controller replayed into the middle of its first straddle interval, and
/// steps timed on the next cycles (no switch among them).
fn control_step_time<
    const N: usize,
    const NJ: usize,
    const MC: usize,
    R: RobotKinematics<N, NJ, MC>,
>(
    robot: &R,
    sc: &snakecross::sim::scenario::Scenario,
) -> Result<f64> {
    use controller::{Controller, Measurement, Terrain};
    let rows = snakecross::sim::run::run(sc, Default::default())?.rows;
    let first = rows
        .iter()
        .position(|r| r.status.phase == controller::Phase::Straddle)
        .ok_or_else(|| {
            anyhow!(
                "{}: the run never reaches the straddle phase",
                sc.setup.file
            )
        })?;
    let start = first + 10;
    let stop = (start + 8).min(rows.len());
    let m = |r: &snakecross::sim::log::Row| r.as_measurement::<NJ>();
    let terrain = Terrain {
        p_front: sc.setup.terrain.p_front,
        theta_front: sc.setup.terrain.theta_front,
    };
    let mut ctl = Controller::<_, N, NJ, MC>::new(robot, sc.setup.params, terrain)?;
    for r in &rows[..start] {
        ctl.step(&m(r))?;
    }
    let next: Vec<Measurement<NJ>> = rows[start..stop].iter().map(m).collect();
    // Each step starts from a copy of the controller at `start` (time never
    // goes back for it); the copy's own cost is timed apart and taken off.
    let step_and_copy = time(&next, |x| {
        let mut c = ctl.clone();
        black_box(c.step(x).ok());
    });
    let copy = time(&next, |_| {
        black_box(ctl.clone());
    });
    Ok(step_and_copy - copy)
}

/// Run-time evaluation of the same model: num-dual, forward and central differences.
type Methods<const N: usize, const NJ: usize, const MC: usize> =
    [(&'static str, Box<dyn RobotKinematics<N, NJ, MC>>); 3];

fn methods<const N: usize, const NJ: usize, const MC: usize>(g: &Geometry) -> Methods<N, NJ, MC> {
    [
        ("num-dual", Box::new(ModelRobot::new(g.clone(), ForwardAd))),
        (
            "forward FD",
            Box::new(ModelRobot::new(g.clone(), FiniteDifference::FORWARD)),
        ),
        (
            "central FD",
            Box::new(ModelRobot::new(g.clone(), FiniteDifference::CENTRAL)),
        ),
    ]
}

/// The table's name of a configuration, and the kind it stands for (one row per kind).
fn kind_of(config: Config, wheels: usize) -> (String, String) {
    let kind = match config {
        Config::Straddle { n_c, i_fe } if config.is_tail(wheels) => {
            format!("tail n_c={n_c} (i_fe={i_fe})")
        }
        Config::Straddle { n_c, i_fe } => format!("straddle n_c={n_c} (i_fe={i_fe})"),
        Config::FreeTail { .. } => "free tail".to_string(),
        Config::Flat => "flat".to_string(),
    };
    let key = kind.split(" (").next().unwrap_or_default().to_string();
    (kind, key)
}

/// One table row: the generated code's time for `config`, each method's
/// time and ratio, and each method's largest error against the generated code.
fn config_row<const N: usize, const NJ: usize, const MC: usize>(
    robot: &impl RobotKinematics<N, NJ, MC>,
    methods: &Methods<N, NJ, MC>,
    config: Config,
    ss: &[State<NJ>],
) -> String {
    let mut out = Bundle::<N, MC>::zeros();
    let t_gen = time(ss, |s| {
        robot.evaluate(config, s, &mut out).ok();
        black_box(&out);
    });
    let mut row = vec![format!("{t_gen:.0}")];
    let mut ratios = Vec::new();
    let mut errors = Vec::new();
    for (_, m) in methods {
        let t = time(ss, |s| {
            m.evaluate(config, s, &mut out).ok();
            black_box(&out);
        });
        row.push(format!("{t:.0}"));
        ratios.push(t / t_gen);
        // accuracy against the generated result, over the same states
        let (mut want, mut got) = (Bundle::<N, MC>::zeros(), Bundle::<N, MC>::zeros());
        let mut worst: f64 = 0.0;
        for s in ss {
            robot.evaluate(config, s, &mut want).ok();
            m.evaluate(config, s, &mut got).ok();
            for ((.., a), (.., b)) in got.values().into_iter().zip(want.values()) {
                worst = worst.max((a - b).abs() / b.abs().max(1.0));
            }
        }
        errors.push(format!("{worst:.1e}"));
    }
    format!(
        "{} | {:.1}x | {:.1}x | {}",
        row.join(" | "),
        ratios[0],
        ratios[2],
        errors.join(" | ")
    )
}

/// The head adaptive motion's row: times and ratios.
fn head_row<const N: usize, const NJ: usize, const MC: usize>(
    robot: &impl RobotKinematics<N, NJ, MC>,
    methods: &Methods<N, NJ, MC>,
    ss: &[State<NJ>],
) -> String {
    let mut head = kinematics::HeadBundle::<N, NJ>::default();
    let t_gen = time(ss, |s| {
        robot.evaluate_head(s, &mut head);
        black_box(&head);
    });
    let others: Vec<f64> = methods
        .iter()
        .map(|(_, m)| {
            time(ss, |s| {
                m.evaluate_head(s, &mut head);
                black_box(&head);
            })
        })
        .collect();
    format!(
        "{t_gen:.0} | {:.0} | {:.0} | {:.0} | {:.1}x | {:.1}x | | | |",
        others[0],
        others[1],
        others[2],
        others[0] / t_gen,
        others[2] / t_gen
    )
}

impl RobotVisitor for Timings {
    type Output = Result<()>;
    fn visit<const N: usize, const NJ: usize, const MC: usize, R: RobotKinematics<N, NJ, MC>>(
        self,
        robot: &R,
    ) -> Result<()> {
        let g = self.geometry.clone();
        let ss = states::<NJ>(self.states);
        let methods = methods::<N, NJ, MC>(&g);
        println!(
            "| configuration | generated [ns] | num-dual [ns] | forward FD [ns] | central FD [ns] | num-dual / gen | central FD / gen | err num-dual | err fwd FD | err central FD |"
        );
        println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |");
        let mut shown = std::collections::BTreeSet::new();
        for config in all_configs(&g) {
            let (kind, key) = kind_of(config, g.wheels);
            if shown.insert(key) {
                println!("| {kind} | {} |", config_row(robot, &methods, config, &ss));
            }
        }
        println!(
            "| head adaptive n_h={} | {}",
            g.head_adaptive_wheels,
            head_row(robot, &methods, &ss)
        );
        if let Some(sc) = &self.scenario {
            let t = control_step_time(robot, sc)?;
            println!(
                "\ncontrol step ({}): {:.2} us (median)",
                sc.setup.file,
                t / 1e3
            );
        }
        Ok(())
    }
}

pub fn run(
    root: &std::path::Path,
    robot: &std::path::Path,
    states: usize,
    scenario: Option<&std::path::Path>,
) -> Result<()> {
    if states == 0 {
        return Err(anyhow!(
            "--states must be at least 1 (the number of random states to time over)"
        ));
    }
    let scenario = scenario
        .map(|p| snakecross::sim::scenario::Scenario::from_file(p, root))
        .transpose()?;
    let g = Geometry::from_file(robot)?;
    let started = Instant::now();
    let module = codegen::generate_robot(&g, &robot.display().to_string())?;
    let seconds = started.elapsed().as_secs_f64();
    let ops = module.total_counts();
    println!(
        "{}: generation {seconds:.2} s, {} functions, {} lines; operations {} traced, {} simplified, {} live",
        robot.display(),
        module.functions.len(),
        module.code.lines().count(),
        ops.traced,
        ops.simplified,
        ops.live
    );
    let file = robot.display().to_string();
    snakecross::generated_robot::visit(
        &file,
        &file,
        &g,
        Timings {
            states,
            geometry: g.clone(),
            scenario,
        },
    )?
}
