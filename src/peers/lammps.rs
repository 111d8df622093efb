//! LAMMPS's departures from bondlab's step, as the cross-check cases use
//! them: `run` set-ups at phase starts, atoms driven by a very large mass,
//! fix nve/sphere's and fix nve/bpm/sphere's kick arithmetic, and the
//! Richardson update of the orientations.

use super::{HookState, StartActions, StepHook};
use crate::integrate::{self, for_chunks};
use crate::model::{Particles, Schedule};
use crate::{Quat, Vec3};

/// A `run` set-up at each of `steps` (sorted), as LAMMPS's: before the step,
/// the prescribed velocities of the coming interval are set and the forces
/// computed again at the same positions without advancing any history
/// (step 0: the initial forces see the first interval's velocities).
#[derive(Debug)]
pub struct RunSetups {
    /// The steps, sorted.
    pub steps: Vec<u64>,
}

impl StepHook for RunSetups {
    fn at_setup(&self, s: &mut HookState) -> bool {
        if s.step == 0 && self.steps.first() == Some(&0) {
            integrate::prescribe(s.particles, s.schedules, s.t_mid);
        }
        false
    }
    fn at_step_start(&self, s: &mut HookState) -> StartActions {
        if s.step == 0 || self.steps.binary_search(&s.step).is_err() {
            return StartActions::default();
        }
        integrate::prescribe(s.particles, s.schedules, s.t_mid);
        StartActions {
            recompute_forces: true,
            ..StartActions::default()
        }
    }
}

/// Particles driven by mass ([`Schedule::set_at_segment_start`]): free, with
/// their velocity and spin set to a segment's when it starts, as the cases
/// `set` the velocity of a very massive atom.
#[derive(Debug)]
pub struct MassDriven;

impl StepHook for MassDriven {
    fn at_setup(&self, s: &mut HookState) -> bool {
        if s.step == 0 {
            set_at_segment_starts(s.particles, s.schedules, s.t_mid, s.dt, true);
        }
        false
    }
    fn at_step_start(&self, s: &mut HookState) -> StartActions {
        if s.step > 0 {
            set_at_segment_starts(s.particles, s.schedules, s.t_mid, s.dt, false);
        }
        StartActions::default()
    }
}

/// The velocity-Verlet half kicks in LAMMPS's arithmetic.
#[derive(Debug)]
pub struct Kick(pub KickArithmetic);

impl StepHook for Kick {
    fn half_kick(&self, p: &mut Particles, dt: f64) -> bool {
        kick_lammps(p, dt, self.0);
        true
    }
}

/// The drift with fix nve/bpm/sphere's Richardson update of the orientations.
#[derive(Debug)]
pub struct RichardsonDrift;

impl StepHook for RichardsonDrift {
    fn drift(&self, p: &mut Particles, dt: f64) -> Option<Option<usize>> {
        Some(drift_richardson(p, dt))
    }
}

/// The arithmetic of the velocity-Verlet half kicks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum KickArithmetic {
    /// v += (f / m) (dt / 2), w += (t / I) (dt / 2), with the damping and
    /// gravity of [`integrate::kick`].
    #[default]
    Bondlab,
    /// LAMMPS's fix nve/sphere (units lj, ftm2v = 1): dtf = dt / 2,
    /// v += (dtf / m) f, w += ((dtf / 0.4) / (R R m)) t; no damping, no
    /// gravity (LAMMPS's would be a force). The same values as
    /// [`KickArithmetic::Bondlab`] up to the last bit, which matters where
    /// the peer's own round-off is amplified (bpm/rotational's acos at small
    /// angles).
    LammpsSphere,
    /// LAMMPS's fix nve/bpm/sphere: as [`KickArithmetic::LammpsSphere`] but
    /// w += (dtf / (0.4 (R R m))) t.
    LammpsBpmSphere,
}

/// One half kick in LAMMPS's order of operations (`which` is one of the
/// LAMMPS variants of [`KickArithmetic`]).
pub fn kick_lammps(particles: &mut Particles, dt: f64, which: KickArithmetic) {
    let Particles {
        mass,
        radius,
        force,
        torque,
        fixed,
        velocity,
        angular_velocity,
        ..
    } = particles;
    let (mass, radius, force, torque, fixed) = (&*mass, &*radius, &*force, &*torque, &*fixed);
    let dtf = 0.5 * dt;
    let dtfrotate = dtf / 0.4;
    for_chunks(velocity, angular_velocity, |start, velocity, angular_velocity| {
        for (j, (v, w)) in velocity.iter_mut().zip(angular_velocity).enumerate() {
            let i = start + j;
            let fixed = fixed[i];
            let dtfm = dtf / mass[i];
            let dtirotate = if which == KickArithmetic::LammpsBpmSphere {
                dtf / (0.4 * (radius[i] * radius[i] * mass[i]))
            } else {
                dtfrotate / (radius[i] * radius[i] * mass[i])
            };
            for k in 0..3 {
                if !fixed.translation(k) {
                    v[k] += dtfm * force[i][k];
                }
                if !fixed.rotation(k) {
                    w[k] += dtirotate * torque[i][k];
                }
            }
        }
        None
    });
}

