//! The time integrators against closed-form solutions.
//!
//! - Free fall: velocity Verlet is exact for a constant acceleration, and
//!   leap-frog is exact for the trajectory whose velocity at -dt/2 is the
//!   initial velocity (YADE's convention); both to round-off.
//! - A harmonic oscillator (a bonded pair with one sphere held, moving along
//!   the bond axis only): the measured order of convergence in dt is 2 for
//!   velocity Verlet and for leap-frog compared at its own times, and 1 for
//!   leap-frog compared naively.
//! - A free bonded pair oscillating in all four modes for a million steps:
//!   the energy error of velocity Verlet is bounded by the scheme's modified
//!   energy and scales as dt^2; the mean error does not drift beyond a small
//!   geometric effect of the incremental bond law (strain^2 * dt).
//! - Stability: the critical estimate is PFC's formula, the oscillator is
//!   stable at it, and the true limit dt = 2 sqrt(m/k) is bracketed.
//! - Local damping: the decay of an oscillation per cycle, the equilibrium
//!   on a wall (exact with damped gravity; a chattering band that closes at
//!   first order in dt without), and free fall at (1 - alpha) g or g.
//!
//! Run `cargo test --release --test integrators -- --nocapture` to see the
//! measured orders and energy errors.

use bondlab::Vec3;
use bondlab::engine::Simulation;
use bondlab::scene::Scene;
use std::f64::consts::PI;

const EPS: f64 = f64::EPSILON;

/// Density of every sphere, kg/m^3.
const DENSITY: f64 = 2650.0;
/// Sphere radius, m.
const RADIUS: f64 = 1.0e-3;
/// Bond modulus, Pa.
const BOND_MODULUS: f64 = 1.0e9;
/// Bond normal to shear stiffness ratio.
const KAPPA: f64 = 2.5;

/// A float written so TOML reads back the same bits.
fn t(x: f64) -> String {
    format!("{x:?}")
}
fn t3(v: [f64; 3]) -> String {
    format!("[{}, {}, {}]", t(v[0]), t(v[1]), t(v[2]))
}

fn build(text: &str) -> (Simulation, u64) {
    let built = Scene::parse(text)
        .unwrap_or_else(|e| panic!("scene does not parse: {e}\n{text}"))
        .build(false)
        .unwrap_or_else(|e| panic!("scene does not build: {e}\n{text}"));
    (built.sim, built.steps)
}

fn advance(sim: &mut Simulation) {
    sim.advance().expect("the step stays finite");
}

/// Mass of a sphere of radius `r`, kg (as the engine computes it).
fn sphere_mass(r: f64) -> f64 {
    DENSITY * 4.0 / 3.0 * PI * r.powi(3)
}

// ---------------------------------------------------------------------------
// Free fall
// ---------------------------------------------------------------------------

/// One sphere, no interaction, under `gravity`.
fn free_fall_scene(
    integrator: &str,
    dt: f64,
    steps: u64,
    gravity: [f64; 3],
    v0: [f64; 3],
    damping: f64,
    damp_gravity: bool,
) -> String {
    format!(
        r#"
[simulation]
steps = {steps}
time_step = {dt}
integrator = "{integrator}"
gravity = {g}
local_damping = {damping}
damp_gravity = {damp_gravity}

[[material]]
name = "rock"
density = {DENSITY:?}

[[particle]]
position = {x0}
radius = {RADIUS:?}
material = "rock"
velocity = {v0}

[[contact_law]]
law = "none"
materials = ["rock", "rock"]
"#,
        dt = t(dt),
        g = t3(gravity),
        x0 = t3(X0),
        v0 = t3(v0),
        damping = t(damping),
    )
}

/// Runs a free fall and returns the largest deviation of the position and of
/// the stored velocity from `exact(t) -> (x, v)`, and the round-off
/// tolerances for them (see [`round_off_bounds`]).
fn free_fall_deviation(text: &str, exact: impl Fn(f64) -> (Vec3, Vec3)) -> (f64, f64, f64, f64) {
    let (mut sim, steps) = build(text);
    let dt = sim.settings.dt;
    let (mut dx, mut dv, mut max_x, mut max_v) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for _ in 0..steps {
        advance(&mut sim);
        let (x, v) = exact(sim.time);
        dx = dx.max((sim.particles.position[0] - x).norm());
        dv = dv.max((sim.particles.velocity[0] - v).norm());
        max_x = max_x.max(x.norm());
        max_v = max_v.max(v.norm());
    }
    let (tol_x, tol_v) = round_off_bounds(steps, dt, max_x, max_v);
    (dx, dv, tol_x, tol_v)
}

/// Worst-case round-off of n steps of kick-drift arithmetic with positions
/// up to `x` and velocities up to `v`: each step rounds the velocity update
/// (at most 2 eps |v| over the two half kicks) and the position update
/// (eps (|x| + |v| dt)). Velocity errors add up to 2 n eps v; position errors
/// add up to n eps (x + v dt) plus the velocity errors carried over the run
/// (at most n * 2 n eps v dt = 2 n eps v t). The factor 2 covers the rounding
/// of the acceleration itself (F = m g, then F / m).
fn round_off_bounds(n: u64, dt: f64, x: f64, v: f64) -> (f64, f64) {
    let n = n as f64;
    let t = n * dt;
    (2.0 * n * EPS * (x + v * dt + 2.0 * v * t), 2.0 * 2.0 * n * EPS * v)
}

const G: [f64; 3] = [0.7, -1.3, -9.81];
const V0: [f64; 3] = [0.4, -0.5, -2.0];
const X0: [f64; 3] = [0.1, -0.2, 0.3];

#[test]
fn velocity_verlet_free_fall_is_exact_to_round_off() {
    let (dt, steps) = (1.0e-3, 2000);
    let g = Vec3::from(G);
    let (x0, v0) = (Vec3::from(X0), Vec3::from(V0));
    let text = free_fall_scene("velocity_verlet", dt, steps, G, V0, 0.0, true);
    let (dx, dv, tol_x, tol_v) = free_fall_deviation(&text, |t| (x0 + v0 * t + g * (0.5 * t * t), v0 + g * t));
    println!("velocity Verlet free fall: |dx| = {dx:.2e} (bound {tol_x:.2e}), |dv| = {dv:.2e} (bound {tol_v:.2e})");
    assert!(
        dx <= tol_x,
        "position off the parabola by {dx:e} m, beyond round-off {tol_x:e} m"
    );
    assert!(
        dv <= tol_v,
        "velocity off v0 + g t by {dv:e} m/s, beyond round-off {tol_v:e} m/s"
    );
}

