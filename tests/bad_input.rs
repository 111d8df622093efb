//! Bad scenes are refused, by the `bondlab` binary, with a message that names
//! the field and the reason, a non-zero exit code and no panic, and without
//! touching outputs already in the output directory. A run that fails
//! mid-way keeps what it wrote and says why in `run.json`. Every fixture
//! passes `bondlab check`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Exit code of `bondlab` for a refused scene.
const SCENE_ERROR: i32 = 2;
/// Exit code of `bondlab` for a run that failed after it started.
const RUN_FAILED: i32 = 1;

/// A valid scene that uses every table: two bonded spheres on a floor
/// (ids 0 and 1), a simple cubic lattice above them (ids 2..9), contact laws
/// for every pair of materials that meet, and a Ding & Zhang bond law. Each
/// test breaks one thing in it.
const GOOD: &str = r#"
[simulation]
steps = 20
time_step = "auto"
gravity = [0.0, 0.0, -9.81]
local_damping = 0.1

[[material]]
name = "rock"
density = 2650.0

[[material]]
name = "steel"
density = 7800.0

[[particle]]
position = [0.0, 0.0, 1.0e-3]
radius = 1.0e-3
material = "rock"
velocity = [0.0, 0.0, 0.0]

[[particle]]
position = [2.0e-3, 0.0, 1.0e-3]
radius = 1.0e-3
material = "rock"

[[lattice]]
kind = "simple_cubic"
origin = [0.0, 0.0, 10.0e-3]
count = [2, 2, 2]
radius = 1.0e-3
material = "rock"

[[wall]]
name = "floor"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "steel"

[[contact_law]]
law = "linear"
materials = ["rock", "rock"]
modulus = 1.0e9
stiffness_ratio = 2.5
friction = 0.5

[[contact_law]]
law = "linear"
materials = ["rock", "steel"]
modulus = 2.0e9
stiffness_ratio = 2.5
friction = 0.3

[[bond_law]]
law = "ding_zhang"
materials = ["rock", "rock"]
modulus = 1.5e9
stiffness_ratio = 2.5
tensile_strength = 1.0e6
cohesion = 2.0e6
friction_angle_deg = 30.0
beta_n = 0.5
beta_s = 0.5

[bonds]
create = "listed"
pairs = [[0, 1]]

[output]
every = 5
pairs = "bonds"
particles = "all"
energy = true
"#;

/// The Ding & Zhang bond law of [`GOOD`], to swap for a parallel bond.
const DZ_BOND_LAW: &str = r#"[[bond_law]]
law = "ding_zhang"
materials = ["rock", "rock"]
modulus = 1.5e9
stiffness_ratio = 2.5
tensile_strength = 1.0e6
cohesion = 2.0e6
friction_angle_deg = 30.0
beta_n = 0.5
beta_s = 0.5
"#;

/// A parallel bond law for the same pair.
const PB_BOND_LAW: &str = r#"[[bond_law]]
law = "parallel_bond"
materials = ["rock", "rock"]
modulus = 1.5e9
stiffness_ratio = 2.5
tensile_strength = 1.0e6
shear_strength = 2.0e6
"#;

/// `text` with the single occurrence of `old` replaced by `new`.
fn edit(text: &str, old: &str, new: &str) -> String {
    assert_eq!(
        text.matches(old).count(),
        1,
        "`{old}` must occur exactly once in the scene"
    );
    text.replacen(old, new, 1)
}

/// [`GOOD`] with one edit.
fn good_with(old: &str, new: &str) -> String {
    edit(GOOD, old, new)
}

fn bondlab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bondlab"))
        .args(args)
        .output()
        .expect("bondlab runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn write_scene(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Every file in `dir` with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect()
}

fn assert_mentions(what: &str, message: &str, expected: &[&str]) {
    assert!(!message.contains("panicked"), "{what}: bondlab panicked:\n{message}");
    for e in expected {
        assert!(
            message.contains(e),
            "{what}: the message should mention {e:?}, got:\n{message}"
        );
    }
}

