//! The failures of the reliability issue, each reproduced: inputs that used
//! to pass `check` (extra vector items, coincident particles, a radius of
//! 5e-324, densities and moduli that give dt = 0, a lattice of a billion
//! sites, a gap tolerance of 1e308, a duration of 1e300 s), misleading
//! messages, an unstable run that reported "completed", and the run's
//! account of itself: run.json from the start, signals, a failing disk,
//! headers from the start, the default output directory.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn fixture(name: &str) -> String {
    std::fs::read_to_string(root().join("fixtures").join(name)).unwrap()
}

fn edit(text: &str, old: &str, new: &str) -> String {
    assert_eq!(text.matches(old).count(), 1, "`{old}` must occur once");
    text.replacen(old, new, 1)
}

fn bondlab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bondlab")).args(args).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// `bondlab check` on `text` (with `extra` arguments): exit code and stderr.
fn check(text: &str, extra: &[&str]) -> (Option<i32>, String) {
    let tmp = tempfile::tempdir().unwrap();
    let p = write(tmp.path(), "s.toml", text);
    let mut args = vec!["check", p.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = bondlab(&args);
    (o.status.code(), stderr(&o))
}

fn assert_refused(text: &str, expected: &[&str]) {
    let (code, err) = check(text, &[]);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(code, Some(2), "should be refused:\n{err}");
    for e in expected {
        assert!(err.contains(e), "the message should mention {e:?}:\n{err}");
    }
}

fn run_json(out: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(out.join("run.json")).unwrap()).unwrap()
}

const TENSION: &str = "single_bond_tension.toml";

#[test]
fn fixed_length_vectors_refuse_extra_items() {
    let t = fixture(TENSION);
    assert_refused(
        &edit(
            &t,
            "position = [0.0, 0.0, 0.0] # m",
            "position = [0, 0, -5e-3, \"junk\", {a = 1}]",
        ),
        &["position", "invalid length 5", "exactly 3"],
    );
    assert_refused(
        &edit(
            &t,
            "time_step = \"auto\"",
            "time_step = \"auto\"\ngravity = [0.0, 0.0, -9.81, 0.0]",
        ),
        &["gravity", "invalid length 4"],
    );
    let lattice = fixture("bench_bonded_lattice_dz.toml");
    assert_refused(
        &edit(&lattice, "count = [20, 20, 25]", "count = [20, 20, 25, 4]"),
        &["count", "invalid length 4"],
    );
    assert_refused(
        &edit(&t, "position = [0.0, 0.0, 0.0] # m", "position = [0.0, 0.0]"),
        &["position", "invalid length 2"],
    );
}

#[test]
fn coincident_or_deeply_overlapping_particles_are_refused_with_both_ids() {
    let t = fixture(TENSION);
    assert_refused(
        &edit(&t, "position = [2.0e-3, 0.0, 0.0]", "position = [0.0, 0.0, 0.0]"),
        &[
            "`particle[1].position`",
            "particles 0 and 1 coincide",
            "0.5 of the smaller radius",
        ],
    );
    // Overlapping by 0.6 of the radius (1 mm spheres 1.4 mm apart): refused;
    // by 0.4 (a contact test may start so): accepted.
    assert_refused(
        &edit(&t, "position = [2.0e-3, 0.0, 0.0]", "position = [1.4e-3, 0.0, 0.0]"),
        &["particles 0 and 1 overlap"],
    );
    let (code, err) = check(
        &edit(&t, "position = [2.0e-3, 0.0, 0.0]", "position = [1.6e-3, 0.0, 0.0]"),
        &[],
    );
    assert_eq!(code, Some(0), "{err}");
}

#[test]
fn radius_density_and_modulus_outside_their_ranges_are_named_with_the_range() {
    let t = fixture(TENSION);
    let first_radius = t.find("radius = ").unwrap();
    let line_end = first_radius + t[first_radius..].find('\n').unwrap();
    let tiny = format!("{}radius = 5e-324{}", &t[..first_radius], &t[line_end..]);
    assert_refused(&tiny, &["`particle[0].radius`", "[1e-9, 1e3] m"]);
    for d in ["1e308", "1e-308"] {
        assert_refused(
            &edit(&t, "density = 2650.0", &format!("density = {d}")),
            &["`material[0].density`", "[1e-3, 1e6] kg/m^3"],
        );
    }
    assert_refused(
        &t.replacen("modulus = 1.0e9", "modulus = 1.0e308", 1),
        &["modulus`", "[1e3, 1e13] Pa"],
    );
}

