//! Scaffolding shared by the closed-form tests of a driven two-sphere pair
//! (linear_contact.rs, parallel_bond.rs, ding_zhang.rs).
//!
//! Sphere A sits at the origin and sphere B on the +x axis, touching (gap
//! exactly zero); both are driven by prescribed velocities, so their path is
//! known exactly and nothing is integrated from forces. Radii, positions,
//! velocities, spins and the time step are dyadic numbers (a few significant
//! bits times a power of two), so the geometry the engine computes is exact in
//! binary floating point and only the force arithmetic rounds; the tolerances
//! here budget for that round-off.
//!
//! Each test file uses only part of this module.
#![allow(dead_code)]

use bondlab::Vec3;
use bondlab::engine::{BreakEvent, PairStatus, Simulation};
use bondlab::laws::BondState;
use bondlab::laws::FailureMode;
use bondlab::scene::Scene;
use std::f64::consts::PI;

// ---------------------------------------------------------------- constants

pub const EPS: f64 = f64::EPSILON;
/// Reference radius, 2^-10 m (about 1 mm).
pub const R0: f64 = 0.0009765625;
/// (R_A, R_B): equal radii, then B smaller, then A smaller.
pub const RADII: [(f64, f64); 3] = [(R0, R0), (R0, 0.625 * R0), (0.625 * R0, R0)];
/// Time step, 2^-23 s.
pub const DT: f64 = 1.0 / 8_388_608.0;
/// Normal driving speed, 2^-4 m/s.
pub const V: f64 = 0.0625;
/// Normal displacement per step, V DT = 2^-27 m (about 7.5 nm).
pub const STEP: f64 = V * DT;
pub const ZERO: [f64; 3] = [0.0; 3];
/// A strength that is never reached.
pub const NEVER: f64 = 1.0e30;

/// Linear contact: modulus E*, Pa; stiffness ratio kappa*; friction coefficient mu.
pub const E_C: f64 = 1.0e10;
pub const KAPPA_C: f64 = 2.5;
pub const MU: f64 = 0.5;

/// Bond modulus E_b, Pa; kappa_b; lambda (0.75, so that the radius multiplier is tested).
pub const E_B: f64 = 1.0e10;
pub const KAPPA_B: f64 = 2.5;
pub const LAMBDA: f64 = 0.75;

/// Equal spin of both spheres for shearing a bond, rad/s.
pub const OMEGA: f64 = 128.0;
/// Scale of the opposite spins for bending, rad/s (omega_B = S r_a / R0).
pub const S_BEND: f64 = 64.0;
/// Spins about the normal for twist, rad/s (B forward, A backward).
pub const T_B: f64 = 512.0;
pub const T_A: f64 = 256.0;

// ---------------------------------------------------------------- tolerances

/// A single product such as k_n u, evaluated by the engine and by the test in
/// possibly different orders: at most ~6 roundings of eps/2 on each side.
pub const PRODUCT_TOL: f64 = 8.0 * EPS;

/// The Coulomb cap rescales F_s by limit/|F_s| (one division, one product per
/// component) and the report takes the norm again (three products, two sums,
/// a square root): at most ~4 eps relative between |F_s| and mu F_n.
pub const CAP_TOL: f64 = 4.0 * EPS;

/// Relative tolerance of a sum of `k` increments computed incrementally by
/// the engine (for the contact shear, increments of the same sign): each
/// addition rounds by at most eps/2 of the running sum, so k additions are
/// within k eps/2. Each increment is a product of constants, computed here in
/// a possibly different order, with an exact displacement or rotation:
/// - linear contact: the stiffness E pi r^2 / L / kappa (5 roundings), so the
///   increment differs from ours by at most ~6 eps;
/// - bonds: section and stiffness constants (pi, powers of R_b, E_b / L /
///   kappa: up to ~8 roundings), so within ~8 eps of ours.
///
/// (k + 16) eps covers both parts with margin.
pub fn sum_tol(k: u64) -> f64 {
    (k as f64 + 16.0) * EPS
}

/// Relative distance from a step boundary that a predicted crossing (a slip
/// of the contact, or a stress reaching a bond strength) must keep: the
/// engine's shear is within sum_tol (< 1e-13 for the contact) and its bond
/// stresses within sum_tol (< 1e-12) of ours, so a crossing at least 1e-6
/// inside a step cannot be moved to the neighbouring step by round-off.
/// Parameters that put a crossing closer make the test fail loudly instead of
/// flakily.
pub const MARGIN: f64 = 1e-6;

/// Asserts |actual - expected| <= tol.
#[track_caller]
pub fn close(actual: f64, expected: f64, tol: f64, what: &str) {
    assert!(
        (actual - expected).abs() <= tol,
        "{what}: got {actual:e}, expected {expected:e} (difference {:e}, tolerance {tol:e})",
        (actual - expected).abs()
    );
}

