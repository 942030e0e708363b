//! Every quantity of docs/model.md §4 for one configuration, assembled from the
//! stages of [`crate::model`] with any [`Differentiator`].
//!
//! This is the one place the paper's equations are put together. The code
//! generator runs it on the tracing scalar; the reference AD runs it on `f64`
//! duals; finite differences run it on `f64`.

use crate::Real;
use crate::config::{Config, Dims};
use crate::differentiate::Differentiator;
use crate::geometry::Geometry;
use crate::model::{ConnectionPart, HeadPart, PlanarChain, WholeBodyFromRear};
use nalgebra::DMatrix;

/// The run-time inputs of every configuration (the eval command's state).
#[derive(Clone, Debug, PartialEq)]
pub struct StateOf<S> {
    /// Head `[x_h, y_h, theta_h]` on the front plane (straddling, flat).
    pub w_h: [S; 3],
    /// All `2n - 1` joint angles.
    pub psi: Vec<S>,
    pub p_front: [S; 3],
    /// `[roll, pitch, yaw]` of the front plane (1).
    pub theta_front: [S; 3],
    /// Redundancy constants `[d_d, d_r, g1, g2]` of (37)-(39).
    pub redundancy: [S; 4],
    /// Wheel `n_h` on the rear plane `[x_r, y_r, theta_r]` (head adaptive motion).
    pub w_r: [S; 3],
}

impl<S: Real> StateOf<S> {
    /// `[p_front, theta_front, d_d, d_r, g1, g2]`.
    pub fn terrain_params(&self) -> Vec<S> {
        let mut p = Vec::with_capacity(10);
        p.extend(self.p_front);
        p.extend(self.theta_front);
        p.extend(self.redundancy);
        p
    }
}

/// The quantities of a straddle, free-tail or flat configuration. Matrices a
/// configuration does not have are empty (0 rows or columns).
#[derive(Clone, Debug)]
pub struct BundleOf<S> {
    pub config: Config,
    pub dims: Dims,
    /// `r` (5)-(7): `[d_nc, a_phi_nc, l_phi_nc]`, 2 entries at the tail.
    pub r: Vec<S>,
    /// `H1`, `H2` (27): `H = [J; D]` split into its `w_f` and `psi_c` columns.
    pub h1: DMatrix<S>,
    pub h2: DMatrix<S>,
    /// `w_f` and `G1 = dw_f/dw_h`, `G2 = dw_f/dpsi_f` (28).
    pub w_f: [S; 3],
    pub g1: DMatrix<S>,
    pub g2: DMatrix<S>,
    /// `w_r` and `J_e1..3 = dw_r/d(w_h, psi_f, psi_c)` (22).
    pub w_r: [S; 3],
    pub je1: DMatrix<S>,
    pub je2: DMatrix<S>,
    pub je3: DMatrix<S>,
    /// Wheel constraints `A1 w_h_dot = B1 psi_f_dot` (20), `A2 w_r_dot = B2 psi_r_dot` (21).
    pub a1: DMatrix<S>,
    pub b1: DMatrix<S>,
    pub a2: DMatrix<S>,
    pub b2: DMatrix<S>,
    /// `eta = dV/dpsi_c` (40).
    pub eta: Vec<S>,
    /// Heights `d_i` of the connection wheels above the rear plane (2).
    pub d: Vec<S>,
    /// `J_d = dd/dq_c` split as `H1`, `H2` are: its `w_f` columns (`n_c` × 3)
    /// and its `psi_c` columns (`n_c` × `m_c`). The corner floor's row.
    pub jd1: DMatrix<S>,
    pub jd2: DMatrix<S>,
    /// The connection wheels' centres (`n_c` × 3) and the yaw joints between
    /// consecutive ones (`n_c - 1` × 3), world `[x, y, z]`: the chain's
    /// polyline, where it crosses the edge. `Jm1`, `Jm2`: the joints' heights'
    /// gradient in `w_f` and `psi_c` (the wheels' is `J_d`).
    pub c_p: DMatrix<S>,
    pub c_m: DMatrix<S>,
    pub jm1: DMatrix<S>,
    pub jm2: DMatrix<S>,
    /// `d_e` (14).
    pub d_e: S,
    /// `V` (39).
    pub v: S,
}

