//! YADE's departures from bondlab's step: iteration 0 advances every
//! history by one increment, and so does the first iteration of each later
//! stage; a blocked degree of freedom gets no gravity (NewtonIntegrator;
//! the LIGGGHTS cases ask for it too).

use super::{HookState, StepHook};
use crate::integrate;
use crate::model::Particles;

/// The forces of step 0 advance every history by one increment from the
/// velocities the particles have at step 0, as YADE's iteration 0 counts
/// the velocities set before `O.run` although nothing has moved yet.
#[derive(Debug)]
pub struct IncrementAtSetup;

impl StepHook for IncrementAtSetup {
    fn at_setup(&self, _s: &mut HookState) -> bool {
        true
    }
}

/// At each of `steps` (sorted, > 0) a YADE stage starts (new velocities
/// set before an `O.run`): the forces of the step take their increments
/// with the coming interval's prescribed velocities, before anything has
/// moved with them, as [`IncrementAtSetup`] does at step 0.
#[derive(Debug)]
pub struct StageStarts {
    /// The steps, sorted.
    pub steps: Vec<u64>,
}

impl StepHook for StageStarts {
    fn before_forces(&self, s: &mut HookState) {
        if self.steps.binary_search(&s.step).is_ok() {
            integrate::prescribe(s.particles, s.schedules, s.t_mid);
        }
    }
}

/// The recorded force of a fixed (or driven) component is only what the
/// contacts and bonds apply: no gravity on it. The motion is the same
/// either way: a fixed component does not feel its force.
#[derive(Debug)]
pub struct NoGravityOnFixedDofs;

impl StepHook for NoGravityOnFixedDofs {
    fn after_force_reset(&self, p: &mut Particles) {
        for i in 0..p.len() {
            for k in 0..3 {
                if p.fixed[i].translation(k) {
                    p.force[i][k] = 0.0;
                }
            }
        }
    }
}
