//! The kinematics of the paper, written once over any `Real` scalar.
//!
//! Each part of the robot is a [`StageFn`]: a vector function of its
//! differentiated inputs `x` with parameters `p` that are not differentiated
//! (terrain, redundancy constants). The same code runs on `f64` (finite
//! differences, simulation), on num-dual's duals (run-time AD, the reference)
//! and on duals over the code generator's tracing scalar (code generation).

use crate::Real;
use crate::frames::{FrontPlane, angle_to_plane, c, post_pitch, post_yaw, rot_z};
use crate::geometry::Geometry;
use nalgebra::{Matrix3, Vector3};

/// A vector function of differentiated inputs `x` and constant parameters `p`.
pub trait StageFn {
    /// Number of outputs.
    fn outputs(&self) -> usize;
    fn eval<T: Real>(&self, x: &[T], p: &[T]) -> Vec<T>;
}

/// Redundancy constants of (37)-(39), in the order of the parameter vector.
pub const REDUNDANCY_PARAMS: [&str; 4] = ["d_d", "d_r", "g1", "g2"];

/// A planar chain of wheels on one plane (Fig. 7): from a start pose
/// `[x, y, phi]` (phi the attitude of link `first_link`), each yaw joint in
/// `x[3..]` bends the chain between the two links that lead to the next wheel;
/// pitch joints are held at zero. Output per wheel: `[x, y, theta]`, with
/// `theta` the attitude of the link behind the wheel.
///
/// Front-plane part: start at the head (`first_link = 1`, joints 1, 3, ..).
/// Rear-plane part: start at `w_r` (`first_link = 2 i_re + 1`).
pub struct PlanarChain<'g> {
    pub geometry: &'g Geometry,
    pub first_link: usize,
    pub wheels: usize,
}

impl StageFn for PlanarChain<'_> {
    fn outputs(&self) -> usize {
        3 * self.wheels
    }
    fn eval<T: Real>(&self, x: &[T], _p: &[T]) -> Vec<T> {
        debug_assert_eq!(x.len(), 3 + self.wheels);
        let (mut px, mut py, mut phi) = (x[0], x[1], x[2]);
        let mut out = Vec::with_capacity(3 * self.wheels);
        for k in 0..self.wheels {
            let link = self.first_link + 2 * k;
            let (s, co) = phi.sin_cos();
            px += co * self.geometry.link(link);
            py += s * self.geometry.link(link);
            phi += x[3 + k];
            let (s, co) = phi.sin_cos();
            px += co * self.geometry.link(link + 1);
            py += s * self.geometry.link(link + 1);
            out.extend([px, py, phi]);
        }
        out
    }
}

/// One wheel of a 3-D chain: position `c_p_i` of its axle centre, axle
/// direction `a_i` (toward the left wheel), and the rearward vector `l_i` of
/// the link behind it (`None` for the tail wheel).
#[derive(Clone, Copy, Debug)]
pub struct ChainWheel<T: Real> {
    pub p: Vector3<T>,
    pub axle: Vector3<T>,
    pub behind: Option<Vector3<T>>,
    /// Rearward vector of the link that gives the wheel's attitude
    /// (link `2k + 1`, or link `2n` for the tail).
    pub attitude_link: Vector3<T>,
}