/// The quantities of the head adaptive motion.
#[derive(Clone, Debug)]
pub struct HeadBundleOf<S> {
    pub n_h: usize,
    /// `r_h = [d_1, a_phi_1, l_phi_0]` against the front plane.
    pub r_h: [S; 3],
    /// `J_h = dr_h / d(psi_1 .. psi_2nh)`.
    pub j_h: DMatrix<S>,
    /// Heights of wheels `1..=n_h` above the rear plane.
    pub d: Vec<S>,
    /// `V` over joints `1..=2 n_h` and the inner wheels `2..n_h`, and its gradient.
    pub v: S,
    pub eta: Vec<S>,
    /// The head's height above the rear plane (the centre line's, so `r_w`
    /// when it rests on it) and its gradient over joints `1..=2 n_h`.
    pub z: S,
    pub j_z: Vec<S>,
}

/// The statics of the robot at a pose: its centre of mass with the Jacobian
/// in `[w_h, psi]` (the head on the plane of `p_front`, `theta_front`), and
/// every wheel pair's axle centre and axle direction (toward the left wheel).
#[derive(Clone, Debug)]
pub struct StaticsOf<S> {
    pub com: [S; 3],
    /// `d com / d w_h` (3 × 3) and `d com / d psi` (3 × (2n - 1)).
    pub com_w_h: DMatrix<S>,
    pub com_psi: DMatrix<S>,
    /// Axle centres and axles, one column per wheel pair (3 × n).
    pub wheels: DMatrix<S>,
    pub axles: DMatrix<S>,
}

/// The statics at `state` (its `w_h`, `psi`, and the plane in `p_front`, `theta_front`).
pub fn statics<S: Real, D: Differentiator<S>>(
    g: &Geometry,
    state: &StateOf<S>,
    diff: &D,
) -> StaticsOf<S> {
    let mut x = state.w_h.to_vec();
    x.extend(&state.psi);
    let mut p = state.p_front.to_vec();
    p.extend(state.theta_front);
    let (v, j) = diff.jacobian(&crate::model::WholeBody { geometry: g }, &x, &p);
    statics_of(g, &v, &j)
}

/// The statics with wheel `n_h` at `state.w_r` on the rear plane (its
/// `psi`), as the head adaptive motion holds the robot: `com_w_h` is then
/// `d com / d w_r`.
pub fn statics_from_rear<S: Real, D: Differentiator<S>>(
    g: &Geometry,
    n_h: usize,
    state: &StateOf<S>,
    diff: &D,
) -> StaticsOf<S> {
    let mut x = state.w_r.to_vec();
    x.extend(&state.psi);
    let (v, j) = diff.jacobian(&WholeBodyFromRear { geometry: g, n_h }, &x, &[]);
    statics_of(g, &v, &j)
}

/// [`StaticsOf`] from the values and the Jacobian of a whole body's outputs.
fn statics_of<S: Real>(g: &Geometry, v: &[S], j: &DMatrix<S>) -> StaticsOf<S> {
    let n = g.wheels;
    let columns = |at: usize| DMatrix::from_fn(3, n, |i, k| v[at + 3 * k + i]);
    StaticsOf {
        com: [v[0], v[1], v[2]],
        com_w_h: rows(j, 0, 3).columns(0, 3).into_owned(),
        com_psi: rows(j, 0, 3).columns(3, g.joints()).into_owned(),
        wheels: columns(3),
        axles: columns(3 + 3 * n),
    }
}

fn rows<S: Real>(m: &DMatrix<S>, first: usize, count: usize) -> DMatrix<S> {
    m.rows(first, count).into_owned()
}

fn cols<S: Real>(m: &DMatrix<S>, first: usize, count: usize) -> DMatrix<S> {
    m.columns(first, count).into_owned()
}

