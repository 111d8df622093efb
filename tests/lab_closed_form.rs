//! The laboratory tests measured against closed forms on regular lattices.

use bondlab::lab::lattice::{Lattice, lattice_specimen};
use bondlab::lab::law::LawFile;
use bondlab::lab::test::{LabTest, TestKind, TestOptions};

/// Unbreakable normal-stiffness-dominated bonds, no parallel contact.
fn elastic_law(modulus: f64, platen: f64) -> LawFile {
    LawFile::parse(&format!(
        r#"
[grain]
density = 2650.0
[contact]
law = "none"
[bond]
law = "parallel_bond"
modulus = {modulus:e}
stiffness_ratio = 1e9
tensile_strength = 1e30
shear_strength = 1e30
[platen]
modulus = {platen:e}
[simulation]
local_damping = 0.7
"#
    ))
    .unwrap()
}

/// A slow ramp and rate to a small strain: the lattice stays elastic and
/// quasi-static.
fn elastic_options() -> TestOptions {
    TestOptions {
        strain_rate: 0.05,
        strain_limit: Some(1e-4),
        ramp_strain: 1e-5,
        record_every: 10,
        plots: false,
        vtk: false,
        ..TestOptions::default()
    }
}

#[test]
fn simple_cubic_column_modulus_is_the_series_of_its_springs_and_poisson_is_zero() {
    let (r, eb, ep) = (1e-3, 10e9, 10e9);
    let [nx, ny, nz] = [4u32, 4, 8];
    let spec = lattice_specimen(Lattice::SimpleCubic, [nx, ny, nz], r).unwrap();
    let opts = elastic_options();
    let test = LabTest::new(TestKind::Ucs, &spec, &elastic_law(eb, ep), &opts).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let s = test.run(dir.path(), true).unwrap();
    let pi = std::f64::consts::PI;
    let (kb, kw) = (eb * pi * r / 2.0, ep * pi * r);
    let compliance = (nz as f64 - 1.0) / kb + 2.0 / kw;
    let expected = (nz as f64 * 2.0 * r) / (4.0 * r * r * compliance);
    let m = s.moduli.unwrap();
    let err = (m.young_modulus / expected - 1.0).abs();
    println!(
        "E measured {:.6e} expected {:.6e} rel err {err:.2e}, nu {:.3e}",
        m.young_modulus, expected, m.poisson_ratio
    );
    assert!(err < 1e-3, "E {} vs {expected}: {err:e}", m.young_modulus);
    assert!(m.poisson_ratio.abs() < 1e-3, "nu {}", m.poisson_ratio);
    assert_eq!(s.cracks.total, 0);
}

#[test]
fn brazilian_formula_matches_the_elastic_discs_stress_at_its_centre() {
    // Unbreakable bonds on the committed disc, loaded to a small strain.
    let spec = bondlab::lab::specimen::Specimen::read(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/lab/disc_1k.specimen.json"),
    )
    .unwrap();
    let law = LawFile::parse(
        &bondlab::lab::law::DEFAULT_LAW
            .replace(
                "tensile_strength = { mean = 30e6, std = 6e6 }",
                "tensile_strength = 1e30",
            )
            .replace("cohesion = { mean = 60e6, std = 12e6 }", "cohesion = 1e30"),
    )
    .unwrap();
    let opts = TestOptions {
        strain_rate: 1.0,
        strain_limit: Some(1e-3),
        plots: false,
        vtk: false,
        ..TestOptions::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let s = LabTest::new(TestKind::Brazilian, &spec, &law, &opts)
        .unwrap()
        .run(dir.path(), true)
        .unwrap();
    assert_eq!(s.cracks.total, 0);
    let ratio = s.centre_stress_ratio.unwrap();
    let c = s.centre_stress.unwrap();
    // Elastic disc (Hertz 1883): sigma_xx = -2P/(pi D t), sigma_zz = 6P/(pi D t) at the centre.
    println!(
        "centre stress {c:?}, ratio {ratio}, zz ratio {}",
        c[2] / s.brazilian_strength.unwrap()
    );
    // The discretisation error: the region (radius D/8, about 30 grains of
    // a disc 7.6 grains thick) averages a field that varies by a few per
    // cent over it, and the grains' arrangement is random. Measured: 0.964
    // and 2.992 (docs/lab-tests.md); bounds of 10% and 5%.
    assert!(
        (ratio - 1.0).abs() < 0.10,
        "sigma_xx at the centre over 2P/(pi D t) = {ratio}"
    );
    let zz = c[2] / s.brazilian_strength.unwrap();
    assert!(
        (zz / 3.0 - 1.0).abs() < 0.05,
        "sigma_zz at the centre over 2P/(pi D t) = {zz}, elastic 3"
    );
}

/// The FCC block's edge effect, measured (docs/lab-tests.md): E and nu
/// against the bulk closed form (E = 4k/(3a), nu = 1/3) for 3, 5 and 7
/// cells across. About 80 s: `cargo test --release --test lab_closed_form
/// -- --ignored --nocapture`.
#[test]
#[ignore = "about 80 s: the FCC edge effect, a measurement for docs/lab-tests.md"]
fn fcc_block_moduli_approach_the_bulk_closed_form_as_one_over_n() {
    let (r, eb, ep) = (1e-3, 10e9, 10e9);
    let mut errors = Vec::new();
    for n in [3u32, 5, 7] {
        let spec = lattice_specimen(Lattice::FaceCentredCubic, [n, n, 2 * n], r).unwrap();
        let opts = elastic_options();
        let test = LabTest::new(TestKind::Ucs, &spec, &elastic_law(eb, ep), &opts).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let s = test.run(dir.path(), true).unwrap();
        let pi = std::f64::consts::PI;
        let (kb, kw) = (eb * pi * r / 2.0, ep * pi * r);
        let a = 2.0 * 2f64.sqrt() * r;
        let e_bulk = 4.0 * kb / (3.0 * a);
        // The lattice in series with the two platen contacts (2 grains per a^2 of face).
        let nz = 2.0 * n as f64;
        let expected = (nz * a + 2.0 * r) / (nz * a / e_bulk + a * a / kw);
        let m = s.moduli.unwrap();
        let err = m.young_modulus / expected - 1.0;
        println!(
            "{n} cells across: E {:.5e} (closed form {expected:.5e}, {err:+.3}), nu {:.4}",
            m.young_modulus, m.poisson_ratio
        );
        errors.push((err, m.poisson_ratio));
    }
    assert!(
        errors
            .windows(2)
            .all(|w| w[1].0.abs() < w[0].0.abs() && (w[1].1 - 1.0 / 3.0).abs() < (w[0].1 - 1.0 / 3.0).abs())
    );
}