/// Sets the velocity and spin of the particles driven by mass
/// ([`Schedule::set_at_segment_start`]) to their segment's, where a segment
/// starts in the interval whose middle is `t` (`first`: the first interval).
fn set_at_segment_starts(particles: &mut Particles, schedules: &[Schedule], t: f64, dt: f64, first: bool) {
    for i in 0..particles.len() {
        let Some(s) = particles.schedule[i] else { continue };
        let s = &schedules[s as usize];
        if !s.set_at_segment_start || (!first && s.segment_index(t) == s.segment_index(t - dt)) {
            continue;
        }
        let (v, w) = s.at(t);
        particles.velocity[i] = v;
        particles.angular_velocity[i] = w;
    }
}

/// How orientations follow the angular velocity over a drift.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum OrientationUpdate {
    /// q <- exp(w dt) q, the exact rotation at constant w (the default).
    #[default]
    Exact,
    /// LAMMPS's `MathExtra::richardson_sphere` (fix nve/bpm/sphere): two
    /// first-order half steps and one full step of dq/dt = (0, w) q / 2,
    /// combined by Richardson extrapolation, renormalising each.
    Richardson,
}

impl OrientationUpdate {
    /// Name used in scenes.
    pub fn name(self) -> &'static str {
        match self {
            OrientationUpdate::Exact => "exact",
            OrientationUpdate::Richardson => "richardson",
        }
    }
}

/// LAMMPS's `qnormalize`: q times 1/|q|.
#[inline]
fn qnormalize(q: [f64; 4]) -> [f64; 4] {
    let n = 1.0 / (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    [q[0] * n, q[1] * n, q[2] * n, q[3] * n]
}

/// LAMMPS's `vecquat`: (0, w) q.
#[inline]
fn vecquat(a: Vec3, b: [f64; 4]) -> [f64; 4] {
    [
        -a[0] * b[1] - a[1] * b[2] - a[2] * b[3],
        b[0] * a[0] + a[1] * b[3] - a[2] * b[2],
        b[0] * a[1] + a[2] * b[1] - a[0] * b[3],
        b[0] * a[2] + a[0] * b[2] - a[1] * b[1],
    ]
}

/// LAMMPS's `richardson_sphere(q, w, dtq)` with dtq = dt/2, on q as
/// (w, i, j, k), in LAMMPS's order of operations.
pub fn richardson_sphere(q: [f64; 4], w: Vec3, dtq: f64) -> [f64; 4] {
    let wq = vecquat(w, q);
    let qfull = qnormalize([
        q[0] + dtq * wq[0],
        q[1] + dtq * wq[1],
        q[2] + dtq * wq[2],
        q[3] + dtq * wq[3],
    ]);
    let h = 0.5 * dtq;
    let qhalf = qnormalize([q[0] + h * wq[0], q[1] + h * wq[1], q[2] + h * wq[2], q[3] + h * wq[3]]);
    let wq = vecquat(w, qhalf);
    let qhalf = qnormalize([
        qhalf[0] + h * wq[0],
        qhalf[1] + h * wq[1],
        qhalf[2] + h * wq[2],
        qhalf[3] + h * wq[3],
    ]);
    qnormalize([
        2.0 * qhalf[0] - qfull[0],
        2.0 * qhalf[1] - qfull[1],
        2.0 * qhalf[2] - qfull[2],
        2.0 * qhalf[3] - qfull[3],
    ])
}

/// The drift with LAMMPS's Richardson update of the orientations (every
/// particle, spinning or not, as fix nve/bpm/sphere does).
fn drift_richardson(particles: &mut Particles, dt: f64) -> Option<usize> {
    let Particles {
        position,
        orientation,
        velocity,
        angular_velocity,
        ..
    } = particles;
    let (velocity, angular_velocity) = (&*velocity, &*angular_velocity);
    let dtq = 0.5 * dt;
    for_chunks(position, orientation, |start, position, orientation| {
        let mut bad = None;
        for (j, (x, q)) in position.iter_mut().zip(orientation).enumerate() {
            let i = start + j;
            let v = velocity[i];
            let w = angular_velocity[i];
            *x = Vec3::new(x[0] + dt * v[0], x[1] + dt * v[1], x[2] + dt * v[2]);
            let c = q.as_ref().coords;
            let r = richardson_sphere([c[3], c[0], c[1], c[2]], w, dtq);
            *q = Quat::new_unchecked(nalgebra::Quaternion::new(r[0], r[1], r[2], r[3]));
            if bad.is_none() && !(x.iter().all(|c| c.is_finite()) && w.iter().all(|c| c.is_finite())) {
                bad = Some(i);
            }
        }
        bad
    })
}

/// The order in which the bonds' loads are added to the particles.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BondSumOrder {
    /// bondlab's bond list (sorted by pair), whatever broke.
    #[default]
    List,
    /// LAMMPS's bond list ([`BondList`]): the same as [`BondSumOrder::List`]
    /// for a list created in sorted order, until a bond breaks.
    Lammps,
}

