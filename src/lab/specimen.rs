//! The specimen file: particles, bonds, vessel, the genesis parameters and
//! the hashes that tie them together. One genesis serves every test and
//! every parameter set of a study; a file read back gives bit-identical
//! runs (positions and radii are stored as shortest round-trip decimals and
//! parsed exactly).
//!
//! Coordinates: the vessel is centred at the origin. A cylinder's axis is
//! z; a prism's edges are along x, y, z; a disc's axis (its thickness) is
//! y, so its diameter lies in the x-z plane and a Brazilian test loads it
//! along z. Every test loads along z.

use crate::error::SceneError;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::Path;

/// The format tag written in every specimen file.
pub const FORMAT: &str = "bondlab-specimen/1";

/// The vessel a specimen is made in (and the shape it keeps).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum Vessel {
    /// A cylinder of axis z, centred at the origin (the UCS and
    /// direct-tension shape).
    Cylinder {
        /// Diameter, m.
        diameter: f64,
        /// Height, m.
        height: f64,
    },
    /// A rectangular prism with edges along x, y, z, centred at the origin
    /// (the triaxial shape).
    Prism {
        /// Edge lengths along x, y, z, m.
        size: [f64; 3],
    },
    /// A disc of axis y, centred at the origin (the Brazilian shape).
    Disc {
        /// Diameter, m (in the x-z plane).
        diameter: f64,
        /// Thickness along y, m.
        thickness: f64,
    },
}

impl Vessel {
    /// Volume, m^3.
    pub fn volume(&self) -> f64 {
        use std::f64::consts::PI;
        match *self {
            Vessel::Cylinder { diameter, height } => PI * 0.25 * diameter * diameter * height,
            Vessel::Prism { size } => size[0] * size[1] * size[2],
            Vessel::Disc { diameter, thickness } => PI * 0.25 * diameter * diameter * thickness,
        }
    }

    /// Extent along z (the loading axis), m: the height, or the disc's diameter.
    pub fn height(&self) -> f64 {
        match *self {
            Vessel::Cylinder { height, .. } => height,
            Vessel::Prism { size } => size[2],
            Vessel::Disc { diameter, .. } => diameter,
        }
    }

    /// Area of the cross-section normal to z, m^2 (a disc's is its diametral
    /// plane, D t).
    pub fn cross_section(&self) -> f64 {
        use std::f64::consts::PI;
        match *self {
            Vessel::Cylinder { diameter, .. } => PI * 0.25 * diameter * diameter,
            Vessel::Prism { size } => size[0] * size[1],
            Vessel::Disc { diameter, thickness } => diameter * thickness,
        }
    }

    /// The smallest dimension, m (what "particles across" counts against).
    pub fn smallest_dimension(&self) -> f64 {
        match *self {
            Vessel::Cylinder { diameter, height } => diameter.min(height),
            Vessel::Prism { size } => size[0].min(size[1]).min(size[2]),
            Vessel::Disc { diameter, thickness } => diameter.min(thickness),
        }
    }

    /// Checks every dimension is finite and positive; `field` is the table
    /// the vessel came from.
    pub fn validate(&self, field: &str) -> Result<(), SceneError> {
        let dims: Vec<(&str, f64)> = match *self {
            Vessel::Cylinder { diameter, height } => vec![("diameter", diameter), ("height", height)],
            Vessel::Prism { size } => vec![("size[0]", size[0]), ("size[1]", size[1]), ("size[2]", size[2])],
            Vessel::Disc { diameter, thickness } => vec![("diameter", diameter), ("thickness", thickness)],
        };
        for (name, v) in dims {
            if !(v.is_finite() && v > 0.0) {
                return Err(SceneError::new(
                    format!("{field}.{name}"),
                    format!("must be a finite length > 0 m, got {v}"),
                ));
            }
        }
        Ok(())
    }

