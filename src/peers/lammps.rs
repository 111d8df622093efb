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
