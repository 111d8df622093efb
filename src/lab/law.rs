//! The law file of a laboratory test: what the grains are made of, how they
//! touch and how they are bonded, independent of the specimen's geometry, so
//! that one specimen serves every parameter set of a study.
//!
//! ```toml
//! [grain]
//! density = 2650.0                 # kg/m^3
//!
//! [contact]                        # any [[contact_law]] of the scene format, without `materials`
//! law = "linear"
//! modulus = 30e9
//! stiffness_ratio = 2.5
//! friction = 0.5
//!
//! [bond]                           # any [[bond_law]] of the scene format, without `materials`
//! law = "ding_zhang"
//! modulus = 30e9
//! # ...
//!
//! [platen]                         # optional: the frictionless linear contact of platens and grains
//! modulus = 30e9                   # default: the grains' contact modulus (linear), else the bond's
//!
//! [simulation]                     # optional: any [simulation] key but steps and duration
//! local_damping = 0.7
//! ```

use crate::error::SceneError;
use crate::lab::specimen::json_hash;

/// The embedded default law: a Ding & Zhang bond on a linear contact.
pub const DEFAULT_LAW: &str = include_str!("../../fixtures/lab/law_ding_zhang.toml");

/// A parsed law file.
#[derive(Clone, Debug, PartialEq)]
pub struct LawFile {
    /// Grain density, kg/m^3.
    pub density: f64,
    /// The grain-grain contact law table (a `[[contact_law]]` without `materials`).
    pub contact: toml::Table,
    /// The grain-grain bond law table (a `[[bond_law]]` without `materials`).
    pub bond: toml::Table,
    /// The platen-grain contact modulus E*, Pa.
    pub platen_modulus: f64,
    /// Extra `[simulation]` keys.
    pub simulation: toml::Table,
    /// SHA-256 of the file's content (as parsed, so formatting does not matter).
    pub hash: String,
}

fn table(root: &toml::Table, key: &str) -> Result<Option<toml::Table>, SceneError> {
    match root.get(key) {
        None => Ok(None),
        Some(toml::Value::Table(t)) => Ok(Some(t.clone())),
        Some(other) => Err(SceneError::new(
            key,
            format!("must be a table ([{key}]), got a {}", other.type_str()),
        )),
    }
}

fn number(t: &toml::Table, field: &str, key: &str) -> Result<Option<f64>, SceneError> {
    match t.get(key) {
        None => Ok(None),
        Some(toml::Value::Float(v)) => Ok(Some(*v)),
        Some(toml::Value::Integer(v)) => Ok(Some(*v as f64)),
        Some(other) => Err(SceneError::new(
            format!("{field}.{key}"),
            format!("must be a number, got a {}", other.type_str()),
        )),
    }
}

fn positive(field: &str, v: f64) -> Result<f64, SceneError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(SceneError::new(field, format!("must be finite and > 0, got {v}")))
    }
}

impl LawFile {
    /// Parses a law file's text.
    pub fn parse(text: &str) -> Result<LawFile, SceneError> {
        let root: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| SceneError::new("", format!("the law file is not valid TOML: {e}")))?;
        for key in root.keys() {
            if !["grain", "contact", "bond", "platen", "simulation"].contains(&key.as_str()) {
                return Err(SceneError::new(
                    key,
                    "unknown table; a law file has [grain], [contact], [bond], [platen] and [simulation]",
                ));
            }
        }
        let grain = table(&root, "grain")?.unwrap_or_default();
        for key in grain.keys() {
            if key != "density" {
                return Err(SceneError::new(
                    format!("grain.{key}"),
                    "unknown key; [grain] has `density`",
                ));
            }
        }
        let density = positive(
            "grain.density",
            number(&grain, "grain", "density")?
                .ok_or_else(|| SceneError::new("grain.density", "is required (kg/m^3)"))?,
        )?;
        let contact = table(&root, "contact")?
            .ok_or_else(|| SceneError::new("contact", "is required: the grains' contact law"))?;
        let bond = table(&root, "bond")?.ok_or_else(|| SceneError::new("bond", "is required: the grains' bond law"))?;
        for (name, t) in [("contact", &contact), ("bond", &bond)] {
            if t.contains_key("materials") {
                return Err(SceneError::new(
                    format!("{name}.materials"),
                    "is set by the test (the grains and the platens); remove it",
                ));
            }
        }
        let platen = table(&root, "platen")?.unwrap_or_default();
        for key in platen.keys() {
            if key != "modulus" {
                return Err(SceneError::new(
                    format!("platen.{key}"),
                    "unknown key; [platen] has `modulus` (the platens are frictionless linear contacts)",
                ));
            }
        }
        let platen_modulus = match number(&platen, "platen", "modulus")? {
            Some(v) => positive("platen.modulus", v)?,
            None => {
                let from_contact = if contact.get("law").and_then(|v| v.as_str()) == Some("linear") {
                    number(&contact, "contact", "modulus")?
                } else {
                    None
                };
                match from_contact.or(number(&bond, "bond", "modulus")?) {
                    Some(v) => positive("platen.modulus", v)?,
                    None => {
                        return Err(SceneError::new(
                            "platen.modulus",
                            "is required when neither the contact law is `linear` nor the bond law has a `modulus`",
                        ));
                    }
                }
            }
        };
        let simulation = table(&root, "simulation")?.unwrap_or_default();
        for key in ["steps", "duration"] {
            if simulation.contains_key(key) {
                return Err(SceneError::new(
                    format!("simulation.{key}"),
                    "is set by the test's stop condition; remove it",
                ));
            }
        }
        let json = serde_json::to_value(&root).map_err(|e| SceneError::new("", e.to_string()))?;
        Ok(LawFile {
            density,
            contact,
            bond,
            platen_modulus,
            simulation,
            hash: json_hash(&json),
        })
    }

    /// Reads a law file.
    pub fn read(path: &std::path::Path) -> Result<LawFile, SceneError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| SceneError::new("", format!("cannot read law file {}: {e}", path.display())))?;
        Self::parse(&text).map_err(|e| SceneError::new(e.field, format!("{} (in {})", e.reason, path.display())))
    }

    /// The bond law's name (`ding_zhang`, ...).
    pub fn bond_law_name(&self) -> &str {
        self.bond.get("law").and_then(|v| v.as_str()).unwrap_or("?")
    }
}
