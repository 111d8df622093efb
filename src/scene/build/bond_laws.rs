//! The `[[bond_law]]` tables: each law checked and built, with the
//! strengths its bonds draw, and entered in the law table for its pair of
//! materials.

use super::checks::{R, any_number, finite, friction_angle, non_negative, positive, unit_interval};
use super::laws::Strengths;
use super::materials::Materials;
use super::yade_values::{both_ways, yade_elastic, yade_values};
use crate::engine::MaterialPairs;
use crate::error::SceneError;
use crate::laws::parallel_bond::BondElastic;
use crate::laws::{
    BondModel, DingZhang, NormalStressForShear, NormalUpdate, ParallelBond, YadeCohFrict, YadeJcfpm, YadeJcfpmBond,
    yade_cohfrict, yade_jcfpm,
};
use crate::scene::spec::*;

/// Builds the bond laws and enters them in `table`; returns the laws and,
/// per law, the tensile and shear strengths its bonds draw. `yade_law`
/// gets the field of the first YADE law, unless a contact law was first.
pub(super) fn bond_laws(
    specs: &[BondLawSpec],
    mats: &Materials,
    table: &mut MaterialPairs,
    yade_law: &mut Option<String>,
) -> R<(Vec<BondModel>, Vec<Strengths>)> {
    let n_mat = table.count;
    let mut bond_laws = Vec::new();
    let mut bond_strengths = Vec::new();
    for (i, bl) in specs.iter().enumerate() {
        let f = format!("bond_law[{i}]");
        let elastic = |modulus: f64, ratio: f64, lambda: f64, update: NormalUpdateSpec| -> R<BondElastic> {
            Ok(BondElastic {
                modulus: positive(&format!("{f}.modulus"), modulus)?,
                stiffness_ratio: positive(&format!("{f}.stiffness_ratio"), ratio)?,
                radius_multiplier: positive(&format!("{f}.radius_multiplier"), lambda)?,
                normal_update: match update {
                    NormalUpdateSpec::Incremental => NormalUpdate::Incremental,
                    NormalUpdateSpec::Absolute => NormalUpdate::Absolute,
                },
            })
        };
        let mut swapped = None;
        let (pair, model, strengths) = match bl {
            BondLawSpec::ParallelBond {
                materials: m,
                modulus,
                stiffness_ratio,
                radius_multiplier,
                normal_update,
                tensile_strength,
                shear_strength,
            } => (
                m,
                BondModel::ParallelBond(ParallelBond {
                    elastic: elastic(*modulus, *stiffness_ratio, *radius_multiplier, *normal_update)?,
                }),
                (
                    strength(&format!("{f}.tensile_strength"), tensile_strength)?,
                    strength(&format!("{f}.shear_strength"), shear_strength)?,
                ),
            ),
            BondLawSpec::DingZhang {
                materials: m,
                modulus,
                stiffness_ratio,
                radius_multiplier,
                normal_update,
                tensile_strength,
                cohesion,
                friction_angle_deg,
                beta_n,
                beta_s,
                mohr_coulomb_stress,
                tension_cap,
            } => {
                let phi = non_negative(&format!("{f}.friction_angle_deg"), *friction_angle_deg)?;
                if phi >= 90.0 {
                    return Err(SceneError::new(
                        format!("{f}.friction_angle_deg"),
                        format!("must be below 90 degrees, got {phi}"),
                    ));
                }
                (
                    m,
                    BondModel::DingZhang(DingZhang {
                        elastic: elastic(*modulus, *stiffness_ratio, *radius_multiplier, *normal_update)?,
                        beta_n: unit_interval(&format!("{f}.beta_n"), *beta_n)?,
                        beta_s: unit_interval(&format!("{f}.beta_s"), *beta_s)?,
                        tan_friction: phi.to_radians().tan(),
                        normal_stress: match mohr_coulomb_stress {
                            MohrCoulombStressSpec::Mean => NormalStressForShear::Mean,
                            MohrCoulombStressSpec::Peripheral => NormalStressForShear::Peripheral,
                        },
                        tension_cap: *tension_cap,
                    }),
                    (
                        strength(&format!("{f}.tensile_strength"), tensile_strength)?,
                        strength(&format!("{f}.cohesion"), cohesion)?,
                    ),
                )
            }
            BondLawSpec::YadeCohfrict {
                materials: m,
                young,
                poisson,
                friction_angle: phi,
                normal_cohesion,
                shear_cohesion,
                alpha_kr,
                alpha_ktw,
                eta_roll,
                eta_twist,
                fragile,
                moment_rotation_law,
                incremental_form,
                unp_max,
            } => {
                let (e, nu, phi) = yade_elastic(&f, young, poisson, phi, false)?;
                let nc = yade_values(&f, "normal_cohesion", normal_cohesion, non_negative)?;
                let sc = yade_values(&f, "shear_cohesion", shear_cohesion, non_negative)?;
                let akr = yade_values(&f, "alpha_kr", alpha_kr, non_negative)?;
                let aktw = yade_values(&f, "alpha_ktw", alpha_ktw, non_negative)?;
                let er = yade_values(&f, "eta_roll", eta_roll, any_number)?;
                let et = yade_values(&f, "eta_twist", eta_twist, any_number)?;
                let fr = fragile.pair();
                let mrl = moment_rotation_law.pair();
                let unp_max = finite(&format!("{f}.unp_max"), *unp_max)?;
                let side = |k: usize| yade_cohfrict::CohFrictMat {
                    young: e[k],
                    poisson: nu[k],
                    friction_angle: phi[k],
                    normal_cohesion: nc[k],
                    shear_cohesion: sc[k],
                    alpha_kr: akr[k],
                    alpha_ktw: aktw[k],
                    eta_roll: er[k],
                    eta_twist: et[k],
                    fragile: fr[k],
                    moment_rotation_law: mrl[k],
                };
                let (ab, ba) = both_ways(|i, j| {
                    BondModel::YadeCohFrict(YadeCohFrict {
                        sides: [side(i), side(j)],
                        incremental_form: *incremental_form,
                        unp_max,
                    })
                });
                swapped = Some(ba);
                yade_law.get_or_insert(f.clone());
                (
                    m,
                    ab,
                    (
                        StrengthSpec::Value(nc[0].min(nc[1])),
                        StrengthSpec::Value(sc[0].min(sc[1])),
                    ),
                )
            }
            BondLawSpec::YadeJcfpm {
                materials: m,
                young,
                poisson,
                friction_angle: phi,
                residual_friction_angle,
                tensile_strength,
                cohesion,
                material_type,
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
                let st = yade_values(&f, "tensile_strength", tensile_strength, non_negative)?;
                let c = yade_values(&f, "cohesion", cohesion, non_negative)?;
                let types = material_type.pair();
                if types[0] != types[1] {
                    return Err(SceneError::new(
                        format!("{f}.type"),
                        format!(
                            "differs between the materials ({} and {}): YADE never makes such an interaction                                  cohesive, so it is no bond (use a yade_jcfpm contact law for the pair)",
                            types[0], types[1]
                        ),
                    ));
                }
                if !(st[0].min(st[1]) > 0.0 || c[0].min(c[1]) > 0.0) {
                    return Err(SceneError::new(
                        format!("{f}.tensile_strength"),
                        "and cohesion are both 0 (for one material at least): YADE never makes such an                              interaction cohesive, so it is no bond",
                    ));
                }
                let side = |k: usize| yade_jcfpm::JcfpmMat {
                    young: e[k],
                    poisson: nu[k],
                    friction_angle: phi[k],
                    residual_friction_angle: res[k],
                    tensile_strength: st[k],
                    cohesion: c[k],
                };
                let (ab, ba) = both_ways(|i, j| {
                    BondModel::YadeJcfpm(YadeJcfpmBond(
                        YadeJcfpm::new(side(i), side(j)).with_never_erase(*never_erase),
                    ))
                });
                swapped = Some(ba);
                yade_law.get_or_insert(f.clone());
                (
                    m,
                    ab,
                    (
                        StrengthSpec::Value(st[0].min(st[1])),
                        StrengthSpec::Value(c[0].min(c[1])),
                    ),
                )
            }
            BondLawSpec::LammpsBpmRotational {
                materials: m,
                kr,
                ks,
                kt,
                kb,
                fcr,
                fcs,
                tct,
                tcb,
                gamma_n,
                gamma_s,
                gamma_r,
                gamma_t,
                smooth,
                normalize,
                breaks,
                overlay_pair,
            } => {
                if *smooth && !*breaks {
                    return Err(SceneError::new(
                        format!("{f}.smooth"),
                        "smooth = true needs break = true (LAMMPS refuses `smooth yes` with `break no`)",
                    ));
                }
                let nn = |k: &str, v: f64| non_negative(&format!("{f}.{k}"), v);
                let pp = |k: &str, v: f64| positive(&format!("{f}.{k}"), v);
                (
                    m,
                    BondModel::LammpsBpmRotational(crate::laws::LammpsBpmRotational {
                        kr: nn("kr", *kr)?,
                        ks: nn("ks", *ks)?,
                        kt: nn("kt", *kt)?,
                        kb: nn("kb", *kb)?,
                        fcr: pp("fcr", *fcr)?,
                        fcs: pp("fcs", *fcs)?,
                        tct: pp("tct", *tct)?,
                        tcb: pp("tcb", *tcb)?,
                        damping: [
                            nn("gamma_n", *gamma_n)?,
                            nn("gamma_s", *gamma_s)?,
                            nn("gamma_r", *gamma_r)?,
                            nn("gamma_t", *gamma_t)?,
                        ],
                        smooth: *smooth,
                        normalize: *normalize,
                        breaks: *breaks,
                        overlay_pair: *overlay_pair,
                    }),
                    // The criterion is the law's own (B >= 1): no per-bond strengths.
                    (StrengthSpec::Value(0.0), StrengthSpec::Value(0.0)),
                )
            }
        };
        let a = mats.get(&format!("{f}.materials[0]"), &pair[0])? as usize;
        let b = mats.get(&format!("{f}.materials[1]"), &pair[1])? as usize;
        if table.bond[a * n_mat + b].is_some() {
            return Err(SceneError::new(
                format!("{f}.materials"),
                format!(
                    "a bond law between \"{}\" and \"{}\" is already given",
                    pair[0], pair[1]
                ),
            ));
        }
        let id = bond_laws.len() as u16;
        bond_laws.push(model);
        bond_strengths.push(strengths.clone());
        table.bond[a * n_mat + b] = Some(id);
        table.bond[b * n_mat + a] = Some(id);
        if let Some(ba) = swapped.filter(|_| a != b) {
            table.bond[b * n_mat + a] = Some(bond_laws.len() as u16);
            bond_laws.push(ba);
            bond_strengths.push(strengths);
        }
    }
    Ok((bond_laws, bond_strengths))
}

/// Refuses a YADE law unless the increments are measured as YADE's ScGeom
/// measures them.
pub(super) fn yade_laws_have_yade_geometry(yade_law: &Option<String>, geometry: IncrementGeometrySpec) -> R<()> {
    if let Some(f) = yade_law
        && !matches!(
            geometry,
            IncrementGeometrySpec::YadeScgeom | IncrementGeometrySpec::YadeScgeomContactPoint
        )
    {
        return Err(SceneError::new(
            "simulation.increment_geometry",
            format!(
                "must be \"yade_scgeom\" or \"yade_scgeom_contact_point\" with the YADE law of {f}                      (it reads ScGeom's shear increment and rotations)"
            ),
        ));
    }
    Ok(())
}

/// A strength, checked (a positive value, or a positive mean and a
/// standard deviation zero or above).
fn strength(field: &str, s: &StrengthSpec) -> R<StrengthSpec> {
    match s {
        StrengthSpec::Value(v) => {
            positive(field, *v)?;
        }
        StrengthSpec::Normal(n) => {
            positive(&format!("{field}.mean"), n.mean)?;
            non_negative(&format!("{field}.std"), n.std)?;
        }
    }
    Ok(s.clone())
}
