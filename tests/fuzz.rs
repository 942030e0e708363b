//! A bounded fuzz campaign over the repository's input files (issues 40
//! and 41): every scenario, robot, family and state file mutated the ways a
//! hostile user did (numbers set to 0, negative, 1e308, 1e-300, NaN,
//! infinite; types swapped; arrays lengthened and shortened; lines dropped
//! and duplicated; the text truncated), each mutant read as the commands
//! read it. A mutant must be refused with a file error or accepted; an
//! accepted scenario is run (its first 40 cycles), judged and summarised,
//! and every plot drawn. The campaign fails on a panic, a hang past
//! [`HANG`], or an `inf` or `NaN` in a summary or a verdict.
//!
//! The same for the line protocol: hostile lines interleaved in a logged
//! crossing, each answered once, and every valid line's reply bit-identical
//! to the session without them (a refused line changes nothing).
//!
//! Seeded and deterministic; `FUZZ_MUTANTS` sets how many mutants of each
//! file (default 150) and of protocol lines (ten times that), `FUZZ_SEED`
//! the seed.

mod common;

use kinematics::Geometry;
use snakecross::eval::StateFile;
use snakecross::sim::faults::Noise;
use snakecross::sim::metrics::{measure, settle_time};
use snakecross::sim::run::{RunOptions, run};
use snakecross::sim::scenario::Scenario;
use snakecross::sim::sweep::Family;
use snakecross::sim::verdict::judge;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

/// How long one mutant may take, read, run and plotted.
const HANG: Duration = Duration::from_secs(60);

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn env_or(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Values a hostile file puts where a number was.
const VALUES: [&str; 20] = [
    "0",
    "-1",
    "-0.0",
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "1e-300",
    "nan",
    "inf",
    "-inf",
    "\"junk\"",
    "true",
    "[]",
    "[1.0]",
    "[1.0, 2.0, 3.0, 4.0]",
    "{ a = 1 }",
    "9223372036854775807",
    "18446744073709551615",
    "2147483648",
    "1e18",
];

/// One mutation of TOML `text`.
fn mutate(text: &str, noise: &mut Noise) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let pick = |noise: &mut Noise, n: usize| ((noise.uniform() * n as f64) as usize).min(n - 1);
    let assignments: Vec<usize> = (0..lines.len())
        .filter(|&i| {
            let l = lines[i].trim_start();
            !l.starts_with('#') && !l.starts_with('[') && l.contains('=')
        })
        .collect();
    match pick(noise, 6) {
        // a value replaced
        0 | 1 if !assignments.is_empty() => {
            let i = assignments[pick(noise, assignments.len())];
            let key = lines[i].split('=').next().unwrap().to_string();
            lines[i] = format!("{key}= {}", VALUES[pick(noise, VALUES.len())]);
        }
        // an array lengthened or shortened
        2 if !assignments.is_empty() => {
            let i = assignments[pick(noise, assignments.len())];
            let line = lines[i].split('#').next().unwrap().trim_end().to_string();
            lines[i] = if let Some(body) = line.strip_suffix(']') {
                if noise.uniform() < 0.5 {
                    format!("{body}, 1.0]")
                } else {
                    match body.rfind(',') {
                        Some(c) => format!("{}]", &body[..c]),
                        None => format!("{body}, \"junk\", {{ a = 1 }}]"),
                    }
                }
            } else {
                format!("{line}.5e300")
            };
        }
        // a line dropped
        3 => {
            lines.remove(pick(noise, lines.len()));
        }
        // a line duplicated
        4 => {
            let i = pick(noise, lines.len());
            lines.insert(i, lines[i].clone());
        }
        // truncated
        _ => {
            let joined = lines.join("\n");
            let mut at = pick(noise, joined.len().max(1));
            while !joined.is_char_boundary(at) {
                at -= 1;
            }
            return joined[..at].to_string();
        }
    }
    lines.join("\n") + "\n"
}

/// Run `work` on another thread: a panic or a hang past [`HANG`] fails, naming `what`.
fn guarded(what: String, work: impl FnOnce() + Send + 'static) {
    let (done, wait) = mpsc::channel();
    let handle = std::thread::spawn(move || {
        work();
        let _ = done.send(());
    });
    match wait.recv_timeout(HANG) {
        Ok(()) => handle.join().unwrap(),
        Err(mpsc::RecvTimeoutError::Disconnected) => {
            let e = handle.join().unwrap_err();
            let message = e
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            panic!("{what}: panicked: {message}");
        }
        Err(mpsc::RecvTimeoutError::Timeout) => panic!("{what}: still running after {HANG:?}"),
    }
}

