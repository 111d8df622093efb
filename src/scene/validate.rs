//! Checks of a scene's values that the build does not make on its own:
//! physically meaningful ranges of radii, densities, moduli and
//! stiffnesses, and listed particles that coincide or overlap deeply.
//! Values that are not finite or not positive are left to the build, which
//! names them as such.

use super::spec::*;
use crate::error::SceneError;

type R<T> = Result<T, SceneError>;

/// Radii accepted, m: from a nanometre to a kilometre.
pub const RADIUS: (f64, f64) = (1e-9, 1e3);
/// Densities accepted, kg/m^3 (air is about 1.2, osmium 22,600).
pub const DENSITY: (f64, f64) = (1e-3, 1e6);
/// Moduli accepted (Young's, bond and contact moduli), Pa.
pub const MODULUS: (f64, f64) = (1e3, 1e13);
/// LAMMPS stiffnesses accepted, in their own units (N/m, N/m^2, N m/rad).
pub const STIFFNESS: (f64, f64) = (1e-9, 1e13);
/// A lattice's origin components and its extent (spacing times the largest
/// count, times two for the cells of fcc) must stay within this, m: beyond
/// it its sites overflow to infinity (and the grid of the overlap check
/// degenerates).
pub const LATTICE_EXTENT: f64 = 1e9;
/// Listed particles may start overlapping (a contact test does), but not
/// by more than this fraction of the smaller radius: two coincident or
/// deeply interpenetrating spheres fly apart at the first step.
pub const DEEP_OVERLAP: f64 = 0.5;

fn in_range(field: &str, v: f64, (lo, hi): (f64, f64), unit: &str) -> R<()> {
    // Zero, negative and non-finite values get the build's own message.
    if !v.is_finite() || v <= 0.0 || (lo..=hi).contains(&v) {
        return Ok(());
    }
    Err(SceneError::new(
        field,
        format!("{v:e} {unit} is outside the range bondlab accepts, [{lo:e}, {hi:e}] {unit}"),
    ))
}

fn per_material(field: &str, v: &PerMaterial<f64>, range: (f64, f64), unit: &str) -> R<()> {
    match v {
        PerMaterial::Both(x) => in_range(field, *x, range, unit),
        PerMaterial::Each(xs) => {
            for (k, x) in xs.iter().enumerate() {
                in_range(&format!("{field}[{k}]"), *x, range, unit)?;
            }
            Ok(())
        }
    }
}

