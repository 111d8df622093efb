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
    Case, Replay, Tolerance, drive_placement, empty_scene, material_pair, material_pairs, material_specs,
    materials_by_density, motion_specs, particle_specs, run_starts,
};
use crate::scene::{ContactLawSpec, IntegratorSpec, RollingSpec, SimulationSpec, TimeStepSpec};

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
    let cohesion_energy_density = match r.str_at(&["law", "cohesion"])? {
        "sjkr" => r.num_at(&["law", "cohesion_energy_density"])?,
        "off" => 0.0,
        other => {
            return Err(r.bad(
                "law.cohesion",
                &format!("\"sjkr\" or \"off\" (bondlab does not mirror {other})"),
            ));
        }
    };
    let (rolling, rolling_friction) = match r.str_at(&["law", "rolling"])? {
        "off" => (RollingSpec::None, 0.0),
        "epsd2" => (RollingSpec::Epsd2, r.num_at(&["law", "rolling_friction"])?),
        "cdt" => (RollingSpec::Cdt, r.num_at(&["law", "rolling_friction"])?),
        other => {
            return Err(r.bad(
                "law.rolling",
                &format!("\"off\", \"epsd2\" or \"cdt\" (bondlab does not mirror {other})"),
            ));
        }
    };
    let switch = |key: &str| r.bool_at(&["law", key]);
    let (limit_force, tangential_damping, kt_to_kn) = (
        switch("limit_force")?,
        switch("tangential_damping")?,
        if case.law == "liggghts_hooke" {
            switch("kt_to_kn")?
        } else {
            false
        },
    );
    for unmirrored in ["torsion_torque", "tangential_reduce"] {
        if r.bool_at(&["law", unmirrored])? {
            return Err(r.bad(&format!("law.{unmirrored}"), "false: bondlab does not mirror it"));
        }
    }
    let gravity = r.vec3_at(&["simulation", "gravity"])?;
    if r.num_at(&["simulation", "local_damping"])? != 0.0 {
        return Err(r.bad("simulation.local_damping", "0 for LIGGGHTS (it has no local damping)"));
    }
    // The generators apply gravity to the free atoms only (`fix gravity` on
    // the group `free`): a driven atom's recorded force is its contacts'.
    let mut scene = empty_scene(SimulationSpec {
        steps: Some(steps),
        time_step: TimeStepSpec::Fixed(dt),
        allow_supercritical: true,
        integrator: IntegratorSpec::VelocityVerlet,
        skin: Some(r.num_at(&["law", "neighbor_skin"])?),
        rebuild_at_steps: run_starts(&r)?,
        gravity,
        gravity_on_fixed_dofs: false,
        ..SimulationSpec::default()
    });
    let (material_of, densities) = materials_by_density(&r)?;
    scene.material = material_specs(&densities);
    // LIGGGHTS sets a driven atom's spin before each run, so the set-up
    // forces of step 0 already see the first phase's spin (its velocity
    // comes from `fix move`, only from step 1).
    let phases = r.phases()?;
    scene.particle = particle_specs(&r, &material_of, |i| {
        Ok(([0.0; 3], r.phase_vector(0, &phases[0], "angular_velocity", i)?))
    })?;
    let (young, poisson, restitution, friction) = (
        r.num_at(&["law", "young"])?,
        r.num_at(&["law", "poisson"])?,
        r.num_at(&["law", "restitution"])?,
        r.num_at(&["law", "friction"])?,
    );
    let law = |materials: [String; 2]| -> Result<ContactLawSpec, String> {
        Ok(match case.law.as_str() {
            "liggghts_hooke" => ContactLawSpec::LiggghtsHooke {
                materials,
                young,
                poisson,
                restitution,
                friction,
                characteristic_velocity: r.num_at(&["law", "characteristic_velocity"])?,
                cohesion_energy_density,
                rolling,
                rolling_friction,
                limit_force,
                tangential_damping,
                kt_to_kn,
            },
            _ => {
                if r.get(&["law", "kt_to_kn"]).is_some() {
                    return Err(r.bad("law.kt_to_kn", "absent: it is liggghts_hooke's"));
                }
                ContactLawSpec::LiggghtsHertz {
                    materials,
                    young,
                    poisson,
                    restitution,
                    friction,
                    cohesion_energy_density,
                    rolling,
                    rolling_friction,
                    limit_force,
                    tangential_damping,
                }
            }
        })
    };
    for (a, b) in material_pairs(densities.len()) {
        scene.contact_law.push(law(material_pair(a, b))?);
    }
    scene.motion = motion_specs(&r, dt, None, drive_placement(&r)?)?;
    scene.periodic = super::periodic_spec(&r)?;
    Ok(Replay {
        scene,
        steps,
        compare_until: steps,
        every,
        tolerance: SINGLE_CONTACT,
    })
}
