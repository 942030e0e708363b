//! The phase machine (docs/model.md §5): each phase's state, and what one
//! cycle of a phase hands the controller. A phase handler takes its own
//! state and the cycle, builds the paper's law for its configuration, asks
//! the rules (`crate::rules`) through the one solve loop
//! (`solve::with_rules`), and returns either the command and the phase of
//! the next cycle, or the phase that takes over in this cycle.
//!
//! One file a phase: the approach (`approach`), the head adaptive motion
//! (`head_adaptive`), straddling (`straddle`: the propagation of the
//! connection part and the law), and the whole robot on the front plane
//! (`on_front`); what a cycle hands a phase, and the parts the
//! phases share, in `cycle`. Each phase names only the phase after it
//! (approach, head adaptive motion, straddle, front plane), so this module
//! alone knows them all.

mod approach;
mod cycle;
mod head_adaptive;
mod on_front;
mod straddle;

pub(crate) use approach::Approach;
use cycle::PhaseStep;
pub(crate) use cycle::{Cycle, Support};
pub(crate) use head_adaptive::HeadAdaptive;
pub(crate) use on_front::OnFront;
pub(crate) use straddle::Straddling;

use crate::error::ControlError;
use crate::messages::{Command, Phase};
use crate::model::Model;
use crate::params::Params;
use crate::rules::support_governor;
use kinematics::RobotKinematics;
use kinematics::frames::FrontPlane;

/// What one phase handler decided.
// A command is returned by value on the stack: boxing it would allocate each cycle.
#[allow(clippy::large_enum_variant)]
pub(crate) enum Step<const NJ: usize> {
    /// The command of this cycle, the phase of the next one, and the
    /// support the phase predicted (`None`: the controller predicts it
    /// from the wheels the status rests).
    Command(Command<NJ>, PhaseState, Option<Support>),
    /// This phase ended: the next one runs in this cycle (a switch).
    Switch(PhaseState),
}

impl<const NJ: usize> Step<NJ> {
    /// A phase's decision in terms of the machine's states: `stay` wraps
    /// the phase's own state, `next` the state of the phase after it.
    fn of<S, N>(
        step: PhaseStep<S, N, NJ>,
        stay: impl FnOnce(S) -> PhaseState,
        next: impl FnOnce(N) -> PhaseState,
    ) -> Self {
        match step {
            PhaseStep::Stay(cmd, state, support) => Step::Command(cmd, stay(state), support),
            PhaseStep::Switch(n) => Step::Switch(next(n)),
        }
    }
}

/// The phase and what it remembers from cycle to cycle.
#[derive(Clone, Copy, Debug)]
pub(crate) enum PhaseState {
    Approach(Approach),
    HeadAdaptive(HeadAdaptive),
    Straddle(Straddling),
    OnFront(OnFront),
}

impl PhaseState {
    pub fn phase(&self) -> Phase {
        match self {
            PhaseState::Approach(_) => Phase::Approach,
            PhaseState::HeadAdaptive(_) => Phase::HeadAdaptive,
            PhaseState::Straddle(_) => Phase::Straddle,
            PhaseState::OnFront(_) => Phase::OnFront,
        }
    }

    /// The support governor's step at the end of a cycle: the swing clock of
    /// target (46), where the phase has one, advances at the rate for this
    /// cycle's predicted support margin. Returns whether the governor acted.
    pub fn govern(&mut self, p: &Params, margin: Option<f64>, sideways: Option<f64>) -> bool {
        match self {
            PhaseState::Straddle(s) => support_governor::govern(&mut s.swing, p, margin, sideways),
            PhaseState::OnFront(f) => support_governor::govern(&mut f.swing, p, margin, sideways),
            PhaseState::Approach(_) | PhaseState::HeadAdaptive(_) => false,
        }
    }

    /// Move the head's target to pass through the head (`rules::resume`),
    /// which is `offset` (`w_h - w_hd`, in the phase's plane) from it: the
    /// approach plans its path again from the head, target (46) is shifted
    /// by the offset. `false` in the head adaptive motion, which has no
    /// such target and does not resume.
    pub fn rebase(&mut self, offset: [f64; 2]) -> bool {
        let shift = |w_h0: &mut [f64; 3]| {
            w_h0[0] += offset[0];
            w_h0[1] += offset[1];
        };
        match self {
            PhaseState::Approach(a) => *a = Approach::new(),
            PhaseState::Straddle(s) => shift(&mut s.w_h0),
            PhaseState::OnFront(f) => shift(&mut f.w_h0),
            PhaseState::HeadAdaptive(_) => return false,
        }
        true
    }

    /// The plane the head rests on in this phase, with its name (none in
    /// the head adaptive motion, while the head lifts).
    pub fn resting_plane<'a, R, const N: usize, const NJ: usize, const MC: usize>(
        &self,
        model: &'a Model<R, N, NJ, MC>,
    ) -> Option<(&'static str, &'a FrontPlane<f64>)> {
        match self {
            PhaseState::Approach(_) => Some(("rear", &model.rear)),
            PhaseState::Straddle(_) | PhaseState::OnFront(_) => Some(("front", &model.front)),
            PhaseState::HeadAdaptive(_) => None,
        }
    }
}

impl<R: RobotKinematics<N, NJ, MC>, const N: usize, const NJ: usize, const MC: usize>
    Cycle<'_, R, N, NJ, MC>
{
    /// This phase's part of one cycle.
    pub fn step(&mut self, phase: PhaseState) -> Result<Step<NJ>, ControlError> {
        Ok(match phase {
            PhaseState::Approach(a) => Step::of(
                self.approach(a)?,
                PhaseState::Approach,
                PhaseState::HeadAdaptive,
            ),
            PhaseState::HeadAdaptive(h) => Step::of(
                self.head_adaptive(h)?,
                PhaseState::HeadAdaptive,
                PhaseState::Straddle,
            ),
            PhaseState::Straddle(s) => {
                Step::of(self.straddle(s)?, PhaseState::Straddle, PhaseState::OnFront)
            }
            PhaseState::OnFront(f) => {
                Step::of(
                    self.on_front(f)?,
                    PhaseState::OnFront,
                    |never| match never {},
                )
            }
        })
    }
}