    /// Signed distance from `p` to the vessel's boundary, m: positive inside.
    pub fn depth(&self, p: [f64; 3]) -> f64 {
        match *self {
            Vessel::Cylinder { diameter, height } => {
                let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
                (0.5 * diameter - r).min(0.5 * height - p[2].abs())
            }
            Vessel::Prism { size } => (0..3).map(|k| 0.5 * size[k] - p[k].abs()).fold(f64::INFINITY, f64::min),
            Vessel::Disc { diameter, thickness } => {
                let r = (p[0] * p[0] + p[2] * p[2]).sqrt();
                (0.5 * diameter - r).min(0.5 * thickness - p[1].abs())
            }
        }
    }
}

/// What the genesis reports of the specimen it made.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GenesisReport {
    /// How the packing was made (for example "radius expansion, frictionless").
    pub method: String,
    /// Number of particles kept.
    pub particles: usize,
    /// Number of bonds installed.
    pub bonds: usize,
    /// Porosity: 1 - (sum of sphere volumes) / vessel volume.
    pub porosity: f64,
    /// Mean number of touching neighbours per particle (walls not counted).
    pub coordination_all: f64,
    /// Mean number of bonds per particle.
    pub coordination_bonded: f64,
    /// Smallest radius, m.
    pub radius_min: f64,
    /// Largest radius, m.
    pub radius_max: f64,
    /// Mean radius, m.
    pub radius_mean: f64,
    /// Standard deviation of the radii, m.
    pub radius_std: f64,
    /// Mean isotropic stress of the packing's contacts at the end of the
    /// genesis, compression positive, Pa (with the packing's own contact
    /// stiffness).
    pub locked_in_stress: f64,
    /// Largest overlap between two particles, as a fraction of the smaller
    /// radius.
    pub max_overlap_ratio: f64,
    /// Particles removed as floaters (fewer contacts than asked).
    pub floaters_removed: usize,
    /// Particles across the smallest dimension of the vessel
    /// (that dimension over the mean diameter).
    pub particles_across: f64,
    /// Iterations of the packing's relaxation.
    pub iterations: u64,
    /// Wall time of the genesis, s (not part of any hash).
    pub wall_time_s: f64,
    /// Largest sphere-wall overlap at the end of the genesis, as a fraction
    /// of the sphere's radius (0 when the sphere is wholly inside).
    #[serde(default)]
    pub max_wall_overlap_ratio: f64,
    /// Unbalanced-force ratio at the end of the genesis (mean |net force|
    /// over the mean contact force, wall contacts included).
    #[serde(default)]
    pub unbalanced_ratio: f64,
}

/// A bonded specimen, as written to and read from a specimen file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Specimen {
    /// Always [`FORMAT`].
    pub format: String,
    /// The genesis parameters (the `[specimen]` table, fully resolved) or
    /// the imported file's description, as JSON.
    pub genesis: serde_json::Value,
    /// SHA-256 of the genesis parameters, hex.
    pub genesis_hash: String,
    /// The vessel.
    pub vessel: Vessel,
    /// Radii, m.
    pub radius: Vec<f64>,
    /// Centre positions, m.
    pub position: Vec<[f64; 3]>,
    /// Bonded pairs (smaller id first, sorted).
    pub bonds: Vec<[u32; 2]>,
    /// What the genesis measured.
    pub report: GenesisReport,
    /// SHA-256 of the vessel, particles, bonds and genesis hash, hex: what a
    /// test's hash is made from; checked when the file is read.
    pub hash: String,
}

