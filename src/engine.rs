//! The simulation state and its time step. [`Simulation::advance`] shows
//! the stages of a step in order; every container is a field of the
//! simulation, passed explicitly, with no global state.

use crate::Vec3;
use crate::detect::{Candidate, LawTable, NeighborList};
use crate::error::RunError;
use crate::geometry::{self, BodyState, IncrementGeometry, PairBodies, PairKinematics};
use crate::groups::{
    self, BondGroupDyn, BondInfo, ContactGroupDyn, MakeBondGroup, StepContext, bodies, body, pair_key,
};
use crate::integrate::{self, Integrator, KickSettings, LocalDamping, OrientationUpdate};
use crate::laws::{BondModel, ContactModel, Failure, FailureMode, Response, StoredForces};
use crate::model::{DofMask, Material, Particles, Placement, Schedule, Wall};
use crate::peers::{self, HookState, Hooks};
use crate::periodic::{self, PeriodicCell};
use crate::timing::{Stage, StageTimes};

/// Settings of the time integration.
#[derive(Clone, Debug)]
pub struct Settings {
    /// Time step, s.
    pub dt: f64,
    /// Integrator.
    pub integrator: Integrator,
    /// Local damping.
    pub damping: LocalDamping,
    /// Gravitational acceleration, m/s^2.
    pub gravity: Vec3,
    /// Where the increments of a step are measured.
    pub increments: IncrementGeometry,
    /// Steps (sorted) at whose positions the neighbour list is rebuilt
    /// whatever the skin says, as LIGGGHTS does at each `run` set-up.
    pub rebuild_at_steps: Vec<u64>,
    /// Whether the forces of step 0 advance every history by one increment
    /// from the velocities the particles have at step 0, as YADE's
    /// iteration 0 counts the velocities set before `O.run` although nothing
    /// has moved yet (docs/peers/yade.md, trap 1). Off: step 0 only
    /// evaluates the forces.
    pub increment_at_setup: bool,
    /// Whether gravity is part of the force of a fixed (or driven) degree
    /// of freedom, as it is by default. Off, as in YADE's NewtonIntegrator
    /// (a blocked DOF gets no gravity), the recorded force of a fixed
    /// component is only what the contacts and bonds apply. The motion is
    /// the same either way: a fixed component does not feel its force.
    pub gravity_on_fixed_dofs: bool,
    /// Steps (sorted) at which a peer's `run` set-up is mirrored, as
    /// LAMMPS's: before the step, the prescribed velocities of the coming
    /// interval are set and the forces computed again at the same positions
    /// without advancing any history (step 0: the initial forces see the
    /// first interval's velocities).
    pub setup_at_steps: Vec<u64>,
    /// Steps (sorted, > 0) at which a YADE stage starts (new velocities
    /// set before an `O.run`): the forces of the step take their increments
    /// with the coming interval's prescribed velocities, before anything has
    /// moved with them, as `increment_at_setup` does at step 0.
    pub stage_at_steps: Vec<u64>,
    /// How orientations are advanced.
    pub orientation_update: OrientationUpdate,
    /// The arithmetic of the velocity-Verlet kicks.
    pub kick_arithmetic: integrate::KickArithmetic,
    /// The order in which bond loads are added to the particles.
    pub bond_sum_order: peers::lammps::BondSumOrder,
}

/// A bond break, as written to `breaks.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct BreakEvent {
    /// Step at which the bond broke.
    pub step: u64,
    /// Time, s.
    pub time: f64,
    /// First particle.
    pub a: u32,
    /// Second particle.
    pub b: u32,
    /// Name of the bond law.
    pub law: &'static str,
    /// Failure mode.
    pub mode: FailureMode,
    /// Normal stress at failure, tension positive, Pa.
    pub sigma: f64,
    /// Shear stress at failure, Pa.
    pub tau: f64,
    /// Strength crossed, Pa.
    pub strength: f64,
}

/// Contact-law lookup by pair of materials.
#[derive(Clone, Debug, Default)]
pub struct MaterialPairs {
    /// Number of materials.
    pub count: usize,
    /// Contact law index for each ordered pair of materials (row-major).
    pub contact: Vec<Option<u16>>,
    /// Bond law index for each ordered pair of materials (row-major).
    pub bond: Vec<Option<u16>>,
}

impl LawTable for MaterialPairs {
    fn sphere_law(&self, ma: u16, mb: u16) -> Option<u16> {
        self.contact[ma as usize * self.count + mb as usize]
    }
    fn wall_law(&self, mw: u16, mp: u16) -> Option<u16> {
        self.contact[mw as usize * self.count + mp as usize]
    }
}

/// Energies of the system, J.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energy {
    /// Translational plus rotational kinetic energy (from stored velocities).
    pub kinetic: f64,
    /// Strain energy stored in intact bonds.
    pub bond_strain: f64,
    /// Strain energy stored in frictional contacts.
    pub contact_strain: f64,
    /// Gravitational potential energy, -m g.x.
    pub gravitational: f64,
}

impl Energy {
    /// The sum of all terms.
    pub fn total(&self) -> f64 {
        self.kinetic + self.bond_strain + self.contact_strain + self.gravitational
    }
}

