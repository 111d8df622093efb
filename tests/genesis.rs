//! Specimen genesis: determinism, targets, floaters, sizes, bonds, vessel
//! shapes, import, bad input, the file round trip.
//!
//! `cargo test --release --test genesis`; the timings:
//! `cargo test --release --test genesis -- --ignored --nocapture timing`.

use bondlab::lab::genesis::{GenesisSpec, ImportSpec, SizeSpec, Target, generate, import, wall_distances};
use bondlab::lab::specimen::{Specimen, Vessel};
use std::f64::consts::PI;

/// A small cylinder (20 x 40 mm) with `count` particles.
fn small(count: u64, target: Target) -> GenesisSpec {
    GenesisSpec {
        vessel: Vessel::Cylinder {
            diameter: 0.02,
            height: 0.04,
        },
        count: Some(count),
        target,
        ..GenesisSpec::default()
    }
}

fn gap(s: &Specimen, i: usize, j: usize) -> f64 {
    let (a, b) = (s.position[i], s.position[j]);
    let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
    d - s.radius[i] - s.radius[j]
}

/// Every particle wholly inside the vessel up to `tol` of its radius.
fn assert_inside(s: &Specimen, tol: f64) {
    for i in 0..s.len() {
        let depth = s.vessel.depth(s.position[i]);
        assert!(
            depth >= s.radius[i] * (1.0 - tol),
            "particle {i} sticks out: depth {depth} < radius {} (1 - {tol})",
            s.radius[i]
        );
    }
}

/// The mean stress recomputed from scratch (brute force over all pairs):
/// sigma = (1 / 3V) [sum_pairs k d delta + sum_walls k_w gap delta].
fn stress(s: &Specimen, modulus: f64) -> f64 {
    let mut w = 0.0;
    for i in 0..s.len() {
        for j in i + 1..s.len() {
            let g = gap(s, i, j);
            if g < 0.0 {
                let (ri, rj) = (s.radius[i], s.radius[j]);
                let k = modulus * PI * ri.min(rj).powi(2) / (ri + rj);
                w += k * -g * (ri + rj + g);
            }
        }
        let r = s.radius[i];
        let (d, n) = wall_distances(&s.vessel, s.position[i]);
        for &dist in &d[..n] {
            if dist < r {
                w += modulus * PI * r * (r - dist) * dist.max(0.0);
            }
        }
    }
    w / (3.0 * s.vessel.volume())
}

#[test]
fn determinism_same_spec_same_hash_other_seed_other_hash() {
    let spec = small(400, Target::Stress(1e5));
    let a = generate(&spec).unwrap();
    let b = generate(&spec).unwrap();
    assert_eq!(a.hash, b.hash);
    assert_eq!(a.radius, b.radius);
    assert_eq!(a.position, b.position);
    assert_eq!(a.bonds, b.bonds);
    let c = generate(&GenesisSpec { seed: 2, ..spec }).unwrap();
    assert_ne!(a.hash, c.hash);
}

#[test]
fn porosity_target_reached_inside_small_overlaps() {
    // Jams between 0.42 and 0.41 in this cylinder (8 particles across): 0.40
    // needs a compression with overlaps up to about 6% of the radius.
    let spec = GenesisSpec {
        max_overlap_ratio: 0.08,
        ..small(1000, Target::Porosity(0.40))
    };
    let s = generate(&spec).unwrap();
    let r = &s.report;
    let phi = 1.0 - s.radius.iter().map(|r| 4.0 / 3.0 * PI * r.powi(3)).sum::<f64>() / s.vessel.volume();
    assert!((phi - 0.40).abs() < 0.005, "porosity {phi}");
    assert!((r.porosity - phi).abs() < 1e-12);
    assert_inside(&s, 0.08);
    assert!(r.max_overlap_ratio < 0.08, "max overlap {}", r.max_overlap_ratio);
    assert!(
        r.unbalanced_ratio < spec.force_ratio,
        "unbalanced {}",
        r.unbalanced_ratio
    );
}

