//! Closed-form verification of the linear frictional contact
//! (bond-laws.md section 1) on two spheres, with equal and unequal radii.
//!
//! Set-up shared by the engine tests: sphere A sits at the origin, sphere B on
//! the +x axis, and both are driven by prescribed velocities, so their path is
//! known exactly and nothing is integrated from forces. The normal is +x.
//!
//! Radii, positions, velocities, spins and the time step are dyadic numbers
//! (a few significant bits times a power of two), so every centre position,
//! distance, overlap, branch vector and contact-point velocity the engine
//! computes is exact in binary floating point. The only round-off left is in
//! the force arithmetic itself, and that is what the tolerances budget for.
//!
//! Shear is produced without moving the centres: both spheres spin at the same
//! angular velocity Omega about z (perpendicular to the normal), so the contact
//! point of B slides past that of A at -Omega (r_a + r_b) = -Omega d along y
//! (d the centre distance), with no change of normal, overlap or contact frame.
//!
//! The contact stiffness is the "deformability" form of the spec:
//! k_n = E* pi min(R_A, R_B)^2 / (R_A + R_B), k_s = k_n / kappa*.

mod common;

use bondlab::Vec3;
use bondlab::engine::{PairStatus, Simulation};
use bondlab::geometry::{BodyState, YadeGeometry, sphere_sphere};
use bondlab::laws::{ContactLaw, Linear, LinearState};
use common::{
    CAP_TOL, DT, E_C, EPS, KAPPA_C, MARGIN, MU, PRODUCT_TOL, RADII, STEP, Seg, V, ZERO, close, contact_law_toml,
    contact_stiffness, driven_pair, out_and_back, seg, still, sum_tol,
};

/// Spin used to shear the contact, rad/s (a power of two; slower than the
/// bond tests' `common::OMEGA`).
const OMEGA: f64 = 32.0;

/// Two touching spheres (gap exactly zero) with the linear contact, driven by
/// the segments `a` and `b`.
fn two_spheres(ra: f64, rb: f64, a: &[Seg], b: &[Seg]) -> Simulation {
    driven_pair(ra, rb, &contact_law_toml(true), None, a, b)
}

/// First j >= 1 with j * per_step > limit, checked to lie well inside a step.
fn first_step_exceeding(per_step: f64, limit: f64) -> u64 {
    let x = limit / per_step;
    let j = x.floor() as u64 + 1;
    assert!(
        (x - x.round()).abs() > MARGIN * x,
        "slip predicted too close to a step boundary ({x} steps): change the parameters"
    );
    j
}

#[test]
fn normal_force_is_kn_times_overlap_on_load_and_unload_and_never_tensile() {
    for (ra, rb) in RADII {
        let (kn, _) = contact_stiffness(ra, rb);
        let (n_load, n_unload) = (120u64, 200u64);
        let b = [seg(n_load, [-V, 0.0, 0.0], ZERO), seg(n_unload, [V, 0.0, 0.0], ZERO)];
        let mut sim = two_spheres(ra, rb, &still(n_load + n_unload), &b);
        let mut touched = 0;
        for k in 1..=n_load + n_unload {
            sim.advance().unwrap();
            // Overlap in steps of V DT: up to n_load, then back down and apart.
            let units = out_and_back(k, n_load);
            let (status, r) = sim.pair_report(0, 1);
            let f_b = sim.particles.force[1];
            // Newton's third law on the particles, exactly (one force, two signs).
            assert_eq!(sim.particles.force[0], -f_b, "step {k}");
            if units > 0 {
                touched += 1;
                let fn_expected = kn * units as f64 * STEP;
                assert_eq!(status, PairStatus::Contact, "step {k}");
                close(r.normal_force, fn_expected, PRODUCT_TOL * fn_expected, "F_n");
                // Compression pushes B away from A, along +n = +x; no shear arises
                // from a purely normal motion (the increments are exactly zero).
                close(f_b.x, fn_expected, PRODUCT_TOL * fn_expected, "force on B");
                assert_eq!((f_b.y, f_b.z), (0.0, 0.0), "step {k}");
                assert_eq!(r.shear_force, 0.0, "step {k}");
            } else {
                // Touching exactly (u = 0) or apart: no force at all, in
                // particular no tension while B moves away.
                assert_eq!(status, PairStatus::None, "step {k}");
                assert_eq!(r.force_on_b, Vec3::zeros(), "step {k}");
                assert_eq!(f_b, Vec3::zeros(), "step {k}");
            }
        }
        assert_eq!(
            touched,
            2 * n_load - 1,
            "the path overlaps on every step but the turning back to zero"
        );
    }
}

