//! bondlab's `yade_frict`, `yade_cohfrict` and `yade_jcfpm` against YADE 2023.02a itself: the
//! committed references (`reference/yade/`, made by `scripts/crosscheck/`
//! from the case files in `fixtures/cases/`) replayed through the engine from
//! the same case description (`bondlab::crosscheck`), force history by force
//! history. No peer is needed. The tolerance (1e-9 relative, the issue's
//! bound for single contacts) and why it holds are documented where it is
//! defined, in `src/crosscheck/yade.rs`.

use bondlab::crosscheck::{Case, native_mapping_for, replay, replay_scene};
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn assert_agrees(case_name: &str) {
    let case = Case::find(&root(), case_name).unwrap();
    let o = replay(&case, "yade", &root().join("reference")).unwrap_or_else(|e| panic!("{e}"));
    print!("{}", o.summary());
    o.verdict().unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn frict_normal_approach_load_unload_and_erase_matches_yade() {
    assert_agrees("yade_frict_normal");
}

#[test]
fn frict_shear_to_coulomb_slip_and_reverse_matches_yade() {
    assert_agrees("yade_frict_slip");
}

#[test]
fn frict_gear_rolling_makes_no_shear_with_full_radii_matches_yade() {
    assert_agrees("yade_frict_rolling");
}

#[test]
fn frict_stored_shear_turns_with_the_mean_spin_matches_yade() {
    assert_agrees("yade_frict_twist");
}

#[test]
fn frict_two_materials_slide_erase_and_new_contact_matches_yade() {
    assert_agrees("yade_frict_combined");
}

#[test]
fn frict_without_ratcheting_correction_matches_yade() {
    assert_agrees("yade_frict_noratchet");
}

/// Spheres exactly touching: YADE's interaction exists at zero overlap (zero
/// force), and bondlab reports the pair in contact too.
#[test]
fn frict_interaction_at_exactly_zero_overlap_is_a_contact_as_in_yade() {
    assert_agrees("yade_frict_touch");
}

#[test]
fn frict_free_sphere_impact_with_gravity_and_local_damping_matches_yade() {
    assert_agrees("yade_frict_impact");
}

/// Local damping without dampGravity: the damping's velocity estimate is
/// built from the bond's force alone, as YADE's NewtonIntegrator does.
#[test]
fn cohfrict_free_sphere_damped_without_damping_gravity_matches_yade() {
    assert_agrees("yade_cohfrict_free_nodampgrav");
}

/// A second YADE stage (its own O.run, new velocities set before it): its
/// first iteration counts the new velocity at once (without mirroring it,
/// the shear is off by k_s v dt = 1.1e-2 N from step 100 on).
#[test]
fn cohfrict_two_stages_normal_load_then_shear_matches_yade() {
    assert_agrees("yade_cohfrict_stages");
}

#[test]
fn cohfrict_bond_pulled_and_pushed_matches_yade() {
    assert_agrees("yade_cohfrict_normal");
}

#[test]
fn cohfrict_not_fragile_plastic_shear_and_reverse_matches_yade() {
    assert_agrees("yade_cohfrict_shear");
}

#[test]
fn cohfrict_total_form_bending_by_gear_rolling_matches_yade() {
    assert_agrees("yade_cohfrict_rolling");
}

#[test]
fn cohfrict_total_form_twisting_matches_yade() {
    assert_agrees("yade_cohfrict_twist");
}

#[test]
fn cohfrict_two_materials_total_form_everything_at_once_matches_yade() {
    assert_agrees("yade_cohfrict_combined");
}

#[test]
fn cohfrict_incremental_form_everything_at_once_matches_yade() {
    assert_agrees("yade_cohfrict_combined_incremental");
}

#[test]
fn cohfrict_incremental_moments_capped_by_eta_roll_and_twist_match_yade() {
    assert_agrees("yade_cohfrict_moments_plastic");
}

#[test]
fn cohfrict_fragile_tensile_break_then_frictional_recontact_matches_yade() {
    assert_agrees("yade_cohfrict_break_tension");
}

#[test]
fn cohfrict_fragile_shear_break_sliding_then_erased_in_tension_matches_yade() {
    assert_agrees("yade_cohfrict_break_shear");
}

#[test]
fn cohfrict_not_fragile_plastic_opening_and_unp_max_break_matches_yade() {
    assert_agrees("yade_cohfrict_break_plastic");
}

#[test]
fn jcfpm_bond_compressed_pulled_and_released_matches_yade() {
    assert_agrees("yade_jcfpm_normal");
}

#[test]
fn jcfpm_bond_sheared_twisted_and_rolled_matches_yade() {
    assert_agrees("yade_jcfpm_combined");
}

#[test]
fn jcfpm_tensile_break_then_residual_friction_recontact_matches_yade() {
    assert_agrees("yade_jcfpm_break_tension");
}

#[test]
fn jcfpm_shear_break_sliding_and_erase_recreate_flicker_matches_yade() {
    assert_agrees("yade_jcfpm_break_shear");
}

#[test]
fn jcfpm_bond_at_a_gap_sheared_in_tension_breaks_and_is_erased_matches_yade() {
    assert_agrees("yade_jcfpm_break_shear_tension");
}

#[test]
fn jcfpm_different_types_are_frictional_from_the_start_matches_yade() {
    assert_agrees("yade_jcfpm_not_cohesive");
}

#[test]
fn jcfpm_never_erase_keeps_the_broken_bond_and_its_init_d_through_separation_matches_yade() {
    assert_agrees("yade_jcfpm_never_erase");
}

/// bondlab against the Python mirror of YADE (`scripts/peers/yade/mirror_yade.py`)
/// rather than YADE: what is left is bondlab's own round-off, without YADE's
/// (Eigen's summation order in the overlap). Needs the mirror's references:
/// `python3 scripts/peers/yade/mirror_reference.py DIR`, then
/// `YADE_MIRROR_REF=DIR cargo test --release --test crosscheck_yade -- --ignored`.
#[test]
#[ignore = "needs YADE_MIRROR_REF: references written by scripts/peers/yade/mirror_reference.py"]
fn agrees_with_the_python_mirror_to_round_off() {
    let dir = PathBuf::from(
        std::env::var("YADE_MIRROR_REF")
            .expect("YADE_MIRROR_REF=DIR, with DIR written by python3 scripts/peers/yade/mirror_reference.py DIR"),
    );
    for case in Case::all(&root())
        .unwrap()
        .iter()
        .filter(|c| c.law.starts_with("yade_"))
    {
        let o = replay(case, "yade", &dir).unwrap_or_else(|e| panic!("{e}"));
        println!("{}: max rel {:.3e} against the mirror", case.name, o.max_rel());
        assert!(o.mismatches.is_empty(), "{}: {:?}", case.name, &o.mismatches);
        assert!(o.max_rel() <= 1e-12, "{}: {:e} from the mirror", case.name, o.max_rel());
    }
}

/// The native mapping of item 7 (`ding_zhang` with zero betas for JCFpm,
/// `parallel_bond` for CohFrict; docs/crosscheck.md) against YADE's
/// reference, up to step `until` (where the two laws are meant to agree).
fn assert_native_agrees(case_name: &str, until: Option<u64>) {
    let case = Case::find(&root(), case_name).unwrap();
    let mut r = native_mapping_for(&case, "yade").unwrap_or_else(|e| panic!("{e}"));
    if let Some(u) = until {
        r.compare_until = u;
    }
    let o = replay_scene(&case, "yade", &root().join("reference"), r).unwrap_or_else(|e| panic!("{e}"));
    print!("(native) {}", o.summary());
    o.verdict().unwrap_or_else(|e| panic!("native law: {e}"));
}

#[test]
fn ding_zhang_with_zero_betas_matches_yade_jcfpm_in_compression_and_tension() {
    assert_native_agrees("yade_jcfpm_normal", None);
}

#[test]
fn ding_zhang_with_zero_betas_matches_yade_jcfpm_tensile_break() {
    // Both carry nothing from the break (step 170) on; YADE's frictional
    // re-contact at step 493 has no counterpart in a bond without a contact law.
    assert_native_agrees("yade_jcfpm_break_tension", Some(490));
}

#[test]
fn ding_zhang_with_zero_betas_matches_yade_jcfpm_shear_break_in_tension() {
    // A bond across a gap, sheared in tension: YADE erases it at the shear
    // break (step 250), the native bond carries nothing: the whole history.
    assert_native_agrees("yade_jcfpm_break_shear_tension", None);
}

#[test]
fn parallel_bond_matches_yade_cohfrict_pulled_and_pushed() {
    assert_native_agrees("yade_cohfrict_normal", None);
}

#[test]
fn parallel_bond_matches_yade_cohfrict_bending() {
    assert_native_agrees("yade_cohfrict_rolling", None);
}

#[test]
fn parallel_bond_matches_yade_cohfrict_shear_until_slip() {
    // Not fragile: CohFrict slips from about step 210 (shear adhesion plus
    // friction reached); the parallel bond is elastic.
    assert_native_agrees("yade_cohfrict_shear", Some(200));
}
