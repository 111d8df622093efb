//! LIGGGHTS cases (`liggghts_hooke`, `liggghts_hertz`) as bondlab scenes.
//!
//! What is mirrored, and how: the particles as given; each phase a motion
//! segment of its steps x dt for every driven particle (LIGGGHTS drives
//! them with `fix move variable`, x += v dt, as bondlab's prescribed motion
//! does, or with `fix move linear` for each run, x = x0 + v (n - n0) dt,
//! placed so: `[simulation] drive`);
//! velocity Verlet as `nve/sphere`; LIGGGHTS's neighbour skin; a neighbour
//! rebuild at the start of every phase that is a new LIGGGHTS `run` (its
//! set-up drops the history of pairs that are apart then); the law's
//! parameters and switches one to one.

use super::{
    Case, Replay, Tolerance, drive_placement, material_pairs, materials_by_density, motion_blocks, particle_blocks,
    run_starts, v3,
};

/// 1e-9 is the tolerance for single-contact histories. LIGGGHTS's
/// arithmetic is mirrored in formula and order but not operation by
/// operation (the mass is density 4/3 pi r^3 here, 4 pi/3 r r r rho there;
/// the tangential velocity is formed from the contact-point velocities
/// rather than component by component), so agreement is to a few ulps of
/// the largest term, amplified at most by the overlap being a difference of
/// centre distance and radii (about 1e-2 m against 1e-6 m: a factor 1e4):
/// ~1e-12, well inside 1e-9.
const SINGLE_CONTACT: Tolerance = Tolerance {
    relative: 1e-9,
    why: "issue 3's single-contact bound; the arithmetic agrees to ~1e-12 (ulps x the 1e4 cancellation in the overlap)",
};

pub(super) fn scene(case: &Case) -> Result<Replay, String> {
    let r = case.reader();
    let dt = r.num_at(&["simulation", "dt"])?;
    let steps = r.total_steps()?;
    let every = r.every()?;
    let cohesion = match r.opt_str(&["law", "cohesion"])? {
        Some("sjkr") => r.num_at(&["law", "cohesion_energy_density"])?,
        None => 0.0,
        Some(other) => {
            return Err(r.bad(
                "law.cohesion",
                &format!("\"sjkr\" or absent (bondlab does not mirror {other})"),
            ));
        }
    };
    let mut options = String::new();
    if let Some(model) = r.opt_str(&["law", "rolling"])? {
        options += &format!(
            "rolling = \"{model}\"\nrolling_friction = {:e}\n",
            r.num_at(&["law", "rolling_friction"])?
        );
    }
    for switch in ["limit_force", "tangential_damping", "kt_to_kn"] {
        if let Some(on) = r.opt_bool(&["law", switch])? {
            options += &format!("{switch} = {on}\n");
        }
    }
    for unmirrored in ["torsion_torque", "tangential_reduce"] {
        if r.get(&["law", unmirrored]).is_some() {
            return Err(r.bad(&format!("law.{unmirrored}"), "absent: bondlab does not mirror it"));
        }
    }
    let gravity = match r.get(&["simulation", "gravity"]) {
        Some(g) => r.vec3("simulation.gravity", g)?,
        None => [0.0; 3],
    };
    if r.opt_num(&["simulation", "local_damping"])?.unwrap_or(0.0) != 0.0 {
        return Err(r.bad("simulation.local_damping", "0 for LIGGGHTS (it has no local damping)"));
    }
    // The generators apply gravity to the free atoms only (`fix gravity` on
    // the group `free`): a driven atom's recorded force is its contacts'.
    let rebuilds: Vec<String> = run_starts(&r)?.iter().map(u64::to_string).collect();
    let mut s = format!(
        "[simulation]\nsteps = {steps}\ntime_step = {dt:e}\nallow_supercritical = true\n\
         integrator = \"velocity_verlet\"\nskin = {skin:e}\nrebuild_at_steps = [{}]\ngravity = {}\n\
         gravity_on_fixed_dofs = false\n",
        rebuilds.join(", "),
        v3(gravity),
        skin = r.num_at(&["law", "neighbor_skin"])?
    );
    let (material_of, densities) = materials_by_density(&r)?;
    for (k, rho) in densities.iter().enumerate() {
        s += &format!("\n[[material]]\nname = \"m{k}\"\ndensity = {rho:e}\n");
    }
    // LIGGGHTS sets a driven atom's spin before each run, so the set-up
    // forces of step 0 already see the first phase's spin (its velocity
    // comes from `fix move`, only from step 1).
    let phases = r.phases()?;
    s += &particle_blocks(&r, &material_of, |i| {
        Ok(([0.0; 3], r.phase_vector(0, &phases[0], "angular_velocity", i)?))
    })?;
    let family = case.law.as_str();
    let mut law = format!(
        "law = \"{family}\"\nyoung = {:e}\npoisson = {:e}\nrestitution = {:e}\nfriction = {:e}\n\
         cohesion_energy_density = {cohesion:e}\n{options}",
        r.num_at(&["law", "young"])?,
        r.num_at(&["law", "poisson"])?,
        r.num_at(&["law", "restitution"])?,
        r.num_at(&["law", "friction"])?,
    );
    if family == "liggghts_hooke" {
        law += &format!(
            "characteristic_velocity = {:e}\n",
            r.num_at(&["law", "characteristic_velocity"])?
        );
    }
    for (a, b) in material_pairs(densities.len()) {
        s += &format!("\n[[contact_law]]\nmaterials = [\"m{a}\", \"m{b}\"]\n{law}");
    }
    s += &motion_blocks(&r, dt, drive_placement(&r)?)?;
    Ok(Replay {
        scene: s,
        steps,
        compare_until: steps,
        every,
        tolerance: SINGLE_CONTACT,
    })
}
