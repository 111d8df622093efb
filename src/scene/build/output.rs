//! `[output]`: what is recorded, and how often.

use super::checks::{R, particle_id, particle_pair};
use crate::error::SceneError;
use crate::scene::spec::{OutputSpec, PairsSpec, ParticlesSpec};

/// Pairs recorded in `contacts.csv`.
#[derive(Clone, Debug, PartialEq)]
pub enum PairSelection {
    /// None.
    None,
    /// Every bond (intact or broken).
    Bonds,
    /// Every bond and every touching contact, at each recorded step.
    All,
    /// These pairs.
    List(Vec<(u32, u32)>),
}

/// Particles recorded in `particles.csv`.
#[derive(Clone, Debug, PartialEq)]
pub enum ParticleSelection {
    /// None.
    None,
    /// All.
    All,
    /// These ids.
    List(Vec<u32>),
}

/// What to record and how often.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputPlan {
    /// Record every this many steps.
    pub every: u64,
    /// Pairs.
    pub pairs: PairSelection,
    /// Particles.
    pub particles: ParticleSelection,
    /// Whether to write `energy.csv`.
    pub energy: bool,
}

/// Checks `[output]` against the `n` particles.
pub(super) fn output_plan(o: &OutputSpec, n: usize) -> R<OutputPlan> {
    if o.every == 0 {
        return Err(SceneError::new("output.every", "must be at least 1"));
    }
    let pairs = match &o.pairs {
        PairsSpec::Named(s) => match s.as_str() {
            "none" => PairSelection::None,
            "bonds" => PairSelection::Bonds,
            "all" => PairSelection::All,
            _ => {
                return Err(SceneError::new(
                    "output.pairs",
                    format!("must be \"all\", \"bonds\", \"none\" or a list of pairs, got \"{s}\""),
                ));
            }
        },
        PairsSpec::List(l) => {
            let mut out = Vec::new();
            for (i, p) in l.iter().enumerate() {
                let f = format!("output.pairs[{i}]");
                out.push(particle_pair(&f, *p, n, "a pair needs two different particles")?);
            }
            PairSelection::List(out)
        }
    };
    let recorded_particles = match &o.particles {
        ParticlesSpec::Named(s) => match s.as_str() {
            "none" => ParticleSelection::None,
            "all" => ParticleSelection::All,
            _ => {
                return Err(SceneError::new(
                    "output.particles",
                    format!("must be \"all\", \"none\" or a list of ids, got \"{s}\""),
                ));
            }
        },
        ParticlesSpec::List(l) => {
            for (i, id) in l.iter().enumerate() {
                particle_id(&format!("output.particles[{i}]"), *id, n)?;
            }
            ParticleSelection::List(l.clone())
        }
    };
    Ok(OutputPlan {
        every: o.every,
        pairs,
        particles: recorded_particles,
        energy: o.energy,
    })
}
