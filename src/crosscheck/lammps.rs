//! LAMMPS cases (`lammps_granular`, the classic `lammps_gran_hooke`,
//! `lammps_gran_hooke_history` and `lammps_gran_hertz_history`,
//! `lammps_bpm_rotational`) as bondlab scenes.
//!
//! What is mirrored, and how (`docs/peers/lammps.md`):
//! - the particles as given; a driven particle is driven as LAMMPS drives
//!   it: an atom of mass 1e23 (`[[motion]] mass`), free, whose velocity and
//!   spin are set at the start of each phase (`set atom ... vx ... omega`),
//!   so that the kicks leave them as set but for LAMMPS's own ~1e-27;
//! - velocity Verlet (`fix nve/sphere`, `fix nve/bpm/sphere`), and for
//!   bpm/rotational the orientations by LAMMPS's Richardson update
//!   (`orientation_update = "richardson"`);
//! - every phase is a LAMMPS `run`, whose set-up recomputes the forces with
//!   the new velocities without advancing histories (but the Coulomb resets
//!   write them): `setup_at_steps` at every phase start, step 0 included;
//! - the laws' keys one to one; for bpm/rotational after a break, the
//!   case's `contact_hooke_stiffness` is LAMMPS's `pair granular hooke k 0
//!   tangential linear_nohistory 0 0 damping velocity`, excluded while the
//!   bond holds and at the step it breaks (`overlay_pair = false`);
//! - for bpm/rotational, the bond loads added to the atoms in the order of
//!   LAMMPS's bond list, which its breaks reorder
//!   (`bond_sum_order = "lammps"`).

use super::case::Reader;
use super::{
    Case, Replay, Tolerance, drive_placement, empty_scene, listed_bonds, material_pair, material_pairs, material_specs,
    materials_by_density, motion_specs, particle_specs,
};
use crate::scene::{
    BondLawSpec, BondSumOrderSpec, ClassicSpec, ContactLawSpec, IntegratorSpec, KickArithmeticSpec, NormalUpdateSpec,
    OrientationUpdateSpec, Scene, SimulationSpec, StrengthSpec, TimeStepSpec,
};

/// 1e-9 is the tolerance for single-contact histories. Here it is
/// met with room: both laws are ported from LAMMPS's own arithmetic in
/// LAMMPS's order (the Python mirrors that agree with LAMMPS to the bit),
/// and so are the Richardson update and the set-up of each run; what
/// remains are the few places where bondlab's engine rounds differently
/// from LAMMPS (the velocity Verlet kick as f/m * dt/2 rather than
/// (dt/2/m) f, the mass as rho 4/3 pi r^3 with a different grouping, the
/// torques as pure moment plus lever arm rather than LAMMPS's sums), a few
/// ulps each, amplified at most by the overlap being a difference of centre
/// distance and radii (1e-2 m against 1e-6 m: a factor 1e4), so ~1e-12.
///
/// bpm/rotational's angles come from acos of numbers near 1 (lammps.md
/// section 7), whose absolute error is ~2e-16/angle: a code computing them
/// another way would differ by ~2e-16/angle^2 relative, 1e-9 only above
/// ~5e-4 rad. bondlab computes them with LAMMPS's formulas from the same
/// quaternions (Richardson-updated as LAMMPS does), so it inherits the same
/// rounding rather than differing by it, and the cases' smallest active
/// angle (2e-3 rad at step 5, the first recorded) would allow 5e-11 even
/// for an independent evaluation.
const SINGLE_CONTACT: Tolerance = Tolerance {
    relative: 1e-9,
    why: "issue 3's single-contact bound; LAMMPS's arithmetic is ported in its order, the engine's roundings \
          differ by ulps x the 1e4 cancellation in the overlap (~1e-12); bpm's acos angles are LAMMPS's own \
          formulas on the same quaternions and at least 2e-3 rad when recorded (2e-16/angle^2 = 5e-11)",
};

/// The mass LAMMPS's generator gives a driven atom (scripts/crosscheck/bondlab_xc/peers/lammps.py).
const DRIVEN_MASS: f64 = 1e23;