#[test]
fn shear_is_elastic_up_to_slip_then_capped_at_exactly_mu_times_normal_force() {
    for (ra, rb) in RADII {
        let (kn, ks) = contact_stiffness(ra, rb);
        let (n_press, n_shear) = (100u64, 300u64);
        let spin = [0.0, 0.0, OMEGA];
        let a = [seg(n_press, ZERO, ZERO), seg(n_shear, ZERO, spin)];
        let b = [seg(n_press, [-V, 0.0, 0.0], ZERO), seg(n_shear, ZERO, spin)];
        let mut sim = two_spheres(ra, rb, &a, &b);
        for _ in 0..n_press {
            sim.advance().unwrap();
        }
        let u0 = n_press as f64 * STEP;
        let fn0 = kn * u0;
        let d = ra + rb - u0;
        // Each step B's contact point slides by Omega d DT along -y relative
        // to A's, so F_s grows by k_s Omega d DT along +y (F_s -= k_s dU_s).
        let per_step = ks * OMEGA * d * DT;
        let slip = first_step_exceeding(per_step, MU * fn0);
        assert!(
            slip > 20 && slip + 20 < n_shear,
            "slip at shear step {slip}: the path must show both regimes"
        );
        for j in 1..=n_shear {
            sim.advance().unwrap();
            let (status, r) = sim.pair_report(0, 1);
            assert_eq!(status, PairStatus::Contact);
            close(r.normal_force, fn0, PRODUCT_TOL * fn0, "F_n while shearing");
            let fs = r.force_on_b - Vec3::x() * r.force_on_b.x;
            // The shear stays along +y: no x part (projected out exactly) and
            // no z part (nothing moves along z).
            assert_eq!(fs.z, 0.0, "shear step {j}");
            assert!(fs.y > 0.0, "shear step {j}");
            if j < slip {
                let expected = per_step * j as f64;
                close(r.shear_force, expected, sum_tol(j) * expected, "elastic F_s");
                assert!(r.shear_force < MU * r.normal_force, "shear step {j}: slid too early");
            } else {
                // Sliding: the cap is exact to round-off, against the engine's
                // own F_n and against the closed form mu k_n u.
                close(
                    r.shear_force,
                    MU * r.normal_force,
                    CAP_TOL * MU * r.normal_force,
                    "|F_s| = mu F_n",
                );
                close(
                    r.shear_force,
                    MU * fn0,
                    (CAP_TOL + PRODUCT_TOL) * MU * fn0,
                    "|F_s| = mu k_n u",
                );
            }
            close(
                fs.y,
                r.shear_force,
                CAP_TOL * r.shear_force,
                "force on B carries the shear",
            );
        }
    }
}

#[test]
fn reversed_shear_unloads_elastically_from_the_slip_limit_to_the_opposite_limit() {
    for (ra, rb) in RADII {
        let (kn, ks) = contact_stiffness(ra, rb);
        let u0 = 100.0 * STEP;
        let fn0 = kn * u0;
        let d = ra + rb - u0;
        let per_step = ks * OMEGA * d * DT;
        let slip = first_step_exceeding(per_step, MU * fn0);
        // Reverse after sliding for a while; run long enough to reach the
        // opposite limit and slide there too.
        let n_forward = slip + 30;
        let back = first_step_exceeding(per_step, 2.0 * MU * fn0);
        let n_back = back + 40;
        let (fwd, rev) = ([0.0, 0.0, OMEGA], [0.0, 0.0, -OMEGA]);
        let a = [seg(100, ZERO, ZERO), seg(n_forward, ZERO, fwd), seg(n_back, ZERO, rev)];
        let b = [
            seg(100, [-V, 0.0, 0.0], ZERO),
            seg(n_forward, ZERO, fwd),
            seg(n_back, ZERO, rev),
        ];
        let mut sim = two_spheres(ra, rb, &a, &b);
        for _ in 0..100 + n_forward {
            sim.advance().unwrap();
        }
        let limit = MU * fn0;
        for j in 1..=n_back {
            sim.advance().unwrap();
            let (_, r) = sim.pair_report(0, 1);
            let fs_y = r.force_on_b.y;
            if j < back {
                // Elastic unloading from +mu F_n, with no memory of the sliding.
                let expected = limit - per_step * j as f64;
                // Absolute: the start value (+limit, within CAP_TOL) plus j
                // increments whose partial sums stay within 2 limit.
                let tol = (CAP_TOL + PRODUCT_TOL) * limit + sum_tol(j) * 2.0 * limit;
                close(fs_y, expected, tol, "unloading F_s");
                assert!(r.shear_force < limit, "reverse step {j}: slid too early");
            } else {
                close(fs_y, -MU * r.normal_force, CAP_TOL * limit, "F_s = -mu F_n");
            }
        }
    }
}

