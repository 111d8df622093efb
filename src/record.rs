//! Writers for a run's outputs: `contacts.csv`, `particles.csv`, `walls.csv`,
//! `breaks.csv`, `energy.csv` and `units.csv` (the companion file that gives
//! every column's unit and sign convention). Every file has its header from
//! the start. Rows are flushed at each recorded step and the files' lengths
//! noted ([`Recorder::commit`]), so a run that fails keeps everything
//! written before, and a write that fails half-way is cut back to the last
//! whole recorded step ([`Recorder::rollback`]).

use crate::engine::{BreakEvent, Simulation};
use crate::scene::{OutputPlan, PairSelection, ParticleSelection};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

type Csv = csv::Writer<BufWriter<Sink>>;

/// An output file that can be switched off: after a rollback, what the
/// writers still buffer (and flush when dropped) must not land beyond the
/// cut.
struct Sink {
    file: File,
    off: std::sync::atomic::AtomicBool,
}

impl Sink {
    fn new(file: File) -> Self {
        Self {
            file,
            off: false.into(),
        }
    }
    fn is_off(&self) -> bool {
        self.off.load(std::sync::atomic::Ordering::Relaxed)
    }
}

impl Write for Sink {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        if self.is_off() { Ok(b.len()) } else { self.file.write(b) }
    }
    fn flush(&mut self) -> std::io::Result<()> {
        if self.is_off() { Ok(()) } else { self.file.flush() }
    }
}

/// Every file a run may write into its output directory.
pub const OUTPUT_FILES: &[&str] = &[
    "contacts.csv",
    "particles.csv",
    "walls.csv",
    "breaks.csv",
    "energy.csv",
    "units.csv",
    "run.json",
];

/// Columns of each file: (file, column, unit, meaning).
pub const UNITS: &[(&str, &str, &str, &str)] = &[
    ("contacts.csv", "step", "1", "time step index"),
    ("contacts.csv", "time", "s", "simulated time"),
    ("contacts.csv", "id_a", "1", "first particle of the pair (as recorded)"),
    (
        "contacts.csv",
        "id_b",
        "1",
        "second particle; forces and moments act on it",
    ),
    ("contacts.csv", "state", "-", "bonded | broken | contact | none"),
    (
        "contacts.csv",
        "fx,fy,fz",
        "N",
        "force the pair applies to particle b, global components",
    ),
    (
        "contacts.csv",
        "mx,my,mz",
        "N m",
        "pure moment (bond bending + twisting) on particle b, global; not the lever-arm torque",
    ),
    (
        "contacts.csv",
        "fn",
        "N",
        "normal force, compression positive (a bond in tension has fn < 0)",
    ),
    ("contacts.csv", "fs", "N", "magnitude of the shear force"),
    (
        "contacts.csv",
        "mt",
        "N m",
        "twisting moment about the normal from a to b, signed",
    ),
    ("contacts.csv", "mb", "N m", "magnitude of the bending moment"),
    (
        "contacts.csv",
        "overlap",
        "m",
        "R_a + R_b - centre distance (positive when touching)",
    ),
    ("particles.csv", "step,time", "1,s", "as above"),
    ("particles.csv", "id", "1", "particle id"),
    ("particles.csv", "x,y,z", "m", "centre position"),
    (
        "particles.csv",
        "vx,vy,vz",
        "m/s",
        "velocity (leapfrog: half a step before `time`)",
    ),
    (
        "particles.csv",
        "wx,wy,wz",
        "rad/s",
        "angular velocity (same time convention)",
    ),
    (
        "particles.csv",
        "fx,fy,fz",
        "N",
        "total force from contacts, bonds and gravity (before damping)",
    ),
    ("particles.csv", "tx,ty,tz", "N m", "total torque about the centre"),
    ("walls.csv", "step,time", "1,s", "as above"),
    ("walls.csv", "wall", "-", "wall name"),
    ("walls.csv", "x,y,z", "m", "the wall's reference point"),
    ("walls.csv", "fx,fy,fz", "N", "force the particles apply on the wall"),
    ("breaks.csv", "step,time", "1,s", "step at which the bond broke"),
    ("breaks.csv", "id_a,id_b", "1", "bonded pair"),
    ("breaks.csv", "law", "-", "bond law"),
    (
        "breaks.csv",
        "mode",
        "-",
        "tension | shear | plastic_tension (yade_cohfrict) | bending | twisting (lammps_bpm_rotational: the largest term of its measure)",
    ),
    (
        "breaks.csv",
        "sigma",
        "Pa",
        "normal stress at failure as the law defines it, tension positive (lammps_bpm_rotational: the bond force Fr in N)",
    ),
    (
        "breaks.csv",
        "tau",
        "Pa",
        "shear stress at failure as the law defines it (lammps_bpm_rotational: abs(Fs) in N)",
    ),
    (
        "breaks.csv",
        "strength",
        "Pa",
        "strength crossed: tensile strength, or shear strength at the current normal stress (lammps_bpm_rotational: its breakage measure B, 1)",
    ),
    ("energy.csv", "step,time", "1,s", "as above"),
    (
        "energy.csv",
        "kinetic",
        "J",
        "translational + rotational kinetic energy of every particle that moves (free or driven)",
    ),
    ("energy.csv", "bond_strain", "J", "strain energy in intact bonds"),
    (
        "energy.csv",
        "contact_strain",
        "J",
        "strain energy in frictional contacts",
    ),
    ("energy.csv", "gravitational", "J", "-m g.x summed"),
];

