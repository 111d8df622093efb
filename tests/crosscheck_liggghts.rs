//! bondlab's `liggghts_hooke` and `liggghts_hertz` against LIGGGHTS 3.8.0 itself: the committed
//! references (`reference/liggghts/`, made by `scripts/crosscheck/` from the
//! case files in `fixtures/cases/`) replayed through the engine from the same
//! case description, force history by force history. No peer is needed.

use bondlab::engine::Simulation;
use bondlab::scene::Scene;
use std::collections::BTreeMap;
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn vec3(v: &toml::Value) -> [f64; 3] {
    let a = v.as_array().expect("a vector");
    [0, 1, 2].map(|k| {
        a[k].as_float()
            .or_else(|| a[k].as_integer().map(|i| i as f64))
            .expect("a number")
    })
}

fn num(v: &toml::Value) -> f64 {
    v.as_float()
        .or_else(|| v.as_integer().map(|i| i as f64))
        .expect("a number")
}

/// The bondlab scene for a two-particle `liggghts_hooke` or `liggghts_hertz` case: the same
/// particles, the law's parameters one to one, each phase a motion segment
/// of its steps x dt for every driven particle (LIGGGHTS drives them by
/// `fix move`, x += v dt, as bondlab's prescribed motion does), velocity
/// Verlet as LIGGGHTS's `nve/sphere`, and LIGGGHTS's neighbour skin.
fn scene_for(case: &toml::Value) -> (String, u64, u64) {
    let law = &case["law"];
    let dt = num(&case["simulation"]["dt"]);
    let phases = case["phase"].as_array().unwrap();
    let steps: u64 = phases.iter().map(|p| p["steps"].as_integer().unwrap() as u64).sum();
    let every = case
        .get("output")
        .and_then(|o| o.get("every"))
        .and_then(|e| e.as_integer())
        .unwrap_or(1) as u64;
    let cohesion = match law.get("cohesion").and_then(|c| c.as_str()) {
        Some("sjkr") => num(&law["cohesion_energy_density"]),
        None => 0.0,
        Some(other) => panic!("cohesion {other} is not mirrored"),
    };
    let mut rolling = match law.get("rolling").and_then(|r| r.as_str()) {
        Some(model) => format!(
            "rolling = \"{model}\"\nrolling_friction = {:e}\n",
            num(&law["rolling_friction"])
        ),
        None => String::new(),
    };
    for switch in ["limit_force", "tangential_damping", "kt_to_kn"] {
        if let Some(on) = law.get(switch).and_then(|v| v.as_bool()) {
            rolling += &format!("{switch} = {on}\n");
        }
    }
    for unmirrored in ["torsion_torque", "tangential_reduce"] {
        assert!(law.get(unmirrored).is_none(), "{unmirrored} is not mirrored");
    }
    // Each phase that is not `continue_run` is a new LIGGGHTS `run`, whose
    // set-up rebuilds the neighbour list at the positions it starts from.
    let mut rebuilds = Vec::new();
    let mut start = 0;
    for (k, ph) in phases.iter().enumerate() {
        let continues = ph.get("continue_run").and_then(|c| c.as_bool()).unwrap_or(false);
        if k > 0 && !continues {
            rebuilds.push(start.to_string());
        }
        start += ph["steps"].as_integer().unwrap() as u64;
    }
    let mut s = format!(
        "[simulation]\nsteps = {steps}\ntime_step = {dt:e}\nallow_supercritical = true\n\
         integrator = \"velocity_verlet\"\nskin = {skin:e}\nrebuild_at_steps = [{}]\n",
        rebuilds.join(", "),
        skin = num(&law["neighbor_skin"])
    );
    let particles = case["particle"].as_array().unwrap();
    for (i, p) in particles.iter().enumerate() {
        s += &format!("\n[[material]]\nname = \"m{i}\"\ndensity = {:e}\n", num(&p["density"]));
    }
    for (i, p) in particles.iter().enumerate() {
        let x = vec3(&p["position"]);
        // LIGGGHTS sets a driven atom's spin before each run, so the set-up
        // forces of step 0 already see the first phase's spin (its velocity
        // comes from `fix move`, only from step 1). A free atom starts with
        // its own velocity and spin (v(0) of velocity Verlet).
        let free = p.get("motion").and_then(|m| m.as_str()) == Some("free");
        let w = if free {
            p.get("angular_velocity").map(vec3).unwrap_or([0.0; 3])
        } else {
            phases[0]
                .get("angular_velocity")
                .and_then(|t| t.get(i.to_string()))
                .map(vec3)
                .unwrap_or([0.0; 3])
        };
        let v = if free {
            p.get("velocity").map(vec3).unwrap_or([0.0; 3])
        } else {
            [0.0; 3]
        };
        s += &format!(
            "\n[[particle]]\nposition = [{:e}, {:e}, {:e}]\nradius = {:e}\nmaterial = \"m{i}\"\n\
             velocity = [{:e}, {:e}, {:e}]\nangular_velocity = [{:e}, {:e}, {:e}]\n",
            x[0],
            x[1],
            x[2],
            num(&p["radius"]),
            v[0],
            v[1],
            v[2],
            w[0],
            w[1],
            w[2]
        );
    }
    let family = case["case"]["law"].as_str().unwrap();
    s += &format!(
        "\n[[contact_law]]\nlaw = \"{family}\"\nmaterials = [\"m0\", \"m1\"]\nyoung = {:e}\npoisson = {:e}\n\
         restitution = {:e}\nfriction = {:e}\ncohesion_energy_density = {cohesion:e}\n{rolling}",
        num(&law["young"]),
        num(&law["poisson"]),
        num(&law["restitution"]),
        num(&law["friction"]),
    );
    match family {
        "liggghts_hooke" => s += &format!("characteristic_velocity = {:e}\n", num(&law["characteristic_velocity"])),
        "liggghts_hertz" => {}
        other => panic!("{other} is not a LIGGGHTS law"),
    }
    for (i, p) in particles.iter().enumerate() {
        if p.get("motion").and_then(|m| m.as_str()) == Some("free") {
            continue;
        }
        let key = i.to_string();
        let segments: Vec<String> = phases
            .iter()
            .map(|ph| {
                let get = |table: &str| ph.get(table).and_then(|t| t.get(&key)).map(vec3).unwrap_or([0.0; 3]);
                let (v, w) = (get("velocity"), get("angular_velocity"));
                format!(
                    "{{ duration = {:e}, velocity = [{:e}, {:e}, {:e}], angular_velocity = [{:e}, {:e}, {:e}] }}",
                    ph["steps"].as_integer().unwrap() as f64 * dt,
                    v[0],
                    v[1],
                    v[2],
                    w[0],
                    w[1],
                    w[2]
                )
            })
            .collect();
        s += &format!(
            "\n[[motion]]\nparticles = [{i}]\nsegments = [{}]\n",
            segments.join(", ")
        );
    }
    (s, steps, every)
}

