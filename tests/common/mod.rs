//! Helpers shared by the integration tests: a small deterministic random
//! source and random states of a robot.
#![allow(dead_code)]

use kinematics::{Geometry, Redundancy, State};
use snakecross::sim::faults::Noise;

/// Deterministic random numbers for test states (the simulation's own
/// SplitMix64 source, started at the seed itself).
pub struct Rng(Noise);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(Noise::from_state(seed))
    }
    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.0.uniform()
    }
}

/// A random state: joints within 80 % of the limit, a tilted front plane.
pub fn random_state<const NJ: usize>(rng: &mut Rng, g: &Geometry) -> State<NJ> {
    let lim = 0.8 * g.joint_limit;
    State {
        w_h: [
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-3.1, 3.1),
        ],
        psi: std::array::from_fn(|_| rng.uniform(-lim, lim)),
        p_front: [
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-0.2, 0.2),
        ],
        theta_front: [
            rng.uniform(-0.4, 0.4),
            rng.uniform(-0.4, 0.4),
            rng.uniform(-3.1, 3.1),
        ],
        redundancy: Redundancy {
            d_d: rng.uniform(0.05, 0.3),
            d_r: rng.uniform(0.05, 0.3),
            g1: rng.uniform(0.1, 1.0),
            g2: rng.uniform(0.1, 1.0),
        },
        w_r: [
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-3.1, 3.1),
        ],
    }
}

/// Largest error of `got` against `want`: absolute, or relative where `|want| > 1`.
pub fn scaled_error(got: f64, want: f64) -> f64 {
    (got - want).abs() / want.abs().max(1.0)
}

/// The replies `serve` wrote, one JSON object a line, each without its
/// `line` number (so replies of two sessions with other lines between can
/// be compared).
pub fn replies_without_line_numbers(output: &[u8]) -> Vec<serde_json::Value> {
    String::from_utf8(output.to_vec())
        .unwrap()
        .lines()
        .map(|l| {
            let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
            v.as_object_mut().unwrap().remove("line");
            v
        })
        .collect()
}