/// With v(-dt/2) = v0 the leap-frog positions are x0 + v0 t + g t^2/2 + g t dt/2
/// exactly, because v(n - 1/2) = v0 + n g dt and x_n = x0 + dt * sum_{k=1..n}
/// (v0 + k g dt). That is the exact free fall whose velocity at -dt/2 is v0
/// (then v(0) = v0 + g dt/2), and the stored velocity is v0 + g t_n, the exact
/// velocity at t_n - dt/2.
#[test]
fn leapfrog_free_fall_is_exact_for_an_initial_velocity_at_minus_half_step() {
    let (dt, steps) = (1.0e-3, 2000);
    let g = Vec3::from(G);
    let (x0, v0) = (Vec3::from(X0), Vec3::from(V0));
    let text = free_fall_scene("leapfrog", dt, steps, G, V0, 0.0, true);
    let (dx, dv, tol_x, tol_v) = free_fall_deviation(&text, |t| {
        (x0 + v0 * t + g * (0.5 * t * t) + g * (0.5 * t * dt), v0 + g * t)
    });
    println!("leap-frog free fall: |dx| = {dx:.2e} (bound {tol_x:.2e}), |dv| = {dv:.2e} (bound {tol_v:.2e})");
    assert!(dx <= tol_x, "position off by {dx:e} m, beyond round-off {tol_x:e} m");
    assert!(
        dv <= tol_v,
        "velocity off by {dv:e} m/s, beyond round-off {tol_v:e} m/s"
    );

    // Read naively (v(0) = v0) the trajectory is off by exactly g t dt / 2,
    // far above round-off: the half-step convention is what makes it exact.
    let (naive, _, _, _) = free_fall_deviation(&text, |t| (x0 + v0 * t + g * (0.5 * t * t), v0 + g * t));
    let offset = g.norm() * 0.5 * (steps as f64 * dt) * dt;
    assert!(
        (naive - offset).abs() <= tol_x,
        "naive deviation {naive:e} m should be g t dt / 2 = {offset:e} m"
    );
}

// ---------------------------------------------------------------------------
// The harmonic oscillator: a bonded pair, sphere 0 held, sphere 1 moving
// along the bond axis (x). The bond is the only interaction (the frictional
// contact is switched off), so the force on sphere 1 is exactly
// F = -k u + m g with k = kn_b * A_b = E_b / (2 R) * pi R^2 and u the
// stretch of the bond: nothing moves off the axis and nothing rotates
// (the branch vectors are parallel to the force, so there is no torque).
// ---------------------------------------------------------------------------

struct Oscillator {
    /// Mass of the moving sphere, kg.
    m: f64,
    /// Spring constant k = kn_b * A_b, N/m.
    k: f64,
    /// Angular frequency sqrt(k/m), rad/s.
    omega: f64,
}

impl Oscillator {
    fn new() -> Self {
        let m = sphere_mass(RADIUS);
        let k = BOND_MODULUS / (2.0 * RADIUS) * PI * RADIUS * RADIUS;
        Self {
            m,
            k,
            omega: (k / m).sqrt(),
        }
    }
    fn period(&self) -> f64 {
        2.0 * PI / self.omega
    }
}

/// Sphere 0 held at the origin, sphere 1 touching it on +x with velocity
/// `v0` along x, gravity `g` along x.
#[allow(clippy::too_many_arguments)]
fn oscillator_scene(
    integrator: &str,
    dt: f64,
    steps: u64,
    v0: f64,
    g: f64,
    damping: f64,
    supercritical: bool,
) -> String {
    format!(
        r#"
[simulation]
steps = {steps}
time_step = {dt}
allow_supercritical = {supercritical}
integrator = "{integrator}"
gravity = [{g}, 0.0, 0.0]
local_damping = {damping}

[[material]]
name = "rock"
density = {DENSITY:?}

[[particle]]
position = [0.0, 0.0, 0.0]
radius = {RADIUS:?}
material = "rock"
fixed = "all"

[[particle]]
position = [{x1}, 0.0, 0.0]
radius = {RADIUS:?}
material = "rock"
velocity = [{v0}, 0.0, 0.0]

[[contact_law]]
law = "none"
materials = ["rock", "rock"]

[[bond_law]]
law = "parallel_bond"
materials = ["rock", "rock"]
modulus = {BOND_MODULUS:?}
stiffness_ratio = {KAPPA:?}
tensile_strength = 1e15
shear_strength = 1e15

[bonds]
create = "listed"
pairs = [[0, 1]]
"#,
        dt = t(dt),
        g = t(g),
        v0 = t(v0),
        damping = t(damping),
        x1 = t(2.0 * RADIUS),
    )
}

/// The exact motion u(t) = u_eq + C cos(w t) + S sin(w t) of the bond stretch.
struct Exact {
    omega: f64,
    u_eq: f64,
    c: f64,
    s: f64,
}

impl Exact {
    fn u(&self, t: f64) -> f64 {
        let (sn, cs) = (self.omega * t).sin_cos();
        self.u_eq + self.c * cs + self.s * sn
    }
    fn v(&self, t: f64) -> f64 {
        let (sn, cs) = (self.omega * t).sin_cos();
        self.omega * (self.s * cs - self.c * sn)
    }
    /// Through u(0) = 0 with velocity v0 at time `t0`.
    fn through(o: &Oscillator, g: f64, v0: f64, t0: f64) -> Self {
        let u_eq = o.m * g / o.k;
        let c = -u_eq;
        // v(t0) = w (S cos(w t0) - C sin(w t0)) = v0.
        let (sn, cs) = (o.omega * t0).sin_cos();
        let s = (v0 / o.omega + c * sn) / cs;
        Self {
            omega: o.omega,
            u_eq,
            c,
            s,
        }
    }
}

