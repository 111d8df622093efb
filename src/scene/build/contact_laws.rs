//! The `[[contact_law]]` tables: each law checked and built (LAMMPS's
//! granular law in `lammps_granular.rs`), entered in the law table for its
//! pair of materials, and the checks on where contact laws must be.

use super::checks::{R, any_number, finite, friction_angle, non_negative, positive};
use super::lammps_classic::classic;
use super::lammps_granular::lammps_granular;
use super::materials::Materials;
use super::yade_values::{both_ways, yade_elastic, yade_values};
use crate::engine::MaterialPairs;
use crate::error::SceneError;
use crate::laws::liggghts_gran::Switches;
use crate::laws::{
    ContactModel, LammpsGranHertzHistory, LammpsGranHooke, LammpsGranHookeHistory, LiggghtsHertz, LiggghtsHooke,
    Linear, YadeFrict, YadeJcfpm, yade_frict, yade_jcfpm,
};
use crate::model::{Material, Particles, Wall};
use crate::scene::spec::*;

/// Builds the contact laws and enters them in `table`; returns the laws
/// and, per pair of materials, whether a contact law (perhaps `none`) is
/// given. `yade_law` gets the field of the first YADE law.
pub(super) fn contact_laws(
    specs: &[ContactLawSpec],
    mats: &Materials,
    table: &mut MaterialPairs,
    yade_law: &mut Option<String>,
) -> R<(Vec<ContactModel>, Vec<bool>)> {
    let n_mat = table.count;
    let mut contact_given = vec![false; n_mat * n_mat];
    let mut contact_laws = Vec::new();
    for (i, c) in specs.iter().enumerate() {
        let f = format!("contact_law[{i}]");
        let mut swapped = None;
        let (pair, model) = match c {
            ContactLawSpec::Linear {
                materials: m,
                modulus,
                stiffness_ratio,
                friction,
            } => (
                m,
                Some(ContactModel::Linear(Linear {
                    modulus: positive(&format!("{f}.modulus"), *modulus)?,
                    stiffness_ratio: positive(&format!("{f}.stiffness_ratio"), *stiffness_ratio)?,
                    friction: non_negative(&format!("{f}.friction"), *friction)?,
                })),
            ),
            ContactLawSpec::LiggghtsHooke {
                materials: m,
                young,
                poisson,
                restitution,
                friction,
                characteristic_velocity,
                cohesion_energy_density,
                rolling,
                rolling_friction,
                limit_force,
                tangential_damping,
                kt_to_kn,
            } => {
                let g = liggghts_granular(&f, *young, *poisson, *restitution, *friction, *cohesion_energy_density)?;
                (
                    m,
                    Some(ContactModel::LiggghtsHooke(LiggghtsHooke {
                        models: liggghts_models(
                            &f,
                            &g,
                            *rolling,
                            *rolling_friction,
                            *limit_force,
                            *tangential_damping,
                        )?,
                        kt_to_kn: *kt_to_kn,
                        effective_modulus: g.effective_modulus,
                        ln_restitution: g.ln_restitution,
                        characteristic_velocity: positive(
                            &format!("{f}.characteristic_velocity"),
                            *characteristic_velocity,
                        )?,
                    })),
                )
            }
            ContactLawSpec::LiggghtsHertz {
                materials: m,
                young,
                poisson,
                restitution,
                friction,
                cohesion_energy_density,
                rolling,
                rolling_friction,
                limit_force,
                tangential_damping,
            } => {
                let g = liggghts_granular(&f, *young, *poisson, *restitution, *friction, *cohesion_energy_density)?;
                (
                    m,
                    Some(ContactModel::LiggghtsHertz(LiggghtsHertz {
                        models: liggghts_models(
                            &f,
                            &g,
                            *rolling,
                            *rolling_friction,
                            *limit_force,
                            *tangential_damping,
                        )?,
                        effective_modulus: g.effective_modulus,
                        effective_shear_modulus: g.effective_shear_modulus,
                        ln_restitution: g.ln_restitution,
                    })),
                )
            }
            ContactLawSpec::YadeFrict {
                materials: m,
                young,
                poisson,
                friction_angle: phi,
            } => {
                let (e, nu, phi) = yade_elastic(&f, young, poisson, phi, true)?;
                let side = |k: usize| yade_frict::FrictMat {
                    young: e[k],
                    poisson: nu[k],
                    friction_angle: phi[k],
                };
                let (ab, ba) = both_ways(|i, j| ContactModel::YadeFrict(YadeFrict::new(side(i), side(j))));
                swapped = Some(ba);
                yade_law.get_or_insert(f.clone());
                (m, Some(ab))
            }
            ContactLawSpec::YadeJcfpm {
                materials: m,
                young,
                poisson,
                friction_angle: phi,
                residual_friction_angle,
                never_erase,
            } => {
                let (e, nu, phi) = yade_elastic(&f, young, poisson, phi, false)?;
                let res = yade_values(&f, "residual_friction_angle", residual_friction_angle, |field, v| {
                    if v < 0.0 {
                        any_number(field, v)
                    } else {
                        friction_angle(field, v)
                    }
                })?;
                let side = |k: usize| yade_jcfpm::JcfpmMat {
                    young: e[k],
                    poisson: nu[k],
                    friction_angle: phi[k],
                    residual_friction_angle: res[k],
                    tensile_strength: 0.0,
                    cohesion: 0.0,
                };
                let (ab, ba) = both_ways(|i, j| {
                    ContactModel::YadeJcfpm(YadeJcfpm::new(side(i), side(j)).with_never_erase(*never_erase))
                });
                swapped = Some(ba);
                yade_law.get_or_insert(f.clone());
                (m, Some(ab))
            }
            ContactLawSpec::LammpsGranular { materials: m, .. } => {
                (m, Some(ContactModel::LammpsGranular(lammps_granular(&f, c)?)))
            }
            ContactLawSpec::LammpsGranHooke(c) => (
                &c.materials,
                Some(ContactModel::LammpsGranHooke(LammpsGranHooke {
                    args: classic(&f, c, false)?,
                })),
            ),
            ContactLawSpec::LammpsGranHookeHistory(c) => (
                &c.materials,
                Some(ContactModel::LammpsGranHookeHistory(LammpsGranHookeHistory {
                    args: classic(&f, c, true)?,
                })),
            ),
            ContactLawSpec::LammpsGranHertzHistory(c) => (
                &c.materials,
                Some(ContactModel::LammpsGranHertzHistory(LammpsGranHertzHistory {
                    args: classic(&f, c, true)?,
                })),
            ),
            ContactLawSpec::None { materials: m } => (m, None),
        };
        let a = mats.get(&format!("{f}.materials[0]"), &pair[0])? as usize;
        let b = mats.get(&format!("{f}.materials[1]"), &pair[1])? as usize;
        if contact_given[a * n_mat + b] {
            return Err(SceneError::new(
                format!("{f}.materials"),
                format!(
                    "a contact law between \"{}\" and \"{}\" is already given",
                    pair[0], pair[1]
                ),
            ));
        }
        contact_given[a * n_mat + b] = true;
        contact_given[b * n_mat + a] = true;
        if let Some(model) = model {
            let id = contact_laws.len() as u16;
            contact_laws.push(model);
            table.contact[a * n_mat + b] = Some(id);
            table.contact[b * n_mat + a] = Some(id);
            if let Some(ba) = swapped.filter(|_| a != b) {
                table.contact[b * n_mat + a] = Some(contact_laws.len() as u16);
                contact_laws.push(ba);
            }
        }
    }
    Ok((contact_laws, contact_given))
}

