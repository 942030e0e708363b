//! Reaching a robot's generated code from its robot file: every command
//! that runs generated code goes through here, so a missing or stale
//! generated module is refused the same way everywhere.

use anyhow::{Result, anyhow, bail};
use kinematics::interface::RobotVisitor;
use kinematics::{Geometry, RobotKinematics};

/// Call `visitor` with the generated robot of `geometry` (read from
/// `robot_file`), refusing generated code made from another geometry.
/// Errors start with `context`, the file the user gave.
pub fn visit<V: RobotVisitor>(
    context: &str,
    robot_file: &str,
    geometry: &Geometry,
    visitor: V,
) -> Result<V::Output> {
    let checked = Checked {
        context,
        robot_file,
        geometry,
        visitor,
    };
    generated::visit(&geometry.name, checked).ok_or_else(|| {
        anyhow!(
            "{context}: no generated code for robot `{}`; generate it with `{}` and rebuild",
            geometry.name,
            codegen::robot::regenerate_command(robot_file)
        )
    })?
}

struct Checked<'a, V> {
    context: &'a str,
    robot_file: &'a str,
    geometry: &'a Geometry,
    visitor: V,
}

impl<V: RobotVisitor> RobotVisitor for Checked<'_, V> {
    type Output = Result<V::Output>;
    fn visit<
        const N: usize,
        const NJ: usize,
        const MC: usize,
        R: RobotKinematics<N, NJ, MC> + Clone + Send + Sync + 'static,
    >(
        self,
        robot: &R,
    ) -> Result<V::Output> {
        if robot.geometry() != self.geometry {
            bail!(
                "{}: the generated code for robot `{}` differs from {}; regenerate it with `{}` and rebuild",
                self.context,
                self.geometry.name,
                self.robot_file,
                codegen::robot::regenerate_command(self.robot_file)
            );
        }
        Ok(self.visitor.visit(robot))
    }
}