#[test]
fn coulomb_cap_follows_the_normal_force_while_sliding_and_shear_is_forgotten_on_separation() {
    for (ra, rb) in RADII {
        let (kn, ks) = contact_stiffness(ra, rb);
        let n_press = 100u64;
        let u0 = n_press as f64 * STEP;
        let per_step = ks * OMEGA * (ra + rb - u0) * DT;
        let n_slide = first_step_exceeding(per_step, MU * kn * u0) + 10;
        let spin = [0.0, 0.0, OMEGA];
        // Press, slide, then open the contact while still sliding, stay apart
        // for a while, and press again without any tangential motion.
        let (n_open, n_apart, n_again) = (n_press + 20, 20u64, 50u64);
        let a = [
            seg(n_press, ZERO, ZERO),
            seg(n_slide + n_open, ZERO, spin),
            seg(n_apart + n_again, ZERO, ZERO),
        ];
        let b = [
            seg(n_press, [-V, 0.0, 0.0], ZERO),
            seg(n_slide, ZERO, spin),
            seg(n_open, [V, 0.0, 0.0], spin),
            seg(n_apart, ZERO, ZERO),
            seg(n_again, [-V, 0.0, 0.0], ZERO),
        ];
        let mut sim = two_spheres(ra, rb, &a, &b);
        for _ in 0..n_press + n_slide {
            sim.advance().unwrap();
        }
        let (_, r) = sim.pair_report(0, 1);
        close(
            r.shear_force,
            MU * r.normal_force,
            CAP_TOL * r.shear_force,
            "sliding before opening",
        );
        for j in 1..=n_open {
            sim.advance().unwrap();
            let (status, r) = sim.pair_report(0, 1);
            let units = n_press as i64 - j as i64;
            if units > 0 {
                // Still sliding in the same direction while the cap shrinks:
                // |F_s| = mu F_n at every step, with F_n = k_n u.
                let fn_expected = kn * units as f64 * STEP;
                assert_eq!(status, PairStatus::Contact);
                close(
                    r.normal_force,
                    fn_expected,
                    PRODUCT_TOL * fn_expected,
                    "F_n while opening",
                );
                close(
                    r.shear_force,
                    MU * r.normal_force,
                    CAP_TOL * r.shear_force,
                    "cap while opening",
                );
            } else {
                assert_eq!(status, PairStatus::None, "opening step {j}");
                assert_eq!(r.force_on_b, Vec3::zeros());
            }
        }
        for _ in 0..n_apart {
            sim.advance().unwrap();
            assert_eq!(sim.pair_report(0, 1).0, PairStatus::None);
        }
        // Pressing again: B is still 20 steps away; once it touches, the
        // shear starts from zero (the history was dropped when the contact
        // opened) and, with no tangential motion, stays exactly zero.
        for j in 1..=n_again {
            sim.advance().unwrap();
            let (status, r) = sim.pair_report(0, 1);
            let units = j as i64 - 20;
            if units > 0 {
                assert_eq!(status, PairStatus::Contact);
                let fn_expected = kn * units as f64 * STEP;
                close(
                    r.normal_force,
                    fn_expected,
                    PRODUCT_TOL * fn_expected,
                    "F_n pressing again",
                );
                assert_eq!(
                    r.shear_force, 0.0,
                    "pressing step {j}: shear history survived separation"
                );
            } else {
                assert_eq!(status, PairStatus::None);
            }
        }
    }
}

/// Unit level: the stored shear force is carried into the new contact plane
/// when the normal turns, with its length unchanged, before any increment.
#[test]
fn stored_shear_force_is_rotated_into_the_new_contact_plane_without_change_of_length() {
    let law = Linear {
        modulus: E_C,
        stiffness_ratio: KAPPA_C,
        friction: 1.0e6, // no cap: this test is about the rotation only
    };
    for (ra, rb) in RADII {
        // The normal turns by psi about z: from +x to (cos psi, sin psi, 0).
        let psi: f64 = 0.05;
        let d = 0.999 * (ra + rb);
        let body = |p: Vec3, r: f64| BodyState {
            position: p,
            velocity: Vec3::zeros(),
            angular_velocity: Vec3::zeros(),
            radius: r,
            mass: 1.0,
        };
        let a = body(Vec3::zeros(), ra);
        let b = body(Vec3::new(psi.cos(), psi.sin(), 0.0) * d, rb);
        let kin = sphere_sphere(&a, &b, Some(Vec3::x()), DT, true);
        let f0 = 3.0;
        let mut state = LinearState {
            shear_force: Vec3::new(0.0, f0, 0.0),
        };
        let r = law.apply(&kin, &YadeGeometry::IDENTITY, &mut state);
        // Nothing moves, so the increment is zero and the shear is y rotated
        // by psi about z. 8 eps: Rodrigues' formula on a unit-length input
        // plus the projection on the plane, a handful of roundings.
        let expected = Vec3::new(-psi.sin(), psi.cos(), 0.0) * f0;
        for i in 0..3 {
            close(
                state.shear_force[i],
                expected[i],
                8.0 * EPS * f0,
                "rotated shear component",
            );
        }
        close(
            state.shear_force.norm(),
            f0,
            8.0 * EPS * f0,
            "length of the rotated shear",
        );
        close(
            state.shear_force.dot(&kin.normal),
            0.0,
            8.0 * EPS * f0,
            "shear lies in the new plane",
        );
        // The engine's centre distance |(cos psi, sin psi, 0) d| is within
        // ~3 eps of d (rounded components, squares, sum, root) and the overlap
        // is 1e-3 d, so u carries a relative error up to ~3000 eps = 7e-13.
        let (kn, _) = contact_stiffness(ra, rb);
        let u = ra + rb - d;
        close(r.normal_force, kn * u, 2e-12 * kn * u, "F_n = k_n u");
    }
}
