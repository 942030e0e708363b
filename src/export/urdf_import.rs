//! A robot file from a URDF: the URDF must describe this project's kind of
//! robot, a chain of links from a root (the head link) joined by revolute
//! joints that alternate yaw (`z`) and pitch (`y`), the first a yaw joint,
//! with a pair of wheels on continuous joints about `y` at the rear end of
//! every second link. Anything else is refused, naming the link or joint.
//!
//! What a robot file holds beyond the body (`max_connection_wheels`,
//! `head_adaptive_wheels`, `joint_speed_limit`) comes from the
//! `<snakecross>` element [`super::urdf`] writes, or from the caller.

use super::urdf::Extra;
use kinematics::Geometry;
use std::collections::BTreeMap;
use urdf_rs::{Geometry as Shape, Joint, JointType, Robot};

/// Tolerance on the axes, origins and equal values a robot file cannot
/// tell apart (a URDF's numbers are decimal text).
const TOL: f64 = 1e-9;

/// What the URDF does not say and the robot file needs; `None` where the
/// `<snakecross>` element is to give it.
#[derive(Clone, Copy, Debug, Default)]
pub struct Given {
    /// `n_c_max`, the robot file's `max_connection_wheels`.
    pub max_connection_wheels: Option<usize>,
    /// `n_h`, the robot file's `head_adaptive_wheels`.
    pub head_adaptive_wheels: Option<usize>,
    /// The robot file's `joint_speed_limit` \[rad/s\] (else the
    /// `<snakecross>` element's, else the joints' URDF velocity limit).
    pub joint_speed_limit: Option<f64>,
}

/// The robot file of a URDF's text: TOML, checked by reading it back as a
/// robot file. `file` names the URDF in errors; `name` overrides the URDF
/// robot's name.
pub fn robot_file(
    text: &str,
    file: &str,
    name: Option<&str>,
    given: Given,
) -> Result<String, String> {
    let robot = urdf_rs::read_from_string(text).map_err(|e| format!("{file}: not a URDF: {e}"))?;
    let body = chain(&robot).map_err(|e| format!("{file}: {e}"))?;
    let extra = extra_of(text, file, given, body.speed)?;
    let name = name.unwrap_or(&robot.name);
    let toml = body.to_toml(name, &extra);
    Geometry::from_toml(&toml, file)
        .map_err(|e| format!("{file}: the robot it describes is refused: {e}"))?;
    Ok(toml)
}

/// The chain's body as a robot file needs it.
struct Body {
    link_lengths: Vec<f64>,
    link_masses: Vec<f64>,
    wheel_mass: f64,
    wheel_radius: f64,
    wheel_track: f64,
    joint_limit: f64,
    speed: Option<f64>,
}

impl Body {
    fn to_toml(&self, name: &str, extra: &Extra) -> String {
        let list = |v: &[f64]| {
            v.iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        };
        format!(
            "# A robot file read from a URDF by `snakecross import-urdf` (docs/model.md\n\
             # section 1 says what each key means). Generate its kinematics:\n\
             #   cargo run --release -p codegen\n\
             name = \"{name}\"\n\
             wheels = {wheels}\n\
             link_lengths = [{lengths}]\n\
             wheel_radius = {r_w}\n\
             joint_limit = {limit}\n\
             joint_speed_limit = {speed}\n\
             max_connection_wheels = {n_c}\n\
             head_adaptive_wheels = {n_h}\n\
             link_masses = [{masses}]\n\
             wheel_mass = {wheel_mass}\n\
             wheel_track = {track}\n",
            wheels = self.link_lengths.len() / 2,
            lengths = list(&self.link_lengths),
            r_w = self.wheel_radius,
            limit = self.joint_limit,
            speed = extra.joint_speed_limit,
            n_c = extra.max_connection_wheels,
            n_h = extra.head_adaptive_wheels,
            masses = list(&self.link_masses),
            wheel_mass = self.wheel_mass,
            track = self.wheel_track,
        )
    }
}