/// A bond as the scene builder makes it (at step 0); the law's group turns
/// it into its typed record ([`crate::laws::BondLaw::new_state`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewBond {
    /// First particle (a < b).
    pub a: u32,
    /// Second particle.
    pub b: u32,
    /// Index of the bond law.
    pub law: u16,
    /// Index of the contact law acting in parallel, if any.
    pub contact_law: Option<u16>,
    /// Unit normal from a to b.
    pub normal: Vec3,
    /// Centre distance, m.
    pub distance: f64,
    /// Drawn tensile strength, Pa.
    pub tensile_strength: f64,
    /// Drawn shear strength (or cohesion), Pa.
    pub shear_strength: f64,
}

/// Verlet's second half kick: its share of the step, and where its damping
/// estimates the velocity (at the end of the step), in steps.
const SECOND_HALF_KICK: (f64, f64) = (0.5, 0.5);

/// The contact groups holding this step's sphere-sphere and sphere-wall
/// loads, when at most one group holds each.
type ScatterGroups = (Option<usize>, Option<usize>);

/// A complete simulation.
#[derive(Debug)]
pub struct Simulation {
    /// The particles.
    pub particles: Particles,
    /// The walls.
    pub walls: Vec<Wall>,
    /// Materials, by index.
    pub materials: Vec<Material>,
    /// Contact laws, by index (the scene's table; the pairs live in
    /// [`Simulation::contact_groups`]).
    pub contact_laws: Vec<ContactModel>,
    /// Bond laws, by index.
    pub bond_laws: Vec<BondModel>,
    /// Which law acts between which materials.
    pub pairs: MaterialPairs,
    /// Neighbour candidates (their histories are in the contact groups).
    pub neighbors: NeighborList,
    /// One group per contact law (same index), holding its candidates with
    /// their typed histories.
    pub contact_groups: Vec<Box<dyn ContactGroupDyn>>,
    /// One group per (bond law, parallel contact law) of the scene's bonds.
    pub bond_groups: Vec<Box<dyn BondGroupDyn>>,
    /// Where each bond of the whole list (sorted by pair) lives: (group,
    /// index in the group).
    bond_slots: Vec<(u32, u32)>,
    /// The pair key of each bond of the whole list, sorted.
    bond_keys: Vec<u64>,
    /// Prescribed motions of particles.
    pub schedules: Vec<Schedule>,
    /// Integration settings.
    pub settings: Settings,
    /// Current step.
    pub step: u64,
    /// Current time, s.
    pub time: f64,
    /// Breaks that happened since they were last taken.
    pub breaks: Vec<BreakEvent>,
    /// Total number of breaks.
    pub broken_bonds: usize,
    /// The periodic cell, if any axis repeats (`src/periodic.rs`).
    pub periodic: Option<PeriodicCell>,
    pub(crate) ready: bool,
    /// The peers' hooks the settings ask for (none for a native scene),
    /// made once when the simulation is assembled.
    hooks: Hooks,
    /// Scratch for the ordered merge of the groups' loads.
    cursors: Vec<(usize, usize)>,
    /// The largest `b - a` over the listed pairs and the bonds
    /// ([`groups::index_reach`]), set whenever the groups get their pairs.
    load_reach: u32,
    /// Scratch for the failures of one computation: (bond index, group, failure).
    failures: Vec<(u32, u32, Failure)>,
    /// Scratch for the pairs kept listed however far apart at a rebuild.
    kept_apart: Vec<Candidate>,
    /// Per particle, the position and step its segment started from, for
    /// the schedules that place from there ([`Schedule::placement`]); empty
    /// otherwise.
    pub(crate) anchors: Vec<(Vec3, u64)>,
    /// LAMMPS's bond list, when the bond loads are added in its order
    /// ([`peers::lammps::BondSumOrder::Lammps`]).
    pub(crate) lammps_bonds: Option<peers::lammps::BondList>,
    /// Wall time spent in each stage of the step since the simulation was
    /// made (not saved in checkpoints).
    pub timing: StageTimes,
}

/// The contact candidates in list order, each with its group and index there.
struct ContactsInOrder<'a> {
    sim: &'a Simulation,
    next: usize,
    cursors: Vec<usize>,
}

