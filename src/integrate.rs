//! Time integration: kick and drift for leap-frog (kick-drift, as YADE) and
//! velocity Verlet (as LIGGGHTS and LAMMPS), local non-viscous damping in the
//! PFC/YADE form, and prescribed motion. A peer's own arithmetic of these
//! stages is a hook in [`crate::peers`].

use crate::model::{Particles, Schedule};
use crate::{Quat, Vec3};

pub use crate::peers::lammps::{KickArithmetic, OrientationUpdate};
use rayon::prelude::*;

/// Particles handed to one task of the parallel particle loops.
const CHUNK: usize = 2048;

/// Runs `f(start, a, b)` on matching chunks of `a` and `b` (in parallel when
/// there is more than one chunk) and returns the smallest particle index any
/// chunk reports (the first particle gone non-finite, for `drift`).
/// Every particle is updated on its own, so the results are the same
/// whatever the number of threads.
pub(crate) fn for_chunks<A: Send, B: Send>(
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

/// What a kick reads besides each particle's velocities and load: the
/// particles' masses, inertias and fixed degrees of freedom, and the
/// settings.
#[derive(Clone, Copy)]
pub(crate) struct KickInputs<'a> {
    pub mass: &'a [f64],
    pub inertia: &'a [f64],
    pub fixed: &'a [crate::model::DofMask],
    pub settings: KickSettings,
}

/// Kicks particle `i` (its velocity `v` and angular velocity `w`, under
/// its force `f` and torque `t`): the arithmetic of [`kick`] for one
/// particle, so a pass that does more per particle gives the same bits.
#[inline(always)]
pub(crate) fn kick_particle(i: usize, v: &mut Vec3, w: &mut Vec3, f: Vec3, t: Vec3, k: &KickInputs) {
    let KickSettings {
        gravity,
        damping,
        dt,
        fraction,
        estimate_offset,
    } = k.settings;
    let alpha = damping.coefficient;
    let fixed = k.fixed[i];
    if fixed == crate::model::DofMask::ALL {
        return;
    }
    let m = k.mass[i];
    let inertia = k.inertia[i];
    if fixed == crate::model::DofMask::NONE && (alpha == 0.0 || damping.damp_gravity) {
        // The common case without a branch per component: the same
        // operations in the same order as the loops below.
        if alpha > 0.0 {
            let v_est = *v + f / m * estimate_offset * dt;
            let w_est = *w + t / inertia * estimate_offset * dt;
            let fd = Vec3::new(
                damp(f.x, v_est.x, alpha),
                damp(f.y, v_est.y, alpha),
                damp(f.z, v_est.z, alpha),
            );
            let td = Vec3::new(
                damp(t.x, w_est.x, alpha),
                damp(t.y, w_est.y, alpha),
                damp(t.z, w_est.z, alpha),
            );
            *v += fd / m * fraction * dt;
            *w += td / inertia * fraction * dt;
        } else {
            *v += f / m * fraction * dt;
            *w += t / inertia * fraction * dt;
        }
        return;
    }
    let gravity_force = gravity * m;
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
    let k = KickInputs {
        mass,
        inertia,
        fixed,
        settings: KickSettings {
            gravity,
            damping,
            dt,
            fraction,
            estimate_offset,
        },
    };
    for_chunks(velocity, angular_velocity, |start, velocity, angular_velocity| {
        for (j, (v, w)) in velocity.iter_mut().zip(angular_velocity).enumerate() {
            let i = start + j;
            kick_particle(i, v, w, force[i], torque[i], &k);
        }
        None
    });
}

/// Sets the fixed degrees of freedom that follow a schedule to the
/// schedule's velocity at time `t` (the middle of the coming interval).
pub fn prescribe(particles: &mut Particles, schedules: &[Schedule], t: f64) {
    for i in 0..particles.len() {
        let Some(s) = particles.schedule[i] else { continue };
        let fixed = particles.fixed[i];
        prescribe_particle(
            &mut particles.velocity[i],
            &mut particles.angular_velocity[i],
            fixed,
            &schedules[s as usize],
            t,
        );
    }
}

/// [`prescribe`] for one particle that follows `schedule`.
#[inline]
fn prescribe_particle(v: &mut Vec3, w: &mut Vec3, fixed: crate::model::DofMask, schedule: &Schedule, t: f64) {
    let (vs, ws) = schedule.at(t);
    for k in 0..3 {
        if fixed.translation(k) {
            v[k] = vs[k];
        }
        if fixed.rotation(k) {
            w[k] = ws[k];
        }
    }
}

/// x += v dt and q <- exp(w dt) q for every particle. Returns the index of
/// a particle whose state is no longer finite, if any.
pub fn drift(particles: &mut Particles, dt: f64) -> Option<usize> {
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
            if !drift_particle(x, q, velocity[i], angular_velocity[i], dt) && bad.is_none() {
                bad = Some(i);
            }
        }
        bad
    })
}