/// The connection part in 3-D (Fig. 4): from wheel `i_fe` resting on the front
/// plane at `w_f`, through joints `2 i_fe ..`, to wheel `last` (`i_re`, or the tail).
pub fn connection_chain<T: Real>(
    g: &Geometry,
    plane: &FrontPlane<T>,
    i_fe: usize,
    last: usize,
    w_f: [T; 3],
    psi_c: &[T],
) -> Vec<ChainWheel<T>> {
    let n = g.wheels;
    let mut p = plane.point(w_f[0], w_f[1], c(g.wheel_radius));
    let mut r: Matrix3<T> = plane.rotation * rot_z(w_f[2]);
    let joint = |j: usize| psi_c[j - 2 * i_fe];
    let mut wheels = Vec::with_capacity(last + 1 - i_fe);
    for k in i_fe..=last {
        // r is R_{2k}, the frame of the link in front of wheel k.
        let axle = -r.column(1).into_owned();
        if k == n {
            wheels.push(ChainWheel {
                p,
                axle,
                behind: None,
                attitude_link: r.column(0).into_owned(),
            });
            break;
        }
        let r_behind = post_pitch(&r, joint(2 * k));
        let e = r_behind.column(0).into_owned();
        wheels.push(ChainWheel {
            p,
            axle,
            behind: Some(e),
            attitude_link: e,
        });
        if k < last {
            p += e * c::<T>(g.link(2 * k + 1));
            r = post_yaw(&r_behind, joint(2 * k + 1));
            p += r.column(0) * c::<T>(g.link(2 * k + 2));
        }
    }
    wheels
}

/// `V` of (37)-(39): joint-limit term over the connection joints and lifting
/// term over the lifted connection wheels `d` (`V2 = 0` when there are none).
pub fn evaluation_function<T: Real>(g: &Geometry, psi_c: &[T], lifted: &[T], p: &[T]) -> T {
    let (d_d, d_r, g1, g2) = (p[0], p[1], p[2], p[3]);
    let lim2 = g.joint_limit * g.joint_limit;
    let mut v1 = T::zero();
    for &q in psi_c {
        v1 += (c::<T>(lim2) - q * q) / lim2;
    }
    v1 /= psi_c.len() as f64;
    let mut v2 = T::zero();
    if !lifted.is_empty() {
        for &di in lifted {
            let e = di - d_d;
            v2 += (d_r * d_r - e * e) / (d_r * d_r);
        }
        v2 /= lifted.len() as f64;
    }
    (g1 * v1 + g2 * v2) / (g1 + g2)
}

/// Terrain and redundancy parameters, in the order stages expect them:
/// `p_front (3), theta_front (3), d_d, d_r, g1, g2`.
pub const TERRAIN_PARAMS: usize = 6;

/// Connection part of a straddle or free-tail configuration.
///
/// `x = [w_f (3), psi_c (m_c)]`, `p = [p_front, theta_front, d_d, d_r, g1, g2]`.
/// Outputs, in order: `r` (`r_len`), `w_r` (3, when a rear-end wheel exists),
/// `d_e`, `d_1 .. d_nc`, `V`, the wheel centres and the yaw joints between them.
pub struct ConnectionPart<'g> {
    pub geometry: &'g Geometry,
    pub i_fe: usize,
    /// Last wheel of the chain: `i_re`, or `n` for the free tail.
    pub last: usize,
    /// Whether `last` rests on the rear plane (false for the free tail).
    pub grounded: bool,
}

impl ConnectionPart<'_> {
    fn n_c(&self) -> usize {
        self.last + 1 - self.i_fe
    }
    /// Length of `r`.
    pub fn r_len(&self) -> usize {
        match (self.grounded, self.last == self.geometry.wheels) {
            (false, _) => 0,
            (true, true) => 2,
            (true, false) => 3,
        }
    }
    /// Index of `w_r` in the outputs.
    pub fn w_r_at(&self) -> usize {
        self.r_len()
    }
    /// Index of `d_e` in the outputs.
    pub fn d_e_at(&self) -> usize {
        self.r_len() + if self.grounded { 3 } else { 0 }
    }
    /// Index of the chain's points in the outputs: `n_c` wheel centres,
    /// then the `n_c - 1` yaw joints between them, `[x, y, z]` each.
    pub fn points_at(&self) -> usize {
        self.d_e_at() + 1 + self.n_c() + 1
    }
}

