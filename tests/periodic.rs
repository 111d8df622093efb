//! Periodic cells: pairs across the boundary behave as the same pairs
//! inside the cell, the deforming cell loads a contact across it, and bad
//! `[periodic]` input is refused naming the field.

use bondlab::error::RunError;
use bondlab::scene::Scene;

/// Two 1 mm spheres bonded (or touching, without a bond law) along x at
/// positions `x0`, `x1`, the second pulled along x and y, with an optional
/// `[periodic]` table.
fn pair_scene(x0: f64, x1: f64, bonded: bool, periodic: &str) -> String {
    let bond = if bonded {
        r#"[[bond_law]]
law = "parallel_bond"
materials = ["rock", "rock"]
modulus = 1e9
stiffness_ratio = 2.5
tensile_strength = 1e30
shear_strength = 1e30
[bonds]
create = "listed"
pairs = [[0, 1]]
"#
    } else {
        ""
    };
    format!(
        r#"
[simulation]
steps = 150
time_step = 2e-7
integrator = "velocity_verlet"
[[material]]
name = "rock"
density = 2650.0
[[particle]]
position = [{x0:e}, 0.0, 0.0]
radius = 1e-3
material = "rock"
[[particle]]
position = [{x1:e}, 0.0, 0.0]
radius = 1e-3
material = "rock"
[[contact_law]]
law = "linear"
materials = ["rock", "rock"]
modulus = 1e9
stiffness_ratio = 2.5
friction = 0.5
{bond}
[[motion]]
particles = [0]
segments = [{{ velocity = [0.0, 0.0, 0.0] }}]
[[motion]]
particles = [1]
segments = [{{ duration = 2e-5, velocity = [0.05, 0.02, 0.0] }}, {{ velocity = [-0.05, -0.01, 0.0] }}]
{periodic}
"#
    )
}

fn run(text: &str) -> bondlab::engine::Simulation {
    let built = Scene::parse(text).unwrap().build(false).unwrap();
    let mut sim = built.sim;
    for _ in 0..built.steps {
        sim.advance().unwrap();
    }
    sim
}

#[test]
fn bond_and_contact_across_the_boundary_match_the_same_pair_inside_the_cell() {
    // Particle 1 sits at x = 9.5 mm in the 10 mm cell [0, 10) mm; its image
    // at -0.5 mm touches particle 0 at 1.5 mm. The same pair with particle 1
    // placed at -0.5 mm and no cell is the reference.
    let cell = "[periodic]\naxes = [\"x\"]\nmin = [0.0, 0.0, 0.0]\nmax = [1e-2, 0.0, 0.0]";
    for bonded in [true, false] {
        let inside = run(&pair_scene(1.5e-3, -0.5e-3, bonded, ""));
        let across = run(&pair_scene(1.5e-3, 9.5e-3, bonded, cell));
        let (status_in, r_in) = inside.pair_report(0, 1);
        let (status_across, r_across) = across.pair_report(0, 1);
        assert_eq!(status_in, status_across);
        assert_ne!(r_in.force_on_b, bondlab::Vec3::zeros());
        let scale = r_in.force_on_b.norm();
        let err = (r_in.force_on_b - r_across.force_on_b).norm() / scale;
        let moment = (r_in.moment_on_b - r_across.moment_on_b).norm() / (scale * 1e-3);
        println!(
            "bonded {bonded}: force {:?}, error {err:.1e}, moment error {moment:.1e}",
            r_in.force_on_b
        );
        // The image adds one period (1e-2 m) to positions of 1e-3 m: an ulp
        // of the period, 2e-18 m, on overlaps of 1e-6 m (measured 5.5e-12
        // and 1.1e-11 relative).
        assert!(
            err < 1e-9 && moment < 1e-9,
            "force error {err:e}, moment error {moment:e}"
        );
        let dx = across.particles.position[1] - inside.particles.position[1];
        assert!((dx - bondlab::Vec3::new(1e-2, 0.0, 0.0)).norm() < 1e-15, "{dx}");
        // The force across the boundary is the pair's: compression pushes
        // the sides apart (negative, tension positive).
        let fb = across.boundary_force(0);
        assert!(
            (fb - r_across.force_on_b).norm() <= 1e-12 * scale,
            "{fb} vs {}",
            r_across.force_on_b
        );
    }
}

