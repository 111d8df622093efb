//! Closed-form verification of the Ding & Zhang (2014) bond
//! (bond-laws.md section 3) on two bonded spheres, with equal and unequal
//! radii: failure with moment contribution factors beta_n, beta_s, the
//! Mohr-Coulomb shear strength with either normal-stress reading, the
//! reduction to the Potyondy & Cundall bond, what remains after a break, and
//! the tension cap.
//!
//! Set-up shared by the engine tests (as in parallel_bond.rs): sphere A at the
//! origin, sphere B on the +x axis, touching (gap exactly zero) and bonded at
//! build time, both driven by prescribed velocities. Radii, positions,
//! velocities, spins and the time step are dyadic, so the geometry and the
//! contact-point velocities are exact in binary floating point and only the
//! force arithmetic rounds. Motions (none moves the normal):
//! - stretch / compress: B moves along +-x at V (dU_n = +-V DT per step);
//! - shear: A and B spin at the same Omega about z: no relative rotation,
//!   B's contact point slides past A's at -Omega d along y;
//! - bend: opposite spins about z with omega_A r_a = -omega_B r_b, so the
//!   contact point has no relative velocity (exactly, here);
//! - twist: spins about x, the normal.
//!
//! Stresses, from the spec: sigma = F_n/A + beta_n |M_b| R_b / I (tension
//! positive), tau = |F_s|/A + beta_s |M_t| R_b / J; tension failure at
//! sigma >= sigma_t, checked first; shear failure at tau >= c + s_n tan(phi)
//! with s_n = -F_n/A ("mean") or s_n = -sigma ("peripheral").

mod common;

use bondlab::Vec3;
use bondlab::engine::{BreakEvent, PairStatus, Simulation};
use bondlab::geometry::{BodyState, YadeGeometry, sphere_sphere};
use bondlab::laws::parallel_bond::BondElastic;
use bondlab::laws::{BondLaw, BondState, DingZhang, FailureMode, NormalStressForShear, NormalUpdate};
use common::{
    CAP_TOL, DT, E_B, EPS, KAPPA_B, LAMBDA, MARGIN, MU, NEVER, OMEGA, PRODUCT_TOL, R0, RADII, S_BEND, STEP, Seg,
    Stresses, T_A, T_B, V, ZERO, assert_break_record, assert_broken, bend_spins, close, contact_law_toml,
    contact_stiffness, driven_pair, expected_break, num, parallel_bond_toml, props, run_to_break, seg, still, sum_tol,
};

/// Parameters of a Ding & Zhang bond in a scene.
#[derive(Clone, Copy)]
struct Dz {
    tensile: f64,
    cohesion: f64,
    phi_deg: f64,
    beta_n: f64,
    beta_s: f64,
    /// "mean" or "peripheral".
    stress: &'static str,
    cap: bool,
}

impl Dz {
    fn toml(&self) -> String {
        format!(
            "law = \"ding_zhang\"\nmaterials = [\"rock\", \"rock\"]\nmodulus = {}\nstiffness_ratio = {}\n\
             radius_multiplier = {}\ntensile_strength = {}\ncohesion = {}\nfriction_angle_deg = {}\n\
             beta_n = {}\nbeta_s = {}\nmohr_coulomb_stress = \"{}\"\ntension_cap = {}",
            num(E_B),
            num(KAPPA_B),
            num(LAMBDA),
            num(self.tensile),
            num(self.cohesion),
            num(self.phi_deg),
            num(self.beta_n),
            num(self.beta_s),
            self.stress,
            self.cap
        )
    }
    fn tan_phi(&self) -> f64 {
        self.phi_deg.to_radians().tan()
    }
    /// The spec's Mohr-Coulomb strength at compression-positive s_n.
    fn shear_strength(&self, s_n: f64) -> f64 {
        let s = if self.cap { s_n.max(-self.tensile) } else { s_n };
        self.cohesion + s * self.tan_phi()
    }
}

/// Two touching spheres bonded by `bond_law` (the body of a `[[bond_law]]`
/// table), with the linear contact in parallel if `contact`.
fn bonded_pair(ra: f64, rb: f64, bond_law: &str, contact: bool, a: &[Seg], b: &[Seg]) -> Simulation {
    driven_pair(ra, rb, &contact_law_toml(contact), Some(bond_law), a, b)
}

