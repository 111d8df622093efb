//! The lab's output files: the PNG plots decode, the VTK files parse as XML
//! and hold what was written.

use bondlab::lab::plot::{CurvePlot, cracks_png, curve_png};
use bondlab::lab::{Crack, CurvePoint};
use bondlab::laws::BondState;
use std::path::{Path, PathBuf};

/// Where the samples go: a temporary folder, or `BONDLAB_SAMPLES` when set
/// (to look at the pictures).
fn out_dir() -> (Option<tempfile::TempDir>, PathBuf) {
    match std::env::var_os("BONDLAB_SAMPLES") {
        Some(dir) => {
            std::fs::create_dir_all(&dir).unwrap();
            (None, PathBuf::from(dir))
        }
        None => {
            let t = tempfile::tempdir().unwrap();
            let p = t.path().to_path_buf();
            (Some(t), p)
        }
    }
}

/// Decodes the PNG at `path`; returns its width and height.
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    // Not a blank page: some pixels are not white.
    assert!(buf[..info.buffer_size()].iter().any(|&b| b < 200), "the image is blank");
    (info.width, info.height)
}

/// A UCS-like curve: linear to 60 % of the peak, then softening to a peak of
/// 100 MPa at 0.4 % strain, then a drop; lateral strain widening faster as
/// cracks grow.
fn synthetic_curve(n: usize) -> Vec<CurvePoint> {
    let e = 30e9;
    (0..n)
        .map(|i| {
            let eps = 0.006 * i as f64 / (n - 1) as f64;
            let x = eps / 0.004;
            let stress = if x <= 1.0 {
                e * eps * (1.0 - 0.25 * x * x)
            } else {
                e * 0.004 * 0.75 * (-(x - 1.0) * 3.0).exp()
            };
            let nu = 0.2 + 0.3 * x.powi(3).min(1.0);
            let lateral = -nu * eps * (1.0 + 2.0 * (x - 0.8).max(0.0));
            let tension = (2000.0 * (x - 0.3).max(0.0).powi(3)) as u64;
            let shear = tension / 4;
            CurvePoint {
                step: i as u64 * 100,
                time: i as f64 * 1e-6,
                axial_strain: eps,
                lateral_strain: lateral,
                volumetric_strain: eps + 2.0 * lateral,
                axial_stress: stress,
                cracks_tension: tension,
                cracks_shear: shear,
                ..Default::default()
            }
        })
        .collect()
}

fn peak_of(curve: &[CurvePoint]) -> (f64, f64) {
    curve
        .iter()
        .max_by(|a, b| a.axial_stress.total_cmp(&b.axial_stress))
        .map(|p| (p.axial_strain, p.axial_stress))
        .unwrap()
}

#[test]
fn curve_png_decodes() {
    let (_keep, dir) = out_dir();
    let curve = synthetic_curve(200);
    let peak = peak_of(&curve);
    // The secant through the 50 % point of the rising branch.
    let half = curve.iter().find(|p| p.axial_stress >= 0.5 * peak.1).unwrap();
    let path = dir.join("curve.png");
    curve_png(
        &path,
        &CurvePlot {
            title: "UCS test — ding_zhang, 2,000 particles",
            curve: &curve,
            stress_label: "axial stress (MPa)",
            peak: Some(peak),
            modulus_line: Some((
                half.axial_stress / half.axial_strain,
                half.axial_strain,
                half.axial_stress,
            )),
            show_lateral: true,
        },
    )
    .unwrap();
    assert_eq!(png_size(&path), (1000, 700));

    let path = dir.join("curve_axial_only.png");
    curve_png(
        &path,
        &CurvePlot {
            title: "UCS test, axial only",
            curve: &curve,
            stress_label: "axial stress (MPa)",
            peak: Some(peak),
            modulus_line: None,
            show_lateral: false,
        },
    )
    .unwrap();
    assert_eq!(png_size(&path), (1000, 700));
}

