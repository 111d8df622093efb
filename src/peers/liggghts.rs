//! LIGGGHTS's departures from bondlab's step: the neighbour list rebuilt at
//! each `run` set-up, whatever the skin says, and driven atoms placed as
//! `fix move linear` places them (LAMMPS's too) or left where they are.

use super::{HookState, StartActions, StepHook};
use crate::Vec3;
use crate::model::{Particles, Placement, Schedule};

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

/// The driven translations of the schedules not placed by the drift
/// ([`Placement::FromSegmentStart`], [`Placement::Frozen`]): their anchors
/// are taken before the drift and the positions set from them after it.
#[derive(Debug)]
pub struct MoveLinear;

impl StepHook for MoveLinear {
    fn before_drift(&self, s: &mut HookState) {
        anchor_at_segment_starts(s.particles, s.schedules, s.anchors, s.step, s.t_mid, s.dt);
    }
    fn after_drift(&self, s: &mut HookState) {
        place_from_anchors(s.particles, s.schedules, s.anchors, s.step + 1, s.dt);
    }
}

/// Where a segment of a schedule placed [`Placement::FromSegmentStart`]
/// starts in the interval from `step` (whose middle is `t`), and at step 0
/// for [`Placement::Frozen`], its particles' positions and that step become
/// their anchors.
fn anchor_at_segment_starts(
    particles: &Particles,
    schedules: &[Schedule],
    anchors: &mut [(Vec3, u64)],
    step: u64,
    t: f64,
    dt: f64,
) {
    for (i, anchor) in anchors.iter_mut().enumerate() {
        let Some(s) = particles.schedule[i] else { continue };
        let s = &schedules[s as usize];
        let starts = step == 0 || s.segment_index(t) != s.segment_index(t - dt);
        if s.placement == Placement::FromSegmentStart && starts || s.placement == Placement::Frozen && step == 0 {
            *anchor = (particles.position[i], step);
        }
    }
}

/// x = x0 + v ((n - n0) dt) for the driven translations of the particles
/// placed [`Placement::FromSegmentStart`], at the new step `step`, in `fix
/// move linear`'s arithmetic (the drift's x + v dt differs from it by ulps
/// that add up); x = x0 for those placed [`Placement::Frozen`].
fn place_from_anchors(particles: &mut Particles, schedules: &[Schedule], anchors: &[(Vec3, u64)], step: u64, dt: f64) {
    for (i, &(x0, n0)) in anchors.iter().enumerate() {
        let Some(s) = particles.schedule[i] else { continue };
        let placement = schedules[s as usize].placement;
        if placement == Placement::Integrated {
            continue;
        }
        let delta = (step - n0) as f64 * dt;
        for k in 0..3 {
            if particles.fixed[i].translation(k) {
                particles.position[i][k] = if placement == Placement::Frozen {
                    x0[k]
                } else {
                    x0[k] + particles.velocity[i][k] * delta
                };
            }
        }
    }
}
