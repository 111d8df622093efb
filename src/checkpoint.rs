//! Checkpoints of `bondlab run` (`--checkpoint-every N`, `--resume DIR`):
//! everything a run carries from one step to the next, so that a resumed
//! run continues bit for bit.
//!
//! What is kept ([`SimState`]): the particles (positions, velocities,
//! orientations, spins, the forces and torques of the last step, which the
//! next kick reads), the walls' positions, velocities and forces, the
//! periodic cell, the neighbour list with the positions it was built at
//! (the skin test reads them; its cell grid is rebuilt from scratch at each
//! rebuild, so it is not kept), every law group's pairs with their typed
//! histories (serde, each group's own `State`), the bond counter, the
//! anchors of the placement hooks and LAMMPS's bond list when the bond
//! loads are summed in its order (the only state the peers' quirks carry;
//! the hooks themselves are made from the scene). The run adds
//! ([`Checkpoint`]) the stability check's memory, the length of every output
//! file at the checkpoint, the scene file's SHA-256 and that of the
//! simulation the scene builds at step 0 (so a changed scene, or a changed
//! file it reads, is refused). Nothing is drawn at random during a run (the
//! strength draws are made when the scene is built), so there is no
//! generator state to keep.
//!
//! The file (`checkpoint.bin`): 8 bytes of magic, the format version (u32,
//! little endian), the payload's length (u64) and SHA-256 (32 bytes), then
//! the payload, [`Checkpoint`] in postcard's encoding (compact: varint
//! integers, floats as their 8 bytes, so every value is restored exactly).
//! It is written to `checkpoint.bin.tmp`, synced, and renamed over the
//! previous one, so a kill at any moment leaves a whole checkpoint.

use crate::Vec3;
use crate::detect::NeighborState;
use crate::engine::Simulation;
use crate::model::Particles;
use crate::periodic::PeriodicCell;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::io::Write;
use std::path::Path;

/// The version of the checkpoint format; a checkpoint of another version is
/// refused.
pub const FORMAT_VERSION: u32 = 1;
/// The checkpoint's file name in the output directory.
pub const FILE_NAME: &str = "checkpoint.bin";
const MAGIC: [u8; 8] = *b"BLCKPT\r\n";
const HEADER: usize = 8 + 4 + 8 + 32;

/// A wall's state between steps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WallState {
    /// Reference point, m.
    pub point: Vec3,
    /// Velocity of the last interval, m/s.
    pub velocity: Vec3,
    /// Force of the last step, N.
    pub force: Vec3,
}

/// One law group's pairs, encoded by the group itself.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GroupState {
    /// The law's name (a check that the groups line up).
    pub name: String,
    /// The group's pairs and histories.
    pub bytes: Vec<u8>,
}

/// Everything a [`Simulation`] carries from one step to the next.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SimState {
    /// Current step.
    pub step: u64,
    /// Current time, s.
    pub time: f64,
    /// Time step, s.
    pub dt: f64,
    /// The particles.
    pub particles: Particles,
    /// The walls, in scene order.
    pub walls: Vec<WallState>,
    /// The periodic cell.
    pub periodic: Option<PeriodicCell>,
    /// The neighbour list.
    pub neighbors: NeighborState,
    /// The contact groups, in law order.
    pub contact_groups: Vec<GroupState>,
    /// The bond groups, in the simulation's order.
    pub bond_groups: Vec<GroupState>,
    /// Bonds broken so far.
    pub broken_bonds: u64,
    /// The placement hooks' anchors (position, step) per particle.
    pub anchors: Vec<(Vec3, u64)>,
    /// LAMMPS's bond list (its slot order, reordered by every break), when
    /// the bond loads are summed in its order.
    pub lammps_bonds: Option<crate::peers::lammps::BondList>,
}

impl SimState {
    /// A state of nothing, to stand in while none is held.
    pub fn none() -> Self {
        Self {
            step: 0,
            time: 0.0,
            dt: 0.0,
            particles: Particles::default(),
            walls: Vec::new(),
            periodic: None,
            neighbors: NeighborState {
                pairs: Vec::new(),
                wall_pairs: Vec::new(),
                rebuilds: 0,
                reference: Vec::new(),
                wall_reference: Vec::new(),
                cell_reference: Vec3::zeros(),
            },
            contact_groups: Vec::new(),
            bond_groups: Vec::new(),
            broken_bonds: 0,
            anchors: Vec::new(),
            lammps_bonds: None,
        }
    }