/// Wheel constraint rows for a planar chain (19): for wheel `i` at `(x, y)`
/// with attitude `theta`, `x_dot sin(theta) - y_dot cos(theta) = 0`, written
/// `A w_dot = B psi_dot` with the start-pose columns in `A` and minus the
/// joint columns in `B`.
fn wheel_constraints<S: Real>(
    values: &[S],
    jac: &DMatrix<S>,
    wheels: usize,
) -> (DMatrix<S>, DMatrix<S>) {
    let mut a = DMatrix::from_element(wheels, 3, S::zero());
    let mut b = DMatrix::from_element(wheels, wheels, S::zero());
    for i in 0..wheels {
        let (s, c) = values[3 * i + 2].sin_cos();
        for col in 0..3 + wheels {
            let v = jac[(3 * i, col)] * s - jac[(3 * i + 1, col)] * c;
            if col < 3 {
                a[(i, col)] = v;
            } else {
                b[(i, col - 3)] = -v;
            }
        }
    }
    (a, b)
}

/// Select the 0-based entries of `psi` for 1-based joint numbers.
fn joints<S: Real>(psi: &[S], numbers: impl Iterator<Item = usize>) -> Vec<S> {
    numbers.map(|j| psi[j - 1]).collect()
}

/// Assemble every quantity of configuration `config` at `state`.
pub fn bundle<S: Real, D: Differentiator<S>>(
    g: &Geometry,
    config: Config,
    state: &StateOf<S>,
    diff: &D,
) -> BundleOf<S> {
    let n = g.wheels;
    let dims = config.dims(n);
    let empty = || DMatrix::from_element(0, 0, S::zero());
    let zero = S::zero();

    // Front-plane part: wheels 1..=n_f from the head (19)-(20), w_f and G (28).
    let psi_f = joints(&state.psi, config.front_joints(n));
    let mut x = state.w_h.to_vec();
    x.extend(&psi_f);
    let front = PlanarChain {
        geometry: g,
        first_link: 1,
        wheels: dims.n_f,
    };
    let (fv, fj) = diff.jacobian(&front, &x, &[]);
    let (a1, b1) = wheel_constraints(&fv, &fj, dims.n_f);
    let last = 3 * (dims.n_f - 1);
    let w_f = [fv[last], fv[last + 1], fv[last + 2]];
    let g_all = rows(&fj, last, 3);
    let g1 = cols(&g_all, 0, 3);
    let g2 = cols(&g_all, 3, dims.n_f);

    let mut out = BundleOf {
        config,
        dims,
        r: Vec::new(),
        h1: empty(),
        h2: empty(),
        w_f,
        g1,
        g2,
        w_r: [zero; 3],
        je1: empty(),
        je2: empty(),
        je3: empty(),
        a1,
        b1,
        a2: empty(),
        b2: empty(),
        eta: Vec::new(),
        d: Vec::new(),
        jd1: empty(),
        jd2: empty(),
        c_p: empty(),
        c_m: empty(),
        jm1: empty(),
        jm2: empty(),
        d_e: zero,
        v: zero,
    };
    if config == Config::Flat {
        return out;
    }

    let assembly = Assembly {
        g,
        config,
        state,
        diff,
    };
    assembly.connection_part(&mut out);
    out
}

/// What assembling a configuration's bundle reads.
struct Assembly<'a, S, D> {
    g: &'a Geometry,
    config: Config,
    state: &'a StateOf<S>,
    diff: &'a D,
}

