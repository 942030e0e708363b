//! URDF, the robot description every ROS tool reads (RViz, Foxglove,
//! MoveIt, MuJoCo's URDF compiler): the links, the yaw and pitch joints with
//! their limits and the wheels of a [`Build`], as the MJCF of [`super::mjcf`]
//! builds them (the same frames, masses, inertias and collision shapes).
//!
//! URDF has no free joint: `link1`, the head link, is the root. It has no
//! capsule either: a link's housing is a cylinder with a sphere at each
//! end. What a robot file holds beyond the body (the controller's
//! `max_connection_wheels` and `head_adaptive_wheels`) is kept in a
//! `<snakecross>` element, which URDF tools ignore and
//! [`super::urdf_import`] reads back.

use super::Build;
use std::f64::consts::FRAC_PI_2;
use urdf_rs::{
    Axis, Collision, Geometry, Inertia, Inertial, Joint, JointLimit, JointType, Link, LinkName,
    Mass, Pose, Robot, Vec3, Visual,
};

/// What the robot file holds beyond the body, for the `<snakecross>` element.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extra {
    /// The largest `|psi_dot|` the controller commands \[rad/s\] (also each
    /// joint's URDF velocity limit).
    pub joint_speed_limit: f64,
    /// `n_c_max`: the largest connection part generated for.
    pub max_connection_wheels: usize,
    /// `n_h`: the wheels of the head adaptive motion.
    pub head_adaptive_wheels: usize,
}

/// The URDF document of `build`.
pub fn document(build: &Build, extra: &Extra) -> Result<String, urdf_rs::UrdfError> {
    let text = urdf_rs::write_to_string(&robot(build, extra))?;
    let element = format!(
        "  <snakecross joint_speed_limit=\"{}\" max_connection_wheels=\"{}\" head_adaptive_wheels=\"{}\"/>\n",
        extra.joint_speed_limit, extra.max_connection_wheels, extra.head_adaptive_wheels
    );
    let header = "<?xml version=\"1.0\"?>\n<!-- written by snakecross (src/export/urdf.rs): \
                  `snakecross export` of the robot file, with its urdf flag, writes it again -->\n";
    let end = text.rfind("</robot>").unwrap_or(text.len());
    Ok(format!(
        "{header}{}{element}{}\n",
        &text[..end],
        &text[end..]
    ))
}

fn pose(xyz: [f64; 3], rpy: [f64; 3]) -> Pose {
    Pose {
        xyz: Vec3(xyz),
        rpy: Vec3(rpy),
    }
}

fn inertial(at: [f64; 3], mass: f64, [ixx, iyy, izz]: [f64; 3]) -> Inertial {
    Inertial {
        origin: pose(at, [0.0; 3]),
        mass: Mass { value: mass },
        inertia: Inertia {
            ixx,
            iyy,
            izz,
            ..Inertia::default()
        },
    }
}

/// One shape, as a visual and a collision.
fn shape(origin: Pose, geometry: Geometry) -> (Visual, Collision) {
    (
        Visual {
            name: None,
            origin: origin.clone(),
            geometry: geometry.clone(),
            material: None,
        },
        Collision {
            name: None,
            origin,
            geometry,
        },
    )
}

/// The URDF model of `build`.
pub fn robot(b: &Build, extra: &Extra) -> Robot {
    let n = b.wheels;
    let mut links = Vec::new();
    let mut joints = Vec::new();
    for j in 1..=2 * n {
        links.push(body_link(b, j));
        if j < 2 * n {
            joints.push(body_joint(b, j, extra));
        }
        if j.is_multiple_of(2) {
            let k = j / 2;
            for (i, (side, y)) in [("l", -b.wheel_track / 2.0), ("r", b.wheel_track / 2.0)]
                .into_iter()
                .enumerate()
            {
                links.push(wheel_link(b, k, side, b.wheel_masses[2 * (k - 1) + i]));
                joints.push(wheel_joint(b, k, side, y));
            }
        }
    }
    Robot {
        name: b.name.clone(),
        version: None,
        links,
        joints,
        materials: Vec::new(),
    }
}

