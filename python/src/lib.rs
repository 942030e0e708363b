//! `snakecross._native`: the controller and the generated kinematics for
//! Python. Every call goes to the Rust crates; nothing of the controller is
//! written again here. The package around it is `python/snakecross/`.
//!
//! A `Controller` is the session `snakecross serve` answers with
//! ([`snakecross::binding`]), so its commands equal the line protocol's bit
//! for bit; only the transport differs (arguments, not a JSON line).

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use snakecross::binding::{Binding, Measurement};
use snakecross::protocol::{Refusal, Scan};
use snakecross::setup::{Setup, project_root};
use std::path::PathBuf;

pyo3::create_exception!(
    snakecross,
    SnakecrossError,
    PyException,
    "A file or a value snakecross refuses: the message names the file, the key and the reason."
);
pyo3::create_exception!(
    snakecross,
    ControllerError,
    SnakecrossError,
    "A measurement the controller refuses. `kind`, `code` and `message` are the line \
     protocol's error fields (docs/protocol.md, \"Errors\"); the joints are taken to be held."
);

/// An error of the Rust side (its whole chain of causes) as a `SnakecrossError`.
fn refused(e: impl Into<anyhow::Error>) -> PyErr {
    SnakecrossError::new_err(format!("{:#}", e.into()))
}

fn controller_error(py: Python<'_>, r: Refusal) -> PyErr {
    let err = ControllerError::new_err(r.message.clone());
    let value = err.value(py);
    for (name, v) in [("kind", r.kind), ("code", r.code), ("message", &r.message)] {
        if let Err(e) = value.setattr(name, v) {
            return e;
        }
    }
    err
}

/// A rotation matrix given flat (row-major, 9 numbers) or as 3 rows of 3.
fn frame_of(value: &Bound<'_, PyAny>) -> PyResult<[f64; 9]> {
    if let Ok(flat) = value.extract::<[f64; 9]>() {
        return Ok(flat);
    }
    let rows: [[f64; 3]; 3] = value.extract().map_err(|_| {
        SnakecrossError::new_err(
            "head_frame: give R_1 as 9 numbers (row-major) or a 3 x 3 array".to_string(),
        )
    })?;
    Ok([
        rows[0][0], rows[0][1], rows[0][2], rows[1][0], rows[1][1], rows[1][2], rows[2][0],
        rows[2][1], rows[2][2],
    ])
}

fn terrain_of(value: &Bound<'_, PyAny>) -> PyResult<controller::Terrain> {
    pythonize::depythonize(value).map_err(|e| {
        SnakecrossError::new_err(format!(
            "terrain: give {{\"p_front\": [x, y, z], \"theta_front\": [roll, pitch, yaw]}} ({e})"
        ))
    })
}

/// The controller of a scenario (its robot, terrain and `[controller]`
/// table), as `snakecross serve SCENARIO` runs it.
#[pyclass(module = "snakecross")]
struct Controller {
    session: Box<dyn Binding>,
    psi_dot: Vec<f64>,
    dt: f64,
    robot: String,
    sensed: bool,
}

#[pymethods]
impl Controller {
    /// The controller of scenario file `path` (relative paths inside it
    /// resolve against the repository it is in, as the command line's do).
    #[staticmethod]
    fn from_scenario(path: PathBuf) -> PyResult<Self> {
        let setup = Setup::from_file(&path, &project_root(&path)).map_err(refused)?;
        let session = snakecross::binding::binding(&setup).map_err(refused)?;
        Ok(Controller {
            psi_dot: vec![0.0; session.joints()],
            session,
            dt: setup.params.dt,
            robot: setup.geometry.name.clone(),
            sensed: setup.sensor.is_some(),
        })
    }

    /// One control cycle: the joint rates `psi_dot` [rad/s] (a numpy array
    /// of `joints` entries) and the status (a dict of docs/protocol.md's
    /// status fields). The arguments are a protocol line's fields: `t` [s],
    /// `head_position` [m], `head_axis` (unit), `psi` [rad]; with a range
    /// sensor, `head_frame` (R_1) and `scans` (each scan a list of fans, each
    /// fan a list of ranges, None for a dropout); `terrain` a new estimate.
    /// A refused measurement raises `ControllerError`.
    #[pyo3(signature = (t, head_position, head_axis, psi, *, head_frame=None, scans=None, terrain=None))]
    #[allow(clippy::too_many_arguments)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        head_position: [f64; 3],
        head_axis: [f64; 3],
        psi: Vec<f64>,
        head_frame: Option<Bound<'py, PyAny>>,
        scans: Option<Vec<Scan>>,
        terrain: Option<Bound<'py, PyAny>>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyAny>)> {
        let m = Measurement {
            t,
            head_position,
            head_axis,
            psi: &psi,
            terrain: terrain.as_ref().map(terrain_of).transpose()?,
            head_frame: head_frame.as_ref().map(frame_of).transpose()?,
            scans: scans.as_deref(),
        };
        let (status, _) = self
            .session
            .step(&m, &mut self.psi_dot)
            .map_err(|r| controller_error(py, r))?;
        let status = pythonize::pythonize(py, &status).map_err(refused)?;
        Ok((PyArray1::from_slice(py, &self.psi_dot), status))
    }

    /// Give the controller a new terrain estimate `{"p_front": .., "theta_front": ..}`.
    fn set_terrain(&mut self, py: Python<'_>, terrain: Bound<'_, PyAny>) -> PyResult<()> {
        let terrain = terrain_of(&terrain)?;
        self.session
            .set_terrain(terrain)
            .map_err(|r| controller_error(py, r))
    }

    /// The terrain in use: `{"p_front": [x, y, z], "theta_front": [roll, pitch, yaw]}`.
    #[getter]
    fn terrain<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        pythonize::pythonize(py, &self.session.terrain()).map_err(refused)
    }

    /// The joint count `2n - 1`.
    #[getter]
    fn joints(&self) -> usize {
        self.session.joints()
    }

    /// The control cycle `dt` [s] of the scenario's `[controller]`.
    #[getter]
    fn dt(&self) -> f64 {
        self.dt
    }

    /// The robot's name (its generated module).
    #[getter]
    fn robot(&self) -> &str {
        &self.robot
    }

    /// Whether the scenario has a range sensor (the controller then
    /// estimates the terrain from `scans`).
    #[getter]
    fn sensed(&self) -> bool {
        self.sensed
    }

    fn __repr__(&self) -> String {
        format!(
            "snakecross.Controller(robot {:?}, {} joints, dt {} s)",
            self.robot,
            self.session.joints(),
            self.dt
        )
    }
}

