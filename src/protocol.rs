//! The line protocol: one JSON measurement per input line, one JSON reply
//! per output line, so that a simulator or robot in another language can
//! drive a [`Controller`] (README "Line protocol").
//!
//! Every input line gets exactly one reply line, in order: a command, or an
//! error saying what was wrong with that line; the session goes on either
//! way. End of input ends the session cleanly. Numbers are written in the
//! shortest form that reads back to the same `f64` and read back exactly
//! (serde_json's `float_roundtrip`), so a client that parses and re-sends
//! them loses nothing: the protocol's commands equal the in-process ones bit
//! for bit.

use crate::setup::{Setup, visit_robot};
use controller::{Command, Controller, Status, Terrain};
use kinematics::RobotKinematics;
use kinematics::interface::RobotVisitor;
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
}

#[derive(Serialize)]
struct CommandLine<'a> {
    line: u64,
    t: f64,
    psi_dot: &'a [f64],
    status: &'a Status,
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
}

impl<R: RobotKinematics<N, NJ, MC>, const N: usize, const NJ: usize, const MC: usize>
    Session<R, N, NJ, MC>
{
    pub fn new(controller: Controller<R, N, NJ, MC>) -> Self {
        Session {
            controller,
            line: 0,
            served: Served::default(),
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
        if let Some(t) = m.terrain {
            let terrain = Terrain {
                p_front: t.p_front.0,
                theta_front: t.theta_front.0,
            };
            if *self.controller.terrain() != terrain {
                self.controller
                    .set_terrain(terrain)
                    .map_err(|e| ("terrain", e.code(), e.to_string()))?;
            }
        }
        let measurement = controller::Measurement {
            t: m.t,
            head_position: m.head_position.0,
            head_axis: m.head_axis.0,
            psi: m.psi.0,
        };
        let cmd = self
            .controller
            .step(&measurement)
            .map_err(|e| ("measurement", e.code(), e.to_string()))?;
        write_command(self.line, m.t, &cmd, out);
        Ok(())
    }
}

fn write_command<const NJ: usize>(line: u64, t: f64, cmd: &Command<NJ>, out: &mut Vec<u8>) {
    let reply = CommandLine {
        line,
        t,
        psi_dot: &cmd.psi_dot,
        status: &cmd.status,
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
            let ctl = Controller::<_, N, NJ, MC>::new(robot, s.params, s.terrain)?;
            Ok(serve(&mut Session::new(ctl), self.input, self.output)?)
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
