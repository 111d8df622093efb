//! Malformed cross-check case files are refused by `bondlab crosscheck`
//! with the file and the key named, never with a panic: the four panics the
//! reliability issue found (one `[[particle]]`; `phase = []` for a LAMMPS,
//! a LIGGGHTS and a YADE case) and the rules `caseio.py` enforces, so the
//! two readers accept the same cases.

use bondlab::crosscheck::{self, Case};
use std::path::Path;
use std::process::Command;

/// One case of each peer family, as committed.
const CASES: [&str; 3] = ["lammps_hooke_normal", "liggghts_hooke_normal", "yade_frict_normal"];

fn fixture(name: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("fixtures/cases/{name}.toml"));
    std::fs::read_to_string(p).unwrap()
}

/// The case text with everything from the second `[[particle]]` table to
/// the next table removed.
fn one_particle(text: &str) -> String {
    let first = text.find("[[particle]]").unwrap();
    let second = first + 1 + text[first + 1..].find("[[particle]]").unwrap();
    let rest = &text[second + 1..];
    let next = rest.find("\n[").map_or(text.len(), |i| second + 1 + i + 1);
    format!("{}{}", &text[..second], &text[next..])
}

/// The case text with its `[[phase]]` tables replaced by `phase = []`
/// (placed before the first table, where a top-level key belongs).
fn no_phases(text: &str) -> String {
    let mut out = String::from("phase = []\n");
    let mut skipping = false;
    for line in text.lines() {
        let t = line.trim_start();
        if t.starts_with('[') {
            skipping = t.starts_with("[[phase]]");
        }
        if !skipping {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

/// Runs `bondlab crosscheck` on `text` as case `name`; returns the exit code
/// and standard error.
fn crosscheck_cli(name: &str, text: &str) -> (Option<i32>, String) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(format!("{name}.toml")), text).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_bondlab"))
        .args(["crosscheck", name, "--cases-dir"])
        .arg(dir.path())
        .arg("--out")
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned())
}

fn load(name: &str, text: &str) -> Result<Case, String> {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join(format!("{name}.toml"));
    std::fs::write(&p, text).unwrap();
    Case::load(&p)
}

#[test]
fn a_case_with_one_particle_is_refused_without_a_panic() {
    for name in CASES {
        let (code, err) = crosscheck_cli(name, &one_particle(&fixture(name)));
        assert!(!err.contains("panicked"), "{name}: {err}");
        assert_eq!(code, Some(2), "{name}: {err}");
        assert!(err.contains("`particle`") && err.contains("not 1"), "{name}: {err}");
    }
}

#[test]
fn a_case_with_no_phase_is_refused_without_a_panic() {
    for name in CASES {
        let (code, err) = crosscheck_cli(name, &no_phases(&fixture(name)));
        assert!(!err.contains("panicked"), "{name}: {err}");
        assert_eq!(code, Some(2), "{name}: {err}");
        assert!(err.contains("`phase`") && err.contains("at least one"), "{name}: {err}");
    }
}

/// A case assembled in memory skips `Case::load`'s checks: the scene
/// builders still refuse it rather than index past the end.
#[test]
fn the_scene_builders_refuse_an_unchecked_case_without_a_panic() {
    for name in CASES {
        let peer = name.split('_').next().unwrap();
        let good = load(name, &fixture(name)).unwrap();
        for text in [one_particle(&fixture(name)), no_phases(&fixture(name))] {
            // Resolved as `Case::load` resolves, so the builders reach the
            // particles and phases.
            let mut doc = toml::from_str(&text).unwrap();
            crosscheck::resolve_case_defaults(&mut doc, &good.law);
            let case = Case { doc, ..good.clone() };
            let e = crosscheck::scene_for(&case, peer).unwrap_err();
            assert!(e.contains("particle") || e.contains("phase"), "{name}: {e}");
        }
    }
}

/// The rules of caseio.py, one broken at a time, each refused with its key.
#[test]
fn the_case_reader_is_as_strict_as_the_python_one() {
    let base = fixture("lammps_hooke_normal");
    let edits: &[(&str, &str, &str)] = &[
        ("dt = 1.0e-6", "dt = 1.0e-6\ntypo = 1", "simulation.typo"),
        ("dt = 1.0e-6", "dt = -1.0e-6", "simulation.dt"),
        (
            "dt = 1.0e-6",
            "dt = 1.0e-6\nlocal_damping = 1.5",
            "simulation.local_damping",
        ),
        (
            "dt = 1.0e-6",
            "dt = 1.0e-6\ngravity = [0, 0, -9.81, 1]",
            "simulation.gravity",
        ),
        ("radius = 0.012", "radius = 0.0", "particle[0].radius"),
        (
            "density = 2500.0\n\n[[particle]]",
            "density = -1.0\n\n[[particle]]",
            "particle[0].density",
        ),
        (
            "position = [0.0, 0.0, 0.0]",
            "position = [0.0, 0.0]",
            "particle[0].position",
        ),
        (
            "position = [0.0, 0.0, 0.0]",
            "position = [0.0, 0.0, 0.0]\nmotion = \"flying\"",
            "particle[0].motion",
        ),
        ("friction = 0.5", "friction = -0.5", "law.friction"),
        ("friction = 0.5", "friction = 0.5\nfrction = 1.0", "law.frction"),
        ("damping = \"velocity\"", "damping = \"sticky\"", "law.damping"),
        ("tangential_stiffness = 80000.0   # N/m", "", "law.tangential_stiffness"),
        ("# approach\nsteps = 300", "# approach\nsteps = 0", "phase[0].steps"),
        (
            "velocity = { 1 = [-0.01, -0.015, -0.03] }",
            "velocity = { 2 = [0.0, 0.0, 0.0] }",
            "phase[0].velocity.2",
        ),
        ("every = 5", "every = 0", "output.every"),
        ("every = 5", "every = 5\npairs = \"none\"", "output"),
        ("peers = [\"lammps\"]", "peers = [\"yade\"]", "case.peers"),
        ("law = \"lammps_granular\"", "law = \"lammps_gran\"", "case.law"),
        (
            "[simulation]",
            "[bonds]\npairs = [[0, 1]]\n\n[simulation]",
            "bonds.pairs",
        ),
    ];
    for (old, new, key) in edits {
        assert_eq!(base.matches(old).count(), 1, "{old}");
        let text = base.replacen(old, new, 1);
        let e = load("lammps_hooke_normal", &text).expect_err(key);
        assert!(e.contains(&format!("`{key}`")), "{key}: {e}");
    }
}

#[test]
fn every_committed_case_passes_the_reader() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cases = Case::all(root).unwrap();
    assert!(cases.len() >= 60, "{} cases", cases.len());
}
