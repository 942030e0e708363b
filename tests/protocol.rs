//! The line protocol (`snakecross serve`), driven as an external simulator
//! would: through the binary's standard input and output.

use controller::{Phase, Status};
use serde_json::{Value, json};
use snakecross::protocol::{Line, MAX_LINE, read_line};
use snakecross::sim::plant::Plant;
use snakecross::sim::run::{RunOptions, run};
use snakecross::sim::scenario::Scenario;
use std::io::{BufRead, BufReader, Cursor, Write};
use std::path::PathBuf;
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A `snakecross serve` process and its pipes.
struct Server {
    child: Child,
    stdin: Option<ChildStdin>,
    stdout: BufReader<ChildStdout>,
}

impl Server {
    fn start(scenario: &str) -> Server {
        let mut child = Command::new(env!("CARGO_BIN_EXE_snakecross"))
            .args(["serve", scenario])
            .current_dir(root())
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("starting snakecross serve");
        let stdin = child.stdin.take();
        let stdout = BufReader::new(child.stdout.take().expect("stdout"));
        Server {
            child,
            stdin,
            stdout,
        }
    }

    fn send(&mut self, line: &[u8]) {
        let w = self.stdin.as_mut().expect("stdin open");
        w.write_all(line).expect("writing a line");
        w.write_all(b"\n").expect("writing a newline");
        w.flush().expect("flushing");
    }

    fn reply(&mut self) -> Value {
        let mut s = String::new();
        let n = self.stdout.read_line(&mut s).expect("reading a reply");
        assert!(n > 0, "the server ended instead of replying");
        serde_json::from_str(&s).unwrap_or_else(|e| panic!("reply is not JSON ({e}): {s}"))
    }