/// Refuses the LAMMPS pair styles (`lammps_granular`, the classic
/// `lammps_gran_*`) between a wall's material and any other.
pub(super) fn lammps_granular_between_particles_only(
    contact_laws: &[ContactModel],
    table: &MaterialPairs,
    materials: &[Material],
    walls: &[Wall],
) -> R<()> {
    let n_mat = table.count;
    // LAMMPS's granular law is mirrored between particles only.
    for (i, w) in walls.iter().enumerate() {
        for m in 0..n_mat {
            if let Some(l) = table.contact[w.material as usize * n_mat + m]
                && matches!(
                    contact_laws[l as usize],
                    ContactModel::LammpsGranular(_)
                        | ContactModel::LammpsGranHooke(_)
                        | ContactModel::LammpsGranHookeHistory(_)
                        | ContactModel::LammpsGranHertzHistory(_)
                )
            {
                return Err(SceneError::new(
                    format!("wall[{i}].material"),
                    format!(
                        "the contact law between \"{}\" and \"{}\" is {}, which acts between particles only \
                         (LAMMPS's walls are fix wall/gran): give the wall's material another law",
                        materials[w.material as usize].name,
                        materials[m].name,
                        contact_laws[l as usize].name()
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Refuses a scene where two materials that can meet (spheres of both, or
/// a wall of one and a sphere of the other) have no contact law.
pub(super) fn every_meeting_has_a_contact_law(
    contact_given: &[bool],
    materials: &[Material],
    particles: &Particles,
    walls: &[Wall],
) -> R<()> {
    let n_mat = materials.len();
    // Every pair of materials that can meet must say how it interacts.
    let mut count = vec![0usize; n_mat];
    for &m in &particles.material {
        count[m as usize] += 1;
    }
    for a in 0..n_mat {
        for b in a..n_mat {
            let wall_meets = walls.iter().any(|w| w.material as usize == a) && count[b] > 0
                || walls.iter().any(|w| w.material as usize == b) && count[a] > 0;
            // A lone sphere of a material cannot meet another of its kind.
            let spheres_meet = if a == b {
                count[a] > 1
            } else {
                count[a] > 0 && count[b] > 0
            };
            if (spheres_meet || wall_meets) && !contact_given[a * n_mat + b] {
                return Err(SceneError::new(
                    "contact_law",
                    format!(
                        "no contact law between materials \"{}\" and \"{}\", which can meet; add one (law = \"none\" to let them pass through each other)",
                        materials[a].name, materials[b].name
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The validated material values a LIGGGHTS granular law shares.
struct LiggghtsMaterial {
    effective_modulus: f64,
    effective_shear_modulus: f64,
    ln_restitution: f64,
    friction: f64,
    cohesion_energy_density: f64,
}

fn liggghts_granular(
    f: &str,
    young: f64,
    poisson: f64,
    restitution: f64,
    friction: f64,
    cohesion_energy_density: f64,
) -> R<LiggghtsMaterial> {
    let young = positive(&format!("{f}.young"), young)?;
    let poisson = finite(&format!("{f}.poisson"), poisson)?;
    if !(0.0..0.5).contains(&poisson) {
        return Err(SceneError::new(
            format!("{f}.poisson"),
            format!("must lie in [0, 0.5), got {poisson}"),
        ));
    }
    let e = positive(&format!("{f}.restitution"), restitution)?;
    if e > 1.0 {
        return Err(SceneError::new(
            format!("{f}.restitution"),
            format!("must lie in (0, 1], got {e}"),
        ));
    }
    Ok(LiggghtsMaterial {
        effective_modulus: crate::laws::liggghts_gran::effective_modulus(young, poisson),
        effective_shear_modulus: crate::laws::liggghts_gran::effective_shear_modulus(young, poisson),
        ln_restitution: e.ln(),
        friction: non_negative(&format!("{f}.friction"), friction)?,
        cohesion_energy_density: non_negative(&format!("{f}.cohesion_energy_density"), cohesion_energy_density)?,
    })
}

/// Friction, cohesion, rolling and switches of a LIGGGHTS law.
fn liggghts_models(
    f: &str,
    g: &LiggghtsMaterial,
    rolling: RollingSpec,
    rolling_friction: f64,
    limit_force: bool,
    tangential_damping: bool,
) -> R<crate::laws::liggghts_gran::Models> {
    Ok(crate::laws::liggghts_gran::Models {
        friction: g.friction,
        cohesion_energy_density: g.cohesion_energy_density,
        rolling: liggghts_rolling(f, rolling, rolling_friction)?,
        switches: Switches {
            limit_force,
            tangential_damping,
        },
    })
}

fn liggghts_rolling(f: &str, model: RollingSpec, coefficient: f64) -> R<crate::laws::liggghts_gran::Rolling> {
    use crate::laws::liggghts_gran::Rolling;
    let coefficient = non_negative(&format!("{f}.rolling_friction"), coefficient)?;
    Ok(match model {
        RollingSpec::None => {
            if coefficient != 0.0 {
                return Err(SceneError::new(
                    format!("{f}.rolling_friction"),
                    "is given but rolling is \"none\": set rolling = \"epsd2\" or \"cdt\"",
                ));
            }
            Rolling::None
        }
        RollingSpec::Epsd2 => Rolling::Epsd2 { coefficient },
        RollingSpec::Cdt => Rolling::Cdt { coefficient },
    })
}
