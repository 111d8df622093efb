//! The simulation state and its time step. [`Simulation::advance`] shows
//! the stages of a step in order; every container is a field of the
//! simulation, passed explicitly, with no global state.

use crate::Vec3;
use crate::detect::{Bond, ContactPair, LawTable, NeighborList};
use crate::error::RunError;
use crate::geometry::{self, BodyState, IncrementGeometry, PairBodies, PairKinematics};
use crate::integrate::{self, Integrator, LocalDamping, OrientationUpdate};
use crate::laws::{BondModel, ContactModel, Failure, FailureMode, Response};
use crate::model::{DofMask, Material, Particles, Placement, Schedule, Wall};
use crate::periodic::{self, PeriodicCell};
use rayon::prelude::*;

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

/// A complete simulation.
#[derive(Debug)]
pub struct Simulation {
    /// The particles.
    pub particles: Particles,
    /// The walls.
    pub walls: Vec<Wall>,
    /// Materials, by index.
    pub materials: Vec<Material>,
    /// Contact laws, by index.
    pub contact_laws: Vec<ContactModel>,
    /// Bond laws, by index.
    pub bond_laws: Vec<BondModel>,
    /// Which law acts between which materials.
    pub pairs: MaterialPairs,
    /// Bonds, intact and broken.
    pub bonds: Vec<Bond>,
    /// Neighbour candidates with their history.
    pub neighbors: NeighborList,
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
    ready: bool,
    /// What the contact pairs that carry a force add at the current step,
    /// in list order, one list per chunk of pairs.
    contact_loads: Vec<Vec<PairLoad>>,
    /// What each bond adds at the current step, likewise.
    bond_loads: Vec<BondChunk>,
    /// Per particle, the position and step its segment started from, for
    /// the schedules that place from there ([`Schedule::placement`]); empty
    /// otherwise.
    anchors: Vec<(Vec3, u64)>,
}

#[inline]
fn body(p: &Particles, i: usize) -> BodyState {
    BodyState {
        position: p.position[i],
        velocity: p.velocity[i],
        angular_velocity: p.angular_velocity[i],
        radius: p.radius[i],
        mass: p.mass[i],
    }
}

/// The raw states of particles `a` and `b`, for the laws that read them.
#[inline]
fn bodies(p: &Particles, a: usize, b: usize, body_a: &BodyState, body_b: &BodyState) -> PairBodies {
    PairBodies::of(body_a, body_b, p.orientation[a], p.orientation[b])
}

/// Lever arms at the middle of the centre line (for the laws whose force
/// acts there): the midpoint minus each centre.
#[inline]
fn midpoint_arms(k: &mut PairKinematics, a: &BodyState, b: &BodyState) {
    let half = (a.position - b.position) * 0.5;
    k.branch_a = -half;
    k.branch_b = half;
}

/// What one pair adds to its two particles `a` and `b`: the force on B
/// (A gets minus it) and the torque about each centre.
#[derive(Clone, Copy, Debug)]
struct PairLoad {
    a: u32,
    b: u32,
    force_on_b: Vec3,
    torque_a: Vec3,
    torque_b: Vec3,
}

impl PairLoad {
    #[inline]
    fn new(a: u32, b: u32, k: &PairKinematics, r: &Response) -> Self {
        let f = r.force_on_b;
        Self {
            a,
            b,
            force_on_b: f,
            torque_a: -r.moment_on_b - k.branch_a.cross(&f),
            torque_b: r.moment_on_b + k.branch_b.cross(&f),
        }
    }

    #[inline]
    fn scatter(&self, p: &mut Particles) {
        let (a, b) = (self.a as usize, self.b as usize);
        p.force[b] += self.force_on_b;
        p.force[a] -= self.force_on_b;
        p.torque[b] += self.torque_b;
        p.torque[a] += self.torque_a;
    }
}

/// Pairs handed to one task of the parallel force loops.
const CHUNK: usize = 1024;

