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

/// The lattice of `vertical_diagonal_lattice` as a scene: sites of even and
/// odd parity are two materials, so the axial bonds (even-odd) have modulus
/// `e_axial` and the diagonals (even-even, odd-odd) `e_diagonal`; unbreakable
/// parallel bonds with a negligible shear stiffness (only normal stiffness
/// matters), no contact law.
fn diagonal_lattice_scene(
    l: &bondlab::lab::lattice::DiagonalLattice,
    radius: f64,
    periodic: &[&str],
    moduli: [f64; 2],
    damping: f64,
) -> bondlab::engine::Simulation {
    use std::fmt::Write;
    let [e_axial, e_diagonal] = moduli;
    let mut t = format!(
        r#"
[simulation]
steps = 1
time_step = "auto"
safety_factor = 0.5
integrator = "velocity_verlet"
local_damping = {damping}
[[material]]
name = "even"
density = 2650.0
[[material]]
name = "odd"
density = 2650.0
[periodic]
axes = {periodic:?}
min = [0.0, 0.0, 0.0]
max = [{}, {}, {}]
"#,
        l.size[0], l.size[1], l.size[2]
    );
    for (m, e) in [
        (["even", "odd"], e_axial),
        (["even", "even"], e_diagonal),
        (["odd", "odd"], e_diagonal),
    ] {
        write!(t, "[[contact_law]]\nlaw = \"none\"\nmaterials = {m:?}\n").unwrap();
        write!(
            t,
            "[[bond_law]]\nlaw = \"parallel_bond\"\nmaterials = {m:?}\nmodulus = {e:e}\nstiffness_ratio = 1e12\n\
             tensile_strength = 1e30\nshear_strength = 1e30\n"
        )
        .unwrap();
    }
    for (x, p) in l.position.iter().zip(&l.parity) {
        let m = ["even", "odd"][*p as usize];
        writeln!(
            t,
            "[[particle]]\nposition = [{:e}, {:e}, {:e}]\nradius = {radius:e}\nmaterial = \"{m}\"",
            x[0], x[1], x[2]
        )
        .unwrap();
    }
    let pairs: Vec<[u32; 2]> = l.axial.iter().chain(&l.diagonal).copied().collect();
    write!(
        t,
        "[bonds]\ncreate = \"listed\"\npairs = {pairs:?}\n[output]\npairs = \"none\"\nparticles = \"none\"\n"
    )
    .unwrap();
    bondlab::scene::Scene::parse(&t).unwrap().build(false).unwrap().sim
}

/// The stiffnesses k1 (axial) and k2 (diagonal) of parallel bonds of radius
/// R between spheres of radius R: k = E pi R^2 / (R_A + R_B), whatever the
/// gap (PFC's definition), so k2/k1 = E_diagonal/E_axial.
fn bond_stiffness(e: f64, r: f64) -> f64 {
    e * std::f64::consts::PI * r * r / (2.0 * r)
}

/// Strains the periodic edges at `rate` (1/s, for `steps` steps), then holds
/// them for `hold` steps; returns the strain of each edge.
fn strain_cell(sim: &mut bondlab::engine::Simulation, rate: [f64; 3], steps: u64, hold: u64) -> [f64; 3] {
    let l0 = sim.periodic.as_ref().unwrap().length;
    sim.set_cell_strain_rate(rate.into());
    for _ in 0..steps {
        sim.advance().unwrap();
    }
    sim.set_cell_strain_rate(bondlab::Vec3::zeros());
    for _ in 0..hold {
        sim.advance().unwrap();
    }
    let l = sim.periodic.as_ref().unwrap().length;
    [0, 1, 2].map(|k| if l0[k] > 0.0 { l[k] / l0[k] - 1.0 } else { 0.0 })
}