/// Checks the break record against the closed form at the break step: step,
/// time, pair, law, mode, sigma, tau and the strength crossed (tensile
/// strength, or the Mohr-Coulomb strength at the step's normal stress).
/// `tol` is relative to `scale`, the largest stress of the record, so that a
/// zero stress is checked too.
#[track_caller]
fn assert_break(e: &BreakEvent, step: u64, mode: FailureMode, s: Stresses, tensile: f64, tol: f64) {
    assert_break_record(e, step, "ding_zhang", mode);
    let scale = s.sigma.abs().max(s.tau).max(s.strength.abs());
    close(e.sigma, s.sigma, tol * scale, "sigma at break");
    close(e.tau, s.tau, tol * scale, "tau at break");
    match mode {
        FailureMode::Tension => assert_eq!(e.strength, tensile, "tensile strength crossed"),
        FailureMode::Shear => close(e.strength, s.strength, tol * scale, "Mohr-Coulomb strength crossed"),
        other => panic!("{other:?} is not a Ding & Zhang failure mode"),
    }
}

// ---------------------------------------------------------------- failure

#[test]
fn pure_tension_breaks_at_tensile_strength_for_any_beta() {
    let sigma_t = 6.0e6;
    for (ra, rb) in RADII {
        let p = props(ra, rb);
        let n = 400u64;
        let mut steps = Vec::new();
        for (beta_n, beta_s) in [(0.0, 0.0), (0.3, 0.6), (0.7, 0.2), (1.0, 1.0)] {
            for stress in ["mean", "peripheral"] {
                let dz = Dz {
                    tensile: sigma_t,
                    cohesion: 8.0e6,
                    phi_deg: 30.0,
                    beta_n,
                    beta_s,
                    stress,
                    cap: true,
                };
                let mut sim = bonded_pair(ra, rb, &dz.toml(), false, &still(n), &[seg(n, [V, 0.0, 0.0], ZERO)]);
                // F_n / A_b grows by kn_b V DT per step; no moment, so beta
                // plays no part; the shear strength c - sigma tan(phi) stays
                // above zero up to sigma_t, so tension decides.
                let at = |k: u64| {
                    let sigma = p.kn * k as f64 * STEP;
                    Stresses {
                        sigma,
                        tau: 0.0,
                        strength: dz.shear_strength(-sigma),
                    }
                };
                let (k_break, mode, s) = expected_break(n, sigma_t, at);
                assert_eq!(mode, FailureMode::Tension);
                assert_eq!(run_to_break(&mut sim, n), k_break, "beta_n {beta_n}, {stress}");
                assert_break(&sim.breaks[0], k_break, mode, s, sigma_t, sum_tol(k_break));
                assert_broken(&sim);
                steps.push(k_break);
            }
        }
        assert!(steps.iter().all(|&k| k == steps[0]));
    }
}

#[test]
fn pure_bending_breaks_when_beta_n_m_rb_over_ib_reaches_tensile_strength() {
    let sigma_t = 3.0e6;
    for (ra, rb) in RADII {
        let p = props(ra, rb);
        let n = 600u64;
        let dtheta = S_BEND * (ra + rb) / R0 * DT;
        let mut steps = Vec::new();
        for beta_n in [0.25, 0.5, 1.0] {
            for stress in ["mean", "peripheral"] {
                let dz = Dz {
                    tensile: sigma_t,
                    cohesion: 1.0e7,
                    phi_deg: 30.0,
                    beta_n,
                    beta_s: 0.5,
                    stress,
                    cap: true,
                };
                let (sa, sb) = bend_spins(ra, rb, n);
                let mut sim = bonded_pair(ra, rb, &dz.toml(), false, &[sa], &[sb]);
                let at = |k: u64| {
                    // |M_b| = kn_b I_b theta, and sigma = beta_n |M_b| R_b / I_b.
                    let m = p.kn * p.inertia * dtheta * k as f64;
                    let sigma = beta_n * m * p.rb / p.inertia;
                    let s_n = if stress == "mean" { 0.0 } else { -sigma };
                    Stresses {
                        sigma,
                        tau: 0.0,
                        strength: dz.shear_strength(s_n),
                    }
                };
                let (k_break, mode, s) = expected_break(n, sigma_t, at);
                assert_eq!(mode, FailureMode::Tension);
                assert_eq!(run_to_break(&mut sim, n), k_break, "beta_n {beta_n}, {stress}");
                assert_break(&sim.breaks[0], k_break, mode, s, sigma_t, sum_tol(k_break));
                assert_broken(&sim);
                steps.push((beta_n, k_break));
            }
        }
        // The moment contribution really scales the bending term: a smaller
        // beta_n needs proportionally more rotation.
        assert!(steps[0].1 > steps[2].1 && steps[2].1 > steps[4].1, "{steps:?}");
        // A bending break is a tension break: the Mohr-Coulomb reading is irrelevant.
        assert!(steps.chunks(2).all(|m| m[0] == m[1]), "{steps:?}");
    }
}