/// LAMMPS's bond list with `newton_bond` off (`NTopoBondAll::build`): for
/// each atom i in order, the bonds of its bond array (`bond_atom[i]`, in
/// creation order) whose other atom comes after i. A break removes the bond
/// from both atoms' arrays as `BondBPM::process_broken` does, the array's
/// last bond taking its slot (`Vec::swap_remove`), so from the next rebuild
/// on an atom's bonds are no longer in pair order and its bond forces are
/// summed in another order. The list is rebuilt after every computation
/// with breaks, as LAMMPS rebuilds it at every step under the generated
/// inputs' `neigh_modify every 1 delay 0 check no`. Everything is allocated
/// when it is made; a break only moves entries.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct BondList {
    /// (a, b) of each bond, by its index in bondlab's list.
    pairs: Vec<(u32, u32)>,
    /// Each atom's bond array: bond indices, in LAMMPS's slot order.
    slots: Vec<Vec<u32>>,
    /// The intact bonds in bond-list order.
    order: Vec<u32>,
    /// Each bond's position in `order` (`u32::MAX` once broken).
    rank: Vec<u32>,
    /// Broken bonds, in the order they broke.
    broken: Vec<u32>,
    /// Broken bonds, by index (bondlab's list is in pair order).
    broken_sorted: Vec<u32>,
    /// Scratch: the bonds that break in one computation.
    breaking: Vec<u32>,
}

impl BondList {
    /// The list of `particles` atoms whose bonds were created in the order
    /// of `pairs` (`create_bonds single/bond a b` for each, which appends
    /// the bond to both atoms' arrays).
    pub fn new(particles: usize, pairs: &[(u32, u32)]) -> Self {
        let mut slots = vec![Vec::new(); particles];
        for (id, &(a, b)) in pairs.iter().enumerate() {
            slots[a as usize].push(id as u32);
            slots[b as usize].push(id as u32);
        }
        let mut list = BondList {
            pairs: pairs.to_vec(),
            slots,
            order: Vec::with_capacity(pairs.len()),
            rank: vec![u32::MAX; pairs.len()],
            broken: Vec::with_capacity(pairs.len()),
            broken_sorted: Vec::with_capacity(pairs.len()),
            breaking: Vec::with_capacity(pairs.len()),
        };
        list.rebuild();
        list
    }

    /// Takes the slots and breaks of `saved` (a checkpoint's list), which
    /// must be of the same bonds; keeps this list's allocations, so a
    /// resumed run allocates nothing more when its bonds break.
    pub fn restore_from(&mut self, saved: BondList) -> Result<(), String> {
        let n = self.pairs.len();
        if saved.pairs != self.pairs
            || saved.slots.len() != self.slots.len()
            || saved.rank.len() != n
            || saved.broken.len() > n
            || saved.broken_sorted.len() != saved.broken.len()
            || saved
                .slots
                .iter()
                .flatten()
                .chain(&saved.order)
                .any(|&id| id as usize >= n)
        {
            return Err("its LAMMPS bond list is not that of the scene's bonds".into());
        }
        self.slots = saved.slots;
        self.order.clear();
        self.order.extend_from_slice(&saved.order);
        self.rank = saved.rank;
        self.broken.clear();
        self.broken.extend_from_slice(&saved.broken);
        self.broken_sorted.clear();
        self.broken_sorted.extend_from_slice(&saved.broken_sorted);
        Ok(())
    }

    /// The intact bonds, in LAMMPS's bond-list order.
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// The broken bonds, in the order they broke.
    pub fn broken(&self) -> &[u32] {
        &self.broken
    }

    /// The broken bonds, by index in bondlab's list (pair order).
    pub fn broken_in_pair_order(&self) -> &[u32] {
        &self.broken_sorted
    }

    /// `NTopoBondAll::build`.
    fn rebuild(&mut self) {
        self.order.clear();
        for (i, slots) in self.slots.iter().enumerate() {
            for &id in slots {
                let (a, b) = self.pairs[id as usize];
                let other = if a as usize == i { b } else { a };
                if (i as u32) < other {
                    self.rank[id as usize] = self.order.len() as u32;
                    self.order.push(id);
                }
            }
        }
    }