/// Largest absolute errors of a run: stretch (m) and velocity (m/s).
struct Errors {
    u: f64,
    v: f64,
}

/// Largest errors of the stretch and of the stored velocity over the
/// `samples_per_period` evenly spaced times a period of a run of `periods`
/// periods with `per_period` steps a period. The velocity is compared with
/// the exact one at the time `t_n + velocity_lag * dt`.
#[allow(clippy::too_many_arguments)]
fn oscillator_errors(
    integrator: &str,
    per_period: u64,
    periods: u64,
    samples_per_period: u64,
    g: f64,
    v0: f64,
    exact: &Exact,
    velocity_lag: f64,
) -> Errors {
    let o = Oscillator::new();
    let dt = o.period() / per_period as f64;
    let steps = per_period * periods;
    let (mut sim, _) = build(&oscillator_scene(integrator, dt, steps, v0, g, 0.0, false));
    let every = per_period / samples_per_period;
    assert_eq!(
        every * samples_per_period,
        per_period,
        "sample times must be step times"
    );
    let x_rest = 2.0 * RADIUS;
    let mut e = Errors { u: 0.0, v: 0.0 };
    for n in 1..=steps {
        advance(&mut sim);
        if n % every == 0 {
            let t = sim.time;
            let u = sim.particles.position[1].x - x_rest;
            let v = sim.particles.velocity[1].x;
            e.u = e.u.max((u - exact.u(t)).abs());
            e.v = e.v.max((v - exact.v(t + velocity_lag * dt)).abs());
        }
    }
    e
}

/// A list of numbers in scientific notation, for printing.
fn sci(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{x:.3e}")).collect();
    format!("[{}]", parts.join(", "))
}