#[test]
fn pure_twist_breaks_in_shear_when_beta_s_mt_rb_over_jb_reaches_cohesion() {
    let c = 4.0e6;
    for (ra, rb) in RADII {
        let p = props(ra, rb);
        let n = 600u64;
        let mut steps = Vec::new();
        for beta_s in [0.25, 0.5, 1.0] {
            let dz = Dz {
                tensile: 1.0e6, // low: twisting must not be mistaken for tension
                cohesion: c,
                phi_deg: 30.0,
                beta_n: 1.0,
                beta_s,
                stress: "peripheral",
                cap: true,
            };
            let a = [seg(n, ZERO, [-T_A, 0.0, 0.0])];
            let b = [seg(n, ZERO, [T_B, 0.0, 0.0])];
            let mut sim = bonded_pair(ra, rb, &dz.toml(), false, &a, &b);
            let at = |k: u64| {
                let mt = p.ks * p.polar * (T_A + T_B) * DT * k as f64;
                Stresses {
                    sigma: 0.0,
                    tau: beta_s * mt * p.rb / p.polar,
                    strength: c, // s_n = 0 for either reading
                }
            };
            let (k_break, mode, s) = expected_break(n, 1.0e6, at);
            assert_eq!(mode, FailureMode::Shear);
            assert_eq!(run_to_break(&mut sim, n), k_break, "beta_s {beta_s}");
            assert_break(&sim.breaks[0], k_break, mode, s, 1.0e6, sum_tol(k_break));
            assert_broken(&sim);
            steps.push(k_break);
        }
        assert!(steps[0] > steps[1] && steps[1] > steps[2], "{steps:?}");
    }
}

