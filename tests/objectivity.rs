//! Objectivity of the bond and contact laws: forces and moments are
//! properties of the relative motion, not of the frame they are seen in.
//!
//! (a) A loaded bonded pair and the same pair rotated by a finite rotation,
//!     driven along rotated paths: every force, moment, position, velocity
//!     and orientation of the second is the rotation of the first's.
//! (b) A preloaded bonded pair turned as a rigid body: |Fn|, |Fs|, |Mt|,
//!     |Mb| stay constant to round-off and the vectors turn with the pair.
//!     Moving the centres on exact chords instead stretches an incremental
//!     bond at first order in dt, by an amount predicted exactly.
//! (c) The same for a linear frictional contact under compression with a
//!     shear history, with equal and unequal radii.
//!
//! Every law here is incremental in the contact frame, so what a rigid
//! rotation does to it depends on the discrete motion fed to it; the
//! comments of `end_point_velocity` and `chord_velocity` explain the two
//! prescribed motions used and why.
//!
//! Run `cargo test --release --test objectivity -- --nocapture` to see the
//! measured deviations.

use bondlab::engine::Simulation;
use bondlab::laws::Response;
use bondlab::model::{DofMask, MotionSegment};
use bondlab::scene::Scene;
use bondlab::{Quat, Vec3};
use std::f64::consts::PI;

const EPS: f64 = f64::EPSILON;
const BOND_MODULUS: f64 = 1.0e9;
/// Effective modulus E* of the linear contact, Pa.
const CONTACT_MODULUS: f64 = 1.0e9;
const DENSITY: f64 = 2650.0;
/// Time step, s: w dt ~ 0.05 for the normal modes of these pairs (the build
/// checks it is below the critical estimate).
const DT: f64 = 1.0e-7;
/// Steps per loading segment.
const SEGMENT_STEPS: u64 = 40;

fn t(x: f64) -> String {
    format!("{x:?}")
}
fn t3(v: Vec3) -> String {
    format!("[{}, {}, {}]", t(v.x), t(v.y), t(v.z))
}

/// A constant-velocity segment of prescribed motion.
#[derive(Clone, Copy)]
struct Segment {
    steps: Option<u64>,
    velocity: Vec3,
    spin: Vec3,
}

#[derive(Clone)]
struct Body {
    position: Vec3,
    radius: f64,
    velocity: Vec3,
    spin: Vec3,
    /// Prescribed motion (all degrees of freedom), if any.
    segments: Vec<Segment>,
}

