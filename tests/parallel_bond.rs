//! Closed-form verification of the Potyondy & Cundall parallel bond
//! (bond-laws.md section 2) on two bonded spheres, with equal and unequal radii.
//!
//! Set-up shared by every test: sphere A at the origin, sphere B on the +x axis,
//! touching (gap exactly zero) and bonded when the scene is built; both are
//! driven by prescribed velocities, so the path is known exactly and nothing is
//! integrated from forces. The normal is +x throughout (B only moves along x).
//!
//! Radii, positions, velocities, spins and the time step are dyadic numbers
//! (a few significant bits times a power of two), so every centre distance,
//! gap, branch vector and contact-point velocity the engine computes is exact
//! in binary floating point; the only round-off left is in the force and
//! moment arithmetic, which is what the tolerances budget for.
//!
//! The four elementary motions, none of which moves the normal:
//! - stretch: B moves along +x at V (dU_n = V DT per step);
//! - shear: A and B spin at the same Omega about z, so there is no relative
//!   rotation and B's contact point slides past A's at -Omega d along y;
//! - bend: A and B spin in opposite senses about z with omega_A r_a =
//!   -omega_B r_b (r the branch lengths), so the contact point has no relative
//!   velocity and the relative rotation is (omega_B - omega_A) DT per step;
//! - twist: spins about x (the normal); no contact-point motion, relative
//!   rotation about n, and the contact frame (hence any stored shear force and
//!   bending moment) turns by the mean spin about n, 0.5 (w_A + w_B).n DT.
//!
//! Bond constants from the spec: R_b = lambda min(R_A, R_B), A_b = pi R_b^2,
//! I_b = pi R_b^4 / 4, J_b = pi R_b^4 / 2, kn_b = E_b / (R_A + R_B),
//! ks_b = kn_b / kappa_b. lambda = 0.75 here so that the multiplier is tested.

mod common;

use bondlab::Vec3;
use bondlab::engine::{BreakEvent, PairStatus, Simulation};
use bondlab::laws::BondState;
use bondlab::laws::FailureMode;
use common::{
    CAP_TOL, DT, EPS, MARGIN, MU, NEVER, OMEGA, PRODUCT_TOL, R0, RADII, S_BEND, STEP, Seg, Stresses, T_A, T_B, V, ZERO,
    assert_break_record, assert_broken, bend_spins, close, close_vec, contact_law_toml, contact_stiffness, driven_pair,
    expected_break, out_and_back, parallel_bond_toml, props, run_to_break, seg, still, sum_tol,
};

/// Options of the scene.
struct Opts {
    tensile: f64,
    shear: f64,
    /// Linear contact in parallel (otherwise `law = "none"`).
    contact: bool,
    normal_update: &'static str,
}

const ELASTIC: Opts = Opts {
    tensile: NEVER,
    shear: NEVER,
    contact: true,
    normal_update: "incremental",
};

/// Two touching spheres bonded by a parallel bond, driven by `a` and `b`.
fn bonded_pair(ra: f64, rb: f64, o: &Opts, a: &[Seg], b: &[Seg]) -> Simulation {
    let bond_law = parallel_bond_toml(o.tensile, o.shear, o.normal_update);
    driven_pair(ra, rb, &contact_law_toml(o.contact), Some(&bond_law), a, b)
}

/// Relative tolerance of a stored vector carried through `j` twisting steps
/// on top of a sum of `k` increments: each frame transport (Rodrigues' formula
/// and the projection on the plane) costs at most ~4 eps, and our cos/sin of
/// the total angle differ from the engine's composed rotations by ~j eps.
fn rot_tol(k: u64, j: u64) -> f64 {
    sum_tol(k) + 5.0 * j as f64 * EPS
}

