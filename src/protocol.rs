//! The line protocol: one JSON measurement per input line, one JSON reply
//! per output line, so that a simulator or robot in another language can
//! drive a [`Controller`] (docs/protocol.md).
//!
//! Every input line gets exactly one reply line, in order: a command, or an
//! error saying what was wrong with that line; the session goes on either
//! way. End of input ends the session cleanly. Numbers are written in the
//! shortest form that reads back to the same `f64` and read back exactly
//! (serde_json's `float_roundtrip`), so a client that parses and re-sends
//! them loses nothing: the protocol's commands equal the in-process ones bit
//! for bit.

use crate::estimating::Estimating;
use crate::setup::{Setup, visit_robot};
use controller::{Command, Controller, Status, Terrain};
use kinematics::RobotKinematics;
use kinematics::interface::RobotVisitor;
use nalgebra::{Matrix3, Vector3};
use serde::de::{Deserializer, Error as _, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::io::{self, BufRead, Write};

/// Longest input line accepted \[bytes\]; a measurement of a 33-wheel robot
/// written with 17 digits per number is under 2 KiB.
pub const MAX_LINE: usize = 64 * 1024;

/// `K` numbers, read from a JSON array of exactly `K` numbers without allocating.
#[derive(Clone, Copy, Debug)]
struct Numbers<const K: usize>([f64; K]);

impl<'de, const K: usize> Deserialize<'de> for Numbers<K> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Expect<const K: usize>;
        impl<'de, const K: usize> Visitor<'de> for Expect<K> {
            type Value = Numbers<K>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(f, "an array of {K} numbers")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Numbers<K>, A::Error> {
                let mut out = [0.0; K];
                for (i, x) in out.iter_mut().enumerate() {
                    *x = seq
                        .next_element()?
                        .ok_or_else(|| A::Error::invalid_length(i, &self))?;
                }
                if seq.next_element::<serde::de::IgnoredAny>()?.is_some() {
                    return Err(A::Error::custom(format_args!(
                        "more than {K} numbers (expected {K})"
                    )));
                }
                Ok(Numbers(out))
            }
        }
        d.deserialize_seq(Expect::<K>)
    }
}

/// A new terrain estimate, optional in a measurement line.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TerrainLine {
    p_front: Numbers<3>,
    theta_front: Numbers<3>,
}

/// One input line.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MeasurementLine<const NJ: usize> {
    t: f64,
    head_position: Numbers<3>,
    head_axis: Numbers<3>,
    psi: Numbers<NJ>,
    #[serde(default)]
    terrain: Option<TerrainLine>,
    /// The head link's frame `R_1`, row-major (needed with `scans`).
    #[serde(default)]
    head_frame: Option<Numbers<9>>,
    /// Range scans since the last line: for each scan, each fan's ranges
    /// (`null`: a dropout), read with the head where this line has it.
    #[serde(default)]
    scans: Option<Vec<Scan>>,
}

/// One scan: each fan's ranges in order (`None`: a dropout).
pub type Scan = Vec<Vec<Option<f64>>>;

/// One measurement, as a protocol line carries it (docs/protocol.md).
#[derive(Clone, Copy, Debug)]
pub struct Input<'a, const NJ: usize> {
    /// Time \[s\].
    pub t: f64,
    /// The head's position `p_1` in the world frame \[m\].
    pub head_position: [f64; 3],
    /// The head link's rearward axis `e_1` (unit).
    pub head_axis: [f64; 3],
    /// The joint angles `psi_1 .. psi_{2n-1}` \[rad\].
    pub psi: [f64; NJ],
    /// A new terrain estimate to take before the step.
    pub terrain: Option<Terrain>,
    /// The head link's frame `R_1`, row-major (needed with `scans`).
    pub head_frame: Option<[f64; 9]>,
    /// Range scans since the last measurement.
    pub scans: Option<&'a [Scan]>,
}

/// What a session answers an accepted measurement with.
#[derive(Clone, Copy, Debug)]
pub struct Reply<const NJ: usize> {
    pub command: Command<NJ>,
    /// The terrain in use, where the session estimates it.
    pub terrain: Option<Terrain>,
}