/// What one chunk of bonds produced at a step: its loads in list order and
/// the failures (index in the bond list, failure).
#[derive(Debug, Default)]
struct BondChunk {
    loads: Vec<PairLoad>,
    failures: Vec<(usize, Failure)>,
}

/// Per-chunk scratch space, emptied at the start of each step and reused,
/// so the force loops do not allocate once warmed up.
trait ChunkScratch: Default + Send {
    fn clear(&mut self);
}

impl ChunkScratch for Vec<PairLoad> {
    fn clear(&mut self) {
        Vec::clear(self);
    }
}

impl ChunkScratch for BondChunk {
    fn clear(&mut self) {
        self.loads.clear();
        self.failures.clear();
    }
}

/// Runs `f(start, items, scratch)` on the chunks of `items`, in parallel when
/// there is more than one, with one emptied `scratch` per chunk for what `f`
/// produces. Each item is computed on its own, so the results are the same
/// whatever the number of threads.
fn for_each_chunk<T: Send, S: ChunkScratch>(
    items: &mut [T],
    scratch: &mut Vec<S>,
    f: impl Fn(usize, &mut [T], &mut S) + Sync,
) {
    let chunks = items.len().div_ceil(CHUNK);
    if scratch.len() < chunks {
        scratch.resize_with(chunks, S::default);
    }
    scratch.truncate(chunks);
    for s in scratch.iter_mut() {
        s.clear();
    }
    if chunks <= 1 {
        if let Some(s) = scratch.first_mut() {
            f(0, items, s);
        }
        return;
    }
    items
        .par_chunks_mut(CHUNK)
        .zip(scratch.par_iter_mut())
        .enumerate()
        .for_each(|(i, (items, s))| f(i * CHUNK, items, s));
}

/// Kinematics, law and load of one candidate contact; no load when the law
/// returns no force.
#[inline]
fn contact_load<const YADE: bool>(
    c: &mut ContactPair,
    p: &Particles,
    cell: Option<&PeriodicCell>,
    laws: &[ContactModel],
    scheme: IncrementGeometry,
    dt: f64,
    advance: bool,
) -> Option<PairLoad> {
    let law = &laws[c.law as usize];
    let (body_a, body_b) = periodic::pair_states(cell, body(p, c.a as usize), body(p, c.b as usize));
    // The same kinematics as `sphere_sphere_with`, but the increments and
    // frame (a sine and cosine per pair) only where the law reads them.
    let mut k = geometry::sphere_sphere_at_rest(&body_a, &body_b, dt);
    if advance && (k.touching() || law.reads_increments_apart()) {
        if YADE {
            geometry::sphere_sphere_increments_with(scheme, &mut k, &body_a, &body_b, Some(c.normal));
        } else {
            geometry::sphere_sphere_increments_native(scheme, &mut k, &body_a, &body_b, Some(c.normal));
        }
    } else if !advance && k.touching() && law.reads_velocity() {
        geometry::with_relative_velocity(&mut k, &body_a, &body_b);
    }
    let raw;
    if law.reads_bodies() {
        raw = bodies(p, c.a as usize, c.b as usize, &body_a, &body_b);
        k.advance = advance;
        k.bodies = Some(&raw);
    }
    let r = if YADE {
        let y = yade_view(&k, p, c.a as usize, c.b as usize, c.normal);
        law.apply_yade(&k, &y, &mut c.state)
    } else {
        law.apply_native(&k, &mut c.state)
    };
    c.normal = k.normal;
    (r.force_on_b != Vec3::zeros()).then(|| PairLoad::new(c.a, c.b, &k, &r))
}