#[test]
fn with_zero_betas_moments_are_carried_but_never_enter_failure() {
    let (sigma_t, c) = (3.0e6, 4.0e6);
    for (ra, rb) in RADII {
        let p = props(ra, rb);
        for stress in ["mean", "peripheral"] {
            let dz = Dz {
                tensile: sigma_t,
                cohesion: c,
                phi_deg: 30.0,
                beta_n: 0.0,
                beta_s: 0.0,
                stress,
                cap: true,
            };
            // Bend, then twist, each to several times the strengths (had the
            // moments counted), then pull: only the pull may break the bond.
            let (n_bend, n_twist, n_pull) = (300u64, 300u64, 300u64);
            let (sa, sb) = bend_spins(ra, rb, n_bend);
            let a = [sa, seg(n_twist, ZERO, [-T_A, 0.0, 0.0]), seg(n_pull, ZERO, ZERO)];
            let b = [
                sb,
                seg(n_twist, ZERO, [T_B, 0.0, 0.0]),
                seg(n_pull, [V, 0.0, 0.0], ZERO),
            ];
            let mut sim = bonded_pair(ra, rb, &dz.toml(), false, &a, &b);
            let theta_b = S_BEND * (ra + rb) / R0 * DT * n_bend as f64;
            let theta_t = (T_A + T_B) * DT * n_twist as f64;
            let mb = p.kn * p.inertia * theta_b;
            let mt = p.ks * p.polar * theta_t;
            assert!(mb * p.rb / p.inertia > 3.0 * sigma_t && mt * p.rb / p.polar > 3.0 * c);
            for _ in 0..n_bend + n_twist {
                sim.advance().unwrap();
            }
            assert!(sim.breaks.is_empty() && sim.bond(0).intact);
            // The moments are carried in full (the twist turns M_b about the
            // normal but keeps its length: ~5 eps per transport, 300 of them).
            let bond = sim.bond_state::<BondState>(0).unwrap();
            close(
                bond.bending_moment.norm(),
                mb,
                (sum_tol(n_bend) + 5.0 * 300.0 * EPS) * mb,
                "|M_b|",
            );
            close(bond.twist_moment, -mt, sum_tol(n_twist) * mt, "M_t");
            let at = |k: u64| {
                let sigma = p.kn * k.saturating_sub(n_bend + n_twist) as f64 * STEP;
                let s_n = -sigma; // both readings: beta_n = 0
                Stresses {
                    sigma,
                    tau: 0.0,
                    strength: dz.shear_strength(s_n),
                }
            };
            let (k_break, mode, s) = expected_break(n_bend + n_twist + n_pull, sigma_t, at);
            assert_eq!(mode, FailureMode::Tension);
            assert_eq!(run_to_break(&mut sim, n_pull), k_break, "{stress}");
            assert_break(
                &sim.breaks[0],
                k_break,
                mode,
                s,
                sigma_t,
                sum_tol(k_break - n_bend - n_twist),
            );
        }
    }
}

/// Closed-form stresses on the path: bend by `n_bend` steps (zero gap),
/// compress by `n_comp` steps, then shear by equal spins.
fn bend_compress_shear(ra: f64, rb: f64, dz: Dz, n_bend: u64, n_comp: u64) -> impl Fn(u64) -> Stresses {
    let p = props(ra, rb);
    let dtheta = S_BEND * (ra + rb) / R0 * DT;
    let d = ra + rb - n_comp as f64 * STEP;
    move |k: u64| {
        let theta = dtheta * k.min(n_bend) as f64;
        let comp = k.saturating_sub(n_bend).min(n_comp) as f64;
        let j = k.saturating_sub(n_bend + n_comp) as f64;
        let s_mean = p.kn * comp * STEP; // -F_n / A_b, compression positive
        let bend = dz.beta_n * p.kn * theta * p.rb; // beta_n |M_b| R_b / I_b
        let sigma = -s_mean + bend;
        let s_n = match dz.stress {
            "mean" => s_mean,
            "peripheral" => -sigma,
            other => panic!("unknown reading {other}"),
        };
        Stresses {
            sigma,
            tau: p.ks * OMEGA * d * DT * j, // |F_s| / A_b
            strength: dz.shear_strength(s_n),
        }
    }
}

fn bend_compress_shear_motion(ra: f64, rb: f64, n_bend: u64, n_comp: u64, n_shear: u64) -> [Vec<Seg>; 2] {
    let (sa, sb) = bend_spins(ra, rb, n_bend);
    let spin = [0.0, 0.0, OMEGA];
    [
        vec![sa, seg(n_comp, ZERO, ZERO), seg(n_shear, ZERO, spin)],
        vec![sb, seg(n_comp, [-V, 0.0, 0.0], ZERO), seg(n_shear, ZERO, spin)],
    ]
}

const MC: Dz = Dz {
    tensile: 2.0e7,
    cohesion: 4.0e6,
    phi_deg: 30.0,
    beta_n: 0.5,
    beta_s: 0.5,
    stress: "mean",
    cap: true,
};

