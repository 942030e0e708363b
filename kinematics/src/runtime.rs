//! The model evaluated at run time behind the same interface as generated
//! code: the reference for tests, and the baseline for benchmarks.

use crate::bundle::{bundle, head_bundle, statics, statics_from_rear};
use crate::config::Config;
use crate::differentiate::Differentiator;
use crate::geometry::Geometry;
use crate::interface::{Bundle, HeadBundle, RobotKinematics, State, Statics, UnsupportedConfig};

/// [`RobotKinematics`] by evaluating the generic model with `D`
/// ([`crate::ForwardAd`] or [`crate::FiniteDifference`]). Allocates; not for a
/// control loop.
#[derive(Clone, Debug)]
pub struct ModelRobot<D> {
    pub geometry: Geometry,
    pub method: D,
}

impl<D: Differentiator<f64>> ModelRobot<D> {
    pub fn new(geometry: Geometry, method: D) -> Self {
        ModelRobot { geometry, method }
    }
}

impl<D: Differentiator<f64>, const N: usize, const NJ: usize, const MC: usize>
    RobotKinematics<N, NJ, MC> for ModelRobot<D>
{
    fn geometry(&self) -> &Geometry {
        &self.geometry
    }

    fn evaluate(
        &self,
        config: Config,
        state: &State<NJ>,
        out: &mut Bundle<N, MC>,
    ) -> Result<(), UnsupportedConfig> {
        if !config.is_valid_for(&self.geometry) {
            return Err(UnsupportedConfig {
                config,
                wheels: self.geometry.wheels,
                max_connection_wheels: self.geometry.max_connection_wheels,
            });
        }
        out.fill_from(&bundle(
            &self.geometry,
            config,
            &state.to_model(),
            &self.method,
        ));
        Ok(())
    }

    fn evaluate_head(&self, state: &State<NJ>, out: &mut HeadBundle<N, NJ>) {
        let g = &self.geometry;
        out.fill_from(&head_bundle(
            g,
            g.head_adaptive_wheels,
            &state.to_model(),
            &self.method,
        ));
    }

    fn evaluate_statics(&self, state: &State<NJ>, out: &mut Statics<N, NJ>) {
        out.fill_from(&statics(&self.geometry, &state.to_model(), &self.method));
    }

    fn evaluate_statics_from_rear(&self, state: &State<NJ>, out: &mut Statics<N, NJ>) {
        let g = &self.geometry;
        out.fill_from(&statics_from_rear(
            g,
            g.head_adaptive_wheels,
            &state.to_model(),
            &self.method,
        ));
    }
}