/// [`drift`] for one particle; false if its state is no longer finite.
#[inline(always)]
fn drift_particle(x: &mut Vec3, q: &mut Quat, v: Vec3, w: Vec3, dt: f64) -> bool {
    *x += v * dt;
    if w != Vec3::zeros() {
        let r = Quat::from_scaled_axis(w * dt) * *q;
        *q = Quat::new_normalize(r.into_inner());
    }
    x.iter().all(|c| c.is_finite()) && w.iter().all(|c| c.is_finite())
}

/// The kick, the prescribed velocities at `t_mid` and the drift of every
/// particle in one pass over the particles, for a scene with no peer hook
/// in between: each particle is kicked, prescribed and moved on its own,
/// so the bits are those of [`kick`], [`prescribe`] and [`drift`] in turn.
/// Returns the first particle gone non-finite, if any.
pub fn kick_and_drift(
    particles: &mut Particles,
    schedules: &[Schedule],
    t_mid: f64,
    kick: KickSettings,
) -> Option<usize> {
    let Particles {
        mass,
        inertia,
        force,
        torque,
        fixed,
        schedule,
        velocity,
        angular_velocity,
        position,
        orientation,
        ..
    } = particles;
    let k = KickInputs {
        mass,
        inertia,
        fixed,
        settings: kick,
    };
    let (schedule, dt) = (&*schedule, kick.dt);
    let chunks = |start: usize, v: &mut [Vec3], w: &mut [Vec3], x: &mut [Vec3], q: &mut [Quat]| {
        let mut bad = None;
        let particles = v.iter_mut().zip(w).zip(x).zip(q);
        for (j, (((v, w), x), q)) in particles.enumerate() {
            let i = start + j;
            kick_particle(i, v, w, force[i], torque[i], &k);
            if let Some(s) = schedule[i] {
                prescribe_particle(v, w, k.fixed[i], &schedules[s as usize], t_mid);
            }
            if !drift_particle(x, q, *v, *w, dt) && bad.is_none() {
                bad = Some(i);
            }
        }
        bad
    };
    if velocity.len() <= CHUNK {
        return chunks(0, velocity, angular_velocity, position, orientation);
    }
    velocity
        .par_chunks_mut(CHUNK)
        .zip(angular_velocity.par_chunks_mut(CHUNK))
        .zip(position.par_chunks_mut(CHUNK))
        .zip(orientation.par_chunks_mut(CHUNK))
        .enumerate()
        .filter_map(|(c, (((v, w), x), q))| chunks(c * CHUNK, v, w, x, q))
        .min()
}

/// What a kick applies besides the particles' own loads and masses.
#[derive(Clone, Copy, Debug)]
pub struct KickSettings {
    /// Gravity, m/s^2.
    pub gravity: Vec3,
    /// Local damping.
    pub damping: LocalDamping,
    /// Time step, s.
    pub dt: f64,
    /// The kick's share of the step (1 for leap-frog, 0.5 for a Verlet half).
    pub fraction: f64,
    /// Where the damping's velocity estimate is taken, in steps.
    pub estimate_offset: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The free-sphere path gives, bit for bit, the per-component
    /// arithmetic of the general path: undamped and damped, with the
    /// damping's velocity estimate offset or not.
    #[test]
    fn the_free_sphere_kick_is_the_per_component_kick_bit_for_bit() {
        let mut p = Particles::default();
        for i in 0..50 {
            let x = i as f64;
            let id = p.push_sphere(Vec3::new(x, 0.0, 0.0), 1e-3 * (1.0 + 0.01 * x), 2650.0, 0);
            p.velocity[id] = Vec3::new((0.37 * x).sin(), -(0.11 * x).cos(), 0.0);
            p.angular_velocity[id] = Vec3::new(0.0, (0.7 * x).cos(), -(0.3 * x).sin());
            p.force[id] = Vec3::new(1e-3 * (1.3 * x).cos(), -2e-3 * (0.9 * x).sin(), 1e-4 * x);
            p.torque[id] = Vec3::new(1e-7 * (0.5 * x).sin(), 3e-8, -1e-7 * (0.2 * x).cos());
        }
        let gravity = Vec3::new(0.0, 0.0, -9.81);
        for (alpha, offset) in [(0.0, 0.0), (0.7, 0.5), (0.3, 0.0)] {
            let damping = LocalDamping {
                coefficient: alpha,
                damp_gravity: true,
            };
            let (dt, fraction) = (1.3e-7, 0.5);
            let mut fast = p.clone();
            kick(&mut fast, gravity, damping, dt, fraction, offset);
            for i in 0..p.len() {
                for k in 0..3 {
                    let (m, f, v) = (p.mass[i], p.force[i][k], p.velocity[i][k]);
                    let fd = if alpha > 0.0 {
                        damp(f, v + f / m * offset * dt, alpha)
                    } else {
                        f
                    };
                    assert_eq!(fast.velocity[i][k].to_bits(), (v + fd / m * fraction * dt).to_bits());
                    let (j, t, w) = (p.inertia[i], p.torque[i][k], p.angular_velocity[i][k]);
                    let td = if alpha > 0.0 {
                        damp(t, w + t / j * offset * dt, alpha)
                    } else {
                        t
                    };
                    assert_eq!(
                        fast.angular_velocity[i][k].to_bits(),
                        (w + td / j * fraction * dt).to_bits()
                    );
                }
            }
        }
    }
}
