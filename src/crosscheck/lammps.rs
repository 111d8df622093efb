//! LAMMPS cases (`lammps_granular`, `lammps_bpm_rotational`) as bondlab
//! scenes.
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
//!   bond holds and at the step it breaks (`overlay_pair = false`).

use super::case::Reader;
use super::{Case, Replay, Tolerance, material_pairs, materials_by_density, motion_blocks, particle_blocks};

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

/// The case's `[law]` keys that pass to bondlab's `lammps_granular` as they are.
const GRANULAR_KEYS: [&str; 19] = [
    "normal",
    "normal_stiffness",
    "young",
    "poisson",
    "damping",
    "normal_damping",
    "tangential",
    "tangential_stiffness",
    "tangential_damping",
    "friction",
    "rolling",
    "rolling_stiffness",
    "rolling_damping",
    "rolling_friction",
    "twisting",
    "twisting_stiffness",
    "twisting_damping",
    "twisting_friction",
    "limit_damping",
];

/// The case's `[law]` keys that pass to bondlab's `lammps_bpm_rotational`.
const BPM_KEYS: [&str; 13] = [
    "kr",
    "ks",
    "kt",
    "kb",
    "fcr",
    "fcs",
    "tct",
    "tcb",
    "gamma_n",
    "gamma_s",
    "gamma_r",
    "gamma_t",
    "normalize",
];

/// `key = value` lines for the keys of `[law]` that are given, in TOML.
fn pass_through(r: &Reader, keys: &[&str]) -> Result<String, String> {
    let mut s = String::new();
    for k in keys {
        let Some(v) = r.get(&["law", k]) else { continue };
        let text = match v {
            toml::Value::String(x) => format!("{x:?}"),
            toml::Value::Float(x) => format!("{x:e}"),
            toml::Value::Integer(x) => format!("{:e}", *x as f64),
            toml::Value::Boolean(b) => b.to_string(),
            _ => return Err(r.bad(&format!("law.{k}"), "a string, number or boolean")),
        };
        s += &format!("{k} = {text}\n");
    }
    Ok(s)
}

/// The parts of a LAMMPS case's scene that do not depend on the law: the
/// `[simulation]` table, materials and particles (the head), the motions,
/// and the material pairs.
struct Frame {
    head: String,
    motions: String,
    pairs: Vec<(usize, usize)>,
    steps: u64,
    every: u64,
}

fn frame(case: &Case, orientation_update: &str) -> Result<Frame, String> {
    let r = case.reader();
    let dt = r.num_at(&["simulation", "dt"])?;
    let steps = r.total_steps()?;
    let every = r.every()?;
    if let Some(g) = r.get(&["simulation", "gravity"])
        && r.vec3("simulation.gravity", g)? != [0.0; 3]
    {
        return Err(r.bad("simulation.gravity", "zero for LAMMPS (the generator has no gravity)"));
    }
    if r.opt_num(&["simulation", "local_damping"])?.unwrap_or(0.0) != 0.0 {
        return Err(r.bad("simulation.local_damping", "0 for LAMMPS (it has no local damping)"));
    }
    let phases = r.phases()?;
    // Every phase is a LAMMPS `run`: a set-up at its first step.
    let mut starts = Vec::new();
    let mut start = 0;
    for (k, ph) in phases.iter().enumerate() {
        if ph.get("continue_run").and_then(|c| c.as_bool()).unwrap_or(false) {
            return Err(r.bad(
                &format!("phase[{k}].continue_run"),
                "absent for LAMMPS (every phase is a run)",
            ));
        }
        starts.push(start.to_string());
        start += r.phase_steps(k, ph)?;
    }
    let mut head = format!(
        "[simulation]\nsteps = {steps}\ntime_step = {dt:e}\nallow_supercritical = true\n\
         integrator = \"velocity_verlet\"\nkick_arithmetic = \"{}\"\nsetup_at_steps = [{}]\n\
         orientation_update = \"{orientation_update}\"\n",
        // fix nve/bpm/sphere (bpm/rotational, which tracks orientations) or fix nve/sphere
        if orientation_update == "richardson" {
            "lammps_bpm_sphere"
        } else {
            "lammps_sphere"
        },
        starts.join(", "),
    );
    let (material_of, densities) = materials_by_density(&r)?;
    for (k, rho) in densities.iter().enumerate() {
        head += &format!("\n[[material]]\nname = \"m{k}\"\ndensity = {rho:e}\n");
    }
    head += &particle_blocks(&r, &material_of, |i| {
        Ok(([0.0; 3], r.phase_vector(0, &phases[0], "angular_velocity", i)?))
    })?;
    // LAMMPS's driven atoms: mass 1e23, velocities set at each run.
    let motions = motion_blocks(&r, dt, &format!("mass = {DRIVEN_MASS:e}\n"))?;
    Ok(Frame {
        head,
        motions,
        pairs: material_pairs(densities.len()),
        steps,
        every,
    })
}

