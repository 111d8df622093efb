//! The particles: those listed in `[[particle]]` and those generated on
//! `[[lattice]]` sites, the periodic cell they live in (if any), and the
//! check that generated ones do not overlap.

use super::checks::{Everything, R, finite, positive, vec3};
use super::materials::Materials;
use super::motion::dofs;
use crate::Vec3;
use crate::detect::NeighborList;
use crate::error::SceneError;
use crate::model::{Material, Particles};
use crate::periodic::PeriodicCell;
use crate::scene::spec::*;
use rand::{RngExt, SeedableRng};

/// Builds every particle: the listed ones first (ids from 0), then each
/// lattice's in turn; with `[periodic]`, the cell they are checked against.
pub(super) fn particles(
    scene: &Scene,
    materials: &[Material],
    mats: &Materials,
    overlap_limit: f64,
) -> R<(Particles, Option<PeriodicCell>)> {
    let mut particles = listed_particles(&scene.particle, materials, mats)?;
    let first_generated = particles.len();
    let generated_by = lattice_particles(&scene.lattice, materials, mats, &mut particles)?;
    if particles.is_empty() {
        return Err(SceneError::new(
            "",
            "the scene has no particles: add [[particle]] or [[lattice]] entries",
        ));
    }
    let cell = crate::scene::periodic::cell(scene.periodic.as_ref(), &particles, &scene.wall)?;
    check_initial_overlaps(&particles, first_generated, &generated_by, overlap_limit, cell.as_ref())?;
    Ok((particles, cell))
}

/// The `[[particle]]` tables, one sphere each.
fn listed_particles(specs: &[ParticleSpec], materials: &[Material], mats: &Materials) -> R<Particles> {
    let mut particles = Particles::default();
    for (i, p) in specs.iter().enumerate() {
        let f = format!("particle[{i}]");
        let mat = mats.get(&format!("{f}.material"), &p.material)?;
        let r = positive(&format!("{f}.radius"), p.radius)?;
        let id = particles.push_sphere(
            vec3(&format!("{f}.position"), p.position)?,
            r,
            materials[mat as usize].density,
            mat,
        );
        particles.velocity[id] = vec3(&format!("{f}.velocity"), p.velocity)?;
        particles.angular_velocity[id] = vec3(&format!("{f}.angular_velocity"), p.angular_velocity)?;
        if let Some(d) = &p.fixed {
            particles.fixed[id] = dofs(&format!("{f}.fixed"), d)?;
        }
    }
    Ok(particles)
}

/// The `[[lattice]]` tables: spheres on each lattice's sites, radii drawn
/// from its seed, appended to `particles`; returns the lattice of each
/// generated sphere.
fn lattice_particles(
    specs: &[LatticeSpec],
    materials: &[Material],
    mats: &Materials,
    particles: &mut Particles,
) -> R<Vec<usize>> {
    let mut generated_by = Vec::new();
    for (li, l) in specs.iter().enumerate() {
        let f = format!("lattice[{li}]");
        let mat = mats.get(&format!("{f}.material"), &l.material)?;
        let r = positive(&format!("{f}.radius"), l.radius)?;
        vec3(&format!("{f}.origin"), l.origin)?;
        let s = match l.spacing {
            Some(s) => positive(&format!("{f}.spacing"), s)?,
            None => 2.0 * r,
        };
        for (k, c) in l.count.iter().enumerate() {
            if *c == 0 {
                return Err(SceneError::new(format!("{f}.count[{k}]"), "must be at least 1"));
            }
        }
        let spread = finite(&format!("{f}.radius_spread"), l.radius_spread)?;
        if !(0.0..1.0).contains(&spread) {
            return Err(SceneError::new(
                format!("{f}.radius_spread"),
                format!("must lie in [0, 1), got {spread}"),
            ));
        }
        let mut rng = rand_pcg::Pcg64::seed_from_u64(l.seed);
        for x in lattice_sites(l, s) {
            let ri = if spread > 0.0 {
                r * (1.0 - spread * rng.random::<f64>())
            } else {
                r
            };
            particles.push_sphere(x, ri, materials[mat as usize].density, mat);
            generated_by.push(li);
        }
    }
    Ok(generated_by)
}

/// Refuses generated spheres that overlap by more than
/// `simulation.max_initial_overlap` of the smaller radius (the error names
/// the lattice).
fn check_initial_overlaps(
    particles: &Particles,
    first_generated: usize,
    generated_by: &[usize],
    overlap_limit: f64,
    cell: Option<&PeriodicCell>,
) -> R<()> {
    // Overlaps between generated particles.
    if particles.len() > first_generated {
        let mut probe = NeighborList::new(0.0, particles.len(), &[]);
        probe.rebuild_in(particles, &[], &Everything, cell);
        for c in &probe.pairs {
            let (a, b) = (c.a as usize, c.b as usize);
            if b < first_generated {
                continue;
            }
            let overlap = particles.radius[a] + particles.radius[b] - separation(particles, cell, a, b).norm();
            let limit = overlap_limit * particles.radius[a].min(particles.radius[b]);
            if overlap > limit {
                let li = generated_by[b - first_generated];
                return Err(SceneError::new(
                    format!("lattice[{li}]"),
                    format!(
                        "particles {a} and {b} overlap by {overlap:.3e} m, more than simulation.max_initial_overlap \
                         ({overlap_limit} of the smaller radius = {limit:.3e} m); increase the spacing or the limit"
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The centres of a lattice's sites, `s` the distance between nearest
/// centres.
fn lattice_sites(l: &LatticeSpec, s: f64) -> Vec<Vec3> {
    let o = Vec3::from(l.origin);
    let [nx, ny, nz] = l.count;
    let mut out = Vec::new();
    match l.kind {
        LatticeKind::SimpleCubic => {
            for k in 0..nz {
                for j in 0..ny {
                    for i in 0..nx {
                        out.push(o + Vec3::new(i as f64, j as f64, k as f64) * s);
                    }
                }
            }
        }
        LatticeKind::FaceCentredCubic => {
            let a = s * std::f64::consts::SQRT_2;
            let basis = [
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(0.5, 0.5, 0.0),
                Vec3::new(0.5, 0.0, 0.5),
                Vec3::new(0.0, 0.5, 0.5),
            ];
            for k in 0..nz {
                for j in 0..ny {
                    for i in 0..nx {
                        for b in &basis {
                            out.push(o + (Vec3::new(i as f64, j as f64, k as f64) + b) * a);
                        }
                    }
                }
            }
        }
        LatticeKind::HexagonalClosePacked => {
            let dy = s * 3f64.sqrt() / 2.0;
            let dz = s * (2.0f64 / 3.0).sqrt();
            for k in 0..nz {
                let (ox, oy) = if k % 2 == 1 {
                    (0.5 * s, s * 3f64.sqrt() / 6.0)
                } else {
                    (0.0, 0.0)
                };
                for j in 0..ny {
                    let row = if j % 2 == 1 { 0.5 * s } else { 0.0 };
                    for i in 0..nx {
                        out.push(o + Vec3::new(i as f64 * s + row + ox, j as f64 * dy + oy, k as f64 * dz));
                    }
                }
            }
        }
    }
    out
}

/// The vector from particle `a` to `b`: to `b`'s nearest image in a
/// periodic cell.
pub(super) fn separation(particles: &Particles, cell: Option<&PeriodicCell>, a: usize, b: usize) -> Vec3 {
    match cell {
        Some(c) => c.separation(particles.position[a], particles.position[b]),
        None => particles.position[b] - particles.position[a],
    }
}
