//! The `eval` command: every quantity of one configuration, as JSON, from the
//! generated code (schema in docs/generator.md, "eval").

use anyhow::Result;
use kinematics::file::{FileError, Location, read_text};
use kinematics::interface::RobotVisitor;
use kinematics::quantities::{BUNDLE, Entries, HEAD, Layout, Quantity, STATICS};
use kinematics::range::{Range, WORLD};
use kinematics::{
    Bundle, Config, Geometry, HeadBundle, Redundancy, RobotKinematics, State, Statics,
};
use serde::Deserialize;
use serde_json::{Value, json};
use std::f64::consts::{PI, TAU};
use std::path::Path;

/// The state file, as written by a user.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateFile {
    #[serde(deserialize_with = "kinematics::file::exact")]
    pub w_h: [f64; 3],
    pub psi: Vec<f64>,
    #[serde(deserialize_with = "kinematics::file::exact")]
    pub p_front: [f64; 3],
    #[serde(deserialize_with = "kinematics::file::exact")]
    pub theta_front: [f64; 3],
    pub i_fe: usize,
    pub i_re: usize,
    pub d_d: f64,
    pub d_r: f64,
    pub g1: f64,
    pub g2: f64,
    #[serde(deserialize_with = "kinematics::file::exact")]
    pub w_r: [f64; 3],
    pub n_h: usize,
}

impl StateFile {
    pub fn read(path: &Path) -> Result<StateFile, FileError> {
        let (file, text) = read_text(path)?;
        let mut de = serde_json::Deserializer::from_str(&text);
        let parsed: Result<StateFile, _> = serde_path_to_error::deserialize(&mut de);
        let state = parsed.map_err(|e| {
            let inner = e.inner();
            let message = inner.to_string();
            // serde_json puts " at line L column C" at the end of its messages
            let message = message
                .rsplit_once(" at line ")
                .map_or(message.as_str(), |(m, _)| m)
                .to_string();
            let location = (inner.line() > 0).then(|| Location {
                line: inner.line(),
                column: inner.column(),
            });
            let syntax = inner.is_syntax() || inner.is_eof();
            FileError {
                file: file.clone(),
                key: if syntax {
                    None
                } else {
                    kinematics::file::key_path(&e.path().to_string(), &message)
                },
                location,
                reason: if syntax {
                    format!("not valid JSON: {message}")
                } else {
                    message
                },
            }
        })?;
        de.end().map_err(|e| FileError {
            file: file.clone(),
            key: None,
            location: Some(Location {
                line: e.line(),
                column: e.column(),
            }),
            reason: "not valid JSON: trailing characters after the state".into(),
        })?;
        Ok(state)
    }

    fn error(file: &str, key: &str, reason: String) -> FileError {
        FileError {
            file: file.to_string(),
            key: Some(key.to_string()),
            location: None,
            reason,
        }
    }

