//! Robot geometry files (MODEL.md §1): what the generator bakes into the code.
//!
//! A file is TOML; every field is required except that exactly one of
//! `link_length` (all links equal) and `link_lengths` (one per link, head first)
//! must be given. Unknown fields are refused, so a misspelt key cannot be
//! silently ignored.

use serde::Deserialize;
use std::fmt;
use std::path::Path;

/// A robot geometry, validated.
#[derive(Clone, Debug, PartialEq)]
pub struct Geometry {
    /// Identifier, also the name of the generated module (`[a-z][a-z0-9_]*`).
    pub name: String,
    /// Number of wheel pairs `n` (2n links, 2n-1 joints).
    pub wheels: usize,
    /// `l_1 .. l_2n`, head link first \[m\].
    pub link_lengths: Vec<f64>,
    /// `r_w` \[m\].
    pub wheel_radius: f64,
    /// `psi_lim` \[rad\].
    pub joint_limit: f64,
    /// Largest `|psi_dot|` the controller may command \[rad/s\].
    pub joint_speed_limit: f64,
    /// Largest `n_c` generated for (`n_c_max`).
    pub max_connection_wheels: usize,
    /// `n_h`, wheels of the head adaptive motion.
    pub head_adaptive_wheels: usize,
}

/// A robot file that cannot be used: which file, which field, and why.
/// `field` is `(file)` when the file cannot be read and `(syntax)` when it
/// is not valid TOML.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{}", show_error(file, field, reason))]
pub struct GeometryError {
    pub file: String,
    pub field: String,
    pub reason: String,
}

/// `FILE: field `F`: reason`, or without the field for the whole file or its syntax.
pub fn show_error(file: &str, field: &str, reason: &str) -> String {
    match field {
        "(file)" => format!("{file}: {reason}"),
        "(syntax)" => format!("{file}: {reason}"),
        _ => format!("{file}: field `{field}`: {reason}"),
    }
}

/// `line L, column C` of byte `at` in `text` (1-based).
pub fn line_column(text: &str, at: usize) -> String {
    let before = text.get(..at).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    format!("line {line}, column {column}")
}

/// A hint when a file of one kind is given where another is expected.
pub fn kind_hint(text: &str, expected: &str) -> &'static str {
    let robot = text.contains("max_connection_wheels") || text.contains("wheel_radius");
    let scenario = text.contains("[controller]") || text.contains("[terrain]");
    match expected {
        "robot" if scenario => {
            " (this looks like a scenario file; give the robot file it names, e.g. robots/paper.toml)"
        }
        "scenario" if robot && !scenario => {
            " (this looks like a robot file; give a scenario file, e.g. scenarios/condition1.toml)"
        }
        _ => "",
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGeometry {
    name: String,
    wheels: i64,
    link_length: Option<f64>,
    link_lengths: Option<Vec<f64>>,
    wheel_radius: f64,
    joint_limit: f64,
    joint_speed_limit: f64,
    max_connection_wheels: i64,
    head_adaptive_wheels: i64,
}

impl Geometry {
    /// Read and validate a robot file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Geometry, GeometryError> {
        let (file, text) = read_text(path.as_ref())?;
        Geometry::from_toml(&text, &file)
    }

    /// Parse and validate robot-file text; `file` names it in errors.
    pub fn from_toml(text: &str, file: &str) -> Result<Geometry, GeometryError> {
        let raw: RawGeometry = toml::from_str(text).map_err(|e| toml_error(file, text, &e))?;
        let err = |field: &str, reason: String| GeometryError {
            file: file.to_string(),
            field: field.to_string(),
            reason,
        };
        let valid_name = raw
            .name
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_lowercase())
            && raw
                .name
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
        if !valid_name {
            return Err(err(
                "name",
                format!(
                    "{:?} is not a module name: use lowercase letters, digits and `_`, starting with a letter",
                    raw.name
                ),
            ));
        }
        if !(2..=64).contains(&raw.wheels) {
            return Err(err(
                "wheels",
                format!("must be an integer from 2 to 64, found {}", raw.wheels),
            ));
        }
        let n = raw.wheels as usize;
        let links = match (raw.link_length, raw.link_lengths) {
            (Some(_), Some(_)) => {
                return Err(err(
                    "link_length",
                    "give either `link_length` or `link_lengths`, not both".into(),
                ));
            }
            (None, None) => {
                return Err(err(
                    "link_lengths",
                    format!(
                        "missing: give `link_lengths` ({} values) or `link_length`",
                        2 * n
                    ),
                ));
            }
            (Some(l), None) => {
                positive(l).map_err(|r| err("link_length", r))?;
                vec![l; 2 * n]
            }
            (None, Some(ls)) => {
                if ls.len() != 2 * n {
                    return Err(err(
                        "link_lengths",
                        format!(
                            "expected {} values (2n links for wheels = {n}), found {}",
                            2 * n,
                            ls.len()
                        ),
                    ));
                }
                for (i, &l) in ls.iter().enumerate() {
                    positive(l).map_err(|r| err("link_lengths", format!("link {}: {r}", i + 1)))?;
                }
                ls
            }
        };
        positive(raw.wheel_radius).map_err(|r| err("wheel_radius", r))?;
        positive(raw.joint_limit).map_err(|r| err("joint_limit", r))?;
        if raw.joint_limit >= std::f64::consts::PI {
            return Err(err(
                "joint_limit",
                format!("must be below pi, found {}", raw.joint_limit),
            ));
        }
        positive(raw.joint_speed_limit).map_err(|r| err("joint_speed_limit", r))?;
        if !(2..=raw.wheels).contains(&raw.max_connection_wheels) {
            return Err(err(
                "max_connection_wheels",
                format!(
                    "must be from 2 to wheels = {n}, found {}",
                    raw.max_connection_wheels
                ),
            ));
        }
        if !(2..raw.wheels).contains(&raw.head_adaptive_wheels) {
            return Err(err(
                "head_adaptive_wheels",
                format!(
                    "must be from 2 to wheels - 1 = {}, found {}",
                    n - 1,
                    raw.head_adaptive_wheels
                ),
            ));
        }
        Ok(Geometry {
            name: raw.name,
            wheels: n,
            link_lengths: links,
            wheel_radius: raw.wheel_radius,
            joint_limit: raw.joint_limit,
            joint_speed_limit: raw.joint_speed_limit,
            max_connection_wheels: raw.max_connection_wheels as usize,
            head_adaptive_wheels: raw.head_adaptive_wheels as usize,
        })
    }

    /// Number of joints `2n - 1`.
    pub fn joints(&self) -> usize {
        2 * self.wheels - 1
    }

    /// Length of link `j` (1-based, as in the paper).
    pub fn link(&self, j: usize) -> f64 {
        self.link_lengths[j - 1]
    }

    /// Capacity for `m_c` in fixed-size bundles: `2 n_c_max - 1`.
    pub fn max_connection_joints(&self) -> usize {
        2 * self.max_connection_wheels - 1
    }
}

