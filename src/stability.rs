//! The per-step stability check of `bondlab run`: it runs after each step
//! and before anything of that step is written, so an unstable run stops
//! with its outputs ending on the last sound step, and `run.json` names the
//! step, the particle or pair and the check that fired.
//!
//! The checks, and why each bound:
//! - `non_finite`: a position, velocity, spin, force or torque is NaN or
//!   infinite.
//! - `speed`: a particle moves more than [`MAX_STEP_TRAVEL`] of its radius
//!   in one step. Contact detection and the explicit integration both
//!   assume much less; a stable run at the critical step moves a grain by a
//!   small fraction of its radius per step.
//! - `kinetic_energy_growth`: the kinetic energy of the free particles grows
//!   by more than [`MAX_ENERGY_RATIO`] in one step (their mean speed more
//!   than quadruples) while above a floor ([`Bounds::energy_floor`]): the
//!   signature of a time step above the critical one.
//! - `overlap`: two spheres (or a sphere and a wall) overlap by more than
//!   [`MAX_OVERLAP`] of the smaller radius.
//!
//! The particle checks are one pass over the particles' arrays each step;
//! the overlap check walks the pairs, so it runs on every recorded step (so
//! no recorded row holds such an overlap) and every [`PAIR_CHECK_EVERY`]
//! steps in between.

use crate::engine::Simulation;
use crate::error::RunError;
use crate::model::DofMask;
use rayon::prelude::*;

/// Largest travel in one step, as a fraction of the particle's radius.
pub const MAX_STEP_TRAVEL: f64 = 0.5;
/// Largest growth of the free particles' kinetic energy in one step.
pub const MAX_ENERGY_RATIO: f64 = 16.0;
/// Largest overlap, as a fraction of the smaller radius.
pub const MAX_OVERLAP: f64 = 0.5;
/// Steps between overlap checks outside the recorded steps.
pub const PAIR_CHECK_EVERY: u64 = 16;

/// The bounds of a scene, derived once before the run.
#[derive(Clone, Copy, Debug)]
pub struct Bounds {
    /// Time step, s.
    pub dt: f64,
    /// Kinetic energy below which its growth is not checked, J: that of
    /// the free particles all moving at a thousandth of the speed bound of
    /// the smallest one (a run starting from rest grows without limit in
    /// ratio, from nothing).
    pub energy_floor: f64,
}

/// The state the check carries from one step to the next.
#[derive(Clone, Debug, Default)]
pub struct Monitor {
    /// Free particles' kinetic energy at the previous step, J.
    pub previous_kinetic: Option<f64>,
    /// Scratch: each particle's share of the kinetic energy (0 for those
    /// not free), filled in parallel and summed in particle order.
    kinetic_terms: Vec<f64>,
}

impl Monitor {
    /// The state of a run resumed with this kinetic energy at its last step.
    pub fn resumed(previous_kinetic: Option<f64>) -> Self {
        Self {
            previous_kinetic,
            kinetic_terms: Vec::new(),
        }
    }
}

/// Particles per task of the parallel particle check.
const CHUNK: usize = 2048;

impl Bounds {
    /// The bounds of `sim` at its current time step.
    pub fn of(sim: &Simulation) -> Self {
        let p = &sim.particles;
        let dt = sim.settings.dt;
        let mut mass = 0.0;
        let mut r_min = f64::INFINITY;
        for i in 0..p.len() {
            if p.fixed[i] == DofMask::NONE && p.schedule[i].is_none() {
                mass += p.mass[i];
                r_min = r_min.min(p.radius[i]);
            }
        }
        let v = 1e-3 * MAX_STEP_TRAVEL * r_min / dt;
        Self {
            dt,
            energy_floor: if mass > 0.0 { 0.5 * mass * v * v } else { f64::INFINITY },
        }
    }
}

fn unstable(sim: &Simulation, check: &'static str, culprit: String, detail: String) -> RunError {
    RunError::Unstable {
        step: sim.step,
        check,
        culprit,
        detail,
    }
}

/// The particle checks (every step): non-finite state, speed, kinetic
/// energy growth. The particles are checked in parallel, each one's kinetic
/// energy kept, and the energies summed in particle order, so the sum (and
/// the first particle named) is the serial loop's, on any thread count.
pub fn check_particles(sim: &Simulation, b: &Bounds, m: &mut Monitor) -> Result<(), RunError> {
    let p = &sim.particles;
    if p.len() <= CHUNK || rayon::current_num_threads() == 1 {
        return check_particles_serially(sim, b, m);
    }
    m.kinetic_terms.resize(p.len(), 0.0);
    let failed = m
        .kinetic_terms
        .par_chunks_mut(CHUNK)
        .enumerate()
        .filter_map(|(c, terms)| {
            for (j, term) in terms.iter_mut().enumerate() {
                let i = c * CHUNK + j;
                let (v2, sum, travel) = particle_sums(p, i, b.dt);
                if !sum.is_finite() || v2 > travel * travel {
                    return Some(i);
                }
                *term = if p.fixed[i] == DofMask::NONE && p.schedule[i].is_none() {
                    0.5 * p.mass[i] * v2
                } else {
                    0.0
                };
            }
            None
        })
        .min();
    if failed.is_some() {
        // The serial loop names the first particle and the reason.
        return check_particles_serially(sim, b, m);
    }
    // A particle not free adds +0.0, which leaves the sum's bits as they are.
    let kinetic = m.kinetic_terms.iter().fold(0.0, |sum, term| sum + term);
    energy_growth(sim, b, m, kinetic)
}

