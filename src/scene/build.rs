//! Validation of a parsed scene and assembly of the simulation. Every refusal
//! names the field and the reason.

use super::spec::*;
use crate::Vec3;
use crate::detect::{Bond, LawTable, NeighborList};
use crate::engine::{MaterialPairs, Settings, Simulation};
use crate::error::SceneError;
use crate::geometry::IncrementGeometry;
use crate::integrate::{Integrator, LocalDamping};
use crate::laws::liggghts_gran::Switches;
use crate::laws::parallel_bond::BondElastic;
use crate::laws::{
    BondModel, BondState, ContactHistory, ContactModel, DingZhang, LiggghtsHertz, LiggghtsHooke, Linear,
    NormalStressForShear, NormalUpdate, ParallelBond, YadeCohFrict, YadeFrict, YadeJcfpm, YadeJcfpmBond, yade_cohfrict,
    yade_frict, yade_jcfpm,
};
use crate::model::{DofMask, Material, MotionSegment, Particles, Placement, Schedule, Wall};
use rand::{RngExt, SeedableRng};
use rand_distr::Distribution;
use std::collections::HashMap;

type R<T> = Result<T, SceneError>;

/// Pairs recorded in `contacts.csv`.
#[derive(Clone, Debug, PartialEq)]
pub enum PairSelection {
    /// None.
    None,
    /// Every bond (intact or broken).
    Bonds,
    /// Every bond and every touching contact, at each recorded step.
    All,
    /// These pairs.
    List(Vec<(u32, u32)>),
}

/// Particles recorded in `particles.csv`.
#[derive(Clone, Debug, PartialEq)]
pub enum ParticleSelection {
    /// None.
    None,
    /// All.
    All,
    /// These ids.
    List(Vec<u32>),
}

/// What to record and how often.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputPlan {
    /// Record every this many steps.
    pub every: u64,
    /// Pairs.
    pub pairs: PairSelection,
    /// Particles.
    pub particles: ParticleSelection,
    /// Whether to write `energy.csv`.
    pub energy: bool,
}

/// A validated, assembled scene.
#[derive(Debug)]
pub struct Built {
    /// The simulation at step 0, forces computed.
    pub sim: Simulation,
    /// Steps to run.
    pub steps: u64,
    /// The critical time-step estimate, s.
    pub critical_dt: f64,
    /// What to record.
    pub output: OutputPlan,
}

fn finite(field: &str, v: f64) -> R<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(SceneError::new(field, format!("must be a finite number, got {v}")))
    }
}
fn positive(field: &str, v: f64) -> R<f64> {
    finite(field, v)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(SceneError::new(field, format!("must be positive, got {v}")))
    }
}
fn non_negative(field: &str, v: f64) -> R<f64> {
    finite(field, v)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(SceneError::new(field, format!("must not be negative, got {v}")))
    }
}
fn unit_interval(field: &str, v: f64) -> R<f64> {
    finite(field, v)?;
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(SceneError::new(field, format!("must lie in [0, 1], got {v}")))
    }
}
fn vec3(field: &str, v: [f64; 3]) -> R<Vec3> {
    for (k, c) in v.iter().enumerate() {
        finite(&format!("{field}[{k}]"), *c)?;
    }
    Ok(Vec3::from(v))
}

/// The two values of a YADE material key, each checked by `check` (the
/// error names `field.key` or `field.key[i]`).
fn yade_values<T: Copy>(field: &str, key: &str, v: &PerMaterial<T>, check: impl Fn(&str, T) -> R<T>) -> R<[T; 2]> {
    let pair = v.pair();
    let name = |i: usize| match v {
        PerMaterial::Both(_) => format!("{field}.{key}"),
        PerMaterial::Each(_) => format!("{field}.{key}[{i}]"),
    };
    Ok([check(&name(0), pair[0])?, check(&name(1), pair[1])?])
}

fn friction_angle(field: &str, v: f64) -> R<f64> {
    finite(field, v)?;
    if (0.0..std::f64::consts::FRAC_PI_2).contains(&v) {
        Ok(v)
    } else {
        Err(SceneError::new(field, format!("must lie in [0, pi/2) rad, got {v}")))
    }
}

fn any_number(field: &str, v: f64) -> R<f64> {
    finite(field, v)
}