/// Checks the break record: step, time, pair, law, mode, stresses, strength.
/// `tol` is relative to `scale` (the strength), so that a zero stress is
/// checked too.
#[track_caller]
fn assert_break(e: &BreakEvent, step: u64, mode: FailureMode, sigma: f64, tau: f64, strength: f64, tol: f64) {
    assert_break_record(e, step, "parallel_bond", mode);
    close(e.sigma, sigma, tol * strength, "sigma at break");
    close(e.tau, tau, tol * strength, "tau at break");
    assert_eq!(e.strength, strength, "strength crossed");
}

// ---------------------------------------------------------------- elastic law

#[test]
fn bond_normal_force_is_kn_ab_times_opening_on_load_and_unload_in_parallel_with_contact() {
    for (ra, rb) in RADII {
        let p = props(ra, rb);
        let (kc, _) = contact_stiffness(ra, rb);
        // Open by 100 steps, close to 150 steps of overlap, back to touching.
        let (n1, n2, n3) = (100u64, 250u64, 150u64);
        let b = [
            seg(n1, [V, 0.0, 0.0], ZERO),
            seg(n2, [-V, 0.0, 0.0], ZERO),
            seg(n3, [V, 0.0, 0.0], ZERO),
        ];
        let mut sim = bonded_pair(ra, rb, &ELASTIC, &still(n1 + n2 + n3), &b);
        // Bound on every partial sum of the bond force, for absolute tolerances.
        let f_max = p.kn * p.area * 150.0 * STEP;
        for k in 1..=n1 + n2 + n3 {
            sim.advance().unwrap();
            let opening = if k <= n1 {
                k as i64
            } else if k <= n1 + n2 {
                2 * n1 as i64 - k as i64
            } else {
                // from n1 - n2 = -150 back up by one per step
                k as i64 - 2 * n2 as i64
            };
            let delta = opening as f64 * STEP;
            let fn_bond = p.kn * p.area * delta;
            let tol = sum_tol(k) * f_max;
            close(
                sim.bond_state::<BondState>(0).unwrap().normal_force,
                fn_bond,
                tol,
                "bond F_n (tension positive)",
            );
            let (status, r) = sim.pair_report(0, 1);
            assert_eq!(status, PairStatus::Bonded);
            // The contact acts in parallel only while the spheres overlap.
            let fn_contact = if opening < 0 { -kc * delta } else { 0.0 };
            let total = -fn_bond + fn_contact;
            close(
                r.normal_force,
                total,
                tol + PRODUCT_TOL * fn_contact,
                "total F_n (compression positive)",
            );
            close(
                r.force_on_b.x,
                total,
                tol + PRODUCT_TOL * fn_contact,
                "force on B along n",
            );
            assert_eq!((r.force_on_b.y, r.force_on_b.z), (0.0, 0.0), "step {k}");
            assert_eq!((r.twist_moment, r.bending_moment), (0.0, 0.0), "step {k}");
        }
    }
}

#[test]
fn absolute_normal_update_gives_kn_ab_times_the_change_of_centre_distance() {
    let o = Opts {
        normal_update: "absolute",
        contact: false,
        ..ELASTIC
    };
    for (ra, rb) in RADII {
        let p = props(ra, rb);
        let b = [seg(90, [V, 0.0, 0.0], ZERO), seg(140, [-V, 0.0, 0.0], ZERO)];
        let mut sim = bonded_pair(ra, rb, &o, &still(230), &b);
        for k in 1..=230u64 {
            sim.advance().unwrap();
            let opening = if k <= 90 { k as i64 } else { 180 - k as i64 };
            let expected = p.kn * p.area * opening as f64 * STEP;
            // d - d_0 is exact here, so F_n is one product of constants and
            // the exact distance change: 16 eps covers the constants' order.
            close(
                sim.bond_state::<BondState>(0).unwrap().normal_force,
                expected,
                16.0 * EPS * expected.abs(),
                "absolute F_n",
            );
        }
    }
}

