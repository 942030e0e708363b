//! The `eval` command, run as a user would, against the run-time num-dual
//! evaluation of the same model.

mod common;

use kinematics::{Bundle, Config, ForwardAd, HeadBundle, ModelRobot, RobotKinematics};
use serde_json::Value;
use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn run_eval(robot: &str, state: &str) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_snakecross"))
        .current_dir(root())
        .args(["eval", robot, state])
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

fn write_state(name: &str, v: &Value) -> String {
    let p = std::env::temp_dir().join(format!(
        "snakecross-eval-{}-{name}.json",
        std::process::id()
    ));
    std::fs::write(&p, serde_json::to_string(v).unwrap()).unwrap();
    p.display().to_string()
}

fn state_json(psi: Vec<f64>, i_fe: usize, i_re: usize, n_h: usize) -> Value {
    serde_json::json!({
        "w_h": [0.7, 0.1, 3.0], "psi": psi,
        "p_front": [0.595, 0.146, 0.097], "theta_front": [-0.107, 0.02, 0.1],
        "i_fe": i_fe, "i_re": i_re, "d_d": 0.272, "d_r": 0.25, "g1": 0.7, "g2": 0.3,
        "w_r": [0.1, 0.02, 3.1], "n_h": n_h
    })
}

fn close(a: &Value, b: &Value, path: &str) {
    match (a, b) {
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{path}: lengths");
            for (i, (p, q)) in x.iter().zip(y).enumerate() {
                close(p, q, &format!("{path}[{i}]"));
            }
        }
        (Value::Object(x), Value::Object(y)) => {
            assert_eq!(
                x.keys().collect::<Vec<_>>(),
                y.keys().collect::<Vec<_>>(),
                "{path}: keys"
            );
            for (k, p) in x {
                close(p, &y[k], &format!("{path}.{k}"));
            }
        }
        (Value::Number(p), Value::Number(q)) => {
            let (p, q) = (p.as_f64().unwrap(), q.as_f64().unwrap());
            assert!(
                (p - q).abs() <= 1e-12 * q.abs().max(1.0),
                "{path}: {p} vs {q}"
            );
        }
        _ => assert_eq!(a, b, "{path}"),
    }
}

fn reference<const N: usize, const NJ: usize, const MC: usize>(
    g: kinematics::Geometry,
    v: &Value,
) -> Value {
    let file: snakecross::eval::StateFile = serde_json::from_value(v.clone()).unwrap();
    let config = file.config(&g, "x").unwrap();
    let state = file.state::<NJ>("x").unwrap();
    let model = ModelRobot::new(g.clone(), ForwardAd);
    let mut b = Bundle::<N, MC>::zeros();
    RobotKinematics::<N, NJ, MC>::evaluate(&model, config, &state, &mut b).unwrap();
    let mut h = HeadBundle::<N, NJ>::default();
    RobotKinematics::<N, NJ, MC>::evaluate_head(&model, &state, &mut h);
    let mut st = kinematics::Statics::<N, NJ>::default();
    RobotKinematics::<N, NJ, MC>::evaluate_statics(&model, &state, &mut st);
    snakecross::eval::to_json(&b, &h, &st, g.head_adaptive_wheels, config.i_re(N))
}

#[test]
fn eval_prints_every_symbol_and_matches_run_time_ad() {
    let mut rng = common::Rng::new(9);
    // straddle, tail, free tail and flat configurations of the paper's robot
    for (i_fe, i_re) in [(2, 5), (1, 3), (6, 9), (8, 10), (9, 10)] {
        let psi: Vec<f64> = (0..17).map(|_| rng.uniform(-0.8, 0.8)).collect();
        let v = state_json(psi, i_fe, i_re, 3);
        let (ok, out, err) = run_eval(
            "robots/paper.toml",
            &write_state(&format!("p{i_fe}{i_re}"), &v),
        );
        assert!(ok, "{err}");
        let got: Value = serde_json::from_str(&out).unwrap();
        for key in [
            "r", "J", "D", "H1", "H2", "G1", "G2", "Je1", "Je2", "Je3", "A1", "B1", "A2", "B2",
            "eta", "d", "d_e", "w_f", "w_r", "r_h", "J_h",
        ] {
            assert!(got.get(key).is_some(), "missing key {key}");
        }
        close(
            &got,
            &reference::<9, 17, 7>(generated::paper::geometry(), &v),
            "eval",
        );
    }
    let psi: Vec<f64> = (0..9).map(|_| rng.uniform(-0.8, 0.8)).collect();
    let v = state_json(psi, 2, 4, 2);
    let (ok, out, err) = run_eval("robots/n5_unequal.toml", &write_state("n5", &v));
    assert!(ok, "{err}");
    let got: Value = serde_json::from_str(&out).unwrap();
    close(
        &got,
        &reference::<5, 9, 5>(generated::n5_unequal::geometry(), &v),
        "eval n5",
    );
    // shapes of a straddle configuration with n_c = 3 (m_c = 5): J is 3 x 8, D 1 x 8
    assert_eq!(got["J"].as_array().unwrap().len(), 3);
    assert_eq!(got["J"][0].as_array().unwrap().len(), 8);
    assert_eq!(got["D"].as_array().unwrap().len(), 1);
    assert_eq!(got["B1"].as_array().unwrap().len(), 2);
    let _ = Config::Flat;
}

#[test]
fn eval_errors_name_the_file_the_field_and_the_reason() {
    let good = state_json(vec![0.1; 17], 2, 5, 3);
    let cases: Vec<(Value, &str, &str)> = vec![
        (
            {
                let mut v = good.clone();
                v["psi"] = serde_json::json!(vec![0.1; 16]);
                v
            },
            "field `psi`",
            "expected 17 joint angles",
        ),
        (
            {
                let mut v = good.clone();
                v["i_re"] = serde_json::json!(11);
                v
            },
            "field `i_re`",
            "must be from",
        ),
        (
            {
                let mut v = good.clone();
                v.as_object_mut().unwrap().remove("g2");
                v
            },
            "field `g2`",
            "missing field",
        ),
        (
            {
                let mut v = good.clone();
                v["extra"] = serde_json::json!(1);
                v
            },
            "field `extra`",
            "unknown field",
        ),
        (
            {
                let mut v = good.clone();
                v["n_h"] = serde_json::json!(2);
                v
            },
            "field `n_h`",
            "generated for n_h = 3",
        ),
    ];
    for (i, (v, field, reason)) in cases.into_iter().enumerate() {
        let path = write_state(&format!("bad{i}"), &v);
        let (ok, _, err) = run_eval("robots/paper.toml", &path);
        assert!(!ok);
        assert!(
            err.contains(&path) && err.contains(field) && err.contains(reason),
            "case {i}: {err}"
        );
    }
    // a robot file with no generated code
    let robot =
        std::env::temp_dir().join(format!("snakecross-eval-{}-robot.toml", std::process::id()));
    let text = std::fs::read_to_string(root().join("robots/paper.toml"))
        .unwrap()
        .replace("name = \"paper\"", "name = \"mine\"");
    std::fs::write(&robot, text).unwrap();
    let (ok, _, err) = run_eval(robot.to_str().unwrap(), &write_state("good", &good));
    assert!(
        !ok && err.contains("no generated code for robot `mine`") && err.contains("generate"),
        "{err}"
    );
}