/// Rows of a reference CSV by step.
fn reference(path: &PathBuf) -> (Vec<String>, BTreeMap<u64, Vec<Vec<String>>>) {
    let mut r = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let header = r.headers().unwrap().iter().map(str::to_string).collect();
    let mut rows: BTreeMap<u64, Vec<Vec<String>>> = BTreeMap::new();
    for row in r.records() {
        let row: Vec<String> = row.unwrap().iter().map(str::to_string).collect();
        rows.entry(row[0].parse().unwrap()).or_default().push(row);
    }
    (header, rows)
}

/// The values of one quantity over a history, ours and the peer's.
#[derive(Default)]
struct Family {
    pairs: Vec<(f64, f64)>,
}

impl Family {
    fn push(&mut self, ours: f64, theirs: f64) {
        self.pairs.push((ours, theirs));
    }
    /// The largest magnitude the peer reports.
    fn scale(&self) -> f64 {
        self.pairs.iter().map(|p| p.1.abs()).fold(0.0, f64::max)
    }
    /// Largest error relative to the larger of the value and `floor`: a
    /// value that is physically zero (the shear force of a pure normal load,
    /// its torque) is compared with the scale of what it could be, not with
    /// its own round-off.
    fn error(&self, floor: f64) -> f64 {
        self.pairs
            .iter()
            .map(|&(a, b)| (a - b).abs() / b.abs().max(floor))
            .fold(0.0, f64::max)
    }
}

