//! YADE cases (`yade_frict`, `yade_cohfrict`, `yade_jcfpm`) as bondlab scenes.
//!
//! What is mirrored, and how (docs/peers/yade.md; docs/crosscheck.md, "YADE
//! on the Rust side"):
//!
//! - NewtonIntegrator's kick-drift as `integrator = "leapfrog"` (a free
//!   sphere's velocity is v(-1/2)), its local damping as `local_damping` and
//!   `damp_gravity`, gravity as `gravity`, with `gravity_on_fixed_dofs =
//!   false` (YADE blocks gravity with a DOF, so a fixed sphere's recorded
//!   force holds no weight);
//! - a driven (`fixed`) sphere as a `[[motion]]` segment per phase, which
//!   sets the velocity that moves it over each interval, as the PyRunner
//!   does before NewtonIntegrator; it starts with the first phase's velocity
//!   and spin, as YADE's spheres do before `O.run`;
//! - iteration 0 counting those velocities as an increment as
//!   `increment_at_setup = true`;
//! - `Ig2_Sphere_Sphere_ScGeom(6D)` as `increment_geometry = "yade_scgeom"`
//!   (`avoidGranularRatcheting`, the default) or
//!   `"yade_scgeom_contact_point"`;
//! - the laws as `yade_frict` (contact), `yade_cohfrict` (bond) and
//!   `yade_jcfpm` (bond for the cohesive interaction made at iteration 0,
//!   contact otherwise), each material's values per side
//!   (`[law.particle_1]` gives particle 1 its own material).
//!
//! Interactions are created and erased by the laws themselves (a YADE bond
//! law goes on acting on its broken bond): nothing else is needed for
//! YADE's interaction life.

use super::{
    Case, Replay, Tolerance, empty_scene, listed_bonds, material_name, material_specs, motion_specs, particle_specs,
};
use crate::scene::{
    BondCreation, BondLawSpec, BondsSpec, ContactLawSpec, IncrementGeometrySpec, IntegratorSpec, MohrCoulombStressSpec,
    NormalUpdateSpec, PerMaterial, SimulationSpec, StrengthSpec, TimeStepSpec,
};

/// 1e-9 is the tolerance for single-contact histories, and what is
/// left below it is measured round-off, not a difference of law. The laws
/// follow YADE's formulas in its order of operations and the YADE-specific
/// offsets (iteration 0's increment, ScGeom's increment and rotations, the
/// unweighted fixed spheres) are scene options, so:
/// - against the Python mirror (`scripts/peers/yade/mirror_yade.py`, which
///   reproduces YADE to 4e-12), bondlab agrees to 1.5e-13 relative, pair
///   forces within 4e-15 N: a few ulps where nalgebra and the mirror order
///   an operation differently (the ignored test
///   `agrees_with_the_python_mirror_to_round_off` measures it);
/// - against YADE itself the pair forces differ by up to 5.8e-12 N: k_n
///   (1e6 N/m here) times one ulp of the centre distance (3.5e-18 m at
///   0.021 m), because Eigen sums |d|^2 in another order (docs/peers/yade.md,
///   trap 8). Relative to the compared value that is 5e-11 at most here
///   (the smallest loaded normal forces are about 0.1 N); it would reach
///   1e-9 only on a force within a few floors (1e-3 of the largest pair
///   force) of zero, which is why the cases keep their loads well above it.
const SINGLE_CONTACT: Tolerance = Tolerance {
    relative: 1e-9,
    why: "issue 3's single-contact bound; bondlab is the mirror to 1.5e-13, and YADE differs from both by k_n x 1 ulp of the centre distance (Eigen's summation order): <= 5e-11 measured",
};

/// The material keys of each family (a case leaves none out: those with
/// a default are filled by [`Case::load`]).
fn material_keys(family: &str) -> &'static [&'static str] {
    match family {
        "yade_frict" => &["young", "poisson", "friction_angle"],
        "yade_cohfrict" => &[
            "young",
            "poisson",
            "friction_angle",
            "normal_cohesion",
            "shear_cohesion",
            "alpha_kr",
            "alpha_ktw",
            "eta_roll",
            "eta_twist",
            "fragile",
            "is_cohesive",
            "moment_rotation_law",
        ],
        _ => &[
            "young",
            "poisson",
            "friction_angle",
            "residual_friction_angle",
            "tensile_strength",
            "cohesion",
            "type",
        ],
    }
}