/// A refused measurement: the protocol's error fields (docs/protocol.md,
/// "Errors").
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Refusal {
    /// What was wrong: `json`, `terrain`, `scan` or `measurement`.
    pub kind: &'static str,
    /// A stable code for it (e.g. `head_jumped`).
    pub code: &'static str,
    pub message: String,
}

impl fmt::Display for Refusal {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "{}/{}: {}", self.kind, self.code, self.message)
    }
}

impl std::error::Error for Refusal {}

#[derive(Serialize)]
struct CommandLine<'a> {
    line: u64,
    t: f64,
    psi_dot: &'a [f64],
    status: &'a Status,
    /// The terrain in use, where the session estimates it.
    #[serde(skip_serializing_if = "Option::is_none")]
    terrain: Option<&'a Terrain>,
}

#[derive(Serialize)]
struct ErrorBody<'a> {
    kind: &'static str,
    code: &'a str,
    message: &'a str,
}

#[derive(Serialize)]
struct ErrorLine<'a> {
    line: u64,
    error: ErrorBody<'a>,
}

/// What a session did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Served {
    /// Input lines answered.
    pub lines: u64,
    /// Of which answered with an error.
    pub errors: u64,
}

/// A controller answering protocol lines.
pub struct Session<R, const N: usize, const NJ: usize, const MC: usize> {
    controller: Controller<R, N, NJ, MC>,
    line: u64,
    served: Served,
    /// With a range sensor: the estimate, the robot's geometry (for the
    /// wheels' contacts), the last status, and one scan's ranges (scratch).
    sensing: Option<SessionSensing>,
}

#[derive(Clone)]
struct SessionSensing {
    estimating: Estimating,
    geometry: kinematics::Geometry,
    status: Option<Status>,
    ranges: Vec<Vec<f64>>,
}

