//! LAMMPS's classic pair styles as bondlab laws (`lammps_gran_hooke`,
//! `lammps_gran_hooke_history`, `lammps_gran_hertz_history`): the argument
//! list resolved as LAMMPS's `settings()` does, the closed-form forces at
//! rest, the shear history zeroed on separation, the empty state of
//! gran/hooke, and bad argument lists refused naming the key. Their
//! agreement with LAMMPS itself is `tests/crosscheck_lammps.rs`.

use bondlab::Vec3;
use bondlab::geometry::{BodyState, PairBodies, sphere_sphere_at_rest};
use bondlab::laws::{
    ClassicArgs, ContactLaw, LammpsGranHertzHistory, LammpsGranHooke, LammpsGranHookeHistory, ShearHistory,
};
use bondlab::scene::Scene;

#[test]
fn null_kt_and_gamma_t_and_dampflag_resolve_as_lammps_settings_does() {
    let a = ClassicArgs::new(7000.0, None, 40.0, None, 0.5, true, false);
    assert_eq!(a.kt, 7000.0 * 2.0 / 7.0);
    assert_eq!(a.gamma_t, 20.0);
    let b = ClassicArgs::new(7000.0, Some(1.0), 40.0, Some(3.0), 0.5, false, true);
    assert_eq!((b.kt, b.gamma_t, b.limit_damping), (1.0, 0.0, true));
}

fn body(x: f64, vy: f64, r: f64) -> BodyState {
    BodyState {
        position: Vec3::new(x, 0.0, 0.0),
        velocity: Vec3::new(0.0, vy, 0.0),
        angular_velocity: Vec3::zeros(),
        radius: r,
        mass: 0.01,
    }
}

/// One step of `law` for spheres at x = 0 (R 1 mm) and `xb` (R 0.5 mm), B
/// sliding along y at `vy`.
fn step<L: ContactLaw>(law: &L, xb: f64, vy: f64, state: &mut L::State) -> bondlab::laws::Response {
    let (a, b) = (body(0.0, 0.0, 1e-3), body(xb, vy, 0.5e-3));
    let mut k = sphere_sphere_at_rest(&a, &b, 1e-6);
    let raw = PairBodies::of(&a, &b, bondlab::Quat::identity(), bondlab::Quat::identity());
    k.advance = true;
    k.bodies = Some(&raw);
    law.apply(&k, &bondlab::geometry::YadeGeometry::IDENTITY, state)
}

#[test]
fn undamped_normal_forces_at_rest_are_kn_delta_and_kn_sqrt_delta_reff_delta() {
    let args = ClassicArgs::new(1e5, None, 0.0, None, 0.5, false, false);
    let delta = 1e-5;
    let xb = 1.5e-3 - delta;
    let hooke = step(&LammpsGranHooke { args }, xb, 0.0, &mut ());
    let history = step(&LammpsGranHookeHistory { args }, xb, 0.0, &mut ShearHistory::default());
    let hertz = step(&LammpsGranHertzHistory { args }, xb, 0.0, &mut ShearHistory::default());
    let reff = 1e-3 * 0.5e-3 / 1.5e-3;
    for (got, want) in [
        (hooke.normal_force, 1e5 * delta),
        (history.normal_force, 1e5 * delta),
        (hertz.normal_force, 1e5 * (delta * reff).sqrt() * delta),
    ] {
        assert!((got - want).abs() <= 1e-9 * want, "{got} against {want}");
    }
}

#[test]
fn shear_history_slides_at_the_coulomb_limit_and_is_zeroed_when_apart() {
    let law = LammpsGranHookeHistory {
        args: ClassicArgs::new(1e5, Some(1e5), 0.0, None, 0.3, false, false),
    };
    let xb = 1.5e-3 - 1e-5;
    let mut h = ShearHistory::default();
    let mut last = step(&law, xb, 0.0, &mut h);
    for _ in 0..200 {
        last = step(&law, xb, 0.5, &mut h);
    }
    // 200 steps of 0.5 um would load 10 N; the limit is 0.3 x 1 N.
    assert!((last.shear_force - 0.3 * last.normal_force).abs() < 1e-12, "{last:?}");
    assert!((h.shear.norm() * 1e5 - 0.3).abs() < 1e-12, "{h:?}");
    step(&law, 1.6e-3, 0.5, &mut h);
    assert_eq!(h, ShearHistory::default());
}