fn files(dir: &str, ext: &str) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(root().join(dir))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    out.sort();
    out
}

fn assert_no_placeholder(what: &str, text: &str) {
    for word in text.split(|c: char| !c.is_alphanumeric()) {
        assert!(
            !matches!(word, "inf" | "NaN" | "nan"),
            "{what}: a non-finite figure in:\n{text}"
        );
    }
}

/// An accepted scenario: its first 40 cycles run, judged, summarised, plotted.
fn exercise(sc: Scenario, what: &str, plot_dir: &Path) {
    let mut sc = sc;
    sc.duration = sc.duration.min(40.0 * sc.setup.params.dt);
    let result = run(&sc, RunOptions::default()).unwrap_or_else(|e| panic!("{what}: {e:#}"));
    let t = &sc.setup.terrain;
    let front = kinematics::frames::FrontPlane::new(t.p_front, t.theta_front);
    let m = measure(
        &sc.setup.geometry,
        &front,
        &result.rows,
        settle_time(&sc.setup.params),
    );
    let verdict = judge(&m, &result.ended, &sc.bars, sc.setup.geometry.joint_limit);
    assert_no_placeholder(what, &m.summary(&sc.setup.geometry));
    assert_no_placeholder(what, &verdict.text());
    std::fs::create_dir_all(plot_dir).unwrap();
    snakecross::sim::plot::all(plot_dir, &sc.setup.geometry, &front, &result.rows, &sc.bars)
        .unwrap_or_else(|e| panic!("{what}: plotting: {e}"));
}