impl<R: RobotKinematics<N, NJ, MC>, const N: usize, const NJ: usize, const MC: usize>
    Session<R, N, NJ, MC>
{
    pub fn new(controller: Controller<R, N, NJ, MC>) -> Self {
        Session {
            controller,
            line: 0,
            served: Served::default(),
            sensing: None,
        }
    }

    /// A session whose lines may carry the scans of `estimating`'s sensor:
    /// the controller then takes each good estimate, and each reply says
    /// the terrain in use.
    pub fn with_sensor(
        controller: Controller<R, N, NJ, MC>,
        estimating: Estimating,
        geometry: kinematics::Geometry,
    ) -> Self {
        let ranges = estimating
            .config()
            .fan
            .iter()
            .map(|f| Vec::with_capacity(f.rays))
            .collect();
        Session {
            sensing: Some(SessionSensing {
                estimating,
                geometry,
                status: None,
                ranges,
            }),
            ..Session::new(controller)
        }
    }

    pub fn served(&self) -> Served {
        self.served
    }

    /// Answer one input line (without its newline): append one reply line,
    /// newline included, to `out`.
    pub fn reply(&mut self, input: &[u8], out: &mut Vec<u8>) {
        self.line += 1;
        self.served.lines += 1;
        if let Err((kind, code, message)) = self.command(input, out) {
            self.error(kind, code, &message, out);
        }
    }

    /// Answer an input line that was longer than [`MAX_LINE`] (and was skipped).
    pub fn reply_too_long(&mut self, len: usize, out: &mut Vec<u8>) {
        self.line += 1;
        self.served.lines += 1;
        let message = format!("line of {len} bytes or more is longer than the {MAX_LINE} accepted");
        self.error("line", "line_too_long", &message, out);
    }

    fn error(&mut self, kind: &'static str, code: &str, message: &str, out: &mut Vec<u8>) {
        self.served.errors += 1;
        let line = ErrorLine {
            line: self.line,
            error: ErrorBody {
                kind,
                code,
                message,
            },
        };
        // serialising these plain fields into a Vec cannot fail
        let _ = serde_json::to_writer(&mut *out, &line);
        out.push(b'\n');
    }

    /// The command for one measurement line, or (kind, code, message).
    fn command(
        &mut self,
        input: &[u8],
        out: &mut Vec<u8>,
    ) -> Result<(), (&'static str, &'static str, String)> {
        if input.iter().all(u8::is_ascii_whitespace) {
            return Err((
                "json",
                "empty_line",
                "empty line: expected one JSON measurement".into(),
            ));
        }
        if input.trim_ascii_start().first() != Some(&b'{') {
            return Err((
                "json",
                "not_an_object",
                "expected a JSON object {\"t\": .., \"head_position\": .., \"head_axis\": .., \"psi\": ..}".into(),
            ));
        }
        let m: MeasurementLine<NJ> = serde_json::from_slice(input).map_err(|e| {
            let code = match e.classify() {
                serde_json::error::Category::Data => "schema",
                _ => "syntax",
            };
            ("json", code, e.to_string())
        })?;
        let input = Input {
            t: m.t,
            head_position: m.head_position.0,
            head_axis: m.head_axis.0,
            psi: m.psi.0,
            terrain: m.terrain.as_ref().map(|t| Terrain {
                p_front: t.p_front.0,
                theta_front: t.theta_front.0,
            }),
            head_frame: m.head_frame.map(|f| f.0),
            scans: m.scans.as_deref(),
        };
        let reply = self.step(&input).map_err(|r| (r.kind, r.code, r.message))?;
        write_command(self.line, m.t, &reply.command, reply.terrain.as_ref(), out);
        Ok(())
    }

    /// Answer one measurement, as a line of the protocol would carry it
    /// (the entry point of every binding: the line protocol and the Python
    /// package both come here). A refused measurement changes nothing: its
    /// terrain and scans are taken back (the controller itself then takes
    /// it that the joints were held, as documented).
    pub fn step(&mut self, m: &Input<'_, NJ>) -> Result<Reply<NJ>, Refusal> {
        let terrain_before = *self.controller.terrain();
        let sensing_before = m.scans.as_ref().and_then(|_| self.sensing.clone());
        let result = self.apply(m);
        if result.is_err() {
            // the terrain in use before this line was accepted once: it is again
            let _ = self.controller.set_terrain(terrain_before);
            if let Some(before) = sensing_before {
                self.sensing = Some(before);
            }
        }
        result.map_err(|(kind, code, message)| Refusal {
            kind,
            code,
            message,
        })
    }

    /// The controller (its terrain, parameters and model), read-only.
    pub fn controller(&self) -> &Controller<R, N, NJ, MC> {
        &self.controller
    }

    /// Give the controller a new terrain estimate, as a line's `terrain` would.
    pub fn set_terrain(&mut self, terrain: Terrain) -> Result<(), Refusal> {
        self.controller.set_terrain(terrain).map_err(|e| Refusal {
            kind: "terrain",
            code: e.code(),
            message: e.to_string(),
        })
    }

    /// Apply a measurement: its terrain, its scans, then the step.
    fn apply(
        &mut self,
        m: &Input<'_, NJ>,
    ) -> Result<Reply<NJ>, (&'static str, &'static str, String)> {
        if let Some(terrain) = m.terrain
            && *self.controller.terrain() != terrain
        {
            self.controller
                .set_terrain(terrain)
                .map_err(|e| ("terrain", e.code(), e.to_string()))?;
        }
        if let Some(scans) = m.scans {
            self.read_scans(m, scans)?;
        }
        let measurement = controller::Measurement {
            t: m.t,
            head_position: m.head_position,
            head_axis: m.head_axis,
            psi: m.psi,
        };
        let command = self
            .controller
            .step(&measurement)
            .map_err(|e| ("measurement", e.code(), e.to_string()))?;
        let terrain = self.sensing.as_mut().map(|s| {
            s.status = Some(command.status);
            *self.controller.terrain()
        });
        Ok(Reply { command, terrain })
    }

    /// A line's scans into the estimate, with the contacts of the wheels
    /// the last command rested on the front plane; a good estimate to the controller.
    fn read_scans(
        &mut self,
        m: &Input<'_, NJ>,
        scans: &[Scan],
    ) -> Result<(), (&'static str, &'static str, String)> {
        let Some(s) = self.sensing.as_mut() else {
            return Err((
                "scan",
                "no_sensor",
                "this controller's scenario has no [sensor]: it reads no scans".into(),
            ));
        };
        let Some(frame) = m.head_frame else {
            return Err((
                "scan",
                "no_head_frame",
                "a line with `scans` needs `head_frame` (R_1, row-major): the sensor's pose".into(),
            ));
        };
        let r1 = Matrix3::from_row_slice(&frame);
        check_head_frame(&r1, &m.head_axis).map_err(|reason| ("scan", "bad_head_frame", reason))?;
        let head = Vector3::from(m.head_position);
        if !head.iter().all(|x| x.is_finite()) {
            return Err((
                "scan",
                "bad_head_position",
                "`head_position` is not finite".into(),
            ));
        }
        let fans = &s.estimating.config().fan;
        for (k, scan) in scans.iter().enumerate() {
            if scan.len() != fans.len() {
                return Err((
                    "scan",
                    "fans",
                    format!(
                        "scan {k} has {} fans, the sensor {}",
                        scan.len(),
                        fans.len()
                    ),
                ));
            }
            for (f, (ranges, fan)) in scan.iter().zip(fans).enumerate() {
                if ranges.len() != fan.rays {
                    return Err((
                        "scan",
                        "rays",
                        format!(
                            "scan {k}, fan {f}: {} ranges, the fan has {} rays",
                            ranges.len(),
                            fan.rays
                        ),
                    ));
                }
            }
        }
        for scan in scans {
            for (into, ranges) in s.ranges.iter_mut().zip(scan) {
                into.clear();
                into.extend(ranges.iter().map(|r| r.unwrap_or(f64::NAN)));
            }
            s.estimating.add_scan(&head, &r1, &s.ranges);
        }
        if let Some(status) = &s.status {
            s.estimating
                .add_contacts(&s.geometry, &head, &r1, &m.psi, status);
        }
        if let Some(terrain) = s.estimating.update([head.x, head.y]) {
            // a refused estimate leaves the one in use
            let _ = self.controller.set_terrain(terrain);
        }
        Ok(())
    }
}