#[test]
fn stress_target_reached_and_recomputed() {
    let spec = small(800, Target::Stress(1e5));
    let s = generate(&spec).unwrap();
    let r = &s.report;
    assert!(
        (r.locked_in_stress - 1e5).abs() <= 0.02 * 1e5,
        "stress {}",
        r.locked_in_stress
    );
    let again = stress(&s, spec.packing_modulus);
    assert!(
        (again - r.locked_in_stress).abs() <= 1e-6 * 1e5,
        "recomputed {again} vs {}",
        r.locked_in_stress
    );
    // sigma / E* = 3.3e-6 (0.1 MPa on 30 GPa): overlaps well below 1% of the radius.
    assert!(r.max_overlap_ratio < 0.01, "max overlap {}", r.max_overlap_ratio);
    assert_inside(&s, 0.01);
    assert!(
        r.unbalanced_ratio < spec.force_ratio,
        "unbalanced {}",
        r.unbalanced_ratio
    );
}

#[test]
fn no_floaters_left_and_bonds_exact() {
    let spec = small(600, Target::Stress(1e5));
    let s = generate(&spec).unwrap();
    let n = s.len();
    let ratio = spec.bond_gap_ratio;
    let mut count = vec![0u32; n];
    let mut expected = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            if gap(&s, i, j) <= ratio * s.radius[i].min(s.radius[j]) {
                expected.push([i as u32, j as u32]);
                count[i] += 1;
                count[j] += 1;
            }
        }
    }
    // Every bond within the gap, none missing, sorted.
    assert_eq!(s.bonds, expected);
    for (i, c) in count.iter_mut().enumerate() {
        let r = s.radius[i];
        let (d, k) = wall_distances(&s.vessel, s.position[i]);
        *c += d[..k].iter().filter(|&&g| g - r <= ratio * r).count() as u32;
        assert!(*c >= spec.min_contacts, "particle {i} has {c} contacts");
    }
    assert_eq!(s.report.bonds, s.bonds.len());
    assert!((s.report.coordination_bonded - 2.0 * s.bonds.len() as f64 / n as f64).abs() < 1e-12);
    assert_eq!(s.report.particles + s.report.floaters_removed, 600);
}

#[test]
fn uniform_radii_within_ratio() {
    let s = generate(&small(600, Target::Stress(1e5))).unwrap();
    let r = &s.report;
    assert!(r.radius_max / r.radius_min <= 1.66 * (1.0 + 1e-12));
    // 600 uniform draws span at least 95% of the range.
    assert!(r.radius_max / r.radius_min > 1.6, "{}", r.radius_max / r.radius_min);
}

#[test]
fn list_fractions_by_volume_reproduced() {
    let spec = GenesisSpec {
        sizes: SizeSpec::List {
            radii: vec![1.0, 1.5],
            fractions: vec![0.3, 0.7],
        },
        ..small(600, Target::Stress(1e5))
    };
    let s = generate(&spec).unwrap();
    let big = s.radius.iter().cloned().fold(0.0, f64::max);
    let small_r = s.radius.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!((big / small_r - 1.5).abs() < 1e-12, "two classes only");
    let v = |r: f64| r.powi(3);
    let vb: f64 = s.radius.iter().filter(|&&r| r > 1.2 * small_r).map(|&r| v(r)).sum();
    let vt: f64 = s.radius.iter().map(|&r| v(r)).sum();
    // Drawn exactly (to one particle); floaters removed change it a little.
    assert!((vb / vt - 0.7).abs() < 0.02, "big volume fraction {}", vb / vt);
}

#[test]
fn prism_and_disc_inside() {
    for vessel in [
        Vessel::Prism {
            size: [0.02, 0.015, 0.03],
        },
        Vessel::Disc {
            diameter: 0.03,
            thickness: 0.012,
        },
    ] {
        let spec = GenesisSpec {
            vessel: vessel.clone(),
            count: Some(500),
            ..GenesisSpec::default()
        };
        let s = generate(&spec).unwrap();
        assert_inside(&s, 0.01);
        assert!((s.report.locked_in_stress - 1e5).abs() <= 0.02e5);
        assert_eq!(s.vessel, vessel);
    }
}

/// A simple cubic lattice of touching spheres, as text.
fn lattice(n: usize, r: f64, overlap: f64) -> String {
    let mut t = String::from("# x y z r\n");
    let a = 2.0 * r * (1.0 - overlap);
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                t.push_str(&format!("{}, {} {}\t{}\n", i as f64 * a, j as f64 * a, k as f64 * a, r));
            }
        }
    }
    t
}

