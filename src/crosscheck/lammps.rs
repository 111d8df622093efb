//! LAMMPS cases (`lammps_granular`, `lammps_bpm_rotational`) as bondlab
//! scenes.
//!
//! What is mirrored, and how (`docs/peers/lammps.md`):
//! - the particles as given; a driven particle follows a motion segment per
//!   phase at the phase's velocity and spin (LAMMPS sets them with `set atom`
//!   on atoms of mass 1e23, whose kicks then change nothing but ~1e-27 in
//!   components set to 0: bondlab holds them exactly);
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

/// The mass LAMMPS's generator gives a driven atom (scripts/crosscheck/peer_lammps.py).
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

pub(super) fn scene(case: &Case) -> Result<Replay, String> {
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
    let bpm = case.law == "lammps_bpm_rotational";
    let mut s = format!(
        "[simulation]\nsteps = {steps}\ntime_step = {dt:e}\nallow_supercritical = true\n\
         integrator = \"velocity_verlet\"\nsetup_at_steps = [{}]\norientation_update = \"{}\"\n",
        starts.join(", "),
        if bpm { "richardson" } else { "exact" }
    );
    let (material_of, densities) = materials_by_density(&r)?;
    for (k, rho) in densities.iter().enumerate() {
        s += &format!("\n[[material]]\nname = \"m{k}\"\ndensity = {rho:e}\n");
    }
    s += &particle_blocks(&r, &material_of, |i| {
        r.phase_vector(0, &phases[0], "angular_velocity", i)
    })?;
    let pairs = material_pairs(densities.len());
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
        s += &format!("\n[bonds]\ncreate = \"listed\"\npairs = [{}]\n", list.join(", "));
    } else {
        let law = pass_through(&r, &GRANULAR_KEYS)?;
        for (a, b) in &pairs {
            s += &format!("\n[[contact_law]]\nmaterials = [\"m{a}\", \"m{b}\"]\nlaw = \"lammps_granular\"\n{law}");
        }
    }
    // LAMMPS's driven atoms: mass 1e23, velocities set at each run.
    s += &motion_blocks(&r, dt, &format!("mass = {DRIVEN_MASS:e}\n"))?;
    Ok(Replay {
        scene: s,
        steps,
        every,
        tolerance: SINGLE_CONTACT,
    })
}