#[test]
fn bond_shear_force_is_ks_ab_times_shear_displacement_and_is_not_capped() {
    for (ra, rb) in RADII {
        let p = props(ra, rb);
        let (n1, n2) = (200u64, 300u64);
        let (fwd, rev) = ([0.0, 0.0, OMEGA], [0.0, 0.0, -OMEGA]);
        let spins = [seg(n1, ZERO, fwd), seg(n2, ZERO, rev)];
        let mut sim = bonded_pair(ra, rb, &ELASTIC, &spins, &spins);
        let d = ra + rb;
        // F_s -= ks A dU_s with dU_s = -Omega d DT y per step.
        let per_step = p.ks * p.area * OMEGA * d * DT;
        let f_max = per_step * n1 as f64;
        for k in 1..=n1 + n2 {
            sim.advance().unwrap();
            let fs = per_step * out_and_back(k, n1) as f64;
            let tol = sum_tol(k) * f_max;
            let bond = sim.bond_state::<BondState>(0).unwrap();
            close_vec(bond.shear_force, Vec3::new(0.0, fs, 0.0), tol, "bond F_s");
            assert_eq!(bond.normal_force, 0.0, "no normal motion, no normal force");
            assert_eq!(bond.bending_moment, Vec3::zeros(), "equal spins, no bending");
            assert_eq!(bond.twist_moment, 0.0);
            let (status, r) = sim.pair_report(0, 1);
            assert_eq!(status, PairStatus::Bonded);
            // Touching with zero overlap: the contact carries nothing, so the
            // whole shear is the bond's, far above mu * 0 (no Coulomb cap).
            close_vec(r.force_on_b, Vec3::new(0.0, fs, 0.0), tol, "force on B");
            assert_eq!(r.normal_force, 0.0);
            // The shear force acts at the contact point: torque about B's
            // centre is branch_b x F = -r_b F z, about A's -r_a F z (r exact,
            // so one more rounding, inside the margin of sum_tol).
            let torque_b = sim.particles.torque[1];
            let torque_a = sim.particles.torque[0];
            close_vec(torque_b, Vec3::new(0.0, 0.0, -rb * fs), tol * rb, "torque on B");
            close_vec(torque_a, Vec3::new(0.0, 0.0, -ra * fs), tol * ra, "torque on A");
        }
    }
}

#[test]
fn bond_bending_moment_is_kn_ib_times_relative_rotation_with_no_contact_slip() {
    for (ra, rb) in RADII {
        let p = props(ra, rb);
        // omega_A r_a = -omega_B r_b: the contact point has no relative velocity.
        let w_b = [0.0, 0.0, S_BEND * ra / R0];
        let w_a = [0.0, 0.0, -S_BEND * rb / R0];
        let neg = |w: [f64; 3]| [-w[0], -w[1], -w[2]];
        let (n1, n2) = (150u64, 250u64);
        let a = [seg(n1, ZERO, w_a), seg(n2, ZERO, neg(w_a))];
        let b = [seg(n1, ZERO, w_b), seg(n2, ZERO, neg(w_b))];
        let mut sim = bonded_pair(ra, rb, &ELASTIC, &a, &b);
        // Relative rotation per step: (omega_B - omega_A) DT about +z.
        let dtheta = S_BEND * (ra + rb) / R0 * DT;
        let m_max = p.kn * p.inertia * dtheta * n1 as f64;
        for k in 1..=n1 + n2 {
            sim.advance().unwrap();
            let theta = dtheta * out_and_back(k, n1) as f64;
            let mb = p.kn * p.inertia * theta;
            let tol = sum_tol(k) * m_max;
            let bond = sim.bond_state::<BondState>(0).unwrap();
            // The moment on B opposes B's rotation relative to A.
            close_vec(bond.bending_moment, Vec3::new(0.0, 0.0, -mb), tol, "bond M_b");
            // The construction makes the slip exactly zero in binary
            // arithmetic, so no shear force may appear at all.
            assert_eq!(
                bond.shear_force,
                Vec3::zeros(),
                "step {k}: bending made the contact slip"
            );
            assert_eq!(bond.normal_force, 0.0);
            assert_eq!(bond.twist_moment, 0.0);
            let (_, r) = sim.pair_report(0, 1);
            close(r.bending_moment, mb.abs(), tol, "reported |M_b|");
            close_vec(r.moment_on_b, Vec3::new(0.0, 0.0, -mb), tol, "moment on B");
            // A pure moment: the torques are +-M_b and there is no force.
            close_vec(sim.particles.torque[1], Vec3::new(0.0, 0.0, -mb), tol, "torque on B");
            close_vec(sim.particles.torque[0], Vec3::new(0.0, 0.0, mb), tol, "torque on A");
            assert_eq!(sim.particles.force[1], Vec3::zeros());
        }
    }
}