impl StageFn for ConnectionPart<'_> {
    fn outputs(&self) -> usize {
        self.points_at() + 3 * (2 * self.n_c() - 1)
    }
    fn eval<T: Real>(&self, x: &[T], p: &[T]) -> Vec<T> {
        let g = self.geometry;
        let plane = FrontPlane::new([p[0], p[1], p[2]], [p[3], p[4], p[5]]);
        let psi_c = &x[3..];
        let wheels = connection_chain(g, &plane, self.i_fe, self.last, [x[0], x[1], x[2]], psi_c);
        // Rear plane: Sigma_r is the world frame, n_r = z, p_rear = 0 ((2)-(4)).
        let n_r = Vector3::new(T::zero(), T::zero(), T::one());
        let d: Vec<T> = wheels.iter().map(|w| w.p.z).collect();
        let mut out = Vec::with_capacity(self.outputs());
        let rear = wheels[wheels.len() - 1];
        if self.grounded {
            // r = [d_nc, a_phi_nc, l_phi_nc] (5)-(7); no l_phi at the tail.
            out.push(rear.p.z);
            out.push(angle_to_plane(&n_r, &rear.axle));
            if let Some(l) = rear.behind {
                out.push(angle_to_plane(&n_r, &l));
            }
            // w_r: the rear-end wheel projected on the rear plane.
            let e = rear.attitude_link;
            out.extend([rear.p.x, rear.p.y, T::angle(e.y, e.x)]);
        }
        out.push(plane.edge_distance(&wheels[1].p));
        out.extend(d.iter().copied());
        // (38) sums over the wheels between the connection part's two ends; with
        // no wheel left on the rear plane (36) the tail is lifted as well
        let lifted = if self.grounded {
            &d[1..d.len() - 1]
        } else {
            &d[1..]
        };
        out.push(evaluation_function(g, psi_c, lifted, &p[TERRAIN_PARAMS..]));
        // the chain's points: wheel centres, then the yaw joints between them
        for w in &wheels {
            out.extend([w.p.x, w.p.y, w.p.z]);
        }
        for (k, w) in (self.i_fe..).zip(&wheels[..wheels.len() - 1]) {
            let e = w.behind.unwrap_or(w.attitude_link);
            let m = w.p + e * c::<T>(g.link(2 * k + 1));
            out.extend([m.x, m.y, m.z]);
        }
        out
    }
}

/// Head adaptive motion (Fig. 5): wheel `n_h` rests on the rear plane at
/// `w_r` (link `2 n_h + 1` lies on it with frame `Rz(theta_r)`); the chain is
/// built forward to the head through joints `2 n_h .. 1`.
///
/// `x = psi_1 .. psi_{2 n_h}`, `p = [w_r (3), p_front, theta_front, d_d, d_r, g1, g2]`.
/// Outputs: `r_h = [d_1, a_phi_1, l_phi_0]` against the front plane, the
/// heights `d_1 .. d_nh` above the rear plane, `V` over these joints and wheels,
/// and the head's height above the rear plane.
pub struct HeadPart<'g> {
    pub geometry: &'g Geometry,
    pub n_h: usize,
}

/// Wheels `1..=n_h` (index 0 is wheel 1) and the head link vector `e_1`, built
/// backward from wheel `n_h` resting on the rear plane.
pub fn head_chain<T: Real>(
    g: &Geometry,
    n_h: usize,
    w_r: [T; 3],
    psi: &[T],
) -> (Vec<ChainWheel<T>>, Vector3<T>, Vector3<T>) {
    let mut p = Vector3::new(w_r[0], w_r[1], c(g.wheel_radius));
    let mut r: Matrix3<T> = rot_z(w_r[2]); // R_{2 n_h + 1}
    let mut wheels = Vec::with_capacity(n_h);
    for k in (1..=n_h).rev() {
        let behind = r.column(0).into_owned();
        let r_front = post_pitch(&r, -psi[2 * k - 1]); // R_{2k} = R_{2k+1} Ry(-psi_2k)
        wheels.push(ChainWheel {
            p,
            axle: -r_front.column(1).into_owned(),
            behind: Some(behind),
            attitude_link: behind,
        });
        p -= r_front.column(0) * c::<T>(g.link(2 * k));
        r = post_yaw(&r_front, -psi[2 * k - 2]); // R_{2k-1}
        p -= r.column(0) * c::<T>(g.link(2 * k - 1));
    }
    wheels.reverse();
    let e1 = r.column(0).into_owned();
    (wheels, p, e1)
}

