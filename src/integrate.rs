//! Time integration: kick and drift for leap-frog (kick-drift, as YADE) and
//! velocity Verlet (as LIGGGHTS and LAMMPS), local non-viscous damping in the
//! PFC/YADE form, and prescribed motion.

use crate::model::{Particles, Placement, Schedule};
use crate::{Quat, Vec3};
use rayon::prelude::*;

/// Particles handed to one task of the parallel particle loops.
const CHUNK: usize = 2048;

/// Runs `f(start, a, b)` on matching chunks of `a` and `b` (in parallel when
/// there is more than one chunk) and returns the smallest particle index any
/// chunk reports (the first particle gone non-finite, for `drift`).
/// Every particle is updated on its own, so the results are the same
/// whatever the number of threads.
fn for_chunks<A: Send, B: Send>(
    a: &mut [A],
    b: &mut [B],
    f: impl Fn(usize, &mut [A], &mut [B]) -> Option<usize> + Sync,
) -> Option<usize> {
    if a.len() <= CHUNK {
        return f(0, a, b);
    }
    // The smallest index any chunk reports, without collecting: the step
    // loop does not allocate.
    a.par_chunks_mut(CHUNK)
        .zip(b.par_chunks_mut(CHUNK))
        .enumerate()
        .filter_map(|(i, (a, b))| f(i * CHUNK, a, b))
        .min()
}

/// The time integrator of a scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Integrator {
    /// Kick-drift leap-frog: v(n+1/2) = v(n-1/2) + a(n) dt, x(n+1) = x(n) + v(n+1/2) dt.
    /// Stored velocities lag positions by half a step; an initial velocity is
    /// read as v(-1/2) (YADE's convention).
    LeapFrog,
    /// Velocity Verlet: half kick, drift, forces, half kick. Stored velocities
    /// are at the same time as positions.
    VelocityVerlet,
}

impl Integrator {
    /// Name used in scenes.
    pub fn name(self) -> &'static str {
        match self {
            Integrator::LeapFrog => "leapfrog",
            Integrator::VelocityVerlet => "velocity_verlet",
        }
    }
}

/// Local non-viscous damping (Cundall): each component of the force is
/// reduced by alpha |F_i| in the direction opposing the velocity component.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocalDamping {
    /// alpha in [0, 1).
    pub coefficient: f64,
    /// Whether gravity is part of the damped force (YADE's `dampGravity`).
    pub damp_gravity: bool,
}

/// Applies the damping to one component: `force` is the force to damp,
/// `velocity` the best estimate of the velocity at the force's time.
#[inline]
fn damp(force: f64, velocity: f64, alpha: f64) -> f64 {
    if velocity == 0.0 {
        return force;
    }
    force - alpha * force.abs() * velocity.signum()
}

/// The arithmetic of the velocity-Verlet half kicks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum KickArithmetic {
    /// v += (f / m) (dt / 2), w += (t / I) (dt / 2), with the damping and
    /// gravity of [`kick`].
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

/// v += a * fraction * dt for every free degree of freedom. The damping's
/// velocity estimate is v + a * estimate_offset * dt (the velocity at the time
/// the force was computed), with a the damped acceleration: without
/// `damp_gravity`, that of the force less gravity (YADE's NewtonIntegrator).
pub fn kick(
    particles: &mut Particles,
    gravity: Vec3,
    damping: LocalDamping,
    dt: f64,
    fraction: f64,
    estimate_offset: f64,
) {
    let alpha = damping.coefficient;
    let Particles {
        mass,
        inertia,
        force,
        torque,
        fixed,
        velocity,
        angular_velocity,
        ..
    } = particles;
    let (mass, inertia, force, torque, fixed) = (&*mass, &*inertia, &*force, &*torque, &*fixed);
    for_chunks(velocity, angular_velocity, |start, velocity, angular_velocity| {
        for (j, (v, w)) in velocity.iter_mut().zip(angular_velocity).enumerate() {
            let i = start + j;
            let fixed = fixed[i];
            if fixed == crate::model::DofMask::ALL {
                continue;
            }
            let m = mass[i];
            let inertia = inertia[i];
            let gravity_force = gravity * m;
            let f = force[i];
            let t = torque[i];
            for k in 0..3 {
                if fixed.translation(k) {
                    continue;
                }
                let mut fk = f[k];
                if alpha > 0.0 && !damping.damp_gravity {
                    // YADE (dampGravity = false) damps the acceleration of
                    // the force without gravity, its velocity estimate
                    // built from that acceleration too, and adds g after.
                    let a = (fk - gravity_force[k]) / m;
                    let v_est = v[k] + a * estimate_offset * dt;
                    v[k] += (damp(a, v_est, alpha) + gravity[k]) * fraction * dt;
                    continue;
                }
                if alpha > 0.0 {
                    let v_est = v[k] + fk / m * estimate_offset * dt;
                    fk = damp(fk, v_est, alpha);
                }
                v[k] += fk / m * fraction * dt;
            }
            for k in 0..3 {
                if fixed.rotation(k) {
                    continue;
                }
                let mut tk = t[k];
                if alpha > 0.0 {
                    let w_est = w[k] + tk / inertia * estimate_offset * dt;
                    tk = damp(tk, w_est, alpha);
                }
                w[k] += tk / inertia * fraction * dt;
            }
        }
        None
    });
}