/// Ranges of radii, densities and moduli; coincident or deeply overlapping
/// listed particles.
pub(super) fn scene(s: &Scene) -> R<()> {
    for (i, m) in s.material.iter().enumerate() {
        in_range(&format!("material[{i}].density"), m.density, DENSITY, "kg/m^3")?;
    }
    for (i, p) in s.particle.iter().enumerate() {
        in_range(&format!("particle[{i}].radius"), p.radius, RADIUS, "m")?;
    }
    for (i, l) in s.lattice.iter().enumerate() {
        in_range(&format!("lattice[{i}].radius"), l.radius, RADIUS, "m")?;
        in_range(
            &format!("lattice[{i}].radius"),
            l.radius * (1.0 - l.radius_spread.clamp(0.0, 1.0)),
            RADIUS,
            "m (the smallest radius of the spread)",
        )?;
        let spacing = l.spacing.unwrap_or(2.0 * l.radius);
        let extent = 2.0 * spacing * l.count.iter().copied().max().unwrap_or(0) as f64;
        if spacing.is_finite() && spacing > 0.0 && (extent > LATTICE_EXTENT || extent.is_infinite()) {
            return Err(SceneError::new(
                format!("lattice[{i}].spacing"),
                format!(
                    "the lattice would span {extent:.3e} m, more than {LATTICE_EXTENT:e} m: its sites would not be \
                     finite numbers; lower the spacing or the count"
                ),
            ));
        }
        if let Some(k) = (0..3).find(|&k| l.origin[k].is_finite() && l.origin[k].abs() > LATTICE_EXTENT) {
            return Err(SceneError::new(
                format!("lattice[{i}].origin[{k}]"),
                format!("{:e} m is beyond +-{LATTICE_EXTENT:e} m", l.origin[k]),
            ));
        }
    }
    for (i, c) in s.contact_law.iter().enumerate() {
        let f = |k: &str| format!("contact_law[{i}].{k}");
        match c {
            ContactLawSpec::Linear { modulus, .. } => in_range(&f("modulus"), *modulus, MODULUS, "Pa")?,
            ContactLawSpec::LiggghtsHooke { young, .. } | ContactLawSpec::LiggghtsHertz { young, .. } => {
                in_range(&f("young"), *young, MODULUS, "Pa")?
            }
            ContactLawSpec::YadeFrict { young, .. } | ContactLawSpec::YadeJcfpm { young, .. } => {
                per_material(&f("young"), young, MODULUS, "Pa")?
            }
            ContactLawSpec::LammpsGranular {
                normal_stiffness,
                young,
                tangential_stiffness,
                ..
            } => {
                if let Some(y) = young {
                    in_range(&f("young"), *y, MODULUS, "Pa")?;
                }
                for (k, v) in [
                    ("normal_stiffness", normal_stiffness),
                    ("tangential_stiffness", tangential_stiffness),
                ] {
                    if let Some(v) = v {
                        in_range(&f(k), *v, STIFFNESS, "(N/m or N/m^2)")?;
                    }
                }
            }
            ContactLawSpec::LammpsGranHooke(c)
            | ContactLawSpec::LammpsGranHookeHistory(c)
            | ContactLawSpec::LammpsGranHertzHistory(c) => {
                for (k, v) in [("kn", Some(c.kn)), ("kt", c.kt)] {
                    if let Some(v) = v {
                        in_range(&f(k), v, STIFFNESS, "(N/m or N/m^2)")?;
                    }
                }
            }
            ContactLawSpec::None { .. } => {}
        }
    }
    for (i, b) in s.bond_law.iter().enumerate() {
        let f = |k: &str| format!("bond_law[{i}].{k}");
        match b {
            BondLawSpec::ParallelBond { modulus, .. } | BondLawSpec::DingZhang { modulus, .. } => {
                in_range(&f("modulus"), *modulus, MODULUS, "Pa")?
            }
            BondLawSpec::YadeCohfrict { young, .. } | BondLawSpec::YadeJcfpm { young, .. } => {
                per_material(&f("young"), young, MODULUS, "Pa")?
            }
            BondLawSpec::LammpsBpmRotational { kr, ks, kt, kb, .. } => {
                for (k, v, unit) in [
                    ("kr", kr, "N/m"),
                    ("ks", ks, "N/m"),
                    ("kt", kt, "N m/rad"),
                    ("kb", kb, "N m/rad"),
                ] {
                    in_range(&f(k), *v, STIFFNESS, unit)?;
                }
            }
        }
    }
    listed_overlaps(&s.particle)
}

/// Listed particles overlapping by more than [`DEEP_OVERLAP`] of the
/// smaller radius (coincident ones included), found by a sweep along x.
fn listed_overlaps(particles: &[ParticleSpec]) -> R<()> {
    let ok = |p: &ParticleSpec| p.radius.is_finite() && p.radius > 0.0 && p.position.iter().all(|x| x.is_finite());
    let mut order: Vec<usize> = (0..particles.len()).filter(|&i| ok(&particles[i])).collect();
    if order.len() < 2 {
        return Ok(());
    }
    let r_max = order.iter().map(|&i| particles[i].radius).fold(0.0, f64::max);
    order.sort_by(|&a, &b| particles[a].position[0].total_cmp(&particles[b].position[0]));
    for (k, &a) in order.iter().enumerate() {
        let pa = &particles[a];
        for &b in &order[k + 1..] {
            let pb = &particles[b];
            if pb.position[0] - pa.position[0] > pa.radius + r_max {
                break;
            }
            let d2: f64 = (0..3).map(|j| (pb.position[j] - pa.position[j]).powi(2)).sum();
            let overlap = pa.radius + pb.radius - d2.sqrt();
            let limit = DEEP_OVERLAP * pa.radius.min(pb.radius);
            if overlap > limit {
                let (lo, hi) = (a.min(b), a.max(b));
                return Err(SceneError::new(
                    format!("particle[{hi}].position"),
                    format!(
                        "particles {lo} and {hi} {} by {overlap:.3e} m, more than {DEEP_OVERLAP} of the smaller \
                         radius ({limit:.3e} m): they would fly apart at the first step; move them apart",
                        if d2 == 0.0 { "coincide, overlapping" } else { "overlap" }
                    ),
                ));
            }
        }
    }
    Ok(())
}