impl<'a> Iterator for ContactsInOrder<'a> {
    type Item = (Candidate, &'a dyn ContactGroupDyn, usize);
    fn next(&mut self) -> Option<Self::Item> {
        let c = *self.sim.neighbors.pairs.get(self.next)?;
        self.next += 1;
        let g = c.law as usize;
        let i = self.cursors[g];
        self.cursors[g] += 1;
        Some((c, &*self.sim.contact_groups[g], i))
    }
}

impl Simulation {
    /// Assembles a simulation. Forces are computed on the first call to
    /// [`Simulation::initialize`] (or [`Simulation::advance`]).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        particles: Particles,
        walls: Vec<Wall>,
        materials: Vec<Material>,
        contact_laws: Vec<ContactModel>,
        bond_laws: Vec<BondModel>,
        pairs: MaterialPairs,
        bonds: Vec<NewBond>,
        schedules: Vec<Schedule>,
        settings: Settings,
        skin: f64,
    ) -> Self {
        let mut bonds = bonds;
        // Sorted by pair, so a pair's bond is found by binary search.
        bonds.sort_unstable_by_key(|x| pair_key(x.a, x.b));
        let bonded: Vec<(u32, u32)> = bonds.iter().map(|b| (b.a, b.b)).collect();
        let neighbors = NeighborList::new(skin, particles.len(), &bonded);
        let contact_groups = groups::contact_groups(&contact_laws);
        // One group per (bond law, contact law) in order of first use.
        let mut keys: Vec<(u16, Option<u16>)> = Vec::new();
        let mut bond_groups: Vec<Box<dyn BondGroupDyn>> = Vec::new();
        let mut bond_slots = Vec::with_capacity(bonds.len());
        for (id, nb) in bonds.iter().enumerate() {
            let key = (nb.law, nb.contact_law);
            let g = match keys.iter().position(|k| *k == key) {
                Some(g) => g,
                None => {
                    keys.push(key);
                    let contact = nb.contact_law.map(|c| &contact_laws[c as usize]);
                    bond_groups.push(bond_laws[nb.law as usize].visit(MakeBondGroup { contact }));
                    keys.len() - 1
                }
            };
            let group = &mut bond_groups[g];
            bond_slots.push((g as u32, group.len() as u32));
            group.push(
                nb.a,
                nb.b,
                id as u32,
                nb.normal,
                nb.distance,
                nb.tensile_strength,
                nb.shear_strength,
            );
        }
        let hooks = peers::hooks(&settings, &schedules);
        let lammps_bonds = (settings.bond_sum_order == peers::lammps::BondSumOrder::Lammps)
            .then(|| peers::lammps::BondList::new(particles.len(), &bonded));
        Self {
            particles,
            walls,
            materials,
            contact_laws,
            bond_laws,
            pairs,
            neighbors,
            contact_groups,
            bond_groups,
            bond_slots,
            bond_keys: bonds.iter().map(|b| pair_key(b.a, b.b)).collect(),
            schedules,
            settings,
            step: 0,
            time: 0.0,
            breaks: Vec::new(),
            broken_bonds: 0,
            periodic: None,
            ready: false,
            hooks,
            cursors: Vec::new(),
            load_reach: 0,
            failures: Vec::new(),
            kept_apart: Vec::new(),
            anchors: Vec::new(),
            lammps_bonds,
            timing: StageTimes::default(),
        }
    }

    /// Computes the forces at step 0 (no history is advanced: nothing has
    /// moved yet, unless a peer's hook says otherwise). Called once; later
    /// calls do nothing.
    pub fn initialize(&mut self) {
        if self.ready {
            return;
        }
        self.ready = true;
        self.ensure_neighbors();
        // Allocated here, not in the step loop.
        if self.schedules.iter().any(|s| s.placement != Placement::Integrated) {
            self.anchors = vec![(Vec3::zeros(), 0); self.particles.len()];
        }
        let mut state = HookState {
            step: self.step,
            t_mid: self.time + 0.5 * self.settings.dt,
            dt: self.settings.dt,
            particles: &mut self.particles,
            schedules: &self.schedules,
            anchors: &mut self.anchors,
        };
        let advance = self.hooks.at_setup(&mut state);
        self.compute_forces(advance);
    }

    /// Builds the neighbour list if it does not match the particles yet.
    fn ensure_neighbors(&mut self) {
        if self
            .neighbors
            .needs_rebuild_in(&self.particles, &self.walls, self.periodic.as_ref())
        {
            self.rebuild_neighbors();
        }
    }

    /// Rebuilds the candidate lists and hands each law's group its pairs.
    fn rebuild_neighbors(&mut self) {
        // A pair whose law keeps its history however far apart (JCFpm's
        // neverErase, as YADE keeps the interaction) stays a candidate when
        // it has left the reach.
        self.kept_apart.clear();
        for g in &self.contact_groups {
            g.kept_apart(&mut self.kept_apart);
        }
        self.neighbors
            .rebuild_in(&self.particles, &self.walls, &self.pairs, self.periodic.as_ref());
        let listed = self.neighbors.pairs.len();
        for &c in &self.kept_apart {
            let key = pair_key(c.a, c.b);
            if self.neighbors.pairs[..listed]
                .binary_search_by_key(&key, |n| pair_key(n.a, n.b))
                .is_err()
            {
                self.neighbors.pairs.push(c);
            }
        }
        if self.neighbors.pairs.len() > listed {
            self.neighbors.pairs.sort_unstable_by_key(|n| pair_key(n.a, n.b));
        }
        for g in &mut self.contact_groups {
            g.rebuild(
                &self.neighbors.pairs,
                &self.neighbors.wall_pairs,
                &self.particles,
                &self.walls,
                self.periodic.as_ref(),
            );
        }
        self.refresh_load_reach();
    }

    /// Sets [`Simulation::load_reach`] from the listed pairs and the bonds:
    /// called whenever the contact groups get their pairs (a rebuild, a
    /// restored checkpoint).
    pub(crate) fn refresh_load_reach(&mut self) {
        let pairs = self.neighbors.pairs.iter().map(|c| (c.a, c.b));
        let bonds = self.bond_keys.iter().map(|&k| ((k >> 32) as u32, k as u32));
        self.load_reach = groups::index_reach(pairs.chain(bonds));
    }

    /// Sets the time step. At step 0 the set-up forces are computed again
    /// with it (they may depend on it: LIGGGHTS's rolling torque adds one
    /// increment at set-up); no history is advanced, so for every other law
    /// this changes nothing.
    ///
    /// With `increment_at_setup`, step 0 advanced the histories: setting the
    /// time step after that would count that increment twice, so it panics.
    pub fn set_time_step(&mut self, dt: f64) {
        assert!(
            !(self.ready && self.step == 0 && self.settings.increment_at_setup),
            "set_time_step after the forces of step 0 were computed with increment_at_setup"
        );
        self.settings.dt = dt;
        if self.ready && self.step == 0 {
            self.compute_forces(false);
        }
    }

