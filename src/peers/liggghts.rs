//! LIGGGHTS's departures from bondlab's step: the neighbour list rebuilt at
//! each `run` set-up, whatever the skin says.

use super::{HookState, StartActions, StepHook};

/// A neighbour rebuild at the positions of each of `steps` (sorted).
#[derive(Debug)]
pub struct RunRebuilds {
    /// The steps, sorted.
    pub steps: Vec<u64>,
}

impl StepHook for RunRebuilds {
    fn at_step_start(&self, s: &mut HookState) -> StartActions {
        StartActions {
            rebuild_neighbors: self.steps.binary_search(&s.step).is_ok(),
            ..StartActions::default()
        }
    }
}