#[test]
fn import_lattice_free_and_in_vessel() {
    let text = lattice(4, 0.001, 0.001);
    let s = import(&text, "lattice.txt", &ImportSpec::default()).unwrap();
    assert_eq!(s.len(), 64);
    // 3 * 4 * 4 * 3 nearest-neighbour pairs.
    assert_eq!(s.bonds.len(), 144);
    assert_eq!(s.genesis["import"], "lattice.txt");
    assert_eq!(s.genesis["sha256"].as_str().unwrap().len(), 64);
    // The bounding box is the vessel, centred at the origin.
    let Vessel::Prism { size } = s.vessel else {
        panic!("prism expected")
    };
    assert!(size.iter().all(|&x| x > 0.0079 && x < 0.0081), "{size:?}");
    assert_inside(&s, 1e-9);
    // In a vessel: the same, walls present, relaxation off.
    let spec = ImportSpec {
        vessel: Some(Vessel::Prism { size: [0.01; 3] }),
        relax: false,
        ..ImportSpec::default()
    };
    let centred = lattice(4, 0.001, 0.001)
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| {
            let v: Vec<f64> = l
                .split([',', ' ', '\t'])
                .filter(|w| !w.is_empty())
                .map(|w| w.parse().unwrap())
                .collect();
            format!("{} {} {} {}\n", v[0] - 0.003, v[1] - 0.003, v[2] - 0.003, v[3])
        })
        .collect::<String>();
    let s = import(&centred, "c.txt", &spec).unwrap();
    assert_eq!(s.len(), 64);
    assert_eq!(s.bonds.len(), 144);
}

#[test]
fn import_bad_lines_name_the_line() {
    let bad = "0 0 0 0.001\n0.002 0 0 0.001\n# fine\n0.004 0 0.001\n";
    let e = import(bad, "p.txt", &ImportSpec::default()).unwrap_err();
    assert_eq!(e.field, "import");
    assert!(e.reason.contains("line 4"), "{}", e.reason);
    let e = import("0 0 0 0.001\n1 x 0 0.001\n", "p.txt", &ImportSpec::default()).unwrap_err();
    assert!(e.reason.contains("line 2") && e.reason.contains("`x`"), "{}", e.reason);
    let e = import("0 0 0 -0.001\n", "p.txt", &ImportSpec::default()).unwrap_err();
    assert!(e.reason.contains("line 1"), "{}", e.reason);
    let e = import("0 0 0 0.001\n", "p.txt", &ImportSpec::default()).unwrap_err();
    assert!(e.reason.contains("at least 2"), "{}", e.reason);
}

#[test]
fn bad_input_errors_name_the_field() {
    let field = |spec: GenesisSpec| generate(&spec).unwrap_err().field;
    let e = generate(&small(400, Target::Porosity(0.2))).unwrap_err();
    assert_eq!(e.field, "target.porosity");
    assert!(e.reason.contains("jammed"), "{}", e.reason);
    assert_eq!(field(small(400, Target::Porosity(1.2))), "target.porosity");
    assert_eq!(field(small(400, Target::Stress(0.0))), "target.stress");
    assert_eq!(field(small(400, Target::Stress(f64::NAN))), "target.stress");
    assert_eq!(field(small(0, Target::Stress(1e5))), "count");
    assert_eq!(field(small(6_000_000, Target::Stress(1e5))), "count");
    // Three particles in the 20 mm cylinder would be 8 mm in radius.
    let e = generate(&small(3, Target::Stress(1e5))).unwrap_err();
    assert_eq!(e.field, "count");
    assert!(e.reason.contains("too large for the vessel"), "{}", e.reason);
    let e = generate(&GenesisSpec {
        count: None,
        mean_radius: Some(0.02),
        ..GenesisSpec::default()
    })
    .unwrap_err();
    assert_eq!(e.field, "mean_radius");
    assert_eq!(
        field(GenesisSpec {
            mean_radius: Some(0.001),
            ..GenesisSpec::default()
        }),
        "count"
    );
    assert_eq!(
        field(GenesisSpec {
            vessel: Vessel::Cylinder {
                diameter: -0.05,
                height: 0.1
            },
            ..GenesisSpec::default()
        }),
        "vessel.diameter"
    );
    assert_eq!(
        field(GenesisSpec {
            sizes: SizeSpec::Uniform { ratio: 0.5 },
            ..GenesisSpec::default()
        }),
        "sizes.ratio"
    );
    assert_eq!(
        field(GenesisSpec {
            sizes: SizeSpec::List {
                radii: vec![1.0, 2.0],
                fractions: vec![0.5, 0.6]
            },
            ..GenesisSpec::default()
        }),
        "sizes.fractions"
    );
    assert_eq!(
        field(GenesisSpec {
            sizes: SizeSpec::List {
                radii: vec![1.0, 2.0],
                fractions: vec![-0.5, 1.5]
            },
            ..GenesisSpec::default()
        }),
        "sizes.fractions[0]"
    );
    assert_eq!(
        field(GenesisSpec {
            packing_modulus: 0.0,
            ..GenesisSpec::default()
        }),
        "packing_modulus"
    );
}