#[test]
fn an_untagged_key_error_says_what_forms_the_key_takes() {
    let t = fixture(TENSION);
    let text = edit(
        &t,
        "tensile_strength = 1.0e6   # Pa",
        "tensile_strength = { mean = 1e6 }",
    );
    assert_refused(
        &text,
        &[
            "`bond_law[0].tensile_strength`",
            "a number (Pa)",
            "{ mean = <Pa>, std = <Pa> }",
        ],
    );
    let (_, err) = check(&text, &[]);
    assert!(!err.contains("untagged enum"), "{err}");
    assert_refused(
        &edit(&t, "time_step = \"auto\"", "time_step = true"),
        &["a number of seconds or \"auto\""],
    );
}

#[test]
fn an_out_path_that_is_a_file_is_refused_without_claiming_rows_were_kept() {
    let tmp = tempfile::tempdir().unwrap();
    let file = write(tmp.path(), "afile", "not a directory");
    let scene = root().join("fixtures").join(TENSION);
    let o = bondlab(&["run", scene.to_str().unwrap(), "--out", file.to_str().unwrap(), "-q"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("is a file, not a directory"), "{err}");
    assert!(!err.contains("rows written"), "{err}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "not a directory");
}

#[test]
fn huge_scenes_are_refused_before_building_with_the_estimate_and_the_limit() {
    let lattice = fixture("bench_bonded_lattice_dz.toml");
    let billion = edit(&lattice, "count = [20, 20, 25]", "count = [1000, 1000, 1000]");
    assert_refused(
        &billion,
        &["`lattice`", "1.000e9 particles", "limit of 4.000 GiB", "--max-memory"],
    );
    let gap = edit(&lattice, "gap_tolerance = 1.0e-8", "gap_tolerance = 1e308");
    assert_refused(&gap, &["`bonds.gap_tolerance`", "bonds", "limit of 4.000 GiB"]);
    // The limit is the user's: the benchmark itself passes by default and is
    // refused under a limit of 1 MiB.
    assert_eq!(check(&lattice, &[]).0, Some(0));
    let (code, err) = check(&lattice, &["--max-memory", "1M"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("limit of 1.0 MiB"), "{err}");
}

#[test]
fn run_lengths_of_no_step_or_too_many_steps_are_refused() {
    let t = fixture(TENSION);
    assert_refused(
        &edit(&t, "duration = 4.0e-4", "duration = 1e300"),
        &[
            "`simulation.duration`",
            "steps",
            "limit of 100000000 steps",
            "--max-steps",
        ],
    );
    assert_refused(
        &edit(&t, "time_step = \"auto\"", "time_step = 5e-324"),
        &["`simulation.time_step`", "5e-324"],
    );
    assert_refused(
        &edit(&t, "duration = 4.0e-4", "duration = 1e-30"),
        &["`simulation.duration`", "no step"],
    );
    // The step limit is the user's too.
    let (code, err) = check(&t, &["--max-steps", "100"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("limit of 100 steps"), "{err}");
}

/// A scene at `factor` times its critical time step.
fn at_critical_times(name: &str, factor: f64, dir: &Path) -> PathBuf {
    let text = fixture(name);
    let scene = write(dir, "auto.toml", &text);
    let o = bondlab(&["check", scene.to_str().unwrap()]);
    let line = String::from_utf8_lossy(&o.stdout).into_owned();
    let crit: f64 = line
        .split("critical estimate ")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    write(
        dir,
        "fast.toml",
        &edit(
            &text,
            "time_step = \"auto\"",
            &format!("time_step = {:e}", factor * crit),
        ),
    )
}

#[test]
fn a_run_at_27_times_the_critical_step_fails_before_writing_the_bad_step() {
    for name in ["default.toml", "bonded_column_compression.toml"] {
        let tmp = tempfile::tempdir().unwrap();
        let scene = at_critical_times(name, 27.0, tmp.path());
        let out = tmp.path().join("out");
        let o = bondlab(&[
            "run",
            scene.to_str().unwrap(),
            "--force-dt",
            "-q",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(1), "{name}: {}", stderr(&o));
        let r = run_json(&out);
        assert_eq!(r["status"], "failed", "{name}");
        let inst = &r["instability"];
        assert!(inst["step"].as_u64().unwrap() >= 1, "{name}: {inst}");
        assert!(
            inst["culprit"].as_str().unwrap().starts_with("particle"),
            "{name}: {inst}"
        );
        assert!(
            ["speed", "kinetic_energy_growth", "overlap", "non_finite"].contains(&inst["check"].as_str().unwrap()),
            "{name}: {inst}"
        );
        // Nothing written is non-finite, and no row is of the failed step.
        let failed = inst["step"].as_u64().unwrap();
        for f in ["particles.csv", "contacts.csv", "energy.csv", "breaks.csv", "walls.csv"] {
            let Ok(text) = std::fs::read_to_string(out.join(f)) else {
                continue;
            };
            for line in text.lines().skip(1) {
                assert!(!line.contains("NaN") && !line.contains("inf"), "{name} {f}: {line}");
                let step: u64 = line.split(',').next().unwrap().parse().unwrap();
                assert!(step < failed, "{name} {f}: a row of step {step}");
            }
        }
    }
    // At the auto step the same scene completes.
    let tmp = tempfile::tempdir().unwrap();
    let scene = at_critical_times("default.toml", 0.8, tmp.path());
    let out = tmp.path().join("out");
    let o = bondlab(&["run", scene.to_str().unwrap(), "-q", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(run_json(&out)["status"], "completed");
}

/// The default scene, long enough to be caught running.
fn long_scene(dir: &Path) -> PathBuf {
    let text = edit(bondlab::scene::DEFAULT_SCENE, "duration = 1.0e-3", "duration = 1.0");
    write(dir, "long.toml", &text)
}

/// Waits until `out/run.json` says "running" (at most a minute).
fn wait_running(out: &Path) -> serde_json::Value {
    for _ in 0..600 {
        if let Ok(bytes) = std::fs::read(out.join("run.json"))
            && let Ok(v) = serde_json::from_slice::<serde_json::Value>(&bytes)
        {
            return v;
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    panic!("no run.json in {}", out.display());
}

/// Every CSV of `out` ends on a whole row, and the recorded files end on a
/// whole recorded step: the last step's rows are all there.
fn assert_whole_rows(out: &Path) {
    for f in ["particles.csv", "contacts.csv", "energy.csv", "breaks.csv", "walls.csv"] {
        let Ok(text) = std::fs::read_to_string(out.join(f)) else {
            continue;
        };
        assert!(text.ends_with('\n'), "{f} ends on a cut row");
        let mut lines = text.lines();
        let header = lines.next().expect("a header");
        let columns = header.split(',').count();
        for l in lines {
            assert_eq!(l.split(',').count(), columns, "{f}: {l}");
        }
    }
}

#[test]
fn sigterm_and_sigint_end_a_run_cleanly_as_interrupted() {
    for signal in ["TERM", "INT"] {
        let tmp = tempfile::tempdir().unwrap();
        let scene = long_scene(tmp.path());
        let out = tmp.path().join("out");
        let child = Command::new(env!("CARGO_BIN_EXE_bondlab"))
            .args(["run", scene.to_str().unwrap(), "-q", "--out", out.to_str().unwrap()])
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let first = wait_running(&out);
        assert_eq!(first["status"], "running");
        // Every CSV has its header from the start, breaks.csv too.
        let breaks = std::fs::read_to_string(out.join("breaks.csv")).unwrap();
        assert!(breaks.starts_with("step,time,id_a,id_b"), "{breaks:?}");
        std::thread::sleep(std::time::Duration::from_millis(500));
        let kill = Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status()
            .unwrap();
        assert!(kill.success());
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(130), "SIG{signal}: {}", stderr(&o));
        let r = run_json(&out);
        assert_eq!(r["status"], "interrupted", "SIG{signal}");
        assert!(r["steps_done"].as_u64().unwrap() < r["steps_requested"].as_u64().unwrap());
        assert_whole_rows(&out);
    }
}

#[test]
fn a_write_error_leaves_run_json_saying_so_and_no_cut_row() {
    let tmp = tempfile::tempdir().unwrap();
    let text = edit(bondlab::scene::DEFAULT_SCENE, "every = 20", "every = 1");
    let scene = write(tmp.path(), "s.toml", &text);
    let out = tmp.path().join("out");
    // A file-size limit of 256 KiB stands in for a full disk (EFBIG instead
    // of ENOSPC: the same failed write); SIGXFSZ is ignored so the write
    // fails instead of killing the process.
    let cmd = format!(
        "trap '' XFSZ; ulimit -f 512; exec {} run {} -q --out {}",
        env!("CARGO_BIN_EXE_bondlab"),
        scene.display(),
        out.display()
    );
    let o = Command::new("sh").args(["-c", &cmd]).output().unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let r = run_json(&out);
    assert_eq!(r["status"], "failed");
    assert!(r["error"].as_str().unwrap().contains("could not write results"), "{r}");
    assert_whole_rows(&out);
}

#[test]
fn a_run_without_out_writes_into_out_slash_the_scene_name() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = write(tmp.path(), "my_scene.toml", &fixture(TENSION));
    let o = Command::new(env!("CARGO_BIN_EXE_bondlab"))
        .args(["run", scene.to_str().unwrap(), "-q"])
        .current_dir(tmp.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(run_json(&tmp.path().join("out/my_scene"))["status"], "completed");
}