#[test]
fn gran_hooke_keeps_no_state() {
    assert_eq!(std::mem::size_of::<<LammpsGranHooke as ContactLaw>::State>(), 0);
    assert!(<LammpsGranHooke as ContactLaw>::HISTORY.is_empty());
}

const SCENE: &str = r#"
[simulation]
steps = 10
time_step = 1.0e-7

[[material]]
name = "glass"
density = 2500.0

[[particle]]
position = [0.0, 0.0, 0.0]
radius = 1.0e-3
material = "glass"

[[particle]]
position = [1.99e-3, 0.0, 0.0]
radius = 1.0e-3
material = "glass"

[[contact_law]]
law = "LAW"
materials = ["glass", "glass"]
kn = 1.0e5
gamma_n = 0.0
xmu = 0.5
dampflag = 1
"#;

fn scene(law: &str, extra: &str) -> String {
    SCENE.replace("LAW", law) + extra
}

#[test]
fn each_classic_style_is_named_in_a_scene_and_runs() {
    for law in [
        "lammps_gran_hooke",
        "lammps_gran_hooke_history",
        "lammps_gran_hertz_history",
    ] {
        let mut b = Scene::parse(&scene(law, "kt = 2.0e4\nlimit_damping = true\n"))
            .unwrap_or_else(|e| panic!("{law}: {e}"))
            .build(false)
            .unwrap_or_else(|e| panic!("{law}: {e}"));
        for _ in 0..10 {
            b.sim.advance().unwrap();
        }
        let (_, r) = b.sim.pair_report(0, 1);
        assert!(r.normal_force > 0.0, "{law}: {r:?}");
    }
}

#[test]
fn bad_classic_arguments_are_refused_naming_the_key() {
    for (law, extra, field) in [
        ("lammps_gran_hooke_history", "", "dampflag"),
        ("lammps_gran_hooke_history", "kt = 0.0\n", "contact_law[0].kt"),
        ("lammps_gran_hertz_history", "kt = -1.0\n", "contact_law[0].kt"),
        ("lammps_gran_hooke", "gamma_t = -1.0\n", "contact_law[0].gamma_t"),
        ("lammps_gran_hooke", "stiffness = 1.0\n", "stiffness"),
    ] {
        let mut text = scene(law, extra);
        if field == "dampflag" {
            text = text.replace("dampflag = 1", "dampflag = 2");
        }
        let err = Scene::parse(&text)
            .and_then(|s| s.build(false).map(|_| ()))
            .expect_err(law)
            .to_string();
        assert!(err.contains(field), "{law} {extra:?}: {err}");
    }
    let err = Scene::parse(&scene("lammps_gran_hooke", "xmu = 2.0e4\n").replace("xmu = 0.5\n", ""))
        .and_then(|s| s.build(false).map(|_| ()))
        .expect_err("xmu")
        .to_string();
    assert!(err.contains("contact_law[0].xmu") && err.contains("10000"), "{err}");
}

#[test]
fn a_wall_under_a_classic_style_is_refused() {
    let text = scene("lammps_gran_hooke_history", "")
        + r#"
[[wall]]
name = "floor"
point = [0.0, 0.0, -1.0e-3]
normal = [0.0, 0.0, 1.0]
material = "glass"
"#;
    let err = Scene::parse(&text)
        .and_then(|s| s.build(false).map(|_| ()))
        .expect_err("wall")
        .to_string();
    assert!(
        err.contains("wall[0].material") && err.contains("lammps_gran_hooke_history"),
        "{err}"
    );
}