/// Checks that `scene` is refused by `bondlab check` and by `bondlab run`
/// (with `extra` run arguments), both with exit code 2 and a message holding
/// every string of `expected`; and that the refused run leaves the outputs of
/// an earlier good run in the same directory byte for byte as they were.
/// Returns the message.
fn assert_refused_with(scene: &str, extra: &[&str], expected: &[&str]) -> String {
    let tmp = tempfile::tempdir().unwrap();
    let bad = write_scene(tmp.path(), "bad.toml", scene);
    let bad = bad.to_str().unwrap();

    let check = bondlab(&["check", bad]);
    let message = stderr(&check);
    assert_eq!(
        check.status.code(),
        Some(SCENE_ERROR),
        "check should refuse:\n{message}"
    );
    assert_mentions("check", &message, expected);

    // A good run first, then the bad scene into the same directory.
    let good = write_scene(tmp.path(), "good.toml", GOOD);
    let out = tmp.path().join("out");
    let out_s = out.to_str().unwrap();
    let first = bondlab(&["run", good.to_str().unwrap(), "--out", out_s, "--quiet"]);
    assert!(first.status.success(), "the good scene runs:\n{}", stderr(&first));
    let before = snapshot(&out);
    for f in [
        "run.json",
        "units.csv",
        "contacts.csv",
        "particles.csv",
        "walls.csv",
        "energy.csv",
        "breaks.csv",
    ] {
        assert!(before.contains_key(f), "the good run writes {f}");
    }

    let mut args = vec!["run", bad, "--out", out_s, "--quiet"];
    args.extend_from_slice(extra);
    let run = bondlab(&args);
    let run_message = stderr(&run);
    assert_eq!(
        run.status.code(),
        Some(SCENE_ERROR),
        "run should refuse:\n{run_message}"
    );
    assert_mentions("run", &run_message, expected);
    assert!(
        snapshot(&out) == before,
        "the refused run changed the earlier outputs in {out_s}"
    );
    message
}

fn assert_refused(scene: &str, expected: &[&str]) -> String {
    assert_refused_with(scene, &[], expected)
}

/// Checks that `bondlab check` accepts `scene`.
fn assert_accepted(scene: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let p = write_scene(tmp.path(), "scene.toml", scene);
    let check = bondlab(&["check", p.to_str().unwrap()]);
    assert!(check.status.success(), "check should accept:\n{}", stderr(&check));
}

/// 1-based line of the single occurrence of `needle` in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    let at = text.find(needle).expect("needle in text");
    text[..at].matches('\n').count() + 1
}

#[test]
fn the_base_scene_is_good() {
    assert_accepted(GOOD);
    assert_accepted(&edit(GOOD, DZ_BOND_LAW, PB_BOND_LAW));
}

#[test]
fn malformed_toml_names_the_line() {
    let scene = good_with("every = 5", "every = = 5");
    let line = line_of(&scene, "every = = 5");
    assert_refused(&scene, &["TOML parse error", &format!("line {line}")]);

    let scene = good_with("[bonds]", "[bonds");
    let line = line_of(&scene, "[bonds\n");
    assert_refused(&scene, &["TOML parse error", &format!("line {line}")]);

    let scene = good_with("name = \"floor\"", "name = \"floor");
    assert_refused(&scene, &["TOML parse error"]);
}

#[test]
fn unknown_keys_are_refused_by_name_at_every_level() {
    // Top level.
    assert_refused(&format!("colour = \"red\"\n{GOOD}"), &["unknown field `colour`"]);
    // [simulation].
    assert_refused(
        &good_with("steps = 20", "steps = 20\ntimestep = 1e-6"),
        &["unknown field `timestep`", "time_step"],
    );
    // [[bond_law]], Ding & Zhang.
    assert_refused(
        &good_with("beta_s = 0.5", "beta_s = 0.5\nbeta_t = 0.5"),
        &["unknown field `beta_t`", "beta_s"],
    );
    // [[bond_law]], parallel bond: a Ding & Zhang key is unknown to it.
    let pb = edit(GOOD, DZ_BOND_LAW, PB_BOND_LAW);
    assert_refused(
        &edit(
            &pb,
            "shear_strength = 2.0e6",
            "shear_strength = 2.0e6\ncohesion = 2.0e6",
        ),
        &["unknown field `cohesion`", "shear_strength"],
    );
    assert_refused(
        &edit(&pb, "shear_strength = 2.0e6", "shear_strength = 2.0e6\nbeta_n = 0.5"),
        &["unknown field `beta_n`"],
    );
    // [[contact_law]].
    assert_refused(
        &good_with("friction = 0.3", "friction = 0.3\nrolling_friction = 0.1"),
        &["unknown field `rolling_friction`"],
    );
    // [[particle]].
    assert_refused(
        &good_with("velocity = [0.0, 0.0, 0.0]", "velocity = [0.0, 0.0, 0.0]\nspin = 1.0"),
        &["unknown field `spin`"],
    );
    // [output].
    assert_refused(
        &good_with("energy = true", "energy = true\nformat = \"csv\""),
        &["unknown field `format`", "every"],
    );
    // An unknown law is an unknown variant, by name.
    assert_refused(
        &good_with("law = \"ding_zhang\"", "law = \"ding_zang\""),
        &["unknown variant `ding_zang`", "ding_zhang"],
    );
    // So is an unknown bond-sum order, with the names it may take.
    assert_refused(
        &good_with("steps = 20", "steps = 20\nbond_sum_order = \"lampps\""),
        &["unknown variant `lampps`", "list", "lammps"],
    );
}