/// The `<snakecross>` element's values, each unless `given` has it.
/// `joints_speed` is the joints' common URDF velocity limit, the speed
/// limit where neither `given` nor the element says.
fn extra_of(
    text: &str,
    file: &str,
    given: Given,
    joints_speed: Option<f64>,
) -> Result<Extra, String> {
    let mut found: BTreeMap<String, String> = BTreeMap::new();
    let mut reader = quick_xml::Reader::from_str(text);
    loop {
        match reader.read_event() {
            Ok(quick_xml::events::Event::Empty(e) | quick_xml::events::Event::Start(e))
                if e.name().as_ref() == b"snakecross" =>
            {
                for a in e.attributes().flatten() {
                    let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
                    let value = String::from_utf8_lossy(&a.value).into_owned();
                    found.insert(key, value);
                }
            }
            Ok(quick_xml::events::Event::Eof) => break,
            Err(e) => return Err(format!("{file}: not XML: {e}")),
            _ => {}
        }
    }
    fn read<T: std::str::FromStr>(
        found: &BTreeMap<String, String>,
        key: &str,
        given: Option<T>,
        file: &str,
        flag: &str,
    ) -> Result<T, String> {
        if let Some(v) = given {
            return Ok(v);
        }
        let Some(text) = found.get(key) else {
            return Err(format!(
                "{file}: no <snakecross {key}=\"...\"/> element: give {flag} (the robot file's `{key}`)"
            ));
        };
        text.parse()
            .map_err(|_| format!("{file}: <snakecross {key}=\"{text}\">: not a number"))
    }
    Ok(Extra {
        joint_speed_limit: read(
            &found,
            "joint_speed_limit",
            given
                .joint_speed_limit
                .or(joints_speed.filter(|_| !found.contains_key("joint_speed_limit"))),
            file,
            "--joint-speed-limit",
        )?,
        max_connection_wheels: read(
            &found,
            "max_connection_wheels",
            given.max_connection_wheels,
            file,
            "--max-connection-wheels",
        )?,
        head_adaptive_wheels: read(
            &found,
            "head_adaptive_wheels",
            given.head_adaptive_wheels,
            file,
            "--head-adaptive-wheels",
        )?,
    })
}

fn near(a: f64, b: f64) -> bool {
    (a - b).abs() <= TOL * (1.0 + a.abs().max(b.abs()))
}

fn axis_is(j: &Joint, axis: [f64; 3]) -> bool {
    (0..3).all(|i| near(j.axis.xyz[i], axis[i]))
}

/// Whether a joint's origin is `(x, y, 0)` with no turn.
fn origin_in_plane(j: &Joint) -> bool {
    near(j.origin.xyz[2], 0.0) && j.origin.rpy.iter().all(|&a| near(a, 0.0))
}

/// The one value all of `values` (name, value) share, or the reason.
fn one_value(what: &str, values: &[(String, f64)]) -> Result<f64, String> {
    let Some((_, first)) = values.first() else {
        return Err(format!("no {what}"));
    };
    match values.iter().find(|(_, v)| !near(*v, *first)) {
        Some((name, v)) => Err(format!(
            "{name}: its {what} {v} differs from {first} of {} (a robot file has one)",
            values[0].0
        )),
        None => Ok(*first),
    }
}

/// What the walk down the chain has collected, per link, joint and wheel
/// (named, for a refusal naming the one that differs).
#[derive(Default)]
struct Walk {
    lengths: Vec<f64>,
    masses: Vec<f64>,
    limits: Vec<(String, f64)>,
    speeds: Vec<(String, f64)>,
    radii: Vec<(String, f64)>,
    tracks: Vec<(String, f64)>,
    wheel_masses: Vec<(String, f64)>,
}

fn mass_of(robot: &Robot, link: &str) -> f64 {
    robot
        .links
        .iter()
        .find(|l| l.name == link)
        .map_or(0.0, |l| l.inertial.mass.value)
}

/// The one root link: the link no joint has as its child.
fn root_of(robot: &Robot) -> Result<&str, String> {
    let roots: Vec<&str> = robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|l| !robot.joints.iter().any(|j| j.child.link == *l))
        .collect();
    match roots.as_slice() {
        [root] => Ok(root),
        [] => Err("no root link (every link is a joint's child)".into()),
        many => Err(format!("links {many:?} are all roots: not one chain")),
    }
}

