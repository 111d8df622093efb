//! `law = "lammps_granular"`: LAMMPS's granular sub-models, each key
//! required or refused by the sub-models chosen.

use super::checks::{R, finite, non_negative, positive};
use crate::error::SceneError;
use crate::scene::spec::ContactLawSpec;

/// A required key of a sub-model, named in the error.
fn needed(f: &str, key: &str, v: Option<f64>, why: &str) -> R<f64> {
    v.ok_or_else(|| SceneError::new(format!("{f}.{key}"), format!("is required {why}")))
}

/// A key that must be absent for the sub-models chosen.
fn unused(f: &str, key: &str, v: Option<f64>, why: &str) -> R<()> {
    match v {
        None => Ok(()),
        Some(_) => Err(SceneError::new(
            format!("{f}.{key}"),
            format!("is not used {why}: remove it"),
        )),
    }
}

/// `law = "lammps_granular"`: the sub-models and their coefficients.
pub(super) fn lammps_granular(f: &str, c: &ContactLawSpec) -> R<crate::laws::LammpsGranular> {
    use crate::laws::lammps_granular::{Damping, Normal, Sds, Tangential, Twisting};
    let ContactLawSpec::LammpsGranular {
        normal,
        normal_stiffness,
        young,
        poisson,
        damping,
        normal_damping,
        tangential,
        tangential_stiffness,
        tangential_damping,
        friction,
        rolling,
        rolling_stiffness,
        rolling_damping,
        rolling_friction,
        twisting,
        twisting_stiffness,
        twisting_damping,
        twisting_friction,
        limit_damping,
        ..
    } = c
    else {
        unreachable!("called for lammps_granular only")
    };
    let normal = match normal.as_str() {
        "hooke" | "hertz" => {
            let why = format!("with normal = \"{normal}\"");
            unused(f, "young", *young, &why)?;
            unused(f, "poisson", *poisson, &why)?;
            let k = positive(
                &format!("{f}.normal_stiffness"),
                needed(f, "normal_stiffness", *normal_stiffness, &why)?,
            )?;
            if normal == "hooke" {
                Normal::Hooke { stiffness: k }
            } else {
                Normal::Hertz { stiffness: k }
            }
        }
        "hertz/material" => {
            let why = "with normal = \"hertz/material\"";
            unused(f, "normal_stiffness", *normal_stiffness, why)?;
            let young = positive(&format!("{f}.young"), needed(f, "young", *young, why)?)?;
            let poisson = finite(&format!("{f}.poisson"), needed(f, "poisson", *poisson, why)?)?;
            if !(-1.0..0.5).contains(&poisson) {
                return Err(SceneError::new(
                    format!("{f}.poisson"),
                    format!("must lie in (-1, 0.5), got {poisson}"),
                ));
            }
            Normal::HertzMaterial { young, poisson }
        }
        other => {
            return Err(SceneError::new(
                format!("{f}.normal"),
                format!("must be \"hooke\", \"hertz\" or \"hertz/material\", got \"{other}\""),
            ));
        }
    };
    let damping = match damping.as_str() {
        "velocity" => Damping::Velocity,
        "mass_velocity" => Damping::MassVelocity,
        "viscoelastic" => Damping::Viscoelastic,
        "tsuji" => Damping::Tsuji,
        "coeff_restitution" => Damping::CoeffRestitution,
        other => {
            return Err(SceneError::new(
                format!("{f}.damping"),
                format!(
                    "must be \"velocity\", \"mass_velocity\", \"viscoelastic\", \"tsuji\" or \
                     \"coeff_restitution\", got \"{other}\" (LAMMPS has no \"none\": use \"velocity\" with \
                     normal_damping = 0)"
                ),
            ));
        }
    };
    let given = non_negative(&format!("{f}.normal_damping"), *normal_damping)?;
    if matches!(damping, Damping::Tsuji | Damping::CoeffRestitution) && !(given > 0.0 && given <= 1.0) {
        return Err(SceneError::new(
            format!("{f}.normal_damping"),
            format!(
                "is the coefficient of restitution with damping = \"{}\": it must lie in (0, 1], got {given}",
                damping_name(damping)
            ),
        ));
    }
    let damping_coefficient = damping.coefficient(given, &normal);
    let why_t = format!("with tangential = \"{tangential}\"");
    let (tangential, tangential_stiffness) = match tangential.as_str() {
        "linear_nohistory" => {
            unused(f, "tangential_stiffness", *tangential_stiffness, &why_t)?;
            (Tangential::LinearNohistory, 0.0)
        }
        "linear_history" => (
            Tangential::LinearHistory,
            positive(
                &format!("{f}.tangential_stiffness"),
                needed(f, "tangential_stiffness", *tangential_stiffness, &why_t)?,
            )?,
        ),
        "mindlin" => {
            let k = match (tangential_stiffness, normal) {
                (Some(k), _) => positive(&format!("{f}.tangential_stiffness"), *k)?,
                (None, Normal::HertzMaterial { young, poisson }) => {
                    8.0 * crate::laws::lammps_granular::mix_stiffness_g(young, poisson)
                }
                (None, _) => {
                    return Err(SceneError::new(
                        format!("{f}.tangential_stiffness"),
                        "is required with tangential = \"mindlin\" unless normal = \"hertz/material\" \
                         (LAMMPS's NULL: k_t = 8 G*)",
                    ));
                }
            };
            (Tangential::Mindlin, k)
        }
        other => {
            return Err(SceneError::new(
                format!("{f}.tangential"),
                format!("must be \"linear_nohistory\", \"linear_history\" or \"mindlin\", got \"{other}\""),
            ));
        }
    };
    let tangential_damping = non_negative(&format!("{f}.tangential_damping"), *tangential_damping)?;
    let friction = non_negative(&format!("{f}.friction"), *friction)?;
    let sds = |what: &str, k: Option<f64>, g: Option<f64>, mu: Option<f64>| -> R<Sds> {
        let why = format!("with {what} = \"sds\"");
        Ok(Sds {
            stiffness: positive(
                &format!("{f}.{what}_stiffness"),
                needed(f, &format!("{what}_stiffness"), k, &why)?,
            )?,
            damping: non_negative(
                &format!("{f}.{what}_damping"),
                needed(f, &format!("{what}_damping"), g, &why)?,
            )?,
            friction: non_negative(
                &format!("{f}.{what}_friction"),
                needed(f, &format!("{what}_friction"), mu, &why)?,
            )?,
        })
    };
    let no_sds = |what: &str, model: &str, k: Option<f64>, g: Option<f64>, mu: Option<f64>| -> R<()> {
        let why = format!("with {what} = \"{model}\"");
        unused(f, &format!("{what}_stiffness"), k, &why)?;
        unused(f, &format!("{what}_damping"), g, &why)?;
        unused(f, &format!("{what}_friction"), mu, &why)
    };
    let rolling = match rolling.as_str() {
        "none" => {
            no_sds(
                "rolling",
                "none",
                *rolling_stiffness,
                *rolling_damping,
                *rolling_friction,
            )?;
            None
        }
        "sds" => Some(sds("rolling", *rolling_stiffness, *rolling_damping, *rolling_friction)?),
        other => {
            return Err(SceneError::new(
                format!("{f}.rolling"),
                format!("must be \"none\" or \"sds\", got \"{other}\""),
            ));
        }
    };
    let twisting = match twisting.as_str() {
        "none" | "marshall" => {
            no_sds(
                "twisting",
                twisting,
                *twisting_stiffness,
                *twisting_damping,
                *twisting_friction,
            )?;
            if twisting == "none" {
                Twisting::None
            } else {
                if tangential == Tangential::LinearNohistory {
                    return Err(SceneError::new(
                        format!("{f}.twisting"),
                        "\"marshall\" takes its stiffness from the tangential model: it needs \
                         tangential = \"linear_history\" or \"mindlin\"",
                    ));
                }
                Twisting::Marshall
            }
        }
        "sds" => Twisting::Sds(sds(
            "twisting",
            *twisting_stiffness,
            *twisting_damping,
            *twisting_friction,
        )?),
        other => {
            return Err(SceneError::new(
                format!("{f}.twisting"),
                format!("must be \"none\", \"marshall\" or \"sds\", got \"{other}\""),
            ));
        }
    };
    Ok(crate::laws::LammpsGranular {
        normal,
        damping,
        damping_coefficient,
        tangential,
        tangential_stiffness,
        tangential_damping,
        friction,
        rolling,
        twisting,
        limit_damping: *limit_damping,
    })
}

/// The scene name of a damping model.
fn damping_name(d: crate::laws::lammps_granular::Damping) -> &'static str {
    use crate::laws::lammps_granular::Damping;
    match d {
        Damping::Velocity => "velocity",
        Damping::MassVelocity => "mass_velocity",
        Damping::Viscoelastic => "viscoelastic",
        Damping::Tsuji => "tsuji",
        Damping::CoeffRestitution => "coeff_restitution",
    }
}