impl<S: Real, D: Differentiator<S>> Assembly<'_, S, D> {
    /// The connection part's quantities into `out`, whose front-plane part is
    /// filled: r, J, D (9)-(11), w_r and J_e (22), d_e (14), V and eta
    /// (37)-(40), then the rear-plane part from w_r (21).
    fn connection_part(&self, out: &mut BundleOf<S>) {
        let (g, config, state, diff) = (self.g, self.config, self.state, self.diff);
        let n = g.wheels;
        let dims = out.dims;
        let zero = S::zero();
        let w_f = out.w_f;
        let i_fe = dims.n_f;
        let conn = ConnectionPart {
            geometry: g,
            i_fe,
            last: if dims.r_len == 0 { n } else { config.i_re(n) },
            grounded: dims.r_len > 0,
        };
        let mut x = w_f.to_vec();
        x.extend(joints(&state.psi, config.connection_joints(n)));
        let (cv, cj) = diff.jacobian(&conn, &x, &state.terrain_params());
        let d_e_at = conn.d_e_at();
        out.d_e = cv[d_e_at];
        out.d = cv[d_e_at + 1..d_e_at + 1 + dims.n_c].to_vec();
        let jd = rows(&cj, d_e_at + 1, dims.n_c);
        out.jd1 = cols(&jd, 0, 3);
        out.jd2 = cols(&jd, 3, dims.m_c);
        let at = conn.points_at();
        let n_m = dims.n_c - 1;
        out.c_p = DMatrix::from_fn(dims.n_c, 3, |k, i| cv[at + 3 * k + i]);
        let at_m = at + 3 * dims.n_c;
        out.c_m = DMatrix::from_fn(n_m, 3, |k, i| cv[at_m + 3 * k + i]);
        out.jm1 = DMatrix::from_fn(n_m, 3, |k, c| cj[(at_m + 3 * k + 2, c)]);
        out.jm2 = DMatrix::from_fn(n_m, dims.m_c, |k, c| cj[(at_m + 3 * k + 2, 3 + c)]);
        out.v = cv[d_e_at + 1 + dims.n_c];
        let v_row = d_e_at + 1 + dims.n_c;
        out.eta = (0..dims.m_c).map(|k| cj[(v_row, 3 + k)]).collect();
        if dims.r_len == 0 {
            return;
        }
        out.r = cv[..dims.r_len].to_vec();
        let w_at = conn.w_r_at();
        out.w_r = [cv[w_at], cv[w_at + 1], cv[w_at + 2]];
        let dwr = rows(&cj, w_at, 3);
        // D = [sin theta_r, -cos theta_r, 0] dw_r/dq_c: the rear-end wheel's (8) as (10).
        let (s, c) = out.w_r[2].sin_cos();
        let mut h = DMatrix::from_element(dims.r_len + 1, 3 + dims.m_c, zero);
        for col in 0..3 + dims.m_c {
            for row in 0..dims.r_len {
                h[(row, col)] = cj[(row, col)];
            }
            h[(dims.r_len, col)] = dwr[(0, col)] * s - dwr[(1, col)] * c;
        }
        out.h1 = cols(&h, 0, 3);
        out.h2 = cols(&h, 3, dims.m_c);
        let dwr_dwf = cols(&dwr, 0, 3);
        out.je1 = &dwr_dwf * &out.g1;
        out.je2 = &dwr_dwf * &out.g2;
        out.je3 = cols(&dwr, 3, dims.m_c);

        self.rear_part(out);
    }

    /// Rear-plane part: wheels `i_re+1..=n` from `w_r` (21).
    fn rear_part(&self, out: &mut BundleOf<S>) {
        let (g, config) = (self.g, self.config);
        let n = g.wheels;
        let dims = out.dims;
        if dims.n_r > 0 {
            let rear = PlanarChain {
                geometry: g,
                first_link: 2 * config.i_re(n) + 1,
                wheels: dims.n_r,
            };
            let mut x = out.w_r.to_vec();
            x.extend(joints(&self.state.psi, config.rear_joints(n)));
            let (rv, rj) = self.diff.jacobian(&rear, &x, &[]);
            let (a2, b2) = wheel_constraints(&rv, &rj, dims.n_r);
            out.a2 = a2;
            out.b2 = b2;
        } else {
            out.a2 = DMatrix::from_element(0, 3, S::zero());
            out.b2 = DMatrix::from_element(0, 0, S::zero());
        }
    }
}

/// Assemble the head adaptive motion's quantities for `n_h` at `state`.
pub fn head_bundle<S: Real, D: Differentiator<S>>(
    g: &Geometry,
    n_h: usize,
    state: &StateOf<S>,
    diff: &D,
) -> HeadBundleOf<S> {
    let head = HeadPart { geometry: g, n_h };
    let x = state.psi[..2 * n_h].to_vec();
    let mut p = state.w_r.to_vec();
    p.extend(state.terrain_params());
    let (hv, hj) = diff.jacobian(&head, &x, &p);
    HeadBundleOf {
        n_h,
        r_h: [hv[0], hv[1], hv[2]],
        j_h: rows(&hj, 0, 3),
        d: hv[3..3 + n_h].to_vec(),
        v: hv[3 + n_h],
        eta: (0..2 * n_h).map(|k| hj[(3 + n_h, k)]).collect(),
        z: hv[4 + n_h],
        j_z: (0..2 * n_h).map(|k| hj[(4 + n_h, k)]).collect(),
    }
}
