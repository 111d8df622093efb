//! The laboratory tests on the committed specimens: each runs to its stop
//! condition and writes what a modeller reads; bad input is refused with
//! the field named and nothing written.

use bondlab::lab::law::{DEFAULT_LAW, LawFile};
use bondlab::lab::specimen::Specimen;
use bondlab::lab::test::{LabTest, StopReason, TestKind, TestOptions};
use std::path::Path;
use std::process::Command;

fn specimen(name: &str) -> Specimen {
    Specimen::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/lab").join(name)).unwrap()
}

fn law() -> LawFile {
    LawFile::parse(DEFAULT_LAW).unwrap()
}

fn fast() -> TestOptions {
    TestOptions {
        strain_rate: 1.0,
        ..TestOptions::default()
    }
}

#[test]
fn ucs_peaks_cracks_and_stops_past_the_peak_with_its_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let s = LabTest::new(TestKind::Ucs, &specimen("cylinder_2k.specimen.json"), &law(), &fast())
        .unwrap()
        .run(dir.path(), true)
        .unwrap();
    assert_eq!(s.stop_reason, StopReason::PostPeak);
    assert_eq!(s.ucs, Some(s.peak_stress));
    assert!(s.peak_stress > 1e6, "{}", s.peak_stress);
    let m = s.moduli.unwrap();
    assert!(m.young_modulus > 1e9 && m.young_modulus < 60e9, "{m:?}");
    assert!(m.poisson_ratio > 0.0 && m.poisson_ratio < 0.5, "{m:?}");
    assert!(s.cracks.total > 0 && s.cracks.total == s.cracks.tension + s.cracks.shear);
    assert!(s.cracks_at_peak <= s.cracks.total);
    assert!(s.quasi_static.kinetic_to_strain_at_peak < 1e-2, "{:?}", s.quasi_static);
    // The curve ends below the stop fraction of the peak.
    let text = std::fs::read_to_string(dir.path().join("curve.csv")).unwrap();
    let last = text.lines().last().unwrap();
    let stress: f64 = last.split(',').nth(5).unwrap().parse().unwrap();
    assert!(stress < 0.7 * s.peak_stress, "{stress} vs {}", s.peak_stress);
    // Every crack is a row of cracks.csv, counted by mode as the summary says.
    let cracks = bondlab::lab::test::read_cracks(&dir.path().join("cracks.csv")).unwrap();
    assert_eq!(cracks.len() as u64, s.cracks.total);
    assert_eq!(cracks.iter().filter(|c| c.tensile).count() as u64, s.cracks.tension);
    for f in [
        "summary.json",
        "units.csv",
        "curve.png",
        "cracks.png",
        "vtk/series.pvd",
        "vtk/cracks.vtp",
    ] {
        assert!(dir.path().join(f).exists(), "{f} missing");
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap()).unwrap();
    assert_eq!(v["status"], "completed");
    assert_eq!(v["specimen_hash"], specimen("cylinder_2k.specimen.json").hash);
}

#[test]
fn direct_tension_breaks_mostly_in_tension_and_reports_t() {
    let dir = tempfile::tempdir().unwrap();
    let s = LabTest::new(
        TestKind::Tension,
        &specimen("cylinder_2k.specimen.json"),
        &law(),
        &fast(),
    )
    .unwrap()
    .run(dir.path(), true)
    .unwrap();
    assert_eq!(s.stop_reason, StopReason::PostPeak);
    let t = s.tensile_strength.unwrap();
    assert!(
        t > 1e5 && (t - s.peak_force / s.cross_section).abs() < 1e-9 * t,
        "{t} {}",
        s.peak_force
    );
    assert!(s.cracks.tension > s.cracks.shear, "{:?}", s.cracks);
}