fn value(sim: &Simulation, column: &str, id: usize) -> f64 {
    let p = &sim.particles;
    let (x, v, w, f, t) = (
        p.position[id],
        p.velocity[id],
        p.angular_velocity[id],
        p.force[id],
        p.torque[id],
    );
    match column {
        "x" => x.x,
        "y" => x.y,
        "z" => x.z,
        "vx" => v.x,
        "vy" => v.y,
        "vz" => v.z,
        "wx" => w.x,
        "wy" => w.y,
        "wz" => w.z,
        "fx" => f.x,
        "fy" => f.y,
        "fz" => f.z,
        "tx" => t.x,
        "ty" => t.y,
        "tz" => t.z,
        _ => unreachable!("{column}"),
    }
}

fn replay(case_name: &str) -> BTreeMap<&'static str, f64> {
    let case_path = root().join(format!("fixtures/cases/{case_name}.toml"));
    let case: toml::Value = toml::from_str(&std::fs::read_to_string(&case_path).unwrap()).unwrap();
    let (text, steps, every) = scene_for(&case);
    let mut sim = Scene::parse(&text)
        .unwrap_or_else(|e| panic!("{e}\n{text}"))
        .build(false)
        .unwrap_or_else(|e| panic!("{e}\n{text}"))
        .sim;
    let (_, contacts) = reference(&root().join(format!("reference/liggghts/{case_name}.contacts.csv")));
    let (pheader, particles) = reference(&root().join(format!("reference/liggghts/{case_name}.particles.csv")));
    let families: [(&'static str, &[&str]); 5] = [
        ("force", &["fx", "fy", "fz"]),
        ("torque", &["tx", "ty", "tz"]),
        ("position", &["x", "y", "z"]),
        ("velocity", &["vx", "vy", "vz"]),
        ("spin", &["wx", "wy", "wz"]),
    ];
    let mut errors: BTreeMap<&'static str, Family> = BTreeMap::new();
    let mut compared = 0;
    for step in 0..=steps {
        if step > 0 {
            sim.advance().unwrap();
        }
        if !(step.is_multiple_of(every) || step == steps) {
            continue;
        }
        let rows = &contacts[&step];
        let (status, r) = sim.pair_report(0, 1);
        assert_eq!(status.name(), rows[0][4], "{case_name} step {step}: pair state");
        for (k, col) in [(5, r.force_on_b.x), (6, r.force_on_b.y), (7, r.force_on_b.z)] {
            errors
                .entry("pair force")
                .or_default()
                .push(col, rows[0][k].parse().unwrap());
        }
        errors
            .entry("pair fn")
            .or_default()
            .push(r.normal_force, rows[0][11].parse().unwrap());
        errors
            .entry("pair fs")
            .or_default()
            .push(r.shear_force, rows[0][12].parse().unwrap());
        for (k, col) in [(8, r.moment_on_b.x), (9, r.moment_on_b.y), (10, r.moment_on_b.z)] {
            errors
                .entry("pair moment")
                .or_default()
                .push(col, rows[0][k].parse().unwrap());
        }
        for row in &particles[&step] {
            let id: usize = row[2].parse().unwrap();
            for (family, columns) in families {
                for c in columns {
                    let k = pheader.iter().position(|h| h == c).unwrap();
                    errors
                        .entry(family)
                        .or_default()
                        .push(value(&sim, c, id), row[k].parse().unwrap());
                }
            }
        }
        compared += 1;
    }
    assert_eq!(compared, contacts.len(), "{case_name}: every recorded step compared");
    // Floors: 1e-3 of the largest contact force for forces, times the larger
    // radius for torques; 1e-3 of its own scale for kinematic families.
    let force_floor = 1e-3 * errors["pair force"].scale();
    let radius = case["particle"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| num(&p["radius"]))
        .fold(0.0, f64::max);
    let out: BTreeMap<&'static str, f64> = errors
        .iter()
        .map(|(k, f)| {
            let floor = match *k {
                "pair force" | "pair fn" | "pair fs" | "force" => force_floor,
                "torque" | "pair moment" => force_floor * radius,
                _ => 1e-3 * f.scale(),
            };
            (*k, f.error(floor))
        })
        .collect();
    println!("{case_name}: {compared} steps; largest relative errors {out:?}");
    out
}