#[derive(Clone, Copy, PartialEq)]
enum Law {
    /// A parallel bond, incremental or absolute normal update, without the
    /// frictional contact in parallel (so the bond law is seen alone).
    Bond(&'static str),
    /// A linear frictional contact between unbonded spheres.
    Contact,
}

fn pair_scene(bodies: &[Body; 2], law: Law) -> String {
    let mut s = format!(
        r#"
[simulation]
steps = 1
time_step = {dt}

[[material]]
name = "rock"
density = {DENSITY:?}
"#,
        dt = t(DT)
    );
    for b in bodies {
        s += &format!(
            "\n[[particle]]\nposition = {}\nradius = {}\nmaterial = \"rock\"\nvelocity = {}\nangular_velocity = {}\n",
            t3(b.position),
            t(b.radius),
            t3(b.velocity),
            t3(b.spin)
        );
    }
    for (i, b) in bodies.iter().enumerate() {
        if b.segments.is_empty() {
            continue;
        }
        let segs: Vec<String> = b
            .segments
            .iter()
            .map(|g| {
                let d = g
                    .steps
                    .map(|n| format!("duration = {}, ", t(n as f64 * DT)))
                    .unwrap_or_default();
                format!(
                    "{{ {d}velocity = {}, angular_velocity = {} }}",
                    t3(g.velocity),
                    t3(g.spin)
                )
            })
            .collect();
        s += &format!("\n[[motion]]\nparticles = [{i}]\nsegments = [{}]\n", segs.join(", "));
    }
    match law {
        Law::Bond(update) => {
            s += &format!(
                r#"
[[contact_law]]
law = "none"
materials = ["rock", "rock"]

[[bond_law]]
law = "parallel_bond"
materials = ["rock", "rock"]
modulus = {BOND_MODULUS:?}
stiffness_ratio = 2.5
normal_update = "{update}"
tensile_strength = 1e15
shear_strength = 1e15

[bonds]
create = "listed"
pairs = [[0, 1]]
"#
            )
        }
        Law::Contact => {
            s += &format!(
                r#"
[[contact_law]]
law = "linear"
materials = ["rock", "rock"]
modulus = {CONTACT_MODULUS:?}
stiffness_ratio = 2.5
friction = 0.5
"#
            )
        }
    }
    s
}

fn build(bodies: &[Body; 2], law: Law) -> Simulation {
    let text = pair_scene(bodies, law);
    Scene::parse(&text)
        .unwrap_or_else(|e| panic!("scene does not parse: {e}\n{text}"))
        .build(false)
        .unwrap_or_else(|e| panic!("scene does not build: {e}\n{text}"))
        .sim
}

fn advance(sim: &mut Simulation) {
    sim.advance().expect("the step stays finite");
}

fn still() -> Segment {
    Segment {
        steps: None,
        velocity: Vec3::zeros(),
        spin: Vec3::zeros(),
    }
}

/// Loading of a bonded pair: sphere 0 held, sphere 1 driven to stretch,
/// shear, bend and twist the bond one after the other, then all at once, then
/// held. The loads reach ~4e-8 m of displacement and ~4e-5 rad of rotation.
fn bond_loading() -> Vec<Segment> {
    let (s, w) = (0.01, 10.0);
    let seg = |velocity: Vec3, spin: Vec3| Segment {
        steps: Some(SEGMENT_STEPS),
        velocity,
        spin,
    };
    vec![
        seg(Vec3::new(s, 0.0, 0.0), Vec3::zeros()),
        seg(Vec3::new(0.0, s, -0.6 * s), Vec3::zeros()),
        seg(Vec3::zeros(), Vec3::new(0.0, w, 0.4 * w)),
        seg(Vec3::zeros(), Vec3::new(w, 0.0, 0.0)),
        seg(
            Vec3::new(0.3 * s, -0.5 * s, 0.2 * s),
            Vec3::new(0.7 * w, -0.4 * w, 0.5 * w),
        ),
        still(),
    ]
}
const LOADING_STEPS: u64 = 5 * SEGMENT_STEPS;

fn bonded_pair(ra: f64, rb: f64) -> [Body; 2] {
    [
        Body {
            position: Vec3::zeros(),
            radius: ra,
            velocity: Vec3::zeros(),
            spin: Vec3::zeros(),
            segments: vec![still()],
        },
        Body {
            position: Vec3::new(ra + rb, 0.0, 0.0),
            radius: rb,
            velocity: Vec3::zeros(),
            spin: Vec3::zeros(),
            segments: bond_loading(),
        },
    ]
}

/// The pair rotated by `q` about the origin: positions, velocities, spins
/// and every prescribed segment.
fn rotated(bodies: &[Body; 2], q: &Quat) -> [Body; 2] {
    bodies.clone().map(|b| Body {
        position: q * b.position,
        velocity: q * b.velocity,
        spin: q * b.spin,
        segments: b
            .segments
            .iter()
            .map(|g| Segment {
                steps: g.steps,
                velocity: q * g.velocity,
                spin: q * g.spin,
            })
            .collect(),
        ..b
    })
}

fn report(sim: &Simulation) -> Response {
    sim.pair_report(0, 1).1
}

/// A finite rotation about an axis that is not special for the pair.
fn finite_rotation() -> Quat {
    Quat::from_axis_angle(&nalgebra::Unit::new_normalize(Vec3::new(0.3, -1.0, 0.6)), 2.1)
}

// ---------------------------------------------------------------------------
// (a) A rotated copy of a loaded pair
// ---------------------------------------------------------------------------

/// Scene 2 is scene 1 rotated by a finite rotation Q (2.1 rad): the loading
/// path is rotated too, and after it sphere 1 is released and oscillates
/// freely. At every step the forces, moments, positions, velocities and
/// orientations of scene 2 must be Q applied to those of scene 1, and every
/// scalar (normal force, shear force, twist, bending) the same.
#[test]
fn rotating_a_loaded_bonded_pair_rotates_its_forces_moments_and_motion() {
    let q = finite_rotation();
    let pair = bonded_pair(1.0e-3, 0.8e-3);
    let mut one = build(&pair, Law::Bond("incremental"));
    let mut two = build(&rotated(&pair, &q), Law::Bond("incremental"));
    for i in 0..2 {
        two.particles.orientation[i] = q * one.particles.orientation[i];
    }
    let free_steps = 600;
    let total = LOADING_STEPS + free_steps;
    let mut worst = [0.0f64; 5]; // force, moment, scalars, position, velocity
    let mut worst_angle = 0.0f64;
    let (mut f_scale, mut m_scale, mut x_scale, mut v_scale) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for n in 1..=total {
        advance(&mut one);
        advance(&mut two);
        if n == LOADING_STEPS {
            // Release sphere 1: it keeps the last prescribed velocity and spin.
            for sim in [&mut one, &mut two] {
                sim.particles.fixed[1] = DofMask::NONE;
                sim.particles.schedule[1] = None;
            }
        }
        let (r1, r2) = (report(&one), report(&two));
        f_scale = f_scale.max(r1.force_on_b.norm());
        m_scale = m_scale.max(r1.moment_on_b.norm());
        worst[0] = worst[0].max((r2.force_on_b - q * r1.force_on_b).norm());
        worst[1] = worst[1].max((r2.moment_on_b - q * r1.moment_on_b).norm());
        let scalars = [
            (r1.normal_force, r2.normal_force, f_scale),
            (r1.shear_force, r2.shear_force, f_scale),
            (r1.twist_moment, r2.twist_moment, m_scale),
            (r1.bending_moment, r2.bending_moment, m_scale),
        ];
        for (a, b, scale) in scalars {
            worst[2] = worst[2].max((a - b).abs() / scale);
        }
        for i in 0..2 {
            let p = &one.particles;
            let p2 = &two.particles;
            x_scale = x_scale.max(p.position[i].norm());
            v_scale = v_scale.max(p.velocity[i].norm());
            worst[3] = worst[3].max((p2.position[i] - q * p.position[i]).norm());
            worst[4] = worst[4].max((p2.velocity[i] - q * p.velocity[i]).norm());
            worst_angle = worst_angle.max(p2.orientation[i].angle_to(&(q * p.orientation[i])));
        }
    }
    assert!(one.bond(0).intact && two.bond(0).intact);
    let (rel_f, rel_m) = (worst[0] / f_scale, worst[1] / m_scale);
    println!(
        "rotated copy over {total} steps: |F2 - Q F1| / |F| = {rel_f:.2e}, |M2 - Q M1| / |M| = {rel_m:.2e}, \
         scalars {:.2e}, |x2 - Q x1| = {:.2e} m, |v2 - Q v1| = {:.2e} m/s, orientation {:.2e} rad",
        worst[2], worst[3], worst[4], worst_angle
    );
    // Round-off: the rotated inputs differ from exact rotations by ~eps, and
    // each step adds a few eps to every incremental quantity (a chain of
    // about ten roundings from the velocities to a force increment); in the
    // worst case these add up linearly, to 10 N eps (1.8e-12 here).
    let tol = 10.0 * total as f64 * EPS;
    assert!(
        rel_f <= tol && rel_m <= tol && worst[2] <= tol,
        "forces/moments not objective: {worst:?}"
    );
    // Positions and velocities accumulate a few eps of themselves a step, the
    // orientation a few eps (rad) a step: the same 10 N eps, times their scale.
    assert!(worst[3] <= tol * x_scale, "positions differ by {} m", worst[3]);
    assert!(worst[4] <= tol * v_scale, "velocities differ by {} m/s", worst[4]);
    assert!(
        worst_angle <= 10.0 * total as f64 * EPS,
        "orientations differ by {worst_angle} rad"
    );
    // The test means something only if the pair is loaded in all four modes.
    let r = report(&one);
    assert!(r.normal_force != 0.0 && r.shear_force > 0.0 && r.twist_moment != 0.0 && r.bending_moment > 0.0);
}

// ---------------------------------------------------------------------------
// (b) and (c): rigid rotations
// ---------------------------------------------------------------------------

/// Prescribed velocities for one step of a rigid rotation at angular
/// velocity `omega` about the point `c`, for a law whose normal force is
/// incremental (the bond): v = omega x (z - c), where z is the end-of-step
/// position, z - c = (I - [a]x)^-1 (x - c) with a = omega dt, i.e.
/// ((x - c) + a x (x - c) + a (a . (x - c))) / (1 + |a|^2).
///
/// Why the end of the step: the engine takes a step's increments from the
/// relative velocity of the contact point evaluated in the end-of-step
/// geometry, vc = v_B - v_A + omega x (b_B - b_A) = v_B - v_A - omega x d_end.
/// A prescribed velocity is constant over a step, so the centres move on a
/// chord; only with v = omega x (z - c) at the end point is vc zero, and so
/// the increments. The price is that the centres do not stay on the circle:
/// each step scales the distance normal to the axis by 1 / sqrt(1 + |a|^2),
/// a drift of the geometry of first order in dt that an incremental law does
/// not feel (see `rigid_rotation_along_exact_chords_stretches_an_incremental_bond_at_first_order_in_dt`
/// for the other choice).
fn end_point_velocity(x: Vec3, c: Vec3, omega: Vec3, dt: f64) -> Vec3 {
    let a = omega * dt;
    let y = x - c;
    let z = (y + a.cross(&y) + a * a.dot(&y)) / (1.0 + a.norm_squared());
    omega.cross(&z)
}

/// Prescribed velocities for one step of a rigid rotation that keeps the
/// distance exact, for a law whose normal force comes from the distance (the
/// contact): the centres move on exact chords of their circles, each step
/// turning about the axis e through `c` by beta = asin(|omega| dt), and the
/// spheres spin at omega. For a centre at y = x - c, with y' = R_e(beta) y,
/// the velocity is (y' - y) / dt = omega x y' + (1 - cos beta) / dt * y'_perp
/// (y'_perp: the part normal to e), so for a pair whose line of centres d'
/// is normal to the axis, vc = (1 - cos beta) / dt * d': purely normal (for
/// a spin about the line of centres, y' = y is along the axis and v = 0). The
/// shear increment is zero and the normal force (from the distance) does not
/// change; an incremental normal force would grow (first order in dt).
fn chord_velocity(x: Vec3, c: Vec3, omega: Vec3, dt: f64) -> Vec3 {
    let phi = omega.norm() * dt;
    let e = omega / omega.norm();
    let beta = phi.asin();
    let y = x - c;
    let y1 = Quat::from_axis_angle(&nalgebra::Unit::new_unchecked(e), beta) * y;
    let perp = y1 - e * e.dot(&y1);
    omega.cross(&y1) + perp * (one_minus_cos_asin(phi) / dt)
}

/// 1 - cos(asin(phi)) = phi^2 / (1 + sqrt(1 - phi^2)), without cancellation.
fn one_minus_cos_asin(phi: f64) -> f64 {
    phi * phi / (1.0 + (1.0 - phi * phi).sqrt())
}

/// Drives both spheres for one step with the given velocities and spin
/// `omega`, by replacing their prescribed motion with one segment.
fn drive_one_step(sim: &mut Simulation, velocity: [Vec3; 2], omega: Vec3) {
    for (i, v) in velocity.into_iter().enumerate() {
        let s = sim.particles.schedule[i].expect("both spheres are driven") as usize;
        sim.schedules[s].segments = vec![MotionSegment {
            end_time: f64::INFINITY,
            velocity: v,
            angular_velocity: omega,
        }];
    }
    advance(sim);
}

/// The four magnitudes a rigid rotation must leave alone.
fn magnitudes(r: &Response) -> [f64; 4] {
    [
        r.normal_force.abs(),
        r.shear_force,
        r.twist_moment.abs(),
        r.bending_moment,
    ]
}

/// Which axis to turn about, relative to the pair's normal n.
#[derive(Clone, Copy, Debug)]
enum Axis {
    /// Normal to n: the pair tumbles.
    Tumble,
    /// Along n: the pair spins about its line of centres.
    Spin,
    /// At 50 degrees to n.
    Oblique,
}

fn axis(kind: Axis, n: Vec3) -> Vec3 {
    let p = n.cross(&Vec3::new(0.2, 0.5, -0.8)).normalize();
    match kind {
        Axis::Tumble => p,
        Axis::Spin => n,
        Axis::Oblique => (n * 50f64.to_radians().cos() + p * 50f64.to_radians().sin()).normalize(),
    }
}

#[derive(Clone)]
struct Rotation {
    /// Largest relative change of each magnitude over the rotation.
    change: [f64; 4],
    /// The response before and after.
    before: Response,
    after: Response,
    /// The normal before and after.
    n_before: Vec3,
    n_after: Vec3,
    /// The distance between the centres before.
    distance_before: f64,
    /// The axis and the rotation angle |omega| t.
    axis: Vec3,
    angle: f64,
}

/// Loads a pair, then turns it as a rigid body about the middle of its
/// centres for `steps` steps of angle `phi` = |omega| dt each.
fn rigid_rotation(
    mut sim: Simulation,
    loading_steps: u64,
    kind: Axis,
    steps: u64,
    phi: f64,
    velocity: fn(Vec3, Vec3, Vec3, f64) -> Vec3,
) -> Rotation {
    for _ in 0..loading_steps {
        advance(&mut sim);
    }
    let k = sim.pair_kinematics(0, 1);
    let (n_before, distance_before) = (k.normal, k.distance);
    let before = report(&sim);
    let e = axis(kind, n_before);
    let omega = e * (phi / DT);
    let m0 = magnitudes(&before);
    let mut change = [0.0f64; 4];
    for _ in 0..steps {
        let p = &sim.particles;
        let c = (p.position[0] + p.position[1]) * 0.5;
        let v = [
            velocity(p.position[0], c, omega, DT),
            velocity(p.position[1], c, omega, DT),
        ];
        drive_one_step(&mut sim, v, omega);
        let m = magnitudes(&report(&sim));
        for k in 0..4 {
            // A contact carries no moments: their change is absolute (zero).
            let scale = if m0[k] > 0.0 { m0[k] } else { 1.0 };
            change[k] = change[k].max((m[k] - m0[k]).abs() / scale);
        }
    }
    Rotation {
        change,
        before,
        after: report(&sim),
        n_before,
        n_after: sim.pair_kinematics(0, 1).normal,
        distance_before,
        axis: e,
        angle: steps as f64 * phi,
    }
}

/// Asserts each relative change of a magnitude is within its tolerance.
fn assert_within(changes: &[f64], tols: &[f64], what: &str) {
    for (k, (c, tol)) in changes.iter().zip(tols).enumerate() {
        assert!(c <= tol, "{what}: magnitude {k} changed by {c:e} (tolerance {tol:e})");
    }
}

/// Relative distance between two vectors.
fn rel(a: Vec3, b: Vec3) -> f64 {
    (a - b).norm() / b.norm()
}

const ROTATION_STEPS: u64 = 1500;
/// 1e-3 rad a step, 1.5 rad in all.
const PHI: f64 = 1.0e-3;

/// Round-off of the magnitudes over a rotation. The increments are zero in
/// exact arithmetic, but vc sums four terms of size |v| (~10 m/s here), each
/// rounded to eps |v|; a step's spurious displacement is then a few
/// eps |v| dt = eps phi |y|, against the displacement (or rotation times
/// bond radius) `load` that the magnitude stands for. Each frame transport
/// also rounds the stored vectors by a few eps. In the worst case all of it
/// adds up linearly over the steps: 10 N eps (1 + phi |y| / load).
fn rotation_tolerance(steps: u64, reach: f64, load: f64) -> f64 {
    10.0 * steps as f64 * EPS * (1.0 + PHI * reach / load)
}

/// The displacement each of |Fn|, |Fs|, |Mt|, |Mb| stands for in a bond:
/// |Fn| / (kn_b A), |Fs| / (ks_b A), and for the moments the rotation times
/// the bond radius, |Mt| R_b / (ks_b J), |Mb| R_b / (kn_b I).
fn bond_loads(r: &Response, ra: f64, rb: f64) -> [f64; 4] {
    let kn = BOND_MODULUS / (ra + rb);
    let ks = kn / 2.5;
    let rr = ra.min(rb);
    let (a, i, j) = (PI * rr * rr, PI * rr.powi(4) / 4.0, PI * rr.powi(4) / 2.0);
    let m = magnitudes(r);
    [
        m[0] / (kn * a),
        m[1] / (ks * a),
        m[2] * rr / (ks * j),
        m[3] * rr / (kn * i),
    ]
}

/// (b) A preloaded bond (stretched, sheared, bent and twisted) turned as a
/// rigid body by 1.5 rad about three axes: |Fn|, |Fs|, |Mt| and |Mb| stay
/// constant to round-off. The vectors turn with the pair: exactly with the
/// line of centres for a tumble (the frame transport is then the rotation
/// about the axis that carries n) and for a spin about n (the transport is
/// the twist through the mean spin, omega . n dt a step).
#[test]
fn rigid_rotation_of_a_preloaded_bond_creates_no_force_and_turns_its_vectors() {
    for ((ra, rb), kind) in [
        ((1.0e-3, 0.8e-3), Axis::Tumble),
        ((1.0e-3, 1.0e-3), Axis::Tumble),
        ((1.0e-3, 0.8e-3), Axis::Spin),
        ((1.0e-3, 0.8e-3), Axis::Oblique),
    ] {
        let sim = build(&bonded_pair(ra, rb), Law::Bond("incremental"));
        let r = rigid_rotation(sim, LOADING_STEPS, kind, ROTATION_STEPS, PHI, end_point_velocity);
        let tols = bond_loads(&r.before, ra, rb).map(|load| rotation_tolerance(ROTATION_STEPS, ra + rb, load));
        println!(
            "bond R = ({ra:.1e}, {rb:.1e}), {kind:?}: max relative change of |Fn|, |Fs|, |Mt|, |Mb| = {} (tolerances {})",
            sci(&r.change),
            sci(&tols)
        );
        assert_within(&r.change, &tols, &format!("bond, {kind:?}"));
        // For the vectors: the tolerance of the force or moment they carry.
        let tol = tols.iter().cloned().fold(0.0, f64::max);
        match kind {
            Axis::Tumble => {
                let turn = Quat::rotation_between(&r.n_before, &r.n_after).expect("normal turned by < pi");
                // The end-point motion turns the line of centres by atan(phi) a
                // step, short of phi by phi^3 / 3.
                let expected = ROTATION_STEPS as f64 * PHI.atan();
                assert!(
                    (turn.angle() - expected).abs() <= tol,
                    "turned {} rad, expected {expected}",
                    turn.angle()
                );
                assert!(
                    turn.axis().unwrap().dot(&r.axis) > 1.0 - tol,
                    "turned about the wrong axis"
                );
                assert_turned(&r, turn, tol);
            }
            Axis::Spin => {
                assert!(rel(r.n_after, r.n_before) <= tol, "the normal moved in a spin about it");
                let turn = Quat::from_axis_angle(&nalgebra::Unit::new_normalize(r.axis), r.angle);
                assert_turned(&r, turn, tol);
            }
            Axis::Oblique => {
                // Here the end-point motion is not a rotation: each step scales
                // the part of the line of centres normal to the axis by
                // 1 / sqrt(1 + phi^2) and keeps the axial part, so over the run
                // (N phi^2 / 2 = angle * phi / 2) the normal tilts towards the
                // axis by (angle phi / 2) sin(theta) cos(theta), theta = 50
                // degrees. The stored vectors follow the normal, so they are off
                // the rigidly turned ones by that much (first order in dt), and
                // by half as much at half the step.
                let theta = 50f64.to_radians();
                let mut offs = Vec::new();
                for refine in [1, 2] {
                    let r = if refine == 1 {
                        r.clone()
                    } else {
                        let sim = build(&bonded_pair(ra, rb), Law::Bond("incremental"));
                        rigid_rotation(
                            sim,
                            LOADING_STEPS,
                            kind,
                            2 * ROTATION_STEPS,
                            PHI / 2.0,
                            end_point_velocity,
                        )
                    };
                    let tilt = 0.5 * r.angle * PHI / refine as f64 * theta.sin() * theta.cos();
                    let turn = Quat::from_axis_angle(&nalgebra::Unit::new_normalize(r.axis), r.angle);
                    let offsets = [
                        rel(r.n_after, turn * r.n_before),
                        rel(r.after.force_on_b, turn * r.before.force_on_b),
                        rel(r.after.moment_on_b, turn * r.before.moment_on_b),
                    ];
                    println!(
                        "    oblique, phi = {:.1e}: normal, force, moment off the turned ones by {} (tilt {tilt:.3e})",
                        PHI / refine as f64,
                        sci(&offsets)
                    );
                    // 2 %: the tilt formula drops terms of relative order
                    // angle * phi and the vectors' own components along the
                    // axis, which tilt less than the normal.
                    for o in offsets {
                        assert!(o <= 1.02 * tilt, "{o:e} off, more than the chord tilt {tilt:e}");
                    }
                    offs.push(offsets[0]);
                }
                let ratio = offs[1] / offs[0];
                assert!(
                    (ratio - 0.5).abs() <= 0.01,
                    "the chord drift should be first order in dt, ratio {ratio}"
                );
            }
        }
    }
}

fn assert_turned(r: &Rotation, turn: Quat, tol: f64) {
    let (f, m) = (
        rel(r.after.force_on_b, turn * r.before.force_on_b),
        rel(r.after.moment_on_b, turn * r.before.moment_on_b),
    );
    println!("    vectors against the turned ones: force {f:.2e}, moment {m:.2e}");
    assert!(f <= tol && m <= tol, "force off by {f:e}, moment by {m:e} (relative)");
}

fn sci(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{x:.2e}")).collect();
    format!("[{}]", parts.join(", "))
}

/// Worst-case round-off of a force that follows the distance between the
/// centres: each step rounds the positions (~`reach` m) by eps of
/// themselves, and the errors may add up over the steps: 4 N eps reach / load.
fn distance_tolerance(steps: u64, reach: f64, load: f64) -> f64 {
    4.0 * steps as f64 * EPS * reach / load
}

/// The other choice of motion for (b): the centres on exact chords of their
/// circles (the distance is kept) and the spheres spinning at omega. The
/// contact point's relative velocity is then (1 - cos beta) d / dt along the
/// end-of-step normal, beta = asin(phi): an incremental normal force gains
/// kn_b A_b (1 - cos beta) d every step, i.e. kn_b A_b d angle phi / 2 over a
/// rotation by `angle`, which is first order in dt (at phi = 1e-3 it is
/// about 30 times the preload here). This is the price of the incremental
/// normal update (PFC's default), not an error of the kinematics: with
/// normal_update = "absolute" the same motion leaves |Fn| constant, and the
/// shear force and the moments, being driven by the shear and rotation
/// increments, which are zero, stay constant either way.
#[test]
fn rigid_rotation_along_exact_chords_stretches_an_incremental_bond_at_first_order_in_dt() {
    let (ra, rb) = (1.0e-3, 0.8e-3);
    let (kn, area) = (BOND_MODULUS / (ra + rb), PI * rb * rb);
    let mut gains = Vec::new();
    for refine in [1u64, 2] {
        let (steps, phi) = (refine * ROTATION_STEPS, PHI / refine as f64);
        let sim = build(&bonded_pair(ra, rb), Law::Bond("incremental"));
        let r = rigid_rotation(sim, LOADING_STEPS, Axis::Tumble, steps, phi, chord_velocity);
        let d = r.distance_before;
        // Bond normal force is tension positive; the report is compression positive.
        let gain = r.before.normal_force - r.after.normal_force;
        let expected = kn * area * d * steps as f64 * one_minus_cos_asin(phi);
        let loads = bond_loads(&r.before, ra, rb);
        println!(
            "incremental bond on exact chords, phi = {phi:.1e}: tension gained {gain:.6e} N, \
             predicted {expected:.6e} N ({:.1} times the preload); |Fs|, |Mt|, |Mb| changed by {}",
            expected / r.before.normal_force.abs(),
            sci(&r.change[1..])
        );
        // The prediction is exact but for round-off: (1 - cos beta) ~ 5e-7 is
        // computed without cancellation, the increments carry eps |v| / |vc|
        // ~ 1e-13 of themselves, and the distance d is kept to round-off.
        assert!(
            (gain / expected - 1.0).abs() <= 1e-8,
            "gain {gain:e} N, predicted {expected:e} N"
        );
        let tols = loads.map(|load| rotation_tolerance(steps, ra + rb, load));
        assert_within(&r.change[1..], &tols[1..], "incremental bond (|Fs|, |Mt|, |Mb|)");
        gains.push(gain);

        // The absolute update reads the distance, which the chords keep.
        let sim = build(&bonded_pair(ra, rb), Law::Bond("absolute"));
        let r = rigid_rotation(sim, LOADING_STEPS, Axis::Tumble, steps, phi, chord_velocity);
        let loads = bond_loads(&r.before, ra, rb);
        let tols = [
            distance_tolerance(steps, ra + rb, loads[0]),
            rotation_tolerance(steps, ra + rb, loads[1]),
            rotation_tolerance(steps, ra + rb, loads[2]),
            rotation_tolerance(steps, ra + rb, loads[3]),
        ];
        println!(
            "absolute bond on exact chords, phi = {phi:.1e}: magnitudes changed by {} (tolerances {})",
            sci(&r.change),
            sci(&tols)
        );
        assert_within(&r.change, &tols, "absolute bond");
    }
    let ratio = gains[1] / gains[0];
    println!("incremental bond on exact chords: gain at phi / 2 over gain at phi = {ratio:.6}");
    // The same angle at half the step: (1 - cos beta) falls 4-fold, the
    // steps double. 1e-6 covers the phi^2 term of 1 - cos(asin phi).
    assert!(
        (ratio - 0.5).abs() <= 1e-6,
        "gain ratio {ratio}, first order would be 0.5"
    );
}

/// The same scene with the increments measured in the mid-step geometry.
fn build_midstep(bodies: &[Body; 2], law: Law) -> Simulation {
    let text =
        pair_scene(bodies, law).replacen("[simulation]\n", "[simulation]\nincrement_geometry = \"midstep\"\n", 1);
    assert!(text.contains("midstep"));
    Scene::parse(&text).unwrap().build(false).unwrap().sim
}

/// With `increment_geometry = "midstep"` the exact chords of a rigid rotation
/// give a normal increment of exactly zero in exact arithmetic (the chord is
/// normal to the mid-step centre line, and so is omega x r_mid), so an
/// incremental bond keeps its tension; the shear increment is third order a
/// step, so what the rotation adds to |Fs| falls four-fold when the step is
/// halved for the same angle (second order), where the end-of-step geometry
/// gains tension at first order (the test above).
#[test]
fn midstep_increments_keep_an_incremental_bond_unstretched_on_exact_chords() {
    let (ra, rb) = (1.0e-3, 0.8e-3);
    let mut shear_changes = Vec::new();
    for refine in [1u64, 2] {
        let (steps, phi) = (refine * ROTATION_STEPS, PHI / refine as f64);
        for kind in [Axis::Tumble, Axis::Oblique] {
            let sim = build_midstep(&bonded_pair(ra, rb), Law::Bond("incremental"));
            let r = rigid_rotation(sim, LOADING_STEPS, kind, steps, phi, chord_velocity);
            let loads = bond_loads(&r.before, ra, rb);
            let tol_n = rotation_tolerance(steps, ra + rb, loads[0]);
            println!(
                "midstep, incremental bond on exact chords, {kind:?}, phi = {phi:.1e}: \
                 relative change of |Fn|, |Fs|, |Mt|, |Mb| = {} (|Fn| tolerance {tol_n:.1e})",
                sci(&r.change)
            );
            // |Fn| keeps to round-off (the current geometry gains ~30 times
            // the preload on this path).
            assert!(r.change[0] <= tol_n, "{kind:?}: |Fn| changed by {:e}", r.change[0]);
            if let Axis::Tumble = kind {
                shear_changes.push(r.change[1]);
            }
        }
    }
    let ratio = shear_changes[1] / shear_changes[0];
    println!("midstep: change of |Fs| at phi / 2 over that at phi = {ratio:.4}");
    // Second order: the same angle at half the step changes |Fs| a quarter as
    // much; 0.02 leaves room for the next term of the series in phi.
    assert!((ratio - 0.25).abs() < 0.02, "ratio {ratio}, second order would be 0.25");
}

// ---------------------------------------------------------------------------
// (c) The linear frictional contact
// ---------------------------------------------------------------------------

/// Sphere 0 held; sphere 1 starts touching it on +x, is pushed in (overlap
/// 4e-7 m), slid sideways and rolled and twisted (shear history of ~2e-7 m,
/// below the Coulomb limit: |Fs| < 0.4 mu Fn), then held.
fn compressed_contact(ra: f64, rb: f64) -> [Body; 2] {
    let (s, w) = (0.1, 50.0);
    let seg = |velocity: Vec3, spin: Vec3| Segment {
        steps: Some(SEGMENT_STEPS),
        velocity,
        spin,
    };
    [
        Body {
            position: Vec3::zeros(),
            radius: ra,
            velocity: Vec3::zeros(),
            spin: Vec3::zeros(),
            segments: vec![still()],
        },
        Body {
            position: Vec3::new(ra + rb, 0.0, 0.0),
            radius: rb,
            velocity: Vec3::zeros(),
            spin: Vec3::zeros(),
            segments: vec![
                seg(Vec3::new(-s, 0.0, 0.0), Vec3::zeros()),
                seg(Vec3::new(0.0, 0.25 * s, -0.15 * s), Vec3::zeros()),
                seg(Vec3::zeros(), Vec3::new(w, -0.5 * w, 0.3 * w)),
                still(),
            ],
        },
    ]
}
const CONTACT_LOADING_STEPS: u64 = 3 * SEGMENT_STEPS;

/// (c) A compressed linear contact with a shear history, turned as a rigid
/// body by 1.5 rad, with equal and unequal radii: on exact chords (the
/// overlap, hence |Fn|, is kept) the shear increment is zero, so |Fn| and |Fs|
/// stay constant to round-off; the force turns exactly with the line of
/// centres in a tumble, and by the mean spin in a spin about n. Unequal radii
/// move the contact point off the middle, which a rigid motion must not
/// notice (vc = v_B - v_A - omega x d whatever the branch vectors).
#[test]
fn rigid_rotation_of_a_loaded_linear_contact_creates_no_force_with_equal_and_unequal_radii() {
    for (ra, rb) in [(1.0e-3, 1.0e-3), (1.0e-3, 0.6e-3)] {
        for kind in [Axis::Tumble, Axis::Spin] {
            let sim = build(&compressed_contact(ra, rb), Law::Contact);
            let r = rigid_rotation(sim, CONTACT_LOADING_STEPS, kind, ROTATION_STEPS, PHI, chord_velocity);
            let kn = CONTACT_MODULUS * PI * ra.min(rb).powi(2) / (ra + rb);
            let ks = kn / 2.5;
            let (fn_, fs) = (r.before.normal_force, r.before.shear_force);
            assert!(
                fn_ > 0.0 && fs > 0.0 && fs < 0.4 * 0.5 * fn_,
                "loading: Fn {fn_:e} N, Fs {fs:e} N"
            );
            let tols = [
                distance_tolerance(ROTATION_STEPS, ra + rb, fn_ / kn),
                rotation_tolerance(ROTATION_STEPS, ra + rb, fs / ks),
            ];
            println!(
                "contact R = ({ra:.1e}, {rb:.1e}), {kind:?}: |Fn|, |Fs| changed by {} (tolerances {})",
                sci(&r.change[..2]),
                sci(&tols)
            );
            assert_within(&r.change[..2], &tols, &format!("contact, {kind:?}"));
            let tol = tols[0].max(tols[1]);
            let turn = match kind {
                Axis::Tumble => {
                    let turn = Quat::rotation_between(&r.n_before, &r.n_after).expect("normal turned by < pi");
                    let expected = ROTATION_STEPS as f64 * PHI.asin();
                    assert!(
                        (turn.angle() - expected).abs() <= tol,
                        "turned {} rad, expected {expected}",
                        turn.angle()
                    );
                    turn
                }
                _ => Quat::from_axis_angle(&nalgebra::Unit::new_normalize(r.axis), r.angle),
            };
            let f = rel(r.after.force_on_b, turn * r.before.force_on_b);
            println!("    force against the turned one: {f:.2e}");
            assert!(f <= tol, "force off the turned one by {f:e}");
        }
    }
}