#[test]
fn radius_must_be_positive() {
    for r in ["0.0", "-1.0e-3"] {
        assert_refused(
            &good_with(
                "position = [2.0e-3, 0.0, 1.0e-3]\nradius = 1.0e-3",
                &format!("position = [2.0e-3, 0.0, 1.0e-3]\nradius = {r}"),
            ),
            &["`particle[1].radius`", "must be positive"],
        );
        assert_refused(
            &good_with(
                "count = [2, 2, 2]\nradius = 1.0e-3",
                &format!("count = [2, 2, 2]\nradius = {r}"),
            ),
            &["`lattice[0].radius`", "must be positive"],
        );
    }
}

#[test]
fn density_must_be_positive() {
    for d in ["0.0", "-2650.0"] {
        assert_refused(
            &good_with("density = 2650.0", &format!("density = {d}")),
            &["`material[0].density`", "must be positive"],
        );
    }
}

#[test]
fn moment_contribution_factors_lie_in_the_unit_interval() {
    for v in ["1.5", "-0.1"] {
        assert_refused(
            &good_with("beta_n = 0.5", &format!("beta_n = {v}")),
            &["`bond_law[0].beta_n`", "must lie in [0, 1]", v],
        );
        assert_refused(
            &good_with("beta_s = 0.5", &format!("beta_s = {v}")),
            &["`bond_law[0].beta_s`", "must lie in [0, 1]", v],
        );
    }
    // The bounds themselves are allowed.
    assert_accepted(&good_with("beta_n = 0.5\nbeta_s = 0.5", "beta_n = 0.0\nbeta_s = 1.0"));
}

#[test]
fn friction_angle_is_below_ninety_degrees() {
    for v in ["90.0", "120.0"] {
        assert_refused(
            &good_with("friction_angle_deg = 30.0", &format!("friction_angle_deg = {v}")),
            &["`bond_law[0].friction_angle_deg`", "below 90 degrees"],
        );
    }
    assert_refused(
        &good_with("friction_angle_deg = 30.0", "friction_angle_deg = -5.0"),
        &["`bond_law[0].friction_angle_deg`", "must not be negative"],
    );
    assert_accepted(&good_with("friction_angle_deg = 30.0", "friction_angle_deg = 89.9"));
}

#[test]
fn a_supercritical_time_step_is_refused_unless_allowed() {
    let fixed = good_with("time_step = \"auto\"", "time_step = 1.0e-3");
    let message = assert_refused(
        &fixed,
        &[
            "`simulation.time_step`",
            "above the critical estimate",
            "allow_supercritical",
        ],
    );
    assert!(
        message.contains("--force-dt"),
        "the message should say how to force it:\n{message}"
    );

    // Accepted with allow_supercritical = true ...
    let allowed = edit(
        &fixed,
        "time_step = 1.0e-3",
        "time_step = 1.0e-3\nallow_supercritical = true",
    );
    assert_accepted(&allowed);
    // ... and `bondlab run --force-dt` runs a step above the critical one
    // (1.5 times it, for one step, so the stability check has nothing to
    // stop; 1e-3 s would move a grain a thousand radii in the step).
    let tmp = tempfile::tempdir().unwrap();
    let above = good_with("time_step = \"auto\"", "time_step = 2.0e-6");
    let p = write_scene(tmp.path(), "s.toml", &edit(&above, "steps = 20", "steps = 1"));
    let out = tmp.path().join("out");
    let run = bondlab(&[
        "run",
        p.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--force-dt",
    ]);
    assert!(
        run.status.success(),
        "--force-dt should accept the step:\n{}",
        stderr(&run)
    );
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(report["status"], "completed");
    assert_eq!(report["dt"], 2.0e-6);
    assert!(report["critical_dt"].as_f64().unwrap() < 2.0e-6);

    // A time step that is not a number or "auto" is named too.
    assert_refused(
        &good_with("time_step = \"auto\"", "time_step = \"fast\""),
        &["`simulation.time_step`", "\"auto\""],
    );
}

