//! Peers' quirks, out of the core: each peer's departures from bondlab's own
//! step (set-up steps, rebuild steps, YADE's increment at set-up and at
//! stage starts, LAMMPS's kick arithmetic and orientation update, driving
//! by mass, `fix move linear` placement and frozen atoms) are hooks
//! ([`StepHook`]) that the engine calls at named points of the step, in the
//! way LAMMPS's fixes or rapier's physics hooks are called. A scene's hooks
//! are made once, from its settings ([`hooks`]); a scene that mirrors no
//! peer has none, and its step is bondlab's alone.
//!
//! To add a hook: write its type in the peer's file (a struct with what it
//! needs, implementing the [`StepHook`] methods it uses; the others default
//! to doing nothing) and push it in [`hooks`] when the settings ask for it.

pub mod lammps;
pub mod liggghts;
pub mod yade;

use crate::Vec3;
use crate::engine::Settings;
use crate::integrate::Integrator;
use crate::model::{Particles, Placement, Schedule};

/// What a hook may read and change at the start of a step or at set-up.
pub struct HookState<'a> {
    /// The step about to be taken (0 at set-up).
    pub step: u64,
    /// The middle of the coming interval, s.
    pub t_mid: f64,
    /// Time step, s.
    pub dt: f64,
    /// The particles.
    pub particles: &'a mut Particles,
    /// The prescribed motions.
    pub schedules: &'a [Schedule],
    /// Per particle, the position and step its segment started from, for
    /// the schedules not placed by the drift ([`crate::model::Placement`]);
    /// empty when there are none.
    pub anchors: &'a mut [(Vec3, u64)],
}

/// What the engine must do after the step-start hooks ran.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StartActions {
    /// Rebuild the neighbour list at the current positions.
    pub rebuild_neighbors: bool,
    /// Compute the forces again at the current positions, no history
    /// advanced (a peer's `run` set-up).
    pub recompute_forces: bool,
}

impl StartActions {
    fn or(self, other: StartActions) -> StartActions {
        StartActions {
            rebuild_neighbors: self.rebuild_neighbors || other.rebuild_neighbors,
            recompute_forces: self.recompute_forces || other.recompute_forces,
        }
    }
}

/// A peer's quirk, called at the named points of a step. Every method
/// defaults to doing nothing.
pub trait StepHook: std::fmt::Debug + Send + Sync {
    /// Before the forces of step 0. Returns true if those forces must
    /// advance the histories.
    fn at_setup(&self, _s: &mut HookState) -> bool {
        false
    }
    /// At the start of step n > 0, before the kick.
    fn at_step_start(&self, _s: &mut HookState) -> StartActions {
        StartActions::default()
    }
    /// Before the drift of step n (`step` = n).
    fn before_drift(&self, _s: &mut HookState) {}
    /// After the drift of step n (`step` still n, positions those of n + 1).
    fn after_drift(&self, _s: &mut HookState) {}
    /// Before the forces of step n > 0 (`step` = n, `t_mid` the middle of
    /// the coming interval).
    fn before_forces(&self, _s: &mut HookState) {}
    /// After the forces are reset to gravity, before the pairs add theirs.
    fn after_force_reset(&self, _p: &mut Particles) {}
    /// A velocity-Verlet half kick in the peer's arithmetic; true if it did it.
    fn half_kick(&self, _p: &mut Particles, _dt: f64) -> bool {
        false
    }
    /// The drift in the peer's arithmetic: `Some` (with the first particle
    /// gone non-finite, if any) if it did it.
    fn drift(&self, _p: &mut Particles, _dt: f64) -> Option<Option<usize>> {
        None
    }
}

/// The hooks of a scene, in the order they are called.
#[derive(Debug, Default)]
pub struct Hooks(Vec<Box<dyn StepHook>>);

impl Hooks {
    /// Runs every hook's [`StepHook::at_setup`]; true if any asks the forces
    /// of step 0 to advance the histories.
    pub fn at_setup(&self, s: &mut HookState) -> bool {
        // Every hook runs (no short circuit): each may change velocities.
        let mut advance = false;
        for h in &self.0 {
            advance |= h.at_setup(s);
        }
        advance
    }
    /// Runs every hook's [`StepHook::at_step_start`].
    pub fn at_step_start(&self, s: &mut HookState) -> StartActions {
        self.0
            .iter()
            .fold(StartActions::default(), |acts, h| acts.or(h.at_step_start(s)))
    }
    /// Runs every hook's [`StepHook::before_drift`].
    pub fn before_drift(&self, s: &mut HookState) {
        for h in &self.0 {
            h.before_drift(s);
        }
    }
    /// Runs every hook's [`StepHook::after_drift`].
    pub fn after_drift(&self, s: &mut HookState) {
        for h in &self.0 {
            h.after_drift(s);
        }
    }
    /// Runs every hook's [`StepHook::before_forces`].
    pub fn before_forces(&self, s: &mut HookState) {
        for h in &self.0 {
            h.before_forces(s);
        }
    }
    /// Runs every hook's [`StepHook::after_force_reset`].
    pub fn after_force_reset(&self, p: &mut Particles) {
        for h in &self.0 {
            h.after_force_reset(p);
        }
    }
    /// Whether there is no hook (a native scene): the stages of a step may
    /// then share passes over the particles.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
    /// The first hook's half kick, if one has its own; true if done.
    pub fn half_kick(&self, p: &mut Particles, dt: f64) -> bool {
        self.0.iter().any(|h| h.half_kick(p, dt))
    }
    /// The first hook's drift, if one has its own.
    pub fn drift(&self, p: &mut Particles, dt: f64) -> Option<Option<usize>> {
        self.0.iter().find_map(|h| h.drift(p, dt))
    }
}

/// The hooks the settings ask for (none for a native scene).
pub fn hooks(settings: &Settings, schedules: &[Schedule]) -> Hooks {
    let mut hooks: Vec<Box<dyn StepHook>> = Vec::new();
    if schedules.iter().any(|s| s.set_at_segment_start) {
        hooks.push(Box::new(lammps::MassDriven));
    }
    if !settings.setup_at_steps.is_empty() {
        hooks.push(Box::new(lammps::RunSetups {
            steps: settings.setup_at_steps.clone(),
        }));
    }
    if !settings.rebuild_at_steps.is_empty() {
        hooks.push(Box::new(liggghts::RunRebuilds {
            steps: settings.rebuild_at_steps.clone(),
        }));
    }
    if schedules.iter().any(|s| s.placement != Placement::Integrated) {
        hooks.push(Box::new(liggghts::MoveLinear));
    }
    if !settings.stage_at_steps.is_empty() {
        hooks.push(Box::new(yade::StageStarts {
            steps: settings.stage_at_steps.clone(),
        }));
    }
    if settings.increment_at_setup {
        hooks.push(Box::new(yade::IncrementAtSetup));
    }
    if !settings.gravity_on_fixed_dofs {
        hooks.push(Box::new(yade::NoGravityOnFixedDofs));
    }
    if settings.integrator == Integrator::VelocityVerlet && settings.kick_arithmetic != lammps::KickArithmetic::Bondlab
    {
        hooks.push(Box::new(lammps::Kick(settings.kick_arithmetic)));
    }
    if settings.orientation_update == lammps::OrientationUpdate::Richardson {
        hooks.push(Box::new(lammps::RichardsonDrift));
    }
    Hooks(hooks)
}
