//! A checkpoint's state, restored into a fresh build of the same scene,
//! steps on bit for bit as the simulation it was taken from; and what a
//! checkpoint of the 10,000-sphere bonded benchmark costs (size, time to
//! encode and write), printed for docs/scene-format.md.

use bondlab::checkpoint::{self, Checkpoint, SimState};
use bondlab::scene::Scene;
use std::path::Path;
use std::time::Instant;

fn build(name: &str) -> bondlab::scene::Built {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(name);
    Scene::read(&path).expect("scene").build(false).expect("builds")
}

#[test]
fn a_restored_bench_lattice_steps_on_bit_for_bit_and_its_checkpoint_cost_is_printed() {
    let name = "fixtures/bench_bonded_lattice_dz.toml";
    let mut a = build(name);
    for _ in 0..30 {
        a.sim.advance().expect("stable");
    }
    a.sim.breaks.clear();
    let t = Instant::now();
    let c = Checkpoint {
        scene_path: name.into(),
        label: name.into(),
        scene_sha256: String::new(),
        build_sha256: String::new(),
        force_time_step: false,
        every: 30,
        steps: a.steps,
        outputs: Vec::new(),
        previous_kinetic: None,
        sim: SimState::of(&a.sim).expect("encodes"),
    };
    let dir = tempfile::tempdir().expect("temporary directory");
    let bytes = checkpoint::write(dir.path(), &c).expect("written");
    let write_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let back = checkpoint::read(dir.path()).expect("read back");
    let read_s = t.elapsed().as_secs_f64();
    eprintln!(
        "{name}: {} particles, {} bonds: checkpoint {bytes} bytes, state taken, encoded and written (synced) in {write_s:.3} s, read and decoded in {read_s:.3} s",
        a.sim.particles.len(),
        a.sim.bond_count()
    );
    let mut b = build(name);
    back.sim.restore(&mut b.sim).expect("restores");
    assert_eq!(
        checkpoint::fingerprint(&a.sim).expect("a"),
        checkpoint::fingerprint(&b.sim).expect("b"),
        "the restored state is the state taken"
    );
    for _ in 0..30 {
        a.sim.advance().expect("stable");
        b.sim.advance().expect("stable");
    }
    assert_eq!(a.sim.step, 60);
    assert_eq!(
        checkpoint::fingerprint(&a.sim).expect("a"),
        checkpoint::fingerprint(&b.sim).expect("b"),
        "30 steps after the restore, every bit of the state is the same"
    );
    let moved = a
        .sim
        .particles
        .position
        .iter()
        .zip(&build(name).sim.particles.position)
        .any(|(x, y)| x != y);
    assert!(moved, "the comparison is of a state that changed");
}
