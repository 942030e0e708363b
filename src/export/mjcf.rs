//! MJCF, MuJoCo's model format: the robot of a [`Build`] with its servos and
//! its wheels' velocimeters, alone or on a scenario's two planes. The one
//! source of the model `physics/mujoco_plant.py` simulates (it calls
//! [`document`] through the Python package) and of `snakecross export
//! --mjcf`. docs/physics.md says why each part is modelled so.
//!
//! Frames: link `j`'s body frame is at its front end with `x` toward the
//! tail; joint `psi_j` at its rear end turns link `j + 1` about `z` (odd
//! `j`, yaw) or `y` (even `j`, pitch), positive as the model's `psi_j`; the
//! wheel pair `k` sits on link `2k`'s rear end, the left wheel at `-y`.

use super::{Build, Placement, quaternion};
use kinematics::frames::FrontPlane;
use nalgebra::Vector3;
use std::fmt::Write;

/// Numbers separated by spaces, each as the shortest text that reads back
/// as the same `f64`.
fn nums(v: &[f64]) -> String {
    v.iter()
        .map(|x| x.to_string())
        .collect::<Vec<_>>()
        .join(" ")
}

/// The whole model: compiler and solver options, the geom classes, the
/// terrain (with a placement's terrain), the robot, its servos and sensors.
pub fn document(build: &Build, at: &Placement) -> String {
    let f = |name: &str| build.figure(name);
    let solref = format!("{} {}", f("contact_time"), f("contact_damping_ratio"));
    let terrain = at.terrain.as_ref().map_or(String::new(), |t| {
        terrain_xml(t.p_front, t.theta_front, f("block_length"))
    });
    format!(
        r#"<mujoco model="snakecross {name}">
  <!-- written by snakecross (src/export/mjcf.rs): `snakecross export` of the robot or scenario file, with its mjcf flag, writes it again -->
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{timestep}" gravity="0 0 {gravity}" integrator="implicitfast" cone="elliptic"/>
  <default>
    <default class="terrain"><geom group="2" contype="0" conaffinity="1" condim="3" friction="1 0 0" solref="{solref}"/></default>
    <default class="wheel"><geom contype="1" conaffinity="0" condim="3" friction="{wheel_friction} 0 0" solref="{solref}"/></default>
    <default class="housing"><geom contype="1" conaffinity="0" condim="3" mass="0" friction="{housing_friction} 0 0" rgba="0.6 0.6 0.7 1" solref="{solref}"/></default>
  </default>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1"/>
    {terrain}
    {robot}
  </worldbody>
  <actuator>
    {actuators}
  </actuator>
  <sensor>
    {sensors}
  </sensor>
</mujoco>"#,
        name = build.name,
        timestep = f("timestep"),
        gravity = -f("gravity"),
        wheel_friction = f("wheel_friction"),
        housing_friction = f("housing_friction"),
        robot = robot_xml(build, at),
        actuators = actuators_xml(build),
        sensors = sensors_xml(build),
    )
}

/// The rear ground up to the vertical plane through the edge, and the step
/// as a solid block below the front plane and beyond its edge
/// (`block_length` long).
fn terrain_xml(p: [f64; 3], theta: [f64; 3], length: f64) -> String {
    let depth = 2.0;
    let front = FrontPlane::new(p, theta);
    let rf = front.rotation;
    let centre = front.origin + rf * Vector3::new(length / 2.0, 0.0, -depth / 2.0);
    let block = format!(
        r#"<geom name="step" type="box" size="{} {} {}" pos="{}" quat="{}" class="terrain"/>"#,
        length / 2.0,
        length / 2.0,
        depth / 2.0,
        nums(centre.as_slice()),
        nums(&quaternion(&rf))
    );
    // the ground's front face: the vertical plane through the edge, facing
    // the front plane
    let edge = rf * Vector3::y();
    let mut ahead = Vector3::new(edge.y, -edge.x, 0.0);
    let x_f = rf * Vector3::x();
    if ahead.x * x_f.x + ahead.y * x_f.y < 0.0 {
        ahead = -ahead;
    }
    let norm = (ahead.x * ahead.x + ahead.y * ahead.y + ahead.z * ahead.z).sqrt();
    let ahead = ahead / norm;
    let yaw = ahead.y.atan2(ahead.x);
    let g_centre = [
        p[0] - ahead.x * length / 2.0,
        p[1] - ahead.y * length / 2.0,
        -depth / 2.0,
    ];
    let ground = format!(
        r#"<geom name="ground" type="box" size="{} {} {}" pos="{}" quat="{}" class="terrain"/>"#,
        length / 2.0,
        length,
        depth / 2.0,
        nums(&g_centre),
        nums(&quaternion(&turned(yaw)))
    );
    ground + "\n" + &block
}