/// 1e-9 is the tolerance for single-contact histories. LIGGGHTS's
/// own arithmetic is mirrored in formula and order but not operation by
/// operation (the mass is density 4/3 pi r^3 here, 4 pi/3 r r r rho there;
/// the tangential velocity is formed from the contact-point velocities
/// rather than component by component), so agreement is to a few ulps of
/// the largest term, amplified at most by the overlap being a difference of
/// centre distance and radii (about 1e-2 m against 1e-6 m: a factor 1e4):
/// ~1e-12, well inside 1e-9.
const TOLERANCE: f64 = 1e-9;

fn assert_agrees(case_name: &str) {
    for (family, error) in replay(case_name) {
        assert!(
            error <= TOLERANCE,
            "{case_name}: {family} differs from LIGGGHTS by {error:e} (relative)"
        );
    }
}

#[test]
fn hooke_shear_to_coulomb_slip_and_back_matches_liggghts() {
    assert_agrees("liggghts_hooke_slip");
}

#[test]
fn hooke_normal_load_unload_with_sjkr_cohesion_matches_liggghts() {
    assert_agrees("liggghts_hooke_normal");
}

#[test]
fn hertz_shear_to_coulomb_slip_and_back_matches_liggghts() {
    assert_agrees("liggghts_hertz_slip");
}

#[test]
fn hertz_normal_load_unload_with_sjkr_cohesion_matches_liggghts() {
    assert_agrees("liggghts_hertz_normal");
}

#[test]
fn hooke_epsd2_rolling_matches_liggghts() {
    assert_agrees("liggghts_hooke_rolling");
}

#[test]
fn hooke_twist_about_the_normal_matches_liggghts() {
    assert_agrees("liggghts_hooke_twist");
}

#[test]
fn hertz_epsd2_rolling_matches_liggghts() {
    assert_agrees("liggghts_hertz_rolling");
}

#[test]
fn hertz_twist_about_the_normal_matches_liggghts() {
    assert_agrees("liggghts_hertz_twist");
}

#[test]
fn hertz_cdt_rolling_matches_liggghts() {
    assert_agrees("liggghts_hertz_rolling_cdt");
}

#[test]
fn hooke_with_limit_force_no_tangential_damping_and_kt_to_kn_matches_liggghts() {
    assert_agrees("liggghts_hooke_options");
}

#[test]
fn hooke_combined_path_with_history_resumed_after_separation_matches_liggghts() {
    assert_agrees("liggghts_hooke_combined");
}

#[test]
fn hooke_history_dropped_by_a_rebuild_in_the_gap_matches_liggghts() {
    assert_agrees("liggghts_hooke_history_dropped");
}

#[test]
fn hertz_combined_path_matches_liggghts() {
    assert_agrees("liggghts_hertz_combined");
}

#[test]
fn hooke_free_oblique_impact_with_spin_matches_liggghts() {
    assert_agrees("liggghts_hooke_impact");
}

#[test]
fn hertz_free_oblique_impact_with_spin_matches_liggghts() {
    assert_agrees("liggghts_hertz_impact");
}
