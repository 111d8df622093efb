//! Groups of pairs that share a law: one contact group per contact law of
//! the scene ([`ContactGroup`]) and one bond group per (bond law, parallel
//! contact law) pair ([`BondGroup`]). A group owns its pairs with their
//! typed histories in one array and runs one loop over them, monomorphised
//! for its law(s); the engine sees a group only through [`ContactGroupDyn`]
//! and [`BondGroupDyn`], one virtual call per group and step.
//!
//! Each group keeps its pairs in the order of the whole list (sorted by
//! particle pair), and the engine adds the loads of all groups to the
//! particles in that order ([`scatter_contact_loads`]), so sums are taken
//! in the same order however the pairs are split into groups, and whatever
//! the thread count.

use crate::Vec3;
use crate::detect::{Candidate, WallCandidate, carry_history};
use crate::geometry::{self, BodyState, IncrementGeometry, PairBodies, PairKinematics, YadeGeometry};
use crate::integrate::{self, KickInputs, KickSettings};
use crate::laws::{BondLaw, ContactLaw, ContactModel, ContactVisitor, Failure, Kinematics, Response, StoredForces};
use crate::model::{Particles, Wall};
use crate::periodic::{self, PeriodicCell};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::any::Any;

/// The kinematic state of particle `i`.
#[inline]
pub(crate) fn body(p: &Particles, i: usize) -> BodyState {
    BodyState {
        position: p.position[i],
        velocity: p.velocity[i],
        angular_velocity: p.angular_velocity[i],
        radius: p.radius[i],
        mass: p.mass[i],
    }
}

/// The vector from `a` to `b`, at its minimum image in a periodic cell.
#[inline]
fn separation(p: &Particles, cell: Option<&PeriodicCell>, a: usize, b: usize) -> Vec3 {
    let (xa, xb) = (p.position[a], p.position[b]);
    cell.map_or(xb - xa, |c| c.separation(xa, xb))
}

/// The raw states of particles `a` and `b`, for the laws that read them.
#[inline]
pub(crate) fn bodies(p: &Particles, a: usize, b: usize, body_a: &BodyState, body_b: &BodyState) -> PairBodies {
    PairBodies::of(body_a, body_b, p.orientation[a], p.orientation[b])
}

/// The key of a pair (a, b) in the sorted lists.
#[inline]
pub(crate) fn pair_key(a: u32, b: u32) -> u64 {
    ((a as u64) << 32) | b as u64
}

/// What one pair adds to its two particles `a` and `b`: the force on B
/// (A gets minus it) and the torque about each centre.
#[derive(Clone, Copy, Debug)]
pub struct PairLoad {
    /// First particle.
    pub a: u32,
    /// Second particle.
    pub b: u32,
    /// Force on B, N.
    pub force_on_b: Vec3,
    /// Torque on A about its centre, N m.
    pub torque_a: Vec3,
    /// Torque on B about its centre, N m.
    pub torque_b: Vec3,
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

    /// The law's own torques on A and B in place of the lever arms', where
    /// it gives them.
    #[inline(always)]
    fn with_torques(mut self, torques: Option<[Vec3; 2]>) -> Self {
        if let Some([ta, tb]) = torques {
            self.torque_a = ta;
            self.torque_b = tb;
        }
        self
    }

    #[inline]
    fn key(&self) -> u64 {
        pair_key(self.a, self.b)
    }

    /// Adds the load to the two particles.
    #[inline]
    pub fn scatter(&self, p: &mut Particles) {
        let (a, b) = (self.a as usize, self.b as usize);
        p.force[b] += self.force_on_b;
        p.force[a] -= self.force_on_b;
        p.torque[b] += self.torque_b;
        p.torque[a] += self.torque_a;
    }
}

/// What one sphere-wall pair adds to its sphere (and, reversed, its wall).
#[derive(Clone, Copy, Debug)]
pub struct WallLoad {
    /// Wall index.
    pub wall: u32,
    /// Particle index.
    pub particle: u32,
    /// Force on the sphere, N.
    pub force: Vec3,
    /// Torque on the sphere about its centre, N m.
    pub torque: Vec3,
}

/// Pairs handed to one task of the parallel force loops.
const CHUNK: usize = 1024;

/// What one chunk of bonds produced at a step: one load per bond, in list
/// order, and the failures (index in the group, failure).
#[derive(Debug, Default)]
pub struct BondChunk {
    loads: Vec<PairLoad>,
    failures: Vec<(usize, Failure)>,
}

impl BondChunk {
    /// The loads, one per bond of the chunk.
    pub fn loads(&self) -> &[PairLoad] {
        &self.loads
    }
    /// The failures: (index in the group, failure).
    pub fn failures(&self) -> &[(usize, Failure)] {
        &self.failures
    }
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

/// What the force loops of one computation share.
#[derive(Clone, Copy)]
pub struct StepContext<'a> {
    /// The particles (forces not read).
    pub particles: &'a Particles,
    /// Where increments are measured.
    pub scheme: IncrementGeometry,
    /// Time step, s.
    pub dt: f64,
    /// Whether histories advance (false at set-up).
    pub advance: bool,
    /// The periodic cell, if any: pairs are taken at their minimum image.
    pub cell: Option<&'a PeriodicCell>,
}

/// YADE's ScGeom view of the pair (`a`, `b`) at this step: its first-order
/// rotations from the old normal and the orientations.
#[inline(never)]
fn yade_view(k: &PairKinematics, p: &Particles, a: usize, b: usize, old_normal: Vec3) -> YadeGeometry {
    let mut y = geometry::yade_rotations(k, p.angular_velocity[a], p.angular_velocity[b], Some(old_normal));
    let q = |i: usize| {
        let c = p.orientation[i].into_inner().coords;
        [c.w, c.x, c.y, c.z]
    };
    y.orientation_a = q(a);
    y.orientation_b = q(b);
    y
}

/// A candidate contact between two unbonded spheres (a < b) with its law's
/// history.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Contact<S> {
    /// First particle.
    pub a: u32,
    /// Second particle.
    pub b: u32,
    /// Normal at the previous step, for transporting the history; while
    /// `apart`, the centre separation (B minus A) of that step, normalised
    /// only if the pair comes to touch ([`Contact::old_normal`]).
    pub normal: Vec3,
    /// Whether the pair was skipped as clearly apart at the previous step
    /// ([`ContactLaw::INERT_APART`]), so `normal` holds the separation.
    #[serde(default)]
    pub apart: bool,
    /// History of the contact law.
    pub state: S,
}

