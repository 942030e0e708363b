//! The figures a physics plant needs beyond the robot file, for one build
//! of the robot: a scenario's `[plant]` gives them as values, a family's
//! `[plant]` as ranges each run draws from (docs/physics.md, "Plausible
//! builds"). The controller's model never changes with them: a drawn
//! build is the world departing from the robot file.
//!
//! The defaults are the reference robot's (`physics/mujoco_plant.py`'s
//! `PhysicalDefaults`; `physics/test_plant.py` checks the two agree).

use super::faults::Noise;
use kinematics::range::Range;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One physical figure: its name in `[plant]`, default, unit and range.
#[derive(Clone, Copy, Debug)]
pub struct Figure {
    pub name: &'static str,
    pub default: f64,
    pub range: Range,
    pub doc: &'static str,
}

const fn figure(name: &'static str, default: f64, range: Range, doc: &'static str) -> Figure {
    Figure {
        name,
        default,
        range,
        doc,
    }
}

/// Every scalar figure, in `PhysicalDefaults`' order.
#[rustfmt::skip]
pub const FIGURES: [Figure; 22] = [
    figure("link_width", 0.05, Range::above(0.0, 1.0, "m"), "width of a link's mass box"),
    figure("link_height", 0.044, Range::above(0.0, 1.0, "m"), "height of a link's mass box"),
    figure("housing_radius", 0.022, Range::above(0.0, 1.0, "m"), "collision capsule along each link's centre line"),
    figure("servo_stiffness", 400.0, Range::above(0.0, 1e5, "N m/rad"), "servo kp"),
    figure("servo_damping", 3.0, Range::closed(0.0, 1e3, "N m s/rad"), "servo kd, on the rate error"),
    figure("servo_armature", 0.002, Range::closed(0.0, 1.0, "kg m^2"), "rotor inertia"),
    figure("servo_torque", 10.0, Range::above(0.0, 1e3, "N m"), "largest servo torque"),
    figure("servo_rate", 6.0, Range::above(0.0, 100.0, "rad/s"), "largest rate the servo follows"),
    figure("joint_stop_margin", 0.05, Range::above(0.0, 1.0, "rad"), "mechanical stop beyond psi_lim"),
    figure("wheel_friction", 1.0, Range::above(0.0, 10.0, ""), "Coulomb, wheel on terrain"),
    figure("wheel_drag", 2e-5, Range::closed(0.0, 1.0, "N m s/rad"), "wheel bearing drag"),
    figure("housing_friction", 0.5, Range::closed(0.0, 10.0, ""), "Coulomb, housing on terrain"),
    figure("gravity", 9.81, Range::above(0.0, 100.0, "m/s^2"), "gravity"),
    figure("timestep", 0.001, Range::closed(1e-5, 0.01, "s"), "physics step"),
    figure("settle_time", 1.0, Range::closed(0.0, 100.0, "s"), "settling on the wheels before t = 0"),
    figure("block_length", 5.0, Range::above(0.0, 1000.0, "m"), "the step's top beyond the edge"),
    figure("load_threshold", 0.05, Range::above(0.0, 100.0, "N"), "a wheel pressing harder is loaded"),
    figure("contact_time", 0.02, Range::closed(1e-4, 1.0, "s"), "contact softness: MuJoCo's solref time constant"),
    figure("contact_damping_ratio", 1.0, Range::above(0.0, 10.0, ""), "solref damping ratio"),
    figure("wheel_cylinder", 0.0, Range::closed(0.0, 1.0, ""), "1: each wheel a cylinder of tread_width; 0: a sphere"),
    figure("tread_width", 0.01, Range::above(0.0, 1.0, "m"), "a cylinder wheel's width"),
    figure("wheel_track", 0.08, Range::above(0.0, 1.0, "m"), "wheel centre to wheel centre (the plant's body; default the robot file's)"),
];

/// The largest mass of a link or wheel a build may have \[kg\].
const MASS: Range = Range::above(0.0, 1000.0, "kg");

/// A scenario's `[plant]`: the figures it sets (the others take their
/// defaults), and optionally every link's and wheel's mass in the plant's
/// body (the robot file's when absent).
// (no deny_unknown_fields: the flattened map takes every other key, and
// `check` refuses the ones that are no figure)
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
pub struct PlantFile {
    #[serde(flatten)]
    pub figures: BTreeMap<String, f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link_masses: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheel_masses: Option<Vec<f64>>,
}