#[test]
fn bond_twisting_moment_is_ks_jb_times_relative_twist() {
    for (ra, rb) in RADII {
        let p = props(ra, rb);
        let (n1, n2) = (120u64, 200u64);
        let a = [seg(n1, ZERO, [-T_A, 0.0, 0.0]), seg(n2, ZERO, [T_A, 0.0, 0.0])];
        let b = [seg(n1, ZERO, [T_B, 0.0, 0.0]), seg(n2, ZERO, [-T_B, 0.0, 0.0])];
        let mut sim = bonded_pair(ra, rb, &ELASTIC, &a, &b);
        let dtheta = (T_B + T_A) * DT;
        let m_max = p.ks * p.polar * dtheta * n1 as f64;
        for k in 1..=n1 + n2 {
            sim.advance().unwrap();
            let theta = dtheta * out_and_back(k, n1) as f64;
            let mt = p.ks * p.polar * theta;
            let tol = sum_tol(k) * m_max;
            let bond = sim.bond_state::<BondState>(0).unwrap();
            // Signed about n (A to B): on B it opposes B's twist relative to A.
            close(bond.twist_moment, -mt, tol, "bond M_t");
            // Spins about the normal do not move the contact point.
            assert_eq!(bond.shear_force, Vec3::zeros());
            assert_eq!(bond.bending_moment, Vec3::zeros());
            assert_eq!(bond.normal_force, 0.0);
            let (_, r) = sim.pair_report(0, 1);
            close(r.twist_moment, -mt, tol, "reported M_t");
            close_vec(r.moment_on_b, Vec3::new(-mt, 0.0, 0.0), tol, "moment on B");
        }
    }
}

/// Rotation of v about +x by phi.
fn rot_x(v: Vec3, phi: f64) -> Vec3 {
    let (s, c) = phi.sin_cos();
    Vec3::new(v.x, c * v.y - s * v.z, s * v.y + c * v.z)
}

