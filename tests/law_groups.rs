//! The law groups: the engine runs one loop per law and adds the loads of
//! all groups to the particles in the order of the whole pair list, so how
//! the pairs of a scene are split into groups must not change a bit. And
//! every per-law history must survive a serde round trip, which a
//! checkpoint of the simulation relies on.

use bondlab::engine::Simulation;
use bondlab::groups::{BondGroup, ContactGroup};
use bondlab::laws::*;
use bondlab::scene::Scene;

/// A lattice of two halves (particles 0.. in one, the rest in the other)
/// confined by walls of a third material, with frictional contacts and, with
/// `bonded`, Ding & Zhang bonds. With `split`, each half and the walls have
/// their own material, so the same law (identical parameters) is listed once
/// per pair of materials and the pairs fall into several groups whose pairs
/// interleave in the sorted lists; without, everything is one material.
fn scene(split: bool, bonded: bool) -> String {
    let (a, b, w) = if split { ("a", "b", "w") } else { ("a", "a", "a") };
    let mut mats = vec![a];
    for m in [b, w] {
        if !mats.contains(&m) {
            mats.push(m);
        }
    }
    let mut s = String::from(
        "[simulation]\nsteps = 300\ntime_step = \"auto\"\nsafety_factor = 0.5\n\
         integrator = \"velocity_verlet\"\ngravity = [0.0, 0.0, -9.81]\nlocal_damping = 0.3\n\
         max_initial_overlap = 0.05\n",
    );
    for m in &mats {
        s += &format!("[[material]]\nname = \"{m}\"\ndensity = 2500.0\n");
    }
    // Two blocks side by side, pre-compressed (spacing below the diameter).
    for (x0, m) in [(0.0, a), (5.97e-3, b)] {
        s += &format!(
            "[[lattice]]\nkind = \"simple_cubic\"\norigin = [{x0:e}, 0.0, 0.0]\ncount = [3, 4, 4]\n\
             radius = 1.0e-3\nradius_spread = 0.01\nspacing = 1.99e-3\nseed = 5\nmaterial = \"{m}\"\n"
        );
    }
    for (i, m1) in mats.iter().enumerate() {
        for m2 in &mats[i..] {
            s += &format!(
                "[[contact_law]]\nlaw = \"linear\"\nmaterials = [\"{m1}\", \"{m2}\"]\nmodulus = 1.0e8\n\
                 stiffness_ratio = 2.5\nfriction = 0.5\n"
            );
            if bonded && (!split || (*m1 != w && *m2 != w)) {
                s += &format!(
                    "[[bond_law]]\nlaw = \"ding_zhang\"\nmaterials = [\"{m1}\", \"{m2}\"]\nmodulus = 1.0e8\n\
                     stiffness_ratio = 2.5\nradius_multiplier = 1.0\n\
                     tensile_strength = {{ mean = 2.0e4, std = 0.5e4 }}\ncohesion = {{ mean = 4.0e4, std = 1.0e4 }}\n\
                     friction_angle_deg = 30.0\nbeta_n = 0.4\nbeta_s = 0.4\n"
                );
            }
        }
    }
    if bonded {
        s += "[bonds]\ncreate = \"gap\"\ngap_tolerance = 1.0e-4\nseed = 7\n";
        // Pull the blocks apart so that bonds break.
        s += "[[motion]]\nselect = { min = [-1.0, -1.0, -1.0], max = [0.5e-3, 1.0, 1.0] }\n\
              segments = [{ velocity = [-0.5, 0.0, 0.0] }]\n";
    }
    for (name, point, normal) in [
        ("floor", [0.0, 0.0, -1.0e-3], [0.0, 0.0, 1.0]),
        ("y_lo", [0.0, -0.995e-3, 0.0], [0.0, 1.0, 0.0]),
        ("y_hi", [0.0, 6.965e-3, 0.0], [0.0, -1.0, 0.0]),
    ] {
        s += &format!(
            "[[wall]]\nname = \"{name}\"\npoint = [{:e}, {:e}, {:e}]\nnormal = [{:?}, {:?}, {:?}]\nmaterial = \"{w}\"\n",
            point[0], point[1], point[2], normal[0], normal[1], normal[2]
        );
    }
    s += "[output]\nevery = 1000000\npairs = \"none\"\nparticles = \"none\"\n";
    s
}

fn run(split: bool, bonded: bool) -> Simulation {
    let mut sim = Scene::parse(&scene(split, bonded)).unwrap().build(false).unwrap().sim;
    for _ in 0..300 {
        sim.advance().unwrap();
    }
    sim
}