impl PlantFile {
    /// Every figure known and in its range; the masses one per link (`2n`)
    /// and one per wheel (`2n`, left then right of each pair). The error
    /// names the key under `[plant]`.
    pub fn check(&self, wheels: usize) -> Result<(), (String, String)> {
        for (name, value) in &self.figures {
            let f = find(name).ok_or_else(|| {
                (
                    format!("plant.{name}"),
                    format!("no physical figure `{name}`; the figures: {}", names()),
                )
            })?;
            f.range
                .check(*value)
                .map_err(|r| (format!("plant.{name}"), r))?;
        }
        for (key, masses) in [
            ("link_masses", &self.link_masses),
            ("wheel_masses", &self.wheel_masses),
        ] {
            let Some(m) = masses else { continue };
            if m.len() != 2 * wheels {
                return Err((
                    format!("plant.{key}"),
                    format!("needs {} masses (2n), found {}", 2 * wheels, m.len()),
                ));
            }
            MASS.check_each(m)
                .map_err(|r| (format!("plant.{key}"), r))?;
        }
        Ok(())
    }
}

fn find(name: &str) -> Option<&'static Figure> {
    FIGURES.iter().find(|f| f.name == name)
}

fn names() -> String {
    FIGURES
        .iter()
        .map(|f| f.name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// One figure of a family's `[plant]`: a value every run takes, or a range
/// `[low, high]` each run draws from uniformly.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Drawn {
    Value(f64),
    Range([f64; 2]),
}

/// A family's `[plant]`: the build each run is given.
///
/// - any figure of [`FIGURES`] as a value or a range;
/// - `mass_scale = [low, high]`: each link's and each wheel's mass scaled
///   by its own draw (the robot file's masses the nominal);
/// - `wheel_cylinder_share`: the share of runs whose wheels are cylinders
///   (the others spheres);
/// - where `servo_stiffness` is drawn and `servo_damping` is not, the
///   damping scales with the square root of the stiffness from the
///   defaults (3 N m s/rad at 400 N m/rad): the same damping ratio.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
pub struct BuildRanges {
    #[serde(flatten)]
    pub figures: BTreeMap<String, Drawn>,
    #[serde(default, deserialize_with = "some_pair")]
    pub mass_scale: Option<[f64; 2]>,
    #[serde(default)]
    pub wheel_cylinder_share: Option<f64>,
}

impl BuildRanges {
    /// Every figure known, its value or both ends of its range in the
    /// figure's range with low <= high; the mass scale within (0, 10].
    pub fn check(&self) -> Result<(), (String, String)> {
        for (name, drawn) in &self.figures {
            let key = format!("plant.{name}");
            let f = find(name).ok_or_else(|| {
                (
                    key.clone(),
                    format!(
                        "no physical figure `{name}`; the figures: {}, mass_scale, wheel_cylinder_share",
                        names()
                    ),
                )
            })?;
            let ends = match drawn {
                Drawn::Value(v) => [*v, *v],
                Drawn::Range(r) => *r,
            };
            f.range.check_each(&ends).map_err(|r| (key.clone(), r))?;
            if ends[0] > ends[1] {
                return Err((
                    key,
                    format!(
                        "must be [low, high] with low <= high, found [{}, {}]",
                        ends[0], ends[1]
                    ),
                ));
            }
        }
        if let Some([a, b]) = self.mass_scale {
            Range::above(0.0, 10.0, "")
                .check_each(&[a, b])
                .map_err(|r| ("plant.mass_scale".to_string(), r))?;
            if a > b {
                return Err((
                    "plant.mass_scale".into(),
                    format!("must be [low, high] with low <= high, found [{a}, {b}]"),
                ));
            }
        }
        if let Some(s) = self.wheel_cylinder_share {
            Range::closed(0.0, 1.0, "")
                .check(s)
                .map_err(|r| ("plant.wheel_cylinder_share".to_string(), r))?;
        }
        Ok(())
    }

    /// Whether the family gives the plant anything (else every run is the
    /// scenario's own build).
    pub fn is_empty(&self) -> bool {
        self.figures.is_empty() && self.mass_scale.is_none() && self.wheel_cylinder_share.is_none()
    }

    /// The build of one run, drawn with `seed`, over the scenario's own
    /// `[plant]` (`base`): figures in [`FIGURES`]' order, then the masses
    /// (`link_masses` and `wheel_masses` the robot file's, nominal).
    pub fn draw(
        &self,
        seed: u64,
        base: &PlantFile,
        link_masses: &[f64],
        wheel_mass: f64,
    ) -> PlantFile {
        let mut noise = Noise::new(seed);
        let mut out = base.clone();
        let mut drew_stiffness = None;
        for f in &FIGURES {
            let Some(drawn) = self.figures.get(f.name) else {
                continue;
            };
            let value = match *drawn {
                Drawn::Value(v) => v,
                Drawn::Range([a, b]) => {
                    let v = a + (b - a) * noise.uniform();
                    if f.name == "servo_stiffness" {
                        drew_stiffness = Some(v);
                    }
                    v
                }
            };
            out.figures.insert(f.name.to_string(), value);
        }
        if let (Some(kp), false) = (drew_stiffness, self.figures.contains_key("servo_damping")) {
            let (kp0, kd0) = (
                find("servo_stiffness").map_or(400.0, |f| f.default),
                find("servo_damping").map_or(3.0, |f| f.default),
            );
            out.figures
                .insert("servo_damping".into(), kd0 * (kp / kp0).sqrt());
        }
        if let Some(share) = self.wheel_cylinder_share {
            let cylinder = noise.uniform() < share;
            out.figures
                .insert("wheel_cylinder".into(), f64::from(u8::from(cylinder)));
        }
        if let Some([a, b]) = self.mass_scale {
            let mut scaled = |m: f64| m * (a + (b - a) * noise.uniform());
            out.link_masses = Some(link_masses.iter().map(|&m| scaled(m)).collect());
            let wheels = link_masses.len();
            out.wheel_masses = Some((0..wheels).map(|_| scaled(wheel_mass)).collect());
        }
        out
    }
}

fn some_pair<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<[f64; 2]>, D::Error> {
    kinematics::file::exact(d).map(Some)
}

/// The build seed of run `k` (1-based) of a family drawn with `seed`: the
/// builds differ between runs and between families' seeds, and a run's
/// terrain does not depend on whether its family draws builds.
pub fn build_seed(seed: u64, k: usize) -> u64 {
    seed.wrapping_mul(1_000_003).wrapping_add(k as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ranges(text: &str) -> BuildRanges {
        toml::from_str(text).expect("valid [plant]")
    }

    /// A draw stays in its ranges, repeats with its seed and differs with
    /// another; damping follows the drawn stiffness at the reference
    /// damping ratio (kd / sqrt(kp) constant).
    #[test]
    fn a_build_is_drawn_within_its_ranges_and_repeats_with_its_seed() {
        let r = ranges(
            "servo_stiffness = [100.0, 1000.0]\nwheel_friction = [0.6, 1.2]\nhousing_friction = 0.4\nmass_scale = [0.8, 1.2]\nwheel_cylinder_share = 0.5\n",
        );
        r.check().expect("in range");
        let links = [0.065; 18];
        let mut cylinders = 0;
        for seed in 0..200 {
            let b = r.draw(seed, &PlantFile::default(), &links, 0.012);
            b.check(9).expect("a draw is a valid [plant]");
            let kp = b.figures["servo_stiffness"];
            assert!((100.0..=1000.0).contains(&kp));
            assert!((0.6..=1.2).contains(&b.figures["wheel_friction"]));
            assert_eq!(b.figures["housing_friction"], 0.4);
            let kd = b.figures["servo_damping"];
            assert!((kd / kp.sqrt() - 3.0 / 400f64.sqrt()).abs() < 1e-12);
            let lm = b.link_masses.as_ref().expect("masses drawn");
            assert_eq!(lm.len(), 18);
            assert!(lm.iter().all(|m| (0.052..=0.078).contains(m)));
            let wm = b.wheel_masses.as_ref().expect("masses drawn");
            assert!(wm.iter().all(|m| (0.0096..=0.0144).contains(m)));
            cylinders += b.figures["wheel_cylinder"] as usize;
            assert_eq!(b, r.draw(seed, &PlantFile::default(), &links, 0.012));
        }
        // even odds over 200 draws: 100 +- 4 standard deviations
        assert!((72..=128).contains(&cylinders), "{cylinders}");
        assert_ne!(
            r.draw(1, &PlantFile::default(), &links, 0.012),
            r.draw(2, &PlantFile::default(), &links, 0.012)
        );
    }

    #[test]
    fn an_unknown_figure_or_a_reversed_range_is_refused_by_key() {
        let (key, why) = ranges("servo_stifness = 300.0\n").check().unwrap_err();
        assert_eq!(key, "plant.servo_stifness");
        assert!(why.contains("servo_stiffness"), "{why}");
        let (key, why) = ranges("wheel_friction = [1.2, 0.6]\n").check().unwrap_err();
        assert_eq!(key, "plant.wheel_friction");
        assert!(why.contains("low <= high"), "{why}");
        let (key, _) = ranges("servo_stiffness = [-1.0, 10.0]\n")
            .check()
            .unwrap_err();
        assert_eq!(key, "plant.servo_stiffness");
        let p = PlantFile {
            link_masses: Some(vec![0.065; 5]),
            ..PlantFile::default()
        };
        let (key, why) = p.check(9).unwrap_err();
        assert_eq!(key, "plant.link_masses");
        assert!(why.contains("18 masses"), "{why}");
    }

    #[test]
    fn build_seeds_differ_between_runs_and_family_seeds() {
        let seeds: std::collections::BTreeSet<u64> = (1..=3)
            .flat_map(|s| (1..=200).map(move |k| build_seed(s, k)))
            .collect();
        assert_eq!(seeds.len(), 600);
    }
}