    /// One time step, from step n to n+1. The stages, in order:
    /// 0. the peers' hooks at the start of a step (a rebuild or a set-up they ask for);
    /// 1. kick (the whole step for leap-frog, half for Verlet) with the forces of step n;
    /// 2. prescribed velocities for the coming interval;
    /// 3. drift of particles and walls;
    /// 4. broad phase, only when something may have moved beyond the skin;
    /// 5. contact and bond forces at step n+1 (breaks are recorded here);
    /// 6. Verlet's second half kick.
    pub fn advance(&mut self) -> Result<(), RunError> {
        self.initialize();
        let dt = self.settings.dt;
        let t_mid = self.time + 0.5 * dt;
        // 0. hooks at the start of the step
        self.step_start_hooks(t_mid);
        let bad = if self.hooks.is_empty() {
            // 1.-3. in one pass over the particles, with no hook between
            // them (timed as the drift)
            let t = self.timing.start();
            let kick = self.kick_settings(self.first_kick_share());
            let bad = integrate::kick_and_drift(&mut self.particles, &self.schedules, t_mid, kick);
            self.drift_walls_and_cell(t_mid);
            self.timing.add(Stage::Drift, t);
            bad
        } else {
            // 1. kick
            let t = self.timing.start();
            self.first_kick();
            // 2. prescribed motion, at the middle of the interval
            integrate::prescribe(&mut self.particles, &self.schedules, t_mid);
            self.timing.add(Stage::Kick, t);
            // 3. drift
            let t = self.timing.start();
            let bad = self.drift(t_mid);
            self.timing.add(Stage::Drift, t);
            bad
        };
        if let Some(particle) = bad {
            return Err(RunError::NonFinite {
                step: self.step,
                particle,
                quantity: "position or angular velocity",
            });
        }
        if let Some(e) = self.periodic_too_short() {
            return Err(e);
        }
        // 4. broad phase
        let t = self.timing.start();
        if self
            .neighbors
            .needs_rebuild_in(&self.particles, &self.walls, self.periodic.as_ref())
        {
            self.rebuild_neighbors();
        }
        self.timing.add(Stage::Neighbors, t);
        // 5. forces (after the hooks that set the coming interval's motion
        // first, as a YADE stage start does)
        let mut state = HookState {
            step: self.step,
            t_mid: self.time + 0.5 * dt,
            dt,
            particles: &mut self.particles,
            schedules: &self.schedules,
            anchors: &mut self.anchors,
        };
        let t = self.timing.start();
        self.hooks.before_forces(&mut state);
        self.timing.add(Stage::Hooks, t);
        // 6. Verlet's second half kick: with no hook, in the pass that adds
        // the loads where it runs by particle ranges
        let kick = (self.hooks.is_empty() && self.settings.integrator == Integrator::VelocityVerlet)
            .then(|| self.kick_settings(SECOND_HALF_KICK));
        if !self.compute_forces_and_kick(true, kick) {
            let t = self.timing.start();
            self.second_kick();
            self.timing.add(Stage::Kick, t);
        }
        Ok(())
    }

    /// The first kick's share of the step and where its damping estimates
    /// the velocity, in steps.
    fn first_kick_share(&self) -> (f64, f64) {
        match self.settings.integrator {
            Integrator::VelocityVerlet => (0.5, 0.0),
            Integrator::LeapFrog => (1.0, 0.5),
        }
    }

    /// The settings of a kick of `(share, estimate_offset)`.
    fn kick_settings(&self, (fraction, estimate_offset): (f64, f64)) -> KickSettings {
        let s = &self.settings;
        KickSettings {
            gravity: s.gravity,
            damping: s.damping,
            dt: s.dt,
            fraction,
            estimate_offset,
        }
    }

    /// Stage 0: what the peers' hooks do at the start of a step.
    fn step_start_hooks(&mut self, t_mid: f64) {
        let mut state = HookState {
            step: self.step,
            t_mid,
            dt: self.settings.dt,
            particles: &mut self.particles,
            schedules: &self.schedules,
            anchors: &mut self.anchors,
        };
        let t = self.timing.start();
        let actions = self.hooks.at_step_start(&mut state);
        self.timing.add(Stage::Hooks, t);
        if actions.rebuild_neighbors {
            let t = self.timing.start();
            self.rebuild_neighbors();
            self.timing.add(Stage::Neighbors, t);
        }
        if actions.recompute_forces {
            self.compute_forces(false);
        }
    }

    /// Stage 1: the whole kick of leap-frog, or Verlet's first half.
    fn first_kick(&mut self) {
        let s = &self.settings;
        // A peer's hook may do Verlet's half kick its own way.
        if s.integrator == Integrator::VelocityVerlet && self.hooks.half_kick(&mut self.particles, s.dt) {
            return;
        }
        let (fraction, offset) = self.first_kick_share();
        integrate::kick(&mut self.particles, s.gravity, s.damping, s.dt, fraction, offset);
    }

    /// Stage 3: particles, walls and the periodic cell move through the
    /// interval whose middle is `t_mid`; the step count advances. Returns
    /// the first particle gone non-finite, if any.
    fn drift(&mut self, t_mid: f64) -> Option<usize> {
        let dt = self.settings.dt;
        let mut state = HookState {
            step: self.step,
            t_mid,
            dt,
            particles: &mut self.particles,
            schedules: &self.schedules,
            anchors: &mut self.anchors,
        };
        self.hooks.before_drift(&mut state);
        let bad = self
            .hooks
            .drift(&mut self.particles, dt)
            .unwrap_or_else(|| integrate::drift(&mut self.particles, dt));
        let mut state = HookState {
            step: self.step,
            t_mid,
            dt,
            particles: &mut self.particles,
            schedules: &self.schedules,
            anchors: &mut self.anchors,
        };
        self.hooks.after_drift(&mut state);
        self.drift_walls_and_cell(t_mid);
        bad
    }