#[test]
fn brazilian_strength_is_two_p_over_pi_d_t() {
    let dir = tempfile::tempdir().unwrap();
    let spec = specimen("disc_1k.specimen.json");
    let s = LabTest::new(TestKind::Brazilian, &spec, &law(), &fast())
        .unwrap()
        .run(dir.path(), true)
        .unwrap();
    let bondlab::lab::specimen::Vessel::Disc { diameter, thickness } = spec.vessel else {
        panic!("a disc")
    };
    let expected = 2.0 * s.peak_force / (std::f64::consts::PI * diameter * thickness);
    let b = s.brazilian_strength.unwrap();
    assert!((b - expected).abs() <= 1e-12 * expected, "{b} vs {expected}");
    assert_eq!(s.stop_reason, StopReason::PostPeak);
    assert!(s.cracks.total > 0);
}

#[test]
fn a_specimen_read_back_gives_a_bit_identical_run() {
    let spec = specimen("cylinder_2k.specimen.json");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("again.json");
    spec.write(&path).unwrap();
    let again = Specimen::read(&path).unwrap();
    assert_eq!(again, spec);
    let opts = TestOptions {
        strain_limit: Some(4e-4),
        plots: false,
        vtk: false,
        ..fast()
    };
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    LabTest::new(TestKind::Ucs, &spec, &law(), &opts)
        .unwrap()
        .run(&a, true)
        .unwrap();
    LabTest::new(TestKind::Ucs, &again, &law(), &opts)
        .unwrap()
        .run(&b, true)
        .unwrap();
    let curve = |d: &Path| std::fs::read(d.join("curve.csv")).unwrap();
    assert_eq!(curve(&a), curve(&b));
}

#[test]
fn a_bonded_specimen_starts_in_equilibrium_and_breaks_nothing_before_it_is_loaded() {
    let spec = specimen("cylinder_2k.specimen.json");
    let opts = TestOptions {
        strain_limit: Some(4e-4),
        plots: false,
        vtk: false,
        ..fast()
    };
    let dir = tempfile::tempdir().unwrap();
    let s = LabTest::new(TestKind::Ucs, &spec, &law(), &opts)
        .unwrap()
        .run(dir.path(), true)
        .unwrap();
    // The genesis's locked-in contact forces are carried by pre-loaded bonds.
    assert!(s.preloaded_bonds > 0);
    // Every overlapping pair is bonded and its bond cancels its contact: no
    // grain is pushed but by round-off (measured 1.2e-13).
    assert!(s.initial_unbalanced_ratio < 1e-9, "{}", s.initial_unbalanced_ratio);
    assert_eq!(
        s.cracks.total, 0,
        "bonds broke by 4e-4 strain (a tenth of the peak strain)"
    );
}

#[test]
fn results_are_bit_identical_for_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/lab/cylinder_2k.specimen.json");
    let opts = dir.path().join("o.toml");
    std::fs::write(
        &opts,
        "[test]\nstrain_rate = 1.0\nstrain_limit = 3e-4\nplots = false\nvtk = false\n",
    )
    .unwrap();
    for t in ["1", "2"] {
        let st = Command::new(env!("CARGO_BIN_EXE_bondlab"))
            .args([
                "--threads",
                t,
                "test",
                "ucs",
                spec.to_str().unwrap(),
                "--quiet",
                "--options",
            ])
            .arg(&opts)
            .arg("--out")
            .arg(dir.path().join(t))
            .status()
            .unwrap();
        assert!(st.success());
    }
    let curve = |t: &str| std::fs::read(dir.path().join(t).join("curve.csv")).unwrap();
    assert_eq!(curve("1"), curve("2"));
}

fn refused(args: &[&str], out: &Path) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_bondlab")).args(args).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{:?}", String::from_utf8_lossy(&o.stdout));
    assert!(!out.exists(), "something was written to {}", out.display());
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn a_negative_rate_is_refused_naming_the_field_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/lab/cylinder_2k.specimen.json");
    let err = refused(
        &[
            "test",
            "ucs",
            spec.to_str().unwrap(),
            "--strain-rate=-1",
            "--out",
            out.to_str().unwrap(),
        ],
        &out,
    );
    assert!(err.contains("test.strain_rate"), "{err}");
}