#[test]
fn shear_under_compression_breaks_on_the_mohr_coulomb_line_with_mean_stress() {
    for (ra, rb) in RADII {
        let mut previous = 0u64;
        for n_comp in [0u64, 80, 160, 240] {
            let dz = MC;
            let n_shear = 600u64;
            let [a, b] = bend_compress_shear_motion(ra, rb, 0, n_comp, n_shear);
            let mut sim = bonded_pair(ra, rb, &dz.toml(), false, &a, &b);
            let at = bend_compress_shear(ra, rb, dz, 0, n_comp);
            let (k_break, mode, s) = expected_break(n_comp + n_shear, dz.tensile, at);
            assert_eq!(mode, FailureMode::Shear);
            // On the line: tau = c + s_n tan(phi) with s_n = kn_b n_comp V DT
            // (the closure's strength, recomputed here from the spec's formula
            // without the cap: 4 eps allows for a different association of the
            // product and the sum, two roundings each).
            let s_n = props(ra, rb).kn * n_comp as f64 * STEP;
            close(
                s.strength,
                MC.cohesion + s_n * MC.tan_phi(),
                4.0 * EPS * s.strength,
                "line",
            );
            assert_eq!(run_to_break(&mut sim, n_comp + n_shear), k_break, "n_comp {n_comp}");
            assert_break(&sim.breaks[0], k_break, mode, s, dz.tensile, sum_tol(k_break));
            assert!(sim.breaks[0].tau >= sim.breaks[0].strength);
            assert_broken(&sim);
            // More compression, more shear needed: the shear phase lengthens.
            assert!(k_break - n_comp > previous, "n_comp {n_comp}");
            previous = k_break - n_comp;
        }
    }
}

#[test]
fn peripheral_mohr_coulomb_stress_includes_the_bending_term_and_each_reading_breaks_on_its_own_line() {
    for (ra, rb) in RADII {
        for (n_bend, n_comp) in [(100u64, 150u64), (200, 50), (60, 250)] {
            let n_shear = 600u64;
            let last = n_bend + n_comp + n_shear;
            let mut breaks = Vec::new();
            for stress in ["mean", "peripheral"] {
                let dz = Dz { stress, ..MC };
                let [a, b] = bend_compress_shear_motion(ra, rb, n_bend, n_comp, n_shear);
                let mut sim = bonded_pair(ra, rb, &dz.toml(), false, &a, &b);
                let at = bend_compress_shear(ra, rb, dz, n_bend, n_comp);
                let (k_break, mode, s) = expected_break(last, dz.tensile, at);
                assert_eq!(mode, FailureMode::Shear);
                assert_eq!(
                    run_to_break(&mut sim, last),
                    k_break,
                    "{stress}, bend {n_bend}, comp {n_comp}"
                );
                assert_break(&sim.breaks[0], k_break, mode, s, dz.tensile, sum_tol(k_break));
                assert_broken(&sim);
                breaks.push((k_break, s.strength));
            }
            // The two readings differ by beta_n |M_b| R_b / I_b tan(phi) in
            // strength, so the peripheral bond (lower s_n) breaks earlier.
            let (mean, peripheral) = (breaks[0], breaks[1]);
            assert!(peripheral.0 < mean.0, "{breaks:?}");
            assert!(peripheral.1 < mean.1, "{breaks:?}");
        }
    }
}

