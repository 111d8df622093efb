//! The cross-check scripts' package (`scripts/crosscheck/bondlab_xc/`):
//! its structure, checked by `scripts/crosscheck/check_package.py` with the
//! system's python3 (no peer needed, under a second each).

use std::process::Command;

fn check(what: &str) {
    let root = env!("CARGO_MANIFEST_DIR");
    let out = Command::new("python3")
        .arg("scripts/crosscheck/check_package.py")
        .arg(what)
        .current_dir(root)
        .output()
        .expect("python3 runs");
    assert!(
        out.status.success(),
        "check_package.py {what} failed:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// No import cycle in the package; the core imports no adapter, an adapter
/// no other adapter; no script finds a module by a string.
#[test]
fn crosscheck_package_imports_run_one_way_core_to_adapters_to_registry() {
    check("layers");
}

/// Every peer a case file lists has a complete adapter in the registry
/// under its own name; an unknown peer is refused naming the known ones.
#[test]
fn every_case_peer_has_a_registered_adapter() {
    check("registry");
}

/// The one dump reader keeps a repeated step's first snapshot, reads
/// atom and local dumps, refuses a truncated file, and no other script
/// parses dumps itself.
#[test]
fn one_dump_reader_serves_every_script() {
    check("dump");
}

/// Every `scripts/crosscheck/*.py` named in the docs, scripts, tests or CI
/// exists and loads (its imports resolve).
#[test]
fn every_named_crosscheck_entry_point_loads() {
    check("entry_points");
}