impl<S> Contact<S> {
    /// The normal at the previous step, with the bits the kinematics of that
    /// step would have given it.
    #[inline]
    pub fn old_normal(&self) -> Vec3 {
        if self.apart {
            geometry::unit_normal(self.normal).0
        } else {
            self.normal
        }
    }
}

/// A candidate contact between a wall and a sphere, with its law's history.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WallContact<S> {
    /// Wall index.
    pub wall: u32,
    /// Particle index.
    pub particle: u32,
    /// History of the contact law.
    pub state: S,
}

/// The pairs of one contact law, sphere-sphere and sphere-wall.
///
/// Its pairs (`pairs`, `walls`: typed, serde-ready records) are the whole
/// state; the law is the scene's.
#[derive(Debug)]
pub struct ContactGroup<L: ContactLaw> {
    /// The law.
    pub law: L,
    /// Its index in the scene's contact-law table.
    pub law_index: u16,
    /// Sphere-sphere candidates, sorted by (a, b).
    pub pairs: Vec<Contact<L::State>>,
    /// Sphere-wall candidates, sorted by (wall, particle).
    pub walls: Vec<WallContact<L::State>>,
    spare_pairs: Vec<Contact<L::State>>,
    spare_walls: Vec<WallContact<L::State>>,
    loads: Vec<Vec<PairLoad>>,
    wall_loads: Vec<WallLoad>,
}

impl<L: ContactLaw> ContactGroup<L> {
    /// An empty group of law `law`, index `law_index` in the law table.
    pub fn new(law: L, law_index: u16) -> Self {
        Self {
            law,
            law_index,
            pairs: Vec::new(),
            walls: Vec::new(),
            spare_pairs: Vec::new(),
            spare_walls: Vec::new(),
            loads: Vec::new(),
            wall_loads: Vec::new(),
        }
    }

    /// Kinematics, law and load of one candidate contact; no load when the
    /// law returns no force.
    #[inline]
    fn contact_load<const YADE: bool>(law: &L, c: &mut Contact<L::State>, ctx: &StepContext) -> Option<PairLoad> {
        let p = ctx.particles;
        if L::INERT_APART && !L::READS_INCREMENTS_APART && ctx.cell.is_none() {
            // A pair clearly apart (its squared distance beyond the squared
            // reach with a margin far above the rounding of either) gets
            // what `apply` would do to it, without the kinematics: the
            // separation is kept, to be normalised if it comes to touch.
            let (a, b) = (c.a as usize, c.b as usize);
            let delta = p.position[b] - p.position[a];
            let reach = p.radius[a] + p.radius[b];
            if delta.norm_squared() > reach * reach * (1.0 + 1e-12) {
                law.clear_apart(&mut c.state);
                c.normal = delta;
                c.apart = true;
                return None;
            }
        }
        let (body_a, body_b) = periodic::pair_states(ctx.cell, body(p, c.a as usize), body(p, c.b as usize));
        // The increments and frame (a sine and cosine per pair) only where
        // the law reads them.
        let mut k = geometry::sphere_sphere_at_rest(&body_a, &body_b, ctx.dt);
        if ctx.advance && (k.touching() || L::READS_INCREMENTS_APART) {
            let old = Some(c.old_normal());
            if YADE {
                geometry::sphere_sphere_increments_with(ctx.scheme, &mut k, &body_a, &body_b, old);
            } else {
                geometry::sphere_sphere_increments_native(ctx.scheme, &mut k, &body_a, &body_b, old);
            }
        } else if !ctx.advance && k.touching() && L::READS_VELOCITY {
            geometry::with_relative_velocity(&mut k, &body_a, &body_b);
        }
        let raw;
        if L::KINEMATICS == Kinematics::RawBodies {
            raw = bodies(p, c.a as usize, c.b as usize, &body_a, &body_b);
            k.advance = ctx.advance;
            k.bodies = Some(&raw);
        }
        let (r, torques) = if YADE && L::KINEMATICS == Kinematics::YadeScGeom {
            let y = yade_view(&k, p, c.a as usize, c.b as usize, c.old_normal());
            (law.apply(&k, &y, &mut c.state), None)
        } else {
            law.apply_with_torques(&k, &YadeGeometry::IDENTITY, &mut c.state)
        };
        c.normal = k.normal;
        c.apart = false;
        (r.force_on_b != Vec3::zeros()).then(|| PairLoad::new(c.a, c.b, &k, &r).with_torques(torques))
    }
}

/// A contact group as the engine drives it.
pub trait ContactGroupDyn: std::fmt::Debug + Send + Sync {
    /// The law's name.
    fn name(&self) -> &'static str;
    /// Takes the candidates of this group's law from the new lists, keeping
    /// the history of the pairs that were listed and touch.
    fn rebuild(
        &mut self,
        pairs: &[Candidate],
        walls: &[WallCandidate],
        p: &Particles,
        wall_list: &[Wall],
        cell: Option<&PeriodicCell>,
    );
    /// Computes the loads of the sphere-sphere pairs.
    fn compute(&mut self, ctx: &StepContext);
    /// Computes the loads of the sphere-wall pairs.
    fn compute_walls(&mut self, ctx: &StepContext, walls: &[Wall]);
    /// The loads of the last [`ContactGroupDyn::compute`], per chunk, in
    /// pair order (pairs with no force left out).
    fn loads(&self) -> &[Vec<PairLoad>];
    /// The loads of the last [`ContactGroupDyn::compute_walls`], one per pair.
    fn wall_loads(&self) -> &[WallLoad];
    /// Number of sphere-sphere candidates.
    fn len(&self) -> usize;
    /// Whether the group has no sphere-sphere candidates.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Index of the candidate (a, b), if listed.
    fn find(&self, a: u32, b: u32) -> Option<usize>;
    /// Appends, as candidates of this group's law, the pairs whose law
    /// keeps their history however far apart their spheres are
    /// ([`ContactLaw::keeps_history_apart`]).
    fn kept_apart(&self, out: &mut Vec<Candidate>);
    /// Whether candidate `i` is in contact now.
    fn is_active(&self, i: usize, kin: &PairKinematics) -> bool;
    /// What candidate `i` carries now: the law's report, or for a law that
    /// reads velocities the load its last step applied.
    fn report(&self, i: usize, kin: &PairKinematics) -> Response;
    /// What the law reports for candidate `i` now (also for a law that
    /// reads velocities).
    fn law_report(&self, i: usize, kin: &PairKinematics) -> Response;
    /// Strain energy of candidate `i`, J.
    fn strain_energy(&self, i: usize, kin: &PairKinematics) -> f64;
    /// Strain energy of wall pair `i`, J.
    fn wall_strain_energy(&self, i: usize, kin: &PairKinematics) -> f64;
    /// (normal, shear) stiffness of the law for a pair with kinematics `kin`.
    fn stiffness(&self, kin: &PairKinematics) -> (f64, f64);
    /// The group itself, for typed access to its pairs.
    fn as_any(&self) -> &dyn Any;
    /// The pairs with their histories, encoded for a checkpoint.
    fn save(&self) -> Result<Vec<u8>, String>;
    /// Replaces the pairs with those [`ContactGroupDyn::save`] encoded;
    /// refuses pairs naming more than `particles` particles or `walls` walls.
    fn restore(&mut self, bytes: &[u8], particles: usize, walls: usize) -> Result<(), String>;
}