#[test]
fn with_unit_betas_zero_friction_and_cohesion_equal_shear_strength_it_is_the_parallel_bond_step_for_step() {
    // A path through all four modes: stretch + shear + bend + twist together,
    // then compression (into overlap, so the contact acts too) with other
    // spins, then stretch again until the bond breaks.
    let a = [
        seg(80, ZERO, [0.0, 0.0, 16.0]),
        seg(80, ZERO, [0.0, 0.0, -32.0]),
        seg(300, ZERO, [0.0, 0.0, 8.0]),
    ];
    let b = [
        seg(80, [V, 0.0, 0.0], [128.0, 0.0, 48.0]),
        seg(80, [-2.0 * V, 0.0, 0.0], [-64.0, 0.0, 32.0]),
        seg(300, [V, 0.0, 0.0], [256.0, 0.0, 64.0]),
    ];
    let n = 460u64;
    for (ra, rb) in RADII {
        for (tensile, shear) in [(8.0e6, NEVER), (NEVER, 8.0e6), (8.0e6, 8.0e6)] {
            for stress in ["mean", "peripheral"] {
                for cap in [true, false] {
                    let dz = Dz {
                        tensile,
                        cohesion: shear,
                        phi_deg: 0.0,
                        beta_n: 1.0,
                        beta_s: 1.0,
                        stress,
                        cap,
                    };
                    let mut s_dz = bonded_pair(ra, rb, &dz.toml(), true, &a, &b);
                    // The parallel bond with the same elastic constants; its
                    // normal update is the default, like the Ding & Zhang bond's.
                    let pb = parallel_bond_toml(tensile, shear, "incremental");
                    let mut s_pb = bonded_pair(ra, rb, &pb, true, &a, &b);
                    for k in 1..=n {
                        s_dz.advance().unwrap();
                        s_pb.advance().unwrap();
                        // Identical to the last bit: same state, same response,
                        // same forces and torques on the particles.
                        assert_eq!(
                            s_dz.bond_state::<BondState>(0),
                            s_pb.bond_state::<BondState>(0),
                            "step {k}"
                        );
                        assert_eq!(s_dz.bond(0).intact, s_pb.bond(0).intact, "step {k}");
                        assert_eq!(s_dz.pair_report(0, 1), s_pb.pair_report(0, 1), "step {k}");
                        assert_eq!(s_dz.particles.force, s_pb.particles.force, "step {k}");
                        assert_eq!(s_dz.particles.torque, s_pb.particles.torque, "step {k}");
                        assert_eq!(s_dz.breaks.len(), s_pb.breaks.len(), "step {k}");
                    }
                    assert_eq!(s_dz.breaks.len(), 1, "the path must break the bond");
                    let (e_dz, e_pb) = (&s_dz.breaks[0], &s_pb.breaks[0]);
                    assert_eq!(
                        (
                            e_dz.step,
                            e_dz.a,
                            e_dz.b,
                            e_dz.mode,
                            e_dz.sigma,
                            e_dz.tau,
                            e_dz.strength
                        ),
                        (
                            e_pb.step,
                            e_pb.a,
                            e_pb.b,
                            e_pb.mode,
                            e_pb.sigma,
                            e_pb.tau,
                            e_pb.strength
                        )
                    );
                    assert_eq!((e_dz.law, e_pb.law), ("ding_zhang", "parallel_bond"));
                    // The break comes after the compression, so every mode
                    // has loaded the bond before it fails.
                    assert!(e_dz.step > 160, "broke at {} (tensile {tensile:e})", e_dz.step);
                    if shear == NEVER {
                        assert_eq!(e_dz.mode, FailureMode::Tension);
                    }
                    if tensile == NEVER {
                        assert_eq!(e_dz.mode, FailureMode::Shear);
                    }
                }
            }
        }
    }
}

