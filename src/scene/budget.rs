//! The budget of a scene, estimated before anything is allocated:
//! particles, candidate pairs, bonds, memory, and (once the time step is
//! known) steps. A scene beyond the limits is refused with the estimate and
//! the limit named, rather than building until the allocator aborts or
//! running for ever. [`Scene::build`] is the checked entry point.

use super::build::Built;
use super::spec::*;
use crate::detect::Candidate;
use crate::error::SceneError;
use crate::groups::{Bond, Contact};
use crate::laws::{
    BondState, BpmState, CohFrictState, JcfpmBondState, JcfpmContactState, LammpsGranularState, LiggghtsState,
    LinearState, YadeFrictState,
};
use std::mem::size_of;

type R<T> = Result<T, SceneError>;

/// Limits of what a scene may ask for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Largest estimated memory, bytes (default 4 GiB).
    pub max_memory: u64,
    /// Largest number of steps (default 100 million).
    pub max_steps: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_memory: 4 << 30,
            max_steps: 100_000_000,
        }
    }
}

/// How a scene is built.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BuildOptions {
    /// Accept a fixed time step above the critical estimate.
    pub force_time_step: bool,
    /// The budget.
    pub limits: Limits,
}

/// What a scene will hold, estimated from its tables alone.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Particles (listed and generated).
    pub particles: f64,
    /// Sphere-sphere candidate pairs within the skin (an upper estimate
    /// from the densest packing of the smallest sphere around each one), or
    /// the touching pairs of an overlapping lattice if they are more.
    pub candidate_pairs: f64,
    /// Bonds.
    pub bonds: f64,
    /// Memory, bytes.
    pub memory: f64,
}

/// Bytes per particle: its state (about 20 vectors and scalars), its
/// neighbour-list bookkeeping and the critical-step scratch.
const PER_PARTICLE: f64 = 320.0;
/// Bytes per pair of the force loops' scratch (force and two torques).
const PER_LOAD: f64 = 80.0;
/// The densest packing fraction of equal spheres.
const PACKING: f64 = 0.7405;

/// Neighbours within centre distance `reach` of a sphere, at most: the
/// spheres of radius `r_min` that fit in the ball of radius reach + r_min.
fn neighbours(reach: f64, r_min: f64, n: f64) -> f64 {
    (PACKING * ((reach + r_min) / r_min).powi(3)).min(n - 1.0).max(0.0)
}

/// Estimates what `s` holds. Radii that are not positive and finite are left
/// out (the build refuses them by name).
pub fn estimate(s: &Scene) -> Estimate {
    let good = |r: f64| r.is_finite() && r > 0.0;
    let mut n = 0.0;
    let (mut r_min, mut r_max) = (f64::INFINITY, 0.0f64);
    for p in &s.particle {
        n += 1.0;
        if good(p.radius) {
            r_min = r_min.min(p.radius);
            r_max = r_max.max(p.radius);
        }
    }
    let mut probe = 0.0f64;
    for l in &s.lattice {
        let per_cell = if l.kind == LatticeKind::FaceCentredCubic {
            4.0
        } else {
            1.0
        };
        let sites = l.count.iter().map(|&c| c as f64).product::<f64>() * per_cell;
        n += sites;
        if good(l.radius) {
            r_min = r_min.min(l.radius * (1.0 - l.radius_spread.clamp(0.0, 0.999)));
            r_max = r_max.max(l.radius);
            // The overlap check of generated spheres lists every touching
            // pair first: a lattice spaced far below its diameter touches
            // many. Sites per volume (sc 1/s^3; fcc and hcp sqrt(2)/s^3) in
            // the ball of radius 2R around a site.
            let spacing = l.spacing.unwrap_or(2.0 * l.radius);
            if spacing.is_finite() && spacing >= 0.0 {
                let per_volume = if l.kind == LatticeKind::SimpleCubic {
                    1.0
                } else {
                    2f64.sqrt()
                } / spacing.powi(3);
                let ball = 4.0 / 3.0 * std::f64::consts::PI * (2.0 * l.radius).powi(3);
                probe += 0.5 * sites * (per_volume * ball).min(sites - 1.0);
            }
        }
    }
    let (pairs, bonds) = if r_max > 0.0 {
        let skin = s.simulation.skin.filter(|k| good(*k)).unwrap_or(0.2 * r_min);
        let pairs = 0.5 * n * neighbours(2.0 * r_max + skin, r_min, n);
        let bonds = match s.bonds.create {
            BondCreation::None => 0.0,
            BondCreation::Listed => s.bonds.pairs.len() as f64,
            BondCreation::Gap => {
                let gap = s.bonds.gap_tolerance.abs();
                0.5 * n * neighbours(2.0 * r_max + if gap.is_finite() { gap } else { f64::MAX }, r_min, n)
            }
            BondCreation::DetectionFactor => {
                let f = s.bonds.detection_factor.unwrap_or(1.0).abs();
                0.5 * n
                    * neighbours(
                        2.0 * r_max * if f.is_finite() { f.max(1.0) } else { f64::MAX },
                        r_min,
                        n,
                    )
            }
        };
        (pairs, bonds)
    } else {
        (0.0, s.bonds.pairs.len() as f64)
    };
    // The largest record any law keeps: a candidate and its group's entry.
    let contact_state = [
        size_of::<LinearState>(),
        size_of::<LiggghtsState>(),
        size_of::<YadeFrictState>(),
        size_of::<JcfpmContactState>(),
        size_of::<LammpsGranularState>(),
    ]
    .into_iter()
    .max()
    .unwrap_or(0);
    let bond_state = [
        size_of::<BondState>(),
        size_of::<CohFrictState>(),
        size_of::<JcfpmBondState>(),
        size_of::<BpmState>(),
    ]
    .into_iter()
    .max()
    .unwrap_or(0);
    let contact = (size_of::<Candidate>() + size_of::<Contact<()>>() + contact_state) as f64;
    let bond = (size_of::<Bond<(), ()>>() + bond_state + contact_state) as f64;
    // A gap bond is found as a candidate pair of a probe list first.
    let pairs = pairs.max(probe);
    let memory = n * PER_PARTICLE + pairs * (contact + PER_LOAD) + bonds * (bond + contact + PER_LOAD);
    Estimate {
        particles: n,
        candidate_pairs: pairs,
        bonds,
        memory,
    }
}