impl<L: ContactLaw> ContactGroupDyn for ContactGroup<L> {
    fn name(&self) -> &'static str {
        L::NAME
    }

    fn rebuild(
        &mut self,
        pairs: &[Candidate],
        walls: &[WallCandidate],
        p: &Particles,
        wall_list: &[Wall],
        cell: Option<&PeriodicCell>,
    ) {
        std::mem::swap(&mut self.pairs, &mut self.spare_pairs);
        self.pairs.clear();
        self.pairs
            .extend(pairs.iter().filter(|c| c.law == self.law_index).map(|c| Contact {
                a: c.a,
                b: c.b,
                normal: separation(p, cell, c.a as usize, c.b as usize).normalize(),
                apart: false,
                state: L::State::default(),
            }));
        let law = &self.law;
        carry_history(
            &self.spare_pairs,
            &mut self.pairs,
            |c| pair_key(c.a, c.b),
            |old, new| {
                // Only pairs touching at the rebuild keep their history (as
                // LIGGGHTS's contact history does; the native laws clear
                // theirs on separation anyway), unless the law keeps it.
                let (a, b) = (new.a as usize, new.b as usize);
                let reach = p.radius[a] + p.radius[b];
                if separation(p, cell, a, b).norm_squared() < reach * reach || law.keeps_history_apart(&old.state) {
                    new.state = old.state;
                }
                new.normal = old.normal;
                new.apart = old.apart;
            },
        );
        std::mem::swap(&mut self.walls, &mut self.spare_walls);
        self.walls.clear();
        self.walls
            .extend(walls.iter().filter(|c| c.law == self.law_index).map(|c| WallContact {
                wall: c.wall,
                particle: c.particle,
                state: L::State::default(),
            }));
        carry_history(
            &self.spare_walls,
            &mut self.walls,
            |c| pair_key(c.wall, c.particle),
            |old, new| {
                let wall = &wall_list[new.wall as usize];
                let i = new.particle as usize;
                if (p.position[i] - wall.point).dot(&wall.normal) < p.radius[i] {
                    new.state = old.state;
                }
            },
        );
    }

    fn compute(&mut self, ctx: &StepContext) {
        let law = &self.law;
        // The YADE increment geometries hand the laws ScGeom's view of the
        // step: a separate instance of the loop, so the native one carries
        // nothing for them.
        if ctx.scheme.is_yade() {
            for_each_chunk(&mut self.pairs, &mut self.loads, |_, pairs, loads| {
                loads.extend(pairs.iter_mut().filter_map(|c| Self::contact_load::<true>(law, c, ctx)));
            });
        } else {
            for_each_chunk(&mut self.pairs, &mut self.loads, |_, pairs, loads| {
                loads.extend(
                    pairs
                        .iter_mut()
                        .filter_map(|c| Self::contact_load::<false>(law, c, ctx)),
                );
            });
        }
    }

    fn compute_walls(&mut self, ctx: &StepContext, walls: &[Wall]) {
        let law = &self.law;
        // One load per candidate, each computed on its own into its slot
        // (in parallel for more than a chunk): the list's order whatever
        // the thread count.
        let unset = WallLoad {
            wall: 0,
            particle: 0,
            force: Vec3::zeros(),
            torque: Vec3::zeros(),
        };
        self.wall_loads.resize(self.walls.len(), unset);
        let wall_load = |c: &mut WallContact<L::State>| {
            let wall = &walls[c.wall as usize];
            let i = c.particle as usize;
            let k = geometry::wall_sphere_with(
                ctx.scheme,
                wall.point,
                wall.normal,
                wall.velocity,
                &body(ctx.particles, i),
                Some(wall.normal),
                ctx.dt,
                ctx.advance,
            );
            let r = law.apply(&k, &YadeGeometry::IDENTITY, &mut c.state);
            WallLoad {
                wall: c.wall,
                particle: c.particle,
                force: r.force_on_b,
                torque: r.moment_on_b + k.branch_b.cross(&r.force_on_b),
            }
        };
        if self.walls.len() <= CHUNK {
            for (c, l) in self.walls.iter_mut().zip(&mut self.wall_loads) {
                *l = wall_load(c);
            }
            return;
        }
        self.walls
            .par_chunks_mut(CHUNK)
            .zip(self.wall_loads.par_chunks_mut(CHUNK))
            .for_each(|(cs, ls)| {
                for (c, l) in cs.iter_mut().zip(ls) {
                    *l = wall_load(c);
                }
            });
    }

    fn loads(&self) -> &[Vec<PairLoad>] {
        &self.loads
    }

    fn wall_loads(&self) -> &[WallLoad] {
        &self.wall_loads
    }

    fn len(&self) -> usize {
        self.pairs.len()
    }

    fn find(&self, a: u32, b: u32) -> Option<usize> {
        self.pairs
            .binary_search_by_key(&pair_key(a, b), |c| pair_key(c.a, c.b))
            .ok()
    }

    fn kept_apart(&self, out: &mut Vec<Candidate>) {
        out.extend(
            self.pairs
                .iter()
                .filter(|c| self.law.keeps_history_apart(&c.state))
                .map(|c| Candidate {
                    a: c.a,
                    b: c.b,
                    law: self.law_index,
                }),
        );
    }

    fn is_active(&self, i: usize, kin: &PairKinematics) -> bool {
        self.law.is_active(kin, &self.pairs[i].state)
    }

    fn report(&self, i: usize, kin: &PairKinematics) -> Response {
        let c = &self.pairs[i];
        if !L::READS_VELOCITY {
            return self.law.report(kin, &c.state);
        }
        // Damped: what the last step applied, from its loads (the
        // velocities have moved on since).
        let key = pair_key(c.a, c.b);
        for chunk in &self.loads {
            if let Ok(j) = chunk.binary_search_by_key(&key, PairLoad::key) {
                let l = &chunk[j];
                let moment = l.torque_b - kin.branch_b.cross(&l.force_on_b);
                let n = kin.normal;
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

    fn law_report(&self, i: usize, kin: &PairKinematics) -> Response {
        self.law.report(kin, &self.pairs[i].state)
    }

    fn strain_energy(&self, i: usize, kin: &PairKinematics) -> f64 {
        self.law.strain_energy(kin, &self.pairs[i].state)
    }

    fn wall_strain_energy(&self, i: usize, kin: &PairKinematics) -> f64 {
        self.law.strain_energy(kin, &self.walls[i].state)
    }

    fn stiffness(&self, kin: &PairKinematics) -> (f64, f64) {
        self.law.stiffness(kin)
    }

    fn as_any(&self) -> &dyn Any {
        self
    }

    fn save(&self) -> Result<Vec<u8>, String> {
        postcard::to_stdvec(&(&self.pairs, &self.walls)).map_err(|e| e.to_string())
    }

    fn restore(&mut self, bytes: &[u8], particles: usize, wall_count: usize) -> Result<(), String> {
        type Saved<S> = (Vec<Contact<S>>, Vec<WallContact<S>>);
        let (pairs, walls): Saved<L::State> = postcard::from_bytes(bytes).map_err(|e| e.to_string())?;
        let n = particles as u32;
        if pairs.iter().any(|c| c.a >= c.b || c.b >= n)
            || walls.iter().any(|c| c.wall as usize >= wall_count || c.particle >= n)
        {
            return Err(format!(
                "a {} pair names a particle or wall that does not exist",
                L::NAME
            ));
        }
        self.pairs = pairs;
        self.walls = walls;
        Ok(())
    }
}

/// Makes the group of a contact law.
struct MakeContactGroup(u16);

impl ContactVisitor for MakeContactGroup {
    type Output = Box<dyn ContactGroupDyn>;
    fn visit<L: ContactLaw>(self, law: &L) -> Self::Output {
        Box::new(ContactGroup::new(law.clone(), self.0))
    }
}

/// One group per law of `laws`, in law-table order.
pub fn contact_groups(laws: &[ContactModel]) -> Vec<Box<dyn ContactGroupDyn>> {
    laws.iter()
        .enumerate()
        .map(|(i, l)| l.visit(MakeContactGroup(i as u16)))
        .collect()
}

/// Adds the loads of every group to the particles in the order of the
/// whole pair list (a merge by pair: each group's loads are sorted), so the
/// sums do not depend on how the pairs are split into groups. `cursors` is
/// scratch space kept between steps.
pub fn scatter_contact_loads(
    groups: &[Box<dyn ContactGroupDyn>],
    cursors: &mut Vec<(usize, usize)>,
    p: &mut Particles,
) {
    let with_loads = groups
        .iter()
        .filter(|g| g.loads().iter().any(|c| !c.is_empty()))
        .count();
    if with_loads <= 1 {
        for g in groups {
            for load in g.loads().iter().flatten() {
                load.scatter(p);
            }
        }
        return;
    }
    cursors.clear();
    cursors.resize(groups.len(), (0, 0));
    loop {
        let mut best: Option<(usize, u64)> = None;
        for (g, group) in groups.iter().enumerate() {
            let loads = group.loads();
            let (mut c, mut o) = cursors[g];
            while c < loads.len() && o >= loads[c].len() {
                c += 1;
                o = 0;
            }
            cursors[g] = (c, o);
            if c < loads.len() {
                let key = loads[c][o].key();
                if best.is_none_or(|(_, k)| key < k) {
                    best = Some((g, key));
                }
            }
        }
        let Some((g, _)) = best else { break };
        let (c, o) = cursors[g];
        groups[g].loads()[c][o].scatter(p);
        cursors[g] = (c, o + 1);
    }
}

/// The largest index gap `b - a` over `pairs` (sorted lists of pairs with
/// a < b): how far below a particle the first particle of a pair holding it
/// can be, which bounds the part of a sorted load list a range of particles
/// has to read ([`scatter_loads_by_range`]).
pub fn index_reach(pairs: impl Iterator<Item = (u32, u32)>) -> u32 {
    pairs.map(|(a, b)| b.saturating_sub(a)).max().unwrap_or(0)
}

/// Particles per range of [`scatter_loads_by_range`], at least: below this,
/// the part of the load lists the ranges read twice (the reach) outweighs
/// the second thread.
pub const SCATTER_RANGE_MIN: usize = 1024;

/// Adds to the particles of one range (`force` and `torque` start at
/// particle `lo`) the loads of `chunks` (a load list sorted by pair, cut in
/// chunks) that hold one of them, in list order. Only the loads whose first
/// particle is at least `lo - reach` and below the range's end are read.
fn add_range_loads<'a>(
    chunks: impl Iterator<Item = &'a [PairLoad]>,
    lo: usize,
    reach: usize,
    force: &mut [Vec3],
    torque: &mut [Vec3],
) {
    let hi = lo + force.len();
    let first = lo.saturating_sub(reach);
    for chunk in chunks {
        match (chunk.first(), chunk.last()) {
            (Some(f), Some(l)) if (l.a as usize) >= first => {
                if f.a as usize >= hi {
                    break;
                }
            }
            _ => continue,
        }
        let start = chunk.partition_point(|l| (l.a as usize) < first);
        for l in &chunk[start..] {
            let (a, b) = (l.a as usize, l.b as usize);
            if a >= hi {
                return;
            }
            if (lo..hi).contains(&b) {
                force[b - lo] += l.force_on_b;
                torque[b - lo] += l.torque_b;
            }
            if a >= lo {
                force[a - lo] -= l.force_on_b;
                torque[a - lo] += l.torque_a;
            }
        }
    }
}

/// The loads of one computation, added to the particles by ranges of
/// particles in parallel: each range adds, for each of its particles, the
/// same terms in the same order as the serial sums (the contacts' loads in
/// list order, then the bonds', then the walls'), so every sum is bit for
/// bit the serial one. `contacts` and `bonds` are load lists sorted by pair
/// whose pairs span at most `reach` in index (a range reads the loads from
/// `reach` below its first particle to its last); walls' loads are added to
/// the walls afterwards, in list order, on one thread. With `kick`, each
/// range then kicks its particles under their summed loads (Verlet's second
/// half kick, [`integrate::kick_particle`]), in the same pass.
pub fn scatter_loads_by_range(
    contacts: &[Vec<PairLoad>],
    bonds: &[BondChunk],
    wall_loads: &[WallLoad],
    reach: u32,
    kick: Option<KickSettings>,
    p: &mut Particles,
    walls: &mut [Wall],
) {
    let range = p
        .len()
        .div_ceil(2 * rayon::current_num_threads())
        .max(SCATTER_RANGE_MIN);
    scatter_ranges(range, contacts, bonds, wall_loads, reach, kick, p, walls);
}

/// [`scatter_loads_by_range`] with ranges of `range` particles.
#[allow(clippy::too_many_arguments)]
fn scatter_ranges(
    range: usize,
    contacts: &[Vec<PairLoad>],
    bonds: &[BondChunk],
    wall_loads: &[WallLoad],
    reach: u32,
    kick: Option<KickSettings>,
    p: &mut Particles,
    walls: &mut [Wall],
) {
    let reach = reach as usize;
    let Particles {
        mass,
        inertia,
        fixed,
        force,
        torque,
        velocity,
        angular_velocity,
        ..
    } = p;
    let kick = kick.map(|settings| KickInputs {
        mass,
        inertia,
        fixed,
        settings,
    });
    force
        .par_chunks_mut(range)
        .zip(torque.par_chunks_mut(range))
        .zip(velocity.par_chunks_mut(range))
        .zip(angular_velocity.par_chunks_mut(range))
        .enumerate()
        .for_each(|(r, (((force, torque), velocity), angular_velocity))| {
            let lo = r * range;
            let hi = lo + force.len();
            add_range_loads(contacts.iter().map(|c| c.as_slice()), lo, reach, force, torque);
            add_range_loads(bonds.iter().map(|c| c.loads()), lo, reach, force, torque);
            for l in wall_loads {
                let i = l.particle as usize;
                if (lo..hi).contains(&i) {
                    force[i - lo] += l.force;
                    torque[i - lo] += l.torque;
                }
            }
            if let Some(k) = &kick {
                for j in 0..force.len() {
                    integrate::kick_particle(
                        lo + j,
                        &mut velocity[j],
                        &mut angular_velocity[j],
                        force[j],
                        torque[j],
                        k,
                    );
                }
            }
        });
    for l in wall_loads {
        walls[l.wall as usize].force -= l.force;
    }
}

/// Adds the wall loads of every group to spheres and walls in the order of
/// the whole wall-pair list `order` (`group_of` gives a law's group).
pub fn scatter_wall_loads(
    groups: &[Box<dyn ContactGroupDyn>],
    order: &[WallCandidate],
    cursors: &mut Vec<(usize, usize)>,
    p: &mut Particles,
    walls: &mut [Wall],
) {
    let apply = |l: &WallLoad, p: &mut Particles, walls: &mut [Wall]| {
        let i = l.particle as usize;
        p.force[i] += l.force;
        p.torque[i] += l.torque;
        walls[l.wall as usize].force -= l.force;
    };
    if groups.iter().filter(|g| !g.wall_loads().is_empty()).count() <= 1 {
        for g in groups {
            for l in g.wall_loads() {
                apply(l, p, walls);
            }
        }
        return;
    }
    cursors.clear();
    cursors.resize(groups.len(), (0, 0));
    for c in order {
        let g = c.law as usize;
        let l = &groups[g].wall_loads()[cursors[g].0];
        cursors[g].0 += 1;
        apply(l, p, walls);
    }
}

/// A frictional law that never acts: the contact of a bond group whose
/// bonds have none (YADE's bonds, or materials with no contact law).
#[derive(Clone, Debug, PartialEq)]
pub struct NoContact;

impl ContactLaw for NoContact {
    type State = ();
    const NAME: &'static str = "none";
    const HISTORY: &'static [&'static str] = &[];
    fn apply(&self, _: &PairKinematics, _: &YadeGeometry, _: &mut ()) -> Response {
        Response::default()
    }
    fn report(&self, _: &PairKinematics, _: &()) -> Response {
        Response::default()
    }
    fn stiffness(&self, _: &PairKinematics) -> (f64, f64) {
        (0.0, 0.0)
    }
    fn strain_energy(&self, _: &PairKinematics, _: &()) -> f64 {
        0.0
    }
}