/// [`close`] on each component.
#[track_caller]
pub fn close_vec(actual: Vec3, expected: Vec3, tol: f64, what: &str) {
    for i in 0..3 {
        close(actual[i], expected[i], tol, &format!("{what}[{i}]"));
    }
}

// ---------------------------------------------------------------- the driven pair

/// One segment of prescribed motion, `steps` steps long, at velocity `v` and
/// angular velocity `w`.
#[derive(Clone, Copy)]
pub struct Seg {
    pub steps: u64,
    pub v: [f64; 3],
    pub w: [f64; 3],
}

pub fn seg(steps: u64, v: [f64; 3], w: [f64; 3]) -> Seg {
    Seg { steps, v, w }
}

/// A still sphere for `steps` steps.
pub fn still(steps: u64) -> Vec<Seg> {
    vec![seg(steps, ZERO, ZERO)]
}

/// Motions (of A, of B) for bending: opposite spins about z with zero contact
/// slip at zero gap (omega_A r_a = -omega_B r_b).
pub fn bend_spins(ra: f64, rb: f64, steps: u64) -> (Seg, Seg) {
    (
        seg(steps, ZERO, [0.0, 0.0, -S_BEND * rb / R0]),
        seg(steps, ZERO, [0.0, 0.0, S_BEND * ra / R0]),
    )
}

/// Signed count of steps of displacement (or rotation) at step `k` of a
/// motion that goes out for `turn` steps and then comes back at the same
/// speed: `k` up to `turn`, then `2 turn - k` (negative once past the start).
pub fn out_and_back(k: u64, turn: u64) -> i64 {
    if k <= turn {
        k as i64
    } else {
        2 * turn as i64 - k as i64
    }
}

/// A TOML float that parses back to exactly `x` (Rust's shortest round-trip form).
pub fn num(x: f64) -> String {
    format!("{x:e}")
}

fn vec3(v: [f64; 3]) -> String {
    format!("[{}, {}, {}]", num(v[0]), num(v[1]), num(v[2]))
}

/// The motion as TOML; segments of zero steps are left out (a duration must be positive).
fn segments(segs: &[Seg]) -> String {
    let items: Vec<String> = segs
        .iter()
        .filter(|s| s.steps > 0)
        .map(|s| {
            format!(
                "{{ duration = {}, velocity = {}, angular_velocity = {} }}",
                num(s.steps as f64 * DT),
                vec3(s.v),
                vec3(s.w)
            )
        })
        .collect();
    format!("[{}]", items.join(", "))
}

/// The body of the `[[contact_law]]` table between the spheres: the linear
/// contact with E_C, KAPPA_C and MU if `linear`, otherwise `law = "none"`.
pub fn contact_law_toml(linear: bool) -> String {
    if linear {
        format!(
            "law = \"linear\"\nmaterials = [\"rock\", \"rock\"]\nmodulus = {}\nstiffness_ratio = {}\nfriction = {}",
            num(E_C),
            num(KAPPA_C),
            num(MU)
        )
    } else {
        "law = \"none\"\nmaterials = [\"rock\", \"rock\"]".to_string()
    }
}

/// The body of a `[[bond_law]]` table for a parallel bond with E_B, KAPPA_B
/// and LAMBDA, the given strengths and normal update ("incremental" or
/// "absolute").
pub fn parallel_bond_toml(tensile: f64, shear: f64, normal_update: &str) -> String {
    format!(
        "law = \"parallel_bond\"\nmaterials = [\"rock\", \"rock\"]\nmodulus = {}\nstiffness_ratio = {}\n\
         radius_multiplier = {}\nnormal_update = \"{normal_update}\"\ntensile_strength = {}\nshear_strength = {}",
        num(E_B),
        num(KAPPA_B),
        num(LAMBDA),
        num(tensile),
        num(shear)
    )
}

/// Two touching spheres of radii `ra` (A, at the origin) and `rb` (B, on +x)
/// of one material "rock", driven by the segments `a` and `b`, run for as
/// many steps as `b` lasts. `contact_law` is the body of the `[[contact_law]]`
/// table; with a `bond_law` (the body of a `[[bond_law]]` table) the pair is
/// bonded when the scene is built.
pub fn driven_pair(ra: f64, rb: f64, contact_law: &str, bond_law: Option<&str>, a: &[Seg], b: &[Seg]) -> Simulation {
    let steps: u64 = b.iter().map(|s| s.steps).sum();
    let bond = match bond_law {
        Some(law) => format!("\n[[bond_law]]\n{law}\n\n[bonds]\ncreate = \"listed\"\npairs = [[0, 1]]\n"),
        None => String::new(),
    };
    let text = format!(
        r#"
[simulation]
steps = {steps}
time_step = {dt}

[[material]]
name = "rock"
density = 2650.0

[[particle]]
position = [0.0, 0.0, 0.0]
radius = {ra}
material = "rock"

[[particle]]
position = [{d}, 0.0, 0.0]
radius = {rb}
material = "rock"

[[contact_law]]
{contact_law}
{bond}
[[motion]]
particles = [0]
segments = {sa}

[[motion]]
particles = [1]
segments = {sb}
"#,
        dt = num(DT),
        ra = num(ra),
        rb = num(rb),
        d = num(ra + rb),
        sa = segments(a),
        sb = segments(b),
    );
    Scene::parse(&text)
        .and_then(|s| s.build(false))
        .unwrap_or_else(|e| panic!("{e}\n{text}"))
        .sim
}