#[test]
fn curve_png_tension_curve() {
    // Direct tension: stress and strain negative.
    let (_keep, dir) = out_dir();
    let curve: Vec<CurvePoint> = synthetic_curve(100)
        .into_iter()
        .map(|mut p| {
            p.axial_strain *= -0.1;
            p.axial_stress *= -0.1;
            p.lateral_strain *= -0.1;
            p.volumetric_strain *= -0.1;
            p
        })
        .collect();
    let path = dir.join("curve_tension.png");
    curve_png(
        &path,
        &CurvePlot {
            title: "direct tension",
            curve: &curve,
            stress_label: "axial stress (MPa)",
            peak: None,
            modulus_line: None,
            show_lateral: true,
        },
    )
    .unwrap();
    assert_eq!(png_size(&path), (1000, 700));
}

#[test]
fn curve_png_empty_and_nan() {
    let (_keep, dir) = out_dir();
    let path = dir.join("curve_empty.png");
    let plot = CurvePlot {
        title: "empty",
        curve: &[],
        stress_label: "axial stress (MPa)",
        peak: None,
        modulus_line: None,
        show_lateral: true,
    };
    curve_png(&path, &plot).unwrap();
    assert_eq!(png_size(&path), (1000, 700));

    let mut curve = synthetic_curve(50);
    curve[3].axial_stress = f64::NAN;
    curve[7].axial_strain = f64::INFINITY;
    curve[9].lateral_strain = f64::NEG_INFINITY;
    curve[11].volumetric_strain = f64::NAN;
    let path = dir.join("curve_nan.png");
    curve_png(
        &path,
        &CurvePlot {
            title: "with NaN",
            curve: &curve,
            stress_label: "axial stress (MPa)",
            peak: Some((f64::NAN, 1e6)),
            modulus_line: Some((f64::NAN, 0.0, 0.0)),
            show_lateral: true,
        },
    )
    .unwrap();
    assert_eq!(png_size(&path), (1000, 700));

    // Every point non-finite.
    let nan = vec![
        CurvePoint {
            axial_strain: f64::NAN,
            axial_stress: f64::NAN,
            ..Default::default()
        };
        5
    ];
    let path = dir.join("curve_all_nan.png");
    curve_png(
        &path,
        &CurvePlot {
            curve: &nan,
            modulus_line: Some((0.0, 0.0, 0.0)),
            ..plot
        },
    )
    .unwrap();
    assert_eq!(png_size(&path), (1000, 700));
}

/// A cylinder of `n` particles (simple random fill) with cracks in a band
/// inclined at 60 degrees.
fn synthetic_specimen(n: usize) -> (Vec<[f64; 3]>, Vec<f64>, Vec<Crack>) {
    let (d, h) = (0.05, 0.1);
    let mut state = 12345u64;
    let mut rnd = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let r_mean = 0.5
        * (std::f64::consts::PI * 0.25 * d * d * h * 0.6 / n as f64 / (4.0 / 3.0 * std::f64::consts::PI)).cbrt()
        * 2.0;
    let mut pos = Vec::with_capacity(n);
    let mut rad = Vec::with_capacity(n);
    while pos.len() < n {
        let (x, y, z) = ((rnd() - 0.5) * d, (rnd() - 0.5) * d, (rnd() - 0.5) * h);
        if x * x + y * y > 0.25 * d * d {
            continue;
        }
        pos.push([x, y, z]);
        rad.push(r_mean * (0.7 + 0.6 * rnd()));
    }
    let mut cracks = Vec::new();
    for (i, p) in pos.iter().enumerate() {
        let band = (p[2] - p[0] * 60f64.to_radians().tan()).abs();
        if band < 0.004 && rnd() < 0.5 || rnd() < 0.01 {
            let mode = match i % 7 {
                0..=3 => "tension",
                4 | 5 => "shear",
                _ => "bending",
            };
            cracks.push(Crack {
                step: i as u64,
                time: i as f64 * 1e-7,
                particles: [i as u32, (i + 1) as u32],
                position: *p,
                normal: [1.0, 0.0, 0.0],
                mode: mode.to_string(),
                tensile: mode == "tension",
                sigma: 1e6,
                tau: 2e6,
                strength: 3e6,
                axial_strain: 0.003,
            });
        }
    }
    (pos, rad, cracks)
}

