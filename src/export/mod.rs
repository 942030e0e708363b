//! The robot in the formats the robotics ecosystem reads: MJCF, the model
//! the MuJoCo plant simulates ([`mjcf`]), and URDF, for RViz, Foxglove and
//! any URDF tool ([`urdf`]); and a robot file read back from a URDF
//! ([`urdf_import`]). Both writers take one [`Build`]: the robot file's
//! geometry with a physics build's masses, track and figures.

pub mod mjcf;
pub mod urdf;
pub mod urdf_import;

use crate::sim::physical::FIGURES;
use controller::Terrain;
use kinematics::Geometry;
use nalgebra::Matrix3;
use serde::Deserialize;
use std::collections::BTreeMap;

/// One build of the robot: its links, wheels and joints as a physics model
/// builds them. The geometry is the robot file's; the masses, the track
/// and the figures (`sim::physical::FIGURES`, every one present) may be a
/// drawn build's.
#[derive(Clone, Debug, Deserialize)]
pub struct Build {
    /// The model's name: the robot file's `name`, or a scenario's.
    pub name: String,
    /// Number of wheel pairs `n` (2n links, 2n-1 joints).
    pub wheels: usize,
    /// `l_1 .. l_2n`, head link first \[m\].
    pub link_lengths: Vec<f64>,
    /// Each link's mass, head first \[kg\].
    pub link_masses: Vec<f64>,
    /// Each wheel's mass, left then right of each pair, head pair first \[kg\].
    pub wheel_masses: Vec<f64>,
    /// `r_w` \[m\].
    pub wheel_radius: f64,
    /// Wheel centre to wheel centre across an axle \[m\].
    pub wheel_track: f64,
    /// `psi_lim` \[rad\].
    pub joint_limit: f64,
    /// Every physical figure by name (their units in `FIGURES`).
    pub figures: BTreeMap<String, f64>,
}

impl Build {
    /// The robot file's body with every figure at its default.
    pub fn nominal(g: &Geometry) -> Build {
        Build {
            name: g.name.clone(),
            wheels: g.wheels,
            link_lengths: g.link_lengths.clone(),
            link_masses: g.link_masses.clone(),
            wheel_masses: vec![g.wheel_mass; 2 * g.wheels],
            wheel_radius: g.wheel_radius,
            wheel_track: g.wheel_track,
            joint_limit: g.joint_limit,
            figures: FIGURES
                .iter()
                .filter(|f| f.name != "wheel_track")
                .map(|f| (f.name.to_string(), f.default))
                .collect(),
        }
    }

    /// A scenario's build: its `[plant]`, else the defaults (what
    /// `snakecross describe` resolves).
    pub fn of_scenario(sc: &crate::sim::scenario::Scenario) -> Build {
        let mut build = Build::nominal(&sc.setup.geometry);
        build.name.clone_from(&sc.name);
        for (name, &v) in &sc.plant.figures {
            if name == "wheel_track" {
                build.wheel_track = v;
            } else {
                build.figures.insert(name.clone(), v);
            }
        }
        if let Some(m) = &sc.plant.link_masses {
            build.link_masses.clone_from(m);
        }
        if let Some(m) = &sc.plant.wheel_masses {
            build.wheel_masses.clone_from(m);
        }
        build
    }

    /// The figure `name`: the build's, else its default.
    pub fn figure(&self, name: &str) -> f64 {
        self.figures.get(name).copied().unwrap_or_else(|| {
            FIGURES
                .iter()
                .find(|f| f.name == name)
                .map_or(f64::NAN, |f| f.default)
        })
    }

    /// The `j`-th link's mass box: its inertia about its centre
    /// `[ixx, iyy, izz]` \[kg m^2\] (a box of the link's length,
    /// `link_width` and `link_height`; x along the link).
    pub fn link_inertia(&self, j: usize) -> [f64; 3] {
        let (length, mass) = (self.link_lengths[j - 1], self.link_masses[j - 1]);
        let (w, h) = (self.figure("link_width"), self.figure("link_height"));
        [
            mass * (w * w + h * h) / 12.0,
            mass * (length * length + h * h) / 12.0,
            mass * (length * length + w * w) / 12.0,
        ]
    }