    /// Close the input; the server must end cleanly. Returns its stderr.
    fn finish(mut self) -> String {
        drop(self.stdin.take());
        let mut rest = String::new();
        std::io::Read::read_to_string(&mut self.stdout, &mut rest).expect("reading the rest");
        assert!(rest.is_empty(), "output after end of input: {rest}");
        let out = self
            .child
            .wait_with_output()
            .expect("waiting for the server");
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(out.status.success(), "server failed: {stderr}");
        stderr
    }
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

fn measurement_line(m: &controller::Measurement<17>) -> Vec<u8> {
    serde_json::to_vec(&json!({
        "t": m.t,
        "head_position": m.head_position,
        "head_axis": m.head_axis,
        "psi": m.psi.to_vec(),
    }))
    .unwrap()
}

/// A whole condition-1 crossing with the plant in this test and the
/// controller behind the protocol: every command equals the in-process
/// run's bit for bit, and the crossing ends on the front plane.
#[test]
fn crossing_through_the_protocol_equals_the_in_process_run() {
    let sc = Scenario::from_file(&root().join("scenarios/condition1.toml"), &root()).unwrap();
    let reference = run(&sc, RunOptions::default()).unwrap();
    assert_eq!(reference.ended, "complete");

    let mut server = Server::start("scenarios/condition1.toml");
    let mut plant = Plant::from_scenario(&sc);
    let dt = sc.setup.params.dt;
    let mut last_phase = Phase::Approach;
    for (cycle, expected) in reference.rows.iter().enumerate() {
        let t = snakecross::sim::log::on_grid(cycle as f64 * dt);
        server.send(&measurement_line(&plant.measurement::<17>(t)));
        let reply = server.reply();
        assert_eq!(reply["line"], cycle as u64 + 1);
        assert!(reply.get("error").is_none(), "cycle {cycle}: {reply}");
        let psi_dot = numbers(&reply["psi_dot"]);
        assert_eq!(psi_dot.len(), 17);
        for (j, (got, want)) in psi_dot.iter().zip(&expected.command).enumerate() {
            assert_eq!(
                got.to_bits(),
                want.to_bits(),
                "cycle {cycle}, joint {}: protocol {got:e}, in-process {want:e}",
                j + 1
            );
        }
        // the protocol writes the controller's own status record: it reads
        // back equal to the in-process one, every number exact
        let status: Status = serde_json::from_value(reply["status"].clone()).unwrap();
        assert_eq!(status, expected.status, "cycle {cycle}");
        let support: Vec<bool> = (1..=9).map(|k| status.rests_wheel(k)).collect();
        plant.advance(&psi_dot, dt, sc.simulation.substeps, &support);
        last_phase = status.phase;
    }
    assert_eq!(
        last_phase,
        Phase::OnFront,
        "the crossing did not end on the front plane"
    );
    let stderr = server.finish();
    assert!(
        stderr.contains(&format!(
            "served {} lines, 0 answered with an error",
            reference.rows.len()
        )),
        "{stderr}"
    );
}

/// Malformed and hostile lines each get one error line naming what is
/// wrong, and the session goes on: a good line after them is answered.
/// Lines a client must not send, each with the error kind and code it gets;
/// `good_text` is a valid measurement line to mangle.
fn hostile_lines(good_text: &str) -> Vec<(Vec<u8>, &'static str, &'static str)> {
    let deep = "[".repeat(10_000);
    vec![
        (b"not json".to_vec(), "json", "not_an_object"),
        (b"{\"t\": 1.0".to_vec(), "json", "syntax"),
        (b"[1, 2, 3]".to_vec(), "json", "not_an_object"),
        (b"".to_vec(), "json", "empty_line"),
        (b"{}".to_vec(), "json", "schema"),
        (
            good_text
                .replace("\"t\":1.0", "\"t\":\"soon\"")
                .into_bytes(),
            "json",
            "schema",
        ),
        (
            good_text.replace("0.029", "1e400").into_bytes(),
            "json",
            "syntax",
        ),
        (
            good_text.replace("0.029", "NaN").into_bytes(),
            "json",
            "syntax",
        ),
        (
            good_text.replace("0.029", "1e300").into_bytes(),
            "measurement",
            "head_off_plane",
        ),
        (
            good_text
                .replace("[-1.0,0.0,0.0]", "[-2.0,0.0,0.0]")
                .into_bytes(),
            "measurement",
            "head_axis_not_unit",
        ),
        (
            good_text
                .replace("\"psi\":[0.0,", "\"psi\":[3.0,")
                .into_bytes(),
            "measurement",
            "joint_beyond_limit",
        ),
        (
            good_text.replace("0.0]}", "0.0,0.0]}").into_bytes(),
            "json",
            "schema",
        ),
        (
            good_text.replace("}", ",\"psi_dot\":[]}").into_bytes(),
            "json",
            "schema",
        ),
        (
            good_text.replace("\"t\":1.0", "\"t\":0.5").into_bytes(),
            "measurement",
            "time_went_back",
        ),
        (
            good_text
                .replace(
                    "}",
                    ",\"terrain\":{\"p_front\":[0,0,0],\"theta_front\":[0,1.5,0]}}",
                )
                .into_bytes(),
            "terrain",
            "terrain_too_steep",
        ),
        (
            good_text
                .replace(
                    "}",
                    ",\"terrain\":{\"p_front\":[0,0,1e308],\"theta_front\":[0,0,0]}}",
                )
                .into_bytes(),
            "terrain",
            "terrain_out_of_range",
        ),
        (
            // issue 41.7: a head 1e300 m away along the plane is an outlier
            good_text
                .replace("[0.2,0.146,0.029]", "[1e300,0.146,0.029]")
                .into_bytes(),
            "measurement",
            "head_jumped",
        ),
        (deep.into_bytes(), "json", "not_an_object"),
        (
            format!("{{\"t\":{}}}", "[".repeat(10_000)).into_bytes(),
            "json",
            "schema",
        ),
        (vec![b'x'; 10 * MAX_LINE], "line", "line_too_long"),
        (vec![0xff, 0xfe, b'{', 0x00, 0x80], "json", "not_an_object"),
        (b"{\"t\": 1.0, \xff}".to_vec(), "json", "syntax"),
    ]
}

#[test]
fn hostile_lines_each_get_an_error_and_the_session_survives() {
    let good = |t: f64| {
        measurement_line(&controller::Measurement {
            t,
            head_position: [0.2, 0.146, 0.029],
            head_axis: [-1.0, 0.0, 0.0],
            psi: [0.0; 17],
        })
    };
    let good_text = String::from_utf8(good(1.0)).unwrap();
    let hostile = hostile_lines(&good_text);
    let mut server = Server::start("scenarios/condition1.toml");
    server.send(&good(1.0));
    let first = server.reply();
    assert!(first.get("psi_dot").is_some(), "{first}");
    for (k, (line, kind, code)) in hostile.iter().enumerate() {
        server.send(line);
        let reply = server.reply();
        let shown = String::from_utf8_lossy(&line[..line.len().min(80)]).into_owned();
        assert_eq!(reply["line"], k as u64 + 2, "{shown}: {reply}");
        let error = &reply["error"];
        assert_eq!(
            (error["kind"].as_str(), error["code"].as_str()),
            (Some(*kind), Some(*code)),
            "line {shown:?}: {reply}"
        );
        assert!(
            !error["message"].as_str().unwrap_or_default().is_empty(),
            "{reply}"
        );
    }
    server.send(&good(1.2));
    let last = server.reply();
    assert!(
        last.get("psi_dot").is_some(),
        "after the hostile lines: {last}"
    );
    assert_eq!(last["line"], hostile.len() as u64 + 2);
    let stderr = server.finish();
    assert!(
        stderr.contains(&format!(
            "served {} lines, {} answered with an error",
            hostile.len() + 2,
            hostile.len()
        )),
        "{stderr}"
    );
}

#[test]
fn lines_are_read_with_a_bound() {
    let text = format!(
        "short\r\n{}\n{}\nlast without newline",
        "a".repeat(8),
        "b".repeat(9)
    );
    let mut input = Cursor::new(text.into_bytes());
    let mut buf = Vec::new();
    let mut read = || {
        let line = read_line(&mut input, &mut buf, 8).unwrap();
        (line, String::from_utf8(buf.clone()).unwrap())
    };
    assert_eq!(read(), (Line::Read, "short".into()));
    assert_eq!(read(), (Line::Read, "aaaaaaaa".into()));
    assert_eq!(read(), (Line::TooLong(9), String::new()));
    assert_eq!(read(), (Line::TooLong(20), String::new()));
    assert_eq!(read(), (Line::End, String::new()));
}