#[test]
fn cracks_png_decodes_and_is_fast() {
    let (_keep, dir) = out_dir();
    let (pos, rad, cracks) = synthetic_specimen(20_000);
    let path = dir.join("cracks.png");
    let t = std::time::Instant::now();
    cracks_png(
        &path,
        "UCS test — cracks at the end, 20,000 particles",
        &pos,
        &rad,
        &cracks,
    )
    .unwrap();
    let took = t.elapsed().as_secs_f64();
    eprintln!("cracks_png of 20,000 particles: {took:.2} s");
    assert!(took < 3.0, "cracks_png took {took} s");
    assert_eq!(png_size(&path), (1400, 760));
}

#[test]
fn cracks_png_empty_and_nan() {
    let (_keep, dir) = out_dir();
    let path = dir.join("cracks_empty.png");
    cracks_png(&path, "empty", &[], &[], &[]).unwrap();
    assert_eq!(png_size(&path), (1400, 760));

    let (mut pos, mut rad, mut cracks) = synthetic_specimen(300);
    pos[0] = [f64::NAN, 0.0, 0.0];
    rad[1] = f64::INFINITY;
    rad.truncate(200); // fewer radii than positions
    cracks[0].position = [0.0, f64::NAN, 0.0];
    let path = dir.join("cracks_nan.png");
    cracks_png(&path, "with NaN", &pos, &rad, &cracks).unwrap();
    assert_eq!(png_size(&path), (1400, 760));

    // One particle: a zero-size extent.
    let path = dir.join("cracks_one.png");
    cracks_png(&path, "one particle", &[[0.0; 3]], &[0.0], &[]).unwrap();
    assert_eq!(png_size(&path), (1400, 760));
}

// ---- VTK ----

use bondlab::Vec3;
use bondlab::engine::Simulation;
use bondlab::lab::vtk::{write_bonds, write_collection, write_cracks, write_particles};

/// The bonded column of the fixtures, loaded for a few hundred steps so
/// that forces and displacements are not zero.
fn loaded_column() -> (Simulation, Vec<Vec3>) {
    let text = include_str!("../fixtures/bonded_column_compression.toml");
    let mut sim = bondlab::scene::Scene::parse(text).unwrap().build(false).unwrap().sim;
    sim.initialize();
    let reference = sim.particles.position.clone();
    for _ in 0..300 {
        sim.advance().unwrap();
    }
    (sim, reference)
}

/// A parsed VTK array: its name, components and values.
struct Array {
    name: String,
    ty: String,
    components: usize,
    values: Vec<String>,
}

fn arrays(node: roxmltree::Node) -> Vec<Array> {
    node.children()
        .filter(|n| n.has_tag_name("DataArray"))
        .map(|n| Array {
            name: n.attribute("Name").unwrap_or("").to_string(),
            ty: n.attribute("type").unwrap().to_string(),
            components: n.attribute("NumberOfComponents").map_or(1, |c| c.parse().unwrap()),
            values: n.text().unwrap_or("").split_whitespace().map(str::to_string).collect(),
        })
        .collect()
}

/// The piece of a .vtp: (points, verts, lines, point data, cell data,
/// point coordinates), every array's length checked against its counts.
struct Piece {
    points: usize,
    verts: usize,
    lines: usize,
    point_data: Vec<Array>,
    cell_data: Vec<Array>,
}

impl Piece {
    fn point(&self, name: &str) -> &Array {
        self.point_data
            .iter()
            .find(|a| a.name == name)
            .unwrap_or_else(|| panic!("no point array {name}"))
    }
    fn cell(&self, name: &str) -> &Array {
        self.cell_data
            .iter()
            .find(|a| a.name == name)
            .unwrap_or_else(|| panic!("no cell array {name}"))
    }
}

