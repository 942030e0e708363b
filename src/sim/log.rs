//! The per-cycle log: one CSV row per control cycle, SI units in the column
//! names. Written to a temporary name and renamed when complete.

use controller::record::Cells;
use controller::{Measurement, Phase, Status};
use std::io::Write;
use std::path::{Path, PathBuf};

/// One control cycle: the controller's status, what the plant measured,
/// the command, and the plant's own state.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub t: f64,
    pub status: Status,
    pub measurement: Sensed,
    /// The joint rates commanded \[rad/s\].
    pub command: Vec<f64>,
    pub plant: PlantState,
    /// The terrain the controller used this cycle where it differs from the
    /// true one by more than a given error: a run with a range sensor
    /// (`None`: the scenario's own `[terrain]`, plus any `[faults]` error).
    /// Head tracking is measured in its axes. Not in `log.csv`.
    pub terrain_in_use: Option<controller::Terrain>,
}

/// What the plant measured this cycle, before any fault: the true head
/// pose and joint angles.
#[derive(Clone, Debug, PartialEq)]
pub struct Sensed {
    pub head_position: [f64; 3],
    /// The head link's frame `R_1`, row-major.
    pub head_frame: [f64; 9],
    pub psi: Vec<f64>,
}

/// The plant over the cycle after the command.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantState {
    /// Smallest clearance of the body and the link it is on.
    pub min_clearance: f64,
    pub clearance_link: usize,
    /// Residual of the wheel constraints \[m/s\].
    pub skid: f64,
    /// Wheels on the ground (index 0 is wheel 1).
    pub grounded: Vec<bool>,
    /// A joint reached its mechanical stop.
    pub joint_stop: bool,
    /// Normal load on each wheel, left then right of each pair, wheel pair 1
    /// first \[N\]; NaN where the plant does not know it.
    pub loads: Vec<f64>,
    /// Links whose housing touched the terrain during the cycle (index 0 is
    /// link 1); empty where the plant does not model housings.
    pub housing: Vec<bool>,
    /// The robot tipped over the edge of its support during the cycle.
    pub tipped: bool,
}

impl Row {
    /// A row of a robot with `joints` joints, every value zero.
    pub fn blank(joints: usize) -> Row {
        Row {
            t: 0.0,
            status: Status::new(Phase::Approach),
            measurement: Sensed {
                head_position: [0.0; 3],
                head_frame: [0.0; 9],
                psi: vec![0.0; joints],
            },
            command: vec![0.0; joints],
            terrain_in_use: None,
            plant: PlantState {
                min_clearance: 0.0,
                clearance_link: 0,
                skid: 0.0,
                grounded: Vec::new(),
                joint_stop: false,
                loads: vec![f64::NAN; 2 * joints.div_ceil(2)],
                housing: Vec::new(),
                tipped: false,
            },
        }
    }

    /// The measurement the plant gave at this cycle (head pose from the logged
    /// plant frame, joint angles), as a controller takes it.
    ///
    /// # Panics
    /// If the row does not have `NJ` joint angles.
    pub fn as_measurement<const NJ: usize>(&self) -> Measurement<NJ> {
        let f = &self.measurement.head_frame;
        Measurement {
            t: self.t,
            head_position: self.measurement.head_position,
            head_axis: [f[0], f[3], f[6]],
            psi: self
                .measurement
                .psi
                .as_slice()
                .try_into()
                .expect("a row of this robot's joints"),
        }
    }
}

/// Cells reading into and writing from one part of a row.
type ReadCells = fn(&mut Row, &mut dyn Iterator<Item = &str>) -> Option<()>;
type WriteCells = fn(&Row, &mut Vec<String>);

/// A group of columns: their names, and how a row's values go out and come back.
struct Group {
    names: Vec<String>,
    write: WriteCells,
    read: ReadCells,
}

fn group(names: Vec<String>, write: WriteCells, read: ReadCells) -> Group {
    Group { names, write, read }
}

fn named(names: &[&str]) -> Vec<String> {
    names.iter().map(|n| n.to_string()).collect()
}

/// The columns of a log of a robot with `joints` joints: the one table the
/// header, the writer and the reader follow.
fn columns(joints: usize) -> [Group; 8] {
    [
        group(
            vec!["t_s".into()],
            |r, f| on_grid(r.t).write(f),
            |r, c| r.t.read(c),
        ),
        group(
            named(Status::COLUMNS),
            |r, f| r.status.write_cells(f),
            |r, c| r.status.read_cells(c),
        ),
        group(
            named(&["head_x_m", "head_y_m", "head_z_m"]),
            |r, f| r.measurement.head_position.write(f),
            |r, c| r.measurement.head_position.read(c),
        ),
        group(
            (0..9).map(|k| format!("R1_{}{}", k / 3, k % 3)).collect(),
            |r, f| r.measurement.head_frame.write(f),
            |r, c| r.measurement.head_frame.read(c),
        ),
        group(
            (1..=joints).map(|j| format!("psi_{j}_rad")).collect(),
            |r, f| r.measurement.psi.iter().for_each(|x| x.write(f)),
            |r, c| r.measurement.psi.iter_mut().try_for_each(|x| x.read(c)),
        ),
        group(
            (1..=joints).map(|j| format!("psi_dot_{j}_rad_s")).collect(),
            |r, f| r.command.iter().for_each(|x| x.write(f)),
            |r, c| r.command.iter_mut().try_for_each(|x| x.read(c)),
        ),
        group(
            named(&[
                "min_clearance_m",
                "clearance_link",
                "skid_m_s",
                "grounded",
                "joint_stop",
                "housing",
                "tipped",
            ]),
            |r, f| r.plant.write(f),
            |r, c| r.plant.read(c),
        ),
        group(
            (1..=joints.div_ceil(2))
                .flat_map(|k| [format!("load_{k}l_n"), format!("load_{k}r_n")])
                .collect(),
            |r, f| r.plant.loads.iter().for_each(|x| write_known(*x, f)),
            |r, c| r.plant.loads.iter_mut().try_for_each(|x| read_known(x, c)),
        ),
    ]
}