#[test]
fn fully_periodic_vertical_diagonal_lattice_has_the_derived_stiffness_tensor_e_and_nu() {
    // Periodic on x, y and z: no face, the affine field is the equilibrium
    // at every step, and every bond family crosses every boundary.
    let (r, a) = (1e-3, 2e-3);
    let moduli = [10e9, 10e9 / 2f64.sqrt()];
    let (k1, k2) = (bond_stiffness(moduli[0], r), bond_stiffness(moduli[1], r));
    let lattice = bondlab::lab::lattice::vertical_diagonal_lattice([4, 4, 6], a, [true; 3]).unwrap();
    let mut c = [[0.0; 3]; 3];
    for axis in [0usize, 2] {
        let mut sim = diagonal_lattice_scene(&lattice, r, &["x", "y", "z"], moduli, 0.0);
        let mut rate = [0.0; 3];
        rate[axis] = -0.05;
        let dt = sim.settings.dt;
        // A strain of 1e-7: the closed form is the small-strain one, and the
        // geometric terms (area, bond directions) are of the order of the strain.
        let steps = (1e-7 / (0.05 * dt)).round() as u64;
        let strain = strain_cell(&mut sim, rate, steps, 0);
        let len = sim.periodic.as_ref().unwrap().length;
        for k in 0..3 {
            let area = len[(k + 1) % 3] * len[(k + 2) % 3];
            c[k][axis] = sim.boundary_force(k)[k] / area / strain[axis];
        }
        // The affine field is exact: nothing is left unbalanced.
        let fmax = sim.particles.force.iter().map(|f| f.norm()).fold(0.0, f64::max);
        assert!(fmax < 1e-9 * k1 * a * strain[axis].abs(), "unbalanced force {fmax:e} N");
    }
    let (c11, c12, c13, c33) = (c[0][0], c[1][0], c[0][2], c[2][2]);
    let closed = [(k1 + k2) / a, 0.0, k2 / a, (k1 + 2.0 * k2) / a];
    println!(
        "C11 C12 C13 C33 measured {:?} closed form {closed:?}, C31 {}",
        [c11, c12, c13, c33],
        c[2][0]
    );
    // Measured (docs/lab-tests.md): every error of the order of the strain,
    // 1e-7 (C12 is 5e-24 of C11, nu and E within 1.7e-7 and 1.4e-7), so
    // the bounds are 1e-6.
    for (m, e) in [c11, c12, c13, c33].iter().zip(closed) {
        assert!((m - e).abs() < 1e-6 * closed[0], "{m:e} vs {e:e}");
    }
    assert!((c[2][0] / c13 - 1.0).abs() < 1e-6, "C31 {} vs C13 {c13}", c[2][0]);
    let nu = c13 / (c11 + c12);
    let e = c33 - 2.0 * c13 * c13 / (c11 + c12);
    let (nu_closed, e_closed) = (k2 / (k1 + k2), (k1 + 2.0 * k2 - 2.0 * k2 * k2 / (k1 + k2)) / a);
    let (nu_err, e_err) = ((nu / nu_closed - 1.0).abs(), (e / e_closed - 1.0).abs());
    println!("nu {nu:.9} closed {nu_closed:.9} ({nu_err:.1e}); E {e:.6e} closed {e_closed:.6e} ({e_err:.1e})");
    assert!(nu_err < 1e-6 && e_err < 1e-6, "nu {nu_err:e} E {e_err:e}");
}

#[test]
fn periodic_column_with_free_faces_has_the_derived_poisson_ratio_and_force() {
    // Periodic along z only, the cell compressed at a prescribed rate and
    // held; the lateral faces are free and contract by themselves.
    let (r, a) = (1e-3, 2e-3);
    let moduli = [10e9, 10e9 / 2f64.sqrt()];
    let (k1, k2) = (bond_stiffness(moduli[0], r), bond_stiffness(moduli[1], r));
    let [nx, ny, nz] = [4u32, 4, 4];
    let lattice = bondlab::lab::lattice::vertical_diagonal_lattice([nx, ny, nz], a, [false, false, true]).unwrap();
    let mut sim = diagonal_lattice_scene(&lattice, r, &["z"], moduli, 0.7);
    let dt = sim.settings.dt;
    let steps = (1e-7 / (0.05 * dt)).round() as u64;
    let strain = strain_cell(&mut sim, [0.0, 0.0, -0.05], steps, 20_000)[2];
    // Lateral strain: the mean x of the last column of sites against the first's.
    let p = &sim.particles;
    let face_mean = |i: u32| -> f64 {
        let ids: Vec<usize> = (0..p.len()).filter(|&s| s as u32 % nx == i).collect();
        ids.iter().map(|&s| p.position[s][0]).sum::<f64>() / ids.len() as f64
    };
    let lateral = (face_mean(nx - 1) - face_mean(0)) / ((nx - 1) as f64 * a) - 1.0;
    let nu = -lateral / strain;
    let nu_closed = k2 / (k1 + k2);
    // The force across the boundary: nx ny axial bonds, and 2 (nx - 1) ny +
    // 2 (ny - 1) nx diagonals (the face columns have no outward diagonal),
    // each carrying k2 a (eps_xx + eps_zz)/2 along z.
    let force = sim.boundary_force(2)[2];
    let (fx, fy) = (nx as f64, ny as f64);
    let force_closed = a * strain * (fx * fy * k1 + k2 * (1.0 - nu_closed) * ((fx - 1.0) * fy + (fy - 1.0) * fx));
    let (nu_err, f_err) = ((nu / nu_closed - 1.0).abs(), (force / force_closed - 1.0).abs());
    let e_finite = force / (fx * fy * a * a * strain);
    println!(
        "nu {nu:.9} closed {nu_closed:.9} ({nu_err:.1e}); force {force:.6e} closed {force_closed:.6e} ({f_err:.1e}); \
         F/(A eps) {e_finite:.5e} vs bulk E {:.5e}",
        (k1 + 2.0 * k2 - 2.0 * k2 * k2 / (k1 + k2)) / a
    );
    // Measured: 7.9e-9 and 6.2e-8 (the relaxation's residue and the
    // strain's geometric terms); bounds 1e-6.
    assert!(nu_err < 1e-6, "nu {nu} vs {nu_closed}");
    assert!(f_err < 1e-6, "force {force} vs {force_closed}");
}
