//! The `eval` command: every quantity of one configuration, as JSON, from the
//! generated code (schema in README "eval").

use anyhow::Result;
use kinematics::interface::RobotVisitor;
use kinematics::{Bundle, Config, Geometry, HeadBundle, Redundancy, RobotKinematics, State};
use nalgebra::{Dim, Matrix, RawStorage};
use serde::Deserialize;
use serde_json::{Value, json};
use std::path::Path;

/// The state file, as written by a user.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateFile {
    pub w_h: [f64; 3],
    pub psi: Vec<f64>,
    pub p_front: [f64; 3],
    pub theta_front: [f64; 3],
    pub i_fe: usize,
    pub i_re: usize,
    pub d_d: f64,
    pub d_r: f64,
    pub g1: f64,
    pub g2: f64,
    pub w_r: [f64; 3],
    pub n_h: usize,
}

/// An error in a named input file: which file, which field, why.
#[derive(Debug, thiserror::Error)]
#[error("{}", kinematics::geometry::show_error(file, field, reason))]
pub struct InputError {
    pub file: String,
    pub field: String,
    pub reason: String,
}

impl StateFile {
    pub fn read(path: &Path) -> Result<StateFile, InputError> {
        let file = path.display().to_string();
        let err = |field: &str, reason: String| InputError {
            file: file.clone(),
            field: field.into(),
            reason,
        };
        let text = std::fs::read_to_string(path)
            .map_err(|e| err("(file)", format!("cannot read: {e}")))?;
        serde_json::from_str(&text).map_err(|e| {
            let msg = e.to_string();
            match kinematics::geometry::field_of_message(&msg) {
                Some(field) => err(&field, msg),
                None if e.is_syntax() || e.is_eof() => {
                    err("(syntax)", format!("not valid JSON: {msg}"))
                }
                None => err("(syntax)", msg),
            }
        })
    }

    /// The configuration named by `i_fe`, `i_re` for a robot of `g`.
    pub fn config(&self, g: &Geometry, file: &str) -> Result<Config, InputError> {
        let n = g.wheels;
        let err = |field: &str, reason: String| InputError {
            file: file.into(),
            field: field.into(),
            reason,
        };
        if !(1..=n).contains(&self.i_fe) {
            return Err(err(
                "i_fe",
                format!("must be from 1 to n = {n}, found {}", self.i_fe),
            ));
        }
        let config = if self.i_re == n + 1 {
            if self.i_fe == n {
                Config::Flat
            } else {
                Config::FreeTail { i_fe: self.i_fe }
            }
        } else if self.i_re > self.i_fe && self.i_re <= n {
            Config::Straddle {
                i_fe: self.i_fe,
                n_c: self.i_re - self.i_fe + 1,
            }
        } else {
            return Err(err(
                "i_re",
                format!(
                    "must be from i_fe + 1 = {} to n + 1 = {}, found {}",
                    self.i_fe + 1,
                    n + 1,
                    self.i_re
                ),
            ));
        };
        if !config.is_valid_for(g) {
            return Err(err(
                "i_re",
                format!(
                    "{config} has more connection wheels than the robot file's max_connection_wheels = {}",
                    g.max_connection_wheels
                ),
            ));
        }
        if self.n_h != g.head_adaptive_wheels {
            return Err(err(
                "n_h",
                format!(
                    "the robot was generated for n_h = {}, found {}",
                    g.head_adaptive_wheels, self.n_h
                ),
            ));
        }
        Ok(config)
    }

    pub fn state<const NJ: usize>(&self, file: &str) -> Result<State<NJ>, InputError> {
        let psi: [f64; NJ] = self.psi.as_slice().try_into().map_err(|_| InputError {
            file: file.into(),
            field: "psi".into(),
            reason: format!(
                "expected {NJ} joint angles (2n - 1), found {}",
                self.psi.len()
            ),
        })?;
        Ok(State {
            w_h: self.w_h,
            psi,
            p_front: self.p_front,
            theta_front: self.theta_front,
            redundancy: Redundancy {
                d_d: self.d_d,
                d_r: self.d_r,
                g1: self.g1,
                g2: self.g2,
            },
            w_r: self.w_r,
        })
    }
}