#[test]
fn overlapping_lattice_particles_are_refused() {
    let tight = good_with("count = [2, 2, 2]", "count = [2, 2, 2]\nspacing = 1.9e-3");
    assert_refused(&tight, &["`lattice[0]`", "overlap", "simulation.max_initial_overlap"]);
    for kind in ["face_centred_cubic", "hexagonal_close_packed"] {
        assert_refused(
            &edit(&tight, "kind = \"simple_cubic\"", &format!("kind = \"{kind}\"")),
            &["`lattice[0]`", "overlap", "simulation.max_initial_overlap"],
        );
    }
    // The overlap, 10% of the radius, is accepted when the limit allows it.
    assert_accepted(&edit(&tight, "steps = 20", "steps = 20\nmax_initial_overlap = 0.15"));
}

#[test]
fn nan_and_infinity_are_refused_where_they_appear() {
    let cases: &[(&str, &str, &str)] = &[
        // (old, new, field)
        (
            "position = [0.0, 0.0, 1.0e-3]",
            "position = [nan, 0.0, 1.0e-3]",
            "`particle[0].position[0]`",
        ),
        (
            "velocity = [0.0, 0.0, 0.0]",
            "velocity = [0.0, inf, 0.0]",
            "`particle[0].velocity[1]`",
        ),
        (
            "origin = [0.0, 0.0, 10.0e-3]",
            "origin = [0.0, 0.0, -inf]",
            "`lattice[0].origin[2]`",
        ),
        ("modulus = 2.0e9", "modulus = inf", "`contact_law[1].modulus`"),
        ("modulus = 1.5e9", "modulus = nan", "`bond_law[0].modulus`"),
        (
            "tensile_strength = 1.0e6",
            "tensile_strength = inf",
            "`bond_law[0].tensile_strength`",
        ),
        (
            "cohesion = 2.0e6",
            "cohesion = { mean = nan, std = 1.0e5 }",
            "`bond_law[0].cohesion.mean`",
        ),
        (
            "cohesion = 2.0e6",
            "cohesion = { mean = 2.0e6, std = inf }",
            "`bond_law[0].cohesion.std`",
        ),
        (
            "gravity = [0.0, 0.0, -9.81]",
            "gravity = [0.0, 0.0, -inf]",
            "`simulation.gravity[2]`",
        ),
        (
            "normal = [0.0, 0.0, 1.0]",
            "normal = [nan, 0.0, 1.0]",
            "`wall[0].normal[0]`",
        ),
        (
            "point = [0.0, 0.0, 0.0]",
            "point = [0.0, 0.0, inf]",
            "`wall[0].point[2]`",
        ),
        (
            "friction_angle_deg = 30.0",
            "friction_angle_deg = nan",
            "`bond_law[0].friction_angle_deg`",
        ),
        ("beta_n = 0.5", "beta_n = nan", "`bond_law[0].beta_n`"),
        ("time_step = \"auto\"", "time_step = inf", "`simulation.time_step`"),
        (
            "local_damping = 0.1",
            "local_damping = nan",
            "`simulation.local_damping`",
        ),
    ];
    for (old, new, field) in cases {
        assert_refused(&good_with(old, new), &[field, "must be a finite number"]);
    }
    // The strengths of a parallel bond too.
    let pb = edit(GOOD, DZ_BOND_LAW, PB_BOND_LAW);
    assert_refused(
        &edit(&pb, "shear_strength = 2.0e6", "shear_strength = -inf"),
        &["`bond_law[0].shear_strength`", "must be a finite number"],
    );
}

