//! The bonds: which pairs are bonded (`[bonds]`: none, by gap, by YADE's
//! detection factor, or listed)
//! and each bond's strengths, drawn from the law's distributions in the
//! order of the pairs.

use super::checks::{Everything, R, non_negative, particle_pair};
use super::laws::Laws;
use super::particles::separation;
use crate::detect::{LawTable, NeighborList};
use crate::engine::NewBond;
use crate::error::SceneError;
use crate::model::{Material, Particles};
use crate::periodic::PeriodicCell;
use crate::scene::spec::*;
use rand::SeedableRng;
use rand_distr::Distribution;

/// The pairs `[bonds]` bonds, lower id first: by gap in the neighbour
/// search's order, listed ones sorted.
pub(super) fn bonded_pairs(
    spec: &BondsSpec,
    particles: &Particles,
    materials: &[Material],
    laws: &Laws,
    cell: Option<&PeriodicCell>,
) -> R<Vec<(u32, u32)>> {
    let n = particles.len();
    let n_mat = laws.table.count;
    let table = &laws.table;
    let bond_laws = &laws.bond;
    let gap = non_negative("bonds.gap_tolerance", spec.gap_tolerance)?;
    let mut bonded_pairs: Vec<(u32, u32)> = Vec::new();
    if spec.create != BondCreation::DetectionFactor && spec.detection_factor.is_some() {
        return Err(SceneError::new(
            "bonds.detection_factor",
            "given but bonds.create is not \"detection_factor\"",
        ));
    }
    if spec.create != BondCreation::Listed && !spec.pairs.is_empty() {
        return Err(SceneError::new(
            "bonds.pairs",
            "pairs are listed but bonds.create is not \"listed\"",
        ));
    }
    match spec.create {
        BondCreation::None => {}
        BondCreation::Gap => {
            if bond_laws.is_empty() {
                return Err(SceneError::new(
                    "bonds.create",
                    "\"gap\" needs at least one [[bond_law]]",
                ));
            }
            let mut probe = NeighborList::new(gap, n, &[]);
            probe.rebuild_in(particles, &[], &Everything, cell);
            for c in &probe.pairs {
                let (a, b) = (c.a as usize, c.b as usize);
                let g = separation(particles, cell, a, b).norm() - particles.radius[a] - particles.radius[b];
                if g <= gap
                    && table.bond[particles.material[a] as usize * n_mat + particles.material[b] as usize].is_some()
                {
                    bonded_pairs.push((c.a, c.b));
                }
            }
        }
        BondCreation::DetectionFactor => {
            let f = "bonds.detection_factor";
            let factor = spec
                .detection_factor
                .ok_or_else(|| SceneError::new(f, "required by bonds.create = \"detection_factor\""))?;
            if !(factor.is_finite() && factor >= 1.0) {
                return Err(SceneError::new(
                    f,
                    format!("{factor} is not a finite number >= 1 (it enlarges the reach R_A + R_B)"),
                ));
            }
            if bond_laws.is_empty() {
                return Err(SceneError::new(
                    "bonds.create",
                    "\"detection_factor\" needs at least one [[bond_law]]",
                ));
            }
            // The probe reaches (factor - 1) 2 R_max beyond contact (and a
            // little more: its test is strict); YADE's test decides.
            let r_max = particles.radius.iter().fold(0.0f64, |m, &r| m.max(r));
            let mut probe = NeighborList::new((factor - 1.0) * 2.0 * r_max * 1.001 + 1e-9 * r_max, n, &[]);
            probe.rebuild_in(particles, &[], &Everything, cell);
            for c in &probe.pairs {
                let (a, b) = (c.a as usize, c.b as usize);
                // Ig2_Sphere_Sphere_ScGeom::go: no interaction when
                // (factor (R1 + R2))^2 - |d|^2 < 0.
                let reach = factor * (particles.radius[a] + particles.radius[b]);
                if reach * reach - separation(particles, cell, a, b).norm_squared() >= 0.0
                    && table.bond[particles.material[a] as usize * n_mat + particles.material[b] as usize].is_some()
                {
                    bonded_pairs.push((c.a, c.b));
                }
            }
        }
        BondCreation::Listed => {
            for (i, p) in spec.pairs.iter().enumerate() {
                let f = format!("bonds.pairs[{i}]");
                let (p0, p1) = particle_pair(&f, *p, n, "a particle cannot be bonded to itself")?;
                let (a, b) = (p0.min(p1), p0.max(p1));
                let (ma, mb) = (
                    particles.material[a as usize] as usize,
                    particles.material[b as usize] as usize,
                );
                if table.bond[ma * n_mat + mb].is_none() {
                    return Err(SceneError::new(
                        &f,
                        format!(
                            "no bond law between materials \"{}\" and \"{}\"",
                            materials[ma].name, materials[mb].name
                        ),
                    ));
                }
                if bonded_pairs.contains(&(a, b)) {
                    return Err(SceneError::new(&f, format!("pair ({a}, {b}) is listed twice")));
                }
                bonded_pairs.push((a, b));
            }
            bonded_pairs.sort_unstable();
        }
    }
    Ok(bonded_pairs)
}

/// A bond for each pair, its strengths drawn with `[bonds].seed`, pair
/// after pair (tensile, then shear).
pub(super) fn install_bonds(
    seed: u64,
    bonded_pairs: &[(u32, u32)],
    particles: &Particles,
    laws: &Laws,
    cell: Option<&PeriodicCell>,
) -> Vec<NewBond> {
    let n_mat = laws.table.count;
    let table = &laws.table;
    let bond_laws = &laws.bond;
    let bond_strengths = &laws.strengths;
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    bonded_pairs
        .iter()
        .map(|&(a, b)| {
            let (ma, mb) = (particles.material[a as usize], particles.material[b as usize]);
            let law = table.bond[ma as usize * n_mat + mb as usize].expect("checked above");
            let (ts, ss) = &bond_strengths[law as usize];
            let delta = separation(particles, cell, a as usize, b as usize);
            let tensile = draw(ts, &mut rng);
            let shear = draw(ss, &mut rng);
            let model = &bond_laws[law as usize];
            NewBond {
                a,
                b,
                law,
                // A YADE bond law is the pair's whole interaction, broken
                // or not: no contact law acts in parallel.
                contact_law: if model.acts_when_broken() {
                    None
                } else {
                    table.sphere_law(ma, mb)
                },
                normal: delta.normalize(),
                distance: delta.norm(),
                tensile_strength: tensile,
                shear_strength: shear,
            }
        })
        .collect()
}

/// Draws one strength; normal draws are truncated to positive values by
/// drawing again.
fn draw(s: &StrengthSpec, rng: &mut rand_pcg::Pcg64) -> f64 {
    match s {
        StrengthSpec::Value(v) => *v,
        StrengthSpec::Normal(n) if n.std == 0.0 => n.mean,
        StrengthSpec::Normal(n) => {
            let d = rand_distr::Normal::new(n.mean, n.std).expect("validated: std finite and >= 0");
            loop {
                let v: f64 = d.sample(rng);
                if v > 0.0 {
                    return v;
                }
            }
        }
    }
}