/// A YADE material value.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Value {
    Num(f64),
    Bool(bool),
    Int(i64),
}

/// A material value of particle 0 and particle 1 (particle 1's is particle
/// 0's unless `[law.particle_1]` gives it).
fn per_material(r: &super::case::Reader, key: &str) -> Result<[Value; 2], String> {
    let value = |v: &toml::Value, k: &str| -> Result<Value, String> {
        match v {
            toml::Value::Float(x) => Ok(Value::Num(*x)),
            toml::Value::Integer(i) if key == "type" => Ok(Value::Int(*i)),
            toml::Value::Integer(i) => Ok(Value::Num(*i as f64)),
            toml::Value::Boolean(b) => Ok(Value::Bool(*b)),
            _ => Err(r.bad(k, "a number or a boolean")),
        }
    };
    let p0 = match r.get(&["law", key]) {
        Some(v) => value(v, &format!("law.{key}"))?,
        None => return Err(r.bad(&format!("law.{key}"), "given")),
    };
    let p1 = match r.get(&["law", "particle_1", key]) {
        Some(v) => value(v, &format!("law.particle_1.{key}"))?,
        None => p0,
    };
    Ok([p0, p1])
}

/// One value for both materials when they agree, else one each.
fn both_or_each<T: Copy + PartialEq>(v: [T; 2]) -> PerMaterial<T> {
    if v[0] == v[1] {
        PerMaterial::Both(v[0])
    } else {
        PerMaterial::Each(v)
    }
}

pub(super) fn scene(case: &Case) -> Result<Replay, String> {
    build(case, false)
}

/// The case with bondlab's native bond law mapped onto the YADE one (issue
/// 3, item 7; docs/crosscheck.md, "Native laws mapped onto YADE's"):
/// `ding_zhang` with beta_n = beta_s = 0 for `yade_jcfpm`, `parallel_bond`
/// for `yade_cohfrict`, under the same YADE kinematics options. The whole
/// history is compared; a caller limits it (`compare_until`) where the two
/// laws are not meant to agree (after a shear break, from the onset of
/// slip).
pub(super) fn scene_native(case: &Case) -> Result<Replay, String> {
    build(case, true)
}

/// How far `ding_zhang` (beta = 0) and `parallel_bond` may be from YADE's
/// JCFpm and CohFrict under the mapping, with the same kinematics options
/// (`yade_scgeom` increments, YADE's step offsets). The parameters map
/// exactly (k_n A, k_s A, k_n I, strengths, section), so what separates the
/// laws is how each carries a stored vector from step to step: the native
/// bonds rotate it exactly (Rodrigues, then re-projected on the contact
/// plane), YADE's ScGeom by two first-order rotations. They differ at
/// second order in the normal's turn per step, d theta, accumulated over
/// the turn since bonding, theta: about theta d theta relative. Measured:
/// 2.8e-8 on `yade_jcfpm_break_shear_tension` (theta ~ 1e-3 rad, d theta ~
/// 5e-6 rad), 3.9e-9 on `yade_cohfrict_shear`, 2e-10 and below on the
/// others (a bending about a fixed axis gives CohFrict's total form and the
/// incremental moment the same sum). 1e-6 leaves a factor 35 for faster
/// turns and stays far below any error of mapping: with bondlab's own
/// increments (`increment_geometry = "current"`, no ratcheting factor) the
/// same cases differ by 1e-4 to 1e-2, and a stiffness or section off by a
/// factor fails by that factor.
const NATIVE_MAPPING: Tolerance = Tolerance {
    relative: 1e-6,
    why: "exact parameter mapping; exact vs first-order rotation of stored vectors differ by ~theta d theta: <= 2.8e-8 measured",
};

