//! Helpers shared by the integration tests: a small deterministic random
//! source and random states of a robot.
#![allow(dead_code)]

use kinematics::{Bundle, Geometry, Redundancy, State};

/// SplitMix64: deterministic, good enough to spread test states.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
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

/// Every number of a bundle, named, in a fixed order.
pub fn bundle_entries<const N: usize, const MC: usize>(b: &Bundle<N, MC>) -> Vec<(String, f64)> {
    let mut v = Vec::new();
    let mut push = |name: &str, s: &[f64]| {
        for (i, x) in s.iter().enumerate() {
            v.push((format!("{name}[{i}]"), *x));
        }
    };
    push("r", b.r.as_slice());
    push("h1", b.h1.as_slice());
    push("h2", b.h2.as_slice());
    push("w_f", b.w_f.as_slice());
    push("g1", b.g1.as_slice());
    push("g2", b.g2.as_slice());
    push("w_r", b.w_r.as_slice());
    push("je1", b.je1.as_slice());
    push("je2", b.je2.as_slice());
    push("je3", b.je3.as_slice());
    push("a1", b.a1.as_slice());
    push("b1", b.b1.as_slice());
    push("a2", b.a2.as_slice());
    push("b2", b.b2.as_slice());
    push("eta", b.eta.as_slice());
    push("d", b.d.as_slice());
    push("d_e", &[b.d_e]);
    push("v", &[b.v]);
    v
}

/// Largest error of `got` against `want`: absolute, or relative where `|want| > 1`.
pub fn scaled_error(got: f64, want: f64) -> f64 {
    (got - want).abs() / want.abs().max(1.0)
}