/// Observed orders log2(e(dt) / e(dt/2)) of a sequence of errors at halving dt.
fn orders(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

/// Steps per period of the convergence runs: omega dt from 2 pi / 32 = 0.2
/// (well inside the asymptotic range, where the leading error term
/// dominates the next by (omega dt)^2 ~ 4 %) down to 2 pi / 512.
const RESOLUTIONS: [u64; 5] = [32, 64, 128, 256, 512];
/// Errors are sampled at 32 times a period, common to every resolution.
const SAMPLES: u64 = 32;
/// Three periods: long enough for the phase error (which grows with t) to
/// dominate, short enough for round-off (1e-13 of the amplitude) to be
/// negligible against the finest error (1e-4 of the amplitude).
const PERIODS: u64 = 3;

/// Bounds on a measured order of 2: the next term of the error expansion is
/// (omega dt)^2 ~ 4 % of the leading one at the coarsest step, which moves
/// the measured order by at most log2(1.04) ~ 0.06.
const SECOND_ORDER: std::ops::RangeInclusive<f64> = 1.9..=2.1;
/// Bounds on a measured order of 1. The first-order part of the naive
/// position error is the initial-velocity offset, (u_eq / A) (omega dt) / 2
/// ~ 0.35 omega dt of the amplitude A; the second-order part is the phase
/// error omega t (omega dt)^2 / 24 ~ 0.8 (omega dt)^2 at omega t = 6 pi. Their
/// ratio, 2.2 omega dt, is below 0.11 from 128 steps a period on, which moves
/// the measured order by at most log2(1.11 / 1.055) ~ 0.07.
const FIRST_ORDER: std::ops::RangeInclusive<f64> = 0.9..=1.1;
/// Steps per period of the naive comparison: the order is read from 128 on.
const NAIVE_RESOLUTIONS: [u64; 6] = [64, 128, 256, 512, 1024, 2048];

/// Gravity and initial velocity of the convergence runs: gravity shifts the
/// equilibrium by u_eq = m g / k, so the sphere starts off equilibrium with a
/// non-zero force (which is what separates leap-frog's readings of v0); the
/// initial velocity gives a comparable amplitude. Both are set from a target
/// of 1e-6 m, a strain of 5e-4.
fn convergence_load(o: &Oscillator) -> (f64, f64) {
    let u_eq = 1.0e-6;
    (u_eq * o.k / o.m, 1.0e-6 * o.omega)
}

/// Relative errors of convergence runs (gravity and initial velocity from
/// [`convergence_load`], [`PERIODS`] periods sampled [`SAMPLES`] times each)
/// at each number of steps a period in `resolutions`: the stretch errors over
/// the amplitude and the velocity errors over amplitude * omega, against the
/// exact motion `exact(dt)` of each run, with the velocity compared at
/// `t_n + velocity_lag * dt`. Also returns the amplitude of the last run.
fn relative_errors(
    integrator: &str,
    resolutions: &[u64],
    exact: impl Fn(f64) -> Exact,
    velocity_lag: f64,
) -> (Vec<f64>, Vec<f64>, f64) {
    let o = Oscillator::new();
    let (g, v0) = convergence_load(&o);
    let (mut eu, mut ev) = (Vec::new(), Vec::new());
    let mut amplitude = 0.0;
    for &n in resolutions {
        let exact = exact(o.period() / n as f64);
        amplitude = (exact.c.powi(2) + exact.s.powi(2)).sqrt();
        let e = oscillator_errors(integrator, n, PERIODS, SAMPLES, g, v0, &exact, velocity_lag);
        eu.push(e.u / amplitude);
        ev.push(e.v / (amplitude * o.omega));
    }
    (eu, ev, amplitude)
}

#[test]
fn velocity_verlet_oscillator_converges_at_second_order_in_positions_and_velocities() {
    let o = Oscillator::new();
    let (g, v0) = convergence_load(&o);
    let (eu, ev, _) = relative_errors("velocity_verlet", &RESOLUTIONS, |_| Exact::through(&o, g, v0, 0.0), 0.0);
    let (pu, pv) = (orders(&eu), orders(&ev));
    println!("velocity Verlet: relative errors u {}, v {}", sci(&eu), sci(&ev));
    println!("velocity Verlet: measured orders u {pu:.3?}, v {pv:.3?}");
    for p in pu.iter().chain(&pv) {
        assert!(
            SECOND_ORDER.contains(p),
            "measured order {p} is not 2: u {pu:?}, v {pv:?}"
        );
    }
}

/// Leap-frog read at its own times: the initial velocity is v(-dt/2), so the
/// exact solution it approximates depends on dt through its initial data,
/// and the stored velocity after n steps is compared with the exact velocity
/// at t_n - dt/2.
#[test]
fn leapfrog_oscillator_converges_at_second_order_when_compared_at_half_steps() {
    let o = Oscillator::new();
    let (g, v0) = convergence_load(&o);
    let exact = |dt: f64| Exact::through(&o, g, v0, -0.5 * dt);
    let (eu, ev, amplitude) = relative_errors("leapfrog", &RESOLUTIONS, exact, -0.5);
    let (pu, pv) = (orders(&eu), orders(&ev));
    println!(
        "leap-frog at half steps: relative errors u {}, v {} (amplitude {amplitude:.3e} m)",
        sci(&eu),
        sci(&ev)
    );
    println!("leap-frog at half steps: measured orders u {pu:.3?}, v {pv:.3?}");
    for p in pu.iter().chain(&pv) {
        assert!(
            SECOND_ORDER.contains(p),
            "measured order {p} is not 2: u {pu:?}, v {pv:?}"
        );
    }
}

/// Leap-frog compared naively, as if its initial velocity were v(0) and its
/// stored velocity were at t_n: both readings are off by half a step of
/// acceleration, a(0) dt / 2 for the initial velocity and a(t) dt / 2 for
/// every stored velocity, so the error is first order in dt. (With a zero
/// initial force the initial-velocity part would be second order; gravity
/// makes it first order here.)
#[test]
fn leapfrog_oscillator_compared_naively_converges_at_first_order_only() {
    let o = Oscillator::new();
    let (g, v0) = convergence_load(&o);
    let (eu, ev, _) = relative_errors("leapfrog", &NAIVE_RESOLUTIONS, |_| Exact::through(&o, g, v0, 0.0), 0.0);
    let (pu, pv) = (orders(&eu), orders(&ev));
    println!("leap-frog naive: relative errors u {}, v {}", sci(&eu), sci(&ev));
    println!("leap-frog naive: measured orders u {pu:.3?}, v {pv:.3?}");
    // From 128 steps a period on, where the first-order term dominates.
    for p in pu[1..].iter().chain(&pv[1..]) {
        assert!(
            FIRST_ORDER.contains(p),
            "measured order {p} is not 1: u {pu:?}, v {pv:?}"
        );
    }
}

// ---------------------------------------------------------------------------
// Energy of a free bonded pair over a million steps
// ---------------------------------------------------------------------------

/// Two equal spheres bonded along x, centred on the origin, both free, no
/// gravity, no damping, no frictional contact. Sphere 1 gets velocity
/// (u, s, 0) and sphere 0 the opposite, so the linear momentum is zero and
/// the bond is stretched (u) and sheared (s); the spins (+-tw, +-b, wz) twist
/// (tw) and bend (b) it, and the common spin wz = -2.5 s / R cancels the
/// orbital angular momentum 2 m R s of the shear velocities
/// (I = 0.4 m R^2), so the pair does not tumble.
fn free_pair_scene(time_step: &str, steps: u64, amplitude: f64) -> String {
    let (u, s, tw, b) = (0.05 * amplitude, 0.03 * amplitude, 40.0 * amplitude, 25.0 * amplitude);
    let wz = -2.5 * s / RADIUS;
    format!(
        r#"
[simulation]
steps = {steps}
time_step = {time_step}
integrator = "velocity_verlet"

[[material]]
name = "rock"
density = {DENSITY:?}

[[particle]]
position = [{xa}, 0.0, 0.0]
radius = {RADIUS:?}
material = "rock"
velocity = {va}
angular_velocity = {wa}

[[particle]]
position = [{xb}, 0.0, 0.0]
radius = {RADIUS:?}
material = "rock"
velocity = {vb}
angular_velocity = {wb}

[[contact_law]]
law = "none"
materials = ["rock", "rock"]

[[bond_law]]
law = "parallel_bond"
materials = ["rock", "rock"]
modulus = {BOND_MODULUS:?}
stiffness_ratio = {KAPPA:?}
tensile_strength = 1e15
shear_strength = 1e15

[bonds]
create = "listed"
pairs = [[0, 1]]
"#,
        xa = t(-RADIUS),
        xb = t(RADIUS),
        va = t3([-u, -s, 0.0]),
        vb = t3([u, s, 0.0]),
        wa = t3([-tw, -b, wz]),
        wb = t3([tw, b, wz]),
    )
}

/// The largest angular frequency of the free pair's normal modes. With
/// k_n = kn_b A_b, k_s = k_n / kappa, sphere mass m and inertia I = 0.4 m R^2
/// (lambda = 1, so R_b = R and the contact point is at distance R from each
/// centre):
/// - stretch (relative motion along the axis, reduced mass m/2): 2 k_n / m;
/// - bending (equal and opposite spins, relative rotation 2 theta, moment
///   stiffness kn_b I_b = k_n R^2 / 4): 2 kn_b I_b / I = 1.25 k_n / m;
/// - twist (ks_b J_b = k_s R^2 / 2): 2 ks_b J_b / I = 2.5 k_s / m;
/// - shear: opposite transverse displacements y and equal spins theta give a
///   contact slip 2 y - 2 R theta; with zero angular momentum
///   (I theta = -m R y) that is 7 y, so the frequency^2 is 7 k_s / m.
fn free_pair_max_omega() -> f64 {
    let m = sphere_mass(RADIUS);
    let kn = BOND_MODULUS / (2.0 * RADIUS) * PI * RADIUS * RADIUS;
    let ks = kn / KAPPA;
    let w2 = [2.0 * kn / m, 1.25 * kn / m, 2.5 * ks / m, 7.0 * ks / m];
    w2.iter().cloned().fold(0.0, f64::max).sqrt()
}

/// Velocity Verlet's bound on the energy error of a linear system: for each
/// normal mode of frequency w the scheme conserves exactly the modified
/// energy H~ = E - (w dt)^2 / 8 * w^2 q^2 (per unit mass), so
/// 0 <= E - H~ <= r H~ with r = (w dt)^2 / 4 / (1 - (w dt)^2 / 4). Summing over
/// the modes and using E0 >= H~: |E - E0| <= r_max E0. The error is bounded
/// for all time, O(dt^2), and has no secular part.
fn verlet_energy_bound(omega: f64, dt: f64) -> f64 {
    let q = (omega * dt).powi(2) / 4.0;
    q / (1.0 - q)
}

struct EnergyRun {
    /// max |E - E0| / E0.
    max_error: f64,
    /// Mean of (E - E0) / E0 over each tenth of the run.
    tenths: [f64; 10],
}

fn free_pair_energy(time_step: &str, steps: u64, amplitude: f64) -> (EnergyRun, f64) {
    let (mut sim, _) = build(&free_pair_scene(time_step, steps, amplitude));
    let dt = sim.settings.dt;
    let e0 = sim.energy().total();
    let tenth = steps / 10;
    let mut run = EnergyRun {
        max_error: 0.0,
        tenths: [0.0; 10],
    };
    for n in 1..=steps {
        advance(&mut sim);
        let rel = (sim.energy().total() - e0) / e0;
        run.max_error = run.max_error.max(rel.abs());
        run.tenths[((n - 1) / tenth) as usize] += rel / tenth as f64;
    }
    assert!(sim.bonds[0].intact, "the bond must hold (strengths are 1e15 Pa)");
    (run, dt)
}

/// One million steps at a tenth of the critical estimate (w_max dt = 0.13,
/// so the bound from the scheme is 4.3e-3).
///
/// - Bound: the bond is linear to within its geometric non-linearity (the
///   normal turns by at most ~1e-4 rad at these amplitudes), far below the
///   1 % allowed on top of the linear bound.
/// - O(dt^2): the same time at 2 dt multiplies the bound by
///   4 (1 - q) / (1 - 4 q) = 4.05 (q = (w dt)^2 / 4) for the top mode and by
///   nearer 4 for the others; the run's maximum also depends on how the
///   modes' phases line up, which differs between the runs: +-7 %.
/// - Drift: velocity Verlet has none for a linear system. The incremental
///   bond law is not exactly linear, and it evaluates each step's
///   increments in the end-of-step geometry (normal and branch vectors),
///   which is not time-symmetric: a shear oscillation (the normal rocks)
///   drifts at a rate proportional to dt and to the strain squared.
///   At strains of ~5e-5 that is far below 1 % of the bound over the run; at
///   a tenth of the amplitude the drift is below the averaging noise, which
///   is what separates it from a drift of the integrator (which would not
///   depend on the amplitude).
#[test]
#[cfg_attr(debug_assertions, ignore = "2.5e6 steps: run with --release")]
fn velocity_verlet_energy_error_is_bounded_second_order_and_does_not_drift_over_a_million_steps() {
    let steps = 1_000_000;
    let auto = "\"auto\"\nsafety_factor = 0.1";
    let (run, dt) = free_pair_energy(auto, steps, 1.0);
    let omega = free_pair_max_omega();
    let bound = verlet_energy_bound(omega, dt);
    let drift = run.tenths[9] - run.tenths[0];
    println!(
        "free bonded pair, 1e6 steps, w_max dt = {:.4}: max|E - E0|/E0 = {:.3e} (bound {:.3e}); \
         mean error by tenths {}; drift first to last tenth {drift:.3e}",
        omega * dt,
        run.max_error,
        bound,
        sci(&run.tenths),
    );
    assert!(
        run.max_error <= 1.01 * bound,
        "energy error {} above the symplectic bound {bound}",
        run.max_error
    );
    assert!(
        drift.abs() <= 0.01 * bound,
        "secular drift {drift:e} of the mean energy error (bound {bound:e})"
    );

    let (run2, dt2) = free_pair_energy(&t(2.0 * dt), steps / 2, 1.0);
    assert_eq!(dt2, 2.0 * dt);
    let ratio = run2.max_error / run.max_error;
    println!(
        "free bonded pair at 2 dt: max|E - E0|/E0 = {:.3e}, ratio to dt {ratio:.3}",
        run2.max_error
    );
    assert!(
        (3.8..=4.3).contains(&ratio),
        "energy error should scale as dt^2, ratio {ratio}"
    );

    // A tenth of the amplitude. The relative energy error of a linear
    // system does not depend on the amplitude, so a drift of the integrator
    // would stay the same; the geometric drift, relative to E0, goes as the
    // strain squared and falls 100-fold. Asserting a 10-fold fall leaves
    // room for the averaging noise of the tenths.
    let (run3, _) = free_pair_energy(auto, steps, 0.1);
    let drift3 = run3.tenths[9] - run3.tenths[0];
    println!(
        "free bonded pair at 1/10 amplitude: max|E - E0|/E0 = {:.3e}, drift {drift3:.3e}",
        run3.max_error
    );
    assert!(run3.max_error <= 1.01 * bound);
    assert!(
        drift3.abs() <= 0.1 * drift.abs(),
        "drift {drift3:e} at 1/10 amplitude vs {drift:e}"
    );
}

/// The geometric drift above comes from measuring the increments in the
/// end-of-step geometry. Measured in the mid-step geometry
/// (`increment_geometry = "midstep"`, time-symmetric to second order) the
/// same million steps drift far less: at least 20 times less is asserted
/// (about 230 times was measured when this test was written), while the
/// bounded oscillating error, which belongs to the integrator, is unchanged.
#[test]
#[cfg_attr(debug_assertions, ignore = "2e6 steps: run with --release")]
fn midstep_increments_remove_most_of_the_geometric_energy_drift() {
    let steps = 1_000_000;
    let auto = "\"auto\"\nsafety_factor = 0.1";
    let (current, dt) = free_pair_energy(auto, steps, 1.0);
    let (sim, _) = build(&free_pair_scene(auto, 1, 1.0));
    assert_eq!(sim.settings.dt, dt);
    let midstep_scene = free_pair_scene(auto, steps, 1.0).replacen(
        "[simulation]\n",
        "[simulation]\nincrement_geometry = \"midstep\"\n",
        1,
    );
    let (mut sim, _) = build(&midstep_scene);
    let e0 = sim.energy().total();
    let tenth = steps / 10;
    let (mut first, mut last, mut max_error) = (0.0, 0.0, 0.0f64);
    for n in 1..=steps {
        advance(&mut sim);
        let rel = (sim.energy().total() - e0) / e0;
        max_error = max_error.max(rel.abs());
        if n <= tenth {
            first += rel / tenth as f64;
        } else if n > steps - tenth {
            last += rel / tenth as f64;
        }
    }
    let drift_current = current.tenths[9] - current.tenths[0];
    let drift_midstep = last - first;
    let bound = verlet_energy_bound(free_pair_max_omega(), dt);
    println!(
        "free bonded pair, 1e6 steps: drift current {drift_current:.3e}, midstep {drift_midstep:.3e} \
         (ratio {:.0}); max error current {:.3e}, midstep {max_error:.3e} (bound {bound:.3e})",
        drift_current.abs() / drift_midstep.abs(),
        current.max_error
    );
    assert!(max_error <= 1.01 * bound);
    assert!(
        drift_midstep.abs() * 20.0 <= drift_current.abs(),
        "midstep drift {drift_midstep:e} vs current {drift_current:e}"
    );
}

// ---------------------------------------------------------------------------
// Stability and the critical time step
// ---------------------------------------------------------------------------

/// Runs the oscillator without gravity from the rest length with velocity
/// v0 for `steps` steps, or until the stretch exceeds `give_up` m; returns
/// the largest |stretch| and the largest energy over the initial one.
fn oscillator_amplitude(integrator: &str, dt: f64, steps: u64, v0: f64, give_up: f64) -> (f64, f64) {
    let (mut sim, _) = build(&oscillator_scene(integrator, dt, steps, v0, 0.0, 0.0, true));
    let e0 = sim.energy().total();
    let (mut max_u, mut max_e) = (0.0f64, 0.0f64);
    for _ in 0..steps {
        advance(&mut sim);
        max_u = max_u.max((sim.particles.position[1].x - 2.0 * RADIUS).abs());
        max_e = max_e.max(sim.energy().total() / e0);
        if max_u > give_up {
            break;
        }
    }
    (max_u, max_e)
}

/// PFC's estimate for the held-sphere oscillator, from the engine's own
/// documentation: min(sqrt(m / k_t), sqrt(I / k_r)) with k_t = max(kn, ks) A_b
/// and k_r = max(kn_b I_b, ks_b J_b) + ks_b A_b |branch|^2.
#[test]
fn critical_estimate_is_the_pfc_formula_and_lies_below_the_true_limit() {
    let o = Oscillator::new();
    let (mut sim, _) = build(&oscillator_scene("velocity_verlet", 1e-9, 1, 0.0, 0.0, 0.0, false));
    let estimate = sim.critical_time_step();
    let r = RADIUS;
    let kn_b = BOND_MODULUS / (2.0 * r);
    let ks_b = kn_b / KAPPA;
    let (area, inertia, polar) = (PI * r * r, PI * r.powi(4) / 4.0, PI * r.powi(4) / 2.0);
    let k_rot = (kn_b * inertia).max(ks_b * polar) + ks_b * area * r * r;
    let expected = (o.m / o.k).sqrt().min((0.4 * o.m * r * r / k_rot).sqrt());
    println!(
        "critical estimate {estimate:.4e} s, sqrt(m/k) {:.4e} s",
        (o.m / o.k).sqrt()
    );
    // Same formula evaluated in a different order: a few ulps.
    assert!(
        (estimate - expected).abs() <= 1e-14 * expected,
        "estimate {estimate:e}, formula {expected:e}"
    );
    assert!(estimate <= (o.m / o.k).sqrt() && estimate < 2.0 / o.omega);
}

/// For a single mass on a spring to ground, u_{n+1} - 2 u_n + u_{n-1} =
/// -(w dt)^2 u_n for both integrators (they differ only in where the velocity
/// is read), stable iff w dt < 2. On the stable side velocity Verlet's
/// modified energy bounds the stretch by v0 / (w sqrt(1 - (w dt)^2 / 4)); the
/// leap-frog run starts from the rest length, where the force is zero, so
/// its v(-dt/2) = v0 gives the same positions and the same bound. On the
/// unstable side the amplification per step is |lambda| = |c| + sqrt(c^2 - 1)
/// with c = 1 - (w dt)^2 / 2, i.e. 1.09 at 0.1 % past the limit: 1e6-fold
/// growth takes about 160 steps.
#[test]
fn oscillator_is_stable_at_the_estimate_and_the_true_limit_is_two_over_omega() {
    let o = Oscillator::new();
    let v0 = 1.0e-6 * o.omega;
    let (mut sim, _) = build(&oscillator_scene("velocity_verlet", 1e-9, 1, v0, 0.0, 0.0, false));
    let estimate = sim.critical_time_step();
    let limit = 2.0 / o.omega;
    let bound = |dt: f64| v0 / (o.omega * (1.0 - (o.omega * dt).powi(2) / 4.0).sqrt());
    let steps = 20_000;
    for integrator in ["velocity_verlet", "leapfrog"] {
        for (label, dt) in [("estimate", estimate), ("0.999 limit", 0.999 * limit)] {
            let (a, e) = oscillator_amplitude(integrator, dt, steps, v0, 1.0);
            println!(
                "{integrator} at the {label} (w dt = {:.4}): max stretch {a:.4e} m (bound {:.4e} m), max E/E0 {e:.4}",
                o.omega * dt,
                bound(dt)
            );
            // The bound holds exactly for the linear recurrence; 1e-9 covers
            // the round-off of positions (1e-19 m) and of the incremental
            // bond force over the run, relative to a 1e-6 m amplitude.
            assert!(a <= bound(dt) * (1.0 + 1e-9), "{integrator} unstable at the {label}");
            if integrator == "velocity_verlet" {
                // The energy starts at rest length (E0 = H~) and is bounded by
                // the modified energy, with the same round-off allowance.
                let r = verlet_energy_bound(o.omega, dt);
                assert!(e - 1.0 <= r * (1.0 + 1e-9), "energy {e} E0 beyond {} E0", 1.0 + r);
            }
        }
        let give_up = 1e6 * bound(0.999 * limit);
        let (a, e) = oscillator_amplitude(integrator, 1.001 * limit, steps, v0, give_up);
        println!("{integrator} at 1.001 limit: max stretch {a:.4e} m, max E/E0 {e:.3e}");
        // A millionfold amplitude of the stable bound is a 1e12-fold energy.
        assert!(a > give_up && e > 1e12, "{integrator} should blow up past 2 / omega");
    }
}

// ---------------------------------------------------------------------------
// Local damping
// ---------------------------------------------------------------------------

/// Cundall's local damping scales the force by (1 + alpha) while the sphere
/// moves away from equilibrium (force opposing velocity) and by (1 - alpha)
/// while it comes back, so in continuous time each half cycle ends with
/// v^2 multiplied by (1 - alpha) / (1 + alpha) and the amplitude of each
/// successive same-side peak by (1 - alpha) / (1 + alpha).
#[test]
fn local_damping_decays_an_oscillation_by_one_minus_alpha_over_one_plus_alpha_per_cycle() {
    let o = Oscillator::new();
    let alpha = 0.2;
    let per_period = 400;
    let dt = o.period() / per_period as f64;
    let v0 = 1.0e-6 * o.omega;
    let steps = 6 * per_period;
    let (mut sim, _) = build(&oscillator_scene("velocity_verlet", dt, steps, v0, 0.0, alpha, false));
    let mut u = Vec::with_capacity(steps as usize + 1);
    u.push(0.0);
    for _ in 0..steps {
        advance(&mut sim);
        u.push(sim.particles.position[1].x - 2.0 * RADIUS);
    }
    let peaks: Vec<f64> = (1..u.len() - 1)
        .filter(|&i| u[i] > u[i - 1] && u[i] >= u[i + 1] && u[i] > 0.0)
        .map(|i| u[i])
        .collect();
    let ratios: Vec<f64> = peaks.windows(2).map(|w| w[1] / w[0]).collect();
    let expected = (1.0 - alpha) / (1.0 + alpha);
    println!(
        "damped oscillator: peaks {}, ratios {ratios:.5?} (continuous theory {expected:.5})",
        sci(&peaks)
    );
    assert!(ratios.len() >= 4, "expected several cycles, got peaks {peaks:?}");
    // Two error sources, both of order (w dt)^2 = 2.5e-4 here: peaks are
    // read at step times, at most dt/2 from the true maximum, which lowers
    // a peak by at most (w dt / 2)^2 / 2; and the scheme itself is second
    // order away from the switches of the damping sign. The tolerance
    // (w dt)^2 still tells a decay of (1 - alpha)/(1 + alpha) from, say, a
    // damping applied to only one half kick, (1 - alpha/2)/(1 + alpha/2).
    let tol = (o.omega * dt).powi(2);
    for r in &ratios {
        assert!(
            (r / expected - 1.0).abs() <= tol,
            "peak ratio {r} vs {expected} (tolerance {tol:e})"
        );
    }
}

/// A sphere dropped onto a wall, with local damping alpha = 0.3, run for 300
/// natural periods at w dt = 0.05 / `refine`. Returns, over the last 150
/// periods, the largest and the mean relative deviation of the overlap from
/// the static equilibrium m g / k_n, and w dt.
fn settle_on_wall(damp_gravity: bool, refine: u64) -> (f64, f64, f64) {
    let (modulus, g, alpha) = (1.0e8, 9.81, ALPHA_WALL);
    let m = sphere_mass(RADIUS);
    let kn = modulus * PI * RADIUS; // E* pi R^2 / R for a sphere on a wall
    let omega = (kn / m).sqrt();
    let dt = 0.05 / omega / refine as f64;
    let steps = (300.0 * 2.0 * PI / (omega * dt)) as u64;
    let text = format!(
        r#"
[simulation]
steps = {steps}
time_step = {dt}
gravity = [0.0, 0.0, {g}]
local_damping = {alpha}
damp_gravity = {damp_gravity}

[[material]]
name = "rock"
density = {DENSITY:?}

[[particle]]
position = [0.0, 0.0, {z0}]
radius = {RADIUS:?}
material = "rock"

[[wall]]
name = "floor"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "rock"

[[contact_law]]
law = "linear"
materials = ["rock", "rock"]
modulus = {modulus:?}
stiffness_ratio = 2.5
friction = 0.5
"#,
        dt = t(dt),
        g = t(-g),
        alpha = t(alpha),
        z0 = t(RADIUS),
    );
    let (mut sim, steps) = build(&text);
    let u_eq = m * g / kn;
    let (mut worst, mut mean) = (0.0f64, 0.0);
    for n in 0..steps {
        advance(&mut sim);
        if n >= steps / 2 {
            let dev = (RADIUS - sim.particles.position[0].z) / u_eq - 1.0;
            worst = worst.max(dev.abs());
            mean += dev / (steps - steps / 2) as f64;
        }
    }
    (worst, mean, omega * dt)
}

const ALPHA_WALL: f64 = 0.3;

/// Damping only acts while the sphere moves, so the static equilibrium is
/// the overlap m g / k_n with or without damped gravity. With damped gravity
/// the damped force is the unbalanced force, each cycle multiplies the
/// amplitude by (1 - alpha)/(1 + alpha) = 0.54, and after 150 periods the
/// sphere is at rest to round-off.
///
/// Without it, the damped force is the contact force, about m g near
/// equilibrium: a damping impulse alpha m g dt / 2 per half kick, far larger
/// than the unbalanced force, that flips the sign of a smaller velocity
/// within one kick instead of removing it. An oscillation whose velocity
/// amplitude is below alpha g dt / 2 therefore survives (a chattering limit
/// cycle): the overlap stays within alpha g dt / (2 w) = (alpha / 2)(w dt) of
/// m g / k_n (relative), around a mean at m g / k_n, and that band closes at
/// first order in dt. So both reach the same equilibrium, the undamped-
/// gravity one only as dt -> 0.
#[test]
fn a_sphere_resting_on_a_wall_reaches_the_same_equilibrium_with_and_without_damped_gravity() {
    let (worst, mean, _) = settle_on_wall(true, 1);
    println!("resting sphere, damped gravity: max |u/u_eq - 1| = {worst:.3e}, mean {mean:.3e}");
    // Round-off: the centre height (1e-3 m) carries eps * 1e-3 = 2e-19 m, 6e-10
    // of the 3.5e-10 m overlap; a factor 10 for the rounding of k_n u and m g.
    assert!(
        worst <= 1e-8,
        "with damped gravity the sphere should rest at m g / k_n, off by {worst:e}"
    );

    let mut bands = Vec::new();
    for refine in [1, 2] {
        let (worst, mean, wdt) = settle_on_wall(false, refine);
        let band = 0.5 * ALPHA_WALL * wdt;
        println!(
            "resting sphere, undamped gravity, w dt = {wdt:.4}: max |u/u_eq - 1| = {worst:.3e} \
             (band (alpha/2) w dt = {band:.3e}), mean {mean:.3e}"
        );
        // The contact force is m g (1 + dev), so the damping impulse, and the
        // band, are larger by at most the deviation itself (< 1 %).
        assert!(worst <= 1.01 * band, "chatter {worst:e} beyond the band {band:e}");
        // The mean of an oscillation over 150 periods is within
        // amplitude / (pi * 150) < amplitude / 100 of its centre.
        assert!(
            mean.abs() <= band / 100.0,
            "chatter centred at {mean:e}, not at m g / k_n"
        );
        bands.push(worst);
    }
    let ratio = bands[1] / bands[0];
    println!("resting sphere, undamped gravity: chatter ratio at dt / 2 = {ratio:.4}");
    // First order: halving dt halves the band (to the 1 % of the bound above).
    assert!(
        (ratio - 0.5).abs() <= 0.02,
        "chatter should close at first order in dt, ratio {ratio}"
    );
}

/// With damp_gravity the whole force of a free sphere is gravity, damped to
/// (1 - alpha) m g while the velocity has the sign of gravity (component by
/// component); without it nothing is damped. Either way the acceleration is
/// constant, so both integrators stay exact (leap-frog for its v(-dt/2)).
/// The initial velocity has the sign of gravity in every component so that
/// the damping acts from the first kick on.
#[test]
fn damped_gravity_slows_free_fall_by_one_minus_alpha_and_undamped_gravity_does_not() {
    let alpha = 0.3;
    let (dt, steps) = (1.0e-3, 2000);
    let (x0, v0) = (Vec3::from(X0), Vec3::from(V0));
    for integrator in ["velocity_verlet", "leapfrog"] {
        for damp_gravity in [true, false] {
            let a = Vec3::from(G) * if damp_gravity { 1.0 - alpha } else { 1.0 };
            let lag = if integrator == "leapfrog" { 1.0 } else { 0.0 };
            let text = free_fall_scene(integrator, dt, steps, G, V0, alpha, damp_gravity);
            let (dx, dv, tol_x, tol_v) = free_fall_deviation(&text, |t| {
                (x0 + v0 * t + a * (0.5 * t * t + lag * 0.5 * t * dt), v0 + a * t)
            });
            println!(
                "{integrator}, damp_gravity = {damp_gravity}: |dx| = {dx:.2e} (bound {tol_x:.2e}), |dv| = {dv:.2e} (bound {tol_v:.2e})"
            );
            assert!(
                dx <= tol_x && dv <= tol_v,
                "{integrator}, damp_gravity = {damp_gravity}: not a fall at {a:?}"
            );
        }
    }
}

// ---------------------------------------------------------------------------
// Placement of driven particles
// ---------------------------------------------------------------------------

/// One held sphere driven through two segments of 37 and 23 steps, placed as
/// `positions` says.
fn placed_scene(positions: &str) -> String {
    format!(
        r#"
[simulation]
steps = 60
time_step = 1e-6

[[material]]
name = "rock"
density = {DENSITY:?}

[[particle]]
position = [0.0060006, 0.0090009, 0.0180018]
radius = {RADIUS:?}
material = "rock"

[[contact_law]]
law = "none"
materials = ["rock", "rock"]

[[motion]]
particles = [0]
positions = "{positions}"
segments = [{{ duration = 3.7e-5, velocity = [0.01, 0.015, 0.03], angular_velocity = [0.0, 0.0, 5.0] }},
            {{ duration = 2.3e-5, velocity = [-0.03, 0.02, -0.001] }}]
"#
    )
}

/// `from_segment_start` places a driven sphere at x0 + v ((n - n0) dt) to
/// the bit (fix move linear's arithmetic, anchored afresh at each segment),
/// where the step-by-step drift wanders off by ulps; `frozen` keeps it where
/// it started while its velocity stays the prescribed one.
#[test]
fn driven_positions_from_segment_start_are_fix_move_linear_bit_for_bit_and_frozen_ones_stay() {
    let v = [Vec3::new(0.01, 0.015, 0.03), Vec3::new(-0.03, 0.02, -0.001)];
    let dt = 1e-6;
    let x0 = Vec3::new(0.0060006, 0.0090009, 0.0180018);
    let (mut sim, steps) = build(&placed_scene("from_segment_start"));
    let (mut drift, _) = build(&placed_scene("integrated"));
    let (mut frozen, _) = build(&placed_scene("frozen"));
    let mut anchor = (x0, 0u64);
    let mut drifted_off = false;
    for n in 1..=steps {
        if n == 38 {
            anchor = (sim.particles.position[0], 37);
        }
        advance(&mut sim);
        advance(&mut drift);
        advance(&mut frozen);
        let vel = if n <= 37 { v[0] } else { v[1] };
        let delta = (n - anchor.1) as f64 * dt;
        let want = Vec3::from_fn(|k, _| anchor.0[k] + vel[k] * delta);
        assert_eq!(sim.particles.position[0], want, "step {n}");
        drifted_off |= drift.particles.position[0] != want;
        assert_eq!(frozen.particles.position[0], x0, "frozen, step {n}");
        assert_eq!(frozen.particles.velocity[0], vel, "frozen velocity, step {n}");
    }
    assert!(drifted_off, "the drift should differ from fix move linear by some ulps");
}