/// The turn by `yaw` about `z` as (1)'s product with no roll or pitch:
/// `rot_z` alone keeps `-sin 0 = -0`, which would write a zero yaw's
/// quaternion as `1 0 0 -0`.
fn turned(yaw: f64) -> nalgebra::Matrix3<f64> {
    FrontPlane::new([0.0; 3], [0.0, 0.0, yaw]).rotation
}

/// The robot's bodies from the head, which floats (a free joint) at the
/// placement's pose one wheel radius above the ground.
fn robot_xml(b: &Build, at: &Placement) -> String {
    let mut inner = String::new();
    for j in (2..=2 * b.wheels).rev() {
        inner = link_xml(b, j, &inner);
    }
    let head = [at.head[0], at.head[1], b.wheel_radius];
    let r1 = turned(at.heading);
    format!(
        r#"<body name="link1" pos="{}" quat="{}"><freejoint name="root"/>{}</body>"#,
        nums(&head),
        nums(&quaternion(&r1)),
        link_xml(b, 1, &inner)
    )
}

/// Link `j` (1-based): its mass box, its housing capsule, the wheel pair at
/// the rear end of even links, and the joint to link `j + 1` with `inner`
/// (the links behind) inside.
fn link_xml(b: &Build, j: usize, inner: &str) -> String {
    let n = b.wheels;
    let length = b.link_lengths[j - 1];
    let mass = b.link_masses[j - 1];
    let [ixx, iyy, izz] = b.link_inertia(j);
    // the head and the tail are the robot's ends: the end links' capsules stop there
    let r = b.figure("housing_radius");
    let start = if j == 1 { r } else { 0.0 };
    let end = if j == 2 * n { length - r } else { length };
    let mut xml = vec![
        format!(
            r#"<inertial pos="{} 0 0" mass="{mass}" diaginertia="{ixx} {iyy} {izz}"/>"#,
            length / 2.0
        ),
        format!(
            r#"<geom name="housing{j}" type="capsule" fromto="{start} 0 0 {end} 0 0" size="{r}" class="housing"/>"#
        ),
    ];
    if j.is_multiple_of(2) {
        let k = j / 2;
        let half = b.wheel_track / 2.0;
        let r_w = b.wheel_radius;
        // a cylinder's axis is its local z: turned onto the axle (y)
        let shape = if b.cylinder_wheels() {
            format!(
                r#"type="cylinder" size="{r_w} {}" quat="0.7071067811865476 0.7071067811865476 0 0""#,
                b.figure("tread_width") / 2.0
            )
        } else {
            format!(r#"type="sphere" size="{r_w}""#)
        };
        for (i, (side, y)) in [("l", -half), ("r", half)].into_iter().enumerate() {
            let mut w = String::new();
            let _ = write!(
                w,
                r#"<body name="wheel{k}{side}" pos="{length} {y} 0"><joint name="spin{k}{side}" type="hinge" axis="0 1 0" damping="{}"/><geom name="wheel{k}{side}" {shape} mass="{}" class="wheel"/><site name="wheel{k}{side}"/></body>"#,
                b.figure("wheel_drag"),
                b.wheel_masses[2 * (k - 1) + i]
            );
            xml.push(w);
        }
    }
    if j < 2 * n {
        let axis = if j % 2 == 1 { "0 0 1" } else { "0 1 0" };
        let stop = b.joint_limit + b.figure("joint_stop_margin");
        xml.push(format!(
            r#"<body name="link{}" pos="{length} 0 0"><joint name="psi{j}" type="hinge" axis="{axis}" range="{} {stop}" armature="{}"/>{inner}</body>"#,
            j + 1,
            -stop,
            b.figure("servo_armature")
        ));
    }
    xml.join("\n")
}

/// Servos: torque = kp (q_target - q) + kd (rate - q_dot), clamped; the
/// control carries kp q_target + kd rate (a general actuator with that bias).
fn actuators_xml(b: &Build) -> String {
    let (kp, kd, tau) = (
        b.figure("servo_stiffness"),
        b.figure("servo_damping"),
        b.figure("servo_torque"),
    );
    (1..2 * b.wheels)
        .map(|j| {
            format!(
                r#"<general name="servo{j}" joint="psi{j}" gainprm="1" biasprm="0 {} {}" biastype="affine" forcerange="{} {tau}"/>"#,
                -kp, -kd, -tau
            )
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Each wheel's velocity at its centre in its own frame (`y` along the
/// axle), computed by MuJoCo in each step: the skid's measure.
fn sensors_xml(b: &Build) -> String {
    (1..=b.wheels)
        .flat_map(|k| {
            ["l", "r"].map(|s| format!(r#"<velocimeter name="skid{k}{s}" site="wheel{k}{s}"/>"#))
        })
        .collect::<Vec<_>>()
        .join("\n")
}
