//! A run's record as MCAP (`run.mcap`), the format Foxglove and ROS 2 bags
//! read, written with the Foxglove SDK so that Foxglove shows it with no
//! set-up: the robot's links and wheels as a 3-D scene on their frame
//! transforms, the two planes, the head and its target with their paths,
//! and every logged value. docs/files.md, "run.mcap", lists the channels.
//!
//! Written from the logged rows after a run (kinematic or physics), so it
//! holds exactly what `log.csv` holds: the same cycles, the same values.

use super::log::Row;
use super::replay::target_in_world;
use super::scenario::Scenario;
use anyhow::{Context as _, Result};
use foxglove::messages::{
    Color, CubePrimitive, Duration, FrameTransform, FrameTransforms, LinePrimitive, Log, Point3,
    Pose, PoseInFrame, Quaternion, SceneEntity, SceneUpdate, SpherePrimitive, Timestamp, Vector3,
};
use foxglove::{Context, PartialMetadata, Schema};
use kinematics::Geometry;
use kinematics::body::Body;
use kinematics::frames::FrontPlane;
use nalgebra::{Matrix3, UnitQuaternion};
use std::path::Path;

/// The world frame every other frame hangs from.
const WORLD: &str = "world";

/// Run time `t` \[s\] as an MCAP log time (nanoseconds; the run starts at 0).
fn nanos(t: f64) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

fn stamp(t: f64) -> Timestamp {
    let n = nanos(t);
    Timestamp::new((n / 1_000_000_000) as u32, (n % 1_000_000_000) as u32)
}

