//! bondlab's `liggghts_hooke` and `liggghts_hertz` against LIGGGHTS 3.8.0 itself: the committed
//! references (`reference/liggghts/`, made by `scripts/crosscheck/` from the
//! case files in `fixtures/cases/`) replayed through the engine from the same
//! case description (`bondlab::crosscheck`), force history by force history.
//! No peer is needed. The tolerance (1e-9 relative, the bound for
//! single contacts) and why it holds are documented where it is defined, in
//! `src/crosscheck/liggghts.rs`.

use bondlab::crosscheck::{Case, replay};
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn assert_agrees(case_name: &str) {
    let case = Case::find(&root(), case_name).unwrap();
    let o = replay(&case, "liggghts", &root().join("reference")).unwrap_or_else(|e| panic!("{e}"));
    print!("{}", o.summary());
    o.verdict().unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn hooke_shear_to_coulomb_slip_and_back_matches_liggghts() {
    assert_agrees("liggghts_hooke_slip");
}

#[test]
fn hooke_normal_load_unload_with_sjkr_cohesion_matches_liggghts() {
    assert_agrees("liggghts_hooke_normal");
}

/// An atom with a velocity and a spin but in no integrating fix: it stays
/// where it is while the contact sees its motion (the shear grows).
#[test]
fn hooke_normal_load_against_a_frozen_atom_with_a_velocity_matches_liggghts() {
    assert_agrees("liggghts_hooke_frozen");
}

/// The driven atom under `fix move linear`, placed the same way.
#[test]
fn hooke_normal_load_with_the_atom_driven_by_fix_move_linear_matches_liggghts() {
    assert_agrees("liggghts_hooke_normal_move_linear");
}

#[test]
fn hertz_shear_to_coulomb_slip_and_back_matches_liggghts() {
    assert_agrees("liggghts_hertz_slip");
}

#[test]
fn hertz_normal_load_unload_with_sjkr_cohesion_matches_liggghts() {
    assert_agrees("liggghts_hertz_normal");
}

#[test]
fn hooke_epsd2_rolling_matches_liggghts() {
    assert_agrees("liggghts_hooke_rolling");
}

#[test]
fn hooke_twist_about_the_normal_matches_liggghts() {
    assert_agrees("liggghts_hooke_twist");
}

#[test]
fn hertz_epsd2_rolling_matches_liggghts() {
    assert_agrees("liggghts_hertz_rolling");
}

#[test]
fn hertz_twist_about_the_normal_matches_liggghts() {
    assert_agrees("liggghts_hertz_twist");
}

#[test]
fn hertz_cdt_rolling_matches_liggghts() {
    assert_agrees("liggghts_hertz_rolling_cdt");
}

#[test]
fn hooke_with_limit_force_no_tangential_damping_and_kt_to_kn_matches_liggghts() {
    assert_agrees("liggghts_hooke_options");
}

#[test]
fn hooke_combined_path_with_history_resumed_after_separation_matches_liggghts() {
    assert_agrees("liggghts_hooke_combined");
}

#[test]
fn hooke_history_dropped_by_a_rebuild_in_the_gap_matches_liggghts() {
    assert_agrees("liggghts_hooke_history_dropped");
}

#[test]
fn hertz_combined_path_matches_liggghts() {
    assert_agrees("liggghts_hertz_combined");
}

#[test]
fn hooke_free_oblique_impact_with_spin_matches_liggghts() {
    assert_agrees("liggghts_hooke_impact");
}

#[test]
fn hertz_free_oblique_impact_with_spin_matches_liggghts() {
    assert_agrees("liggghts_hertz_impact");
}
