//! Parametric studies (`bondlab study`): every (point, test) is a job whose
//! result is the lab test's own, a completed job is reused by its hash, and
//! a bad study file is refused with the field named before anything runs.

use bondlab::lab::law::{DEFAULT_LAW, LawFile};
use bondlab::lab::specimen::Specimen;
use bondlab::lab::test::{LabTest, TestKind, TestOptions};
use std::path::{Path, PathBuf};
use std::process::Command;

fn lab(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/lab").join(name)
}

/// A study of short tests (stopped at a small strain) on the 400-grain cylinder.
fn study_file(dir: &Path, values: &str, extra: &str) -> PathBuf {
    let specimen = lab("specimen_peer_400.json");
    let text = format!(
        "[study]\nname = \"t\"\ntests = [\"ucs\", \"tension\"]\n\
         specimens = {{ ucs = {s:?}, tension = {s:?} }}\n{extra}\n\
         [test]\nstrain_rate = 1.0\nstrain_limit = 1.0e-3\nplots = false\nvtk = false\n\
         [[parameter]]\nkey = \"bond.beta_n\"\nvalues = {values}\n",
        s = specimen.display().to_string()
    );
    let path = dir.join("study.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn bondlab(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_bondlab")).args(args).output().unwrap()
}

fn study(path: &Path, out: &Path, jobs: &str) -> String {
    let o = bondlab(&[
        "--threads",
        "1",
        "study",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        jobs,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The rows of `results.csv` as (header, rows of cells).
fn results(out: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let mut lines = text.lines().map(|l| l.split(',').map(String::from).collect::<Vec<_>>());
    (lines.next().unwrap(), lines.collect())
}

fn column(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

#[test]
fn each_point_gives_the_result_of_its_tests_run_alone_and_the_ratio_of_their_peaks() {
    let tmp = tempfile::tempdir().unwrap();
    let path = study_file(tmp.path(), "[0.0, 1.0]", "");
    let out = tmp.path().join("out");
    study(&path, &out, "2");
    let (header, rows) = results(&out);
    assert_eq!(rows.len(), 2);
    let specimen = Specimen::read(&lab("specimen_peer_400.json")).unwrap();
    let opts = TestOptions {
        strain_rate: 1.0,
        strain_limit: Some(1.0e-3),
        plots: false,
        vtk: false,
        ..TestOptions::default()
    };
    // Point 1 (beta_n = 1), run alone with the law edited by hand.
    let law = LawFile::parse(&DEFAULT_LAW.replace("beta_n = 0.3", "beta_n = 1.0")).unwrap();
    let mut peaks = Vec::new();
    for kind in [TestKind::Ucs, TestKind::Tension] {
        let alone = tmp.path().join(kind.name());
        let s = LabTest::new(kind, &specimen, &law, &opts)
            .unwrap()
            .run(&alone, true)
            .unwrap();
        let name = kind.name();
        assert_eq!(rows[1][column(&header, &format!("{name}_job_hash"))], s.job_hash);
        assert_eq!(rows[1][column(&header, &format!("{name}_status"))], "completed");
        let peak: f64 = rows[1][column(&header, &format!("{name}_peak_stress"))]
            .parse()
            .unwrap();
        assert_eq!(peak, s.peak_stress, "{name}: the study's peak is not the test's");
        assert_eq!(rows[1][column(&header, &format!("{name}_steps"))], s.steps.to_string());
        // The job's own outputs are the test's, byte for byte.
        let job = out.join("points/p0001").join(name);
        assert_eq!(
            std::fs::read(job.join("curve.csv")).unwrap(),
            std::fs::read(alone.join("curve.csv")).unwrap()
        );
        peaks.push(s.peak_stress);
    }
    let ratio: f64 = rows[1][column(&header, "ucs_over_tension")].parse().unwrap();
    assert_eq!(ratio, peaks[0] / peaks[1]);
    // beta_n = 0 and 1 are different materials.
    assert_ne!(
        rows[0][column(&header, "ucs_peak_stress")],
        rows[1][column(&header, "ucs_peak_stress")]
    );
    for f in ["units.csv", "study.json", "ucs_over_tension.png"] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let units = std::fs::read_to_string(out.join("units.csv")).unwrap();
    for h in &header {
        assert!(units.contains(&format!("results.csv,{h},")), "column {h} has no unit");
    }
}

#[test]
fn a_rerun_reuses_every_completed_job_and_a_new_value_runs_only_its_point() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let path = study_file(tmp.path(), "[0.2]", "");
    let first = study(&path, &out, "1");
    assert!(first.contains("(0 reused)"), "{first}");
    let before = std::fs::read(out.join("results.csv")).unwrap();
    let again = study(&path, &out, "1");
    assert!(again.contains("2 of 2 jobs completed (2 reused)"), "{again}");
    assert_eq!(std::fs::read(out.join("results.csv")).unwrap(), before);
    // A second value: point 0 is the same job, point 1 is new.
    let path = study_file(tmp.path(), "[0.2, 0.6]", "");
    let grown = study(&path, &out, "2");
    assert!(grown.contains("4 of 4 jobs completed (2 reused)"), "{grown}");
    let (_, rows) = results(&out);
    let old = String::from_utf8(before).unwrap();
    assert!(old.lines().nth(1).unwrap() == rows[0].join(","), "point 0 changed");
    // A changed option changes every job's hash: nothing is reused.
    let path = study_file(tmp.path(), "[0.2, 0.6]", "").to_path_buf();
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("strain_limit = 1.0e-3", "strain_limit = 1.1e-3");
    std::fs::write(&path, text).unwrap();
    let changed = study(&path, &out, "2");
    assert!(changed.contains("(0 reused)"), "{changed}");
}

#[test]
fn bad_study_files_are_refused_with_the_field_named_and_nothing_run() {
    let tmp = tempfile::tempdir().unwrap();
    let specimen = lab("specimen_peer_400.json").display().to_string();
    let cases: &[(&str, &str)] = &[
        ("tests = [\"ucs\", \"shear\"]", "study.tests[1]"),
        ("tests = [\"ucs\", \"ucs\"]", "study.tests[1]"),
        ("tests = []", "study.tests"),
        ("tests = [\"ucs\", \"brazilian\"]", "study.specimens.brazilian"),
    ];
    let refuse = |text: String, field: &str| {
        let path = tmp.path().join("bad.toml");
        std::fs::write(&path, &text).unwrap();
        let out = tmp.path().join("never");
        let o = bondlab(&["study", path.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{text}\n{err}");
        assert!(err.contains(field), "expected {field} in: {err}\n{text}");
        assert!(!out.exists(), "a refused study wrote {}", out.display());
    };
    for (tests, field) in cases {
        refuse(
            format!("[study]\n{tests}\nspecimens = {{ ucs = {specimen:?} }}\n"),
            field,
        );
    }
    let base = |params: &str, extra: &str| {
        format!("[study]\ntests = [\"ucs\"]\nspecimens = {{ ucs = {specimen:?} }}\n{extra}\n{params}")
    };
    refuse(
        base("[[parameter]]\nkey = \"bond.beta_x\"\nvalues = [0.1]\n", ""),
        "bond.beta_x",
    );
    refuse(
        base("[[parameter]]\nkey = \"bnd.beta_n\"\nvalues = [0.1]\n", ""),
        "parameter[0].key",
    );
    refuse(
        base("[[parameter]]\nkey = \"bond.beta_n\"\nvalues = [0.1, 1.5]\n", ""),
        "parameter[0].values[1]",
    );
    refuse(
        base("[[parameter]]\nkey = \"bond.beta_n\"\nvalues = []\n", ""),
        "parameter[0].values",
    );
    refuse(
        base("[[parameter]]\nkey = \"test.strain_rate\"\nvalues = [-1.0]\n", ""),
        "parameter[0].values[0]",
    );
    refuse(
        base(
            "[[parameter]]\nkey = \"bond.beta_n\"\nvalues = [0.1, 0.2]\n[[parameter]]\nkey = \"bond.beta_s\"\nvalues = [0.1]\n",
            "combine = \"zip\"",
        ),
        "parameter[1].values",
    );
    refuse(
        "[study]\ntests = [\"ucs\"]\nspecimens = { ucs = \"no/such/file.json\" }\n".to_string(),
        "study.specimens.ucs",
    );
}

/// The Lac du Bonnet study (`fixtures/lab/study_ucs_t_ldb.toml`) starts from
/// the law the calibration ended at: its point 0, with the calibration's stop
/// fraction, is the calibration's final UCS and Brazilian jobs (the hashes of
/// `docs/validation/lac_du_bonnet/report.md`), so the study's table and the
/// report's law are the same material.
#[test]
fn the_lac_du_bonnet_study_starts_from_the_calibrations_final_jobs() {
    let s = bondlab::lab::study::Study::read(&lab("study_ucs_t_ldb.toml")).unwrap();
    assert_eq!(s.tests, vec![TestKind::Ucs, TestKind::Brazilian]);
    assert_eq!(s.points.len(), 21);
    let p0 = &s.points[0];
    let mut opts = p0.options.clone();
    assert_eq!(opts.stop_fraction, 0.9);
    opts.stop_fraction = 0.7;
    for (kind, hash) in [
        (TestKind::Ucs, "cd8ec603b9b8a826"),
        (TestKind::Brazilian, "7faa651c836af214"),
    ] {
        let t = LabTest::new(kind, &s.specimens[&kind], &p0.law, &opts).unwrap();
        assert!(t.job_hash().starts_with(hash), "{kind:?}: {}", t.job_hash());
    }
}
