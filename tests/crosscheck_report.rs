//! The comparison itself can fail: a reference nudged by a part in a
//! million, a contact the peer does not have, a missing reference are each
//! caught and named, and `bondlab crosscheck` reports them and exits 1.

use bondlab::crosscheck::{Case, replay};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

const CASE: &str = "liggghts_hooke_slip";

/// A copy of the committed LIGGGHTS reference of `CASE`, with `edit`
/// applied to the lines of its contacts file.
fn edited_reference(edit: impl Fn(usize, &str) -> Option<String>) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let to = dir.path().join("liggghts");
    std::fs::create_dir_all(&to).unwrap();
    let from = root().join("reference/liggghts");
    std::fs::copy(
        from.join(format!("{CASE}.particles.csv")),
        to.join(format!("{CASE}.particles.csv")),
    )
    .unwrap();
    let text = std::fs::read_to_string(from.join(format!("{CASE}.contacts.csv"))).unwrap();
    let lines: Vec<String> = text
        .lines()
        .enumerate()
        .filter_map(|(k, l)| if k == 0 { Some(l.to_string()) } else { edit(k, l) })
        .collect();
    std::fs::write(to.join(format!("{CASE}.contacts.csv")), lines.join("\n") + "\n").unwrap();
    dir
}

/// The line of the contacts file at step 200 (in contact, sliding).
fn is_step_200(line: &str) -> bool {
    line.starts_with("200,")
}

fn nudge_fn(line: &str, factor: f64) -> String {
    let mut f: Vec<String> = line.split(',').map(str::to_string).collect();
    let v: f64 = f[11].parse().unwrap();
    f[11] = format!("{:e}", v * factor);
    f.join(",")
}

#[test]
fn the_committed_reference_passes() {
    let case = Case::find(&root(), CASE).unwrap();
    let o = replay(&case, "liggghts", &root().join("reference")).unwrap();
    assert!(o.passed(), "{:?}", o.families);
    assert_eq!(o.agrees_until, Some(350));
}

#[test]
fn a_normal_force_off_by_a_part_in_a_million_fails_in_its_family_at_its_step() {
    let dir = edited_reference(|_, l| {
        Some(if is_step_200(l) {
            nudge_fn(l, 1.0 + 1e-6)
        } else {
            l.to_string()
        })
    });
    let case = Case::find(&root(), CASE).unwrap();
    let o = replay(&case, "liggghts", dir.path()).unwrap();
    assert!(!o.passed());
    let worst = o
        .families
        .iter()
        .max_by(|a, b| a.max_rel.total_cmp(&b.max_rel))
        .unwrap();
    assert_eq!((worst.family, worst.at_step), ("pair fn", 200));
    // 1e-6 of fn, against fn itself (fn is well above its floor at step 200).
    assert!((worst.max_rel - 1e-6).abs() < 1e-8, "{}", worst.max_rel);
    assert_eq!(o.agrees_until, Some(195), "the last recorded step before 200");
}

#[test]
fn a_contact_the_peer_does_not_have_is_a_mismatch() {
    let dir = edited_reference(|_, l| {
        Some(if is_step_200(l) {
            l.replace(",contact,", ",none,")
        } else {
            l.to_string()
        })
    });
    let case = Case::find(&root(), CASE).unwrap();
    let o = replay(&case, "liggghts", dir.path()).unwrap();
    assert!(!o.passed());
    assert_eq!(
        o.mismatches,
        [
            "step 200: pair (0, 1) is contact in bondlab, none in liggghts",
            "step 200: pair (0, 1) is active in bondlab, not in liggghts"
        ]
    );
    assert_eq!(o.agrees_until, Some(195));
}

#[test]
fn a_contact_row_missing_from_the_reference_is_a_mismatch() {
    let dir = edited_reference(|_, l| if is_step_200(l) { None } else { Some(l.to_string()) });
    let case = Case::find(&root(), CASE).unwrap();
    let o = replay(&case, "liggghts", dir.path()).unwrap();
    assert_eq!(
        o.mismatches,
        ["step 200: pair (0, 1) is active in bondlab, not in liggghts"]
    );
}

#[test]
fn a_missing_reference_is_an_error_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let case = Case::find(&root(), CASE).unwrap();
    let e = replay(&case, "liggghts", dir.path()).unwrap_err();
    assert!(e.contains(&format!("{CASE}.contacts.csv")), "{e}");
}

fn crosscheck(reference: &Path, out: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_bondlab"))
        .current_dir(root())
        .args(["crosscheck", CASE, "--reference"])
        .arg(reference)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

#[test]
fn the_crosscheck_command_writes_the_report_and_fails_on_disagreement() {
    let out = tempfile::tempdir().unwrap();
    let good = crosscheck(&root().join("reference"), out.path());
    assert!(good.status.success(), "{}", String::from_utf8_lossy(&good.stdout));
    let report = std::fs::read_to_string(out.path().join("report.csv")).unwrap();
    let mut lines = report.lines();
    assert_eq!(lines.next(), Some(bondlab::crosscheck::report::REPORT_HEADER));
    let row = lines.next().unwrap();
    assert!(
        row.starts_with(&format!("{CASE},liggghts,")) && row.ends_with(",true"),
        "{row}"
    );
    let history = std::fs::read_to_string(out.path().join(format!("histories/liggghts/{CASE}.csv"))).unwrap();
    assert!(history.starts_with(bondlab::crosscheck::report::HISTORY_HEADER));

    let bad_ref = edited_reference(|_, l| {
        Some(if is_step_200(l) {
            nudge_fn(l, 1.001)
        } else {
            l.to_string()
        })
    });
    let bad = crosscheck(bad_ref.path(), out.path());
    assert_eq!(bad.status.code(), Some(1));
    let report = std::fs::read_to_string(out.path().join("report.csv")).unwrap();
    assert!(report.lines().nth(1).unwrap().ends_with(",false"), "{report}");
    let md = std::fs::read_to_string(out.path().join("report.md")).unwrap();
    assert!(md.contains("pair fn (step 200)") && md.contains("**no**"), "{md}");
}