    /// The rest of stage 3 after the particles: walls and the periodic
    /// cell move; the step count advances.
    fn drift_walls_and_cell(&mut self, t_mid: f64) {
        let dt = self.settings.dt;
        for wall in &mut self.walls {
            wall.velocity = wall.schedule.at(t_mid).0;
            wall.point += wall.velocity * dt;
        }
        if let Some(cell) = &mut self.periodic {
            cell.advance(dt);
        }
        self.step += 1;
        self.time = self.step as f64 * dt;
    }

    /// Stage 6: Verlet's second half kick (nothing for leap-frog).
    fn second_kick(&mut self) {
        let s = &self.settings;
        if s.integrator == Integrator::VelocityVerlet && !self.hooks.half_kick(&mut self.particles, s.dt) {
            let (fraction, offset) = SECOND_HALF_KICK;
            integrate::kick(&mut self.particles, s.gravity, s.damping, s.dt, fraction, offset);
        }
    }

    /// Resets and accumulates all forces and torques at the current positions.
    /// With `advance` false, histories are not advanced.
    fn compute_forces(&mut self, advance: bool) {
        self.compute_forces_and_kick(advance, None);
    }

    /// [`Simulation::compute_forces`], then `kick` in the pass that adds
    /// the loads when they are added by particle ranges; true if the kick
    /// was done.
    fn compute_forces_and_kick(&mut self, advance: bool, kick: Option<KickSettings>) -> bool {
        let t = self.timing.start();
        let g = self.settings.gravity;
        let p = &mut self.particles;
        for i in 0..p.len() {
            p.force[i] = g * p.mass[i];
            p.torque[i] = Vec3::zeros();
        }
        self.hooks.after_force_reset(p);
        for w in &mut self.walls {
            w.force = Vec3::zeros();
        }

        // Every pair's load is computed on its own (in parallel, one loop
        // per law group), then the loads are added to the particles in list
        // order, contacts first, bonds next and walls last, so the sums are
        // the same whatever the thread count and the grouping.
        let ctx = StepContext {
            particles: &self.particles,
            scheme: self.settings.increments,
            dt: self.settings.dt,
            advance,
            cell: self.periodic.as_ref(),
        };
        self.timing.add(Stage::Sum, t);
        let t = self.timing.start();
        for group in &mut self.contact_groups {
            group.compute(&ctx);
        }
        self.timing.add(Stage::Contacts, t);
        let t = self.timing.start();
        for group in &mut self.bond_groups {
            group.compute(&ctx);
        }
        self.timing.add(Stage::Bonds, t);
        let t = self.timing.start();
        for group in &mut self.contact_groups {
            group.compute_walls(&ctx, &self.walls);
        }
        self.timing.add(Stage::Walls, t);
        let t = self.timing.start();
        let by_range = self.scatter_by_range();
        let p = &mut self.particles;
        if let Some((contacts, walls)) = by_range {
            // Every sum bit for bit the serial one below (scatter_loads_by_range).
            let contact_loads = contacts.map_or(&[][..], |g| self.contact_groups[g].loads());
            let wall_loads = walls.map_or(&[][..], |g| self.contact_groups[g].wall_loads());
            let bond_loads = self.bond_groups.first().map_or(&[][..], |g| g.loads());
            groups::scatter_loads_by_range(
                contact_loads,
                bond_loads,
                wall_loads,
                self.load_reach,
                kick,
                p,
                &mut self.walls,
            );
        } else if let Some(list) = &self.lammps_bonds {
            // LAMMPS's order (bond_sum_order = "lammps")
            let (contacts, bonds, slots) = (&self.contact_groups, &self.bond_groups, &self.bond_slots);
            peers::lammps::scatter_loads(list, contacts, bonds, slots, &mut self.cursors, p);
        } else {
            groups::scatter_contact_loads(&self.contact_groups, &mut self.cursors, p);
            if self.bond_groups.len() == 1 {
                for load in self.bond_groups[0].loads().iter().flat_map(|c| c.loads()) {
                    load.scatter(p);
                }
            } else {
                for &(g, i) in &self.bond_slots {
                    self.bond_groups[g as usize].load(i as usize).scatter(p);
                }
            }
        }
        self.failures.clear();
        for (g, group) in self.bond_groups.iter().enumerate() {
            for chunk in group.loads() {
                for &(i, f) in chunk.failures() {
                    self.failures.push((group.id(i), g as u32, f));
                }
            }
        }
        // Breaks in bond-list order.
        self.failures.sort_unstable_by_key(|f| f.0);
        if let Some(list) = &mut self.lammps_bonds {
            list.remove(self.failures.iter().map(|f| f.0));
        }
        for &(id, g, f) in &self.failures {
            let (_, i) = self.bond_slots[id as usize];
            let info = self.bond_groups[g as usize].info(i as usize);
            self.broken_bonds += 1;
            self.breaks.push(BreakEvent {
                step: self.step,
                time: self.time,
                a: info.a,
                b: info.b,
                law: info.law,
                mode: f.mode,
                sigma: f.sigma,
                tau: f.tau,
                strength: f.strength,
            });
        }
        if by_range.is_none() {
            groups::scatter_wall_loads(
                &self.contact_groups,
                &self.neighbors.wall_pairs,
                &mut self.cursors,
                &mut self.particles,
                &mut self.walls,
            );
        }
        self.timing.add(Stage::Sum, t);
        by_range.is_some() && kick.is_some()
    }