/// A configuration file's name (as shown in errors) and text.
pub fn read_text(path: &Path) -> Result<(String, String), GeometryError> {
    let file = path.display().to_string();
    match std::fs::read_to_string(path) {
        Ok(text) => Ok((file, text)),
        Err(e) => Err(GeometryError {
            file,
            field: "(file)".into(),
            reason: format!("cannot read: {e}"),
        }),
    }
}

fn positive(v: f64) -> Result<(), String> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(format!("must be finite and positive, found {v}"))
    }
}

/// Turn a TOML/serde error into file + field + reason.
pub fn toml_error(file: &str, text: &str, e: &toml::de::Error) -> GeometryError {
    let msg = e.message().to_string();
    let field = field_of_message(&msg)
        .or_else(|| e.span().and_then(|s| key_at(text, s.start)))
        .unwrap_or_else(|| "(syntax)".to_string());
    let location = e
        .span()
        .map(|s| format!(" ({})", line_column(text, s.start)))
        .unwrap_or_default();
    let what = if field == "(syntax)" {
        "not valid TOML: "
    } else {
        ""
    };
    GeometryError {
        file: file.to_string(),
        field,
        reason: format!("{what}{msg}{location}{}", kind_hint(text, "robot")),
    }
}

/// The key of the `key = value` line holding byte `at`.
fn key_at(text: &str, at: usize) -> Option<String> {
    let line_start = text.get(..at)?.rfind('\n').map_or(0, |i| i + 1);
    let line = text[line_start..].lines().next()?;
    let key = line.split('=').next()?.trim();
    (is_field_name(key) && line.contains('=')).then(|| key.to_string())
}

/// A (dotted) key, as opposed to a parser's token such as `=` or `]`.
pub fn is_field_name(s: &str) -> bool {
    !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c))
}

/// serde names the field in backquotes: "missing field `x`", "unknown field `y`, expected ...".
/// (A parser's "expected `=`" names no field: only identifiers count.)
pub fn field_of_message(msg: &str) -> Option<String> {
    let start = msg.find('`')? + 1;
    let len = msg[start..].find('`')?;
    let name = &msg[start..start + len];
    is_field_name(name).then(|| name.to_string())
}

impl fmt::Display for Geometry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: n = {}, r_w = {}, psi_lim = {}, n_c_max = {}, n_h = {}",
            self.name,
            self.wheels,
            self.wheel_radius,
            self.joint_limit,
            self.max_connection_wheels,
            self.head_adaptive_wheels
        )
    }
}