    /// The state of `sim` now (its breaks must have been taken).
    pub fn of(sim: &Simulation) -> Result<Self, String> {
        let groups = |v: Vec<(&str, Result<Vec<u8>, String>)>| -> Result<Vec<GroupState>, String> {
            v.into_iter()
                .map(|(name, b)| {
                    Ok(GroupState {
                        name: name.to_string(),
                        bytes: b?,
                    })
                })
                .collect()
        };
        Ok(Self {
            step: sim.step,
            time: sim.time,
            dt: sim.settings.dt,
            particles: sim.particles.clone(),
            walls: sim
                .walls
                .iter()
                .map(|w| WallState {
                    point: w.point,
                    velocity: w.velocity,
                    force: w.force,
                })
                .collect(),
            periodic: sim.periodic.clone(),
            neighbors: sim.neighbors.save(),
            contact_groups: groups(sim.contact_groups.iter().map(|g| (g.name(), g.save())).collect())?,
            bond_groups: groups(sim.bond_groups.iter().map(|g| (g.name(), g.save())).collect())?,
            broken_bonds: sim.broken_bonds as u64,
            anchors: sim.anchors.clone(),
            lammps_bonds: sim.lammps_bonds.clone(),
        })
    }

    /// Puts this state into `sim`, a simulation freshly built from the same
    /// scene; refuses a state that does not fit it (another count of
    /// particles, walls, groups or bonds).
    pub fn restore(self, sim: &mut Simulation) -> Result<(), String> {
        let n = sim.particles.len();
        let p = &self.particles;
        let lengths = [
            p.radius.len(),
            p.mass.len(),
            p.inertia.len(),
            p.material.len(),
            p.position.len(),
            p.velocity.len(),
            p.orientation.len(),
            p.angular_velocity.len(),
            p.force.len(),
            p.torque.len(),
            p.fixed.len(),
            p.schedule.len(),
        ];
        if lengths.iter().any(|&l| l != n) {
            return Err(format!("it holds another number of particles than the scene's {n}"));
        }
        if self.walls.len() != sim.walls.len() {
            return Err(format!(
                "it holds {} walls, the scene {}",
                self.walls.len(),
                sim.walls.len()
            ));
        }
        if !(self.anchors.is_empty() || self.anchors.len() == n) {
            return Err("its placement anchors are not one per particle".into());
        }
        if self.lammps_bonds.is_some() != sim.lammps_bonds.is_some() {
            return Err("it sums the bond loads in another order than the scene (simulation.bond_sum_order)".into());
        }
        let names = |a: &[GroupState], b: Vec<&str>| a.iter().map(|g| g.name.as_str()).eq(b);
        if !names(
            &self.contact_groups,
            sim.contact_groups.iter().map(|g| g.name()).collect(),
        ) || !names(&self.bond_groups, sim.bond_groups.iter().map(|g| g.name()).collect())
        {
            return Err("its law groups are not the scene's".into());
        }
        let laws = sim.contact_groups.len();
        if self.neighbors.pairs.iter().any(|c| c.law as usize >= laws)
            || self.neighbors.wall_pairs.iter().any(|c| c.law as usize >= laws)
        {
            return Err("a neighbour pair names a contact law that does not exist".into());
        }
        if let (Some(saved), Some(built)) = (self.lammps_bonds, sim.lammps_bonds.as_mut()) {
            built.restore_from(saved)?;
        }
        let walls = sim.walls.len();
        sim.neighbors.restore(self.neighbors, n, walls)?;
        for (g, s) in sim.contact_groups.iter_mut().zip(&self.contact_groups) {
            g.restore(&s.bytes, n, walls)?;
        }
        for (g, s) in sim.bond_groups.iter_mut().zip(&self.bond_groups) {
            g.restore(&s.bytes)?;
        }
        sim.refresh_load_reach();
        for (w, s) in sim.walls.iter_mut().zip(self.walls) {
            w.point = s.point;
            w.velocity = s.velocity;
            w.force = s.force;
        }
        sim.particles = self.particles;
        sim.periodic = self.periodic;
        sim.anchors = self.anchors;
        sim.step = self.step;
        sim.time = self.time;
        sim.settings.dt = self.dt;
        sim.broken_bonds = self.broken_bonds as usize;
        sim.breaks.clear();
        // The forces of the checkpoint's step are restored: step 0's set-up
        // must not run again.
        sim.ready = true;
        Ok(())
    }
}