impl StageFn for HeadPart<'_> {
    fn outputs(&self) -> usize {
        3 + self.n_h + 2
    }
    fn eval<T: Real>(&self, x: &[T], p: &[T]) -> Vec<T> {
        let g = self.geometry;
        let plane = FrontPlane::new([p[3], p[4], p[5]], [p[6], p[7], p[8]]);
        let (wheels, head, e1) = head_chain(g, self.n_h, [p[0], p[1], p[2]], x);
        let n_f = plane.normal();
        let w1 = &wheels[0];
        let mut out = vec![
            plane.height_of(&w1.p),
            angle_to_plane(&n_f, &w1.axle),
            angle_to_plane(&n_f, &e1),
        ];
        let d: Vec<T> = wheels.iter().map(|w| w.p.z).collect();
        out.extend(d.iter().copied());
        out.push(evaluation_function(
            g,
            x,
            &d[1..d.len() - 1],
            &p[3 + TERRAIN_PARAMS..],
        ));
        out.push(head.z);
        out
    }
}

/// The whole body from the head on a plane (`x = [w_h, psi]`, `w_h` in the
/// plane's axes, `p = [plane origin, plane roll, pitch, yaw]`): the centre
/// of mass, then every wheel pair's axle centre, then every axle (toward the
/// left wheel), the statics of the robot on its wheels need nothing else.
pub struct WholeBody<'g> {
    pub geometry: &'g Geometry,
}

impl StageFn for WholeBody<'_> {
    fn outputs(&self) -> usize {
        3 + 6 * self.geometry.wheels
    }
    fn eval<T: Real>(&self, x: &[T], p: &[T]) -> Vec<T> {
        let g = self.geometry;
        let plane = FrontPlane::new([p[0], p[1], p[2]], [p[3], p[4], p[5]]);
        let body = crate::body::from_head_on_plane(g, &plane, [x[0], x[1], x[2]], &x[3..]);
        whole_body_outputs(g, &body)
    }
}

/// The centre of mass, every axle centre, then every axle of `body`.
fn whole_body_outputs<T: Real>(g: &Geometry, body: &crate::body::Body<T>) -> Vec<T> {
    let com = crate::statics::centre_of_mass(g, body);
    let mut out: Vec<T> = com.iter().copied().collect();
    for k in 1..=g.wheels {
        out.extend(body.wheel(k).iter().copied());
    }
    for k in 1..=g.wheels {
        out.extend(body.axle(k).iter().copied());
    }
    out
}

/// The whole body from wheel `n_h` resting on the rear plane, as the head
/// adaptive motion holds it (`x = [w_r, psi]`, `w_r` that wheel's `[x, y]`
/// and the attitude of link `2 n_h + 1`, as [`HeadPart`] takes it; no
/// parameters): the same outputs as [`WholeBody`].
pub struct WholeBodyFromRear<'g> {
    pub geometry: &'g Geometry,
    pub n_h: usize,
}

impl StageFn for WholeBodyFromRear<'_> {
    fn outputs(&self) -> usize {
        3 + 6 * self.geometry.wheels
    }
    fn eval<T: Real>(&self, x: &[T], _p: &[T]) -> Vec<T> {
        let g = self.geometry;
        let wheel = Vector3::new(x[0], x[1], c(g.wheel_radius));
        let body = crate::body::from_wheel(g, self.n_h, wheel, rot_z(x[2]), &x[3..]);
        whole_body_outputs(g, &body)
    }
}