/// Link `j`: its mass box's inertia at its midpoint, and the MJCF's housing
/// capsule from `start` to `end` along `x` as a cylinder and two spheres.
fn body_link(b: &Build, j: usize) -> Link {
    let r = b.figure("housing_radius");
    let length = b.link_lengths[j - 1];
    let start = if j == 1 { r } else { 0.0 };
    let end = if j == 2 * b.wheels {
        length - r
    } else {
        length
    };
    let housing = [
        shape(
            pose([(start + end) / 2.0, 0.0, 0.0], [0.0, FRAC_PI_2, 0.0]),
            Geometry::Cylinder {
                radius: r,
                length: end - start,
            },
        ),
        shape(
            pose([start, 0.0, 0.0], [0.0; 3]),
            Geometry::Sphere { radius: r },
        ),
        shape(
            pose([end, 0.0, 0.0], [0.0; 3]),
            Geometry::Sphere { radius: r },
        ),
    ];
    let (visual, collision) = housing.into_iter().unzip();
    Link {
        name: format!("link{j}"),
        inertial: inertial(
            [length / 2.0, 0.0, 0.0],
            b.link_masses[j - 1],
            b.link_inertia(j),
        ),
        visual,
        collision,
    }
}

/// Joint `psi_j` at link `j`'s rear end: yaw (`z`) for odd `j`, pitch
/// (`y`) for even, within `+-psi_lim`.
fn body_joint(b: &Build, j: usize, extra: &Extra) -> Joint {
    let axis = if j % 2 == 1 {
        [0.0, 0.0, 1.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    Joint {
        name: format!("psi{j}"),
        joint_type: JointType::Revolute,
        origin: pose([b.link_lengths[j - 1], 0.0, 0.0], [0.0; 3]),
        parent: LinkName {
            link: format!("link{j}"),
        },
        child: LinkName {
            link: format!("link{}", j + 1),
        },
        axis: Axis { xyz: Vec3(axis) },
        limit: JointLimit {
            lower: -b.joint_limit,
            upper: b.joint_limit,
            effort: b.figure("servo_torque"),
            velocity: extra.joint_speed_limit,
            ..JointLimit::default()
        },
        calibration: None,
        dynamics: None,
        mimic: None,
        safety_controller: None,
    }
}

/// Wheel `k`'s `side` on its axle at `y`: a continuous joint about `y` at
/// link `2k`'s rear end, with the bearing's drag.
fn wheel_joint(b: &Build, k: usize, side: &str, y: f64) -> Joint {
    Joint {
        name: format!("spin{k}{side}"),
        joint_type: JointType::Continuous,
        origin: pose([b.link_lengths[2 * k - 1], y, 0.0], [0.0; 3]),
        parent: LinkName {
            link: format!("link{}", 2 * k),
        },
        child: LinkName {
            link: format!("wheel{k}{side}"),
        },
        axis: Axis {
            xyz: Vec3([0.0, 1.0, 0.0]),
        },
        limit: JointLimit::default(),
        calibration: None,
        dynamics: Some(urdf_rs::Dynamics {
            damping: b.figure("wheel_drag"),
            friction: 0.0,
        }),
        mimic: None,
        safety_controller: None,
    }
}

/// Wheel `k`'s `side` ("l" or "r"): a sphere of `r_w`, or a cylinder of
/// `r_w` and `tread_width` on the axle (`y`), with a solid body's inertia.
fn wheel_link(b: &Build, k: usize, side: &str, mass: f64) -> Link {
    let r_w = b.wheel_radius;
    let (origin, geometry, inertia) = if b.cylinder_wheels() {
        let w = b.figure("tread_width");
        let across = mass * (3.0 * r_w * r_w + w * w) / 12.0;
        (
            pose([0.0; 3], [FRAC_PI_2, 0.0, 0.0]),
            Geometry::Cylinder {
                radius: r_w,
                length: w,
            },
            [across, mass * r_w * r_w / 2.0, across],
        )
    } else {
        let i = 0.4 * mass * r_w * r_w;
        (
            pose([0.0; 3], [0.0; 3]),
            Geometry::Sphere { radius: r_w },
            [i; 3],
        )
    };
    let (visual, collision) = shape(origin, geometry);
    Link {
        name: format!("wheel{k}{side}"),
        inertial: inertial([0.0; 3], mass, inertia),
        visual: vec![visual],
        collision: vec![collision],
    }
}