/// Every quantity of one configuration of a robot, from its generated code:
/// `robot` a robot file, `state` a dict with the state file's keys
/// (docs/generator.md, "eval"). A dict from docs/model.md's symbols to
/// numpy arrays in each quantity's shape (a scalar a float, or None where
/// the configuration does not have it), and `config`, the configuration.
#[pyfunction]
fn eval<'py>(
    py: Python<'py>,
    robot: PathBuf,
    state: Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let file: snakecross::eval::StateFile = pythonize::depythonize(&state)
        .map_err(|e| SnakecrossError::new_err(format!("state: {e}")))?;
    let evaluation = snakecross::eval::evaluate(&robot, &file, "state").map_err(refused)?;
    let out = PyDict::new(py);
    let d = evaluation.dims;
    let config = PyDict::new(py);
    for (key, value) in [
        ("i_fe", d.n_f),
        ("i_re", evaluation.i_re),
        ("n_c", d.n_c),
        ("m_c", d.m_c),
        ("n_f", d.n_f),
        ("n_r", d.n_r),
    ] {
        config.set_item(key, value)?;
    }
    config.set_item("tail", d.r_len == 2)?;
    out.set_item("config", config)?;
    for q in &evaluation.quantities {
        match q.shape.as_slice() {
            [] => out.set_item(q.symbol, q.scalar())?,
            [_] => out.set_item(q.symbol, PyArray1::from_slice(py, &q.values))?,
            &[rows, cols] => {
                let flat = PyArray1::from_slice(py, &q.values);
                let matrix: Bound<'py, PyArray2<f64>> = flat.reshape([rows, cols])?;
                out.set_item(q.symbol, matrix)?
            }
            _ => unreachable!("quantities have at most two dimensions"),
        }
    }
    Ok(out)
}

/// The scenario resolved as `snakecross describe SCENARIO` prints it: its
/// robot's geometry, terrain, start, cycle, duration, faults and sensor.
#[pyfunction]
fn describe<'py>(py: Python<'py>, scenario: PathBuf) -> PyResult<Bound<'py, PyAny>> {
    let sc = snakecross::sim::scenario::Scenario::from_file(&scenario, &project_root(&scenario))
        .map_err(refused)?;
    pythonize::pythonize(py, &sc.describe()).map_err(refused)
}

/// The MJCF model of a build of the robot (`build`: a dict of
/// `snakecross::export::Build`'s fields: the robot file's geometry, the
/// build's masses and track, `figures` by name), on `terrain` (a dict
/// `{"p_front", "theta_front"}`, or None for the robot alone) with the head
/// at `head` = [x, y] and heading `heading`: the model the MuJoCo plant
/// simulates, as `snakecross export --mjcf` writes it.
#[pyfunction]
#[pyo3(signature = (build, terrain=None, head=[0.0, 0.0], heading=std::f64::consts::PI))]
fn mjcf(
    build: Bound<'_, PyAny>,
    terrain: Option<Bound<'_, PyAny>>,
    head: [f64; 2],
    heading: f64,
) -> PyResult<String> {
    let build: snakecross::export::Build = pythonize::depythonize(&build)
        .map_err(|e| SnakecrossError::new_err(format!("build: {e}")))?;
    let terrain = terrain
        .map(|t| pythonize::depythonize(&t))
        .transpose()
        .map_err(|e| SnakecrossError::new_err(format!("terrain: {e}")))?;
    let at = snakecross::export::Placement {
        terrain,
        head,
        heading,
    };
    Ok(snakecross::export::mjcf::document(&build, &at))
}

/// The robots this build has generated code for: (name, robot file) pairs.
#[pyfunction]
fn robots<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
    PyList::new(py, generated::ROBOTS.iter().copied())
}

#[pymodule]
#[pyo3(name = "_native")]
fn native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Controller>()?;
    m.add_function(wrap_pyfunction!(eval, m)?)?;
    m.add_function(wrap_pyfunction!(describe, m)?)?;
    m.add_function(wrap_pyfunction!(robots, m)?)?;
    m.add_function(wrap_pyfunction!(mjcf, m)?)?;
    m.add("SnakecrossError", m.py().get_type::<SnakecrossError>())?;
    m.add("ControllerError", m.py().get_type::<ControllerError>())?;
    Ok(())
}