// ---------------------------------------------------------------- closed forms

/// (k_n, k_s) of the linear contact in the spec's deformability form,
/// k_n = E* pi min(R_A, R_B)^2 / (R_A + R_B), k_s = k_n / kappa*, N/m.
pub fn contact_stiffness(ra: f64, rb: f64) -> (f64, f64) {
    let r = ra.min(rb);
    let kn = E_C * PI * r * r / (ra + rb);
    (kn, kn / KAPPA_C)
}

/// The bond constants of the spec.
pub struct Props {
    pub kn: f64,
    pub ks: f64,
    pub rb: f64,
    pub area: f64,
    pub inertia: f64,
    pub polar: f64,
}

/// R_b = lambda min(R_A, R_B), A_b = pi R_b^2, I_b = pi R_b^4 / 4,
/// J_b = pi R_b^4 / 2, kn_b = E_b / (R_A + R_B), ks_b = kn_b / kappa_b.
pub fn props(ra: f64, rb: f64) -> Props {
    let r = LAMBDA * ra.min(rb);
    let kn = E_B / (ra + rb);
    Props {
        kn,
        ks: kn / KAPPA_B,
        rb: r,
        area: PI * r.powi(2),
        inertia: PI * r.powi(4) / 4.0,
        polar: PI * r.powi(4) / 2.0,
    }
}

// ---------------------------------------------------------------- bond failure

/// Closed-form stresses of the bond at a step, as the law compares them.
#[derive(Clone, Copy, Debug)]
pub struct Stresses {
    /// Normal stress (with the beta_n term for Ding & Zhang), tension positive.
    pub sigma: f64,
    /// Shear stress (with the beta_s term for Ding & Zhang).
    pub tau: f64,
    /// Shear strength at this step (constant for the parallel bond,
    /// Mohr-Coulomb for Ding & Zhang).
    pub strength: f64,
}

/// The first step at which the closed-form stresses `at(k)` reach the
/// tensile strength or their shear strength, the mode (tension is checked
/// first, as the spec says) and the stresses at that step.
pub fn expected_break(last: u64, tensile: f64, at: impl Fn(u64) -> Stresses) -> (u64, FailureMode, Stresses) {
    for k in 1..=last {
        let s = at(k);
        let t = s.sigma / tensile;
        assert!(
            (t - 1.0).abs() > MARGIN,
            "step {k}: tension crossing within {MARGIN} of a step"
        );
        if t >= 1.0 {
            return (k, FailureMode::Tension, s);
        }
        assert!(
            s.strength > 0.0,
            "step {k}: the test path makes the shear strength vanish"
        );
        let r = s.tau / s.strength;
        assert!(
            (r - 1.0).abs() > MARGIN,
            "step {k}: shear crossing within {MARGIN} of a step"
        );
        if r >= 1.0 {
            return (k, FailureMode::Shear, s);
        }
    }
    panic!("no break predicted within {last} steps");
}

/// Advances until the first break (at most `last` steps); returns its step.
pub fn run_to_break(sim: &mut Simulation, last: u64) -> u64 {
    for _ in 0..last {
        sim.advance().unwrap();
        if !sim.breaks.is_empty() {
            return sim.step;
        }
        assert!(sim.bond(0).intact, "bond broken without a break record");
    }
    panic!("no break within {last} steps");
}

/// Checks what a break record says besides the stresses: step, time, the
/// pair (0, 1), the law and the mode.
#[track_caller]
pub fn assert_break_record(e: &BreakEvent, step: u64, law: &str, mode: FailureMode) {
    assert_eq!(e.step, step, "break step");
    assert_eq!(e.time, step as f64 * DT, "break time");
    assert_eq!((e.a, e.b), (0, 1), "break pair");
    assert_eq!(e.law, law);
    assert_eq!(e.mode, mode, "break mode");
}

/// After a break: the bond record is cleared and the pair reports `broken`.
#[track_caller]
pub fn assert_broken(sim: &Simulation) {
    assert!(!sim.bond(0).intact);
    let bond = sim.bond_state::<BondState>(0).unwrap();
    assert_eq!(bond.normal_force, 0.0);
    assert_eq!(bond.shear_force, Vec3::zeros());
    assert_eq!(bond.twist_moment, 0.0);
    assert_eq!(bond.bending_moment, Vec3::zeros());
    assert_eq!(sim.pair_report(0, 1).0, PairStatus::Broken);
    assert_eq!(sim.broken_bonds, 1);
    assert_eq!(sim.breaks.len(), 1, "a broken bond must not break again");
}