    /// Whether this step's loads are added by ranges of particles in
    /// parallel ([`groups::scatter_loads_by_range`]), and then the contact
    /// groups holding the sphere-sphere and the sphere-wall loads. It needs
    /// at most one group of each kind with loads (several are merged in
    /// list order on one thread), the native order of bond sums, two
    /// threads, and two ranges of particles. The sums are the same either
    /// way; one thread keeps the serial loop, which reads each load once.
    /// Whether the loads of the last force computation were added by
    /// particle ranges in parallel (see [`groups::scatter_loads_by_range`]);
    /// for tests and profiles, since the sums are the same either way.
    pub fn loads_summed_by_range(&self) -> bool {
        self.scatter_by_range().is_some()
    }

    fn scatter_by_range(&self) -> Option<ScatterGroups> {
        if self.lammps_bonds.is_some()
            || self.bond_groups.len() > 1
            || rayon::current_num_threads() < 2
            || self.particles.len() < 2 * groups::SCATTER_RANGE_MIN
        {
            return None;
        }
        let single = |has: &dyn Fn(&dyn ContactGroupDyn) -> bool| -> Result<Option<usize>, ()> {
            let mut with = self.contact_groups.iter().enumerate().filter(|(_, g)| has(g.as_ref()));
            match (with.next(), with.next()) {
                (None, _) => Ok(None),
                (Some((i, _)), None) => Ok(Some(i)),
                _ => Err(()),
            }
        };
        let contacts = single(&|g| g.loads().iter().any(|c| !c.is_empty())).ok()?;
        let walls = single(&|g| !g.wall_loads().is_empty()).ok()?;
        Some((contacts, walls))
    }