/// Walk the chain from its root link, checking its shape.
fn chain(robot: &Robot) -> Result<Body, String> {
    let mut walk = Walk::default();
    let mut link = root_of(robot)?.to_string();
    for j in 1.. {
        let (body, wheels): (Vec<&Joint>, Vec<&Joint>) = robot
            .joints
            .iter()
            .filter(|x| x.parent.link == link)
            .partition(|x| x.joint_type != JointType::Continuous);
        if body.len() > 1 {
            let names: Vec<_> = body.iter().map(|x| x.name.as_str()).collect();
            return Err(format!(
                "link `{link}`: the chain branches there (joints {names:?})"
            ));
        }
        let wheel_x = wheel_pair(robot, &link, j, &wheels, &mut walk)?;
        walk.masses.push(mass_of(robot, &link));
        let Some(next) = body.first() else {
            let Some(x) = wheel_x else {
                return Err(format!(
                    "link `{link}`: the chain ends on a link without wheels (link {j} from the root)"
                ));
            };
            walk.lengths.push(x);
            break;
        };
        let length = body_joint(next, j, wheel_x, &link)?;
        walk.limits.push((next.name.clone(), next.limit.upper));
        walk.speeds.push((next.name.clone(), next.limit.velocity));
        walk.lengths.push(length);
        link = next.child.link.clone();
    }
    if walk.lengths.len() % 2 != 0 {
        return Err(format!(
            "{} links: a chain of wheel pairs has an even number",
            walk.lengths.len()
        ));
    }
    Ok(Body {
        joint_limit: one_value("joint limit", &walk.limits)?,
        wheel_mass: one_value("mass", &walk.wheel_masses)?,
        wheel_radius: one_value("wheel radius", &walk.radii)?,
        wheel_track: one_value("track", &walk.tracks)?,
        speed: one_value("velocity limit", &walk.speeds).ok(),
        link_lengths: walk.lengths,
        link_masses: walk.masses,
    })
}

/// Link `j`'s wheel joints: a pair on one axle at the rear end of even
/// links (its `x`), none on odd ones.
fn wheel_pair(
    robot: &Robot,
    link: &str,
    j: usize,
    wheels: &[&Joint],
    walk: &mut Walk,
) -> Result<Option<f64>, String> {
    if j % 2 == 1 {
        return match wheels.first() {
            Some(w) => Err(format!(
                "joint `{}`: a wheel on link `{link}` (link {j} from the root); wheels sit on every second link only",
                w.name
            )),
            None => Ok(None),
        };
    }
    let [a, b] = wheels else {
        return Err(format!(
            "link `{link}` (link {j} from the root): {} wheel joints, a wheel pair (two continuous joints) expected",
            wheels.len()
        ));
    };
    for w in [a, b] {
        if !axis_is(w, [0.0, 1.0, 0.0]) || !origin_in_plane(w) {
            return Err(format!(
                "joint `{}`: a wheel turns about its link's y axis at (x, y, 0), found axis {:?}",
                w.name, *w.axis.xyz
            ));
        }
        let wheel = &w.child.link;
        walk.radii
            .push((wheel.clone(), wheel_radius(robot, wheel)?));
        walk.wheel_masses
            .push((wheel.clone(), mass_of(robot, wheel)));
    }
    if !near(a.origin.xyz[0], b.origin.xyz[0]) || !near(a.origin.xyz[1], -b.origin.xyz[1]) {
        return Err(format!(
            "joints `{}` and `{}`: a pair's wheels sit on one axle, either side of the link",
            a.name, b.name
        ));
    }
    let track = (a.origin.xyz[1] - b.origin.xyz[1]).abs();
    walk.tracks.push((a.name.clone(), track));
    Ok(Some(a.origin.xyz[0]))
}

/// The length of link `j` from its joint to the next link, `next`: a
/// revolute yaw joint after odd links, pitch after even ones, on the link's
/// `x` axis and at its wheels (`wheel_x`), turning as far either way.
fn body_joint(next: &Joint, j: usize, wheel_x: Option<f64>, link: &str) -> Result<f64, String> {
    let (axis, kind) = if j % 2 == 1 {
        ([0.0, 0.0, 1.0], "yaw (0 0 1)")
    } else {
        ([0.0, 1.0, 0.0], "pitch (0 1 0)")
    };
    if next.joint_type != JointType::Revolute || !axis_is(next, axis) {
        return Err(format!(
            "joint `{}` (joint {j} from the root): a revolute {kind} joint expected, found {:?} about {:?}",
            next.name, next.joint_type, *next.axis.xyz
        ));
    }
    if !origin_in_plane(next) || !near(next.origin.xyz[1], 0.0) {
        return Err(format!(
            "joint `{}`: a joint sits on its link's x axis, found origin {:?} rpy {:?}",
            next.name, *next.origin.xyz, *next.origin.rpy
        ));
    }
    let length = next.origin.xyz[0];
    if let Some(x) = wheel_x
        && !near(x, length)
    {
        return Err(format!(
            "link `{link}`: its wheels at x = {x} and its joint `{}` at x = {length}: the wheels sit at the link's rear end, on the joint",
            next.name
        ));
    }
    if !near(next.limit.upper, -next.limit.lower) {
        return Err(format!(
            "joint `{}`: limits {} to {}; a robot file's joints turn as far either way",
            next.name, next.limit.lower, next.limit.upper
        ));
    }
    Ok(length)
}