/// A time as it is on the cycle grid: `cycle * dt` carries rounding
/// (483 * 0.2 = 96.60000000000001); to a nanosecond it reads 96.6.
pub fn on_grid(t: f64) -> f64 {
    (t * 1e9).round() / 1e9
}

/// A value the plant may not know: empty where it is NaN.
fn write_known(x: f64, out: &mut Vec<String>) {
    if x.is_nan() {
        out.push(String::new());
    } else {
        x.write(out);
    }
}

fn read_known(x: &mut f64, cells: &mut dyn Iterator<Item = &str>) -> Option<()> {
    match cells.next()? {
        "" => *x = f64::NAN,
        text => *x = text.parse().ok()?,
    }
    Some(())
}

/// Flags as one cell: a letter, then `1` or `0` per flag (the letter keeps
/// spreadsheets from reading it as a number).
fn write_flags(letter: char, flags: &[bool], out: &mut Vec<String>) {
    let digits = flags.iter().map(|&g| if g { '1' } else { '0' });
    out.push(std::iter::once(letter).chain(digits).collect());
}

fn read_flags(letter: char, cells: &mut dyn Iterator<Item = &str>) -> Option<Vec<bool>> {
    let digits = cells.next()?.strip_prefix(letter)?;
    Some(digits.chars().map(|c| c == '1').collect())
}

/// The plant's scalar columns; grounded wheels (`w...`) and housings
/// touching the terrain (`h...`) one flag cell each.
impl Cells for PlantState {
    fn write(&self, out: &mut Vec<String>) {
        self.min_clearance.write(out);
        self.clearance_link.write(out);
        self.skid.write(out);
        write_flags('w', &self.grounded, out);
        self.joint_stop.write(out);
        write_flags('h', &self.housing, out);
        self.tipped.write(out);
    }
    fn read(&mut self, cells: &mut dyn Iterator<Item = &str>) -> Option<()> {
        self.min_clearance.read(cells)?;
        self.clearance_link.read(cells)?;
        self.skid.read(cells)?;
        self.grounded = read_flags('w', cells)?;
        self.joint_stop.read(cells)?;
        self.housing = read_flags('h', cells)?;
        self.tipped.read(cells)
    }
}

/// Column names, in order.
pub fn header(joints: usize) -> Vec<String> {
    columns(joints).into_iter().flat_map(|g| g.names).collect()
}

impl Row {
    /// The row's cells, in the order of [`header`].
    pub fn to_csv(&self) -> String {
        let mut cells = Vec::new();
        for g in columns(self.command.len()) {
            (g.write)(self, &mut cells);
        }
        cells.join(",")
    }

    /// Parse a row written by [`Row::to_csv`] for a robot with `joints` joints.
    pub fn from_csv(line: &str, joints: usize) -> Option<Row> {
        let groups = columns(joints);
        let cells: Vec<&str> = line.split(',').collect();
        if cells.len() != groups.iter().map(|g| g.names.len()).sum::<usize>() {
            return None;
        }
        let mut row = Row::blank(joints);
        let mut it = cells.into_iter();
        for g in groups {
            (g.read)(&mut row, &mut it)?;
        }
        Some(row)
    }
}

/// The last line of a complete log.
pub const END_MARK: &str = "# end: complete";

/// Streams rows to `<path>.partial` and renames it to `path` when finished, so
/// an interrupted run never leaves a file that looks complete.
pub struct LogWriter {
    partial: PathBuf,
    path: PathBuf,
    out: std::io::BufWriter<std::fs::File>,
}

impl LogWriter {
    pub fn create(path: &Path, joints: usize) -> std::io::Result<LogWriter> {
        let partial = path.with_extension("csv.partial");
        let mut out = std::io::BufWriter::new(std::fs::File::create(&partial)?);
        writeln!(out, "{}", header(joints).join(","))?;
        Ok(LogWriter {
            partial,
            path: path.to_path_buf(),
            out,
        })
    }

    pub fn write(&mut self, row: &Row) -> std::io::Result<()> {
        writeln!(self.out, "{}", row.to_csv())
    }

    /// Write the final line (`# end: <how>`), flush, and move into place.
    pub fn finish(mut self, how: &str) -> std::io::Result<()> {
        writeln!(self.out, "# end: {how}")?;
        self.out.flush()?;
        drop(self.out);
        std::fs::rename(&self.partial, &self.path)
    }
}

/// Read a log; returns the rows and the final `# end:` line if present.
pub fn read(path: &Path, joints: usize) -> std::io::Result<(Vec<Row>, Option<String>)> {
    let text = std::fs::read_to_string(path)?;
    let mut rows = Vec::new();
    let mut end = None;
    for line in text.lines().skip(1) {
        if line.starts_with("# end:") {
            end = Some(line.to_string());
        } else if let Some(r) = Row::from_csv(line, joints) {
            rows.push(r);
        }
    }
    Ok((rows, end))
}

/// Write a whole file under a temporary name and rename it into place, so a
/// reader never sees a half-written file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = path.with_extension("partial");
    std::fs::write(&tmp, bytes)?;
    std::fs::rename(&tmp, path)
}
