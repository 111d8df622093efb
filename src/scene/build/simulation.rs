//! The run's own values in `[simulation]` (run length, safety factor,
//! damping, gravity, the kicks' arithmetic, the overlap limit), checked
//! before anything is built.

use super::checks::{R, finite, non_negative, positive, vec3};
use crate::Vec3;
use crate::error::SceneError;
use crate::scene::spec::{KickArithmeticSpec, SimulationSpec};

/// How long to run.
pub(super) enum RunLength {
    /// This many steps.
    Steps(u64),
    /// This long, s.
    Duration(f64),
}

impl RunLength {
    /// The number of steps at time step `dt` (a duration rounds to the
    /// nearest step, at least one).
    pub(super) fn steps(&self, dt: f64) -> u64 {
        match *self {
            RunLength::Steps(n) => n,
            RunLength::Duration(d) => (d / dt).round().max(1.0) as u64,
        }
    }
}

/// The checked values of `[simulation]` that later stages read.
pub(super) struct RunSettings {
    /// Steps or duration.
    pub(super) length: RunLength,
    /// `safety_factor`, in (0, 1].
    pub(super) safety: f64,
    /// `local_damping`, in [0, 1).
    pub(super) damping: f64,
    /// `gravity`, m/s^2.
    pub(super) gravity: Vec3,
    /// `max_initial_overlap`, a fraction of the smaller radius.
    pub(super) overlap_limit: f64,
}

/// Checks the run's values in `[simulation]` (the time step and skin are
/// checked once the particles and laws are known).
pub(super) fn run_settings(sim_spec: &SimulationSpec) -> R<RunSettings> {
    if sim_spec.stage_at_steps.contains(&0) {
        return Err(SceneError::new(
            "simulation.stage_at_steps",
            "lists step 0: the first stage's start is `increment_at_setup`",
        ));
    }
    // Run length.
    let length = match (sim_spec.steps, sim_spec.duration) {
        (Some(_), Some(_)) => {
            return Err(SceneError::new(
                "simulation",
                "give either `steps` or `duration`, not both",
            ));
        }
        (None, None) => {
            return Err(SceneError::new(
                "simulation",
                "give the run length as `steps` or `duration`",
            ));
        }
        (Some(n), None) => RunLength::Steps(n),
        (None, Some(d)) => RunLength::Duration(positive("simulation.duration", d)?),
    };
    let safety = positive("simulation.safety_factor", sim_spec.safety_factor)?;
    if safety > 1.0 {
        return Err(SceneError::new(
            "simulation.safety_factor",
            format!("must lie in (0, 1], got {safety}"),
        ));
    }
    let damping = finite("simulation.local_damping", sim_spec.local_damping)?;
    if !(0.0..1.0).contains(&damping) {
        return Err(SceneError::new(
            "simulation.local_damping",
            format!("must lie in [0, 1), got {damping}"),
        ));
    }
    let gravity = vec3("simulation.gravity", sim_spec.gravity)?;
    if sim_spec.kick_arithmetic != KickArithmeticSpec::Bondlab && (damping != 0.0 || gravity != crate::Vec3::zeros()) {
        return Err(SceneError::new(
            "simulation.kick_arithmetic",
            "LAMMPS's kicks have no local damping and no gravity (LAMMPS's gravity is a force)",
        ));
    }
    let overlap_limit = non_negative("simulation.max_initial_overlap", sim_spec.max_initial_overlap)?;
    Ok(RunSettings {
        length,
        safety,
        damping,
        gravity,
        overlap_limit,
    })
}
