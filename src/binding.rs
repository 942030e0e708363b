//! The controller of any generated robot behind one type, for bindings to
//! other languages (the Python package in `python/`): the robot's sizes are
//! const generics in Rust, a run-time value there.
//!
//! A [`Binding`] is a protocol [`Session`]: a measurement given to it takes
//! the same path as a line of `snakecross serve`, so the two answer alike
//! bit for bit.

use crate::estimating::Estimating;
use crate::protocol::{Input, Refusal, Scan, Session};
use crate::setup::{Setup, visit_robot};
use controller::{Controller, Status, Terrain};
use kinematics::RobotKinematics;
use kinematics::interface::RobotVisitor;

/// One measurement with its joint angles as a slice (checked against the robot).
#[derive(Clone, Copy, Debug)]
pub struct Measurement<'a> {
    pub t: f64,
    pub head_position: [f64; 3],
    pub head_axis: [f64; 3],
    pub psi: &'a [f64],
    pub terrain: Option<Terrain>,
    pub head_frame: Option<[f64; 9]>,
    pub scans: Option<&'a [Scan]>,
}

/// A controller session of some robot.
pub trait Binding: Send + Sync {
    /// The robot's joint count `2n - 1`.
    fn joints(&self) -> usize;
    /// Answer `m` (as [`Session::step`]), the joint rates into `psi_dot`
    /// (of [`Binding::joints`] entries); the status and, where the session
    /// estimates it, the terrain in use.
    fn step(
        &mut self,
        m: &Measurement<'_>,
        psi_dot: &mut [f64],
    ) -> Result<(Status, Option<Terrain>), Refusal>;
    /// The terrain the controller uses.
    fn terrain(&self) -> Terrain;
    /// Give the controller a terrain estimate.
    fn set_terrain(&mut self, terrain: Terrain) -> Result<(), Refusal>;
}

impl<R, const N: usize, const NJ: usize, const MC: usize> Binding for Session<R, N, NJ, MC>
where
    R: RobotKinematics<N, NJ, MC> + Send + Sync,
{
    fn joints(&self) -> usize {
        NJ
    }

    fn step(
        &mut self,
        m: &Measurement<'_>,
        psi_dot: &mut [f64],
    ) -> Result<(Status, Option<Terrain>), Refusal> {
        let psi: [f64; NJ] = m.psi.try_into().map_err(|_| Refusal {
            kind: "json",
            code: "schema",
            message: format!("`psi` has {} angles, the robot {NJ} joints", m.psi.len()),
        })?;
        if psi_dot.len() != NJ {
            return Err(Refusal {
                kind: "json",
                code: "schema",
                message: format!(
                    "room for {} rates, the robot has {NJ} joints",
                    psi_dot.len()
                ),
            });
        }
        let input = Input {
            t: m.t,
            head_position: m.head_position,
            head_axis: m.head_axis,
            psi,
            terrain: m.terrain,
            head_frame: m.head_frame,
            scans: m.scans,
        };
        let reply = Session::step(self, &input)?;
        psi_dot.copy_from_slice(&reply.command.psi_dot);
        Ok((reply.command.status, reply.terrain))
    }

    fn terrain(&self) -> Terrain {
        *self.controller().terrain()
    }

    fn set_terrain(&mut self, terrain: Terrain) -> Result<(), Refusal> {
        Session::set_terrain(self, terrain)
    }
}

/// The session `snakecross serve` would answer for `setup`'s scenario.
pub fn binding(setup: &Setup) -> anyhow::Result<Box<dyn Binding>> {
    struct Build<'a>(&'a Setup);
    impl RobotVisitor for Build<'_> {
        type Output = anyhow::Result<Box<dyn Binding>>;
        fn visit<
            const N: usize,
            const NJ: usize,
            const MC: usize,
            R: RobotKinematics<N, NJ, MC> + Clone + Send + Sync + 'static,
        >(
            self,
            robot: &R,
        ) -> Self::Output {
            let s = self.0;
            let ctl = Controller::<_, N, NJ, MC>::new(robot.clone(), s.params, s.told())?;
            Ok(match &s.sensor {
                Some(sensor) => Box::new(Session::with_sensor(
                    ctl,
                    Estimating::new(sensor, s.told()),
                    s.geometry.clone(),
                )),
                None => Box::new(Session::new(ctl)),
            })
        }
    }
    visit_robot(setup, Build(setup))?
}
