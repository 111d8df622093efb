//! VTK output that ParaView opens: the particles, the bonds and the cracks
//! as VTK XML PolyData (`.vtp`), and a collection (`.pvd`) that turns a
//! series of snapshots into an animation.
//!
//! The files are written by hand, not with a crate. The subset needed (one
//! `Piece` of points, vertex or line cells, and point or cell data arrays)
//! is a few dozen lines of XML, so a writer of this size has no dependency
//! to keep up with and shows exactly what ends up in the file; `vtkio`, the
//! crate that would do it, brings a data model of every VTK dataset and
//! parser dependencies for the sake of these three writers.
//!
//! The data are ASCII: readable and diffable, read by every ParaView and
//! VTK version, and exact: every f64 is written with `{:e}`, the shortest
//! decimal that reads back to the same bits, so a value is found back
//! exactly. ASCII is about three times the size of raw binary (a snapshot
//! of 20,000 particles is a few MB); appended raw binary can come when
//! snapshots get big. A non-finite value (NaN, infinity) is written as 0,
//! since VTK's ASCII readers do not reliably parse "nan" or "inf".
//!
//! Units are SI throughout (m, m/s, N, N m, Pa, s).
//!
//! Every file is written atomically ([`super::write_atomic`]).

use super::Crack;
use crate::Vec3;
use crate::engine::Simulation;
use std::fmt::Write;
use std::io;
use std::path::Path;

/// Crack mode code in [`write_cracks`]'s `mode` array: mode `tension`.
pub const MODE_TENSION: i64 = 0;
/// Crack mode code: mode `shear`.
pub const MODE_SHEAR: i64 = 1;
/// Crack mode code: any other mode (`plastic_tension`, `bending`,
/// `twisting`, ...); the `tensile` array tells the tensile ones apart.
pub const MODE_OTHER: i64 = 2;

/// The code of a crack mode name: [`MODE_TENSION`], [`MODE_SHEAR`] or
/// [`MODE_OTHER`].
pub fn mode_code(mode: &str) -> i64 {
    match mode {
        "tension" => MODE_TENSION,
        "shear" => MODE_SHEAR,
        _ => MODE_OTHER,
    }
}

/// Appends `v` with round-trip precision, or 0 when it is not finite.
fn push_f64(out: &mut String, v: f64) {
    if v.is_finite() {
        let _ = write!(out, "{v:e}");
    } else {
        out.push('0');
    }
}

/// A PolyData file being written: the header is opened by [`Vtp::new`] and
/// closed by [`Vtp::finish`], the sections in between by the other methods.
struct Vtp {
    out: String,
}

impl Vtp {
    /// Opens the file and its one piece.
    fn new(points: usize, verts: usize, lines: usize, comment: &str) -> Self {
        let mut out = String::with_capacity(256 + points * 160);
        out.push_str("<?xml version=\"1.0\"?>\n");
        if !comment.is_empty() {
            let _ = writeln!(out, "<!-- {} -->", comment.replace("--", "- -"));
        }
        out.push_str("<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n");
        let _ = writeln!(
            out,
            "<Piece NumberOfPoints=\"{points}\" NumberOfVerts=\"{verts}\" NumberOfLines=\"{lines}\" \
             NumberOfStrips=\"0\" NumberOfPolys=\"0\">"
        );
        Vtp { out }
    }

    /// A Float64 array of `components` values per tuple, one tuple a line.
    fn floats(&mut self, name: &str, components: usize, values: impl IntoIterator<Item = f64>) {
        let name_attr = if name.is_empty() {
            String::new()
        } else {
            format!(" Name=\"{name}\"")
        };
        let _ = writeln!(
            self.out,
            "<DataArray type=\"Float64\"{name_attr} NumberOfComponents=\"{components}\" format=\"ascii\">"
        );
        for (i, v) in values.into_iter().enumerate() {
            if i > 0 {
                self.out.push(if i % components == 0 { '\n' } else { ' ' });
            }
            push_f64(&mut self.out, v);
        }
        self.out.push_str("\n</DataArray>\n");
    }