/// What the particle checks compare for particle `i`: its squared speed,
/// the sum of its squared magnitudes (one comparison settles the common
/// case; NaN fails every comparison) and the speed bound of a step of `dt`.
#[inline]
fn particle_sums(p: &crate::model::Particles, i: usize, dt: f64) -> (f64, f64, f64) {
    let v2 = p.velocity[i].norm_squared();
    let sum = v2
        + p.position[i].norm_squared()
        + p.angular_velocity[i].norm_squared()
        + p.force[i].norm_squared()
        + p.torque[i].norm_squared();
    (v2, sum, MAX_STEP_TRAVEL * p.radius[i] / dt)
}

/// [`check_particles`] in one loop.
fn check_particles_serially(sim: &Simulation, b: &Bounds, m: &mut Monitor) -> Result<(), RunError> {
    let p = &sim.particles;
    let mut kinetic = 0.0;
    for i in 0..p.len() {
        let v = p.velocity[i];
        let (v2, sum, travel) = particle_sums(p, i, b.dt);
        if !sum.is_finite() {
            let quantity = [
                ("position", p.position[i]),
                ("velocity", v),
                ("angular velocity", p.angular_velocity[i]),
                ("force", p.force[i]),
                ("torque", p.torque[i]),
            ]
            .into_iter()
            .find(|(_, x)| !x.iter().all(|c| c.is_finite()))
            .map_or("squared magnitudes (their sum overflows)", |(q, _)| q);
            return Err(unstable(
                sim,
                "non_finite",
                format!("particle {i}"),
                format!("its {quantity} is not finite"),
            ));
        }
        if v2 > travel * travel {
            return Err(unstable(
                sim,
                "speed",
                format!("particle {i}"),
                format!(
                    "speed {:.3e} m/s moves it {:.3} of its radius in a step of {:e} s, more than {MAX_STEP_TRAVEL}",
                    v2.sqrt(),
                    v2.sqrt() * b.dt / p.radius[i],
                    b.dt
                ),
            ));
        }
        if p.fixed[i] == DofMask::NONE && p.schedule[i].is_none() {
            kinetic += 0.5 * p.mass[i] * v2;
        }
    }
    energy_growth(sim, b, m, kinetic)
}

/// The kinetic energy growth check, given the free particles' energy now.
fn energy_growth(sim: &Simulation, b: &Bounds, m: &mut Monitor, kinetic: f64) -> Result<(), RunError> {
    if let Some(before) = m.previous_kinetic
        && before > b.energy_floor
        && kinetic > MAX_ENERGY_RATIO * before
    {
        return Err(unstable(
            sim,
            "kinetic_energy_growth",
            "the free particles".to_string(),
            format!(
                "their kinetic energy grew from {before:.3e} J to {kinetic:.3e} J in one step, more than \
                 {MAX_ENERGY_RATIO} times"
            ),
        ));
    }
    m.previous_kinetic = Some(kinetic);
    Ok(())
}

/// The overlap check over the neighbour pairs, the bonds and the wall
/// contacts.
pub fn check_overlaps(sim: &Simulation) -> Result<(), RunError> {
    let p = &sim.particles;
    let deep = |a: usize, b: usize| {
        let overlap = p.radius[a] + p.radius[b] - (p.position[b] - p.position[a]).norm();
        (overlap > MAX_OVERLAP * p.radius[a].min(p.radius[b])).then_some(overlap)
    };
    // The first deep pair in list order (neighbour pairs, then bonds), as
    // a serial walk finds it, searched in parallel.
    let pairs = &sim.neighbors.pairs;
    let bond = |i: usize| {
        let b = sim.bond(i);
        (b.a as usize, b.b as usize)
    };
    let first_deep = match pairs
        .par_iter()
        .position_first(|c| deep(c.a as usize, c.b as usize).is_some())
    {
        Some(i) => Some((pairs[i].a as usize, pairs[i].b as usize)),
        None => (0..sim.bond_count())
            .into_par_iter()
            .position_first(|i| {
                let (a, b) = bond(i);
                deep(a, b).is_some()
            })
            .map(bond),
    };
    if let Some((a, b)) = first_deep
        && let Some(overlap) = deep(a, b)
    {
        return Err(unstable(
            sim,
            "overlap",
            format!("pair ({a}, {b})"),
            format!(
                "overlap {overlap:.3e} m, more than {MAX_OVERLAP} of the smaller radius {:.3e} m",
                p.radius[a].min(p.radius[b])
            ),
        ));
    }
    for w in &sim.neighbors.wall_pairs {
        let (i, wall) = (w.particle as usize, &sim.walls[w.wall as usize]);
        let overlap = p.radius[i] - (p.position[i] - wall.point).dot(&wall.normal);
        if overlap > MAX_OVERLAP * p.radius[i] {
            return Err(unstable(
                sim,
                "overlap",
                format!("particle {i} and wall {}", wall.name),
                format!(
                    "overlap {overlap:.3e} m, more than {MAX_OVERLAP} of its radius {:.3e} m",
                    p.radius[i]
                ),
            ));
        }
    }
    Ok(())
}