/// A bond between two spheres (a < b), intact or broken, with its law's
/// history and that of its parallel contact. Broken bonds stay in the list
/// (as frictional contacts), so their pair is reported as `broken`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bond<S, T> {
    /// First particle.
    pub a: u32,
    /// Second particle.
    pub b: u32,
    /// Index in the simulation's whole bond list.
    pub id: u32,
    /// Whether the bond still holds.
    pub intact: bool,
    /// Whether the parallel contact law was left out at the last force
    /// computation ([`BondLaw::overlays_contact`] false while the bond held
    /// at the computation's start).
    pub contact_excluded: bool,
    /// Normal at the previous step.
    pub normal: Vec3,
    /// Bond history and strengths.
    pub bond: S,
    /// History of the parallel frictional contact.
    pub contact: T,
}

/// The bonds of one bond law with one parallel contact law (or none).
///
/// Its bonds (typed, serde-ready records) are the whole state.
#[derive(Debug)]
pub struct BondGroup<B: BondLaw, C: ContactLaw> {
    /// The bond law.
    pub law: B,
    /// The contact law in parallel (`None`: no contact acts).
    pub contact: Option<C>,
    /// The bonds, sorted by (a, b).
    pub bonds: Vec<Bond<B::State, C::State>>,
    chunks: Vec<BondChunk>,
}