#[test]
fn toml_form_parses_and_errors_read_well() {
    #[derive(serde::Deserialize)]
    struct File {
        specimen: GenesisSpec,
    }
    let text = r#"
        [specimen]
        vessel = { shape = "cylinder", diameter = 0.05, height = 0.1 }
        sizes = { distribution = "uniform", ratio = 1.66 }
        count = 2000
        seed = 1
        target = { stress = 1e5 }
        packing_modulus = 30e9
        min_contacts = 3
        bond_gap_ratio = 0.01
    "#;
    let f: File = toml::from_str(text).unwrap();
    assert_eq!(f.specimen, GenesisSpec::default());
    let f: File = toml::from_str("[specimen]\ntarget = { porosity = 0.38 }\n").unwrap();
    assert_eq!(f.specimen.target, Target::Porosity(0.38));
    assert_eq!(f.specimen.resolved().count, Some(2000));
    let f: File = toml::from_str(
        "[specimen]\nsizes = { distribution = \"list\", radii = [1.0, 2.0], fractions = [0.4, 0.6] }\nmean_radius = 0.001\n",
    )
    .unwrap();
    assert_eq!(f.specimen.count, None);
    let e = toml::from_str::<File>("[specimen]\ntarget = { poro = 0.38 }\n")
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("porosity") && e.contains("stress") && !e.contains("untagged"),
        "{e}"
    );
    let e = toml::from_str::<File>("[specimen]\ncounts = 3\n")
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("counts"), "{e}");
}

#[test]
fn write_read_round_trip() {
    let s = generate(&small(300, Target::Stress(1e5))).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("specimen.json");
    s.write(&path).unwrap();
    let back = Specimen::read(&path).unwrap();
    assert_eq!(back, s);
    assert_eq!(back.content_hash(), s.hash);
    let spec: GenesisSpec = serde_json::from_value(back.genesis.clone()).unwrap();
    assert_eq!(spec, small(300, Target::Stress(1e5)));
}

/// Genesis timings in the default cylinder (50 x 100 mm), stress 0.1 MPa.
/// `cargo test --release --test genesis -- --ignored --nocapture timing`;
/// `GENESIS_COUNTS=2000,10000,20000` to choose the counts.
#[test]
#[ignore = "timings of the genesis at 2k to 20k grains, minutes: a measurement, not a check"]
fn timing() {
    let counts = std::env::var("GENESIS_COUNTS").unwrap_or_else(|_| "2000,10000".into());
    for c in counts.split(',') {
        let n: u64 = c.trim().parse().unwrap();
        let s = generate(&GenesisSpec {
            count: Some(n),
            ..GenesisSpec::default()
        })
        .unwrap();
        let r = &s.report;
        println!(
            "count {n}: {:.2} s, {} iterations, kept {}, floaters {}, porosity {:.4}, Z_all {:.3}, Z_bonded {:.3}, \
             stress {:.4e} Pa, max overlap {:.2e}, across {:.1}",
            r.wall_time_s,
            r.iterations,
            r.particles,
            r.floaters_removed,
            r.porosity,
            r.coordination_all,
            r.coordination_bonded,
            r.locked_in_stress,
            r.max_overlap_ratio,
            r.particles_across
        );
    }
}