#[test]
fn unknown_material_names_are_refused_with_the_known_ones() {
    let cases: &[(&str, &str, &str)] = &[
        (
            "radius = 1.0e-3\nmaterial = \"rock\"\nvelocity",
            "radius = 1.0e-3\nmaterial = \"granite\"\nvelocity",
            "`particle[0].material`",
        ),
        (
            "count = [2, 2, 2]\nradius = 1.0e-3\nmaterial = \"rock\"",
            "count = [2, 2, 2]\nradius = 1.0e-3\nmaterial = \"granite\"",
            "`lattice[0].material`",
        ),
        (
            "normal = [0.0, 0.0, 1.0]\nmaterial = \"steel\"",
            "normal = [0.0, 0.0, 1.0]\nmaterial = \"granite\"",
            "`wall[0].material`",
        ),
        (
            "materials = [\"rock\", \"steel\"]",
            "materials = [\"rock\", \"granite\"]",
            "`contact_law[1].materials[1]`",
        ),
        (
            "law = \"ding_zhang\"\nmaterials = [\"rock\", \"rock\"]",
            "law = \"ding_zhang\"\nmaterials = [\"granite\", \"rock\"]",
            "`bond_law[0].materials[0]`",
        ),
    ];
    for (old, new, field) in cases {
        assert_refused(
            &good_with(old, new),
            &[field, "unknown material \"granite\"", "rock, steel"],
        );
    }
}

#[test]
fn a_missing_contact_law_between_materials_that_meet_is_refused() {
    // Spheres meet the wall: rock-steel is needed.
    let no_wall_law = good_with(
        "[[contact_law]]\nlaw = \"linear\"\nmaterials = [\"rock\", \"steel\"]\nmodulus = 2.0e9\nstiffness_ratio = 2.5\nfriction = 0.3\n",
        "",
    );
    assert_refused(
        &no_wall_law,
        &[
            "`contact_law`",
            "no contact law between materials \"rock\" and \"steel\"",
        ],
    );
    // Spheres meet spheres: rock-rock is needed.
    let no_sphere_law = good_with(
        "[[contact_law]]\nlaw = \"linear\"\nmaterials = [\"rock\", \"rock\"]\nmodulus = 1.0e9\nstiffness_ratio = 2.5\nfriction = 0.5\n",
        "",
    );
    assert_refused(
        &no_sphere_law,
        &[
            "`contact_law`",
            "no contact law between materials \"rock\" and \"rock\"",
        ],
    );
    // law = "none" says the pair passes through.
    assert_accepted(&good_with(
        "[[contact_law]]\nlaw = \"linear\"\nmaterials = [\"rock\", \"rock\"]\nmodulus = 1.0e9\nstiffness_ratio = 2.5\nfriction = 0.5\n",
        "[[contact_law]]\nlaw = \"none\"\nmaterials = [\"rock\", \"rock\"]\n",
    ));
}

#[test]
fn bond_pairs_must_reference_existing_particles() {
    // There are 10 particles: ids 0..9.
    assert_refused(
        &good_with("pairs = [[0, 1]]", "pairs = [[0, 1], [3, 10]]"),
        &["`bonds.pairs[1]`", "particle 10 does not exist", "there are 10"],
    );
    assert_refused(
        &good_with("pairs = [[0, 1]]", "pairs = [[99, 0]]"),
        &["`bonds.pairs[0]`", "particle 99 does not exist"],
    );
    // Pairs listed while bonds are made by gap are refused, not ignored.
    assert_refused(
        &good_with(
            "create = \"listed\"\npairs = [[0, 1]]",
            "create = \"gap\"\npairs = [[0, 99]]",
        ),
        &["`bonds.pairs`", "bonds.create is not \"listed\""],
    );
    // So are the ids of prescribed motions and recorded particles.
    assert_refused(
        &good_with(
            "[output]",
            "[[motion]]\nparticles = [12]\nsegments = [{ velocity = [0.0, 0.0, 0.0] }]\n\n[output]",
        ),
        &["`motion[0].particles[0]`", "particle 12 does not exist"],
    );
    assert_refused(
        &good_with("particles = \"all\"", "particles = [0, 10]"),
        &["`output.particles[1]`", "particle 10 does not exist"],
    );
}

#[test]
fn a_wall_normal_must_have_a_direction() {
    assert_refused(
        &good_with("normal = [0.0, 0.0, 1.0]", "normal = [0.0, 0.0, 0.0]"),
        &["`wall[0].normal`", "zero vector"],
    );
    // A normal whose length overflows would normalise to zero.
    assert_refused(
        &good_with("normal = [0.0, 0.0, 1.0]", "normal = [1.0e300, 0.0, 1.0e300]"),
        &["`wall[0].normal`", "too long"],
    );
    // Any other length is normalised.
    assert_accepted(&good_with("normal = [0.0, 0.0, 1.0]", "normal = [0.0, 0.0, 7.0]"));
}