#[test]
fn shrinking_cell_loads_a_contact_across_the_boundary_and_stops_before_the_image_is_ambiguous() {
    // Two spheres at rest, just apart across the boundary of a cell that
    // shortens at 200 1/s, not affine: the contact is made by the cell alone.
    let scene = r#"
[simulation]
steps = 1
time_step = 1e-7
[[material]]
name = "rock"
density = 2650.0
[[particle]]
position = [0.5e-3, 0.0, 0.0]
radius = 1e-3
material = "rock"
[[particle]]
position = [8.49e-3, 0.0, 0.0]
radius = 1e-3
material = "rock"
[[contact_law]]
law = "linear"
materials = ["rock", "rock"]
modulus = 1e9
stiffness_ratio = 2.5
friction = 0.5
[periodic]
axes = ["x"]
min = [-0.5e-3, 0.0, 0.0]
max = [9.5e-3, 0.0, 0.0]
strain_rate = [-200.0, 0.0, 0.0]
affine = false
"#;
    let mut sim = Scene::parse(scene).unwrap().build(false).unwrap().sim;
    assert_eq!(sim.particles.velocity[0], bondlab::Vec3::zeros());
    let mut touched = None;
    let err = loop {
        match sim.advance() {
            Ok(()) => {
                if touched.is_none() && sim.particles.force[0][0] != 0.0 {
                    touched = Some((sim.step, sim.periodic.as_ref().unwrap().length[0]));
                    // The image of 1 is on the -x side of 0: it pushes 0 towards +x.
                    assert!(sim.particles.force[0][0] > 0.0);
                }
            }
            Err(e) => break e,
        }
        assert!(
            sim.step < 100_000,
            "the cell never became too short: {:?}",
            sim.periodic
        );
    };
    // First touch when the gap 0.01 mm closes: L = 10 mm - 0.01 mm (to a
    // step of the cell, 0.2 um).
    let (_, l) = touched.expect("the contact was made");
    assert!((l - 9.99e-3).abs() < 2e-7, "touched at L = {l}");
    match err {
        RunError::CellTooShort {
            axis, length, minimum, ..
        } => {
            assert_eq!(axis, 0);
            assert!(length < minimum);
            // 2 (2 R + skin), skin 0.2 R by default.
            assert!((minimum - 2.0 * (2e-3 + 0.2e-3)).abs() < 1e-15);
        }
        e => panic!("expected CellTooShort, got {e}"),
    }
}

/// The error a scene is refused with (panics if it is accepted).
fn refused(text: &str) -> bondlab::error::SceneError {
    match Scene::parse(text).and_then(|s| s.build(false)) {
        Ok(_) => panic!("accepted: {text}"),
        Err(e) => e,
    }
}

#[test]
fn bad_periodic_input_is_refused_naming_the_field() {
    let base = pair_scene(1.5e-3, 3.5e-3, true, "");
    let cases = [
        (
            "axes = []\nmin = [0.0, 0.0, 0.0]\nmax = [1.0, 1.0, 1.0]",
            "periodic.axes",
            "at least one",
        ),
        (
            "axes = [\"w\"]\nmin = [0.0, 0.0, 0.0]\nmax = [1.0, 1.0, 1.0]",
            "periodic.axes[0]",
            "\"x\"",
        ),
        (
            "axes = [\"x\", \"x\"]\nmin = [0.0, 0.0, 0.0]\nmax = [1.0, 1.0, 1.0]",
            "periodic.axes[1]",
            "twice",
        ),
        (
            "axes = [\"x\"]\nmin = [0.0, 0.0, 0.0]\nmax = [-1.0, 1.0, 1.0]",
            "periodic.max[0]",
            "min < max",
        ),
        (
            "axes = [\"x\"]\nmin = [0.0, 0.0, 0.0]\nmax = [nan, 1.0, 1.0]",
            "periodic.max[0]",
            "finite",
        ),
        // Particle 0 at 1.5 mm lies outside [2 mm, 1 m).
        (
            "axes = [\"x\"]\nmin = [2e-3, 0.0, 0.0]\nmax = [1.0, 1.0, 1.0]",
            "periodic.min",
            "particle 0",
        ),
        // 4 mm: shorter than twice (a diameter plus the skin) = 4.4 mm.
        (
            "axes = [\"x\"]\nmin = [0.0, 0.0, 0.0]\nmax = [4e-3, 1.0, 1.0]",
            "periodic.max[0]",
            "twice the longest",
        ),
        (
            "axes = [\"x\"]\nmin = [0.0, 0.0, 0.0]\nmax = [1.0, 1.0, 1.0]\nstrain_rate = [0.0, 1.0, 0.0]",
            "periodic.strain_rate[1]",
            "not a periodic axis",
        ),
        (
            "axes = [\"x\"]\nmin = [0.0, 0.0, 0.0]\nmax = [1.0, 1.0, 1.0]\nstrain_rate = [inf, 0.0, 0.0]",
            "periodic.strain_rate[0]",
            "finite",
        ),
    ];
    for (table, field, words) in cases {
        let text = format!("{base}\n[periodic]\n{table}\n");
        let e = refused(&text);
        assert_eq!(e.field, field, "{table}: {e}");
        assert!(e.reason.contains(words), "{table}: {e}");
    }
    // A bond of 5.9 mm in a 12 mm cell (a listed bond is taken at its
    // minimum image, at most half the cell): twice it plus the skin is more.
    let long = pair_scene(
        1.5e-3,
        7.4e-3,
        true,
        "[periodic]\naxes = [\"x\"]\nmin = [0.0, 0.0, 0.0]\nmax = [1.2e-2, 1.0, 1.0]",
    );
    let e = refused(&long);
    assert_eq!(e.field, "periodic.max[0]", "{e}");
    // A wall across a periodic axis.
    let wall = format!(
        "{base}\n[[wall]]\nname = \"w\"\npoint = [0.0, 0.0, -1e-3]\nnormal = [0.0, 0.6, 0.8]\nmaterial = \"rock\"\n\
         [periodic]\naxes = [\"y\"]\nmin = [0.0, -1.0, 0.0]\nmax = [1.0, 1.0, 1.0]\n"
    );
    let e = refused(&wall);
    assert_eq!(e.field, "wall[0].normal", "{e}");
}