#[test]
fn stretch_then_shear_then_bend_then_twist_match_the_hand_computed_bond_state() {
    for (ra, rb) in RADII {
        let p = props(ra, rb);
        let (n1, n2, n3, n4) = (80u64, 90u64, 70u64, 100u64);
        let t_twist = 4096.0; // rad/s about x, on B only: the frame turns by half of it
        // Geometry after the stretch: gap g, branch lengths r_a, r_b (exact).
        let g = n1 as f64 * STEP;
        let (r_a, r_b) = (ra + 0.5 * g, rb + 0.5 * g);
        let d = ra + rb + g;
        let shear = [0.0, 0.0, OMEGA];
        let a = [
            seg(n1, ZERO, ZERO),
            seg(n2, ZERO, shear),
            seg(n3, ZERO, [0.0, 0.0, -S_BEND * r_b / R0]),
            seg(n4, ZERO, ZERO),
        ];
        let b = [
            seg(n1, [V, 0.0, 0.0], ZERO),
            seg(n2, ZERO, shear),
            seg(n3, ZERO, [0.0, 0.0, S_BEND * r_a / R0]),
            seg(n4, ZERO, [t_twist, 0.0, 0.0]),
        ];
        let mut sim = bonded_pair(ra, rb, &ELASTIC, &a, &b);
        let fs_step = p.ks * p.area * OMEGA * d * DT;
        let mb_step = p.kn * p.inertia * S_BEND * d / R0 * DT;
        let alpha = 0.5 * t_twist * DT;
        for k in 1..=n1 + n2 + n3 + n4 {
            sim.advance().unwrap();
            let j2 = k.saturating_sub(n1).min(n2);
            let j3 = k.saturating_sub(n1 + n2).min(n3);
            let j4 = k.saturating_sub(n1 + n2 + n3);
            let fn_b = p.kn * p.area * k.min(n1) as f64 * STEP;
            let phi = alpha * j4 as f64;
            let fs = rot_x(Vec3::new(0.0, fs_step * j2 as f64, 0.0), phi);
            let mb = rot_x(Vec3::new(0.0, 0.0, -mb_step * j3 as f64), phi);
            let mt = -p.ks * p.polar * t_twist * DT * j4 as f64;
            let bond = sim.bond_state::<BondState>(0).unwrap();
            close(bond.normal_force, fn_b, sum_tol(n1) * fn_b, "F_n");
            close_vec(bond.shear_force, fs, rot_tol(n2, j4) * fs.norm(), "F_s");
            close_vec(bond.bending_moment, mb, rot_tol(n3, j4) * mb.norm(), "M_b");
            close(bond.twist_moment, mt, sum_tol(j4) * mt.abs(), "M_t");
            // The stored vectors turn with the frame but keep their lengths.
            close(
                bond.shear_force.norm(),
                fs_step * j2 as f64,
                rot_tol(n2, j4) * fs.norm(),
                "|F_s|",
            );
            let (status, r) = sim.pair_report(0, 1);
            assert_eq!(status, PairStatus::Bonded);
            // Open by g: the contact carries nothing, the response is the bond's.
            let tol_f = rot_tol(n2, j4) * (fs.norm() + fn_b);
            close_vec(r.force_on_b, Vec3::new(-fn_b, fs.y, fs.z), tol_f, "force on B");
            let tol_m = rot_tol(n3, j4) * (mb.norm() + mt.abs());
            close_vec(r.moment_on_b, Vec3::new(mt, mb.y, mb.z), tol_m, "moment on B");
        }
        // The twist really turned the shear out of the x-y plane.
        assert!(
            sim.bond_state::<BondState>(0).unwrap().shear_force.z
                > 0.02 * sim.bond_state::<BondState>(0).unwrap().shear_force.norm()
        );
    }
}