fn assert_same(one: &Simulation, split: &Simulation) {
    let (p, q) = (&one.particles, &split.particles);
    assert_eq!(p.position, q.position);
    assert_eq!(p.velocity, q.velocity);
    assert_eq!(p.angular_velocity, q.angular_velocity);
    assert_eq!(p.force, q.force);
    assert_eq!(p.torque, q.torque);
    for (w, v) in one.walls.iter().zip(&split.walls) {
        assert_eq!(w.force, v.force);
    }
    assert_eq!(one.energy(), split.energy());
    assert_eq!(one.breaks, split.breaks);
}

#[test]
fn splitting_the_contacts_over_several_law_groups_changes_no_bit() {
    let (one, split) = (run(false, false), run(true, false));
    // The split scene really has several groups, each with pairs.
    let with_pairs = split.contact_groups.iter().filter(|g| !g.is_empty()).count();
    assert!(with_pairs >= 2, "{with_pairs} contact groups with pairs");
    assert_eq!(one.contact_groups.iter().filter(|g| !g.is_empty()).count(), 1);
    assert!(one.active_contact_count() > 20, "the pack is in contact");
    assert_eq!(one.active_contact_count(), split.active_contact_count());
    assert_same(&one, &split);
}

#[test]
fn splitting_the_bonds_over_several_law_groups_changes_no_bit() {
    let (one, split) = (run(false, true), run(true, true));
    assert!(split.bond_groups.len() >= 2 && one.bond_groups.len() == 1);
    assert!(one.bond_count() > 50);
    assert!(!one.breaks.is_empty(), "pulling the blocks apart breaks bonds");
    assert!(one.breaks.len() < one.bond_count(), "and leaves some intact");
    assert_same(&one, &split);
}

/// Serialises and reads back `state`, which must come back equal.
fn round_trip<S: LawState>(state: S) {
    let text = serde_json::to_string(&state).unwrap();
    let back: S = serde_json::from_str(&text).unwrap();
    assert_eq!(back, state, "{text}");
}

#[test]
fn every_law_state_survives_a_serde_round_trip() {
    let v = bondlab::Vec3::new(0.1, -2.5e-3, 7.0);
    round_trip(LinearState { shear_force: v });
    round_trip(LiggghtsState {
        tangential: v,
        rolling: -v,
    });
    round_trip(LammpsGranularState {
        tangential: v,
        rolling: v * 2.0,
        twisting: 0.3,
    });
    round_trip(YadeFrictState { shear_force: v });
    round_trip(JcfpmContactState {
        shear_force: v,
        init_d: 1e-6,
        real: true,
    });
    let mut elastic = BondState::new(2e-3, 1e6, 2e6);
    elastic.shear_force = v;
    elastic.bending_moment = -v;
    elastic.twist_moment = 1.5;
    round_trip(elastic);
    let yade = YadeHistory {
        moment_twist: v,
        offset: 1e-7,
        unp_max: 2e-7,
        flags: YadeFlags {
            real: true,
            fresh: false,
            cohesive: true,
            made_cohesive: true,
            fragile: false,
        },
    };
    round_trip(CohFrictState {
        normal_force: 3.0,
        shear_force: v,
        bending_moment: v,
        tensile_strength: 1.0,
        shear_strength: 2.0,
        yade,
    });
    round_trip(JcfpmBondState {
        normal_force: -1.0,
        shear_force: v,
        yade,
    });
    round_trip(BpmState {
        reference_distance: 2e-3,
        r0_hat: v.normalize(),
    });
}

#[test]
fn a_groups_typed_records_round_trip_with_their_history() {
    // The running pack's contact records, as a checkpoint would write them.
    let sim = run(false, false);
    let contacts = sim.contact_groups[0]
        .as_any()
        .downcast_ref::<ContactGroup<Linear>>()
        .expect("the linear law's group");
    assert!(contacts.pairs.iter().any(|c| c.state.shear_force.norm() > 0.0));
    let text = serde_json::to_string(&contacts.pairs).unwrap();
    let back: Vec<bondlab::groups::Contact<LinearState>> = serde_json::from_str(&text).unwrap();
    assert_eq!(back, contacts.pairs);
    let sim = run(false, true);
    let bonds = sim.bond_groups[0]
        .as_any()
        .downcast_ref::<BondGroup<DingZhang, Linear>>()
        .expect("the Ding & Zhang group with its linear contact");
    assert!(bonds.bonds.iter().any(|b| b.intact && b.bond.shear_force.norm() > 0.0));
    let text = serde_json::to_string(&bonds.bonds).unwrap();
    let back: Vec<bondlab::groups::Bond<BondState, LinearState>> = serde_json::from_str(&text).unwrap();
    assert_eq!(back, bonds.bonds);
}