#[test]
fn a_specimen_edited_by_hand_is_refused_by_its_hash() {
    let dir = tempfile::tempdir().unwrap();
    let spec = specimen("cylinder_2k.specimen.json");
    let mut v: serde_json::Value = serde_json::to_value(&spec).unwrap();
    v["radius"][7] = serde_json::json!(spec.radius[7] * 1.01);
    let path = dir.path().join("edited.json");
    std::fs::write(&path, v.to_string()).unwrap();
    let out = dir.path().join("out");
    let err = refused(
        &["test", "ucs", path.to_str().unwrap(), "--out", out.to_str().unwrap()],
        &out,
    );
    assert!(err.contains("`hash`") && err.contains("edited by hand"), "{err}");
}

#[test]
fn a_specimen_without_bonds_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let s = specimen("cylinder_2k.specimen.json");
    let bare = Specimen::new(
        s.genesis.clone(),
        s.vessel.clone(),
        s.radius.clone(),
        s.position.clone(),
        vec![],
        s.report.clone(),
    );
    let path = dir.path().join("bare.json");
    bare.write(&path).unwrap();
    let out = dir.path().join("out");
    let err = refused(
        &[
            "test",
            "tension",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &out,
    );
    assert!(err.contains("`bonds`") && err.contains("no bond"), "{err}");
}

#[test]
fn a_test_on_the_wrong_shape_is_refused() {
    let e = LabTest::new(
        TestKind::Brazilian,
        &specimen("cylinder_2k.specimen.json"),
        &law(),
        &fast(),
    )
    .err()
    .unwrap();
    assert!(e.to_string().contains("vessel.shape"), "{e}");
    let e = LabTest::new(TestKind::Ucs, &specimen("disc_1k.specimen.json"), &law(), &fast())
        .err()
        .unwrap();
    assert!(e.to_string().contains("vessel.shape"), "{e}");
}

#[test]
fn law_file_errors_name_the_law_file_field() {
    let bad = DEFAULT_LAW.replace("beta_n = 0.3", "beta_n = 1.5");
    let law = LawFile::parse(&bad).unwrap();
    let e = LabTest::new(TestKind::Ucs, &specimen("cylinder_2k.specimen.json"), &law, &fast())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("`bond.beta_n`"), "{e}");
    let e = LawFile::parse("[grain]\ndensity = -1\n[contact]\nlaw = \"none\"\n[bond]\nlaw = \"x\"\n").unwrap_err();
    assert_eq!(e.field, "grain.density");
}