fn bytes(b: f64) -> String {
    if b >= (1u64 << 30) as f64 {
        format!("{:.3} GiB", b / (1u64 << 30) as f64)
    } else {
        format!("{:.1} MiB", b / (1u64 << 20) as f64)
    }
}

/// Refuses a scene whose estimated memory is beyond the limit.
fn check_memory(s: &Scene, e: &Estimate, limits: &Limits) -> R<()> {
    if e.memory <= limits.max_memory as f64 {
        return Ok(());
    }
    // The gap is to blame when it reaches beyond the spheres' neighbours.
    let r_min = s
        .particle
        .iter()
        .map(|p| p.radius)
        .chain(s.lattice.iter().map(|l| l.radius))
        .fold(f64::INFINITY, f64::min);
    let factor = s.bonds.detection_factor.unwrap_or(1.0);
    let field = if s.bonds.create == BondCreation::Gap
        && (s.bonds.gap_tolerance.abs() > r_min || s.bonds.gap_tolerance.is_nan())
    {
        "bonds.gap_tolerance"
    } else if s.bonds.create == BondCreation::DetectionFactor && (factor.abs() > 2.0 || factor.is_nan()) {
        "bonds.detection_factor"
    } else if !s.lattice.is_empty() {
        "lattice"
    } else {
        "particle"
    };
    Err(SceneError::new(
        field,
        format!(
            "the scene needs an estimated {} ({:.3e} particles, {:.3e} candidate pairs, {:.3e} bonds), more than \
             the limit of {}; make it smaller, or raise the limit with --max-memory if the machine has the memory",
            bytes(e.memory),
            e.particles,
            e.candidate_pairs,
            e.bonds,
            bytes(limits.max_memory as f64)
        ),
    ))
}

/// Refuses run lengths of no step or more steps than the limit, and a time
/// step that makes no progress.
fn check_steps(s: &Scene, b: &Built, limits: &Limits) -> R<()> {
    let dt = b.sim.settings.dt;
    if !(dt.is_normal() && dt > 0.0) {
        return Err(SceneError::new(
            "simulation.time_step",
            format!(
                "the time step is {dt:e} s (critical estimate {:e} s), which makes no progress: check the \
                 densities, radii and moduli",
                b.critical_dt
            ),
        ));
    }
    let (field, steps) = match (s.simulation.steps, s.simulation.duration) {
        (Some(n), _) => ("simulation.steps", n as f64),
        (None, Some(d)) => ("simulation.duration", (d / dt).round()),
        (None, None) => return Ok(()),
    };
    if steps < 1.0 && field == "simulation.duration" {
        return Err(SceneError::new(
            field,
            format!(
                "{:e} s is less than half a time step ({dt:e} s): the run would have no step",
                s.simulation.duration.unwrap_or(0.0)
            ),
        ));
    }
    if steps > limits.max_steps as f64 {
        return Err(SceneError::new(
            field,
            format!(
                "the run would take {steps:.3e} steps of {dt:e} s, more than the limit of {} steps; shorten it, or \
                 raise the limit with --max-steps",
                limits.max_steps
            ),
        ));
    }
    Ok(())
}

impl Scene {
    /// Validates the scene and builds the simulation at step 0, within the
    /// default [`Limits`]. With `force_time_step`, a fixed time step above
    /// the critical estimate is accepted (as `simulation.allow_supercritical`
    /// does).
    pub fn build(&self, force_time_step: bool) -> R<Built> {
        self.build_with(&BuildOptions {
            force_time_step,
            ..BuildOptions::default()
        })
    }

    /// [`Scene::build`] with the given options: the value ranges and the
    /// memory budget are checked before anything is allocated, the number of
    /// steps once the time step is known.
    pub fn build_with(&self, o: &BuildOptions) -> R<Built> {
        super::validate::scene(self)?;
        check_memory(self, &estimate(self), &o.limits)?;
        let built = self.build_unchecked(o.force_time_step)?;
        check_steps(self, &built, &o.limits)?;
        Ok(built)
    }
}