#[test]
fn a_wall_only_translates() {
    assert_refused(
        &good_with(
            "material = \"steel\"\n",
            "material = \"steel\"\nmotion = [{ duration = 1.0, velocity = [0.0, 0.0, 0.1] }, { angular_velocity = [0.0, 1.0, 0.0] }]\n",
        ),
        &["`wall[0].motion[1].angular_velocity`", "walls only translate"],
    );
    assert_refused(
        &good_with(
            "material = \"steel\"\n",
            "material = \"steel\"\nmotion = [{ velocity = [0.0, 0.0, nan] }]\n",
        ),
        &["`wall[0].motion[0].velocity[2]`", "must be a finite number"],
    );
}

#[test]
fn a_particle_is_driven_by_one_motion() {
    let held = "[[motion]]\nparticles = [0]\nsegments = [{ velocity = [0.0, 0.0, 0.0] }]\n\n";
    assert_refused(
        &good_with("[output]", &format!("{held}{held}[output]")),
        &["`motion[1]`", "particle 0 is already driven by an earlier motion"],
    );
    // Listed and in the box of the same motion: driven once, not refused.
    assert_accepted(&good_with(
        "[output]",
        "[[motion]]\nparticles = [0, 0]\nselect = { min = [-1.0e-4, -1.0e-4, 0.0], max = [1.0e-4, 1.0e-4, 2.0e-3] }\n\
         segments = [{ velocity = [0.0, 0.0, 0.0] }]\n\n[output]",
    ));
}

#[test]
fn the_run_length_is_given_once() {
    assert_refused(
        &good_with("steps = 20", "steps = 20\nduration = 1.0e-3"),
        &["`simulation`", "`steps`", "`duration`", "not both"],
    );
    assert_refused(
        &good_with("steps = 20\n", ""),
        &["`simulation`", "`steps`", "`duration`"],
    );
}

#[test]
fn output_every_must_be_at_least_one() {
    assert_refused(&good_with("every = 5", "every = 0"), &["`output.every`", "at least 1"]);
}

/// A scene whose state becomes infinite: a fixed time step far above the
/// critical estimate (accepted only with `--force-dt`) and a huge gravity
/// carry the free particle (id 1) past the largest float in about twenty
/// steps. Particle 0 is held, so it stays finite. Every step is recorded.
const BLOW_UP: &str = r#"
[simulation]
steps = 100
time_step = 1.0
gravity = [0.0, 0.0, -5.0e-5]

[[material]]
name = "rock"
density = 2650.0

[[particle]]
position = [0.0, 0.0, 0.0]
radius = 1.0e-3
material = "rock"
fixed = "all"

[[particle]]
position = [1.0, 0.0, 0.0]
radius = 1.0e-3
material = "rock"

[[contact_law]]
law = "linear"
materials = ["rock", "rock"]
modulus = 1.0e9
stiffness_ratio = 2.5
friction = 0.5

[output]
every = 1
particles = "all"
energy = true
"#;

