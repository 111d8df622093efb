//! Prescribed motion: `[[motion]]` schedules of particles (held velocity
//! or driven by mass), and the degree-of-freedom masks and velocity
//! schedules that particles and walls share.

use super::checks::{R, particle_id, positive, vec3};
use crate::error::SceneError;
use crate::model::{DofMask, MotionSegment, Particles, Placement, Schedule};
use crate::scene::spec::*;

/// Builds the `[[motion]]` schedules and marks each driven particle with
/// its schedule and mask (and its mass, when driven by mass).
pub(super) fn motions(specs: &[MotionSpec], particles: &mut Particles) -> R<Vec<Schedule>> {
    let n = particles.len();
    let mut schedules = Vec::new();
    for (i, m) in specs.iter().enumerate() {
        let f = format!("motion[{i}]");
        let mut ids: Vec<usize> = Vec::new();
        for (k, &id) in m.particles.iter().enumerate() {
            ids.push(particle_id(&format!("{f}.particles[{k}]"), id, n)?);
        }
        if let Some(b) = &m.select {
            let lo = vec3(&format!("{f}.select.min"), b.min)?;
            let hi = vec3(&format!("{f}.select.max"), b.max)?;
            ids.extend((0..n).filter(|&j| {
                let x = particles.position[j];
                (0..3).all(|k| x[k] >= lo[k] && x[k] <= hi[k])
            }));
        }
        // A particle both listed and in the box (or listed twice) is driven once.
        ids.sort_unstable();
        ids.dedup();
        if ids.is_empty() {
            return Err(SceneError::new(
                &f,
                "selects no particle (give `particles` or a `select` box that holds some centres)",
            ));
        }
        if m.segments.is_empty() {
            return Err(SceneError::new(format!("{f}.segments"), "needs at least one segment"));
        }
        let mut mask = match &m.dofs {
            Some(d) => dofs(&format!("{f}.dofs"), d)?,
            None => DofMask::ALL,
        };
        let mut sched = schedule(&format!("{f}.segments"), &m.segments)?;
        if let Some(mass) = m.mass {
            let mass = positive(&format!("{f}.mass"), mass)?;
            if m.dofs.is_some() {
                return Err(SceneError::new(
                    format!("{f}.dofs"),
                    "is not used with `mass`: a particle driven by mass has all its velocity and spin set \
                     at each segment start and is free otherwise; remove it",
                ));
            }
            mask = DofMask::NONE;
            sched.set_at_segment_start = true;
            for &j in &ids {
                particles.mass[j] = mass;
                particles.inertia[j] = 0.4 * mass * particles.radius[j] * particles.radius[j];
            }
        }
        sched.placement = match m.positions.as_deref() {
            None | Some("integrated") => Placement::Integrated,
            Some(name @ ("from_segment_start" | "frozen")) if m.mass.is_some() || m.dofs.is_some() => {
                return Err(SceneError::new(
                    format!("{f}.positions"),
                    format!(
                        "\"{name}\" places particles held on every degree of freedom; \
                         remove `mass` and `dofs`, or this key"
                    ),
                ));
            }
            Some("from_segment_start") => Placement::FromSegmentStart,
            Some("frozen") => Placement::Frozen,
            Some(other) => {
                return Err(SceneError::new(
                    format!("{f}.positions"),
                    format!("must be \"integrated\", \"from_segment_start\" or \"frozen\", not \"{other}\""),
                ));
            }
        };
        let sid = schedules.len() as u32;
        schedules.push(sched);
        for j in ids {
            if particles.schedule[j].is_some() {
                return Err(SceneError::new(
                    &f,
                    format!("particle {j} is already driven by an earlier motion"),
                ));
            }
            particles.schedule[j] = Some(sid);
            particles.fixed[j] = particles.fixed[j] | mask;
        }
    }
    Ok(schedules)
}

/// A degree-of-freedom mask: "all", "none" or a list of names.
pub(super) fn dofs(field: &str, spec: &DofSpec) -> R<DofMask> {
    match spec {
        DofSpec::Named(s) if s == "all" => Ok(DofMask::ALL),
        DofSpec::Named(s) if s == "none" => Ok(DofMask::NONE),
        DofSpec::Named(s) => Err(SceneError::new(
            field,
            format!("must be \"all\", \"none\" or a list of x, y, z, rx, ry, rz; got \"{s}\""),
        )),
        DofSpec::List(names) => names.iter().try_fold(DofMask::NONE, |m, n| {
            DofMask::from_name(n).map(|d| m | d).ok_or_else(|| {
                SceneError::new(
                    field,
                    format!("unknown degree of freedom \"{n}\" (expected x, y, z, rx, ry, rz)"),
                )
            })
        }),
    }
}

/// A velocity schedule: segments end to end, the last one may last
/// forever.
pub(super) fn schedule(field: &str, segments: &[SegmentSpec]) -> R<Schedule> {
    let mut end = 0.0;
    let mut out = Vec::with_capacity(segments.len());
    for (i, s) in segments.iter().enumerate() {
        let f = format!("{field}[{i}]");
        let duration = match s.duration {
            Some(d) => positive(&format!("{f}.duration"), d)?,
            None if i + 1 == segments.len() => f64::INFINITY,
            None => {
                return Err(SceneError::new(
                    format!("{f}.duration"),
                    "is required on every segment but the last",
                ));
            }
        };
        end += duration;
        out.push(MotionSegment {
            end_time: end,
            velocity: vec3(&format!("{f}.velocity"), s.velocity)?,
            angular_velocity: vec3(&format!("{f}.angular_velocity"), s.angular_velocity)?,
        });
    }
    Ok(Schedule {
        segments: out,
        set_at_segment_start: false,
        placement: Placement::Integrated,
    })
}