/// YADE's young, poisson, friction angle of both materials (`poisson` is
/// YADE's k_s/k_n ratio: >= 0, or > 0 when `positive_ratio`).
fn yade_elastic(
    f: &str,
    young: &PerMaterial<f64>,
    poisson: &PerMaterial<f64>,
    phi: &PerMaterial<f64>,
    positive_ratio: bool,
) -> R<([f64; 2], [f64; 2], [f64; 2])> {
    let ratio = |field: &str, v: f64| {
        if positive_ratio {
            positive(field, v).map_err(|e| {
                SceneError::new(
                    field,
                    format!("{e}: YADE's k_s/k_n ratio must be > 0 here (k_s is 0/0 otherwise)"),
                )
            })
        } else {
            non_negative(field, v)
        }
    };
    Ok((
        yade_values(f, "young", young, positive)?,
        yade_values(f, "poisson", poisson, ratio)?,
        yade_values(f, "friction_angle", phi, friction_angle)?,
    ))
}

/// A YADE law between `materials[0]` and `materials[1]`, and the same law
/// seen from the other side (YADE's Ip2 takes material 1 from the lower
/// id): `make(i, j)` builds it with side A from value index i.
fn both_ways<L>(make: impl Fn(usize, usize) -> L) -> (L, L) {
    (make(0, 1), make(1, 0))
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
fn lammps_granular(f: &str, c: &ContactLawSpec) -> R<crate::laws::LammpsGranular> {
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

/// Checks that `id` names one of the `n` particles.
fn particle_id(field: &str, id: u32, n: usize) -> R<usize> {
    if (id as usize) < n {
        Ok(id as usize)
    } else {
        Err(SceneError::new(
            field,
            format!("particle {id} does not exist (there are {n})"),
        ))
    }
}

/// Checks a pair of particle ids: both exist and they differ.
fn particle_pair(field: &str, pair: [u32; 2], n: usize, same: &str) -> R<(u32, u32)> {
    for id in pair {
        particle_id(field, id, n)?;
    }
    if pair[0] == pair[1] {
        return Err(SceneError::new(field, same));
    }
    Ok((pair[0], pair[1]))
}

fn dofs(field: &str, spec: &DofSpec) -> R<DofMask> {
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

fn schedule(field: &str, segments: &[SegmentSpec]) -> R<Schedule> {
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

struct Materials {
    index: HashMap<String, u16>,
}

impl Materials {
    fn get(&self, field: &str, name: &str) -> R<u16> {
        self.index.get(name).copied().ok_or_else(|| {
            let mut known: Vec<_> = self.index.keys().cloned().collect();
            known.sort();
            SceneError::new(
                field,
                format!("unknown material \"{name}\" (known: {})", known.join(", ")),
            )
        })
    }
}

/// Law table that pairs every material with every other, for the geometric
/// searches done while building (overlaps, gap bonds).
struct Everything;
impl LawTable for Everything {
    fn sphere_law(&self, _: u16, _: u16) -> Option<u16> {
        Some(0)
    }
    fn wall_law(&self, _: u16, _: u16) -> Option<u16> {
        None
    }
}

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

impl Scene {
    /// Validates the scene and builds the simulation at step 0. With
    /// `force_time_step`, a fixed time step above the critical estimate is
    /// accepted (as `simulation.allow_supercritical` does).
    pub fn build(&self, force_time_step: bool) -> R<Built> {
        let sim_spec = &self.simulation;
        // Run length.
        let steps_or_duration = match (sim_spec.steps, sim_spec.duration) {
            (Some(_), Some(_)) => {
                return Err(SceneError::new(
                    "simulation",
                    "give either `steps` or `duration`, not both",
                ));
            }
            (None, None) => {
                return Err(SceneError::new(
                    "simulation",
                    "give the run length as `steps` or `duration`",
                ));
            }
            (Some(n), None) => Ok(n),
            (None, Some(d)) => Err(positive("simulation.duration", d)?),
        };
        let safety = positive("simulation.safety_factor", sim_spec.safety_factor)?;
        if safety > 1.0 {
            return Err(SceneError::new(
                "simulation.safety_factor",
                format!("must lie in (0, 1], got {safety}"),
            ));
        }
        let damping = finite("simulation.local_damping", sim_spec.local_damping)?;
        if !(0.0..1.0).contains(&damping) {
            return Err(SceneError::new(
                "simulation.local_damping",
                format!("must lie in [0, 1), got {damping}"),
            ));
        }
        let gravity = vec3("simulation.gravity", sim_spec.gravity)?;
        if sim_spec.kick_arithmetic != KickArithmeticSpec::Bondlab
            && (damping != 0.0 || gravity != crate::Vec3::zeros())
        {
            return Err(SceneError::new(
                "simulation.kick_arithmetic",
                "LAMMPS's kicks have no local damping and no gravity (LAMMPS's gravity is a force)",
            ));
        }
        let overlap_limit = non_negative("simulation.max_initial_overlap", sim_spec.max_initial_overlap)?;

        // Materials.
        if self.material.is_empty() {
            return Err(SceneError::new("material", "at least one [[material]] is needed"));
        }
        let mut materials = Vec::new();
        let mut index = HashMap::new();
        for (i, m) in self.material.iter().enumerate() {
            let f = format!("material[{i}]");
            if index.insert(m.name.clone(), i as u16).is_some() {
                return Err(SceneError::new(
                    format!("{f}.name"),
                    format!("material \"{}\" is defined twice", m.name),
                ));
            }
            materials.push(Material {
                name: m.name.clone(),
                density: positive(&format!("{f}.density"), m.density)?,
            });
        }
        let mats = Materials { index };

        // Particles.
        let mut particles = Particles::default();
        for (i, p) in self.particle.iter().enumerate() {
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
        let first_generated = particles.len();
        let mut generated_by = Vec::new();
        for (li, l) in self.lattice.iter().enumerate() {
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
        if particles.is_empty() {
            return Err(SceneError::new(
                "",
                "the scene has no particles: add [[particle]] or [[lattice]] entries",
            ));
        }
        // Overlaps between generated particles.
        if particles.len() > first_generated {
            let mut probe = NeighborList::new(0.0, particles.len(), &[]);
            probe.rebuild(&particles, &[], &Everything);
            for c in &probe.pairs {
                let (a, b) = (c.a as usize, c.b as usize);
                if b < first_generated {
                    continue;
                }
                let overlap =
                    particles.radius[a] + particles.radius[b] - (particles.position[b] - particles.position[a]).norm();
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

        // Walls.
        let mut walls = Vec::new();
        for (i, w) in self.wall.iter().enumerate() {
            let f = format!("wall[{i}]");
            if self.wall[..i].iter().any(|o| o.name == w.name) {
                return Err(SceneError::new(
                    format!("{f}.name"),
                    format!("wall \"{}\" is defined twice", w.name),
                ));
            }
            let normal = vec3(&format!("{f}.normal"), w.normal)?;
            if normal.norm() == 0.0 {
                return Err(SceneError::new(format!("{f}.normal"), "must not be the zero vector"));
            }
            if !normal.norm().is_finite() {
                return Err(SceneError::new(
                    format!("{f}.normal"),
                    "is too long to normalise (its length overflows); give a unit vector",
                ));
            }
            if let Some(k) = w
                .motion
                .iter()
                .position(|s| s.angular_velocity.iter().any(|&a| a != 0.0 && a.is_finite()))
            {
                return Err(SceneError::new(
                    format!("{f}.motion[{k}].angular_velocity"),
                    "walls only translate: a wall's angular velocity must be zero",
                ));
            }
            walls.push(Wall {
                name: w.name.clone(),
                point: vec3(&format!("{f}.point"), w.point)?,
                normal: normal.normalize(),
                material: mats.get(&format!("{f}.material"), &w.material)?,
                schedule: schedule(&format!("{f}.motion"), &w.motion)?,
                velocity: Vec3::zeros(),
                force: Vec3::zeros(),
            });
        }

        // Laws.
        let n_mat = materials.len();
        let mut table = MaterialPairs {
            count: n_mat,
            contact: vec![None; n_mat * n_mat],
            bond: vec![None; n_mat * n_mat],
        };
        let mut contact_given = vec![false; n_mat * n_mat];
        let mut contact_laws = Vec::new();
        let mut yade_law: Option<String> = None;
        for (i, c) in self.contact_law.iter().enumerate() {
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
                    let (ab, ba) = both_ways(|i, j| ContactModel::YadeJcfpm(YadeJcfpm::new(side(i), side(j))));
                    swapped = Some(ba);
                    yade_law.get_or_insert(f.clone());
                    (m, Some(ab))
                }
                ContactLawSpec::LammpsGranular { materials: m, .. } => {
                    (m, Some(ContactModel::LammpsGranular(lammps_granular(&f, c)?)))
                }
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
        // LAMMPS's granular law is mirrored between particles only.
        for (i, w) in walls.iter().enumerate() {
            for m in 0..n_mat {
                if let Some(l) = table.contact[w.material as usize * n_mat + m]
                    && matches!(contact_laws[l as usize], ContactModel::LammpsGranular(_))
                {
                    return Err(SceneError::new(
                        format!("wall[{i}].material"),
                        format!(
                            "the contact law between \"{}\" and \"{}\" is lammps_granular, which acts between \
                             particles only: give the wall's material another law",
                            materials[w.material as usize].name, materials[m].name
                        ),
                    ));
                }
            }
        }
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

        let mut bond_laws = Vec::new();
        let mut bond_strengths = Vec::new();
        for (i, bl) in self.bond_law.iter().enumerate() {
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
                    let (ab, ba) =
                        both_ways(|i, j| BondModel::YadeJcfpm(YadeJcfpmBond(YadeJcfpm::new(side(i), side(j)))));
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
        if let Some(f) = &yade_law
            && !matches!(
                sim_spec.increment_geometry,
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

        // Bonds.
        let n = particles.len();
        let spec = &self.bonds;
        let gap = non_negative("bonds.gap_tolerance", spec.gap_tolerance)?;
        let mut bonded_pairs: Vec<(u32, u32)> = Vec::new();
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
                probe.rebuild(&particles, &[], &Everything);
                for c in &probe.pairs {
                    let (a, b) = (c.a as usize, c.b as usize);
                    let g = (particles.position[b] - particles.position[a]).norm()
                        - particles.radius[a]
                        - particles.radius[b];
                    if g <= gap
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
        let mut rng = rand_pcg::Pcg64::seed_from_u64(spec.seed);
        let bonds: Vec<Bond> = bonded_pairs
            .iter()
            .map(|&(a, b)| {
                let (ma, mb) = (particles.material[a as usize], particles.material[b as usize]);
                let law = table.bond[ma as usize * n_mat + mb as usize].expect("checked above");
                let (ts, ss) = &bond_strengths[law as usize];
                let delta = particles.position[b as usize] - particles.position[a as usize];
                let tensile = draw(ts, &mut rng);
                let shear = draw(ss, &mut rng);
                let model = &bond_laws[law as usize];
                let mut state = BondState::new(delta.norm(), tensile, shear);
                model.init_state(&mut state);
                Bond {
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
                    intact: true,
                    contact_excluded: false,
                    normal: delta.normalize(),
                    bond: state,
                    contact: ContactHistory::default(),
                }
            })
            .collect();

        // Prescribed motion.
        let mut schedules = Vec::new();
        for (i, m) in self.motion.iter().enumerate() {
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

        // Output.
        let o = &self.output;
        if o.every == 0 {
            return Err(SceneError::new("output.every", "must be at least 1"));
        }
        let pairs = match &o.pairs {
            PairsSpec::Named(s) => match s.as_str() {
                "none" => PairSelection::None,
                "bonds" => PairSelection::Bonds,
                "all" => PairSelection::All,
                _ => {
                    return Err(SceneError::new(
                        "output.pairs",
                        format!("must be \"all\", \"bonds\", \"none\" or a list of pairs, got \"{s}\""),
                    ));
                }
            },
            PairsSpec::List(l) => {
                let mut out = Vec::new();
                for (i, p) in l.iter().enumerate() {
                    let f = format!("output.pairs[{i}]");
                    out.push(particle_pair(&f, *p, n, "a pair needs two different particles")?);
                }
                PairSelection::List(out)
            }
        };
        let recorded_particles = match &o.particles {
            ParticlesSpec::Named(s) => match s.as_str() {
                "none" => ParticleSelection::None,
                "all" => ParticleSelection::All,
                _ => {
                    return Err(SceneError::new(
                        "output.particles",
                        format!("must be \"all\", \"none\" or a list of ids, got \"{s}\""),
                    ));
                }
            },
            ParticlesSpec::List(l) => {
                for (i, id) in l.iter().enumerate() {
                    particle_id(&format!("output.particles[{i}]"), *id, n)?;
                }
                ParticleSelection::List(l.clone())
            }
        };

        // Time step.
        let min_radius = particles.radius.iter().cloned().fold(f64::INFINITY, f64::min);
        let skin = match sim_spec.skin {
            Some(s) => positive("simulation.skin", s)?,
            None => 0.2 * min_radius,
        };
        let settings = Settings {
            dt: 0.0,
            integrator: match sim_spec.integrator {
                IntegratorSpec::VelocityVerlet => Integrator::VelocityVerlet,
                IntegratorSpec::Leapfrog => Integrator::LeapFrog,
            },
            damping: LocalDamping {
                coefficient: damping,
                damp_gravity: sim_spec.damp_gravity,
            },
            gravity,
            rebuild_at_steps: {
                let mut steps = sim_spec.rebuild_at_steps.clone();
                steps.sort_unstable();
                steps.dedup();
                steps
            },
            setup_at_steps: {
                let mut steps = sim_spec.setup_at_steps.clone();
                steps.sort_unstable();
                steps.dedup();
                steps
            },
            stage_at_steps: {
                if sim_spec.stage_at_steps.contains(&0) {
                    return Err(SceneError::new(
                        "simulation.stage_at_steps",
                        "lists step 0: the first stage's start is `increment_at_setup`",
                    ));
                }
                let mut steps = sim_spec.stage_at_steps.clone();
                steps.sort_unstable();
                steps.dedup();
                steps
            },
            orientation_update: match sim_spec.orientation_update {
                OrientationUpdateSpec::Exact => crate::integrate::OrientationUpdate::Exact,
                OrientationUpdateSpec::Richardson => crate::integrate::OrientationUpdate::Richardson,
            },
            kick_arithmetic: match sim_spec.kick_arithmetic {
                KickArithmeticSpec::Bondlab => crate::integrate::KickArithmetic::Bondlab,
                KickArithmeticSpec::LammpsSphere => crate::integrate::KickArithmetic::LammpsSphere,
                KickArithmeticSpec::LammpsBpmSphere => crate::integrate::KickArithmetic::LammpsBpmSphere,
            },
            increments: match sim_spec.increment_geometry {
                IncrementGeometrySpec::Current => IncrementGeometry::Current,
                IncrementGeometrySpec::Midstep => IncrementGeometry::Midstep,
                IncrementGeometrySpec::YadeScgeom => IncrementGeometry::YadeScGeom,
                IncrementGeometrySpec::YadeScgeomContactPoint => IncrementGeometry::YadeScGeomContactPoint,
            },
            increment_at_setup: sim_spec.increment_at_setup,
            gravity_on_fixed_dofs: sim_spec.gravity_on_fixed_dofs,
        };
        let mut sim = Simulation::new(
            particles,
            walls,
            materials,
            contact_laws,
            bond_laws,
            table,
            bonds,
            schedules,
            settings,
            skin,
        );
        let critical = sim.critical_time_step();
        let dt = match &sim_spec.time_step {
            TimeStepSpec::Fixed(dt) => {
                let dt = positive("simulation.time_step", *dt)?;
                if dt > critical && !(sim_spec.allow_supercritical || force_time_step) {
                    return Err(SceneError::new(
                        "simulation.time_step",
                        format!(
                            "{dt:e} s is above the critical estimate {critical:e} s: lower it, use \"auto\", \
                             or set simulation.allow_supercritical = true (or pass --force-dt)"
                        ),
                    ));
                }
                dt
            }
            TimeStepSpec::Named(s) if s == "auto" => {
                if !critical.is_finite() {
                    return Err(SceneError::new(
                        "simulation.time_step",
                        "\"auto\" needs something with stiffness (a contact law or a bond): give a time step in seconds",
                    ));
                }
                safety * critical
            }
            TimeStepSpec::Named(s) => {
                return Err(SceneError::new(
                    "simulation.time_step",
                    format!("must be a number of seconds or \"auto\", got \"{s}\""),
                ));
            }
        };
        sim.set_time_step(dt);
        sim.initialize();
        let steps = match steps_or_duration {
            Ok(n) => n,
            Err(d) => (d / dt).round().max(1.0) as u64,
        };
        Ok(Built {
            sim,
            steps,
            critical_dt: critical,
            output: OutputPlan {
                every: o.every,
                pairs,
                particles: recorded_particles,
                energy: o.energy,
            },
        })
    }
}