#[test]
fn after_a_shear_break_under_compression_only_friction_remains_at_the_coulomb_cap() {
    for (ra, rb) in RADII {
        let p = props(ra, rb);
        let (kc, ksc) = contact_stiffness(ra, rb);
        let (n_comp, n_shear, n_open) = (120u64, 400u64, 150u64);
        let dz = MC;
        let [mut a, mut b] = bend_compress_shear_motion(ra, rb, 0, n_comp, n_shear);
        a.push(seg(n_open, ZERO, ZERO));
        b.push(seg(n_open, [V, 0.0, 0.0], ZERO));
        let mut sim = bonded_pair(ra, rb, &dz.toml(), true, &a, &b);
        let (k_break, mode, s) =
            expected_break(n_comp + n_shear, dz.tensile, bend_compress_shear(ra, rb, dz, 0, n_comp));
        assert_eq!(mode, FailureMode::Shear);
        let u = n_comp as f64 * STEP;
        let d = ra + rb - u;
        let fn_c = kc * u;
        let limit = MU * fn_c;
        let contact_step = ksc * OMEGA * d * DT;
        let bond_step = p.ks * p.area * OMEGA * d * DT;
        for _ in 0..n_comp {
            sim.advance().unwrap();
        }
        for j in 1..=n_shear {
            sim.advance().unwrap();
            let k = n_comp + j;
            let (status, r) = sim.pair_report(0, 1);
            // The contact acts all along: elastic up to mu F_n, then sliding.
            let elastic = contact_step * j as f64;
            assert!(
                (elastic / limit - 1.0).abs() > MARGIN,
                "contact slip too close to a step boundary"
            );
            let fs_contact = elastic.min(limit);
            // Contact: sum_tol for the elastic sum, 4 eps for the cap.
            let tol_c = sum_tol(j) * fs_contact + CAP_TOL * limit;
            if k < k_break {
                assert_eq!(status, PairStatus::Bonded);
                // Bond (compressed, tension positive F_n_b = -kn A u) and
                // contact in parallel, both pushing B away and both shearing +y.
                let fn_total = p.kn * p.area * u + fn_c;
                close(r.normal_force, fn_total, sum_tol(n_comp) * fn_total, "bonded F_n");
                let fs_bond = bond_step * j as f64;
                close(
                    r.shear_force,
                    fs_bond + fs_contact,
                    sum_tol(j) * fs_bond + tol_c,
                    "bonded F_s",
                );
            } else {
                if k == k_break {
                    assert_break(&sim.breaks[0], k_break, mode, s, dz.tensile, sum_tol(k_break));
                    // The contact was already sliding when the bond broke.
                    assert!(elastic > limit);
                }
                assert_broken(&sim);
                close(r.normal_force, fn_c, PRODUCT_TOL * fn_c, "contact F_n after the break");
                close(
                    r.shear_force,
                    MU * r.normal_force,
                    CAP_TOL * limit,
                    "|F_s| = mu F_n after the break",
                );
                assert_eq!(r.moment_on_b, Vec3::zeros(), "a moment survived the break");
            }
        }
        assert!(k_break < n_comp + n_shear);
        // Opening: the cap follows F_n down; apart, nothing (no tension).
        for j in 1..=n_open {
            sim.advance().unwrap();
            assert_broken(&sim);
            let (_, r) = sim.pair_report(0, 1);
            let units = n_comp as i64 - j as i64;
            if units > 0 {
                let fn_c = kc * units as f64 * STEP;
                close(r.normal_force, fn_c, PRODUCT_TOL * fn_c, "contact F_n while opening");
                close(r.shear_force, MU * r.normal_force, CAP_TOL * limit, "cap while opening");
            } else {
                assert_eq!(r.force_on_b, Vec3::zeros(), "force after separation");
            }
        }
    }
}

// ---------------------------------------------------------------- unit level

fn law(tan_friction: f64, normal_stress: NormalStressForShear, tension_cap: bool, beta_n: f64) -> DingZhang {
    DingZhang {
        elastic: BondElastic {
            modulus: E_B,
            stiffness_ratio: KAPPA_B,
            radius_multiplier: LAMBDA,
            normal_update: NormalUpdate::Incremental,
        },
        beta_n,
        beta_s: 0.5,
        tan_friction,
        normal_stress,
        tension_cap,
    }
}

#[test]
fn tension_cap_holds_the_shear_strength_at_c_minus_sigma_t_tan_phi_below_the_cut_off() {
    let (c, sigma_t) = (4.0e6, 1.0e7);
    let tan = 30f64.to_radians().tan();
    let dz = law(tan, NormalStressForShear::Mean, true, 0.5);
    // On the line for s_n >= -sigma_t (compression positive)...
    for s_n in [2.0e7, 5.0e6, 0.0, -3.0e6, -sigma_t] {
        // One product and one sum: the same two roundings as the law.
        close(
            dz.shear_strength(s_n, c, sigma_t),
            c + s_n * tan,
            2.0 * EPS * c,
            "on the line",
        );
    }
    // ...and flat at c - sigma_t tan(phi) below it, however large the tension.
    let floor = c - sigma_t * tan;
    // Same two roundings (product, sum) as the law: 2 eps.
    for s_n in [-1.0000001 * sigma_t, -1.5e7, -1.0e9, f64::NEG_INFINITY] {
        close(dz.shear_strength(s_n, c, sigma_t), floor, 2.0 * EPS * c, "floor");
    }
    // With phi = 0 the strength is the cohesion whatever the normal stress.
    let flat = law(0.0, NormalStressForShear::Peripheral, true, 0.5);
    for s_n in [1.0e8, 0.0, -1.0e8] {
        assert_eq!(flat.shear_strength(s_n, c, sigma_t), c);
    }
}