/// The open output files of a run.
pub struct Recorder {
    plan: OutputPlan,
    contacts: Option<Csv>,
    particles: Option<Csv>,
    walls: Option<Csv>,
    energy: Option<Csv>,
    breaks: Csv,
    /// Each open file's length at the last commit, bytes.
    committed: Vec<(&'static str, u64)>,
}

fn open(dir: &Path, name: &str, header: &[&str]) -> std::io::Result<Csv> {
    let mut w = csv::Writer::from_writer(BufWriter::new(Sink::new(File::create(dir.join(name))?)));
    w.write_record(header).map_err(std::io::Error::other)?;
    Ok(w)
}

fn io(e: csv::Error) -> std::io::Error {
    std::io::Error::other(e)
}

impl Recorder {
    /// Creates the output files in `dir` (which must exist) and writes headers.
    /// Outputs of an earlier run in `dir` are removed first, so that no stale
    /// file from another scene is left beside the new ones.
    pub fn create(dir: &Path, plan: &OutputPlan, sim: &Simulation) -> std::io::Result<Self> {
        for name in OUTPUT_FILES {
            match std::fs::remove_file(dir.join(name)) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(e),
                _ => {}
            }
        }
        let mut units = csv::Writer::from_path(dir.join("units.csv")).map_err(io)?;
        units.write_record(["file", "column", "unit", "meaning"]).map_err(io)?;
        for row in UNITS {
            units.write_record([row.0, row.1, row.2, row.3]).map_err(io)?;
        }
        units.flush()?;
        let contacts = (plan.pairs != PairSelection::None)
            .then(|| {
                open(
                    dir,
                    "contacts.csv",
                    &[
                        "step", "time", "id_a", "id_b", "state", "fx", "fy", "fz", "mx", "my", "mz", "fn", "fs", "mt",
                        "mb", "overlap",
                    ],
                )
            })
            .transpose()?;
        let particles = (plan.particles != ParticleSelection::None)
            .then(|| {
                open(
                    dir,
                    "particles.csv",
                    &[
                        "step", "time", "id", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz", "fx", "fy", "fz",
                        "tx", "ty", "tz",
                    ],
                )
            })
            .transpose()?;
        let walls = (!sim.walls.is_empty())
            .then(|| {
                open(
                    dir,
                    "walls.csv",
                    &["step", "time", "wall", "x", "y", "z", "fx", "fy", "fz"],
                )
            })
            .transpose()?;
        let energy = plan
            .energy
            .then(|| {
                open(
                    dir,
                    "energy.csv",
                    &[
                        "step",
                        "time",
                        "kinetic",
                        "bond_strain",
                        "contact_strain",
                        "gravitational",
                    ],
                )
            })
            .transpose()?;
        let breaks = open(
            dir,
            "breaks.csv",
            &[
                "step", "time", "id_a", "id_b", "law", "mode", "sigma", "tau", "strength",
            ],
        )?;
        let mut rec = Self {
            plan: plan.clone(),
            contacts,
            particles,
            walls,
            energy,
            breaks,
            committed: Vec::new(),
        };
        // The headers reach the disk now, breaks.csv's too.
        rec.flush()?;
        rec.commit()?;
        Ok(rec)
    }

