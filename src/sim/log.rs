//! The per-cycle log: one CSV row per control cycle, SI units in the column
//! names. Written to a temporary name and renamed when complete.

use std::io::Write;
use std::path::{Path, PathBuf};

/// One control cycle.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Row {
    pub t: f64,
    pub phase: String,
    pub i_fe: usize,
    pub i_re: usize,
    pub front_transition: bool,
    pub switched: bool,
    pub w_h: [f64; 3],
    pub w_hd: [f64; 3],
    pub r: [f64; 3],
    pub r_d: [f64; 3],
    pub r_len: usize,
    pub r_h: [f64; 3],
    pub r_hd: [f64; 3],
    pub psi: Vec<f64>,
    pub psi_dot: Vec<f64>,
    /// True head position and head-link frame (row-major) of the plant.
    pub head: [f64; 3],
    pub r1: [f64; 9],
    pub min_clearance: f64,
    pub clearance_link: usize,
    pub sigma_min: f64,
    pub damping: f64,
    pub cond_a: f64,
    pub skid: f64,
    /// Grounded wheels during the cycle after the command, `1` per wheel on the ground.
    pub grounded: String,
    pub speed_limited: bool,
    pub angle_limited: bool,
    pub joint_stop: bool,
    pub degraded: bool,
    /// The head feedback's estimate \[m\] (`controller::Status::head_bias`).
    pub head_bias: f64,
}

impl Row {
    /// The measurement the plant gave at this cycle (head pose from the logged
    /// plant frame, joint angles), as a controller takes it.
    ///
    /// # Panics
    /// If the row does not have `NJ` joint angles.
    pub fn measurement<const NJ: usize>(&self) -> controller::Measurement<NJ> {
        controller::Measurement {
            t: self.t,
            head_position: self.head,
            head_axis: [self.r1[0], self.r1[3], self.r1[6]],
            psi: self
                .psi
                .as_slice()
                .try_into()
                .expect("a row of this robot's joints"),
        }
    }
}

/// Column names, in order.
pub fn header(joints: usize) -> Vec<String> {
    let mut h: Vec<String> = [
        "t_s",
        "phase",
        "i_fe",
        "i_re",
        "front_transition",
        "switched",
        "x_h_m",
        "y_h_m",
        "theta_h_rad",
        "x_hd_m",
        "y_hd_m",
        "theta_hd_rad",
        "r_d_m",
        "r_aphi_rad",
        "r_lphi_rad",
        "rd_d_m",
        "rd_aphi_rad",
        "rd_lphi_rad",
        "r_len",
        "rh_d1_m",
        "rh_aphi1_rad",
        "rh_lphi0_rad",
        "rhd_d1_m",
        "rhd_aphi1_rad",
        "rhd_lphi0_rad",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    h.extend((1..=joints).map(|j| format!("psi_{j}_rad")));
    h.extend((1..=joints).map(|j| format!("psi_dot_{j}_rad_s")));
    h.extend(["head_x_m", "head_y_m", "head_z_m"].map(String::from));
    h.extend((0..9).map(|k| format!("R1_{}{}", k / 3, k % 3)));
    h.extend(
        [
            "min_clearance_m",
            "clearance_link",
            "sigma_min",
            "damping",
            "cond_a",
            "skid_m_s",
            "grounded",
            "speed_limited",
            "angle_limited",
            "joint_stop",
            "degraded",
            "head_bias_m",
        ]
        .map(String::from),
    );
    h
}

fn b(x: bool) -> &'static str {
    if x { "1" } else { "0" }
}

impl Row {
    pub fn to_csv(&self) -> String {
        let mut f: Vec<String> = vec![
            format!("{}", self.t),
            self.phase.clone(),
            self.i_fe.to_string(),
            self.i_re.to_string(),
            b(self.front_transition).into(),
            b(self.switched).into(),
        ];
        let nums = |v: &[f64]| v.iter().map(|x| format!("{x}")).collect::<Vec<_>>();
        f.extend(nums(&self.w_h));
        f.extend(nums(&self.w_hd));
        f.extend(nums(&self.r));
        f.extend(nums(&self.r_d));
        f.push(self.r_len.to_string());
        f.extend(nums(&self.r_h));
        f.extend(nums(&self.r_hd));
        f.extend(nums(&self.psi));
        f.extend(nums(&self.psi_dot));
        f.extend(nums(&self.head));
        f.extend(nums(&self.r1));
        f.extend(nums(&[self.min_clearance]));
        f.push(self.clearance_link.to_string());
        f.extend(nums(&[
            self.sigma_min,
            self.damping,
            self.cond_a,
            self.skid,
        ]));
        f.push(format!("w{}", self.grounded));
        f.extend(
            [
                b(self.speed_limited),
                b(self.angle_limited),
                b(self.joint_stop),
                b(self.degraded),
            ]
            .map(String::from),
        );
        f.extend(nums(&[self.head_bias]));
        f.join(",")
    }

    /// Parse a row written by [`Row::to_csv`] for a robot with `joints` joints.
    pub fn from_csv(line: &str, joints: usize) -> Option<Row> {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != header(joints).len() {
            return None;
        }
        let num = |i: usize| f[i].parse::<f64>().ok();
        let arr3 = |i: usize| Some([num(i)?, num(i + 1)?, num(i + 2)?]);
        let int = |i: usize| f[i].parse::<usize>().ok();
        let flag = |i: usize| f[i] == "1";
        let mut k = 25;
        let psi: Option<Vec<f64>> = (0..joints).map(|j| num(k + j)).collect();
        k += joints;
        let psi_dot: Option<Vec<f64>> = (0..joints).map(|j| num(k + j)).collect();
        k += joints;
        let head = arr3(k)?;
        k += 3;
        let mut r1 = [0.0; 9];
        for (j, x) in r1.iter_mut().enumerate() {
            *x = num(k + j)?;
        }
        k += 9;
        Some(Row {
            t: num(0)?,
            phase: f[1].to_string(),
            i_fe: int(2)?,
            i_re: int(3)?,
            front_transition: flag(4),
            switched: flag(5),
            w_h: arr3(6)?,
            w_hd: arr3(9)?,
            r: arr3(12)?,
            r_d: arr3(15)?,
            r_len: int(18)?,
            r_h: arr3(19)?,
            r_hd: arr3(22)?,
            psi: psi?,
            psi_dot: psi_dot?,
            head,
            r1,
            min_clearance: num(k)?,
            clearance_link: int(k + 1)?,
            sigma_min: num(k + 2)?,
            damping: num(k + 3)?,
            cond_a: num(k + 4)?,
            skid: num(k + 5)?,
            grounded: f[k + 6].trim_start_matches('w').to_string(),
            speed_limited: flag(k + 7),
            angle_limited: flag(k + 8),
            joint_stop: flag(k + 9),
            degraded: flag(k + 10),
            head_bias: num(k + 11)?,
        })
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