    /// The configuration named by `i_fe`, `i_re` for a robot of `g`.
    pub fn config(&self, g: &Geometry, file: &str) -> Result<Config, FileError> {
        let n = g.wheels;
        let err = |key: &str, reason: String| Self::error(file, key, reason);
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

    /// Every value within the range a scenario would allow it: positions
    /// within the world's scale, angles within a turn (joints within a half
    /// turn), the redundancy values as `[controller]` takes them.
    fn check_ranges(&self, file: &str) -> Result<(), FileError> {
        let world = Range::closed(-WORLD, WORLD, "m");
        let turn = Range::closed(-TAU, TAU, "rad");
        let half = Range::closed(-PI, PI, "rad");
        let weight = Range::above(0.0, 100.0, "");
        let height = Range::above(0.0, 10.0, "m");
        for (key, values, range) in [
            ("w_h", &self.w_h[..2], world),
            ("w_h", &self.w_h[2..], turn),
            ("psi", &self.psi[..], half),
            ("p_front", &self.p_front[..], world),
            ("theta_front", &self.theta_front[..], turn),
            ("w_r", &self.w_r[..2], world),
            ("w_r", &self.w_r[2..], turn),
            ("d_d", &[self.d_d][..], height),
            ("d_r", &[self.d_r][..], height),
            ("g1", &[self.g1][..], weight),
            ("g2", &[self.g2][..], weight),
        ] {
            range
                .check_each(values)
                .map_err(|r| Self::error(file, key, r))?;
        }
        Ok(())
    }

    pub fn state<const NJ: usize>(&self, file: &str) -> Result<State<NJ>, FileError> {
        let psi: [f64; NJ] = self.psi.as_slice().try_into().map_err(|_| {
            let reason = format!(
                "expected {NJ} joint angles (2n - 1), found {}",
                self.psi.len()
            );
            Self::error(file, "psi", reason)
        })?;
        self.check_ranges(file)?;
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

/// One evaluated quantity: its symbol (docs/model.md), its shape in this
/// configuration and its entries, row by row. A vector's shape is `[rows]`,
/// a row's and a matrix's `[rows, columns]`, a scalar's `[]`; a quantity
/// the configuration does not have has no entries (a scalar: `None` in
/// [`Evaluated::scalar`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluated {
    pub symbol: &'static str,
    pub layout: Layout,
    pub shape: Vec<usize>,
    pub values: Vec<f64>,
}

impl Evaluated {
    fn new<A>(q: &Quantity<A>, values: &dyn Entries<f64>, arg: A) -> Evaluated {
        let (rows, cols) = (q.shape)(arg);
        let (shape, entries) = match q.layout {
            Layout::Vector => (vec![rows], (0..rows).map(|i| values.entry(i, 0)).collect()),
            Layout::Row | Layout::Matrix => (
                vec![rows, cols],
                (0..rows)
                    .flat_map(|i| (0..cols).map(move |j| values.entry(i, j)))
                    .collect(),
            ),
            Layout::Scalar => (
                vec![],
                (0..rows.min(1)).map(|_| values.entry(0, 0)).collect(),
            ),
        };
        Evaluated {
            symbol: q.symbol,
            layout: q.layout,
            shape,
            values: entries,
        }
    }

    /// A scalar's value; `None` where the configuration does not have it.
    pub fn scalar(&self) -> Option<f64> {
        self.values.first().copied()
    }

    /// As `eval` prints it: a list, a list of rows (`[]` when empty), a
    /// number (`null` where the configuration does not have it).
    pub fn to_json(&self) -> Value {
        match (self.layout, self.shape.as_slice()) {
            (Layout::Scalar, _) => self.scalar().map_or(Value::Null, Value::from),
            (Layout::Vector, _) => Value::from(self.values.clone()),
            (_, &[rows, cols]) if rows * cols == 0 => json!([]),
            (_, &[_, cols]) => Value::from(
                self.values
                    .chunks(cols)
                    .map(<[f64]>::to_vec)
                    .collect::<Vec<_>>(),
            ),
            _ => unreachable!("a row or matrix has two dimensions"),
        }
    }
}

/// Every quantity of one configuration, in docs/model.md's order: `J` and
/// `D` (the task Jacobian (9) and the height row), then the bundle's, the
/// head adaptive motion's and the statics' quantities.
pub fn quantities<const N: usize, const NJ: usize, const MC: usize>(
    b: &Bundle<N, MC>,
    h: &HeadBundle<N, NJ>,
    st: &Statics<N, NJ>,
    n_h: usize,
) -> Vec<Evaluated> {
    let rl = b.dims.r_len;
    let cols = 3 + b.dims.m_c;
    let rows = |range: std::ops::Range<usize>| -> Vec<f64> {
        range.flat_map(|i| b.jacobian_row(i)).collect()
    };
    let d_rows = usize::from(rl > 0);
    let mut out = vec![
        Evaluated {
            symbol: "J",
            layout: Layout::Matrix,
            shape: vec![rl, cols],
            values: rows(0..rl),
        },
        Evaluated {
            symbol: "D",
            layout: Layout::Matrix,
            shape: vec![d_rows, cols],
            values: rows(rl..rl + d_rows),
        },
    ];
    let d = b.dims;
    out.extend(
        BUNDLE
            .iter()
            .zip(b.entries())
            .map(|(q, v)| Evaluated::new(q, v, d)),
    );
    out.extend(
        HEAD.iter()
            .zip(h.entries())
            .map(|(q, v)| Evaluated::new(q, v, n_h)),
    );
    out.extend(
        STATICS
            .iter()
            .zip(st.entries())
            .map(|(q, v)| Evaluated::new(q, v, N)),
    );
    out
}

/// Every quantity as one JSON object keyed by docs/model.md's symbols.
pub fn to_json<const N: usize, const NJ: usize, const MC: usize>(
    b: &Bundle<N, MC>,
    h: &HeadBundle<N, NJ>,
    st: &Statics<N, NJ>,
    n_h: usize,
    i_re: usize,
) -> Value {
    Evaluation {
        i_re,
        dims: b.dims,
        quantities: quantities(b, h, st, n_h),
    }
    .to_json()
}

/// Every quantity of one configuration of a robot, and which configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    pub i_re: usize,
    pub dims: kinematics::Dims,
    pub quantities: Vec<Evaluated>,
}

impl Evaluation {
    /// As `eval` prints it (docs/generator.md, "eval").
    pub fn to_json(&self) -> Value {
        let d = self.dims;
        let mut out = json!({
            "config": {
                "i_fe": d.n_f, "i_re": self.i_re, "n_c": d.n_c, "m_c": d.m_c, "n_f": d.n_f,
                "n_r": d.n_r, "tail": d.r_len == 2,
            },
        });
        let obj = out.as_object_mut().expect("an object");
        for q in &self.quantities {
            obj.insert(q.symbol.into(), q.to_json());
        }
        out
    }
}

struct Eval<'a> {
    file: &'a StateFile,
    state_path: String,
    robot_geometry: Geometry,
}