#[test]
fn simultaneous_stretch_shear_bend_and_twist_match_the_closed_form_sums() {
    for (ra, rb) in RADII {
        let p = props(ra, rb);
        // A spins about z; B moves along x and spins about x and z: every
        // step has dU_n = V DT, dU_s = -(b r_b(k) + a r_a(k)) DT y, a bending
        // increment (b - a) DT z, a twist t DT, and the frame turns by
        // alpha = t DT / 2 about x. The branch lengths grow with the gap:
        // r_a(k) = R_A + g_k / 2, r_b(k) = R_B + g_k / 2, g_k = k V DT.
        let (a_z, b_z, t_x) = (16.0, 48.0, 4096.0);
        let n = 300u64;
        let a = [seg(n, ZERO, [0.0, 0.0, a_z])];
        let b = [seg(n, [V, 0.0, 0.0], [t_x, 0.0, b_z])];
        let mut sim = bonded_pair(ra, rb, &ELASTIC, &a, &b);
        let alpha = 0.5 * t_x * DT;
        let shear_increment = |k: u64| {
            let g = k as f64 * STEP;
            p.ks * p.area * (b_z * (rb + 0.5 * g) + a_z * (ra + 0.5 * g)) * DT
        };
        let bend_increment = -p.kn * p.inertia * (b_z - a_z) * DT;
        for big_k in 1..=n {
            sim.advance().unwrap();
            // F(K) = sum_k R(alpha)^(K-k) c_k: each increment is added in the
            // frame of its step and then turned with the frame.
            let mut fs = Vec3::zeros();
            let mut mb = Vec3::zeros();
            let mut scale_f = 0.0;
            for k in 1..=big_k {
                let turn = alpha * (big_k - k) as f64;
                fs += rot_x(Vec3::new(0.0, shear_increment(k), 0.0), turn);
                mb += rot_x(Vec3::new(0.0, 0.0, bend_increment), turn);
                scale_f += shear_increment(k);
            }
            let scale_m = bend_increment.abs() * big_k as f64;
            let fn_b = p.kn * p.area * big_k as f64 * STEP;
            let mt = -p.ks * p.polar * t_x * DT * big_k as f64;
            // Engine: ~5 eps per step for the transport and the addition;
            // ours: ~2 eps per term for the rotation and the sum; both
            // relative to the sum of the magnitudes of the increments.
            let tol = (7.0 * big_k as f64 + 16.0) * EPS;
            let bond = sim.bond_state::<BondState>(0).unwrap();
            close(bond.normal_force, fn_b, sum_tol(big_k) * fn_b, "F_n");
            close(bond.twist_moment, mt, sum_tol(big_k) * mt.abs(), "M_t");
            close_vec(bond.shear_force, fs, tol * scale_f, "F_s");
            close_vec(bond.bending_moment, mb, tol * scale_m, "M_b");
            let (_, r) = sim.pair_report(0, 1);
            close(
                r.normal_force,
                -fn_b,
                sum_tol(big_k) * fn_b,
                "reported F_n (compression positive)",
            );
            close(r.shear_force, fs.norm(), tol * scale_f, "reported |F_s|");
            close(r.bending_moment, mb.norm(), tol * scale_m, "reported |M_b|");
            close(r.twist_moment, mt, sum_tol(big_k) * mt.abs(), "reported M_t");
        }
        // The frame turned by 300 alpha = 0.073 rad: the z parts are far above
        // the tolerances, so the rotation is really tested.
        let bond = sim.bond_state::<BondState>(0).unwrap();
        assert!(bond.shear_force.z.abs() > 0.01 * bond.shear_force.norm());
        assert!(bond.bending_moment.y.abs() > 0.01 * bond.bending_moment.norm());
    }
}

// ---------------------------------------------------------------- failure

/// Runs `sim`, a bond with the strengths of `o`, to its first break within
/// `last` steps and checks it against the closed-form stresses
/// `at(k) = (sigma, tau)`: the predicted mode, which must be `mode`, the
/// predicted step, the break record (stresses within sum_tol of the strength
/// crossed) and the cleared bond.
#[track_caller]
fn assert_breaks_as_predicted(
    sim: &mut Simulation,
    o: &Opts,
    last: u64,
    mode: FailureMode,
    at: impl Fn(u64) -> (f64, f64),
) {
    let (k_break, predicted, s) = expected_break(last, o.tensile, |k| {
        let (sigma, tau) = at(k);
        Stresses {
            sigma,
            tau,
            strength: o.shear,
        }
    });
    assert_eq!(predicted, mode);
    assert_eq!(run_to_break(sim, last), k_break, "break step");
    let strength = match mode {
        FailureMode::Tension => o.tensile,
        FailureMode::Shear => o.shear,
        other => panic!("{other:?} is not a parallel-bond failure mode"),
    };
    assert_break(
        &sim.breaks[0],
        k_break,
        mode,
        s.sigma,
        s.tau,
        strength,
        sum_tol(k_break),
    );
    assert_broken(sim);
}