    /// Whether the wheels are cylinders (`wheel_cylinder` 1) rather than
    /// spheres (0).
    pub fn cylinder_wheels(&self) -> bool {
        self.figure("wheel_cylinder") >= 0.5
    }
}

/// Where a model puts the robot: on the terrain (a scenario's) or alone,
/// the head at `head` on the ground, its heading `heading`.
#[derive(Clone, Debug)]
pub struct Placement {
    /// The two planes (a scenario's true terrain); `None`: the robot alone.
    pub terrain: Option<Terrain>,
    /// Head `[x, y]` on the rear plane \[m\].
    pub head: [f64; 2],
    /// `theta_h` \[rad\].
    pub heading: f64,
}

impl Placement {
    /// The robot alone at the origin, its head toward +x.
    pub const ALONE: Placement = Placement {
        terrain: None,
        head: [0.0, 0.0],
        heading: std::f64::consts::PI,
    };

    /// A scenario's terrain and initial pose.
    pub fn of_scenario(sc: &crate::sim::scenario::Scenario) -> Placement {
        Placement {
            terrain: Some(sc.setup.terrain),
            head: sc.initial.head,
            heading: sc.initial.heading,
        }
    }
}

/// The unit quaternion `[w, x, y, z]` of a rotation matrix, by the largest
/// component first (as MuJoCo's `mju_mat2Quat`, so a model written here
/// reads as the same numbers there).
pub(crate) fn quaternion(r: &Matrix3<f64>) -> [f64; 4] {
    let m = |i: usize, j: usize| r[(i, j)];
    let trace = m(0, 0) + m(1, 1) + m(2, 2);
    let mut q = if trace > 0.0 {
        let w = 0.5 * (1.0 + trace).sqrt();
        [
            w,
            0.25 * (m(2, 1) - m(1, 2)) / w,
            0.25 * (m(0, 2) - m(2, 0)) / w,
            0.25 * (m(1, 0) - m(0, 1)) / w,
        ]
    } else if m(0, 0) > m(1, 1) && m(0, 0) > m(2, 2) {
        let x = 0.5 * (1.0 + m(0, 0) - m(1, 1) - m(2, 2)).sqrt();
        [
            0.25 * (m(2, 1) - m(1, 2)) / x,
            x,
            0.25 * (m(0, 1) + m(1, 0)) / x,
            0.25 * (m(0, 2) + m(2, 0)) / x,
        ]
    } else if m(1, 1) > m(2, 2) {
        let y = 0.5 * (1.0 - m(0, 0) + m(1, 1) - m(2, 2)).sqrt();
        [
            0.25 * (m(0, 2) - m(2, 0)) / y,
            0.25 * (m(0, 1) + m(1, 0)) / y,
            y,
            0.25 * (m(1, 2) + m(2, 1)) / y,
        ]
    } else {
        let z = 0.5 * (1.0 - m(0, 0) - m(1, 1) + m(2, 2)).sqrt();
        [
            0.25 * (m(1, 0) - m(0, 1)) / z,
            0.25 * (m(0, 2) + m(2, 0)) / z,
            0.25 * (m(1, 2) + m(2, 1)) / z,
            z,
        ]
    };
    // MuJoCo's normalisation: only off unit length by more than its
    // mjMINVAL, by the inverse
    let norm = ((q[0] * q[0] + q[1] * q[1]) + (q[2] * q[2] + q[3] * q[3])).sqrt();
    if (norm - 1.0).abs() > 1e-15 {
        let inverse = 1.0 / norm;
        q.iter_mut().for_each(|x| *x *= inverse);
    }
    q
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quaternion_turns_vectors_as_its_matrix_does() {
        for theta in [
            [0.1, -0.2, 0.3],
            [0.0, 0.0, 3.1],
            [2.9, 0.4, -1.2],
            [0.0, 1.5, 0.0],
        ] {
            let r = kinematics::frames::FrontPlane::new([0.0; 3], theta).rotation;
            let [w, x, y, z] = quaternion(&r);
            let q =
                nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z));
            for v in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.3, -0.5, 0.8]] {
                let v = nalgebra::Vector3::from(v);
                assert!((q * v - r * v).amax() < 1e-14, "{theta:?} {v:?}");
            }
        }
    }
}