    /// The open files, by name.
    fn files(&mut self) -> impl Iterator<Item = (&'static str, &mut Csv)> {
        [
            ("contacts.csv", self.contacts.as_mut()),
            ("particles.csv", self.particles.as_mut()),
            ("walls.csv", self.walls.as_mut()),
            ("energy.csv", self.energy.as_mut()),
            ("breaks.csv", Some(&mut self.breaks)),
        ]
        .into_iter()
        .filter_map(|(n, w)| w.map(|w| (n, w)))
    }

    /// Notes the length of every file (flushed) as the point a failed write
    /// is cut back to.
    pub fn commit(&mut self) -> std::io::Result<()> {
        let mut lengths = Vec::with_capacity(5);
        for (name, w) in self.files() {
            w.flush()?;
            lengths.push((name, w.get_ref().get_ref().file.metadata()?.len()));
        }
        self.committed = lengths;
        Ok(())
    }

    /// Commits, and makes every file's content reach the disk (before a
    /// checkpoint records their lengths).
    pub fn sync(&mut self) -> std::io::Result<()> {
        self.commit()?;
        for (_, w) in self.files() {
            w.get_ref().get_ref().file.sync_data()?;
        }
        Ok(())
    }

    /// The files' lengths at the last commit, bytes.
    pub fn committed(&self) -> &[(&'static str, u64)] {
        &self.committed
    }

    /// Cuts every file back to its length at the last commit, after a write
    /// failed (a full disk): no file ends on a partial row. The files are
    /// then closed to writing: the rows still buffered are dropped.
    pub fn rollback(&mut self) -> std::io::Result<()> {
        let committed = self.committed.clone();
        let mut first_error = Ok(());
        for (name, w) in self.files() {
            if let Some(&(_, len)) = committed.iter().find(|(n, _)| *n == name) {
                let sink = w.get_ref().get_ref();
                sink.off.store(true, std::sync::atomic::Ordering::Relaxed);
                if let Err(e) = sink.file.set_len(len).and_then(|_| sink.file.sync_all()) {
                    first_error = first_error.and(Err(e));
                }
            }
        }
        first_error
    }

    /// Reopens the files of an interrupted run in `dir`, each cut back to
    /// the length `lengths` gives it (those of a checkpoint), to append to.
    pub fn reopen(dir: &Path, plan: &OutputPlan, lengths: &[(String, u64)]) -> std::io::Result<Self> {
        // Every file is checked before any is cut.
        for (name, len) in lengths {
            if !OUTPUT_FILES.contains(&name.as_str()) || name == "run.json" || name == "units.csv" {
                return Err(std::io::Error::other(format!(
                    "the checkpoint lists {name:?}, which is not an output a run appends to"
                )));
            }
            let path = dir.join(name);
            let have = std::fs::metadata(&path)
                .map_err(|e| std::io::Error::new(e.kind(), format!("cannot open {}: {e}", path.display())))?
                .len();
            if have < *len {
                return Err(std::io::Error::other(format!(
                    "{name} is shorter than the checkpoint says ({have} < {len} bytes): it cannot be resumed"
                )));
            }
        }
        let reopen = |name: &str| -> std::io::Result<Option<Csv>> {
            let Some(&(_, len)) = lengths.iter().find(|(n, _)| n == name) else {
                return Ok(None);
            };
            let file = std::fs::OpenOptions::new().write(true).open(dir.join(name))?;
            file.set_len(len)?;
            let mut file = file;
            std::io::Seek::seek(&mut file, std::io::SeekFrom::Start(len))?;
            Ok(Some(
                csv::WriterBuilder::new()
                    .has_headers(false)
                    .from_writer(BufWriter::new(Sink::new(file))),
            ))
        };
        let breaks =
            reopen("breaks.csv")?.ok_or_else(|| std::io::Error::other("the checkpoint lists no breaks.csv"))?;
        let mut rec = Self {
            plan: plan.clone(),
            contacts: reopen("contacts.csv")?,
            particles: reopen("particles.csv")?,
            walls: reopen("walls.csv")?,
            energy: reopen("energy.csv")?,
            breaks,
            committed: Vec::new(),
        };
        rec.commit()?;
        Ok(rec)
    }

    /// Whether step `step` of a run of `last` steps is recorded.
    pub fn is_record_step(&self, step: u64, last: u64) -> bool {
        step.is_multiple_of(self.plan.every) || step == last
    }

    /// Writes the breaks that happened since the last call, and forgets them.
    pub fn write_breaks(&mut self, breaks: &mut Vec<BreakEvent>) -> std::io::Result<()> {
        if breaks.is_empty() {
            return Ok(());
        }
        for b in breaks.drain(..) {
            self.breaks
                .serialize((
                    b.step,
                    b.time,
                    b.a,
                    b.b,
                    b.law,
                    b.mode.name(),
                    b.sigma,
                    b.tau,
                    b.strength,
                ))
                .map_err(io)?;
        }
        self.breaks.flush()
    }

    /// Writes one recorded step.
    pub fn write_step(&mut self, sim: &Simulation) -> std::io::Result<()> {
        let (step, time) = (sim.step, sim.time);
        if let Some(w) = &mut self.contacts {
            let mut row = |a: usize, b: usize| -> std::io::Result<()> {
                let (status, r) = sim.pair_report(a, b);
                let overlap = sim.pair_kinematics(a, b).overlap;
                let (f, m) = (r.force_on_b, r.moment_on_b);
                w.serialize((
                    step,
                    time,
                    a,
                    b,
                    status.name(),
                    f.x,
                    f.y,
                    f.z,
                    m.x,
                    m.y,
                    m.z,
                    r.normal_force,
                    r.shear_force,
                    r.twist_moment,
                    r.bending_moment,
                    overlap,
                ))
                .map_err(io)
            };
            match &self.plan.pairs {
                PairSelection::None => {}
                PairSelection::List(l) => {
                    for &(a, b) in l {
                        row(a as usize, b as usize)?;
                    }
                }
                PairSelection::Bonds => {
                    for bond in sim.bonds() {
                        row(bond.a as usize, bond.b as usize)?;
                    }
                }
                PairSelection::All => {
                    for (a, b) in sim.active_pairs() {
                        row(a, b)?;
                    }
                }
            }
            w.flush()?;
        }
        if let Some(w) = &mut self.particles {
            let p = &sim.particles;
            let mut row = |i: usize| {
                let (x, v, om, f, t) = (
                    p.position[i],
                    p.velocity[i],
                    p.angular_velocity[i],
                    p.force[i],
                    p.torque[i],
                );
                w.serialize((
                    (step, time, i),
                    (x.x, x.y, x.z, v.x, v.y, v.z),
                    (om.x, om.y, om.z, f.x, f.y, f.z, t.x, t.y, t.z),
                ))
                .map_err(io)
            };
            match &self.plan.particles {
                ParticleSelection::None => {}
                ParticleSelection::All => (0..p.len()).try_for_each(&mut row)?,
                ParticleSelection::List(l) => l.iter().try_for_each(|&i| row(i as usize))?,
            }
            w.flush()?;
        }
        if let Some(w) = &mut self.walls {
            for wall in &sim.walls {
                let (x, f) = (wall.point, wall.force);
                w.serialize((step, time, &wall.name, x.x, x.y, x.z, f.x, f.y, f.z))
                    .map_err(io)?;
            }
            w.flush()?;
        }
        if let Some(w) = &mut self.energy {
            let e = sim.energy();
            w.serialize((step, time, e.kinetic, e.bond_strain, e.contact_strain, e.gravitational))
                .map_err(io)?;
            w.flush()?;
        }
        Ok(())
    }

    /// Flushes every file.
    pub fn flush(&mut self) -> std::io::Result<()> {
        for (_, w) in self.files() {
            w.flush()?;
        }
        Ok(())
    }
}