/// Kinematics, laws and load of one bond (and its parallel contact), with
/// the failure if the bond breaks at this step.
#[inline]
#[allow(clippy::too_many_arguments)]
fn bond_load<const YADE: bool>(
    bond: &mut Bond,
    p: &Particles,
    cell: Option<&PeriodicCell>,
    bond_laws: &[BondModel],
    contact_laws: &[ContactModel],
    scheme: IncrementGeometry,
    dt: f64,
    advance: bool,
) -> (PairLoad, Option<Failure>) {
    let (a, b) = (bond.a as usize, bond.b as usize);
    let (body_a, body_b) = periodic::pair_states(cell, body(p, a), body(p, b));
    let mut k = if YADE {
        geometry::sphere_sphere_with(scheme, &body_a, &body_b, Some(bond.normal), dt, advance)
    } else {
        geometry::sphere_sphere_native(scheme, &body_a, &body_b, Some(bond.normal), dt, advance)
    };
    if !advance
        && bond
            .contact_law
            .is_some_and(|cl| contact_laws[cl as usize].reads_velocity())
    {
        geometry::with_relative_velocity(&mut k, &body_a, &body_b);
    }
    let mut r = Response::default();
    let mut failure = None;
    if YADE {
        // A YADE bond law acts on its broken bond too (the scene refuses
        // YADE laws outside the YADE schemes, so only this instance needs
        // the test).
        let law = &bond_laws[bond.law as usize];
        if bond.intact || law.acts_when_broken() {
            let y = yade_view(&k, p, a, b, bond.normal);
            r = law.apply_yade(&k, &y, &mut bond.bond);
            if bond.intact && r.failure.is_some() {
                bond.intact = false;
                failure = r.failure;
            }
        }
        bond.normal = k.normal;
    } else {
        bond.normal = k.normal;
        if bond.intact {
            r = bond_laws[bond.law as usize].apply_native(&k, &mut bond.bond);
            if r.failure.is_some() {
                bond.intact = false;
                failure = r.failure;
            }
        }
    }
    if let Some(cl) = bond.contact_law {
        let rc = if YADE {
            contact_laws[cl as usize].apply(&k, &mut bond.contact)
        } else {
            contact_laws[cl as usize].apply_native(&k, &mut bond.contact)
        };
        // Only the summed force and moment are scattered: the same sums as
        // `Response::parallel`, without its diagnostics.
        r.force_on_b += rc.force_on_b;
        r.moment_on_b += rc.moment_on_b;
    }
    (PairLoad::new(bond.a, bond.b, &k, &r), failure)
}

/// YADE's ScGeom view of the pair (`a`, `b`) at this step: its first-order
/// rotations from the old normal and the orientations (the YADE increment
/// geometries only).
#[inline(never)]
fn yade_view(k: &PairKinematics, p: &Particles, a: usize, b: usize, old_normal: Vec3) -> geometry::YadeGeometry {
    let mut y = geometry::yade_rotations(k, p.angular_velocity[a], p.angular_velocity[b], Some(old_normal));
    let q = |i: usize| {
        let c = p.orientation[i].into_inner().coords;
        [c.w, c.x, c.y, c.z]
    };
    y.orientation_a = q(a);
    y.orientation_b = q(b);
    y
}