impl RobotVisitor for Eval<'_> {
    type Output = Result<Evaluation>;
    fn visit<const N: usize, const NJ: usize, const MC: usize, R: RobotKinematics<N, NJ, MC>>(
        self,
        robot: &R,
    ) -> Result<Evaluation> {
        let config = self.file.config(&self.robot_geometry, &self.state_path)?;
        let state = self.file.state::<NJ>(&self.state_path)?;
        let mut b = Bundle::<N, MC>::zeros();
        robot.evaluate(config, &state, &mut b)?;
        let mut h = HeadBundle::<N, NJ>::default();
        robot.evaluate_head(&state, &mut h);
        let mut st = Statics::<N, NJ>::default();
        robot.evaluate_statics(&state, &mut st);
        Ok(Evaluation {
            i_re: config.i_re(N),
            dims: b.dims,
            quantities: quantities(&b, &h, &st, self.robot_geometry.head_adaptive_wheels),
        })
    }
}

/// Evaluate `state` for the robot of file `robot`, from its generated code.
pub fn eval(robot: &Path, state: &Path) -> Result<Value> {
    let file = StateFile::read(state)?;
    Ok(evaluate(robot, &file, &state.display().to_string())?.to_json())
}

/// Evaluate the state `file` (named `state_label` in errors) for the robot
/// of file `robot`, from its generated code.
pub fn evaluate(robot: &Path, file: &StateFile, state_label: &str) -> Result<Evaluation> {
    let g = crate::setup::robot_file(robot)?;
    let robot_path = robot.display().to_string();
    crate::generated_robot::visit(
        &robot_path,
        &robot_path,
        &g,
        Eval {
            file,
            state_path: state_label.to_string(),
            robot_geometry: g.clone(),
        },
    )?
}