/// Sets the velocity and spin of the particles driven by mass
/// ([`Schedule::set_at_segment_start`]) to their segment's, where a segment
/// starts in the interval whose middle is `t` (`first`: the first interval).
pub fn set_at_segment_starts(particles: &mut Particles, schedules: &[Schedule], t: f64, dt: f64, first: bool) {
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

/// Where a segment of a schedule placed [`Placement::FromSegmentStart`]
/// starts in the interval from `step` (whose middle is `t`), and at step 0
/// for [`Placement::Frozen`], its particles' positions and that step become
/// their anchors.
pub fn anchor_at_segment_starts(
    particles: &Particles,
    schedules: &[Schedule],
    anchors: &mut [(Vec3, u64)],
    step: u64,
    t: f64,
    dt: f64,
) {
    for (i, anchor) in anchors.iter_mut().enumerate() {
        let Some(s) = particles.schedule[i] else { continue };
        let s = &schedules[s as usize];
        let starts = step == 0 || s.segment_index(t) != s.segment_index(t - dt);
        if s.placement == Placement::FromSegmentStart && starts || s.placement == Placement::Frozen && step == 0 {
            *anchor = (particles.position[i], step);
        }
    }
}

/// x = x0 + v ((n - n0) dt) for the driven translations of the particles
/// placed [`Placement::FromSegmentStart`], at the new step `step`, in `fix
/// move linear`'s arithmetic (the drift's x + v dt differs from it by ulps
/// that add up); x = x0 for those placed [`Placement::Frozen`].
pub fn place_from_anchors(
    particles: &mut Particles,
    schedules: &[Schedule],
    anchors: &[(Vec3, u64)],
    step: u64,
    dt: f64,
) {
    for (i, &(x0, n0)) in anchors.iter().enumerate() {
        let Some(s) = particles.schedule[i] else { continue };
        let placement = schedules[s as usize].placement;
        if placement == Placement::Integrated {
            continue;
        }
        let delta = (step - n0) as f64 * dt;
        for k in 0..3 {
            if particles.fixed[i].translation(k) {
                particles.position[i][k] = if placement == Placement::Frozen {
                    x0[k]
                } else {
                    x0[k] + particles.velocity[i][k] * delta
                };
            }
        }
    }
}

/// Sets the fixed degrees of freedom that follow a schedule to the
/// schedule's velocity at time `t` (the middle of the coming interval).
pub fn prescribe(particles: &mut Particles, schedules: &[Schedule], t: f64) {
    for i in 0..particles.len() {
        let Some(s) = particles.schedule[i] else { continue };
        let (v, w) = schedules[s as usize].at(t);
        let fixed = particles.fixed[i];
        for k in 0..3 {
            if fixed.translation(k) {
                particles.velocity[i][k] = v[k];
            }
            if fixed.rotation(k) {
                particles.angular_velocity[i][k] = w[k];
            }
        }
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

/// x += v dt and the orientation update for every particle. Returns the
/// index of a particle whose state is no longer finite, if any.
pub fn drift(particles: &mut Particles, dt: f64, orientation_update: OrientationUpdate) -> Option<usize> {
    match orientation_update {
        OrientationUpdate::Exact => drift_exact(particles, dt),
        OrientationUpdate::Richardson => drift_richardson(particles, dt),
    }
}

/// [`drift`] with LAMMPS's Richardson update of the orientations (every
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

/// [`drift`] with q <- exp(w dt) q.
fn drift_exact(particles: &mut Particles, dt: f64) -> Option<usize> {
    let Particles {
        position,
        orientation,
        velocity,
        angular_velocity,
        ..
    } = particles;
    let (velocity, angular_velocity) = (&*velocity, &*angular_velocity);
    for_chunks(position, orientation, |start, position, orientation| {
        let mut bad = None;
        for (j, (x, q)) in position.iter_mut().zip(orientation).enumerate() {
            let i = start + j;
            let v = velocity[i];
            let w = angular_velocity[i];
            *x += v * dt;
            if w != Vec3::zeros() {
                let r = Quat::from_scaled_axis(w * dt) * *q;
                *q = Quat::new_normalize(r.into_inner());
            }
            if bad.is_none() && !(x.iter().all(|c| c.is_finite()) && w.iter().all(|c| c.is_finite())) {
                bad = Some(i);
            }
        }
        bad
    })
}