/// `lammps_granular` between `materials`, its keys the case's `[law]` keys
/// one to one.
fn granular_law(r: &Reader, materials: [String; 2]) -> Result<ContactLawSpec, String> {
    let text = |k: &str| -> Result<String, String> { Ok(r.str_at(&["law", k])?.to_string()) };
    let num = |k: &str| r.opt_num(&["law", k]);
    Ok(ContactLawSpec::LammpsGranular {
        materials,
        normal: text("normal")?,
        normal_stiffness: num("normal_stiffness")?,
        young: num("young")?,
        poisson: num("poisson")?,
        damping: text("damping")?,
        normal_damping: r.num_at(&["law", "normal_damping"])?,
        tangential: text("tangential")?,
        tangential_stiffness: num("tangential_stiffness")?,
        tangential_damping: r.num_at(&["law", "tangential_damping"])?,
        friction: r.num_at(&["law", "friction"])?,
        rolling: text("rolling")?,
        rolling_stiffness: num("rolling_stiffness")?,
        rolling_damping: num("rolling_damping")?,
        rolling_friction: num("rolling_friction")?,
        twisting: text("twisting")?,
        twisting_stiffness: num("twisting_stiffness")?,
        twisting_damping: num("twisting_damping")?,
        twisting_friction: num("twisting_friction")?,
        limit_damping: r.bool_at(&["law", "limit_damping"])?,
    })
}

/// A classic pair style (`lammps_gran_hooke`, `lammps_gran_hooke_history`,
/// `lammps_gran_hertz_history`) between `materials`, its keys the case's
/// `[law]` keys one to one (the pair style's argument list).
fn classic_law(r: &Reader, law: &str, materials: [String; 2]) -> Result<ContactLawSpec, String> {
    let num = |k: &str| r.num_at(&["law", k]);
    let opt = |k: &str| r.opt_num(&["law", k]);
    let spec = ClassicSpec {
        materials,
        kn: num("kn")?,
        kt: opt("kt")?,
        gamma_n: num("gamma_n")?,
        gamma_t: opt("gamma_t")?,
        xmu: num("xmu")?,
        dampflag: r.int_at(&["law", "dampflag"])?,
        limit_damping: r.bool_at(&["law", "limit_damping"])?,
    };
    Ok(match law {
        "lammps_gran_hooke" => ContactLawSpec::LammpsGranHooke(spec),
        "lammps_gran_hooke_history" => ContactLawSpec::LammpsGranHookeHistory(spec),
        _ => ContactLawSpec::LammpsGranHertzHistory(spec),
    })
}

/// `lammps_bpm_rotational` between `materials`, its keys the case's
/// `[law]` keys one to one.
fn bpm_law(r: &Reader, materials: [String; 2]) -> Result<BondLawSpec, String> {
    let num = |k: &str| r.num_at(&["law", k]);
    Ok(BondLawSpec::LammpsBpmRotational {
        materials,
        kr: num("kr")?,
        ks: num("ks")?,
        kt: num("kt")?,
        kb: num("kb")?,
        fcr: num("fcr")?,
        fcs: num("fcs")?,
        tct: num("tct")?,
        tcb: num("tcb")?,
        gamma_n: num("gamma_n")?,
        gamma_s: num("gamma_s")?,
        gamma_r: num("gamma_r")?,
        gamma_t: num("gamma_t")?,
        smooth: r.bool_at(&["law", "smooth"])?,
        normalize: r.bool_at(&["law", "normalize"])?,
        // The case format has no `break`: LAMMPS's default, yes.
        breaks: true,
        overlay_pair: false,
    })
}

/// The parts of a LAMMPS case's scene that do not depend on the law: the
/// `[simulation]` table, materials and particles (the head), the motions,
/// and the material pairs.
struct Frame {
    scene: Scene,
    pairs: Vec<(usize, usize)>,
    steps: u64,
    every: u64,
}

fn frame(case: &Case, orientation_update: OrientationUpdateSpec) -> Result<Frame, String> {
    let r = case.reader();
    let dt = r.num_at(&["simulation", "dt"])?;
    let steps = r.total_steps()?;
    let every = r.every()?;
    if r.vec3_at(&["simulation", "gravity"])? != [0.0; 3] {
        return Err(r.bad("simulation.gravity", "zero for LAMMPS (the generator has no gravity)"));
    }
    if r.num_at(&["simulation", "local_damping"])? != 0.0 {
        return Err(r.bad("simulation.local_damping", "0 for LAMMPS (it has no local damping)"));
    }
    let phases = r.phases()?;
    // Every phase is a LAMMPS `run`: a set-up at its first step.
    let mut starts = Vec::new();
    let mut start = 0;
    for (k, ph) in phases.iter().enumerate() {
        if r.continues_run(k, ph)? {
            return Err(r.bad(
                &format!("phase[{k}].continue_run"),
                "absent for LAMMPS (every phase is a run)",
            ));
        }
        starts.push(start);
        start += r.phase_steps(k, ph)?;
    }
    let mut scene = empty_scene(SimulationSpec {
        steps: Some(steps),
        time_step: TimeStepSpec::Fixed(dt),
        allow_supercritical: true,
        integrator: IntegratorSpec::VelocityVerlet,
        // fix nve/bpm/sphere (bpm/rotational, which tracks orientations) or fix nve/sphere
        kick_arithmetic: match orientation_update {
            OrientationUpdateSpec::Richardson => KickArithmeticSpec::LammpsBpmSphere,
            OrientationUpdateSpec::Exact => KickArithmeticSpec::LammpsSphere,
        },
        setup_at_steps: starts,
        orientation_update,
        ..SimulationSpec::default()
    });
    let (material_of, densities) = materials_by_density(&r)?;
    scene.material = material_specs(&densities);
    scene.particle = particle_specs(&r, &material_of, |i| {
        Ok(([0.0; 3], r.phase_vector(0, &phases[0], "angular_velocity", i)?))
    })?;
    // LAMMPS's driven atoms: mass 1e23, velocities set at each run; or
    // placed by fix move linear (held, neither kicked nor spun up).
    scene.motion = match drive_placement(&r)? {
        None => motion_specs(&r, dt, Some(DRIVEN_MASS), None)?,
        placement => motion_specs(&r, dt, None, placement)?,
    };
    Ok(Frame {
        scene,
        pairs: material_pairs(densities.len()),
        steps,
        every,
    })
}

