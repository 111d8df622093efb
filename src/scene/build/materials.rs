//! The `[[material]]` tables: names and densities, and the index by name
//! that every other table refers to.

use super::checks::{R, positive};
use crate::error::SceneError;
use crate::model::Material;
use crate::scene::spec::MaterialSpec;
use std::collections::HashMap;

/// The materials' indices by name.
pub(super) struct Materials {
    pub(super) index: HashMap<String, u16>,
}

impl Materials {
    /// The index of material `name`; the error names `field` and lists the known ones.
    pub(super) fn get(&self, field: &str, name: &str) -> R<u16> {
        self.index.get(name).copied().ok_or_else(|| {
            let mut known: Vec<_> = self.index.keys().cloned().collect();
            known.sort();
            SceneError::new(
                field,
                format!("unknown material \"{name}\" (known: {})", known.join(", ")),
            )
        })
    }
}

/// Checks the materials (at least one, names unique, densities positive).
pub(super) fn materials(specs: &[MaterialSpec]) -> R<(Vec<Material>, Materials)> {
    if specs.is_empty() {
        return Err(SceneError::new("material", "at least one [[material]] is needed"));
    }
    let mut materials = Vec::new();
    let mut index = HashMap::new();
    for (i, m) in specs.iter().enumerate() {
        let f = format!("material[{i}]");
        if index.insert(m.name.clone(), i as u16).is_some() {
            return Err(SceneError::new(
                format!("{f}.name"),
                format!("material \"{}\" is defined twice", m.name),
            ));
        }
        materials.push(Material {
            name: m.name.clone(),
            density: positive(&format!("{f}.density"), m.density)?,
        });
    }
    let mats = Materials { index };
    Ok((materials, mats))
}