/// YADE's k_n and k_s of the pair: 2 E_0 R_0 E_1 R_1 / (E_0 R_0 + E_1 R_1),
/// and the same with E_i R_i nu_i (0 if either ratio is 0).
fn yade_stiffness(e: [f64; 2], nu: [f64; 2], radii: [f64; 2]) -> (f64, f64) {
    let kn = 2.0 * e[0] * radii[0] * e[1] * radii[1] / (e[0] * radii[0] + e[1] * radii[1]);
    let ks = if nu[0] == 0.0 || nu[1] == 0.0 {
        0.0
    } else {
        2.0 * e[0] * radii[0] * nu[0] * e[1] * radii[1] * nu[1] / (e[0] * radii[0] * nu[0] + e[1] * radii[1] * nu[1])
    };
    (kn, ks)
}

fn build(case: &Case, native: bool) -> Result<Replay, String> {
    let r = case.reader();
    let family = case.law.as_str();
    let dt = r.num_at(&["simulation", "dt"])?;
    let steps = r.total_steps()?;
    let every = r.every()?;
    let gravity = r.vec3_at(&["simulation", "gravity"])?;
    let damping = r.num_at(&["simulation", "local_damping"])?;
    let damp_gravity = r.bool_at(&["simulation", "damp_gravity"])?;
    let geometry = if r.bool_at(&["law", "avoid_granular_ratcheting"])? {
        IncrementGeometrySpec::YadeScgeom
    } else {
        IncrementGeometrySpec::YadeScgeomContactPoint
    };
    let particles = r.particles()?;
    if particles.len() < 2 {
        return Err(r.bad("particle", "at least two [[particle]] tables"));
    }
    let num = |p: &toml::Value, i: usize, k: &str| {
        p.get(k)
            .and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
            .ok_or_else(|| r.bad(&format!("particle[{i}].{k}"), "a number"))
    };
    let densities = [num(&particles[0], 0, "density")?, num(&particles[1], 1, "density")?];
    // Particle 1 has its own material when [law.particle_1] says so or its
    // density differs.
    let own = r.get(&["law", "particle_1"]).is_some() || densities[1] != densities[0];
    let mut material_of = vec![0; particles.len()];
    material_of[1] = usize::from(own);
    if particles.len() > 2 {
        // An assembly is of one material: one law, one density.
        if native {
            return Err(r.bad("particle", "two [[particle]] tables for this law's replay"));
        }
        for (i, p) in particles.iter().enumerate() {
            if own || num(p, i, "density")? != densities[0] {
                return Err(r.bad(
                    &format!("particle[{i}].density"),
                    "the density of particle 0 in an assembly, with no [law.particle_1]",
                ));
            }
        }
    }
    let bond_pairs: Option<BondsSpec> = match r.get(&["bonds", "pairs"]).and_then(|p| p.as_array()) {
        None => None,
        Some(pairs) => {
            let mut listed = Vec::new();
            for (k, pair) in pairs.iter().enumerate() {
                let ids: Option<Vec<u32>> = pair.as_array().map(|a| {
                    a.iter()
                        .filter_map(|x| x.as_integer().and_then(|i| u32::try_from(i).ok()))
                        .collect()
                });
                match ids.as_deref() {
                    Some(&[a, b]) => listed.push([a, b]),
                    _ => return Err(r.bad(&format!("bonds.pairs[{k}]"), "a pair of particle ids")),
                }
            }
            Some(listed_bonds(listed))
        }
    };

    // The phases that start a YADE stage (their own O.run): its first
    // iteration counts the new velocities at once, as iteration 0 does.
    let mut stages = Vec::new();
    let mut start = 0;
    for (k, ph) in r.phases()?.iter().enumerate() {
        if ph.get("stage").and_then(|c| c.as_bool()).unwrap_or(false) {
            stages.push(start);
        }
        start += r.phase_steps(k, ph)?;
    }
    let mut scene = empty_scene(SimulationSpec {
        steps: Some(steps),
        time_step: TimeStepSpec::Fixed(dt),
        allow_supercritical: true,
        integrator: IntegratorSpec::Leapfrog,
        increment_geometry: geometry,
        increment_at_setup: true,
        gravity_on_fixed_dofs: false,
        gravity,
        local_damping: damping,
        damp_gravity,
        stage_at_steps: stages,
        ..SimulationSpec::default()
    });
    scene.material = material_specs(&densities[..if own { 2 } else { 1 }]);
    let phases = r.phases()?;
    scene.particle = particle_specs(&r, &material_of, |i| {
        Ok((
            r.phase_vector(0, &phases[0], "velocity", i)?,
            r.phase_vector(0, &phases[0], "angular_velocity", i)?,
        ))
    })?;

    // The law's material values, per side.
    let mut values = std::collections::BTreeMap::new();
    for &key in material_keys(family) {
        values.insert(key, per_material(&r, key)?);
    }
    let number = |key: &str| -> Result<[f64; 2], String> {
        match values[key] {
            [Value::Num(a), Value::Num(b)] => Ok([a, b]),
            _ => Err(r.bad(&format!("law.{key}"), "a number")),
        }
    };
    let boolean = |key: &str| -> Result<[bool; 2], String> {
        match values[key] {
            [Value::Bool(a), Value::Bool(b)] => Ok([a, b]),
            _ => Err(r.bad(&format!("law.{key}"), "true or false")),
        }
    };
    let integer = |key: &str| -> Result<[i64; 2], String> {
        match values[key] {
            [Value::Int(a), Value::Int(b)] => Ok([a, b]),
            _ => Err(r.bad(&format!("law.{key}"), "an integer")),
        }
    };
    let pair = |key: &str| number(key).map(both_or_each);
    let materials = || [material_name(0), material_name(material_of[1])];
    let listed = !r
        .get(&["bonds", "pairs"])
        .and_then(|p| p.as_array())
        .is_none_or(|a| a.is_empty());
    // An assembly bonded by YADE's interactionDetectionFactor at iteration 0.
    let by_factor = r.opt_num(&["bonds", "detection_factor"])?;
    let factor_bonds = |f: f64| BondsSpec {
        create: BondCreation::DetectionFactor,
        detection_factor: Some(f),
        ..BondsSpec::default()
    };
    let radii = [num(&particles[0], 0, "radius")?, num(&particles[1], 1, "radius")?];
    if native {
        if !listed {
            return Err(r.bad("bonds.pairs", "[[0, 1]]: the native mapping is of YADE's bonds"));
        }
        let (kn, ks) = yade_stiffness(number("young")?, number("poisson")?, radii);
        let min_r = radii[0].min(radii[1]);
        let min = |key: &str| -> Result<f64, String> { number(key).map(|v| v[0].min(v[1])) };
        scene.contact_law.push(ContactLawSpec::None { materials: materials() });
        match family {
            "yade_jcfpm" => {
                // A = pi min(R)^2 (lambda = 1); k_n A = YADE's k_n, k_s A its k_s.
                let area = std::f64::consts::PI * min_r * min_r;
                scene.bond_law.push(BondLawSpec::DingZhang {
                    materials: materials(),
                    modulus: kn * (radii[0] + radii[1]) / area,
                    stiffness_ratio: kn / ks,
                    radius_multiplier: 1.0,
                    normal_update: NormalUpdateSpec::Absolute,
                    tensile_strength: StrengthSpec::Value(min("tensile_strength")?),
                    cohesion: StrengthSpec::Value(min("cohesion")?),
                    friction_angle_deg: min("friction_angle")?.to_degrees(),
                    beta_n: 0.0,
                    beta_s: 0.0,
                    mohr_coulomb_stress: MohrCoulombStressSpec::Mean,
                    tension_cap: false,
                });
            }
            "yade_cohfrict" => {
                // k_n I = k_r fixes the section: I = A R_b^2 / 4, so
                // R_b = 2 sqrt(k_r / k_n); then k_n A = YADE's k_n.
                let hm = |key: &str| -> Result<f64, String> {
                    let [a, b] = number(key)?;
                    Ok(if a != 0.0 && b != 0.0 {
                        2.0 * a * b / (a + b)
                    } else {
                        0.0
                    })
                };
                let kr = radii[0] * radii[1] * ks * hm("alpha_kr")?;
                let rb = 2.0 * (kr / kn).sqrt();
                if rb.is_nan() || rb <= 0.0 {
                    return Err(r.bad(
                        "law.alpha_kr",
                        "positive for the parallel-bond mapping (it sets the section)",
                    ));
                }
                let area = std::f64::consts::PI * rb * rb;
                // The parallel bond's moments are incremental: under
                // increment_at_setup they take iteration 0's increment, which
                // CohFrict's total-form moments (from orientations) do not.
                if !r.bool_at(&["law", "incremental_form"])? {
                    scene.simulation.increment_at_setup = false;
                }
                scene.bond_law.push(BondLawSpec::ParallelBond {
                    materials: materials(),
                    modulus: kn * (radii[0] + radii[1]) / area,
                    stiffness_ratio: kn / ks,
                    radius_multiplier: rb / min_r,
                    normal_update: NormalUpdateSpec::Absolute,
                    tensile_strength: StrengthSpec::Value(1e30),
                    shear_strength: StrengthSpec::Value(1e30),
                });
            }
            _ => return Err(r.bad("case.law", "yade_jcfpm or yade_cohfrict for a native mapping")),
        }
        scene.bonds = listed_bonds(vec![[0, 1]]);
        scene.motion = motion_specs(&r, dt, None, None)?;
        return Ok(Replay {
            scene,
            steps,
            compare_until: steps,
            every,
            tolerance: NATIVE_MAPPING,
        });
    }
    match family {
        "yade_frict" => {
            if listed {
                return Err(r.bad("bonds.pairs", "empty for yade_frict (a contact law)"));
            }
            scene.contact_law.push(ContactLawSpec::YadeFrict {
                materials: materials(),
                young: pair("young")?,
                poisson: pair("poisson")?,
                friction_angle: pair("friction_angle")?,
            });
        }
        "yade_cohfrict" => {
            if !listed && by_factor.is_none() {
                return Err(r.bad(
                    "bonds.pairs",
                    "[[0, 1]] for yade_cohfrict (bondlab mirrors its bond only)",
                ));
            }
            if values["is_cohesive"] != [Value::Bool(true); 2] {
                return Err(r.bad(
                    "law.is_cohesive",
                    "true for both materials: bondlab mirrors CohFrict's bond, not its frictional contact",
                ));
            }
            scene.contact_law.push(ContactLawSpec::None { materials: materials() });
            scene.bond_law.push(BondLawSpec::YadeCohfrict {
                materials: materials(),
                young: pair("young")?,
                poisson: pair("poisson")?,
                friction_angle: pair("friction_angle")?,
                normal_cohesion: pair("normal_cohesion")?,
                shear_cohesion: pair("shear_cohesion")?,
                alpha_kr: pair("alpha_kr")?,
                alpha_ktw: pair("alpha_ktw")?,
                eta_roll: pair("eta_roll")?,
                eta_twist: pair("eta_twist")?,
                fragile: both_or_each(boolean("fragile")?),
                moment_rotation_law: both_or_each(boolean("moment_rotation_law")?),
                incremental_form: r.bool_at(&["law", "incremental_form"])?,
                unp_max: r.num_at(&["law", "unp_max"])?,
            });
            if let Some(bonds) = bond_pairs {
                scene.bonds = bonds;
            }
            if let Some(f) = by_factor {
                scene.bonds = factor_bonds(f);
            }
        }
        _ => {
            // JCFpm makes cohesive only the interactions real at iteration 0
            // between equal types with some strength: the bond. Any other is
            // the contact law's.
            let types = integer("type")?;
            let never_erase = r.bool_at(&["law", "never_erase"])?;
            let strong = number("tensile_strength")?.iter().fold(f64::INFINITY, |m, &x| m.min(x)) > 0.0
                || number("cohesion")?.iter().fold(f64::INFINITY, |m, &x| m.min(x)) > 0.0;
            let position = |i: usize| -> Result<[f64; 3], String> {
                let p = particles[i]
                    .get("position")
                    .ok_or_else(|| r.bad(&format!("particle[{i}].position"), "given"))?;
                r.vec3(&format!("particle[{i}].position"), p)
            };
            let (x0, x1) = (position(0)?, position(1)?);
            let d2: f64 = (0..3).map(|k| (x1[k] - x0[k]) * (x1[k] - x0[k])).sum();
            // createInteraction (listed) makes it at any distance; the
            // collider only when touching.
            let made_at_0 = listed || (radii[0] + radii[1]).powi(2) - d2 >= 0.0;
            scene.contact_law.push(ContactLawSpec::YadeJcfpm {
                materials: materials(),
                young: pair("young")?,
                poisson: pair("poisson")?,
                friction_angle: pair("friction_angle")?,
                residual_friction_angle: pair("residual_friction_angle")?,
                never_erase,
            });
            let bond_law = || -> Result<BondLawSpec, String> {
                Ok(BondLawSpec::YadeJcfpm {
                    materials: materials(),
                    young: pair("young")?,
                    poisson: pair("poisson")?,
                    friction_angle: pair("friction_angle")?,
                    residual_friction_angle: pair("residual_friction_angle")?,
                    tensile_strength: pair("tensile_strength")?,
                    cohesion: pair("cohesion")?,
                    material_type: both_or_each(types),
                    never_erase,
                })
            };
            if particles.len() > 2 {
                // An assembly (a specimen): the listed pairs are the bonds.
                // YADE's collider also makes every pair touching at
                // iteration 0 and JCFpm makes it cohesive, so such a pair
                // must be listed (make_specimen_case.py lists them).
                if !((listed || by_factor.is_some()) && strong) {
                    return Err(r.bad(
                        "bonds.pairs",
                        "listed bonds (or a detection factor) and a tensile strength or cohesion for a JCFpm assembly",
                    ));
                }
                scene.bond_law.push(bond_law()?);
                if let Some(f) = by_factor {
                    // Every pair within the factor is bonded, the touching
                    // ones too (the factor is >= 1).
                    scene.bonds = factor_bonds(f);
                } else {
                    jcfpm_touching_pairs_are_listed(&r, particles)?;
                    if let Some(bonds) = bond_pairs {
                        scene.bonds = bonds;
                    }
                }
            } else if made_at_0 && types[0] == types[1] && strong {
                scene.bond_law.push(bond_law()?);
                scene.bonds = listed_bonds(vec![[0, 1]]);
            } else if listed && (radii[0] + radii[1]).powi(2) - d2 < 0.0 {
                return Err(r.bad(
                    "bonds.pairs",
                    "a non-cohesive JCFpm interaction made apart by createInteraction is not mirrored",
                ));
            }
        }
    }
    scene.motion = motion_specs(&r, dt, None, None)?;
    scene.periodic = super::periodic_spec(&r)?;
    Ok(Replay {
        scene,
        steps,
        compare_until: steps,
        every,
        tolerance: SINGLE_CONTACT,
    })
}