/// SHA-256 of a JSON value's compact text, hex.
pub fn json_hash(v: &serde_json::Value) -> String {
    hex(&Sha256::digest(v.to_string().as_bytes()))
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

impl Specimen {
    /// Assembles a specimen and computes its hashes.
    pub fn new(
        genesis: serde_json::Value,
        vessel: Vessel,
        radius: Vec<f64>,
        position: Vec<[f64; 3]>,
        bonds: Vec<[u32; 2]>,
        report: GenesisReport,
    ) -> Self {
        let genesis_hash = json_hash(&genesis);
        let mut s = Specimen {
            format: FORMAT.into(),
            genesis,
            genesis_hash,
            vessel,
            radius,
            position,
            bonds,
            report,
            hash: String::new(),
        };
        s.hash = s.content_hash();
        s
    }

    /// The hash of the specimen's content, from the bits of every number.
    pub fn content_hash(&self) -> String {
        let mut h = Sha256::new();
        h.update(FORMAT.as_bytes());
        h.update(serde_json::to_string(&self.vessel).unwrap_or_default().as_bytes());
        h.update(self.genesis_hash.as_bytes());
        h.update((self.radius.len() as u64).to_le_bytes());
        for r in &self.radius {
            h.update(r.to_bits().to_le_bytes());
        }
        for p in &self.position {
            for x in p {
                h.update(x.to_bits().to_le_bytes());
            }
        }
        h.update((self.bonds.len() as u64).to_le_bytes());
        for b in &self.bonds {
            h.update(b[0].to_le_bytes());
            h.update(b[1].to_le_bytes());
        }
        hex(&h.finalize())
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.radius.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.radius.is_empty()
    }

    /// Checks the file's consistency: format, hashes, array lengths, finite
    /// positive radii, bond ids in range and sorted without repeats.
    pub fn validate(&self) -> Result<(), SceneError> {
        if self.format != FORMAT {
            return Err(SceneError::new(
                "format",
                format!("is \"{}\", expected \"{FORMAT}\"", self.format),
            ));
        }
        self.vessel.validate("vessel")?;
        if self.radius.len() != self.position.len() {
            return Err(SceneError::new(
                "position",
                format!(
                    "has {} entries but radius has {}",
                    self.position.len(),
                    self.radius.len()
                ),
            ));
        }
        if self.radius.is_empty() {
            return Err(SceneError::new("radius", "the specimen has no particle"));
        }
        for (i, &r) in self.radius.iter().enumerate() {
            if !(r.is_finite() && r > 0.0) {
                return Err(SceneError::new(
                    format!("radius[{i}]"),
                    format!("must be finite and > 0 m, got {r}"),
                ));
            }
        }
        for (i, p) in self.position.iter().enumerate() {
            if p.iter().any(|x| !x.is_finite()) {
                return Err(SceneError::new(format!("position[{i}]"), "must be finite"));
            }
        }
        let n = self.radius.len() as u32;
        for (i, b) in self.bonds.iter().enumerate() {
            if b[0] >= b[1] || b[1] >= n {
                return Err(SceneError::new(
                    format!("bonds[{i}]"),
                    format!("({}, {}) must be two particle ids a < b < {n}", b[0], b[1]),
                ));
            }
            if i > 0 && self.bonds[i - 1] >= *b {
                return Err(SceneError::new(
                    format!("bonds[{i}]"),
                    "bonds must be sorted by pair without repeats",
                ));
            }
        }
        if json_hash(&self.genesis) != self.genesis_hash {
            return Err(SceneError::new(
                "genesis_hash",
                "does not match the genesis parameters: the file was edited by hand; make the specimen again",
            ));
        }
        let h = self.content_hash();
        if h != self.hash {
            return Err(SceneError::new(
                "hash",
                format!(
                    "is {} but the content hashes to {h}: the particles, bonds or vessel were edited by hand; \
                     make the specimen again (bondlab genesis) or import the packing (bondlab genesis --import)",
                    self.hash
                ),
            ));
        }
        Ok(())
    }

    /// Reads and validates a specimen file.
    pub fn read(path: &Path) -> Result<Specimen, SceneError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| SceneError::new("", format!("cannot read specimen {}: {e}", path.display())))?;
        let s: Specimen = serde_json::from_str(&text)
            .map_err(|e| SceneError::new("", format!("specimen {} is not a specimen file: {e}", path.display())))?;
        s.validate()?;
        Ok(s)
    }

    /// Writes the specimen atomically (a temporary file renamed into place).
    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        let text = serde_json::to_string(self).map_err(std::io::Error::other)?;
        crate::lab::write_atomic(path, text.as_bytes())
    }
}
