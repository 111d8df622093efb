//! bondlab's `lammps_granular` and `lammps_bpm_rotational` against LAMMPS (22 Jul 2025)
//! itself: the committed references (`reference/lammps/`, made by
//! `scripts/crosscheck/` from the case files in `fixtures/cases/`) replayed
//! through the engine from the same case description (`bondlab::crosscheck`),
//! force history by force history. No peer is needed. The tolerance (1e-9
//! relative, the bound for single contacts) and why it holds are
//! documented where it is defined, in `src/crosscheck/lammps.rs`.

use bondlab::crosscheck::{Case, replay};
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn assert_agrees(case_name: &str) {
    let case = Case::find(&root(), case_name).unwrap();
    let o = replay(&case, "lammps", &root().join("reference")).unwrap_or_else(|e| panic!("{e}"));
    for f in &o.families {
        println!(
            "{case_name}: {:<12} max rel {:.3e} (step {})",
            f.family, f.max_rel, f.at_step
        );
    }
    assert!(
        o.mismatches.is_empty(),
        "{case_name}: {:?}",
        &o.mismatches[..o.mismatches.len().min(5)]
    );
    for f in &o.families {
        assert!(
            f.max_rel <= o.tolerance.relative,
            "{case_name}: {} differs from LAMMPS by {:e} (relative) at step {}",
            f.family,
            f.max_rel,
            f.at_step
        );
    }
}

#[test]
fn hooke_linear_history_normal_load_and_separation_matches_lammps() {
    assert_agrees("lammps_hooke_normal");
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