#[test]
fn pure_tension_breaks_when_fn_over_ab_reaches_the_tensile_strength() {
    let sigma_c = 6.0e6;
    let o = Opts {
        tensile: sigma_c,
        contact: false,
        ..ELASTIC
    };
    for (ra, rb) in RADII {
        let p = props(ra, rb);
        let n = 400u64;
        let mut sim = bonded_pair(ra, rb, &o, &still(n), &[seg(n, [V, 0.0, 0.0], ZERO)]);
        let sigma = |k: u64| p.kn * k as f64 * STEP; // F_n / A_b
        assert_breaks_as_predicted(&mut sim, &o, n, FailureMode::Tension, |k| (sigma(k), 0.0));
        // The bond is gone: pulling on, nothing holds B back.
        for _ in 0..10 {
            sim.advance().unwrap();
            assert_eq!(sim.pair_report(0, 1).1.force_on_b, Vec3::zeros());
            assert_broken(&sim);
        }
    }
}

#[test]
fn pure_bending_breaks_when_m_rb_over_ib_reaches_the_tensile_strength() {
    let sigma_c = 4.0e6;
    let o = Opts {
        tensile: sigma_c,
        shear: 1.0e6, // low: bending must not be mistaken for shear
        contact: false,
        normal_update: "incremental",
    };
    for (ra, rb) in RADII {
        let p = props(ra, rb);
        let n = 400u64;
        let (a, b) = bend_spins(ra, rb, n);
        let mut sim = bonded_pair(ra, rb, &o, &[a], &[b]);
        let dtheta = S_BEND * (ra + rb) / R0 * DT;
        // Peripheral stress |M_b| R_b / I_b with M_b = kn I_b theta.
        let sigma = |k: u64| p.kn * p.inertia * dtheta * k as f64 * p.rb / p.inertia;
        assert_breaks_as_predicted(&mut sim, &o, n, FailureMode::Tension, |k| (sigma(k), 0.0));
    }
}

#[test]
fn pure_shear_breaks_when_fs_over_ab_reaches_the_shear_strength() {
    let tau_c = 5.0e6;
    let o = Opts {
        tensile: 1.0e6, // low: shear must not be mistaken for tension
        shear: tau_c,
        contact: false,
        normal_update: "incremental",
    };
    for (ra, rb) in RADII {
        let p = props(ra, rb);
        let n = 400u64;
        let spins = [seg(n, ZERO, [0.0, 0.0, OMEGA])];
        let mut sim = bonded_pair(ra, rb, &o, &spins, &spins);
        let tau = |k: u64| p.ks * OMEGA * (ra + rb) * DT * k as f64; // |F_s| / A_b
        assert_breaks_as_predicted(&mut sim, &o, n, FailureMode::Shear, |k| (0.0, tau(k)));
    }
}

#[test]
fn pure_twist_breaks_in_shear_when_mt_rb_over_jb_reaches_the_shear_strength() {
    let tau_c = 5.0e6;
    let o = Opts {
        tensile: 1.0e6,
        shear: tau_c,
        contact: false,
        normal_update: "incremental",
    };
    for (ra, rb) in RADII {
        let p = props(ra, rb);
        let n = 400u64;
        let a = [seg(n, ZERO, [-T_A, 0.0, 0.0])];
        let b = [seg(n, ZERO, [T_B, 0.0, 0.0])];
        let mut sim = bonded_pair(ra, rb, &o, &a, &b);
        // |M_t| R_b / J_b with M_t = ks J_b theta_t.
        let tau = |k: u64| p.ks * p.polar * (T_A + T_B) * DT * k as f64 * p.rb / p.polar;
        assert_breaks_as_predicted(&mut sim, &o, n, FailureMode::Shear, |k| (0.0, tau(k)));
    }
}