#[test]
fn a_run_that_fails_midway_keeps_its_rows_and_says_why() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = write_scene(tmp.path(), "blow_up.toml", BLOW_UP);
    let scene = scene.to_str().unwrap();
    let out = tmp.path().join("out");
    let out_s = out.to_str().unwrap();

    // Without --force-dt the step is refused before anything is written.
    let refused = bondlab(&["run", scene, "--out", out_s, "--quiet"]);
    assert_eq!(refused.status.code(), Some(SCENE_ERROR));
    assert_mentions("run", &stderr(&refused), &["`simulation.time_step`"]);
    assert!(!out.exists(), "a refused scene creates no output directory");

    let run = bondlab(&["run", scene, "--out", out_s, "--quiet", "--force-dt"]);
    let message = stderr(&run);
    assert_eq!(run.status.code(), Some(RUN_FAILED), "the run should fail:\n{message}");
    assert!(!message.contains("panicked"), "{message}");

    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(report["status"], "failed");
    let steps_done = report["steps_done"].as_u64().unwrap();
    assert!(steps_done > 5 && steps_done < 100, "failed at step {steps_done}");
    // The stability check stops it at the step where the falling sphere
    // first moves more than half its radius in a step (v dt > R / 2), before
    // that step is written (it used to write NaN rows first).
    let error = report["error"].as_str().unwrap();
    assert_eq!(report["instability"]["check"], "speed", "{error}");
    assert_eq!(report["instability"]["step"], steps_done, "{error}");
    for e in ["particle 1", &format!("at step {steps_done}"), "speed"] {
        assert!(error.contains(e), "run.json's error should mention {e:?}: {error}");
        assert!(message.contains(e), "stderr should mention {e:?}: {message}");
    }

    // Every step before the failure is in the CSVs: particles.csv has both
    // particles at steps 0 .. steps_done - 1, energy.csv one row per step.
    let particles = std::fs::read_to_string(out.join("particles.csv")).unwrap();
    let rows: Vec<Vec<&str>> = particles.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len() as u64, 2 * steps_done);
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row[0], (k / 2).to_string(), "step column of row {k}");
        assert_eq!(row[2], (k % 2).to_string(), "id column of row {k}");
    }
    let last = rows.last().unwrap();
    let z: f64 = last[5].parse().unwrap();
    // Velocity Verlet is exact under a constant force: z = -g t^2 / 2.
    let t = (steps_done - 1) as f64 * report["dt"].as_f64().unwrap();
    let fall = 0.5 * 5.0e-5 * t * t;
    assert!(
        (z + fall).abs() <= 1e-9 * fall,
        "the last recorded row is the last sound state of the fall: z = {z}, expected {}",
        -fall
    );
    let energy = std::fs::read_to_string(out.join("energy.csv")).unwrap();
    assert_eq!(energy.lines().count() as u64, 1 + steps_done);
    assert!(out.join("units.csv").exists() && out.join("breaks.csv").exists());
}

#[test]
fn every_fixture_passes_check() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures");
    let mut checked = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let check = bondlab(&["check", path.to_str().unwrap()]);
            assert!(
                check.status.success(),
                "{} should pass check:\n{}",
                path.display(),
                stderr(&check)
            );
            checked += 1;
        }
    }
    assert!(checked >= 6, "expected the fixtures, found {checked}");
}

#[test]
fn a_lone_sphere_of_a_material_needs_no_contact_law_with_itself() {
    let text = r#"
[simulation]
steps = 10
time_step = 1e-6

[[material]]
name = "rock"
density = 2600.0

[[material]]
name = "steel"
density = 7800.0

[[particle]]
position = [0.0, 0.0, 0.0]
radius = 1e-3
material = "steel"

[[particle]]
position = [3e-3, 0.0, 0.0]
radius = 1e-3
material = "rock"

[[particle]]
position = [6e-3, 0.0, 0.0]
radius = 1e-3
material = "rock"

[[contact_law]]
law = "linear"
materials = ["rock", "steel"]
modulus = 1e9
stiffness_ratio = 2.0
friction = 0.5

[[contact_law]]
law = "linear"
materials = ["rock", "rock"]
modulus = 1e9
stiffness_ratio = 2.0
friction = 0.5
"#;
    assert!(bondlab::scene::Scene::parse(text).unwrap().build(false).is_ok());
    // A second steel sphere could meet the first: then the law is needed.
    let two_steel = text.replacen("material = \"rock\"", "material = \"steel\"", 1);
    let err = bondlab::scene::Scene::parse(&two_steel)
        .unwrap()
        .build(false)
        .unwrap_err();
    assert_eq!(err.field, "contact_law");
    assert!(err.reason.contains("\"steel\" and \"steel\""), "{}", err.reason);
}

#[test]
fn a_motion_placement_is_named_and_places_held_particles_only() {
    let with = |extra: &str| {
        good_with(
            "[output]",
            &format!("[[motion]]\nparticles = [0]\n{extra}segments = [{{ velocity = [0.0, 0.0, 0.0] }}]\n\n[output]"),
        )
    };
    assert_refused(
        &with("positions = \"linear\"\n"),
        &[
            "`motion[0].positions`",
            "\"integrated\", \"from_segment_start\" or \"frozen\"",
        ],
    );
    assert_refused(
        &with("positions = \"from_segment_start\"\nmass = 1.0e23\n"),
        &["`motion[0].positions`", "held on every degree of freedom"],
    );
    assert_refused(
        &with("positions = \"frozen\"\ndofs = [\"x\"]\n"),
        &["`motion[0].positions`", "remove `mass` and `dofs`"],
    );
    assert_accepted(&with("positions = \"frozen\"\n"));
}