/// A checkpoint of a run.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Checkpoint {
    /// The scene file, as an absolute path.
    pub scene_path: String,
    /// The scene's label in `run.json`.
    pub label: String,
    /// SHA-256 of the scene file's bytes, hex.
    pub scene_sha256: String,
    /// SHA-256 of the simulation the scene builds at step 0 ([`fingerprint`]).
    pub build_sha256: String,
    /// Whether the run accepted a time step above the critical one.
    pub force_time_step: bool,
    /// Steps between checkpoints.
    pub every: u64,
    /// Steps of the whole run.
    pub steps: u64,
    /// Each output file's length at the checkpoint, bytes.
    pub outputs: Vec<(String, u64)>,
    /// The stability check's kinetic energy of the previous step, J.
    pub previous_kinetic: Option<f64>,
    /// The simulation.
    pub sim: SimState,
}

/// SHA-256 of `bytes`, hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// SHA-256 of the whole state of `sim` (as a checkpoint encodes it): two
/// builds of the same scene give the same fingerprint.
pub fn fingerprint(sim: &Simulation) -> Result<String, String> {
    let state = SimState::of(sim)?;
    Ok(sha256_hex(&postcard::to_stdvec(&state).map_err(|e| e.to_string())?))
}

/// The file's bytes: header and payload.
pub fn encode(c: &Checkpoint) -> Result<Vec<u8>, String> {
    let payload = postcard::to_stdvec(c).map_err(|e| e.to_string())?;
    let mut out = Vec::with_capacity(HEADER + payload.len());
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&Sha256::digest(&payload));
    out.extend_from_slice(&payload);
    Ok(out)
}

/// Reads a checkpoint's bytes; says what is wrong with a file that is not
/// one, is of another version, or is cut or damaged.
pub fn decode(bytes: &[u8]) -> Result<Checkpoint, String> {
    if bytes.len() < HEADER || bytes[..8] != MAGIC {
        return Err("is not a bondlab checkpoint (its first bytes are not the checkpoint's mark)".into());
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if version != FORMAT_VERSION {
        return Err(format!(
            "is of checkpoint format version {version}; this bondlab reads version {FORMAT_VERSION}"
        ));
    }
    let len = u64::from_le_bytes(bytes[12..20].try_into().expect("8 bytes"));
    let payload = &bytes[HEADER..];
    if payload.len() as u64 != len {
        return Err(format!(
            "is damaged: its header says {len} bytes of state, the file holds {}",
            payload.len()
        ));
    }
    if Sha256::digest(payload)[..] != bytes[20..52] {
        return Err("is damaged: its checksum does not match its content".into());
    }
    postcard::from_bytes(payload).map_err(|e| format!("is damaged: cannot be decoded ({e})"))
}

/// Writes `c` as `dir/checkpoint.bin` atomically (temporary file, sync,
/// rename, directory sync); returns the file's size, bytes.
pub fn write(dir: &Path, c: &Checkpoint) -> std::io::Result<u64> {
    let bytes = encode(c).map_err(std::io::Error::other)?;
    let (path, tmp) = (dir.join(FILE_NAME), dir.join(format!("{FILE_NAME}.tmp")));
    let mut f = std::fs::File::create(&tmp)?;
    f.write_all(&bytes)?;
    f.sync_all()?;
    drop(f);
    std::fs::rename(&tmp, &path)?;
    std::fs::File::open(dir)
        .and_then(|d| d.sync_all())
        .or(Ok::<(), std::io::Error>(()))?;
    Ok(bytes.len() as u64)
}

/// Reads `dir/checkpoint.bin`, with a message naming the file and the
/// reason when it cannot be used.
pub fn read(dir: &Path) -> Result<Checkpoint, String> {
    let path = dir.join(FILE_NAME);
    let bytes = std::fs::read(&path).map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            format!(
                "{} does not exist: the run in {} wrote no checkpoint (run it with --checkpoint-every N)",
                path.display(),
                dir.display()
            )
        } else {
            format!("cannot read {}: {e}", path.display())
        }
    })?;
    decode(&bytes).map_err(|e| format!("{} {e}", path.display()))
}