/// Rows `0..rows`, columns `0..cols` of a matrix as an array of rows.
fn rows<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
    m: &Matrix<f64, R, C, S>,
    rows: usize,
    cols: usize,
) -> Value {
    Value::from(
        (0..rows)
            .map(|i| (0..cols).map(|j| m[(i, j)]).collect::<Vec<_>>())
            .collect::<Vec<_>>(),
    )
}

/// Every quantity as one JSON object keyed by MODEL.md's symbols.
pub fn to_json<const N: usize, const NJ: usize, const MC: usize>(
    b: &Bundle<N, MC>,
    h: &HeadBundle<N, NJ>,
    n_h: usize,
    i_re: usize,
) -> Value {
    let d = b.dims;
    let rl = d.r_len;
    let hr = if rl > 0 { rl + 1 } else { 0 };
    let (r_rows, r_cols) = (rl, 3 + d.m_c);
    let j: Vec<Vec<f64>> = (0..r_rows).map(|i| b.jacobian_row(i).collect()).collect();
    let dd: Vec<Vec<f64>> = if rl > 0 {
        vec![b.jacobian_row(rl).collect()]
    } else {
        vec![]
    };
    debug_assert!(j.iter().all(|row| row.len() == r_cols));
    json!({
        "config": {
            "i_fe": d.n_f, "i_re": i_re, "n_c": d.n_c, "m_c": d.m_c, "n_f": d.n_f, "n_r": d.n_r,
            "tail": rl == 2,
        },
        "r": b.r.as_slice()[..rl].to_vec(),
        "J": j,
        "D": dd,
        "H1": rows(&b.h1, hr, 3),
        "H2": rows(&b.h2, hr, d.m_c),
        "G1": rows(&b.g1, 3, 3),
        "G2": rows(&b.g2, 3, d.n_f),
        "Je1": rows(&b.je1, if rl > 0 { 3 } else { 0 }, 3),
        "Je2": rows(&b.je2, if rl > 0 { 3 } else { 0 }, d.n_f),
        "Je3": rows(&b.je3, if rl > 0 { 3 } else { 0 }, d.m_c),
        "A1": rows(&b.a1, d.n_f, 3),
        "B1": rows(&b.b1, d.n_f, d.n_f),
        "A2": rows(&b.a2, d.n_r, 3),
        "B2": rows(&b.b2, d.n_r, d.n_r),
        "eta": if d.m_c > 0 { vec![b.eta.as_slice()[..d.m_c].to_vec()] } else { vec![] },
        "d": b.d.as_slice()[..d.n_c].to_vec(),
        "d_e": b.d_e,
        "V": b.v,
        "w_f": b.w_f.as_slice(),
        "w_r": if rl > 0 { b.w_r.as_slice().to_vec() } else { vec![] },
        "r_h": h.r_h.as_slice(),
        "J_h": rows(&h.j_h, 3, 2 * n_h),
    })
}

struct Eval<'a> {
    file: &'a StateFile,
    state_path: String,
    robot_geometry: Geometry,
}

impl RobotVisitor for Eval<'_> {
    type Output = Result<Value>;
    fn visit<const N: usize, const NJ: usize, const MC: usize, R: RobotKinematics<N, NJ, MC>>(
        self,
        robot: &R,
    ) -> Result<Value> {
        let config = self.file.config(&self.robot_geometry, &self.state_path)?;
        let state = self.file.state::<NJ>(&self.state_path)?;
        let mut b = Bundle::<N, MC>::zeros();
        robot.evaluate(config, &state, &mut b)?;
        let mut h = HeadBundle::<N, NJ>::default();
        robot.evaluate_head(&state, &mut h);
        Ok(to_json(
            &b,
            &h,
            self.robot_geometry.head_adaptive_wheels,
            config.i_re(N),
        ))
    }
}

/// Evaluate `state` for the robot of file `robot`, from its generated code.
pub fn eval(robot: &Path, state: &Path) -> Result<Value> {
    let g = Geometry::from_file(robot)?;
    let file = StateFile::read(state)?;
    let robot_path = robot.display().to_string();
    crate::generated_robot::visit(
        &robot_path,
        &robot_path,
        &g,
        Eval {
            file: &file,
            state_path: state.display().to_string(),
            robot_geometry: g.clone(),
        },
    )?
}