/// A wheel link's radius: its sphere's or cylinder's (collision, else visual).
fn wheel_radius(robot: &Robot, link: &str) -> Result<f64, String> {
    let l = robot
        .links
        .iter()
        .find(|l| l.name == link)
        .ok_or_else(|| format!("link `{link}`: a joint's child that is not defined"))?;
    let shapes = l
        .collision
        .iter()
        .map(|c| &c.geometry)
        .chain(l.visual.iter().map(|v| &v.geometry));
    for s in shapes {
        match s {
            Shape::Sphere { radius } | Shape::Cylinder { radius, .. } => return Ok(*radius),
            _ => {}
        }
    }
    Err(format!(
        "link `{link}`: a wheel needs a sphere or cylinder geometry for its radius"
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::Build;
    use crate::export::urdf::{Extra, document, robot};
    use std::path::PathBuf;

    fn geometry(name: &str) -> Geometry {
        let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("robots/{name}.toml"));
        Geometry::from_file(file).unwrap()
    }

    fn extra(g: &Geometry) -> Extra {
        Extra {
            joint_speed_limit: g.joint_speed_limit,
            max_connection_wheels: g.max_connection_wheels,
            head_adaptive_wheels: g.head_adaptive_wheels,
        }
    }

    /// The import of `urdf` edited by `edit`.
    fn import_edited(edit: impl FnOnce(&mut Robot)) -> Result<String, String> {
        let g = geometry("paper");
        let mut urdf = robot(&Build::nominal(&g), &extra(&g));
        edit(&mut urdf);
        let text = urdf_rs::write_to_string(&urdf).unwrap();
        robot_file(&text, "edited.urdf", None, Given::default())
    }

    #[test]
    fn every_robot_file_comes_back_from_its_urdf() {
        for name in ["paper", "n7_unequal", "n5_unequal"] {
            let g = geometry(name);
            let text = document(&Build::nominal(&g), &extra(&g)).unwrap();
            let back = robot_file(&text, "exported.urdf", None, Given::default()).unwrap();
            assert_eq!(
                Geometry::from_toml(&back, "back.toml").unwrap(),
                g,
                "{name}"
            );
        }
    }

    #[test]
    fn a_branch_is_refused_naming_the_link() {
        let refused = import_edited(|r| {
            let mut extra = r.joints.iter().find(|j| j.name == "psi2").unwrap().clone();
            extra.name = "arm".into();
            extra.child.link = "gripper".into();
            let mut link = r.links[0].clone();
            link.name = "gripper".into();
            r.joints.push(extra);
            r.links.push(link);
        })
        .unwrap_err();
        assert!(
            refused.contains("link `link2`") && refused.contains("branches"),
            "{refused}"
        );
    }

    #[test]
    fn a_joint_neither_yaw_nor_pitch_is_refused_naming_it() {
        let refused = import_edited(|r| {
            let psi3 = r.joints.iter_mut().find(|j| j.name == "psi3").unwrap();
            psi3.axis.xyz = urdf_rs::Vec3([1.0, 0.0, 0.0]);
        })
        .unwrap_err();
        assert!(
            refused.contains("joint `psi3`") && refused.contains("yaw"),
            "{refused}"
        );
    }

    #[test]
    fn a_missing_wheel_is_refused_naming_the_link() {
        let refused = import_edited(|r| {
            r.joints.retain(|j| j.name != "spin2r");
            r.links.retain(|l| l.name != "wheel2r");
        })
        .unwrap_err();
        assert!(
            refused.contains("link `link4`") && refused.contains("wheel"),
            "{refused}"
        );
    }

    #[test]
    fn without_the_snakecross_element_the_missing_keys_are_asked_for() {
        let g = geometry("paper");
        let text = urdf_rs::write_to_string(&robot(&Build::nominal(&g), &extra(&g))).unwrap();
        let refused = robot_file(&text, "plain.urdf", None, Given::default()).unwrap_err();
        assert!(refused.contains("--max-connection-wheels"), "{refused}");
        let given = Given {
            max_connection_wheels: Some(4),
            head_adaptive_wheels: Some(3),
            joint_speed_limit: None,
        };
        let back = robot_file(&text, "plain.urdf", None, given).unwrap();
        // the speed limit from the joints' URDF velocity limit
        assert_eq!(Geometry::from_toml(&back, "back.toml").unwrap(), g);
    }
}