/// `[bonds]` listing the case's bonded pairs.
fn bonds_spec(r: &Reader) -> Result<crate::scene::BondsSpec, String> {
    let listed = r.array_at(&["bonds", "pairs"])?;
    let mut pairs = Vec::new();
    for (k, p) in listed.iter().enumerate() {
        let p = p
            .as_array()
            .filter(|p| p.len() == 2)
            .and_then(|p| Some([id(&p[0])?, id(&p[1])?]))
            .ok_or_else(|| r.bad(&format!("bonds.pairs[{k}]"), "a pair of particle ids"))?;
        pairs.push(p);
    }
    Ok(listed_bonds(pairs))
}

/// A particle id of the case.
fn id(v: &toml::Value) -> Option<u32> {
    v.as_integer().and_then(|i| u32::try_from(i).ok())
}

pub(super) fn scene(case: &Case) -> Result<Replay, String> {
    let r = case.reader();
    let bpm = case.law == "lammps_bpm_rotational";
    let Frame {
        mut scene,
        pairs,
        steps,
        every,
    } = frame(
        case,
        if bpm {
            OrientationUpdateSpec::Richardson
        } else {
            OrientationUpdateSpec::Exact
        },
    )?;
    if bpm {
        for &(a, b) in &pairs {
            scene.bond_law.push(bpm_law(&r, material_pair(a, b))?);
            scene
                .contact_law
                .push(match r.opt_num(&["law", "contact_hooke_stiffness"])? {
                    None => ContactLawSpec::None {
                        materials: material_pair(a, b),
                    },
                    Some(k) => ContactLawSpec::LammpsGranular {
                        materials: material_pair(a, b),
                        normal: "hooke".into(),
                        normal_stiffness: Some(k),
                        young: None,
                        poisson: None,
                        damping: "velocity".into(),
                        normal_damping: 0.0,
                        tangential: "linear_nohistory".into(),
                        tangential_stiffness: None,
                        tangential_damping: 0.0,
                        friction: 0.0,
                        rolling: "none".into(),
                        rolling_stiffness: None,
                        rolling_damping: None,
                        rolling_friction: None,
                        twisting: "none".into(),
                        twisting_stiffness: None,
                        twisting_damping: None,
                        twisting_friction: None,
                        limit_damping: false,
                    },
                });
        }
        scene.bonds = bonds_spec(&r)?;
        // bondlab's list is sorted by pair; the generator creates the bonds
        // in the listed order, which must be the same for the mirror of
        // LAMMPS's bond arrays to start as LAMMPS's.
        if scene.bonds.pairs.windows(2).any(|w| w[0] >= w[1]) || scene.bonds.pairs.iter().any(|p| p[0] >= p[1]) {
            return Err(r.bad(
                "bonds.pairs",
                "sorted, each pair [a, b] with a < b (LAMMPS's bond arrays are mirrored in the listed order)",
            ));
        }
        scene.simulation.bond_sum_order = BondSumOrderSpec::Lammps;
    } else if case.law.starts_with("lammps_gran_") {
        for &(a, b) in &pairs {
            scene.contact_law.push(classic_law(&r, &case.law, material_pair(a, b))?);
        }
    } else {
        for &(a, b) in &pairs {
            scene.contact_law.push(granular_law(&r, material_pair(a, b))?);
        }
    }
    scene.periodic = super::periodic_spec(&r)?;
    Ok(Replay {
        scene,
        steps,
        compare_until: steps,
        every,
        tolerance: SINGLE_CONTACT,
    })
}