/// `[bonds]` listing the case's bonded pairs.
fn bonds_block(r: &Reader) -> Result<String, String> {
    let listed = r.array_at(&["bonds", "pairs"])?;
    let mut list = Vec::new();
    for (k, p) in listed.iter().enumerate() {
        let p = p
            .as_array()
            .filter(|p| p.len() == 2)
            .and_then(|p| Some((p[0].as_integer()?, p[1].as_integer()?)))
            .ok_or_else(|| r.bad(&format!("bonds.pairs[{k}]"), "a pair of particle ids"))?;
        list.push(format!("[{}, {}]", p.0, p.1));
    }
    Ok(format!(
        "\n[bonds]\ncreate = \"listed\"\npairs = [{}]\n",
        list.join(", ")
    ))
}

pub(super) fn scene(case: &Case) -> Result<Replay, String> {
    let r = case.reader();
    let bpm = case.law == "lammps_bpm_rotational";
    let Frame {
        head,
        motions,
        pairs,
        steps,
        every,
    } = frame(case, if bpm { "richardson" } else { "exact" })?;
    let mut s = head;
    if bpm {
        let bond = pass_through(&r, &BPM_KEYS)?;
        // The case format's default is `smooth no`; bondlab's (LAMMPS's) is yes.
        let smooth = r.opt_bool(&["law", "smooth"])?.unwrap_or(false);
        for (a, b) in &pairs {
            s += &format!(
                "\n[[bond_law]]\nmaterials = [\"m{a}\", \"m{b}\"]\nlaw = \"lammps_bpm_rotational\"\n{bond}smooth = {smooth}\n"
            );
            match r.opt_num(&["law", "contact_hooke_stiffness"])? {
                None => s += &format!("\n[[contact_law]]\nmaterials = [\"m{a}\", \"m{b}\"]\nlaw = \"none\"\n"),
                Some(k) => {
                    s += &format!(
                        "\n[[contact_law]]\nmaterials = [\"m{a}\", \"m{b}\"]\nlaw = \"lammps_granular\"\n\
                         normal = \"hooke\"\nnormal_stiffness = {k:e}\ndamping = \"velocity\"\nnormal_damping = 0.0\n\
                         tangential = \"linear_nohistory\"\ntangential_damping = 0.0\nfriction = 0.0\n"
                    )
                }
            }
        }
        s += &bonds_block(&r)?;
    } else {
        let law = pass_through(&r, &GRANULAR_KEYS)?;
        for (a, b) in &pairs {
            s += &format!("\n[[contact_law]]\nmaterials = [\"m{a}\", \"m{b}\"]\nlaw = \"lammps_granular\"\n{law}");
        }
    }
    s += &motions;
    Ok(Replay {
        scene: s,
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
        if r.opt_num(&["law", k])?.unwrap_or(0.0) != 0.0 {
            return Err(r.bad(&format!("law.{k}"), "0: the native mapping is of the elastic response"));
        }
    }
    for k in ["smooth", "normalize"] {
        if r.opt_bool(&["law", k])?.unwrap_or(false) {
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
        head,
        motions,
        pairs,
        steps,
        every,
    } = frame(case, "exact")?;
    let mut s = head;
    for (a, b) in &pairs {
        s += &format!(
            "\n[[bond_law]]\nmaterials = [\"m{a}\", \"m{b}\"]\nlaw = \"parallel_bond\"\nmodulus = {modulus:e}\n\
             stiffness_ratio = {ratio:e}\nradius_multiplier = {lambda:e}\nnormal_update = \"absolute\"\n\
             tensile_strength = 1e30\nshear_strength = 1e30\n\
             \n[[contact_law]]\nmaterials = [\"m{a}\", \"m{b}\"]\nlaw = \"none\"\n"
        );
    }
    s += &bonds_block(&r)?;
    s += &motions;
    Ok(Replay {
        scene: s,
        steps,
        compare_until: steps,
        every,
        tolerance,
    })
}