impl<B: BondLaw, C: ContactLaw> BondGroup<B, C> {
    /// An empty group.
    pub fn new(law: B, contact: Option<C>) -> Self {
        Self {
            law,
            contact,
            bonds: Vec::new(),
            chunks: Vec::new(),
        }
    }

    /// Kinematics, laws and load of one bond (and its parallel contact),
    /// with the failure if the bond breaks at this step.
    #[inline]
    fn bond_load<const YADE: bool>(
        law: &B,
        contact: Option<&C>,
        bond: &mut Bond<B::State, C::State>,
        ctx: &StepContext,
    ) -> (PairLoad, Option<Failure>) {
        let p = ctx.particles;
        let (a, b) = (bond.a as usize, bond.b as usize);
        let (scheme, dt, advance) = (ctx.scheme, ctx.dt, ctx.advance);
        let (body_a, body_b) = periodic::pair_states(ctx.cell, body(p, a), body(p, b));
        // Built in place: returned from a function, the 320-byte record
        // was copied once more per bond.
        let mut k = geometry::sphere_sphere_at_rest(&body_a, &body_b, dt);
        if advance {
            if YADE {
                geometry::sphere_sphere_increments_with(scheme, &mut k, &body_a, &body_b, Some(bond.normal));
            } else {
                geometry::sphere_sphere_increments_native(scheme, &mut k, &body_a, &body_b, Some(bond.normal));
            }
        }
        if !advance && contact.is_some() && C::READS_VELOCITY {
            geometry::with_relative_velocity(&mut k, &body_a, &body_b);
        }
        let mut r = Response::default();
        let mut failure = None;
        if YADE {
            // A YADE bond law acts on its broken bond too (the scene refuses
            // YADE laws outside the YADE schemes, so only this instance needs
            // the test).
            if bond.intact || B::ACTS_WHEN_BROKEN {
                r = if B::KINEMATICS == Kinematics::YadeScGeom {
                    let y = yade_view(&k, p, a, b, bond.normal);
                    law.apply(&k, &y, &mut bond.bond)
                } else {
                    law.apply(&k, &YadeGeometry::IDENTITY, &mut bond.bond)
                };
                if bond.intact && r.failure.is_some() {
                    bond.intact = false;
                    failure = r.failure;
                }
            }
            bond.normal = k.normal;
        } else {
            bond.normal = k.normal;
            if bond.intact {
                r = law.apply(&k, &YadeGeometry::IDENTITY, &mut bond.bond);
                if r.failure.is_some() {
                    bond.intact = false;
                    failure = r.failure;
                }
            }
        }
        if let Some(c) = contact {
            let rc = c.apply(&k, &YadeGeometry::IDENTITY, &mut bond.contact);
            // Only the summed force and moment are scattered: the same sums
            // as `Response::parallel`, without its diagnostics.
            r.force_on_b += rc.force_on_b;
            r.moment_on_b += rc.moment_on_b;
        }
        (PairLoad::new(bond.a, bond.b, &k, &r), failure)
    }