/// The linear law without its shortcut for pairs apart
/// ([`ContactLaw::INERT_APART`] false): every pair gets the whole
/// kinematics, as before the shortcut.
#[derive(Clone, Debug, PartialEq)]
struct LinearEveryPair(Linear);

impl ContactLaw for LinearEveryPair {
    type State = LinearState;
    const NAME: &'static str = "linear_every_pair";
    const HISTORY: &'static [&'static str] = Linear::HISTORY;
    fn apply(
        &self,
        kin: &bondlab::geometry::PairKinematics,
        yade: &bondlab::geometry::YadeGeometry,
        state: &mut LinearState,
    ) -> Response {
        self.0.apply(kin, yade, state)
    }
    fn report(&self, kin: &bondlab::geometry::PairKinematics, state: &LinearState) -> Response {
        self.0.report(kin, state)
    }
    fn stiffness(&self, kin: &bondlab::geometry::PairKinematics) -> (f64, f64) {
        ContactLaw::stiffness(&self.0, kin)
    }
    fn strain_energy(&self, kin: &bondlab::geometry::PairKinematics, state: &LinearState) -> f64 {
        self.0.strain_energy(kin, state)
    }
}

#[test]
fn skipping_the_kinematics_of_pairs_apart_changes_no_bit() {
    use bondlab::groups::{ContactGroupDyn, StepContext};
    use bondlab::model::Particles;
    // Spheres on a jittered grid with velocities and spins that bring pairs
    // into contact and apart again over the steps.
    let mut p = Particles::default();
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for i in 0..64 {
        let c = bondlab::Vec3::new((i % 4) as f64, ((i / 4) % 4) as f64, (i / 16) as f64) * 2.0e-3;
        let j = bondlab::Vec3::new(rnd(), rnd(), rnd()) * 0.2e-3;
        let id = p.push_sphere(c + j, 1.0e-3 * (1.0 + 0.05 * rnd()), 2500.0, 0);
        p.velocity[id] = bondlab::Vec3::new(rnd(), rnd(), rnd()) * 2.0;
        p.angular_velocity[id] = bondlab::Vec3::new(rnd(), rnd(), rnd()) * 100.0;
    }
    let mut candidates = Vec::new();
    for a in 0..p.len() {
        for b in a + 1..p.len() {
            if (p.position[b] - p.position[a]).norm() < 3.0e-3 {
                candidates.push(bondlab::detect::Candidate {
                    a: a as u32,
                    b: b as u32,
                    law: 0,
                });
            }
        }
    }
    let law = Linear {
        modulus: 1.0e8,
        stiffness_ratio: 2.5,
        friction: 0.5,
    };
    let mut fast = ContactGroup::new(law.clone(), 0);
    let mut full = ContactGroup::new(LinearEveryPair(law), 0);
    fast.rebuild(&candidates, &[], &p, &[], None);
    full.rebuild(&candidates, &[], &p, &[], None);
    let dt = 1.0e-5;
    let (mut touching, mut apart) = (0, 0);
    for step in 0..200 {
        for i in 0..p.len() {
            let v = p.velocity[i];
            p.position[i] += v * dt;
        }
        let ctx = StepContext {
            particles: &p,
            scheme: bondlab::geometry::IncrementGeometry::Current,
            dt,
            advance: step > 0,
            cell: None,
        };
        fast.compute(&ctx);
        full.compute(&ctx);
        assert_eq!(
            format!("{:?}", fast.loads()),
            format!("{:?}", full.loads()),
            "step {step}"
        );
        for (f, g) in fast.pairs.iter().zip(&full.pairs) {
            assert_eq!(format!("{:?}", f.state), format!("{:?}", g.state), "step {step}");
            assert_eq!(
                format!("{:?}", f.old_normal()),
                format!("{:?}", g.old_normal()),
                "step {step}"
            );
        }
        touching += fast.loads().iter().map(Vec::len).sum::<usize>();
        apart += fast.pairs.iter().filter(|c| c.apart).count();
    }
    // Both kinds of pair were exercised, and pairs changed between them.
    assert!(touching > 1000 && apart > 1000, "touching {touching}, apart {apart}");
}