/// A JCFpm assembly's pairs touching at step 0 (YADE's collider test
/// `(R1 + R2)^2 - d^2 >= 0`, interactionDetectionFactor 1) must all be
/// listed bonds: YADE makes them interactions at iteration 0 and JCFpm
/// makes those cohesive.
fn jcfpm_touching_pairs_are_listed(r: &super::case::Reader, particles: &[toml::Value]) -> Result<(), String> {
    let mut xs = Vec::with_capacity(particles.len());
    for (i, p) in particles.iter().enumerate() {
        let x = p
            .get("position")
            .ok_or_else(|| r.bad(&format!("particle[{i}].position"), "given"))?;
        let radius = p
            .get("radius")
            .and_then(|v| v.as_float())
            .ok_or_else(|| r.bad(&format!("particle[{i}].radius"), "a number"))?;
        xs.push((r.vec3(&format!("particle[{i}].position"), x)?, radius));
    }
    let mut listed = std::collections::BTreeSet::new();
    if let Some(pairs) = r.get(&["bonds", "pairs"]).and_then(|p| p.as_array()) {
        for pair in pairs {
            if let Some(&[a, b]) = pair
                .as_array()
                .map(|a| a.iter().filter_map(|x| x.as_integer()).collect::<Vec<_>>())
                .as_deref()
            {
                listed.insert((a.min(b) as usize, a.max(b) as usize));
            }
        }
    }
    for i in 0..xs.len() {
        for j in i + 1..xs.len() {
            let ((xi, ri), (xj, rj)) = (xs[i], xs[j]);
            let d2: f64 = (0..3).map(|k| (xj[k] - xi[k]) * (xj[k] - xi[k])).sum();
            if (ri + rj).powi(2) - d2 >= 0.0 && !listed.contains(&(i, j)) {
                return Err(r.bad(
                    "bonds.pairs",
                    &format!("the pair [{i}, {j}] touching at step 0 (YADE bonds it: JCFpm's iteration 0)"),
                ));
            }
        }
    }
    Ok(())
}