    /// [`BondGroup::bond_load`] for the bond laws that mirror a peer from
    /// the raw body states (LAMMPS's bpm/rotational): the bond's force acts
    /// at the middle of the centre line, the contact's at the contact point,
    /// and a contact that the law does not overlay is left out while the
    /// bond holds at the start of the computation (LAMMPS's special bonds:
    /// the pair is computed before the bond, so it also misses the step of
    /// the break).
    #[inline]
    fn raw_bond_load(
        law: &B,
        contact: Option<&C>,
        bond: &mut Bond<B::State, C::State>,
        ctx: &StepContext,
    ) -> (PairLoad, Option<Failure>) {
        let p = ctx.particles;
        let (a, b) = (bond.a as usize, bond.b as usize);
        let (body_a, body_b) = periodic::pair_states(ctx.cell, body(p, a), body(p, b));
        // Built in place (a returned or rebuilt record is a 320-byte copy).
        let raw = bodies(p, a, b, &body_a, &body_b);
        let mut k: PairKinematics = geometry::sphere_sphere_at_rest(&body_a, &body_b, ctx.dt);
        if ctx.advance {
            geometry::sphere_sphere_increments_with(ctx.scheme, &mut k, &body_a, &body_b, Some(bond.normal));
        }
        if !ctx.advance && contact.is_some() && C::READS_VELOCITY {
            geometry::with_relative_velocity(&mut k, &body_a, &body_b);
        }
        bond.normal = k.normal;
        k.advance = ctx.advance;
        k.bodies = Some(&raw);
        let was_intact = bond.intact;
        let mut failure = None;
        let mut load = PairLoad::new(bond.a, bond.b, &k, &Response::default());
        if bond.intact {
            let (r, torques) = law.apply_with_torques(&k, &YadeGeometry::IDENTITY, &mut bond.bond);
            if r.failure.is_some() {
                bond.intact = false;
                failure = r.failure;
            }
            // Lever arms at the middle of the centre line.
            let mut km = k;
            let half = (body_a.position - body_b.position) * 0.5;
            km.branch_a = -half;
            km.branch_b = half;
            // The peer's own torques, where the law gives them (bpm/rotational:
            // its shear torque is not bit for bit the lever arm's).
            load = PairLoad::new(bond.a, bond.b, &km, &r).with_torques(torques);
        }
        bond.contact_excluded = was_intact && !law.overlays_contact();
        if let Some(c) = contact
            && !bond.contact_excluded
        {
            let (rc, tc) = c.apply_with_torques(&k, &YadeGeometry::IDENTITY, &mut bond.contact);
            let lc = PairLoad::new(bond.a, bond.b, &k, &rc).with_torques(tc);
            load.force_on_b += lc.force_on_b;
            load.torque_a += lc.torque_a;
            load.torque_b += lc.torque_b;
        }
        (load, failure)
    }

    #[inline]
    fn run<const YADE: bool>(&mut self, ctx: &StepContext) {
        let law = &self.law;
        let contact = self.contact.as_ref();
        for_each_chunk(&mut self.bonds, &mut self.chunks, |start, bonds, chunk| {
            for (j, bond) in bonds.iter_mut().enumerate() {
                let (load, failure) = if B::KINEMATICS == Kinematics::RawBodies {
                    Self::raw_bond_load(law, contact, bond, ctx)
                } else {
                    Self::bond_load::<YADE>(law, contact, bond, ctx)
                };
                chunk.loads.push(load);
                if let Some(f) = failure {
                    chunk.failures.push((start + j, f));
                }
            }
        });
    }
}

/// What the rest of the program reads of one bond.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BondInfo {
    /// First particle.
    pub a: u32,
    /// Second particle.
    pub b: u32,
    /// Whether the bond still holds.
    pub intact: bool,
    /// Whether a contact law acts in parallel (when not excluded).
    pub has_contact: bool,
    /// Whether the parallel contact was left out at the last computation.
    pub contact_excluded: bool,
    /// Name of the bond law.
    pub law: &'static str,
}