#[test]
fn without_tension_cap_the_mohr_coulomb_line_continues_into_tension() {
    let (c, sigma_t) = (4.0e6, 1.0e7);
    let tan = 30f64.to_radians().tan();
    let dz = law(tan, NormalStressForShear::Mean, false, 0.5);
    // One product and one sum, as the law: 2 eps of the larger term.
    for s_n in [2.0e7, 0.0, -sigma_t, -1.5e7, -1.0e9] {
        close(
            dz.shear_strength(s_n, c, sigma_t),
            c + s_n * tan,
            2.0 * EPS * c.max(s_n.abs()),
            "line",
        );
    }
    // Far enough into tension the uncapped strength is negative.
    assert!(dz.shear_strength(-1.0e9, c, sigma_t) < 0.0);
    // The two agree down to the cut-off and differ beyond it.
    let capped = law(tan, NormalStressForShear::Mean, true, 0.5);
    assert_eq!(
        capped.shear_strength(-sigma_t, c, sigma_t),
        dz.shear_strength(-sigma_t, c, sigma_t)
    );
    assert!(capped.shear_strength(-1.5e7, c, sigma_t) > dz.shear_strength(-1.5e7, c, sigma_t));
}

/// Through `BondLaw::apply` the cap never matters: tension is checked first with
/// sigma >= F_n / A (beta_n >= 0), so a bond that reaches the shear check has
/// s_n > -sigma_t under either reading, where the cap is inactive. This sweep
/// over hand-made states shows it, including states loaded far beyond the
/// tensile cut-off where the two shear strengths differ.
#[test]
fn tension_cap_cannot_change_a_break_decision_because_tension_is_checked_first() {
    let (ra, rb) = (R0, 0.625 * R0);
    let (sigma_t, c) = (1.0e7, 4.0e6);
    let p = props(ra, rb);
    let body = |x: f64, r: f64| BodyState {
        position: Vec3::new(x, 0.0, 0.0),
        velocity: Vec3::zeros(),
        angular_velocity: Vec3::zeros(),
        radius: r,
        mass: 1.0,
    };
    // No increments: apply only evaluates the failure of the given state.
    let kin = sphere_sphere(&body(0.0, ra), &body(ra + rb, rb), None, DT, false);
    let (mut tension, mut shear, mut intact) = (0, 0, 0);
    for stress in [NormalStressForShear::Mean, NormalStressForShear::Peripheral] {
        for beta_n in [0.0, 0.5, 1.0] {
            for mean in [-3.0, -1.0, -0.5, 0.0, 0.5, 0.99, 1.5, 3.0] {
                for bend in [0.0, 0.5, 2.0] {
                    for tau in [0.0, 0.3, 0.9, 2.0, 5.0] {
                        let mut state = BondState::new(ra + rb, sigma_t, c);
                        state.normal_force = -mean * sigma_t * p.area; // mean is compression positive
                        state.bending_moment = Vec3::new(0.0, bend * sigma_t * p.inertia / p.rb, 0.0);
                        state.shear_force = Vec3::new(0.0, 0.0, tau * c * p.area);
                        let tan = 30f64.to_radians().tan();
                        let (mut s1, mut s2) = (state, state);
                        let r1 = law(tan, stress, true, beta_n).apply(&kin, &YadeGeometry::IDENTITY, &mut s1);
                        let r2 = law(tan, stress, false, beta_n).apply(&kin, &YadeGeometry::IDENTITY, &mut s2);
                        assert_eq!(r1, r2, "{stress:?} beta_n {beta_n} mean {mean} bend {bend} tau {tau}");
                        assert_eq!(s1, s2);
                        match r1.failure.map(|f| f.mode) {
                            Some(FailureMode::Tension) => tension += 1,
                            Some(FailureMode::Shear) => shear += 1,
                            Some(other) => panic!("{other:?} is not a Ding & Zhang failure mode"),
                            None => intact += 1,
                        }
                    }
                }
            }
        }
    }
    // The sweep covers all three outcomes, so the comparison is not vacuous.
    assert!(tension > 0 && shear > 0 && intact > 0, "{tension} {shear} {intact}");
}
