//! Assemblies (3 to 100 particles) against the peers: every pair and every
//! particle compared at every recorded step, inside the window where the
//! two codes' trajectories have not yet been separated by round-off growth.
//! The windows and the tolerance are defined, with their measurements, in
//! `src/crosscheck/mod.rs` (`ASSEMBLY_WINDOWS`, `ASSEMBLY`); each test
//! prints the error growth over the whole run (`-- --nocapture`), the
//! measurement the window comes from.

use bondlab::crosscheck::{ASSEMBLY_WINDOWS, Case, is_mirrored, replay};
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn assert_agrees_inside_its_window(case_name: &str, peer: &str) {
    let case = Case::find(&root(), case_name).unwrap();
    let o = replay(&case, peer, &root().join("reference")).unwrap_or_else(|e| panic!("{e}"));
    let mut line = format!(
        "{case_name} ({peer}): within {:e} until step {:?}; largest relative error at steps:",
        o.tolerance.relative, o.agrees_until
    );
    for (step, e) in o.step_errors.iter().step_by((o.step_errors.len() / 12).max(1)) {
        line += &format!(" {step}:{e:.1e}");
    }
    println!("{line}");
    print!("{}", o.summary());
    o.verdict().unwrap_or_else(|e| panic!("{e}"));
    assert!(
        o.steps_compared > 10,
        "{case_name}: a window of {} recorded steps",
        o.steps_compared
    );
}

#[test]
fn every_assembly_case_has_a_measured_window() {
    for case in Case::all(&root()).unwrap() {
        if case.particle_count() > 2 {
            for peer in case.peers.iter().filter(|p| is_mirrored(p, &case.law)) {
                assert!(
                    ASSEMBLY_WINDOWS.iter().any(|w| w.0 == case.name && w.1 == peer),
                    "{} ({peer}) has no window",
                    case.name
                );
            }
        }
    }
}

#[test]
fn liggghts_frictional_pile_settling_on_a_held_floor_matches_liggghts_until_round_off_separates_them() {
    assert_agrees_inside_its_window("liggghts_hooke_pile", "liggghts");
}

#[test]
fn liggghts_spinning_cluster_hitting_a_plate_matches_liggghts_over_the_whole_impact() {
    assert_agrees_inside_its_window("liggghts_hertz_cluster_impact", "liggghts");
}

#[test]
fn yade_frictional_pile_with_local_damping_matches_yade_until_round_off_separates_them() {
    assert_agrees_inside_its_window("yade_frict_pile", "yade");
}

#[test]
fn yade_bonded_chain_bent_as_a_cantilever_then_vibrating_matches_yade() {
    assert_agrees_inside_its_window("yade_cohfrict_chain_bending", "yade");
}

#[test]
fn yade_bonded_lattice_sheared_to_13_breaks_matches_yade_break_for_break() {
    assert_agrees_inside_its_window("yade_cohfrict_lattice_break", "yade");
}

#[test]
fn lammps_bonded_chain_bent_as_a_cantilever_then_vibrating_matches_lammps() {
    assert_agrees_inside_its_window("lammps_bpm_chain_bending", "lammps");
}

#[test]
fn lammps_cluster_hitting_a_plate_matches_lammps_over_the_whole_impact() {
    assert_agrees_inside_its_window("lammps_hertz_mindlin_cluster_impact", "lammps");
}