#[test]
fn mutated_input_files_are_refused_or_run_and_never_panic_hang_or_print_inf() {
    let mutants = env_or("FUZZ_MUTANTS", 150);
    let mut noise = Noise::new(env_or("FUZZ_SEED", 1));
    let scratch = std::env::temp_dir().join(format!("snakecross-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&scratch).unwrap();
    let (mut refused, mut accepted) = (0, 0);
    let kinds: [(&str, &str); 4] = [
        ("scenarios", "toml"),
        ("robots", "toml"),
        ("families", "toml"),
        ("states", "json"),
    ];
    for (dir, ext) in kinds {
        for file in files(dir, ext) {
            let text = std::fs::read_to_string(&file).unwrap();
            for k in 0..mutants {
                let mutant = mutate(&text, &mut noise);
                let name = file.file_name().unwrap().to_string_lossy().to_string();
                let what = format!("{dir}/{name} mutant {}", k + 1);
                let path = scratch.join(&name);
                std::fs::write(&path, &mutant).unwrap();
                let plots = scratch.join("plots");
                let (tx, rx) = mpsc::channel();
                let dir = dir.to_string();
                let label = what.clone();
                guarded(what.clone(), move || {
                    let root = root();
                    let ok = match dir.as_str() {
                        "scenarios" => match Scenario::from_toml(&mutant, &label, &root) {
                            Ok(sc) => {
                                exercise(sc, &label, &plots);
                                true
                            }
                            Err(e) => {
                                assert!(!e.reason.is_empty(), "{label}: an empty refusal");
                                false
                            }
                        },
                        "robots" => Geometry::from_toml(&mutant, &label).is_ok(),
                        "families" => Family::from_file(&path, &root).is_ok(),
                        _ => StateFile::read(&path).is_ok_and(|s| {
                            let g = Geometry::from_file(root.join("robots/paper.toml")).unwrap();
                            s.config(&g, &label).is_ok() && s.state::<17>(&label).is_ok()
                        }),
                    };
                    tx.send(ok).unwrap();
                });
                if rx.recv().unwrap() {
                    accepted += 1;
                } else {
                    refused += 1;
                }
            }
        }
    }
    // the campaign has teeth only if some mutants pass the checks and run
    assert!(
        accepted > 0 && refused > 0,
        "accepted {accepted}, refused {refused}"
    );
    eprintln!("{accepted} mutants accepted and exercised, {refused} refused");
    std::fs::remove_dir_all(&scratch).ok();
}

/// A hostile version of the measurement line `v`, most of them at the time
/// of the valid line they are sent before (so the checks past the time's
/// are reached).
fn hostile_line(v: &serde_json::Value, noise: &mut Noise) -> Vec<u8> {
    let pick = |noise: &mut Noise, n: usize| ((noise.uniform() * n as f64) as usize).min(n - 1);
    let values = [
        serde_json::json!(1e308),
        serde_json::json!(-1e308),
        serde_json::json!(1e-300),
        serde_json::json!(-1.0),
        serde_json::json!("x"),
        serde_json::Value::Null,
        serde_json::json!([]),
        serde_json::json!([1.0, 2.0]),
        serde_json::json!([1e308, 0.0, 0.0]),
        serde_json::json!({"a": 1}),
    ];
    let mut m = v.clone();
    let fields = ["t", "head_position", "head_axis", "psi"];
    match pick(noise, 7) {
        0 | 1 => {
            let f = fields[pick(noise, 4)];
            let mut value = values[pick(noise, values.len())].clone();
            // a time of 1e-300 s after the last is a legal measurement
            if f == "t" && value == serde_json::json!(1e-300) {
                value = serde_json::json!(-1e-300);
            }
            m[f] = value;
        }
        2 => {
            // one entry of an array
            let f = fields[1 + pick(noise, 3)];
            let n = m[f].as_array().unwrap().len();
            // beyond any limit or the world: a small change would be a
            // measurement the robot could have produced
            m[f][pick(noise, n)] = values[pick(noise, 2)].clone();
        }
        3 => {
            m["terrain"] = serde_json::json!({
                "p_front": [0.5, 0.0, values[pick(noise, 2)].clone()],
                "theta_front": [0.0, 0.0, 0.0],
            })
        }
        4 => {
            m.as_object_mut().unwrap().remove(fields[pick(noise, 4)]);
        }
        5 => m["t"] = serde_json::json!(-1.0),
        _ => {
            let text = m.to_string();
            return text.as_bytes()[..pick(noise, text.len())].to_vec();
        }
    }
    serde_json::to_vec(&m).unwrap()
}

#[test]
fn hostile_protocol_lines_are_each_answered_and_change_nothing() {
    let root = root();
    let sc = Scenario::from_file(&root.join("scenarios/condition1.toml"), &root).unwrap();
    let rows = run(&sc, RunOptions::default()).unwrap().rows;
    let valid: Vec<serde_json::Value> = rows
        .iter()
        .map(|r| {
            let f = &r.measurement.head_frame;
            serde_json::json!({
                "t": r.t,
                "head_position": r.measurement.head_position,
                "head_axis": [f[0], f[3], f[6]],
                "psi": r.measurement.psi,
            })
        })
        .collect();
    let mut noise = Noise::new(env_or("FUZZ_SEED", 1) ^ 0x5eed);
    let hostile_count = 10 * env_or("FUZZ_MUTANTS", 150) as usize;
    let per_line = hostile_count.div_ceil(valid.len());
    let (mut alone, mut mixed) = (Vec::new(), Vec::new());
    let mut hostile_at = Vec::new();
    for (i, v) in valid.iter().enumerate() {
        let line = serde_json::to_vec(v).unwrap();
        alone.extend_from_slice(&line);
        alone.push(b'\n');
        if i > 0 {
            for _ in 0..per_line {
                mixed.extend(hostile_line(v, &mut noise));
                mixed.push(b'\n');
                hostile_at.push(true);
            }
        }
        mixed.extend_from_slice(&line);
        mixed.push(b'\n');
        hostile_at.push(false);
    }
    let serve = |input: Vec<u8>| {
        let setup = sc.setup.clone();
        let (tx, rx) = mpsc::channel();
        guarded("serve".into(), move || {
            let mut out = Vec::new();
            snakecross::protocol::serve_setup(&setup, input.as_slice(), &mut out).unwrap();
            tx.send(out).unwrap();
        });
        common::replies_without_line_numbers(&rx.recv().unwrap())
    };
    let replies_alone = serve(alone);
    let replies_mixed = serve(mixed);
    assert_eq!(replies_mixed.len(), hostile_at.len(), "one reply a line");
    let (mut k, mut refused) = (0, 0);
    for (reply, hostile) in replies_mixed.iter().zip(&hostile_at) {
        if *hostile {
            // a hostile line the controller accepts is a measurement the
            // robot could have produced (a joint moved within its limits):
            // it may change the session, so the comparison ends there
            if reply.get("error").is_none() {
                eprintln!("a hostile line was accepted: {reply}; compared up to here");
                break;
            }
            let message = reply["error"]["message"].as_str().unwrap();
            assert!(message.len() < 400, "a short message: {message}");
            refused += 1;
        } else {
            assert_eq!(
                reply,
                &replies_alone[k],
                "valid line {} after hostile lines",
                k + 1
            );
            k += 1;
        }
    }
    assert!(
        refused > 100 && k > 100,
        "compared {k} valid replies after {refused} refusals"
    );
    eprintln!("{refused} hostile lines refused; {k} valid replies identical");
}