    /// Three-component Float64 array of vectors.
    fn vectors<'v>(&mut self, name: &str, values: impl IntoIterator<Item = &'v Vec3>) {
        self.floats(name, 3, values.into_iter().flat_map(|v| [v.x, v.y, v.z]));
    }

    /// An integer array of VTK type `ty` (Int64, Int32, UInt8...), `per_line`
    /// values a line.
    fn ints(&mut self, ty: &str, name: &str, per_line: usize, values: impl IntoIterator<Item = i64>) {
        let _ = writeln!(self.out, "<DataArray type=\"{ty}\" Name=\"{name}\" format=\"ascii\">");
        for (i, v) in values.into_iter().enumerate() {
            if i > 0 {
                self.out.push(if i % per_line == 0 { '\n' } else { ' ' });
            }
            let _ = write!(self.out, "{v}");
        }
        self.out.push_str("\n</DataArray>\n");
    }

    /// The points' coordinates.
    fn points<'v>(&mut self, positions: impl IntoIterator<Item = &'v Vec3>) {
        self.out.push_str("<Points>\n");
        self.vectors("", positions);
        self.out.push_str("</Points>\n");
    }

    /// One vertex cell per point, so the points render as such.
    fn verts(&mut self, n: usize) {
        self.out.push_str("<Verts>\n");
        self.ints("Int64", "connectivity", 16, (0..n as i64).collect::<Vec<_>>());
        self.ints("Int64", "offsets", 16, (1..=n as i64).collect::<Vec<_>>());
        self.out.push_str("</Verts>\n");
    }

    /// Line cells between the pairs of point indices.
    fn lines(&mut self, pairs: &[(u32, u32)]) {
        self.out.push_str("<Lines>\n");
        self.ints(
            "Int64",
            "connectivity",
            2,
            pairs.iter().flat_map(|&(a, b)| [a as i64, b as i64]),
        );
        self.ints("Int64", "offsets", 16, (1..=pairs.len() as i64).map(|i| 2 * i));
        self.out.push_str("</Lines>\n");
    }

    /// Opens a `PointData` or `CellData` section naming its active scalars
    /// and, when not empty, its active vectors.
    fn open(&mut self, section: &str, scalars: &str, vectors: &str) {
        let vectors = if vectors.is_empty() {
            String::new()
        } else {
            format!(" Vectors=\"{vectors}\"")
        };
        let _ = writeln!(self.out, "<{section} Scalars=\"{scalars}\"{vectors}>");
    }

    /// Closes a section.
    fn close(&mut self, section: &str) {
        let _ = writeln!(self.out, "</{section}>");
    }

    /// Closes the piece and the file and writes it.
    fn finish(mut self, path: &Path) -> io::Result<()> {
        self.out.push_str("</Piece>\n</PolyData>\n</VTKFile>\n");
        super::write_atomic(path, self.out.as_bytes())
    }
}

/// Writes the particles as points (with one vertex cell each) and point
/// data: `radius` (m), `velocity` (m/s), `angular_velocity` (rad/s),
/// `force` (N), `displacement` (m: position minus `reference`, which must
/// have one position per particle), `id` (the particle's index) and
/// `material` (its material's index).
pub fn write_particles(path: &Path, sim: &Simulation, reference: &[Vec3]) -> io::Result<()> {
    let p = &sim.particles;
    let n = p.len();
    if reference.len() != n {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "write_particles: {} reference positions for {n} particles",
                reference.len()
            ),
        ));
    }
    let mut vtp = Vtp::new(n, n, 0, "bondlab particles (SI units)");
    vtp.open("PointData", "radius", "velocity");
    vtp.floats("radius", 1, p.radius.iter().copied());
    vtp.vectors("velocity", &p.velocity);
    vtp.vectors("angular_velocity", &p.angular_velocity);
    vtp.vectors("force", &p.force);
    let displacement: Vec<Vec3> = p.position.iter().zip(reference).map(|(x, x0)| x - x0).collect();
    vtp.vectors("displacement", &displacement);
    vtp.ints("Int64", "id", 16, 0..n as i64);
    vtp.ints("Int32", "material", 16, p.material.iter().map(|&m| m as i64));
    vtp.close("PointData");
    vtp.points(&p.position);
    vtp.verts(n);
    vtp.finish(path)
}