/// A bond group as the engine drives it. `i` is a bond's index in the group.
pub trait BondGroupDyn: std::fmt::Debug + Send + Sync {
    /// The bond law's name.
    fn name(&self) -> &'static str;
    /// Adds a bond made at step 0 at centre distance `distance`, with its
    /// index `id` in the whole list and its drawn strengths.
    #[allow(clippy::too_many_arguments)]
    fn push(&mut self, a: u32, b: u32, id: u32, normal: Vec3, distance: f64, tensile: f64, shear: f64);
    /// Computes the loads of every bond.
    fn compute(&mut self, ctx: &StepContext);
    /// Number of bonds.
    fn len(&self) -> usize;
    /// Whether the group has no bonds.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The load of bond `i` at the last computation.
    fn load(&self, i: usize) -> &PairLoad;
    /// The loads of the last computation, per chunk, in bond order.
    fn loads(&self) -> &[BondChunk];
    /// Bond `i`'s topology and switches.
    fn info(&self, i: usize) -> BondInfo;
    /// Index of bond `i` in the whole list.
    fn id(&self, i: usize) -> u32;
    /// Marks bond `i` intact or broken (no break is recorded).
    fn set_intact(&mut self, i: usize, intact: bool);
    /// What bond `i`'s law and its contact carry now, each if it acts.
    fn reports(&self, i: usize, kin: &PairKinematics) -> (Option<Response>, Option<Response>);
    /// (contact, bond) strain energy of bond `i`, J.
    fn strain_energy(&self, i: usize, kin: &PairKinematics) -> (f64, f64);
    /// (translational, shear, rotational) stiffness of bond `i` and its
    /// contact, for the critical time step.
    fn stiffness(&self, i: usize, kin: &PairKinematics) -> (f64, f64, f64);
    /// The stored forces of bond `i`.
    fn stored(&self, i: usize) -> StoredForces;
    /// Installs the pushing contact's force in intact bond `i` as tension;
    /// true if it did.
    fn preload(&mut self, i: usize, kin: &PairKinematics) -> bool;
    /// The state of bond `i`'s law, for typed access.
    fn state_any(&self, i: usize) -> &dyn Any;
    /// The state of bond `i`'s law, for typed changes.
    fn state_any_mut(&mut self, i: usize) -> &mut dyn Any;
    /// The group itself, for typed access to its bonds.
    fn as_any(&self) -> &dyn Any;
    /// The bonds with their histories, encoded for a checkpoint.
    fn save(&self) -> Result<Vec<u8>, String>;
    /// Replaces the bonds with those [`BondGroupDyn::save`] encoded; refuses
    /// a list of other pairs than the group's.
    fn restore(&mut self, bytes: &[u8]) -> Result<(), String>;
}

impl<B: BondLaw, C: ContactLaw> BondGroupDyn for BondGroup<B, C> {
    fn name(&self) -> &'static str {
        B::NAME
    }

    fn push(&mut self, a: u32, b: u32, id: u32, normal: Vec3, distance: f64, tensile: f64, shear: f64) {
        let bond = self.law.new_state(distance, tensile, shear);
        self.bonds.push(Bond {
            a,
            b,
            id,
            intact: true,
            contact_excluded: false,
            normal,
            bond,
            contact: C::State::default(),
        });
    }

    fn compute(&mut self, ctx: &StepContext) {
        if ctx.scheme.is_yade() {
            self.run::<true>(ctx);
        } else {
            self.run::<false>(ctx);
        }
    }

    fn len(&self) -> usize {
        self.bonds.len()
    }

    fn load(&self, i: usize) -> &PairLoad {
        &self.chunks[i / CHUNK].loads[i % CHUNK]
    }

    fn loads(&self) -> &[BondChunk] {
        &self.chunks
    }

    fn info(&self, i: usize) -> BondInfo {
        let b = &self.bonds[i];
        BondInfo {
            a: b.a,
            b: b.b,
            intact: b.intact,
            has_contact: self.contact.is_some(),
            contact_excluded: b.contact_excluded,
            law: B::NAME,
        }
    }

    fn id(&self, i: usize) -> u32 {
        self.bonds[i].id
    }

    fn set_intact(&mut self, i: usize, intact: bool) {
        self.bonds[i].intact = intact;
    }

    fn reports(&self, i: usize, kin: &PairKinematics) -> (Option<Response>, Option<Response>) {
        let b = &self.bonds[i];
        let bond = (b.intact || B::ACTS_WHEN_BROKEN).then(|| self.law.report(kin, &b.bond));
        let contact = match &self.contact {
            Some(c) if !b.contact_excluded => Some(c.report(kin, &b.contact)),
            _ => None,
        };
        (bond, contact)
    }

    fn strain_energy(&self, i: usize, kin: &PairKinematics) -> (f64, f64) {
        let b = &self.bonds[i];
        let contact = self.contact.as_ref().map_or(0.0, |c| c.strain_energy(kin, &b.contact));
        (contact, self.law.strain_energy(kin, &b.bond, b.intact))
    }

    fn stiffness(&self, i: usize, kin: &PairKinematics) -> (f64, f64, f64) {
        let b = &self.bonds[i];
        let (mut trans, mut shear, rot) = self.law.stiffness(kin, &b.bond, b.intact);
        if let Some(c) = &self.contact {
            let (kn, ks) = c.stiffness(kin);
            trans += kn.max(ks);
            shear += ks;
        }
        (trans, shear, rot)
    }

    fn stored(&self, i: usize) -> StoredForces {
        self.law.stored(&self.bonds[i].bond)
    }

    fn preload(&mut self, i: usize, kin: &PairKinematics) -> bool {
        let Some(c) = self.contact.as_ref() else { return false };
        let law = &self.law;
        if !law.overlays_contact() {
            return false;
        }
        let b = &mut self.bonds[i];
        let fc = c.report(kin, &b.contact).normal_force;
        if fc <= 0.0 {
            return false;
        }
        law.preload(kin, &mut b.bond, fc)
    }

    fn state_any(&self, i: usize) -> &dyn Any {
        &self.bonds[i].bond
    }

    fn state_any_mut(&mut self, i: usize) -> &mut dyn Any {
        &mut self.bonds[i].bond
    }

    fn as_any(&self) -> &dyn Any {
        self
    }

    fn save(&self) -> Result<Vec<u8>, String> {
        postcard::to_stdvec(&self.bonds).map_err(|e| e.to_string())
    }

    fn restore(&mut self, bytes: &[u8]) -> Result<(), String> {
        let bonds: Vec<Bond<B::State, C::State>> = postcard::from_bytes(bytes).map_err(|e| e.to_string())?;
        let same = bonds.len() == self.bonds.len()
            && bonds
                .iter()
                .zip(&self.bonds)
                .all(|(n, o)| (n.a, n.b, n.id) == (o.a, o.b, o.id));
        if !same {
            return Err(format!("the {} bonds are not the scene's", B::NAME));
        }
        self.bonds = bonds;
        Ok(())
    }
}