fn write_command<const NJ: usize>(
    line: u64,
    t: f64,
    cmd: &Command<NJ>,
    terrain: Option<&Terrain>,
    out: &mut Vec<u8>,
) {
    let reply = CommandLine {
        line,
        t,
        psi_dot: &cmd.psi_dot,
        status: &cmd.status,
        terrain,
    };
    let _ = serde_json::to_writer(&mut *out, &reply);
    out.push(b'\n');
}

/// One line read with a bound on its length.
#[derive(Debug, PartialEq, Eq)]
pub enum Line {
    /// A line is in the buffer (without its newline).
    Read,
    /// A line longer than the bound was skipped; it had at least this many bytes.
    TooLong(usize),
    /// End of input.
    End,
}

/// Read one line into `buf` (cleared first), keeping at most `max` bytes: a
/// longer line is consumed to its end and reported, so that a hostile
/// client cannot make the server hold an unbounded line in memory.
pub fn read_line(input: &mut impl BufRead, buf: &mut Vec<u8>, max: usize) -> io::Result<Line> {
    buf.clear();
    let mut len = 0usize;
    let mut any = false;
    loop {
        let chunk = match input.fill_buf() {
            Ok(c) => c,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        };
        if chunk.is_empty() {
            return Ok(match (any, len > max) {
                (false, _) => Line::End,
                (true, true) => Line::TooLong(len),
                (true, false) => Line::Read,
            });
        }
        any = true;
        let (take, done) = match chunk.iter().position(|&b| b == b'\n') {
            Some(i) => (i, true),
            None => (chunk.len(), false),
        };
        if len + take <= max {
            buf.extend_from_slice(&chunk[..take]);
        } else {
            buf.clear();
        }
        len += take;
        input.consume(take + done as usize);
        if done {
            if buf.last() == Some(&b'\r') {
                buf.pop();
            }
            return Ok(if len > max {
                Line::TooLong(len)
            } else {
                Line::Read
            });
        }
    }
}

/// Answer every line of `input` on `output`, flushing after each reply,
/// until the end of input. A closed output (the client went away) ends the
/// session too.
pub fn serve<R, const N: usize, const NJ: usize, const MC: usize>(
    session: &mut Session<R, N, NJ, MC>,
    mut input: impl BufRead,
    mut output: impl Write,
) -> io::Result<Served>
where
    R: RobotKinematics<N, NJ, MC>,
{
    let mut buf = Vec::with_capacity(4096);
    let mut out = Vec::with_capacity(4096);
    loop {
        out.clear();
        match read_line(&mut input, &mut buf, MAX_LINE)? {
            Line::End => break,
            Line::Read => session.reply(&buf, &mut out),
            Line::TooLong(len) => session.reply_too_long(len, &mut out),
        }
        let written = output.write_all(&out).and_then(|_| output.flush());
        match written {
            Ok(()) => {}
            Err(e) if e.kind() == io::ErrorKind::BrokenPipe => break,
            Err(e) => return Err(e),
        }
    }
    Ok(session.served())
}

