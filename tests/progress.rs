//! The progress bar: shown on standard error, on a terminal, for runs longer
//! than a second; `--quiet` silences it; never on standard output.
//! A pseudo-terminal comes from util-linux's `script`.

use std::process::Command;

/// The embedded default scene, run long enough to pass the one-second mark.
fn long_scene(dir: &std::path::Path) -> std::path::PathBuf {
    let text = bondlab::scene::DEFAULT_SCENE
        .replace("duration = 1.0e-3", "duration = 1.2e-2")
        .replace("every = 20", "every = 5000");
    assert!(
        text.contains("duration = 1.2e-2"),
        "the default scene changed: update this test"
    );
    let path = dir.join("long.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// Runs `bondlab run` under a pseudo-terminal; returns what the terminal showed.
fn on_terminal(args: &str) -> String {
    let cmd = format!("{} {args}", env!("CARGO_BIN_EXE_bondlab"));
    let out = Command::new("script")
        .args(["-qec", &cmd, "/dev/null"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn a_long_run_on_a_terminal_shows_a_progress_bar_unless_quiet() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = long_scene(tmp.path());
    let out = tmp.path().join("out");
    let shown = on_terminal(&format!("run {} --out {}", scene.display(), out.display()));
    assert!(shown.contains("steps,"), "no progress bar on the terminal: {shown:?}");
    let quiet = on_terminal(&format!("run {} --out {} --quiet", scene.display(), out.display()));
    assert!(!quiet.contains("steps,"), "--quiet still drew a bar: {quiet:?}");
    assert!(quiet.contains("outputs in"));
}

#[test]
fn the_progress_bar_never_reaches_standard_output() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = long_scene(tmp.path());
    let out = Command::new(env!("CARGO_BIN_EXE_bondlab"))
        .args([
            "run",
            scene.to_str().unwrap(),
            "--out",
            tmp.path().join("o").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(!stdout.contains("steps,"), "{stdout}");
    // Without a terminal the bar is hidden, so standard error stays clean too.
    assert!(out.stderr.is_empty(), "{}", String::from_utf8_lossy(&out.stderr));
}

/// The rate the bar shows is the stepping loop's: the last rate drawn is
/// within a factor of three of the run's mean rate in `run.json` (a rate
/// taken over the wrong interval or count was off by four orders of
/// magnitude).
#[test]
fn the_progress_bar_rate_is_the_stepping_loops_rate() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = long_scene(tmp.path());
    let out = tmp.path().join("out");
    let shown = on_terminal(&format!("run {} --out {}", scene.display(), out.display()));
    let rates: Vec<f64> = shown
        .split(" steps/s")
        .filter_map(|before| before.rsplit([',', ' ']).next()?.trim().parse().ok())
        .collect();
    let last = *rates.last().unwrap_or_else(|| panic!("no rate on the bar: {shown:?}"));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    let mean = report["steps_per_second"]
        .as_f64()
        .unwrap_or_else(|| panic!("run.json has no steps_per_second: {report}"));
    assert!(
        last > mean / 3.0 && last < mean * 3.0,
        "the bar showed {last} steps/s, the run averaged {mean}"
    );
}