/// Makes the group of a bond law with contact law `contact` in parallel.
pub struct MakeBondGroup<'a> {
    /// The contact law acting in parallel, if any.
    pub contact: Option<&'a ContactModel>,
}

struct WithContact<'a, B>(&'a B);

impl<B: BondLaw> ContactVisitor for WithContact<'_, B> {
    type Output = Box<dyn BondGroupDyn>;
    fn visit<C: ContactLaw>(self, c: &C) -> Self::Output {
        Box::new(BondGroup::<B, C>::new(self.0.clone(), Some(c.clone())))
    }
}

impl crate::laws::BondVisitor for MakeBondGroup<'_> {
    type Output = Box<dyn BondGroupDyn>;
    fn visit<B: BondLaw>(self, law: &B) -> Self::Output {
        match self.contact {
            None => Box::new(BondGroup::<B, NoContact>::new(law.clone(), None)),
            Some(c) => c.visit(WithContact(law)),
        }
    }
}

#[cfg(test)]
mod range_sum_tests {
    use super::*;

    /// A small deterministic generator (the test needs no crate for it).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> u64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            self.0 >> 11
        }
        fn unit(&mut self) -> f64 {
            self.next() as f64 / (1u64 << 53) as f64 - 0.5
        }
        fn vec(&mut self) -> Vec3 {
            Vec3::new(self.unit(), self.unit() * 1e3, self.unit() * 1e-3)
        }
    }

    fn rng_wall_force() -> Vec3 {
        Vec3::new(0.25, -1.5e3, 3e-4)
    }

    fn particles(n: usize, rng: &mut Lcg) -> Particles {
        let mut p = Particles::default();
        for i in 0..n {
            p.push_sphere(Vec3::new(i as f64, 0.0, 0.0), 1e-3, 2500.0, 0);
            p.force[i] = rng.vec();
            p.torque[i] = rng.vec();
        }
        p
    }

    /// Sorted pairs (a < b) with gaps up to `reach`, their loads cut into
    /// chunks of uneven lengths (some empty), as the force loops leave them.
    fn loads(n: usize, count: usize, reach: u64, rng: &mut Lcg) -> Vec<Vec<PairLoad>> {
        let mut pairs: Vec<(u32, u32)> = (0..count)
            .map(|_| {
                let a = rng.next() % (n as u64 - 1);
                let b = (a + 1 + rng.next() % reach).min(n as u64 - 1);
                (a as u32, b as u32)
            })
            .collect();
        pairs.sort_unstable();
        let mut chunks = vec![Vec::new()];
        for (a, b) in pairs {
            if rng.next().is_multiple_of(97) {
                chunks.push(Vec::new());
                if rng.next().is_multiple_of(2) {
                    chunks.push(Vec::new());
                }
            }
            chunks.last_mut().unwrap().push(PairLoad {
                a,
                b,
                force_on_b: rng.vec(),
                torque_a: rng.vec(),
                torque_b: rng.vec(),
            });
        }
        chunks
    }

    /// The loads added by ranges of particles, for any range length and
    /// pairs spanning up to the whole list, give every particle's and
    /// wall's sum bit for bit as the serial loop adds them (contacts in
    /// list order, then bonds, then walls).
    #[test]
    fn range_sums_are_the_serial_sums_bit_for_bit() {
        let mut rng = Lcg(7);
        for (n, reach) in [(3000, 5u64), (3000, 400), (2500, 2500), (1, 1), (2, 1)] {
            let base = particles(n, &mut rng);
            let contacts = if n > 1 {
                loads(n, 4 * n, reach, &mut rng)
            } else {
                Vec::new()
            };
            let bonds: Vec<BondChunk> = if n > 1 {
                loads(n, 2 * n, reach, &mut rng)
                    .into_iter()
                    .map(|loads| BondChunk {
                        loads,
                        failures: Vec::new(),
                    })
                    .collect()
            } else {
                Vec::new()
            };
            let wall_loads: Vec<WallLoad> = (0..n / 3)
                .map(|_| WallLoad {
                    wall: (rng.next() % 2) as u32,
                    particle: (rng.next() % n as u64) as u32,
                    force: rng.vec(),
                    torque: rng.vec(),
                })
                .collect();
            let wall = || Wall {
                name: "w".into(),
                point: Vec3::zeros(),
                normal: Vec3::z(),
                material: 0,
                schedule: Default::default(),
                velocity: Vec3::zeros(),
                force: rng_wall_force(),
            };
            let mut serial = base.clone();
            let mut serial_walls = vec![wall(), wall()];
            for l in contacts.iter().flatten().chain(bonds.iter().flat_map(|c| c.loads())) {
                l.scatter(&mut serial);
            }
            for l in &wall_loads {
                let i = l.particle as usize;
                serial.force[i] += l.force;
                serial.torque[i] += l.torque;
                serial_walls[l.wall as usize].force -= l.force;
            }
            let pairs = contacts.iter().chain(bonds.iter().map(|c| &c.loads)).flatten();
            let reach_found = index_reach(pairs.map(|l| (l.a, l.b)));
            for range in [1, 7, 64, 1000, n.max(1)] {
                let mut ranged = base.clone();
                let mut ranged_walls = vec![wall(), wall()];
                scatter_ranges(
                    range,
                    &contacts,
                    &bonds,
                    &wall_loads,
                    reach_found,
                    None,
                    &mut ranged,
                    &mut ranged_walls,
                );
                let bits = |v: &[Vec3]| v.iter().flat_map(|x| x.iter().map(|c| c.to_bits())).collect::<Vec<_>>();
                assert_eq!(
                    bits(&ranged.force),
                    bits(&serial.force),
                    "forces, n {n}, reach {reach}, range {range}"
                );
                assert_eq!(
                    bits(&ranged.torque),
                    bits(&serial.torque),
                    "torques, n {n}, range {range}"
                );
                for (w, s) in ranged_walls.iter().zip(&serial_walls) {
                    assert_eq!(bits(&[w.force]), bits(&[s.force]), "wall force, n {n}, range {range}");
                }
            }
        }
    }
}
