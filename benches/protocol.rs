//! The cost of the line protocol per control cycle, against the control
//! step alone, in one run: `cargo bench --bench protocol`.
//!
//! Every case replays the measurements of a whole condition-1 crossing in
//! order (approach, head adaptive motion, straddle, front plane), starting
//! over with a fresh controller after the last one; the restart is not timed.
//!
//! - `control step`: `Controller::step` in process.
//! - `line in process`: parse the JSON line, step, write the JSON reply
//!   (`protocol::Session::reply`).
//! - `round trip through pipes`: a `snakecross serve` child process; write the
//!   line to its stdin, read its reply line from its stdout, as a client in
//!   another language would (process start not timed), with client and
//!   server free to run on any CPU;
//! - `round trip through pipes, one CPU`: the same with this process and the
//!   server pinned to CPU 0. In a virtual machine a CPU that waits on a pipe
//!   halts, and waking it costs more than the whole cycle; client and server
//!   take turns anyway (the client waits for each reply), so sharing one CPU
//!   costs nothing and saves that wake-up (README "Line protocol").

use controller::{Controller, Measurement};
use criterion::{Criterion, criterion_group, criterion_main};
use generated::Paper;
use serde_json::json;
use snakecross::protocol::Session;
use snakecross::sim::run::{RunOptions, run};
use snakecross::sim::scenario::Scenario;
use std::hint::black_box;
use std::io::{BufRead, BufReader, Write};
use std::path::PathBuf;
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::time::{Duration, Instant};

type Ctl = Controller<Paper, 9, 17, 7>;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Time `iters` calls of `each(state, k)` over `len` inputs in order, making
/// a fresh state with `fresh` (untimed) at the start and after every `len`.
fn replay<S>(
    iters: u64,
    len: usize,
    mut fresh: impl FnMut() -> S,
    mut each: impl FnMut(&mut S, usize),
) -> Duration {
    let mut total = Duration::ZERO;
    let mut state = fresh();
    let mut k = 0;
    let mut start = Instant::now();
    for _ in 0..iters {
        if k == len {
            total += start.elapsed();
            state = fresh();
            k = 0;
            start = Instant::now();
        }
        each(&mut state, k);
        k += 1;
    }
    total + start.elapsed()
}

struct Server {
    child: Child,
    stdin: ChildStdin,
    stdout: BufReader<ChildStdout>,
    reply: String,
}

impl Server {
    fn start() -> Server {
        let mut child = Command::new(env!("CARGO_BIN_EXE_snakecross"))
            .args(["serve", "scenarios/condition1.toml"])
            .current_dir(root())
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("starting snakecross serve");
        let stdin = child.stdin.take().unwrap();
        let stdout = BufReader::new(child.stdout.take().unwrap());
        let mut s = Server {
            child,
            stdin,
            stdout,
            reply: String::new(),
        };
        // a line the server refuses without changing state: it is up and reading
        s.round_trip(b"warm-up\n");
        s
    }

    fn round_trip(&mut self, line: &[u8]) -> usize {
        self.stdin.write_all(line).unwrap();
        self.stdin.flush().unwrap();
        self.reply.clear();
        self.stdout.read_line(&mut self.reply).unwrap()
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn benches(c: &mut Criterion) {
    let sc = Scenario::from_file(&root().join("scenarios/condition1.toml"), &root()).unwrap();
    let rows = run(&sc, RunOptions::default()).unwrap().rows;
    let measurements: Vec<Measurement<17>> = rows.iter().map(|r| r.as_measurement()).collect();
    let lines: Vec<Vec<u8>> = measurements
        .iter()
        .map(|m| {
            let mut l = serde_json::to_vec(&json!({
                "t": m.t,
                "head_position": m.head_position,
                "head_axis": m.head_axis,
                "psi": m.psi.to_vec(),
            }))
            .unwrap();
            l.push(b'\n');
            l
        })
        .collect();
    let n = lines.len();
    let fresh_controller =
        || Ctl::new(Paper::new(), sc.setup.params, sc.terrain_estimate()).unwrap();

    let mut g = c.benchmark_group("protocol");
    g.bench_function("control step", |b| {
        b.iter_custom(|iters| {
            replay(iters, n, fresh_controller, |ctl, k| {
                black_box(ctl.step(black_box(&measurements[k])).unwrap());
            })
        })
    });
    g.bench_function("line in process", |b| {
        let mut out = Vec::with_capacity(4096);
        b.iter_custom(|iters| {
            replay(
                iters,
                n,
                || Session::new(fresh_controller()),
                |session, k| {
                    out.clear();
                    let line = &lines[k];
                    session.reply(black_box(&line[..line.len() - 1]), &mut out);
                    black_box(&out);
                },
            )
        })
    });
    g.bench_function("round trip through pipes", |b| {
        b.iter_custom(|iters| {
            replay(iters, n, Server::start, |server, k| {
                black_box(server.round_trip(&lines[k]));
            })
        })
    });
    // from here on this process and its children run on CPU 0 only
    let mut cpu0 = nix::sched::CpuSet::new();
    cpu0.set(0).unwrap();
    nix::sched::sched_setaffinity(nix::unistd::Pid::from_raw(0), &cpu0).unwrap();
    g.bench_function("round trip through pipes, one CPU", |b| {
        b.iter_custom(|iters| {
            replay(iters, n, Server::start, |server, k| {
                black_box(server.round_trip(&lines[k]));
            })
        })
    });
    g.finish();
}

criterion_group!(protocol_benches, benches);
criterion_main!(protocol_benches);