fn vector(v: &nalgebra::Vector3<f64>) -> Vector3 {
    Vector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

fn quaternion(r: &Matrix3<f64>) -> Quaternion {
    let q = UnitQuaternion::from_matrix(r);
    Quaternion {
        x: q.i,
        y: q.j,
        z: q.k,
        w: q.w,
    }
}

fn pose(p: &nalgebra::Vector3<f64>, r: &Matrix3<f64>) -> Pose {
    Pose {
        position: Some(vector(p)),
        orientation: Some(quaternion(r)),
    }
}

const fn color(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

/// Write `rows` of the run of `sc` to `path` as MCAP.
pub fn write(path: &Path, sc: &Scenario, rows: &[Row]) -> Result<()> {
    let g = &sc.setup.geometry;
    let t = &sc.setup.terrain;
    let front = FrontPlane::new(t.p_front, t.theta_front);
    let _ = std::fs::remove_file(path);
    let ctx = Context::new();
    let writer = ctx
        .mcap_writer()
        .create_new_buffered_file(path)
        .with_context(|| format!("writing {}", path.display()))?;
    let tf = ctx.channel_builder("/tf").build::<FrameTransforms>();
    let scene = ctx.channel_builder("/scene").build::<SceneUpdate>();
    let head = ctx.channel_builder("/head/pose").build::<PoseInFrame>();
    let target = ctx.channel_builder("/head/target").build::<PoseInFrame>();
    let events = ctx.channel_builder("/events").build::<Log>();
    let json = |topic: &str, name: &str| {
        let schema = Schema::new(name, "jsonschema", br#"{"type": "object"}"#.as_slice());
        ctx.channel_builder(topic)
            .message_encoding("json")
            .schema(schema)
            .build_raw()
    };
    let joints = json("/joints", "snakecross.Joints")?;
    let status = json("/status", "snakecross.Status")?;
    let at = |t: f64| PartialMetadata::with_log_time(nanos(t));
    let t0 = rows.first().map_or(0.0, |r| r.t);
    scene.log_with_time(&scene_of(g, &front, rows, t0), nanos(t0));
    let mut phase = None;
    for row in rows {
        let body = super::metrics::body_of(g, row);
        tf.log_with_time(&transforms(g, &body, row.t), nanos(row.t));
        head.log_with_time(
            &in_world(row.t, &body.points[0], body.frame(1)),
            nanos(row.t),
        );
        let [_, _, heading] = row.status.w_hd;
        let plane = match row.status.phase {
            controller::Phase::Approach | controller::Phase::HeadAdaptive => Matrix3::identity(),
            _ => front.rotation,
        };
        let turned = plane * kinematics::frames::rot_z(heading);
        target.log_with_time(
            &in_world(row.t, &target_in_world(g, &front, row), &turned),
            nanos(row.t),
        );
        let values = serde_json::json!({
            "psi": row.measurement.psi,
            "psi_dot": row.command,
        });
        joints.log_with_meta(&serde_json::to_vec(&values)?, at(row.t));
        status.log_with_meta(&serde_json::to_vec(&row.status)?, at(row.t));
        if phase != Some(row.status.phase) {
            let message = format!("phase {:?} at t = {} s", row.status.phase, row.t);
            events.log_with_time(&event(row.t, message), nanos(row.t));
            phase = Some(row.status.phase);
        }
    }
    writer.close().context("closing run.mcap")?;
    Ok(())
}

fn event(t: f64, message: String) -> Log {
    Log {
        timestamp: Some(stamp(t)),
        level: 2, // INFO
        message,
        name: "snakecross".into(),
        ..Log::default()
    }
}

fn in_world(t: f64, p: &nalgebra::Vector3<f64>, r: &Matrix3<f64>) -> PoseInFrame {
    PoseInFrame {
        timestamp: Some(stamp(t)),
        frame_id: WORLD.into(),
        pose: Some(pose(p, r)),
    }
}

/// Every link's frame in the world (`link{j}` at its front end) and each
/// wheel's on its link (`wheel{k}l`, `wheel{k}r`), as the URDF names them.
fn transforms(g: &Geometry, body: &Body<f64>, t: f64) -> FrameTransforms {
    let mut out = Vec::with_capacity(4 * g.wheels);
    for j in 1..=2 * g.wheels {
        out.push(FrameTransform {
            timestamp: Some(stamp(t)),
            parent_frame_id: WORLD.into(),
            child_frame_id: format!("link{j}"),
            translation: Some(vector(&body.points[j - 1])),
            rotation: Some(quaternion(body.frame(j))),
        });
    }
    for k in 1..=g.wheels {
        for (side, y) in [("l", -g.wheel_track / 2.0), ("r", g.wheel_track / 2.0)] {
            out.push(FrameTransform {
                timestamp: Some(stamp(t)),
                parent_frame_id: format!("link{}", 2 * k),
                child_frame_id: format!("wheel{k}{side}"),
                translation: Some(Vector3 {
                    x: g.link(2 * k),
                    y,
                    z: 0.0,
                }),
                rotation: Some(Quaternion {
                    w: 1.0,
                    ..Quaternion::default()
                }),
            });
        }
    }
    FrameTransforms { transforms: out }
}

/// The two planes in `e`: the rear ground up to the edge and the front
/// plane's block beyond it, each 2 m square and 0.2 m deep.
fn terrain(front: &FrontPlane<f64>, mut e: SceneEntity) -> SceneEntity {
    let (side, depth) = (2.0, 0.2);
    let [ax, ay] = front.toward_front();
    let rear = nalgebra::Vector3::new(front.origin.x, front.origin.y, 0.0)
        - nalgebra::Vector3::new(ax, ay, 0.0) * (side / 2.0)
        - nalgebra::Vector3::z() * (depth / 2.0);
    let block = front.point(side / 2.0, 0.0, -depth / 2.0);
    for (centre, r, shade) in [
        (rear, kinematics::frames::rot_z(ay.atan2(ax)), 0.55),
        (block, front.rotation, 0.7),
    ] {
        e.cubes.push(CubePrimitive {
            pose: Some(pose(&centre, &r)),
            size: Some(Vector3 {
                x: side,
                y: side,
                z: depth,
            }),
            color: Some(color(shade, shade, shade, 1.0)),
        });
    }
    e
}

/// The scene, once for the whole run: the two planes ([`terrain`]), each link a box and each
/// wheel a sphere on its frame, and the head's path and its target's.
fn scene_of(g: &Geometry, front: &FrontPlane<f64>, rows: &[Row], t0: f64) -> SceneUpdate {
    let entity = |id: &str, frame: &str| SceneEntity {
        timestamp: Some(stamp(t0)),
        frame_id: frame.into(),
        id: id.into(),
        lifetime: Some(Duration::new(0, 0)),
        frame_locked: true,
        ..SceneEntity::default()
    };
    let mut entities = vec![terrain(front, entity("terrain", WORLD))];
    // the links' boxes as the physics plant's reference build has them
    let build = crate::export::Build::nominal(g);
    let (width, height) = (build.figure("link_width"), build.figure("link_height"));
    for j in 1..=2 * g.wheels {
        let length = g.link(j);
        let mut link = entity(&format!("link{j}"), &format!("link{j}"));
        link.cubes.push(CubePrimitive {
            pose: Some(pose(
                &nalgebra::Vector3::new(length / 2.0, 0.0, 0.0),
                &Matrix3::identity(),
            )),
            size: Some(Vector3 {
                x: length,
                y: width,
                z: height,
            }),
            color: Some(color(0.2, 0.45, 0.8, 1.0)),
        });
        entities.push(link);
    }
    for k in 1..=g.wheels {
        for side in ["l", "r"] {
            let frame = format!("wheel{k}{side}");
            let mut wheel = entity(&frame, &frame);
            let d = 2.0 * g.wheel_radius;
            wheel.spheres.push(SpherePrimitive {
                pose: Some(pose(&nalgebra::Vector3::zeros(), &Matrix3::identity())),
                size: Some(Vector3 { x: d, y: d, z: d }),
                color: Some(color(0.15, 0.15, 0.15, 1.0)),
            });
            entities.push(wheel);
        }
    }
    let path = |id: &str, points: Vec<Point3>, c: Color| {
        let mut e = entity(id, WORLD);
        e.lines.push(LinePrimitive {
            r#type: 0, // a line strip
            pose: Some(pose(&nalgebra::Vector3::zeros(), &Matrix3::identity())),
            thickness: 2.0,
            scale_invariant: true,
            points,
            color: Some(c),
            ..LinePrimitive::default()
        });
        e
    };
    let point = |p: nalgebra::Vector3<f64>| Point3 {
        x: p.x,
        y: p.y,
        z: p.z,
    };
    let heads = rows.iter().map(|r| {
        let m = &r.measurement.head_position;
        point(nalgebra::Vector3::new(m[0], m[1], m[2]))
    });
    let targets = rows.iter().map(|r| point(target_in_world(g, front, r)));
    entities.push(path(
        "head path",
        heads.collect(),
        color(0.9, 0.3, 0.1, 1.0),
    ));
    entities.push(path(
        "target path",
        targets.collect(),
        color(0.1, 0.7, 0.2, 1.0),
    ));
    SceneUpdate {
        deletions: Vec::new(),
        entities,
    }
}