    /// Kinematics of particles `a`, `b` now, with their relative velocity at
    /// the contact but without increments.
    pub fn pair_kinematics(&self, a: usize, b: usize) -> PairKinematics<'static> {
        let (body_a, body_b) = self.pair_states(a, b);
        let mut k = geometry::sphere_sphere_at_rest(&body_a, &body_b, self.settings.dt);
        // Damped laws report forces that depend on the relative velocity.
        geometry::with_relative_velocity(&mut k, &body_a, &body_b);
        k
    }

    /// Calls `f` with the kinematics of particles `a`, `b` now, as
    /// [`Simulation::pair_kinematics`] gives them, together with their raw
    /// states, which the laws that mirror a peer read.
    pub fn with_pair_kinematics<R>(&self, a: usize, b: usize, f: impl FnOnce(&PairKinematics) -> R) -> R {
        let raw = self.pair_bodies(a, b);
        f(&PairKinematics {
            bodies: Some(&raw),
            ..self.pair_kinematics(a, b)
        })
    }

    /// The raw states of particles `a` and `b`, which the laws that mirror a
    /// peer read ([`PairKinematics::bodies`]).
    pub fn pair_bodies(&self, a: usize, b: usize) -> PairBodies {
        let (body_a, body_b) = self.pair_states(a, b);
        bodies(&self.particles, a, b, &body_a, &body_b)
    }

    /// The states of particles `a` and `b`, B at its image nearest to A in a
    /// periodic cell.
    pub fn pair_states(&self, a: usize, b: usize) -> (BodyState, BodyState) {
        periodic::pair_states(
            self.periodic.as_ref(),
            body(&self.particles, a),
            body(&self.particles, b),
        )
    }

    /// The contact candidates in list order, each with its law's group and
    /// its index there.
    fn contacts_in_order(&self) -> ContactsInOrder<'_> {
        ContactsInOrder {
            sim: self,
            next: 0,
            cursors: vec![0; self.contact_groups.len()],
        }
    }

    /// Number of bonds, intact and broken.
    pub fn bond_count(&self) -> usize {
        self.bond_slots.len()
    }

    /// Bond `i` of the whole list (sorted by pair).
    pub fn bond(&self, i: usize) -> BondInfo {
        let (g, j) = self.bond_slots[i];
        self.bond_groups[g as usize].info(j as usize)
    }

    /// Every bond, in list order.
    pub fn bonds(&self) -> impl Iterator<Item = BondInfo> + '_ {
        (0..self.bond_count()).map(|i| self.bond(i))
    }

    /// The typed state of bond `i`, if its law's state is an `S`
    /// (e.g. [`crate::laws::BondState`] for the parallel-bond laws).
    pub fn bond_state<S: 'static>(&self, i: usize) -> Option<&S> {
        let (g, j) = self.bond_slots[i];
        self.bond_groups[g as usize].state_any(j as usize).downcast_ref()
    }

    /// The typed state of bond `i`, to change it.
    pub fn bond_state_mut<S: 'static>(&mut self, i: usize) -> Option<&mut S> {
        let (g, j) = self.bond_slots[i];
        self.bond_groups[g as usize].state_any_mut(j as usize).downcast_mut()
    }

    /// Marks bond `i` intact or broken, recording no break.
    pub fn set_bond_intact(&mut self, i: usize, intact: bool) {
        let (g, j) = self.bond_slots[i];
        self.bond_groups[g as usize].set_intact(j as usize, intact);
    }

    /// The forces bond `i` stores.
    pub fn bond_stored(&self, i: usize) -> StoredForces {
        let (g, j) = self.bond_slots[i];
        self.bond_groups[g as usize].stored(j as usize)
    }

    /// What bond `i`'s law and its parallel contact carry now, each if it
    /// acts (the law: while intact, or always for a YADE law; the contact:
    /// unless excluded).
    pub fn bond_reports(&self, i: usize) -> (Option<Response>, Option<Response>) {
        let (g, j) = self.bond_slots[i];
        let info = self.bond_groups[g as usize].info(j as usize);
        self.with_pair_kinematics(info.a as usize, info.b as usize, |k| {
            self.bond_groups[g as usize].reports(j as usize, k)
        })
    }

    /// Gives intact bond `i`, whose parallel contact pushes, the contact's
    /// normal force as tension (so the pair starts in equilibrium); false if
    /// its law has no such state or the contact does not push.
    pub fn preload_bond(&mut self, i: usize) -> bool {
        let (g, j) = self.bond_slots[i];
        let info = self.bond_groups[g as usize].info(j as usize);
        let k = self.pair_kinematics(info.a as usize, info.b as usize);
        self.bond_groups[g as usize].preload(j as usize, &k)
    }

    /// How many unbonded candidates are in contact now, as their laws say.
    pub fn active_contact_count(&self) -> usize {
        self.contacts_in_order()
            .filter(|(c, g, i)| g.is_active(*i, &self.pair_kinematics(c.a as usize, c.b as usize)))
            .count()
    }

    /// The pairs that carry something now, as `contacts.csv` lists them for
    /// `pairs = "all"`: every bond (intact or broken), in bond-list order,
    /// then every unbonded pair of the neighbour list in contact
    /// ([`crate::laws::ContactLaw::is_active`]: touching, for all but YADE's
    /// JCFpm), each as `(id_a, id_b)` with `id_a < id_b`.
    pub fn active_pairs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let bonds = self.bonds().map(|b| (b.a as usize, b.b as usize));
        let contacts = self
            .contacts_in_order()
            .filter(|(c, g, i)| g.is_active(*i, &self.pair_kinematics(c.a as usize, c.b as usize)))
            .map(|(c, _, _)| (c.a as usize, c.b as usize));
        bonds.chain(contacts)
    }

    /// What every unbonded candidate in contact carries now, by the law's own
    /// report (also for the laws that read velocities), in list order.
    pub fn contact_law_reports(&self) -> impl Iterator<Item = Response> + '_ {
        self.contacts_in_order().filter_map(|(c, g, i)| {
            self.with_pair_kinematics(c.a as usize, c.b as usize, |k| {
                g.is_active(i, k).then(|| g.law_report(i, k))
            })
        })
    }

    /// The group and index of the unbonded candidate (a, b), a < b.
    fn find_contact(&self, a: usize, b: usize) -> Option<(&dyn ContactGroupDyn, usize)> {
        let key = pair_key(a as u32, b as u32);
        let i = self
            .neighbors
            .pairs
            .binary_search_by_key(&key, |c| pair_key(c.a, c.b))
            .ok()?;
        let g = &*self.contact_groups[self.neighbors.pairs[i].law as usize];
        g.find(a as u32, b as u32).map(|j| (g, j))
    }

    /// Whether the unbonded pair (a, b), a < b, of the neighbour list is in
    /// contact now, as its law says ([`crate::laws::ContactLaw::is_active`]:
    /// the spheres overlap, for every law but YADE's JCFpm).
    pub fn contact_active(&self, a: usize, b: usize) -> bool {
        match self.find_contact(a, b) {
            Some((g, i)) => g.is_active(i, &self.pair_kinematics(a, b)),
            None => false,
        }
    }

    /// The force and moment between two particles in their current state,
    /// and whether the pair is bonded, broken, in contact or neither.
    pub fn pair_report(&self, a: usize, b: usize) -> (PairStatus, Response) {
        let (lo, hi) = if a < b { (a, b) } else { (b, a) };
        let raw = self.pair_bodies(lo, hi);
        let k = PairKinematics {
            bodies: Some(&raw),
            ..self.pair_kinematics(lo, hi)
        };
        let key = pair_key(lo as u32, hi as u32);
        let bond = self.bond_keys.binary_search(&key).ok();
        let mut out = if let Some(i) = bond {
            let (g, j) = self.bond_slots[i];
            let group = &self.bond_groups[g as usize];
            let (rb, rc) = group.reports(j as usize, &k);
            let mut r = rb.unwrap_or_default();
            if let Some(rc) = rc {
                r = r.parallel(rc, k.normal);
            }
            let status = if group.info(j as usize).intact {
                PairStatus::Bonded
            } else {
                PairStatus::Broken
            };
            (status, r)
        } else {
            match self.find_contact(lo, hi) {
                Some((g, i)) if g.is_active(i, &k) => (PairStatus::Contact, g.report(i, &k)),
                _ => (PairStatus::None, Response::default()),
            }
        };
        if a > b {
            // Report as seen from the pair (a, b): the force on `b` is the
            // reaction, and the normal flips with it.
            out.1.force_on_b = -out.1.force_on_b;
            out.1.moment_on_b = -out.1.moment_on_b;
        }
        out
    }

    /// Energies of the system.
    pub fn energy(&self) -> Energy {
        let p = &self.particles;
        let mut e = Energy::default();
        for i in 0..p.len() {
            if p.fixed[i] == DofMask::ALL && p.schedule[i].is_none() {
                continue;
            }
            e.kinetic += 0.5 * p.mass[i] * p.velocity[i].norm_squared()
                + 0.5 * p.inertia[i] * p.angular_velocity[i].norm_squared();
            e.gravitational -= p.mass[i] * self.settings.gravity.dot(&p.position[i]);
        }
        for (c, g, i) in self.contacts_in_order() {
            // The laws that mirror a peer from the raw states read them here too.
            e.contact_strain += self.with_pair_kinematics(c.a as usize, c.b as usize, |k| g.strain_energy(i, k));
        }
        let mut wall_cursors = vec![0usize; self.contact_groups.len()];
        for w in &self.neighbors.wall_pairs {
            let wall = &self.walls[w.wall as usize];
            let k = geometry::wall_sphere(
                wall.point,
                wall.normal,
                wall.velocity,
                &body(p, w.particle as usize),
                None,
                0.0,
                false,
            );
            let g = w.law as usize;
            e.contact_strain += self.contact_groups[g].wall_strain_energy(wall_cursors[g], &k);
            wall_cursors[g] += 1;
        }
        for &(g, j) in &self.bond_slots {
            let group = &self.bond_groups[g as usize];
            let info = group.info(j as usize);
            let (contact, bond) =
                self.with_pair_kinematics(info.a as usize, info.b as usize, |k| group.strain_energy(j as usize, k));
            e.contact_strain += contact;
            e.bond_strain += bond;
        }
        e
    }

    /// PFC's critical time-step estimate, s: the smallest over free particles
    /// of sqrt(m / k_translation) and sqrt(I / k_rotation), where the
    /// stiffnesses sum the particle's bonds and current contacts. A particle
    /// with neither is given one contact with a twin of itself, and one with
    /// each wall. Infinite when nothing has stiffness.
    pub fn critical_time_step(&mut self) -> f64 {
        // Only the pairs are needed, not the forces: these are computed once
        // the time step is known.
        self.ensure_neighbors();
        let p = &self.particles;
        let n = p.len();
        let mut kt = vec![0.0f64; n];
        let mut kr = vec![0.0f64; n];
        let add = |kt: &mut Vec<f64>, kr: &mut Vec<f64>, i: usize, trans: f64, rot: f64| {
            kt[i] += trans;
            kr[i] += rot;
        };
        for &(g, j) in &self.bond_slots {
            let group = &self.bond_groups[g as usize];
            let info = group.info(j as usize);
            let (a, b) = (info.a as usize, info.b as usize);
            let k = self.pair_kinematics(a, b);
            let (trans, shear, rot) = group.stiffness(j as usize, &k);
            add(&mut kt, &mut kr, a, trans, rot + shear * k.branch_a.norm_squared());
            add(&mut kt, &mut kr, b, trans, rot + shear * k.branch_b.norm_squared());
        }
        for (c, g, _) in self.contacts_in_order() {
            let (a, b) = (c.a as usize, c.b as usize);
            let k = self.pair_kinematics(a, b);
            if !k.touching() {
                continue;
            }
            let (kn, ks) = g.stiffness(&k);
            add(&mut kt, &mut kr, a, kn.max(ks), ks * k.branch_a.norm_squared());
            add(&mut kt, &mut kr, b, kn.max(ks), ks * k.branch_b.norm_squared());
        }
        let mut dt = f64::INFINITY;
        for i in 0..n {
            if p.fixed[i] == DofMask::ALL {
                continue;
            }
            let (mut t, mut r) = (kt[i], kr[i]);
            if t == 0.0 {
                let r_i = p.radius[i];
                let m = p.material[i];
                // A twin touching it, and each wall touching it.
                let me = body(p, i);
                let twin_at = BodyState {
                    position: me.position + Vec3::x() * (2.0 * r_i),
                    ..me
                };
                if let Some(l) = self.pairs.sphere_law(m, m) {
                    let group = &self.contact_groups[l as usize];
                    let (kn, ks) = group.stiffness(&geometry::sphere_sphere_at_rest(&me, &twin_at, 0.0));
                    t = t.max(kn.max(ks));
                    r = r.max(ks * r_i * r_i);
                }
                for w in &self.walls {
                    if let Some(l) = self.pairs.wall_law(w.material, m) {
                        let group = &self.contact_groups[l as usize];
                        let on_wall =
                            geometry::wall_sphere(Vec3::zeros(), Vec3::z(), Vec3::zeros(), &me, None, 0.0, false);
                        let (kn, ks) = group.stiffness(&on_wall);
                        t = t.max(kn.max(ks));
                        r = r.max(ks * r_i * r_i);
                    }
                }
            }
            if t > 0.0 {
                dt = dt.min((p.mass[i] / t).sqrt());
            }
            if r > 0.0 {
                dt = dt.min((p.inertia[i] / r).sqrt());
            }
        }
        dt
    }
}

/// What links a recorded pair at a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PairStatus {
    /// An intact bond (with the frictional contact in parallel).
    Bonded,
    /// A bond that broke; only the frictional contact remains.
    Broken,
    /// Two unbonded particles touching.
    Contact,
    /// Neither touching nor bonded.
    None,
}

impl PairStatus {
    /// Name used in `contacts.csv`.
    pub fn name(self) -> &'static str {
        match self {
            PairStatus::Bonded => "bonded",
            PairStatus::Broken => "broken",
            PairStatus::Contact => "contact",
            PairStatus::None => "none",
        }
    }
}
