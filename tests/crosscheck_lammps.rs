//! bondlab's `lammps_granular`, the classic `lammps_gran_hooke`,
//! `lammps_gran_hooke_history`, `lammps_gran_hertz_history` and
//! `lammps_bpm_rotational` against LAMMPS (22 Jul 2025)
//! itself: the committed references (`reference/lammps/`, made by
//! `scripts/crosscheck/` from the case files in `fixtures/cases/`) replayed
//! through the engine from the same case description (`bondlab::crosscheck`),
//! force history by force history. No peer is needed. The tolerance (1e-9
//! relative, the bound for single contacts) and why it holds are
//! documented where it is defined, in `src/crosscheck/lammps.rs`.

use bondlab::crosscheck::{BpmFit, Case, Outcome, native_scene_for, replay, replay_scene};
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn assert_agrees(case_name: &str) {
    let case = Case::find(&root(), case_name).unwrap();
    let o = replay(&case, "lammps", &root().join("reference")).unwrap_or_else(|e| panic!("{e}"));
    assert_within(case_name, &o);
}

/// The native `parallel_bond` under the mapping of `docs/crosscheck.md`
/// against LAMMPS's bpm/rotational reference.
fn native(case_name: &str, fit: BpmFit) -> Outcome {
    let case = Case::find(&root(), case_name).unwrap();
    let scene = native_scene_for(&case, "lammps", fit).unwrap_or_else(|e| panic!("{e}"));
    replay_scene(&case, "lammps", &root().join("reference"), scene).unwrap_or_else(|e| panic!("{e}"))
}

fn assert_within(label: &str, o: &Outcome) {
    print!("{label}: {}", o.summary());
    o.verdict().unwrap_or_else(|e| panic!("{label}: {e}"));
}

#[test]
fn hooke_linear_history_normal_load_and_separation_matches_lammps() {
    assert_agrees("lammps_hooke_normal");
}

/// The driven atom under `fix move linear` (x = x0 + v (n - n0) dt), placed
/// the same way: the contact starts on LAMMPS's step (step by step, bondlab's
/// x += v dt misses the exact touch at step 60 by a step).
#[test]
fn hooke_normal_load_with_the_atom_driven_by_fix_move_linear_matches_lammps() {
    assert_agrees("lammps_hooke_normal_move_linear");
}

#[test]
fn hooke_linear_history_shear_to_coulomb_slip_and_reverse_matches_lammps() {
    assert_agrees("lammps_hooke_slip");
}

#[test]
fn hooke_combined_path_with_rotated_history_and_fresh_recontact_matches_lammps() {
    assert_agrees("lammps_hooke_combined");
}

#[test]
fn hooke_viscoelastic_free_oblique_impact_with_spin_matches_lammps() {
    assert_agrees("lammps_hooke_impact");
}

/// `pair_style gran/hooke/history`: the classic history (incremented, then
/// projected without rescaling) driven to the Coulomb limit and reversed.
#[test]
fn classic_hooke_history_shear_to_coulomb_slip_and_reverse_matches_lammps() {
    assert_agrees("lammps_gran_hooke_history_slip");
}

/// kt and gamma_t `NULL`, dampflag 1 (both m* gamma dampings), unequal radii
/// and masses, sliding during the impact.
#[test]
fn classic_hooke_history_damped_free_oblique_impact_with_nulls_matches_lammps() {
    assert_agrees("lammps_gran_hooke_history_impact");
}

/// dampflag 0 (gamma_t zeroed) with `limit_damping` cutting the tensile
/// normal force at separation.
#[test]
fn classic_hooke_history_dampflag_off_with_limit_damping_matches_lammps() {
    assert_agrees("lammps_gran_hooke_history_limit_damping");
}

/// `pair_style gran/hooke`: no history, the viscous tangential force at and
/// below its Coulomb cap, `limit_damping`.
#[test]
fn classic_hooke_without_history_damped_free_oblique_impact_matches_lammps() {
    assert_agrees("lammps_gran_hooke_impact");
}

/// `pair_style gran/hertz/history`: kn, kt in N/m^2 times sqrt(delta R*),
/// sheared to the Coulomb limit and reversed.
#[test]
fn classic_hertz_history_shear_to_coulomb_slip_and_reverse_matches_lammps() {
    assert_agrees("lammps_gran_hertz_history_slip");
}

/// gran/hertz/history with damping (dampflag 1) in an oblique impact of
/// unequal atoms, sliding.
#[test]
fn classic_hertz_history_damped_free_oblique_impact_matches_lammps() {
    assert_agrees("lammps_gran_hertz_history_impact");
}

/// gran/hertz/history with dampflag 0 and `limit_damping` cutting the
/// (hertz-scaled) tensile damping force in the last steps of contact.
#[test]
fn classic_hertz_history_dampflag_off_with_limit_damping_matches_lammps() {
    assert_agrees("lammps_gran_hertz_history_limit_damping");
}

#[test]
fn hertz_material_mindlin_normal_load_and_separation_matches_lammps() {
    assert_agrees("lammps_hertz_mindlin_normal");
}

#[test]
fn hertz_material_mindlin_shear_to_coulomb_slip_and_reverse_matches_lammps() {
    assert_agrees("lammps_hertz_mindlin_slip");
}

#[test]
fn hertz_material_mindlin_sds_rolling_to_its_cap_and_back_matches_lammps() {
    assert_agrees("lammps_hertz_mindlin_rolling");
}

#[test]
fn hertz_material_mindlin_marshall_twisting_to_its_cap_and_back_matches_lammps() {
    assert_agrees("lammps_hertz_mindlin_twist");
}

#[test]
fn hertz_material_mindlin_combined_path_with_rolling_and_twisting_matches_lammps() {
    assert_agrees("lammps_hertz_mindlin_combined");
}