fn read_vtp(path: &Path) -> Piece {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "VTKFile");
    assert_eq!(root.attribute("type"), Some("PolyData"));
    let piece = root.descendants().find(|n| n.has_tag_name("Piece")).unwrap();
    let count = |a: &str| piece.attribute(a).unwrap().parse::<usize>().unwrap();
    let (points, verts, lines) = (count("NumberOfPoints"), count("NumberOfVerts"), count("NumberOfLines"));
    let section = |name: &str| piece.children().find(|n| n.has_tag_name(name));
    let point_data = section("PointData").map(arrays).unwrap_or_default();
    let cell_data = section("CellData").map(arrays).unwrap_or_default();
    for a in &point_data {
        assert_eq!(a.values.len(), points * a.components, "point array {}", a.name);
    }
    for a in &cell_data {
        assert_eq!(a.values.len(), (verts + lines) * a.components, "cell array {}", a.name);
    }
    let coords = arrays(section("Points").unwrap());
    assert_eq!(coords.len(), 1);
    assert_eq!(coords[0].components, 3);
    assert_eq!(coords[0].values.len(), 3 * points);
    for (cells, n, size) in [("Verts", verts, 1), ("Lines", lines, 2)] {
        let Some(s) = section(cells) else {
            assert_eq!(n, 0, "{cells} missing");
            continue;
        };
        let a = arrays(s);
        let conn = a.iter().find(|a| a.name == "connectivity").unwrap();
        let offsets = a.iter().find(|a| a.name == "offsets").unwrap();
        assert_eq!(conn.values.len(), n * size, "{cells} connectivity");
        assert_eq!(offsets.values.len(), n, "{cells} offsets");
        for v in &conn.values {
            assert!(v.parse::<usize>().unwrap() < points, "{cells} index out of range");
        }
    }
    // Every value parses as a number.
    for a in point_data.iter().chain(&cell_data).chain(&coords) {
        for v in &a.values {
            assert!(v.parse::<f64>().is_ok(), "{} ({}): {v}", a.name, a.ty);
        }
    }
    Piece {
        points,
        verts,
        lines,
        point_data,
        cell_data,
    }
}

#[test]
fn vtk_particles() {
    let (_keep, dir) = out_dir();
    let (sim, reference) = loaded_column();
    let n = sim.particles.len();
    let path = dir.join("particles.vtp");
    write_particles(&path, &sim, &reference).unwrap();
    let piece = read_vtp(&path);
    assert_eq!((piece.points, piece.verts, piece.lines), (n, n, 0));
    let radius = piece.point("radius");
    assert_eq!(radius.values[3].parse::<f64>().unwrap(), sim.particles.radius[3]);
    let v = piece.point("velocity");
    assert_eq!(v.components, 3);
    for k in 0..3 {
        assert_eq!(
            v.values[3 * 5 + k].parse::<f64>().unwrap(),
            sim.particles.velocity[5][k]
        );
    }
    let f = piece.point("force");
    assert_eq!(f.values[3 * 7 + 2].parse::<f64>().unwrap(), sim.particles.force[7].z);
    // The top layer has moved down: its displacement is negative in z.
    let d = piece.point("displacement");
    let top = (0..n)
        .max_by(|&a, &b| reference[a].z.total_cmp(&reference[b].z))
        .unwrap();
    let dz = d.values[3 * top + 2].parse::<f64>().unwrap();
    assert_eq!(dz, sim.particles.position[top].z - reference[top].z);
    assert!(dz < 0.0, "top particle moved by {dz}");
    assert_eq!(piece.point("id").values[11], "11");
    assert!(piece.point("id").ty.starts_with("Int"));

    // A reference of the wrong length is an error, not a panic.
    assert!(write_particles(&path, &sim, &reference[1..]).is_err());
}

#[test]
fn vtk_bonds() {
    let (_keep, dir) = out_dir();
    let (mut sim, _) = loaded_column();
    let nb = sim.bond_count();
    assert!(nb > 10);
    sim.set_bond_intact(2, false);
    let fn1 = sim.bond_state::<BondState>(1).unwrap().normal_force;
    assert!(fn1 != 0.0, "the loaded column's bond 1 carries a force");

    let path = dir.join("bonds_all.vtp");
    write_bonds(&path, &sim, false).unwrap();
    let piece = read_vtp(&path);
    assert_eq!((piece.points, piece.verts, piece.lines), (sim.particles.len(), 0, nb));
    assert_eq!(piece.cell("normal_force").values[1].parse::<f64>().unwrap(), fn1);
    assert_eq!(
        piece.cell("shear_force").values[1].parse::<f64>().unwrap(),
        sim.bond_state::<BondState>(1).unwrap().shear_force.norm()
    );
    assert_eq!(piece.cell("intact").values[2], "0");
    assert_eq!(piece.cell("intact").values[1], "1");
    assert_eq!(piece.cell("intact").ty, "UInt8");
    for name in ["bending_moment", "twist_moment", "bond_id"] {
        piece.cell(name);
    }

    let path = dir.join("bonds_intact.vtp");
    write_bonds(&path, &sim, true).unwrap();
    let piece = read_vtp(&path);
    assert_eq!(piece.lines, nb - 1);
    let ids = &piece.cell("bond_id").values;
    assert_eq!((ids[1].as_str(), ids[2].as_str()), ("1", "3"));
    assert!(piece.cell("intact").values.iter().all(|v| v == "1"));
}

