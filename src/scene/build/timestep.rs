//! The engine's settings, the neighbour skin, and the time step: fixed
//! (refused above the critical estimate unless allowed) or "auto", a
//! fraction of it.

use super::checks::{R, positive};
use super::simulation::RunSettings;
use crate::engine::Settings;
use crate::error::SceneError;
use crate::geometry::IncrementGeometry;
use crate::integrate::{Integrator, LocalDamping};
use crate::model::Particles;
use crate::scene::spec::*;

/// The neighbour-list skin: `simulation.skin`, or 0.2 times the smallest
/// radius.
pub(super) fn skin(sim_spec: &SimulationSpec, particles: &Particles) -> R<f64> {
    let min_radius = particles.radius.iter().cloned().fold(f64::INFINITY, f64::min);
    Ok(match sim_spec.skin {
        Some(s) => positive("simulation.skin", s)?,
        None => 0.2 * min_radius,
    })
}

/// The engine's settings from `[simulation]`; the time step is set once the
/// simulation exists (it needs the critical estimate).
pub(super) fn settings(sim_spec: &SimulationSpec, run: &RunSettings) -> Settings {
    Settings {
        dt: 0.0,
        integrator: match sim_spec.integrator {
            IntegratorSpec::VelocityVerlet => Integrator::VelocityVerlet,
            IntegratorSpec::Leapfrog => Integrator::LeapFrog,
        },
        damping: LocalDamping {
            coefficient: run.damping,
            damp_gravity: sim_spec.damp_gravity,
        },
        gravity: run.gravity,
        rebuild_at_steps: {
            let mut steps = sim_spec.rebuild_at_steps.clone();
            steps.sort_unstable();
            steps.dedup();
            steps
        },
        setup_at_steps: {
            let mut steps = sim_spec.setup_at_steps.clone();
            steps.sort_unstable();
            steps.dedup();
            steps
        },
        stage_at_steps: {
            let mut steps = sim_spec.stage_at_steps.clone();
            steps.sort_unstable();
            steps.dedup();
            steps
        },
        orientation_update: match sim_spec.orientation_update {
            OrientationUpdateSpec::Exact => crate::integrate::OrientationUpdate::Exact,
            OrientationUpdateSpec::Richardson => crate::integrate::OrientationUpdate::Richardson,
        },
        kick_arithmetic: match sim_spec.kick_arithmetic {
            KickArithmeticSpec::Bondlab => crate::integrate::KickArithmetic::Bondlab,
            KickArithmeticSpec::LammpsSphere => crate::integrate::KickArithmetic::LammpsSphere,
            KickArithmeticSpec::LammpsBpmSphere => crate::integrate::KickArithmetic::LammpsBpmSphere,
        },
        bond_sum_order: match sim_spec.bond_sum_order {
            BondSumOrderSpec::List => crate::peers::lammps::BondSumOrder::List,
            BondSumOrderSpec::Lammps => crate::peers::lammps::BondSumOrder::Lammps,
        },
        increments: match sim_spec.increment_geometry {
            IncrementGeometrySpec::Current => IncrementGeometry::Current,
            IncrementGeometrySpec::Midstep => IncrementGeometry::Midstep,
            IncrementGeometrySpec::YadeScgeom => IncrementGeometry::YadeScGeom,
            IncrementGeometrySpec::YadeScgeomContactPoint => IncrementGeometry::YadeScGeomContactPoint,
        },
        increment_at_setup: sim_spec.increment_at_setup,
        gravity_on_fixed_dofs: sim_spec.gravity_on_fixed_dofs,
    }
}

/// The time step, s: `simulation.time_step` checked against the `critical`
/// estimate, or `safety` times it for "auto".
pub(super) fn time_step(sim_spec: &SimulationSpec, safety: f64, critical: f64, force_time_step: bool) -> R<f64> {
    Ok(match &sim_spec.time_step {
        TimeStepSpec::Fixed(dt) => {
            let dt = positive("simulation.time_step", *dt)?;
            if dt > critical && !(sim_spec.allow_supercritical || force_time_step) {
                return Err(SceneError::new(
                    "simulation.time_step",
                    format!(
                        "{dt:e} s is above the critical estimate {critical:e} s: lower it, use \"auto\", \
                         or set simulation.allow_supercritical = true (or pass --force-dt)"
                    ),
                ));
            }
            dt
        }
        TimeStepSpec::Named(s) if s == "auto" => {
            if !critical.is_finite() {
                return Err(SceneError::new(
                    "simulation.time_step",
                    "\"auto\" found no finite critical time step: no free particle has a stiffness (a contact law or a \
                     bond), or its mass is too large for its stiffness (check the densities and moduli); give a \
                     time step in seconds",
                ));
            }
            safety * critical
        }
        TimeStepSpec::Named(s) => {
            return Err(SceneError::new(
                "simulation.time_step",
                format!("must be a number of seconds or \"auto\", got \"{s}\""),
            ));
        }
    })
}