#[test]
fn hertz_material_mindlin_sds_marshall_viscoelastic_free_impact_matches_lammps() {
    assert_agrees("lammps_hertz_mindlin_impact");
}

#[test]
fn bpm_rotational_tension_then_compression_matches_lammps() {
    assert_agrees("lammps_bpm_tension");
}

#[test]
fn bpm_rotational_shear_with_turning_atom_and_back_matches_lammps() {
    assert_agrees("lammps_bpm_shear");
}

#[test]
fn bpm_rotational_bending_by_either_atom_matches_lammps() {
    assert_agrees("lammps_bpm_bending");
}

#[test]
fn bpm_rotational_twisting_and_untwisting_matches_lammps() {
    assert_agrees("lammps_bpm_twisting");
}

#[test]
fn bpm_rotational_stretch_shear_bend_twist_in_three_phases_matches_lammps() {
    assert_agrees("lammps_bpm_combined");
}

#[test]
fn bpm_rotational_breaks_in_tension_at_the_step_lammps_does() {
    assert_agrees("lammps_bpm_break_tension");
}

#[test]
fn bpm_rotational_breaks_in_shear_at_the_step_lammps_does() {
    assert_agrees("lammps_bpm_break_shear");
}

#[test]
fn bpm_rotational_breaks_in_bending_at_the_step_lammps_does() {
    assert_agrees("lammps_bpm_break_bending");
}

#[test]
fn bpm_rotational_breaks_in_twisting_at_the_step_lammps_does() {
    assert_agrees("lammps_bpm_break_twisting");
}

#[test]
fn bpm_rotational_compression_adds_strength_against_shear_as_in_lammps() {
    assert_agrees("lammps_bpm_compression_strength");
}

#[test]
fn bpm_rotational_break_then_hooke_contact_from_the_next_step_matches_lammps() {
    assert_agrees("lammps_bpm_break_then_contact");
}

// The native mapping (docs/crosscheck.md, "parallel_bond for bpm/rotational"):
// Kr = kn A, Ks = ks A, Kt = ks J, Kb = kn I. The tolerance is computed with
// the scene from the case's largest spin (src/crosscheck/lammps.rs).

#[test]
fn parallel_bond_matches_lammps_bpm_rotational_in_tension_and_compression() {
    let o = native("lammps_bpm_tension", BpmFit::Bending);
    assert_within("lammps_bpm_tension (parallel_bond)", &o);
}

#[test]
fn parallel_bond_matches_lammps_bpm_rotational_for_small_twisting() {
    let o = native("lammps_bpm_twisting", BpmFit::Twisting);
    assert_within("lammps_bpm_twisting (parallel_bond)", &o);
}

/// The bending moment and the normal force agree within the bound. The
/// shear force that bending induces does not, at first order: the parallel
/// bond's shear is that of its contact point, R_A from A and R_B from B
/// (d = R_A + R_B here), so it goes as R_A theta_A + R_B theta_B, where
/// bpm/rotational's acts at the middle of the centre line, as d/2 (theta_A +
/// theta_B). With atom 2 (B) alone turned, the ratio is R_B / (d/2) = 6/7.
#[test]
fn parallel_bond_matches_lammps_bpm_rotational_for_small_bending() {
    let o = native("lammps_bpm_bending", BpmFit::Bending);
    for f in &o.families {
        println!(
            "lammps_bpm_bending (parallel_bond): {:<12} max rel {:.3e} (step {})",
            f.family, f.max_rel, f.at_step
        );
    }
    assert!(o.mismatches.is_empty(), "{:?}", o.mismatches);
    for f in o
        .families
        .iter()
        .filter(|f| f.family == "pair moment" || f.family == "pair fn")
    {
        assert!(
            f.max_rel <= o.tolerance.relative,
            "{} differs by {:e} at step {}",
            f.family,
            f.max_rel,
            f.at_step
        );
    }
    let (ra, rb) = (0.012, 0.009);
    let phase1: Vec<_> = o
        .samples
        .iter()
        .filter(|s| s.quantity == "fs" && s.step > 0 && s.step <= 100)
        .collect();
    assert_eq!(phase1.len(), 20, "the recorded steps of the first phase");
    for s in phase1 {
        let ratio = s.ours / s.theirs;
        assert!(
            (ratio - rb / (0.5 * (ra + rb))).abs() < 1e-2,
            "step {}: shear ratio {ratio}, expected R_B/(d/2) = 6/7",
            s.step
        );
    }
}

/// With LAMMPS's own contact torques (`-(n x fs)(R - delta/2)` plus rolling
/// and twisting, no part from the normal force) every two-particle granular
/// case is LAMMPS's to the bit in every per-atom column: force, torque,
/// position, velocity and spin (the pair columns are derived by the
/// converter, in its own arithmetic). With the lever arms of the force at
/// the contact point the torques were 3.8e-15 to 9.4e-14 off.
#[test]
fn granular_two_particle_cases_match_lammps_bit_for_bit_in_every_per_atom_column() {
    let mut checked = 0;
    for case in Case::all(&root()).unwrap() {
        if case.law != "lammps_granular" || case.particle_count() != 2 || !case.peers.iter().any(|p| p == "lammps") {
            continue;
        }
        let o = replay(&case, "lammps", &root().join("reference")).unwrap_or_else(|e| panic!("{e}"));
        for f in o.families.iter().filter(|f| !f.family.starts_with("pair")) {
            assert!(
                f.max_rel == 0.0,
                "{}: {} off by {:e} at step {}",
                case.name,
                f.family,
                f.max_rel,
                f.at_step
            );
        }
        checked += 1;
    }
    assert!(checked >= 10, "{checked} cases");
}
