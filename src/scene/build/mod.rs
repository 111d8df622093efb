//! Validation of a parsed scene and assembly of the simulation, one stage
//! per file in the order [`Scene::build`] runs them. Every refusal names the
//! field and the reason.

mod bond_laws;
mod bonds;
mod checks;
mod contact_laws;
mod lammps_classic;
mod lammps_granular;
mod laws;
mod materials;
mod motion;
mod output;
mod particles;
mod simulation;
mod timestep;
mod walls;
mod yade_values;

pub use output::{OutputPlan, PairSelection, ParticleSelection};

use super::spec::Scene;
use crate::Vec3;
use crate::engine::Simulation;
use checks::R;

/// A validated, assembled scene.
#[derive(Debug)]
pub struct Built {
    /// The simulation at step 0, forces computed.
    pub sim: Simulation,
    /// Steps to run.
    pub steps: u64,
    /// The critical time-step estimate, s.
    pub critical_dt: f64,
    /// What to record.
    pub output: OutputPlan,
}

impl Scene {
    /// Validates the scene and builds the simulation at step 0, without the
    /// checks of `validate.rs` and `budget.rs` ([`Scene::build`] makes them).
    /// With `force_time_step`, a fixed time step above the critical estimate
    /// is accepted (as `simulation.allow_supercritical` does).
    pub(in crate::scene) fn build_unchecked(&self, force_time_step: bool) -> R<Built> {
        let run = simulation::run_settings(&self.simulation)?;
        let (materials, mats) = materials::materials(&self.material)?;
        let (mut particles, mut cell) = particles::particles(self, &materials, &mats, run.overlap_limit)?;
        let walls = walls::walls(&self.wall, &mats)?;
        let laws = laws::law_table(self, &mats, &materials, &particles, &walls)?;
        let bonded_pairs = bonds::bonded_pairs(&self.bonds, &particles, &materials, &laws, cell.as_ref())?;
        let bonds = bonds::install_bonds(self.bonds.seed, &bonded_pairs, &particles, &laws, cell.as_ref());
        let schedules = motion::motions(&self.motion, &mut particles)?;
        let output = output::output_plan(&self.output, particles.len())?;
        let skin = timestep::skin(&self.simulation, &particles)?;
        let settings = timestep::settings(&self.simulation, &run);
        if let Some(c) = &mut cell {
            crate::scene::periodic::check_size(c, &particles, &bonds, skin)?;
        }
        let mut sim = Simulation::new(
            particles,
            walls,
            materials,
            laws.contact,
            laws.bond,
            laws.table,
            bonds,
            schedules,
            settings,
            skin,
        );
        if let (Some(mut c), Some(s)) = (cell, &self.periodic) {
            c.set_strain_rate(Vec3::from(s.strain_rate), &mut sim.particles);
            sim.periodic = Some(c);
        }
        let critical = sim.critical_time_step();
        let dt = timestep::time_step(&self.simulation, run.safety, critical, force_time_step)?;
        sim.set_time_step(dt);
        sim.initialize();
        Ok(Built {
            sim,
            steps: run.length.steps(dt),
            critical_dt: critical,
            output,
        })
    }
}