#[test]
fn after_a_tension_break_only_the_frictional_contact_acts() {
    let sigma_c = 6.0e6;
    let o = Opts {
        tensile: sigma_c,
        ..ELASTIC
    };
    for (ra, rb) in RADII {
        let p = props(ra, rb);
        let (kc, ksc) = contact_stiffness(ra, rb);
        let (k_break, _, _) = expected_break(400, sigma_c, |k| Stresses {
            sigma: p.kn * k as f64 * STEP,
            tau: 0.0,
            strength: NEVER,
        });
        // Pull 20 steps beyond the break, push back to 60 steps of overlap,
        // slide by equal spins, then pull apart again.
        let n_pull = k_break + 20;
        let n_push = n_pull + 60;
        let (n_slide, n_apart) = (150u64, 80u64);
        let spin = [0.0, 0.0, OMEGA];
        let a = [
            seg(n_pull + n_push, ZERO, ZERO),
            seg(n_slide, ZERO, spin),
            seg(n_apart, ZERO, ZERO),
        ];
        let b = [
            seg(n_pull, [V, 0.0, 0.0], ZERO),
            seg(n_push, [-V, 0.0, 0.0], ZERO),
            seg(n_slide, ZERO, spin),
            seg(n_apart, [V, 0.0, 0.0], ZERO),
        ];
        let mut sim = bonded_pair(ra, rb, &o, &a, &b);
        assert_eq!(run_to_break(&mut sim, n_pull), k_break);
        assert_break(
            &sim.breaks[0],
            k_break,
            FailureMode::Tension,
            p.kn * k_break as f64 * STEP,
            0.0,
            sigma_c,
            sum_tol(k_break),
        );
        for _ in k_break..n_pull {
            sim.advance().unwrap();
        }
        // Pushing back: no force while apart; once overlapping, F_n = k_n u
        // of the contact alone.
        for j in 1..=n_push {
            sim.advance().unwrap();
            assert_broken(&sim);
            let units = j as i64 - n_pull as i64;
            let (_, r) = sim.pair_report(0, 1);
            if units > 0 {
                let fn_c = kc * units as f64 * STEP;
                close(r.normal_force, fn_c, PRODUCT_TOL * fn_c, "contact F_n after the break");
                assert_eq!(r.shear_force, 0.0);
                assert_eq!(r.moment_on_b, Vec3::zeros(), "no bond moment after the break");
            } else {
                assert_eq!(r.force_on_b, Vec3::zeros(), "step {j} of pushing: a force while apart");
            }
        }
        // Sliding: elastic up to mu F_n, then exactly at the cap.
        let u = 60.0 * STEP;
        let fn_c = kc * u;
        let per_step = ksc * OMEGA * (ra + rb - u) * DT;
        let limit = MU * fn_c;
        for j in 1..=n_slide {
            sim.advance().unwrap();
            assert_broken(&sim);
            let (_, r) = sim.pair_report(0, 1);
            close(r.normal_force, fn_c, PRODUCT_TOL * fn_c, "contact F_n while sliding");
            let elastic = per_step * j as f64;
            // Sum of j increments (sum_tol) or the cap (4 eps), see linear_contact.rs.
            assert!(
                (elastic / limit - 1.0).abs() > MARGIN,
                "slip too close to a step boundary"
            );
            if elastic < limit {
                close(r.shear_force, elastic, sum_tol(j) * elastic, "elastic contact F_s");
            } else {
                close(r.shear_force, MU * r.normal_force, CAP_TOL * limit, "|F_s| = mu F_n");
            }
            assert!(
                r.shear_force <= MU * r.normal_force * (1.0 + CAP_TOL),
                "Coulomb cap violated"
            );
        }
        assert!(per_step * n_slide as f64 > 1.5 * limit, "the path must reach sliding");
        // Pulling apart: the contact unloads, and no tension ever appears.
        for j in 1..=n_apart {
            sim.advance().unwrap();
            let (_, r) = sim.pair_report(0, 1);
            let units = 60 - j as i64;
            if units > 0 {
                let fn_c = kc * units as f64 * STEP;
                close(r.normal_force, fn_c, PRODUCT_TOL * fn_c, "contact F_n while opening");
                close(r.shear_force, MU * r.normal_force, CAP_TOL * limit, "cap while opening");
            } else {
                assert_eq!(r.force_on_b, Vec3::zeros(), "tension after the break");
            }
            assert_broken(&sim);
        }
    }
}