/// [`bond_load`] for the bond laws that mirror a peer from the raw body
/// states (LAMMPS's bpm/rotational): the bond's force acts at the middle of
/// the centre line, the contact's at the contact point, and a contact that
/// the law does not overlay is left out while the bond holds at the start
/// of the computation (LAMMPS's special bonds: the pair is computed before
/// the bond, so it also misses the step of the break).
#[cold]
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn peer_bond_load(
    bond: &mut Bond,
    p: &Particles,
    cell: Option<&PeriodicCell>,
    law: &BondModel,
    contact_laws: &[ContactModel],
    scheme: IncrementGeometry,
    dt: f64,
    advance: bool,
) -> (PairLoad, Option<Failure>) {
    let (a, b) = (bond.a as usize, bond.b as usize);
    let (body_a, body_b) = periodic::pair_states(cell, body(p, a), body(p, b));
    let mut k = geometry::sphere_sphere_with(scheme, &body_a, &body_b, Some(bond.normal), dt, advance);
    if !advance
        && bond
            .contact_law
            .is_some_and(|cl| contact_laws[cl as usize].reads_velocity())
    {
        geometry::with_relative_velocity(&mut k, &body_a, &body_b);
    }
    bond.normal = k.normal;
    let raw = bodies(p, a, b, &body_a, &body_b);
    let k = PairKinematics {
        advance,
        bodies: Some(&raw),
        ..k
    };
    let was_intact = bond.intact;
    let mut failure = None;
    let mut load = PairLoad::new(bond.a, bond.b, &k, &Response::default());
    if bond.intact {
        let (r, torques) = match law {
            BondModel::LammpsBpmRotational(l) => l.force_and_torques(&k, &mut bond.bond),
            _ => (law.apply(&k, &mut bond.bond), None),
        };
        if r.failure.is_some() {
            bond.intact = false;
            failure = r.failure;
        }
        let mut km = k;
        midpoint_arms(&mut km, &body_a, &body_b);
        load = PairLoad::new(bond.a, bond.b, &km, &r);
        // The peer's own torques, where the law gives them (bpm/rotational:
        // its shear torque is not bit for bit the lever arm's).
        if let Some([ta, tb]) = torques {
            load.torque_a = ta;
            load.torque_b = tb;
        }
    }
    bond.contact_excluded = was_intact && !law.overlays_contact();
    if let Some(cl) = bond.contact_law
        && !bond.contact_excluded
    {
        let rc = contact_laws[cl as usize].apply(&k, &mut bond.contact);
        let lc = PairLoad::new(bond.a, bond.b, &k, &rc);
        load.force_on_b += lc.force_on_b;
        load.torque_a += lc.torque_a;
        load.torque_b += lc.torque_b;
    }
    (load, failure)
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
        bonds: Vec<Bond>,
        schedules: Vec<Schedule>,
        settings: Settings,
        skin: f64,
    ) -> Self {
        let mut bonds = bonds;
        // Sorted by pair, so a pair's bond is found by binary search.
        bonds.sort_unstable_by_key(|x| ((x.a as u64) << 32) | x.b as u64);
        let neighbors = NeighborList::new(skin, particles.len(), &bonds);
        Self {
            particles,
            walls,
            materials,
            contact_laws,
            bond_laws,
            pairs,
            bonds,
            neighbors,
            schedules,
            settings,
            step: 0,
            time: 0.0,
            breaks: Vec::new(),
            broken_bonds: 0,
            periodic: None,
            ready: false,
            contact_loads: Vec::new(),
            bond_loads: Vec::new(),
            anchors: Vec::new(),
        }
    }

    /// Computes the forces at step 0 (no history is advanced: nothing has
    /// moved yet). Called once; later calls do nothing.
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
        if self.step == 0 {
            let dt = self.settings.dt;
            integrate::set_at_segment_starts(&mut self.particles, &self.schedules, 0.5 * dt, dt, true);
            if self.settings.setup_at_steps.first() == Some(&0) {
                integrate::prescribe(&mut self.particles, &self.schedules, 0.5 * dt);
            }
        }
        self.compute_forces(self.settings.increment_at_setup);
    }

    /// Builds the neighbour list if it does not match the particles yet.
    fn ensure_neighbors(&mut self) {
        if self
            .neighbors
            .needs_rebuild_in(&self.particles, &self.walls, self.periodic.as_ref())
        {
            self.neighbors
                .rebuild_in(&self.particles, &self.walls, &self.pairs, self.periodic.as_ref());
        }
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

    /// One time step, from step n to n+1. The stages, in order (after any
    /// rebuild asked for at step n by `rebuild_at_steps`):
    /// 1. kick (the whole step for leap-frog, half for Verlet) with the forces of step n;
    /// 2. prescribed velocities for the coming interval;
    /// 3. drift of particles and walls;
    /// 4. broad phase, only when something may have moved beyond the skin;
    /// 5. contact and bond forces at step n+1 (breaks are recorded here);
    /// 6. Verlet's second half kick.
    pub fn advance(&mut self) -> Result<(), RunError> {
        self.initialize();
        // 0. a rebuild asked for at this step's positions
        if self.settings.rebuild_at_steps.binary_search(&self.step).is_ok() {
            self.neighbors
                .rebuild_in(&self.particles, &self.walls, &self.pairs, self.periodic.as_ref());
        }
        // 0'. velocities set on particles driven by mass, where a segment starts
        let t_mid = self.time + 0.5 * self.settings.dt;
        if self.step > 0 && self.schedules.iter().any(|s| s.set_at_segment_start) {
            integrate::set_at_segment_starts(&mut self.particles, &self.schedules, t_mid, self.settings.dt, false);
        }
        // 0''. a peer's run set-up asked for at this step
        if self.step > 0 && self.settings.setup_at_steps.binary_search(&self.step).is_ok() {
            integrate::prescribe(&mut self.particles, &self.schedules, t_mid);
            self.compute_forces(false);
        }
        let s = &self.settings;
        let (dt, gravity, damping) = (s.dt, s.gravity, s.damping);
        let verlet = s.integrator == Integrator::VelocityVerlet;

        // 1. kick
        let kick_arithmetic = s.kick_arithmetic;
        let lammps_kick = verlet && kick_arithmetic != integrate::KickArithmetic::Bondlab;
        if lammps_kick {
            integrate::kick_lammps(&mut self.particles, dt, kick_arithmetic);
        } else if verlet {
            integrate::kick(&mut self.particles, gravity, damping, dt, 0.5, 0.0);
        } else {
            integrate::kick(&mut self.particles, gravity, damping, dt, 1.0, 0.5);
        }
        // 2. prescribed motion, at the middle of the interval
        integrate::prescribe(&mut self.particles, &self.schedules, t_mid);
        // 3. drift
        let anchored = !self.anchors.is_empty();
        if anchored {
            integrate::anchor_at_segment_starts(
                &self.particles,
                &self.schedules,
                &mut self.anchors,
                self.step,
                t_mid,
                dt,
            );
        }
        let bad = integrate::drift(&mut self.particles, dt, self.settings.orientation_update);
        if anchored {
            integrate::place_from_anchors(&mut self.particles, &self.schedules, &self.anchors, self.step + 1, dt);
        }
        for wall in &mut self.walls {
            wall.velocity = wall.schedule.at(t_mid).0;
            wall.point += wall.velocity * dt;
        }
        if let Some(cell) = &mut self.periodic {
            cell.advance(dt);
        }
        self.step += 1;
        self.time = self.step as f64 * dt;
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
        if self
            .neighbors
            .needs_rebuild_in(&self.particles, &self.walls, self.periodic.as_ref())
        {
            self.neighbors
                .rebuild_in(&self.particles, &self.walls, &self.pairs, self.periodic.as_ref());
        }
        // 5. forces (at a YADE stage start, with the coming interval's
        // velocities already set: its Ig2 counts them at once)
        if self.settings.stage_at_steps.binary_search(&self.step).is_ok() {
            let t_next = self.time + 0.5 * dt;
            integrate::prescribe(&mut self.particles, &self.schedules, t_next);
        }
        self.compute_forces(true);
        // 6. second half kick
        if lammps_kick {
            integrate::kick_lammps(&mut self.particles, dt, kick_arithmetic);
        } else if verlet {
            integrate::kick(&mut self.particles, gravity, damping, dt, 0.5, 0.5);
        }
        Ok(())
    }

    /// Resets and accumulates all forces and torques at the current positions.
    /// With `advance` false, histories are not advanced.
    fn compute_forces(&mut self, advance: bool) {
        let dt = self.settings.dt;
        let scheme = self.settings.increments;
        let g = self.settings.gravity;
        let p = &mut self.particles;
        for i in 0..p.len() {
            p.force[i] = g * p.mass[i];
            p.torque[i] = Vec3::zeros();
        }
        if !self.settings.gravity_on_fixed_dofs {
            for i in 0..p.len() {
                for k in 0..3 {
                    if p.fixed[i].translation(k) {
                        p.force[i][k] = 0.0;
                    }
                }
            }
        }
        for w in &mut self.walls {
            w.force = Vec3::zeros();
        }

        // Every pair's load is computed on its own (in parallel), then the
        // loads are added to the particles in list order, contacts first and
        // bonds next, so the sums are the same whatever the thread count.
        let shared = &*p;
        let cell = self.periodic.as_ref();
        let laws = &self.contact_laws;
        // The YADE increment geometries hand the laws ScGeom's view of the
        // step too: a separate instance of the loop, so the native one
        // carries nothing for them.
        let yade = scheme.is_yade();
        for_each_chunk(&mut self.neighbors.pairs, &mut self.contact_loads, |_, pairs, loads| {
            if yade {
                loads.extend(
                    pairs
                        .iter_mut()
                        .filter_map(|c| contact_load::<true>(c, shared, cell, laws, scheme, dt, advance)),
                );
            } else {
                loads.extend(
                    pairs
                        .iter_mut()
                        .filter_map(|c| contact_load::<false>(c, shared, cell, laws, scheme, dt, advance)),
                );
            }
        });
        let bond_laws = &self.bond_laws;
        if bond_laws.iter().any(BondModel::reads_bodies) {
            // A law that mirrors a peer from the raw states: its own loop, so
            // that the native laws' loop below is not changed by it.
            for_each_chunk(&mut self.bonds, &mut self.bond_loads, |start, bonds, chunk| {
                for (j, bond) in bonds.iter_mut().enumerate() {
                    let law = &bond_laws[bond.law as usize];
                    let (load, failure) = if law.reads_bodies() {
                        peer_bond_load(bond, shared, cell, law, laws, scheme, dt, advance)
                    } else if yade {
                        bond_load::<true>(bond, shared, cell, bond_laws, laws, scheme, dt, advance)
                    } else {
                        bond_load::<false>(bond, shared, cell, bond_laws, laws, scheme, dt, advance)
                    };
                    chunk.loads.push(load);
                    if let Some(f) = failure {
                        chunk.failures.push((start + j, f));
                    }
                }
            });
        } else {
            for_each_chunk(&mut self.bonds, &mut self.bond_loads, |start, bonds, chunk| {
                for (j, bond) in bonds.iter_mut().enumerate() {
                    let (load, failure) = if yade {
                        bond_load::<true>(bond, shared, cell, bond_laws, laws, scheme, dt, advance)
                    } else {
                        bond_load::<false>(bond, shared, cell, bond_laws, laws, scheme, dt, advance)
                    };
                    chunk.loads.push(load);
                    if let Some(f) = failure {
                        chunk.failures.push((start + j, f));
                    }
                }
            });
        }
        for load in self.contact_loads.iter().flatten() {
            load.scatter(p);
        }
        for load in self.bond_loads.iter().flat_map(|c| &c.loads) {
            load.scatter(p);
        }
        for &(i, f) in self.bond_loads.iter().flat_map(|c| &c.failures) {
            let bond = &self.bonds[i];
            self.broken_bonds += 1;
            self.breaks.push(BreakEvent {
                step: self.step,
                time: self.time,
                a: bond.a,
                b: bond.b,
                law: self.bond_laws[bond.law as usize].name(),
                mode: f.mode,
                sigma: f.sigma,
                tau: f.tau,
                strength: f.strength,
            });
        }

        for c in &mut self.neighbors.wall_pairs {
            let wall = &mut self.walls[c.wall as usize];
            let i = c.particle as usize;
            let k = geometry::wall_sphere_with(
                scheme,
                wall.point,
                wall.normal,
                wall.velocity,
                &body(p, i),
                Some(wall.normal),
                dt,
                advance,
            );
            let r = self.contact_laws[c.law as usize].apply(&k, &mut c.state);
            p.force[i] += r.force_on_b;
            p.torque[i] += r.moment_on_b + k.branch_b.cross(&r.force_on_b);
            wall.force -= r.force_on_b;
        }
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

    /// The force and moment the last force computation applied to the
    /// unbonded pair `key` (zero if it carried none), from the loads.
    fn applied_load(&self, key: u64, k: &PairKinematics) -> Response {
        let load_key = |l: &PairLoad| ((l.a as u64) << 32) | l.b as u64;
        for chunk in &self.contact_loads {
            if let Ok(i) = chunk.binary_search_by_key(&key, load_key) {
                let l = &chunk[i];
                let moment = l.torque_b - k.branch_b.cross(&l.force_on_b);
                let n = k.normal;
                let (fn_, mt) = (l.force_on_b.dot(&n), moment.dot(&n));
                return Response {
                    force_on_b: l.force_on_b,
                    moment_on_b: moment,
                    normal_force: fn_,
                    shear_force: (l.force_on_b - n * fn_).norm(),
                    twist_moment: mt,
                    bending_moment: (moment - n * mt).norm(),
                    failure: None,
                };
            }
        }
        Response::default()
    }

    /// The pairs that carry something now, as `contacts.csv` lists them for
    /// `pairs = "all"`: every bond (intact or broken), in bond-list order,
    /// then every unbonded pair of the neighbour list in contact
    /// ([`ContactModel::is_active`]: touching, for all but YADE's JCFpm),
    /// each as `(id_a, id_b)` with `id_a < id_b`.
    pub fn active_pairs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let bonds = self.bonds.iter().map(|b| (b.a as usize, b.b as usize));
        let contacts = self
            .neighbors
            .pairs
            .iter()
            .filter(|c| {
                let k = self.pair_kinematics(c.a as usize, c.b as usize);
                self.contact_laws[c.law as usize].is_active(&k, &c.state)
            })
            .map(|c| (c.a as usize, c.b as usize));
        bonds.chain(contacts)
    }

    /// Whether the unbonded pair (a, b), a < b, of the neighbour list is in
    /// contact now, as its law says ([`ContactModel::is_active`]: the spheres
    /// overlap, for every law but YADE's JCFpm).
    pub fn contact_active(&self, a: usize, b: usize) -> bool {
        let key = ((a as u64) << 32) | b as u64;
        match self
            .neighbors
            .pairs
            .binary_search_by_key(&key, |c| ((c.a as u64) << 32) | c.b as u64)
        {
            Ok(i) => {
                let c = &self.neighbors.pairs[i];
                self.contact_laws[c.law as usize].is_active(&self.pair_kinematics(a, b), &c.state)
            }
            Err(_) => false,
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
        let key = ((lo as u64) << 32) | hi as u64;
        let bond = self
            .bonds
            .binary_search_by_key(&key, |x| ((x.a as u64) << 32) | x.b as u64)
            .ok()
            .map(|i| &self.bonds[i]);
        let mut out = if let Some(bond) = bond {
            let mut r = Response::default();
            let law = &self.bond_laws[bond.law as usize];
            if bond.intact || law.acts_when_broken() {
                r = law.report(&k, &bond.bond);
            }
            if let Some(cl) = bond.contact_law
                && !bond.contact_excluded
            {
                r = r.parallel(self.contact_laws[cl as usize].report(&k, &bond.contact), k.normal);
            }
            let status = if bond.intact {
                PairStatus::Bonded
            } else {
                PairStatus::Broken
            };
            (status, r)
        } else {
            let found = self
                .neighbors
                .pairs
                .binary_search_by_key(&key, |c| ((c.a as u64) << 32) | c.b as u64)
                .ok()
                .map(|i| &self.neighbors.pairs[i]);
            match found {
                Some(c) if self.contact_laws[c.law as usize].is_active(&k, &c.state) => {
                    let law = &self.contact_laws[c.law as usize];
                    let r = if law.reads_velocity() {
                        // Damped: what the last step applied, from its loads
                        // (the velocities have moved on since).
                        self.applied_load(key, &k)
                    } else {
                        law.report(&k, &c.state)
                    };
                    (PairStatus::Contact, r)
                }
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
        for c in &self.neighbors.pairs {
            // The laws that mirror a peer from the raw states read them here too.
            e.contact_strain += self.with_pair_kinematics(c.a as usize, c.b as usize, |k| {
                self.contact_laws[c.law as usize].strain_energy(k, &c.state)
            });
        }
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
            e.contact_strain += self.contact_laws[w.law as usize].strain_energy(&k, &w.state);
        }
        for bond in &self.bonds {
            let raw = self.pair_bodies(bond.a as usize, bond.b as usize);
            let k = PairKinematics {
                bodies: Some(&raw),
                ..self.pair_kinematics(bond.a as usize, bond.b as usize)
            };
            if let Some(cl) = bond.contact_law {
                e.contact_strain += self.contact_laws[cl as usize].strain_energy(&k, &bond.contact);
            }
            let law = &self.bond_laws[bond.law as usize];
            if let Some(strain) = law.yade_strain_energy(&k, &bond.bond) {
                e.bond_strain += strain;
            } else if bond.intact {
                let st = &bond.bond;
                match &self.bond_laws[bond.law as usize] {
                    BondModel::LammpsBpmRotational(l) => e.bond_strain += l.strain_energy(&k, st),
                    law => {
                        let el = law.elastic().expect("the parallel-bond laws have one");
                        let s = el.section(k.radius_a, k.radius_b);
                        let (kn, ks) = el.stiffness_per_area(k.radius_a, k.radius_b);
                        e.bond_strain += 0.5 * st.normal_force.powi(2) / (kn * s.area)
                            + 0.5 * st.shear_force.norm_squared() / (ks * s.area)
                            + 0.5 * st.twist_moment.powi(2) / (ks * s.polar)
                            + 0.5 * st.bending_moment.norm_squared() / (kn * s.inertia);
                    }
                }
            }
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
        for bond in &self.bonds {
            let (a, b) = (bond.a as usize, bond.b as usize);
            let k = self.pair_kinematics(a, b);
            let (mut trans, mut shear, mut rot) = (0.0, 0.0, 0.0);
            let law = &self.bond_laws[bond.law as usize];
            if let Some((t, s, r)) = law.yade_stiffness(&k) {
                (trans, shear, rot) = (t, s, r);
            } else if bond.intact {
                match law {
                    BondModel::LammpsBpmRotational(l) => {
                        let (t, s, r) = l.stiffness();
                        trans += t;
                        shear += s;
                        rot += r;
                    }
                    law => {
                        let el = law.elastic().expect("the parallel-bond laws have one");
                        let s = el.section(k.radius_a, k.radius_b);
                        let (kn, ks) = el.stiffness_per_area(k.radius_a, k.radius_b);
                        trans += (kn * s.area).max(ks * s.area);
                        shear += ks * s.area;
                        rot += (kn * s.inertia).max(ks * s.polar);
                    }
                }
            }
            if let Some(cl) = bond.contact_law {
                let law = &self.contact_laws[cl as usize];
                let (kn, ks) = law.stiffness(&k);
                trans += kn.max(ks);
                shear += ks;
            }
            add(&mut kt, &mut kr, a, trans, rot + shear * k.branch_a.norm_squared());
            add(&mut kt, &mut kr, b, trans, rot + shear * k.branch_b.norm_squared());
        }
        for c in &self.neighbors.pairs {
            let (a, b) = (c.a as usize, c.b as usize);
            let k = self.pair_kinematics(a, b);
            if !k.touching() {
                continue;
            }
            let law = &self.contact_laws[c.law as usize];
            let (kn, ks) = law.stiffness(&k);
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
                    let law = &self.contact_laws[l as usize];
                    let (kn, ks) = law.stiffness(&geometry::sphere_sphere_at_rest(&me, &twin_at, 0.0));
                    t = t.max(kn.max(ks));
                    r = r.max(ks * r_i * r_i);
                }
                for w in &self.walls {
                    if let Some(l) = self.pairs.wall_law(w.material, m) {
                        let law = &self.contact_laws[l as usize];
                        let on_wall =
                            geometry::wall_sphere(Vec3::zeros(), Vec3::z(), Vec3::zeros(), &me, None, 0.0, false);
                        let (kn, ks) = law.stiffness(&on_wall);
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