/// Which of bpm/rotational's two rotational stiffnesses fixes the parallel
/// bond's radius: the disk has J = 2 I, so it matches Kt = ks J and
/// Kb = kn I together only when Kt/Ks = 2 Kb/Kr, which the cases' values
/// (Kt/Ks = 7.5e-5 m^2, 2 Kb/Kr = 1e-4 m^2) are not.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BpmFit {
    /// R_b^2 = 4 Kb / Kr: Kr, Ks and Kb exact (Kt becomes Ks R_b^2 / 2).
    Bending,
    /// R_b^2 = 2 Kt / Ks: Kr, Ks and Kt exact (Kb becomes Kr R_b^2 / 4).
    Twisting,
}

/// Why the native replay's tolerance is what [`scene_native`] computes.
const NATIVE_WHY: &str = "the parallel bond sums exact rotation increments where LAMMPS integrates the \
    orientations by Richardson's update, whose angle error per step is (w dt)^3/24: relative to the angle turned, \
    (w dt)^2/24 (measured: 1.25e-7 in the twisting case, 1.67e-7 in the bending one, at w dt = 2e-3); the bound is \
    twice that at the case's largest spin, (w_max dt)^2/12, and at least 1e-9. Stretch and twist along the bond's \
    fixed axis have no other difference; the bending moment none to this order either";
/// A LAMMPS bpm/rotational case with bondlab's native `parallel_bond` in
/// place of the LAMMPS law, under the mapping Kr = kn A, Ks = ks A,
/// Kt = ks J, Kb = kn I (A = pi R_b^2, I = A R_b^2 / 4, J = 2 I) with R_b
/// from `fit`, `normal_update = "absolute"` (Fr = Kr (d - d_0) as LAMMPS's),
/// and strengths out of reach (elastic cases only). Everything else is the
/// mirror's (`scene`), but the orientations, which the parallel bond does
/// not read.
pub(super) fn scene_native(case: &Case, fit: BpmFit) -> Result<Replay, String> {
    let r = case.reader();
    for k in ["gamma_n", "gamma_s", "gamma_r", "gamma_t"] {
        if r.num_at(&["law", k])? != 0.0 {
            return Err(r.bad(&format!("law.{k}"), "0: the native mapping is of the elastic response"));
        }
    }
    for k in ["smooth", "normalize"] {
        if r.bool_at(&["law", k])? {
            return Err(r.bad(
                &format!("law.{k}"),
                "false: the native mapping is of the elastic response",
            ));
        }
    }
    if r.get(&["law", "contact_hooke_stiffness"]).is_some() {
        return Err(r.bad(
            "law.contact_hooke_stiffness",
            "absent: the native mapping is of the intact bond",
        ));
    }
    let (kr, ks, kt, kb) = (
        r.num_at(&["law", "kr"])?,
        r.num_at(&["law", "ks"])?,
        r.num_at(&["law", "kt"])?,
        r.num_at(&["law", "kb"])?,
    );
    let radius = |i: usize| -> Result<f64, String> {
        r.particles()?
            .get(i)
            .and_then(|p| p.get("radius"))
            .and_then(|v| v.as_float())
            .ok_or_else(|| r.bad(&format!("particle[{i}].radius"), "a number"))
    };
    let (ra, rb) = (radius(0)?, radius(1)?);
    let rb2 = match fit {
        BpmFit::Bending => 4.0 * kb / kr,
        BpmFit::Twisting => 2.0 * kt / ks,
    };
    let area = std::f64::consts::PI * rb2;
    let kn = kr / area;
    let modulus = kn * (ra + rb);
    let ratio = kr / ks;
    let lambda = rb2.sqrt() / ra.min(rb);
    let dt = r.num_at(&["simulation", "dt"])?;
    let mut spin: f64 = 0.0;
    for (k, ph) in r.phases()?.iter().enumerate() {
        for i in 0..r.particles()?.len() {
            let w = r.phase_vector(k, ph, "angular_velocity", i)?;
            spin = spin.max((w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt());
        }
    }
    let tolerance = Tolerance {
        relative: ((spin * dt).powi(2) / 12.0).max(1e-9),
        why: NATIVE_WHY,
    };
    let Frame {
        mut scene,
        pairs,
        steps,
        every,
    } = frame(case, OrientationUpdateSpec::Exact)?;
    for &(a, b) in &pairs {
        scene.bond_law.push(BondLawSpec::ParallelBond {
            materials: material_pair(a, b),
            modulus,
            stiffness_ratio: ratio,
            radius_multiplier: lambda,
            normal_update: NormalUpdateSpec::Absolute,
            tensile_strength: StrengthSpec::Value(1e30),
            shear_strength: StrengthSpec::Value(1e30),
        });
        scene.contact_law.push(ContactLawSpec::None {
            materials: material_pair(a, b),
        });
    }
    scene.bonds = bonds_spec(&r)?;
    scene.periodic = super::periodic_spec(&r)?;
    Ok(Replay {
        scene,
        steps,
        compare_until: steps,
        every,
        tolerance,
    })
}