/// Serve the controller of `setup` (a scenario's robot, terrain and
/// `[controller]` parameters).
pub fn serve_setup(
    setup: &Setup,
    input: impl BufRead,
    output: impl Write,
) -> anyhow::Result<Served> {
    struct Server<'a, I, O> {
        setup: &'a Setup,
        input: I,
        output: O,
    }
    impl<I: BufRead, O: Write> RobotVisitor for Server<'_, I, O> {
        type Output = anyhow::Result<Served>;
        fn visit<
            const N: usize,
            const NJ: usize,
            const MC: usize,
            R: RobotKinematics<N, NJ, MC>,
        >(
            self,
            robot: &R,
        ) -> anyhow::Result<Served> {
            let s = self.setup;
            let ctl = Controller::<_, N, NJ, MC>::new(robot, s.params, s.told())?;
            let mut session = match &s.sensor {
                Some(sensor) => {
                    Session::with_sensor(ctl, Estimating::new(sensor, s.told()), s.geometry.clone())
                }
                None => Session::new(ctl),
            };
            Ok(serve(&mut session, self.input, self.output)?)
        }
    }
    visit_robot(
        setup,
        Server {
            setup,
            input,
            output,
        },
    )?
}

/// How far `head_frame` may be from a rotation, and its first column from
/// `head_axis`, entry by entry: both come from the same sensor fusion, so
/// any difference beyond rounding is a client error.
const FRAME_TOLERANCE: f64 = 1e-6;

/// Refuse a `head_frame` that is not the head link's attitude: finite, a
/// proper rotation (`R^T R = I` and determinant +1: a reflection such as
/// `-R` is orthonormal but no attitude), its first column `head_axis`.
fn check_head_frame(r1: &Matrix3<f64>, head_axis: &[f64; 3]) -> Result<(), String> {
    if !r1.iter().all(|x| x.is_finite()) {
        return Err("`head_frame` is not finite".into());
    }
    if (r1.transpose() * r1 - Matrix3::identity()).abs().max() > FRAME_TOLERANCE {
        return Err("`head_frame` is not orthonormal (R^T R is not I)".into());
    }
    let det = r1.determinant();
    if (det - 1.0).abs() > FRAME_TOLERANCE {
        return Err(format!(
            "`head_frame` is a reflection, not a rotation (determinant {det:.3}, must be +1)"
        ));
    }
    let off = (r1.column(0) - Vector3::from(*head_axis)).abs().max();
    if off > FRAME_TOLERANCE {
        return Err(format!(
            "`head_frame`'s first column (the head link's rearward axis) is not `head_axis`: they differ by {off:.3e}"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 41.7: only the head link's attitude passes: a reflection is
    /// orthonormal but refused, and so is a frame whose first column is
    /// not the line's `head_axis`.
    #[test]
    fn a_head_frame_must_be_a_rotation_whose_first_column_is_the_head_axis() {
        let r = kinematics::frames::rot_z(0.3);
        let axis = [r[(0, 0)], r[(1, 0)], r[(2, 0)]];
        assert_eq!(check_head_frame(&r, &axis), Ok(()));
        let reflected = -r;
        let minus = [-axis[0], -axis[1], -axis[2]];
        assert!(
            check_head_frame(&reflected, &minus)
                .unwrap_err()
                .contains("determinant -1")
        );
        let mut mirrored = r;
        mirrored.set_column(1, &(-r.column(1)));
        assert!(
            check_head_frame(&mirrored, &axis)
                .unwrap_err()
                .contains("reflection")
        );
        let other = [0.0, 1.0, 0.0];
        assert!(
            check_head_frame(&r, &other)
                .unwrap_err()
                .contains("is not `head_axis`")
        );
        let mut sheared = r;
        sheared[(0, 1)] += 0.01;
        assert!(
            check_head_frame(&sheared, &axis)
                .unwrap_err()
                .contains("orthonormal")
        );
    }
}