#[test]
fn check_warns_about_a_bonded_scene_that_is_not_in_equilibrium() {
    let dir = tempfile::tempdir().unwrap();
    let scene = r#"
[simulation]
steps = 10
[[material]]
name = "m"
density = 2650.0
[[particle]]
position = [0.0, 0.0, 0.0]
radius = 1e-3
material = "m"
[[particle]]
position = [0.0, 0.0, 1.98e-3]
radius = 1e-3
material = "m"
[[contact_law]]
law = "linear"
materials = ["m", "m"]
modulus = 1e9
stiffness_ratio = 2.5
friction = 0.5
[[bond_law]]
law = "parallel_bond"
materials = ["m", "m"]
modulus = 1e9
stiffness_ratio = 2.5
tensile_strength = 1e6
shear_strength = 1e6
[bonds]
create = "gap"
"#;
    let path = dir.path().join("s.toml");
    std::fs::write(&path, scene).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_bondlab"))
        .args(["check", path.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("not in equilibrium") && err.contains("1 of 1 bonds"),
        "{err}"
    );
    // Touching, not overlapping: no warning.
    std::fs::write(&path, scene.replace("1.98e-3", "2e-3")).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_bondlab"))
        .args(["check", path.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!String::from_utf8_lossy(&o.stderr).contains("warning"));
}

#[test]
fn triaxial_holds_its_confinement_and_peaks_above_it() {
    let dir = tempfile::tempdir().unwrap();
    let opts = TestOptions {
        confinement: 5e6,
        ..fast()
    };
    let s = LabTest::new(TestKind::Triaxial, &specimen("prism_2k.specimen.json"), &law(), &opts)
        .unwrap()
        .run(dir.path(), true)
        .unwrap();
    assert_eq!(s.stop_reason, StopReason::PostPeak);
    assert_eq!(s.confinement, Some(5e6));
    // The servo keeps every lateral wall within 2% of 5 MPa up to the peak.
    assert!(s.max_confinement_error.unwrap() < 0.02, "{:?}", s.max_confinement_error);
    assert!(s.peak_stress > 5e6 && s.cracks.total > 0);
    let curve = std::fs::read_to_string(dir.path().join("curve.csv")).unwrap();
    let first: Vec<&str> = curve.lines().nth(1).unwrap().split(',').collect();
    // Recorded from the start of the axial stage: the isotropic stage is behind it.
    let lateral: f64 = first[6].parse().unwrap();
    assert!((lateral / 5e6 - 1.0).abs() < 0.01, "{lateral}");
    let m = s.moduli.unwrap();
    assert!(m.young_modulus > 1e9 && m.poisson_ratio > 0.0, "{m:?}");
}

#[test]
fn genesis_refuses_a_vessel_too_small_and_an_unreachable_porosity_writing_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.json");
    let spec = dir.path().join("g.toml");
    std::fs::write(
        &spec,
        "[specimen]\nvessel = { shape = \"cylinder\", diameter = 0.05, height = 0.1 }\nmean_radius = 0.04\n",
    )
    .unwrap();
    let err = refused(
        &["genesis", spec.to_str().unwrap(), "--out", out.to_str().unwrap()],
        &out,
    );
    assert!(err.contains("mean_radius"), "{err}");
    std::fs::write(
        &spec,
        "[specimen]\nvessel = { shape = \"cylinder\", diameter = 0.01, height = 0.02 }\ncount = 300\ntarget = { porosity = 0.2 }\n",
    )
    .unwrap();
    let err = refused(
        &["genesis", spec.to_str().unwrap(), "--out", out.to_str().unwrap()],
        &out,
    );
    assert!(err.contains("target.porosity"), "{err}");
}

#[test]
fn the_tests_run_on_the_peer_mirrored_bond_laws_too() {
    let spec = specimen("cylinder_2k.specimen.json");
    for name in ["law_yade_jcfpm.toml", "law_lammps_bpm.toml"] {
        let law = LawFile::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/lab").join(name)).unwrap();
        let opts = TestOptions {
            strain_limit: Some(6e-4),
            plots: false,
            vtk: false,
            ..fast()
        };
        let dir = tempfile::tempdir().unwrap();
        let s = LabTest::new(TestKind::Ucs, &spec, &law, &opts)
            .unwrap()
            .run(dir.path(), true)
            .unwrap();
        assert_eq!(s.status, "completed", "{name}");
        let m = s.moduli.unwrap();
        assert!(
            m.young_modulus > 1e9 && s.peak_stress > 1e6,
            "{name}: {m:?} {}",
            s.peak_stress
        );
        // These bonds carry no parallel contact while intact: nothing to pre-load.
        assert_eq!(s.preloaded_bonds, 0, "{name}");
    }
}

#[test]
fn the_printed_default_specimen_table_reads_back_as_the_default() {
    let o = Command::new(env!("CARGO_BIN_EXE_bondlab"))
        .args(["genesis", "--print-default"])
        .output()
        .unwrap();
    assert!(o.status.success());
    #[derive(serde::Deserialize)]
    struct File {
        specimen: bondlab::lab::genesis::GenesisSpec,
    }
    let f: File = toml::from_str(&String::from_utf8_lossy(&o.stdout)).unwrap();
    assert_eq!(f.specimen, bondlab::lab::genesis::GenesisSpec::default());
}