#[test]
fn vtk_cracks_and_collection() {
    let (_keep, dir) = out_dir();
    let (_, _, mut cracks) = synthetic_specimen(400);
    assert!(cracks.len() > 3);
    cracks[0].sigma = f64::NAN;
    cracks[1].mode = "shear".into();
    cracks[1].tau = 1.234_567_890_123e7;
    cracks[2].mode = "twisting".into();
    let path = dir.join("cracks.vtp");
    write_cracks(&path, &cracks).unwrap();
    let piece = read_vtp(&path);
    assert_eq!((piece.points, piece.verts), (cracks.len(), cracks.len()));
    assert_eq!(piece.point("sigma").values[0], "0", "NaN is written as 0");
    assert_eq!(
        piece.point("tau").values[1].parse::<f64>().unwrap(),
        1.234_567_890_123e7
    );
    let mode = &piece.point("mode").values;
    assert_eq!((mode[1].as_str(), mode[2].as_str()), ("1", "2"));
    assert_eq!(piece.point("normal").components, 3);
    assert_eq!(piece.point("step").values[1], cracks[1].step.to_string());

    // Empty.
    let path = dir.join("cracks_empty.vtp");
    write_cracks(&path, &[]).unwrap();
    assert_eq!(read_vtp(&path).points, 0);

    let path = dir.join("series.pvd");
    let entries = vec![
        (0.0, "particles_0.vtp".to_string()),
        (1.5e-4, "a&b <1>.vtp".to_string()),
    ];
    write_collection(&path, &entries).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    assert_eq!(doc.root_element().attribute("type"), Some("Collection"));
    let sets: Vec<_> = doc.descendants().filter(|n| n.has_tag_name("DataSet")).collect();
    assert_eq!(sets.len(), 2);
    assert_eq!(sets[1].attribute("file"), Some("a&b <1>.vtp"));
    assert_eq!(sets[1].attribute("timestep").unwrap().parse::<f64>().unwrap(), 1.5e-4);
}

#[test]
fn cracks_png_disc() {
    // A Brazilian disc: diameter in x-z, thickness along y, cracks along
    // the loaded diameter (x = 0).
    let (_keep, dir) = out_dir();
    let (d, t) = (0.05, 0.025);
    let (mut pos, mut rad, mut cracks) = (Vec::new(), Vec::new(), Vec::new());
    let r = 0.0008;
    let n = (d / (2.0 * r)) as i32;
    for i in -n..=n {
        for j in -(n / 2)..=(n / 2) {
            for k in -n..=n {
                let p = [i as f64 * 2.0 * r, j as f64 * 2.0 * r, k as f64 * 2.0 * r];
                if p[0] * p[0] + p[2] * p[2] > 0.25 * d * d || p[1].abs() > 0.5 * t {
                    continue;
                }
                if i == 0 && k.abs() < n - 3 && (j + k) % 2 == 0 {
                    cracks.push(Crack {
                        step: 0,
                        time: 0.0,
                        particles: [0, 1],
                        position: [p[0] + r, p[1], p[2]],
                        normal: [1.0, 0.0, 0.0],
                        mode: if k % 5 == 0 { "shear" } else { "tension" }.into(),
                        tensile: k % 5 != 0,
                        sigma: 0.0,
                        tau: 0.0,
                        strength: 0.0,
                        axial_strain: 0.0,
                    });
                }
                pos.push(p);
                rad.push(r);
            }
        }
    }
    let path = dir.join("cracks_disc.png");
    cracks_png(&path, "Brazilian test — cracks", &pos, &rad, &cracks).unwrap();
    assert_eq!(png_size(&path), (1400, 760));
}
