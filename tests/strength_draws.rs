//! Per-bond strengths drawn from normal distributions: reproducible from the
//! seed, distributed as asked, and truncated to positive values.

use bondlab::laws::BondState;
use bondlab::scene::Scene;

fn lattice(tensile: &str, cohesion: &str, seed: u64) -> String {
    format!(
        r#"
[simulation]
steps = 1
time_step = "auto"

[[material]]
name = "m"
density = 2600.0

[[lattice]]
kind = "face_centred_cubic"
origin = [0.0, 0.0, 0.0]
count = [8, 8, 8]
radius = 1e-3
material = "m"

[[contact_law]]
law = "linear"
materials = ["m", "m"]
modulus = 1e9
stiffness_ratio = 2.0
friction = 0.5

[[bond_law]]
law = "ding_zhang"
materials = ["m", "m"]
modulus = 1e9
stiffness_ratio = 2.0
tensile_strength = {tensile}
cohesion = {cohesion}
friction_angle_deg = 30.0
beta_n = 0.5
beta_s = 0.5

[bonds]
create = "gap"
gap_tolerance = 1e-9
seed = {seed}
"#
    )
}

fn strengths(text: &str) -> (Vec<f64>, Vec<f64>) {
    let b = Scene::parse(text).unwrap().build(false).unwrap();
    let t = (0..b.sim.bond_count())
        .map(|i| b.sim.bond_state::<BondState>(i).unwrap().tensile_strength)
        .collect();
    let c = (0..b.sim.bond_count())
        .map(|i| b.sim.bond_state::<BondState>(i).unwrap().shear_strength)
        .collect();
    (t, c)
}

fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, var.sqrt())
}

#[test]
fn drawn_strengths_have_the_requested_mean_and_spread() {
    let (t, c) = strengths(&lattice("{ mean = 10e6, std = 1e6 }", "{ mean = 30e6, std = 6e6 }", 11));
    let n = t.len() as f64;
    // An fcc block of 8^3 cells has thousands of bonds.
    assert!(n > 5000.0, "only {n} bonds");
    let (tm, ts) = mean_std(&t);
    let (cm, cs) = mean_std(&c);
    // The sample mean has standard error std/sqrt(n); 5 standard errors make
    // a false failure about one in a million. The sample standard deviation
    // has a relative standard error of about 1/sqrt(2n); allow 5 of those.
    assert!((tm - 10e6).abs() < 5.0 * 1e6 / n.sqrt(), "tensile mean {tm}");
    assert!((cm - 30e6).abs() < 5.0 * 6e6 / n.sqrt(), "cohesion mean {cm}");
    assert!((ts / 1e6 - 1.0).abs() < 5.0 / (2.0 * n).sqrt(), "tensile std {ts}");
    assert!((cs / 6e6 - 1.0).abs() < 5.0 / (2.0 * n).sqrt(), "cohesion std {cs}");
}

#[test]
fn the_same_seed_gives_the_same_strengths_and_another_seed_does_not() {
    let a = strengths(&lattice("{ mean = 10e6, std = 1e6 }", "{ mean = 30e6, std = 6e6 }", 5));
    let b = strengths(&lattice("{ mean = 10e6, std = 1e6 }", "{ mean = 30e6, std = 6e6 }", 5));
    let c = strengths(&lattice("{ mean = 10e6, std = 1e6 }", "{ mean = 30e6, std = 6e6 }", 6));
    assert_eq!(a, b);
    assert_ne!(a.0, c.0);
}

#[test]
fn draws_are_truncated_to_positive_values() {
    // A spread as large as the mean puts about 16% of raw draws below zero.
    let (t, _) = strengths(&lattice("{ mean = 1e6, std = 1e6 }", "5e6", 2));
    assert!(t.iter().all(|&x| x > 0.0));
    // Truncation raises the mean of what is kept above the raw mean: for a
    // normal truncated at mean - 1 std the kept mean is mean + 0.2876 std.
    let (m, _) = mean_std(&t);
    let n = t.len() as f64;
    assert!((m - 1.2876e6).abs() < 5.0 * 1e6 / n.sqrt(), "truncated mean {m}");
}

#[test]
fn a_plain_value_gives_every_bond_that_strength() {
    let (t, c) = strengths(&lattice("7e6", "{ mean = 9e6, std = 0.0 }", 1));
    assert!(t.iter().all(|&x| x == 7e6));
    assert!(c.iter().all(|&x| x == 9e6));
}