/// Writes the bonds as lines between particle centres (the points are all
/// the particles, in order) with cell data: `intact` (UInt8, 1 intact, 0
/// broken), `normal_force` (N, tension positive), `shear_force` (its
/// magnitude, N), `bending_moment` (its magnitude, N m), `twist_moment`
/// (N m, signed about the bond normal) and `bond_id` (the bond's index in
/// [`Simulation::bonds`] (the stored forces of [`crate::laws::BondLaw::stored`])). With `intact_only`, broken bonds are left out.
pub fn write_bonds(path: &Path, sim: &Simulation, intact_only: bool) -> io::Result<()> {
    let bonds: Vec<(usize, crate::groups::BondInfo, crate::laws::StoredForces)> = sim
        .bonds()
        .enumerate()
        .filter(|(_, b)| b.intact || !intact_only)
        .map(|(i, b)| (i, b, sim.bond_stored(i)))
        .collect();
    let n = sim.particles.len();
    if let Some((i, b, _)) = bonds.iter().find(|(_, b, _)| b.a as usize >= n || b.b as usize >= n) {
        return Err(io::Error::new(
            io::ErrorKind::InvalidData,
            format!("write_bonds: bond {i} joins particles {} and {} of {n}", b.a, b.b),
        ));
    }
    let comment = format!(
        "bondlab bonds (SI units), {}",
        if intact_only { "intact only" } else { "all" }
    );
    let mut vtp = Vtp::new(n, 0, bonds.len(), &comment);
    vtp.open("CellData", "normal_force", "");
    vtp.ints("UInt8", "intact", 32, bonds.iter().map(|(_, b, _)| b.intact as i64));
    vtp.floats("normal_force", 1, bonds.iter().map(|(_, _, f)| f.normal_force));
    vtp.floats("shear_force", 1, bonds.iter().map(|(_, _, f)| f.shear_force));
    vtp.floats("bending_moment", 1, bonds.iter().map(|(_, _, f)| f.bending_moment));
    vtp.floats("twist_moment", 1, bonds.iter().map(|(_, _, f)| f.twist_moment));
    vtp.ints("Int64", "bond_id", 16, bonds.iter().map(|(i, _, _)| *i as i64));
    vtp.close("CellData");
    vtp.points(&sim.particles.position);
    let pairs: Vec<(u32, u32)> = bonds.iter().map(|(_, b, _)| (b.a, b.b)).collect();
    vtp.lines(&pairs);
    vtp.finish(path)
}

/// Writes the cracks as points at their positions (one vertex cell each)
/// with point data: `mode` (Int32: [`MODE_TENSION`] 0 for `tension`,
/// [`MODE_SHEAR`] 1 for `shear`, [`MODE_OTHER`] 2 for any other mode),
/// `tensile` (UInt8, 1 when the mode counts as tensile), `step`, `time`
/// (s), `sigma` and `tau` (Pa, at failure), `strength` (Pa), `axial_strain`
/// and `normal` (the bond's unit normal at failure, a vector).
pub fn write_cracks(path: &Path, cracks: &[Crack]) -> io::Result<()> {
    let n = cracks.len();
    let mut vtp = Vtp::new(n, n, 0, "bondlab cracks (SI units); mode: 0 tension, 1 shear, 2 other");
    vtp.open("PointData", "mode", "normal");
    vtp.ints("Int32", "mode", 32, cracks.iter().map(|c| mode_code(&c.mode)));
    vtp.ints("UInt8", "tensile", 32, cracks.iter().map(|c| c.tensile as i64));
    vtp.ints("Int64", "step", 16, cracks.iter().map(|c| c.step as i64));
    vtp.floats("time", 1, cracks.iter().map(|c| c.time));
    vtp.floats("sigma", 1, cracks.iter().map(|c| c.sigma));
    vtp.floats("tau", 1, cracks.iter().map(|c| c.tau));
    vtp.floats("strength", 1, cracks.iter().map(|c| c.strength));
    vtp.floats("axial_strain", 1, cracks.iter().map(|c| c.axial_strain));
    vtp.floats("normal", 3, cracks.iter().flat_map(|c| c.normal));
    vtp.close("PointData");
    let positions: Vec<Vec3> = cracks.iter().map(|c| Vec3::from(c.position)).collect();
    vtp.points(&positions);
    vtp.verts(n);
    vtp.finish(path)
}

/// Escapes text for an XML attribute value.
fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// Writes a ParaView collection (`.pvd`) of `(time in s, file)` entries, so
/// that a series of snapshots opens as an animation. The file names are
/// written as given: relative to the `.pvd`'s folder, as ParaView reads
/// them.
pub fn write_collection(path: &Path, entries: &[(f64, String)]) -> io::Result<()> {
    let mut out = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n\
         <Collection>\n",
    );
    for (time, file) in entries {
        out.push_str("<DataSet timestep=\"");
        push_f64(&mut out, *time);
        let _ = writeln!(out, "\" group=\"\" part=\"0\" file=\"{}\"/>", xml_escape(file));
    }
    out.push_str("</Collection>\n</VTKFile>\n");
    super::write_atomic(path, out.as_bytes())
}