    /// Removes the bonds `ids` that broke in one computation, in the order
    /// LAMMPS meets them (its bond-list order), then rebuilds the list.
    pub fn remove(&mut self, ids: impl IntoIterator<Item = u32>) {
        self.breaking.clear();
        self.breaking
            .extend(ids.into_iter().filter(|&id| self.rank[id as usize] != u32::MAX));
        if self.breaking.is_empty() {
            return;
        }
        let rank = &self.rank;
        self.breaking.sort_unstable_by_key(|&id| rank[id as usize]);
        for &id in &self.breaking {
            let (a, b) = self.pairs[id as usize];
            for atom in [a, b] {
                let s = &mut self.slots[atom as usize];
                if let Some(m) = s.iter().position(|&x| x == id) {
                    s.swap_remove(m);
                }
            }
            self.rank[id as usize] = u32::MAX;
            self.broken.push(id);
            let at = self.broken_sorted.partition_point(|&x| x < id);
            self.broken_sorted.insert(at, id);
        }
        self.rebuild();
    }
}

/// Adds the pair and bond loads to the particles in LAMMPS's order: the
/// pair forces first, in the order of its half neighbour list, which for a
/// specimen in one neighbour bin (every cross-check case: the generated
/// inputs' skin of 0.5 spans it) is pair order, the contacts of broken
/// bonds among them; then the intact bonds in its bond list's order. With
/// unbonded contacts of more than one law, the broken bonds' contacts come
/// after them (not LAMMPS's order; no case has two).
pub fn scatter_loads(
    list: &BondList,
    contact_groups: &[Box<dyn crate::groups::ContactGroupDyn>],
    bond_groups: &[Box<dyn crate::groups::BondGroupDyn>],
    bond_slots: &[(u32, u32)],
    cursors: &mut Vec<(usize, usize)>,
    p: &mut Particles,
) {
    let bond = |id: u32| {
        let (g, i) = bond_slots[id as usize];
        bond_groups[g as usize].load(i as usize)
    };
    let mut with_loads = contact_groups
        .iter()
        .filter(|g| g.loads().iter().any(|c| !c.is_empty()));
    let (first, more) = (with_loads.next(), with_loads.next().is_some());
    let broken = list.broken_in_pair_order();
    if more || first.is_none() {
        crate::groups::scatter_contact_loads(contact_groups, cursors, p);
        for &id in broken {
            bond(id).scatter(p);
        }
    } else {
        // a merge by pair of the contacts (in pair order) and the broken bonds (bond index order is pair order)
        let mut broken = broken.iter().map(|&id| bond(id)).peekable();
        for load in first.into_iter().flat_map(|g| g.loads().iter().flatten()) {
            while let Some(b) = broken.next_if(|b| (b.a, b.b) < (load.a, load.b)) {
                b.scatter(p);
            }
            load.scatter(p);
        }
        for b in broken {
            b.scatter(p);
        }
    }
    for &id in list.order() {
        bond(id).scatter(p);
    }
}

#[cfg(test)]
mod tests {
    use super::BondList;

    #[test]
    fn bond_list_in_creation_order_until_a_break_moves_the_atoms_last_bond_into_its_slot() {
        // bonds 0..4: (0,1) (0,2) (0,3) (0,4) (1,2)
        let mut l = BondList::new(5, &[(0, 1), (0, 2), (0, 3), (0, 4), (1, 2)]);
        assert_eq!(l.order(), &[0, 1, 2, 3, 4]);
        l.remove([1]);
        // atom 0's array [0 1 2 3] -> [0 3 2]; (1,2) stays listed under atom 1
        assert_eq!(l.order(), &[0, 3, 2, 4]);
        assert_eq!(l.broken(), &[1]);
        l.remove([1]);
        assert_eq!(l.order(), &[0, 3, 2, 4], "a bond breaks once");
    }

    #[test]
    fn bond_list_takes_the_breaks_of_one_step_in_its_own_order_not_by_index() {
        let pairs: Vec<(u32, u32)> = (1..=6).map(|j| (0, j)).collect();
        let mut l = BondList::new(7, &pairs);
        l.remove([1]);
        assert_eq!(l.order(), &[0, 5, 2, 3, 4]);
        // 5 comes before 2 in the list: [0 5 2 3 4] -> [0 4 2 3] -> [0 4 3]
        // (by index it would be [0 5 4 3] -> [0 3 4])
        l.remove([2, 5]);
        assert_eq!(l.order(), &[0, 4, 3]);
        assert_eq!(l.broken(), &[1, 5, 2]);
    }

    #[test]
    fn bond_list_lists_a_bond_under_its_first_atom_whatever_the_pair_order() {
        let l = BondList::new(3, &[(2, 1), (0, 2)]);
        // atom 0: bond 1; atom 1: bond 0 (to 2)
        assert_eq!(l.order(), &[1, 0]);
    }
}
