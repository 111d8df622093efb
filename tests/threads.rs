//! Results are bit for bit the same on any number of threads, on a scene
//! large enough that every parallel pass of the step runs in parallel: the
//! pair, bond and wall loops, the loads added by particle ranges with
//! Verlet's second half kick in the same pass, the first kick, prescribed
//! motion and drift in one pass, and the particle check.

use bondlab::engine::Simulation;

/// A bonded hcp block of 2,304 spheres on a floor wall, against a side
/// wall, under three unbonded layers whose top one is driven down into it,
/// so frictional contacts, bonds and walls all carry load (2,736 spheres:
/// more than two ranges of particles and several chunks of pairs).
fn scene(integrator: &str, strength: f64) -> String {
    format!(
        r#"
[simulation]
steps = 1
time_step = "auto"
safety_factor = 0.5
skin = 2e-5
integrator = "{integrator}"
gravity = [0.0, 0.0, -9.81]
local_damping = 0.3

[[material]]
name = "rock"
density = 2600.0

[[lattice]]
kind = "hexagonal_close_packed"
origin = [0.0, 0.0, 0.0]
count = [12, 12, 16]
radius = 1e-3
material = "rock"

# Three more layers 2 um above the block: not bonded (the gap is above
# the tolerance), but neighbours within the skin.
[[lattice]]
kind = "hexagonal_close_packed"
origin = [0.0, 0.0, 0.026129890589687]
count = [12, 12, 3]
radius = 1e-3
material = "rock"

[[contact_law]]
law = "linear"
materials = ["rock", "rock"]
modulus = 1e9
stiffness_ratio = 2.5
friction = 0.5

[[bond_law]]
law = "ding_zhang"
materials = ["rock", "rock"]
modulus = 1e9
stiffness_ratio = 2.5
tensile_strength = {strength}
cohesion = {cohesion}
friction_angle_deg = 30.0
beta_n = 0.5
beta_s = 0.5

[bonds]
create = "gap"
gap_tolerance = 1e-8

[[wall]]
name = "floor"
point = [0.0, 0.0, -1.0e-3]
normal = [0.0, 0.0, 1.0]
material = "rock"

[[wall]]
name = "side"
point = [-1.0e-3, 0.0, 0.0]
normal = [1.0, 0.0, 0.0]
material = "rock"

[[motion]]
select = {{ min = [-1.0, -1.0, 0.0293], max = [1.0, 1.0, 0.0294] }}
segments = [{{ velocity = [0.0, 0.0, -2.0] }}]
"#,
        cohesion = 2.0 * strength
    )
}

/// Every bit of the particles' state and loads, and of the walls' forces.
fn state_bits(sim: &Simulation) -> Vec<u64> {
    let p = &sim.particles;
    let mut bits = Vec::new();
    for i in 0..p.len() {
        for v in [
            p.position[i],
            p.velocity[i],
            p.angular_velocity[i],
            p.force[i],
            p.torque[i],
        ] {
            bits.extend(v.iter().map(|c| c.to_bits()));
        }
        bits.extend(p.orientation[i].coords.iter().map(|c| c.to_bits()));
    }
    for w in &sim.walls {
        bits.extend(w.force.iter().map(|c| c.to_bits()));
    }
    bits
}

/// Runs the scene for `steps` on `threads` threads (the stepping thread in
/// the pool, as the binary runs it): the state's bits, the broken bonds,
/// and whether the loads were summed by particle ranges.
fn run(toml: &str, threads: usize, steps: usize) -> (Vec<u64>, usize, bool) {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let mut b = bondlab::scene::Scene::parse(toml).unwrap().build(false).unwrap();
        assert!(b.sim.particles.len() > 2048, "{} particles", b.sim.particles.len());
        for _ in 0..steps {
            b.sim.advance().unwrap();
        }
        // Every kind of load is in play.
        assert!(
            b.sim.active_contact_count() > 100,
            "{} contacts",
            b.sim.active_contact_count()
        );
        assert!(
            b.sim.walls.iter().all(|w| w.force.norm() > 0.0),
            "a wall carries nothing"
        );
        (state_bits(&b.sim), b.sim.broken_bonds, b.sim.loads_summed_by_range())
    })
}

fn same_on_one_two_and_three_threads(integrator: &str, strength: f64, want_breaks: bool) {
    let toml = scene(integrator, strength);
    let (one, broken, by_range_one) = run(&toml, 1, 150);
    assert!(!by_range_one, "one thread keeps the serial sums");
    assert_eq!(broken > 0, want_breaks, "{broken} bonds broke");
    for threads in [2, 3] {
        let (many, broken_many, by_range) = run(&toml, threads, 150);
        assert!(by_range, "{threads} threads sum the loads by particle ranges");
        assert_eq!(broken_many, broken, "{threads} threads");
        let first = one.iter().zip(&many).position(|(a, b)| a != b);
        assert_eq!(first, None, "{threads} threads differ from one at value {first:?}");
    }
}

#[test]
fn verlet_results_are_bit_identical_on_one_two_and_three_threads() {
    same_on_one_two_and_three_threads("velocity_verlet", 5e9, false);
}

#[test]
fn leapfrog_results_are_bit_identical_on_one_two_and_three_threads() {
    same_on_one_two_and_three_threads("leapfrog", 5e9, false);
}

#[test]
fn results_with_breaking_bonds_are_bit_identical_on_one_two_and_three_threads() {
    same_on_one_two_and_three_threads("velocity_verlet", 2e5, true);
}
